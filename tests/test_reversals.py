"""The time term at reversals: found where a synthetic motion with known reversals turns back, absent where a motion
only slows down (the chamfer's pause), the phase unchanged bit for bit where none is found, and bad input refused."""
from __future__ import annotations

import json

import numpy as np
import pytest

from geodmp_drake.demonstration import Demonstration
from geodmp_drake.metrics import feed_deviation
from geodmp_drake.primitives.dmp import euler_targets
from geodmp_drake.resampling import resample_by_length
from geodmp_drake.reversals import Reversal, find_reversals, reversal_weight
from geodmp_drake.skill import GrindingSkill, SkillConfig
from geodmp_drake.smoothing import smooth
from geodmp_drake.synthetic import chamfer_demonstration
from geodmp_drake.synthetic_motions import wiping_demonstration
from geodmp_drake.timing import PhaseIntegrator, rate_profile


def _strokes(omega=10.0, strokes=4, rate=200.0, advance=0.02):
    """x = 0.05 sin(omega t - pi/2) over ``strokes`` half periods, y advancing at ``advance`` m/s: the velocity along
    x passes through zero at t = k pi / omega (k = 1 .. strokes - 1) -- the known reversals."""
    t = np.arange(0.0, strokes * np.pi / omega, 1.0 / rate)
    p = np.column_stack([0.05 * np.sin(omega * t - 0.5 * np.pi), advance * t, np.zeros_like(t)])
    return t, p, np.pi / omega * np.arange(1, strokes)


def _corner(turn_deg, rate=200.0):
    """Two straight legs of 5 cm meeting at a corner that turns the direction by ``turn_deg``, the speed falling to
    a near-stop at the corner (0.1 m/s, down to 1 mm/s)."""
    s = np.linspace(-1.0, 1.0, int(2 * rate) + 1)
    arc = 0.05 * np.sign(s) * s ** 2  # slow near s = 0
    a = np.deg2rad(turn_deg)
    d_out = np.array([np.cos(a), np.sin(a), 0.0])
    p = np.where(arc[:, None] < 0.0, arc[:, None] * np.array([1.0, 0.0, 0.0]), arc[:, None] * d_out)
    return np.linspace(0.0, 2.0, len(s)) + 1e-3 * (s + 1.0), p  # a gently non-uniform clock


def test_the_reversals_of_a_known_back_and_forth_motion_are_found_where_they_are():
    t, p, truth = _strokes()
    found = find_reversals(t, p)
    assert len(found) == len(truth)
    for r, tk in zip(found, truth):
        assert abs(r.at - tk) <= 1.0 / 200.0 + 1e-12
        assert r.turn_deg > 150.0
        assert r.start < r.slow_start <= r.at <= r.slow_end < r.end
    w = reversal_weight(t, found)
    assert np.all((w >= 0.0) & (w <= 1.0))
    np.testing.assert_allclose(w[np.searchsorted(t, truth)], 1.0)
    # the windows end at the strokes' speed maxima, where the weight is back to zero
    peaks = np.pi / 10.0 * (np.arange(4) + 0.5)
    assert np.all(w[np.searchsorted(t, peaks[1:-1])] < 0.05)
    assert np.max(np.abs(np.diff(w))) < 0.1  # faded in and out over many samples, no step


def test_a_slow_corner_counts_as_a_reversal_only_beyond_90_deg():
    assert find_reversals(*_corner(60.0)) == []
    assert find_reversals(*_corner(80.0)) == []
    (r,) = find_reversals(*_corner(120.0))
    assert r.turn_deg == pytest.approx(120.0, abs=2.0)
    assert len(find_reversals(*_corner(80.0), min_turn_deg=45.0)) == 1


