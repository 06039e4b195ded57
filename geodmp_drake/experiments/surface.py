"""The coating experiment (paper section IV.B, Fig. 14), judged by the coating left on the panel.

    geodmp-drake experiment surface --out DIR [--plan flat|area|paper] [--quick] [--jobs 2] [--seed N]

The free-form panel carries 2.5 mm of putty under paint, 2 mm thick on the left half and 1 mm on the right
(``removal.coating_*`` of the scenario, ``diagrams/experiment_surface.yaml``).  The operator's demonstrations run
20 mm past the panel's edges (``surface_model.edge_margin``), the disc held flat on the panel and the force eased
to the share of its face on the panel, keeping the pressure (``keep_pressure``,
:mod:`geodmp_drake.synthetic_overhang`).  The surface, its force field and the fine passes a1-a7 (along x) and
b1-b6 (along y) come from the encoded demonstrations in one of three plans (:func:`plan_passes`): ``paper``, the
paper's a1-a7 / b1-b6 25 mm inside the area where the paper's raster ran (:func:`paper_inset`; as
``diagrams/surface_coverage.py``: the disc's rim stays on the panel); ``area``, the same family at the paper plan's
spacing over the whole demonstrated area; ``flat`` (the default), the same family over that area at the spacings
nearest the paper's where the disc's overlapping doses sum flat.  The outer passes of ``area`` and ``flat`` let the
disc overhang the panel's edge, as a sander runs off an edge to grind up to it (the map reaches beyond the panel as
far as the demonstrations ran plus a disc radius; nothing there carries pressure).  Every pass is set down on the
move and lifted off where it stops at its end (:func:`geodmp_drake.coating_contact.trim_dwell`: the steps where the
disc stands pressed and spinning at a pass's ends are not ground).  Every pass is learnt and ground as its own run on
the coating the passes before it left: the disc's pressure over its face follows the coating that remains
(:mod:`geodmp_drake.coating_contact`, an elastic foundation normalised to the simulated contact's force), so a
cleaned strip carries no pressure while paint stands beside it; the simulated contact itself runs on the bare panel
(the coating's millimetres are not in its geometry).  Then the same passes once more at one constant force, the
learned field's mean along the passes, with the same k_p.  The two forces are ground side by side in two processes
(``jobs``; :mod:`geodmp_drake.experiments.surface_modes`).

``paint_removed_pct``: the share of the passes' planned footprint (the disc's width along each pass; its cells on the
panel, where there is coating) where no paint remains; ``putty_worn_pct``: the share where the putty lost more than
0.2 mm; both also per half and on the footprint's interior (more than one disc radius inside its edge).
Writes ``metrics.json``, ``coating_<mode>.png``, ``report.html``, ``dose_<mode>.npz`` (the final dose map) and
``tool_<mode>.npz`` (every removal step's tool motion and force, pass by pass: the removal replays on other
coating parameters without simulating again, ``bench/coating_study.py``).
"""
from __future__ import annotations

import base64
import json
import os
import time
from pathlib import Path

import numpy as np

__all__ = ["run_surface_experiment", "SCENARIO", "footprint_mask", "coating_metrics", "save_tool_steps",
           "plan_passes", "paper_inset", "part_limit", "pressed_mean_force",
           "load_tool_steps"]

SCENARIO = Path(__file__).resolve().parents[2] / "diagrams" / "experiment_surface.yaml"
DISC_RADIUS = 0.030   # m (models/grinding_disc.sdf)
MARGIN = 0.025        # m: as diagrams/surface_coverage.py
PASSES = (("a", "x", 7), ("b", "y", 6))
# The disc counts as moving while its face slides over the panel at a tenth of the scenario's 20 mm/s feed or more:
# slower, at a pass's ends, it stands pressed while the force builds up or the feed has run out (trim_dwell).
MIN_FEED = 2e-3       # m/s
PLANS = ("flat", "area", "paper")
PUTTY_WORN = 2e-4     # m: putty that lost more than this counts as worn
PAINT_LEFT = 1e-6     # m: paint thinner than this counts as removed


