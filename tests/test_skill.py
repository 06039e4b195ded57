"""GrindingSkill end to end (fit, execute at a feed rate or on the demonstrator's timing, save/load) and timing.py."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake import synthetic
from geodmp_drake.demonstration import Demonstration, write_csv
from geodmp_drake.metrics import PathReference
from geodmp_drake.skill import GrindingSkill
from geodmp_drake.timing import check_rates, phase_rate_limit, time_parametrize

from conftest import all_finite, assert_same_rotation, make_demo, rest_profile, rotation_about

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
FEED = 0.02
ACC = 0.1
W_MAX = 1.0


def speeds(run):
    return np.linalg.norm(np.diff(run.position, axis=0), axis=1) / np.diff(run.t)


def angular_rates(run):
    return quat.distance(run.quaternion[1:], run.quaternion[:-1]) / np.diff(run.t)


def pose_speeds(run, length_scale=0.1):
    return np.hypot(speeds(run) * np.diff(run.t), length_scale * quat.distance(run.quaternion[1:], run.quaternion[:-1])) \
        / np.diff(run.t)


@pytest.fixture(scope="module")
def skill(chamfer_100):
    return GrindingSkill(30).fit(chamfer_100)


@pytest.fixture(scope="module")
def run(skill):
    return skill.execute(FEED, 1e-3, max_angular_rate=W_MAX, max_acceleration=ACC)


@pytest.fixture(scope="module")
def clean_chamfer():
    return synthetic.chamfer_demonstration(1000.0, position_noise=0.0, orientation_noise_deg=0.0, force_noise=0.0)


# ================================================================ timing.py ===========================================

def test_time_parametrize_pure_translation_cruises_at_the_feed_rate():
    sigma = np.linspace(0, 1, 1001)
    length = 0.2
    t = time_parametrize(sigma, np.full(1001, length), np.zeros(1001), FEED, W_MAX, ACC, length)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    v = length * np.diff(sigma) / np.diff(t)  # tool speed per interval
    assert v.max() <= FEED * (1 + 1e-12)
    assert np.median(v) == pytest.approx(FEED, rel=1e-9)
    # at rest at both ends: the first and last intervals are slow, accelerating at max_acceleration
    assert v[0] < 0.2 * FEED and v[-1] < 0.2 * FEED
    assert v[0] == pytest.approx(0.5 * np.sqrt(2 * ACC * length * 1e-3), rel=1e-9)
    # duration: cruise plus the time lost accelerating and braking (v / a)
    assert t[-1] == pytest.approx(length / FEED + FEED / ACC, rel=1e-3)


def test_time_parametrize_pure_rotation_proceeds_at_the_angular_cap():
    sigma = np.linspace(0, 1, 1001)
    angle = 2.0
    length = 0.1 * angle
    t = time_parametrize(sigma, np.zeros(1001), np.full(1001, angle), FEED, W_MAX, ACC, length)
    w = angle * np.diff(sigma) / np.diff(t)
    assert w.max() == pytest.approx(W_MAX, rel=1e-9)
    # accelerates at max_acceleration / length in sigma (0.5 / s^2) to sigma_dot = 0.5 / s: cruise in the middle half
    assert np.mean(np.abs(w - W_MAX) < 1e-9) == pytest.approx(0.5, abs=0.01)
    assert all_finite(t)


def test_time_parametrize_takes_the_slower_of_feed_and_angular_cap():
    sigma = np.linspace(0, 1, 501)
    tr = np.full(501, 0.1)  # 0.1 m of translation
    rr = np.where(sigma < 0.5, 0.0, 20.0)  # a fast rotation in the second half
    t = time_parametrize(sigma, tr, rr, FEED, W_MAX, ACC, 0.3)
    v = 0.1 * np.diff(sigma) / np.diff(t)
    w = rr[:-1] * np.diff(sigma) / np.diff(t)
    assert v.max() <= FEED * (1 + 1e-12)
    assert w.max() <= W_MAX * (1 + 1e-12)
    assert np.median(v[sigma[:-1] > 0.6]) == pytest.approx(W_MAX / 20.0 * 0.1, rel=1e-6)


@pytest.mark.parametrize(
    "feed, w, a, field",
    [
        (0.0, 1.0, 0.1, "feed_rate"), (-0.01, 1.0, 0.1, "feed_rate"), (np.nan, 1.0, 0.1, "feed_rate"),
        (np.inf, 1.0, 0.1, "feed_rate"),
        (0.02, 0.0, 0.1, "max_angular_rate"), (0.02, np.nan, 0.1, "max_angular_rate"),
        (0.02, -1.0, 0.1, "max_angular_rate"),
        (0.02, 1.0, 0.0, "max_acceleration"), (0.02, 1.0, np.inf, "max_acceleration"),
        (0.02, 1.0, -0.1, "max_acceleration"),
    ],
)
def test_bad_rates_are_refused_naming_the_field(feed, w, a, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        check_rates(feed, w, a)
    sigma = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match=rf"^{field}: "):
        time_parametrize(sigma, np.ones(11), np.ones(11), feed, w, a, 1.0)


def test_phase_rate_limit_never_divides_by_zero():
    v = phase_rate_limit(np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 2.0]), FEED, W_MAX)
    assert all_finite(v)
    assert v[1] == pytest.approx(FEED)
    assert v[2] == pytest.approx(W_MAX / 2.0)


# ================================================================ configuration and fitting ===========================

@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(n_basis=1), "n_basis"), (dict(n_basis=10.5), "n_basis"),
        (dict(n_basis=30, n_samples=100), "n_samples"),
        (dict(converge=1.0), "converge"), (dict(converge=-0.1), "converge"),
        (dict(alpha_z=0.0), "alpha_z"),
        (dict(length_scale=0.0), "length_scale"), (dict(length_scale=np.nan), "length_scale"),
        (dict(smoothing=-0.01), "smoothing"), (dict(smoothing=np.inf), "smoothing"),
    ],
)
def test_bad_configuration_is_refused_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        GrindingSkill(**kwargs)


def test_fit_refuses_what_is_not_a_demonstration_or_too_short(chamfer_100):
    with pytest.raises(ValueError, match=r"^demo: "):
        GrindingSkill(10).fit({"t": chamfer_100.t})
    short = Demonstration(chamfer_100.t[:15], chamfer_100.position[:15], chamfer_100.quaternion[:15])
    with pytest.raises(ValueError, match=r"^demo: .*at least"):
        GrindingSkill(10).fit(short)


def test_unfitted_skill_refuses_to_execute():
    s = GrindingSkill(10)
    assert not s.fitted
    with pytest.raises(ValueError, match="fit"):
        s.execute()
    with pytest.raises(ValueError, match="fit"):
        s.rollout()
    with pytest.raises(ValueError, match="fit"):
        s.save("never.npz")


def test_fit_learns_the_demonstrated_path_lengths(skill, clean_chamfer):
    geo = synthetic.ChamferGeometry()
    true_arc = 2 * (geo.leg_length - geo.path_margin) + np.pi * (geo.radius - 0.5 * geo.bevel)
    assert skill.samples.arc_length == pytest.approx(true_arc, rel=0.005)
    true_geo = float(quat.distance(clean_chamfer.quaternion[1:], clean_chamfer.quaternion[:-1]).sum())
    assert skill.samples.geodesic_length == pytest.approx(true_geo, rel=0.02)


# ================================================================ execution at a feed rate =============================

def test_execution_never_exceeds_the_feed_rate_or_the_angular_cap(run):
    assert all_finite(run.t, run.position, run.quaternion, run.force)
    np.testing.assert_allclose(np.diff(run.t), 1e-3, rtol=1e-9)
    v = speeds(run)
    assert v.max() <= FEED * 1.001
    assert np.percentile(v, 50) > 0.9 * FEED  # and it does cruise at the feed rate
    assert angular_rates(run).max() <= W_MAX * 1.001


def test_execution_starts_and_ends_at_rest(run):
    v = pose_speeds(run)
    dt = 1e-3
    # one step from rest at max_acceleration covers 0.5 a dt^2: average speed 0.5 a dt
    assert v[0] <= ACC * dt
    assert v[-1] <= ACC * dt
    assert np.all(v[:5] <= ACC * dt * np.arange(1, 6))


def test_execution_respects_the_acceleration_limit(run):
    # max_acceleration bounds sigma_ddot * length; the pose speed per unit sigma of the rollout varies by ~10 %
    # around the length, so the pose-path acceleration follows the limit to that accuracy, and has no spikes
    # (a phase rate that jumps at every grid node would give 50x the limit there).
    # Measured over 10 ms, so that the chord rate changing by ~1 % at the grid nodes (a 0.2 mm/s velocity step
    # that a 1 ms difference would call an acceleration) does not count.
    coarse = Demonstration(run.t[::10], run.position[::10], run.quaternion[::10])
    v = pose_speeds(coarse)
    acc = np.diff(v) / 1e-2
    ramp = 10  # the first and last 0.1 s accelerate from rest (20 mm/s takes 0.2 s at 0.1 m/s^2)
    assert np.abs(acc[:ramp]).max() <= 1.2 * ACC
    assert np.abs(acc[-ramp:]).max() <= 1.2 * ACC
    assert np.abs(acc).max() <= 2.5 * ACC


def test_execution_ends_exactly_at_the_goal(skill, run):
    np.testing.assert_allclose(run.position[0], skill.position.start, atol=1e-9)
    assert_same_rotation(run.quaternion[0], skill.orientation.start, atol=1e-9)
    assert np.linalg.norm(run.position[-1] - skill.position.goal) < 1e-6
    assert quat.distance(run.quaternion[-1], skill.orientation.goal) < 1e-6


@pytest.mark.parametrize("dt", [1e-3, 4e-3, 0.01, 0.037])
def test_execution_ends_at_the_goal_for_any_step(skill, dt):
    r = skill.execute(FEED, dt)
    np.testing.assert_allclose(np.diff(r.t), dt, rtol=1e-9)
    assert np.linalg.norm(r.position[-1] - skill.position.goal) < 1e-6
    assert quat.distance(r.quaternion[-1], skill.orientation.goal) < 1e-6


def test_the_learned_start_and_goal_are_the_demonstrated_ones(skill, clean_chamfer):
    # the demonstration starts and ends at rest: the skill starts and ends where the (noiseless) tool did
    assert np.linalg.norm(skill.position.start - clean_chamfer.position[0]) < 5e-5
    assert np.linalg.norm(skill.position.goal - clean_chamfer.position[-1]) < 5e-5
    assert np.rad2deg(quat.distance(skill.orientation.start, clean_chamfer.quaternion[0])) < 0.05
    assert np.rad2deg(quat.distance(skill.orientation.goal, clean_chamfer.quaternion[-1])) < 0.05


def test_execution_reproduces_the_demonstrated_path(run, clean_chamfer):
    ref = PathReference(clean_chamfer.position, clean_chamfer.quaternion)
    _, qref, dist = ref.project(run.position)
    assert dist.max() < 1.5e-3  # position error against the true chamfer, m
    assert np.rad2deg(quat.distance(run.quaternion, qref).max()) < 3.0
    assert run.force.max() == pytest.approx(15.0, abs=1.0) and run.force.min() == pytest.approx(10.0, abs=1.0)


def test_duration_follows_the_feed_rate(skill, run):
    arc = skill.samples.arc_length
    assert arc / FEED < run.duration < arc / FEED + 2 * FEED / ACC + 0.5
    slow = skill.execute(FEED / 2, 2e-3)
    assert slow.duration == pytest.approx(2 * run.duration, rel=0.05)


def test_the_path_does_not_depend_on_the_feed_rate(skill, run):
    fast = skill.execute(4 * FEED, 1e-3)
    ref = PathReference(run.position, run.quaternion)
    _, qref, dist = ref.project(fast.position)
    assert dist.max() < 1e-5
    assert np.rad2deg(quat.distance(fast.quaternion, qref).max()) < 0.05


def test_execution_to_a_new_start_and_goal(skill):
    p0 = skill.position.start + [0.01, -0.02, 0.005]
    q0 = quat.multiply(quat.from_rotation_vector([0.0, 0.1, 0.0]), skill.orientation.start)
    pg = skill.position.goal + [0.02, 0.01, -0.003]
    qg = quat.multiply(quat.from_rotation_vector([0.0, 0.0, -0.2]), skill.orientation.goal)
    r = skill.execute(FEED, 2e-3, start=(p0, q0), goal=(pg, qg))
    assert all_finite(r.position, r.quaternion, r.force)
    np.testing.assert_allclose(r.position[0], p0, atol=1e-9)
    assert_same_rotation(r.quaternion[0], q0, atol=1e-9)
    assert np.linalg.norm(r.position[-1] - pg) < 1e-6
    assert quat.distance(r.quaternion[-1], qg) < 1e-6
    assert speeds(r).max() <= FEED * 1.001
    # only a goal position, orientation goal as demonstrated
    r = skill.execute(FEED, 2e-3, goal=(pg, None))
    assert np.linalg.norm(r.position[-1] - pg) < 1e-6
    assert quat.distance(r.quaternion[-1], skill.orientation.goal) < 1e-6


# ================================================================ demonstration timing ================================

def test_demo_timing_reproduces_the_demonstrations_duration_and_pause(skill, chamfer_100):
    r = skill.execute(dt=0.01, demo_timing=True)
    assert all_finite(r.position, r.quaternion, r.force)
    assert r.duration == pytest.approx(chamfer_100.duration, abs=0.011)
    # the 1 s pause at the start of the half circle is in there: standing still for about a second mid-way
    # (the pause falls inside one step of the sigma grid, which the tool creeps along: ~0.3 mm in 1 s)
    v = speeds(r)
    still = v < 1e-3
    runs, k = [], 0
    while k < len(still):
        if still[k]:
            j = k
            while j < len(still) and still[j]:
                j += 1
            runs.append((k, j))
            k = j
        else:
            k += 1
    middle = [(a, b) for a, b in runs if 0.1 * len(v) < a < 0.9 * len(v)]
    assert middle, "no pause found in the demo-timed execution"
    longest = max(b - a for a, b in middle) * 0.01
    assert longest == pytest.approx(1.0, abs=0.2)
    # and it ends at the goal
    assert np.linalg.norm(r.position[-1] - skill.position.goal) < 1e-6


def test_demo_timing_follows_the_demonstration_in_time(skill, chamfer_100, clean_chamfer):
    r = skill.execute(dt=0.01, demo_timing=True)
    truth = np.column_stack([np.interp(r.t, clean_chamfer.t, clean_chamfer.position[:, i]) for i in range(3)])
    assert np.linalg.norm(r.position - truth, axis=1).max() < 2e-3


# ================================================================ save / load =========================================

def test_save_load_round_trip_gives_identical_executions(skill, tmp_path):
    path = tmp_path / "skill.npz"
    skill.save(path)
    back = GrindingSkill.load(path)
    assert back.config == skill.config
    a = skill.execute(FEED, 2e-3)
    b = back.execute(FEED, 2e-3)
    for name in ("t", "position", "quaternion", "force"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    goal = (skill.position.goal + [0.01, 0, 0], quat.multiply(quat.from_rotation_vector([0, 0, 0.1]),
                                                              skill.orientation.goal))
    np.testing.assert_array_equal(skill.execute(FEED, 5e-3, goal=goal).position,
                                  back.execute(FEED, 5e-3, goal=goal).position)
    np.testing.assert_array_equal(skill.execute(dt=0.01, demo_timing=True).quaternion,
                                  back.execute(dt=0.01, demo_timing=True).quaternion)


def test_save_load_keeps_a_non_default_configuration(chamfer_100, tmp_path):
    s = GrindingSkill(12, n_samples=400, length_scale=0.05, converge=0.2).fit(chamfer_100)
    s.save(tmp_path / "s.npz")
    back = GrindingSkill.load(tmp_path / "s.npz")
    assert back.config == s.config
    np.testing.assert_array_equal(back.execute(FEED, 0.01).position, s.execute(FEED, 0.01).position)


def test_loading_what_is_not_a_skill_is_refused(tmp_path, chamfer_100):
    np.savez(tmp_path / "other.npz", a=np.arange(3))
    csv = tmp_path / "demo.csv"
    write_csv(csv, chamfer_100)
    (tmp_path / "text.npz").write_text("hello")
    np.save(tmp_path / "array.npy", np.arange(3))
    cases = [tmp_path / "other.npz", csv, tmp_path / "text.npz", tmp_path / "missing.npz", tmp_path,
             tmp_path / "array.npy"]
    for path in cases:
        with pytest.raises(ValueError, match=r"^path: "):
            GrindingSkill.load(path)


def test_loading_a_truncated_or_corrupted_skill_is_refused(skill, tmp_path):
    path = tmp_path / "skill.npz"
    skill.save(path)
    with np.load(path) as data:
        full = {k: data[k] for k in data.files}
    partial = {k: v for k, v in full.items() if not k.startswith("samples.")}
    np.savez(tmp_path / "partial.npz", **partial)
    bad_config = dict(full, config=np.array('{"n_basis": 30, "colour": "red"}'))
    np.savez(tmp_path / "bad_config.npz", **bad_config)
    not_json = dict(full, config=np.array("not json"))
    np.savez(tmp_path / "not_json.npz", **not_json)
    for name in ("partial.npz", "bad_config.npz", "not_json.npz"):
        with pytest.raises(ValueError, match=r"^path: "):
            GrindingSkill.load(tmp_path / name)


# ================================================================ bad execution input =================================

@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(dt=0.0), "dt"), (dict(dt=-1e-3), "dt"), (dict(dt=np.nan), "dt"), (dict(dt=np.inf), "dt"),
        (dict(feed_rate=0.0), "feed_rate"), (dict(feed_rate=-0.02), "feed_rate"), (dict(feed_rate=np.nan), "feed_rate"),
        (dict(feed_rate=np.inf), "feed_rate"),
        (dict(max_angular_rate=0.0), "max_angular_rate"), (dict(max_acceleration=-1.0), "max_acceleration"),
        (dict(start=(np.zeros(2), None)), "start.position"),
        (dict(goal=(None, np.zeros(4))), "goal.quaternion"),
        (dict(goal=(None, [1.0, 0.0, 0.0])), "goal.quaternion"),
        (dict(goal=([np.nan, 0.0, 0.0], None)), "goal.position"),
        (dict(start=np.zeros(3)), "start"),
        (dict(goal="home"), "goal"),
    ],
)
def test_execute_refuses_bad_input_naming_the_field(skill, kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        skill.execute(**kwargs)


# ================================================================ adversarial but valid inputs ========================

N_ADV = 240


def _adversarial_demos():
    s = rest_profile(N_ADV - 40, dwell=20)
    zeros = np.zeros_like(s)
    ident = np.tile(IDENTITY, (N_ADV, 1))
    return {
        "pure translation": (np.column_stack([0.1 * s, 0.05 * s, zeros]), ident),
        "pure rotation": (np.tile([0.6, 0.0, 0.2], (N_ADV, 1)), rotation_about([0, 0, 1], 1.5 * s)),
        "half turn in place": (np.zeros((N_ADV, 3)), rotation_about([1, 1, 0], np.pi * s)),
        "10 um path": (np.column_stack([1e-5 * s, zeros, zeros]), ident),
        "1e-5 rad turn": (np.zeros((N_ADV, 3)), rotation_about([0, 1, 0], 1e-5 * s)),
        "closed circle": (np.column_stack([0.05 * np.cos(2 * np.pi * s), 0.05 * np.sin(2 * np.pi * s), zeros]),
                          ident),
        "translation then rotation": (np.column_stack([0.05 * np.clip(2 * s, 0, 1), zeros, zeros]),
                                      rotation_about([0, 0, 1], 2.0 * np.clip(2 * s - 1, 0, 1))),
    }


ADVERSARIAL = _adversarial_demos()


@pytest.fixture(scope="module", params=sorted(ADVERSARIAL))
def adversarial(request):
    p, q = ADVERSARIAL[request.param]
    demo = make_demo(p, q, duration=3.0, force=np.linspace(5.0, 8.0, N_ADV))
    return request.param, demo, GrindingSkill(8, n_samples=300).fit(demo)


@pytest.mark.parametrize("feed, dt", [(FEED, 1e-3), (1e-6, 0.5), (5.0, 1e-3)])
def test_no_nan_and_limits_hold_on_adversarial_inputs(adversarial, feed, dt):
    name, demo, sk = adversarial
    r = sk.execute(feed, dt)
    assert len(r) >= 2
    assert all_finite(r.t, r.position, r.quaternion, r.force), name
    assert speeds(r).max() <= feed * 1.001 + 1e-12, name
    assert angular_rates(r).max() <= W_MAX * 1.001, name
    assert np.linalg.norm(r.position[-1] - sk.position.goal) < 1e-6, name
    assert quat.distance(r.quaternion[-1], sk.orientation.goal) < 1e-6, name
    # the skill's goal is where the demonstration ended (it rests there)
    assert np.linalg.norm(sk.position.goal - demo.position[-1]) < 1e-6 + 1e-3 * np.ptp(demo.position, axis=0).max()
    assert quat.distance(sk.orientation.goal, demo.quaternion[-1]) < 1e-6 + 1e-3 * np.pi


def test_adversarial_demo_timing_and_rollouts_are_finite(adversarial):
    name, demo, sk = adversarial
    r = sk.execute(dt=0.01, demo_timing=True)
    assert all_finite(r.position, r.quaternion, r.force), name
    assert r.duration == pytest.approx(demo.duration, abs=0.011), name
    ro = sk.rollout()
    assert all_finite(ro.position, ro.dposition, ro.ddposition, ro.quaternion, ro.eta, ro.deta, ro.force), name


def test_pure_rotation_proceeds_at_the_angular_cap():
    s = rest_profile(200, dwell=20)
    demo = make_demo(np.tile([0.6, 0.0, 0.2], (240, 1)), rotation_about([0, 0, 1], 2.0 * s), duration=3.0)
    sk = GrindingSkill(8, n_samples=300).fit(demo)
    r = sk.execute(FEED, 1e-3, max_angular_rate=0.5)
    w = angular_rates(r)
    assert w.max() <= 0.5 * 1.001
    assert np.median(w) == pytest.approx(0.5, rel=0.02)
    # cruise at 0.5 rad/s, plus v/a lost accelerating and braking (in sigma: (0.5 / 2) / (ACC / length))
    assert r.duration == pytest.approx(2.0 / 0.5 + (0.5 / 2.0) / (ACC / sk.samples.length), rel=0.02)
    assert speeds(r).max() < 1e-9


def test_a_pure_translation_demo_keeps_its_orientation(skill):
    s = rest_profile(200, dwell=20)
    q0 = quat.from_rotation_vector([0.3, -0.2, 1.0])
    demo = make_demo(np.column_stack([0.1 * s, 0.0 * s, 0.0 * s]), np.tile(q0, (240, 1)))
    sk = GrindingSkill(8, n_samples=300).fit(demo)
    r = sk.execute(FEED, 1e-3)
    assert quat.distance(r.quaternion, q0).max() < 1e-9
    np.testing.assert_allclose(r.position[:, 1:], 0.0, atol=1e-12)


# --------------------------------------------------------------- tracking error (what phase stopping reads) -------

def _pose_near(ro, sigma, along=0.0, sideways=0.0, angle=0.0):
    """A tool pose ``along`` [m] ahead of the rollout at ``sigma`` along its tangent (negative: behind), ``sideways``
    across it, and turned by ``angle`` [rad] about the tool axis."""
    s = ro.at(sigma)
    t = s["dposition"] / np.linalg.norm(s["dposition"])
    side = np.cross(t, quat.tool_axis(s["quaternion"][None])[0])
    p = s["position"] + along * t + sideways * side / np.linalg.norm(side)
    q = quat.multiply(s["quaternion"][None], quat.exp(0.5 * angle * np.array([[0.0, 0.0, 1.0]])))[0]
    return p, q


@pytest.mark.parametrize("along, angle, expected", [
    (-3e-4, 0.0, 3e-4),                     # behind along the path: the lag
    (0.0, 2e-3, 0.1 * 2e-3),                # turned only: length_scale x angle
    (-3e-4, 4e-3, np.hypot(3e-4, 4e-4)),    # behind and turned: both
    (5e-4, 0.0, -5e-4),                     # ahead: minus the lead
    (5e-4, 2e-3, 2e-4 - 5e-4),              # ahead and turned: the lead offsets the orientation lag
])
def test_tracking_error_behind_and_ahead(skill, along, angle, expected):
    ro = skill.rollout()
    p, q = _pose_near(ro, 0.3, along=along, angle=angle)
    assert ro.tracking_error(0.3, p, q, 0.1) == pytest.approx(expected, abs=2e-6)


def test_tracking_error_ignores_sideways_offsets(skill):
    ro = skill.rollout()
    p, q = _pose_near(ro, 0.3, sideways=2e-3)
    assert abs(ro.tracking_error(0.3, p, q, 0.1)) < 2e-6


def test_tracking_error_is_continuous_from_behind_to_ahead(skill):
    """Sweeping the tool from 1 mm behind to 1 mm ahead with a fixed 0.3 mm (x l) orientation lag: no jump where
    the lead overtakes the orientation lag (a switch between two measures there made the phase rate jump)."""
    ro = skill.rollout()
    leads = np.linspace(-1e-3, 1e-3, 2001)
    values = np.array([ro.tracking_error(0.3, *_pose_near(ro, 0.3, along=a, angle=3e-3), 0.1) for a in leads])
    assert np.abs(np.diff(values)).max() < 2e-6       # 1 um steps of the sweep
    assert np.all(np.diff(values) < 0.0)              # the further ahead, the smaller
    zero = leads[np.argmin(np.abs(values))]
    assert zero == pytest.approx(3e-4, abs=5e-6)     # 0 where the lead equals l x theta
