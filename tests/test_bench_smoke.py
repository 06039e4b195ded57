"""Smoke test of the benchmarks: ``--quick`` runs into a temporary folder and the JSON has the expected keys."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import shared_data_dir

ROOT = Path(__file__).resolve().parent.parent
RLASA = shared_data_dir() / "r_lasa_uq"


def _run(script: str, out: Path, *extra: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / script), "--quick", "--out", str(out), *extra],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{script} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    return proc


def test_orientation_accuracy_quick(tmp_path):
    proc = _run("orientation_accuracy.py", tmp_path)
    data = json.loads((tmp_path / "orientation_accuracy.json").read_text())
    for key in ("config", "notes", "results", "reduction_at_n30", "residual_before_blend", "reference_floor",
                "targets", "plots", "environment"):
        assert key in data, key
    methods = {r["method"] for r in data["results"]}
    assert {"geo", "time", "quat", "riemannian"} <= methods
    assert {r["timing"] for r in data["results"]} == {"demo", "feed"}
    for r in data["results"]:
        for k in ("max_deg", "rms_deg", "max_gt_deg", "final_goal_deg", "path_deviation_max_mm"):
            assert isinstance(r[k], float) and r[k] >= 0.0, (k, r)
    red = data["reduction_at_n30"]["100Hz"]["feed"]
    assert {"vs_quat_pct", "vs_riemannian_pct", "met"} <= set(red)
    for name in data["plots"]:
        assert (tmp_path / name).stat().st_size > 10_000
    assert "Orientation error" in proc.stdout


@pytest.mark.skipif(not any(RLASA.glob("*_UQ.mat")), reason="R-LASA data not available")
def test_rlasa_quick(tmp_path):
    pytest.importorskip("movement_primitives")
    _run("rlasa.py", tmp_path, "--jobs", "1", "--data", str(RLASA))
    data = json.loads((tmp_path / "rlasa.json").read_text())
    for key in ("config", "notes", "summary", "targets", "shapes", "rows", "environment"):
        assert key in data, key
    assert {s["method"] for s in data["summary"]} == {"geo", "time", "quat", "riemannian", "cartesian"}
    assert {"geo_mean_error_le_cartesian", "geo_position_deviation_le_cartesian", "geo_final_within_0.1deg"} <= set(data["targets"])
    row = next(r for r in data["rows"] if r["method"] == "geo" and r["timing"] == "demo")
    for k in ("pos_mean_deg", "pos_max_deg", "chart_mean_deg", "time_mean_deg", "final_deg", "residual_deg"):
        assert isinstance(row[k], float), k
    assert len(data["shapes"]) >= 1


def test_simulation_speed_quick(tmp_path):
    _run("simulation_speed.py", tmp_path, "--repeats", "1")
    data = json.loads((tmp_path / "simulation_speed.json").read_text())
    for key in ("config", "load_average", "summary", "ratios", "targets", "runs", "notes"):
        assert key in data, key
    # Timing is reported, not asserted (noisy machines); the runs must have simulated and kept contact.
    assert all(r["simulated_s"] > 0 for r in data["runs"])
    removal = [r for r in data["runs"] if r["config"] == "full_removal"]
    assert removal and all(r["removed_volume_mm3"] > 0.0 for r in removal)
    assert "full_removal_over_full_le_1.3_cpu" in data["targets"]
    # the chunked ratio: both diagrams advanced over the same span, each costing CPU time
    assert data["chunked"] and all(c["full_cpu_s"] > 0.0 and c["baseline_matched_cpu_s"] > 0.0
                                   for c in data["chunked"])
    assert "full_over_baseline_matched_le_1.3_chunked_cpu" in data["targets"]
    # the separate ratio: each diagram in a process of its own, both advanced over the same span
    assert data["separate"] and all(c["full_cpu_s"] > 0.0 and c["full_removal_cpu_s"] > 0.0
                                    and c["baseline_matched_cpu_s"] > 0.0 for c in data["separate"])
    assert {"full_over_baseline_matched_le_1.3_separate_cpu",
            "full_removal_over_full_le_1.3_separate_cpu"} <= set(data["targets"])


def test_control_cost_quick(tmp_path):
    proc = _run("control_cost.py", tmp_path)
    data = json.loads((tmp_path / "control_cost.json").read_text())
    for key in ("span_s", "rounds", "medians", "by_step_median_us", "replay_contact_log_max_deviation", "environment"):
        assert key in data, key
    # the replay is the full run's motion and contact bit for bit (what makes full - replay the control chain's cost)
    assert data["replay_contact_log_max_deviation"] == 0.0
    r = data["rounds"][0]
    assert all(r[f"{k}_us_per_step"] > 0.0 for k in ("full", "replay", "baseline_matched"))
    assert len(r["by_step_us"]["full"]) == 4 and all(v > 0.0 for v in r["by_step_us"]["replay"])
    assert "the control chain (full - replay)" in proc.stdout


def test_idle_cost_quick(tmp_path):
    _run("idle_cost.py", tmp_path, "--count", "3")
    data = json.loads((tmp_path / "idle_cost.json").read_text())
    kinds = {r["kind"]: r for r in data["rows"]}
    assert set(kinds) == {"plant_alone", "python_state", "python_publish", "python_update", "cpp_zoh",
                          "python_groups"}
    assert kinds["plant_alone"]["extra_us_per_step"] == 0.0 and kinds["python_state"]["count"] == 3
    assert all(r["us_per_step"] > 0.0 and len(r["by_place_us"]) == 4 for r in data["rows"])


@pytest.mark.parametrize("script, args, message", [
    ("control_cost.py", ["--kp", "-1"], "--kp: expected a joint stiffness > 0, got -1.0"),
    ("control_cost.py", ["--start", "5", "--end", "4"], "expected 0 <= start < end"),
    ("idle_cost.py", ["--count", "0"], "--count: expected at least 1 system, got 0"),
])
def test_cost_benches_refuse_bad_arguments(tmp_path, script, args, message):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / script), "--out", str(tmp_path), *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0 and message in proc.stderr, proc.stderr[-2000:]


def test_surface_encoding_quick(tmp_path):
    proc = _run("surface_encoding.py", tmp_path)
    data = json.loads((tmp_path / "surface_encoding.json").read_text())
    for key in ("config", "notes", "results", "path", "plots", "environment"):
        assert key in data, key
    assert {"least_squares", "lwr", "zero_order"} <= {r["method"] for r in data["results"]}
    for r in data["results"]:
        for k in ("height_rmse_mm", "height_max_mm", "orientation_max_deg", "force_rmse_n"):
            assert isinstance(r[k], float) and r[k] >= 0.0, (k, r)
    assert data["path"]["path_height_max_mm"] < 3.0 and data["path"]["path_orientation_max_deg"] < 8.0
    assert {s["surface"] for s in data["surfaces"]} == {"panel", "saddle", "ridge", "bump (unseen)"}
    assert all(s["grid_choice"]["grid"] and s["radius_choice"]["radius_m"] > 0.0 for s in data["surfaces"])
    for r in (r for s in data["surfaces"] for r in s["rows"]):
        assert r["path_height_max_mm"] >= 0.0 and r["path_orientation_max_deg"] >= 0.0, r
    assert data["orientation_speed"]["ratio_grid_to_height"] > 0.0
    for name in data["plots"]:
        assert (tmp_path / name).stat().st_size > 10_000
    assert "least_squares" in proc.stdout