def plan_passes(model, plan: str, feed_rate: float, quick: bool = False, *, limit=None, inset=(0.0, 0.0)) -> list:
    """``(name, start xy, goal xy)`` of the passes of ``plan`` over the demonstrated area (``model.bounds``, within
    ``limit`` ``((x0, x1), (y0, y1))`` [m] if given): ``paper`` = a1-a7 along x, b1-b6 along y, :data:`MARGIN` inside
    the paper's area (the demonstrated area ``inset`` ``(x, y)`` [m] inside its edges: where the paper's raster ran
    when the demonstrations ran past it, :func:`paper_inset`); ``area`` = the same two sets over the whole
    demonstrated area (margin 0), as many passes as keep the paper plan's spacing across it (rounded to whole
    passes); ``flat`` = the same two sets running the area's full length, each at the spacing nearest the paper
    plan's where the disc's overlapping doses sum flat (:func:`geodmp_drake.coating_plan.flattest_spacing`), as many
    as fit across the area, centred in it.  ``feed_rate`` is checked only.  ``quick``: the first pass of each
    set."""
    from ..coating_plan import flattest_spacing

    if plan not in PLANS:
        raise ValueError(f"plan: expected one of {PLANS}, got {plan!r}")
    if not (np.isfinite(feed_rate) and feed_rate > 0.0):
        raise ValueError(f"feed_rate: expected a finite speed > 0 m/s, got {feed_rate!r}")
    inset = np.asarray(inset, dtype=float)
    if inset.shape != (2,) or not np.all(np.isfinite(inset)) or np.any(inset < 0.0):
        raise ValueError(f"inset: expected 2 finite distances >= 0 m (x, y), got {inset.tolist()}")
    (x0, x1), (y0, y1) = model.bounds
    if limit is not None:
        (lx0, lx1), (ly0, ly1) = limit
        x0, x1, y0, y1 = max(x0, lx0), min(x1, lx1), max(y0, ly0), min(y1, ly1)
    out = []
    for key, direction, n in PASSES:
        # the passes along x run over [x0, x1] and are spaced in y, those along y the other way round
        along, across, ins = ((x0, x1), (y0, y1), inset[1]) if direction == "x" else ((y0, y1), (x0, x1), inset[0])
        span = across[1] - across[0]
        spacing = (span - 2.0 * (ins + MARGIN)) / (n - 1)  # the paper plan's
        if spacing <= 0.0:
            raise ValueError(f"inset: expected less than half the demonstrated area less {MARGIN} m, got {ins}")
        if plan == "paper":
            c0 = across[0] + ins + MARGIN
            along = (along[0] + inset[0] + MARGIN, along[1] - inset[0] - MARGIN) if direction == "x" else \
                (along[0] + inset[1] + MARGIN, along[1] - inset[1] - MARGIN)
        elif plan == "area":
            n = int(round(span / spacing)) + 1
            spacing, c0 = span / (n - 1), across[0]
        else:
            spacing = flattest_spacing(DISC_RADIUS, spacing)
            n = int(np.floor(span / spacing + 1e-9)) + 1
            c0 = across[0] + 0.5 * (span - (n - 1) * spacing)
        for k in ((0,) if quick else range(n)):
            c, (s0, s1) = c0 + k * spacing, (along if k % 2 == 0 else along[::-1])
            a, b = ([s0, c], [s1, c]) if direction == "x" else ([c, s0], [c, s1])
            out.append((f"{key}{k + 1}", a, b))
    return out


def paper_inset(encoding) -> tuple:
    """How far ``(x, y)`` [m] inside the demonstrated area the paper's raster ran (at the default
    :data:`geodmp_drake.synthetic.RASTER_MARGINS` from the panel's edges) for a scenario's ``surface_model``
    (:class:`geodmp_drake.scenario.SurfaceEncoding`): 0 where the demonstrations kept those margins or more."""
    from ..synthetic import RASTER_MARGINS

    return tuple(max(0.0, float(d) - float(m)) for d, m in zip(RASTER_MARGINS, encoding.edge_margin))


def part_limit(scenario) -> tuple:
    """``((x0, x1), (y0, y1))`` [m]: the scenario's panel, grown by how far its demonstrations ran past the edges
    (where a pass may start and end)."""
    panel = scenario.surface_panel
    past = max(0.0, -min(scenario.surface_model.edge_margin))
    o = panel.origin
    hx, hy = 0.5 * panel.size_x + past, 0.5 * panel.size_y + past
    return (o[0] - hx, o[0] + hx), (o[1] - hy, o[1] + hy)


