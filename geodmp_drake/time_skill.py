"""TimeDmpSkill: position, orientation and force on one *time* phase, what a user of a time-based DMP runs.

    skill = TimeDmpSkill(n_basis=30).fit(demo)
    run = skill.execute(feed_rate=0.02, dt=1e-3)     # the whole motion scaled in time to arc length / feed rate

The comparison arm of :class:`~geodmp_drake.skill.GrindingSkill`.  The same primitives (the Euclidean DMP of
:class:`~geodmp_drake.primitives.AlDmp`, the quaternion DMP of :class:`~geodmp_drake.primitives.GeoDmp`, the force
RBF), the same smoothing, basis, gains, integrator and convergence blend; only the progress variable differs: here
it is the normalized time ``u = (t - t0) / T`` of the smoothed demonstration *as recorded* (its pauses and uneven
feed included), where the skill uses the pose-path length.  Execution scales time uniformly, as a time-based DMP
library does: at a feed rate the run lasts ``arc length / feed rate``, so the *mean* tool speed is the feed rate
and the demonstrator's speed profile is replayed around it; on the demonstrator's timing it lasts the
demonstration's duration.

The interface mirrors :class:`GrindingSkill` (``fit``, ``rollout``, ``execute``, ``phase_times``,
``phase_integrator``, ``samples``), so the Drake systems that read a :class:`~geodmp_drake.skill.SkillRollout` at a
phase run this skill too: its rollout's ``sigma`` is normalized time and its phase advances at the constant rate
``1 / duration``.
"""
from __future__ import annotations

import numpy as np

from . import quaternion as quat
from .demonstration import Demonstration
from .phase import pose_path_length
from .primitives import AlDmp, ForceRbf, GeoDmp
from .resampling import LengthSamples
from .rollout import rollout_skill
from .skill import SkillConfig, SkillRollout, check_demonstration
from .smoothing import smooth_for_speed
from .timing import PhaseIntegrator, check_rates

__all__ = ["TimeDmpSkill", "uniform_in_time"]


