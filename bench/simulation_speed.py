"""Simulation speed of the full grinding diagram vs a C++-only baseline with the same plant and contact.

    PYTHONPATH=. python bench/simulation_speed.py [--out DIR] [--quick] [--repeats R] [--kp KP]

Measured in one process, interleaved (full, baseline, baseline_matched, no_contact, full, ...), after an untimed
warm-up round; medians are reported.  The machine has 2 cores and is shared, so the load average is recorded before
every run (``os.getloadavg()``) and the ratios (same process, same round) matter more than the absolute times.

* ``full``: ``build_grinding_diagram(Scenario(), skill)`` (no meshcat) and ``simulate(gd)`` -- the whole chamfer:
  approach, path at the scenario feed rate (phase stopping on), settle (``--quick``: ``simulate(gd, 4.0)``).  The
  wall time is ``SimulationResult.wall`` (``Simulator.AdvanceTo`` and the logs' conversion to arrays, which
  includes summarizing the per-step contact log, ``geodmp_drake.contact_log``); the build time is timed separately.
* ``full_removal``: the same with material removal on (``removal: {enabled: true}``: the ``MaterialRemoval``
  system on the chamfer's cross-sections every control period); ``full_removal / full`` is what removal adds to the
  full diagram's per-step cost (target <= 1.3).
* ``baseline``: the same station (``add_grinding_station(builder, "pen", "chamfer", scenario.workpiece_position,
  config=scenario.plant_config)``: 1 ms discrete plant, hydroelastic with fallback, lagged) driven by Drake's C++
  ``InverseDynamicsController`` (controller plant ``make_station_plant("pen", "none")``: 7 dofs, tool welded;
  kp = ``--kp`` (default 200), kd = 2 sqrt(kp), ki = 0) tracking a precomputed joint trajectory: the skill's
  execution at the scenario feed rate (``skill.execute(feed_rate, dt=0.02)``) with the TCP pushed 0.5 mm along the
  tool axis (TCP z) into the work, IK along it (``solve_tcp_path_ik``, warm-started from ``gd.q0``; poses its
  check refuses are re-solved with 3x tolerances, see the JSON notes), a
  ``PiecewisePolynomial.CubicShapePreserving`` of q(t) shifted by the full diagram's approach time
  (``gd.grinding_start``: the baseline holds the pressed start posture while the full diagram approaches) into a
  ``TrajectorySource(output_derivative_order=1)`` -> desired state (q, qdot).  The plant starts at the first IK
  posture; it is simulated for exactly the simulated span of the full run of the same round.  Contact is probed
  every 0.1 s on a clone of the context, outside the timed region (only the ``AdvanceTo`` calls are timed).
* ``baseline_matched``: the same, pressed 3.5 mm (ramped up from 0.5 mm during the hold) by a stiffer controller, so
  that its mean normal force along the path matches the full diagram's (the scenario's commanded force, about
  12.5 N; 0.5 mm gives < 1 N: the controller's Cartesian stiffness is only kp times the arm's effective mass, and
  pressing deeper than 3.5 mm at kp = 200 does not press harder: 9.6 / 8.8 / 8.8 N at 3.5 / 5 / 7 mm), to compare
  contact cost at the same contact load.  Its kp is calibrated before the timed rounds (untimed): two short runs at
  kp = 200 and 400, kp interpolated linearly to the target force, checked by a third run (``calibration`` in the
  JSON).
* ``no_contact``: the baseline with the workpiece removed (same trajectory, nothing to touch): separates the cost of
  hydroelastic contact from the cost of plant + controller.
* ``baseline_diagnostics`` (untimed, once each, after the timed rounds): the two pressing baselines plus the
  library's ``ToolContactForce`` and a 1 kHz ``VectorLogSink`` of its summary (the values the full diagram logs), to see
  whether the pen stays in contact on every step or bounces, and how far the TCP lags the commanded pressed path.

* ``chunked`` (after the timed rounds, as many rounds again, made even): ``full`` and ``baseline_matched`` built
  afresh (which one first alternates by round; the medians by which was built first are reported too: it moved
  the ratio by up to 10 %) and advanced in alternating 0.25 s chunks over the same span (which one goes first
  alternates by chunk), thread CPU summed per diagram: the ratio of the two diagrams' plant steps (``AdvanceTo`` only: the full
  run's log conversion, about 2 % of its run, is not in it) taken under the same machine conditions.  The shared
  machine's speed drifts by tens of percent within a minute, so whole runs measured 20 s apart (the rounds above)
  can disagree by 15 % from round to round; the chunked ratio is the steadier measure of the same target.

* ``separate`` (after those, as many rounds): ``full``, ``full_removal`` and ``baseline_matched`` each built in a
  fresh process of its own (``multiprocessing`` spawn: one diagram per heap, as in a user's run), the three
  advanced in lockstep 0.25 s chunks (which one goes first rotates), thread CPU per diagram.  This is the measure
  both targets (full / baseline_matched, full_removal / full) are judged on: it keeps the chunked ratio's same
  machine conditions without its build-order effect.

Per-step cost = wall / (simulated / plant time step) in us per 1 ms plant step.
"""
from __future__ import annotations

import dataclasses as dc
import gc
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator  # noqa: E402
from pydrake.systems.controllers import InverseDynamicsController  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource  # noqa: E402
from pydrake.trajectories import PiecewisePolynomial  # noqa: E402

from geodmp_drake.diagram import build_grinding_diagram  # noqa: E402
from geodmp_drake.grinding_metrics import grinding_metrics  # noqa: E402
from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.simulation import planned_duration, simulate  # noqa: E402
from geodmp_drake.scenario import Scenario  # noqa: E402
from geodmp_drake.station import add_grinding_station, make_station_plant  # noqa: E402
from geodmp_drake.tcp_ik import solve_tcp_ik, solve_tcp_path_ik  # noqa: E402
from geodmp_drake.systems.contact_force import ToolContactForce, tool_force_from_contact_results  # noqa: E402

