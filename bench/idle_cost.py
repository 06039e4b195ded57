"""What idle systems cost a plant step: the replayed chamfer plant with N systems added that do nothing per step.

    PYTHONPATH=. python bench/idle_cost.py [--out DIR] [--quick] [--count N]

The plant of bench/control_cost.py's *replay* (the station and its per-step contact log driven by a full run's
recorded torques: the chamfer's real contact) is built several times, each with ``--count`` (default 13, the full
diagram's Python systems) systems added of one kind:

* ``python_state``: Python LeafSystems with one discrete state group each, no event;
* ``python_publish``: Python LeafSystems with a periodic publish event every control period that does nothing;
* ``python_update``: Python LeafSystems with a state group and a periodic discrete update that writes nothing;
* ``cpp_zoh``: Drake's C++ ``ZeroOrderHold`` at the control period, each fed by a ``ConstantVectorSource``;
* ``python_groups``: one Python LeafSystem holding ``--count`` discrete state groups;

plus the plant alone.  All are advanced one plant step per call, interleaved step by step in one process, over 3-7 s
of the chamfer (``--quick`` 3-4 s), and their thread CPU summed by the step's place in the control period: the
steps where the added systems have no event show what they cost by being there.  Table and JSON
(``idle_cost.json``): us per plant step, and the extra over the plant alone.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402
import control_cost as CC  # noqa: E402

from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import LeafSystem  # noqa: E402
from pydrake.systems.primitives import ConstantVectorSource, ZeroOrderHold  # noqa: E402

from geodmp_drake.runner import skill_from_scenario  # noqa: E402
from geodmp_drake.scenario import Scenario  # noqa: E402

START = 3.0  # [s] simulated before the timed span


class _Idle(LeafSystem):
    """``groups`` discrete state groups and, with ``event``, a periodic publish or discrete update that does
    nothing."""

    def __init__(self, groups: int, event: str | None, period: float):
        super().__init__()
        for _ in range(groups):
            self.DeclareDiscreteState(1)
        if event == "publish":
            self.DeclarePeriodicPublishEvent(period, 0.0, lambda context: None)
        elif event == "update":
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, lambda context, state: None)


def build(kind: str, count: int, scenario: Scenario, traj, q0) -> Simulator:
    """bench/control_cost.py's replay with ``count`` idle systems of ``kind``, simulated to START."""
    period = scenario.control_period

    def add(builder):
        if kind == "python_groups":
            builder.AddSystem(_Idle(count, None, period))
            return
        for _ in range(count if kind != "plant_alone" else 0):
            if kind == "cpp_zoh":
                zoh = builder.AddSystem(ZeroOrderHold(period, 1))
                builder.Connect(builder.AddSystem(ConstantVectorSource([0.0])).get_output_port(),
                                zoh.get_input_port())
            else:
                builder.AddSystem(_Idle(1 if kind != "python_publish" else 0,
                                        {"python_publish": "publish", "python_update": "update"}.get(kind), period))

    sim, _ = CC.replay_simulator(scenario, traj, q0, add)
    sim.Initialize()
    sim.AdvanceTo(START)
    return sim


KIND_NAMES = ("plant_alone", "python_state", "python_publish", "python_update", "cpp_zoh", "python_groups")


def main(argv=None) -> int:
    ap = C.parser(__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=13, help="systems added per diagram (default 13)")
    args = ap.parse_args(argv)
    if args.count < 1:
        raise SystemExit(f"--count: expected at least 1 system, got {args.count}")
    C.seed_everything()
    end = 4.0 if args.quick else 7.0
    scenario = Scenario()
    h = scenario.plant_config.time_step
    per_period = round(scenario.control_period / h)
    traj, _, q0 = CC.recorded_torque(scenario, skill_from_scenario(scenario), end)
    sims = {kind: build(kind, args.count, scenario, traj, q0) for kind in KIND_NAMES}
    cpu = {kind: np.zeros(per_period) for kind in sims}
    first, last = round(START / h) + 1, round(end / h)
    for k in range(first, last + 1):
        order = list(sims) if k % 2 else list(sims)[::-1]
        for kind in order:
            c0 = time.thread_time()
            sims[kind].AdvanceTo(k * h)
            cpu[kind][(k - 1) % per_period] += time.thread_time() - c0
    per_place = (last - first + 1) / per_period
    us = {kind: 1e6 * v / per_place for kind, v in cpu.items()}
    base = us["plant_alone"]
    rows = [{"kind": kind, "count": 0 if kind == "plant_alone" else args.count, "us_per_step": float(v.mean()),
             "extra_us_per_step": float(v.mean() - base.mean()),
             "extra_us_per_step_no_event": float(np.mean(v[1:per_period - 1] - base[1:per_period - 1])),
             "by_place_us": v.tolist()} for kind, v in us.items()]
    print(f"\nThread CPU per 1 ms plant step, {START:g}-{end:g} s of the replayed chamfer, {args.count} systems added")
    print(C.table(rows, [("kind", "added", ""), ("us_per_step", "us/step", ".1f"),
                         ("extra_us_per_step", "extra", ".1f"),
                         ("extra_us_per_step_no_event", "extra, steps with no event", ".1f")]))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    C.write_json(out / "idle_cost.json", {"benchmark": "idle_cost", "quick": args.quick, "count": args.count,
                                          "span_s": [START, end], "rows": rows, "environment": C.environment()})
    print(f"  wrote {out / 'idle_cost.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
