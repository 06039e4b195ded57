"""The online primitive systems in a small Drake diagram (phase + primitives + an ideal robot, no plant): the state
integrated in the diagram is the core's on the same phase, goals and workpiece poses change without a jump and
converge, and bad input on ``goal`` / ``task_frame`` is refused with a message, never a NaN."""
from __future__ import annotations

import logging

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder, LeafSystem  # noqa: E402
from pydrake.systems.primitives import LogVectorOutput, Multiplexer  # noqa: E402

from geodmp_drake import quaternion as quat  # noqa: E402
from geodmp_drake.primitives.online import OnlineAlDmp, OnlineGeoDmp  # noqa: E402
from geodmp_drake.skill import GrindingSkill  # noqa: E402
from geodmp_drake.synthetic import DEFAULT_CHAMFER_POSE, chamfer_demonstration  # noqa: E402
from geodmp_drake.systems.geodesic_phase import GeodesicPhase  # noqa: E402
from geodmp_drake.systems.goal_schedule import GoalSchedule  # noqa: E402
from geodmp_drake.systems.primitives import AlDmpSystem, ForceRbfSystem, GeoDmpSystem  # noqa: E402
from geodmp_drake.systems.workpiece_probe import WorkpieceProbe  # noqa: E402
from geodmp_drake.task_frame import TaskFrame  # noqa: E402

pytestmark = pytest.mark.drake

PERIOD = 4e-3
FEED = 0.05  # [m/s]: the whole chamfer in 9 s
MODEL = np.r_[DEFAULT_CHAMFER_POSE, 1.0, 0.0, 0.0, 0.0]


@pytest.fixture(scope="module")
def skill():
    # the integrator's identity with the offline rollout, without the phase map (geodmp_drake.phase_sync), which
    # the diagram tests run
    return GrindingSkill(30, synchronize=False).fit(chamfer_demonstration(100))


class _IdealRobot(LeafSystem):
    """Follows the commanded pose with one control period of delay (what the phase's tracking error sees)."""

    def __init__(self, start):
        super().__init__()
        self.p = self.DeclareVectorInputPort("position", 3)
        self.q = self.DeclareVectorInputPort("quaternion", 4)
        index = self.DeclareDiscreteState(np.asarray(start, dtype=float))
        self.DeclarePeriodicDiscreteUpdateEvent(PERIOD, 0.0, self._update)
        self.DeclareStateOutputPort("tcp_pose", index)

    def _update(self, context, state):
        state.get_mutable_vector(0).SetFromVector(np.r_[self.p.Eval(context), self.q.Eval(context)])


def _simulate(skill, seconds, *, goal=None, frame=None):
    """Run the small diagram; ``goal`` = (before, after, at) for a GoalSchedule, ``frame`` = (pose, at) for a
    WorkpieceProbe (measured pose, no noise).  Returns (logs dict, systems dict)."""
    ro = skill.rollout()
    b = DiagramBuilder()
    ph = b.AddNamedSystem("phase", GeodesicPhase(ro, skill.phase_integrator(ro, FEED, 1.0, 0.1, 4e-4), 0.1,
                                                 period=PERIOD))
    tf = TaskFrame(MODEL[:3], blend_time=0.5)
    al = b.AddNamedSystem("al_dmp", AlDmpSystem(skill, period=PERIOD, task_frame=tf, max_goal_jump=0.01))
    geo = b.AddNamedSystem("geo_dmp", GeoDmpSystem(skill, period=PERIOD, task_frame=tf, max_goal_turn=0.1))
    fr = b.AddNamedSystem("force_rbf", ForceRbfSystem(skill, period=PERIOD))
    robot = b.AddNamedSystem("robot", _IdealRobot(np.r_[ro.position[0], ro.quaternion[0]]))
    mux = b.AddSystem(Multiplexer([3, 4]))
    for s in (al, geo, fr):
        b.Connect(ph.GetOutputPort("phase"), s.GetInputPort("phase"))
    b.Connect(al.GetOutputPort("position"), mux.get_input_port(0))
    b.Connect(geo.GetOutputPort("quaternion"), mux.get_input_port(1))
    b.Connect(al.GetOutputPort("position"), robot.GetInputPort("position"))
    b.Connect(geo.GetOutputPort("quaternion"), robot.GetInputPort("quaternion"))
    b.Connect(robot.GetOutputPort("tcp_pose"), ph.GetInputPort("tcp_pose"))
    b.Connect(mux.get_output_port(), ph.GetInputPort("reference_pose"))
    b.Connect(al.GetOutputPort("tangent"), ph.GetInputPort("reference_tangent"))
    if goal is not None:
        src = b.AddNamedSystem("goal_change", GoalSchedule(*goal))
        for port, s in (("goal_position", al), ("goal_quaternion", geo), ("force_scale", fr)):
            b.Connect(src.GetOutputPort(port), s.GetInputPort("goal"))
    if frame is not None:
        probe = b.AddNamedSystem("probe", WorkpieceProbe(MODEL, frame[0], frame[1]))
        for s in (al, geo):
            b.Connect(probe.GetOutputPort("workpiece_pose"), s.GetInputPort("task_frame"))
    logs = {name: LogVectorOutput(port, b, PERIOD) for name, port in (
        ("phase", ph.GetOutputPort("phase")), ("position", al.GetOutputPort("position")),
        ("velocity", al.GetOutputPort("velocity")), ("quaternion", geo.GetOutputPort("quaternion")),
        ("angular_velocity", geo.GetOutputPort("angular_velocity")), ("force", fr.GetOutputPort("force")))}
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(seconds)
    ctx = sim.get_context()
    out = {name: lg.FindLog(ctx).data().T for name, lg in logs.items()}
    out["t"] = logs["phase"].FindLog(ctx).sample_times()
    return out, {"al": al, "geo": geo, "force": fr}