def test_the_chamfer_has_no_reversal_and_its_phase_is_unchanged_bit_for_bit():
    for seed, rate in ((0, 100.0), (3, 1000.0)):
        sm = smooth(chamfer_demonstration(rate, seed=seed), 0.05)
        assert find_reversals(sm.t, sm.position) == []
        # the pause is a slow stretch, but the direction keeps (about 11 deg of turn across it)
        assert len(find_reversals(sm.t, sm.position, min_turn_deg=1.0)) == 1
        a, b = resample_by_length(sm, 2000), resample_by_length(sm, 2000, reversal_floor=1.0)
        assert b.reversals == ()
        for k in ("sigma", "position", "quaternion", "force", "t"):
            assert getattr(a, k).tobytes() == getattr(b, k).tobytes()
        assert a.length == b.length
    demo = chamfer_demonstration(100.0, seed=0)
    on, off = GrindingSkill(30).fit(demo), GrindingSkill(30, reversal_floor=0.0).fit(demo)
    assert on.execute().position.tobytes() == off.execute().position.tobytes()


def test_the_term_makes_the_reversals_regular_in_the_phase_and_the_phase_never_stalls():
    demo = wiping_demonstration(seed=0, position_noise=0.0, orientation_noise_deg=0.0)
    s0, s1 = resample_by_length(demo, 2000), resample_by_length(demo, 2000, reversal_floor=1.0)
    assert len(s1.reversals) == 5  # six strokes
    curv = [np.linalg.norm(euler_targets(s.position, s.sigma[1])[1], axis=1) for s in (s0, s1)]
    assert np.max(curv[1]) / np.median(curv[1]) < 0.3 * np.max(curv[0]) / np.median(curv[0])
    assert np.all(np.diff(s1.t) > 0.0)  # the phase advances with time wherever the demonstration moves
    assert s1.sigma[-1] == 1.0 and s1.length > s0.length
    # away from every reversal window the metric is the pose-path length: equal steps of it there
    t_mid = 0.5 * (s1.t[1:] + s1.t[:-1])
    outside = reversal_weight(t_mid, s1.reversals) == 0.0
    assert outside.sum() > 20
    dp = np.linalg.norm(np.diff(s1.position, axis=0), axis=1)
    assert np.all(dp[outside][5:-5] < 1.2 * s1.length / 1999)


def test_the_skill_keeps_its_reversals_when_saved_and_older_files_load_without_them(tmp_path):
    demo = wiping_demonstration(seed=2)
    sk = GrindingSkill(30).fit(demo)
    assert sk.config.reversal_floor == 1.0 and len(sk.samples.reversals) == 5
    sk.save(tmp_path / "w.npz")
    back = GrindingSkill.load(tmp_path / "w.npz")
    assert back.config.reversal_floor == 1.0 and back.samples.reversals == sk.samples.reversals
    assert back.execute(demo_timing=True).position.tobytes() == sk.execute(demo_timing=True).position.tobytes()
    # a file from before the term: no reversal_floor in its config, no reversals array
    with np.load(tmp_path / "w.npz") as data:
        arrays = {k: data[k] for k in data.files if k != "samples.reversals"}
    config = json.loads(str(arrays["config"]))
    del config["reversal_floor"]
    arrays["config"] = np.array(json.dumps(config))
    np.savez(tmp_path / "old.npz", **arrays)
    old = GrindingSkill.load(tmp_path / "old.npz")
    assert old.config.reversal_floor == 0.0 and old.samples.reversals == ()


@pytest.mark.parametrize("value", [-0.5, float("nan"), float("inf"), True, "1"])
def test_a_bad_reversal_floor_is_refused_by_name(value):
    with pytest.raises(ValueError, match="^reversal_floor: expected a finite fraction >= 0, got"):
        SkillConfig(reversal_floor=value)
    if not isinstance(value, (bool, str)):
        with pytest.raises(ValueError, match="^reversal_floor"):
            resample_by_length(chamfer_demonstration(100.0), 200, reversal_floor=value)


