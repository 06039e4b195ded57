"""What the control chain costs on top of its own plant: the full chamfer diagram against that plant replayed.

    PYTHONPATH=. python bench/control_cost.py [--out DIR] [--quick] [--rounds R] [--start T0] [--end T1]

* ``full``: ``build_grinding_diagram(Scenario(), skill)`` (no meshcat), set up as ``simulate`` does.
* ``replay``: the same station (plant, scene graph, the per-step contact log of ``geodmp_drake.contact_log``) with
  no controller: the torques a full run applied, recorded from its control-period log, are fed back by a C++
  ``TrajectorySource`` (zero-order hold; each plant step gets the torque it got in the full run).  The motion and
  the contact are the full run's, bit for bit: the replay's contact log is compared with the full run's over the
  whole span, and the script fails (exit 1) if they differ anywhere.  So ``full - replay`` is what the control
  chain costs (the Python systems, the C++ systems between them, the control-period log), and ``replay`` is the
  plant and its contact at the full run's own motion.
* ``baseline_matched``: bench/simulation_speed.py's pressed C++ baseline (Drake's ``InverseDynamicsController`` on
  the pressed joint path, kp ``--kp``, default 350: the calibrated gain of that bench's runs).

Each round builds the three in fresh spawned processes (one diagram per heap), simulates them untimed to
``--start`` (default 3 s: in contact, on the path), then advances them in lockstep 0.25 s chunks to ``--end``
(default 9 s; ``--quick`` 5 s), which one goes first rotating, and sums each one's thread CPU
(``time.thread_time``).  Then, over the second after that span, ``full`` and ``replay`` (one after the other) step
one plant step per call and sum their CPU by the step's place in the control period (the step whose updates
happen 0, 1, ... plant steps after a control instant): where in a period the control chain's time goes.  That
second is another stretch of the path, with contact of its own cost: compare the two there with each other, not
with the totals.  Table and JSON (``control_cost.json``): us of thread CPU per 1 ms plant step.
"""
from __future__ import annotations

import gc
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402
import simulation_speed as SS  # noqa: E402

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import TrajectorySource  # noqa: E402
from pydrake.trajectories import PiecewisePolynomial  # noqa: E402

from geodmp_drake.contact_log import add_contact_log  # noqa: E402
from geodmp_drake.diagram import build_grinding_diagram  # noqa: E402
from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.scenario import Scenario  # noqa: E402
from geodmp_drake.station import add_grinding_station  # noqa: E402

CHUNK = 0.25  # [s] simulated per lockstep chunk
BY_STEP_SPAN = 1.0  # [s] stepped one plant step per call after the chunks
KINDS = ("full", "replay", "baseline_matched")


def recorded_torque(scenario: Scenario, skill, t_end: float):
    """(zero-order-hold torque trajectory, the full run's contact log (rows, samples)) of a full run to ``t_end``.

    The control-period log's sample at a control instant t_k is published before the updates at t_k, so it holds
    the torque computed at t_(k-1), which the plant applies on its steps from t_(k-1) + h to t_k (h the plant step);
    the breaks sit half a plant step before the first of those steps."""
    sim, gd = SS.full_simulator(scenario, skill, return_diagram=True)
    sim.Initialize()
    sim.AdvanceTo(t_end)
    log = gd.loggers["torque"].FindLog(sim.get_context())
    t, tau = log.sample_times(), log.data()
    period, h = scenario.control_period, scenario.plant_config.time_step
    breaks = np.r_[-1.0, t[1:] - period + 0.5 * h, t[-1] + 1.0]
    traj = PiecewisePolynomial.ZeroOrderHold(breaks, np.c_[tau, tau[:, -1]])
    return traj, np.asarray(gd.loggers["contact"].FindLog(sim.get_context()).data()).copy(), gd.q0


