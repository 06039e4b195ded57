"""The primitives integrated online in the phase (numpy core): agreement with the offline rollout, goal changes
that converge without a jump, the task-frame blend and its refusals, the phase's end and its accepted lag, and the
failure checks of a run.  (The Drake systems over these are tested in tests/test_online_systems.py.)"""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake.outcome import run_failures
from geodmp_drake.primitives.dmp import euclidean_rollout, euclidean_step
from geodmp_drake.primitives.online import OnlineAlDmp, OnlineForce, OnlineGeoDmp, natural_time_constant
from geodmp_drake.skill import GrindingSkill
from geodmp_drake.synthetic import chamfer_demonstration
from geodmp_drake.task_frame import TaskFrame
from geodmp_drake.timing import PhaseIntegrator, rate_profile, times_from_rates


@pytest.fixture(scope="module")
def skill():
    # the integrator's identity with the offline rollout, without the phase map (geodmp_drake.phase_sync), which
    # the diagram tests run
    return GrindingSkill(30, synchronize=False).fit(chamfer_demonstration(100))


@pytest.fixture(scope="module")
def online(skill):
    s = skill.samples.sigma
    c = skill.config.converge
    return OnlineAlDmp(skill.position, s, c), OnlineGeoDmp(skill.orientation, s, c), OnlineForce(skill.force, s)


def _increments(seed=0, mean=1.6e-4, n=8000):
    """A phase that advances by uneven increments (stops included), as phase stopping makes it."""
    rng = np.random.default_rng(seed)
    inc = rng.uniform(0.0, 2.0 * mean, n) * (rng.uniform(size=n) > 0.1)
    sig = np.minimum(np.concatenate([[0.0], np.cumsum(inc)]), 1.0)
    return np.concatenate([sig[sig < 1.0], [1.0]])


def _drive(core, sigmas, state=None, change=None):
    """Sample ``core`` along ``sigmas`` (advancing its state); ``change = (sigma_c, goal)`` sets a goal once."""
    x = core.initial_state() if state is None else state
    out = []
    for s in sigmas:
        if change is not None and s >= change[0]:
            x = core.set_goal(x, change[1], s)
            change = None
        out.append(core.sample(x, s))
        x = core.advance(x, s)
    return out, x


def test_the_online_step_is_the_rollouts_step():
    rng = np.random.default_rng(3)
    y0, z0, g = rng.normal(size=(3, 3))
    f = rng.normal(size=(50, 3))
    ys, zs, acc = euclidean_rollout(y0, z0, g, f, 0.02, skill_gains := GrindingSkill().config.gains)
    y, z = y0.tolist(), z0.tolist()
    for k in range(50):
        assert ys[k].tolist() == y and zs[k].tolist() == z
        y, z, a = euclidean_step(y, z, g.tolist(), f[k].tolist(), 0.02, skill_gains.alpha_z, skill_gains.beta_z)
        assert acc[k].tolist() == a


