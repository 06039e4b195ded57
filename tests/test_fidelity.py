"""What the fidelity fixes do, each on a case that shows it: the integrator-consistent learning targets, the
speed-aware smoothing, the time term of the phase's metric, and the synthetic motions that exercise them."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake.metrics import PathReference
from geodmp_drake.primitives import AlDmp, GeoDmp
from geodmp_drake.primitives.dmp import euclidean_rollout, euler_targets, quaternion_euler_targets, quaternion_rollout
from geodmp_drake.primitives.dmp import DmpGains
from geodmp_drake.resampling import resample_by_length
from geodmp_drake.skill import GrindingSkill
from geodmp_drake.smoothing import smooth, smoothing_for_speed
from geodmp_drake.synthetic import chamfer_demonstration
from geodmp_drake.synthetic_motions import chamfer_repeats, wiping_demonstration


def test_the_learning_targets_are_the_integrators_exact_inverse():
    rng = np.random.default_rng(0)
    u = np.linspace(0.0, 1.0, 400)
    du = u[1] - u[0]
    y = np.column_stack([np.sin(3 * u), u ** 2, np.cos(5 * u)]) + rng.normal(0, 1e-3, (400, 3))
    z, a = euler_targets(y, du)
    g = DmpGains()
    forcing = a - g.alpha_z * (g.beta_z * (y[-1] - y) - z)
    ys, _, _ = euclidean_rollout(y[0], z[0], y[-1], forcing, du, g)
    np.testing.assert_allclose(ys, y, atol=1e-9)
    q = quat.make_continuous(quat.from_rotation_vector(y))
    eta, deta = quaternion_euler_targets(q, du)
    e = 2.0 * quat.log(quat.multiply(q[-1][None], quat.conjugate(q)))
    qs, _, _ = quaternion_rollout(q[0], eta[0], q[-1], deta - g.alpha_z * (g.beta_z * e - eta), du, g)
    assert quat.distance(qs, q).max() < 1e-8


def test_noisy_recordings_are_fitted_to_the_basis_not_to_the_integrators_mismatch():
    """With central differences the fit on the 2000-point grid stalled at about 0.2 deg RMS whatever N."""
    s = resample_by_length(smooth(chamfer_demonstration(100.0, seed=1), 0.05), 2000)
    geo = GeoDmp(120).fit(s.sigma, s.quaternion)
    q, *_ = geo.rollout(s.sigma)
    assert np.rad2deg(np.sqrt(np.mean(quat.distance(q, s.quaternion) ** 2))) < 0.05
    al = AlDmp(120).fit(s.sigma, s.position)
    y, *_ = al.rollout(s.sigma)
    assert np.linalg.norm(y - s.position, axis=1).max() < 2e-4


def test_smoothing_for_speed_keeps_slow_motions_and_shortens_it_for_fast_ones():
    slow = chamfer_demonstration(100.0)
    assert smoothing_for_speed(slow, 0.05, 0.005) == 0.05
    fast = wiping_demonstration(seed=0)
    tc = smoothing_for_speed(fast, 0.05, 0.005)
    assert 0.005 < tc < 0.015
    assert smoothing_for_speed(fast, 0.05, None) == 0.05
    assert smoothing_for_speed(fast, 0.0, 0.005) == 0.0
    with pytest.raises(ValueError, match="^max_length"):
        smoothing_for_speed(fast, 0.05, -1.0)


def test_the_default_smoothing_does_not_round_the_reversals_of_a_fast_motion():
    demo = wiping_demonstration(seed=1)
    ref = PathReference(demo.position, demo.quaternion)
    dev = {}
    for name, kw in (("speed-aware", {}), ("fixed 50 ms", {"smoothing_length": None})):
        run = GrindingSkill(50, **kw).fit(demo).execute(dt=1e-3, demo_timing=True)
        dev[name] = ref.project(run.position)[2].max()
    assert dev["speed-aware"] < 0.6 * dev["fixed 50 ms"]


def test_a_speed_floor_makes_the_reversals_less_singular_in_the_phase():
    demo = wiping_demonstration(seed=0, position_noise=0.0, orientation_noise_deg=0.0)
    s0 = resample_by_length(demo, 2000)
    s1 = resample_by_length(demo, 2000, speed_floor=0.5)
    curv = [np.linalg.norm(euler_targets(s.position, s.sigma[1])[1], axis=1) for s in (s0, s1)]
    assert np.max(curv[0]) / np.median(curv[0]) > 100.0  # a reversal in arc length: a curvature spike
    assert np.max(curv[1]) / np.median(curv[1]) < 0.5 * np.max(curv[0]) / np.median(curv[0])
    assert np.all(np.diff(s1.t) >= 0.0) and s1.sigma[-1] == 1.0
    with pytest.raises(ValueError, match="^speed_floor"):
        resample_by_length(demo, 2000, speed_floor=-0.1)


def test_wiping_has_reversals_at_the_advertised_speeds():
    demo = wiping_demonstration(seed=0)
    v = np.linalg.norm(np.diff(demo.position, axis=0), axis=1) / np.diff(demo.t)
    assert 0.55 < v.max() < 0.8
    vx = np.diff(demo.position[:, 0])
    assert np.sum(np.diff(np.sign(vx[np.abs(vx) > 1e-3])) != 0) >= 5  # six strokes, five reversals
    assert wiping_demonstration(seed=0).position.tobytes() == demo.position.tobytes()
    with pytest.raises(ValueError, match="^speed_range"):
        wiping_demonstration(speed_range=(0.5, 0.1))


def test_chamfer_repeats_differ_like_a_persons_and_keep_the_intended_motion():
    reps = chamfer_repeats(3, seed=0)
    assert len({round(d.duration, 2) for d in reps}) == 3
    clean = chamfer_demonstration(100.0, position_noise=0, orientation_noise_deg=0, force_noise=0)
    ref = PathReference(clean.position, clean.quaternion)
    for d in reps:
        dev = ref.project(d.position)[2]
        assert 1e-4 < dev.max() < 1e-3
    assert chamfer_repeats(3, seed=0)[2].position.tobytes() == reps[2].position.tobytes()


def test_a_skill_saved_before_the_overlap_was_stored_loads_with_the_old_basis(chamfer_100, tmp_path):
    skill = GrindingSkill(20).fit(chamfer_100)
    path = tmp_path / "skill.npz"
    skill.save(path)
    data = dict(np.load(path))
    assert float(data["position.overlap"]) == skill.position.forcing.basis.overlap
    old = {k: v for k, v in data.items() if not k.endswith(".overlap")}
    np.savez(tmp_path / "old.npz", **old)
    loaded = GrindingSkill.load(tmp_path / "old.npz")
    assert loaded.position.forcing.basis.overlap == 1.0 and loaded.force.basis.overlap == 1.0
    again = GrindingSkill.load(path)
    np.testing.assert_array_equal(again.execute(0.02, 0.01).position, skill.execute(0.02, 0.01).position)


@pytest.mark.parametrize("kwargs, value, fragment", [
    (dict(shape=(None, 3)), np.zeros((4, 2)), "expected shape (K, 3), got shape (4, 2)"),
    (dict(shape=(3,)), [1.0, np.nan, 0.0], "expected finite values, got nan at index (1,)"),
    (dict(size=3), [[1.0, 2.0]], "expected 3 finite numbers"),
    (dict(last=4), np.zeros((2, 3)), "expected shape (4,) or (K, 4)"),
    (dict(), "abc", "expected numbers"),
])
def test_the_one_finite_array_validator_names_the_field_and_the_problem(kwargs, value, fragment):
    from geodmp_drake.validation import finite_array

    with pytest.raises(ValueError, match="^field: ") as exc:
        finite_array(value, "field", **kwargs)
    assert fragment in str(exc.value)
    np.testing.assert_array_equal(finite_array([[1, 2, 3]], "field", shape=(None, 3)), [[1.0, 2.0, 3.0]])
