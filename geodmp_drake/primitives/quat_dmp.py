"""Quat-DMP baseline (Ude et al. 2014; Abu-Dakka et al. 2015): the orientation DMP with a *time* phase.

``tau eta_dot = alpha_z (beta_z 2 log(q_g * conj(q)) - eta) + f(x)``, ``tau q_dot = 1/2 eta * q``,
``tau x_dot = -alpha_x x``, ``tau`` = the demonstration's duration; learning target
``f = tau^2 omega_dot - alpha_z (beta_z 2 log(q_g * conj(q)) - tau omega)`` with ``omega``, ``omega_dot`` by finite
differences in time.  As published there is no diag scaling of ``f`` (Ude 2014), and generation at another
duration scales time uniformly.  It shares the project's integrator and basis, so the comparison with Geo-DMP
differs only in the phase variable; the one addition is the unwrapped goal error (see
:mod:`geodmp_drake.primitives.dmp`), without which neither method survives a remaining rotation of a half turn.
"""
from __future__ import annotations

import numpy as np

from .dmp import DmpGains, ForcingTerm, quaternion_rollout
from .geo_dmp import fit_quaternion_dmp, start_goal_error
from .validation import check_quaternion, check_times

__all__ = ["QuatDmp", "time_grid"]


def time_grid(duration: float, dt: float) -> np.ndarray:
    """Uniform times from 0 to ``duration`` (inclusive) with a step as close to ``dt`` as fits."""
    if not np.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration: expected a finite value > 0 s, got {duration}")
    if not np.isfinite(dt) or dt <= 0.0 or dt > duration:
        raise ValueError(f"dt: expected a step in (0, duration = {duration}] s, got {dt}")
    return np.linspace(0.0, duration, int(round(duration / dt)) + 1)


class QuatDmp:
    """Time-based quaternion DMP; ``fit(t, q)``, ``generate(duration, dt)``."""

    def __init__(self, n_basis: int = 30, gains: DmpGains = DmpGains(), ridge: float = 1e-10):
        self.gains = gains
        self.forcing = ForcingTerm(n_basis, gains.alpha_x, ridge)
        self.start = self.goal = self.rate0 = self.error0 = None
        self.duration = None

    def fit(self, t: np.ndarray, q: np.ndarray) -> "QuatDmp":
        t = check_times(t, "t", self.forcing.basis.n_basis)
        self.duration = float(t[-1] - t[0])
        u = (t - t[0]) / self.duration
        self.start, self.goal, self.rate0, self.error0, _ = fit_quaternion_dmp(self.forcing, u, q, self.gains)
        return self

    def generate(self, duration: float | None = None, dt: float = 1e-3, start=None, goal=None):
        """Orientations at uniform times over ``duration`` (default: the demonstration's); returns ``t, q``."""
        if self.duration is None:
            raise ValueError("QuatDmp: expected a fitted primitive, got one without fit()")
        t = time_grid(self.duration if duration is None else duration, dt)
        q0 = self.start if start is None else check_quaternion(start, "start")
        qg = self.goal if goal is None else check_quaternion(goal, "goal")
        u = t / t[-1]
        q, _, _ = quaternion_rollout(q0, self.rate0, qg, self.forcing(u), float(u[1] - u[0]), self.gains,
                                     e0=start_goal_error(q0, qg, self.error0))
        return t, q
