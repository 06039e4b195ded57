"""Synthetic demonstrations with known ground truth.

:class:`ChamferGeometry` is the C-shaped workpiece edge of the paper's section IV.A (Fig. 7): a straight leg, a
half circle and a straight leg back, with a 45 deg bevel (the chamfer) along the outer edge of the top face.
Workpiece frame: z up, top face at z = 0, centre of the half circle at the origin, legs towards -x.

:func:`chamfer_demonstration` is a human-like demonstration of grinding that chamfer: the pen on the bevel
mid-line with its axis along the inward bevel normal (45 deg to the top face), an uneven feed speed with a
pause, a small wobble of the tilt that depends on the position along the edge (so it is spatial, not temporal),
sensor noise, and a normal force that is higher on the curve.  Everything is seeded.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quaternion as quat
from .demonstration import Demonstration

__all__ = ["ChamferGeometry", "chamfer_demonstration", "DEFAULT_CHAMFER_POSE"]

# Where the default scenarios put the workpiece frame in the robot base frame (x forward, z up) [m].
DEFAULT_CHAMFER_POSE = (0.50, 0.0, -0.10)


def _rotation_to_quaternion(r: np.ndarray) -> np.ndarray:
    """Rotation matrices (K, 3, 3) -> quaternions (K, 4), w >= 0 (Shepperd's method, batch)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r, axis1=-2, axis2=-1)
    cand = np.stack([tr, r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]], axis=-1)
    which = np.argmax(cand, axis=-1)
    q = np.empty(r.shape[:-2] + (4,))
    for k in range(4):
        m = which == k
        if not m.any():
            continue
        rr = r[m]
        if k == 0:
            s = 2.0 * np.sqrt(1.0 + tr[m])
            q[m] = np.stack([0.25 * s, (rr[:, 2, 1] - rr[:, 1, 2]) / s, (rr[:, 0, 2] - rr[:, 2, 0]) / s,
                             (rr[:, 1, 0] - rr[:, 0, 1]) / s], axis=-1)
        else:
            i, j, l = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][k - 1]
            s = 2.0 * np.sqrt(1.0 + rr[:, i, i] - rr[:, j, j] - rr[:, l, l])
            out = np.empty((len(rr), 4))
            out[:, 0] = (rr[:, l, j] - rr[:, j, l]) / s
            out[:, 1 + i] = 0.25 * s
            out[:, 1 + j] = (rr[:, j, i] + rr[:, i, j]) / s
            out[:, 1 + l] = (rr[:, l, i] + rr[:, i, l]) / s
            q[m] = out
    return np.where(q[..., :1] < 0.0, -q, q)


