"""This checkout's chamfer diagram against another checkout's, in one process: same logs?  CPU per plant step?

    PYTHONPATH=. python bench/step_vs_ref.py --ref /path/to/other/checkout [--end 8] [--start 2] [--rounds 3]

The other checkout's package is copied to a temporary directory as ``geodmp_drake_ref`` (its relative imports make
it importable under that name; its models come along), both chamfer diagrams (``Scenario()``, the scenario's
skill) are simulated from 0 to ``--end`` s in alternating 0.25 s chunks (which one goes first alternates too), and
the thread CPU time (``time.thread_time``) of each after ``--start`` is summed.  Every log of the run
(``GrindingDiagram.loggers``) is compared element by element: the largest difference relative to the largest
magnitude of the reference's log.  Each round builds both diagrams afresh, which one first alternating by round
(of two identical diagrams, the one built second ran 1-2 % cheaper).  With ``--separate`` each round builds the two
in fresh spawned processes instead (one diagram per heap, each importing its own checkout's package; no build
order to alternate), advanced in the same lockstep chunks.  Table and JSON (``bench/results/step_vs_ref.json``):
the CPU ratio this / reference per round, and the logs' differences.
"""
from __future__ import annotations

import importlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

from pydrake.systems.analysis import Simulator  # noqa: E402

CHUNK = 0.25  # [s] simulated per interleaved chunk
REF = "geodmp_drake_ref"


def _build(package: str):
    diagram = importlib.import_module(package + ".diagram")
    runner = importlib.import_module(package + ".runner")
    scenario = importlib.import_module(package + ".scenario").Scenario()
    gd = diagram.build_grinding_diagram(scenario, runner.skill_from_scenario(scenario))
    sim = Simulator(gd.diagram)
    gd.plant.SetPositions(gd.plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), gd.station.iiwa, gd.q0)
    sim.Initialize()
    return gd, sim


def one_round(start: float, end: float, k: int) -> dict:
    # Which diagram is built first alternates by round too (the second one built runs ~1-2 % cheaper: memory).
    runs = [_build("geodmp_drake"), _build(REF)] if k % 2 == 0 else [_build(REF), _build("geodmp_drake")][::-1]
    load = os.getloadavg()
    cpu = C.advance_in_turn(C.timed_advance([sim for _, sim in runs]), 2, 0.0, end, CHUNK, k, count_after=start)
    diffs = _log_differences(*({name: gd.loggers[name].FindLog(sim.get_context()).data() for name in gd.loggers}
                               for gd, sim in runs))
    steps = (end - start) / runs[0][0].scenario.plant_config.time_step
    return {"load_average": load, "this_us_per_step": 1e6 * cpu[0] / steps, "ref_us_per_step": 1e6 * cpu[1] / steps,
            "ratio": cpu[0] / cpu[1], "logs": diffs}


def _log_differences(this_logs: dict, ref_logs: dict) -> dict:
    diffs = {}
    for name, this in this_logs.items():
        ref = ref_logs.get(name)
        if ref is None or this.shape != ref.shape:
            diffs[name] = {"identical": False, "relative": float("inf")}
            continue
        rel = float(np.abs(this - ref).max() / max(float(np.abs(ref).max()), 1e-300))
        diffs[name] = {"identical": bool(np.array_equal(this, ref)), "relative": rel}
    return diffs


def _separate_worker(conn, checkout: str) -> None:
    """The chamfer diagram of ``checkout``'s package in this process (a :class:`_common.Lockstep` worker);
    ``("logs",)`` answers with its logs, ``("time_step",)`` with its plant step [s]."""
    for name in [m for m in sys.modules if m == "geodmp_drake" or m.startswith("geodmp_drake.")]:
        del sys.modules[name]  # the bench's own imports came from this checkout; the worker's must be its own
    sys.path.insert(0, checkout)
    package = importlib.import_module("geodmp_drake")
    if not Path(package.__file__).resolve().is_relative_to(Path(checkout).resolve()):
        raise RuntimeError(f"geodmp_drake came from {package.__file__}, not from {checkout}")
    gd, sim = _build("geodmp_drake")
    conn.send("ready")
    C.serve_lockstep(conn, sim, {
        "logs": lambda: {name: np.asarray(lg.FindLog(sim.get_context()).data()).copy()
                         for name, lg in gd.loggers.items()},
        "time_step": lambda: gd.scenario.plant_config.time_step})


