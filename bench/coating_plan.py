#!/usr/bin/env python3
"""Pass plans for the coating compared before simulating them: the removal of ideally tracked passes.

    PYTHONPATH=. python bench/coating_plan.py [--check DIR ...] [--past M ...] [--out bench/results]

Each pass is replayed through the experiment's :class:`geodmp_drake.coating_contact.CoatingSink` as if tracked
ideally: the disc's face centre on the panel along the pass's straight line, its axis along the surface normal, fed
at the scenario's feed with 0.6 s raised-cosine ramps at both ends (the demonstrations' own), pressed with the
panel's force field (:meth:`geodmp_drake.synthetic.FreeformPanel.force`: 20 N on the left, 12 N on the right; where
the scenario's demonstrations keep the pressure, eased to the disc's share on the panel, and beyond the panel's edge
the disc flat on it, :mod:`geodmp_drake.synthetic_overhang`) or the experiment's constant force (the demonstrated
field's mean along the plan's passes), set down moving and lifted at the stop (no standing steps). ``--check DIR``:
the same plan's simulated run (an output of ``geodmp-drake experiment surface``) beside it, to see how far the ideal
tracking is from the simulated one. Rows: the experiment's plans
(:func:`geodmp_drake.experiments.surface.plan_passes`: ``paper``, ``area``, ``flat``) and, where the demonstrations
keep the pressure, ``flat`` with the force not eased where the disc overhangs (the operator pressing as hard there)
and ``flat`` at a constant force, the field's mean where the disc lies wholly on the panel (a user's constant
force); ``--past M``: ``flat`` on demonstrations run ``M`` [m] past the panel's edges (force eased).
Prints paint removed / putty worn (the experiment's metrics), writes ``coating_plan.json``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment, parser, table, write_json  # noqa: E402

USER_CONSTANT = "flat, constant at the field's mean on the panel"  # a user's constant: the force on the panel
RAMP = 0.6  # s: the demonstrations' raised-cosine start and stop (geodmp_drake.synthetic._pass_progress)


def ideal_run(lines, removal, origin, feed: float, force=None, dt: float = 0.02, reach: float | None = None,
              keep_pressure: bool = False) -> dict:
    """The experiment's metrics for passes ``lines`` [(name, start xy, goal xy)] tracked ideally (see the module
    docstring); ``force`` None: the panel's force field, else a constant [N].  ``reach``: the map's reach beyond the
    panel (default a disc radius); ``keep_pressure``: the force eased to the disc's share on the panel
    (:func:`geodmp_drake.synthetic_overhang.disc_share_on`, as the demonstrations that run past the edges); beyond
    the panel the disc lies flat on it (:func:`geodmp_drake.synthetic_overhang.overhang_pose`)."""
    from geodmp_drake.experiments.surface import DISC_RADIUS, coating_metrics, footprint_mask
    from geodmp_drake.removal import ToolMotion, rpm_to_rad_s
    from geodmp_drake.removal_sinks import DISC_FACE_OFFSET, panel_coating_sink

    from geodmp_drake.synthetic_overhang import disc_share_on, overhang_pose

    sink = panel_coating_sink(removal, origin, **({} if reach is None else {"reach": reach}))
    panel = sink.surface
    X, Y = sink.map.centres()
    fp = np.zeros(X.shape, dtype=bool)
    omega = rpm_to_rad_s(removal.spindle_speed)
    for _, a, b in lines:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        length = float(np.linalg.norm(b - a))
        u = (b - a) / length
        duration = length / feed + RAMP  # the ramps' mean speed is half the feed
        t = np.arange(0.0, duration + 0.5 * dt, dt)
        speed = 0.5 - 0.5 * np.cos(np.pi * np.clip(np.minimum(t, duration - t) / RAMP, 0.0, 1.0))
        s = np.cumsum(speed) * dt
        s *= length / s[-1]
        v = np.gradient(s, dt)
        xy = a + s[:, None] * u
        fp |= footprint_mask(X, Y, xy, DISC_RADIUS) & sink.on_part
        face_all, _, (cx, cy) = overhang_pose(panel, xy[:, 0], xy[:, 1])
        share = disc_share_on(panel, xy[:, 0], xy[:, 1], DISC_RADIUS) if keep_pressure else np.ones(len(xy))
        for p, vk, face, qx, qy, sh in zip(xy, v, face_all, cx, cy, share):
            n = panel.normal(qx, qy).ravel()
            axis = -n / np.linalg.norm(n)
            f = float(panel.force(qx, qy)) * sh if force is None else float(force)
            sink.add_tool(ToolMotion(face - DISC_FACE_OFFSET * axis, axis, np.append(vk * u, 0.0), np.zeros(3), omega),
                          f, dt)
    return coating_metrics(removal, sink.map.dose, X, fp, float(origin[0]))


def main(argv=None) -> int:
    ap = parser(__doc__.split("\n\n")[0])
    ap.add_argument("--check", nargs="*", default=[], help="outputs of geodmp-drake experiment surface to compare")
    ap.add_argument("--past", type=float, nargs="*", default=[],
                    help="also the flat plan on demonstrations run this far [m] past the panel's edges (force eased)")
    args = ap.parse_args(argv)
    import dataclasses as dc

    from geodmp_drake.experiments.surface import DISC_RADIUS, SCENARIO, paper_inset, part_limit, plan_passes
    from geodmp_drake.experiments.surface_modes import setup
    from geodmp_drake.removal_sinks import OVERHANG_SLACK
    from geodmp_drake.runner import surface_from_scenario
    from geodmp_drake.scenario import load_scenario
    from geodmp_drake.synthetic_overhang import disc_share_on

    base = load_scenario(SCENARIO)
    o = np.add(base.workpiece_position, base.workpiece_error)
    _, model = surface_from_scenario(base)
    plans = {p: plan_passes(model, p, base.feed_rate, limit=part_limit(base), inset=paper_inset(base.surface_model))
             for p in ("paper", "area", "flat")}
    f_const = {}
    for p in plans:  # the experiment's constant force (the field's mean), and the field's mean on the panel
        *_, demos, f_const[p] = setup(p, False)
    d = np.concatenate([x.position[:, :2] for x in demos.values()])
    whole = disc_share_on(base.surface_panel, d[:, 0], d[:, 1], DISC_RADIUS) > 0.999
    f_panel = float(np.mean(np.concatenate([x.force for x in demos.values()])[whole]))
    past = max([0.0, -min(base.surface_model.edge_margin)] + list(args.past))
    reach = DISC_RADIUS + (past + OVERHANG_SLACK if past > 0.0 else 0.0)  # (only cells on the panel are counted)
    keep = base.surface_model.keep_pressure
    simulated = {}
    for d in args.check:
        m = json.loads((Path(d) / "metrics.json").read_text())
        simulated[m.get("plan", "paper")] = m
    variants = [(name, name, lines, keep, f_const[name]) for name, lines in plans.items()]
    if keep:  # the same flat plan with the operator pressing as hard where the disc overhangs; a user's constant
        variants.append(("flat, force not eased", "flat", plans["flat"], False, None))
        variants.append((USER_CONSTANT, "flat", plans["flat"], keep, f_panel))
    for e in args.past:  # demonstrations run e past the edges
        sc = dc.replace(base, surface_model=dc.replace(base.surface_model, edge_margin=[-e, -e], keep_pressure=True))
        _, m_e = surface_from_scenario(sc)
        lines = plan_passes(m_e, "flat", sc.feed_rate, limit=part_limit(sc), inset=paper_inset(sc.surface_model))
        variants.append((f"flat, raster {1e3 * e:.0f} mm past the edges", "flat", lines, True, None))
    rows = []
    for name, plan, lines, eased, f_c in variants:
        na = sum(1 for n, _, _ in lines if n[0] == "a")
        ya = sorted(l[1][1] for l in lines if l[0][0] == "a")
        xb = sorted(l[1][0] for l in lines if l[0][0] == "b")
        for mode, force in (("learned", None), ("constant", f_c)):
            if (mode == "constant" and f_c is None) or (mode == "learned" and name == USER_CONSTANT):
                continue
            m = ideal_run(lines, base.removal, o, base.feed_rate, force, reach=reach, keep_pressure=eased)
            row = {"plan": name, "force": mode if force is None else f"constant {force:.1f} N",
                   "tracking": "ideal", "passes": f"{na} a + {len(lines) - na} b",
                   "spacing_a_mm": 1e3 * float(np.mean(np.diff(ya))), "spacing_b_mm": 1e3 * float(np.mean(np.diff(xb))),
                   "lines": lines, **m}
            rows.append(row)
            print(f"{name} {mode} ideal: paint {m['paint_removed_pct']:.1f} % putty {m['putty_worn_pct']:.2f} %", flush=True)
            if name in simulated and mode in simulated[name]["modes"] and simulated[name].get("keep_pressure") == eased:
                s = simulated[name]["modes"][mode]
                rows.append({**{k: row[k] for k in ("plan", "force", "passes", "spacing_a_mm", "spacing_b_mm")},
                             "tracking": "simulated", **{k: v for k, v in s.items() if not isinstance(v, list)}})
    print(table(rows, [("plan", "plan", "s"), ("force", "force", "s"), ("tracking", "tracking", "s"),
                       ("passes", "passes", "s"), ("spacing_a_mm", "a spacing mm", ".1f"),
                       ("spacing_b_mm", "b spacing mm", ".1f"), ("paint_removed_pct", "paint removed %", ".1f"),
                       ("paint_removed_pct_left", "left", ".1f"), ("paint_removed_pct_right", "right", ".1f"),
                       ("putty_worn_pct", "putty worn %", ".2f"), ("putty_worn_pct_left", "left", ".2f"),
                       ("putty_worn_pct_right", "right", ".2f")]))
    write_json(Path(args.out) / "coating_plan.json", {"rows": rows, "constant_force_N": f_const,
                                                      "panel_mean_force_N": f_panel,
                                                      "edge_margin_m": base.surface_model.edge_margin,
                                                      "environment": environment()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
