"""GrindingSkill: AL-DMP (position), Geo-DMP (orientation) and the force RBF on one shared phase.

    skill = GrindingSkill(n_basis=30).fit(demo)            # or .fit([demo1, demo2, ...]) of one motion
    run = skill.execute(feed_rate=0.02, dt=1e-3)            # a Demonstration sampled at 1 kHz
    skill.save("chamfer.npz"); GrindingSkill.load("chamfer.npz")

Fitting smooths the demonstration (:func:`~geodmp_drake.smoothing.smooth`), removes its pauses and resamples it
at equal steps of pose-path length (:func:`~geodmp_drake.resampling.resample_by_length`), then fits each primitive
as a function of that one progress ``sigma``.  A rollout integrates the primitives once on the ``sigma`` grid
(:class:`~geodmp_drake.rollout.SkillRollout`): since nothing in them depends on time, execution at any feed rate, or
online in a Drake diagram, only maps time to ``sigma`` (:mod:`geodmp_drake.timing`) and reads the rollout there.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .alignment import average_demonstrations
from .demonstration import Demonstration
from .primitives import AlDmp, DmpGains, ForceRbf, GeoDmp
from .phase_sync import PhaseMap, position_phase_map
from .primitives.validation import check_quaternion, check_vector
from .resampling import LengthSamples, resample_by_length
from .rollout import SkillRollout, _phase_at, rollout_skill
from .smoothing import smooth_for_speed
from .timing import PhaseIntegrator, check_rates, phase_rate_limit, rate_profile, time_parametrize, times_from_rates

__all__ = ["GrindingSkill", "SkillRollout", "SkillConfig"]


@dataclass(frozen=True)
class SkillConfig:
    """Hyper-parameters of a :class:`GrindingSkill`.

    n_basis : basis functions per primitive (position, orientation, force).
    length_scale : metres per radian in the pose-path metric of the shared phase (about the tool length).
    n_samples : grid points in ``sigma`` for learning and for rollouts.
    smoothing : std [s] of the Gaussian low-pass applied to the demonstration before anything is differentiated.
    smoothing_length : the most path [m] the low-pass may average over at the motion's fast speed (95th
        percentile): a fast motion gets a shorter time constant
        (:func:`~geodmp_drake.smoothing.smoothing_for_speed`); None keeps ``smoothing`` whatever the speed.
    speed_floor : a time term ``(c dt)^2`` in the phase's metric, ``c`` = this fraction of the median moving speed
        (:func:`~geodmp_drake.resampling.resample_by_length`); 0 is the pure pose-path length.
    reversal_floor : the same time term only at the motion's reversals (:mod:`geodmp_drake.reversals`: the direction
        of motion turns by more than 90 deg across a speed minimum), faded in and out over each one's window; where
        none is found the phase is the pure pose-path length; :class:`GrindingSkill` only.
    converge : fraction of the path over which the end residual is blended out (0 disables).
    kinks : give jumps of the demonstrated turn rate (kinks in the orientation) one of the orientation primitive's
        ``n_basis`` basis functions each (:mod:`geodmp_drake.primitives.kinks`); none found = the plain primitive;
        :class:`GrindingSkill` only.
    synchronize : read the orientation and force primitives at the phase where the position primitive actually is
        on the demonstrated path (:mod:`geodmp_drake.phase_sync`); :class:`GrindingSkill` only (the time arm runs
        as a time-based DMP is run).
    alpha_z, beta_z, alpha_x : DMP gains.
    """

    n_basis: int = 30
    length_scale: float = 0.1
    n_samples: int = 2000
    smoothing: float = 0.05
    smoothing_length: float | None = 0.005
    speed_floor: float = 0.0
    reversal_floor: float = 1.0
    converge: float = 0.05
    synchronize: bool = True
    kinks: bool = True
    alpha_z: float = 25.0
    beta_z: float = 6.25
    alpha_x: float = float(np.log(100.0))

    def __post_init__(self):
        if int(self.n_basis) != self.n_basis or self.n_basis < 2:
            raise ValueError(f"n_basis: expected an integer >= 2, got {self.n_basis}")
        if int(self.n_samples) != self.n_samples or self.n_samples < max(10, 4 * self.n_basis):
            raise ValueError(f"n_samples: expected an integer >= {max(10, 4 * self.n_basis)} (4 per basis "
                             f"function), got {self.n_samples}")
        if not 0.0 <= self.converge < 1.0:
            raise ValueError(f"converge: expected a fraction in [0, 1), got {self.converge}")
        if not np.isfinite(self.length_scale) or self.length_scale <= 0.0:
            raise ValueError(f"length_scale: expected a finite value > 0 m/rad, got {self.length_scale}")
        if not np.isfinite(self.smoothing) or self.smoothing < 0.0:
            raise ValueError(f"smoothing: expected a finite time constant >= 0 s, got {self.smoothing}")
        if self.smoothing_length is not None and (not np.isfinite(self.smoothing_length)
                                                  or self.smoothing_length <= 0.0):
            raise ValueError(f"smoothing_length: expected a finite length > 0 m or None, got {self.smoothing_length}")
        if not np.isfinite(self.speed_floor) or self.speed_floor < 0.0:
            raise ValueError(f"speed_floor: expected a finite fraction >= 0, got {self.speed_floor}")
        if not isinstance(self.reversal_floor, (int, float, np.floating, np.integer)) or isinstance(
                self.reversal_floor, bool) or not np.isfinite(self.reversal_floor) or self.reversal_floor < 0.0:
            raise ValueError(f"reversal_floor: expected a finite fraction >= 0, got {self.reversal_floor!r}")
        if not isinstance(self.synchronize, (bool, np.bool_)):
            raise ValueError(f"synchronize: expected True or False, got {self.synchronize!r}")
        if not isinstance(self.kinks, (bool, np.bool_)):
            raise ValueError(f"kinks: expected True or False, got {self.kinks!r}")

    @property
    def gains(self) -> DmpGains:
        return DmpGains(self.alpha_z, self.beta_z, self.alpha_x)


def _pose(value, name: str):
    if value is None:
        return None, None
    try:
        p, q = value
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a pair (position (3,), quaternion (4,)) or None, got {value!r}") from None
    return (None if p is None else check_vector(p, f"{name}.position", 3),
            None if q is None else check_quaternion(q, f"{name}.quaternion"))


def check_demonstration(demo, name: str, n_basis: int) -> None:
    """``demo`` is a Demonstration with enough samples for ``n_basis`` bases, else ``ValueError`` naming ``name``."""
    if not isinstance(demo, Demonstration):
        raise ValueError(f"{name}: expected a Demonstration, got {type(demo).__name__}")
    need = max(10, 2 * n_basis)
    if len(demo) < need:
        raise ValueError(f"{name}: expected at least {need} samples for n_basis = {n_basis}, got {len(demo)}")


class GrindingSkill:
    """Position, orientation and force primitives on one shared phase, learned from one demonstration or the
    aligned mean of several."""

    def __init__(self, n_basis: int = 30, **config):
        self.config = SkillConfig(n_basis=n_basis, **config)
        gains = self.config.gains
        self.position = AlDmp(n_basis, gains)
        self.orientation = GeoDmp(n_basis, gains, kinks=self.config.kinks)
        self.force = ForceRbf(n_basis)
        self.samples: LengthSamples | None = None
        self.spread: dict | None = None
        self._default_rollout: SkillRollout | None = None
        self._phase_map: PhaseMap | None = None

    @property
    def fitted(self) -> bool:
        return self.samples is not None

    def fit(self, demo) -> "GrindingSkill":
        """Learn from one :class:`Demonstration`, or from a list of demonstrations of the same motion.

        A list is smoothed and resampled member by member, aligned on the shared phase by DTW and averaged
        (positions and forces, orientations by their intrinsic mean; :mod:`geodmp_drake.alignment`); ``spread``
        then reports how much the members differ.  A list of one is the single fit.
        """
        demos = list(demo) if isinstance(demo, (list, tuple)) else None
        if demos is not None and not demos:
            raise ValueError("demos: expected at least one Demonstration, got an empty list")
        if demos is not None and len(demos) == 1:
            demo, demos = demos[0], None
        if demos is None:
            s = self._resampled(demo, "demo")
            self.spread = None
        else:
            aligned = average_demonstrations([self._resampled(d, f"demos[{i}]") for i, d in enumerate(demos)])
            s = aligned.mean
            self.spread = aligned.summary()
        self.position.fit(s.sigma, s.position)
        self.orientation.fit(s.sigma, s.quaternion)
        self.force.fit(s.sigma, s.force)
        self.samples = s
        self._default_rollout = None
        self._phase_map = None
        return self

    def _resampled(self, demo, name: str) -> LengthSamples:
        check_demonstration(demo, name, self.config.n_basis)
        c = self.config
        try:
            return resample_by_length(self.smoothed(demo), c.n_samples, length_scale=c.length_scale,
                                      speed_floor=c.speed_floor, reversal_floor=c.reversal_floor)
        except ValueError as exc:
            if name == "demo":
                raise
            raise ValueError(f"{name}: {exc}") from None

    def smoothed(self, demo: Demonstration) -> Demonstration:
        """``demo`` low-passed as :meth:`fit` does (the input every comparison arm should share)."""
        return smooth_for_speed(demo, self.config.smoothing, self.config.smoothing_length)[0]

    def _require_fit(self):
        if not self.fitted:
            raise ValueError("GrindingSkill: expected a fitted skill, got one without fit()")

    def rollout(self, start=None, goal=None) -> SkillRollout:
        """Integrate the primitives once on the ``sigma`` grid; ``start``/``goal`` = (position, quaternion) pairs."""
        return rollout_skill(self, start, goal)

    def phase_map(self, default=None) -> PhaseMap | None:
        """Where the orientation and force primitives are read (:mod:`geodmp_drake.phase_sync`), computed once from
        the default rollout's unmapped (position, quaternion): ``default`` when the rollout passes them, else by
        computing the default rollout (which asks for the map with them); None with ``synchronize=False``."""
        self._require_fit()
        if not self.config.synchronize:
            return None
        if self._phase_map is None and default is None:
            self._default_rollout = None  # a cached one was made without the map
            self.rollout()  # integrates the primitives once and calls back here with its (position, quaternion)
        if self._phase_map is None:
            p, q = default
            self._phase_map = position_phase_map(self.samples.sigma, self.samples.position, p, self.config.n_basis,
                                                 self.samples.quaternion, q)
        return self._phase_map

    def phase_times(self, rollout: SkillRollout, feed_rate: float, max_angular_rate: float,
                    max_acceleration: float) -> np.ndarray:
        """Times at which an execution at ``feed_rate`` reaches each ``sigma`` of ``rollout``."""
        return time_parametrize(rollout.sigma, rollout.translation_rate, rollout.rotation_rate, feed_rate,
                                max_angular_rate, max_acceleration, self.samples.length,
                                pose_fraction=self._pose_fraction(rollout))

    def phase_integrator(self, rollout: SkillRollout, feed_rate: float, max_angular_rate: float,
                         max_acceleration: float, stop_distance: float) -> PhaseIntegrator:
        """The online phase for ``rollout`` (see :class:`~geodmp_drake.timing.PhaseIntegrator`)."""
        fraction = self._pose_fraction(rollout)
        profile = rate_profile(rollout.sigma, rollout.translation_rate, rollout.rotation_rate, feed_rate,
                               max_angular_rate, max_acceleration, self.samples.length, start_at_rest=False,
                               pose_fraction=fraction)
        limit = phase_rate_limit(np.zeros(len(rollout.sigma)), rollout.rotation_rate, np.inf, max_angular_rate)
        return PhaseIntegrator(rollout.sigma, profile, max_acceleration / self.samples.length, stop_distance,
                               rotation_limit=limit, pose_fraction=fraction)

    def _pose_fraction(self, rollout: SkillRollout):
        """None where the phase's metric is the pose-path length (the acceleration bound on ``sigma`` is then the
        bound along the pose path); where it has a time term, ``rollout``'s own pose-path rate
        ``|d(p, l theta)/dsigma|`` as a share of the metric's length, so that the execution bounds the acceleration
        of the command along its pose path (:func:`~geodmp_drake.timing.rate_profile`)."""
        f = self.samples.pose_fraction
        if f is None or np.all(f == 1.0):
            return None
        r = np.hypot(rollout.translation_rate, self.config.length_scale * rollout.rotation_rate)
        return np.clip(r / self.samples.length, 1e-9, 1.0)

    def demo_phase_times(self) -> np.ndarray:
        """Times at which the demonstrator reached each ``sigma`` (pauses included, so ``t`` jumps there)."""
        self._require_fit()
        return self.samples.t - self.samples.t[0]

    def execute(self, feed_rate: float = 0.02, dt: float = 1e-3, start=None, goal=None, *,
                max_angular_rate: float = 1.0, max_acceleration: float = 0.1,
                demo_timing: bool = False) -> Demonstration:
        """Generate the skill in time, sampled every ``dt`` seconds.

        ``feed_rate`` [m/s] is the tool's speed along the path, capped so that the tool turns at most at
        ``max_angular_rate`` [rad/s], starting and ending at rest with ``max_acceleration`` [m/s^2].  With
        ``demo_timing=True`` the phase follows the demonstrator's own timing instead (pauses included).
        """
        self._require_fit()
        if not np.isfinite(dt) or dt <= 0.0:
            raise ValueError(f"dt: expected a finite step > 0 s, got {dt}")
        ro = self.rollout(start, goal)
        if demo_timing:
            ts = self.demo_phase_times()
        else:
            check_rates(feed_rate, max_angular_rate, max_acceleration)
            rate = rate_profile(ro.sigma, ro.translation_rate, ro.rotation_rate, feed_rate, max_angular_rate,
                                max_acceleration, self.samples.length, pose_fraction=self._pose_fraction(ro))
            ts = times_from_rates(ro.sigma, rate)
        # Enough steps to reach ts[-1] (the goal), at least two samples even for a motion shorter than dt.
        t = np.arange(max(int(np.ceil(ts[-1] / dt - 1e-9)) + 1, 2)) * dt
        if demo_timing:
            # ts is non-decreasing (flat across a pause); interp needs increasing xp, so nudge ties apart.
            sig = np.interp(t, ts + 1e-12 * np.arange(len(ts)), ro.sigma)
        else:
            sig = _phase_at(t, ts, ro.sigma, rate)
        s = ro.sample(sig)
        return Demonstration(t, s["position"], s["quaternion"], s["force"])

    # -- persistence ---------------------------------------------------------------------------------------
    def save(self, path) -> None:
        """Save the fitted skill to an ``.npz`` file (config, primitive weights, resampled demonstration)."""
        from .skill_io import save_skill

        save_skill(self, path)

    @classmethod
    def load(cls, path) -> "GrindingSkill":
        """A skill saved by :meth:`save` (ValueError naming the file if it is not one)."""
        from .skill_io import load_skill

        return load_skill(cls, path)
