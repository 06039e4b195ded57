"""Cartesian impedance control with force control along the tool axis, and an approach supervisor.

:class:`CartesianImpedanceController` is an operational-space (inverse-dynamics) impedance controller of the TCP
frame, computed in the **current TCP frame** T (z = tool axis, into the work):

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

The torque is computed once per ``period`` in a periodic discrete update and held (zero-order hold); the first
value is computed at initialization, so the arm is gravity compensated from t = 0.

:class:`ApproachSupervisor` shapes the reference for the start of grinding: the TCP first goes to the start pose
backed off along the tool axis, moves in along the axis to the surface, and then the normal force ramps up.

Tuning notes (pydrake 1.51.1, 1 ms lagged hydroelastic plant): the defaults suit the pen's burr (E = 1e7 Pa,
contact stiffness 2-3.5e4 N/m).  For the flat grinding disc (much stiffer flat-on-flat contact) use
``ImpedanceGains(contact_stiffness=2e5)`` and ``ApproachSupervisor(approach_time=1.0, preload_depth=0.0)``: with the
pen's settings the disc arrives with a few mm/s, bounces once (33 N spike) and settles only after ~0.5 s.
"""

import math
import typing
from dataclasses import dataclass, fields

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem
from scipy.linalg import lapack

from ..primitives.validation import finite_vector

__all__ = [
    "ImpedanceGains",
    "CartesianImpedanceController",
    "ApproachSupervisor",
    "IIWA_EFFORT_LIMITS",
    "quaternion_to_rotation",
    "rotation_error_vector",
    "add_impedance_control",
]

IIWA_EFFORT_LIMITS = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])


@dataclass
class ImpedanceGains:
    """Gains of :class:`CartesianImpedanceController` (SI units).

    Attributes
    ----------
    translational_stiffness : K_t [N/m] on the TCP position (tangential axes; tool axis too in position mode).
    rotational_stiffness : K_r [N m/rad] on the TCP orientation.
    damping_ratio : zeta of the impedance axes (1 = critically damped w.r.t. the task inertia's diagonal).
    contact_stiffness : estimate of the tool-work contact stiffness along the tool axis [N/m], used to damp the
        contact mode and to turn the desired-force rate into a velocity.  The pen's burr on the rigid chamfer has
        dF/dd = 2 sqrt(pi E F): 2.0e4 at 3 N, 3.5e4 at 12 N; the lower value tracks force ramps best.
    force_damping_ratio : damping along the tool axis in force mode, as a ratio of the critical damping
        ``2 sqrt(contact_stiffness Lambda_zz)`` of the task inertia on the contact stiffness.  The same damping
        sets the speed of a free tool pushed by the desired force, ``f_des / D``.
    force_damping : optional fixed damping along the tool axis in force mode [N s/m] that replaces the
        ``force_damping_ratio`` rule (None: use the ratio).  Keep it near critical, ``2 sqrt(k_contact Lambda_zz)``
        (about 1400 N s/m for the pen on the chamfer, Lambda_zz ~ 25 kg): at 60-150 N s/m the contact rings.
    max_force_rate : clip [N/s] of the desired-force rate that is fed forward as a velocity along the tool axis.
    force_integral_gain : k_I [1/s]: the integral term's rate per N of force error.
    force_integral_limit : |f_I| clamp [N] (anti-windup); the integral also bleeds to 0 out of force mode.
    contact_threshold : the integral runs only while the measured force exceeds this [N] (no wind-up before
        contact or while the tool is lifted off), and holds otherwise.
    force_blend : desired forces below this [N] blend the tool axis from position to force control.
    friction_feedforward : estimated tool-work friction coefficient; the controller adds
        ``friction_feedforward * f_measured`` along the desired tangential velocity (smoothly below 1 mm/s), so
        sliding friction does not make the TCP lag by ``mu f / K_t`` (1.8 mm at 12 N, mu 0.3, 2000 N/m).  The
        models use mu = 0.3; 0 disables it.
    friction_lag_scale : [m] the friction feed-forward also points along the path tangent (input ``path_tangent``)
        towards the command when the tool lags it, fully from this lag on.  Without it a tool that static friction
        holds a little behind a *stopped* command (phase stopping waits for the tool) stays there: the spring
        alone, K_t x 0.4 mm = 0.8 N, cannot break ~4.5 N of stiction, and the feed-forward along the desired
        velocity is zero while the command stands still.  A static function of the lag: no integrator to wind up.
    nullspace_stiffness : joint-space posture stiffness in the null space [N m/rad].
    nullspace_damping : joint-space damping in the null space [N m s/rad].
    joint_damping : extra joint damping on all joints [N m s/rad]; it acts on the task too (the TCP lags by
        about J^-T D_j qdot while moving), so it is 0 by default.
    compensate_model_damping : cancel the plant model's own viscous joint damping (the URDF's 0.5 N m s/rad),
        which would otherwise make the TCP lag ~0.7 mm on the half circle at 20 mm/s.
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


def quaternion_to_rotation(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of a quaternion (w, x, y, z) (normalized here; no other validation: hot path)."""
    w, x, y, z = np.asarray(q, dtype=float).tolist()  # Python floats: scalar math on numpy scalars is slower
    norm = math.sqrt(w * w + x * x + y * y + z * z) or math.nan  # a zero quaternion gives NaNs, as 0/0 in numpy
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return np.array((
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    )).reshape(3, 3)


