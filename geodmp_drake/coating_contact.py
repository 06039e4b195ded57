"""Layer-aware removal of a coating by a compliant disc: the disc presses on the coating that remains (no Drake).

A sanding disc on a compliant backing pad, pressed onto a coated surface, carries its normal force on whatever
stands highest under its face.  Modelled as an elastic (Winkler) foundation: the pressure at a point of the disc's
face is

    p(x) = K max(0, h(x) - z(x) + s)

with ``h`` the height of the coating's *current* top surface, ``z`` the disc face's plane at the tool pose, ``K``
[Pa/m] the foundation stiffness of the pad, and the offset ``s`` [m] along the disc's axis set so that the
pressure integrates to the normal force the simulated contact measures (the force controller pushes the disc on
until the force is reached).  Consequences, as in real sanding: a strip already cleaned of its paint lies up to a
layer thickness lower and carries no pressure while paint stands next to it (an overlapping pass does not grind it
again); high spots carry the force (self-levelling); the putty is ground only once the paint around it is gone.
How deep the pad conforms is ``F / (K A)`` for a flat contact of area A: a stiff pad rides on the highest points of
its face, a soft one presses everywhere.

Preston's law then removes ``k_p p v dt`` at each point (``k_p`` of the layer at the surface, ``v`` the sliding
speed of the disc's face there, spindle plus tool motion, :func:`geodmp_drake.removal.sliding_speeds`).  The state
is the cumulated dose ``int p v dt`` per map cell (:class:`geodmp_drake.removal.DoseMap`, the same layout as the
one-way map), from which the layers' removed depths follow exactly (:class:`geodmp_drake.removal.CoatingStack`);
the coating's height is the bare surface's plus the layers' thicknesses minus that depth.

What is modelled and what not: the removal is *one-way for the simulated contact* (Drake's contact runs on the bare
panel and gives the pose and the force; the coating's millimetres are not in the contact geometry) but
*layer-aware for the pressure* (the pressure over the disc's face follows the current coating).  Heights and depths
are vertical (the map's measure; the interference along the disc's axis is the vertical one times the axis'
vertical component); the disc face is a flat circle (its pad's compliance is the foundation, not a bending plate).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .removal import CoatingStack, DoseMap, ToolMotion, check_positive, sliding_speeds

__all__ = ["DiscTool", "foundation_pressure", "CoatingSink", "face_speed", "trim_dwell"]


@dataclass(frozen=True)
class DiscTool:
    """A flat disc on a compliant pad: face ``radius`` [m], its face centre ``face_offset`` [m] from the tool body's
    origin along the spin axis, foundation ``stiffness`` [Pa/m] (pressure per unit of interference)."""

    radius: float
    face_offset: float
    stiffness: float

    def __post_init__(self):
        check_positive(self.radius, "disc.radius", "m")
        check_positive(self.face_offset, "disc.face_offset", "m", allow_zero=True)
        check_positive(self.stiffness, "removal.coating_stiffness", "Pa/m")


def foundation_pressure(interference, weight, force: float, stiffness: float) -> np.ndarray:
    """Pressures ``p_k = K max(0, g_k + s)`` [Pa] on cells of interference ``g_k`` [m] and area ``weight`` [m^2],
    with the offset ``s`` solved so that ``sum p_k w_k = force`` [N] (exactly; zero pressure for a force <= 0).

    ``sum_k w_k max(0, g_k + s)`` is increasing and piecewise linear in ``s``: with the cells sorted by ``g``
    (highest first), the first m in contact give ``s_m = (F / K - sum w g) / sum w``, and the contact set is the
    largest prefix whose last cell still has ``g + s_m > 0``."""
    g = np.asarray(interference, dtype=float)
    w = np.broadcast_to(np.asarray(weight, dtype=float), g.shape)
    if force <= 0.0 or g.size == 0:
        return np.zeros(g.shape)
    order = np.argsort(-g, kind="stable")
    gs, ws = g[order], w[order]
    cw = np.cumsum(ws)
    s_m = (force / stiffness - np.cumsum(ws * gs)) / cw
    m = max(int(np.count_nonzero(gs + s_m > 0.0)), 1)
    return stiffness * np.maximum(g + s_m[m - 1], 0.0)


class CoatingSink:
    """Layer-aware removal on a map over a coated surface (see the module docstring), a removal sink with
    ``add_tool(tool, force, dt) -> volume`` and ``reset()``.

    Parameters
    ----------
    dose_map : the :class:`DoseMap` over the surface (its ``dose`` is the state; ``map.dose`` after a run is the
        cumulated dose, the one-way map's layout).
    coating : the :class:`CoatingStack` over the map (thicknesses shaped like the map or scalars, ``k_p`` per
        layer, the substrate's).
    surface_height : (map shape) world z [m] of the bare surface at the cell centres.
    disc : the :class:`DiscTool`.
    surface : optional, the surface object the map lies on (``height(x, y)``; for a viewer).
    on_part : optional (map shape) bool, the cells that lie on the workpiece (default all): a map larger than the
        part lets the disc overhang its edge, the cells beyond carry no pressure (nothing under the face there), so
        the force goes onto the part's cells under the face.

    ``start_from(dose)`` sets the dose a run starts from (a coating ground before, carried from pass to pass);
    ``reset()`` returns to it.  ``history`` gets ``(t, volume [m^3], force [N])`` per step with contact (appended by
    the caller), ``inputs`` the ``(tool, force, dt)`` of every :meth:`add_tool` (to replay a run on other
    parameters: the simulated contact does not depend on them)."""

    def __init__(self, dose_map: DoseMap, coating: CoatingStack, surface_height, disc: DiscTool, surface=None,
                 on_part=None):
        self.map = dose_map
        shape = dose_map.shape
        on = np.ones(shape, dtype=bool) if on_part is None else np.asarray(on_part)
        if on.shape != shape or on.dtype != bool or not on.any():
            raise ValueError(f"on_part: expected a bool mask of shape {shape} with at least one cell on the part, got "
                             f"dtype {on.dtype} shape {on.shape}")
        self.on_part = on.copy()
        h = np.asarray(surface_height, dtype=float)
        if h.shape != shape or not np.all(np.isfinite(h)):
            raise ValueError(f"surface_height: expected finite heights [m] of shape {shape}, got shape {h.shape}")
        if not isinstance(coating, CoatingStack):
            raise ValueError(f"coating: expected a CoatingStack, got {coating!r}")
        self.coating, self.surface, self.disc = coating, surface, disc
        self._thick = [np.broadcast_to(np.asarray(t, dtype=float), shape) for t in coating.thickness]
        self._k_p = [float(k) for k in coating.k_p]
        self._k_sub = float(coating.substrate_k_p)
        self._top = h + np.sum(self._thick, axis=0)  # the coating's top before any removal
        self._initial = np.zeros(shape)
        X, Y = dose_map.centres()
        self._x, self._y = X[:, 0], Y[0, :]
        self.history, self.inputs = [], []

    def start_from(self, dose) -> None:
        """Start every run from ``dose`` (map shape) [Pa m], e.g. the coating left by earlier passes."""
        d = np.asarray(dose, dtype=float)
        if d.shape != self.map.shape or not np.all(np.isfinite(d)) or np.any(d < 0.0):
            raise ValueError(f"dose: expected finite values >= 0 of shape {self.map.shape}, got shape {d.shape}")
        self._initial = d.copy()
        self.map.dose[:] = d

    def reset(self) -> None:
        self.map.dose[:] = self._initial
        self.map.lost = 0.0
        self.history, self.inputs = [], []

    def removed_depth(self, dose, sl=(slice(None), slice(None))) -> np.ndarray:
        """Total depth [m] removed by ``dose`` on the cells ``sl`` of the map (layers in order, then substrate)."""
        left = np.array(dose, dtype=float)
        total = np.zeros(left.shape)
        for t, k in zip(self._thick, self._k_p):
            used = np.minimum(left, t[sl] / k)
            total += k * used
            left -= used
        return total + self._k_sub * left

    def coating_height(self) -> np.ndarray:
        """World z [m] of the coating's current top surface at the cell centres."""
        return self._top - self.removed_depth(self.map.dose)

    def pressure(self, tool: ToolMotion, force: float):
        """The disc's pressure at ``tool``'s pose carrying ``force`` [N]: ``(sl, inside, pressure, points)``: the
        map's slice under the disc, the cells of it under the face, their pressure [Pa] and the points of the face
        above them (K, 3) [m]."""
        d, a = self.disc, tool.axis
        c = tool.origin + d.face_offset * a
        az = float(a[2])
        if abs(az) < 0.1:
            raise ValueError(f"tool axis: expected the disc facing the surface (|axis z| >= 0.1), got {a.tolist()}")
        r = self.map.resolution
        lo = np.floor((c[:2] - d.radius - self.map.lower) / r).astype(int)
        hi = np.ceil((c[:2] + d.radius - self.map.lower) / r).astype(int)
        lo, hi = np.maximum(lo, 0), np.minimum(hi, self.map.shape)
        sl = (slice(lo[0], max(hi[0], lo[0])), slice(lo[1], max(hi[1], lo[1])))
        X, Y = np.meshgrid(self._x[sl[0]], self._y[sl[1]], indexing="ij")
        z = c[2] - (a[0] * (X - c[0]) + a[1] * (Y - c[1])) / az
        inside = ((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (z - c[2]) ** 2 <= d.radius ** 2) & self.on_part[sl]
        h = self._top[sl] - self.removed_depth(self.map.dose[sl], sl)
        g = (h - z)[inside] * abs(az)  # interference along the axis
        p = foundation_pressure(g, self.map.cell_area / abs(az), force, d.stiffness)
        return sl, inside, p, np.column_stack([X[inside], Y[inside], z[inside]])

    def add_tool(self, tool: ToolMotion, force: float, dt: float) -> float:
        """Grind for ``dt`` [s] with the disc at ``tool`` pressed with ``force`` [N]; returns the volume [m^3]."""
        if not (np.isfinite(force) and np.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"force, dt: expected finite values (dt >= 0), got {force!r} N and {dt!r} s")
        self.inputs.append((tool, float(force), float(dt)))
        if force <= 0.0:
            return 0.0
        sl, inside, p, pts = self.pressure(tool, force)
        if not inside.any():
            return 0.0
        n = np.broadcast_to(tool.axis, pts.shape)
        v = sliding_speeds(pts, n, tool.angular_velocity, tool.velocity, tool.origin, tool.axis, tool.spindle_speed)
        before = self.map.dose[sl].copy()
        after = before.copy()
        after[inside] += p * v * dt / abs(float(tool.axis[2]))  # per unit of projected area
        self.map.dose[sl] = after
        return float(np.sum(self.removed_depth(after, sl) - self.removed_depth(before, sl)) * self.map.cell_area)


def face_speed(tool: ToolMotion, face_offset: float) -> float:
    """Speed [m/s] of the disc face's centre (``face_offset`` [m] from the tool body's origin along its axis) in
    the face's plane: the feed the abrasive sees (the body origin's own velocity differs by the tilt rate times the
    offset)."""
    a = np.asarray(tool.axis, dtype=float)
    v = np.asarray(tool.velocity, dtype=float) + np.cross(tool.angular_velocity, face_offset * a)
    return float(np.linalg.norm(v - (v @ a) * a))


def trim_dwell(steps, face_offset: float, min_speed: float) -> list:
    """A pass's removal steps ``(tool, force, dt)`` from the first to the last one where the disc is pressed
    (force > 0) and its face moves at ``min_speed`` [m/s] or faster: a program that sets the disc down on the move
    and lifts it off where it stops at the pass's end, instead of standing pressed and spinning at both ends while
    the force builds up and the feed runs out.  The simulated contact does not depend on the coating, so dropping
    the standing steps is what landing and lifting there gives (the landing's own force ramp is not modelled: the
    disc grinds at the force it had when the feed started).  No step moving: an empty list."""
    if not (np.isfinite(min_speed) and min_speed > 0.0):
        raise ValueError(f"min_speed: expected a finite speed > 0 m/s, got {min_speed!r}")
    if not (np.isfinite(face_offset) and face_offset >= 0.0):
        raise ValueError(f"face_offset: expected a finite offset >= 0 m, got {face_offset!r}")
    steps = list(steps)
    moving = [k for k, (tool, force, _) in enumerate(steps)
              if force > 0.0 and face_speed(tool, face_offset) >= min_speed]
    return steps[moving[0]:moving[-1] + 1] if moving else []
