"""A disc run past a panel's edge (numpy, no Drake): what a sanding operator's disc does where it overhangs.

A real operator sanding a panel up to its edges runs the disc to, and past, the edge: the disc stays flat on the
panel while part of its face hangs in the air.  Two things follow, used by
:func:`geodmp_drake.synthetic.surface_demonstrations` when its passes run past the edges:

* the disc's face lies in the panel's tangent plane at the panel's point nearest to the disc's centre, and keeps
  that point's orientation (:func:`overhang_pose`): the recorded contact point beyond the edge is the face centre
  in that plane, not a continuation of the panel's shape into the air;
* a practised operator keeps the *pressure* the coating needs, not the force: pressing as hard with a tenth of the
  face on the panel would press ten times as hard there, rounding the edge and grinding through.  The force is
  eased to the share of the face that is on the panel (:func:`disc_share_on`), so the pressure stays that of a
  disc fully on the panel.
"""
from __future__ import annotations

import numpy as np

__all__ = ["disc_share_on", "overhang_pose"]

_N_RING = 24  # sample rings over the disc's face (evenly spaced radii, 6 k samples on ring k: even density)


def _disc_samples(radius: float) -> np.ndarray:
    """Points (M, 2) spread evenly over a disc of ``radius`` (rings of 6 k points at radii (k - 1/2) / n)."""
    pts = []
    for k in range(1, _N_RING + 1):
        r = radius * (k - 0.5) / _N_RING
        a = 2 * np.pi * (np.arange(6 * k) + 0.5) / (6 * k) + 2.399963 * k  # turned by the golden angle per ring
        pts.append(np.column_stack([r * np.cos(a), r * np.sin(a)]))
    return np.concatenate(pts)


def _check_radius(radius) -> float:
    r = float(radius)
    if not (np.isfinite(r) and r > 0.0):
        raise ValueError(f"disc_radius: expected a finite radius > 0 m, got {radius!r}")
    return r


def disc_share_on(panel, x, y, radius: float) -> np.ndarray:
    """The share in [0, 1] of a disc of ``radius`` [m] centred at ``(x, y)`` [m] (world, arrays broadcast) that lies
    on ``panel``'s rectangle (a :class:`geodmp_drake.synthetic.SyntheticSurface`), in plan view."""
    r = _check_radius(radius)
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("x/y: expected finite disc centres [m]")
    s = _disc_samples(r)
    on = panel.contains(x.reshape(-1, 1) + s[:, 0], y.reshape(-1, 1) + s[:, 1])
    share = on.mean(axis=1).reshape(x.shape)
    return share


def overhang_pose(panel, x, y) -> tuple:
    """``(points (..., 3), orientations (..., 4), nearest (x, y))`` of a disc face centred above ``(x, y)`` [m]
    lying flat on ``panel``: on the panel its surface point and design orientation; beyond the panel's edge the
    point above ``(x, y)`` in the tangent plane at the nearest panel point, with that point's orientation."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    o = np.asarray(panel.origin, dtype=float)
    cx = np.clip(x, o[0] - 0.5 * panel.size_x, o[0] + 0.5 * panel.size_x)
    cy = np.clip(y, o[1] - 0.5 * panel.size_y, o[1] + 0.5 * panel.size_y)
    g = panel.gradient(cx, cy)
    z = panel.height(cx, cy) + g[..., 0] * (x - cx) + g[..., 1] * (y - cy)
    return np.stack([x, y, z], axis=-1), panel.orientation(cx, cy), (cx, cy)
