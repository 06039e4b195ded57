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


def test_demonstrations_past_the_panel_edges():
    """surface_model.edge_margin / keep_pressure: the raster may run past the edges by at most the disc's radius,
    with the pressure kept; the surface path may then start past the edge; the map reaches as far."""
    import numpy as np

    from geodmp_drake.scenario import SurfaceEncoding, SurfacePath

    base = Scenario(demonstration="synthetic_surface", tool="disc", workpiece="panel",
                    workpiece_position=[0.55, 0.0, -0.10],
                    surface_path=SurfacePath(start=[0.43, -0.09], goal=[0.67, -0.09]),
                    removal=Removal(enabled=True, resolution=0.002))
    past = dc.replace(base, surface_model=SurfaceEncoding(edge_margin=[-0.02, -0.02], keep_pressure=True))
    past.validate()
    sink = removal_sink(past)
    inside = removal_sink(dc.replace(base, surface_path=SurfacePath([0.5, 0.0], [0.6, 0.0])))
    assert sink.map.shape[0] > inside.map.shape[0]
    assert sink.on_part.sum() == 100 * 75
    with pytest.raises(ValueError, match=r"surface_path\.start.*past its edges"):
        dc.replace(past, surface_path=SurfacePath(start=[0.42, -0.09], goal=[0.6, 0.0])).validate()
    with pytest.raises(ValueError, match=r"surface_path\.start: expected a point on the panel"):
        base.validate()  # the raster inside the edges: the path must stay on the panel
    for enc, field in ((SurfaceEncoding(edge_margin=[-0.02, -0.02]), "surface_model.edge_margin"),
                       (SurfaceEncoding(edge_margin=[-0.04, 0.0], keep_pressure=True), "surface_model.edge_margin"),
                       (SurfaceEncoding(edge_margin=[0.01]), "surface_model.edge_margin"),
                       (SurfaceEncoding(edge_margin=[np.nan, 0.0]), "surface_model.edge_margin")):
        with pytest.raises(ValueError, match=field.replace(".", r"\.")):
            dc.replace(past, surface_model=enc).validate()
    with pytest.raises(ValueError, match=r"surface_model\.keep_pressure"):
        dc.replace(past, tool="pen").validate()
