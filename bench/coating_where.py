#!/usr/bin/env python3
"""Where the coating experiment leaves paint and why: the dose's distribution over the passes' footprint.

    PYTHONPATH=. python bench/coating_where.py --runs DIR [DIR ...] [--out bench/results]

``DIR``: outputs of ``geodmp-drake experiment surface`` (``dose_<mode>.npz``, ``tool_<mode>.npz``,
``metrics.json``).  Measured on each run's final map and on a replay of its recorded tool steps through the same
:class:`geodmp_drake.coating_contact.CoatingSink`:

* by distance from the footprint's edge (bands): the footprint's share, the paint removed, the share of the paint
  left, the dose in units of what clears the paint there (``q = dose k_p / t_paint``; the putty is worn at
  ``q > q_worn``, 1.5 on the left, 2 on the right);
* by region: beyond the rectangle the pass lines span (reached by the discs' sides and ends only) or inside it,
  on the panel's convex or concave part (mean curvature), the left (2 mm) or right (1 mm) half;
* the dose the disc gives while standing pressed at a pass's ends (face slower than ``MIN_FEED``), per band (a
  run that ground it: its share of the dose; a run that lifted there: what standing would have added);
* the pressure under the disc while it moves: the force share carried by its outer ring (r > 0.8 R, 36 % of the
  face) and the face's share in contact (does the pad conform, does the rim carry load);
* the flat-disc geometry alone (uniform pressure, the spindle's sliding speed ``omega r``): one pass's dose across
  its width, the ripple of parallel passes at the plan's spacings, and the dose at and beyond the outermost pass of
  a plan against its interior (the footprint's edge is reached by the rim only).

Prints the tables, writes ``coating_where.json``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment, parser, table, write_json  # noqa: E402

BANDS_MM = ((0, 2), (2, 5), (5, 10), (10, 20), (20, 30), (30, 1000))


def pass_profile(y, radius: float) -> np.ndarray:
    """One pass's dose across its width (:func:`geodmp_drake.coating_plan.pass_dose_profile`)."""
    from geodmp_drake.coating_plan import pass_dose_profile

    return pass_dose_profile(y, radius)


def lattice(spacing: float, radius: float) -> dict:
    """Parallel passes ``spacing`` apart: the ripple (max - min) / mean of their summed dose in the interior, and
    the dose at offsets 0, 5, 10, 20, 28 mm beyond the outermost pass (one-sided) against the interior mean."""
    y = np.linspace(-spacing, spacing, 401)
    k = np.arange(-int(3 * radius / spacing) - 2, int(3 * radius / spacing) + 3)
    tot = pass_profile((y[:, None] - k[None, :] * spacing).ravel(), radius).reshape(len(y), len(k)).sum(axis=1)
    mean = float(tot.mean())
    beyond = {}
    for e in (0.0, 0.005, 0.010, 0.020, 0.028):
        kk = np.arange(0, int(3 * radius / spacing) + 3)
        beyond[f"{1e3 * e:.0f}mm"] = float(pass_profile(e + kk * spacing, radius).sum() / mean)
    return {"spacing_mm": 1e3 * spacing, "coverage": 2 * radius / spacing, "ripple_pct": 100 * float(np.ptp(tot)) / mean,
            "beyond_outermost_vs_interior": beyond}


