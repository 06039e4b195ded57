#!/usr/bin/env python3
"""The coating's removal replayed on other parameters: pad stiffness, k_p, the passes' overlap.

    PYTHONPATH=. python bench/coating_study.py --runs DIR [--force-cap N ...] [--out bench/results]

``DIR`` is an output of ``geodmp-drake experiment surface`` (its ``tool_<mode>.npz``: every removal step's tool
motion and the simulated contact's force, pass by pass, and ``dose_<mode>.npz``: the passes' footprint).  The
simulated contact runs on the bare panel, so it does not depend on the coating's parameters: replaying the steps
through :class:`geodmp_drake.coating_contact.CoatingSink` with other parameters is what the experiment would give
with them (checked: the experiment's own parameters reproduce its map).  Rows: the pad's foundation stiffness K,
the paint's k_p (the putty's kept at a fifth of it): 6e-9 (one pass clears the paint along its centre line), and the
process plan's (:func:`plan_k_p`: the dose the 13 passes deliver per unit area removes the left half's 2 mm once,
with a 25 % margin), the passes ground (all 13, or a1-a7 only: the a passes are 16.7 mm apart, the b passes 30 mm, with a
60 mm disc), and the disc's dwell at a pass's ends (``trimmed`` as the experiment grinds it: set down on the move
and lifted off at the stop, :func:`geodmp_drake.coating_contact.trim_dwell`; or ``kept``: standing pressed and
spinning at both ends as simulated); ``--force-cap``: the experiment's parameters with every step's force capped
(how much a contact spike of the simulation grinds).  Prints paint removed / putty worn (share of the footprint
of the passes ground), per half, and the dose the passes deliver per unit area; writes ``coating_study.json``.
"""
from __future__ import annotations

import dataclasses as dc
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment, parser, table, write_json  # noqa: E402


def plan_k_p(scenario, margin: float = 1.25) -> dict:
    """The paint's k_p a process engineer plans for: the dose the passes deliver per unit area removes the thicker
    (left) paint layer once, with ``margin``.  A pass of a disc of radius R pressed with F, spinning at omega,
    fed at v_f, with the pressure spread over its face (mean sliding speed omega 2R/3) doses its footprint of width
    2R with ``F omega (2R/3) / (2R v_f)`` on average; the passes spaced s apart cover each point ``2R / s`` times
    (a1-a7 and b1-b6 each), so ``k_p = margin t / (coverage F omega / (3 v_f))`` (F the left half's demonstrated
    force, v_f the scenario's feed, the spacing that of the passes' planned start points)."""
    from geodmp_drake.experiments.surface import PASSES, paper_inset, part_limit, plan_passes
    from geodmp_drake.removal import rpm_to_rad_s
    from geodmp_drake.removal_sinks import DISC_RADIUS
    from geodmp_drake.runner import surface_from_scenario
    from geodmp_drake.synthetic import FreeformPanel

    _, model = surface_from_scenario(scenario)
    lines = plan_passes(model, "paper", scenario.feed_rate, limit=part_limit(scenario),
                        inset=paper_inset(scenario.surface_model))
    cov = {}
    for key, direction, _ in PASSES:
        axis = 1 if direction == "x" else 0  # the passes along x are spaced in y
        starts = np.sort([a[axis] for name, a, _ in lines if name[0] == key])
        cov[key] = 2.0 * DISC_RADIUS / float(np.mean(np.diff(starts)))
    force = FreeformPanel().force_left
    omega = rpm_to_rad_s(scenario.removal.spindle_speed)
    coverage = sum(cov.values())
    dose = coverage * force * omega / (3.0 * scenario.feed_rate)
    return {"coverage": coverage, "coverage_a": cov["a"], "coverage_b": cov["b"], "force": force, "dose": dose,
            "margin": margin, "k_p": margin * scenario.removal.coating_left[0] / dose}


