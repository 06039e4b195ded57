"""Geo-DMP: the geodesic-length DMP for orientation (paper eq. 25-33), on the shared phase.

``L eta' = alpha_z (beta_z 2 log(q_g * conj(q)) - eta) + f_q(x)``, ``L q' = 1/2 eta * q``, with ``'`` the derivative
along the path; written in the normalized progress ``sigma`` (for a pure rotation exactly the paper's g / L).
The forcing term carries the guarded ``diag(log(q_g * conj(q_0)))`` of eq. 32.

The paper's two admitted weaknesses are fixed here, not inherited:

* *Sampling-rate sensitivity.*  The learning targets ``eta`` and ``eta'`` are differentiated on the resampled,
  smoothed grid of equal path-length steps (:func:`geodmp_drake.resampling.resample_by_length`), never on
  the raw samples, so a 1 kHz recording gives the same primitive as a 100 Hz one.
* *Goal convergence.*  The remaining goal error at the end of the path (the forcing term's fit residual) is
  blended out over the last part of the path, so the primitive ends exactly at ``q_g``; at execution the phase
  decelerates to rest (:mod:`geodmp_drake.timing`), so the angular rate in time ends at zero.
"""
from __future__ import annotations

import numpy as np

from .. import quaternion as quat
from .dmp import (AxisScaling, DmpGains, ForcingTerm, choose_branch, goal_errors, quaternion_euler_targets,
                  quaternion_rates, quaternion_rollout, smoothstep5)
from .dmp import _saved_overlap
from .kinks import NO_KINKS, Kinks, detect_kinks
from .validation import check_grid, check_quaternion

__all__ = ["GeoDmp", "fit_quaternion_dmp"]


def fit_quaternion_dmp(forcing: ForcingTerm, u: np.ndarray, q: np.ndarray, gains: DmpGains,
                       integration_grid: bool = False):
    """Fit the forcing term of a quaternion DMP to ``q (K, 4)`` on a progress grid ``u`` (uniform or not).

    ``integration_grid``: ``u`` is the uniform grid the primitive will be integrated on, so the targets are the
    integrator's discrete inverse (:func:`~geodmp_drake.primitives.dmp.quaternion_euler_targets`); otherwise
    (a baseline learned on its samples and integrated at another step) central differences.

    Returns ``(q0, qg, eta0, e0, scaling)``: start, goal, initial rate, the unwrapped initial goal error and the
    guarded diag scaling.
    """
    q = quat.make_continuous(quat.as_quaternions(q, "quaternion"))
    if q.ndim != 2 or len(q) != len(u):
        raise ValueError(f"quaternion: expected shape ({len(u)}, 4), got shape {q.shape}")
    if integration_grid:
        eta, deta = quaternion_euler_targets(q, float(u[1] - u[0]))
    else:
        eta = quaternion_rates(q, u)
        deta = np.gradient(eta, u, axis=0)
    e = goal_errors(q, q[-1])
    forcing.fit(u, deta - gains.alpha_z * (gains.beta_z * e - eta))
    scaling = AxisScaling.from_demo(0.5 * e[0], 0.5 * np.ptp(e, axis=0))
    return q[0].copy(), q[-1].copy(), eta[0].copy(), e[0].copy(), scaling


