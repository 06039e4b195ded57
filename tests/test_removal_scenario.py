"""Bad removal input in a scenario is refused with the field's name before anything is simulated."""
from __future__ import annotations

import dataclasses as dc

import pytest

pytest.importorskip("pydrake")
from geodmp_drake.removal_sinks import removal_sink  # noqa: E402
from geodmp_drake.scenario import Removal, Scenario, load_scenario  # noqa: E402


@pytest.mark.parametrize("text, field", [
    ("removal: {k_p: -1.0e-10}", "removal.k_p"),
    ("removal: {k_p: .nan}", "removal.k_p"),
    ("removal: {spindle_speed: -5.0}", "removal.spindle_speed"),
    ("removal: {spindle_speed: .inf}", "removal.spindle_speed"),
    ("removal: {resolution: 0.0}", "removal.resolution"),
    ("orientation: rotation", "orientation"),
])
def test_bad_removal_fields(tmp_path, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        load_scenario(path)


def test_map_coarser_than_the_patch_refused():
    sc = Scenario(tool="burr", workpiece="edge", removal=Removal(enabled=True, resolution=0.002))
    with pytest.raises(ValueError, match=r"removal\.resolution.*coarser than the patch"):
        removal_sink(sc)
    ok = removal_sink(dc.replace(sc, removal=Removal(enabled=True, resolution=5e-4)))
    assert ok.spacing == 5e-4


def test_removal_on_a_workpiece_without_an_edge_refused():
    with pytest.raises(ValueError, match="workpiece"):
        removal_sink(Scenario(tool="burr", workpiece="none", removal=Removal(enabled=True)))


def test_panel_map_that_misses_the_path_refused():
    import numpy as np

    class Path:  # the part of a SkillRollout the check reads
        position = np.array([[0.50, 0.0, -0.1], [0.70, 0.0, -0.1]])  # x = 0.70 m is beyond the panel (0.45-0.65)

    sc = Scenario(tool="disc", workpiece="panel", workpiece_position=[0.55, 0.0, -0.10],
                  removal=Removal(enabled=True, resolution=0.002))
    with pytest.raises(ValueError, match="cover the path"):
        removal_sink(sc, Path())
    Path.position = np.array([[0.50, 0.0, -0.1], [0.60, 0.0, -0.1]])
    assert removal_sink(sc, Path()).map.resolution == 0.002
    # the disc may overhang the panel's edge (its centre on the panel), not leave it
    Path.position = np.array([[0.45, -0.075, -0.1], [0.65, 0.075, -0.1]])
    sink = removal_sink(sc, Path())
    assert sink.on_part.sum() == 100 * 75 and sink.map.shape == (130, 105)
    Path.position = np.array([[0.50, 0.0, -0.1], [0.66, 0.0, -0.1]])
    with pytest.raises(ValueError, match="cover the path"):
        removal_sink(sc, Path())
    with pytest.raises(ValueError, match=r"removal\.coating_k_p"):
        Scenario(removal=Removal(coating_k_p=[1e-9])).validate()
    with pytest.raises(ValueError, match=r"removal\.coating\.paint\.thickness"):
        Scenario(removal=Removal(coating_left=[-0.001, 0.0025])).validate()
