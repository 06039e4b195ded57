"""build_grinding_diagram: phase -> primitives -> approach -> impedance controller -> iiwa14 plant (hydroelastic).

    skill = skill_from_scenario(scenario)
    gd = build_grinding_diagram(scenario, skill)
    result = simulate(gd)

Systems are named (``phase``, ``al_dmp``, ``geo_dmp``, ``force_rbf``, ``posture``, ``approach``,
``impedance_controller``, ``tool_force_sensor``, ``tcp_pose``, ``plant``, ``scene_graph``) and every log is a
``VectorLogSink`` found by name in :attr:`GrindingDiagram.loggers`.  Before anything is simulated, inverse
kinematics checks that the whole rollout is reachable (``ValueError`` otherwise) and gives the initial posture and
the null-space posture along the path.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, Multiplexer
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role

from . import quaternion as quat
from .demonstration import Demonstration, read_csv
from .scenario import Scenario
from .skill import GrindingSkill, SkillRollout
from .station import add_grinding_station, make_station_plant, nominal_posture, solve_tcp_ik, solve_tcp_path_ik
from .surface import SurfaceModel
from .synthetic import chamfer_demonstration, surface_demonstrations
from .systems.impedance_controller import ApproachSupervisor, add_impedance_control
from .systems.phase import GeodesicPhase
from .systems.primitives import AlDmpSystem, ForceRbfSystem, GeoDmpSystem
from .systems.sensors import PostureReference, TcpPoseSensor, ToolPush

__all__ = ["GrindingDiagram", "SimulationResult", "build_grinding_diagram", "simulate", "skill_from_scenario",
           "demonstration_from_scenario", "surface_from_scenario"]


def demonstration_from_scenario(scenario: Scenario, surface: SurfaceModel | None = None) -> Demonstration:
    """The demonstration the scenario's skill learns.

    * ``synthetic_chamfer``: the synthetic chamfer pass at the workpiece position;
    * with ``surface_path`` (``synthetic_surface`` or a CSV): the path from ``surface_path.start`` to ``.goal`` on the
      surface encoded from the demonstrations (:func:`surface_from_scenario`), timed at ``feed_rate``;
    * else the single demonstration of the CSV file.

    ``surface``: the scenario's surface already encoded (:func:`surface_from_scenario`), to plan several paths on
    one encoding; None encodes it here.
    """
    if scenario.surface_path.given or scenario.demonstration == "synthetic_surface":
        scenario.validate()  # surface_path is required and checked there
        model = surface if surface is not None else surface_from_scenario(scenario)[1]
        return _surface_path(model, scenario)
    if scenario.demonstration == "synthetic_chamfer":
        return chamfer_demonstration(scenario.demo_rate, seed=scenario.demo_seed, origin=scenario.workpiece_position)
    demos = read_csv(scenario.demonstration)
    if len(demos) != 1:
        raise ValueError(f"demonstration: expected one demonstration in {scenario.demonstration}, got {len(demos)} "
                         f"(several demonstrations of a surface need surface_path: {{start: [x, y], goal: [x, y]}})")
    return demos[0]


def surface_from_scenario(scenario: Scenario) -> tuple[list[Demonstration], SurfaceModel]:
    """The demonstrations of a surface scenario and the :class:`~geodmp_drake.surface.SurfaceModel` fitted to them:
    ``synthetic_surface`` = ``surface_model.passes`` raster passes over the panel at ``workpiece_position``
    (``demo_rate``, ``demo_seed``), else every demonstration of the CSV file."""
    enc = scenario.surface_model
    if scenario.demonstration == "synthetic_surface":
        demos = surface_demonstrations(enc.passes, scenario.demo_rate, seed=scenario.demo_seed,
                                       panel=scenario.surface_panel)
    elif scenario.demonstration == "synthetic_chamfer":
        raise ValueError("demonstration: expected synthetic_surface or a CSV of surface demonstrations for a surface "
                         "encoding, got synthetic_chamfer")
    else:
        demos = read_csv(scenario.demonstration)
    try:
        model = SurfaceModel(grid=tuple(int(n) for n in enc.grid), width=enc.width, radius=enc.radius).fit(demos)
    except ValueError as exc:
        raise ValueError(f"surface_model: the demonstrations in {scenario.demonstration} cannot be encoded: {exc}") \
            from None
    return demos, model


def _surface_path(model: SurfaceModel, scenario: Scenario) -> Demonstration:
    """``model.path`` between the scenario's surface points; its errors name the scenario fields."""
    sp = scenario.surface_path
    try:
        return model.path(sp.start, sp.goal, feed_rate=scenario.feed_rate)
    except ValueError as exc:
        msg = str(exc)
        for field, name in (("A/B", "surface_path"), ("A", "surface_path.start"), ("B", "surface_path.goal")):
            if msg.startswith(field + ":"):
                raise ValueError(name + msg[len(field):]) from None
        raise ValueError(f"surface_path: {msg}") from None