def _goals(skill, position_offset=(0.0, 0.0, 0.0), turn=0.0, scale=1.0, bad=None):
    p0, q0 = skill.position.goal, skill.orientation.goal
    p1 = p0 + np.asarray(position_offset)
    q1 = quat.multiply(quat.from_rotation_vector(np.array([0.0, 0.0, turn])), q0)
    after = [p1, q1, [scale]]
    if bad is not None:
        after[bad[0]] = bad[1]
    return (p0, q0, [1.0]), tuple(after)


@pytest.fixture(scope="module")
def goal_moved(skill):
    """The goal moved 3 mm along the last leg (x), turned 1 deg and the force scale to 1.2, at t = 4 s
    (sigma ~0.45)."""
    before, after = _goals(skill, (-0.003, 0.0, 0.0), np.deg2rad(1.0), 1.2)
    return _simulate(skill, 10.0, goal=(before, after, CHANGE_AT)), after


CHANGE_AT = 4.0


@pytest.fixture(scope="module")
def reference(skill):
    """The same small diagram without any goal or workpiece input, for 6 s."""
    return _simulate(skill, 6.0)[0]


def test_the_diagrams_state_is_the_core_on_the_same_phase(skill, goal_moved):
    """Integrated offline by the core on the logged phase values (goal change included), the primitives give
    the logged commands to 1e-9."""
    (logs, _), after = goal_moved
    sig, t = logs["phase"][:, 0], logs["t"]
    s = skill.samples.sigma
    al, geo = OnlineAlDmp(skill.position, s, skill.config.converge), OnlineGeoDmp(skill.orientation, s,
                                                                                   skill.config.converge)
    xa, xg = al.initial_state(), geo.initial_state()
    pos, rot = [], []
    changed = False
    for k in range(len(t)):
        if not changed and t[k] > CHANGE_AT + 1e-9:
            # taken in by the update just after CHANGE_AT, at the phase value of the next control instant
            xa, xg = al.set_goal(xa, after[0], sig[k]), geo.set_goal(xg, after[1], sig[k])
            changed = True
        pos.append(al.sample(xa, sig[k])["position"])
        rot.append(geo.sample(xg, sig[k])["quaternion"])
        xa, xg = al.advance(xa, sig[k]), geo.advance(xg, sig[k])
    assert np.abs(np.array(pos) - logs["position"]).max() < 1e-9
    assert quat.distance(np.array(rot), logs["quaternion"]).max() < 1e-9


def test_a_moved_goal_is_reached_at_rest_without_a_command_step(skill, goal_moved):
    (logs, systems), after = goal_moved
    p, t = logs["position"], logs["t"]
    assert logs["phase"][-1, 0] == 1.0
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert steps.max() <= 0.21e-3  # per control period (the feed: 50 mm/s x 4 ms = 0.2 mm)
    around = (t[1:] > CHANGE_AT - 0.1) & (t[1:] < CHANGE_AT + 0.2)
    assert steps[around].max() <= 1.1 * steps[(t[1:] > CHANGE_AT - 1.0) & (t[1:] < CHANGE_AT - 0.1)].max()
    np.testing.assert_allclose(p[-1], after[0], atol=1e-9)  # on the new goal
    assert quat.distance(logs["quaternion"][-1], after[1]) < 1e-9
    assert np.abs(logs["velocity"][-1]).max() == 0.0 and np.abs(logs["angular_velocity"][-1]).max() == 0.0
    base = _simulate(skill, CHANGE_AT + 0.5)[0]["force"][:, 0]
    assert logs["force"][-1, 0] / skill.force(np.array([1.0]))[0] == pytest.approx(1.2, rel=1e-9)
    # the scale blends in over 0.5 s: at most the quintic's peak slope (1.875 x the mean) per control period
    fmax = logs["force"][:, 0].max()
    assert np.abs(np.diff(logs["force"][:len(base), 0] - base)).max() < 1.9 * 0.2 * fmax * PERIOD / 0.5
    assert not any(s.refusals for s in systems.values())


