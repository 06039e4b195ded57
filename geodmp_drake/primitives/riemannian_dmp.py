"""Riemannian DMP baseline: the DMP written in the tangent space at the goal, with a *time* phase.

The orientation is charted as ``y = Log_g(q) = 2 log(q * conj(q_g))`` (a rotation vector in the tangent space
at the goal; kept continuous across the half-turn cut locus like the goal error of the other primitives), a
Euclidean DMP ``tau z_dot = alpha_z (beta_z (0 - y) - z) + f(x)``, ``tau y_dot = z`` drives ``y`` to 0, and
``q = Exp_g(y) = exp(y / 2) * q_g`` maps back (Abu-Dakka & Kyrki 2020 style).  Because the whole motion stays in
the one tangent space at the goal, no parallel transport between tangent spaces is needed while integrating.
No diag scaling of ``f``; generation at another duration scales time uniformly.
"""
from __future__ import annotations

import numpy as np

from .. import quaternion as quat
from .dmp import DmpGains, ForcingTerm, euclidean_rollout, goal_errors
from .geo_dmp import start_goal_error
from .quat_dmp import time_grid
from .validation import check_quaternion, check_times

__all__ = ["RiemannianDmp"]


class RiemannianDmp:
    """Tangent-space-at-goal orientation DMP; ``fit(t, q)``, ``generate(duration, dt)``."""

    def __init__(self, n_basis: int = 30, gains: DmpGains = DmpGains(), ridge: float = 1e-10):
        self.gains = gains
        self.forcing = ForcingTerm(n_basis, gains.alpha_x, ridge)
        self.start = self.goal = self.y0 = self.rate0 = None
        self.duration = None

    def fit(self, t: np.ndarray, q: np.ndarray) -> "RiemannianDmp":
        t = check_times(t, "t", self.forcing.basis.n_basis)
        q = quat.make_continuous(quat.as_quaternions(q, "q"))
        if q.ndim != 2 or len(q) != len(t):
            raise ValueError(f"q: expected shape ({len(t)}, 4), got shape {q.shape}")
        self.duration = float(t[-1] - t[0])
        u = (t - t[0]) / self.duration
        y = -goal_errors(q, q[-1])
        dy = np.gradient(y, u, axis=0)
        ddy = np.gradient(dy, u, axis=0)
        az, bz = self.gains.alpha_z, self.gains.beta_z
        self.forcing.fit(u, ddy - az * (bz * (0.0 - y) - dy))
        self.start, self.goal, self.y0, self.rate0 = q[0].copy(), q[-1].copy(), y[0].copy(), dy[0].copy()
        return self

    def generate(self, duration: float | None = None, dt: float = 1e-3, start=None, goal=None):
        """Orientations at uniform times over ``duration`` (default: the demonstration's); returns ``t, q``."""
        if self.duration is None:
            raise ValueError("RiemannianDmp: expected a fitted primitive, got one without fit()")
        t = time_grid(self.duration if duration is None else duration, dt)
        q0 = self.start if start is None else check_quaternion(start, "start")
        qg = self.goal if goal is None else check_quaternion(goal, "goal")
        y0 = -start_goal_error(q0, qg, -self.y0)
        u = t / t[-1]
        y, _, _ = euclidean_rollout(y0, self.rate0, np.zeros(3), self.forcing(u), float(u[1] - u[0]), self.gains)
        return t, quat.multiply(quat.from_rotation_vector(y), qg[None, :])
