"""The Cartesian impedance law with force control along the tool axis, on plain arrays (no Drake).

An operational-space (inverse-dynamics) impedance law of the TCP frame, computed in the **current TCP frame** T
(z = tool axis, into the work):

    F_T   = Lambda (a_des - Jdot v) + K e + D (V_des - V)        (6: torque; force, Drake's [w; v] order)
    F_T,z = (1 - w) K_t e_z + f_des + w f_I   along the tool axis, w = clip(f_des / force_blend, 0, 1)
    tau   = J_T^T F_T + C(q, v) v - tau_g(q) + N^T (K_null (q_nom - q) - D_null v) - (D_joint - D_model) v,
            saturated at the effort limits

(plus an optional friction feed-forward along the desired tangential velocity, see :class:`ImpedanceGains`)
with ``Lambda = (J_T M^-1 J_T^T)^-1`` the task inertia, ``e`` the pose error (orientation as the rotation vector of
``R_WT^T R_W,des``), ``K = diag(K_r, K_r, K_r, K_t, K_t, (1-w) K_t)``, ``D`` critically damped per axis from the
diagonal of ``Lambda`` (``D_i = 2 zeta sqrt(K_i Lambda_ii)``) except along the tool axis in force mode, where it is
``2 zeta_f sqrt(k_contact Lambda_zz)`` (damping of the contact mode), ``f_I`` the clamped (anti-windup) integral of
``force_integral_gain (f_des - f_measured)`` (only while in contact), ``D_model`` the plant model's own viscous joint
damping (compensated) and ``N^T = I - J^T Lambda J M^-1`` the dynamically consistent null-space projector.  So the
tool axis is force controlled (feed-forward of the desired normal force plus an integral correction) while the five
other axes are impedance controlled; below ``force_blend`` the tool axis blends back to position control, so a
desired force of 0 means full 6-D pose control (free-space motion, the approach).

:class:`ImpedanceLaw` takes the robot's dynamics (M, C v, tau_g, the TCP Jacobian and Jdot v, the TCP pose) as
arrays; :class:`geodmp_drake.systems.impedance_controller.CartesianImpedanceController` evaluates them on the plant.
The arithmetic runs in one compiled function, :func:`geodmp_drake.impedance_kernel.impedance_torque`.

Tuning: the defaults suit the pen's burr on the rigid chamfer; the flat disc on the panel needs a stiffer contact
estimate and the scenario's approach without preload (``diagrams/surface.yaml`` gives the values and why).

(No ``from __future__ import annotations`` here: Drake's YAML loader reads :class:`ImpedanceGains`' field types at
run time.)
"""
import math
import typing
from dataclasses import dataclass, fields

import numpy as np

from . import impedance_kernel as kernel
from .primitives.validation import finite_vector

__all__ = ["ImpedanceGains", "ImpedanceLaw"]


@dataclass
class ImpedanceGains:
    """Gains of :class:`ImpedanceLaw` (SI units).

    Attributes
    ----------
    translational_stiffness : K_t [N/m] on the TCP position (tangential axes; tool axis too in position mode).
    rotational_stiffness : K_r [N m/rad] on the TCP orientation.
    damping_ratio : zeta of the impedance axes (1 = critically damped w.r.t. the task inertia's diagonal).
    contact_stiffness : estimate of the tool-work contact stiffness along the tool axis [N/m], used to damp the
        contact mode and to turn the desired-force rate into a velocity.  A compliant spherical burr on a rigid
        face has dF/dd = 2 sqrt(pi E F) (grows with the force); the lower end of the working range tracks force
        ramps best.
    force_damping_ratio : damping along the tool axis in force mode, as a ratio of the critical damping
        ``2 sqrt(contact_stiffness Lambda_zz)`` of the task inertia on the contact stiffness.  The same damping
        sets the speed of a free tool pushed by the desired force, ``f_des / D``.
    force_damping : optional fixed damping along the tool axis in force mode [N s/m] that replaces the
        ``force_damping_ratio`` rule (None: use the ratio).  Keep it near critical, ``2 sqrt(k_contact Lambda_zz)``:
        far below it the contact rings.
    max_force_rate : clip [N/s] of the desired-force rate that is fed forward as a velocity along the tool axis.
    force_integral_gain : k_I [1/s]: the integral term's rate per N of force error.
    force_integral_limit : |f_I| clamp [N] (anti-windup); the integral also bleeds to 0 out of force mode.
    contact_threshold : the integral runs only while the measured force exceeds this [N] (no wind-up before
        contact or while the tool is lifted off), and holds otherwise.
    force_blend : desired forces below this [N] blend the tool axis from position to force control.
    friction_feedforward : estimated tool-work friction coefficient; the law adds
        ``friction_feedforward * f_measured`` along the desired tangential velocity (smoothly below 1 mm/s), so
        sliding friction does not make the TCP lag by ``mu f / K_t``.  The models use mu = 0.3; 0 disables it.
    friction_lag_scale : [m] the friction feed-forward also points along the path tangent (input ``path_tangent``)
        towards the command when the tool lags it, fully from this lag on.  Without it a tool that static friction
        holds a little behind a *stopped* command (phase stopping waits for the tool) stays there: the spring
        alone, K_t times the stop distance, cannot break the stiction, and the feed-forward along the desired
        velocity is zero while the command stands still.  A static function of the lag: no integrator to wind up.
    nullspace_stiffness : joint-space posture stiffness in the null space [N m/rad].
    nullspace_damping : joint-space damping in the null space [N m s/rad].
    joint_damping : extra joint damping on all joints [N m s/rad]; it acts on the task too (the TCP lags by
        about J^-T D_j qdot while moving), so it is 0 by default.
    compensate_model_damping : cancel the plant model's own viscous joint damping (the URDF's), which would
        otherwise make the TCP lag while it moves.
    """

    translational_stiffness: float = 2000.0
    rotational_stiffness: float = 150.0
    damping_ratio: float = 1.0
    contact_stiffness: float = 2.0e4
    max_force_rate: float = 200.0
    force_damping_ratio: float = 0.6
    force_damping: typing.Optional[float] = None
    force_integral_gain: float = 10.0
    force_integral_limit: float = 10.0
    contact_threshold: float = 0.5
    force_blend: float = 1.0
    friction_feedforward: float = 0.3
    friction_lag_scale: float = 1.0e-4
    nullspace_stiffness: float = 10.0
    nullspace_damping: float = 2.0
    joint_damping: float = 0.0
    compensate_model_damping: bool = True

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in (bool, "bool"):
                if not isinstance(value, bool):
                    raise ValueError(f"{f.name}: expected True or False, got {value!r}")
                continue
            if value is None and type(None) in typing.get_args(f.type):
                continue
            strictly = f.name in ("force_blend",)
            ok = isinstance(value, (int, float)) and np.isfinite(value) and (value > 0.0 if strictly else value >= 0.0)
            if not ok:
                raise ValueError(f"{f.name}: expected a finite number {'> 0' if strictly else '>= 0'}, got {value!r}")


