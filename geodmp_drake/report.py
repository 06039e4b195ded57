"""From a simulated grinding run to a report folder: metrics JSON, PNG plots and the meshcat replay.

    geodmp-drake simulate diagrams/chamfer.yaml --out out/chamfer

writes ``metrics.json``, ``orientation_error.png``, ``force.png``, ``phase.png``, ``path.png`` and ``replay.html``.

A surface scenario (``surface_path`` set) also gets ``surface_profile.png`` (the TCP height against the true
surface and the normal force along the path); with ``demonstration: synthetic_surface`` the ground truth of the
:class:`~geodmp_drake.synthetic.FreeformPanel` adds the metrics of :func:`surface_metrics` and the true force field
and design orientation to the plots.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from . import quaternion as quat
from .metrics import PathReference, orientation_error_at_position, rms

__all__ = ["grinding_metrics", "surface_metrics", "true_panel", "write_report", "simulate_scenario_file", "run_scenario",
           "print_summary", "report_script", "SUMMARY_ROWS", "SURFACE_ROWS"]

# (label, metrics key, unit, scale) of the summary table the diagram scripts print.
SUMMARY_ROWS = (
    ("real-time factor", "real_time_factor", "", 1),
    ("contact on grinding steps", "contact_fraction", "", 100),
    ("normal-force RMS error", "force_rms_error_pct", "% of demonstrated", 1),
    ("first-contact peak / setpoint", "first_contact_peak_ratio", "", 1),
    ("tangential position error (max)", "tangential_error_max_mm", "mm", 1),
    ("orientation tracking error (max)", "orientation_tracking_max_deg", "deg", 1),
    ("orientation vs demonstration (max)", "orientation_vs_demo_max_deg", "deg", 1),
    ("synchronization error (max)", "synchronization_max_deg", "deg", 1),
)
# Extra rows of a synthetic-surface run (ground truth of the panel).
SURFACE_ROWS = (
    ("force vs true force field (RMS)", "force_field_rms_error_pct", "% of field", 1),
    ("force, left / right half (mean)", ("force_left_half_mean_N", "force_right_half_mean_N"), "N", 1),
    ("orientation vs design (max)", "orientation_vs_design_max_deg", "deg", 1),
    ("tool axis vs true normal (max)", "tool_axis_vs_normal_max_deg", "deg", 1),
    ("TCP above true surface (min / max)", ("tcp_above_surface_min_mm", "tcp_above_surface_max_mm"), "mm", 1),
    ("skill path height error (max)", "skill_path_height_error_max_mm", "mm", 1),
    ("skill path vs design orient. (max)", "skill_path_orientation_vs_design_max_deg", "deg", 1),
)


def grinding_metrics(result, gd) -> dict:
    """The numbers a grinding run is judged by (see the README for the targets).

    The *grinding* window runs from the end of the approach (force ramp done) to the moment the phase reaches 1.
    Errors: tracking = measured vs commanded at the same time; against the demonstration = measured orientation vs
    the demonstrated one at the tool's actual position; synchronization = commanded orientation vs the skill's own
    orientation at the tool's actual position (zero when position and orientation are in step).
    """
    L = result.logs
    t = L["t"]
    sigma = L["phase"][:, 0]
    done = np.flatnonzero(sigma >= 1.0)
    t_end = t[done[0]] if len(done) else t[-1]
    grind = (t >= gd.grinding_start) & (t <= t_end)
    if not grind.any():
        raise ValueError("result: expected a run that reaches the grinding phase, got none (simulate longer)")
    f_des, f_meas = L["desired_force"][:, 0], L["measured_force"][:, 0]
    tc = L["t_contact"]
    contact = L["contact"][:, 4] > 0.5
    f_fast = L["contact"][:, 0]
    grind_fast = (tc >= gd.grinding_start) & (tc <= t_end)
    pd, qd = L["desired_pose"][:, :3], L["desired_pose"][:, 3:]
    pm, qm = L["measured_pose"][:, :3], L["measured_pose"][:, 3:]
    axis = quat.tool_axis(qd)
    e = pd - pm
    e_tan = np.linalg.norm(e - axis * np.einsum("ij,ij->i", e, axis)[:, None], axis=1)
    e_rot = quat.distance(qd, qm)
    demo = gd.skill.samples
    demo_ref = PathReference(demo.position, demo.quaternion)
    own_ref = PathReference(gd.rollout.position, gd.rollout.quaternion)
    e_demo, _ = orientation_error_at_position(demo_ref, pm[grind], qm[grind])
    e_sync, _ = orientation_error_at_position(own_ref, pm[grind], qd[grind])
    first = np.flatnonzero(contact)
    setpoint = float(f_des[grind][0])
    if len(first):
        t0 = tc[first[0]]
        window = (tc >= t0) & (tc <= max(gd.grinding_start, t0 + 0.5))
        peak = float(f_fast[window].max())
    else:
        t0, peak = float("nan"), 0.0
    f_err = f_meas[grind] - f_des[grind]
    mean_f = float(np.mean(demo.force))
    return {
        "simulated_s": result.simulated,
        "wall_s": result.wall,
        "real_time_factor": result.real_time_factor,
        "grinding_window_s": [float(gd.grinding_start), float(t_end)],
        "path_completed": bool(len(done)),
        "contact_fraction": float(np.mean(contact[grind_fast])),
        "first_contact_s": float(t0),
        "first_contact_peak_N": peak,
        "first_contact_peak_ratio": peak / setpoint if setpoint > 0 else float("nan"),
        "force_setpoint_start_N": setpoint,
        "demonstrated_mean_force_N": mean_f,
        "force_rms_error_N": rms(f_err),
        "force_rms_error_pct": 100.0 * rms(f_err) / mean_f,
        "force_max_abs_error_N": float(np.abs(f_err).max()),
        "tangential_error_rms_mm": 1e3 * rms(e_tan[grind]),
        "tangential_error_max_mm": 1e3 * float(e_tan[grind].max()),
        "orientation_tracking_rms_deg": float(np.rad2deg(rms(e_rot[grind]))),
        "orientation_tracking_max_deg": float(np.rad2deg(e_rot[grind].max())),
        "orientation_vs_demo_rms_deg": float(np.rad2deg(rms(e_demo))),
        "orientation_vs_demo_max_deg": float(np.rad2deg(e_demo.max())),
        "synchronization_max_deg": float(np.rad2deg(e_sync.max())),
        "synchronization_rms_deg": float(np.rad2deg(rms(e_sync))),
        "tracking_error_max_mm": 1e3 * float(L["tracking_error"][grind, 0].max()),
        "max_abs_torque_Nm": float(np.abs(L["torque"]).max()),
        **surface_metrics(result, gd, grind),
    }


def true_panel(gd):
    """The real panel of a ``synthetic_surface`` run (at ``workpiece_position + workpiece_error``), else None."""
    panel = gd.scenario.surface_panel
    if panel is None:
        return None
    import dataclasses

    real = np.add(gd.scenario.workpiece_position, gd.scenario.workpiece_error)
    return dataclasses.replace(panel, origin=tuple(float(v) for v in real))


def surface_metrics(result, gd, grind) -> dict:
    """Errors against the ground truth of a ``synthetic_surface`` run ({} for any other run).

    On the grinding window (``grind``, a mask of the control-period logs), at the tool's *actual* (x, y):
    the measured normal force vs the true force field (the coating: ``force_left`` / ``force_right``), the measured
    orientation vs the design orientation (z = minus the true surface normal, x = world x in the tangent plane) and
    the tilt of the tool axis alone against the normal (the disc does not care how it is turned about its axis), and
    the TCP height above the true surface (negative: the pad is pressed in; positive: the flat disc rides on its rim
    over a concave area).  Along the learned path (the skill's rollout, against the modelled panel): the height and
    the orientation error of what the surface encoding + skill generated (the paper's < 3 mm and < 8 deg against the
    design model).
    """
    panel = true_panel(gd)
    if panel is None:
        return {}
    L = result.logs
    pm, qm = L["measured_pose"][grind, :3], L["measured_pose"][grind, 3:]
    x, y = pm[:, 0], pm[:, 1]
    f_true = panel.force(x, y)
    f_err = L["measured_force"][grind, 0] - f_true
    e_design = quat.distance(qm, panel.orientation(x, y))
    cos_axis = -np.einsum("ij,ij->i", quat.tool_axis(qm), panel.normal(x, y))
    e_axis = np.arccos(np.clip(cos_axis, -1.0, 1.0))
    above = pm[:, 2] - panel.height(x, y)
    model = gd.scenario.surface_panel
    ro = gd.rollout
    path_dz = ro.position[:, 2] - model.height(ro.position[:, 0], ro.position[:, 1])
    path_rot = quat.distance(ro.quaternion, model.orientation(ro.position[:, 0], ro.position[:, 1]))
    xi = x - panel.origin[0]
    left, right = xi < -2.0 * panel.force_blend, xi > 2.0 * panel.force_blend
    return {
        "force_field_rms_error_N": rms(f_err),
        "force_field_rms_error_pct": 100.0 * rms(f_err) / float(np.mean(f_true)),
        "force_field_max_abs_error_N": float(np.abs(f_err).max()),
        "force_left_half_mean_N": float(np.mean(L["measured_force"][grind, 0][left])) if left.any() else float("nan"),
        "force_right_half_mean_N": float(np.mean(L["measured_force"][grind, 0][right])) if right.any() else float("nan"),
        "force_field_left_right_N": [float(panel.force_left), float(panel.force_right)],
        "orientation_vs_design_rms_deg": float(np.rad2deg(rms(e_design))),
        "orientation_vs_design_max_deg": float(np.rad2deg(e_design.max())),
        "tool_axis_vs_normal_rms_deg": float(np.rad2deg(rms(e_axis))),
        "tool_axis_vs_normal_max_deg": float(np.rad2deg(e_axis.max())),
        "tcp_above_surface_mean_mm": 1e3 * float(np.mean(above)),
        "tcp_above_surface_min_mm": 1e3 * float(above.min()),
        "tcp_above_surface_max_mm": 1e3 * float(above.max()),
        "skill_path_height_error_max_mm": 1e3 * float(np.abs(path_dz).max()),
        "skill_path_orientation_vs_design_max_deg": float(np.rad2deg(path_rot.max())),
    }


def _plots(result, gd, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L = result.logs
    t = L["t"]
    sigma = L["phase"][:, 0]
    grind = t >= gd.grinding_start
    pm, qm, qd = L["measured_pose"][:, :3], L["measured_pose"][:, 3:], L["desired_pose"][:, 3:]
    demo = gd.skill.samples
    e_demo, idx = orientation_error_at_position(PathReference(demo.position, demo.quaternion), pm[grind], qm[grind])
    s_mm = 1e3 * demo.arc_length * idx / (len(demo.position) - 1)
    files = []

    surface = gd.scenario.surface_path.given
    panel = true_panel(gd)
    demo_name = "generated surface path" if surface else "demonstration"

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(s_mm, np.rad2deg(e_demo), label=f"measured vs {demo_name} (same position)")
    ax.plot(s_mm, np.rad2deg(quat.distance(qd[grind], qm[grind])), label="measured vs commanded (same time)", alpha=0.8)
    if panel is not None:
        ax.plot(s_mm, np.rad2deg(quat.distance(qm[grind], panel.orientation(pm[grind, 0], pm[grind, 1]))),
                label="measured vs design (true surface, same position)", alpha=0.8)
    _label(ax, "position along the " + ("generated surface path" if surface else "demonstrated path") + " [mm]",
           "orientation error [deg]",
           "Tool orientation error along the " + ("surface path" if surface else "chamfer"))
    files.append(_save(fig, out / "orientation_error.png"))

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, L["desired_force"][:, 0], label="desired (force RBF on the phase)")
    ax.plot(L["t_contact"], L["contact"][:, 0], label="measured (hydroelastic contact)", alpha=0.8)
    if panel is not None:
        ax.plot(t[grind], panel.force(pm[grind, 0], pm[grind, 1]), "k--", lw=1,
                label=f"force field at the tool (truth: {panel.force_left:g} N left, {panel.force_right:g} N right)")
    ax.axvline(gd.grinding_start, color="k", ls=":", label="grinding starts")
    _label(ax, "time [s]", "normal force [N]", "Normal force along the tool axis")
    files.append(_save(fig, out / "force.png"))

    fig, ax = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    ax[0].plot(t, sigma)
    ax[0].set_ylabel("phase sigma [-]")
    ax[0].grid(alpha=0.3)
    ax[1].plot(t, L["phase"][:, 1], label="sigma_dot [1/s]")
    ax[1].plot(t, 1e3 * L["tracking_error"][:, 0] / max(gd.scenario.stop_distance * 1e3, 1e-9) * L["phase"][:, 1].max(),
               label="tracking error (scaled: stop distance = top)", alpha=0.6)
    _label(ax[1], "time [s]", "rate")
    ax[0].set_title("Shared geodesic phase")
    files.append(_save(fig, out / "phase.png"))

    fig, ax = plt.subplots(figsize=(7, 5) if surface else (6, 5))
    if surface:
        _surface_background(fig, ax, gd, panel)
    ax.plot(1e3 * demo.position[:, 0], 1e3 * demo.position[:, 1], "k-", lw=3, alpha=0.3, label=demo_name)
    ax.plot(1e3 * L["desired_pose"][grind, 0], 1e3 * L["desired_pose"][grind, 1], label="commanded")
    ax.plot(1e3 * pm[grind, 0], 1e3 * pm[grind, 1], "--", label="measured")
    ax.set_aspect("equal")
    _label(ax, "x [mm]", "y [mm]", "TCP path (top view)")
    files.append(_save(fig, out / "path.png"))
    if surface:
        files.append(_surface_profile(plt, result, gd, panel, grind, out))
    return files


def _surface_background(fig, ax, gd, panel) -> None:
    """Top view behind the path: the true surface height (or the encoded one) and the demonstration passes."""
    from .diagram import surface_from_scenario

    demos, model = surface_from_scenario(gd.scenario)
    if panel is not None:
        o = panel.origin
        gx, gy = np.meshgrid(np.linspace(o[0] - 0.5 * panel.size_x, o[0] + 0.5 * panel.size_x, 161),
                             np.linspace(o[1] - 0.5 * panel.size_y, o[1] + 0.5 * panel.size_y, 121))
        gz, what = panel.height(gx, gy) - o[2], "true surface height"
        ax.axvline(1e3 * o[0], color="0.3", lw=0.8, ls=":",
                   label=f"force field: {panel.force_left:g} N left | {panel.force_right:g} N right")
    else:
        (x0, x1), (y0, y1) = model.bounds
        gx, gy = np.meshgrid(np.linspace(x0, x1, 161), np.linspace(y0, y1, 121))
        gz, what = model.height_at(gx, gy) - float(np.mean(model.positions[:, 2])), "encoded surface height"
    cs = ax.contourf(1e3 * gx, 1e3 * gy, 1e3 * gz, levels=20, cmap="terrain", alpha=0.6)
    fig.colorbar(cs, ax=ax, label=f"{what} [mm]", shrink=0.8)
    for k, d in enumerate(demos):
        ax.plot(1e3 * d.position[:, 0], 1e3 * d.position[:, 1], color="0.35", lw=0.6, alpha=0.6,
                label="demonstrated passes" if k == 0 else None)
    sp = gd.scenario.surface_path
    ax.plot(1e3 * sp.start[0], 1e3 * sp.start[1], "go", label="start")
    ax.plot(1e3 * sp.goal[0], 1e3 * sp.goal[1], "rs", label="goal")


def _surface_profile(plt, result, gd, panel, grind, out: Path) -> str:
    """TCP height against the surface and the normal force, both along the path's x."""
    L = result.logs
    pm, pd = L["measured_pose"][grind, :3], L["desired_pose"][grind, :3]
    x_mm = 1e3 * pm[:, 0]
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    if panel is not None:
        ax[0].plot(x_mm, 1e3 * (pm[:, 2] - panel.height(pm[:, 0], pm[:, 1])), label="measured TCP - true surface")
        ax[0].plot(1e3 * pd[:, 0], 1e3 * (pd[:, 2] - panel.height(pd[:, 0], pd[:, 1])),
                   label="commanded TCP - true surface", alpha=0.8)
        ax[0].axhline(0.0, color="k", lw=0.8)
        _label(ax[0], "", "height [mm]", "TCP height above the true surface (< 0: pad pressed in, > 0: on its rim)")
    else:
        ax[0].plot(x_mm, 1e3 * pm[:, 2], label="measured TCP z")
        ax[0].plot(1e3 * pd[:, 0], 1e3 * pd[:, 2], label="commanded TCP z", alpha=0.8)
        _label(ax[0], "", "z [mm]", "TCP height")
    ax[1].plot(1e3 * pd[:, 0], L["desired_force"][grind, 0], label="desired (force RBF)")
    ax[1].plot(x_mm, L["measured_force"][grind, 0], label="measured", alpha=0.8)
    if panel is not None:
        ax[1].plot(x_mm, panel.force(pm[:, 0], pm[:, 1]), "k--", lw=1, label="force field at the tool (truth)")
        ax[1].axvline(1e3 * panel.origin[0], color="0.3", lw=0.8, ls=":")
    _label(ax[1], "x [mm] (left half | right half)", "normal force [N]", "Normal force along the path")
    return _save(fig, out / "surface_profile.png")


def _label(ax, xlabel: str, ylabel: str, title: str | None = None) -> None:
    """Axis labels, optional title, a light grid and the legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path.name


def write_report(result, gd, out) -> dict:
    """Write metrics.json, the plots and (if recorded) replay.html into ``out``; returns the metrics."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    metrics = grinding_metrics(result, gd)
    metrics["plots"] = _plots(result, gd, out)
    if result.html is not None:
        (out / "replay.html").write_text(result.html)
        metrics["replay"] = "replay.html"
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    return metrics


def run_scenario(scenario, out, *, meshcat: bool = False, record_html: bool | None = None) -> dict:
    """Learn the scenario's skill, simulate it and write the report folder; returns the metrics."""
    from .diagram import build_grinding_diagram, make_meshcat, simulate, skill_from_scenario

    t0 = time.perf_counter()
    skill = skill_from_scenario(scenario)
    record = scenario.visualization.record_html if record_html is None else record_html
    mc = make_meshcat() if (meshcat or scenario.visualization.meshcat or record) else None
    if mc is not None and (meshcat or scenario.visualization.meshcat):
        print(f"meshcat: {mc.web_url()}")
    gd = build_grinding_diagram(scenario, skill, meshcat=mc)
    result = simulate(gd, record=record)
    metrics = write_report(result, gd, out)
    metrics["total_wall_s"] = time.perf_counter() - t0
    (Path(out) / "metrics.json").write_text(json.dumps(metrics, indent=2))
    return metrics


def simulate_scenario_file(path, out, *, meshcat: bool = False) -> dict:
    """``geodmp-drake simulate``: load a scenario YAML, run it, write the report, print a summary."""
    from .scenario import load_scenario

    scenario = load_scenario(path)
    metrics = run_scenario(scenario, out, meshcat=meshcat)
    keys = ("real_time_factor", "contact_fraction", "force_rms_error_pct", "first_contact_peak_ratio",
            "tangential_error_max_mm", "orientation_tracking_max_deg", "orientation_vs_demo_max_deg",
            "synchronization_max_deg", "force_field_rms_error_pct", "orientation_vs_design_max_deg")
    keys = [k for k in keys if k in metrics]
    width = max(len(k) for k in keys)
    for k in keys:
        print(f"{k:<{width}}  {metrics[k]:.4g}")
    print(f"report -> {out}")
    return metrics


def print_summary(metrics: dict, rows=SUMMARY_ROWS) -> None:
    """Print the rows (label, key or pair of keys, unit, scale) of ``metrics`` that it has, one per line."""
    for label, key, unit, scale in rows:
        keys = key if isinstance(key, tuple) else (key,)
        if not all(k in metrics for k in keys):
            continue
        value = " / ".join(f"{metrics[k] * scale:.4g}" for k in keys)
        print(f"{label:<36} {value:>10} {unit}")


def report_script(argv, *, name: str, description: str, scenario: str, out: str, rows=SUMMARY_ROWS) -> int:
    """The body of the ``diagrams/*_grinding.py`` scripts: ``[--scenario YAML] [--out DIR] [--meshcat] [--no-html]``,
    run the scenario, write the report folder, print the summary rows; returns the exit code (2 on bad input)."""
    import argparse
    import sys

    ap = argparse.ArgumentParser(prog=name, description=description)
    ap.add_argument("--scenario", default=scenario)
    ap.add_argument("--out", default=out)
    ap.add_argument("--meshcat", action="store_true", help="open the live meshcat viewer (prints its URL)")
    ap.add_argument("--no-html", action="store_true", help="skip the replay.html recording (faster)")
    args = ap.parse_args(argv)

    from .scenario import load_scenario

    try:
        metrics = run_scenario(load_scenario(args.scenario), args.out, meshcat=args.meshcat,
                               record_html=False if args.no_html else None)
    except ValueError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    print_summary(metrics, rows)
    print(f"report -> {args.out}")
    return 0
