"""Cartesian impedance / force controller, approach supervisor and tool contact-force sensor."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.math import RollPitchYaw, RotationMatrix  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput  # noqa: E402

from geodmp_drake.station import (  # noqa: E402
    CHAMFER_REACHABLE_POSE,
    Q_NOMINAL_CHAMFER,
    add_grinding_station,
    make_station_plant,
)
from geodmp_drake.tcp_ik import solve_tcp_ik  # noqa: E402
from geodmp_drake.synthetic import ChamferGeometry  # noqa: E402
from geodmp_drake.diagram import add_impedance_control  # noqa: E402
from geodmp_drake.impedance import ImpedanceGains  # noqa: E402
from geodmp_drake.quaternion import matrix_to_rotation_vector as rotation_error_vector  # noqa: E402
from geodmp_drake.quaternion import to_matrix as quaternion_to_rotation  # noqa: E402
from geodmp_drake.systems.approach_supervisor import ApproachSupervisor  # noqa: E402
from geodmp_drake.systems.impedance_controller import CartesianImpedanceController  # noqa: E402

# The iiwa14's joint torque limits [N m] (reference/iiwa14.md); the controller takes them from the model file.
IIWA_EFFORT_LIMITS = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])

pytestmark = pytest.mark.drake

U_START = 0.05  # edge length of the test contact point (middle of the first straight leg) [m]
FORCE = 12.0


def _start_pose():
    """TCP pose (position, quaternion wxyz) on the chamfer at U_START, in the world (robot base) frame."""
    pos, quat = ChamferGeometry().tool_pose(U_START)
    return pos[0] + np.asarray(CHAMFER_REACHABLE_POSE), quat[0]


def _build(reference_pose, q0, force=0.0, supervisor=None):
    """Station + controller + sensor with constant references; returns (simulator, station, controller, sensor,
    force log, desired-force log or None)."""
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "pen", "chamfer", CHAMFER_REACHABLE_POSE)
    controller, sensor = add_impedance_control(builder, station, q0)
    refs = {"pose": reference_pose, "velocity": np.zeros(6), "acceleration": np.zeros(6), "force": [force]}
    target = controller if supervisor is None else builder.AddSystem(supervisor)
    prefix = "desired_" if supervisor is None else "reference_"
    for name, value in refs.items():
        source = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(source.get_output_port(), target.GetInputPort(prefix + name))
    desired_log = None
    if supervisor is not None:
        for name in refs:
            builder.Connect(supervisor.GetOutputPort("desired_" + name), controller.GetInputPort("desired_" + name))
        desired_log = LogVectorOutput(supervisor.GetOutputPort("desired_force"), builder, 1e-3)
    force_log = LogVectorOutput(sensor.GetOutputPort("normal_force"), builder, 1e-3)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    station.plant.SetPositions(station.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context()),
                               station.iiwa, q0)
    return simulator, station, controller, sensor, force_log, desired_log


def _ik(position, quaternion):
    ik_station = make_station_plant("pen")
    return solve_tcp_ik(ik_station.plant, ik_station.tcp_frame, position, quaternion, Q_NOMINAL_CHAMFER)


# ------------------------------------------------------------------------------------------------- pure helpers

def test_gains_validate_each_field():
    with pytest.raises(ValueError, match="translational_stiffness"):
        ImpedanceGains(translational_stiffness=-1.0)
    with pytest.raises(ValueError, match="force_blend"):
        ImpedanceGains(force_blend=0.0)
    with pytest.raises(ValueError, match="compensate_model_damping"):
        ImpedanceGains(compensate_model_damping=1)
    with pytest.raises(ValueError, match="force_damping"):
        ImpedanceGains(force_damping=-5.0)
    assert ImpedanceGains(force_damping=1400.0).force_damping == 1400.0


@pytest.mark.parametrize("angle", [0.0, 1e-8, 0.3, 2.0, np.pi - 1e-4, np.pi])
def test_rotation_error_vector_inverts_angle_axis(angle):
    axis = np.array([0.3, -0.5, 0.81])
    axis /= np.linalg.norm(axis)
    from pydrake.common.eigen_geometry import AngleAxis
    R = RotationMatrix(AngleAxis(angle, axis)).matrix()
    vec = rotation_error_vector(R)
    assert np.linalg.norm(vec) == pytest.approx(angle, abs=1e-7)
    if 1e-6 < angle:
        assert abs(vec @ axis) == pytest.approx(angle, abs=1e-6)


def test_quaternion_to_rotation_matches_drake():
    R = RollPitchYaw(0.3, -1.1, 2.0).ToRotationMatrix()
    q = R.ToQuaternion()
    np.testing.assert_allclose(quaternion_to_rotation(np.array([q.w(), q.x(), q.y(), q.z()])), R.matrix(),
                               atol=1e-12)


def test_controller_ports_and_validation():
    station = make_station_plant("pen")
    ctrl = CartesianImpedanceController(station.plant, station.tcp_frame, Q_NOMINAL_CHAMFER)
    sizes = {ctrl.get_input_port(i).get_name(): ctrl.get_input_port(i).size() for i in range(ctrl.num_input_ports())}
    assert sizes == {"iiwa_state": 14, "desired_pose": 7, "desired_velocity": 6, "desired_acceleration": 6,
                     "desired_force": 1, "measured_force": 1, "nominal_posture": 7, "path_tangent": 3}
    assert ctrl.GetOutputPort("iiwa_torque").size() == 7
    with pytest.raises(ValueError, match="q_nominal"):
        CartesianImpedanceController(station.plant, station.tcp_frame, np.zeros(6))
    with pytest.raises(ValueError, match="period"):
        CartesianImpedanceController(station.plant, station.tcp_frame, Q_NOMINAL_CHAMFER, period=0.0)


def test_effort_limits_come_from_the_model_file():
    station = make_station_plant("pen")
    ctrl = CartesianImpedanceController(station.plant, station.tcp_frame, Q_NOMINAL_CHAMFER)
    np.testing.assert_array_equal(ctrl.effort_limits, IIWA_EFFORT_LIMITS)
    lower = CartesianImpedanceController(station.plant, station.tcp_frame, Q_NOMINAL_CHAMFER,
                                         effort_limits=0.5 * IIWA_EFFORT_LIMITS)
    np.testing.assert_array_equal(lower.effort_limits, 0.5 * IIWA_EFFORT_LIMITS)
    with pytest.raises(ValueError, match="effort_limits"):
        CartesianImpedanceController(station.plant, station.tcp_frame, Q_NOMINAL_CHAMFER,
                                     effort_limits=-IIWA_EFFORT_LIMITS)


def test_gravity_compensation_only_at_rest_on_target():
    """At the desired pose, at rest, with no force: the torque is exactly the gravity compensation."""
    station = make_station_plant("pen")
    plant = station.plant
    ctrl = CartesianImpedanceController(plant, station.tcp_frame, Q_NOMINAL_CHAMFER)
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, Q_NOMINAL_CHAMFER)
    X = station.tcp_frame.CalcPoseInWorld(ctx)
    q = X.rotation().ToQuaternion()
    pose = np.concatenate([X.translation(), [q.w(), q.x(), q.y(), q.z()]])
    x = np.concatenate([Q_NOMINAL_CHAMFER, np.zeros(7)])
    tau, f_int = ctrl.compute(x, pose, np.zeros(6), np.zeros(6), 0.0, 0.0, 0.0, Q_NOMINAL_CHAMFER)
    np.testing.assert_allclose(tau, -plant.CalcGravityGeneralizedForces(ctx), atol=1e-6)
    assert f_int == 0.0


def _plain_law(ctrl, plant, frame, x, pose, V_des, A_des, f_des, f_meas, f_int, q_nom, f_rate, tangent):
    """The module docstring's law written out plainly (numpy.linalg, one rotation at a time, explicit N^T): the
    reference for the controller's optimized compute().  Returns (tau, next force integral)."""
    from pydrake.multibody.tree import JacobianWrtVariable

    g, n = ctrl.gains, plant.num_velocities()
    q, v = x[:n], x[n:]
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    M, Cv, tau_g = plant.CalcMassMatrix(ctx), plant.CalcBiasTerm(ctx), plant.CalcGravityGeneralizedForces(ctx)
    W = plant.world_frame()
    J_W = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), W, W)
    Jdv_W = plant.CalcBiasSpatialAcceleration(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), W, W).get_coeffs()
    X = frame.CalcPoseInWorld(ctx)
    Rt = X.rotation().matrix().T
    T = np.block([[Rt, np.zeros((3, 3))], [np.zeros((3, 3)), Rt]])
    J, jdv, Vd, Ad = T @ J_W, T @ Jdv_W, T @ V_des, T @ A_des
    e = np.concatenate([rotation_error_vector(Rt @ quaternion_to_rotation(pose[3:])),
                        Rt @ (pose[:3] - X.translation())])
    w = np.clip(f_des / g.force_blend, 0.0, 1.0)
    e_dot = Vd - J @ v
    e_dot[5] += w * np.clip(f_rate, -g.max_force_rate, g.max_force_rate) / g.contact_stiffness
    Minv = np.linalg.inv(M)
    Lam = np.linalg.inv(J @ Minv @ J.T + 1e-8 * np.eye(6))
    k = np.array([g.rotational_stiffness] * 3 + [g.translational_stiffness] * 3)
    k[5] *= 1.0 - w
    d = 2.0 * g.damping_ratio * np.sqrt(k * np.diag(Lam))
    d[5] = (1.0 - w) * d[5] + w * 2.0 * g.force_damping_ratio * np.sqrt(g.contact_stiffness * Lam[5, 5])
    if w >= 1.0:
        f_int += g.force_integral_gain * (f_des - f_meas) * 1e-3 if f_meas > g.contact_threshold else 0.0
    else:
        f_int *= 1.0 - 1e-3 / 0.1
    f_int = float(np.clip(f_int, -g.force_integral_limit, g.force_integral_limit))
    F = Lam @ (Ad - jdv) + k * e + d * e_dot
    F[5] += max(f_des, 0.0) + w * f_int
    if f_meas > 0.0:
        v_t = Vd[3:5].copy()
        if tangent is not None:
            t_T = Rt @ tangent
            v_t += 1e-2 * np.clip(t_T @ e[3:] / g.friction_lag_scale, -1.0, 1.0) * t_T[:2]
        F[3:5] += g.friction_feedforward * f_meas * v_t / np.sqrt(v_t @ v_t + 1e-6)
    damping = np.array([plant.get_joint(i).default_damping_vector()[0] for i in plant.GetJointIndices()
                        if plant.get_joint(i).num_velocities() == 1])
    N_T = np.eye(n) - J.T @ Lam @ J @ Minv
    tau0 = g.nullspace_stiffness * (q_nom - q) - g.nullspace_damping * v
    tau = J.T @ F + Cv - tau_g + N_T @ tau0 + damping * v
    return np.clip(tau, -IIWA_EFFORT_LIMITS, IIWA_EFFORT_LIMITS), f_int