def skill_from_scenario(scenario: Scenario, surface: SurfaceModel | None = None) -> GrindingSkill:
    """The skill fitted to :func:`demonstration_from_scenario` (``surface``: see there)."""
    return GrindingSkill(scenario.n_basis, length_scale=scenario.length_scale).fit(
        demonstration_from_scenario(scenario, surface))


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


@dataclass
class SimulationResult:
    """Logs as arrays (one entry per logger, shape (T, n), sampled at ``t``; ``contact`` at ``t_contact``), the
    simulated and wall-clock time and the real-time factor."""

    logs: dict
    simulated: float
    wall: float
    html: str | None = None

    @property
    def real_time_factor(self) -> float:
        return self.simulated / self.wall if self.wall > 0 else float("inf")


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
                           time_driven: bool = False) -> GrindingDiagram:
    """Wire the grinding diagram for ``scenario`` and a fitted ``skill`` (see the module docstring).

    ``meshcat``: a Meshcat instance to visualize in (live and/or recorded); None builds no visualizer.
    ``time_driven``: run the phase on the clock (no phase stopping), the comparison case of the
    synchronization tests.
    """
    scenario.validate()
    if not skill.fitted:
        raise ValueError("skill: expected a fitted GrindingSkill, got one without fit()")
    ro = skill.rollout()
    q0, sig_path, q_path = _ik_path(scenario, ro)

    builder = DiagramBuilder()
    real_pose = np.add(scenario.workpiece_position, scenario.workpiece_error)
    # The model is at workpiece_position, the real part at + workpiece_error: the simulation holds the real one.
    station = add_grinding_station(builder, scenario.tool, scenario.workpiece, real_pose, config=scenario.plant_config)
    plant = station.plant
    a = scenario.approach
    approach = builder.AddNamedSystem("approach", ApproachSupervisor(
        standoff=a.offset, hold_time=a.hold_time, approach_time=a.close_time, ramp_time=a.force_ramp_time,
        preload_depth=a.preload_depth))
    stop = np.inf if time_driven else scenario.stop_distance
    integrator = skill.phase_integrator(ro, scenario.feed_rate, scenario.max_angular_rate, scenario.max_acceleration,
                                        stop)
    phase = builder.AddNamedSystem("phase", GeodesicPhase(ro, integrator, scenario.length_scale,
                                                          period=scenario.control_period,
                                                          start_time=approach.grinding_start_time))
    al = builder.AddNamedSystem("al_dmp", AlDmpSystem(ro))
    geo = builder.AddNamedSystem("geo_dmp", GeoDmpSystem(ro))
    frc = builder.AddNamedSystem("force_rbf", ForceRbfSystem(ro, scenario.force_scale))
    posture = builder.AddNamedSystem("posture", PostureReference(sig_path, q_path))
    for s in (al, geo, frc, posture):
        builder.Connect(phase.GetOutputPort("phase"), s.GetInputPort("phase"))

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
    builder.Connect(vel_mux.get_output_port(), approach.GetInputPort("reference_velocity"))
    builder.Connect(acc_mux.get_output_port(), approach.GetInputPort("reference_acceleration"))
    builder.Connect(frc.GetOutputPort("force"), approach.GetInputPort("reference_force"))

    controller, sensor = add_impedance_control(builder, station, q_path[0], scenario.gains, period=scenario.control_period)
    for name in ("desired_pose", "desired_velocity", "desired_acceleration", "desired_force"):
        builder.Connect(approach.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(posture.GetOutputPort("nominal_posture"), controller.GetInputPort("nominal_posture"))
    builder.Connect(al.GetOutputPort("tangent"), controller.GetInputPort("path_tangent"))
    tcp = builder.AddNamedSystem("tcp_pose", TcpPoseSensor(plant, station.tcp_frame))
    builder.Connect(plant.get_body_poses_output_port(), tcp.GetInputPort("body_poses"))
    builder.Connect(tcp.GetOutputPort("tcp_pose"), phase.GetInputPort("tcp_pose"))
    if scenario.push.duration > 0.0:
        push = builder.AddNamedSystem("push", ToolPush(plant, station.tcp_frame, scenario.push.start,
                                                        scenario.push.duration, scenario.push.force))
        builder.Connect(push.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())

    # Logs at the control period, except the contact summary (normal force, force in world, in-contact flag),
    # which is logged at every plant step so that contact is checked on every step.
    slow = scenario.control_period
    loggers = {name: LogVectorOutput(port, builder, period) for name, port, period in (
        ("phase", phase.GetOutputPort("phase"), slow),
        ("tracking_error", phase.GetOutputPort("tracking_error"), slow),
        ("desired_pose", approach.GetOutputPort("desired_pose"), slow),
        ("desired_force", approach.GetOutputPort("desired_force"), slow),
        ("measured_pose", tcp.GetOutputPort("tcp_pose"), slow),
        ("measured_force", sensor.GetOutputPort("normal_force"), slow),
        ("torque", controller.GetOutputPort("iiwa_torque"), slow),
        ("contact", sensor.GetOutputPort("contact_summary"), plant.time_step()),
    )}
    for name, lg in loggers.items():
        lg.set_name(f"log_{name}")

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, station.scene_graph, meshcat,
            MeshcatVisualizerParams(publish_period=scenario.visualization.publish_period, role=Role.kIllustration))
        ContactVisualizer.AddToBuilder(builder, plant, meshcat,
                                       ContactVisualizerParams(publish_period=scenario.visualization.publish_period,
                                                               newtons_per_meter=200.0))
    diagram = builder.Build()
    diagram.set_name("grinding")
    systems = {s.get_name(): s for s in (phase, al, geo, frc, posture, approach, controller, sensor, tcp)}
    return GrindingDiagram(diagram, plant, station, systems, loggers, ro, skill, scenario, q0, q_path,
                           approach.grinding_start_time, meshcat, visualizer)


