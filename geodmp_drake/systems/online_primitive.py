"""The common part of the online primitive systems: the phase input, the optional ``goal`` and ``task_frame``
inputs, the discrete state of a core online primitive and its periodic update, and how bad input is refused."""
from __future__ import annotations

import logging

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..skill import GrindingSkill
from ..task_frame import TaskFrame
from ..time_skill import TimeDmpSkill

__all__ = ["OnlinePrimitiveSystem", "LOGGER", "checked_skill", "check_at_least", "skill_phase_map"]

LOGGER = logging.getLogger("geodmp_drake.online")


def checked_skill(skill):
    """``skill`` if it is a fitted GrindingSkill or TimeDmpSkill (the primitive systems' constructor check), else
    ValueError."""
    if not isinstance(skill, (GrindingSkill, TimeDmpSkill)) or not skill.fitted:
        raise ValueError(f"skill: expected a fitted GrindingSkill or TimeDmpSkill, got {skill!r}")
    return skill


def skill_phase_map(skill):
    """The skill's :class:`~geodmp_drake.phase_sync.PhaseMap` (None for a TimeDmpSkill or ``synchronize=False``)."""
    return skill.phase_map() if isinstance(skill, GrindingSkill) else None


def check_at_least(value, name: str, minimum: float, expected: str) -> float:
    """``float(value)`` if it is finite and >= ``minimum``, else ValueError "``name``: expected ``expected``, got
    ``value``"."""
    if not np.isfinite(value) or value < minimum:
        raise ValueError(f"{name}: expected {expected}, got {value}")
    return float(value)