def analyse(run: Path, mode: str) -> dict:
    from scipy.ndimage import distance_transform_edt

    from geodmp_drake.coating_contact import trim_dwell
    from geodmp_drake.experiments.surface import MIN_FEED, SCENARIO, load_tool_steps
    from geodmp_drake.removal_sinks import DISC_FACE_OFFSET, DISC_RADIUS, panel_coating_sink, removal_sink
    from geodmp_drake.scenario import load_scenario

    base = load_scenario(SCENARIO)
    r0 = base.removal
    o = np.add(base.workpiece_position, base.workpiece_error)
    z = np.load(run / f"dose_{mode}.npz")
    meta = json.loads((run / "metrics.json").read_text())
    sink = removal_sink(base)  # this version's map (reaching as far past the panel as the demonstrations ran)
    if z["dose"].shape != sink.map.shape:  # a run whose demonstrations stayed on the panel: a disc radius beyond
        sink = panel_coating_sink(r0, o)
    dose, fp = z["dose"], z["footprint"]
    if dose.shape != sink.map.shape:  # a run before the map reached beyond the panel: its cells are the panel's
        i, j = np.nonzero(sink.on_part)
        if dose.shape != (i.max() - i.min() + 1, j.max() - j.min() + 1):
            raise ValueError(f"runs: expected maps of shape {sink.map.shape} or the panel's, got {dose.shape}")
        sl = (slice(i.min(), i.max() + 1), slice(j.min(), j.max() + 1))
        dose, fp = np.zeros(sink.map.shape), np.zeros(sink.map.shape, dtype=bool)
        dose[sl], fp[sl] = z["dose"], z["footprint"]
    X, Y = sink.map.centres()
    trimmed = "min_feed_m_s" in meta  # the run set its passes down moving and lifted them at the stop
    res = float(X[1, 0] - X[0, 0])
    left = X < o[0]
    stack = r0.coating_stack(left)
    t_paint = np.where(left, r0.coating_left[0], r0.coating_right[0])
    q = dose * r0.coating_k_p[0] / t_paint
    q_worn = 1.0 + (2e-4 / r0.coating_k_p[1]) * r0.coating_k_p[0] / t_paint
    paint_left = (stack.remaining(dose)[r0.coating_layers[0]] > 1e-6) & fp
    d = distance_transform_edt(fp) * res  # distance from the footprint's edge (>= one cell inside it)
    n_fp, n_left = int(fp.sum()), max(int(paint_left.sum()), 1)

    def stats(mask):
        m = mask & fp
        if not m.any():
            return None
        return {"share_of_footprint_pct": 100 * m.sum() / n_fp, "paint_removed_pct": 100 * float((~paint_left[m]).mean()),
                "share_of_paint_left_pct": 100 * (paint_left & m).sum() / n_left,
                "q_median_left": float(np.median(q[m & left])) if (m & left).any() else None,
                "q_median_right": float(np.median(q[m & ~left])) if (m & ~left).any() else None,
                "q_p5": float(np.percentile(q[m], 5)), "q_p95": float(np.percentile(q[m], 95))}

    bands = {f"{a}-{b} mm": stats((d > a * 1e-3 + 1e-9) & (d <= b * 1e-3 + 1e-9)) for a, b in BANDS_MM}
    from geodmp_drake.experiments.surface import plan_passes
    from geodmp_drake.runner import surface_from_scenario

    if "pass_lines" in meta:  # the run's own pass lines
        lines = np.array(list(meta["pass_lines"].values()))
    else:
        _, model = surface_from_scenario(base)
        lines = np.array([[s, g] for _, s, g in plan_passes(model, meta.get("plan", "paper"), base.feed_rate)])
    regions = {}
    lo, hi = lines.reshape(-1, 2).min(axis=0), lines.reshape(-1, 2).max(axis=0)
    hull = (X >= lo[0]) & (X <= hi[0]) & (Y >= lo[1]) & (Y <= hi[1])
    regions["beyond the pass lines (rims and ends only)"] = stats(~hull)
    regions["inside the pass lines"] = stats(hull)
    from geodmp_drake.synthetic import FreeformPanel

    panel = FreeformPanel(origin=tuple(float(v) for v in o))
    e = 1e-4
    lap = ((panel.height(X + e, Y) + panel.height(X - e, Y) + panel.height(X, Y + e) + panel.height(X, Y - e)
            - 4 * panel.height(X, Y)) / (e * e))
    regions["concave (mean curvature > 1 1/m, a dip)"] = stats(lap > 1.0)
    regions["convex (< -1 1/m, a bump)"] = stats(lap < -1.0)
    regions["left half (2 mm paint)"] = stats(left)
    regions["right half (1 mm paint)"] = stats(~left)

    # replay: the dose of the disc standing at the pass ends, and the pressure under the moving disc
    names, steps = load_tool_steps(run / f"tool_{mode}.npz")
    standing = np.zeros(dose.shape)
    rim, contact, rim_concave = [], [], []
    from geodmp_drake.coating_contact import face_speed

    for i in range(len(names)):
        mine = [(t, f, dt) for j, t, f, dt in steps if j == i]
        ground = trim_dwell(mine, DISC_FACE_OFFSET, MIN_FEED)
        first = next((k for k, s in enumerate(mine) if s is ground[0]), 0) if ground else 0
        for k, (t, f, dt) in enumerate(mine):
            if not (first <= k < first + len(ground)):
                before = sink.map.dose.copy()
                sink.add_tool(t, f, dt)
                standing += sink.map.dose - before
                if trimmed:
                    sink.map.dose[:] = before  # what standing there would add, not ground
                continue
            if f > 0.0 and k % 5 == 0 and face_speed(t, DISC_FACE_OFFSET) >= MIN_FEED:
                sl, inside, p, pts = sink.pressure(t, f)
                if p.sum() > 0.0:
                    c = t.origin + DISC_FACE_OFFSET * t.axis
                    rr = np.linalg.norm(pts - c, axis=1)
                    share = float((p * (rr > 0.8 * DISC_RADIUS)).sum() / p.sum())
                    rim.append(share)
                    contact.append(float((p > 0).mean()))
                    ci, cj = np.clip(((c[:2] - sink.map.lower) / sink.map.resolution).astype(int), 0,
                                     np.array(dose.shape) - 1)
                    if lap[ci, cj] > 1.0:
                        rim_concave.append(share)
            sink.add_tool(t, f, dt)
    replay_rel = float(np.abs(sink.map.dose - dose).max() / max(dose.max(), 1e-30))
    stand = {}
    for key, mask in (("footprint", fp), ("outer 2 mm", fp & (d <= 2e-3 + 1e-9)), ("outer 10 mm", fp & (d <= 1e-2 + 1e-9)),
                      ("more than a radius inside", fp & (d > DISC_RADIUS))):
        total = (standing + dose) if trimmed else dose
        stand[key] = 100 * float(standing[mask].sum() / max(total[mask].sum(), 1e-30))
    # any uniform change of the dose (k_p, feed, force, repeats all scale it) on this map's shape, one-way (the
    # pressure's redistribution as layers go is left out; bench/coating_study.py replays k_p with it)
    scales = np.geomspace(0.5, 4.0, 300)
    qf, wf = q[fp], q_worn[fp]
    paint = np.array([100 * float((c * qf >= 1.0).mean()) for c in scales])
    worn = np.array([100 * float((c * qf > wf).mean()) for c in scales])
    ok = worn <= 1.0
    need = paint >= 98.0
    scaled = {"best_paint_removed_pct_with_putty_worn_le_1pct": float(paint[ok].max()) if ok.any() else None,
              "at_scale": float(scales[ok][np.argmax(paint[ok])]) if ok.any() else None,
              "least_putty_worn_pct_with_paint_removed_ge_98pct": float(worn[need].min()) if need.any() else None,
              "q_p2_left": float(np.percentile(q[fp & left], 2)), "q_p99_left": float(np.percentile(q[fp & left], 99)),
              "q_p2_right": float(np.percentile(q[fp & ~left], 2)),
              "q_p99_right": float(np.percentile(q[fp & ~left], 99))}
    ratio_area = 1 - 0.8 ** 2
    pressure = {"outer_ring_area_share": ratio_area, "outer_ring_force_share_median": float(np.median(rim)),
                "outer_ring_force_share_p10": float(np.percentile(rim, 10)),
                "outer_ring_force_share_p90": float(np.percentile(rim, 90)),
                "outer_ring_force_share_median_concave": float(np.median(rim_concave)) if rim_concave else None,
                "face_in_contact_median": float(np.median(contact)), "face_in_contact_p10": float(np.percentile(contact, 10))}
    return {"run": str(run), "mode": mode, "plan": meta.get("plan", "paper"), "dwell_trimmed": trimmed, "bands": bands, "regions": regions,
            "standing_dose_would_add_pct": stand, "dose_scaled_uniformly": scaled, "pressure_moving": pressure, "replay_vs_run_max_rel": replay_rel,
            "q_worn_left": float(np.unique(q_worn[left])[0]), "q_worn_right": float(np.unique(q_worn[~left])[0]),
            "metrics": {k: v for k, v in meta["modes"][mode].items() if not isinstance(v, list)}}


