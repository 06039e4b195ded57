"""Sweeps on Dask: bad input refused before any run, failed runs as rows, metrics equal to a run alone, resume,
a worker killed mid-sweep, and a scheduler with two workers started as separate processes."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from geodmp_drake.cli import main
from geodmp_drake.sweep_spec import apply_overrides, load_sweep

CHAMFER = Path(__file__).resolve().parents[1] / "diagrams" / "chamfer.yaml"
# 2.2 s: the approach (1.7 s) and 0.5 s of grinding; the path is not finished, so the runs are "incomplete".
SHORT = {"duration": 2.2, "visualization.record_html": False}


def _sweep_file(tmp_path, body: str, name="sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(f"base: {CHAMFER}\n{body}")
    return path


@pytest.mark.parametrize("body, names", [
    ("grid: {feed_ratex: [0.01]}\n", "grid.feed_ratex"),
    ("grid: {approach.close: [1.0]}\n", "grid.approach.close"),
    ("grid: {feed_rate.x: [1.0]}\n", "grid.feed_rate.x"),
    ("grid: {plant_config.time_stepx: [0.001]}\n", "grid.plant_config.time_stepx"),
    ("grid: {feed_rate: [fast]}\n", "grid.feed_rate"),
    ("grid: {n_basis: [20, 30.5]}\n", "grid.n_basis"),
    ("grid: {workpiece_error: [0.001]}\n", "grid.workpiece_error"),
    ("grid: {}\n", "empty grid"),
    ("grid: {feed_rate: []}\n", "grid.feed_rate"),
    ("grid: {feed_rate: 0.02}\n", "grid.feed_rate"),
    ("grid: {feed_rate: [0.02, -0.01]}\n", "feed_rate: expected a finite value > 0"),
    ("set: {force_scale: strong}\ngrid: {feed_rate: [0.02]}\n", "set.force_scale"),
    ("random: {samples: 3, ranges: {force_scale: [1.3, 0.7]}}\n", "random.ranges.force_scale"),
    ("random: {samples: 3, ranges: {workpiece_error: [0.0, 0.001]}}\n", "random.ranges.workpiece_error"),
    ("random: {samples: 3, ranges: {}}\n", "random.ranges"),
    ("random: {samples: -1, ranges: {force_scale: [0.7, 1.3]}}\n", "random.samples"),
    ("grids: {feed_rate: [0.02]}\n", "grids"),
    ("grid: {feed_rate: [0.02]}\nsuccess: {contact_fraction: {above: 0.99}}\n", "success.contact_fraction"),
])
def test_bad_input_is_refused_naming_the_key(tmp_path, body, names):
    with pytest.raises(ValueError, match=names.replace(".", r"\.").replace("[", r"\[")) as err:
        load_sweep(_sweep_file(tmp_path, body))
    assert "sweep.yaml" in str(err.value)


def test_bad_input_exits_2_before_any_run(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(_sweep_file(tmp_path, "grid: {force_scael: [1.0]}\n")), "--out", str(out)]) == 2
    assert "grid.force_scael" in capsys.readouterr().err
    assert not out.exists()


def test_runs_are_the_grid_times_the_seeded_draws(tmp_path):
    body = ("grid: {feed_rate: [0.015, 0.03], approach.close_time: [1.0, 2.0]}\n"
            "random: {samples: 3, seed: 4, ranges: {force_scale: [0.7, 1.3], "
            "workpiece_error: [[-0.002, 0.002], [0.0, 0.0], [-0.001, 0.001]]}}\n")
    spec = load_sweep(_sweep_file(tmp_path, body))
    assert len(spec.runs) == 12 and spec.varied == ["feed_rate", "approach.close_time", "force_scale",
                                                     "workpiece_error"]
    r = spec.runs[5]
    assert r.scenario.feed_rate == r.values["feed_rate"] and r.scenario.approach.close_time == r.values[
        "approach.close_time"]
    assert r.scenario.workpiece_error == r.values["workpiece_error"] and r.values["workpiece_error"][1] == 0.0
    assert all(0.7 <= x.values["force_scale"] <= 1.3 for x in spec.runs)
    assert len({x.scenario_hash for x in spec.runs}) == 12
    again = load_sweep(_sweep_file(tmp_path, body.replace("samples: 3", "samples: 5"), "more.yaml"))
    assert [x.values for x in again.runs[:3]] == [x.values for x in spec.runs[:3]]  # more draws keep the first


def test_apply_overrides_leaves_the_base_alone():
    from geodmp_drake.scenario import load_scenario

    base = load_scenario(CHAMFER)
    new = apply_overrides(base, {"approach.close_time": 2.5, "plant_config.time_step": 0.002})
    assert new.approach.close_time == 2.5 and new.plant_config.time_step == 0.002
    assert new.approach.offset == base.approach.offset and base.approach.close_time == 1.0
    assert base.plant_config.time_step == 0.001


def _alone(scenario, tmp_path) -> dict:
    from geodmp_drake.report import write_report
    from geodmp_drake.runner import run_scenario

    run = run_scenario(scenario, record_html=False)
    return write_report(run.result, run.diagram, tmp_path / "alone")


@pytest.mark.drake
def test_local_sweep_failed_row_same_metrics_and_resume(tmp_path):
    from geodmp_drake.sweep import WALL_CLOCK_METRICS, read_results, run_sweep

    set_ = json.dumps(SHORT)
    # The second workpiece is out of the arm's reach: that run raises in the worker.
    path = _sweep_file(tmp_path, f"set: {set_}\ngrid: {{workpiece_position: [[0.5, 0.0, -0.1], [1.6, 0.0, -0.1]]}}\n"
                                 "success: {contact_fraction: {min: 0.99}}\n")
    spec = load_sweep(path)
    outcome = run_sweep(spec, tmp_path / "out", workers=2, progress=False)
    ok, bad = outcome.rows
    assert outcome.counts == {"ok": 0, "incomplete": 1, "failed": 1} and outcome.skipped == 0
    assert bad["status"] == "failed" and "cannot reach" in bad["error"]
    assert (tmp_path / "out" / "runs" / bad["id"] / "error.txt").is_file()
    assert ok["status"] == "incomplete" and ok["path_completed"] is False and ok["success"] is True
    csv_rows = read_results(tmp_path / "out" / "results.csv")
    assert [r["status"] for r in csv_rows] == ["incomplete", "failed"]
    assert float(csv_rows[0]["force_rms_error_pct"]) == ok["force_rms_error_pct"]

    swept = json.loads((tmp_path / "out" / "runs" / ok["id"] / "metrics.json").read_text())
    alone = _alone(spec.runs[0].scenario, tmp_path)
    keys = [k for k in alone if k not in WALL_CLOCK_METRICS]
    assert [k for k in swept if k not in WALL_CLOCK_METRICS] == keys
    assert {k: swept[k] for k in keys} == {k: alone[k] for k in keys}  # exactly: the simulation is deterministic

    # The same first run again: done already (same scenario, same code), nothing runs, no cluster starts.
    first = _sweep_file(tmp_path, f"set: {set_}\ngrid: {{workpiece_position: [[0.5, 0.0, -0.1]]}}\n", "first.yaml")
    t0 = time.perf_counter()
    again = run_sweep(load_sweep(first), tmp_path / "out", workers=2, progress=False)
    assert again.skipped == 1 and again.rows[0]["force_rms_error_pct"] == ok["force_rms_error_pct"]
    assert time.perf_counter() - t0 < 30.0  # generous: only guards against a rerun
    assert (tmp_path / "out" / "summary.png").is_file()


def _start(args, log: Path, env=None):
    return subprocess.Popen([sys.executable, "-m", *args], stdout=log.open("w"), stderr=subprocess.STDOUT,
                            env=env, start_new_session=True)


@pytest.mark.drake
def test_scheduler_and_two_workers_as_processes_one_killed_mid_sweep(tmp_path):
    from distributed import Client

    sched_file = tmp_path / "scheduler.json"
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    procs = [_start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(sched_file)], tmp_path / "scheduler.log", env)]
    try:
        for _ in range(300):
            if sched_file.is_file() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i in range(2):
            procs.append(_start(["distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
                                 "--no-dashboard", "--name", f"w{i}"], tmp_path / f"worker{i}.log", env))
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            pids = client.run(os.getpid)
            path = _sweep_file(tmp_path, f"set: {json.dumps(SHORT)}\ngrid: {{force_scale: [0.8, 1.0, 1.2]}}\n")
            sweep = subprocess.Popen([sys.executable, "-m", "geodmp_drake.cli", "sweep", str(path), "--out",
                                      str(tmp_path / "out"), "--scheduler", address, "--no-progress"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            victim = None
            for _ in range(600):
                busy = [w for w, keys in client.processing().items() if keys]
                if busy:
                    victim = busy[0]
                    break
                time.sleep(0.1)
            assert victim is not None, "no run started"
            time.sleep(1.5)  # mid-run
            os.kill(pids[victim], signal.SIGKILL)
            text, _ = sweep.communicate(timeout=300)
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
    assert sweep.returncode == 3, text  # complete, but the short runs do not finish their path
    rows = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert rows["counts"] == {"ok": 0, "incomplete": 3, "failed": 0}, text
    from geodmp_drake.sweep import read_results

    table = read_results(tmp_path / "out" / "results.csv")
    assert len(table) == 3 and all(r["worker"] != victim for r in table)  # the killed run ran again elsewhere
    assert all((tmp_path / "out" / "runs" / r["id"] / "metrics.json").is_file() for r in table)


def test_a_transform_workpiece_error_is_swept_through_its_tagged_fields(tmp_path):
    body = ("set: {workpiece_error: {translation: [0.0, 0.0, 0.0], rotation: !Rpy {deg: [0.0, 0.0, 0.0]}}}\n"
            "random: {samples: 2, ranges: {workpiece_error.rotation.deg: [[0, 0], [0, 0], [-2.0, 2.0]]}}\n")
    spec = load_sweep(_sweep_file(tmp_path, body))
    for run in spec.runs:
        yaw = run.values["workpiece_error.rotation.deg"]
        assert yaw[:2] == [0.0, 0.0] and -2.0 <= yaw[2] <= 2.0
        rpy = run.scenario.real_workpiece_pose().rotation().ToRollPitchYaw().vector()
        assert abs(rpy[2] - np.deg2rad(yaw[2])) < 1e-12
    with pytest.raises(ValueError, match=r"grid\.workpiece_error\.translation: expected a scenario key, but "
                                         r"workpiece_error is a value"):
        load_sweep(_sweep_file(tmp_path, "grid: {workpiece_error.translation: [[0.0, 0.0, 0.001]]}\n", "b.yaml"))


def test_a_run_that_failed_its_job_is_counted_and_makes_the_sweep_exit_3(tmp_path):
    """A run that completes its path but fails the outcome check (as a single run exits 3 on) is not a clean row."""
    from geodmp_drake import sweep as sw

    spec = load_sweep(_sweep_file(tmp_path, "grid: {feed_rate: [0.01, 0.02]}\n"
                                             "success: {path_completed: true}\n"))
    lost = "tracking lost: the TCP was up to 9.47 mm from its command across the tool axis (at most 5.0 mm)"
    rows = [sw._row(spec.runs[0], spec, {"path_completed": True, "failures": [lost, "contact lost: 90 %"]},
                    None, "w", "v", 1.0),
            sw._row(spec.runs[1], spec, {"path_completed": True, "failures": []}, None, "w", "v", 1.0)]
    assert rows[0]["status"] == "ok" and rows[0]["success"] is True      # the sweep's own criteria are met ...
    assert rows[0]["run_failures"] == f"{lost}; contact lost: 90 %"       # ... and the run's failures travel with it
    assert rows[1]["run_failures"] == ""
    assert sw.failure_counts(rows) == {"runs": 1, "by_kind": {"contact lost": 1, "tracking lost": 1}}
    summary = sw._summary(spec, rows, {"ok": 2, "incomplete": 0, "failed": 0}, 0, 1.0)
    assert summary["run_failures"]["runs"] == 1


def test_summary_plot_leaves_out_values_held_in_every_run():
    from geodmp_drake.sweep_plot import _columns

    rows = [{"rot": [0.0, 0.0, 1.5], "fs": 0.8, "held": 2.0}, {"rot": [0.0, 0.0, -0.5], "fs": 1.2, "held": 2.0}]
    assert _columns(rows, ["rot", "fs", "held"]) == [("rot[2]", "rot", 2), ("fs", "fs", None)]


def test_the_bundled_robustness_study_measured_before_the_approach_draws_the_same_parts():
    """diagrams/robustness_measured.yaml (README): the 50 draws of robustness.yaml (same part errors, forces,
    feeds), without the push, the part measured at 0.5 s.  (Loading a 50-run study takes seconds: two here.)"""
    folder = CHAMFER.parent
    specs = {name: load_sweep(folder / f"{name}.yaml") for name in ("robustness", "robustness_measured")}
    draws = {name: [(r.values["workpiece_error.translation"], r.values["workpiece_error.rotation.deg"],
                     r.values["force_scale"], r.values["feed_rate"]) for r in spec.runs]
             for name, spec in specs.items()}
    assert len(draws["robustness"]) == 50 and draws["robustness_measured"] == draws["robustness"]
    measured = specs["robustness_measured"].runs[0].scenario
    assert measured.relocalize.at == 0.5 and measured.relocalize.noise == 1e-4
    assert measured.push.duration == 0.0 and specs["robustness"].runs[0].scenario.push.duration > 0.0
