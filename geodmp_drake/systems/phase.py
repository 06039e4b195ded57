"""GeodesicPhase: the one phase every primitive of the diagram reads."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..skill import SkillRollout
from ..timing import PhaseIntegrator

__all__ = ["GeodesicPhase"]


class GeodesicPhase(LeafSystem):
    """Advances the shared progress ``sigma`` at the scenario's feed rate, with phase stopping.

    A thin adapter over :class:`geodmp_drake.timing.PhaseIntegrator`, updated every ``period`` seconds
    (zero-order hold).  ``sigma`` stays at 0 until ``start_time`` (the approach), then follows the integrator.

    Input ports
        tcp_pose (7): measured TCP position and orientation (x, y, z, qw, qx, qy, qz); its error against the
        rollout at the current ``sigma`` (tool-axis component excluded) slows the phase.
    Output ports
        phase (3): ``[sigma, sigma_dot, sigma_ddot]``.
        tracking_error (1): the pose error [m] the phase reacted to at the last update.
    """

    def __init__(self, rollout: SkillRollout, integrator: PhaseIntegrator, length_scale: float,
                 period: float = 1e-3, start_time: float = 0.0):
        super().__init__()
        if not np.isfinite(period) or period <= 0.0:
            raise ValueError(f"period: expected a finite value > 0 s, got {period}")
        if not np.isfinite(start_time) or start_time < 0.0:
            raise ValueError(f"start_time: expected a finite value >= 0 s, got {start_time}")
        self._rollout = rollout
        self._integrator = integrator
        self._length_scale = float(length_scale)
        self._period = float(period)
        self._start_time = float(start_time)
        self.DeclareVectorInputPort("tcp_pose", 7)
        # State: sigma, sigma_dot, sigma_ddot, tracking error.
        state = self.DeclareDiscreteState(4)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self.DeclareVectorOutputPort("phase", 3, self._calc_phase, {self.xd_ticket()})
        self.DeclareVectorOutputPort("tracking_error", 1, self._calc_error, {self.xd_ticket()})
        self._state_index = state

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state_index).get_value()
        sigma, rate = float(x[0]), float(x[1])
        if context.get_time() < self._start_time - 0.5 * self._period:
            return
        pose = self.get_input_port(0).Eval(context)
        err = self._rollout.tracking_error(sigma, pose[:3], pose[3:], self._length_scale)
        s, r, a = self._integrator.step(sigma, rate, err, self._period)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector([s, r, a, err])

    def _calc_phase(self, context, output: BasicVector):
        output.SetFromVector(context.get_discrete_state(self._state_index).get_value()[:3])

    def _calc_error(self, context, output: BasicVector):
        output.SetAtIndex(0, context.get_discrete_state(self._state_index).get_value()[3])
