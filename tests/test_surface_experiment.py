"""The coating experiment's quick variant end to end (Drake): the flat plan over the demonstrated area (run past
the panel's edges), the disc overhanging the panel's edge, set down moving and lifted at the stop."""
from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("pydrake")


@pytest.mark.drake
def test_quick_flat_plan_grinds_only_while_moving_and_only_the_panel(tmp_path):
    from geodmp_drake.coating_contact import trim_dwell
    from geodmp_drake.experiments.surface import MIN_FEED, load_tool_steps, run_surface_experiment
    from geodmp_drake.removal_sinks import DISC_FACE_OFFSET, removal_sink
    from geodmp_drake.scenario import load_scenario
    from geodmp_drake.experiments.surface import SCENARIO

    m = run_surface_experiment(tmp_path, quick=True)  # the default plan, flat
    assert m["plan"] == "flat" and m["passes"] == ["a1", "b1"]
    learned = m["modes"]["learned"]
    for p in learned["passes"]:
        assert p["path_completed"]
        assert 0.3 < p["dwell_trimmed_s"] < 3.0  # the disc stood at both ends as simulated; not ground
    # the outer pass runs on the demonstrated area's edge, past the panel's: its disc overhangs the panel, nothing
    # beyond is dosed, and the learned force there is eased (the demonstrations kept the pressure)
    assert all(p["mean_force_N"] < 0.5 * 12.0 for p in learned["passes"])
    z = np.load(tmp_path / "dose_learned.npz")
    assert not z["dose"][~z["on_part"]].any() and not z["footprint"][~z["on_part"]].any()
    assert z["footprint"].sum() == learned["footprint_cells"] > 0
    # the dose is the replay of the steps while the disc moves, from the recorded (untrimmed) steps
    base = load_scenario(SCENARIO)
    sink = removal_sink(base)  # the panel's map, reaching past the edges as far as the demonstrations ran
    names, steps = load_tool_steps(tmp_path / "tool_learned.npz")
    for i in range(len(names)):
        for t, f, dt in trim_dwell([(t, f, dt) for j, t, f, dt in steps if j == i], DISC_FACE_OFFSET, MIN_FEED):
            sink.add_tool(t, f, dt)
    np.testing.assert_allclose(sink.map.dose, z["dose"], rtol=0, atol=1e-9 * z["dose"].max())
    assert json.loads((tmp_path / "metrics.json").read_text())["targets"].keys() == m["targets"].keys()
    assert (tmp_path / "report.html").stat().st_size > 1000
    with pytest.raises(ValueError, match="plan"):
        run_surface_experiment(tmp_path, quick=True, plan="dense")
    with pytest.raises(ValueError, match="jobs"):
        run_surface_experiment(tmp_path, quick=True, jobs=0)
    with pytest.raises(ValueError, match="mode"):
        from geodmp_drake.experiments.surface_modes import grind_mode
        grind_mode(tmp_path, "pressure", "flat", True)
