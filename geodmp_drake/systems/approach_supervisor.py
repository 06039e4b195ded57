"""ApproachSupervisor: the skill's reference shaped by the approach (:class:`geodmp_drake.approach.ApproachProfile`)."""
from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from ..approach import ApproachProfile
from ..quaternion import to_matrix

__all__ = ["ApproachSupervisor"]


class ApproachSupervisor(LeafSystem):
    """Shapes the reference at the start of grinding: back-off, move in along the tool axis, ramp the force up
    (see :mod:`geodmp_drake.approach`; the constructor takes :class:`~geodmp_drake.approach.ApproachProfile`'s
    arguments).

    Input ports: ``reference_pose`` (7), ``reference_velocity`` (6), ``reference_acceleration`` (6),
    ``reference_force`` (1).  Output ports: ``desired_pose`` (7), ``desired_velocity`` (6),
    ``desired_acceleration`` (6), ``desired_force`` (1) for the controller, and ``grinding`` (1): 1 once the
    reference passes through unchanged (start the skill's phase then).
    """

    def __init__(self, standoff: float = 0.02, hold_time: float = 0.5, approach_time: float = 1.0,
                 ramp_time: float = 0.5, start_time: float = 0.0, preload_depth: float = 3e-4):
        super().__init__()
        self._profile = ApproachProfile(standoff, hold_time, approach_time, ramp_time, start_time, preload_depth)
        self._t_end = self._profile.grinding_start_time
        self._in = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("reference_pose", 7), ("reference_velocity", 6), ("reference_acceleration", 6), ("reference_force", 1))}
        # Each output depends on time and on the inputs it reads, nothing else: a plant step does not invalidate
        # them (Drake's default, every source, would notify them and their readers on every state change).
        t, pose = self.time_ticket(), self._in["reference_pose"].ticket()
        for name, size, calc, port in (("desired_pose", 7, self._calc_pose, "reference_pose"),
                                       ("desired_velocity", 6, self._calc_velocity, "reference_velocity"),
                                       ("desired_acceleration", 6, self._calc_acceleration, "reference_acceleration"),
                                       ("desired_force", 1, self._calc_force, "reference_force")):
            self.DeclareVectorOutputPort(name, size, calc, {t, pose, self._in[port].ticket()})
        self.DeclareVectorOutputPort("grinding", 1, self._calc_grinding, {t})

    @property
    def profile(self) -> ApproachProfile:
        """The approach's time profile."""
        return self._profile

    @property
    def grinding_start_time(self) -> float:
        """Time [s] from which the reference passes through unchanged (``grinding`` = 1)."""
        return self._profile.grinding_start_time

    def _shifted(self, context, output: BasicVector, port: str, order: int, rows: slice) -> None:
        """``port``'s value with the back-off's ``order``-th time derivative along -z of the reference orientation
        subtracted from ``rows``; passed through unchanged once the back-off is over (no axis computed)."""
        value = self._in[port].Eval(context)
        t = context.get_time()
        if t >= self._t_end:  # the back-off is over (the hot path: every control step while grinding)
            output.SetFromVector(value)
            return
        offset = self._profile.backoff(t)[order]
        if offset == 0.0:
            output.SetFromVector(value)
            return
        value = value.copy()
        value[rows] -= offset * to_matrix(self._in["reference_pose"].Eval(context)[3:])[:, 2]
        output.SetFromVector(value)

    def _calc_pose(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_pose", 0, slice(0, 3))

    def _calc_velocity(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_velocity", 1, slice(3, 6))

    def _calc_acceleration(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_acceleration", 2, slice(3, 6))

    def _calc_force(self, context, output: BasicVector) -> None:
        t = context.get_time()
        output.SetAtIndex(0, self._profile.force_scale(t) * float(self._in["reference_force"].Eval(context)[0]))

    def _calc_grinding(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, 1.0 if context.get_time() >= self._profile.grinding_start_time else 0.0)
