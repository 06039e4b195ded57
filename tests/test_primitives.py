"""The shared phase and the primitives: AL-DMP, Geo-DMP, force RBF, and the Quat-DMP / Riemannian-DMP baselines.

Ground truth comes from analytic curves and from :mod:`geodmp_drake.synthetic` (its noiseless chamfer is the
reference the noisy demonstrations are compared with, at the same tool position).
"""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake import synthetic
from geodmp_drake.metrics import PathReference, orientation_error_at_position
from geodmp_drake.phase import DEFAULT_ALPHA_X, RbfBasis, phase_variable, pose_path_length
from geodmp_drake.primitives import AlDmp, DmpGains, ForceRbf, GeoDmp, QuatDmp, RiemannianDmp
from geodmp_drake.primitives.dmp import smoothstep5
from geodmp_drake.resampling import resample_by_length
from geodmp_drake.smoothing import smooth

from conftest import all_finite, assert_same_rotation, rotation_about

M = 600
SIGMA = np.linspace(0.0, 1.0, M)


def deg(x):
    return float(np.rad2deg(np.max(x)))


def curve(sigma=SIGMA):
    """A 3-D curve from (0,0,0) to (0.1, 0, 0.01) with a bump in y (zero start-goal offset in y)."""
    return np.column_stack([0.1 * sigma + 0.02 * np.sin(3 * np.pi * sigma), 0.05 * np.sin(2 * np.pi * sigma),
                            0.01 * sigma ** 2])


def circle(sigma=SIGMA, r=0.05):
    th = 2 * np.pi * sigma
    return np.column_stack([r * np.cos(th), r * np.sin(th), np.zeros_like(sigma)])


def orientation_curve(sigma=SIGMA):
    return quat.from_rotation_vector(np.column_stack([0.5 * np.sin(np.pi * sigma), 0.3 * sigma,
                                                      1.2 * sigma ** 2]))


def orientation_loop(sigma=SIGMA):
    """Tilts away and comes back: start == goal."""
    return quat.multiply(quat.from_rotation_vector(np.column_stack([0.6 * np.sin(2 * np.pi * sigma),
                                                                    0.4 * (1 - np.cos(2 * np.pi * sigma)),
                                                                    np.zeros_like(sigma)])),
                         quat.from_rotation_vector([0.1, 0.2, 0.3]))


@pytest.fixture(scope="module")
def chamfer_samples(chamfer_100):
    return resample_by_length(smooth(chamfer_100, 0.05), 1000)


@pytest.fixture(scope="module")
def clean_chamfer():
    return synthetic.chamfer_demonstration(1000.0, position_noise=0.0, orientation_noise_deg=0.0, force_noise=0.0)


# ================================================================ phase.py ============================================

def test_pose_path_length_of_a_pure_translation_is_the_arc_length():
    p = circle(np.linspace(0, 1, 2001))
    s = pose_path_length(p, np.tile([1.0, 0, 0, 0], (len(p), 1)), 0.1)
    assert s[0] == 0.0
    assert s[-1] == pytest.approx(2 * np.pi * 0.05, rel=1e-6)
    assert np.all(np.diff(s) > 0)


@pytest.mark.parametrize("length_scale", [0.05, 0.1, 1.0])
def test_pose_path_length_of_a_pure_rotation_is_length_scale_times_angle(length_scale):
    q = rotation_about([1, -2, 0.5], np.linspace(0, 2.5, 500))
    s = pose_path_length(np.zeros((500, 3)), q, length_scale)
    assert s[-1] == pytest.approx(length_scale * 2.5, rel=1e-9)


def test_pose_path_length_combines_translation_and_rotation_per_step():
    k = 100
    p = np.column_stack([np.linspace(0, 0.03, k), np.zeros(k), np.zeros(k)])
    q = rotation_about([0, 0, 1], np.linspace(0, 0.4, k))
    s = pose_path_length(p, q, 0.1)
    assert s[-1] == pytest.approx(np.hypot(0.03, 0.1 * 0.4), rel=1e-9)