def uniform_in_time(demo: Demonstration, n_samples: int) -> LengthSamples:
    """``demo`` at ``n_samples`` equal steps of time; ``sigma`` is normalized time ``(t - t0) / duration``.

    Position and force are interpolated linearly, orientation by slerp.  The lengths are those of the samples as
    recorded (pauses add nothing to them); ``length_scale`` is the default 0.1 m/rad of the pose-path length.
    """
    t = demo.t
    u = np.linspace(0.0, 1.0, int(n_samples))
    tt = t[0] + u * (t[-1] - t[0])
    k = np.clip(np.searchsorted(t, tt, side="right") - 1, 0, len(t) - 2)
    a = np.clip((tt - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0)
    p = demo.position[k] + a[:, None] * (demo.position[k + 1] - demo.position[k])
    q = quat.slerp(demo.quaternion[k], demo.quaternion[k + 1], a)
    f = demo.force[k] + a * (demo.force[k + 1] - demo.force[k])
    length_scale = 0.1
    s = pose_path_length(demo.position, demo.quaternion, length_scale)
    arc = float(np.linalg.norm(np.diff(demo.position, axis=0), axis=1).sum())
    geo = float(quat.distance(demo.quaternion[1:], demo.quaternion[:-1]).sum())
    return LengthSamples(sigma=u, position=p, quaternion=quat.make_continuous(q), force=f, t=tt - t[0],
                         length=float(s[-1]), arc_length=arc, geodesic_length=geo, length_scale=length_scale,
                         duration=demo.duration)


class TimeDmpSkill:
    """Position, orientation and force primitives on one time phase, learned from one demonstration.

    Takes the :class:`~geodmp_drake.skill.SkillConfig` fields of :class:`GrindingSkill`; ``n_samples`` is the
    number of equal time steps the demonstration is learned and integrated on.
    """

    def __init__(self, n_basis: int = 30, **config):
        self.config = SkillConfig(n_basis=n_basis, **config)
        gains = self.config.gains
        self.position = AlDmp(n_basis, gains)
        self.orientation = GeoDmp(n_basis, gains)
        self.force = ForceRbf(n_basis)
        self.samples: LengthSamples | None = None
        self._default_rollout: SkillRollout | None = None

    @property
    def fitted(self) -> bool:
        return self.samples is not None

    def fit(self, demo: Demonstration) -> "TimeDmpSkill":
        check_demonstration(demo, "demo", self.config.n_basis)
        s = uniform_in_time(self.smoothed(demo), self.config.n_samples)
        if s.arc_length <= 0.0:
            raise ValueError("position: expected a path that moves, got a path of zero arc length")
        self.position.fit(s.sigma, s.position)
        self.orientation.fit(s.sigma, s.quaternion)
        self.force.fit(s.sigma, s.force)
        self.samples = s
        self._default_rollout = None
        return self

    def smoothed(self, demo: Demonstration) -> Demonstration:
        """``demo`` low-passed as :meth:`fit` does (the same as :meth:`GrindingSkill.smoothed`)."""
        return smooth_for_speed(demo, self.config.smoothing, self.config.smoothing_length)[0]

    def _require_fit(self):
        if not self.fitted:
            raise ValueError("TimeDmpSkill: expected a fitted skill, got one without fit()")

    def rollout(self, start=None, goal=None) -> SkillRollout:
        """Integrate the primitives once on the normalized-time grid; ``start``/``goal`` = (position, quaternion)."""
        return rollout_skill(self, start, goal)

    def duration(self, feed_rate: float | None) -> float:
        """Run time [s]: ``arc length / feed_rate``, or the demonstration's duration for ``feed_rate=None``."""
        self._require_fit()
        if feed_rate is None:
            return self.samples.duration
        check_rates(feed_rate, 1.0)
        return self.samples.arc_length / feed_rate

    def phase_times(self, rollout: SkillRollout, feed_rate: float, max_angular_rate: float = 1.0,
                    max_acceleration: float = 0.1) -> np.ndarray:
        """Times at which a run at ``feed_rate`` reaches each grid point of ``rollout`` (uniform: time scales
        uniformly; the caps of :class:`GrindingSkill` do not apply to a time-based run and are only checked)."""
        check_rates(feed_rate, max_angular_rate, max_acceleration)
        return rollout.sigma * self.duration(feed_rate)

    def phase_integrator(self, rollout: SkillRollout, feed_rate: float, max_angular_rate: float,
                         max_acceleration: float, stop_distance: float) -> PhaseIntegrator:
        """The online phase: normalized time advancing at ``1 / duration`` (reached within 1 ms), with the same
        phase stopping as :class:`GrindingSkill` unless ``stop_distance = inf``."""
        check_rates(feed_rate, max_angular_rate, max_acceleration)
        rate = 1.0 / self.duration(feed_rate)
        return PhaseIntegrator(rollout.sigma, np.full(len(rollout.sigma), rate), rate / 1e-3, stop_distance)

    def save(self, path) -> None:
        """Save the fitted skill to an ``.npz`` file (as :meth:`GrindingSkill.save`)."""
        from .skill_io import save_skill

        save_skill(self, path)

    @classmethod
    def load(cls, path) -> "TimeDmpSkill":
        """A skill saved by :meth:`save` (ValueError naming the file if it is not one, or holds a GrindingSkill)."""
        from .skill_io import load_skill

        return load_skill(cls, path)

    def demo_phase_times(self) -> np.ndarray:
        self._require_fit()
        return self.samples.t.copy()

    def execute(self, feed_rate: float = 0.02, dt: float = 1e-3, start=None, goal=None, *,
                demo_timing: bool = False, **_caps) -> Demonstration:
        """Generate the skill in time, sampled every ``dt`` seconds, scaled uniformly to ``arc length /
        feed_rate`` (or to the demonstration's duration with ``demo_timing=True``).

        ``max_angular_rate`` / ``max_acceleration`` are accepted for call compatibility with
        :meth:`GrindingSkill.execute` and ignored: a uniformly scaled time-based run has no such caps.
        """
        self._require_fit()
        if not np.isfinite(dt) or dt <= 0.0:
            raise ValueError(f"dt: expected a finite step > 0 s, got {dt}")
        unknown = set(_caps) - {"max_angular_rate", "max_acceleration"}
        if unknown:
            raise ValueError(f"execute: unexpected keyword arguments {sorted(unknown)}")
        ro = self.rollout(start, goal)
        total = self.duration(None if demo_timing else feed_rate)
        t = np.arange(max(int(np.ceil(total / dt - 1e-9)) + 1, 2)) * dt
        s = ro.sample(t / total)
        return Demonstration(t, s["position"], s["quaternion"], s["force"])
