"""diagrams/surface_coverage.py: the fine-grinding passes over the panel (paper section IV.B), ``--quick`` on the two
short b passes (b1 on the 20 N left half, b6 on the 12 N right half; about 14 s of simulated time, ~12 s wall on a
2-core machine), and its input checks."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("pydrake")

pytestmark = pytest.mark.drake

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "diagrams" / "surface_coverage.py"


@pytest.fixture(scope="module")
def coverage():
    spec = importlib.util.spec_from_file_location("surface_coverage", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def quick_run(coverage, tmp_path_factory):
    out = tmp_path_factory.mktemp("surface_coverage")
    rc = coverage.main(["--quick", "--passes", "b", "--out", str(out)])
    return rc, out


def test_quick_b_passes_keep_contact_and_track_the_force(quick_run):
    rc, out = quick_run
    assert rc == 0
    report = json.loads((out / "coverage_metrics.json").read_text())
    runs, tot = report["passes"], report["totals"]
    assert [m["name"] for m in runs] == ["b1", "b6"]
    for m in runs:
        assert "error" not in m and m["path_completed"], m["name"]
        assert m["contact_fraction"] >= 0.99  # measured 1.0 on both
        assert m["force_rms_error_pct"] <= 5.0  # measured 0.84 % (b1), 2.38 % (b6)
        assert m["orientation_vs_design_max_deg"] <= 8.0  # measured 1.9 deg
        assert m["disc_rim_clearance_mm"] > 0.0  # the disc stays on the panel (measured 1.3-1.5 mm)
    # b1 is on the thick-coating (20 N) half, b6 on the thin (12 N) one: measured 20.0 and 12.1 N.
    assert runs[0]["force_left_half_mean_N"] == pytest.approx(20.0, abs=1.0)
    assert runs[1]["force_right_half_mean_N"] == pytest.approx(12.0, abs=1.0)
    assert tot["simulated_passes"] == 2 and tot["targets_met"]
    for name in ("coverage.png", "pass_errors.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000, name


@pytest.mark.parametrize("argv, message", [
    (["--passes", "c"], "invalid choice"),
    (["--margin", "-0.01"], "expected a finite distance >= 0 m"),
    (["--margin", "nan"], "expected a finite distance >= 0 m"),
])
def test_bad_arguments_exit_with_a_usage_error(coverage, capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        coverage.main(argv)
    assert exc.value.code == 2 and message in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--margin", "0.07"], "margin: expected less than half the domain's smaller side"),
    (["--scenario", str(ROOT / "diagrams" / "chamfer.yaml")], "expected demonstration: synthetic_surface"),
    (["--scenario", "no_such.yaml"], "expected an existing YAML file"),
])
def test_bad_input_is_refused_before_anything_is_simulated(coverage, capsys, tmp_path, argv, message):
    assert coverage.main(argv + ["--out", str(tmp_path / "out")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_pass_that_cannot_be_run_is_reported_not_dropped(coverage, monkeypatch, tmp_path, capsys):
    """Both quick a passes made unreachable (no simulation): exit 1, the errors in the JSON, the plots still made."""
    import geodmp_drake.diagram

    def unreachable(scenario, skill, **kwargs):
        raise ValueError("start/path: the robot cannot reach the skill's path (test)")

    monkeypatch.setattr(geodmp_drake.diagram, "build_grinding_diagram", unreachable)
    assert coverage.main(["--quick", "--passes", "a", "--out", str(tmp_path)]) == 1
    report = json.loads((tmp_path / "coverage_metrics.json").read_text())
    assert [m["name"] for m in report["passes"]] == ["a1", "a7"]
    assert all("cannot reach" in m["error"] for m in report["passes"])
    assert report["totals"]["failed"] == ["a1", "a7"] and report["totals"]["simulated_passes"] == 0
    assert "FAILED" in capsys.readouterr().out
    for name in ("coverage.png", "pass_errors.png"):
        assert (tmp_path / name).is_file()
