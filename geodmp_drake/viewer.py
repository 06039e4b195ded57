"""What the meshcat page of a grinding run shows, and the controls it offers while the run is live.

    viewer = add_viewer(builder, station, meshcat, demonstration=..., commanded=..., tcp_pose=...)
    controls = add_live_controls(builder, meshcat, station, feed_rate=..., phase=..., force=(src, dst), tangent=...)

:func:`add_viewer` adds Drake's ``MeshcatVisualizer`` (illustration geometry) and ``ContactVisualizer`` (the contact
force as an arrow, 1 cm per 2 N), draws the demonstrated path (as learnt: smoothed and resampled; blue), the
commanded path (the skill's rollout that the primitives command along the phase; green) and the tool's actual
track (magenta, growing during the run, :class:`~geodmp_drake.systems.tool_track.ToolTrack`), and frames the
camera on the work.  The lines live under ``/drake/paths`` (each can be hidden in the page's scene tree).  With a
material removal, the removal map is drawn on the workpiece under ``/drake/removal/<legend>``
(:func:`add_removal_view`).
:func:`add_live_controls` wires :class:`~geodmp_drake.systems.live_controls.LiveControls` into a built-up
diagram: feed rate and pause -> the phase's ``rate_scale``, force scale -> between the force RBF and the approach,
push -> the plant's applied spatial forces (beside a scenario's scheduled push, if any).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer

from .systems.live_controls import LiveControls, PushAgainstFeed, ScaledForce
from .systems.removal_view import RemovalView
from .systems.tool_track import ToolTrack

__all__ = ["Viewer", "add_viewer", "add_live_controls", "add_removal_view", "removal_view_of", "camera_pose", "dashes",
           "hiding_directions", "PATH_COLORS", "REMOVAL_VIEW_PERIOD"]

# name -> (meshcat path under /drake (the colour in the name is the legend), colour, render order: later on top)
PATH_COLORS = {
    "demonstration": ("paths/demonstration_blue", Rgba(0.10, 0.30, 1.00, 1.0), 11.0),
    "commanded": ("paths/commanded_green", Rgba(0.00, 0.80, 0.20, 1.0), 12.0),
    "tool_track": ("paths/tool_track_magenta", Rgba(1.00, 0.00, 0.70, 1.0), 10.0),
}
# The planned paths are dashed (period, dash length, where each starts in the period) [m], the two dashes apart, so
# that the three lines, which lie within a millimetre of each other, all show where they coincide: blue, magenta
# (the track, solid, underneath), green, magenta, ...  Line widths cannot tell them apart: WebGL draws 1 px lines.
DASHES = {"demonstration": (0.006, 0.002, 0.0), "commanded": (0.006, 0.002, 0.003)}
NEWTONS_PER_METER = 200.0
REMOVAL_VIEW_PERIOD = 0.2  # s (simulated) between redraws of the removal map


@dataclass
class Viewer:
    """The meshcat systems of a diagram: the visualizer (its recording is the replay), the tool track, and the
    camera the page opens with (``camera``, ``target`` in the world frame [m])."""

    meshcat: Meshcat
    visualizer: MeshcatVisualizer
    track: ToolTrack
    camera: np.ndarray
    target: np.ndarray
    removal: RemovalView | None = None


def camera_pose(points, hiders=None) -> tuple[np.ndarray, np.ndarray]:
    """A camera (position, target) framed on the work.

    The target is the centre of ``points`` (K, 3) [m] (the path).  ``hiders`` (N, 4): unit directions, seen from
    the tool tip, of what could stand between the camera and the tip, each with its angular radius [rad] (the
    robot's links along the path, :func:`hiding_directions`); the camera looks along the direction, among azimuths
    every 30 deg and elevations of 20-70 deg, that clears them by the widest angle (None: from above at 60 deg,
    beside the work).  The distance shows the whole path and the tool.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) == 0 or not np.all(np.isfinite(pts)):
        raise ValueError(f"points: expected finite (K, 3) positions [m] with K >= 1, got shape {pts.shape}")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    target = 0.5 * (lo + hi)
    view = np.array([0.0, -np.cos(np.pi / 3), np.sin(np.pi / 3)])
    if hiders is not None and len(hiders):
        hiders = np.asarray(hiders, dtype=float).reshape(-1, 4)
        if not np.all(np.isfinite(hiders)):
            raise ValueError("hiders: expected finite (N, 4) unit directions and angular radii")
        best = -np.inf
        for el in np.deg2rad(np.arange(20.0, 71.0, 10.0)):
            for az in np.deg2rad(np.arange(0.0, 360.0, 30.0)):
                v = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
                score = float(np.min(np.arccos(np.clip(hiders[:, :3] @ v, -1.0, 1.0)) - hiders[:, 3]))
                if score > best + 1e-9:
                    best, view = score, v
    distance = max(0.3, 2.2 * float(np.max(hi - lo)))
    return target + distance * view, target


