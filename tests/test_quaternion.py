"""Unit-quaternion algebra: identities (hypothesis), numerically hard cases, scipy as an independent reference, bad input."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from geodmp_drake import quaternion as quat

from conftest import assert_same_rotation

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])

# Deterministic, bounded property tests (the whole suite has to stay well under a minute on two cores).
prop = settings(max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
raw4 = arrays(np.float64, 4, elements=finite).filter(lambda v: np.linalg.norm(v) > 0.1)
unit_quats = raw4.map(lambda v: v / np.linalg.norm(v))
axes = arrays(np.float64, 3, elements=finite).filter(lambda v: np.linalg.norm(v) > 0.1).map(
    lambda v: v / np.linalg.norm(v))


def batch(n_min=1, n_max=8):
    return st.lists(unit_quats, min_size=n_min, max_size=n_max).map(np.array)


def to_scipy(q):
    """Rotation from scalar-first quaternions (scipy's own convention is scalar-LAST)."""
    return Rotation.from_quat(np.roll(np.asarray(q, float), -1, axis=-1))


def from_scipy(r):
    return np.roll(r.as_quat(), 1, axis=-1)


def markley_mean(q, w=None):
    """Markley et al. 2007: the principal eigenvector of sum w_i q_i q_i^T (sign-free by construction)."""
    w = np.ones(len(q)) if w is None else np.asarray(w, float)
    m = np.einsum("k,ki,kj->ij", w, q, q)
    vals, vecs = np.linalg.eigh(m)
    v = vecs[:, -1]
    return v if v[0] >= 0 else -v


# ---------------------------------------------------------------- exp / log -------------------------------------------

@prop
@given(unit_quats)
def test_exp_of_log_is_the_quaternion_up_to_sign(q):
    back = quat.exp(quat.log(q))
    assert np.linalg.norm(back - q) < 1e-12 or np.linalg.norm(back + q) < 1e-12
    # the shortest-path log picks the w >= 0 representative
    assert back[0] >= -1e-15


@prop
@given(axes, st.floats(0.0, np.pi / 2 - 1e-6))
def test_log_of_exp_is_the_vector_inside_the_injectivity_radius(axis, angle):
    v = axis * angle
    np.testing.assert_allclose(quat.log(quat.exp(v)), v, atol=1e-12)


@prop
@given(unit_quats)
def test_log_is_sign_invariant_and_at_most_half_pi(q):
    assert np.linalg.norm(quat.log(q)) <= np.pi / 2 + 1e-15
    if q[0] != 0.0:
        np.testing.assert_allclose(quat.log(q), quat.log(-q), atol=1e-15)
    else:  # exactly a half turn: +-axis are the same rotation, either representative will do
        assert_same_rotation(quat.exp(quat.log(q)), quat.exp(quat.log(-q)))


@prop
@given(unit_quats)
def test_log_without_shortest_covers_the_long_way(q):
    v = quat.log(q, shortest=False)
    np.testing.assert_allclose(quat.exp(v), q, atol=1e-12)


def test_exp_and_log_batch_shapes():
    v = np.random.default_rng(0).normal(size=(7, 3)) * 0.4
    q = quat.exp(v)
    assert q.shape == (7, 4)
    assert quat.log(q).shape == (7, 3)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(quat.log(q), v, atol=1e-12)


def test_rotation_vector_round_trip_is_axis_times_angle():
    r = np.array([0.3, -1.2, 0.8])
    q = quat.from_rotation_vector(r)
    np.testing.assert_allclose(q[0], np.cos(np.linalg.norm(r) / 2), atol=1e-15)
    np.testing.assert_allclose(quat.to_rotation_vector(q), r, atol=1e-12)


# ---------------------------------------------------------------- distance --------------------------------------------

@prop
@given(unit_quats)
def test_distance_to_antipode_is_zero(q):
    assert quat.distance(q, -q) == pytest.approx(0.0, abs=1e-7)
    assert quat.distance(q, q) == pytest.approx(0.0, abs=1e-7)


@prop
@given(unit_quats, unit_quats)
def test_distance_is_symmetric_and_in_zero_pi(a, b):
    d = quat.distance(a, b)
    assert 0.0 <= d <= np.pi
    assert d == pytest.approx(quat.distance(b, a), abs=1e-12)
    assert d == pytest.approx(quat.distance(a, -b), abs=1e-12)


@prop
@given(unit_quats, unit_quats, unit_quats)
def test_distance_triangle_inequality(a, b, c):
    assert quat.distance(a, c) <= quat.distance(a, b) + quat.distance(b, c) + 1e-9


@prop
@given(unit_quats, unit_quats)
def test_distance_is_the_scipy_rotation_angle(a, b):
    rel = to_scipy(a) * to_scipy(b).inv()
    assert quat.distance(a, b) == pytest.approx(rel.magnitude(), abs=1e-7)


@prop
@given(unit_quats, unit_quats, unit_quats)
def test_distance_is_invariant_under_a_common_rotation(a, b, c):
    assert quat.distance(quat.multiply(a, c), quat.multiply(b, c)) == pytest.approx(quat.distance(a, b), abs=1e-7)


def test_distance_of_a_known_rotation():
    q = quat.from_rotation_vector([0.0, 0.0, np.deg2rad(60.0)])
    assert np.rad2deg(quat.distance(q, IDENTITY)) == pytest.approx(60.0, abs=1e-12)
    # 270 deg one way is 90 deg the other way
    q = quat.from_rotation_vector([np.deg2rad(270.0), 0.0, 0.0])
    assert np.rad2deg(quat.distance(q, IDENTITY)) == pytest.approx(90.0, abs=1e-12)


# ---------------------------------------------------------------- product / conjugate --------------------------------

@prop
@given(unit_quats, unit_quats, unit_quats)
def test_product_is_associative(a, b, c):
    left = quat.multiply(quat.multiply(a, b), c)
    right = quat.multiply(a, quat.multiply(b, c))
    np.testing.assert_allclose(left, right, atol=1e-14)


@prop
@given(unit_quats)
def test_conjugate_is_the_inverse(q):
    np.testing.assert_allclose(quat.multiply(q, quat.conjugate(q)), IDENTITY, atol=1e-15)
    np.testing.assert_allclose(quat.multiply(quat.conjugate(q), q), IDENTITY, atol=1e-15)


@prop
@given(unit_quats, unit_quats)
def test_product_matches_scipy_composition(a, b):
    ours = quat.multiply(a, b)
    ref = from_scipy(to_scipy(a) * to_scipy(b))
    assert_same_rotation(ours, ref, atol=1e-7)
    # the product of unit quaternions stays unit
    assert np.linalg.norm(ours) == pytest.approx(1.0, abs=1e-14)


@prop
@given(unit_quats, arrays(np.float64, 3, elements=finite))
def test_sandwich_product_rotates_vectors_like_scipy(q, v):
    rotated = quat.multiply(quat.multiply(q, np.concatenate([[0.0], v])), quat.conjugate(q))
    np.testing.assert_allclose(rotated[0], 0.0, atol=1e-14)
    np.testing.assert_allclose(rotated[1:], to_scipy(q).apply(v), atol=1e-12)


@prop
@given(axes, st.floats(0.0, np.pi))
def test_rotation_vector_matches_scipy(axis, angle):
    r = axis * angle
    ref = from_scipy(Rotation.from_rotvec(r))
    assert_same_rotation(quat.from_rotation_vector(r), ref, atol=1e-7)
    assert np.linalg.norm(quat.to_rotation_vector(quat.from_rotation_vector(r))) == pytest.approx(
        to_scipy(ref).magnitude(), abs=1e-7)


def test_product_broadcasts_a_batch_against_one_quaternion():
    q = quat.exp(np.random.default_rng(1).normal(size=(5, 3)))
    c = quat.from_rotation_vector([0.1, 0.2, 0.3])
    out = quat.multiply(q, c)
    assert out.shape == (5, 4)
    for k in range(5):
        np.testing.assert_allclose(out[k], quat.multiply(q[k], c), atol=1e-15)


def test_product_of_known_rotations():
    qz = quat.from_rotation_vector([0.0, 0.0, np.pi / 2])
    qx = quat.from_rotation_vector([np.pi / 2, 0.0, 0.0])
    # q1 * q2 applies q2 first: x-axis -> (qx) x -> (qz) y
    v = quat.multiply(quat.multiply(quat.multiply(qz, qx), [0.0, 1.0, 0.0, 0.0]), quat.conjugate(quat.multiply(qz, qx)))
    np.testing.assert_allclose(v, [0.0, 0.0, 1.0, 0.0], atol=1e-15)


# ---------------------------------------------------------------- numerically hard cases ------------------------------

@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 0, 1], [1, 2, -3]])
def test_near_identity_rotation_is_exact(axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    r = 1e-9 * axis
    q = quat.from_rotation_vector(r)
    np.testing.assert_allclose(quat.to_rotation_vector(q), r, rtol=1e-9, atol=0)
    assert quat.distance(q, IDENTITY) == pytest.approx(1e-9, rel=1e-6)
    assert quat.distance(IDENTITY, q) == pytest.approx(1e-9, rel=1e-6)
    # two near-identity rotations about the same axis: angle difference survives
    assert quat.distance(quat.from_rotation_vector(3e-9 * axis), q) == pytest.approx(2e-9, rel=1e-6)
    assert quat.weighted_mean(np.array([q, quat.from_rotation_vector(3e-9 * axis)]))[0] == pytest.approx(1.0)
    np.testing.assert_allclose(quat.slerp(IDENTITY, q, 0.5), quat.from_rotation_vector(0.5e-9 * axis), atol=1e-18)


def test_exact_identity_and_zero_vector():
    np.testing.assert_array_equal(quat.log(IDENTITY), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(quat.exp(np.zeros(3)), IDENTITY)
    np.testing.assert_array_equal(quat.log(-IDENTITY), [0.0, 0.0, 0.0])
    assert quat.distance(IDENTITY, -IDENTITY) == 0.0


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 0, 1], [1, 2, -3]])
def test_near_half_turn_rotation_is_exact(axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    theta = np.pi - 1e-9
    q = quat.from_rotation_vector(theta * axis)
    np.testing.assert_allclose(quat.to_rotation_vector(q), theta * axis, rtol=0, atol=1e-13)
    assert quat.distance(q, IDENTITY) == pytest.approx(theta, abs=1e-13)
    assert quat.distance(q, IDENTITY) < np.pi
    # just past the half turn the shortest path goes the other way round
    q_past = quat.from_rotation_vector((np.pi + 1e-9) * axis)
    np.testing.assert_allclose(quat.to_rotation_vector(q_past), -(np.pi - 1e-9) * axis, rtol=0, atol=1e-13)
    # relative rotation between +-(pi/2 - 5e-10) is pi - 1e-9
    a = quat.from_rotation_vector(0.5 * theta * axis)
    b = quat.from_rotation_vector(-0.5 * theta * axis)
    assert quat.distance(a, b) == pytest.approx(theta, abs=1e-13)
    # scipy agrees on the angle
    assert to_scipy(q).magnitude() == pytest.approx(theta, abs=1e-12)


def test_exact_half_turn():
    q = np.array([0.0, 0.0, 0.0, 1.0])
    assert quat.distance(q, IDENTITY) == pytest.approx(np.pi, abs=1e-15)
    assert np.linalg.norm(quat.to_rotation_vector(q)) == pytest.approx(np.pi, abs=1e-15)
    np.testing.assert_allclose(quat.exp(quat.log(q)), q, atol=1e-15)


# ---------------------------------------------------------------- make_continuous -------------------------------------

@prop
@given(batch(2, 12), st.lists(st.booleans(), min_size=12, max_size=12))
def test_make_continuous_keeps_rotations_and_makes_dots_non_negative(q, flips):
    signs = np.where(np.array(flips[: len(q)]), -1.0, 1.0)
    q = q * signs[:, None]
    c = quat.make_continuous(q)
    assert c.shape == q.shape
    assert np.all(np.einsum("ij,ij->i", c[1:], c[:-1]) >= 0.0)
    # same rotations, row by row: each row is +-the input row
    for a, b in zip(c, q):
        assert np.allclose(a, b) or np.allclose(a, -b)
    np.testing.assert_array_equal(c[0], q[0])


def test_make_continuous_does_not_modify_its_input():
    q = np.array([[1.0, 0, 0, 0], [-1.0, 0, 0, 0], [1.0, 0, 0, 0]])
    before = q.copy()
    c = quat.make_continuous(q)
    np.testing.assert_array_equal(q, before)
    np.testing.assert_array_equal(c, np.tile(IDENTITY, (3, 1)))


def test_make_continuous_on_a_sampled_motion_removes_sign_jumps():
    q = quat.from_rotation_vector(np.outer(np.linspace(0, 3 * np.pi, 200), [0, 0, 1]))  # passes the cut twice
    q[::3] *= -1.0
    c = quat.make_continuous(q)
    steps = np.linalg.norm(np.diff(c, axis=0), axis=1)
    assert steps.max() < 0.05  # no jumps of ~2 left


# ---------------------------------------------------------------- slerp -----------------------------------------------

@prop
@given(unit_quats, unit_quats)
def test_slerp_endpoints(a, b):
    np.testing.assert_allclose(quat.slerp(a, b, 0.0), a, atol=1e-14)
    assert_same_rotation(quat.slerp(a, b, 1.0), b, atol=1e-7)


@prop
@given(unit_quats, unit_quats, st.floats(0.0, 1.0))
def test_slerp_moves_along_the_shortest_geodesic_at_constant_rate(a, b, s):
    d = quat.distance(a, b)
    m = quat.slerp(a, b, s)
    assert np.linalg.norm(m) == pytest.approx(1.0, abs=1e-12)
    assert quat.distance(a, m) == pytest.approx(s * d, abs=1e-7)
    assert quat.distance(m, b) == pytest.approx((1.0 - s) * d, abs=1e-7)


@prop
@given(unit_quats, unit_quats)
def test_slerp_ignores_the_sign_of_the_inputs(a, b):
    assume(quat.distance(a, b) < np.pi - 1e-3)  # at exactly a half turn the shortest arc is not unique
    assert_same_rotation(quat.slerp(a, b, 0.3), quat.slerp(a, -b, 0.3), atol=1e-9)
    assert_same_rotation(quat.slerp(a, b, 0.3), quat.slerp(-a, b, 0.3), atol=1e-9)


def test_slerp_batch_broadcasts_fractions():
    a = quat.from_rotation_vector([0.0, 0.0, 0.0])
    b = quat.from_rotation_vector([0.0, 0.0, 1.0])
    s = np.linspace(0.0, 1.0, 11)
    out = quat.slerp(a, b, s)
    assert out.shape == (11, 4)
    np.testing.assert_allclose(quat.to_rotation_vector(out)[:, 2], s, atol=1e-14)


# ---------------------------------------------------------------- weighted mean (Karcher) -----------------------------

@prop
@given(batch(1, 8), st.lists(st.booleans(), min_size=8, max_size=8))
def test_weighted_mean_does_not_depend_on_input_signs(q, flips):
    # keep every input within 60 deg of the first so the mean is unique
    q = np.array([quat.slerp(q[0], qi, 0.3) for qi in q])
    signs = np.where(np.array(flips[: len(q)]), -1.0, 1.0)
    m1 = quat.weighted_mean(q)
    m2 = quat.weighted_mean(q * signs[:, None])
    assert_same_rotation(m1, m2, atol=1e-9)
    assert m2[0] >= 0.0


@prop
@given(unit_quats, st.integers(1, 6))
def test_weighted_mean_of_identical_inputs_is_the_input(q, n):
    signs = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    m = quat.weighted_mean(np.tile(q, (n, 1)) * signs[:, None])
    assert_same_rotation(m, q, atol=1e-9)


@prop
@given(unit_quats, unit_quats)
def test_weighted_mean_of_two_is_the_slerp_midpoint(a, b):
    assume(quat.distance(a, b) < np.pi - 0.05)
    m = quat.weighted_mean(np.array([a, b]))
    assert_same_rotation(m, quat.slerp(a, b, 0.5), atol=1e-8)
    m = quat.weighted_mean(np.array([a, -b]), np.array([2.0, 2.0]))
    assert_same_rotation(m, quat.slerp(a, b, 0.5), atol=1e-8)


@prop
@given(unit_quats, unit_quats, st.floats(0.0, 1.0))
def test_weighted_mean_of_two_with_weights_is_the_weighted_slerp(a, b, w):
    assume(quat.distance(a, b) < np.pi - 0.05)
    m = quat.weighted_mean(np.array([a, b]), np.array([1.0 - w, w]) if 0.0 < w < 1.0 else np.array([1.0, 0.0]))
    expected = quat.slerp(a, b, w if 0.0 < w < 1.0 else 0.0)
    assert_same_rotation(m, expected, atol=1e-8)


def test_weighted_mean_of_a_single_quaternion():
    q = quat.from_rotation_vector([0.2, -0.1, 0.4])
    assert_same_rotation(quat.weighted_mean(q), q)
    assert_same_rotation(quat.weighted_mean(-q[None, :]), q)


def _cloud(seed, spread_deg, n=25):
    rng = np.random.default_rng(seed)
    centre = quat.exp(rng.normal(size=3))
    # rotation vectors uniform in a ball of radius spread
    d = rng.normal(size=(n, 3))
    d *= (np.deg2rad(spread_deg) * rng.uniform(size=n) ** (1 / 3) / np.linalg.norm(d, axis=1))[:, None]
    q = quat.multiply(quat.from_rotation_vector(d), centre)
    q *= np.where(rng.uniform(size=n) < 0.5, -1.0, 1.0)[:, None]  # random signs
    w = rng.uniform(0.1, 1.0, size=n)
    return q, w


@pytest.mark.parametrize("spread_deg", [1.0, 5.0, 10.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_karcher_mean_agrees_with_markley_and_scipy(spread_deg, seed):
    q, w = _cloud(seed, spread_deg)
    m = quat.weighted_mean(q, w)
    assert np.rad2deg(quat.distance(m, markley_mean(q, w))) < 0.05
    ref = from_scipy(to_scipy(q).mean(weights=w))
    assert np.rad2deg(quat.distance(m, ref)) < 0.05
    # unweighted too
    assert np.rad2deg(quat.distance(quat.weighted_mean(q), from_scipy(to_scipy(q).mean()))) < 0.05


@pytest.mark.parametrize("spread_deg", [10.0, 60.0])
def test_karcher_mean_satisfies_its_first_order_condition(spread_deg):
    # The intrinsic mean is where the weighted sum of log maps vanishes (what makes it differ from Markley's).
    q, w = _cloud(7, spread_deg)
    m = quat.weighted_mean(q, w)
    grad = (w[:, None] * quat.log(quat.multiply(quat.conjugate(m), q))).sum(axis=0)
    assert np.linalg.norm(grad) < 1e-9
    # and it is a minimum of the weighted sum of squared distances
    cost = lambda c: float(np.sum(w * quat.distance(c, q) ** 2))  # noqa: E731
    for dv in 1e-3 * np.eye(3):
        assert cost(m) <= cost(quat.multiply(m, quat.exp(dv))) + 1e-12
        assert cost(m) <= cost(quat.multiply(m, quat.exp(-dv))) + 1e-12


def test_weighted_mean_zero_weight_ignores_a_sample():
    a = quat.from_rotation_vector([0.1, 0.0, 0.0])
    b = quat.from_rotation_vector([0.0, 0.3, 0.0])
    c = quat.from_rotation_vector([0.0, 0.0, 2.0])
    m = quat.weighted_mean(np.array([a, b, c]), np.array([1.0, 1.0, 0.0]))
    assert_same_rotation(m, quat.slerp(a, b, 0.5), atol=1e-9)


# ---------------------------------------------------------------- bad input -------------------------------------------

@pytest.mark.parametrize(
    "value, fragment",
    [
        ([np.nan, 0, 0, 0], "finite"),
        ([[1, 0, 0, 0], [np.inf, 0, 0, 0]], "finite"),
        ([1.0, 0.0, 0.0], "shape"),
        ([[1.0, 0.0, 0.0]], "shape"),
        (np.ones((2, 2, 4)) / 2, "shape"),
        ([0.5, 0.0, 0.0, 0.0], "0.5"),
        ([[1, 0, 0, 0], [0.5, 0, 0, 0]], "row 1"),
        ([0.0, 0.0, 0.0, 0.0], "unit"),
    ],
)
def test_as_quaternions_refuses_bad_input_naming_the_field(value, fragment):
    with pytest.raises(ValueError, match="orientation_field") as exc:
        quat.as_quaternions(value, "orientation_field")
    assert fragment in str(exc.value)


def test_as_quaternions_normalizes_small_deviations():
    q = quat.as_quaternions([1.004, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(q, IDENTITY, atol=1e-15)
    q = quat.as_quaternions(np.array([[0.0, 0.995, 0.0, 0.0], [0.0, 0.0, 1.003, 0.0]]))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize(
    "weights, fragment",
    [
        ([1.0, -1.0], "non-negative"),
        ([0.0, 0.0], "positive sum"),
        ([1.0, np.nan], "finite"),
        ([1.0, np.inf], "finite"),
        ([1.0, 1.0, 1.0], "shape"),
    ],
)
def test_weighted_mean_refuses_bad_weights(weights, fragment):
    q = np.array([IDENTITY, quat.from_rotation_vector([0.1, 0, 0])])
    with pytest.raises(ValueError, match="weights") as exc:
        quat.weighted_mean(q, np.array(weights))
    assert fragment in str(exc.value)


@pytest.mark.parametrize(
    "q",
    [
        np.array([[1.0, 0, 0, 0], [np.nan, 0, 0, 0]]),
        np.array([[1.0, 0, 0, 0], [0.5, 0, 0, 0]]),
        np.zeros((0, 4)),
        np.ones((3, 3)),
    ],
)
def test_weighted_mean_refuses_bad_quaternions(q):
    with pytest.raises(ValueError, match=r"^q: "):
        quat.weighted_mean(q)


BAD = {
    "nan": np.array([np.nan, 0.0, 0.0, 0.0]),
    "inf": np.array([1.0, np.inf, 0.0, 0.0]),
    "shape": np.array([1.0, 0.0, 0.0]),
}


CALLS = {
    "log": (lambda b: quat.log(b), "q"),
    "to_rotation_vector": (lambda b: quat.to_rotation_vector(b), "q"),
    "conjugate": (lambda b: quat.conjugate(b), "q"),
    "multiply-left": (lambda b: quat.multiply(b, IDENTITY), "q1"),
    "multiply-right": (lambda b: quat.multiply(IDENTITY, b), "q2"),
    "distance-left": (lambda b: quat.distance(b, IDENTITY), "q1"),
    "distance-right": (lambda b: quat.distance(IDENTITY, b), "q2"),
    "slerp-start": (lambda b: quat.slerp(b, IDENTITY, 0.5), "q0"),
    "slerp-end": (lambda b: quat.slerp(IDENTITY, b, 0.5), "q1"),
    "make_continuous": (lambda b: quat.make_continuous(np.array([IDENTITY, b]) if b.shape == (4,) else b[None, :]),
                        "q"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
@pytest.mark.parametrize("name", sorted(CALLS))
def test_quaternion_functions_refuse_non_finite_or_misshaped_input(name, kind):
    call, field = CALLS[name]
    # No NaN leaves the library silently: a NaN (or a 3-vector passed as a quaternion) is refused by name.
    with pytest.raises(ValueError, match=rf"^{field}: "):
        call(BAD[kind])


@pytest.mark.parametrize("bad", [np.array([np.nan, 0.0, 0.0]), np.array([0.0, np.inf, 0.0]), np.zeros(4)])
def test_rotation_vector_functions_refuse_bad_input(bad):
    with pytest.raises(ValueError, match=r"^v: "):
        quat.exp(bad)
    with pytest.raises(ValueError, match=r"^r: "):
        quat.from_rotation_vector(bad)


def test_slerp_refuses_non_finite_fraction():
    with pytest.raises(ValueError, match=r"^s: "):
        quat.slerp(IDENTITY, IDENTITY, np.nan)


def test_tool_axis_is_the_rotated_z_axis_and_refuses_bad_input():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(3)
    q = quat.normalize(rng.normal(size=(50, 4)))
    expected = Rotation.from_quat(q[:, [1, 2, 3, 0]]).apply([0.0, 0.0, 1.0])
    np.testing.assert_allclose(quat.tool_axis(q), expected, atol=1e-12)
    np.testing.assert_allclose(quat.tool_axis(q[0]), expected[0], atol=1e-12)
    with pytest.raises(ValueError, match="^q: "):
        quat.tool_axis([1.0, np.nan, 0.0, 0.0])