def test_find_reversals_refuses_bad_input_by_name():
    t, p, _ = _strokes()
    for kw, field in (({"level": 0.0}, "level"), ({"level": 1.5}, "level"), ({"min_turn_deg": 180.0}, "min_turn_deg"),
                      ({"min_turn_deg": float("nan")}, "min_turn_deg")):
        with pytest.raises(ValueError, match=f"^{field}: expected"):
            find_reversals(t, p, **kw)
    with pytest.raises(ValueError, match="^position: expected shape"):
        find_reversals(t, p[:, :2])
    with pytest.raises(ValueError, match="^t: expected strictly increasing"):
        find_reversals(t[::-1], p)
    bad = p.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="^position"):
        find_reversals(t, bad)
    with pytest.raises(ValueError, match="^reversals: expected Reversal"):
        reversal_weight(t, [(0.0, 0.1, 0.2, 0.3, 0.4, 180.0)])
    assert find_reversals(t, np.zeros_like(p)) == []  # a motion that never moves has none
    assert isinstance(find_reversals(t, p)[0], Reversal)
    assert Demonstration(t, p, np.tile([1.0, 0, 0, 0], (len(t), 1)), np.zeros(len(t))).duration > 0


def test_the_execution_bounds_the_tools_acceleration_along_the_pose_path_where_the_metric_has_a_time_term():
    sigma = np.linspace(0.0, 1.0, 401)
    tr, rr = np.full(401, 0.5), np.full(401, 0.1)
    base = rate_profile(sigma, tr, rr, 0.02, 1.0, 0.1, 0.5)
    assert rate_profile(sigma, tr, rr, 0.02, 1.0, 0.1, 0.5, pose_fraction=np.ones(401)).tobytes() == base.tobytes()
    fraction = 1.0 - 0.9 * np.exp(-0.5 * ((sigma - 0.5) / 0.05) ** 2)  # the pose hardly advances around 0.5
    rate = rate_profile(sigma, tr * fraction, rr, 0.02, 1.0, 0.1, 0.5, pose_fraction=fraction)
    u2 = (rate * 0.5 * fraction) ** 2  # squared speed along the pose path
    dl = 0.5 * (0.5 * fraction[1:] + 0.5 * fraction[:-1]) * np.diff(sigma)
    assert np.all(np.abs(np.diff(u2)) <= 2.0 * 0.1 * dl + 1e-15)
    # the tool keeps the feed through the stretch where the pose hardly moves per sigma (the phase speeds up there)
    mid = (sigma > 0.3) & (sigma < 0.7)
    np.testing.assert_allclose(rate[mid] * tr[mid] * fraction[mid], 0.02, rtol=1e-9)
    assert np.all(rate[1:-1] > 0.0)
    with pytest.raises(ValueError, match="^pose_fraction: expected"):
        rate_profile(sigma, tr, rr, 0.02, 1.0, 0.1, 0.5, pose_fraction=np.zeros(401))
    with pytest.raises(ValueError, match="^pose_fraction: expected"):
        PhaseIntegrator(sigma, base, 0.2, 4e-4, pose_fraction=np.ones(3))


def test_wiping_at_constant_feed_the_online_phase_follows_the_offline_one_and_feed_is_kept_where_the_tool_moves():
    demo = wiping_demonstration(seed=1)
    on, off = GrindingSkill(30).fit(demo), GrindingSkill(30, reversal_floor=0.0).fit(demo)
    assert on.samples.pose_fraction is not None and off.samples.pose_fraction is None
    dev = {}
    for name, sk in (("on", on), ("off", off)):
        run = sk.execute(feed_rate=0.1, dt=1e-3)
        dev[name] = feed_deviation(run.t, run.position, 0.1)[1]
    assert dev["on"] < dev["off"]  # 0.25 vs 0.35 RMS at 0.1 m/s: the reversals make both slow down
    ro = on.rollout()
    t_offline = on.phase_times(ro, 0.1, 1.0, 0.1)
    integ = on.phase_integrator(ro, 0.1, 1.0, 0.1, np.inf)
    s, v, t = 0.0, 0.0, 0.0
    while s < 1.0 and t < 2.0 * t_offline[-1]:
        s, v, _ = integ.step(s, max(v, 1e-6), 0.0, 1e-3)
        t += 1e-3
    assert s == 1.0 and abs(t - t_offline[-1]) < 0.005 * t_offline[-1]  # 11.709 s online, 11.711 s offline