def separate_round(this: Path, ref: Path, start: float, end: float, k: int) -> dict:
    with C.Lockstep(_separate_worker, [(str(this),), (str(ref),)]) as ls:
        load = os.getloadavg()
        cpu = ls.advance(0.0, end, CHUNK, k, count_after=start)
        logs = [ls.ask(i, ("logs",)) for i in range(2)]
        steps = (end - start) / ls.ask(0, ("time_step",))
    return {"load_average": load, "this_us_per_step": 1e6 * cpu[0] / steps, "ref_us_per_step": 1e6 * cpu[1] / steps,
            "ratio": cpu[0] / cpu[1], "logs": _log_differences(*logs)}


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--ref", required=True, help="the other checkout (holding geodmp_drake/ and models/)")
    ap.add_argument("--start", type=float, default=2.0, help="CPU time summed after this simulated time [s]")
    ap.add_argument("--end", type=float, default=8.0, help="simulated time [s]")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--separate", action="store_true", help="each diagram in a fresh process of its own")
    args = ap.parse_args(argv)
    ref = Path(args.ref)
    if not (ref / "geodmp_drake").is_dir() or not (ref / "models").is_dir():
        raise SystemExit(f"--ref: expected a checkout holding geodmp_drake/ and models/, got {ref}")
    if not (0.0 <= args.start < args.end) or args.rounds < 1:
        raise SystemExit(f"--start/--end/--rounds: expected 0 <= start < end and rounds >= 1, "
                         f"got {args.start}, {args.end}, {args.rounds}")
    C.seed_everything()
    if args.separate:
        this = Path(__file__).resolve().parent.parent
        rounds = [separate_round(this, ref, args.start, args.end, k) for k in range(args.rounds)]
    else:
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(ref / "geodmp_drake", Path(tmp) / REF, ignore=shutil.ignore_patterns("__pycache__"))
            os.symlink((ref / "models").resolve(), Path(tmp) / "models")
            sys.path.insert(0, tmp)
            rounds = [one_round(args.start, args.end, k) for k in range(args.rounds)]
    worst = {name: max(r["logs"][name]["relative"] for r in rounds) for name in rounds[0]["logs"]}
    print(f"\nThread CPU per 1 ms plant step, {args.start:g}-{args.end:g} s of the chamfer, this checkout / {ref}")
    print(C.table([{"round": str(k + 1), "load": f"{r['load_average'][0]:.1f}", **r} for k, r in enumerate(rounds)],
                  [("round", "round", ""), ("load", "load", ""), ("this_us_per_step", "this us", ".1f"),
                   ("ref_us_per_step", "ref us", ".1f"), ("ratio", "ratio", ".4f")]))
    ratios = sorted(r["ratio"] for r in rounds)
    print(f"  median ratio {ratios[len(ratios) // 2]:.4f}")
    print("  logs, largest difference relative to the reference's largest magnitude: " +
          ", ".join(f"{name} {v:.3g}" for name, v in worst.items()))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    C.write_json(out / "step_vs_ref.json", {
        "benchmark": "step_vs_ref", "ref": str(ref), "separate": args.separate, "span_s": [args.start, args.end],
        "rounds": rounds,
        "median_ratio": ratios[len(ratios) // 2], "worst_relative_log_difference": worst,
        "environment": C.environment()})
    print(f"  wrote {out / 'step_vs_ref.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