def replay_simulator(scenario: Scenario, traj, q0, add=None):
    """(Simulator, contact logger) of the station alone driven by ``traj`` (torques) from ``q0``; ``add(builder)``,
    if given, adds systems of its own before the diagram is built."""
    builder = DiagramBuilder()
    station = add_grinding_station(builder, scenario.tool, scenario.workpiece, scenario.real_workpiece_pose(),
                                   config=scenario.plant_config)
    source = builder.AddNamedSystem("recorded_torque", TrajectorySource(traj))
    builder.Connect(source.get_output_port(), station.plant.get_actuation_input_port(station.iiwa))
    log = add_contact_log(builder, station)
    if add is not None:
        add(builder)
    sim = Simulator(builder.Build())
    ApplySimulatorConfig(scenario.simulator_config, sim)
    plant = station.plant
    plant.SetPositions(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), station.iiwa, q0)
    return sim, log


def _worker(conn, kind: str, kp: float, start: float, t_end: float) -> None:
    """One diagram in a process of its own (a :class:`_common.Lockstep` worker): build, simulate to ``start``, say
    ready; ``("steps", t, n)`` answers with the CPU of advancing to t one plant step per call, summed by place in a
    period of n steps; ``("check",)`` with the replay's largest contact-log difference from the full run (None for
    the others)."""
    scenario = Scenario()
    skill = skill_from_scenario(scenario)
    h = scenario.plant_config.time_step
    reference, log = None, None
    if kind == "full":
        sim = SS.full_simulator(scenario, skill)
    elif kind == "replay":
        traj, reference, q0 = recorded_torque(scenario, skill, t_end)
        sim, log = replay_simulator(scenario, traj, q0)
    else:
        gd0 = build_grinding_diagram(scenario, skill)  # for its start posture and approach time
        traj, _, path = SS.pressed_joint_trajectory(scenario, skill, gd0.q0, gd0.grinding_start, t_end + 1.0,
                                                    SS.MATCHED_DEPTH)
        sim = SS.baseline_simulator(scenario, traj, path["q"][0], kp)
    sim.Initialize()
    sim.AdvanceTo(start)
    gc.collect()

    def steps(t: float, n: int) -> list:
        sums = [0.0] * n
        k = int(round(sim.get_context().get_time() / h))
        while (k + 1) * h <= t + 1e-12:
            c0 = time.thread_time()
            sim.AdvanceTo((k + 1) * h)
            sums[k % n] += time.thread_time() - c0
            k += 1
        return sums

    def check():
        if log is None:
            return None
        got = np.asarray(log.FindLog(sim.get_context()).data())
        m = got.shape[1]
        return float(np.max(np.abs(got - reference[:, :m]))) if reference.shape[1] >= m else float("inf")

    conn.send("ready")
    C.serve_lockstep(conn, sim, {"steps": steps, "check": check})


