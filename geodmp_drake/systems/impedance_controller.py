"""CartesianImpedanceController: the impedance law of :mod:`geodmp_drake.impedance` on the plant's dynamics.

The torque is computed once per ``period`` in a periodic discrete update and held (zero-order hold); the first
value is computed at initialization, so the arm is gravity compensated from t = 0.
"""
from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem

from ..impedance import ImpedanceGains, ImpedanceLaw
from ..primitives.validation import finite_vector
from .plant_state_context import shared_state_context

__all__ = ["CartesianImpedanceController", "model_damping"]


def model_damping(plant: MultibodyPlant) -> np.ndarray:
    """Viscous damping [N m s/rad] of the plant's joints per generalized velocity."""
    damping = np.zeros(plant.num_velocities())
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() > 0:
            start = joint.velocity_start()
            damping[start:start + joint.num_velocities()] = joint.default_damping_vector()
    return damping


class CartesianImpedanceController(LeafSystem):
    """Operational-space impedance control of the TCP with force control along the tool axis.

    Input ports
    -----------
    iiwa_state (14): q, v of the arm.
    desired_pose (7): TCP position in world [m], then orientation quaternion (w, x, y, z).
    desired_velocity (6): TCP spatial velocity in world, Drake's order [w; v] (angular [rad/s], then linear [m/s]).
    desired_acceleration (6): TCP spatial acceleration in world, [alpha; a].
    desired_force (1): normal force to apply along the TCP z axis (into the work) [N]; <= 0: pose control only.
    measured_force (1): measured normal force along the TCP z axis [N] (e.g. ``ToolContactForce.normal_force``).
    nominal_posture (7, optional): null-space posture; when unconnected the constructor's ``q_nominal`` is used.
    path_tangent (3, optional): unit path tangent in world (see ``ImpedanceGains.friction_lag_scale``).

    Output port
    -----------
    iiwa_torque (7): joint torques [N m], saturated at the effort limits, zero-order held over ``period``.
    """

    def __init__(self, plant: MultibodyPlant, tcp_frame, q_nominal, gains: ImpedanceGains | None = None, *,
                 period: float = 1e-3, effort_limits=None):
        """``plant``: a finalized plant with exactly the arm's dofs (e.g. the simulation plant with the tool and
        the workpiece welded); its dynamics are evaluated in a private context
        (:func:`~geodmp_drake.systems.plant_state_context.shared_state_context`).  ``tcp_frame``: the controlled
        frame.  ``effort_limits``: None takes the plant's actuator effort limits (the model file's)."""
        super().__init__()
        if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
            raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
        n = plant.num_velocities()
        if plant.num_positions() != n:
            raise ValueError(f"plant: expected as many positions as velocities (no floating bodies), "
                             f"got {plant.num_positions()} and {n}")
        if tcp_frame is None or not hasattr(tcp_frame, "body"):
            raise ValueError(f"tcp_frame: expected a Frame of the plant, got {tcp_frame!r}")
        gains = ImpedanceGains() if gains is None else gains
        if effort_limits is None:
            effort_limits = plant.GetEffortUpperLimits()
        self._law = ImpedanceLaw(gains, n, period, effort_limits, model_damping(plant))
        self._q_nominal = finite_vector(q_nominal, n, "q_nominal")
        self._plant, self._frame, self._n, self._period = plant, tcp_frame, n, float(period)
        self._state_ctx = shared_state_context(plant)  # shared with the sensors on the same plant
        self._world = plant.world_frame()
        self._zero3 = np.zeros(3)
        ports = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("iiwa_state", 2 * n), ("desired_pose", 7), ("desired_velocity", 6), ("desired_acceleration", 6),
            ("desired_force", 1), ("measured_force", 1), ("nominal_posture", n), ("path_tangent", 3))}
        self._tau_index = self.DeclareDiscreteState(n)
        self._force_state_index = self.DeclareDiscreteState(2)  # [force integral f_I, previous desired force]
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("iiwa_torque", self._tau_index)
        # The input ports, looked up once (_update reads all of them every step).
        self._in_state, self._in_pose, self._in_velocity = (
            ports["iiwa_state"], ports["desired_pose"], ports["desired_velocity"])
        self._in_acceleration, self._in_force, self._in_measured = (
            ports["desired_acceleration"], ports["desired_force"], ports["measured_force"])
        self._in_posture, self._in_tangent = ports["nominal_posture"], ports["path_tangent"]

    @property
    def gains(self) -> ImpedanceGains:
        """The gains in use."""
        return self._law.gains

    @property
    def effort_limits(self) -> np.ndarray:
        """The torque saturation [N m] per joint."""
        return self._law.limits.copy()

    def _initialize(self, context, discrete_state) -> None:
        """First torque at initialization (no desired-force rate yet), so the arm is held from t = 0."""
        self._update(context, discrete_state, initializing=True)

    def _update(self, context, discrete_state, initializing: bool = False) -> None:
        """One control step: read the inputs, compute the torque and the force integral, store both."""
        f_des = float(self._in_force.Eval(context)[0])
        f_meas = float(self._in_measured.Eval(context)[0])
        f_int, f_prev = context.get_discrete_state(self._force_state_index).get_value().tolist()
        if initializing:
            f_prev = f_des
        q_nom = self._in_posture.Eval(context) if self._in_posture.HasValue(context) else self._q_nominal
        tangent = self._in_tangent.Eval(context) if self._in_tangent.HasValue(context) else None
        tau, f_int = self.compute(self._in_state.Eval(context), self._in_pose.Eval(context),
                                  self._in_velocity.Eval(context), self._in_acceleration.Eval(context),
                                  f_des, f_meas, f_int, q_nom, (f_des - f_prev) / self._period, tangent)
        discrete_state.set_value(self._tau_index, tau)
        discrete_state.set_value(self._force_state_index, np.array([f_int, f_des]))

    def compute(self, x, pose_des, V_des, A_des, f_des: float, f_meas: float, f_int: float, q_nom,
                f_rate: float = 0.0, tangent: np.ndarray | None = None):
        """The law at the arm state ``x`` (q, v): returns (tau (n,), next force integral); see
        :meth:`geodmp_drake.impedance.ImpedanceLaw.torque` for the other arguments."""
        n, plant = self._n, self._plant
        ctx = self._state_ctx.at(x)
        J_W = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, self._frame, self._zero3,
                                                self._world, self._world)
        Jdot_v = plant.CalcBiasSpatialAcceleration(ctx, JacobianWrtVariable.kV, self._frame, self._zero3,
                                                   self._world, self._world).get_coeffs()
        return self._law.torque(x[:n], x[n:], plant.CalcMassMatrix(ctx), plant.CalcBiasTerm(ctx),
                                plant.CalcGravityGeneralizedForces(ctx), J_W, Jdot_v,
                                self._frame.CalcPoseInWorld(ctx).GetAsMatrix4(), pose_des, V_des, A_des,
                                f_des, f_meas, f_int, q_nom, f_rate, tangent)
