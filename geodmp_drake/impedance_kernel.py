"""The arithmetic of :class:`geodmp_drake.impedance.ImpedanceLaw`, compiled once by numba (no Drake).

The law runs once per control period in the simulation's hot path; as numpy calls on 6- and 7-vectors it spends
most of its time in the calls' overhead, not in the arithmetic.  Here it is one compiled function over plain
float64 arrays and floats, written with loops where numpy would allocate.  The equations are those of
:mod:`geodmp_drake.impedance` (its docstring); the tests compare this kernel with the law written out term by term.

``cache=True`` keeps the compiled code next to this file (``__pycache__``), so only the first process after an
install pays the compilation (a few seconds).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["force_integral", "impedance_torque"]


@njit(cache=True)
def force_integral(f_int: float, f_des: float, f_meas: float, w: float, period: float, gain: float, limit: float,
                   contact_threshold: float) -> float:
    """Next clamped integral of the force error: it runs in force mode (``w >= 1``) while in contact, holds in
    force mode without contact, and bleeds towards 0 (time constant 0.1 s) out of force mode."""
    if w >= 1.0:
        if f_meas > contact_threshold:
            f_int += gain * (f_des - f_meas) * period
    else:
        f_int *= max(0.0, 1.0 - period / 0.1)
    return min(max(f_int, -limit), limit)


@njit(cache=True)
def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix, accurate through the half turn
    (:func:`geodmp_drake.quaternion.matrix_to_rotation_vector`)."""
    vee = np.array((R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]))
    cos_angle = min(max(0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0), -1.0), 1.0)
    angle = math.acos(cos_angle)
    if angle < math.pi - 1e-3:
        scale = 0.5 if angle < 1e-6 else 0.5 * angle / math.sin(angle)
        return scale * vee
    # Near pi: sym(R) = cos(angle) I + (1 - cos(angle)) a a^T gives the axis a; the skew part gives its sign.
    outer = (0.5 * (R + R.T) - cos_angle * np.eye(3)) / (1.0 - cos_angle)
    k = int(np.argmax(np.diag(outer)))
    axis = outer[:, k] / math.sqrt(outer[k, k])
    if axis @ vee < 0.0:
        axis = -axis
    return angle * axis / math.sqrt(axis @ axis)


@njit(cache=True)
def _quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of a quaternion (w, x, y, z), normalized here (a zero quaternion gives NaNs)."""
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if norm == 0.0:
        norm = math.nan
    w, x, y, z = q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm
    return np.array((
        (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))))


@njit(cache=True)
def _cholesky(A: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor L of a symmetric positive definite matrix (A = L L^T); NaN where A is not."""
    m = A.shape[0]
    L = np.zeros((m, m))
    for j in range(m):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = math.sqrt(s) if s > 0.0 else math.nan
        for i in range(j + 1, m):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    return L