def hiding_directions(station, postures, n: int = 9, link_radius: float = 0.07) -> np.ndarray:
    """What a camera must look past: unit directions (N, 3) from the tool tip to points along the robot's links
    (each link's origin and the midpoint to the next) at ``n`` of the joint ``postures`` (K, 7) along the path, and
    the angular radius [rad] of a link of ``link_radius`` [m] there; returns (N, 4)."""
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(station.iiwa)][2:]  # the base and link 1 stay low
    out = []
    for q in np.asarray(postures, dtype=float)[np.linspace(0, len(postures) - 1, n).astype(int)]:
        plant.SetPositions(ctx, station.iiwa, q)
        tip = plant.CalcRelativeTransform(ctx, plant.world_frame(), station.tcp_frame).translation()
        origins = np.array([plant.EvalBodyPoseInWorld(ctx, b).translation() for b in bodies])
        for p in np.vstack([origins, 0.5 * (origins[1:] + origins[:-1])]):
            d = p - tip
            r = float(np.linalg.norm(d))
            if r > 0.02:
                out.append([*(d / r), np.arctan(link_radius / r)])
    return np.array(out)


def add_viewer(builder, station, meshcat: Meshcat, *, demonstration, commanded, tcp_pose, postures=None,
               publish_period: float = 1.0 / 32.0, removal=None) -> Viewer:
    """Add the visualizers and the tool track to ``builder`` and draw the paths (see the module docstring).

    demonstration, commanded : (K, 3) positions [m] of the demonstrated and the commanded path; postures : (K, 7)
    the robot's joint path along it (the camera looks past the robot, :func:`camera_pose`).
    tcp_pose : the output port of the measured TCP pose (7) that the tool track follows.
    removal : the diagram's MaterialRemoval system, if any (its map is drawn, :func:`add_removal_view`).
    """
    if not isinstance(meshcat, Meshcat):
        raise ValueError(f"meshcat: expected a pydrake Meshcat, got {type(meshcat).__name__}")
    if not np.isfinite(publish_period) or publish_period <= 0.0:
        raise ValueError(f"publish_period: expected a finite value > 0 s, got {publish_period}")
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, station.scene_graph, meshcat,
        MeshcatVisualizerParams(publish_period=publish_period, role=Role.kIllustration))
    ContactVisualizer.AddToBuilder(builder, station.plant, meshcat,
                                   ContactVisualizerParams(publish_period=publish_period,
                                                           newtons_per_meter=NEWTONS_PER_METER))
    for name, points in (("demonstration", demonstration), ("commanded", commanded)):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2 or not np.all(np.isfinite(pts)):
            raise ValueError(f"{name}: expected finite (K, 3) positions [m] with K >= 2, got shape {pts.shape}")
        path, rgba, order = PATH_COLORS[name]
        start, end = dashes(pts, *DASHES[name])
        meshcat.SetLineSegments(path, start.T, end.T, 3.0, rgba)
        meshcat.SetProperty(f"{path}/<object>", "material.depthTest", False)
        meshcat.SetProperty(f"{path}/<object>", "renderOrder", order)
    path, rgba, order = PATH_COLORS["tool_track"]
    track = builder.AddNamedSystem("tool_track", ToolTrack(meshcat, path, rgba, publish_period, order))
    builder.Connect(tcp_pose, track.GetInputPort("tcp_pose"))
    camera, target = camera_pose(commanded, None if postures is None else hiding_directions(station, postures))
    meshcat.SetCameraPose(camera, target)
    meshcat.SetProperty("/Axes", "visible", False)  # the world axes would cross the robot's base
    view = None if removal is None else add_removal_view(builder, meshcat, removal.sink)
    return Viewer(meshcat, visualizer, track, camera, target, view)