@pytest.mark.parametrize("bad, fragment", [
    ((0, [np.nan, 0.0, 0.0]), "finite"),
    ((0, "jump"), "jump of 20.00 mm"),
    ((1, [1.0, 0.2, 0.0, 0.0]), "unit quaternion"),
    ((2, [np.nan]), "force scale"),
    ((2, [5.0]), "factor 2.0"),
], ids=["nan-position", "position-jump", "non-unit-quaternion", "nan-force", "force-jump"])
def test_a_bad_goal_is_refused_with_a_message_and_the_goal_kept(skill, reference, caplog, bad, fragment):
    if bad[1] == "jump":
        bad = (0, skill.position.goal + [0.0, 0.02, 0.0])
    before, after = _goals(skill, bad=bad)
    with caplog.at_level(logging.WARNING, logger="geodmp_drake.online"):
        logs, systems = _simulate(skill, 3.0, goal=(before, after, 2.0))
    for name in ("position", "quaternion", "force"):
        assert np.all(np.isfinite(logs[name])), name
        np.testing.assert_array_equal(logs[name], reference[name][:len(logs[name])], err_msg=name)  # goal kept
    refusals = [m for s in systems.values() for _, m in s.refusals]
    assert len(refusals) == 1 and fragment in refusals[0]
    assert sum("refused" in r.getMessage() and fragment in r.getMessage() for r in caplog.records) == 1


def test_a_measured_workpiece_moves_the_path_within_the_blend(skill, reference):
    """The workpiece measured 3 mm off (and turned 0.5 deg) at t = 3 s: the command is on the rigidly moved path
    0.5 s later (the blend time), without a step."""
    turn = quat.from_rotation_vector(np.array([0.0, 0.0, np.deg2rad(0.5)]))
    measured = np.r_[MODEL[:3] + [0.0, 0.003, 0.0], turn]
    logs, systems = _simulate(skill, 4.5, frame=(measured, 3.0))
    t = logs["t"]
    R = quat.to_matrix(turn)
    ro = skill.rollout()
    on_path = np.array([ro.at(s)["position"] for s in logs["phase"][:, 0]])  # the skill at this run's phase
    moved = MODEL[:3] + [0.0, 0.003, 0.0] + (on_path - MODEL[:3]) @ R.T
    after = t >= 3.5 + PERIOD
    np.testing.assert_allclose(logs["position"][after], moved[after], atol=1e-12)
    np.testing.assert_array_equal(logs["position"][t <= 3.0], reference["position"][:len(t)][t <= 3.0])
    steps = np.linalg.norm(np.diff(logs["position"], axis=0), axis=1)
    # no step: at most the feed's own per-period move plus the blend's peak speed (the quintic's 1.875 x the mean
    # over 0.5 s of the 3 mm shift and the turn's < 0.5 mm at the path)
    assert steps.max() <= steps[t[1:] <= 3.0].max() + 1.875 * 3.5e-3 / 0.5 * PERIOD
    assert not any(s.refusals for s in systems.values())


def test_a_bad_workpiece_pose_is_refused(skill, reference, caplog):
    with caplog.at_level(logging.WARNING, logger="geodmp_drake.online"):
        logs, systems = _simulate(skill, 3.0, frame=(np.r_[MODEL[:3] + 0.05, MODEL[3:]], 2.0))
    assert all(np.all(np.isfinite(v)) for v in logs.values())
    np.testing.assert_array_equal(logs["position"], reference["position"][:len(logs["position"])])
    assert [m for _, m in systems["al"].refusals] and "jump of 86.60 mm" in systems["al"].refusals[0][1]
    assert any("task_frame" in r.getMessage() for r in caplog.records)
    with pytest.raises(ValueError, match="unit quaternion"):
        WorkpieceProbe(MODEL, np.r_[MODEL[:3], 1.0, 0.1, 0.0, 0.0], 1.0)


def test_the_primitive_systems_refuse_bad_constructor_arguments(skill):
    with pytest.raises(ValueError, match="skill: expected a fitted GrindingSkill or TimeDmpSkill"):
        AlDmpSystem(GrindingSkill())
    with pytest.raises(ValueError, match=r"max_goal_jump: expected a finite distance >= 0 m, got -1"):
        AlDmpSystem(skill, max_goal_jump=-1.0)
    with pytest.raises(ValueError, match=r"max_goal_turn: expected a finite angle >= 0 rad, got nan"):
        GeoDmpSystem(skill, max_goal_turn=float("nan"))
    with pytest.raises(ValueError, match=r"scale: expected a finite force scale >= 0, got -2"):
        ForceRbfSystem(skill, -2.0)
    with pytest.raises(ValueError, match=r"max_ratio: expected a finite ratio >= 1, got 0.5"):
        ForceRbfSystem(skill, max_ratio=0.5)
