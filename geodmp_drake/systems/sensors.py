"""Small adapters between the plant and the skill systems: measured TCP pose, posture reference, a push."""
from __future__ import annotations

import bisect

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem

from .plant_state_context import shared_state_context

__all__ = ["TcpPoseSensor", "PostureReference", "ToolPush"]


class TcpPoseSensor(LeafSystem):
    """Measured TCP pose from the plant's state, computed in the plant's shared private context
    (:mod:`geodmp_drake.systems.plant_state_context`).  Input ``plant_state`` (the
    plant's full state, from ``plant.get_state_output_port()``); output ``tcp_pose`` (7): position [m], quaternion
    (w, x, y, z)."""

    def __init__(self, plant: MultibodyPlant, tcp_frame):
        super().__init__()
        if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
            raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
        self._frame, self._state_ctx = tcp_frame, shared_state_context(plant)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("tcp_pose", 7, self._calc, {self._state.ticket()})

    def _calc(self, context, out: BasicVector):
        X = self._frame.CalcPoseInWorld(self._state_ctx.at(self._state.Eval(context)))
        q = X.rotation().ToQuaternion()
        p = X.translation().tolist()
        out.SetFromVector(np.array([p[0], p[1], p[2], q.w(), q.x(), q.y(), q.z()]))  # an array converts faster


class PostureReference(LeafSystem):
    """Null-space posture along the path: the joint path that inverse kinematics found for the skill's rollout,
    interpolated at the shared phase.  Input ``phase`` (3); output ``nominal_posture`` (7)."""

    def __init__(self, sigma: np.ndarray, q_path: np.ndarray):
        super().__init__()
        sigma = np.asarray(sigma, dtype=float)
        q_path = np.asarray(q_path, dtype=float)
        if sigma.ndim != 1 or len(sigma) < 2 or np.any(np.diff(sigma) <= 0.0):
            raise ValueError(f"sigma: expected >= 2 strictly increasing phase values, got shape {sigma.shape}")
        if q_path.shape[0] != len(sigma) or q_path.ndim != 2 or not np.all(np.isfinite(q_path)):
            raise ValueError(f"q_path: expected finite values of shape ({len(sigma)}, nq), got {q_path.shape}")
        self._sigma, self._q = sigma, q_path
        self._sigma_list, self._dq = sigma.tolist(), np.diff(q_path, axis=0)  # the hot path's lookups
        self._phase = self.DeclareVectorInputPort("phase", 3)
        self.DeclareVectorOutputPort("nominal_posture", q_path.shape[1], self._calc, {self._phase.ticket()})

    def _calc(self, context, out: BasicVector):
        s = float(self._phase.Eval(context)[0])
        sig = self._sigma_list
        k = min(max(bisect.bisect_left(sig, s) - 1, 0), len(sig) - 2)
        a = min(max((s - sig[k]) / (sig[k + 1] - sig[k]), 0.0), 1.0)
        out.SetFromVector(self._q[k] + a * self._dq[k])


class ToolPush(LeafSystem):
    """A constant world-frame force [N] on the tool body during ``[start, start + duration)`` (a fault test).
    Output ``spatial_forces`` for ``plant.get_applied_spatial_force_input_port()``."""

    def __init__(self, plant: MultibodyPlant, tcp_frame, start: float, duration: float, force):
        super().__init__()
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise ValueError(f"force: expected 3 finite numbers [N], got {force}")
        if not (np.isfinite(start) and np.isfinite(duration) and duration >= 0.0):
            raise ValueError(f"start/duration: expected finite times with duration >= 0, got {start}, {duration}")
        self._window = (float(start), float(start) + float(duration))
        f = ExternallyAppliedSpatialForce()
        f.body_index = tcp_frame.body().index()
        f.p_BoBq_B = tcp_frame.GetFixedPoseInBodyFrame().translation()
        f.F_Bq_W = SpatialForce(np.zeros(3), force)
        self._push = [f]
        self.DeclareAbstractOutputPort("spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                       self._calc, {self.time_ticket()})

    def _calc(self, context, out):
        t = context.get_time()
        out.set_value(self._push if self._window[0] <= t < self._window[1] else [])