class ImpedanceLaw:
    """The control law of the module docstring for an arm of ``n`` joints, once per control ``period`` [s].

    ``effort_limits`` (n,) [N m] saturate the torque; ``model_damping`` (n,) [N m s/rad] is the plant model's viscous
    joint damping (compensated when ``gains.compensate_model_damping``).
    """

    def __init__(self, gains: ImpedanceGains, n: int, period: float, effort_limits, model_damping):
        if not isinstance(gains, ImpedanceGains):
            raise ValueError(f"gains: expected an ImpedanceGains, got {gains!r}")
        if not np.isfinite(period) or period <= 0.0:
            raise ValueError(f"period: expected a control period > 0 s, got {period}")
        self.gains, self.n, self.period = gains, int(n), float(period)
        self.limits = finite_vector(effort_limits, n, "effort_limits")
        if np.any(self.limits <= 0.0):
            raise ValueError(f"effort_limits: expected {n} limits > 0 N m, got {self.limits.tolist()}")
        g = gains
        damping = finite_vector(model_damping, n, "model_damping")
        joint_damping = g.joint_damping - (damping if g.compensate_model_damping else np.zeros(n))
        # The kernel's constants, in the order of impedance_kernel.impedance_torque's parameters after has_tangent.
        self._constants = (
            np.array([g.rotational_stiffness] * 3 + [g.translational_stiffness] * 3), 2.0 * g.damping_ratio,
            -1.0 if g.force_damping is None else float(g.force_damping),
            2.0 * g.force_damping_ratio * math.sqrt(g.contact_stiffness), float(g.force_blend),
            float(g.max_force_rate), float(g.contact_stiffness), self.period, float(g.force_integral_gain),
            float(g.force_integral_limit), float(g.contact_threshold), float(g.friction_feedforward),
            float(g.friction_lag_scale), float(g.nullspace_stiffness), float(g.nullspace_damping),
            np.asarray(joint_damping, dtype=float), self.limits)
        self._zero3 = np.zeros(3)

    def torque(self, q, v, M, Cv, tau_g, J_W, Jdot_v_W, X_WT, pose_des, V_des, A_des, f_des: float, f_meas: float,
               f_int: float, q_nom, f_rate: float = 0.0, tangent: np.ndarray | None = None):
        """Joint torques (n,) and the next force integral.

        Dynamics: mass matrix ``M`` (n, n), bias ``Cv`` = C(q, v) v, gravity ``tau_g``, the TCP's spatial-velocity
        Jacobian ``J_W`` (6, n) and bias acceleration ``Jdot_v_W`` (6,) in world ([w; v] rows), the TCP pose ``X_WT``
        (4x4).  Reference: ``pose_des`` (7: position, quaternion wxyz), ``V_des``, ``A_des`` (6, world),
        ``f_des`` [N] along the tool axis, the rate ``f_rate`` [N/s] of the desired force (in force mode the tool
        axis gets the matching velocity ``f_rate / contact_stiffness``, clipped to +-``max_force_rate``, so the
        contact damping does not make the force lag a ramp).  ``tangent`` (3, world, unit), when given, is the path
        tangent along which a lagging tool's friction is compensated towards its command.
        """
        tau, f_int = kernel.impedance_torque(
            q, v, M, Cv, tau_g, J_W, Jdot_v_W, X_WT, pose_des, V_des, A_des, float(f_des), float(f_meas),
            float(f_int), q_nom, float(f_rate), self._zero3 if tangent is None else tangent, tangent is not None,
            *self._constants)
        return tau, float(f_int)