def pressed_mean_force(logs) -> float:
    """The mean measured normal force [N] of a run while the disc is pressed: the steps where the desired force is
    above half its largest (the force eased at the edges counts; the approach and lift-off do not)."""
    desired, measured = logs["desired_force"][:, 0], logs["measured_force"][:, 0]
    if not (len(desired) and np.all(np.isfinite(desired)) and desired.max() > 0.0):
        raise ValueError("desired_force: expected a finite log with a force > 0 N somewhere, got none")
    return float(np.mean(measured[desired > 0.5 * desired.max()]))


def footprint_mask(X, Y, path_xy, radius: float) -> np.ndarray:
    """Cells (centres X, Y) within ``radius`` of the polyline ``path_xy`` (K, 2)."""
    pts = np.asarray(path_xy, dtype=float)[:: max(1, len(path_xy) // 300)]
    d2 = np.full(X.shape, np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        t = np.clip(((X - a[0]) * ab[0] + (Y - a[1]) * ab[1]) / max(float(ab @ ab), 1e-18), 0.0, 1.0)
        d2 = np.minimum(d2, (X - a[0] - t * ab[0]) ** 2 + (Y - a[1] - t * ab[1]) ** 2)
    return d2 <= radius * radius


def save_tool_steps(path, steps, names) -> None:
    """Write removal steps ``(pass index, ToolMotion, force, dt)`` to ``path`` (npz)."""
    tools = [s[1] for s in steps]
    np.savez_compressed(path, index=np.array([s[0] for s in steps], dtype=int),
                        origin=np.array([t.origin for t in tools]).reshape(-1, 3),
                        axis=np.array([t.axis for t in tools]).reshape(-1, 3),
                        velocity=np.array([t.velocity for t in tools]).reshape(-1, 3),
                        angular_velocity=np.array([t.angular_velocity for t in tools]).reshape(-1, 3),
                        spindle=np.array([t.spindle_speed for t in tools]), force=np.array([s[2] for s in steps]),
                        dt=np.array([s[3] for s in steps]), names=np.array(names))


def load_tool_steps(path) -> tuple:
    """``(names, [(pass index, ToolMotion, force, dt), ...])`` as written by :func:`save_tool_steps`."""
    from ..removal import ToolMotion

    z = np.load(path)
    steps = [(int(i), ToolMotion(o, a, v, w, float(sp)), float(f), float(dt)) for i, o, a, v, w, sp, f, dt in
             zip(z["index"], z["origin"], z["axis"], z["velocity"], z["angular_velocity"], z["spindle"], z["force"],
                 z["dt"])]
    return [str(n) for n in z["names"]], steps


def coating_metrics(removal, dose, X, footprint, centre_x: float) -> dict:
    """paint_removed_pct, putty_worn_pct (and per half, and on the footprint's interior) of a dose map over the
    footprint."""
    left = X < centre_x
    stack = removal.coating_stack(left)
    rem = stack.remaining(dose)
    lost = stack.removed(dose)
    top, second = removal.coating_layers[0], removal.coating_layers[1]
    out = {}
    for name, mask in (("", footprint), ("_left", footprint & left), ("_right", footprint & ~left)):
        n = max(int(mask.sum()), 1)
        out[f"paint_removed_pct{name}"] = 100.0 * float((rem[top][mask] <= PAINT_LEFT).sum()) / n
        out[f"putty_worn_pct{name}"] = 100.0 * float((lost[second][mask] > PUTTY_WORN).sum()) / n
    # the footprint's interior: cells more than one disc radius inside its edge (the outer band is reached by the
    # discs' sides only, its dose falls to 0 at the edge)
    from scipy.ndimage import distance_transform_edt

    res = float(abs(X[1, 0] - X[0, 0]))
    inner = footprint & (distance_transform_edt(footprint) * res > DISC_RADIUS)
    n = max(int(inner.sum()), 1)
    out["interior_pct_of_footprint"] = 100.0 * float(inner.sum()) / max(int(footprint.sum()), 1)
    out["paint_removed_pct_interior"] = 100.0 * float((rem[top][inner] <= PAINT_LEFT).sum()) / n
    out["putty_worn_pct_interior"] = 100.0 * float((lost[second][inner] > PUTTY_WORN).sum()) / n
    out["paint_left_max_mm"] = 1e3 * float(rem[top][footprint].max())
    out["putty_lost_max_mm"] = 1e3 * float(lost[second][footprint].max())
    out["substrate_reached_pct"] = 100.0 * float((rem[second][footprint] <= 0.0).sum()) / max(int(footprint.sum()), 1)
    return out


def run_surface_experiment(out, *, quick: bool = False, plan: str = "flat", jobs: int = 2,
                           seed: int | None = None) -> dict:
    """Run the experiment into ``out`` (see the module docstring); ``jobs``: how many of the forces (learned,
    constant) are ground side by side, each in its own process (1: one after the other in this one); ``seed``: the
    demonstrations' seed (default the scenario's ``demo_seed``)."""
    from .surface_modes import grind_mode, setup

    if plan not in PLANS:
        raise ValueError(f"plan: expected one of {PLANS}, got {plan!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: expected an integer >= 1, got {jobs!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    load_start = os.getloadavg()[0]
    base, _, passes, _, f_mean = setup(plan, quick, seed)
    modes = ("learned",) if quick else ("learned", "constant")
    if jobs > 1 and len(modes) > 1:
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        with ProcessPoolExecutor(max_workers=min(jobs, len(modes)), mp_context=get_context("spawn")) as ex:
            futures = {m: ex.submit(grind_mode, str(out), m, plan, quick, k, seed) for k, m in enumerate(modes)}
            results = {m: f.result() for m, f in futures.items()}
    else:
        results = {m: grind_mode(out, m, plan, quick, k, seed) for k, m in enumerate(modes)}
    metrics = {"modes": results, "constant_force_N": f_mean, "plan": plan, "passes": [p[0] for p in passes],
               "pass_lines": {name: [s, g] for name, s, g in passes}, "min_feed_m_s": MIN_FEED,
               "edge_margin_m": list(base.surface_model.edge_margin),
               "keep_pressure": base.surface_model.keep_pressure, "jobs": min(jobs, len(modes)),
               "demo_seed": base.demo_seed,
               "coating": {"layers": base.removal.coating_layers, "left_m": base.removal.coating_left,
                           "right_m": base.removal.coating_right, "k_p": base.removal.coating_k_p},
               "spindle_speed_rpm": base.removal.spindle_speed, "total_wall_s": time.perf_counter() - started,
               "load_average_start_end": [load_start, os.getloadavg()[0]]}
    l = results["learned"]
    metrics["targets"] = {"learned_paint_removed_ge_98pct": l["paint_removed_pct"] >= 98.0,
                          "learned_putty_worn_le_1pct": l["putty_worn_pct"] <= 1.0}
    _report(metrics, out)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=1))
    return metrics


def _report(metrics: dict, out: Path) -> None:
    keys = ["paint_removed_pct", "paint_removed_pct_left", "paint_removed_pct_right", "putty_worn_pct",
            "putty_worn_pct_left", "putty_worn_pct_right", "paint_removed_pct_interior", "putty_worn_pct_interior",
            "paint_left_max_mm", "putty_lost_max_mm"]
    rows = "".join(f"<tr><td>{mode}</td>" + "".join(f"<td>{r[k]:.2f}</td>" for k in keys) + "</tr>"
                   for mode, r in metrics["modes"].items())
    head = "".join(f"<th>{k}</th>" for k in ["force"] + keys)
    imgs = "".join(f"<p><img src='data:image/png;base64,"
                   f"{base64.b64encode((out / f'coating_{m}.png').read_bytes()).decode()}'></p>"
                   for m in metrics["modes"])
    tg = "".join(f"<li>{k}: <b>{'met' if v else 'not met'}</b></li>" for k, v in metrics["targets"].items())
    (out / "report.html").write_text(
        "<html><body style='font-family:sans-serif'><h1>Coating experiment</h1>"
        f"<p>plan {metrics['plan']}: passes {', '.join(metrics['passes'])}; constant force "
        f"{metrics['constant_force_N']:.2f} N; coating "
        f"{metrics['coating']}</p><table border=1 cellpadding=3><tr>{head}</tr>{rows}</table><ul>{tg}</ul>"
        f"{imgs}</body></html>")