@njit(cache=True)
def _cholesky_solve(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """X with L L^T X = B, by forward and back substitution (B: m x r)."""
    m, r = B.shape
    X = B.copy()
    for c in range(r):
        for i in range(m):
            s = X[i, c]
            for k in range(i):
                s -= L[i, k] * X[k, c]
            X[i, c] = s / L[i, i]
        for i in range(m - 1, -1, -1):
            s = X[i, c]
            for k in range(i + 1, m):
                s -= L[k, i] * X[k, c]
            X[i, c] = s / L[i, i]
    return X


@njit(cache=True)
def impedance_torque(q, v, M, Cv, tau_g, J_W, Jdot_v_W, X_WT, pose_des, V_des, A_des, f_des, f_meas, f_int, q_nom,
                     f_rate, tangent, has_tangent, k_task, two_zeta, force_damping, force_damping_scale,
                     force_blend, max_force_rate, contact_stiffness, period, integral_gain, integral_limit,
                     contact_threshold, friction, friction_lag_scale, nullspace_stiffness, nullspace_damping,
                     joint_damping, limits):
    """(torque (n,), next force integral) of the law; the arguments are those of
    :meth:`geodmp_drake.impedance.ImpedanceLaw.torque` (``tangent`` read only when ``has_tangent``) followed by
    the law's constants (``force_damping`` < 0: none, use ``force_damping_scale``)."""
    n = q.shape[0]
    J_W, M = np.ascontiguousarray(J_W), np.ascontiguousarray(M)
    Rt = np.ascontiguousarray(X_WT[:3, :3].T)
    # Everything in the TCP frame's axes ([w; v] rows): R_WT^T rotates both 3-row blocks.
    J = np.empty((6, n))
    J[:3] = Rt @ J_W[:3]
    J[3:] = Rt @ J_W[3:]
    a_des = np.empty(6)
    a_des[:3] = Rt @ (A_des[:3] - Jdot_v_W[:3])
    a_des[3:] = Rt @ (A_des[3:] - Jdot_v_W[3:])
    e_dot = np.empty(6)
    e_dot[:3] = Rt @ V_des[:3]
    e_dot[3:] = Rt @ V_des[3:]
    V_T = e_dot.copy()
    e = np.empty(6)
    e[:3] = _rotation_vector(Rt @ _quaternion_matrix(pose_des[3:]))  # R_WT^T R_W,des
    e[3:] = Rt @ (pose_des[:3] - X_WT[:3, 3])
    e_dot -= J @ v
    w = min(max(f_des / force_blend, 0.0), 1.0)
    e_dot[5] += w * min(max(f_rate, -max_force_rate), max_force_rate) / contact_stiffness
    # Task inertia Lambda = (J M^-1 J^T)^-1, regularized near singular postures; M and J M^-1 J^T are symmetric
    # positive definite: Cholesky solves.
    Minv_JT = _cholesky_solve(_cholesky(M), np.ascontiguousarray(J.T))
    Lam = _cholesky_solve(_cholesky(J @ Minv_JT + 1e-8 * np.eye(6)), np.eye(6))
    k = k_task.copy()
    k[5] *= 1.0 - w
    d = np.empty(6)
    for i in range(6):
        d[i] = two_zeta * math.sqrt(k[i] * max(Lam[i, i], 0.0))
    d_force = force_damping if force_damping >= 0.0 else force_damping_scale * math.sqrt(max(Lam[5, 5], 0.0))
    d[5] = (1.0 - w) * d[5] + w * d_force
    f_int = force_integral(f_int, f_des, f_meas, w, period, integral_gain, integral_limit, contact_threshold)
    # Null-space posture torque, its dynamically consistent projection folded into the task force:
    # J^T F + N^T tau0 = J^T (F - Lam J M^-1 tau0) + tau0.
    tau0 = nullspace_stiffness * (q_nom - q) - nullspace_damping * v
    F = Lam @ (a_des - Minv_JT.T @ tau0) + k * e + d * e_dot
    F[5] += max(f_des, 0.0) + w * f_int
    if friction > 0.0 and f_meas > 0.0:
        vx, vy = V_T[3], V_T[4]
        if has_tangent and friction_lag_scale > 0.0:
            # A lag along the path counts like a desired speed of up to 10 mm/s towards the command.
            t_T = Rt @ tangent
            s = 1e-2 * min(max((t_T[0] * e[3] + t_T[1] * e[4] + t_T[2] * e[5]) / friction_lag_scale, -1.0), 1.0)
            vx, vy = vx + s * t_T[0], vy + s * t_T[1]
        scale = friction * f_meas / math.sqrt(vx * vx + vy * vy + 1e-6)
        F[3] += scale * vx
        F[4] += scale * vy
    tau = J.T @ F + Cv - tau_g + tau0 - joint_damping * v
    for i in range(n):
        tau[i] = min(max(tau[i], -limits[i]), limits[i])
    return tau, f_int


def compile_now() -> None:
    """Compile (or load from the cache) the kernel for the argument types the controller passes: Drake's 2-D
    results are Fortran-ordered, the rest plain float64 vectors.  ``make`` runs it after installing, so the first
    simulation does not wait for the compiler."""
    z, f = np.zeros, np.asfortranarray
    n = 7
    impedance_torque(z(n), z(n), f(np.eye(n)), z(n), z(n), f(np.eye(6, n)), z(6), f(np.eye(4)),
                     np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), z(6), z(6), 1.0, 1.0, 0.0, z(n), 0.0, z(3), False,
                     np.ones(6), 2.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1e-3, 1.0, 1.0, 0.5, 0.3, 1e-4, 1.0, 1.0, z(n),
                     np.ones(n))


if __name__ == "__main__":
    compile_now()