def planned_duration(gd: GrindingDiagram) -> float:
    """Approach + the path at the commanded feed (offline time parametrization) + settle time."""
    sc = gd.scenario
    if sc.duration > 0.0:
        return sc.duration
    t = gd.skill.phase_times(gd.rollout, sc.feed_rate, sc.max_angular_rate, sc.max_acceleration)
    return gd.grinding_start + float(t[-1]) + sc.settle_time


def simulate(gd: GrindingDiagram, duration: float | None = None, *, record: bool = False,
             max_extension: float = 0.5) -> SimulationResult:
    """Simulate from the IK start posture.

    With ``duration=None`` the run lasts :func:`planned_duration`, extended (in steps of 0.5 s, by at most
    ``max_extension`` x the planned time) while the phase has not reached the end: phase stopping makes a
    disturbed run slower than planned.  The settle time is then added after the phase ends.
    """
    fixed = duration is not None or gd.scenario.duration > 0.0
    duration = planned_duration(gd) if duration is None else float(duration)
    if not np.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration: expected a finite time > 0 s, got {duration}")
    sim = Simulator(gd.diagram)
    ctx = sim.get_mutable_context()
    gd.plant.SetPositions(gd.plant.GetMyMutableContextFromRoot(ctx), gd.station.iiwa, gd.q0)
    if record and gd.meshcat is not None:
        gd.visualizer.StartRecording(set_transforms_while_recording=False)
    sim.Initialize()
    phase = gd.systems["phase"]
    phase_ctx = phase.GetMyContextFromRoot(ctx)
    t0 = time.perf_counter()
    sim.AdvanceTo(duration)
    if not fixed:
        limit = duration * (1.0 + max_extension)
        while phase.GetOutputPort("phase").Eval(phase_ctx)[0] < 1.0 and ctx.get_time() < limit:
            sim.AdvanceTo(ctx.get_time() + 0.5)
        if ctx.get_time() > duration:
            sim.AdvanceTo(ctx.get_time() + gd.scenario.settle_time)
    wall = time.perf_counter() - t0
    html = None
    if record and gd.meshcat is not None:
        gd.visualizer.StopRecording()
        gd.visualizer.PublishRecording()
        html = gd.meshcat.StaticHtml()
    logs = {}
    for name, lg in gd.loggers.items():
        log = lg.FindLog(ctx)
        logs[name] = log.data().T.copy()
        key = "t_contact" if name == "contact" else "t"
        logs.setdefault(key, log.sample_times().copy())
    for name, arr in logs.items():
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"simulation: the log {name!r} holds non-finite values (the controller diverged)")
    return SimulationResult(logs, float(ctx.get_time()), wall, html)


def make_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost (a free port unless given)."""
    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    return Meshcat(params)
