"""The coating experiment's grinding of every pass at one force (:mod:`geodmp_drake.experiments.surface`): the
passes set up from the scenario (:func:`setup`) and ground one after the other on the coating the earlier ones left
(:func:`grind_mode`), in this process or in a worker process of its own (it rebuilds everything from the scenario
file, seeded: the same passes and demonstrations in every process).  Writes ``dose_<mode>.npz``,
``tool_<mode>.npz`` and ``coating_<mode>.png``."""
from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np

from .surface import (DISC_RADIUS, MIN_FEED, SCENARIO, coating_metrics, footprint_mask, paper_inset, part_limit,
                      plan_passes, pressed_mean_force, save_tool_steps)

__all__ = ["setup", "grind_mode"]


def setup(plan: str, quick: bool, seed: int | None = None) -> tuple:
    """``(scenario, surface model, passes, {pass: demonstration}, constant force [N])`` of the experiment: the
    passes of ``plan`` (:func:`plan_passes`), each pass's demonstration on the encoded surface, and the learned
    field's mean along them (the constant-force comparison's force).  ``seed``: the demonstrations' seed instead of
    the scenario's ``demo_seed``."""
    from ..runner import demonstration_from_scenario, surface_from_scenario
    from ..scenario import SurfacePath, load_scenario

    base = load_scenario(SCENARIO)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f"seed: expected None or an integer >= 0, got {seed!r}")
        base = dc.replace(base, demo_seed=seed)
    _, model = surface_from_scenario(base)
    passes = plan_passes(model, plan, base.feed_rate, quick, limit=part_limit(base),
                         inset=paper_inset(base.surface_model))
    demos = {name: demonstration_from_scenario(dc.replace(base, surface_path=SurfacePath(start=s, goal=g)), model)
             for name, s, g in passes}
    f_mean = float(np.mean(np.concatenate([d.force for d in demos.values()])))
    return base, model, passes, demos, f_mean


def grind_mode(out, mode: str, plan: str, quick: bool, position: int = 0, seed: int | None = None) -> dict:
    """Grind every pass of ``plan`` with the ``learned`` force field or at the ``constant`` force; the metrics of
    the final map (:func:`coating_metrics`) with ``passes`` (per pass: path completed, force error, mean force,
    real-time factor, dwell trimmed) and ``footprint_cells``.  ``position``: the progress bar's line; ``seed``: as
    :func:`setup`."""
    from tqdm import tqdm

    from ..coating_contact import trim_dwell
    from ..demonstration import Demonstration
    from ..diagram import build_grinding_diagram
    from ..grinding_metrics import grinding_metrics
    from ..removal_sinks import DISC_FACE_OFFSET
    from ..scenario import SurfacePath
    from ..simulation import simulate
    from ..skill import GrindingSkill

    if mode not in ("learned", "constant"):
        raise ValueError(f"mode: expected 'learned' or 'constant', got {mode!r}")
    out = Path(out)
    base, _, passes, demos, f_mean = setup(plan, quick, seed)
    total = footprint = X = Y = sink = None
    per_pass, steps = [], []
    for name, s, g in tqdm(passes, desc=f"coating, {mode} force", unit="pass", position=position):
        sc = dc.replace(base, surface_path=SurfacePath(start=s, goal=g))
        d = demos[name]
        if mode == "constant":
            d = Demonstration(d.t, d.position, d.quaternion, np.full(len(d.t), f_mean))
        skill = GrindingSkill(sc.n_basis, length_scale=sc.length_scale).fit(d)
        gd = build_grinding_diagram(sc, skill)
        sink = gd.systems["material_removal"].sink
        if total is None:
            total = np.zeros_like(sink.map.dose)
            footprint = np.zeros(total.shape, dtype=bool)
            X, Y = sink.map.centres()
        sink.start_from(total)  # the coating the earlier passes left
        res = simulate(gd)
        m = grinding_metrics(res, gd)
        simulated = list(sink.inputs)
        ground = trim_dwell(simulated, DISC_FACE_OFFSET, MIN_FEED)  # set down moving, lifted at the stop
        sink.reset()  # back to the coating the earlier passes left, then only the steps ground
        for step in ground:
            sink.add_tool(*step)
        total = sink.map.dose.copy()
        steps.extend((len(per_pass), *step) for step in simulated)
        footprint |= footprint_mask(X, Y, gd.rollout.position[:, :2], DISC_RADIUS) & sink.on_part
        per_pass.append({"pass": name, "path_completed": m["path_completed"],
                         "force_rms_error_pct": m["force_rms_error_pct"], "mean_force_N": pressed_mean_force(res.logs),
                         "real_time_factor": m["real_time_factor"], "lost_dose": sink.map.lost,
                         "dwell_trimmed_s": float(sum(st[2] for st in simulated) - sum(st[2] for st in ground))})
    cx = float(base.workpiece_position[0])
    result = {**coating_metrics(base.removal, total, X, footprint, cx), "passes": per_pass,
              "footprint_cells": int(footprint.sum())}
    np.savez_compressed(out / f"dose_{mode}.npz", dose=total, footprint=footprint, x=X, y=Y, on_part=sink.on_part)
    save_tool_steps(out / f"tool_{mode}.npz", steps, [p["pass"] for p in per_pass])
    _plot(base.removal, total, X, Y, footprint, cx, out / f"coating_{mode}.png", mode, sink.on_part)
    return result


def _plot(removal, dose, X, Y, footprint, cx, path, mode, on_part) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stack = removal.coating_stack(X < cx)
    rem, lost = stack.remaining(dose), stack.removed(dose)
    top, second = removal.coating_layers[:2]
    rem = {k: np.where(on_part, v, np.nan) for k, v in rem.items()}  # beyond the panel: no coating
    lost = {k: np.where(on_part, v, np.nan) for k, v in lost.items()}
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    ext = [1e3 * X.min(), 1e3 * X.max(), 1e3 * Y.min(), 1e3 * Y.max()]
    for a, img, title, cmap in ((ax[0], rem[top], f"{top} left [mm]", "Greys"),
                                (ax[1], lost[second], f"{second} lost [mm]", "magma")):
        h = a.imshow(1e3 * img.T, origin="lower", extent=ext, cmap=cmap, aspect="equal")
        a.contour(1e3 * X, 1e3 * Y, footprint.astype(float), levels=[0.5], colors="tab:cyan", linewidths=1)
        a.axvline(1e3 * cx, color="tab:red", ls=":", lw=1)
        a.set_title(f"{mode} force: {title}")
        a.set_xlabel("x [mm]")
        fig.colorbar(h, ax=a, shrink=0.8)
    ax[0].set_ylabel("y [mm]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
