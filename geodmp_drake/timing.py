"""From the shared phase to time: how fast ``sigma`` advances during execution.

The phase rate is the largest that keeps the tool's translation speed at the commanded ``feed_rate`` (m/s) and
its rotation speed at most ``max_angular_rate`` (rad/s):

    sigma_dot(sigma) = min(feed_rate / |dp/dsigma|, max_angular_rate / |dtheta/dsigma|)

so a pure rotation proceeds at the angular cap and never stalls.  The phase starts and ends at rest: its rate is
limited by ``max_acceleration`` (m/s^2 of pose-path speed), which gives zero velocity in time at both ends and
keeps the command continuous.  The online counterpart with phase stopping is
:class:`geodmp_drake.systems.geodesic_phase.GeodesicPhase`; both use :func:`phase_rate_limit`.
"""
from __future__ import annotations

import bisect
import math

import numpy as np

__all__ = ["phase_rate_limit", "rate_profile", "time_parametrize", "times_from_rates", "PhaseIntegrator", "check_rates",
           "check_pose_fraction", "pose_tracking_error", "tool_axis_offset"]


def check_pose_fraction(values, shape: tuple, name: str = "pose_fraction") -> np.ndarray:
    """``values`` as a float array if it has ``shape`` and every entry is in (0, 1] (the pose-path share of the
    phase's metric, :func:`rate_profile`), else ValueError naming ``name``."""
    values = np.asarray(values, dtype=float)
    if values.shape != shape or not np.all((values > 0.0) & (values <= 1.0)):
        raise ValueError(f"{name}: expected {shape} values in (0, 1], got shape {values.shape}")
    return values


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


def rate_profile(sigma: np.ndarray, translation_rate: np.ndarray, rotation_rate: np.ndarray, feed_rate: float,
                 max_angular_rate: float, max_acceleration: float, length: float, *,
                 start_at_rest: bool = True, pose_fraction=None) -> np.ndarray:
    """The fastest admissible ``sigma_dot`` [1/s] at each grid point: the rate limit, reached from rest (if
    ``start_at_rest``) and left in time to stop at ``sigma = 1``, with ``|sigma_ddot| <= max_acceleration / length``.

    ``pose_fraction`` (M,) in (0, 1]: where the phase's metric has a time term (``length`` is then the metric's),
    the pose-path length the command advances per unit ``sigma`` as a share of ``length``; the bound is then on the
    speed along the pose path, ``|d(sigma_dot r)/dt| <= max_acceleration`` with ``r = length x pose_fraction``: the
    phase may change its rate quickly where the pose hardly advances with it, so the tool keeps the feed up to a
    reversal.  None (or all ones) is the bound on ``sigma``.
    """
    check_rates(feed_rate, max_angular_rate, max_acceleration)
    sigma = np.asarray(sigma, dtype=float)
    if pose_fraction is not None:
        pose_fraction = check_pose_fraction(pose_fraction, sigma.shape)
        if np.all(pose_fraction == 1.0):
            pose_fraction = None
    if pose_fraction is not None:
        return _pose_rate_profile(sigma, phase_rate_limit(translation_rate, rotation_rate, feed_rate, max_angular_rate),
                                  max_acceleration, float(length) * pose_fraction, start_at_rest)
    a = max_acceleration / max(float(length), 1e-12)
    v2 = phase_rate_limit(translation_rate, rotation_rate, feed_rate, max_angular_rate) ** 2
    return np.sqrt(_rest_to_rest(v2, 2.0 * a * np.diff(sigma), start_at_rest))


def _pose_rate_profile(sigma, limit, max_acceleration: float, r, start_at_rest: bool) -> np.ndarray:
    """:func:`rate_profile` with the bound on the pose-path speed ``u = sigma_dot r`` (``r`` (M,) [m]): the same
    forward and backward passes in ``u^2`` over the pose-path length ``dl = r ds`` of each step."""
    dl = 0.5 * (r[1:] + r[:-1]) * np.diff(sigma)
    return np.sqrt(_rest_to_rest((limit * r) ** 2, 2.0 * max_acceleration * dl, start_at_rest)) / r


def _rest_to_rest(v2: np.ndarray, gain: np.ndarray, start_at_rest: bool) -> np.ndarray:
    """The squared speeds ``v2`` (M,) capped by accelerating from rest (if ``start_at_rest``) and decelerating to
    rest at the end, step ``k`` adding at most ``gain[k]`` (the M - 1 values of ``2 a ds``); in place."""
    if start_at_rest:
        v2[0] = 0.0
        for k in range(1, len(v2)):  # accelerate from rest
            v2[k] = min(v2[k], v2[k - 1] + gain[k - 1])
    v2[-1] = 0.0
    for k in range(len(v2) - 2, -1, -1):  # decelerate to rest
        v2[k] = min(v2[k], v2[k + 1] + gain[k])
    return v2