PRESS_DEPTH = 5e-4  # [m] the commanded TCP path is pushed this far along the tool axis into the work
MATCHED_DEPTH = 3.5e-3  # [m] "baseline_matched": pressed this far (ramped up from PRESS_DEPTH during the hold)
CALIBRATION_KP = (200.0, 400.0)  # [1/s^2] "baseline_matched": two gains to interpolate the matched one from
QUICK_KP = 273.0  # [1/s^2] --quick: no calibration; 9.6 N at kp 200, 17.5 N at kp 400 -> 12.5 N
TRAJ_DT = 0.02  # [s] sampling of the skill's execution for the baseline's IK
HOLD_DT = 0.1  # [s] sampling of the (ramped) hold before the path
PROBE_PERIOD = 0.1  # [s] contact probes of the timed baseline runs
QUICK_DURATION = 4.0  # [s] simulated in --quick
RTF_TARGET = 2.0
CHUNK = 0.25  # [s] simulated per alternating chunk of the chunked ratio
RATIO_TARGET = 1.3  # full / baseline_matched per-step cost
REMOVAL_TARGET = 1.3  # full_removal / full per-step cost
# name -> (press depth [m], workpiece); every one tracks the same skill execution with the same controller
BASELINES = {"baseline": (PRESS_DEPTH, "chamfer"), "baseline_matched": (MATCHED_DEPTH, "chamfer"),
             "no_contact": (PRESS_DEPTH, "none")}  # baseline_matched's kp: calibrate_kp()


def loadavg() -> list[float]:
    return [round(v, 2) for v in os.getloadavg()]


def tool_axes(q: np.ndarray) -> np.ndarray:
    """TCP z axes (K, 3) of unit quaternions (K, 4) (w, x, y, z)."""
    w, x, y, z = q.T
    return np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


# ------------------------------------------------------------------------------------------------ baseline

def pressed_joint_trajectory(scenario: Scenario, skill, q_seed, t_offset: float, t_end: float, depth: float):
    """(PiecewisePolynomial q(t), IK time, path info) of the skill's execution pushed ``depth`` along the tool axis
    into the work, starting at ``t_offset`` (holding the start pose before); only the part up to ``t_end``
    (simulation time) is solved.  A depth beyond PRESS_DEPTH is reached by a smooth ramp during the hold (from
    0.2 s to ``t_offset`` - 0.2 s), so that the plant does not start deep inside the workpiece."""
    ex = skill.execute(feed_rate=scenario.feed_rate, dt=TRAJ_DT, max_angular_rate=scenario.max_angular_rate,
                       max_acceleration=scenario.max_acceleration)
    keep = ex.t + t_offset <= t_end + TRAJ_DT + 1e-9
    keep[:2] = True
    t = ex.t[keep] + t_offset
    quats = ex.quaternion[keep]
    d = np.full(len(t), depth)
    if depth > PRESS_DEPTH:
        th = np.arange(0.0, t_offset - 1e-9, HOLD_DT)
        a = np.clip((th - 0.2) / max(t_offset - 0.4, 1e-9), 0.0, 1.0)
        t = np.concatenate([th, t])
        quats = np.vstack([np.repeat(quats[:1], len(th), axis=0), quats])
        d = np.concatenate([PRESS_DEPTH + (depth - PRESS_DEPTH) * 0.5 * (1.0 - np.cos(np.pi * a)), d])
        p0 = np.vstack([np.repeat(ex.position[:1], len(th), axis=0), ex.position[keep]])
    else:
        p0 = ex.position[keep]
    p = p0 + d[:, None] * tool_axes(quats)
    st = make_station_plant("pen", "none")
    t0 = time.perf_counter()
    q, relaxed = path_ik(st, p, quats, q_seed)
    ik_s = time.perf_counter() - t0
    traj = PiecewisePolynomial.CubicShapePreserving(t, q.T, zero_end_point_derivatives=True)
    return traj, ik_s, {"poses": int(len(t)), "execution_duration_s": float(ex.t[-1]), "t": t, "q": q,
                        "p": p, "quaternion": quats, "relaxed_poses": relaxed, "depth": depth}


def path_ik(st, p, quats, q_seed, max_joint_step: float = 0.25):
    """IK along the path, warm-started, like ``solve_tcp_path_ik``; a pose that the library's check refuses with
    the default tolerances (0.1 mm, 1 mrad) is solved again with 3x those tolerances and its index returned.

    ``solve_tcp_path_ik`` alone fails on this path (see the JSON notes): SNOPT reports success with an orientation
    error of 1.04 mrad (tolerance 1 mrad) at poses 8-11 of the 20 ms execution, and ``_verify_ik`` allows 1 %."""
    try:
        return solve_tcp_path_ik(st.plant, st.tcp_frame, p, quats, q_seed), []
    except ValueError:
        pass
    out, relaxed, q_prev = np.empty((len(p), st.plant.num_positions())), [], np.asarray(q_seed, dtype=float)
    for k in range(len(p)):
        try:
            out[k] = solve_tcp_ik(st.plant, st.tcp_frame, p[k], quats[k], q_prev, q_nominal=q_seed)
        except ValueError:
            out[k] = solve_tcp_ik(st.plant, st.tcp_frame, p[k], quats[k], q_prev, q_nominal=q_seed,
                                  position_tolerance=3e-4, orientation_tolerance=3e-3)
            relaxed.append(k)
        if k and np.max(np.abs(out[k] - q_prev)) > max_joint_step:
            raise ValueError(f"IK: joint step > {max_joint_step} rad between poses {k - 1} and {k}")
        q_prev = out[k]
    return out, relaxed


