"""From the shared phase to time: how fast ``sigma`` advances during execution.

The phase rate is the largest that keeps the tool's translation speed at the commanded ``feed_rate`` (m/s) and
its rotation speed at most ``max_angular_rate`` (rad/s):

    sigma_dot(sigma) = min(feed_rate / |dp/dsigma|, max_angular_rate / |dtheta/dsigma|)

so a pure rotation proceeds at the angular cap and never stalls.  The phase starts and ends at rest: its rate is
limited by ``max_acceleration`` (m/s^2 of pose-path speed), which gives zero velocity in time at both ends and
keeps the command continuous.  The online counterpart with phase stopping is
:class:`geodmp_drake.systems.phase.GeodesicPhase`; both use :func:`phase_rate_limit`.
"""
from __future__ import annotations

import numpy as np

__all__ = ["phase_rate_limit", "time_parametrize", "check_rates"]


def check_rates(feed_rate: float, max_angular_rate: float, max_acceleration: float | None = None) -> None:
    if not np.isfinite(feed_rate) or feed_rate <= 0.0:
        raise ValueError(f"feed_rate: expected a finite speed > 0 m/s, got {feed_rate}")
    if not np.isfinite(max_angular_rate) or max_angular_rate <= 0.0:
        raise ValueError(f"max_angular_rate: expected a finite rate > 0 rad/s, got {max_angular_rate}")
    if max_acceleration is not None and (not np.isfinite(max_acceleration) or max_acceleration <= 0.0):
        raise ValueError(f"max_acceleration: expected a finite value > 0 m/s^2, got {max_acceleration}")


def phase_rate_limit(translation_rate, rotation_rate, feed_rate: float, max_angular_rate: float):
    """Largest ``sigma_dot`` [1/s] given ``|dp/dsigma|`` [m] and ``|dtheta/dsigma|`` [rad] (scalars or arrays)."""
    tr = np.maximum(np.asarray(translation_rate, dtype=float), 1e-12)
    rr = np.maximum(np.asarray(rotation_rate, dtype=float), 1e-12)
    return np.minimum(feed_rate / tr, max_angular_rate / rr)


def time_parametrize(sigma: np.ndarray, translation_rate: np.ndarray, rotation_rate: np.ndarray,
                     feed_rate: float, max_angular_rate: float, max_acceleration: float,
                     length: float) -> np.ndarray:
    """Times ``t (M,)`` at which the grid ``sigma`` is reached, starting and ending at rest.

    ``length`` [m] converts ``max_acceleration`` of the pose-path speed into a bound on ``sigma_ddot``.
    """
    check_rates(feed_rate, max_angular_rate, max_acceleration)
    sigma = np.asarray(sigma, dtype=float)
    vmax = phase_rate_limit(translation_rate, rotation_rate, feed_rate, max_angular_rate)
    a = max_acceleration / max(float(length), 1e-12)
    ds = np.diff(sigma)
    v2 = vmax ** 2
    v2[0] = 0.0
    for k in range(1, len(v2)):  # accelerate from rest
        v2[k] = min(v2[k], v2[k - 1] + 2.0 * a * ds[k - 1])
    v2[-1] = 0.0
    for k in range(len(v2) - 2, -1, -1):  # decelerate to rest
        v2[k] = min(v2[k], v2[k + 1] + 2.0 * a * ds[k])
    v = np.sqrt(v2)
    return np.concatenate([[0.0], np.cumsum(2.0 * ds / np.maximum(v[1:] + v[:-1], 1e-300))])
