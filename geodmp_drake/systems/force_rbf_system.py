"""ForceRbfSystem: the force RBF on the shared phase, with a force scale a new goal can change
(:class:`geodmp_drake.primitives.online.OnlineForce`)."""
from __future__ import annotations

import numpy as np

from ..primitives.online import OnlineForce
from ..skill import GrindingSkill
from .online_primitive import OnlinePrimitiveSystem, check_at_least, checked_skill, skill_phase_map

__all__ = ["ForceRbfSystem"]


class ForceRbfSystem(OnlinePrimitiveSystem):
    """Desired normal force [N]: the force RBF at the phase times the force scale in force.

    Input ports: ``phase`` (3); ``goal`` (1, optional): a new force scale, blended in over ``blend_time`` [s]
    (refused if not finite, negative, or more than ``max_ratio`` times larger or smaller than the scale in force).
    Output: ``force`` (1).
    """

    def __init__(self, skill: GrindingSkill, scale: float = 1.0, *, period: float = 4e-3, blend_time: float = 0.5,
                 max_ratio: float = 2.0, offset: float | None = None):
        checked_skill(skill)
        check_at_least(scale, "scale", 0.0, "a finite force scale >= 0")
        self._max_ratio = check_at_least(max_ratio, "max_ratio", 1.0, "a finite ratio >= 1")
        self.core = OnlineForce(skill.force, skill.samples.sigma, blend_time)
        super().__init__(self.core.initial_state(scale), 1, period, None, [("force", 1)], offset,
                         skill_phase_map(skill))

    def _advance(self, x, sigma):
        return x

    def _goal_in_force(self, x):
        return x[1:2]

    def _check_goal(self, goal, current):
        g, c = float(goal[0]), float(current[0])
        if not np.isfinite(g) or g < 0.0:
            return f"goal: expected a finite force scale >= 0, got {g}"
        if g > self._max_ratio * c or g * self._max_ratio < c:
            return (f"goal: a force scale of {g} from {c}, a change by more than the allowed factor "
                    f"{self._max_ratio}")
        return None

    def _set_goal(self, x, goal, sigma, t):
        return self.core.set_scale(x, float(goal[0]), t)

    def _compute(self, x, f, ph, t):
        return ([self.core.force(x, float(ph[0]), t)],)