def build_baseline(scenario: Scenario, traj, q_start, kp: float, *, workpiece: str = "chamfer",
                   contact_log: bool = False) -> dict:
    """The C++-only diagram: station + InverseDynamicsController + TrajectorySource (see the module docstring)."""
    builder = DiagramBuilder()
    station = add_grinding_station(builder, "pen", workpiece, scenario.workpiece_position,
                                   config=scenario.plant_config)
    plant = station.plant
    ctrl_station = make_station_plant("pen", "none")  # 7 dofs, the tool welded: the controller's model
    n = ctrl_station.plant.num_positions()
    kp_v = np.full(n, kp)
    idc = builder.AddNamedSystem("idc", InverseDynamicsController(
        ctrl_station.plant, kp_v, np.zeros(n), 2.0 * np.sqrt(kp_v), False))
    src = builder.AddNamedSystem("q_desired", TrajectorySource(traj, output_derivative_order=1))
    builder.Connect(plant.get_state_output_port(station.iiwa), idc.get_input_port_estimated_state())
    builder.Connect(src.get_output_port(), idc.get_input_port_desired_state())
    builder.Connect(idc.get_output_port_control(), plant.get_actuation_input_port(station.iiwa))
    loggers = {}
    if contact_log:
        sensor = builder.AddNamedSystem("tool_force_sensor", ToolContactForce(plant, station.tcp_frame))
        builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
        builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
        loggers["contact"] = LogVectorOutput(sensor.GetOutputPort("contact_summary"), builder, plant.time_step())
        loggers["state"] = LogVectorOutput(plant.get_state_output_port(station.iiwa), builder, 0.01)
    diagram = builder.Build()
    return {"diagram": diagram, "plant": plant, "station": station, "idc": idc, "loggers": loggers,
            "q_start": np.asarray(q_start), "ctrl_station": ctrl_station}


def contact_probe(b: dict, root_context) -> tuple[int, float]:
    """(number of tool contacts, normal force [N]) at the current state, evaluated on a clone of the context."""
    plant, station = b["plant"], b["station"]
    ctx = root_context.Clone()
    pctx = plant.GetMyContextFromRoot(ctx)
    results = plant.get_contact_results_output_port().Eval(pctx)
    body = station.tcp_frame.body()
    if "tool_geometries" not in b:
        b["tool_geometries"] = frozenset(plant.GetCollisionGeometriesForBody(body))
    force, count = tool_force_from_contact_results(results, b["tool_geometries"], body.index())
    axis = station.tcp_frame.CalcPoseInWorld(pctx).rotation().matrix()[:, 2]
    return count, float(force @ axis)


def run_baseline(b: dict, duration: float, *, probe: bool = True) -> dict:
    sim = Simulator(b["diagram"])
    ctx = sim.get_mutable_context()
    b["plant"].SetPositions(b["plant"].GetMyMutableContextFromRoot(ctx), b["station"].iiwa, b["q_start"])
    sim.Initialize()
    steps = int(round(duration / PROBE_PERIOD)) if probe else 1
    wall, cpu, probes = 0.0, 0.0, []
    gc.collect()
    for k in range(1, steps + 1):
        t_target = duration if k == steps else k * PROBE_PERIOD
        t0, c0 = time.perf_counter(), time.thread_time()
        sim.AdvanceTo(t_target)
        wall += time.perf_counter() - t0
        cpu += time.thread_time() - c0
        if probe:
            probes.append((ctx.get_time(), *contact_probe(b, ctx)))
    integ = sim.get_integrator()
    out = {"simulated_s": float(ctx.get_time()), "wall_s": wall, "cpu_s": cpu, "simulator_steps": int(sim.get_num_steps_taken()),
           "integrator_steps": int(integ.get_num_steps_taken()),
           "derivative_evaluations": int(integ.get_num_derivative_evaluations()), "ctx": ctx}
    if probe:
        arr = np.array(probes)
        out["probes"] = arr
    return out


def contact_stats(t: np.ndarray, in_contact: np.ndarray, normal: np.ndarray, t0: float, t1: float) -> dict:
    """Contact fraction, losses and normal-force statistics in [t0, t1]."""
    w = (t >= t0) & (t <= t1)
    c, f = in_contact[w] > 0.5, normal[w]
    if not w.any():
        return {}
    lost = np.flatnonzero(c[:-1] & ~c[1:])
    gaps, run = [], 0
    for v in c:
        if not v:
            run += 1
        elif run:
            gaps.append(run)
            run = 0
    if run:
        gaps.append(run)
    dt = float(np.median(np.diff(t[w]))) if w.sum() > 1 else float("nan")
    return {"window_s": [float(t0), float(t1)], "samples": int(w.sum()), "sample_period_s": dt,
            "contact_fraction": float(np.mean(c)), "contact_losses": int(len(lost)),
            "longest_gap_s": float(max(gaps) * dt) if gaps else 0.0,
            "normal_force_mean_N": float(np.mean(f)), "normal_force_min_N": float(np.min(f)),
            "normal_force_max_N": float(np.max(f)), "normal_force_std_N": float(np.std(f))}


