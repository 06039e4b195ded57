"""Unit-quaternion algebra on arrays.

Convention (stated once, used everywhere in the project): quaternions are scalar first, ``(w, x, y, z)``,
and every function takes either one quaternion of shape ``(4,)`` or a batch of shape ``(K, 4)`` and returns
the matching shape.  Rotation vectors (the tangent space) have shape ``(3,)`` or ``(K, 3)``.

The logarithm follows the paper's eq. 19, ``log(q) = arccos(w) u/|u|``, so a rotation by angle ``theta`` about the
unit axis ``n`` has ``log(q) = theta/2 n`` and ``exp(log(q)) = q``.  The distance of eq. 21, ``2 |log(q1 * conj(q2))|``,
is taken on the shortest path (``q`` and ``-q`` are the same rotation), so it is the rotation angle between the two
orientations, in ``[0, pi]``.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = [
    "as_quaternions",
    "normalize",
    "multiply",
    "conjugate",
    "log",
    "exp",
    "distance",
    "make_continuous",
    "slerp",
    "weighted_mean",
    "tool_axis",
    "from_rotation_vector",
    "to_rotation_vector",
    "to_matrix",
    "matrix_to_rotation_vector",
]

# Above this deviation from unit norm a quaternion is refused rather than normalized.
NORM_TOLERANCE = 1e-2
_SMALL = 1e-12


def _checked(value, name: str, size: int) -> np.ndarray:
    """``value`` as a float array of shape ``(..., size)`` with finite entries, else ValueError naming ``name``."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != size:
        raise ValueError(f"{name}: expected shape ({size},) or (K, {size}), got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name}: expected finite values, got {arr[idx]} at index {idx}")
    return arr


