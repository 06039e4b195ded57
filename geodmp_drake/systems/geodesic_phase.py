"""GeodesicPhase: the one phase every primitive of the diagram reads."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..skill import SkillRollout
from ..timing import PhaseIntegrator, pose_tracking_error, tool_axis_offset

__all__ = ["GeodesicPhase"]


class GeodesicPhase(LeafSystem):
    """Advances the shared progress ``sigma`` at the scenario's feed rate, with phase stopping.

    A thin adapter over :class:`geodmp_drake.timing.PhaseIntegrator`, updated every ``period`` seconds
    (zero-order hold).  ``sigma`` stays at 0 until ``start_time`` (the approach), then follows the integrator.

    Input ports
        tcp_pose (7): measured TCP position and orientation (x, y, z, qw, qx, qy, qz); its error against the
        command at the current ``sigma`` (tool-axis component excluded) slows the phase.
        reference_pose (7), reference_tangent (3), optional: the command (the primitives' position and quaternion,
        and the AL-DMP's unit tangent); unconnected, the command is taken to be ``rollout`` at ``sigma``.
        rate_scale (1, optional: unconnected = 1): multiplies the admissible phase rate (a live feed override;
        0 pauses the phase).
    Output ports
        phase (3): ``[sigma, sigma_dot, sigma_ddot]``.
        tracking_error (1): the measured pose error [m] at the last update.
    The tool's offset along its own axis from the command (force control sets it) scales the phase rate by
    :meth:`geodmp_drake.rollout.SkillRollout.offset_speed_ratio`, so that the tool, not the command, moves at the feed.
        accepted_lag (2): the lag [m] the phase has accepted as permanent (it reacts to ``tracking_error`` less
        this) and the time [s] it has been slowed without a break (see
        :meth:`geodmp_drake.timing.PhaseIntegrator.accept_lag`).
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
        self._tcp = self.DeclareVectorInputPort("tcp_pose", 7)
        self._ref_pose = self.DeclareVectorInputPort("reference_pose", 7)
        self._ref_tangent = self.DeclareVectorInputPort("reference_tangent", 3)
        self._rate_scale = self.DeclareVectorInputPort("rate_scale", 1)
        # State: [sigma, sigma_dot, sigma_ddot] and the tracking error; both outputs are the state itself
        # (state output ports: evaluated without calling back into Python).
        self._phase_index = self.DeclareDiscreteState(3)
        self._error_index = self.DeclareDiscreteState(1)
        self._lag_index = self.DeclareDiscreteState(2)  # [accepted lag, time the phase has been slowed]
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self.DeclareStateOutputPort("phase", self._phase_index)
        self.DeclareStateOutputPort("tracking_error", self._error_index)
        self.DeclareStateOutputPort("accepted_lag", self._lag_index)

    def _update(self, context, discrete_state):
        if context.get_time() < self._start_time - 0.5 * self._period:
            return
        x = context.get_discrete_state(self._phase_index).get_value()
        sigma, rate = float(x[0]), float(x[1])
        pose = self._tcp.Eval(context)
        if self._ref_pose.HasValue(context) and self._ref_tangent.HasValue(context):
            ref = self._ref_pose.Eval(context)
            err = pose_tracking_error(ref[:3], self._ref_tangent.Eval(context), ref[3:], pose[:3], pose[3:],
                                      self._length_scale)
        else:
            ref = self._rollout.at(sigma)
            ref = np.r_[ref["position"], ref["quaternion"]]
            err = self._rollout.tracking_error(sigma, pose[:3], pose[3:], self._length_scale)
        ratio = self._rollout.offset_speed_ratio(sigma, tool_axis_offset(ref, pose))
        lag, slowed_for = context.get_discrete_state(self._lag_index).get_value().tolist()
        scale = float(self._rate_scale.Eval(context)[0]) if self._rate_scale.HasValue(context) else 1.0
        s, r, a = self._integrator.step(sigma, rate, err, self._period, lag, rate_scale=scale, speed_ratio=ratio)
        lag, slowed_for = self._integrator.accept_lag(lag, slowed_for, err, self._period)
        discrete_state.set_value(self._phase_index, np.array([s, r, a]))
        discrete_state.set_value(self._error_index, np.array([err]))
        discrete_state.set_value(self._lag_index, np.array([lag, slowed_for]))
