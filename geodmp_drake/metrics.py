"""Errors the benchmarks and reports measure: orientation at the same tool position, force tracking, timing."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from . import quaternion as quat

__all__ = ["PathReference", "orientation_error_at_position", "rms", "real_time_factor"]


class PathReference:
    """A reference path (positions (K, 3), orientations (K, 4)) to compare other motions with *at the same position*.

    :meth:`project` finds, for each query position, the closest point on the reference polyline (searching the
    segments next to the nearest vertex) and returns the reference orientation interpolated there and the
    distance to the path.  Comparing at the same position rather than at the same time is what separates a
    method's shape error from its timing.
    """

    def __init__(self, position: np.ndarray, quaternion: np.ndarray):
        self.position = np.asarray(position, dtype=float)
        self.quaternion = quat.make_continuous(quat.as_quaternions(quaternion, "quaternion"))
        if self.position.ndim != 2 or self.position.shape[1] != 3 or len(self.position) != len(self.quaternion):
            raise ValueError(f"position: expected shape ({len(self.quaternion)}, 3), got {self.position.shape}")
        if len(self.position) < 2:
            raise ValueError("position: expected a reference path of at least 2 points")
        self.tree = cKDTree(self.position)

    def project(self, position: np.ndarray):
        """Closest reference point: ``(index float (N,), orientation (N, 4), distance (N,))``."""
        p = np.atleast_2d(np.asarray(position, dtype=float))
        _, k = self.tree.query(p)
        n = len(self.position)
        best_s = np.zeros(len(p))
        best_d = np.full(len(p), np.inf)
        best_i = np.zeros(len(p), dtype=int)
        for lo in (np.clip(k - 1, 0, n - 2), np.clip(k, 0, n - 2)):
            a, b = self.position[lo], self.position[lo + 1]
            ab = b - a
            s = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
            d = np.linalg.norm(a + s[:, None] * ab - p, axis=1)
            better = d < best_d
            best_s[better], best_d[better], best_i[better] = s[better], d[better], lo[better]
        qref = quat.slerp(self.quaternion[best_i], self.quaternion[best_i + 1], best_s)
        return best_i + best_s, qref, best_d


def orientation_error_at_position(reference: PathReference, position: np.ndarray, quaternion: np.ndarray):
    """Angle [rad] between each orientation and the reference orientation at the same tool position, and the
    reference progress (fractional vertex index) where each sample was compared."""
    idx, qref, _ = reference.project(position)
    return quat.distance(quaternion, qref), idx


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def real_time_factor(simulated_seconds: float, wall_seconds: float) -> float:
    """Simulated time per wall-clock second (> 1 is faster than real time)."""
    return float(simulated_seconds / wall_seconds) if wall_seconds > 0 else float("inf")