def diagnostic_run(scenario, traj, path, kp: float, workpiece: str, span: float, t_path: tuple) -> dict:
    """Untimed: the baseline with a per-step contact log (ToolContactForce + VectorLogSink) and a state log."""
    b = build_baseline(scenario, traj, path["q"][0], kp, workpiece=workpiece, contact_log=True)
    t0 = time.perf_counter()
    r = run_baseline(b, span, probe=False)
    wall = time.perf_counter() - t0
    lc = b["loggers"]["contact"].FindLog(r["ctx"])
    tc, dc = lc.sample_times(), lc.data().T
    ls = b["loggers"]["state"].FindLog(r["ctx"])
    ts, xs = ls.sample_times(), ls.data().T
    q_des = np.array([traj.value(t).ravel() for t in ts])
    st = b["ctrl_station"]
    fk_ctx = st.plant.CreateDefaultContext()
    p_meas = []
    for q in xs[:, :7]:
        st.plant.SetPositions(fk_ctx, q)
        p_meas.append(st.tcp_frame.CalcPoseInWorld(fk_ctx).translation())
    p_meas = np.array(p_meas)
    p_des = C.sample_vectors(path["t"], path["p"], ts)
    axes_des = tool_axes(C.sample_quaternions(path["t"], path["quaternion"], ts))
    e = p_des - p_meas
    e_axis = np.einsum("ij,ij->i", e, axes_des)  # > 0: the TCP stays short of the commanded (pressed) point
    e_side = np.linalg.norm(e - axes_des * e_axis[:, None], axis=1)
    w = (ts >= t_path[0]) & (ts <= t_path[1])
    return {
        "press_depth_mm": 1e3 * path["depth"], "workpiece": workpiece, "span_s": r["simulated_s"], "wall_s": wall,
        "rtf_with_python_contact_logger": r["simulated_s"] / wall,
        "contact_whole_run_after_first_step": contact_stats(tc, dc[:, 4], dc[:, 0], 1e-3, r["simulated_s"]),
        "contact_during_path": contact_stats(tc, dc[:, 4], dc[:, 0], *t_path),
        "joint_tracking_error_max_rad": float(np.abs(xs[w, :7] - q_des[w]).max()),
        "tcp_short_of_command_along_axis_mm": {"mean": 1e3 * float(e_axis[w].mean()),
                                               "min": 1e3 * float(e_axis[w].min()),
                                               "max": 1e3 * float(e_axis[w].max())},
        "tcp_error_sideways_max_mm": 1e3 * float(e_side[w].max()),
        "integrator_steps": r["integrator_steps"], "derivative_evaluations": r["derivative_evaluations"],
    }


def target_force(scenario: Scenario, skill) -> float:
    """The full diagram's mean commanded normal force along the path [N] (it tracks it to < 1 % RMS)."""
    ex = skill.execute(feed_rate=scenario.feed_rate, dt=0.01, max_angular_rate=scenario.max_angular_rate,
                       max_acceleration=scenario.max_acceleration)
    return float(scenario.force_scale * np.mean(ex.force))


def pressing_force(scenario: Scenario, skill, gd0, kp: float, depth: float, span: float) -> float:
    """Mean normal force [N] of the pressed baseline (every 1 ms) from 0.5 s after the approach to ``span`` (the
    planned run: the force along the path varies)."""
    traj, _, path = pressed_joint_trajectory(scenario, skill, gd0.q0, gd0.grinding_start, span, depth)
    b = build_baseline(scenario, traj, path["q"][0], kp, contact_log=True)
    r = run_baseline(b, span, probe=False)
    lc = b["loggers"]["contact"].FindLog(r["ctx"])
    tc, f = lc.sample_times(), lc.data()[0]
    return float(np.mean(f[tc >= gd0.grinding_start + 0.5]))


def calibrate_kp(scenario: Scenario, skill, gd0, target: float, span: float) -> dict:
    """The controller gain whose MATCHED_DEPTH press gives a mean normal force of ``target`` [N]: linear between
    CALIBRATION_KP, checked by a third run."""
    k1, k2 = CALIBRATION_KP
    f1, f2 = (pressing_force(scenario, skill, gd0, k, MATCHED_DEPTH, span) for k in (k1, k2))
    kp = k1 + (target - f1) * (k2 - k1) / (f2 - f1) if f2 != f1 else k2
    kp = float(np.clip(kp, 0.5 * k1, 4.0 * k2))
    check = pressing_force(scenario, skill, gd0, kp, MATCHED_DEPTH, span)
    return {"target_force_N": target, "depth_mm": 1e3 * MATCHED_DEPTH, "kps": [k1, k2], "forces_N": [f1, f2],
            "kp": kp, "force_at_kp_N": check, "span_s": span}


# ------------------------------------------------------------------------------------------------------ main

def run_full(config: str, scenario: Scenario, skill, rnd: int, quick: bool) -> dict:
    """One timed run of the full diagram of ``scenario``: wall and thread CPU time, contact and tracking."""
    la = loadavg()
    gc.collect()
    t0 = time.perf_counter()
    gd = build_grinding_diagram(scenario, skill)
    build_s = time.perf_counter() - t0
    res = simulate(gd, QUICK_DURATION) if quick else simulate(gd)
    span = res.simulated
    row = {"round": rnd, "config": config, "load_avg": la, "build_s": build_s, "simulated_s": span,
           "wall_s": res.wall, "cpu_s": res.cpu}
    try:
        m = grinding_metrics(res, gd)
        row["contact_fraction_grinding"] = m["contact_fraction"]
        row["path_completed"] = m["path_completed"]
        row["force_rms_error_N"] = m["force_rms_error_N"]
    except ValueError:
        row["contact_fraction_grinding"] = None
    lc = res.logs["contact"]
    row["contact"] = contact_stats(res.logs["t_contact"], lc[:, 4], lc[:, 0], gd.grinding_start, span)
    if "material_removal" in gd.systems:
        row["removed_volume_mm3"] = 1e9 * float(gd.systems["material_removal"].sink.volume.sum())
    return row


def full_simulator(scenario: Scenario, skill, return_diagram: bool = False):
    """A Simulator of the full diagram of ``scenario``, set up as ``simulate`` does (not initialized); with
    ``return_diagram``, ``(simulator, GrindingDiagram)``."""
    gd = build_grinding_diagram(scenario, skill)
    sim = Simulator(gd.diagram)
    ApplySimulatorConfig(scenario.simulator_config, sim)
    gd.plant.SetPositions(gd.plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), gd.station.iiwa, gd.q0)
    return (sim, gd) if return_diagram else sim


def baseline_simulator(scenario: Scenario, traj, q_start, kp: float) -> Simulator:
    """A Simulator of the pressing baseline on ``traj`` from ``q_start`` (not initialized)."""
    b = build_baseline(scenario, traj, q_start, kp)
    sim = Simulator(b["diagram"])
    b["plant"].SetPositions(b["plant"].GetMyMutableContextFromRoot(sim.get_mutable_context()), b["station"].iiwa,
                            b["q_start"])
    return sim


