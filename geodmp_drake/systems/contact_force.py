"""A simulated tool force sensor computed from the plant's contact results.

:class:`ToolContactForce` sums every contact that involves the tool body (hydroelastic contacts, and point-pair
contacts where the plant fell back to point contact) and reports the force **the tool exerts on the environment**:

* ``normal_force`` (1): that force along the TCP z axis (the tool axis, into the work), N; positive when pressing.
* ``contact_force_W`` (3): the full force in the world frame, N.
* ``in_contact`` (1): 1.0 if the tool touches anything, else 0.0.

Inputs: ``contact_results`` (abstract ContactResults, from ``plant.get_contact_results_output_port()``) and
``plant_state`` (the plant's full state, from ``plant.get_state_output_port()``), from which the TCP axis is
computed in the plant's shared private context (cheaper than converting the plant's body-pose list to Python;
:mod:`geodmp_drake.systems.plant_state_context`).

With the project's plant config (``use_sampled_output_ports=False``) the contact results at time t are the contact
solve at the state of time t, i.e. the forces of the step from t to t + h; the plant's step reuses that solve.
"""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.systems.framework import LeafSystem

from .plant_state_context import shared_state_context

__all__ = ["ToolContactForce", "tool_force_from_contact_results"]


def tool_force_from_contact_results(results: ContactResults, tool_geometries: frozenset, tool_body_index) -> tuple:
    """(force the tool exerts on the rest in world [3], number of tool contacts) from a ContactResults.

    Hydroelastic: ``F_Ac_W`` is the force on the body of ``id_M``, so it is the force on the tool when the tool's
    geometry is ``id_M`` and the reaction otherwise.  Point pairs: ``contact_force`` is the force on body B.
    """
    fx, fy, fz, count = _tool_force(results, tool_geometries, tool_body_index)
    return np.array([fx, fy, fz]), count


def _tool_force(results: ContactResults, tool_geometries: frozenset, tool_body_index) -> tuple:
    """:func:`tool_force_from_contact_results` as four floats (fx, fy, fz, count) (the sensor's hot path: summed
    in the same order as a numpy accumulation, without its small-array overhead)."""
    fx = fy = fz = 0.0  # force on the tool
    count = 0
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        if surface.id_M() in tool_geometries:
            sign = 1.0
        elif surface.id_N() in tool_geometries:
            sign = -1.0
        else:
            continue
        f = info.F_Ac_W().translational().tolist()
        fx, fy, fz = fx + sign * f[0], fy + sign * f[1], fz + sign * f[2]
        count += 1
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if info.bodyB_index() == tool_body_index:
            sign = 1.0
        elif info.bodyA_index() == tool_body_index:
            sign = -1.0
        else:
            continue
        f = info.contact_force().tolist()
        fx, fy, fz = fx + sign * f[0], fy + sign * f[1], fz + sign * f[2]
        count += 1
    return -fx, -fy, -fz, count


class ToolContactForce(LeafSystem):
    """Normal and world contact force of the tool (see the module docstring for ports and signs)."""

    def __init__(self, plant: MultibodyPlant, tcp_frame):
        """``plant``: the finalized simulation plant; ``tcp_frame``: the tool's ``tcp`` frame (its body = the tool)."""
        super().__init__()
        if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
            raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
        if tcp_frame is None or not hasattr(tcp_frame, "body"):
            raise ValueError(f"tcp_frame: expected a Frame of the plant, got {tcp_frame!r}")
        body = tcp_frame.body()
        self._frame, self._state_ctx = tcp_frame, shared_state_context(plant)
        self._tool_body_index = body.index()
        self._tool_geometries = frozenset(plant.GetCollisionGeometriesForBody(body))
        if not self._tool_geometries:
            raise ValueError(f"tcp_frame: expected its body '{body.name()}' to have collision geometry, it has none")
        self._contact_port = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self._state_port = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        # All three outputs come from one cached evaluation: [normal, force_W (3), in_contact].
        self._all = self.DeclareVectorOutputPort(
            "contact_summary", 5, self._calc_all, {self._contact_port.ticket(), self._state_port.ticket()})
        self.DeclareVectorOutputPort("normal_force", 1, self._calc_normal, {self._all.cache_entry().ticket()})
        self.DeclareVectorOutputPort("contact_force_W", 3, self._calc_world, {self._all.cache_entry().ticket()})
        self.DeclareVectorOutputPort("in_contact", 1, self._calc_in_contact, {self._all.cache_entry().ticket()})

    def _calc_all(self, context, output) -> None:
        fx, fy, fz, count = _tool_force(self._contact_port.Eval(context), self._tool_geometries,
                                        self._tool_body_index)
        ax, ay, az = self._axis(context)
        output.SetFromVector(np.array([fx * ax + fy * ay + fz * az, fx, fy, fz, 1.0 if count > 0 else 0.0]))

    def _axis(self, context) -> list:
        """The TCP z axis in world as three floats."""
        # col() is a view: R must outlive it.
        R = self._frame.CalcRotationMatrixInWorld(self._state_ctx.at(self._state_port.Eval(context)))
        return R.col(2).tolist()

    def tool_axis_W(self, context) -> np.ndarray:
        """Unit TCP z axis in the world frame."""
        return np.array(self._axis(context))

    def _calc_normal(self, context, output) -> None:
        output.SetAtIndex(0, self._all.Eval(context)[0])

    def _calc_world(self, context, output) -> None:
        output.SetFromVector(self._all.Eval(context)[1:4])

    def _calc_in_contact(self, context, output) -> None:
        output.SetAtIndex(0, self._all.Eval(context)[4])