def test_compute_matches_the_plain_law():
    """The optimized compute() is the documented law: random states, pose/blend/force modes, friction with and
    without the path tangent, orientation errors up to nearly pi, the integral clamp."""
    station = make_station_plant("pen")
    plant, frame = station.plant, station.tcp_frame
    assert plant.num_velocities() == 7  # the plain law's damping list assumes 7 one-dof joints
    ctrl = CartesianImpedanceController(plant, frame, Q_NOMINAL_CHAMFER)
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(7)
    from pydrake.common.eigen_geometry import AngleAxis
    for i, angle in enumerate([0.0, 1e-7, 0.05, 1.0, 2.5, np.pi - 1e-4]):
        for f_des, f_meas, f_int, f_rate, with_tangent in [(0.0, 0.0, 0.0, 0.0, False), (0.4, 0.3, 2.0, 50.0, True),
                                                           (12.0, 10.0, -3.0, 500.0, True),
                                                           (12.0, 11.0, 9.999, -20.0, False)]:
            x = np.concatenate([Q_NOMINAL_CHAMFER + rng.normal(0.0, 0.1, 7), rng.normal(0.0, 0.2, 7)])
            plant.SetPositions(ctx, x[:7])
            X = frame.CalcPoseInWorld(ctx)
            axis = rng.normal(size=3)
            R_des = X.rotation() @ RotationMatrix(AngleAxis(angle, axis / np.linalg.norm(axis)))
            pose = np.concatenate([X.translation() + rng.normal(0.0, 2e-3, 3), R_des.ToQuaternion().wxyz()])
            V, A = rng.normal(0.0, 0.05, 6), rng.normal(0.0, 0.5, 6)
            tangent = rng.normal(size=3) if with_tangent else None
            if tangent is not None:
                tangent /= np.linalg.norm(tangent)
            q_nom = Q_NOMINAL_CHAMFER + rng.normal(0.0, 0.1, 7)
            args = (x, pose, V, A, f_des, f_meas, f_int, q_nom, f_rate, tangent)
            tau, f_next = ctrl.compute(*args)
            tau_ref, f_ref = _plain_law(ctrl, plant, frame, *args)
            np.testing.assert_allclose(tau, tau_ref, rtol=0.0, atol=1e-9 * np.abs(tau_ref).max(),
                                       err_msg=f"angle {angle}, f_des {f_des}")
            assert f_next == pytest.approx(f_ref, rel=1e-12, abs=1e-12)


