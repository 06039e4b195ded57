"""ApproachSupervisor: the skill's reference shaped by the approach (:class:`geodmp_drake.approach.ApproachProfile`)."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..approach import ApproachProfile
from ..quaternion import to_matrix

__all__ = ["ApproachSupervisor", "DESIRED_SIZES"]

DESIRED_SIZES = (7, 6, 6, 1)  # the ``desired`` output's parts: pose, velocity, acceleration, force


class ApproachSupervisor(LeafSystem):
    """Shapes the reference at the start of grinding: back-off, move in along the tool axis, ramp the force up
    (see :mod:`geodmp_drake.approach`; the constructor takes :class:`~geodmp_drake.approach.ApproachProfile`'s
    arguments).

    Input ports: ``reference_pose`` (7), ``reference_velocity`` (6), ``reference_acceleration`` (6),
    ``reference_force`` (1).  Output ports: ``desired_pose`` (7), ``desired_velocity`` (6),
    ``desired_acceleration`` (6), ``desired_force`` (1) for the controller; ``desired`` (20): the four stacked in
    that order (:data:`DESIRED_SIZES`), computed in one call -- the four named ports are slices of it, and a C++
    ``Demultiplexer(DESIRED_SIZES)`` on it gives them without a Python call each; ``grinding`` (1): 1 once the
    reference passes through unchanged (start the skill's phase then).
    """

    def __init__(self, standoff: float = 0.02, hold_time: float = 0.5, approach_time: float = 1.0,
                 ramp_time: float = 0.5, start_time: float = 0.0, preload_depth: float = 3e-4):
        super().__init__()
        self._profile = ApproachProfile(standoff, hold_time, approach_time, ramp_time, start_time, preload_depth)
        self._t_end = self._profile.grinding_start_time
        self._in = [self.DeclareVectorInputPort(name, size) for name, size in (
            ("reference_pose", 7), ("reference_velocity", 6), ("reference_acceleration", 6), ("reference_force", 1))]
        # The output depends on time and the inputs, nothing else: a plant step does not invalidate it (Drake's
        # default, every source, would notify it and its readers on every state change).
        self._all = self.DeclareVectorOutputPort(
            "desired", sum(DESIRED_SIZES), self._calc_all, {self.time_ticket(), *(p.ticket() for p in self._in)})
        start = 0
        for name, size in zip(("desired_pose", "desired_velocity", "desired_acceleration", "desired_force"),
                              DESIRED_SIZES):
            self.DeclareVectorOutputPort(name, size, self._slice(slice(start, start + size)),
                                         {self._all.cache_entry().ticket()})
            start += size
        self.DeclareVectorOutputPort("grinding", 1, self._calc_grinding, {self.time_ticket()})

    @property
    def profile(self) -> ApproachProfile:
        """The approach's time profile."""
        return self._profile

    @property
    def grinding_start_time(self) -> float:
        """Time [s] from which the reference passes through unchanged (``grinding`` = 1)."""
        return self._profile.grinding_start_time

    def _calc_all(self, context, output: BasicVector) -> None:
        """The reference with the back-off (and its first two time derivatives) along -z of the reference
        orientation subtracted from the position rows, and the force scaled by the ramp; passed through unchanged
        once the back-off is over (the hot path: every control step while grinding)."""
        pose, velocity, acceleration, force = (port.Eval(context) for port in self._in)
        value = np.concatenate((pose, velocity, acceleration, force))
        t = context.get_time()
        if t < self._t_end:
            backoff = self._profile.backoff(t)
            if any(backoff):
                axis = to_matrix(pose[3:])[:, 2]
                for order, start in enumerate((0, 10, 16)):
                    if backoff[order] != 0.0:
                        value[start:start + 3] -= backoff[order] * axis
            value[19] *= self._profile.force_scale(t)
        output.SetFromVector(value)

    def _slice(self, rows: slice):
        def calc(context, output: BasicVector) -> None:
            output.SetFromVector(self._all.Eval(context)[rows])
        return calc

    def _calc_grinding(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, 1.0 if context.get_time() >= self._profile.grinding_start_time else 0.0)
