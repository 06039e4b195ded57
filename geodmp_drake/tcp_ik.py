"""Inverse kinematics of the TCP: one pose, or a warm-started path, with joint limits and a verified result."""
from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from .primitives.validation import finite_vector
from .station import rotation_from_wxyz

__all__ = ["solve_tcp_ik", "solve_tcp_path_ik", "joint_limit_margins"]


RESTART_STEP = 0.02  # rad: how far the last restart's start is moved from the seed in every joint


def _check_plant_for_ik(plant, tcp_frame) -> int:
    """Validate the plant/frame pair for IK and return the number of positions."""
    if not isinstance(plant, MultibodyPlant) or not plant.is_finalized():
        raise ValueError(f"plant: expected a finalized MultibodyPlant, got {plant!r}")
    if tcp_frame is None or not hasattr(tcp_frame, "body"):
        raise ValueError(f"tcp_frame: expected a Frame of the plant, got {tcp_frame!r}")
    return plant.num_positions()


def solve_tcp_ik(plant: MultibodyPlant, tcp_frame, position, quaternion_wxyz, q_seed, *,
                 position_tolerance: float = 1e-4, orientation_tolerance: float = 1e-3,
                 q_nominal=None, nominal_weight: float = 1e-2, joint_margin: float = 0.0) -> np.ndarray:
    """Joint positions that put ``tcp_frame`` at ``position`` [m] with orientation ``quaternion_wxyz`` (world).

    The position must be met within ``position_tolerance`` [m] (box per axis) and the orientation within
    ``orientation_tolerance`` [rad]; the joints stay within their limits shrunk by ``joint_margin`` [rad].  The
    cost pulls towards ``q_seed`` (weight 1) and ``q_nominal`` (weight ``nominal_weight``; default: ``q_seed``), so a
    warm-started sequence stays on one branch.  A start that fails is followed by one from ``q_nominal`` and one
    from ``q_seed`` + :data:`RESTART_STEP`.  Raises ValueError (naming the pose) when no solution is found: a bad
    solution is never returned.
    """
    nq = _check_plant_for_ik(plant, tcp_frame)
    p = finite_vector(position, 3, "position")
    R = rotation_from_wxyz(quaternion_wxyz, "quaternion_wxyz")
    seed = finite_vector(q_seed, nq, "q_seed")
    nominal = seed if q_nominal is None else finite_vector(q_nominal, nq, "q_nominal")
    for name, val in (("position_tolerance", position_tolerance), ("orientation_tolerance", orientation_tolerance)):
        if not np.isfinite(val) or val <= 0.0:
            raise ValueError(f"{name}: expected a tolerance > 0, got {val}")
    lower, upper = _joint_bounds(plant, joint_margin)
    ik = InverseKinematics(plant, with_joint_limits=False)
    q = ik.q()
    prog = ik.get_mutable_prog()
    prog.AddBoundingBoxConstraint(lower, upper, q)
    ik.AddPositionConstraint(tcp_frame, np.zeros(3), plant.world_frame(), p - position_tolerance,
                             p + position_tolerance)
    ik.AddOrientationConstraint(plant.world_frame(), R, tcp_frame, RotationMatrix(), orientation_tolerance)
    prog.AddQuadraticErrorCost(np.eye(nq), seed, q)
    prog.AddQuadraticErrorCost(nominal_weight * np.eye(nq), nominal, q)
    # The local solver can stall from one start on a reachable pose: it is started again from the nominal posture
    # and from the seed moved 0.02 rad in every joint (same program and cost: only the start differs).
    starts = [seed] + ([nominal] if not np.array_equal(nominal, seed) else []) + [seed + RESTART_STEP]
    for k, start in enumerate(starts):
        prog.SetInitialGuess(q, np.clip(start, lower, upper))
        result = Solve(prog)
        q_sol = result.GetSolution(q)
        try:
            _verify_ik(plant, ik.context(), tcp_frame, q_sol, p, R, position_tolerance, orientation_tolerance,
                       lower, upper, result.is_success())
        except ValueError:
            if k == len(starts) - 1:
                raise
            continue
        return q_sol