class OnlinePrimitiveSystem(LeafSystem):
    """A LeafSystem over a core online primitive (:mod:`geodmp_drake.primitives.online`).

    Timing: the update runs every ``period`` seconds, ``offset`` after the phase's (which updates at whole
    periods), so it reads the phase value that holds until the next control instant; it advances the core state to
    it, takes in the optional inputs, and stores the outputs for that instant (time derivatives from the phase rate,
    the frame blend at that instant).  The outputs are state output ports: at every control instant they are the
    command at the phase the controller and the phase see then, as a direct function of the phase would be, and
    reading them costs no Python call.  ``offset``: 0 < offset < period (default: half a period).

    Inputs: ``phase`` (3), read through ``phase_map`` if one is given (the skill's
    :class:`~geodmp_drake.phase_sync.PhaseMap`, for the orientation and force systems); ``goal`` (optional): a value
    that differs from the goal in force is checked (:meth:`_check_goal`) and handed to the core; ``task_frame`` (7,
    optional): the measured workpiece pose, a new one starts a blend
    (:class:`geodmp_drake.task_frame.TaskFrame`).  Bad input is refused: the previous value is kept, and the reason is
    logged (logger ``geodmp_drake.online``, once per distinct message) and kept in :attr:`refusals` as ``(time,
    message)``; no output ever sees a refused value.
    """

    def __init__(self, state0: np.ndarray, goal_size: int, period: float, task_frame: TaskFrame | None,
                 outputs: list[tuple[str, int]], offset: float | None = None, phase_map=None):
        super().__init__()
        # the skill's PhaseMap (geodmp_drake.phase_sync): the phase input is mapped before anything reads it
        self._phase_map = phase_map
        if not np.isfinite(period) or period <= 0.0:
            raise ValueError(f"period: expected a finite value > 0 s, got {period}")
        offset = 0.5 * period if offset is None else float(offset)
        if not 0.0 < offset < period:
            raise ValueError(f"offset: expected a time in (0, period = {period}) s, got {offset}")
        if task_frame is not None and not isinstance(task_frame, TaskFrame):
            raise ValueError(f"task_frame: expected a TaskFrame or None, got {task_frame!r}")
        self._period, self._offset = float(period), offset
        self._phase = self.DeclareVectorInputPort("phase", 3)
        self._goal = self.DeclareVectorInputPort("goal", goal_size)
        self._frame = task_frame
        self._frame_port = self.DeclareVectorInputPort("task_frame", 7) if task_frame is not None else None
        state0 = np.asarray(state0, dtype=float)
        self._x = self.DeclareDiscreteState(state0)
        f0 = task_frame.initial_state() if task_frame is not None else None
        self._f = self.DeclareDiscreteState(f0) if task_frame is not None else None
        values = self._compute(state0, f0, np.zeros(3), 0.0)
        self._out = []
        for (name, size), value in zip(outputs, values):
            if len(value) != size:
                raise ValueError(f"{name}: expected an output of size {size}, got {len(value)}")
            index = self.DeclareDiscreteState(np.asarray(value, dtype=float))
            self.DeclareStateOutputPort(name, index)
            self._out.append(index)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, offset, self._update)
        self.refusals: list[tuple[float, str]] = []
        self._last_refusal = None

    # -- to be provided by the subclasses ------------------------------------------------------------------
    def _advance(self, x: np.ndarray, sigma: float) -> np.ndarray:
        raise NotImplementedError

    def _goal_in_force(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _same_goal(self, goal: np.ndarray, current: np.ndarray) -> bool:
        return bool(np.array_equal(goal, current))

    def _check_goal(self, goal: np.ndarray, current: np.ndarray) -> str | None:
        """The reason a goal is refused, or None."""
        raise NotImplementedError

    def _set_goal(self, x: np.ndarray, goal: np.ndarray, sigma: float, t: float) -> np.ndarray:
        """The state with the new goal (raises ValueError with the reason it cannot be taken)."""
        raise NotImplementedError

    def _compute(self, x: np.ndarray, f: np.ndarray | None, phase: np.ndarray, t: float) -> tuple:
        """The output values at ``phase`` and time ``t`` from the core state ``x`` and the frame state ``f``."""
        raise NotImplementedError

    # -- shared ----------------------------------------------------------------------------------------------
    @property
    def offset(self) -> float:
        """Time [s] after each whole period at which the update runs."""
        return self._offset

    def _refuse(self, t: float, message: str) -> None:
        if message != self._last_refusal:
            LOGGER.warning("t = %.3f s: %s refused: %s; the previous value is kept", t, self.get_name(), message)
            self.refusals.append((t, message))
            self._last_refusal = message

    def _frame_correction(self, f, t: float):
        if self._frame is None or not any(f.tolist()):  # no workpiece measured yet: the model's frame
            return None
        return self._frame.at(f, t)

    def _update(self, context, discrete_state) -> None:
        t = context.get_time()
        ph = self._phase.Eval(context)
        if self._phase_map is not None:
            ph = self._phase_map.phase(ph)
        sigma = float(ph[0])
        x0 = context.get_discrete_state(self._x).get_value()
        x = self._advance(x0, sigma)
        if self._goal.HasValue(context):
            goal = np.array(self._goal.Eval(context), dtype=float)
            current = self._goal_in_force(x)
            if not self._same_goal(goal, current):
                reason = self._check_goal(goal, current)
                if reason is None:
                    try:
                        x = self._set_goal(x, goal, sigma, t)
                    except ValueError as exc:
                        reason = str(exc)
                if reason is not None:
                    self._refuse(t, reason)
        if x is not x0:  # the update starts from the current state: an unchanged one need not be written
            discrete_state.set_value(self._x, x)
        f = None
        if self._f is not None:
            f = context.get_discrete_state(self._f).get_value()
            if self._frame_port.HasValue(context):
                f, reason = self._frame.accept(f, t, self._frame_port.Eval(context))
                if reason is not None:
                    self._refuse(t, reason)
                discrete_state.set_value(self._f, f)
        # the outputs hold from the next control instant on
        t_out = t - self._offset + self._period
        for index, value in zip(self._out, self._compute(x, f, ph, t_out)):
            discrete_state.set_value(index, np.asarray(value, dtype=float))  # an array converts faster than a list
