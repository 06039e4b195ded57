"""Orientation and force read where the position primitive is: the phase map of a fitted skill.

Position, orientation and force share one phase, but each primitive's rollout only approximates its demonstration.
Across the phase, the position primitive's error is mostly *along* the path: where the pose-path metric changes its
share between translation and rotation (the chamfer's leg meeting its half circle; a leg's tilt wobble), the
demonstration's ``|dp/dsigma|`` changes faster than the basis resolves, so the rollout runs a little ahead of or
behind its phase along the path.  The orientation primitive has an along-path error of its own, which need not be
the same, so at the tool's position it shows the demonstration's orientation of another place (on the chamfer's
half circle the tool turns about 1 deg per mm of path).  Where both fit one shape alike (R-LASA's position is its
orientation's chart) the two errors agree and reading the orientation where the position is would shift it twice.

:class:`PhaseMap` reads them at the phase where the position rollout actually is instead:
``sigma_p = sigma + delta_p(sigma) - delta_q(sigma)``: ``delta_p = (p_rollout - p_demo) . p' / (|p'|^2 + eps^2)``
with ``p' = dp_demo / dsigma`` (the first-order projection of the position error onto the demonstrated path,
``eps^2`` = 1 % of the median ``|p'|^2`` so that where the tool barely translates, a pure rotation or a reversal,
``delta_p`` is ~0), and ``delta_q`` the same for the orientation (its error ``2 log(q_rollout * conj(q_demo))``
projected onto the demonstrated rotation rate ``eta``): the orientation primitive at ``sigma_p`` is then, to first
order, the demonstration's orientation at the position the position primitive has reached.  Each shift is limited to a
tenth of a basis spacing (``cap tanh(x / cap)``: the first-order projection breaks down for larger ones, as at a
reversal or with few bases, where it read the orientation of another stroke).  Low-passed over a tenth of a basis
spacing (the samples' residual noise), tapered to 0 over one basis spacing at either end and kept increasing (at
least 20 % of the phase's own rate).  It is computed once from the skill's default rollout and applied to every
rollout (any start or goal) and, through :meth:`PhaseMap.phase`, to the online orientation and force systems' phase
input, so the offline rollout and the Drake run read the same thing.  The phase itself, and so the feed, are
untouched.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.ndimage import gaussian_filter1d

from . import quaternion as quat
from .primitives.dmp import quaternion_rates, smoothstep5

__all__ = ["PhaseMap", "position_phase_map"]

MIN_SLOPE = 0.2
MAX_SHIFT = 0.1  # basis spacings: the first-order projection is trusted for shifts well inside one basis


def _saturate(x: np.ndarray, cap: float) -> np.ndarray:
    """``x`` smoothly limited to ``(-cap, cap)`` (``cap tanh(x / cap)``)."""
    return cap * np.tanh(x / cap)


@dataclasses.dataclass(frozen=True)
class PhaseMap:
    """``sigma -> sigma_p`` on a uniform grid (M,), with its first and second derivatives."""

    sigma: np.ndarray
    value: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "_step", float(self.sigma[1] - self.sigma[0]))
        object.__setattr__(self, "_rows", np.column_stack([self.value, self.slope, self.curvature]).tolist())

    def phase(self, ph) -> list:
        """A phase ``(sigma, sigma_dot, sigma_ddot)`` mapped: ``(sigma_p, sigma_p' sigma_dot, sigma_p'' sigma_dot^2 +
        sigma_p' sigma_ddot)`` (scalar floats, for the 1 kHz systems)."""
        s, rate, acc = float(ph[0]), float(ph[1]), float(ph[2])
        u = min(max(s, 0.0), 1.0) / self._step
        k = min(int(u), len(self._rows) - 2)
        a = u - k
        r0, r1 = self._rows[k], self._rows[k + 1]
        v, d, c = (r0[i] + a * (r1[i] - r0[i]) for i in range(3))
        return [v, d * rate, c * rate * rate + d * acc]

    def apply(self, rollout):
        """``rollout`` (a :class:`~geodmp_drake.rollout.SkillRollout` on the same grid) with its orientation and force
        read at ``sigma_p``: ``q(sigma_p)``, ``eta(sigma_p) sigma_p'``, ``deta(sigma_p) sigma_p'^2 + eta(sigma_p)
        sigma_p''``, ``f(sigma_p)``; position unchanged."""
        g, sp = rollout.sigma, self.value
        k = np.clip(np.searchsorted(g, sp, side="right") - 1, 0, len(g) - 2)
        a = (sp - g[k]) / (g[k + 1] - g[k])

        def lerp(v):
            return v[k] + (a[:, None] if v.ndim == 2 else a) * (v[k + 1] - v[k])

        d, c = self.slope[:, None], self.curvature[:, None]
        eta = lerp(rollout.eta)
        return dataclasses.replace(rollout, quaternion=quat.slerp(rollout.quaternion[k], rollout.quaternion[k + 1], a),
                                   eta=eta * d, deta=lerp(rollout.deta) * d * d + eta * c, force=lerp(rollout.force))


def _along(error: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """``error . rate / (|rate|^2 + eps^2)``, ``eps^2`` = 1 % of the median ``|rate|^2``: how far along the phase an
    error of ``error`` (M, 3) lies on a path moving at ``rate`` (M, 3), ~0 where the path stands."""
    r2 = np.einsum("ij,ij->i", rate, rate)
    return np.einsum("ij,ij->i", error, rate) / (r2 + 0.01 * max(float(np.median(r2)), 1e-300))


def position_phase_map(sigma: np.ndarray, demo_position: np.ndarray, rollout_position: np.ndarray,
                       n_basis: int, demo_quaternion: np.ndarray | None = None,
                       rollout_quaternion: np.ndarray | None = None) -> PhaseMap:
    """The :class:`PhaseMap` of a rollout against the demonstration it was fitted to (positions (M, 3), quaternions
    (M, 4), on the uniform grid ``sigma``): the position's shift along the path less the orientation's own shift along
    its path (both quaternions, or neither, for the position's shift alone); ``n_basis`` sets the low-pass (a tenth
    of the basis spacing)."""
    sigma = np.asarray(sigma, dtype=float)
    p, r = np.asarray(demo_position, dtype=float), np.asarray(rollout_position, dtype=float)
    if p.shape != (len(sigma), 3) or r.shape != p.shape:
        raise ValueError(f"demo_position/rollout_position: expected shape ({len(sigma)}, 3), got {p.shape} and "
                         f"{r.shape}")
    du = float(sigma[1] - sigma[0])
    spacing = 1.0 / (n_basis - 1)
    cap = MAX_SHIFT * spacing
    delta = _saturate(_along(r - p, np.gradient(p, du, axis=0)), cap)
    if (demo_quaternion is None) != (rollout_quaternion is None):
        raise ValueError("demo_quaternion/rollout_quaternion: expected both or neither")
    if demo_quaternion is not None:
        qd = quat.make_continuous(np.asarray(demo_quaternion, dtype=float))
        qr = np.asarray(rollout_quaternion, dtype=float)
        if qd.shape != (len(sigma), 4) or qr.shape != qd.shape:
            raise ValueError(f"demo_quaternion/rollout_quaternion: expected shape ({len(sigma)}, 4), got {qd.shape} "
                             f"and {qr.shape}")
        eta = quaternion_rates(qd, sigma)
        delta = delta - _saturate(_along(2.0 * quat.log(quat.multiply(qr, quat.conjugate(qd))), eta), cap)
    delta = gaussian_filter1d(delta, max(0.1 / ((n_basis - 1) * du), 1e-9), mode="nearest")
    # tapered to 0 over one basis spacing at either end: the phase map starts and ends where the phase does
    delta *= smoothstep5(sigma / spacing)[0] * smoothstep5((1.0 - sigma) / spacing)[0]
    value = np.clip(sigma + delta, 0.0, 1.0)
    steps = np.maximum(np.diff(value), MIN_SLOPE * du)
    value = np.concatenate([[0.0], np.cumsum(steps)])
    value /= value[-1]
    slope = np.gradient(value, du)
    return PhaseMap(sigma, value, slope, np.gradient(slope, du))
