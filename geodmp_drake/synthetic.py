"""Synthetic demonstrations with known ground truth.

:class:`ChamferGeometry` is the C-shaped workpiece edge of the paper's section IV.A (Fig. 7): a straight leg, a
half circle and a straight leg back, with a 45 deg bevel (the chamfer) along the outer edge of the top face.
Workpiece frame: z up, top face at z = 0, centre of the half circle at the origin, legs towards -x.

:func:`chamfer_demonstration` is a human-like demonstration of grinding that chamfer: the pen on the bevel
mid-line with its axis along the inward bevel normal (45 deg to the top face), an uneven feed speed with a
pause, a small wobble of the tilt that depends on the position along the edge (so it is spatial, not temporal),
sensor noise, and a normal force that is higher on the curve.

:class:`FreeformPanel` is a smooth free-form panel with known height, normal, design orientation and coating force
(section IV.B), and :func:`surface_demonstrations` are raster grinding passes over it.  Everything is seeded.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from . import quaternion as quat
from .demonstration import Demonstration
from .synthetic_overhang import disc_share_on, overhang_pose

__all__ = ["ChamferGeometry", "chamfer_demonstration", "DEFAULT_CHAMFER_POSE", "FreeformPanel", "surface_demonstrations",
           "DEFAULT_PANEL_POSE", "RASTER_MARGINS"]

# Where the default scenarios put the workpiece frame in the robot base frame (x forward, z up) [m].
DEFAULT_CHAMFER_POSE = (0.50, 0.0, -0.10)


def _rotation_to_quaternion(r: np.ndarray) -> np.ndarray:
    """Rotation matrices (K, 3, 3) -> quaternions (K, 4) (w, x, y, z) with w >= 0 (scipy's ``Rotation``)."""
    q = Rotation.from_matrix(np.asarray(r, dtype=float)).as_quat(scalar_first=True)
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


def _feed_profile(duration_moving: float, pause_at: float, pause: float, rest: float, dt: float,
                  phase: float = 0.7):
    """Time grid and edge progress (fraction of the edge) of a human feed: rests, uneven speed, a pause."""
    t = np.arange(0.0, 2 * rest + pause + duration_moving + dt, dt)
    tm = np.clip(t - rest, 0.0, None)
    # Moving time with the pause cut out.
    tm = np.where(tm > pause_at + pause, tm - pause, np.minimum(tm, pause_at))
    tm = np.minimum(tm, duration_moving)
    # Uneven speed: 1 +- 35 %, smooth start and stop (raised cosine over the first/last 1.0 s), slowing into the pause.
    speed = 1.0 + 0.35 * np.sin(2 * np.pi * tm / 6.5 + phase)
    ramp = np.clip(np.minimum(tm, duration_moving - tm) / 1.0, 0.0, 1.0)
    near = np.clip(np.abs(tm - pause_at) / 0.6, 0.0, 1.0)
    speed = speed * (0.5 - 0.5 * np.cos(np.pi * ramp)) * (0.25 + 0.75 * near)
    moving = np.concatenate([[False], np.diff(tm) > 0.0])
    prog = np.cumsum(np.where(moving, speed, 0.0))
    return t, prog / prog[-1]


def chamfer_demonstration(rate: float = 100.0, *, seed: int = 0, geometry: ChamferGeometry | None = None,
                          origin=DEFAULT_CHAMFER_POSE, feed_speed: float = 0.02, pause: float = 1.0,
                          position_noise: float = 5e-5, orientation_noise_deg: float = 0.05,
                          force_noise: float = 0.3, wobble_deg: float = 3.0, feed_phase: float = 0.7,
                          path_wander: float = 0.0, tilt_wander_deg: float = 0.0,
                          wander_phases=(0.0, 0.0, 0.0, 0.0), wander_wavelengths=(0.2, 0.2, 0.2, 0.2)) -> Demonstration:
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
    feed_phase : phase [rad] of the uneven feed's sinusoid.
    path_wander, tilt_wander_deg : a repeat's own slow deviation from the intended motion: the path sideways
        (along the edge normal) and in height by up to ``path_wander`` [m], the tilt by up to ``tilt_wander_deg``,
        as sinusoids along the edge with ``wander_phases`` [rad] and ``wander_wavelengths`` [m] (sideways,
        height, tilt and a second tilt term).  0 (the default) is the intended motion itself.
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
    t_fine, prog = _feed_profile(moving_time, pause_at, pause, rest, 1e-4, feed_phase)
    t = np.arange(0.0, t_fine[-1], 1.0 / rate)
    u = geo.path_margin + np.interp(t, t_fine, prog) * travel
    wobble = np.deg2rad(wobble_deg) * np.sin(2 * np.pi * u / (0.5 * geo.leg_length))
    ph, wl = np.asarray(wander_phases, dtype=float), np.asarray(wander_wavelengths, dtype=float)
    if tilt_wander_deg:
        wobble = wobble + np.deg2rad(tilt_wander_deg) * 0.5 * (np.sin(2 * np.pi * u / wl[2] + ph[2])
                                                               + np.sin(2 * np.pi * u / wl[3] + ph[3]))
    pos, q = geo.tool_pose(u, wobble)
    pos = pos + np.asarray(origin, dtype=float)
    _, _, nrm = geo.edge(u)
    if path_wander:
        pos = pos + path_wander * (np.sin(2 * np.pi * u / wl[0] + ph[0])[:, None] * nrm
                                   + np.sin(2 * np.pi * u / wl[1] + ph[1])[:, None] * np.array([0.0, 0.0, 1.0]))
    on_curve = np.clip(np.minimum(u - geo.leg_length, geo.leg_length + np.pi * geo.radius - u) / 0.02 + 0.5, 0, 1)
    force = 10.0 + 5.0 * (0.5 - 0.5 * np.cos(np.pi * on_curve))
    rng = np.random.default_rng(seed)
    pos = pos + rng.normal(0.0, position_noise, pos.shape)
    dq = quat.from_rotation_vector(rng.normal(0.0, np.deg2rad(orientation_noise_deg), (len(t), 3)))
    q = quat.multiply(dq, q)
    force = force + rng.normal(0.0, force_noise, force.shape)
    return Demonstration(t, pos, q, force)


# ---------------------------------------------------------------------------------------------------------------
# Free-form panel (the paper's section IV.B surface experiment): :class:`FreeformPanel` is a smooth analytic
# surface with known height, normal, tool orientation and coating force; :func:`surface_demonstrations` records
# human-like raster passes of a grinding disc over it.
# ---------------------------------------------------------------------------------------------------------------


# Where the surface scenarios put the panel frame in the robot base frame (panel axes parallel to the base's) [m].
DEFAULT_PANEL_POSE = (0.55, 0.0, -0.10)
# surface_demonstrations' raster by default: its passes 10 mm inside the panel's ends, 7.5 mm inside its sides [m].
RASTER_MARGINS = (0.010, 0.0075)


@dataclass(frozen=True)
class SyntheticSurface:
    """A smooth synthetic surface ``z = h(x, y)`` over a rectangle, with known height, normal, design orientation and
    demonstrated force; subclasses give the height and its gradient (:meth:`_terms`, panel coordinates).

    Frame: centred on the rectangle, z up, axes parallel to the world's; ``origin`` [m] is where that frame sits in
    the world (robot base) frame.  Every method takes *world* coordinates ``x, y`` [m] (arrays broadcast) and returns
    world quantities.

    The design tool orientation at a point is the frame whose z axis (into the work) is minus the surface normal and
    whose x axis is the world x axis projected onto the tangent plane (a demonstrator keeps the grinder's handle
    the same way round on every pass instead of turning it half a turn at each reversal).

    The demonstrated normal force is ``force_left`` for x well below the centre and ``force_right`` well above,
    blended by ``tanh((x - origin_x) / force_blend)``.

    Attributes
    ----------
    size_x, size_y : extent [m]; origin : frame origin in the world frame [m].
    force_left, force_right : normal force [N] on the left / right half; force_blend : tanh width [m].
    """

    size_x: float = 0.200
    size_y: float = 0.150
    origin: tuple = DEFAULT_PANEL_POSE
    force_left: float = 20.0
    force_right: float = 12.0
    force_blend: float = 0.012

    def _local(self, x, y):
        o = np.asarray(self.origin, dtype=float)
        return np.asarray(x, dtype=float) - o[0], np.asarray(y, dtype=float) - o[1]

    def _terms(self, x, y):
        """Height above the frame origin and its gradient ``(h, dh/dx, dh/dy)`` at world ``(x, y)``."""
        raise NotImplementedError(f"{type(self).__name__} does not define its height")

    def height(self, x, y) -> np.ndarray:
        """World z [m] of the surface above ``(x, y)`` (same shape as the broadcast inputs)."""
        return self._terms(x, y)[0] + float(self.origin[2])

    def point(self, x, y) -> np.ndarray:
        """Surface points (..., 3) [m] above ``(x, y)``."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.stack([x, y, self.height(x, y)], axis=-1)

    def gradient(self, x, y) -> np.ndarray:
        """(dz/dx, dz/dy), shape (..., 2) [-]."""
        _, hx, hy = self._terms(x, y)
        return np.stack(np.broadcast_arrays(hx, hy), axis=-1)

    def normal(self, x, y) -> np.ndarray:
        """Unit upward surface normals (..., 3)."""
        g = self.gradient(x, y)
        n = np.concatenate([-g, np.ones(g.shape[:-1] + (1,))], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def orientation(self, x, y) -> np.ndarray:
        """Design tool orientations (..., 4) (w, x, y, z): z axis = -normal, x axis = world x in the tangent plane."""
        z = -self.normal(x, y)
        ex = np.array([1.0, 0.0, 0.0])
        xa = ex - (z @ ex)[..., None] * z
        xa = xa / np.linalg.norm(xa, axis=-1, keepdims=True)
        ya = np.cross(z, xa)
        rot = np.stack([xa, ya, z], axis=-1)
        shape = rot.shape[:-2]
        return _rotation_to_quaternion(rot.reshape(-1, 3, 3)).reshape(shape + (4,))

    def force(self, x, y) -> np.ndarray:
        """Ground-truth normal force [N] at ``(x, y)``: ``force_left`` for x well below the centre, ``force_right``
        well above, a tanh blend of width ``force_blend`` in between (independent of y)."""
        xi, eta = self._local(x, y)
        s = 0.5 * (1.0 + np.tanh(xi / self.force_blend))
        f = self.force_left + (self.force_right - self.force_left) * s
        return np.broadcast_to(f, np.broadcast(xi, eta).shape).copy()

    def contains(self, x, y, margin: float = 0.0) -> np.ndarray:
        """Whether ``(x, y)`` lies on the surface's rectangle, at least ``margin`` [m] inside its edges."""
        xi, eta = self._local(x, y)
        return (np.abs(xi) <= 0.5 * self.size_x - margin) & (np.abs(eta) <= 0.5 * self.size_y - margin)


@dataclass(frozen=True)
class FreeformPanel(SyntheticSurface):
    """The free-form panel of the surface experiments (a :class:`SyntheticSurface`, 200 x 150 mm): 20 N of coating
    force on the left half, 12 N on the right.

    The height is two Gaussian bumps plus a saddle term (panel coordinates ``xi = x - origin_x``,
    ``eta = y - origin_y``)::

        h = a1 exp(-|(xi, eta) - c1|^2 / (2 s1^2)) + a2 exp(-|(xi, eta) - c2|^2 / (2 s2^2)) + a3 xi eta / (L_x L_y / 4)

    with the defaults a bump of +16 mm, a dip of -12 mm and a +-4 mm saddle: heights from -12 to +15 mm (within
    +-20 mm), slopes up to 21 deg, second derivatives up to 10 1/m (radius of curvature >= 0.1 m).

    Attributes (besides :class:`SyntheticSurface`'s)
    ------------------------------------------------
    bumps : ((a [m], cx [m], cy [m], sigma [m]), ...) Gaussian terms in panel coordinates.
    saddle : amplitude a3 [m] of the saddle term at the panel corners.
    """

    bumps: tuple = ((0.016, -0.045, 0.015, 0.045), (-0.012, 0.050, -0.025, 0.040))
    saddle: float = 0.004

    def _terms(self, x, y):
        """Panel-frame height and gradient (h, dh/dx, dh/dy)."""
        xi, eta = self._local(x, y)
        k = self.saddle / (0.25 * self.size_x * self.size_y)
        h = k * xi * eta
        hx = k * eta
        hy = k * xi
        for a, cx, cy, s in self.bumps:
            g = a * np.exp(-((xi - cx) ** 2 + (eta - cy) ** 2) / (2.0 * s * s))
            h = h + g
            hx = hx - g * (xi - cx) / (s * s)
            hy = hy - g * (eta - cy) / (s * s)
        return h, hx, hy


def _pass_progress(n_moving: float, dt: float, rest: float, phase: float, unevenness: float) -> tuple:
    """Time grid and progress in [0, 1] of one pass: rest, uneven feed with raised-cosine start/stop, rest.

    ``n_moving`` is the nominal moving duration [s]; the speed is ``1 + unevenness sin(2 pi t / 3.1 + phase)``
    (plus a faster, smaller term), so the actual duration is ``n_moving`` and the feed is uneven within it.
    """
    t = np.arange(0.0, 2 * rest + n_moving + 0.5 * dt, dt)
    tm = np.clip(t - rest, 0.0, n_moving)
    speed = (1.0 + unevenness * np.sin(2 * np.pi * tm / 3.1 + phase)
             + 0.4 * unevenness * np.sin(2 * np.pi * tm / 1.3 + 2.0 * phase))
    ramp = np.clip(np.minimum(tm, n_moving - tm) / 0.6, 0.0, 1.0)
    speed = speed * (0.5 - 0.5 * np.cos(np.pi * ramp))
    moving = np.concatenate([[False], np.diff(tm) > 0.0])
    prog = np.cumsum(np.where(moving, speed, 0.0))
    return t, prog / prog[-1]


def surface_demonstrations(n_passes: int = 10, rate: float = 100.0, *, seed: int = 0,
                           panel: SyntheticSurface | None = None, margin_x: float = RASTER_MARGINS[0],
                           margin_y: float = RASTER_MARGINS[1],
                           feed_speed: float = 0.02, position_noise: float = 5e-5,
                           orientation_noise_deg: float = 0.05, force_noise: float = 0.3,
                           force_drift: float = 0.5, wobble_deg: float = 1.5, yaw_wobble_deg: float = 1.0,
                           lateral_wander: float = 0.001, disc_radius: float | None = None) -> list[Demonstration]:
    """Raster passes of a grinding disc over a :class:`SyntheticSurface` (by default the :class:`FreeformPanel`),
    one :class:`Demonstration` per pass.

    Pass ``k`` runs along x at ``y_k`` (the passes are evenly spaced from ``margin_y`` inside one long edge to
    ``margin_y`` inside the other: 15 mm apart with the defaults), from ``margin_x`` inside the left edge to
    ``margin_x`` inside the right one, in alternating directions.  Each pass is human-like: a rest at both ends,
    an uneven feed (about +-30 % around ``feed_speed``, a different phase on every pass), a slow lateral wander of
    +-``lateral_wander``, the tool axis along minus the surface normal with a spatial wobble of ``wobble_deg`` in
    tilt and ``yaw_wobble_deg`` about the tool axis (sinusoids along x with a random phase per pass), and a normal
    force following the surface's :meth:`~SyntheticSurface.force` with a slow drift of +-``force_drift`` [N].  The
    recorded TCP position is the contact point on the surface.  Sensor noise (white, Gaussian) is added last: position
    ``position_noise`` [m] per axis, orientation ``orientation_noise_deg`` [deg] per axis, force ``force_noise`` [N].

    Ground truth: ``panel.height``, ``panel.normal``, ``panel.orientation`` (without the wobble) and
    ``panel.force`` (without the drift), at the demonstrated (x, y).

    Parameters
    ----------
    n_passes : number of passes (>= 2).
    rate : sampling rate [Hz].
    seed : seeds the per-pass phases and the sensor noise (everything is reproducible).
    panel : the surface (default :class:`FreeformPanel()`; any :class:`SyntheticSurface`, e.g. those of
        :mod:`geodmp_drake.synthetic_surfaces`).
    margin_x, margin_y : distance [m] of the raster from the panel edges; negative (with ``disc_radius``, down to
        minus it): the passes run that far past the edges, the disc overhanging them.
    disc_radius : None (default) or the disc's radius [m]: the operator keeps the pressure where the disc overhangs
        an edge (the force eased to the share of the face on the panel) and beyond an edge holds the disc flat on
        the panel (:mod:`geodmp_drake.synthetic_overhang`).
    feed_speed : mean feed [m/s].

    Returns
    -------
    list of ``n_passes`` Demonstrations (t from 0 in each), world frame.
    """
    if int(n_passes) != n_passes or n_passes < 2:
        raise ValueError(f"n_passes: expected an integer >= 2, got {n_passes}")
    if not np.isfinite(rate) or rate <= 0.0:
        raise ValueError(f"rate: expected a sampling rate > 0 Hz, got {rate}")
    if not np.isfinite(feed_speed) or feed_speed <= 0.0:
        raise ValueError(f"feed_speed: expected a speed > 0 m/s, got {feed_speed}")
    panel = panel or FreeformPanel()
    if disc_radius is not None and not (np.isfinite(disc_radius) and disc_radius > 0.0):
        raise ValueError(f"disc_radius: expected None or a finite radius > 0 m, got {disc_radius}")
    least = -float(disc_radius) if disc_radius is not None else 0.0
    if not (least <= margin_x < 0.5 * panel.size_x and least <= margin_y < 0.5 * panel.size_y):
        raise ValueError(f"margin_x/margin_y: expected margins from {least} m (minus disc_radius, or 0 without it) to "
                         f"half the panel size, got {margin_x}, {margin_y}")
    rng = np.random.default_rng(seed)
    ox, oy = float(panel.origin[0]), float(panel.origin[1])
    x0, x1 = ox - 0.5 * panel.size_x + margin_x, ox + 0.5 * panel.size_x - margin_x
    ys = np.linspace(oy - 0.5 * panel.size_y + margin_y, oy + 0.5 * panel.size_y - margin_y, int(n_passes))
    travel = x1 - x0
    demos = []
    for k, y_k in enumerate(ys):
        phases = rng.uniform(0.0, 2 * np.pi, 6)
        t_fine, prog = _pass_progress(travel / feed_speed, 1e-3, 0.3, phases[0], 0.3)
        t = np.arange(0.0, t_fine[-1], 1.0 / rate)
        s = np.interp(t, t_fine, prog)
        x = x0 + s * travel if k % 2 == 0 else x1 - s * travel
        y = y_k + lateral_wander * np.sin(2 * np.pi * (x - x0) / 0.09 + phases[1])
        if disc_radius is None:
            pos, q_design, (fx, fy), share = panel.point(x, y), panel.orientation(x, y), (x, y), 1.0
        else:
            pos, q_design, (fx, fy) = overhang_pose(panel, x, y)
            share = disc_share_on(panel, x, y, disc_radius)
        # Spatial wobble in the tool frame: tilt about the tool x and y axes, yaw about the tool axis.
        tilt = np.deg2rad(wobble_deg)
        r_tool = np.column_stack([tilt * np.sin(2 * np.pi * (x - x0) / 0.07 + phases[2]),
                                  tilt * np.sin(2 * np.pi * (x - x0) / 0.11 + phases[3]),
                                  np.deg2rad(yaw_wobble_deg) * np.sin(2 * np.pi * (x - x0) / 0.13 + phases[4])])
        q = quat.multiply(q_design, quat.from_rotation_vector(r_tool))
        force = share * (panel.force(fx, fy) + force_drift * np.sin(2 * np.pi * t / 2.7 + phases[5]))
        pos = pos + rng.normal(0.0, position_noise, pos.shape)
        dq = quat.from_rotation_vector(rng.normal(0.0, np.deg2rad(orientation_noise_deg), (len(t), 3)))
        q = quat.multiply(dq, q)
        force = force + rng.normal(0.0, force_noise, force.shape)
        demos.append(Demonstration(t, pos, q, force))
    return demos