def start_goal_error(q0: np.ndarray, qg: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Goal error ``2 log(q_g * conj(q_0))`` on the branch closest to the demonstrated one (``reference``)."""
    e = 2.0 * quat.log(quat.multiply(qg, quat.conjugate(q0)))
    return choose_branch(e, reference)


class GeoDmp:
    """Orientation primitive ``q(sigma)`` on S^3 learned from one demonstration.

    ``kinks=True``: jumps of the demonstrated turn rate (:mod:`.kinks`) get one basis function each of the
    ``n_basis`` (the forcing of the ramp at the kink) instead of a Gaussian; with none found the primitive is the plain
    one, bit for bit.  ``found_kinks`` holds what the fit found.
    """

    def __init__(self, n_basis: int = 30, gains: DmpGains = DmpGains(), ridge: float = 1e-10, kinks: bool = False):
        self.gains = gains
        self.n_basis = int(n_basis)
        self.ridge = float(ridge)
        self.find_kinks = bool(kinks)
        self.found_kinks: Kinks = NO_KINKS
        self.forcing = ForcingTerm(n_basis, gains.alpha_x, ridge)
        self.start = self.goal = self.rate0 = self.error0 = None
        self.scaling: AxisScaling | None = None

    @property
    def fitted(self) -> bool:
        return self.forcing.weights is not None

    def fit(self, sigma: np.ndarray, quaternion: np.ndarray) -> "GeoDmp":
        """Learn from ``quaternion (M, 4)`` on the uniform grid ``sigma (M,)`` from 0 to 1 (eq. 33)."""
        sigma = check_grid(sigma, "sigma", self.n_basis)
        if self.find_kinks:
            q = quat.make_continuous(quat.as_quaternions(quaternion, "quaternion"))
            if q.ndim != 2 or len(q) != len(sigma):
                raise ValueError(f"quaternion: expected shape ({len(sigma)}, 4), got shape {q.shape}")
            rate, _ = quaternion_euler_targets(q, float(sigma[1] - sigma[0]))
            self._set_kinks(detect_kinks(sigma, rate, self.n_basis, self.gains.alpha_z))
        self.start, self.goal, self.rate0, self.error0, self.scaling = fit_quaternion_dmp(
            self.forcing, sigma, quaternion, self.gains, integration_grid=True)
        return self

    def rollout(self, sigma: np.ndarray, start=None, goal=None, converge: float = 0.1):
        """Integrate on the uniform grid ``sigma``: ``q (M, 4)``, ``eta = dq/dsigma (M, 3)``, ``deta (M, 3)``, residual.

        The residual is the rotation vector (rad) still separating the primitive from the goal at ``sigma = 1``
        before the convergence blend (see :meth:`AlDmp.rollout`).
        """
        if not self.fitted:
            raise ValueError("GeoDmp: expected a fitted primitive, got one without fit()")
        sigma = check_grid(sigma, "sigma", 2)
        q0 = self.start if start is None else check_quaternion(start, "start")
        qg = self.goal if goal is None else check_quaternion(goal, "goal")
        e0 = start_goal_error(q0, qg, self.error0)
        fac = self.scaling.factors(0.5 * e0)
        forcing = self.forcing(sigma) * fac
        q, eta, deta = quaternion_rollout(q0, self.rate0 * fac, qg, forcing, float(sigma[1] - sigma[0]),
                                          self.gains, e0=e0)
        residual = 2.0 * quat.log(quat.multiply(qg, quat.conjugate(q[-1])))
        if converge > 0.0:
            q, eta, deta = blend_rotation(sigma, q, eta, deta, residual, converge)
        return q, eta, deta, residual

    def _set_kinks(self, kinks: Kinks, overlap: float | None = None) -> None:
        self.found_kinks = kinks
        overlap = self.forcing.basis.overlap if overlap is None else overlap
        self.forcing = ForcingTerm(self.n_basis - kinks.n_features, self.gains.alpha_x, self.ridge, overlap, kinks)

    def state_dict(self) -> dict:
        d = {"n_basis": self.forcing.basis.n_basis, "overlap": self.forcing.basis.overlap,
             "weights": self.forcing.weights, "start": self.start,
             "goal": self.goal, "rate0": self.rate0, "error0": self.error0, "offset": self.scaling.offset,
             "scaled": self.scaling.scaled}
        if len(self.found_kinks):  # "n_basis" stays the Gaussians', as files without kinks have it
            d.update({"kink_center": self.found_kinks.center, "kink_width": self.found_kinks.width})
        return d

    @classmethod
    def from_state(cls, d: dict, gains: DmpGains) -> "GeoDmp":
        kinks = Kinks(d["kink_center"], d["kink_width"], gains.alpha_z) if "kink_center" in d else NO_KINKS
        obj = cls(int(d["n_basis"]) + kinks.n_features, gains, kinks=len(kinks) > 0)
        obj._set_kinks(kinks, _saved_overlap(d))
        obj.forcing.weights = np.asarray(d["weights"], dtype=float)
        obj.start, obj.goal, obj.rate0, obj.error0 = (np.asarray(d[k], dtype=float)
                                                      for k in ("start", "goal", "rate0", "error0"))
        obj.scaling = AxisScaling(np.asarray(d["offset"], dtype=float), np.asarray(d["scaled"], dtype=bool))
        return obj


def blend_rotation(u, q, eta, deta, residual, window):
    """Rotate ``q`` by ``b(u) * residual`` (world frame) with the quintic blend over the last ``window`` of ``u``."""
    b, db, ddb = smoothstep5((u - (1.0 - window)) / window)
    q = quat.multiply(quat.from_rotation_vector(b[:, None] * residual), q)
    return q, eta + (db / window)[:, None] * residual, deta + (ddb / window ** 2)[:, None] * residual
