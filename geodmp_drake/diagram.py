"""build_grinding_diagram: phase -> primitives -> approach -> impedance controller -> iiwa14 plant (hydroelastic).

    gd = build_grinding_diagram(scenario, skill)      # wiring only; geodmp_drake.runner learns and simulates

Systems are named (``phase``, ``al_dmp``, ``geo_dmp``, ``force_rbf``, ``posture``, ``approach``,
``impedance_controller``, ``tool_force_sensor``, ``tcp_pose``, ``plant``, ``scene_graph``; with the scenario's
``relocalize`` / ``goal_change`` also ``workpiece_probe`` / ``goal_change``, see :func:`add_online_inputs`) and every
log is a ``VectorLogSink`` found by name in :attr:`GrindingDiagram.loggers`.  Before anything is wired, inverse
kinematics checks that the whole rollout is reachable (``ValueError`` otherwise) and gives the initial posture and
the null-space posture along the path, and the commanded force is checked against what the arm's effort limits can
press in those postures (:func:`geodmp_drake.feasibility.check_pressing_force`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Multiplexer

from . import quaternion as quat
from .contact_log import ContactSummary, add_contact_log
from .feasibility import check_pressing_force
from .impedance import ImpedanceGains
from .scenario import Scenario
from .shared_log import add_shared_log
from .skill import GrindingSkill, SkillRollout
from .station import add_grinding_station, make_station_plant, nominal_posture
from .systems.approach_supervisor import ApproachSupervisor
from .systems.contact_force import ToolContactForce
from .systems.geodesic_phase import GeodesicPhase
from .systems.impedance_controller import CartesianImpedanceController
from .systems.material_removal import MaterialRemoval
from .systems.goal_schedule import GoalSchedule
from .systems.primitives import AlDmpSystem, ForceRbfSystem, GeoDmpSystem
from .systems.sensors import PostureReference, TcpPoseSensor, ToolPush
from .systems.workpiece_probe import WorkpieceProbe
from .task_frame import TaskFrame
from .tcp_ik import solve_tcp_ik, solve_tcp_path_ik
from .viewer import add_live_controls, add_viewer

__all__ = ["GrindingDiagram", "build_grinding_diagram", "add_impedance_control", "add_online_inputs", "add_material_removal"]


@dataclass
class GrindingDiagram:
    """A built grinding diagram and what is needed to run and read it."""

    diagram: object
    plant: object
    station: object
    systems: dict
    loggers: dict
    rollout: SkillRollout
    skill: GrindingSkill
    scenario: Scenario
    q0: np.ndarray
    q_path: np.ndarray
    grinding_start: float
    meshcat: object = None
    visualizer: object = None
    viewer: object = None  # geodmp_drake.viewer.Viewer when built with a meshcat
    path_time: float | None = None  # a clock-driven arm's path duration [s] (None: the phase's planned time)
    log_conversions: dict = None  # logger name -> function of its (T, n) data giving the log simulate() returns


def _ik_path(scenario: Scenario, rollout: SkillRollout, n: int = 41):
    """Reachability check of the rollout and the joint path along it (at ``n`` phase values)."""
    st = make_station_plant(scenario.tool, "none")
    seed = np.asarray(scenario.q_nominal, dtype=float) if scenario.q_nominal else nominal_posture(scenario.workpiece)
    sig = np.linspace(0.0, 1.0, n)
    s = rollout.sample(sig)
    p0 = s["position"][0] - scenario.approach.offset * quat.tool_axis(s["quaternion"][0])
    try:
        q0 = solve_tcp_ik(st.plant, st.tcp_frame, p0, s["quaternion"][0], seed)
        q_path = solve_tcp_path_ik(st.plant, st.tcp_frame, s["position"], s["quaternion"], q0)
    except ValueError as exc:
        raise ValueError(f"start/path: the robot cannot reach the skill's path from posture {seed.round(3).tolist()}: "
                         f"{exc}") from None
    return q0, sig, q_path


def build_grinding_diagram(scenario: Scenario, skill: GrindingSkill, *, meshcat: Meshcat | None = None,
                           time_driven: bool = False, live_controls: bool = False) -> GrindingDiagram:
    """Wire the grinding diagram for ``scenario`` and a fitted ``skill`` (see the module docstring).

    ``meshcat``: a Meshcat instance to visualize in (live and/or recorded; :func:`geodmp_drake.viewer.add_viewer`);
    None builds no visualizer.  ``live_controls``: with a meshcat, also the page's sliders and buttons
    (:func:`geodmp_drake.viewer.add_live_controls`), logged as ``live_controls``.
    ``time_driven``: run the phase on the clock (no phase stopping), the comparison case of the
    synchronization tests.
    """
    scenario.validate()
    if not skill.fitted:
        raise ValueError("skill: expected a fitted GrindingSkill, got one without fit()")
    moving, turning, arm = _arm_skills(scenario, skill)
    ro = moving.rollout()
    # A time rollout spends part of its clock standing (the demonstrator's rests and pause): sample it twice as
    # densely so the joint steps between IK samples stay as small as along the phase.
    q0, sig_path, q_path = _ik_path(scenario, ro, 81 if scenario.orientation == "time" else 41)
    check_pressing_force(scenario, ro, sig_path, q_path)

    builder = DiagramBuilder()
    real_pose = scenario.real_workpiece_pose()
    # The model is at workpiece_position, the real part moved by workpiece_error: the simulation holds the real one.
    station = add_grinding_station(builder, scenario.tool, scenario.workpiece, real_pose, config=scenario.plant_config)
    plant = station.plant
    a = scenario.approach
    approach = builder.AddNamedSystem("approach", ApproachSupervisor(
        standoff=a.offset, hold_time=a.hold_time, approach_time=a.close_time, ramp_time=a.force_ramp_time,
        preload_depth=a.preload_depth))
    phase, clock = add_orientation_arm(builder, scenario, moving, ro, arm, approach.grinding_start_time, time_driven)
    rl, gc = scenario.relocalize, scenario.goal_change
    frame = TaskFrame(scenario.workpiece_position, blend_time=rl.blend_time, max_shift=rl.max_shift,
                      max_rotation=rl.max_rotation)
    period = scenario.control_period
    # The primitives update one plant step after the phase (at whole control periods), so their outputs, state
    # ports, hold the command for the phase value the controller reads at the next control instant.
    offset = min(scenario.plant_config.time_step, 0.5 * period)
    al = builder.AddNamedSystem("al_dmp", AlDmpSystem(moving, period=period, task_frame=frame,
                                                      max_goal_jump=gc.max_jump, offset=offset))
    geo = builder.AddNamedSystem("geo_dmp", GeoDmpSystem(turning, period=period, task_frame=frame,
                                                         max_goal_turn=gc.max_jump / scenario.length_scale,
                                                         offset=offset))
    frc = builder.AddNamedSystem("force_rbf", ForceRbfSystem(moving, scenario.force_scale, period=period,
                                                             blend_time=gc.blend_time, offset=offset))
    posture = builder.AddNamedSystem("posture", PostureReference(sig_path, q_path))
    for s in (al, frc, posture):
        builder.Connect(phase.GetOutputPort("phase"), s.GetInputPort("phase"))
    builder.Connect((clock or phase).GetOutputPort("phase"), geo.GetInputPort("phase"))

    pose_mux = builder.AddNamedSystem("pose_mux", Multiplexer([3, 4]))
    vel_mux = builder.AddNamedSystem("velocity_mux", Multiplexer([3, 3]))
    acc_mux = builder.AddNamedSystem("acceleration_mux", Multiplexer([3, 3]))
    builder.Connect(al.GetOutputPort("position"), pose_mux.get_input_port(0))
    builder.Connect(geo.GetOutputPort("quaternion"), pose_mux.get_input_port(1))
    builder.Connect(geo.GetOutputPort("angular_velocity"), vel_mux.get_input_port(0))
    builder.Connect(al.GetOutputPort("velocity"), vel_mux.get_input_port(1))
    builder.Connect(geo.GetOutputPort("angular_acceleration"), acc_mux.get_input_port(0))
    builder.Connect(al.GetOutputPort("acceleration"), acc_mux.get_input_port(1))
    builder.Connect(pose_mux.get_output_port(), approach.GetInputPort("reference_pose"))
    builder.Connect(pose_mux.get_output_port(), phase.GetInputPort("reference_pose"))
    builder.Connect(al.GetOutputPort("tangent"), phase.GetInputPort("reference_tangent"))
    builder.Connect(vel_mux.get_output_port(), approach.GetInputPort("reference_velocity"))
    builder.Connect(acc_mux.get_output_port(), approach.GetInputPort("reference_acceleration"))
    builder.Connect(frc.GetOutputPort("force"), approach.GetInputPort("reference_force"))

    controller, sensor = add_impedance_control(builder, station, q_path[0], scenario.gains, period=scenario.control_period)
    for name in ("desired_pose", "desired_velocity", "desired_acceleration", "desired_force"):
        builder.Connect(approach.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(posture.GetOutputPort("nominal_posture"), controller.GetInputPort("nominal_posture"))
    builder.Connect(al.GetOutputPort("tangent"), controller.GetInputPort("path_tangent"))
    tcp = builder.AddNamedSystem("tcp_pose", TcpPoseSensor(plant, station.tcp_frame))
    builder.Connect(plant.get_state_output_port(), tcp.GetInputPort("plant_state"))
    builder.Connect(tcp.GetOutputPort("tcp_pose"), phase.GetInputPort("tcp_pose"))
    online = add_online_inputs(builder, scenario, skill, al, geo, frc,
                               planned_end=approach.grinding_start_time + float(moving.phase_times(
                                   ro, scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration)[-1])
                               + scenario.settle_time)
    if scenario.push.duration > 0.0:
        push = builder.AddNamedSystem("push", ToolPush(plant, station.tcp_frame, scenario.push.start,
                                                        scenario.push.duration, scenario.push.force))
        builder.Connect(push.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())

    # Logs at the control period in one C++ sink (geodmp_drake.shared_log), except the contact (normal force, force
    # in world, in-contact flag), checked on every plant step: logged by C++ systems, summarized after the run
    # (geodmp_drake.contact_log).
    slow = scenario.control_period
    loggers = add_shared_log(builder, {
        "phase": phase.GetOutputPort("phase"), "tracking_error": phase.GetOutputPort("tracking_error"),
        "accepted_lag": phase.GetOutputPort("accepted_lag"), "desired_pose": approach.GetOutputPort("desired_pose"),
        "desired_force": approach.GetOutputPort("desired_force"), "measured_pose": tcp.GetOutputPort("tcp_pose"),
        "measured_force": sensor.GetOutputPort("normal_force"), "torque": controller.GetOutputPort("iiwa_torque"),
    }, slow, "log_control") | {"contact": add_contact_log(builder, station)}

    removal = add_material_removal(builder, station, scenario, ro) if scenario.removal.enabled else None
    viewer = None
    if meshcat is not None:
        viewer = add_viewer(builder, station, meshcat, demonstration=skill.samples.position, commanded=ro.position,
                            postures=q_path, tcp_pose=tcp.GetOutputPort("tcp_pose"),
                            publish_period=scenario.visualization.publish_period, removal=removal)
        if live_controls:
            ctl = add_live_controls(builder, meshcat, station, feed_rate=scenario.feed_rate, phase=phase,
                                    force=(frc.GetOutputPort("force"), approach.GetInputPort("reference_force")),
                                    tangent=al.GetOutputPort("tangent"))
            loggers["live_controls"] = LogVectorOutput(ctl.GetOutputPort("controls"), builder, slow)
            loggers["live_controls"].set_name("log_live_controls")
    elif live_controls:
        raise ValueError("live_controls: expected a meshcat to put the controls in, got meshcat=None")
    if "live_controls" not in loggers:  # no operator: the phase runs at the scenario's feed rate
        hold = builder.AddNamedSystem("rate_scale", ConstantVectorSource([1.0]))
        builder.Connect(hold.get_output_port(), phase.GetInputPort("rate_scale"))
    diagram = builder.Build()
    diagram.set_name("grinding")
    systems = {s.get_name(): s for s in (phase, clock, al, geo, frc, posture, approach, controller, sensor, tcp,
                                          removal, *online) if s is not None}
    return GrindingDiagram(diagram, plant, station, systems, loggers, ro, skill, scenario, q0, q_path,
                           approach.grinding_start_time, meshcat, viewer.visualizer if viewer else None, viewer,
                           arm.get("path_time"), {"contact": ContactSummary(plant, station.tcp_frame, station.iiwa)})


def _arm_skills(scenario: Scenario, skill: GrindingSkill):
    """(skill for position and force, skill for orientation, clock durations) of the scenario's orientation method
    (:mod:`geodmp_drake.arms`): ``geo`` the skill for all three; ``quat`` the skill's position and force and the
    one-clock arm's orientation (Quat-DMP) on a clock of the planned path time; ``time`` the one-clock arm
    (:class:`~geodmp_drake.time_skill.TimeDmpSkill`) for all three on a clock of path length / feed rate, which
    is also the run's ``path_time``."""
    if scenario.orientation == "geo":
        return skill, skill, {}
    from .arms import arm_durations, time_skill_of

    timed = time_skill_of(skill)
    d = arm_durations(skill, skill.rollout(), scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration)
    if scenario.orientation == "quat":
        return skill, timed, {"duration": d["path"]}
    return timed, timed, {"duration": d["time"], "path_time": d["time"]}


