"""AL-DMP, Geo-DMP and force-RBF systems: each reads the shared ``phase`` port and nothing else.

Every primitive is a function of the phase only, so each system evaluates the skill's rollout (integrated once on
a fine ``sigma`` grid when the skill was rolled out; see :class:`geodmp_drake.skill.SkillRollout`) at the phase it
reads, and turns derivatives along the path into time derivatives with the phase rate:

    v = p' sigma_dot,   a = p'' sigma_dot^2 + p' sigma_ddot      (likewise omega = eta sigma_dot for orientation)

No primitive keeps its own clock, which is what keeps position, orientation and force synchronized when the
phase slows or stops.  Outputs are direct feedthrough of ``phase``; the last evaluation is memoized by phase value.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..skill import SkillRollout

__all__ = ["AlDmpSystem", "GeoDmpSystem", "ForceRbfSystem"]


class _PhaseReader(LeafSystem):
    """Common part: the ``phase`` input (3) and a one-entry memo of the rollout sample at that phase."""

    def __init__(self, rollout: SkillRollout):
        super().__init__()
        if not isinstance(rollout, SkillRollout):
            raise ValueError(f"rollout: expected a SkillRollout, got {type(rollout).__name__}")
        self._rollout = rollout
        self._phase_port = self.DeclareVectorInputPort("phase", 3)
        self._memo_key = None
        self._memo = None

    def _sample(self, context):
        ph = self._phase_port.Eval(context)
        key = (float(ph[0]), float(ph[1]), float(ph[2]))
        if key != self._memo_key:
            self._memo = (key, self._rollout.at(key[0]))
            self._memo_key = key
        return self._memo

    def _output(self, name, size, calc):
        return self.DeclareVectorOutputPort(name, size, calc, {self._phase_port.ticket()})


class AlDmpSystem(_PhaseReader):
    """Desired TCP position from the AL-DMP.  Outputs: position (3) [m], velocity (3) [m/s], acceleration (3), and
    tangent (3): the unit path direction at the phase (defined while the phase stands still, too; zero where the
    tool only turns)."""

    def __init__(self, rollout: SkillRollout):
        super().__init__(rollout)
        self._output("position", 3, self._calc_p)
        self._output("velocity", 3, self._calc_v)
        self._output("acceleration", 3, self._calc_a)
        self._output("tangent", 3, self._calc_t)

    def _calc_t(self, context, out: BasicVector):
        d = self._sample(context)[1]["dposition"]
        n = float(np.sqrt(d @ d))
        out.SetFromVector(d / n if n > 1e-9 else np.zeros(3))

    def _calc_p(self, context, out: BasicVector):
        out.SetFromVector(self._sample(context)[1]["position"])

    def _calc_v(self, context, out: BasicVector):
        (_, rate, _), s = self._sample(context)
        out.SetFromVector(s["dposition"] * rate)

    def _calc_a(self, context, out: BasicVector):
        (_, rate, acc), s = self._sample(context)
        out.SetFromVector(s["ddposition"] * rate * rate + s["dposition"] * acc)


class GeoDmpSystem(_PhaseReader):
    """Desired TCP orientation from the Geo-DMP.  Outputs: quaternion (4) (w, x, y, z), angular_velocity (3)
    [rad/s] and angular_acceleration (3) [rad/s^2], both in the world frame."""

    def __init__(self, rollout: SkillRollout):
        super().__init__(rollout)
        self._output("quaternion", 4, self._calc_q)
        self._output("angular_velocity", 3, self._calc_w)
        self._output("angular_acceleration", 3, self._calc_dw)

    def _calc_q(self, context, out: BasicVector):
        out.SetFromVector(self._sample(context)[1]["quaternion"])

    def _calc_w(self, context, out: BasicVector):
        (_, rate, _), s = self._sample(context)
        out.SetFromVector(s["eta"] * rate)

    def _calc_dw(self, context, out: BasicVector):
        (_, rate, acc), s = self._sample(context)
        out.SetFromVector(s["deta"] * rate * rate + s["eta"] * acc)


class ForceRbfSystem(_PhaseReader):
    """Desired normal force [N] from the force RBF, times ``scale``.  Output: force (1)."""

    def __init__(self, rollout: SkillRollout, scale: float = 1.0):
        super().__init__(rollout)
        if not np.isfinite(scale) or scale < 0.0:
            raise ValueError(f"scale: expected a finite force scale >= 0, got {scale}")
        self._scale = float(scale)
        self._output("force", 1, self._calc_f)

    def _calc_f(self, context, out: BasicVector):
        out.SetAtIndex(0, self._scale * float(self._sample(context)[1]["force"]))
