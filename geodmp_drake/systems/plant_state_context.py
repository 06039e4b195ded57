"""One private context per plant for the systems that evaluate the plant at its current state.

The impedance controller, the TCP pose sensor and the force sensor's tool axis each evaluate the simulation plant's
kinematics at the same state in a control step.  Sharing one private context, set only when the state differs bit
for bit from the one it holds, lets the second and third of them reuse the plant's cached position kinematics
instead of invalidating and recomputing them: the same values, computed once.
"""
from __future__ import annotations

import weakref

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

__all__ = ["PlantStateContext", "shared_state_context"]

_SHARED: "weakref.WeakKeyDictionary[MultibodyPlant, PlantStateContext]" = weakref.WeakKeyDictionary()


class PlantStateContext:
    """A private context of ``plant`` whose positions and velocities are set by :meth:`at`."""

    def __init__(self, plant: MultibodyPlant):
        if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
            raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
        self._plant, self._ctx, self._held = plant, plant.CreateDefaultContext(), b""

    def at(self, x):
        """The context with the plant's positions and velocities ``x`` (its full state, q then v); set, and its
        caches invalidated, only when ``x`` differs from what it holds."""
        key = np.asarray(x, dtype=float).tobytes()
        if key != self._held:
            self._plant.SetPositionsAndVelocities(self._ctx, x)
            self._held = key
        return self._ctx


def shared_state_context(plant: MultibodyPlant) -> PlantStateContext:
    """The :class:`PlantStateContext` of ``plant`` shared by every caller (created on first use; it lives as long
    as the plant)."""
    shared = _SHARED.get(plant)
    if shared is None:
        shared = _SHARED[plant] = PlantStateContext(plant)
    return shared