def add_orientation_arm(builder, scenario: Scenario, skill: GrindingSkill, ro: SkillRollout, arm: dict,
                        start_time: float, time_driven: bool = False):
    """The system(s) that drive the primitives, named ``phase`` (and ``orientation_clock``): for ``geo`` and
    ``quat`` the shared :class:`GeodesicPhase` (with phase stopping unless ``time_driven``), ``quat`` adding a
    :class:`TimeClock` for the orientation; for ``time`` one :class:`TimeClock` named ``phase`` for all three.
    Returns ``(phase, orientation clock or None)``."""
    from .systems.clock import TimeClock

    period = scenario.control_period
    if scenario.orientation == "time":
        return builder.AddNamedSystem("phase", TimeClock(arm["duration"], period, start_time)), None
    stop = np.inf if time_driven else scenario.stop_distance
    integrator = skill.phase_integrator(ro, scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration,
                                        stop).set_patience(scenario.stop_patience, scenario.max_accepted_lag)
    # The quat arm's orientation is not on the phase: its phase stops on the position lag alone (a vanishing
    # length scale takes the orientation out of the tracking error).
    scale = scenario.length_scale if scenario.orientation == "geo" else 1e-12
    phase = builder.AddNamedSystem("phase", GeodesicPhase(ro, integrator, scale, period=period,
                                                          start_time=start_time))
    clock = None
    if scenario.orientation == "quat":
        clock = builder.AddNamedSystem("orientation_clock", TimeClock(arm["duration"], period, start_time))
    return phase, clock