def rotation_error_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix ``R``."""
    return np.array(_rotation_vector(np.asarray(R, dtype=float)))


def _rotation_vector(R: np.ndarray) -> tuple[float, float, float]:
    """:func:`rotation_error_vector` as three Python floats (the controller's hot path builds its own array)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    cos_angle = min(max(0.5 * (r00 + r11 + r22 - 1.0), -1.0), 1.0)
    angle = math.acos(cos_angle)
    if angle < math.pi - 1e-3:
        scale = 0.5 if angle < 1e-6 else 0.5 * angle / math.sin(angle)
        return scale * (r21 - r12), scale * (r02 - r20), scale * (r10 - r01)
    # Near pi: sym(R) = cos(angle) I + (1 - cos(angle)) a a^T gives the axis a; the skew part gives its sign.
    vee = np.array((r21 - r12, r02 - r20, r10 - r01))
    outer = (0.5 * (R + R.T) - cos_angle * np.eye(3)) / (1.0 - cos_angle)
    k = int(np.argmax(np.diag(outer)))
    axis = outer[:, k] / np.sqrt(outer[k, k])
    if axis @ vee < 0.0:
        axis = -axis
    return tuple((angle * axis / np.linalg.norm(axis)).tolist())


def _solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A^-1 B`` by LAPACK's gesv, as ``np.linalg.solve`` computes it, without its ~4 us of overhead on tiny
    matrices (the controller's hot path)."""
    _, _, X, info = lapack.dgesv(A, B)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return X


def _model_damping(plant: MultibodyPlant) -> np.ndarray:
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

    Output port
    -----------
    iiwa_torque (7): joint torques [N m], saturated at ``effort_limits``, zero-order held over ``period``.
    """

    def __init__(self, plant: MultibodyPlant, tcp_frame, q_nominal, gains: ImpedanceGains | None = None, *,
                 period: float = 1e-3, effort_limits=IIWA_EFFORT_LIMITS):
        """``plant``: a finalized plant with exactly the arm's 7 dofs (e.g. the simulation plant with the tool and
        the workpiece welded); its dynamics are evaluated in a private context.  ``tcp_frame``: the controlled frame."""
        super().__init__()
        if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
            raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
        n = plant.num_velocities()
        if plant.num_positions() != n:
            raise ValueError(f"plant: expected as many positions as velocities (no floating bodies), "
                             f"got {plant.num_positions()} and {n}")
        if tcp_frame is None or not hasattr(tcp_frame, "body"):
            raise ValueError(f"tcp_frame: expected a Frame of the plant, got {tcp_frame!r}")
        if not np.isfinite(period) or period <= 0.0:
            raise ValueError(f"period: expected a control period > 0 s, got {period}")
        self._gains = gains or ImpedanceGains()
        if not isinstance(self._gains, ImpedanceGains):
            raise ValueError(f"gains: expected an ImpedanceGains, got {gains!r}")
        self._q_nominal = finite_vector(q_nominal, n, "q_nominal")
        self._limits = finite_vector(effort_limits, n, "effort_limits")
        if np.any(self._limits <= 0.0):
            raise ValueError(f"effort_limits: expected {n} limits > 0 N m, got {self._limits.tolist()}")
        self._plant, self._frame, self._n, self._period = plant, tcp_frame, n, float(period)
        self._ctx = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self._ports = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("iiwa_state", 2 * n), ("desired_pose", 7), ("desired_velocity", 6), ("desired_acceleration", 6),
            ("desired_force", 1), ("measured_force", 1), ("nominal_posture", n), ("path_tangent", 3))}
        self._tau_index = self.DeclareDiscreteState(n)
        self._force_state_index = self.DeclareDiscreteState(2)  # [force integral f_I, previous desired force]
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("iiwa_torque", self._tau_index)
        g = self._gains
        self._k_task = np.array([g.rotational_stiffness] * 3 + [g.translational_stiffness] * 3)
        self._two_zeta = 2.0 * g.damping_ratio
        self._force_damping_scale = 2.0 * g.force_damping_ratio * np.sqrt(g.contact_stiffness)
        self._eps6 = 1e-8 * np.eye(6)  # regularizes J M^-1 J^T near singular postures
        self._eye6 = np.eye(6)
        self._zero3 = np.zeros(3)
        self._joint_damping = g.joint_damping - (_model_damping(plant) if g.compensate_model_damping else 0.0)
        self._neg_limits = -self._limits
        # Scratch of compute(): the world-frame quantities, as columns of two 3-row blocks, that one matmul
        # rotates into the TCP frame: J_W (n columns), A_des - Jdot v, V_des, and 3 columns holding R_W,des in
        # the upper block and p_des - p_WT, the path tangent and 0 in the lower one.
        self._world_cols = np.zeros((6, n + 5))
        # The input ports, looked up once (_update reads all of them every step).
        p = self._ports
        self._in_state, self._in_pose, self._in_velocity = p["iiwa_state"], p["desired_pose"], p["desired_velocity"]
        self._in_acceleration, self._in_force, self._in_measured = (
            p["desired_acceleration"], p["desired_force"], p["measured_force"])
        self._in_posture, self._in_tangent = p["nominal_posture"], p["path_tangent"]

    @property
    def gains(self) -> ImpedanceGains:
        """The gains in use."""
        return self._gains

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

    def _force_integral(self, f_int: float, f_des: float, f_meas: float, w: float) -> float:
        """Next clamped integral of the force error: it runs in force mode while in contact, holds in force mode
        without contact, and bleeds towards 0 (time constant 0.1 s) out of force mode."""
        g = self._gains
        if w >= 1.0:
            if f_meas > g.contact_threshold:
                f_int += g.force_integral_gain * (f_des - f_meas) * self._period
        else:
            f_int *= max(0.0, 1.0 - self._period / 0.1)
        return float(min(max(f_int, -g.force_integral_limit), g.force_integral_limit))

    def compute(self, x, pose_des, V_des, A_des, f_des: float, f_meas: float, f_int: float, q_nom,
                f_rate: float = 0.0, tangent: np.ndarray | None = None):
        """The control law on plain arrays: returns (tau (n,), next force integral).  See the module docstring.

        ``tangent`` (3, world, unit), when given, is the path tangent along which a lagging tool's friction is
        compensated towards its command (see ``ImpedanceGains.friction_lag_scale``).

        ``f_rate`` is the rate of the desired force [N/s]; in force mode the tool axis is given the matching
        desired velocity ``f_rate / contact_stiffness`` (clipped to +-``max_force_rate``), so the contact damping
        does not make the force lag a ramp (and the integral does not wind up on that lag).
        """
        # Hot path (once per control step): few, larger numpy calls; scalars as Python floats.
        n, g, plant, ctx = self._n, self._gains, self._plant, self._ctx
        q, v = x[:n], x[n:]
        plant.SetPositionsAndVelocities(ctx, x)
        M = plant.CalcMassMatrix(ctx)
        Cv = plant.CalcBiasTerm(ctx)
        tau_g = plant.CalcGravityGeneralizedForces(ctx)
        cols = self._world_cols
        cols[:, :n] = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, self._frame, self._zero3,
                                                        self._world, self._world)
        np.subtract(A_des, plant.CalcBiasSpatialAcceleration(ctx, JacobianWrtVariable.kV, self._frame, self._zero3,
                                                             self._world, self._world).get_coeffs(),
                    out=cols[:, n])
        cols[:, n + 1] = V_des
        cols[:3, n + 2:] = quaternion_to_rotation(pose_des[3:])
        X_WT = self._frame.CalcPoseInWorld(ctx).GetAsMatrix4()
        np.subtract(pose_des[:3], X_WT[:3, 3], out=cols[3:, n + 2])
        cols[3:, n + 3] = 0.0 if tangent is None else tangent
        # Everything in the TCP frame's axes: R_WT^T rotates both 3-row blocks of every column at once.
        tcp = (X_WT[:3, :3].T @ cols.reshape(2, 3, n + 5)).reshape(6, n + 5)
        J, a_des, V_des = tcp[:, :n], tcp[:, n], tcp[:, n + 1]
        e_pos = tcp[3:, n + 2].tolist()
        e = np.array(_rotation_vector(tcp[:3, n + 2:]) + tuple(e_pos))  # [R_WT^T R_W,des as a vector; p error]
        e_dot = V_des - J @ v
        w = min(max(f_des / g.force_blend, 0.0), 1.0)
        e_dot[5] += w * min(max(f_rate, -g.max_force_rate), g.max_force_rate) / g.contact_stiffness
        # Task inertia.  M is only solved against; Lambda is needed explicitly (its diagonal sets the damping and
        # it multiplies a vector), so the 6x6 matrix is inverted once.
        Minv_JT = _solve(M, J.T)
        Lam = _solve(J @ Minv_JT + self._eps6, self._eye6)
        # Stiffness / damping per axis; the tool axis (index 5) blends to force control.
        k = self._k_task.copy()
        k[5] *= 1.0 - w
        d = self._two_zeta * np.sqrt(k * np.maximum(Lam.diagonal(), 0.0))
        d_force = g.force_damping if g.force_damping is not None else \
            self._force_damping_scale * math.sqrt(max(Lam[5, 5], 0.0))
        d[5] = (1.0 - w) * d[5] + w * d_force
        f_int = self._force_integral(f_int, f_des, f_meas, w)
        # Null-space posture torque; its dynamically consistent projection N^T tau0 = tau0 - J^T Lam J M^-1 tau0
        # is folded into the task force: J^T F + N^T tau0 = J^T (F - Lam J M^-1 tau0) + tau0.
        tau0 = g.nullspace_stiffness * (q_nom - q) - g.nullspace_damping * v
        F = Lam @ (a_des - Minv_JT.T @ tau0) + k * e + d * e_dot
        F[5] += max(f_des, 0.0) + w * f_int
        if g.friction_feedforward > 0.0 and f_meas > 0.0:
            vx, vy = V_des[3:5].tolist()
            if tangent is not None and g.friction_lag_scale > 0.0:
                # A lag along the path counts like a desired speed of up to 10 mm/s towards the command.
                tx, ty, tz = tcp[3:, n + 3].tolist()
                ex, ey, ez = e_pos
                s = 1e-2 * min(max((tx * ex + ty * ey + tz * ez) / g.friction_lag_scale, -1.0), 1.0)
                vx, vy = vx + s * tx, vy + s * ty
            scale = g.friction_feedforward * f_meas / math.sqrt(vx * vx + vy * vy + 1e-6)
            F[3] += scale * vx
            F[4] += scale * vy
        tau = J.T @ F + Cv - tau_g + tau0 - self._joint_damping * v
        np.maximum(tau, self._neg_limits, out=tau)
        return np.minimum(tau, self._limits, out=tau), f_int


class ApproachSupervisor(LeafSystem):
    """Shapes the reference at the start of grinding: back-off, move in along the tool axis, ramp the force up.

    With ``t0 = start_time``, ``t1 = t0 + hold_time``, ``t2 = t1 + approach_time`` and ``t3 = t2 + ramp_time``:

    * ``t < t1``: the reference pose moved back by ``standoff`` along its tool axis (-z of the reference
      orientation), zero force; the controller brings the TCP there in pose-control mode.
    * ``t1 <= t < t2``: the back-off shrinks with a smooth (quintic: zero velocity and acceleration at both ends)
      profile to ``-preload_depth``, i.e. the target ends slightly inside the work, so the TCP meets the surface at
      rest and already touches when the force ramp starts; the velocity and acceleration of the move are added to
      the reference's.
    * ``t2 <= t < t3``: the desired force ramps smoothly from 0 to the reference force (the controller hands the
      tool axis over to force control within the first ``force_blend`` newtons) while the preload offset fades.
    * ``t >= t3``: the reference passes through unchanged and ``grinding`` is 1: start the skill's phase then
      (until then the reference should hold the start pose).

    Input ports: ``reference_pose`` (7), ``reference_velocity`` (6), ``reference_acceleration`` (6),
    ``reference_force`` (1).  Output ports: ``desired_pose`` (7), ``desired_velocity`` (6),
    ``desired_acceleration`` (6), ``desired_force`` (1) for the controller, and ``grinding`` (1).
    """

    def __init__(self, standoff: float = 0.02, hold_time: float = 0.5, approach_time: float = 1.0,
                 ramp_time: float = 0.5, start_time: float = 0.0, preload_depth: float = 3e-4):
        """Times in s, ``standoff`` and ``preload_depth`` in m; all >= 0 (``approach_time``, ``ramp_time`` > 0)."""
        super().__init__()
        for name, val, strict in (("standoff", standoff, False), ("preload_depth", preload_depth, False),
                                  ("hold_time", hold_time, False),
                                  ("approach_time", approach_time, True), ("ramp_time", ramp_time, True),
                                  ("start_time", start_time, False)):
            if not np.isfinite(val) or val < 0.0 or (strict and val == 0.0):
                raise ValueError(f"{name}: expected a finite value {'> 0' if strict else '>= 0'}, got {val}")
        self._standoff = float(standoff)
        self._preload = float(preload_depth)
        self._t1 = float(start_time + hold_time)
        self._t2 = self._t1 + float(approach_time)
        self._t3 = self._t2 + float(ramp_time)
        self._approach, self._ramp = float(approach_time), float(ramp_time)
        self._in = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("reference_pose", 7), ("reference_velocity", 6), ("reference_acceleration", 6), ("reference_force", 1))}
        self.DeclareVectorOutputPort("desired_pose", 7, self._calc_pose)
        self.DeclareVectorOutputPort("desired_velocity", 6, self._calc_velocity)
        self.DeclareVectorOutputPort("desired_acceleration", 6, self._calc_acceleration)
        self.DeclareVectorOutputPort("desired_force", 1, self._calc_force)
        self.DeclareVectorOutputPort("grinding", 1, self._calc_grinding)

    @property
    def grinding_start_time(self) -> float:
        """Time [s] from which the reference passes through unchanged (``grinding`` = 1)."""
        return self._t3

    @staticmethod
    def _quintic(s: float) -> tuple[float, float, float]:
        """Smooth step 0 -> 1 and its first two derivatives w.r.t. s (zero velocity/acceleration at both ends)."""
        s = min(max(s, 0.0), 1.0)
        return (s ** 3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s))

    def _backoff(self, t: float) -> tuple[float, float, float]:
        """Back-off distance along -z (negative: into the work) and its rate and acceleration at time t."""
        if t >= self._t3:
            return 0.0, 0.0, 0.0
        if t >= self._t2:  # preload fades out during the force ramp
            s, ds, dds = self._quintic((t - self._t2) / self._ramp)
            T, start, travel = self._ramp, -self._preload, self._preload
        else:
            s, ds, dds = self._quintic((t - self._t1) / self._approach)
            T = self._approach if t >= self._t1 else np.inf
            start, travel = self._standoff, -(self._standoff + self._preload)
        return start + travel * s, travel * ds / T, travel * dds / T ** 2

    def _shifted(self, context, output: BasicVector, port: str, order: int, rows: slice) -> None:
        """``port``'s value with the back-off's ``order``-th time derivative along -z of the reference orientation
        subtracted from ``rows``; passed through unchanged once the back-off is over (no axis computed)."""
        value = self._in[port].Eval(context)
        offset = self._backoff(context.get_time())[order]
        if offset == 0.0:
            output.SetFromVector(value)
            return
        value = value.copy()
        value[rows] -= offset * quaternion_to_rotation(self._in["reference_pose"].Eval(context)[3:])[:, 2]
        output.SetFromVector(value)

    def _calc_pose(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_pose", 0, slice(0, 3))

    def _calc_velocity(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_velocity", 1, slice(3, 6))

    def _calc_acceleration(self, context, output: BasicVector) -> None:
        self._shifted(context, output, "reference_acceleration", 2, slice(3, 6))

    def _calc_force(self, context, output: BasicVector) -> None:
        t = context.get_time()
        scale = 0.0 if t < self._t2 else self._quintic((t - self._t2) / self._ramp)[0]
        output.SetAtIndex(0, scale * float(self._in["reference_force"].Eval(context)[0]))

    def _calc_grinding(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, 1.0 if context.get_time() >= self._t3 else 0.0)


def add_impedance_control(builder, station, q_nominal, gains: ImpedanceGains | None = None, *, period: float = 1e-3):
    """Add a :class:`CartesianImpedanceController` and a :class:`ToolContactForce` for a station and wire them.

    Connects plant state -> ``iiwa_state``, ``iiwa_torque`` -> plant actuation, plant contact results and full
    state -> the force sensor, and the sensor's ``normal_force`` -> ``measured_force``.  The controller's
    ``desired_*`` inputs are left for the caller.  Returns ``(controller, force_sensor)``.
    """
    from .contact_force import ToolContactForce

    plant = station.plant
    controller = builder.AddNamedSystem("impedance_controller", CartesianImpedanceController(
        plant, station.tcp_frame, q_nominal, gains, period=period))
    sensor = builder.AddNamedSystem("tool_force_sensor", ToolContactForce(plant, station.tcp_frame))
    builder.Connect(plant.get_state_output_port(station.iiwa), controller.GetInputPort("iiwa_state"))
    builder.Connect(controller.GetOutputPort("iiwa_torque"), plant.get_actuation_input_port(station.iiwa))
    builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
    builder.Connect(sensor.GetOutputPort("normal_force"), controller.GetInputPort("measured_force"))
    return controller, sensor
