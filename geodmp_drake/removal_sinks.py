"""What a scenario's material removal writes into (builder layer): the edge's cross-sections or a surface's map.

    sink = removal_sink(scenario)      # EdgeCrossSections for the chamfer / edge workpieces

Checks, before anything is simulated, that the map can resolve the tool's contact patch
(:func:`geodmp_drake.removal.check_resolution`) and covers the workpiece's path.
"""
from __future__ import annotations

import numpy as np

from .chamfer_process import EdgeCrossSections
from .removal import DoseMap, check_resolution
from .synthetic import ChamferGeometry

__all__ = ["panel_coating_sink", "DISC_RADIUS", "DISC_FACE_OFFSET", "EDGE_BREAK", "EDGE_GEOMETRIES", "TOOL_PATCH",
           "edge_geometry", "removal_sink"]

EDGE_BREAK = 4e-4  # m: the break of the sharp-edged workpiece (models/generate_edge_workpiece.py)
# The edge each workpiece model carries (its ChamferGeometry; ``bevel`` = the supplied corner's break).
EDGE_GEOMETRIES = {"chamfer": ChamferGeometry(), "edge": ChamferGeometry(bevel=EDGE_BREAK)}
# Smallest extent [m] of each tool's contact patch (what a removal map must resolve): the burr's radius (the
# patch of its side along the feed is about 2 sqrt(2 r d) = 2.7 mm at d = 0.3 mm), the pen's burr radius, and
# the disc's radius.
TOOL_PATCH = {"burr": 0.003, "pen": 0.0035, "disc": 0.030}
# The disc's face (models/grinding_disc.sdf): radius [m] and its centre's distance from the tool body's origin [m].
DISC_RADIUS, DISC_FACE_OFFSET = 0.030, 0.090
# How far [m] the removal map reaches beyond the disc that runs past the panel's edges: a pass's rollout strays a
# fraction of a millimetre past its planned ends.
OVERHANG_SLACK = 0.005


def edge_geometry(workpiece: str) -> ChamferGeometry:
    """The edge of a workpiece choice (``chamfer`` or ``edge``)."""
    if workpiece not in EDGE_GEOMETRIES:
        raise ValueError(f"workpiece: expected one of {sorted(EDGE_GEOMETRIES)} for removal on an edge, got "
                         f"{workpiece!r}")
    return EDGE_GEOMETRIES[workpiece]


def removal_sink(scenario, rollout=None):
    """The sink of ``scenario``'s removal (validated): the edge's :class:`EdgeCrossSections` at the real
    workpiece pose, or on the ``panel`` a :class:`geodmp_drake.coating_contact.CoatingSink` over the panel (the
    disc's pressure on the coating that remains, ``removal.coating_*``), whose map must cover ``rollout``'s path and
    the tool's patch around it."""
    r = scenario.removal
    patch = TOOL_PATCH.get(scenario.tool)
    if patch is None:
        raise ValueError(f"tool: expected one of {sorted(TOOL_PATCH)} for material removal, got {scenario.tool!r}")
    check_resolution(r.resolution, patch)
    if scenario.workpiece == "panel":
        if scenario.tool != "disc":
            raise ValueError(f"tool: expected 'disc' for removal on the coated panel, got {scenario.tool!r}")
        o = np.add(scenario.workpiece_position, scenario.workpiece_error)
        # the demonstrations ran this far past the edges (and a pass's rollout may stray a little past its ends)
        past = max(0.0, -min(scenario.surface_model.edge_margin))
        sink = panel_coating_sink(r, o, reach=DISC_RADIUS + (past + OVERHANG_SLACK if past > 0.0 else 0.0))
        if rollout is not None:
            # the disc's centre stays on the demonstrated area; its rim may overhang the edge (the map reaches it)
            sink.map.check_covers(rollout.position[:, :2], patch, field="removal map (the panel and the disc's "
                                                                          "overhang)")
        return sink
    geometry = edge_geometry(scenario.workpiece)
    origin = np.add(scenario.workpiece_position, scenario.workpiece_error)
    return EdgeCrossSections(geometry, origin, r.k_p, spacing=r.resolution)


def panel_coating_sink(removal, origin, reach: float = DISC_RADIUS):
    """The coated panel's :class:`geodmp_drake.coating_contact.CoatingSink` (``removal``: the scenario's ``Removal``;
    ``origin``: the panel's real position). Its map reaches ``reach`` [m] (default one disc radius; rounded up to
    whole cells, so that the cells line up with the panel's edges) beyond the panel on every side, so a pass may
    let the disc overhang the panel's edge (as a sander runs off an edge to grind up to it); the cells beyond the
    panel are not ``on_part``: nothing there carries the disc's pressure, nor any coating."""
    from .coating_contact import CoatingSink, DiscTool
    from .synthetic import FreeformPanel

    if not (np.isfinite(reach) and reach >= 0.0):
        raise ValueError(f"reach: expected a finite distance >= 0 m beyond the panel, got {reach!r}")
    reach = removal.resolution * np.ceil(reach / removal.resolution - 1e-9)
    o = np.asarray(origin, dtype=float)
    panel = FreeformPanel(origin=tuple(float(v) for v in o))
    half = np.array([0.5 * panel.size_x, 0.5 * panel.size_y])
    dmap = DoseMap(o[:2] - half - reach, o[:2] + half + reach, removal.resolution)
    X, Y = dmap.centres()
    on = (np.abs(X - o[0]) <= half[0]) & (np.abs(Y - o[1]) <= half[1])
    return CoatingSink(dmap, removal.coating_stack(X < o[0]), panel.height(X, Y),
                       DiscTool(DISC_RADIUS, DISC_FACE_OFFSET, removal.coating_stiffness), surface=panel, on_part=on)
