"""The DMP LeafSystems: ports, one shared phase, agreement with the core objects, phase stopping."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from geodmp_drake import quaternion as quat
from geodmp_drake.skill import GrindingSkill
from geodmp_drake.synthetic import chamfer_demonstration
from geodmp_drake.systems.geodesic_phase import GeodesicPhase
from geodmp_drake.systems.primitives import AlDmpSystem, ForceRbfSystem, GeoDmpSystem


@pytest.fixture(scope="module")
def skill():
    # the integrator's identity with the offline rollout, without the phase map (geodmp_drake.phase_sync), which
    # the diagram tests run
    return GrindingSkill(30, synchronize=False).fit(chamfer_demonstration(100))


class _LaggingTcp(LeafSystem):
    """A fake robot: follows the AL-DMP/Geo-DMP command exactly, except that position is frozen during
    [hold_start, hold_start + hold) (the tool held back by an external wrench); orientation keeps following."""

    def __init__(self, hold_start, hold):
        super().__init__()
        self.p = self.DeclareVectorInputPort("position", 3)
        self.q = self.DeclareVectorInputPort("quaternion", 4)
        index = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(1e-3, 0.0, self._update)
        self.DeclareStateOutputPort("tcp_pose", index)
        self.window = (hold_start, hold_start + hold)

    def _update(self, context, state):
        t = context.get_time()
        x = context.get_discrete_state(0).get_value().copy()
        if not (self.window[0] <= t < self.window[1]) or not np.any(x):
            x[:3] = self.p.Eval(context)
        x[3:] = self.q.Eval(context)
        state.get_mutable_vector(0).SetFromVector(x)


def _build(skill, stop_distance, hold_start=None, hold=0.0):
    ro = skill.rollout()
    integ = skill.phase_integrator(ro, 0.02, 1.0, 0.1, stop_distance)
    b = DiagramBuilder()
    ph = b.AddNamedSystem("phase", GeodesicPhase(ro, integ, skill.config.length_scale))
    al = b.AddNamedSystem("al_dmp", AlDmpSystem(skill, period=1e-3))
    geo = b.AddNamedSystem("geo_dmp", GeoDmpSystem(skill, period=1e-3))
    fr = b.AddNamedSystem("force_rbf", ForceRbfSystem(skill, period=1e-3))
    for s in (al, geo, fr):
        b.Connect(ph.GetOutputPort("phase"), s.GetInputPort("phase"))
    if hold_start is None:
        src = b.AddSystem(ConstantVectorSource(np.r_[ro.position[0], ro.quaternion[0]]))
        b.Connect(src.get_output_port(), ph.GetInputPort("tcp_pose"))
        tcp = None
    else:
        tcp = b.AddNamedSystem("robot", _LaggingTcp(hold_start, hold))
        b.Connect(al.GetOutputPort("position"), tcp.GetInputPort("position"))
        b.Connect(geo.GetOutputPort("quaternion"), tcp.GetInputPort("quaternion"))
        b.Connect(tcp.GetOutputPort("tcp_pose"), ph.GetInputPort("tcp_pose"))
    logs = {
        "phase": LogVectorOutput(ph.GetOutputPort("phase"), b, 1e-3),
        "position": LogVectorOutput(al.GetOutputPort("position"), b, 1e-3),
        "quaternion": LogVectorOutput(geo.GetOutputPort("quaternion"), b, 1e-3),
        "force": LogVectorOutput(fr.GetOutputPort("force"), b, 1e-3),
    }
    if tcp is not None:
        logs["tcp"] = LogVectorOutput(tcp.GetOutputPort("tcp_pose"), b, 1e-3)
    return b.Build(), logs, ro


def test_ports_have_the_documented_names_and_sizes(skill):
    ro = skill.rollout()
    al, geo, fr = AlDmpSystem(skill), GeoDmpSystem(skill), ForceRbfSystem(skill)
    for s, goal in ((al, 3), (geo, 4), (fr, 1)):
        assert s.num_input_ports() == 2 and s.GetInputPort("phase").size() == 3
        assert s.GetInputPort("goal").size() == goal
    assert [al.GetOutputPort(n).size() for n in ("position", "velocity", "acceleration")] == [3, 3, 3]
    assert [geo.GetOutputPort(n).size() for n in ("quaternion", "angular_velocity", "angular_acceleration")] == [4, 3, 3]
    assert fr.GetOutputPort("force").size() == 1
    integ = skill.phase_integrator(ro, 0.02, 1.0, 0.1, 0.002)
    ph = GeodesicPhase(ro, integ, 0.1)
    assert ph.GetInputPort("tcp_pose").size() == 7
    assert ph.GetOutputPort("phase").size() == 3


def test_primitives_read_one_phase_and_agree_with_the_core(skill):
    diagram, logs, ro = _build(skill, np.inf)
    sim = Simulator(diagram)
    sim.AdvanceTo(6.0)
    ctx = sim.get_context()
    sig = logs["phase"].FindLog(ctx).data()[0]
    assert 0.1 < sig[-1] < 0.6 and np.all(np.diff(sig) >= 0.0)
    ref = ro.sample(sig)
    np.testing.assert_allclose(logs["position"].FindLog(ctx).data().T, ref["position"], atol=1e-9)
    dq = quat.distance(logs["quaternion"].FindLog(ctx).data().T, ref["quaternion"])
    assert dq.max() < 1e-7
    np.testing.assert_allclose(logs["force"].FindLog(ctx).data()[0], ref["force"], atol=1e-9)


def test_velocities_are_phase_rate_times_path_derivatives(skill):
    """With the phase held at [0.3, 0.05, 0.01], one update later the outputs are the path derivatives times the
    phase rate (the state was integrated from 0 to 0.3 in the update)."""
    ro = skill.rollout()
    b = DiagramBuilder()
    src = b.AddSystem(ConstantVectorSource([0.3, 0.05, 0.01]))
    al, geo = b.AddSystem(AlDmpSystem(skill, period=1e-3)), b.AddSystem(GeoDmpSystem(skill, period=1e-3))
    for s in (al, geo):
        b.Connect(src.get_output_port(), s.GetInputPort("phase"))
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(1e-3)
    ctx = sim.get_context()
    for sys_, port, key in ((al, "velocity", "dposition"), (geo, "angular_velocity", "eta")):
        value = sys_.GetOutputPort(port).Eval(sys_.GetMyContextFromRoot(ctx))
        np.testing.assert_allclose(value, ro.at(0.3)[key] * 0.05, rtol=1e-12)
    s = ro.at(0.3)
    np.testing.assert_allclose(al.GetOutputPort("acceleration").Eval(al.GetMyContextFromRoot(ctx)),
                               s["ddposition"] * 0.05 ** 2 + s["dposition"] * 0.01, rtol=1e-12)


def _sync_error_deg(skill, logs, ctx):
    """Commanded orientation vs the skill's own orientation at the (fake) robot's actual position: zero when
    orientation and position are in step, whatever the primitives' fit error."""
    from geodmp_drake.metrics import PathReference, orientation_error_at_position

    ro = skill.rollout()
    ref = PathReference(ro.position, ro.quaternion)
    tcp = logs["tcp"].FindLog(ctx).data().T
    err, _ = orientation_error_at_position(ref, tcp[:, :3], tcp[:, 3:])
    return np.rad2deg(err.max())