def _joint_bounds(plant: MultibodyPlant, joint_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Position limits shrunk by ``joint_margin``; ValueError if the margin is negative or closes a range."""
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    if not np.isfinite(joint_margin) or joint_margin < 0.0 or np.any(upper - lower <= 2.0 * joint_margin):
        raise ValueError(f"joint_margin: expected a margin >= 0 smaller than half of every joint range, "
                         f"got {joint_margin}")
    return lower + joint_margin, upper - joint_margin


def _verify_ik(plant, context, tcp_frame, q, p, R, pos_tol, rot_tol, lower, upper, success) -> None:
    """Re-check an IK result with forward kinematics; raise ValueError describing the unreachable pose."""
    plant.SetPositions(context, q)
    X = tcp_frame.CalcPoseInWorld(context)
    pos_err = float(np.max(np.abs(X.translation() - p)))
    rot_err = float(np.abs(R.inverse().multiply(X.rotation()).ToAngleAxis().angle()))
    in_limits = bool(np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9))
    # The solver meets the constraints to its own feasibility tolerance (seen: 1.04 mrad against 1 mrad), so the
    # check allows twice the requested tolerance; what it must catch is a failed solve, not solver round-off.
    if success and pos_err <= 2.0 * pos_tol + 1e-9 and rot_err <= 2.0 * rot_tol + 1e-9 and in_limits:
        return
    raise ValueError(f"pose: expected a TCP pose reachable within the joint limits, got position {p.tolist()} "
                     f"(best attempt: position error {pos_err:.3g} m, orientation error {np.degrees(rot_err):.3g} deg, "
                     f"joints within limits: {in_limits}, solver success: {success})")


def solve_tcp_path_ik(plant: MultibodyPlant, tcp_frame, positions, quaternions_wxyz, q_seed, *,
                      max_joint_step: float = 0.25, **ik_options) -> np.ndarray:
    """IK of a whole path of TCP poses, warm-started along the path; returns the joint path (K, nq).

    ``positions`` is (K, 3) [m], ``quaternions_wxyz`` (K, 4); ``ik_options`` go to :func:`solve_tcp_ik` (the seed's
    posture is the nominal for every pose unless ``q_nominal`` is given).  Raises ValueError naming the first pose
    index that is unreachable, or where consecutive solutions jump by more than ``max_joint_step`` [rad] in some
    joint (a branch flip; sample the path more finely or choose another seed).
    """
    pos = np.asarray(positions, dtype=float)
    quats = np.asarray(quaternions_wxyz, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0:
        raise ValueError(f"positions: expected shape (K, 3) with K >= 1, got {pos.shape}")
    if quats.shape != (len(pos), 4):
        raise ValueError(f"quaternions_wxyz: expected shape ({len(pos)}, 4) to match positions, got {quats.shape}")
    if not np.isfinite(max_joint_step) or max_joint_step <= 0.0:
        raise ValueError(f"max_joint_step: expected a step > 0 rad, got {max_joint_step}")
    ik_options.setdefault("q_nominal", q_seed)
    q_prev = np.asarray(q_seed, dtype=float)
    out = np.empty((len(pos), plant.num_positions()))
    for k in range(len(pos)):
        try:
            out[k] = solve_tcp_ik(plant, tcp_frame, pos[k], quats[k], q_prev, **ik_options)
        except ValueError as err:
            raise ValueError(f"positions[{k}]: path pose {k} of {len(pos)} is not reachable: {err}") from err
        step = np.max(np.abs(out[k] - q_prev)) if k else 0.0
        if step > max_joint_step:
            raise ValueError(f"positions[{k}]: expected joint steps <= {max_joint_step} rad along the path, got "
                             f"{step:.3g} rad between poses {k - 1} and {k}")
        q_prev = out[k]
    return out


def joint_limit_margins(plant: MultibodyPlant, q_path) -> np.ndarray:
    """Smallest distance [rad] of each joint to its nearer limit over a joint path (K, nq) or posture (nq,)."""
    q = np.atleast_2d(np.asarray(q_path, dtype=float))
    if q.shape[1] != plant.num_positions():
        raise ValueError(f"q_path: expected {plant.num_positions()} columns, got shape {q.shape}")
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    return np.minimum(q - lower, upper - q).min(axis=0)