def as_quaternions(q, name: str = "quaternion", *, tolerance: float = NORM_TOLERANCE) -> np.ndarray:
    """Validate and normalize quaternions given as ``(4,)`` or ``(K, 4)``.

    Small deviations from unit norm (up to ``tolerance``) are normalized away; anything else raises
    ``ValueError`` naming ``name``, the offending row and value.
    """
    arr = np.asarray(q, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != 4:
        raise ValueError(f"{name}: expected shape (4,) or (K, 4) (w, x, y, z), got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = np.argwhere(bad)[0]
        raise ValueError(f"{name}: expected finite values, got {arr[tuple(idx)]} at index {tuple(int(i) for i in idx)}")
    norms = np.linalg.norm(arr, axis=-1)
    dev = np.abs(norms - 1.0)
    if np.any(dev > tolerance):
        k = int(np.argmax(dev)) if arr.ndim == 2 else 0
        val = norms[k] if arr.ndim == 2 else float(norms)
        raise ValueError(
            f"{name}: expected unit quaternions (|q| within {tolerance} of 1), got |q| = {val:.6g}"
            + (f" at row {k}" if arr.ndim == 2 else "")
        )
    return arr / norms[..., None]


def normalize(q: np.ndarray) -> np.ndarray:
    """Scale quaternions to unit norm (no validation)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product ``q1 * q2`` (eq. 5); broadcasts over leading dimensions."""
    q1 = _checked(q1, "q1", 4)
    q2 = _checked(q2, "q2", 4)
    w1, x1, y1, z1 = np.moveaxis(q1, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(q2, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def conjugate(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion)."""
    q = _checked(q, "q", 4)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def log(q: np.ndarray, shortest: bool = True) -> np.ndarray:
    """Logarithm of unit quaternions (eq. 19): ``arccos(w) u/|u|``, shape ``(..., 3)``.

    With ``shortest=True`` (default) ``q`` is flipped to ``w >= 0`` first, so the result has norm at most
    ``pi/2`` and ``log(q) == log(-q)``.  Computed with ``arctan2(|u|, w)``, which stays accurate near the
    identity and near a half turn where ``arccos`` loses digits.
    """
    q = _checked(q, "q", 4)
    if shortest:
        q = np.where(q[..., :1] < 0.0, -q, q)
    w = q[..., 0]
    u = q[..., 1:]
    nu = np.linalg.norm(u, axis=-1)
    angle = np.arctan2(nu, w)
    # angle/|u| -> 1/w as |u| -> 0 (first-order Taylor, w > 0), avoids 0/0.  Near -1 (only with shortest=False)
    # the angle tends to pi, not 0: keep angle/|u|, and give exactly -1 the 2 pi turn about x.
    near = np.where(w > 0.0, 1.0 / np.where(np.abs(w) > _SMALL, w, 1.0), angle / np.maximum(nu, 1e-300))
    scale = np.where(nu > _SMALL, angle / np.maximum(nu, _SMALL), near)
    out = u * scale[..., None]
    if not shortest:
        minus_one = (nu == 0.0) & (w < 0.0)
        if np.any(minus_one):
            out = np.where(minus_one[..., None], np.array([np.pi, 0.0, 0.0]), out)
    return out


def exp(v: np.ndarray) -> np.ndarray:
    """Exponential of rotation vectors (eq. 20): ``cos|v| + sin|v| v/|v|``, shape ``(..., 4)``."""
    v = _checked(v, "v", 3)
    n = np.linalg.norm(v, axis=-1)
    if not np.all(np.isfinite(n)):
        raise ValueError(f"v: expected rotation vectors of finite norm, got norm {np.max(n)}")
    # sin(n)/n with its Taylor series near zero.
    sinc = np.where(n > 1e-8, np.sin(n) / np.maximum(n, 1e-300), 1.0 - n * n / 6.0)
    return np.concatenate([np.cos(n)[..., None], v * sinc[..., None]], axis=-1)


def distance(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle between orientations, ``2 |log(q1 * conj(q2))|`` (eq. 21) on the shortest path, in ``[0, pi]``."""
    d = multiply(_checked(q1, "q1", 4), conjugate(_checked(q2, "q2", 4)))
    w = np.abs(d[..., 0])
    return 2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), w)


def make_continuous(q: np.ndarray) -> np.ndarray:
    """Flip signs so that consecutive rows satisfy ``q_k . q_{k-1} >= 0`` (same rotations, no jumps).

    The first row keeps its sign.  Returns a new ``(K, 4)`` array.
    """
    q = np.array(_checked(q, "q", 4), dtype=float, copy=True)
    if q.ndim != 2 or len(q) < 2:
        return q
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    # Each negative dot toggles the sign of every later row.
    flips = np.concatenate([[1.0], np.cumprod(np.where(dots < 0.0, -1.0, 1.0))])
    return q * flips[:, None]


def slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation ``q0 -> q1`` at fractions ``s`` (broadcast), along the shortest arc."""
    q0 = _checked(q0, "q0", 4)
    q1 = _checked(q1, "q1", 4)
    s = np.asarray(s, dtype=float)
    if not np.all(np.isfinite(s)):
        raise ValueError(f"s: expected finite fractions, got {s[~np.isfinite(s)][0] if s.ndim else s}")
    dot = np.sum(q0 * q1, axis=-1)
    q1 = np.where(dot[..., None] < 0.0, -q1, q1)
    rel = multiply(conjugate(q0), q1)
    return multiply(q0, exp(log(rel) * s[..., None]))


def weighted_mean(q: np.ndarray, weights: np.ndarray | None = None, *, tol: float = 1e-12,
                  max_iter: int = 100) -> np.ndarray:
    """Weighted intrinsic (Karcher) mean on S^3 (eq. 6-7).

    Iterates ``m <- m * exp(sum w_i log(conj(m) q_i) / sum w_i)`` from the chordal (sign-aligned) mean until the
    step is below ``tol`` rad.  Independent of the signs of the inputs.  ``weights`` must be non-negative with a
    positive sum.
    """
    q = as_quaternions(q, "q")
    if q.ndim == 1:
        return q.copy()
    if len(q) == 0:
        raise ValueError("q: expected at least one quaternion, got an empty array")
    if weights is None:
        w = np.ones(len(q))
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (len(q),):
            raise ValueError(f"weights: expected shape ({len(q)},), got {w.shape}")
        if not np.all(np.isfinite(w)) or np.any(w < 0.0) or w.sum() <= 0.0:
            raise ValueError(f"weights: expected finite non-negative values with a positive sum, got {w}")
    w = w / w.sum()
    # Start from the chordal mean of sign-aligned quaternions (the principal eigenvector would also do).
    ref = q[int(np.argmax(w))]
    aligned = np.where((q @ ref)[:, None] < 0.0, -q, q)
    m = normalize(w @ aligned)
    for _ in range(max_iter):
        step = w @ log(multiply(conjugate(m), q))
        m = normalize(multiply(m, exp(step)))
        if np.linalg.norm(step) < tol:
            break
    return m if m[0] >= 0.0 else -m


def tool_axis(q: np.ndarray) -> np.ndarray:
    """The z axis of the frame with orientation ``q``, in the reference frame: shape ``(3,)`` or ``(K, 3)``.

    For the TCP orientation this is the tool axis (into the work).
    """
    q = _checked(q, "q", 4)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1)


def from_rotation_vector(r: np.ndarray) -> np.ndarray:
    """Quaternion of the rotation vector ``r`` (axis * angle)."""
    return exp(0.5 * _checked(r, "r", 3))


def to_rotation_vector(q: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of the quaternion ``q``."""
    return 2.0 * log(_checked(q, "q", 4))


def to_matrix(q: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of one quaternion ``(4,)`` (normalized here; no other validation: the systems' hot paths,
    in scalar Python arithmetic)."""
    w, x, y, z = np.asarray(q, dtype=float).tolist()  # Python floats: scalar math on numpy scalars is slower
    norm = math.sqrt(w * w + x * x + y * y + z * z) or math.nan  # a zero quaternion gives NaNs, as 0/0 in numpy
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return np.array((
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    )).reshape(3, 3)


def matrix_to_rotation_vector(R: np.ndarray) -> tuple[float, float, float]:
    """Rotation vector (axis * angle, angle in [0, pi]) of one rotation matrix ``R``, as three Python floats (a
    caller builds its own array); accurate through the half turn.  The impedance law's compiled kernel has its own
    copy (:mod:`geodmp_drake.impedance_kernel`), tested against this one."""
    R = np.asarray(R, dtype=float)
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