def add_impedance_control(builder, station, q_nominal, gains: ImpedanceGains | None = None, *, period: float = 1e-3):
    """Add a :class:`CartesianImpedanceController` and a :class:`ToolContactForce` for a station and wire them.

    Connects plant state -> ``iiwa_state``, ``iiwa_torque`` -> plant actuation, plant contact results and full
    state -> the force sensor, and the sensor's ``normal_force`` -> ``measured_force``.  The controller's
    ``desired_*`` inputs are left for the caller.  Returns ``(controller, force_sensor)``.
    """
    plant = station.plant
    controller = builder.AddNamedSystem("impedance_controller", CartesianImpedanceController(
        plant, station.tcp_frame, q_nominal, gains, period=period))
    sensor = builder.AddNamedSystem("tool_force_sensor", ToolContactForce(plant, station.tcp_frame))
    builder.Connect(plant.get_state_output_port(station.iiwa), controller.GetInputPort("iiwa_state"))
    builder.Connect(controller.GetOutputPort("iiwa_torque"), plant.get_actuation_input_port(station.iiwa))
    builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
    builder.Connect(sensor.GetOutputPort("normal_force"), controller.GetInputPort("measured_force"))
    return controller, sensor


def add_online_inputs(builder, scenario: Scenario, skill: GrindingSkill, al, geo, frc, *, planned_end: float):
    """Wire the primitives' optional inputs for the scenario: a ``relocalize`` probe
    (:class:`~geodmp_drake.systems.workpiece_probe.WorkpieceProbe`, named ``workpiece_probe``) on ``task_frame``,
    a ``goal_change`` (:class:`~geodmp_drake.systems.goal_schedule.GoalSchedule`, named ``goal_change``) on
    ``goal``.  Neither given: nothing is added (the inputs stay unconnected: the model pose and the learned goal).
    ``planned_end`` [s]: the planned end of the run; a time outside the run is refused (ValueError).
    Returns the systems added."""
    added = []
    end = scenario.duration if scenario.duration > 0.0 else planned_end
    for name, item in (("relocalize", scenario.relocalize), ("goal_change", scenario.goal_change)):
        if item.given and item.at > end:
            raise ValueError(f"{name}.at: expected a time within the run (0 to {end:.2f} s), got {item.at} s")
    rl = scenario.relocalize
    if rl.given:
        real = scenario.real_workpiece_pose()
        q = real.rotation().ToQuaternion()
        probe = builder.AddNamedSystem("workpiece_probe", WorkpieceProbe(
            np.r_[scenario.workpiece_position, 1.0, 0.0, 0.0, 0.0], np.r_[real.translation(), q.w(), q.x(), q.y(),
                                                                            q.z()],
            rl.at, rl.noise, rl.seed, scenario.length_scale))
        for s in (al, geo):
            builder.Connect(probe.GetOutputPort("workpiece_pose"), s.GetInputPort("task_frame"))
        added.append(probe)
    gc = scenario.goal_change
    if gc.given:
        p0, q0 = skill.position.goal, skill.orientation.goal
        q1 = quat.multiply(quat.from_rotation_vector(np.asarray(gc.rotation, dtype=float)), q0)
        schedule = builder.AddNamedSystem("goal_change", GoalSchedule(
            (p0, q0, [scenario.force_scale]), (p0 + np.asarray(gc.offset, dtype=float), q1,
                                               [scenario.force_scale * gc.force_scale]), gc.at))
        for port, s in (("goal_position", al), ("goal_quaternion", geo), ("force_scale", frc)):
            builder.Connect(schedule.GetOutputPort(port), s.GetInputPort("goal"))
        added.append(schedule)
    return added


def add_material_removal(builder, station, scenario: Scenario, rollout: SkillRollout | None = None):
    """Add a :class:`MaterialRemoval` (named ``material_removal``) on the tool's contact, writing into the sink of
    :func:`geodmp_drake.removal_sinks.removal_sink` (which checks that a map covers ``rollout``'s path), every
    ``removal.period`` (0: the control period)."""
    from .removal import rpm_to_rad_s
    from .removal_sinks import removal_sink

    r = scenario.removal
    plant = station.plant
    removal = builder.AddNamedSystem("material_removal", MaterialRemoval(
        plant, station.tcp_frame.body(), rpm_to_rad_s(r.spindle_speed, "removal.spindle_speed"),
        removal_sink(scenario, rollout), r.period if r.period > 0.0 else scenario.control_period))
    builder.Connect(plant.get_contact_results_output_port(), removal.GetInputPort("contact_results"))
    builder.Connect(plant.get_state_output_port(), removal.GetInputPort("plant_state"))
    return removal