def time_parametrize(sigma: np.ndarray, translation_rate: np.ndarray, rotation_rate: np.ndarray,
                     feed_rate: float, max_angular_rate: float, max_acceleration: float,
                     length: float, pose_fraction=None) -> np.ndarray:
    """Times ``t (M,)`` at which the grid ``sigma`` is reached, starting and ending at rest.

    ``length`` [m] converts ``max_acceleration`` of the pose-path speed into a bound on ``sigma_ddot``
    (``pose_fraction``: see :func:`rate_profile`).
    """
    v = rate_profile(sigma, translation_rate, rotation_rate, feed_rate, max_angular_rate, max_acceleration, length,
                     pose_fraction=pose_fraction)
    return times_from_rates(sigma, v)


def times_from_rates(sigma: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Times at which ``sigma`` is reached when ``sigma_dot`` varies linearly between grid points (trapezoids)."""
    ds = np.diff(np.asarray(sigma, dtype=float))
    return np.concatenate([[0.0], np.cumsum(2.0 * ds / np.maximum(rate[1:] + rate[:-1], 1e-300))])


def pose_tracking_error(ref_position, ref_tangent, ref_quaternion, position, quaternion, length_scale: float) -> float:
    """How far a measured tool pose is behind (> 0) or ahead of (< 0) a commanded one [m]: the measure of
    :meth:`geodmp_drake.skill.SkillRollout.tracking_error`, for a command given as position, unit path tangent
    (zero where the tool only turns) and quaternion (the online primitives' outputs)."""
    e0 = ref_position[0] - position[0]
    e1 = ref_position[1] - position[1]
    e2 = ref_position[2] - position[2]
    along = e0 * ref_tangent[0] + e1 * ref_tangent[1] + e2 * ref_tangent[2]
    d = abs(quaternion[0] * ref_quaternion[0] + quaternion[1] * ref_quaternion[1] + quaternion[2] * ref_quaternion[2]
            + quaternion[3] * ref_quaternion[3])
    rotation = length_scale * 2.0 * math.acos(min(d, 1.0))
    return math.hypot(along, rotation) if along >= 0.0 else rotation + along


def tool_axis_offset(ref_pose, pose) -> float:
    """Offset [m] of a measured TCP position from the commanded one along the commanded tool axis (z of its
    quaternion); poses are (x, y, z, qw, qx, qy, qz)."""
    w, x, y, z = float(ref_pose[3]), float(ref_pose[4]), float(ref_pose[5]), float(ref_pose[6])
    n2 = w * w + x * x + y * y + z * z
    axis = (2.0 * (x * z + w * y) / n2, 2.0 * (y * z - w * x) / n2, 1.0 - 2.0 * (x * x + y * y) / n2)
    return sum((float(pose[i]) - float(ref_pose[i])) * axis[i] for i in range(3))


class PhaseIntegrator:
    """Online advance of the shared phase, with phase stopping.

    Each step moves ``sigma_dot`` towards ``profile(sigma) * max(0, 1 - (e / stop_distance)^2)``, where ``e`` [m] is
    the measured tracking error of the tool pose less the *accepted lag* (below): up at most ``acceleration``
    [1/s^2], down at most ``braking`` x that.  A disturbed robot thus holds the phase, and with it orientation and
    force, until position catches up.  Unlike Ijspeert et al.'s (2013) ``1 / (1 + k e^2)``, which only slows the
    phase and lets a blocked robot's command creep ahead without bound (about 2 mm in 0.5 s at 20 mm/s for a 2 mm
    scale), this factor reaches zero: the command never leads a blocked tool by more than ``stop_distance`` plus
    the accepted lag.  A tool *ahead* of its command does not speed the phase up (tried: the faster command drives
    the tool further ahead); it just does not slow it.  ``stop_distance = inf`` gives a purely time-driven phase
    (the comparison case).

    The profile is interpolated in ``sigma_dot^2`` (uniform acceleration within a grid step, as
    :func:`times_from_rates` integrates it), so the phase reaches ``sigma = 1`` in finite time at the planned moment
    instead of creeping towards it exponentially on the last grid step.

    *Accepted lag* (:meth:`accept_lag`): a lag that lasts is not a disturbance the phase should wait for.  A part
    that is not where the model says can hold the tool a little behind or twisted against its command for good
    (friction on a differently inclined face, a contact torque); a phase that waited for it would stall for ever.
    Once the phase has been slowed (rate factor below ``slowed_factor``) for ``patience`` seconds without a break,
    the lag it reacts to is reduced by an accepted lag that grows at ``accept_rate`` [m/s] (default: one stop
    distance per second) up to ``max_accepted_lag`` [m]; it shrinks at the same rate when the error falls below it.
    A hold shorter than ``patience`` (a push, a held-back tool) is waited for exactly as before; a tool blocked
    beyond ``max_accepted_lag`` still stops the phase, and the run reports where it stalled.

    *Steady lag*: the controller's ordinary tracking lag, up to ``steady_lag`` x ``stop_distance``, is accepted at
    once (at ``accept_rate``, without patience; not at all with ``patience = inf``).  Without that, a lag of 15 % of
    ``stop_distance`` kept for seconds takes ``0.15^2`` = 2.3 % off the feed.  A tool stopped by a push passes that
    band within milliseconds; the lag accepted so is dropped then, and the push is waited for as before.

    Parameters
    ----------
    sigma : (M,) grid; profile : (M,) the admissible rate from :func:`rate_profile` (``start_at_rest=False``).
    acceleration : bound on ``sigma_ddot`` [1/s^2] (``max_acceleration / length``); with ``pose_fraction`` (M,)
    (see :func:`rate_profile`) the bound is on ``sigma_dot x pose_fraction``, the speed along the pose path.
    patience : [s] (``inf``: never accept a lag); max_accepted_lag : [m] (default 5 x ``stop_distance``).
    rotation_limit : optional (M,) ``max_angular_rate / |dtheta/dsigma|``, the cap a ``speed_ratio`` > 1 of
    :meth:`step` never lifts the rate above.
    """

    slowed_factor = 0.9
    steady_lag = 0.25  # share of stop_distance accepted at once (see accept_lag)

    def __init__(self, sigma: np.ndarray, profile: np.ndarray, acceleration: float, stop_distance: float,
                 braking: float = 10.0, *, patience: float = 1.0, max_accepted_lag: float | None = None,
                 accept_rate: float | None = None, rotation_limit: np.ndarray | None = None,
                 pose_fraction: np.ndarray | None = None):
        if not (stop_distance > 0.0):
            raise ValueError(f"stop_distance: expected a distance > 0 m (inf for a time-driven phase), got {stop_distance}")
        self.sigma = np.asarray(sigma, dtype=float)
        if not np.isfinite(acceleration) or acceleration <= 0.0:
            raise ValueError(f"acceleration: expected a finite value > 0, got {acceleration}")
        if pose_fraction is not None:
            pose_fraction = check_pose_fraction(pose_fraction, self.sigma.shape)
        self._fraction_list = None if pose_fraction is None else pose_fraction.tolist()
        self.profile = np.asarray(profile, dtype=float)
        self._profile2 = self.profile ** 2
        self._sigma_list, self._profile2_list = self.sigma.tolist(), self._profile2.tolist()  # step()'s lookups
        self.acceleration = float(acceleration)
        self.stop_distance = float(stop_distance)
        self.braking = float(braking)
        if rotation_limit is not None:
            rotation_limit = np.asarray(rotation_limit, dtype=float)
            if (rotation_limit.shape != self.sigma.shape or np.any(np.isnan(rotation_limit))
                    or np.any(rotation_limit < 0)):
                raise ValueError(f"rotation_limit: expected {self.sigma.shape} rates >= 0 [1/s], got shape "
                                 f"{rotation_limit.shape}")
        self.rotation_limit = rotation_limit
        self._rotation_limit_list = None if rotation_limit is None else rotation_limit.tolist()
        self.set_patience(patience, max_accepted_lag, accept_rate)

    def set_patience(self, patience: float, max_accepted_lag: float | None = None,
                     accept_rate: float | None = None) -> "PhaseIntegrator":
        """Set the accepted-lag parameters (see the class docstring); None = the defaults.  Returns self."""
        if not (patience > 0.0):  # inf allowed
            raise ValueError(f"patience: expected a time > 0 s (inf: never accept a lag), got {patience}")
        finite_stop = np.isfinite(self.stop_distance)
        if max_accepted_lag is None:
            max_accepted_lag = 5.0 * self.stop_distance if finite_stop else 0.0
        if accept_rate is None:
            accept_rate = self.stop_distance if finite_stop else 0.0
        for name, v in (("max_accepted_lag", max_accepted_lag), ("accept_rate", accept_rate)):
            if not np.isfinite(v) or v < 0.0:
                raise ValueError(f"{name}: expected a finite value >= 0, got {v}")
        self.patience = float(patience)
        self.max_accepted_lag = float(max_accepted_lag)
        self.accept_rate = float(accept_rate)
        return self

    def rate_factor(self, tracking_error: float, accepted_lag: float = 0.0) -> float:
        """The phase-stopping factor in [0, 1] for a tracking error [m] less the accepted lag."""
        if not math.isfinite(self.stop_distance):
            return 1.0
        r = (tracking_error - accepted_lag) / self.stop_distance
        return max(0.0, 1.0 - r * r) if r > 0.0 else 1.0

    def step(self, sigma: float, sigma_dot: float, tracking_error: float, dt: float, accepted_lag: float = 0.0,
             rate_scale: float = 1.0, speed_ratio: float = 1.0):
        """One step of ``dt`` seconds: returns ``(sigma, sigma_dot, sigma_ddot)`` after the step.

        ``tracking_error`` > 0: the tool is behind its command by that much; <= 0: it is not behind.
        ``accepted_lag`` [m] (from :meth:`accept_lag`) is subtracted from it.  ``rate_scale`` >= 0 multiplies the
        admissible rate (an operator's feed override; 0 brings the phase to rest within the braking limit).
        ``speed_ratio`` > 0 multiplies the profile for a tool whose own path is shorter (> 1) or longer than the
        command's (:meth:`geodmp_drake.rollout.SkillRollout.offset_speed_ratio`), within ``rotation_limit``.
        """
        grid, p2 = self._sigma_list, self._profile2_list  # floats: this runs every control period
        k = min(max(bisect.bisect_right(grid, sigma) - 1, 0), len(grid) - 2)
        s0, s1 = grid[k], grid[k + 1]
        a2 = min(max((sigma - s0) / (s1 - s0), 0.0), 1.0)
        target = math.sqrt(max(p2[k] + a2 * (p2[k + 1] - p2[k]), 0.0))
        if speed_ratio != 1.0:
            target *= max(float(speed_ratio), 0.0)
            lim = self._rotation_limit_list
            if speed_ratio > 1.0 and lim is not None:
                target = min(target, lim[k] + a2 * (lim[k + 1] - lim[k]))
        target *= max(float(rate_scale), 0.0)
        a = self.acceleration * dt
        target *= self.rate_factor(tracking_error, accepted_lag)
        fr = self._fraction_list
        if fr is None:
            new_rate = min(target, sigma_dot + a) if target >= sigma_dot else max(target, sigma_dot - self.braking * a)
        else:  # the bound on the speed along the pose path, u = sigma_dot x the pose share of the metric
            f = fr[k] + a2 * (fr[k + 1] - fr[k])
            u, ut = sigma_dot * f, target * f
            new_u = min(ut, u + a) if ut >= u else max(ut, u - self.braking * a)
            # read at the phase the step reaches, so that a falling share raises sigma_dot, not the tool's speed
            s_next = min(sigma + sigma_dot * dt, 1.0)
            j = min(max(bisect.bisect_right(grid, s_next) - 1, 0), len(grid) - 2)
            b = min(max((s_next - grid[j]) / (grid[j + 1] - grid[j]), 0.0), 1.0)
            new_rate = new_u / (fr[j] + b * (fr[j + 1] - fr[j]))
        new_sigma = sigma + new_rate * dt
        if new_sigma >= 1.0 - 1e-9:  # the profile reaches 0 at the end; snap the last nanometre
            new_sigma, new_rate = 1.0, 0.0
        return new_sigma, new_rate, (new_rate - sigma_dot) / dt

    def accept_lag(self, accepted_lag: float, slowed_for: float, tracking_error: float, dt: float):
        """The accepted lag [m] and the time [s] the phase has been slowed, after a step of ``dt`` seconds with
        the measured ``tracking_error`` [m] (see the class docstring).  Returns ``(accepted_lag, slowed_for)``."""
        slowed = self.rate_factor(tracking_error, accepted_lag) < self.slowed_factor
        slowed_for = slowed_for + dt if slowed else 0.0
        if slowed and slowed_for >= self.patience:
            accepted_lag = min(accepted_lag + self.accept_rate * dt, self.max_accepted_lag)
        elif tracking_error < accepted_lag:
            accepted_lag = max(accepted_lag - self.accept_rate * dt, max(tracking_error, 0.0))
        elif math.isfinite(self.patience):
            band = self.steady_lag * self.stop_distance
            if tracking_error <= band:  # the controller's steady lag: accepted at once
                accepted_lag = min(accepted_lag + self.accept_rate * dt, tracking_error)
            elif accepted_lag <= band:  # a disturbance: the steady part no longer holds, wait for the tool
                accepted_lag = 0.0
        return accepted_lag, slowed_for
