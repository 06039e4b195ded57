"""Where a plant step of the full grinding diagram goes: each Python system's own thread CPU time, in place.

    PYTHONPATH=. python bench/step_profile.py [--out DIR] [--quick] [--start T0] [--end T1]

The chamfer diagram (``build_grinding_diagram(Scenario(), skill)``) is simulated to ``--start`` (default 4 s: in
contact, on the path), then to ``--end`` (default 10 s; ``--quick`` 6 s) in 0.25 s chunks, interleaved with the
pressed C++ baseline of ``bench/simulation_speed.py`` (kp 350, the calibrated gain of its last runs) over the same
span.  Every Python system's callbacks are wrapped and timed with ``time.thread_time`` (the process's own CPU time:
less sensitive to the shared machine's load than wall time), exclusive of the wrapped callbacks they evaluate;
the force sensor's read of the contact results, where the plant's contact solve of a control step runs, is timed
apart.  The wrappers cost time of their own: the absolute numbers are above an unwrapped run's, and a Python call
in place costs about twice what it costs in a loop (the contact solve between calls evicts its data from the
caches).  Table and JSON: us of thread CPU per 1 ms plant step.
"""
from __future__ import annotations

import collections
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402
import simulation_speed as SS  # noqa: E402

from pydrake.systems.analysis import Simulator  # noqa: E402

from geodmp_drake.diagram import build_grinding_diagram  # noqa: E402
from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.scenario import Scenario  # noqa: E402
from geodmp_drake.systems import (approach_supervisor, contact_force, geodesic_phase, impedance_controller,  # noqa: E402
                                  online_primitive, sensors)

BASELINE_KP = 350.0
CHUNK = 0.25  # [s] simulated per interleaved chunk
WRAPPED = {  # label -> (class, callbacks)
    "impedance controller": (impedance_controller.CartesianImpedanceController, ("_update",)),
    "primitives (3)": (online_primitive.OnlinePrimitiveSystem, ("_update",)),
    "force sensor (Python)": (contact_force.ToolContactForce, ("_calc_all", "_calc_normal")),
    "phase": (geodesic_phase.GeodesicPhase, ("_update",)),
    "approach": (approach_supervisor.ApproachSupervisor, ("_calc_pose", "_calc_velocity", "_calc_acceleration",
                                                         "_calc_force", "_calc_grinding")),
    "TCP pose": (sensors.TcpPoseSensor, ("_calc",)),
    "posture": (sensors.PostureReference, ("_calc",)),
}
CONTACT = "contact results read by the sensor (C++)"


class Timers:
    """Exclusive thread CPU time per label (nested wrapped calls are subtracted from their caller)."""

    def __init__(self):
        self.total, self.calls, self._stack = collections.defaultdict(float), collections.Counter(), []

    def wrap(self, label, fn):
        def timed(*args, **kwargs):
            self._stack.append(0.0)
            t0 = time.thread_time()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = time.thread_time() - t0
                self.total[label] += dt - self._stack.pop()
                self.calls[label] += 1
                if self._stack:
                    self._stack[-1] += dt
        return timed


class _TimedPort:
    def __init__(self, port, timers):
        self._port, self._eval = port, timers.wrap(CONTACT, port.Eval)

    def Eval(self, context):  # noqa: N802 (Drake's name)
        return self._eval(context)


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--start", type=float, default=4.0, help="simulated time [s] before the profiled span")
    ap.add_argument("--end", type=float, default=None, help="end of the profiled span [s] (default 10, quick 6)")
    args = ap.parse_args(argv)
    C.seed_everything()
    t_end = args.end if args.end is not None else (6.0 if args.quick else 10.0)
    if not (0.0 <= args.start < t_end):
        raise SystemExit(f"--start/--end: expected 0 <= start < end, got {args.start}, {t_end}")
    timers = Timers()
    for label, (cls, names) in WRAPPED.items():
        for name in names:
            setattr(cls, name, timers.wrap(label, getattr(cls, name)))
    init = contact_force.ToolContactForce.__init__

    def timed_init(self, *a, **k):
        init(self, *a, **k)
        self._contact_port = _TimedPort(self._contact_port, timers)
    contact_force.ToolContactForce.__init__ = timed_init

    scenario = Scenario()
    skill = skill_from_scenario(scenario)
    gd = build_grinding_diagram(scenario, skill)
    traj, _, path = SS.pressed_joint_trajectory(scenario, skill, gd.q0, gd.grinding_start, t_end + 1.0,
                                                SS.MATCHED_DEPTH)
    b = SS.build_baseline(scenario, traj, path["q"][0], BASELINE_KP)
    sims = []
    for diagram, plant, arm, q in ((gd.diagram, gd.plant, gd.station.iiwa, gd.q0),
                                   (b["diagram"], b["plant"], b["station"].iiwa, b["q_start"])):
        sim = Simulator(diagram)
        plant.SetPositions(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), arm, q)
        sim.Initialize()
        sim.AdvanceTo(args.start)
        sims.append(sim)
    timers.total.clear()
    timers.calls.clear()
    load = os.getloadavg()
    cpu, t = [0.0, 0.0], args.start
    while t < t_end - 1e-9:
        t = min(t_end, t + CHUNK)
        for i, sim in enumerate(sims):
            c0 = time.thread_time()
            sim.AdvanceTo(t)
            cpu[i] += time.thread_time() - c0
    steps = (t_end - args.start) / scenario.plant_config.time_step
    us = {label: 1e6 * v / steps for label, v in timers.total.items()}
    rows = [{"part": label, "us_per_step": v, "calls": timers.calls[label],
             "us_per_call": 1e6 * timers.total[label] / timers.calls[label]}
            for label, v in sorted(us.items(), key=lambda kv: -kv[1])]
    full, base = 1e6 * cpu[0] / steps, 1e6 * cpu[1] / steps
    rows.append({"part": "rest (the plant's other steps, C++ systems, loggers, the simulator)",
                 "us_per_step": full - sum(us.values()), "calls": None, "us_per_call": None})
    print(f"\nThread CPU per 1 ms plant step, {args.start:g}-{t_end:g} s of the chamfer (load {load} at the start)")
    print(C.table(rows, [("part", "part", ""), ("us_per_step", "us/step", ".1f"), ("calls", "calls", ""),
                         ("us_per_call", "us/call", ".1f")]))
    print(f"  full diagram (wrapped) {full:.1f} us/step; pressed C++ baseline {base:.1f} us/step; ratio {full / base:.2f}"
          " (the wrappers inflate the full diagram's cost; bench/simulation_speed.py measures the ratio unwrapped)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    C.write_json(out / "step_profile.json", {
        "benchmark": "step_profile", "quick": args.quick, "span_s": [args.start, t_end], "load_average": load,
        "baseline_kp": BASELINE_KP, "rows": rows, "full_us_per_step": full, "baseline_matched_us_per_step": base,
        "ratio_wrapped": full / base, "environment": C.environment()})
    print(f"  wrote {out / 'step_profile.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