def one_round(k: int, kp: float, start: float, end: float, h: float, per_period: int) -> dict:
    """One round of fresh processes (``h`` the plant step [s], ``per_period`` plant steps per control period)."""
    with C.Lockstep(_worker, [(kind, kp, start, end + BY_STEP_SPAN) for kind in KINDS]) as ls:
        cpu = ls.advance(start, end, CHUNK, k)
        # one after the other: a second each
        by_step = {kind: ls.ask(i, ("steps", end + BY_STEP_SPAN, per_period)) for i, kind in enumerate(KINDS[:2])}
        deviation = ls.ask(1, ("check",))
    steps = round((end - start) / h)
    us = {kind: 1e6 * c / steps for kind, c in zip(KINDS, cpu)}
    by_steps = round(BY_STEP_SPAN / h) / per_period
    return {"round": k, "load_avg": SS.loadavg(), **{f"{kind}_us_per_step": v for kind, v in us.items()},
            "control_chain_us_per_step": us["full"] - us["replay"],
            "full_over_baseline": us["full"] / us["baseline_matched"],
            "replay_over_baseline": us["replay"] / us["baseline_matched"],
            "by_step_us": {kind: [1e6 * v / by_steps for v in sums] for kind, sums in by_step.items()},
            "replay_contact_log_max_deviation": deviation}


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=4, help="rounds of fresh processes (default 4; --quick 1)")
    ap.add_argument("--start", type=float, default=3.0, help="simulated time [s] before the timed span")
    ap.add_argument("--end", type=float, default=None, help="end of the timed span [s] (default 9, quick 5)")
    ap.add_argument("--kp", type=float, default=350.0, help="the pressed baseline's joint stiffness")
    args = ap.parse_args(argv)
    C.seed_everything()
    end = args.end if args.end is not None else (5.0 if args.quick else 9.0)
    rounds = 1 if args.quick else args.rounds
    if not (0.0 <= args.start < end) or rounds < 1:
        raise SystemExit(f"--start/--end/--rounds: expected 0 <= start < end and rounds >= 1, got {args.start}, "
                         f"{end}, {rounds}")
    if not (np.isfinite(args.kp) and args.kp > 0.0):
        raise SystemExit(f"--kp: expected a joint stiffness > 0, got {args.kp}")
    scenario = Scenario()
    per_period = round(scenario.control_period / scenario.plant_config.time_step)
    rows = []
    for k in range(rounds):
        rows.append(one_round(k, args.kp, args.start, end, scenario.plant_config.time_step, per_period))
        r = rows[-1]
        print(f"round {k}: full {r['full_us_per_step']:.0f}, replay {r['replay_us_per_step']:.0f}, baseline "
              f"{r['baseline_matched_us_per_step']:.0f} us/step (load {r['load_avg'][0]})", flush=True)
    med = {key: statistics.median(r[key] for r in rows) for key in (
        "full_us_per_step", "replay_us_per_step", "baseline_matched_us_per_step", "control_chain_us_per_step",
        "full_over_baseline", "replay_over_baseline")}
    by_step = {kind: [statistics.median(r["by_step_us"][kind][j] for r in rows) for j in range(per_period)]
               for kind in KINDS[:2]}
    deviation = max(r["replay_contact_log_max_deviation"] for r in rows)
    table = [{"what": "full diagram", "us": med["full_us_per_step"], "of_baseline": med["full_over_baseline"]},
             {"what": "replay: its plant and contact log on its own torques (C++ only)", "us": med["replay_us_per_step"],
              "of_baseline": med["replay_over_baseline"]},
             {"what": "the control chain (full - replay)", "us": med["control_chain_us_per_step"],
              "of_baseline": med["control_chain_us_per_step"] / med["baseline_matched_us_per_step"]},
             {"what": f"pressed C++ baseline (kp {args.kp:g})", "us": med["baseline_matched_us_per_step"],
              "of_baseline": 1.0}]
    print(f"\nThread CPU per 1 ms plant step, {args.start:g}-{end:g} s of the chamfer, medians of {rounds} rounds")
    print(C.table(table, [("what", "", ""), ("us", "us/step", ".1f"), ("of_baseline", "/ baseline", ".3f")]))
    places = ", ".join(f"{j}: {by_step['full'][j]:.0f} / {by_step['replay'][j]:.0f}" for j in range(per_period))
    print(f"  by place in the control period (updates j plant steps after a control instant), full / replay "
          f"us per step: {places}")
    print(f"  replay's contact log against the full run's: largest difference {deviation:.3g}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    C.write_json(out / "control_cost.json", {
        "benchmark": "control_cost", "quick": args.quick, "span_s": [args.start, end], "kp": args.kp,
        "rounds": rows, "medians": med, "by_step_median_us": by_step, "replay_contact_log_max_deviation": deviation,
        "environment": C.environment()})
    print(f"  wrote {out / 'control_cost.json'}")
    if deviation != 0.0:
        print("control_cost: the replay did not reproduce the full run's contact: its split says nothing",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
