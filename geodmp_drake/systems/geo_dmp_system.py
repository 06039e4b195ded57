"""GeoDmpSystem: the Geo-DMP as a dynamical system in the diagram (:class:`geodmp_drake.primitives.online.OnlineGeoDmp`)."""
from __future__ import annotations

import math

import numpy as np

from .. import quaternion as quat
from ..primitives.online import OnlineGeoDmp
from ..skill import GrindingSkill
from ..task_frame import UNIT_TOLERANCE, TaskFrame
from .online_primitive import OnlinePrimitiveSystem, check_at_least, checked_skill, skill_phase_map

__all__ = ["GeoDmpSystem"]


class GeoDmpSystem(OnlinePrimitiveSystem):
    """Desired TCP orientation from the Geo-DMP, integrated online in the shared phase.

    Input ports: ``phase`` (3); ``goal`` (4, optional): a new end orientation (w, x, y, z) in the skill's frame
    (refused if not finite, not of unit norm or turned more than ``max_goal_turn`` [rad] from the goal in force);
    ``task_frame`` (7, optional, only with a ``task_frame`` given).  Output ports: ``quaternion`` (4) (w, x, y, z),
    ``angular_velocity`` (3) [rad/s] and ``angular_acceleration`` (3) [rad/s^2], in the world:
    ``omega = eta sigma_dot``, ``alpha = eta' sigma_dot^2 + eta sigma_ddot`` (plus the frame blend's rotation).
    """

    def __init__(self, skill: GrindingSkill, *, period: float = 4e-3, task_frame: TaskFrame | None = None,
                 max_goal_turn: float = 0.1, offset: float | None = None):
        checked_skill(skill)
        self._max_turn = check_at_least(max_goal_turn, "max_goal_turn", 0.0, "a finite angle >= 0 rad")
        self.core = OnlineGeoDmp(skill.orientation, skill.samples.sigma, skill.config.converge)
        super().__init__(self.core.initial_state(), 4, period, task_frame,
                         [("quaternion", 4), ("angular_velocity", 3), ("angular_acceleration", 3)], offset,
                         skill_phase_map(skill))

    def _advance(self, x, sigma):
        return self.core.advance_unchecked(x, sigma)

    def _goal_in_force(self, x):
        return self.core.goal(x)

    def _same_goal(self, goal, current):
        n = float(np.linalg.norm(goal))
        return bool(np.isfinite(n) and n > 0.0 and np.array_equal(goal / n, current))

    def _check_goal(self, goal, current):
        if goal.shape != (4,) or not np.all(np.isfinite(goal)):
            return f"goal: expected 4 finite numbers (w, x, y, z), got {goal.tolist()}"
        n = float(np.linalg.norm(goal))
        if abs(n - 1.0) > UNIT_TOLERANCE:
            return f"goal: expected a unit quaternion, got one of norm {n:.9g} ({goal.tolist()})"
        turn = float(quat.distance(goal, current))
        if turn > self._max_turn:
            return (f"goal: a turn of {math.degrees(turn):.3f} deg from the goal in force, more than the allowed "
                    f"{math.degrees(self._max_turn):.3f} deg (goal {goal.tolist()})")
        return None

    def _set_goal(self, x, goal, sigma, t):
        return self.core.set_goal(x, goal / np.linalg.norm(goal), sigma)

    def _compute(self, x, f, ph, t):
        sigma, rate, acc = float(ph[0]), float(ph[1]), float(ph[2])
        q, eta, deta = self.core.sample_lists(x, sigma)
        r2 = rate * rate
        w = [e * rate for e in eta]
        dw = [deta[i] * r2 + eta[i] * acc for i in range(3)]
        corr = self._frame_correction(f, t)
        if corr is not None and not corr.identity:
            q, w, dw = corr.orientation(np.array(q), np.array(w), np.array(dw))
        return q, w, dw
