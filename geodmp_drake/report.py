"""From a simulated grinding run to a report folder: metrics JSON, PNG plots and the meshcat replay.

    geodmp-drake simulate diagrams/chamfer.yaml --out out/chamfer

writes ``metrics.json``, ``orientation_error.png``, ``force.png``, ``phase.png``, ``path.png`` and ``replay.html``.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from . import quaternion as quat
from .metrics import PathReference, orientation_error_at_position, rms

__all__ = ["grinding_metrics", "write_report", "simulate_scenario_file", "run_scenario"]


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

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(s_mm, np.rad2deg(e_demo), label="measured vs demonstration (same position)")
    ax.plot(s_mm, np.rad2deg(quat.distance(qd[grind], qm[grind])), label="measured vs commanded (same time)", alpha=0.8)
    _label(ax, "position along the demonstrated path [mm]", "orientation error [deg]", "Tool orientation error along the chamfer")
    files.append(_save(fig, out / "orientation_error.png"))

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, L["desired_force"][:, 0], label="desired (force RBF on the phase)")
    ax.plot(L["t_contact"], L["contact"][:, 0], label="measured (hydroelastic contact)", alpha=0.8)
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

    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(1e3 * demo.position[:, 0], 1e3 * demo.position[:, 1], "k-", lw=3, alpha=0.3, label="demonstration")
    ax.plot(1e3 * L["desired_pose"][grind, 0], 1e3 * L["desired_pose"][grind, 1], label="commanded")
    ax.plot(1e3 * pm[grind, 0], 1e3 * pm[grind, 1], "--", label="measured")
    ax.set_aspect("equal")
    _label(ax, "x [mm]", "y [mm]", "TCP path (top view)")
    files.append(_save(fig, out / "path.png"))
    return files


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
            "synchronization_max_deg")
    width = max(len(k) for k in keys)
    for k in keys:
        print(f"{k:<{width}}  {metrics[k]:.4g}")
    print(f"report -> {out}")
    return metrics