def dashes(points, period: float, length: float, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The dashes of a polyline ``points`` (K, 3) [m]: from arc length ``offset`` on, one dash of ``length`` every
    ``period`` [m], each as 8 short segments along the polyline; returns their (start, end) points, each (N, 3)."""
    pts = np.asarray(points, dtype=float)
    if not (0.0 < length <= period and 0.0 <= offset < period):
        raise ValueError(f"dashes: expected 0 < length <= period and 0 <= offset < period, got length {length}, "
                         f"period {period}, offset {offset}")
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    u = np.arange(0.0, s[-1] + 0.125 * length, 0.125 * length).clip(max=s[-1])
    p = np.column_stack([np.interp(u, s, pts[:, k]) for k in range(3)])
    on = np.mod(0.5 * (u[1:] + u[:-1]) - offset, period) < length
    on &= 0.5 * (u[1:] + u[:-1]) >= offset
    return p[:-1][on], p[1:][on]


def removal_view_of(sink):
    """The :class:`~geodmp_drake.removal_mesh.RemovalView` of a removal sink: an edge's cross-sections or a coated
    panel's dose map (a ``CoatingSink`` or ``DoseSink`` with its ``coating`` and ``surface``)."""
    from .chamfer_process import EdgeCrossSections
    from .removal_mesh import EdgeRemovalView, PanelRemovalView

    if isinstance(sink, EdgeCrossSections):
        return EdgeRemovalView(sink)
    if getattr(sink, "coating", None) is not None and getattr(sink, "surface", None) is not None:
        return PanelRemovalView(sink.map, sink.coating, sink.surface)
    raise ValueError(f"sink: expected EdgeCrossSections or a CoatingSink or DoseSink with coating and surface to draw, got {sink!r}")


def add_removal_view(builder, meshcat: Meshcat, sink, period: float = REMOVAL_VIEW_PERIOD) -> RemovalView:
    """Add a :class:`RemovalView` (named ``removal_view``) drawing ``sink`` (:func:`removal_view_of`) under
    ``/drake/removal/<its legend>`` every ``period`` [s]."""
    view = removal_view_of(sink)
    return builder.AddNamedSystem("removal_view", RemovalView(meshcat, view, f"/drake/removal/{view.tag}", period))


def add_live_controls(builder, meshcat: Meshcat, station, *, feed_rate: float, phase, force, tangent,
                      period: float = 0.05, announce=functools.partial(print, flush=True)) -> LiveControls:
    """Add :class:`LiveControls` and wire them (see the module docstring); returns the controls system, whose
    ``controls`` output is what a log of the operator's changes should record.

    phase : the GeodesicPhase system (its ``rate_scale`` input must be free).
    force : ``(output, input)``: the connected pair force RBF ``force`` -> approach ``reference_force``; the scaled
        force is inserted between them.
    tangent : the AL-DMP's ``tangent`` output (the push acts against it).
    announce : told each button's effect as the run sees it (printed at once by default; None: silent).
    """
    controls = builder.AddNamedSystem("live_controls", LiveControls(meshcat, feed_rate, period=period,
                                                                           announce=announce))
    builder.Connect(controls.GetOutputPort("rate_scale"), phase.GetInputPort("rate_scale"))
    src, dst = force
    builder.Disconnect(src, dst)
    scaled = builder.AddNamedSystem("live_force_scale", ScaledForce())
    builder.Connect(src, scaled.GetInputPort("force"))
    builder.Connect(controls.GetOutputPort("force_scale"), scaled.GetInputPort("scale"))
    builder.Connect(scaled.GetOutputPort("scaled_force"), dst)
    push = builder.AddNamedSystem("live_push", PushAgainstFeed(station.tcp_frame))
    builder.Connect(controls.GetOutputPort("push_force"), push.GetInputPort("push_force"))
    builder.Connect(tangent, push.GetInputPort("tangent"))
    applied = station.plant.get_applied_spatial_force_input_port()
    if builder.IsConnectedOrExported(applied):
        # A scenario's scheduled push is connected already: apply both.
        scheduled = builder.GetSubsystemByName("push").GetOutputPort("spatial_forces")
        builder.Disconnect(scheduled, applied)
        mux = builder.AddNamedSystem("applied_forces", ExternallyAppliedSpatialForceMultiplexer(2))
        builder.Connect(scheduled, mux.get_input_port(0))
        builder.Connect(push.GetOutputPort("spatial_forces"), mux.get_input_port(1))
        builder.Connect(mux.get_output_port(), applied)
    else:
        builder.Connect(push.GetOutputPort("spatial_forces"), applied)
    return controls