def _f(v, fmt: str = ".1f") -> str:
    return "-" if v is None else format(v, fmt)


def main(argv=None) -> int:
    ap = parser(__doc__.split("\n\n")[0])
    ap.add_argument("--runs", required=True, nargs="+", help="output directories of geodmp-drake experiment surface")
    ap.add_argument("--modes", nargs="*", default=["learned", "constant"], choices=["learned", "constant"])
    args = ap.parse_args(argv)
    from geodmp_drake.removal import rpm_to_rad_s
    from geodmp_drake.removal_sinks import DISC_RADIUS

    out = {"runs": [], "environment": environment()}
    R = DISC_RADIUS
    prof = pass_profile(np.array([0.0, R - 2e-3, R - 1e-3, R - 5e-4]), R)
    out["single_pass"] = {"offset_R_minus_2mm": float(prof[1] / prof[0]), "offset_R_minus_1mm": float(prof[2] / prof[0]),
                          "offset_R_minus_0.5mm": float(prof[3] / prof[0])}
    out["lattices"] = [lattice(s, R) for s in (0.01453, 0.02605, 0.01524, 0.02575, 0.01428, 0.02805)]
    from geodmp_drake.scenario import load_scenario
    from geodmp_drake.experiments.surface import SCENARIO

    base = load_scenario(SCENARIO)
    omega = rpm_to_rad_s(base.removal.spindle_speed)
    out["sliding"] = {"rim_speed_m_s": omega * R, "mean_face_speed_m_s": omega * 2 * R / 3, "feed_m_s": base.feed_rate}
    for run in args.runs:
        for mode in args.modes:
            if (Path(run) / f"dose_{mode}.npz").exists():
                out["runs"].append(analyse(Path(run), mode))
    for r in out["runs"]:
        print(f"\n{r['run']} ({r['plan']} plan, {r['mode']} force): paint removed {r['metrics']['paint_removed_pct']:.1f} %, "
              f"putty worn {r['metrics']['putty_worn_pct']:.2f} % (replay vs run {r['replay_vs_run_max_rel']:.1e}); "
              f"putty worn at q > {r['q_worn_left']:.2f} (left) / {r['q_worn_right']:.2f} (right)")
        rows = [{"where": k, **v} for k, v in {**r["bands"], **r["regions"]}.items() if v is not None]
        print(table(rows, [("where", "from the footprint's edge / region", "s"),
                           ("share_of_footprint_pct", "share of fp %", ".1f"),
                           ("paint_removed_pct", "paint removed %", ".1f"),
                           ("share_of_paint_left_pct", "share of paint left %", ".1f"),
                           ("q_median_left", "q median L", ".2f"), ("q_median_right", "q median R", ".2f"),
                           ("q_p5", "q p5", ".2f"), ("q_p95", "q p95", ".2f")]))
        print(f"dose of the disc standing pressed at the pass ends ({'not ground' if r['dwell_trimmed'] else 'ground'}), "
              "% of the total there: "
              + ", ".join(f"{k} {v:.1f}" for k, v in r["standing_dose_would_add_pct"].items()))
        sc = r["dose_scaled_uniformly"]
        print(f"dose spread, q p2 -> p99: left {sc['q_p2_left']:.2f} -> {sc['q_p99_left']:.2f}, right "
              f"{sc['q_p2_right']:.2f} -> {sc['q_p99_right']:.2f}; any uniform scale of the dose (one-way): at most "
              f"{_f(sc['best_paint_removed_pct_with_putty_worn_le_1pct'])} % paint removed with <= 1 % putty worn (x"
              f"{_f(sc['at_scale'], '.2f')}); >= 98 % paint removed wears at least "
              f"{_f(sc['least_putty_worn_pct_with_paint_removed_ge_98pct'])} % of the putty (- : not within x0.5-4)")
        p = r["pressure_moving"]
        print(f"moving disc: outer ring (r > 0.8 R, {100 * p['outer_ring_area_share']:.0f} % of the face) carries "
              f"{100 * p['outer_ring_force_share_median']:.0f} % of the force (p10 {100 * p['outer_ring_force_share_p10']:.0f}, "
              f"p90 {100 * p['outer_ring_force_share_p90']:.0f}; over the dip "
              f"{100 * (p['outer_ring_force_share_median_concave'] or float('nan')):.0f}); face in contact "
              f"{100 * p['face_in_contact_median']:.0f} % (p10 {100 * p['face_in_contact_p10']:.0f})")
    print("\nflat disc, uniform pressure: one pass's dose at R - 2 / 1 / 0.5 mm from its line vs on it: "
          + " / ".join(f"{v:.2f}" for v in out["single_pass"].values()))
    for L in out["lattices"]:
        print(f"passes {L['spacing_mm']:.1f} mm apart (coverage {L['coverage']:.2f}): ripple {L['ripple_pct']:.1f} %, dose at "
              "0/5/10/20/28 mm beyond the outermost pass vs interior: "
              + " / ".join(f"{v:.2f}" for v in L["beyond_outermost_vs_interior"].values()))
    s = out["sliding"]
    print(f"sliding: rim {s['rim_speed_m_s']:.1f} m/s, face mean {s['mean_face_speed_m_s']:.1f} m/s, feed {s['feed_m_s']} m/s")
    write_json(Path(args.out) / "coating_where.json", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