def test_approach_supervisor_profile():
    sup = ApproachSupervisor(standoff=0.02, hold_time=0.5, approach_time=1.0, ramp_time=0.5)
    ctx = sup.CreateDefaultContext()
    pos, quat = _start_pose()
    for port, value in (("reference_pose", np.concatenate([pos, quat])), ("reference_velocity", np.zeros(6)),
                        ("reference_acceleration", np.zeros(6)), ("reference_force", [FORCE])):
        sup.GetInputPort(port).FixValue(ctx, value)
    axis = quaternion_to_rotation(quat)[:, 2]

    def at(t, port):
        ctx.SetTime(t)
        return sup.GetOutputPort(port).Eval(ctx)

    np.testing.assert_allclose(at(0.0, "desired_pose")[:3], pos - 0.02 * axis, atol=1e-12)
    assert at(0.4, "desired_force")[0] == 0.0 and at(0.4, "grinding")[0] == 0.0
    assert at(1.0, "desired_velocity")[3:] @ axis > 0.0  # moving in along the tool axis
    np.testing.assert_allclose(at(1.5, "desired_pose")[:3], pos + sup.profile.preload * axis, atol=1e-12)
    assert 0.0 < at(1.75, "desired_force")[0] < FORCE
    assert sup.grinding_start_time == pytest.approx(2.0)
    np.testing.assert_allclose(at(2.0, "desired_pose")[:3], pos, atol=1e-12)
    assert at(2.0, "desired_force")[0] == FORCE and at(2.0, "grinding")[0] == 1.0
    with pytest.raises(ValueError, match="approach_time"):
        ApproachSupervisor(approach_time=0.0)