def main(argv=None) -> int:
    ap = parser(__doc__.split("\n\n")[0])
    ap.add_argument("--runs", required=True, help="an output directory of geodmp-drake experiment surface")
    ap.add_argument("--stiffness", type=float, nargs="*", help="pad stiffnesses K [Pa/m] (default 1e8 1e7 1e6)")
    ap.add_argument("--modes", nargs="*", default=["learned", "constant"], choices=["learned", "constant"])
    ap.add_argument("--k-p", type=float, nargs="*", help="paint k_p [1/Pa] (default 6e-9 and the plan's)")
    ap.add_argument("--passes", nargs="*", choices=["all", "a only"], help="pass sets (default all)")
    ap.add_argument("--dwell", nargs="*", choices=["trimmed", "kept"], help="end dwell (default trimmed)")
    ap.add_argument("--force-cap", type=float, nargs="*", default=[],
                    help="also the experiment's parameters with every step's force capped at this [N] (contact spikes)")
    ap.add_argument("--json", default="coating_study.json", help="the JSON's file name in --out")
    args = ap.parse_args(argv)
    from geodmp_drake.coating_contact import trim_dwell
    from geodmp_drake.experiments.surface import MIN_FEED, SCENARIO, coating_metrics, footprint_mask, load_tool_steps
    from geodmp_drake.removal_sinks import DISC_FACE_OFFSET, DISC_RADIUS, removal_sink
    from geodmp_drake.scenario import load_scenario

    base = load_scenario(SCENARIO)
    r0 = base.removal
    o = np.add(base.workpiece_position, base.workpiece_error)
    runs = Path(args.runs)
    rows = []

    def run(mode, steps, names, ref, K, k_paint, passes, dwell, cap=None):
        keep = {i for i, n in enumerate(names) if passes == "all" or n.startswith("a")}
        r = dc.replace(r0, coating_stiffness=K, coating_k_p=[k_paint, k_paint * r0.coating_k_p[1] / r0.coating_k_p[0]])
        sink = removal_sink(dc.replace(base, removal=r))  # the experiment's map
        dmap = sink.map
        X, Y = dmap.centres()
        left = X < o[0]
        if dmap.shape != ref["dose"].shape:
            raise ValueError(f"runs: expected maps of shape {dmap.shape} (this version's panel map), got "
                             f"{ref['dose'].shape}: rerun the experiment")
        for i in sorted(keep):
            mine = [(t, f, dt) for j, t, f, dt in steps if j == i]
            if dwell == "trimmed":  # set down on the move, lifted off at the stop (as the experiment)
                mine = trim_dwell(mine, DISC_FACE_OFFSET, MIN_FEED)
            for t, f, dt in mine:
                sink.add_tool(t, f if cap is None else min(f, cap), dt)
        fp = np.zeros(X.shape, dtype=bool)
        for i in keep:
            xy = np.array([(t.origin + DISC_FACE_OFFSET * t.axis)[:2] for j, t, f, _ in steps if j == i and f > 0.0])
            fp |= footprint_mask(X, Y, xy, DISC_RADIUS) & sink.on_part
        if passes == "all":
            fp = ref["footprint"]
        m = coating_metrics(r, dmap.dose, X, fp, float(o[0]))
        row = {"force": mode, "stiffness_Pa_m": K, "k_p_paint": k_paint, "passes": passes, "end_dwell": dwell,
               "force_cap_N": cap, "steps_capped": 0 if cap is None else sum(
                   1 for j, _, f, _ in steps if j in keep and f > cap),
               "dose_left_MPa_mm": 1e-3 * float(dmap.dose[fp & left].mean()),
               "dose_right_MPa_mm": 1e-3 * float(dmap.dose[fp & ~left].mean()), **m}
        if (K == r0.coating_stiffness and k_paint == r0.coating_k_p[0] and passes == "all" and dwell == "trimmed"
                and cap is None):
            row["replay_vs_experiment_max_rel"] = float(np.abs(dmap.dose - ref["dose"]).max()
                                                        / max(ref["dose"].max(), 1e-30))
        rows.append(row)
        print(f"{mode} K={K:.0e} k_p={k_paint:.2e} {passes} dwell {dwell} cap {cap}: paint {m['paint_removed_pct']:.1f} % "
              f"(L {m['paint_removed_pct_left']:.1f} R {m['paint_removed_pct_right']:.1f}), putty "
              f"{m['putty_worn_pct']:.1f} % (L {m['putty_worn_pct_left']:.1f} R {m['putty_worn_pct_right']:.1f})",
              flush=True)
        return row

    plan = plan_k_p(base)
    for mode in args.modes:
        if not (runs / f"tool_{mode}.npz").exists():
            continue
        names, steps = load_tool_steps(runs / f"tool_{mode}.npz")
        ref = np.load(runs / f"dose_{mode}.npz")
        run(mode, steps, names, ref, r0.coating_stiffness, r0.coating_k_p[0], "all", "trimmed")  # the experiment's
        for cap in args.force_cap:
            run(mode, steps, names, ref, r0.coating_stiffness, r0.coating_k_p[0], "all", "trimmed", cap)
        for K in args.stiffness or (1e8, 1e7, 2e6, 1e6):
            for k_paint in args.k_p or (6.0e-9, plan["k_p"]):
                for passes in args.passes or ("all",):
                    for dwell in args.dwell or ("trimmed",):
                        if (K, k_paint, passes, dwell) != (r0.coating_stiffness, r0.coating_k_p[0], "all", "trimmed"):
                            run(mode, steps, names, ref, K, k_paint, passes, dwell)
    print(table(rows, [("force", "force", "s"), ("stiffness_Pa_m", "K [Pa/m]", ".0e"),
                       ("k_p_paint", "k_p paint [1/Pa]", ".2e"), ("passes", "passes", "s"),
                       ("end_dwell", "end dwell", "s"), ("force_cap_N", "force cap [N]", ".0f"),
                       ("dose_left_MPa_mm", "dose left [MPa mm]", ".1f"),
                       ("dose_right_MPa_mm", "dose right [MPa mm]", ".1f"),
                       ("paint_removed_pct", "paint removed %", ".1f"),
                       ("paint_removed_pct_left", "left", ".1f"), ("paint_removed_pct_right", "right", ".1f"),
                       ("putty_worn_pct", "putty worn %", ".1f"), ("putty_worn_pct_left", "left", ".1f"),
                       ("putty_worn_pct_right", "right", ".1f")]))
    print(f"process plan: coverage {plan['coverage']:.2f} (a {plan['coverage_a']:.2f}, b {plan['coverage_b']:.2f}), "
          f"dose {1e-3 * plan['dose']:.0f} MPa mm per unit area at {plan['force']:.0f} N -> k_p {plan['k_p']:.3g} 1/Pa")
    write_json(Path(args.out) / args.json, {"runs": str(runs), "plan": plan, "rows": rows,
                                                       "environment": environment()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