def chunked_round(scenario: Scenario, skill, traj, q_start, kp: float, span: float, k: int) -> dict:
    """One round of the ``chunked`` ratio: a fresh full diagram and a fresh ``baseline_matched`` (which one is
    built first alternates by round: of two identical diagrams the one built second ran 1-2 % cheaper, see
    bench/step_vs_ref.py), advanced in alternating CHUNK pieces to ``span``; thread CPU per diagram."""
    la = loadavg()
    if k % 2 == 0:
        sims = [full_simulator(scenario, skill), baseline_simulator(scenario, traj, q_start, kp)]
    else:
        sims = [baseline_simulator(scenario, traj, q_start, kp), full_simulator(scenario, skill)][::-1]
    for sim in sims:
        sim.Initialize()
    gc.collect()
    cpu = C.advance_in_turn(C.timed_advance(sims), 2, 0.0, span, CHUNK, k)
    return {"round": k, "load_avg": la, "built_first": "full" if k % 2 == 0 else "baseline_matched",
            "simulated_s": span, "full_cpu_s": cpu[0], "baseline_matched_cpu_s": cpu[1], "ratio": cpu[0] / cpu[1]}


def _lockstep_worker(conn, which: str, kp: float, t_knots, q_knots, q_start) -> None:
    """A process of its own for one diagram (``full``, ``full_removal`` or ``baseline_matched``): build it, say
    ready, then advance to each time the parent sends and answer with that chunk's thread CPU; None ends it."""
    scenario = Scenario()
    if which == "baseline_matched":
        traj = PiecewisePolynomial.CubicShapePreserving(t_knots, q_knots.T, zero_end_point_derivatives=True)
        sim = baseline_simulator(scenario, traj, q_start, kp)
    else:
        skill = skill_from_scenario(scenario)
        if which == "full_removal":
            scenario = dc.replace(scenario, removal=dc.replace(scenario.removal, enabled=True))
        sim = full_simulator(scenario, skill)
    sim.Initialize()
    gc.collect()
    conn.send("ready")
    C.serve_lockstep(conn, sim)


SEPARATE = ("full", "full_removal", "baseline_matched")