# --------------------------------------------------------------------------------------------------- simulation

def test_holds_a_pose_in_free_space():
    pos, quat = _start_pose()
    axis = quaternion_to_rotation(quat)[:, 2]
    hold = pos - 0.05 * axis  # 5 cm off the work
    q0 = _ik(hold, quat)
    simulator, station, _, sensor, force_log, _ = _build(np.concatenate([hold, quat]), q0)
    simulator.AdvanceTo(0.5)
    ctx = station.plant.GetMyContextFromRoot(simulator.get_context())
    X = station.tcp_frame.CalcPoseInWorld(ctx)
    assert np.linalg.norm(X.translation() - hold) < 1e-3
    angle = np.abs(rotation_error_vector(X.rotation().matrix().T @ quaternion_to_rotation(quat))).max()
    assert np.degrees(np.linalg.norm(angle)) < 0.5
    assert np.all(force_log.FindLog(simulator.get_context()).data() == 0.0)
    assert sensor.GetOutputPort("in_contact").Eval(sensor.GetMyContextFromRoot(simulator.get_context()))[0] == 0.0


def test_settles_to_the_commanded_normal_force_on_the_chamfer():
    pos, quat = _start_pose()
    axis = quaternion_to_rotation(quat)[:, 2]
    q0 = _ik(pos - 0.01 * axis, quat)
    supervisor = ApproachSupervisor(standoff=0.01, hold_time=0.1, approach_time=0.4, ramp_time=0.5)
    simulator, station, _, sensor, force_log, desired_log = _build(np.concatenate([pos, quat]), q0, FORCE,
                                                                    supervisor)
    simulator.AdvanceTo(1.5)
    root = simulator.get_context()
    log = force_log.FindLog(root)
    t, f = log.sample_times(), log.data()[0]
    assert np.all(f[t < 0.4] == 0.0)  # no contact before the move-in ends
    steady = t >= 1.2
    assert np.abs(f[steady] - FORCE).max() < 0.05 * FORCE
    assert f.max() < 1.15 * FORCE  # first-contact overshoot
    np.testing.assert_allclose(desired_log.FindLog(root).data()[0][steady], FORCE)
    sensor_ctx = sensor.GetMyContextFromRoot(root)
    f_world = sensor.GetOutputPort("contact_force_W").Eval(sensor_ctx)
    X = station.tcp_frame.CalcPoseInWorld(station.plant.GetMyContextFromRoot(root))
    assert f_world @ X.rotation().matrix()[:, 2] == pytest.approx(FORCE, rel=0.02)
    np.testing.assert_allclose(f_world / np.linalg.norm(f_world), axis, atol=0.02)  # along the bevel normal
    assert sensor.GetOutputPort("in_contact").Eval(sensor_ctx)[0] == 1.0
