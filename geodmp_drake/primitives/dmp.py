"""The transformation systems every primitive shares, written once.

All four DMPs of the project (AL-DMP, Geo-DMP and the time-based baselines Quat-DMP and Riemannian DMP) are the
same second-order attractor in a normalized progress variable ``u`` in [0, 1]:

    Euclidean:   z' = alpha_z (beta_z (g - y) - z) + f(u),     y' = z
    Quaternion:  eta' = alpha_z (beta_z e(q) - eta) + f(u),    q' = 1/2 eta * q,   e(q) = 2 log(q_g * conj(q))

with ``' = d/du``.  They differ only in what ``u`` is: the normalized pose-path length ``sigma`` for the
project's primitives (eq. 10 and 25 with ``L d/ds = d/dsigma``), normalized time ``t / tau`` for the baselines
(``tau d/dt = d/du``).  The forcing term is ``f(u) = S x(u) Psi(u) W`` with the exponential phase ``x`` and the
normalized basis ``Psi`` of :mod:`geodmp_drake.phase`, and ``S`` the per-axis goal scaling of :class:`AxisScaling`.

``e(q)`` is *unwrapped* along a motion: a rotation vector and the one 2 pi the other way round the same axis are
the same rotation, and the shortest-path log jumps between them when the remaining rotation passes a half turn.
Both learning and integration keep ``e`` continuous (learning unwraps backwards from the goal, where ``e = 0``),
so the attractor pulls the way the demonstration turned instead of flipping at the cut locus.

Rollouts use semi-implicit Euler on the given grid and plain Python floats in the loop (a 3-vector in numpy
costs more in call overhead than the arithmetic); one step of each system is a function of its own
(:func:`euclidean_step`, :func:`quaternion_step`), which the online primitives of :mod:`.online` call too.
A primitive that is learned on the grid it is integrated on takes its learning targets as the exact discrete
inverse of that integrator (:func:`euler_targets`,
:func:`quaternion_euler_targets`): integrating the demonstrated accelerations then gives back the demonstration
sample for sample, and the rollout's error is the forcing term's fit residual alone.  Central differences, the
textbook choice, differ from what semi-implicit Euler integrates by a second difference per step; on a recording
with sensor noise that mismatch, not the basis, was what limited the fit (see the README).

One module over 300 lines: the steps, their rollouts and their exact inverses belong together.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import quaternion as quat
from ..phase import DEFAULT_ALPHA_X, DEFAULT_OVERLAP, RbfBasis, phase_variable

__all__ = ["DmpGains", "AxisScaling", "unwrap_rotation_vectors", "choose_branch", "euclidean_step",
           "euclidean_rollout", "quaternion_step", "quaternion_rollout", "ForcingTerm", "euler_targets",
           "quaternion_euler_targets"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class DmpGains:
    """Attractor gains (critically damped by default: beta_z = alpha_z / 4) and the phase decay alpha_x."""

    alpha_z: float = 25.0
    beta_z: float = 6.25
    alpha_x: float = DEFAULT_ALPHA_X

    def __post_init__(self):
        for name in ("alpha_z", "beta_z", "alpha_x"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"{name}: expected a finite value > 0, got {v}")


@dataclass(frozen=True)
class AxisScaling:
    """The paper's ``diag(g - y0)`` forcing-term scaling (eq. 11, 32), guarded against zero components.

    An axis whose demonstrated start-goal offset is below ``threshold`` x (the path's extent along that axis, but
    at least ``threshold`` x the largest extent of any axis) is *not* scaled (factor 1): dividing by a near-zero
    offset would amplify noise without bound, and a closed path (start = goal) has no offset at all.  The floor
    matters for an axis along which the demonstration does not move at all: its extent is sensor noise, and so is
    its offset, which must not count as a motion to scale (a 1 mm higher goal for the planar chamfer would
    otherwise multiply the z forcing by 40 and swing the tool by 5 mm).  Scaled axes multiply the learned
    forcing term by ``new offset / demonstrated offset`` when the primitive is generalized to a new start/goal.
    """

    offset: np.ndarray  # (D,) demonstrated goal - start (in the primitive's own coordinates)
    scaled: np.ndarray  # (D,) bool

    @classmethod
    def from_demo(cls, offset: np.ndarray, extent: np.ndarray, threshold: float = 0.1) -> "AxisScaling":
        offset = np.asarray(offset, dtype=float)
        extent = np.asarray(extent, dtype=float)
        ref = np.maximum(extent, max(threshold * float(extent.max()), 1e-12))
        return cls(offset=offset, scaled=np.abs(offset) >= threshold * ref)

    def factors(self, new_offset: np.ndarray) -> np.ndarray:
        """Per-axis multipliers of the forcing term for a new ``goal - start`` offset."""
        new_offset = np.asarray(new_offset, dtype=float)
        safe = np.where(self.scaled, self.offset, 1.0)
        return np.where(self.scaled, new_offset / safe, 1.0)


class ForcingTerm:
    """``f(u) = x(u) Psi(u) W``: fit from a target on a grid, evaluated on any grid (without the scaling).

    With ``kinks`` (:class:`~.kinks.Kinks`, one column each) the design is ``x(u) [Psi(u), F(u)]`` and ``weights``
    holds the Gaussians' rows first, then the kinks' (``n_basis`` = the Gaussians alone).
    """

    def __init__(self, n_basis: int, alpha_x: float, ridge: float = 1e-10, overlap: float = DEFAULT_OVERLAP,
                 kinks=None):
        self.basis = RbfBasis(n_basis, overlap)
        self.alpha_x = float(alpha_x)
        self.ridge = float(ridge)
        self.kinks = kinks if kinks is not None and len(kinks) else None
        self.weights: np.ndarray | None = None

    def _design(self, u: np.ndarray) -> np.ndarray:
        psi = self.basis(u)
        return psi if self.kinks is None else np.hstack([psi, self.kinks.features(u)])

    def fit(self, u: np.ndarray, target: np.ndarray) -> "ForcingTerm":
        x = phase_variable(u, self.alpha_x)
        if self.kinks is None:
            self.weights = self.basis.fit(u, x, target, self.ridge)
        else:
            self.weights = self.kinks.fit(self._design(u) * x[:, None], target, self.basis.n_basis, self.ridge)
        return self

    def __call__(self, u: np.ndarray) -> np.ndarray:
        return phase_variable(u, self.alpha_x)[:, None] * (self._design(u) @ self.weights)


def _saved_overlap(state: dict) -> float:
    """The basis overlap a primitive was saved with (files written before it was stored used 1.0)."""
    return float(state["overlap"]) if "overlap" in state else 1.0


def unwrap_rotation_vectors(e: np.ndarray, backwards: bool = True) -> np.ndarray:
    """Make a sequence of shortest-path rotation vectors (K, 3), |e| <= pi, continuous.

    A rotation vector and the one the other way round the same axis (``e - 2 pi e/|e|``) are the same rotation;
    the shortest-path log jumps between the two families where the rotation passes a half turn.  Such a jump
    shows as consecutive vectors more than pi apart; from the fixed end (the last sample with
    ``backwards=True``: the goal, where ``e`` is ~0) every jump toggles which representative is used.
    Assumes consecutive samples differ by well under pi (a sampled motion, not a random sequence).
    """
    e = np.asarray(e, dtype=float)
    if len(e) < 2:
        return e.copy()
    jump = np.linalg.norm(np.diff(e, axis=0), axis=1) > np.pi  # jump[k]: between samples k and k+1
    if backwards:
        parity = np.concatenate([np.cumsum(jump[::-1])[::-1], [0]]) % 2
    else:
        parity = np.concatenate([[0], np.cumsum(jump)]) % 2
    n = np.linalg.norm(e, axis=1)
    other = e * (1.0 - TWO_PI / np.maximum(n, 1e-12))[:, None]
    return np.where((parity == 1)[:, None] & (n > 1e-12)[:, None], other, e)


def choose_branch(e: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """The representative of the rotation ``e`` (|e| <= pi, or already unwrapped) closest to ``reference``."""
    n = float(np.linalg.norm(e))
    if n < 1e-12:
        return e
    other = e * (1.0 - TWO_PI / n)
    return other if np.sum((other - reference) ** 2) < np.sum((e - reference) ** 2) else e


def euclidean_step(y, z, g, f, du: float, alpha_z: float, beta_z: float):
    """One semi-implicit Euler step of the Euclidean DMP on plain float sequences: ``a = alpha_z (beta_z (g - y) -
    z) + f``, then ``z += du a``, ``y += du z``.  Returns the new ``y``, ``z`` (lists) and ``a`` at the old state."""
    n = len(y)
    a = [alpha_z * (beta_z * (g[i] - y[i]) - z[i]) + f[i] for i in range(n)]
    z = [z[i] + du * a[i] for i in range(n)]
    y = [y[i] + du * z[i] for i in range(n)]
    return y, z, a


def euclidean_rollout(y0, z0, goal, forcing: np.ndarray, du: float, gains: DmpGains):
    """Integrate the Euclidean DMP on a uniform grid of ``len(forcing)`` points, step ``du``
    (:func:`euclidean_step` from each grid point to the next).

    Returns ``y (M, D)``, ``dy/du (M, D)``, ``d2y/du2 (M, D)``.
    """
    m = len(forcing)
    az, bz = gains.alpha_z, gains.beta_z
    y = [float(v) for v in y0]
    z = [float(v) for v in z0]
    g = [float(v) for v in goal]
    fl = forcing.tolist()
    ys = [None] * m
    zs = [None] * m
    acc = [None] * m
    for k in range(m):
        ys[k] = y
        zs[k] = z
        y, z, acc[k] = euclidean_step(y, z, g, fl[k], du, az, bz)
    return np.array(ys), np.array(zs), np.array(acc)


def _log2_rel(gw, gx, gy, gz, w, x, y, z):
    """2 log(g * conj(q)) on the shortest path, as a 3-tuple (world-frame rotation vector from q to g)."""
    rw = gw * w + gx * x + gy * y + gz * z
    rx = -gw * x + gx * w - gy * z + gz * y
    ry = -gw * y + gx * z + gy * w - gz * x
    rz = -gw * z - gx * y + gy * x + gz * w
    if rw < 0.0:
        rw, rx, ry, rz = -rw, -rx, -ry, -rz
    nu = math.sqrt(rx * rx + ry * ry + rz * rz)
    s = 2.0 * math.atan2(nu, rw) / nu if nu > 1e-12 else 2.0 / rw
    return rx * s, ry * s, rz * s


def quaternion_step(q, eta, goal, e_prev, f, du: float, alpha_z: float, beta_z: float):
    """One step of the quaternion DMP on plain floats: the goal error ``e = 2 log(goal * conj(q))`` on the branch
    closest to ``e_prev`` (continuous across the half-turn cut locus), ``a = alpha_z (beta_z e - eta) + f``, then
    ``eta += du a`` and ``q <- exp(du/2 eta) * q`` (normalized).

    ``q``, ``goal``: (w, x, y, z); ``eta``, ``e_prev``, ``f``: 3 floats.  Returns the new ``q``, ``eta`` (tuples),
    ``e`` and ``a`` at the old state.
    """
    w, x, y, z = q
    ex, ey, ez = _log2_rel(goal[0], goal[1], goal[2], goal[3], w, x, y, z)
    n = math.sqrt(ex * ex + ey * ey + ez * ez)
    if n > 1e-12:  # keep e continuous across the half-turn cut locus
        ex_p, ey_p, ez_p = e_prev
        c = 1.0 - TWO_PI / n
        ox, oy, oz = ex * c, ey * c, ez * c
        if (ox - ex_p) ** 2 + (oy - ey_p) ** 2 + (oz - ez_p) ** 2 < (ex - ex_p) ** 2 + (ey - ey_p) ** 2 + (ez - ez_p) ** 2:
            ex, ey, ez = ox, oy, oz
    nx, ny, nz = eta
    ax = alpha_z * (beta_z * ex - nx) + f[0]
    ay = alpha_z * (beta_z * ey - ny) + f[1]
    aw = alpha_z * (beta_z * ez - nz) + f[2]
    nx += du * ax
    ny += du * ay
    nz += du * aw
    # q <- exp(du/2 eta) * q
    vx, vy, vz = 0.5 * du * nx, 0.5 * du * ny, 0.5 * du * nz
    th = math.sqrt(vx * vx + vy * vy + vz * vz)
    cw = math.cos(th)
    sc = math.sin(th) / th if th > 1e-12 else 1.0
    vx, vy, vz = vx * sc, vy * sc, vz * sc
    w, x, y, z = (cw * w - vx * x - vy * y - vz * z,
                  cw * x + vx * w + vy * z - vz * y,
                  cw * y - vx * z + vy * w + vz * x,
                  cw * z + vx * y - vy * x + vz * w)
    nq = math.sqrt(w * w + x * x + y * y + z * z)
    return (w / nq, x / nq, y / nq, z / nq), (nx, ny, nz), (ex, ey, ez), (ax, ay, aw)


def quaternion_rollout(q0, eta0, goal, forcing: np.ndarray, du: float, gains: DmpGains, e0=None):
    """Integrate the quaternion DMP on a uniform grid of ``len(forcing)`` points, step ``du``
    (:func:`quaternion_step` from each grid point to the next).

    ``e0`` is the unwrapped goal error at the start (defaults to the shortest-path one); later steps keep it
    continuous.  Returns ``q (M, 4)``, ``eta = dq/du as a world-frame rotation rate (M, 3)``, ``deta/du (M, 3)``.
    """
    m = len(forcing)
    az, bz = gains.alpha_z, gains.beta_z
    q = tuple(float(v) for v in q0)
    g = tuple(float(v) for v in goal)
    e = _log2_rel(*g, *q) if e0 is None else tuple(float(v) for v in e0)
    eta = tuple(float(v) for v in eta0)
    fl = forcing.tolist()
    qs = [None] * m
    etas = [None] * m
    acc = [None] * m
    for k in range(m):
        qs[k] = q
        etas[k] = eta
        q, eta, e, acc[k] = quaternion_step(q, eta, g, e, fl[k], du, az, bz)
    return np.array(qs), np.array(etas), np.array(acc)


def quaternion_rates(q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """World-frame rotation rate ``eta = dq/du`` (K, 3) of sign-continuous quaternions on a grid ``u``.

    Central differences of ``2 log(q_{k+1} * conj(q_k))`` (one-sided at the ends), exact for a constant rate.
    """
    step = 2.0 * quat.log(quat.multiply(q[1:], quat.conjugate(q[:-1])))  # rotation over each interval
    du = np.diff(u)
    rate = step / du[:, None]
    eta = np.empty((len(q), 3))
    eta[0] = rate[0]
    eta[-1] = rate[-1]
    eta[1:-1] = (rate[1:] * du[:-1, None] + rate[:-1] * du[1:, None]) / (du[1:, None] + du[:-1, None])
    return eta


def euler_targets(y: np.ndarray, du: float):
    """Rates ``z`` and accelerations ``a`` (K, D) of samples ``y (K, D)`` on a uniform grid of step ``du`` that
    :func:`euclidean_rollout` integrates back into ``y`` exactly.

    Semi-implicit Euler steps ``z_{k+1} = z_k + du a_k``, ``y_{k+1} = y_k + du z_{k+1}``, so ``z_k`` is the backward
    difference at ``k`` (``z_0 = z_1``) and ``a_k`` the forward difference of ``z`` (the last one repeated).
    """
    z = np.diff(y, axis=0) / du
    z = np.concatenate([z[:1], z], axis=0)
    a = np.diff(z, axis=0) / du
    return z, np.concatenate([a, a[-1:]], axis=0)


def quaternion_euler_targets(q: np.ndarray, du: float):
    """World-frame rates ``eta`` and their rates ``deta`` (K, 3) of sign-continuous ``q (K, 4)`` on a uniform grid
    of step ``du`` that :func:`quaternion_rollout` integrates back into ``q`` exactly (``q_{k+1} =
    exp(du/2 eta_{k+1}) * q_k``; see :func:`euler_targets`)."""
    eta = 2.0 * quat.log(quat.multiply(q[1:], quat.conjugate(q[:-1]))) / du
    eta = np.concatenate([eta[:1], eta], axis=0)
    deta = np.diff(eta, axis=0) / du
    return eta, np.concatenate([deta, deta[-1:]], axis=0)


def goal_errors(q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Unwrapped ``e_k = 2 log(q_g * conj(q_k))`` (K, 3) along a motion ending at ``goal``."""
    e = 2.0 * quat.log(quat.multiply(goal[None, :], quat.conjugate(q)))
    return unwrap_rotation_vectors(e, backwards=True)


def smoothstep5(s: np.ndarray):
    """Quintic blend b(s) and its first two derivatives; b(0)=0, b(1)=1, zero slope and curvature at both ends."""
    s = np.clip(s, 0.0, 1.0)
    b = s ** 3 * (10 - 15 * s + 6 * s * s)
    db = 30 * s * s * (1 - s) ** 2
    ddb = 60 * s * (1 - s) * (1 - 2 * s)
    return b, db, ddb