@dataclass(frozen=True)
class ChamferGeometry:
    """The C-shaped edge and its bevel, in the workpiece frame (metres).

    Attributes
    ----------
    leg_length : length of each straight leg.
    radius : radius of the half circle (outer edge of the top face).
    bevel : leg of the 45 deg chamfer (its width on the top face and its depth on the side face).
    thickness : plate thickness below the top face.
    path_margin : how far from the square ends of the legs the demonstrated path starts and ends (a tool on the
        very end of the bevel would slide off it).
    """

    leg_length: float = 0.10
    radius: float = 0.06
    bevel: float = 0.004
    thickness: float = 0.03
    path_margin: float = 0.01

    @property
    def length(self) -> float:
        """Length of the outer top edge (= of the bevel mid-line's plan view at the edge)."""
        return 2.0 * self.leg_length + np.pi * self.radius

    def edge(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Outer top-edge point, unit tangent and outward horizontal normal at edge length ``u`` (vectorized)."""
        u = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), 0.0, self.length)
        L, R = self.leg_length, self.radius
        p = np.zeros((len(u), 3))
        tan = np.zeros((len(u), 3))
        nrm = np.zeros((len(u), 3))
        a = u <= L
        p[a] = np.column_stack([-L + u[a], np.full(a.sum(), -R), np.zeros(a.sum())])
        tan[a] = [1.0, 0.0, 0.0]
        nrm[a] = [0.0, -1.0, 0.0]
        b = (u > L) & (u <= L + np.pi * R)
        phi = -0.5 * np.pi + (u[b] - L) / R
        p[b] = np.column_stack([R * np.cos(phi), R * np.sin(phi), np.zeros(b.sum())])
        tan[b] = np.column_stack([-np.sin(phi), np.cos(phi), np.zeros(b.sum())])
        nrm[b] = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(b.sum())])
        c = u > L + np.pi * R
        w = u[c] - L - np.pi * R
        p[c] = np.column_stack([-w, np.full(c.sum(), R), np.zeros(c.sum())])
        tan[c] = [-1.0, 0.0, 0.0]
        nrm[c] = [0.0, 1.0, 0.0]
        return p, tan, nrm

    def tool_pose(self, u, tilt_offset=0.0) -> tuple[np.ndarray, np.ndarray]:
        """TCP position on the bevel mid-line and TCP orientation (w, x, y, z) at edge length ``u``.

        TCP frame: z along the tool axis into the work (the inward bevel normal, 45 deg below horizontal),
        x along the edge tangent.  ``tilt_offset`` [rad] turns the tool about the tangent (away from 45 deg).
        """
        p, tan, nrm = self.edge(u)
        up = np.array([0.0, 0.0, 1.0])
        pos = p - 0.5 * self.bevel * nrm - 0.5 * self.bevel * up
        tilt = np.pi / 4.0 + np.broadcast_to(np.asarray(tilt_offset, dtype=float), (len(p),))
        z = -(np.cos(tilt)[:, None] * nrm + np.sin(tilt)[:, None] * up)
        x = tan
        y = np.cross(z, x)
        rot = np.stack([x, y, z], axis=-1)
        return pos, _rotation_to_quaternion(rot)


def _feed_profile(duration_moving: float, pause_at: float, pause: float, rest: float, dt: float):
    """Time grid and edge progress (fraction of the edge) of a human feed: rests, uneven speed, a pause."""
    t = np.arange(0.0, 2 * rest + pause + duration_moving + dt, dt)
    tm = np.clip(t - rest, 0.0, None)
    # Moving time with the pause cut out.
    tm = np.where(tm > pause_at + pause, tm - pause, np.minimum(tm, pause_at))
    tm = np.minimum(tm, duration_moving)
    # Uneven speed: 1 +- 35 %, smooth start and stop (raised cosine over the first/last 1.0 s), slowing into the pause.
    speed = 1.0 + 0.35 * np.sin(2 * np.pi * tm / 6.5 + 0.7)
    ramp = np.clip(np.minimum(tm, duration_moving - tm) / 1.0, 0.0, 1.0)
    near = np.clip(np.abs(tm - pause_at) / 0.6, 0.0, 1.0)
    speed = speed * (0.5 - 0.5 * np.cos(np.pi * ramp)) * (0.25 + 0.75 * near)
    moving = np.concatenate([[False], np.diff(tm) > 0.0])
    prog = np.cumsum(np.where(moving, speed, 0.0))
    return t, prog / prog[-1]


def chamfer_demonstration(rate: float = 100.0, *, seed: int = 0, geometry: ChamferGeometry | None = None,
                          origin=DEFAULT_CHAMFER_POSE, feed_speed: float = 0.02, pause: float = 1.0,
                          position_noise: float = 5e-5, orientation_noise_deg: float = 0.05,
                          force_noise: float = 0.3, wobble_deg: float = 3.0) -> Demonstration:
    """A noisy human-like demonstration of grinding the chamfer of :class:`ChamferGeometry`.

    Parameters
    ----------
    rate : sampling rate [Hz] (the paper's pitfalls are 100 Hz vs 1 kHz).
    seed : seeds the sensor noise; the motion itself is deterministic, so two rates see the same motion.
    origin : workpiece frame origin in the robot base frame [m] (workpiece axes parallel to the base's).
    feed_speed : mean feed along the edge [m/s].
    pause : seconds the demonstrator stops at the start of the half circle.
    position_noise : std of position noise [m]; orientation_noise_deg : std per axis [deg]; force_noise [N].
    wobble_deg : amplitude of the spatial tilt wobble [deg] (two periods per straight leg's length).
    """
    if not np.isfinite(rate) or rate <= 0.0:
        raise ValueError(f"rate: expected a sampling rate > 0 Hz, got {rate}")
    if not np.isfinite(feed_speed) or feed_speed <= 0.0:
        raise ValueError(f"feed_speed: expected a speed > 0 m/s, got {feed_speed}")
    geo = geometry or ChamferGeometry()
    rest = 0.5
    travel = geo.length - 2.0 * geo.path_margin
    moving_time = travel / feed_speed
    pause_at = moving_time * (geo.leg_length - geo.path_margin) / travel
    t_fine, prog = _feed_profile(moving_time, pause_at, pause, rest, 1e-4)
    t = np.arange(0.0, t_fine[-1], 1.0 / rate)
    u = geo.path_margin + np.interp(t, t_fine, prog) * travel
    wobble = np.deg2rad(wobble_deg) * np.sin(2 * np.pi * u / (0.5 * geo.leg_length))
    pos, q = geo.tool_pose(u, wobble)
    pos = pos + np.asarray(origin, dtype=float)
    _, _, nrm = geo.edge(u)
    on_curve = np.clip(np.minimum(u - geo.leg_length, geo.leg_length + np.pi * geo.radius - u) / 0.02 + 0.5, 0, 1)
    force = 10.0 + 5.0 * (0.5 - 0.5 * np.cos(np.pi * on_curve))
    rng = np.random.default_rng(seed)
    pos = pos + rng.normal(0.0, position_noise, pos.shape)
    dq = quat.from_rotation_vector(rng.normal(0.0, np.deg2rad(orientation_noise_deg), (len(t), 3)))
    q = quat.multiply(dq, q)
    force = force + rng.normal(0.0, force_noise, force.shape)
    return Demonstration(t, pos, q, force)