def test_pose_path_length_ignores_quaternion_signs():
    q = rotation_about([0, 1, 0], np.linspace(0, 1, 50))
    flipped = q * np.where(np.arange(50) % 2 == 0, 1.0, -1.0)[:, None]
    np.testing.assert_allclose(pose_path_length(np.zeros((50, 3)), flipped, 0.1),
                               pose_path_length(np.zeros((50, 3)), q, 0.1), atol=1e-15)


@pytest.mark.parametrize(
    "p, q, ls, field",
    [
        (np.full((5, 3), np.nan), np.tile([1.0, 0, 0, 0], (5, 1)), 0.1, "position"),
        (np.zeros((5, 2)), np.tile([1.0, 0, 0, 0], (5, 1)), 0.1, "position"),
        (np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (6, 1)), 0.1, "quaternion"),
        (np.zeros((5, 3)), np.tile([1.0, 0, 0, np.inf], (5, 1)), 0.1, "quaternion"),
        (np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (5, 1)), -0.1, "length_scale"),
        (np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (5, 1)), np.nan, "length_scale"),
    ],
)
def test_pose_path_length_refuses_bad_input(p, q, ls, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        pose_path_length(p, q, ls)


def test_phase_variable_decays_from_one_to_one_percent():
    assert phase_variable(0.0) == pytest.approx(1.0)
    assert phase_variable(1.0) == pytest.approx(0.01)
    x = phase_variable(SIGMA)
    assert np.all(np.diff(x) < 0)
    assert DEFAULT_ALPHA_X == pytest.approx(np.log(100.0))


def test_rbf_basis_is_a_partition_of_unity_and_never_nan():
    b = RbfBasis(12)
    u = np.concatenate([SIGMA, [-50.0, -1.0, 2.0, 1e3, 1e6]])
    psi = b(u)
    assert psi.shape == (len(u), 12)
    assert all_finite(psi)
    np.testing.assert_allclose(psi.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(psi >= 0.0)
    # far outside [0, 1] the nearest basis function takes over
    assert psi[-1, -1] == pytest.approx(1.0)
    assert psi[len(SIGMA), 0] == pytest.approx(1.0)


def test_rbf_basis_fit_recovers_weights_in_its_span():
    b = RbfBasis(15)
    w = np.random.default_rng(0).normal(size=(15, 2))
    gain = phase_variable(SIGMA)
    target = gain[:, None] * (b(SIGMA) @ w)
    np.testing.assert_allclose(b.fit(SIGMA, gain, target), w, atol=1e-4)


@pytest.mark.parametrize("n, overlap", [(1, 1.0), (0, 1.0), (2.5, 1.0), (10, 0.0), (10, -1.0), (10, np.nan)])
def test_rbf_basis_refuses_bad_parameters(n, overlap):
    with pytest.raises(ValueError, match=r"^(n_basis|overlap): "):
        RbfBasis(n, overlap)


# ================================================================ AL-DMP =============================================

def test_al_dmp_reproduces_an_analytic_curve_and_improves_with_more_basis_functions():
    y = curve()
    errs = []
    for n in (8, 16, 32):
        d = AlDmp(n).fit(SIGMA, y)
        yy, dy, ddy, _ = d.rollout(SIGMA)
        assert all_finite(yy, dy, ddy)
        errs.append(np.abs(yy - y).max())
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 5e-4  # on a curve of 0.1 m


def test_al_dmp_reproduces_the_chamfer_path_and_improves_with_more_basis_functions(chamfer_samples):
    s = chamfer_samples
    errs = [np.abs(AlDmp(n).fit(s.sigma, s.position).rollout(s.sigma)[0] - s.position).max() for n in (10, 20, 40)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[1] < 2e-3 and errs[2] < 1e-3


def test_al_dmp_derivatives_are_those_of_its_path():
    y = curve()
    d = AlDmp(20).fit(SIGMA, y)
    du = SIGMA[1] - SIGMA[0]
    # semi-implicit Euler: y_{k+1} = y_k + du * dy_{k+1}, exactly
    yy, dy, ddy, _ = d.rollout(SIGMA, converge=0.0)
    np.testing.assert_allclose(np.diff(yy, axis=0) / du, dy[1:], atol=1e-9)
    np.testing.assert_allclose(np.diff(dy, axis=0) / du, ddy[:-1], atol=1e-6)
    # the end blend adds its own derivatives consistently (to the step's accuracy)
    yy, dy, ddy, _ = d.rollout(SIGMA)
    np.testing.assert_allclose(np.diff(yy, axis=0) / du, dy[1:], atol=1e-3 * np.abs(dy).max())


def test_al_dmp_starts_at_the_start_and_ends_exactly_at_the_goal():
    d = AlDmp(20).fit(SIGMA, curve())
    yy, dy, ddy, residual = d.rollout(SIGMA)
    np.testing.assert_allclose(yy[0], curve()[0], atol=1e-15)
    np.testing.assert_allclose(yy[-1], curve()[-1], atol=1e-12)
    # without the convergence blend it ends within the (reported) residual
    y0, *_ = d.rollout(SIGMA, converge=0.0)
    np.testing.assert_allclose(curve()[-1] - y0[-1], residual, atol=1e-12)


def test_al_dmp_generalizes_to_a_new_start_and_goal():
    y = curve()
    d = AlDmp(25).fit(SIGMA, y)
    start = np.array([0.3, -0.1, 0.2])
    goal = start + np.array([0.2, 0.0, 0.03])  # x and z offsets doubled and tripled
    yy, dy, ddy, _ = d.rollout(SIGMA, start, goal)
    assert all_finite(yy, dy, ddy)
    np.testing.assert_allclose(yy[0], start, atol=1e-15)
    np.testing.assert_allclose(yy[-1], goal, atol=1e-12)
    # scaled axes: the linear DMP scales exactly with the offset (up to the end blend)
    ref, *_ = d.rollout(SIGMA, converge=0.0)
    new, *_ = d.rollout(SIGMA, start, goal, converge=0.0)
    np.testing.assert_allclose(new[:, 0] - start[0], 2.0 * (ref[:, 0] - y[0, 0]), atol=1e-12)
    np.testing.assert_allclose(new[:, 2] - start[2], 3.0 * (ref[:, 2] - y[0, 2]), atol=1e-12)


def test_al_dmp_is_translation_equivariant():
    d = AlDmp(20).fit(SIGMA, curve())
    shift = np.array([0.5, -0.2, 0.1])
    a, *_ = d.rollout(SIGMA)
    b, *_ = d.rollout(SIGMA, curve()[0] + shift, curve()[-1] + shift)
    np.testing.assert_allclose(b - shift, a, atol=1e-12)


def test_al_dmp_closed_path_reproduces_the_loop_not_a_point():
    c = circle()
    d = AlDmp(30).fit(SIGMA, c)
    yy, *_ = d.rollout(SIGMA)
    assert np.abs(yy - c).max() < 1e-3
    assert np.ptp(yy[:, 0]) == pytest.approx(0.1, rel=0.02)
    assert np.ptp(yy[:, 1]) == pytest.approx(0.1, rel=0.02)
    np.testing.assert_allclose(yy[-1], c[0], atol=1e-12)
    # moved to another place it is the same loop there
    shift = np.array([0.2, 0.1, -0.3])
    moved, *_ = d.rollout(SIGMA, c[0] + shift, c[0] + shift)
    np.testing.assert_allclose(moved - shift, yy, atol=1e-12)


def test_al_dmp_zero_offset_axis_does_not_blow_up():
    y = curve()  # y component: zero start-goal offset, 0.1 m extent
    d = AlDmp(25).fit(SIGMA, y)
    assert not d.scaling.scaled[1]
    goal = y[-1] + [0.0, 0.02, 0.0]
    yy, dy, ddy, _ = d.rollout(SIGMA, goal=goal)
    assert all_finite(yy, dy, ddy)
    np.testing.assert_allclose(yy[-1], goal, atol=1e-12)
    assert np.abs(yy[:, 1]).max() < 0.1  # the bump stays a bump (0.05 m), plus the new 0.02 m offset


def test_al_dmp_noise_level_offset_on_a_flat_axis_is_not_scaled(chamfer_samples):
    # The chamfer lies in a plane: its z extent and z offset are sensor noise (~1e-5 m).  A goal 1 mm higher must
    # not multiply the learned z noise by (1 mm / noise) and swing the tool by millimetres.
    s = chamfer_samples
    d = AlDmp(30).fit(s.sigma, s.position)
    assert not d.scaling.scaled[2]
    for dz in (1e-3, 1e-2):
        goal = d.goal + [0.0, 0.0, dz]
        yy, *_ = d.rollout(s.sigma, goal=goal)
        np.testing.assert_allclose(yy[-1], goal, atol=1e-12)
        assert np.ptp(yy[:, 2]) < 1.2 * dz
        assert np.abs(yy[:, :2] - d.rollout(s.sigma)[0][:, :2]).max() < 1e-12  # x, y unaffected


def test_al_dmp_tiny_but_nonzero_offset_is_guarded():
    y = circle()
    y[-1, 1] += 1e-9  # numerically almost closed
    d = AlDmp(20).fit(SIGMA, y)
    yy, dy, ddy, _ = d.rollout(SIGMA, goal=y[-1] + [0.0, 0.01, 0.0])
    assert all_finite(yy, dy, ddy)
    assert np.abs(yy).max() < 0.2


@pytest.mark.parametrize("m", [5, 19, 59])
def test_al_dmp_refuses_fewer_samples_than_the_basis_needs(m):
    s = np.linspace(0, 1, m)
    with pytest.raises(ValueError, match=r"^sigma: .*at least 60"):
        AlDmp(30).fit(s, curve(s))


@pytest.mark.parametrize(
    "sigma, y, field",
    [
        (np.linspace(0, 2, M), curve(), "sigma"),
        (np.linspace(0.1, 1, M), curve(), "sigma"),
        (SIGMA ** 2, curve(), "sigma"),
        (np.where(SIGMA == SIGMA[3], np.nan, SIGMA), curve(), "sigma"),
        (SIGMA, curve()[:-1], "position"),
        (SIGMA, curve()[:, :2], "position"),
        (SIGMA, np.where(SIGMA[:, None] > 0.5, np.inf, curve()), "position"),
    ],
)
def test_al_dmp_refuses_bad_fit_input(sigma, y, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        AlDmp(10).fit(sigma, y)


def test_al_dmp_refuses_bad_rollout_input():
    with pytest.raises(ValueError, match="fit"):
        AlDmp(10).rollout(SIGMA)
    d = AlDmp(10).fit(SIGMA, curve())
    with pytest.raises(ValueError, match=r"^start: "):
        d.rollout(SIGMA, start=[0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"^goal: "):
        d.rollout(SIGMA, goal=[0.0, 0.0])
    with pytest.raises(ValueError, match=r"^sigma: "):
        d.rollout(np.array([0.0, 0.3, 1.0]))


def test_al_dmp_state_round_trip_is_identical():
    d = AlDmp(15).fit(SIGMA, curve())
    e = AlDmp.from_state({k: np.asarray(v) for k, v in d.state_dict().items()}, DmpGains())
    for a, b in zip(d.rollout(SIGMA, goal=[0.2, 0.1, 0.0]), e.rollout(SIGMA, goal=[0.2, 0.1, 0.0])):
        np.testing.assert_array_equal(a, b)


def test_dmp_gains_are_validated():
    with pytest.raises(ValueError, match=r"^alpha_z: "):
        DmpGains(alpha_z=0.0)
    with pytest.raises(ValueError, match=r"^beta_z: "):
        DmpGains(beta_z=np.nan)
    with pytest.raises(ValueError, match=r"^alpha_x: "):
        DmpGains(alpha_x=-1.0)


def test_smoothstep_blend_has_zero_slope_and_curvature_at_both_ends():
    b, db, ddb = smoothstep5(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(b, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(db[[0, 2]], 0.0)
    np.testing.assert_allclose(ddb[[0, 2]], 0.0)


# ================================================================ Geo-DMP ============================================

def test_geo_dmp_reproduces_an_analytic_orientation_path_and_improves_with_more_basis_functions():
    q = orientation_curve()
    errs = []
    for n in (6, 12, 24):
        qq, eta, deta, _ = GeoDmp(n).fit(SIGMA, q).rollout(SIGMA)
        assert all_finite(qq, eta, deta)
        np.testing.assert_allclose(np.linalg.norm(qq, axis=1), 1.0, atol=1e-12)
        errs.append(deg(quat.distance(qq, q)))
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 0.1


def test_geo_dmp_reproduces_the_chamfer_orientation_and_improves_with_more_basis_functions(chamfer_samples):
    s = chamfer_samples
    errs = [deg(quat.distance(GeoDmp(n).fit(s.sigma, s.quaternion).rollout(s.sigma)[0], s.quaternion))
            for n in (15, 30, 60)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[1] < 1.5 and errs[2] < 0.6


def test_geo_dmp_eta_is_the_rate_of_its_quaternion_path():
    q = orientation_curve()
    qq, eta, _, _ = GeoDmp(12).fit(SIGMA, q).rollout(SIGMA, converge=0.0)
    du = SIGMA[1] - SIGMA[0]
    step = quat.to_rotation_vector(quat.multiply(qq[1:], quat.conjugate(qq[:-1])))
    np.testing.assert_allclose(step / du, eta[1:], atol=1e-6)


def test_geo_dmp_starts_at_the_start_and_ends_exactly_at_the_goal():
    q = orientation_curve()
    d = GeoDmp(12).fit(SIGMA, q)
    qq, *_ = d.rollout(SIGMA)
    assert_same_rotation(qq[0], q[0], atol=1e-12)
    assert_same_rotation(qq[-1], q[-1], atol=1e-9)


def test_geo_dmp_generalizes_to_a_new_start_and_goal():
    q = orientation_curve()
    d = GeoDmp(15).fit(SIGMA, q)
    start = quat.from_rotation_vector([0.2, -0.4, 0.1])
    goal = quat.multiply(quat.from_rotation_vector([0.1, 0.5, 1.5]), start)
    qq, eta, deta, _ = d.rollout(SIGMA, start, goal)
    assert all_finite(qq, eta, deta)
    assert_same_rotation(qq[0], start, atol=1e-12)
    assert_same_rotation(qq[-1], goal, atol=1e-9)
    # a smooth motion: no step larger than a few times the mean step
    steps = quat.distance(qq[1:], qq[:-1])
    assert steps.max() < 5.0 * steps.mean()


def test_geo_dmp_accepts_sign_flipped_demonstrations_and_goals():
    q = orientation_curve()
    flipped = q * np.where(np.arange(M) % 5 == 0, -1.0, 1.0)[:, None]
    a, *_ = GeoDmp(12).fit(SIGMA, q).rollout(SIGMA)
    d = GeoDmp(12).fit(SIGMA, flipped)
    b, *_ = d.rollout(SIGMA)
    assert_same_rotation(a, b, atol=1e-12)
    c, *_ = d.rollout(SIGMA, -q[0], -q[-1])
    assert_same_rotation(a, c, atol=1e-12)


def test_geo_dmp_orientation_loop_reproduces_the_loop_not_a_point():
    q = orientation_loop()
    assert quat.distance(q[0], q[-1]) < 1e-12
    d = GeoDmp(30).fit(SIGMA, q)
    qq, *_ = d.rollout(SIGMA)
    assert deg(quat.distance(qq, q)) < 0.5
    excursion = deg(quat.distance(qq, q[0]))
    assert excursion == pytest.approx(deg(quat.distance(q, q[0])), rel=0.02)
    assert excursion > 30.0
    assert_same_rotation(qq[-1], q[0], atol=1e-9)


def test_geo_dmp_remaining_half_turn_goes_the_demonstrated_way_round():
    # start and goal differ by exactly 180 deg about z: the shortest-path log is ambiguous there
    for sense in (+1.0, -1.0):
        q = rotation_about([0, 0, 1], sense * np.pi * smoothstep5(SIGMA)[0])
        assert quat.distance(q[0], q[-1]) == pytest.approx(np.pi, abs=1e-12)
        d = GeoDmp(20).fit(SIGMA, q)
        qq, eta, deta, _ = d.rollout(SIGMA)
        assert all_finite(qq, eta, deta)
        assert deg(quat.distance(qq, q)) < 0.5
        assert_same_rotation(qq[-1], q[-1], atol=1e-9)
        assert np.sign(eta[M // 2, 2]) == sense


def test_geo_dmp_goal_past_the_half_turn_keeps_turning_the_same_way():
    q = rotation_about([0, 0, 1], np.deg2rad(170.0) * smoothstep5(SIGMA)[0])
    d = GeoDmp(20).fit(SIGMA, q)
    goal = quat.from_rotation_vector([0.0, 0.0, np.deg2rad(190.0)])  # == -170 deg the short way
    qq, eta, _, _ = d.rollout(SIGMA, goal=goal)
    assert_same_rotation(qq[-1], goal, atol=1e-9)
    assert np.all(eta[:, 2] > -0.01 * eta[:, 2].max())  # never turns back (beyond the fit's ripple)
    total = quat.distance(qq[1:], qq[:-1]).sum()
    assert np.rad2deg(total) == pytest.approx(190.0, abs=0.5)


def test_geo_dmp_handles_the_chamfer_half_turn(chamfer_samples):
    s = chamfer_samples
    assert np.rad2deg(quat.distance(s.quaternion[0], s.quaternion[-1])) == pytest.approx(180.0, abs=0.5)
    d = GeoDmp(30).fit(s.sigma, s.quaternion)
    qq, eta, deta, _ = d.rollout(s.sigma)
    assert all_finite(qq, eta, deta)
    assert deg(quat.distance(qq, s.quaternion)) < 1.5
    assert_same_rotation(qq[-1], s.quaternion[-1], atol=1e-9)


def test_geo_dmp_error_at_1khz_is_no_worse_than_at_100hz(chamfer_100, chamfer_1k, clean_chamfer):
    # The paper's weakness (double differentiation in g oscillates at high sampling rates) must not be inherited:
    # the same demonstration recorded at 1 kHz gives the same accuracy as at 100 Hz, measured against the
    # noiseless chamfer at the same tool position.
    ref = PathReference(clean_chamfer.position, clean_chamfer.quaternion)
    err = {}
    for rate, demo in ((100, chamfer_100), (1000, chamfer_1k)):
        s = resample_by_length(smooth(demo, 0.05), 2000)
        qq, *_ = GeoDmp(30).fit(s.sigma, s.quaternion).rollout(s.sigma)
        err[rate] = deg(orientation_error_at_position(ref, s.position, qq)[0])
    assert err[1000] <= 1.1 * err[100], err
    assert err[100] < 2.0 and err[1000] < 2.0, err


def test_geo_dmp_error_does_not_depend_on_the_sampling_rate_over_noise_realizations(clean_chamfer):
    # One noise realization moves the maximum error by +-15 % either way (0.05 deg of sensor noise near the slow
    # start is enough).  Over several, the 1 kHz recording is no worse than the 100 Hz one (it is usually a little
    # better: ten times the samples under the same 50 ms smoothing kernel average more noise away), and the two
    # stay close: a rate-dependent defect like the paper's (double differentiation of raw samples) would make
    # 1 kHz several times worse.
    ref = PathReference(clean_chamfer.position, clean_chamfer.quaternion)
    err = {100: [], 1000: []}
    for seed in (1, 2, 3, 4):
        for rate in err:
            s = resample_by_length(smooth(synthetic.chamfer_demonstration(rate, seed=seed), 0.05), 2000)
            qq, *_ = GeoDmp(30).fit(s.sigma, s.quaternion).rollout(s.sigma)
            err[rate].append(deg(orientation_error_at_position(ref, s.position, qq)[0]))
    assert np.mean(err[1000]) <= 1.1 * np.mean(err[100]), err
    assert np.mean(err[1000]) >= 0.75 * np.mean(err[100]), err


@pytest.mark.parametrize("m", [5, 59])
def test_geo_dmp_refuses_fewer_samples_than_the_basis_needs(m):
    s = np.linspace(0, 1, m)
    with pytest.raises(ValueError, match=r"^sigma: "):
        GeoDmp(30).fit(s, orientation_curve(s))


def test_geo_dmp_refuses_bad_input():
    q = orientation_curve()
    with pytest.raises(ValueError, match=r"^quaternion: "):
        GeoDmp(10).fit(SIGMA, q[:-1])
    bad = q.copy()
    bad[10, 0] = np.nan
    with pytest.raises(ValueError, match=r"^quaternion: .*finite"):
        GeoDmp(10).fit(SIGMA, bad)
    with pytest.raises(ValueError, match=r"^quaternion: .*unit"):
        GeoDmp(10).fit(SIGMA, q * 0.5)
    with pytest.raises(ValueError, match="fit"):
        GeoDmp(10).rollout(SIGMA)
    d = GeoDmp(10).fit(SIGMA, q)
    with pytest.raises(ValueError, match=r"^goal: "):
        d.rollout(SIGMA, goal=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"^start: "):
        d.rollout(SIGMA, start=[2.0, 0.0, 0.0, 0.0])


def test_geo_dmp_state_round_trip_is_identical():
    d = GeoDmp(12).fit(SIGMA, orientation_curve())
    e = GeoDmp.from_state({k: np.asarray(v) for k, v in d.state_dict().items()}, DmpGains())
    goal = quat.from_rotation_vector([0.0, 0.3, 2.0])
    for a, b in zip(d.rollout(SIGMA, goal=goal), e.rollout(SIGMA, goal=goal)):
        np.testing.assert_array_equal(a, b)


# ================================================================ force RBF ==========================================

def test_force_rbf_fits_a_profile_and_improves_with_more_basis_functions():
    f = 10.0 + 5.0 * np.tanh(10 * (SIGMA - 0.3)) - 3.0 * np.exp(-((SIGMA - 0.7) / 0.05) ** 2)
    errs = [np.abs(ForceRbf(n).fit(SIGMA, f)(SIGMA) - f).max() for n in (8, 16, 32)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[-1] < 0.1


def test_force_rbf_reproduces_a_constant_and_the_chamfer_force(chamfer_samples):
    np.testing.assert_allclose(ForceRbf(10).fit(SIGMA, np.full(M, 12.5))(SIGMA), 12.5, atol=1e-5)
    s = chamfer_samples
    f = ForceRbf(30).fit(s.sigma, s.force)
    assert np.abs(f(s.sigma) - s.force).max() < 1.0
    # the force on the curve (15 N) is higher than on the legs (10 N)
    assert f(np.array([0.5]))[0] == pytest.approx(15.0, abs=0.5)
    assert f(np.array([0.05]))[0] == pytest.approx(10.0, abs=0.5)


def test_force_rbf_clips_the_phase():
    r = ForceRbf(10).fit(SIGMA, 5.0 + SIGMA)
    np.testing.assert_allclose(r(np.array([-1.0, 2.0])), r(np.array([0.0, 1.0])))


def test_force_rbf_refuses_bad_input():
    with pytest.raises(ValueError, match=r"^force: "):
        ForceRbf(10).fit(SIGMA, np.ones(M - 1))
    with pytest.raises(ValueError, match=r"^force: "):
        ForceRbf(10).fit(SIGMA, np.where(SIGMA > 0.5, np.nan, 1.0))
    with pytest.raises(ValueError, match=r"^sigma: "):
        ForceRbf(30).fit(np.linspace(0, 1, 20), np.ones(20))
    with pytest.raises(ValueError, match="fit"):
        ForceRbf(10)(SIGMA)
    f = ForceRbf.from_state(ForceRbf(10).fit(SIGMA, SIGMA).state_dict())
    np.testing.assert_allclose(f(SIGMA), ForceRbf(10).fit(SIGMA, SIGMA)(SIGMA))


# ================================================================ time-based baselines ================================

BASELINES = [QuatDmp, RiemannianDmp]


def timed_demo(duration=2.0, n=401):
    t = np.linspace(0.0, duration, n)
    return t, orientation_curve(smoothstep5(t / duration)[0])


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_reproduces_the_demo_at_its_duration(cls):
    t, q = timed_demo()
    b = cls(30).fit(t, q)
    tt, qq = b.generate(2.0, t[1] - t[0])
    np.testing.assert_allclose(tt, t, atol=1e-12)
    assert all_finite(qq)
    assert deg(quat.distance(qq, q)) < 0.5
    assert_same_rotation(qq[0], q[0], atol=1e-12)
    assert deg(quat.distance(qq[-1], q[-1])) < 0.5


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_at_another_duration_follows_the_same_path(cls):
    t, q = timed_demo()
    b = cls(25).fit(t, q)
    _, q1 = b.generate(2.0, 0.005)
    t2, q2 = b.generate(6.0, 0.015)  # 3x slower, same number of steps: the same orientations
    assert len(q2) == len(q1)
    assert_same_rotation(q1, q2, atol=1e-12)
    t3, q3 = b.generate(5.0, 0.001)  # another grid: the same path, up to the integration step
    k = np.round(np.linspace(0, len(q3) - 1, len(q1))).astype(int)
    assert deg(quat.distance(q3[k], q1)) < 0.5


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_generalizes_to_a_new_goal(cls):
    t, q = timed_demo()
    b = cls(25).fit(t, q)
    goal = quat.multiply(quat.from_rotation_vector([0.0, 0.0, 0.3]), q[-1])
    _, qq = b.generate(2.0, 0.005, goal=goal)
    assert all_finite(qq)
    assert_same_rotation(qq[0], q[0], atol=1e-12)
    assert deg(quat.distance(qq[-1], goal)) < 1.0


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_handles_a_remaining_half_turn(cls):
    t = np.linspace(0.0, 3.0, 601)
    q = rotation_about([0, 0, 1], np.pi * smoothstep5(t / 3.0)[0])
    _, qq = cls(20).fit(t, q).generate(3.0, 0.005)
    assert all_finite(qq)
    assert deg(quat.distance(qq, q)) < 1.0


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_fit_accepts_non_uniform_times(cls):
    u = np.linspace(0.0, 1.0, 401) ** 1.3
    t = 2.0 * u
    q = orientation_curve(smoothstep5(u)[0])
    _, qq = cls(30).fit(t, q).generate(2.0, 0.005)
    ref = orientation_curve(smoothstep5(np.linspace(0, 1, len(qq)) ** 1.0)[0])
    assert deg(quat.distance(qq, ref)) < 1.0


@pytest.mark.parametrize("cls", BASELINES)
def test_baseline_refuses_bad_input(cls):
    t, q = timed_demo()
    with pytest.raises(ValueError, match=r"^t: .*at least"):
        cls(30).fit(t[:50], q[:50])
    with pytest.raises(ValueError, match=r"^t: .*increasing"):
        cls(10).fit(np.r_[t[:10], t[9], t[11:]], q)
    with pytest.raises(ValueError, match=r"^t: .*finite"):
        cls(10).fit(np.where(t > 1.0, np.nan, t), q)
    with pytest.raises(ValueError, match=r"^(q|quaternion): "):
        cls(10).fit(t, q[:-1])
    with pytest.raises(ValueError, match=r"^(q|quaternion): "):
        cls(10).fit(t, np.where(t[:, None] > 1.0, np.inf, q))
    with pytest.raises(ValueError, match="fit"):
        cls(10).generate(1.0, 0.01)
    b = cls(10).fit(t, q)
    for duration, dt, field in ((0.0, 0.01, "duration"), (-1.0, 0.01, "duration"), (np.nan, 0.01, "duration"),
                                (1.0, 0.0, "dt"), (1.0, 2.0, "dt"), (1.0, np.inf, "dt")):
        with pytest.raises(ValueError, match=rf"^{field}: "):
            b.generate(duration, dt)
    with pytest.raises(ValueError, match=r"^goal: "):
        b.generate(1.0, 0.01, goal=[np.nan, 0, 0, 1])
    with pytest.raises(ValueError, match=r"^start: "):
        b.generate(1.0, 0.01, start=[0.0, 0.0, 0.0, 0.0])


def test_quat_dmp_agrees_with_movement_primitives_cartesian_dmp():
    # The open-source reference implementation of Ude et al. 2014 on the same demonstration, at dt = 1 ms.
    mp = pytest.importorskip("movement_primitives.dmp")
    t = np.linspace(0.0, 1.0, 1001)
    q = orientation_curve(smoothstep5(t)[0])
    y = np.column_stack([np.zeros((len(t), 3)), q])
    ref = mp.CartesianDMP(execution_time=1.0, dt=0.001, n_weights_per_dim=30)
    ref.imitate(t, y)
    _, yr = ref.open_loop()
    _, ours = QuatDmp(30).fit(t, q).generate(1.0, 0.001)
    n = min(len(yr), len(ours))
    e_ref = deg(quat.distance(yr[:n, 3:], q[:n]))
    e_ours = deg(quat.distance(ours[:n], q[:n]))
    assert e_ours < 1.0 and e_ref < 3.0
    assert deg(quat.distance(yr[:n, 3:], ours[:n])) < 3.0