def test_phase_stopping_holds_orientation_and_force_while_position_is_held_back(skill):
    hold_start, hold = 8.0, 0.5  # on the half circle, where the orientation turns fastest
    diagram, logs, _ = _build(skill, 0.0004, hold_start, hold)
    sim = Simulator(diagram)
    sim.AdvanceTo(10.0)
    ctx = sim.get_context()
    t = logs["phase"].FindLog(ctx).sample_times()
    sig = logs["phase"].FindLog(ctx).data()[0]
    during = (t > hold_start + 0.1) & (t < hold_start + hold)
    # The phase (hence orientation and force) waits: it advances far less than it would in 0.4 s ...
    advance = sig[during][-1] - sig[during][0]
    nominal = sig[t < hold_start][-1] - sig[t < hold_start - 0.4][-1]
    assert advance < 0.1 * nominal
    # ... and resumes afterwards.
    assert sig[-1] > sig[during][-1] + 0.5 * nominal
    stopped = _sync_error_deg(skill, logs, ctx)

    diagram, logs, _ = _build(skill, np.inf, hold_start, hold)
    sim = Simulator(diagram)
    sim.AdvanceTo(10.0)
    timed = _sync_error_deg(skill, logs, sim.get_context())
    # The command stops about stop_distance (0.4 mm, ~0.45 deg of turn here) plus the braking overshoot and the
    # steady lag the phase had accepted before the hold (PhaseIntegrator.accept_lag) ahead of the held tool.
    assert stopped < 0.55 and timed > 2.0 * stopped