def separate_round(path: dict, kp: float, span: float, k: int) -> dict:
    """One round of the ``separate`` ratios: the full diagram, the one with removal and ``baseline_matched`` each in
    a fresh process (a heap of its own, as in a user's run), advanced in lockstep CHUNK pieces, which one goes first
    rotating; thread CPU per diagram."""
    la = loadavg()
    with C.Lockstep(_lockstep_worker, [(which, kp, path["t"], path["q"], path["q"][0]) for which in SEPARATE]) as ls:
        cpu = ls.advance(0.0, span, CHUNK, k)
    out = {"round": k, "load_avg": la, "simulated_s": span}
    out.update({f"{name}_cpu_s": c for name, c in zip(SEPARATE, cpu)})
    out["ratio"] = out["full_cpu_s"] / out["baseline_matched_cpu_s"]
    out["removal_ratio"] = out["full_removal_cpu_s"] / out["full_cpu_s"]
    return out


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=None, help="interleaved rounds (default 3, quick 2; at least 2)")
    ap.add_argument("--kp", type=float, default=200.0, help="InverseDynamicsController kp [1/s^2] (kd = 2 sqrt(kp))")
    args = ap.parse_args(argv)
    C.seed_everything()
    clock = C.Stopwatch()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    repeats = max(2, args.repeats or (2 if args.quick else 3))
    load = {"start": loadavg()}

    scenario = Scenario()
    dt = scenario.plant_config.time_step
    t0 = time.perf_counter()
    skill = skill_from_scenario(scenario)
    fit_s = time.perf_counter() - t0
    gd0 = build_grinding_diagram(scenario, skill)
    planned = planned_duration(gd0)
    horizon = QUICK_DURATION if args.quick else planned * 1.5 + scenario.settle_time  # IK covers any extension
    if args.quick:  # the smoke test: no calibration runs, kp interpolated from the recorded calibration
        calibration = {"skipped": "quick", "kp": QUICK_KP, "force_at_kp_N": float("nan"),
                       "target_force_N": target_force(scenario, skill)}
    else:
        calibration = calibrate_kp(scenario, skill, gd0, target_force(scenario, skill), planned)
    kps = {name: args.kp for name in BASELINES}
    kps["baseline_matched"] = calibration["kp"]
    print(f"  baseline_matched: kp {calibration['kp']:.0f} for {calibration['force_at_kp_N']:.2f} N "
          f"(target {calibration['target_force_N']:.2f} N; {clock():.0f} s)", flush=True)
    trajs = {}
    for depth in sorted({d for d, _ in BASELINES.values()}):
        trajs[depth] = pressed_joint_trajectory(scenario, skill, gd0.q0, gd0.grinding_start, horizon, depth)
    path0 = trajs[PRESS_DEPTH][2]

    # untimed warm-up round (imports, first-call caches)
    simulate(gd0, 0.3)
    for name, (depth, wp) in BASELINES.items():
        traj, _, path = trajs[depth]
        run_baseline(build_baseline(scenario, traj, path["q"][0], kps[name], workpiece=wp), 0.3, probe=False)
    print(f"  setup done ({clock():.0f} s)", flush=True)

    grinding = dc.replace(scenario, removal=dc.replace(scenario.removal, enabled=True))
    simulate(build_grinding_diagram(grinding, skill), 0.3)  # its warm-up
    runs = []
    for rnd in range(repeats):
        # full Python stack, without and with material removal (which goes first alternates between rounds)
        fulls = (("full", scenario), ("full_removal", grinding))
        for config, sc in fulls if rnd % 2 == 0 else fulls[::-1]:
            runs.append(run_full(config, sc, skill, rnd, args.quick))
        span = next(r["simulated_s"] for r in runs if r["round"] == rnd and r["config"] == "full")
        # C++-only baselines over the same simulated span
        for name, (depth, wp) in BASELINES.items():
            traj, _, path = trajs[depth]
            la = loadavg()
            t0 = time.perf_counter()
            b = build_baseline(scenario, traj, path["q"][0], kps[name], workpiece=wp)
            build_s = time.perf_counter() - t0
            r = run_baseline(b, span, probe=True)
            pr = r.pop("probes")
            r.pop("ctx")
            row = {"round": rnd, "config": name, "load_avg": la, "build_s": build_s, "press_depth_mm": 1e3 * depth,
                   "workpiece": wp, **r}
            row["contact"] = contact_stats(pr[:, 0], (pr[:, 1] > 0).astype(float), pr[:, 2], gd0.grinding_start,
                                           span)
            runs.append(row)
        print(f"  round {rnd + 1}/{repeats} done ({clock():.0f} s, load {loadavg()})", flush=True)
    load["end_of_timed_rounds"] = loadavg()
    span_full = float(np.median([r["simulated_s"] for r in runs if r["config"] == "full"]))
    traj_m, _, path_m = trajs[MATCHED_DEPTH]
    chunked = []
    n_chunked = repeats + repeats % 2  # even: as many rounds with either diagram built first
    for rnd in range(n_chunked):
        chunked.append(chunked_round(scenario, skill, traj_m, path_m["q"][0], kps["baseline_matched"], span_full, rnd))
        print(f"  chunked round {rnd + 1}/{n_chunked} ({chunked[-1]['built_first']} built first): full / "
              f"baseline_matched {chunked[-1]['ratio']:.3f} ({clock():.0f} s, load {loadavg()})", flush=True)
    load["end_of_chunked_rounds"] = loadavg()
    separate = []
    for rnd in range(n_chunked):
        separate.append(separate_round(path_m, kps["baseline_matched"], span_full, rnd))
        print(f"  separate round {rnd + 1}/{n_chunked}: full / baseline_matched {separate[-1]['ratio']:.3f}, "
              f"full_removal / full {separate[-1]['removal_ratio']:.3f} ({clock():.0f} s, load {loadavg()})",
              flush=True)
    load["end_of_separate_rounds"] = loadavg()

    for r in runs:
        r["rtf"] = r["simulated_s"] / r["wall_s"]
        r["us_per_step"] = 1e6 * r["wall_s"] / (r["simulated_s"] / dt)
        r["cpu_us_per_step"] = 1e6 * r["cpu_s"] / (r["simulated_s"] / dt)

    def med(config, key):
        vals = [r[key] for r in runs if r["config"] == config and r.get(key) is not None]
        return float(np.median(vals)) if vals else None

    configs = ["full", "full_removal", *BASELINES]
    summary = []
    for config in configs:
        rs = [r for r in runs if r["config"] == config]
        cs = [r["contact"] for r in rs]
        summary.append({"config": config, "repeats": len(rs), "simulated_s": med(config, "simulated_s"),
                        "build_s": med(config, "build_s"), "wall_s": med(config, "wall_s"),
                        "rtf": med(config, "rtf"), "rtf_min": min(r["rtf"] for r in rs),
                        "rtf_max": max(r["rtf"] for r in rs), "us_per_step": med(config, "us_per_step"),
                        "cpu_us_per_step": med(config, "cpu_us_per_step"),
                        "contact_fraction": float(np.median([c["contact_fraction"] for c in cs])),
                        "normal_force_mean_N": float(np.median([c["normal_force_mean_N"] for c in cs]))})
    by = {s["config"]: s for s in summary}
    rounds = sorted({r["round"] for r in runs})

    def per_round(a, b_, key="us_per_step"):  # ratios within a round (closest in time), then their median
        vals = []
        for k in rounds:
            ra = next(r for r in runs if r["round"] == k and r["config"] == a)
            rb = next(r for r in runs if r["round"] == k and r["config"] == b_)
            vals.append(ra[key] / rb[key])
        return {"median": float(np.median(vals)), "rounds": vals}

    ratios = {
        "full_over_baseline_per_step": per_round("full", "baseline"),
        "full_removal_over_full_per_step": per_round("full_removal", "full"),
        "full_removal_over_full_per_step_cpu": per_round("full_removal", "full", "cpu_us_per_step"),
        "full_over_baseline_matched_per_step": per_round("full", "baseline_matched"),
        "baseline_over_no_contact_per_step": per_round("baseline", "no_contact"),
        # the same ratios on thread CPU time (time.thread_time over the same spans): what each run cost this
        # process; on a shared machine wall time also counts the time other processes held the cores
        "full_over_baseline_per_step_cpu": per_round("full", "baseline", "cpu_us_per_step"),
        "full_over_baseline_matched_per_step_cpu": per_round("full", "baseline_matched", "cpu_us_per_step"),
        "full_over_baseline_matched_separate_cpu": {"median": float(np.median([c["ratio"] for c in separate])),
                                                    "rounds": [c["ratio"] for c in separate]},
        "full_removal_over_full_separate_cpu": {"median": float(np.median([c["removal_ratio"] for c in separate])),
                                                "rounds": [c["removal_ratio"] for c in separate]},
        "full_over_baseline_matched_chunked_cpu": {
            "median": float(np.median([c["ratio"] for c in chunked])), "rounds": [c["ratio"] for c in chunked],
            "median_by_built_first": {first: float(np.median([c["ratio"] for c in chunked
                                                              if c["built_first"] == first]))
                                      for first in ("full", "baseline_matched")}},
        "contact_cost_us_per_step": {"0.5mm": by["baseline"]["us_per_step"] - by["no_contact"]["us_per_step"],
                                     "matched": by["baseline_matched"]["us_per_step"]
                                     - by["no_contact"]["us_per_step"]},
        # Not all Python: the full run's 12 N force-controlled contact also costs more than the baselines' (the
        # burr's contact query alone is ~124 us at its grinding states).
        "full_minus_baseline_us_per_step": {"vs_baseline": by["full"]["us_per_step"] - by["baseline"]["us_per_step"],
                                            "vs_baseline_matched": by["full"]["us_per_step"]
                                            - by["baseline_matched"]["us_per_step"]},
    }

    # untimed per-step contact diagnostics of the two pressing baselines, over the full runs' span
    span = by["full"]["simulated_s"]
    t_path = (gd0.grinding_start, min(gd0.grinding_start + path0["execution_duration_s"], span))
    diagnostics = {name: diagnostic_run(scenario, trajs[depth][0], trajs[depth][2], kps[name], wp, span, t_path)
                   for name, (depth, wp) in BASELINES.items() if wp != "none"}
    load["end"] = loadavg()

    cols = [("config", "config", ""), ("repeats", "n", "d"), ("simulated_s", "sim [s]", ".2f"),
            ("build_s", "build [s]", ".3f"), ("wall_s", "wall [s]", ".2f"), ("rtf", "RTF", ".2f"),
            ("rtf_min", "RTF min", ".2f"), ("rtf_max", "RTF max", ".2f"), ("us_per_step", "us/step", ".1f"),
            ("cpu_us_per_step", "CPU us/step", ".1f"), ("contact_fraction", "contact", ".3f"), ("normal_force_mean_N", "F_n [N]", ".2f")]
    print(f"\nSimulation speed (medians of {repeats} interleaved rounds; plant step {1e3 * dt:g} ms; load average "
          f"{load['start']} at start, {load['end_of_timed_rounds']} after the timed rounds)")
    print(C.table(summary, cols))
    rf = ratios["full_over_baseline_per_step"]
    print(f"  full / baseline per-step cost: {rf['median']:.2f}x (rounds {[round(v, 2) for v in rf['rounds']]}); "
          f"full / baseline_matched: {ratios['full_over_baseline_matched_per_step']['median']:.2f}x; "
          f"baseline / no_contact: {ratios['baseline_over_no_contact_per_step']['median']:.2f}x")
    print(f"  contact costs {ratios['contact_cost_us_per_step']['0.5mm']:.1f} us/step (0.5 mm) / "
          f"{ratios['contact_cost_us_per_step']['matched']:.1f} us/step (matched force); the full stack costs "
          f"{ratios['full_minus_baseline_us_per_step']['vs_baseline']:.1f} / "
          f"{ratios['full_minus_baseline_us_per_step']['vs_baseline_matched']:.1f} us/step more (Python systems and "
          f"its heavier 12 N contact)")
    rc, rcm = ratios["full_over_baseline_per_step_cpu"], ratios["full_over_baseline_matched_per_step_cpu"]
    print(f"  on thread CPU time: full / baseline {rc['median']:.2f}x (rounds {[round(v, 2) for v in rc['rounds']]}); "
          f"full / baseline_matched {rcm['median']:.2f}x (rounds {[round(v, 2) for v in rcm['rounds']]})")
    rch = ratios["full_over_baseline_matched_chunked_cpu"]
    print(f"  chunked (the two diagrams in alternating {CHUNK:g} s chunks, thread CPU, AdvanceTo only): full / "
          f"baseline_matched {rch['median']:.3f}x (rounds {[round(v, 3) for v in rch['rounds']]}; median "
          f"{rch['median_by_built_first']['full']:.3f}x with the full diagram built first, "
          f"{rch['median_by_built_first']['baseline_matched']:.3f}x with the baseline built first)")
    rse = ratios["full_over_baseline_matched_separate_cpu"]
    print(f"  separate (each diagram in a fresh process of its own, advanced in lockstep {CHUNK:g} s chunks, thread "
          f"CPU): full / baseline_matched {rse['median']:.3f}x (rounds {[round(v, 3) for v in rse['rounds']]})")
    print(f"  target full / baseline_matched <= {RATIO_TARGET:g}, on the separate ratio (the sequential rounds' "
          f"{rcm['median']:.2f}x moves with the machine between runs, the chunked one with the build order): "
          f"{'met' if rse['median'] <= RATIO_TARGET else 'NOT met'} ({rse['median']:.2f}x; baseline_matched kp "
          f"{calibration['kp']:.0f}: {calibration['force_at_kp_N']:.2f} N, target {calibration['target_force_N']:.2f} N)")
    rr, rrc = ratios["full_removal_over_full_per_step"], ratios["full_removal_over_full_per_step_cpu"]
    rrs = ratios["full_removal_over_full_separate_cpu"]
    print(f"  removal adds (full_removal / full, target <= {REMOVAL_TARGET:g}, on the separate ratio): "
          f"{rrs['median']:.3f}x (rounds {[round(v, 3) for v in rrs['rounds']]}): "
          f"{'met' if rrs['median'] <= REMOVAL_TARGET else 'NOT met'}; sequential rounds {rrc['median']:.2f}x on CPU "
          f"time (rounds {[round(v, 2) for v in rrc['rounds']]}), {rr['median']:.2f}x wall")
    print(f"  full RTF {by['full']['rtf']:.2f} (target >= {RTF_TARGET:g}: "
          f"{'met' if by['full']['rtf'] >= RTF_TARGET else 'NOT met'}); build {by['full']['build_s']:.2f} s "
          f"(skill fit {fit_s:.3f} s, baseline IK of {path0['poses']} poses {trajs[PRESS_DEPTH][1]:.1f} s)")
    for name, dg in diagnostics.items():
        cp = dg["contact_during_path"]
        print(f"  {name} on every 1 ms step along the path: contact {cp['contact_fraction']:.4f}, "
              f"{cp['contact_losses']} losses, longest gap {1e3 * cp['longest_gap_s']:.0f} ms, F_n "
              f"{cp['normal_force_mean_N']:.2f} N (min {cp['normal_force_min_N']:.3f}, max "
              f"{cp['normal_force_max_N']:.2f}); TCP short of the command by "
              f"{dg['tcp_short_of_command_along_axis_mm']['mean']:.2f} mm of {dg['press_depth_mm']:g} mm")
    fc = [r["contact"] for r in runs if r["config"] == "full"][0]
    print(f"  full from grinding start, every 1 ms: contact {fc['contact_fraction']:.4f}, "
          f"{fc['contact_losses']} losses, F_n {fc['normal_force_mean_N']:.2f} N "
          f"(min {fc['normal_force_min_N']:.2f}, max {fc['normal_force_max_N']:.2f})")

    result = {
        "benchmark": "simulation_speed", "quick": args.quick,
        "config": {"scenario": "Scenario() (chamfer, pen, 1 ms hydroelastic_with_fallback + lagged, control period "
                               f"{scenario.control_period} s)", "repeats": repeats,
                   "plant_time_step_s": dt, "planned_duration_s": planned,
                   "baseline": {"controller": "InverseDynamicsController (C++)", "kp": kps,
                                "kd": "2 sqrt(kp)", "ki": 0.0,
                                "press_depth_m": {k: d for k, (d, _) in BASELINES.items()},
                                "trajectory": "PiecewisePolynomial.CubicShapePreserving",
                                "ik_poses": {f"{1e3 * d:g}mm": tr[2]["poses"] for d, tr in trajs.items()},
                                "ik_dt_s": TRAJ_DT,
                                "ik_s": {f"{1e3 * d:g}mm": tr[1] for d, tr in trajs.items()},
                                "ik_poses_with_3x_tolerance": {f"{1e3 * d:g}mm": tr[2]["relaxed_poses"]
                                                               for d, tr in trajs.items()},
                                "path_start_s": gd0.grinding_start, "path_end_s": t_path[1],
                                "continuous_states": 7, "probe_period_s": PROBE_PERIOD},
                   "full_continuous_states": int(gd0.diagram.num_continuous_states()),
                   "skill_fit_s": fit_s},
        "load_average": load,
        "summary": summary,
        "ratios": ratios,
        "calibration": calibration,
        "targets": {"full_rtf_ge_2": {"rtf": by["full"]["rtf"], "met": by["full"]["rtf"] >= RTF_TARGET},
                    **{name: {"ratio": ratios[key]["median"], "met": ratios[key]["median"] <= limit}
                       for name, key, limit in (
                           ("full_over_baseline_matched_le_1.3_sequential_wall", "full_over_baseline_matched_per_step",
                            RATIO_TARGET),
                           ("full_removal_over_full_le_1.3_cpu", "full_removal_over_full_per_step_cpu",
                            REMOVAL_TARGET),
                           ("full_removal_over_full_le_1.3_separate_cpu", "full_removal_over_full_separate_cpu",
                            REMOVAL_TARGET),
                           ("full_over_baseline_matched_le_1.3_sequential_cpu",
                            "full_over_baseline_matched_per_step_cpu", RATIO_TARGET),
                           ("full_over_baseline_matched_le_1.3_separate_cpu", "full_over_baseline_matched_separate_cpu",
                            RATIO_TARGET),
                           ("full_over_baseline_matched_le_1.3_chunked_cpu", "full_over_baseline_matched_chunked_cpu",
                            RATIO_TARGET))}},
        "chunked": chunked,
        "separate": separate,
        "baseline_diagnostics": diagnostics,
        "runs": runs,
        "notes": [
            "The target full / baseline_matched <= 1.3 is judged on the separate ratio (each diagram in a fresh "
            "process of its own, the two advanced in lockstep 0.25 s chunks): on the shared machine the speed "
            "drifts by tens of percent between the sequential rounds' whole runs, which put the same two diagrams "
            "anywhere from 0.95x to 1.46x in one run of this bench, and within one process the chunked ratio moved "
            "by up to 10 % with which diagram was built first.",
            "Interleaved rounds (full and full_removal, alternating which goes first, then baseline, "
            "baseline_matched, no_contact) in one process after an untimed "
            "warm-up; "
            "medians. Ratios of per-step cost are taken within each round, then the median.",
            "Wall = Simulator.AdvanceTo (simulate()'s own timer for the full diagram, which also covers the logs' "
            "conversion to arrays, the per-step contact log's summary included; the sum of the timed "
            "AdvanceTo chunks for the baselines, whose 0.1 s contact probes on a context clone are not timed).",
            "baseline: the skill's path pressed 0.5 mm along the tool axis (light contact, < 1 N with kp = 200: "
            "the IDC's Cartesian stiffness is only kp x the arm's effective mass). baseline_matched: pressed deeper "
            "(ramped during the hold; depth calibrated, see 'calibration') for the full diagram's mean commanded "
            "force, so that contact cost is compared at the same contact load.",
            "InverseDynamicsController contains a PidController whose integral (7 continuous states) exists even "
            "with ki = 0, so the baselines are integrated by the default RK3 between the plant's 1 ms discrete "
            "updates (see integrator_steps/derivative_evaluations); the full diagram has no continuous state.",
            "Contact of the baselines: 'contact' in runs/summary = 0.1 s probes from the end of the full diagram's "
            "approach; baseline_diagnostics = every 1 ms step (ToolContactForce + VectorLogSink, untimed runs). "
            "The plant's contact-results port is sampled (it reports the last step), so t = 0 shows no contact.",
            "Library issue met here: geodmp_drake.station.solve_tcp_path_ik(make_station_plant('pen').plant, tcp, "
            "ex.position[:12], ex.quaternion[:12], gd.q0) with ex = skill.execute(0.02, dt=0.02) raises at pose 8 "
            "although SNOPT reports success (orientation error 1.04 mrad vs 1 mrad tolerance; _verify_ik allows "
            "1 %), so this benchmark re-solves such poses with 3x tolerances (ik_poses_with_3x_tolerance).",
        ],
        "environment": C.environment(),
    }
    C.write_json(out / "simulation_speed.json", result)
    print(f"  wrote {out / 'simulation_speed.json'} ({clock():.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