def test_online_integration_on_uneven_increments_is_the_default_rollout(skill, online):
    """Fixed steps in the phase: however the phase got there, the online primitives give the default rollout."""
    al, geo, frc = online
    ro = skill.rollout()
    sig = _increments(mean=4e-4, n=3000)
    pos, _ = _drive(al, sig)
    rot, _ = _drive(geo, sig)
    for s, p, r in zip(sig[::7], pos[::7], rot[::7]):
        ref = ro.at(s)
        np.testing.assert_allclose(p["position"], ref["position"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(p["dposition"], ref["dposition"], rtol=0, atol=1e-9)
        assert quat.distance(r["quaternion"], ref["quaternion"]) < 1e-12
        np.testing.assert_allclose(r["eta"], ref["eta"], rtol=0, atol=1e-9)
    x = frc.initial_state(1.0)
    for s in sig[::50]:
        assert frc.force(x, s, 0.0) == pytest.approx(float(ro.at(s)["force"]), abs=1e-12)


def test_the_state_never_goes_back_and_a_stopped_phase_stays_put(online):
    al, _, _ = online
    x = al.advance(al.initial_state(), 0.3)
    assert al.advance(x, 0.1)[0] == x[0]
    np.testing.assert_array_equal(al.sample(x, 0.3)["position"], al.sample(al.advance(x, 0.3), 0.3)["position"])


@pytest.mark.parametrize("at", [0.5, 0.95], ids=["mid-path", "in-the-blend"])
def test_a_new_goal_converges_without_a_jump(skill, online, at):
    al, geo, _ = online
    sig = _increments(1, mean=4e-4, n=3000)
    goal = skill.position.goal + np.array([0.003, 0.0, 0.0])
    q_goal = quat.multiply(quat.from_rotation_vector(np.array([0.0, 0.0, np.deg2rad(2.0)])), skill.orientation.goal)
    # At the change itself the command does not move (measured 9e-8 m, 8e-7 rad: the next node's new curvature).
    for core, new, dist in ((al, goal, lambda a, b: np.linalg.norm(a["position"] - b["position"])),
                            (geo, q_goal, lambda a, b: quat.distance(a["quaternion"], b["quaternion"]))):
        x = core.advance(core.initial_state(), at)
        assert dist(core.sample(x, at), core.sample(core.set_goal(x, new, at), at)) < 1e-6
    # ... and it ends exactly on the new goal, moving no faster than it did before (per phase increment).
    pos = np.array([s["position"] for s in _drive(al, sig, change=(at, goal))[0]])
    old = np.array([s["position"] for s in _drive(al, sig)[0]])
    np.testing.assert_allclose(pos[-1], goal, atol=1e-12)
    step, step_old = (np.linalg.norm(np.diff(v, axis=0), axis=1) for v in (pos, old))
    assert step.max() <= 1.05 * step_old.max()
    rot = np.array([s["quaternion"] for s in _drive(geo, sig, change=(at, q_goal))[0]])
    assert quat.distance(rot[-1], q_goal) < 1e-12


def test_the_goal_time_constant_is_the_attractors(skill, online):
    """Before the blend window, the answer to a goal step follows the critically damped attractor: after one
    time constant in the phase it has covered 1 - 2/e of the step (the forcing term and the blend aside)."""
    al, _, _ = online
    tau = natural_time_constant(skill.config.alpha_z, skill.config.beta_z)
    assert tau == pytest.approx(0.08)
    sig = np.linspace(0.0, 0.4, 2001)
    shift = np.array([0.0, 0.0, 0.003])  # z: an unscaled axis of the chamfer
    base, _ = _drive(al, sig)
    moved, _ = _drive(al, sig, change=(0.2, skill.position.goal + shift))
    k = np.searchsorted(sig, 0.2 + tau)
    done = (moved[k]["position"] - base[k]["position"])[2] / shift[2]
    assert done == pytest.approx(1.0 - 2.0 / np.e, abs=0.02)


def test_a_goal_after_the_end_is_refused(skill, online):
    al, geo, _ = online
    x = al.advance(al.initial_state(), 1.0)
    with pytest.raises(ValueError, match="ended"):
        al.set_goal(x, skill.position.goal, 1.0)
    with pytest.raises(ValueError, match="unit quaternion"):
        geo.set_goal(geo.initial_state(), [1.0, 0.1, 0.0, 0.0], 0.5)
    with pytest.raises(ValueError, match="finite"):
        al.set_goal(al.initial_state(), [np.nan, 0.0, 0.0], 0.5)


def test_a_new_force_scale_blends_in(online):
    _, _, frc = online
    x = frc.set_scale(frc.initial_state(1.0), 2.0, 3.0)
    f = [frc.force(x, 0.4, t) / frc.force(frc.initial_state(1.0), 0.4, 0.0) for t in (3.0, 3.25, 3.5, 4.0)]
    assert f[0] == pytest.approx(1.0) and f[1] == pytest.approx(1.5) and f[2] == f[3] == pytest.approx(2.0)


# ------------------------------------------------------------------------------------------- task frame -------

def test_the_task_frame_moves_the_path_rigidly_and_blends_in():
    tf = TaskFrame([0.5, 0.0, -0.1], blend_time=0.5)
    q = quat.from_rotation_vector(np.array([0.0, 0.0, np.deg2rad(1.0)]))
    x, err = tf.accept(tf.initial_state(), 3.0, np.r_[0.502, 0.0, -0.1, q])
    assert err is None
    p = np.array([0.45, -0.06, -0.1])
    positions = [tf.at(x, t).position(p, np.zeros(3), np.zeros(3))[0] for t in np.arange(2.9, 3.7, 0.004)]
    # continuous, settles on the rigid move about the modelled origin
    assert np.max(np.linalg.norm(np.diff(positions, axis=0), axis=1)) < 1e-4
    R = quat.to_matrix(q)
    np.testing.assert_allclose(positions[-1], np.array([0.502, 0, -0.1]) + R @ (p - [0.5, 0, -0.1]), atol=1e-15)
    # the velocity it reports is the blend's own: finite differences of the position
    t = 3.2
    v = tf.at(x, t).position(p, np.zeros(3), np.zeros(3))[1]
    fd = (tf.at(x, t + 1e-6).position(p, np.zeros(3), np.zeros(3))[0]
          - tf.at(x, t - 1e-6).position(p, np.zeros(3), np.zeros(3))[0]) / 2e-6
    np.testing.assert_allclose(v, fd, atol=1e-7)


@pytest.mark.parametrize("bad, fragment", [
    (np.r_[np.nan, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0], "finite"),
    (np.r_[0.5, 0.0, -0.1, 1.0, 0.01, 0.0, 0.0], "unit quaternion"),
    (np.r_[0.53, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0], "jump of 29.00 mm"),
    (np.r_[0.5, 0.0, -0.1, quat.from_rotation_vector(np.array([0.0, 0.0, 0.2]))], "11.459 deg"),
])
def test_a_bad_task_frame_is_refused_and_the_correction_kept(bad, fragment):
    tf = TaskFrame([0.5, 0.0, -0.1], blend_time=0.5, max_shift=0.01, max_rotation=0.05)
    x0, _ = tf.accept(tf.initial_state(), 1.0, np.r_[0.501, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0])
    x, err = tf.accept(x0, 2.0, bad)
    assert fragment in err
    np.testing.assert_array_equal(x, x0)
    assert np.all(np.isfinite(tf.at(x, 2.0).d))


# --------------------------------------------------------------------------------------------- the phase -------

def _integrator(skill, stop=0.0004, **kw):
    ro = skill.rollout()
    prof = rate_profile(ro.sigma, ro.translation_rate, ro.rotation_rate, 0.02, 1.0, 0.1, skill.samples.length,
                        start_at_rest=False)
    return PhaseIntegrator(ro.sigma, prof, 0.1 / skill.samples.length, stop, **kw), ro


def _run_phase(integ, seconds, error, dt=4e-3):
    """(times, sigma, accepted lag) for a tracking error given as a function of (t, sigma)."""
    s = r = lag = slowed = 0.0
    out = []
    for k in range(int(round(seconds / dt))):
        e = error(k * dt, s)
        s, r, _ = integ.step(s, r, e, dt, lag)
        lag, slowed = integ.accept_lag(lag, slowed, e, dt)
        out.append((k * dt + dt, s, lag))
    return np.array(out)


def test_the_phase_ends_when_the_offline_timing_says(skill):
    """The rate profile interpolated in sigma_dot^2: the phase reaches sigma = 1 at the planned time instead of
    creeping towards it exponentially on the last grid step."""
    integ, ro = _integrator(skill)
    rate = rate_profile(ro.sigma, ro.translation_rate, ro.rotation_rate, 0.02, 1.0, 0.1, skill.samples.length)
    planned = times_from_rates(ro.sigma, rate)[-1]
    run = _run_phase(integ, planned + 1.0, lambda t, s: 0.0)
    ended = run[np.flatnonzero(run[:, 1] >= 1.0)[0], 0]
    assert abs(ended - planned) < 0.1  # measured: within 0.02 s


def test_a_short_hold_is_waited_for_and_a_lasting_lag_is_accepted(skill):
    integ, _ = _integrator(skill, patience=1.0)
    # held for 0.5 s (a push): the phase stops and accepts nothing
    held = _run_phase(integ, 4.0, lambda t, s: 0.0006 if 2.0 <= t < 2.5 else 0.0)
    during = (held[:, 0] > 2.1) & (held[:, 0] < 2.5)
    assert np.ptp(held[during, 1]) < 1e-9 and held[:, 2].max() == 0.0
    # a lag of 0.5 mm for good (a misplaced part): after the patience the phase accepts it and goes on
    lasting = _run_phase(integ, 8.0, lambda t, s: 0.0005 if t >= 2.0 else 0.0)
    stopped = (lasting[:, 0] > 2.1) & (lasting[:, 0] < 3.0)
    assert np.ptp(lasting[stopped, 1]) < 1e-9
    assert lasting[-1, 2] > 0.0 and lasting[-1, 1] - lasting[lasting[:, 0] >= 5.0][0, 1] > 0.05
    # blocked beyond max_accepted_lag: still stopped (and the run will say where)
    blocked = _run_phase(integ, 8.0, lambda t, s: 0.01 if t >= 2.0 else 0.0)
    assert blocked[-1, 2] == pytest.approx(integ.max_accepted_lag)
    assert np.ptp(blocked[blocked[:, 0] > 2.1, 1]) < 1e-9
    # a time-driven phase or infinite patience accepts nothing
    never = _integrator(skill, patience=np.inf)[0]
    assert _run_phase(never, 5.0, lambda t, s: 0.0005 if t >= 1.0 else 0.0)[:, 2].max() == 0.0


# ------------------------------------------------------------------------------------------ run failures -------

GOOD = {"path_completed": True, "phase_reached": 1.0, "simulated_s": 20.6, "contact_fraction": 1.0,
        "contact_gap_max_s": 0.0, "effort_saturated_fraction": 0.0, "effort_saturated_max_s": 0.0,
        "tangential_error_max_mm": 0.5, "orientation_tracking_max_deg": 0.1}


@pytest.mark.parametrize("change, fragment", [
    ({}, None),
    ({"path_completed": False, "phase_reached": 0.443, "stalled_since_s": 10.4, "stalled_at_sigma": 0.427,
      "stalled_at_position_m": [0.55, 0.02, -0.1]}, "path not completed: the phase reached 44.3 %"),
    ({"path_completed": False, "fixed_duration": True}, None),
    ({"contact_fraction": 0.6}, "contact lost"),
    ({"contact_gap_max_s": 0.9}, "contact lost"),
    ({"effort_saturated_fraction": 0.2}, "effort limits saturated"),
    ({"tangential_error_max_mm": 121.0}, "tracking lost"),
    ({"orientation_tracking_max_deg": 180.0}, "tracking lost"),
])
def test_run_failures_name_what_went_wrong(change, fragment):
    failures = run_failures({**GOOD, **change})
    if fragment is None:
        assert failures == []
    else:
        assert len(failures) == 1 and fragment in failures[0]
    if "stalled_at_sigma" in change:
        assert "stalled at sigma = 0.427 from t = 10.40 s" in failures[0]
