"""Encoding of free-form surfaces from many demonstrations (the paper's section II) and paths between surface points.

:class:`SurfaceModel` encodes what a set of grinding demonstrations over a surface says about it:

* Position (eq. 2-4): every demonstrated position ``(x, y, z)`` is projected onto the XOY plane,
  ``(u, v) = (s_x (x - x_c), s_y (y - y_c))`` with origin and scales from the data's bounding box (so ``(u, v)``
  spans ``[0, 1]^2``) or given, and the height is the normalized 2-D Gaussian-kernel model
  ``S(u, v) = sum_ij w_ij psi_ij(u, v) / sum_ij psi_ij(u, v)`` with centres on a uniform grid.  The kernel is
  separable, ``psi_ij(u, v) = exp(-h_u (u - c_i)^2) exp(-h_v (v - c_j)^2)``, which is eq. 4 with one width per
  axis (``h_u = h_v`` for the same number of centres per axis).  Its gradient, hence the surface normal, is
  analytic.
* Force: the same model for the demonstrated normal force ``f(u, v)``.
* Orientation (eq. 6-7): at a query point ``y_D`` the distance-weighted intrinsic (Karcher) mean of the
  demonstrated orientations within the radius ``d``, weights ``(d - |y_D - y_i|) / d``
  (:func:`geodmp_drake.quaternion.weighted_mean`, independent of the quaternions' signs).

How the weights ``w_ij`` are fitted (``weights=``):

``"least_squares"`` (default)
    Global ridge-regularized least squares on all samples: minimizes ``|Phi w - z|^2 + lam |w - w0|^2`` with
    ``Phi`` the normalized kernels at the samples, ``w0`` the zero-order weights below (so a centre without data
    nearby takes the local kernel average instead of being pulled to 0) and ``lam = ridge * trace(Phi^T Phi) /
    n_weights``.  Without the ridge the fit is ill-conditioned on fine grids (condition 1e17-1e22 from 21 x 16
    centres on, 10-800 mm RMSE on the synthetic panel).  The default ``ridge = 1e-3`` keeps the condition number
    below 2e5 for every grid up to 41 x 31 centres (width 1.5), where ``1e-6`` gives 2e8 and 0.55 mm RMSE
    (0.07 mm with 1e-3); on coarse grids it costs about 0.01 mm (11 x 8: 0.015 against 0.005 mm RMSE).  Measured
    in ``bench/surface_encoding.py``.
``"lwr"``
    Locally weighted regression, as the paper says: for each centre an independent locally *linear* weighted fit
    ``z ~ b0 + b1 (u - c_u) + b2 (v - c_v)`` with the centre's kernel as sample weights, ``w = b0``.  The linear
    term removes the bias of uneven sampling but not the curvature bias of the kernel average (about
    ``h'' sigma^2 / 2``), and the normalized blend of eq. 3 smooths once more, so it needs narrow kernels on a fine
    grid (0.13 mm RMSE at 41 x 31, width 0.7; 2-3 mm at the default 16 x 12, width 1.5); when the kernels get
    much narrower than the pass spacing the cross-pass slope is poorly determined and the error grows again
    (3-4 mm max at width 0.4).  ``lwr_ridge`` on the slopes keeps degenerate local fits finite.
``"zero_order"``
    ``w_ij = sum_k psi_ij(u_k, v_k) z_k / sum_k psi_ij(u_k, v_k)``: cheap and stable but biased (it smooths the
    surface twice): 0.2-3 mm RMSE on the synthetic panel.

Units: metres, newtons, radians inside; quaternions scalar first ``(w, x, y, z)``.  Every public function
validates its inputs and raises ``ValueError`` naming the field, the value and what was expected; queries outside
the fitted domain (the demonstrations' bounding box) are refused unless ``extrapolate=True``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.spatial import cKDTree

from . import quaternion as quat
from .demonstration import Demonstration

__all__ = ["SurfaceModel", "KernelField", "WEIGHT_METHODS"]

WEIGHT_METHODS = ("least_squares", "lwr", "zero_order")
_DOMAIN_TOL = 1e-9  # relative slack on the fitted domain's bounds (round-off of the projection)
# Kernel values below exp(-_CUTOFF) (4e-18) of the peak are set to 0: narrow kernels would otherwise fill the design
# matrix with subnormal numbers, which made the least-squares products 10x slower and change nothing above 1e-17.
_CUTOFF = 40.0


# -- small validation helpers -----------------------------------------------------------------------------------
def _positive(value, name: str, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a finite number > 0 {unit}, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name}: expected a finite number > 0 {unit}, got {value!r}")
    return v


def _finite(value, name: str, last: int | None = None) -> np.ndarray:
    """``value`` as a float array with finite entries (and last dimension ``last``), else ValueError naming it."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {value!r}") from None
    if last is not None and (arr.ndim == 0 or arr.shape[-1] != last):
        raise ValueError(f"{name}: expected shape ({last},) or (K, {last}), got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name}: expected finite values, got {arr[idx] if idx else arr} at index {idx}")
    return arr


def _grid_size(grid) -> tuple[int, int]:
    g = np.atleast_1d(np.asarray(grid, dtype=object))
    if g.shape not in ((1,), (2,)):
        raise ValueError(f"grid: expected an integer >= 2 or a pair (n_u, n_v) of integers >= 2, got {grid!r}")
    out = []
    for n in g:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"grid: expected an integer >= 2 or a pair (n_u, n_v) of integers >= 2, got {grid!r}")
        out.append(int(n))
    return (out[0], out[0]) if len(out) == 1 else (out[0], out[1])


# -- the kernel model -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class KernelField:
    """A scalar field ``F(u, v) = sum_ij w_ij psi_ij / sum_ij psi_ij`` on a uniform grid of Gaussian centres.

    Attributes
    ----------
    centres_u : (n_u,) centre coordinates in u; centres_v : (n_v,) in v.
    h_u, h_v : kernel precisions ``h`` of eq. 4 per axis (``psi = exp(-h d^2)``).
    weights : (n_u, n_v) the weights ``w_ij``.
    """

    centres_u: np.ndarray
    centres_v: np.ndarray
    h_u: float
    h_v: float
    weights: np.ndarray

    @staticmethod
    def axis_basis(s: np.ndarray, centres: np.ndarray, h: float, derivative: bool = False):
        """Normalized 1-D kernels ``a_i(s) / sum_k a_k(s)``, shape (K, n), and optionally their d/ds.

        The 2-D normalized kernel is the product of the two axes' (the Gaussian is separable), so
        ``F = a_hat^T W b_hat`` and ``dF/du = a_hat'^T W b_hat``.  Computed relative to the nearest centre, so far
        outside the grid the kernels do not underflow to 0/0.
        """
        d = s[:, None] - centres[None, :]
        e = -h * d * d
        e = e - e.max(axis=1, keepdims=True)
        a = np.where(e > -_CUTOFF, np.exp(e), 0.0)
        a_hat = a / a.sum(axis=1, keepdims=True)
        if not derivative:
            return a_hat
        g = -2.0 * h * d
        return a_hat, a_hat * (g - np.sum(a_hat * g, axis=1, keepdims=True))

    def bases(self, u: np.ndarray, v: np.ndarray, derivative: bool = False):
        return (self.axis_basis(u, self.centres_u, self.h_u, derivative),
                self.axis_basis(v, self.centres_v, self.h_v, derivative))

    def value(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``F`` at the (K,) points."""
        a, b = self.bases(u, v)
        return np.einsum("ki,ij,kj->k", a, self.weights, b)

    def gradient(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``(dF/du, dF/dv)`` at the (K,) points, shape (K, 2)."""
        (a, da), (b, db) = self.bases(u, v, derivative=True)
        w = self.weights
        return np.column_stack([np.einsum("ki,ij,kj->k", da, w, b), np.einsum("ki,ij,kj->k", a, w, db)])


def _design(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise Kronecker product: (K, n_u) x (K, n_v) -> (K, n_u n_v), column ``i n_v + j`` = ``a_i b_j``."""
    return (a[:, :, None] * b[:, None, :]).reshape(len(a), -1)


def _raw_kernels(u, v, cu, cv, hu, hv):
    """Unnormalized kernels psi_ij at the samples, (K, n_u n_v) (for the zero-order and LWR fits)."""
    eu = -hu * (u[:, None] - cu[None, :]) ** 2
    ev = -hv * (v[:, None] - cv[None, :]) ** 2
    return _design(np.where(eu > -_CUTOFF, np.exp(eu), 0.0), np.where(ev > -_CUTOFF, np.exp(ev), 0.0))


def _zero_order(psi: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``sum psi z / sum psi`` per centre, for each column of ``z`` (K, m) -> (n_w, m); a centre no sample reaches
    (sum psi below 1e-12 of the largest) takes the data mean."""
    mass = psi.sum(axis=0)[:, None]
    tiny = 1e-12 * mass.max()
    return (psi.T @ z + tiny * z.mean(axis=0)) / (mass + tiny)


def _lwr(psi, u, v, z, cu_flat, cv_flat, du, dv, ridge):
    """Per centre, the intercept of a locally linear fit weighted by its kernel (batched 3 x 3 solves).

    Offsets are measured in centre spacings; ``ridge`` (relative to the kernel mass) is added to the two slope
    terms only, so the intercept is unbiased when the local design is well posed.
    """
    feats = np.column_stack([np.ones_like(u), u, v, u * u, u * v, v * v, z, u * z, v * z])
    m = psi.T @ feats  # (n_w, 9) kernel-weighted moments about the origin
    s0, su, sv, suu, suv, svv, sz, suz, svz = m.T
    # Shift to the centres and scale by the spacings: x1 = (u - c_u) / du, x2 = (v - c_v) / dv.
    a1 = (su - cu_flat * s0) / du
    a2 = (sv - cv_flat * s0) / dv
    a11 = (suu - 2 * cu_flat * su + cu_flat ** 2 * s0) / du ** 2
    a22 = (svv - 2 * cv_flat * sv + cv_flat ** 2 * s0) / dv ** 2
    a12 = (suv - cu_flat * sv - cv_flat * su + cu_flat * cv_flat * s0) / (du * dv)
    r1 = (suz - cu_flat * sz) / du
    r2 = (svz - cv_flat * sz) / dv
    lam = ridge * s0
    mat = np.stack([np.stack([s0, a1, a2], -1), np.stack([a1, a11 + lam, a12], -1),
                    np.stack([a2, a12, a22 + lam], -1)], -2)
    rhs = np.stack([sz, r1, r2], -1)
    w = np.full(len(s0), z.mean())
    ok = s0 > 1e-12 * s0.max()
    w[ok] = np.linalg.solve(mat[ok], rhs[ok][..., None])[:, 0, 0]
    return w


def _least_squares(phi, z, w0, ridge):
    """Ridge-regularized least squares towards ``w0`` for each column of ``z`` (K, m), one factorization for all.

    Returns the weights (n_w, m) and the condition number of the regularized normal matrix (LAPACK's 1-norm estimate
    from the Cholesky factor; exact from the singular values when ``ridge = 0``).
    """
    g = phi.T @ phi
    n = len(g)
    lam = ridge * np.trace(g) / n
    if lam <= 0.0:
        w, _, _, sv = np.linalg.lstsq(phi, z, rcond=None)
        return w, float((sv[0] / sv[-1]) ** 2) if sv[-1] > 0.0 else float("inf")
    lhs = g + lam * np.eye(n)
    try:
        c, low = scipy.linalg.cho_factor(lhs, lower=False)
    except np.linalg.LinAlgError:
        raise ValueError(f"ridge: the least-squares normal matrix is not positive definite with ridge = {ridge}; "
                         f"use a larger ridge") from None
    rcond, _ = scipy.linalg.lapack.dpocon(c, float(np.abs(lhs).sum(axis=0).max()))
    w = scipy.linalg.cho_solve((c, low), phi.T @ z + lam * w0)
    return w, float(1.0 / rcond) if rcond > 0.0 else float("inf")


# -- the model --------------------------------------------------------------------------------------------------
class SurfaceModel:
    """Position, force and orientation encoding of a free-form surface from many demonstrations (section II).

    Parameters
    ----------
    grid : centres per axis, an integer (same for u and v) or a pair ``(n_u, n_v)``, each >= 2.
    width : kernel standard deviation in centre spacings (``h = 1 / (2 (width * spacing)^2)`` per axis).
    weights : how the kernel weights are fitted, one of ``"least_squares"`` (default), ``"lwr"``,
        ``"zero_order"`` (see the module docstring).
    ridge : relative ridge of the least-squares fit (>= 0).
    lwr_ridge : relative ridge on the slopes of the LWR local fits (>= 0).
    radius : the radius ``d`` [m] of the orientation mean (eq. 7).
    origin : ``(x_c, y_c)`` [m] of the XOY frame (eq. 2), default the data's bounding-box corner.
    scale : ``(s_x, s_y)`` [1/m], default ``1 / extent`` of the bounding box (so ``(u, v)`` spans ``[0, 1]^2``).

    The defaults suit demonstrations like the synthetic panel's (passes 15 mm apart over 180 x 137 mm): 16 x 12
    centres (about 12 mm apart, near the pass spacing), kernels 1.5 spacings wide, ``d = 20 mm`` (a little more
    than the pass spacing, so a point between two passes averages both).

    Attributes (after :meth:`fit`)
    ------------------------------
    height_field, force_field : the :class:`KernelField` of ``z`` [m] and ``f`` [N].
    positions (K, 3), quaternions (K, 4), forces (K,) : the demonstration samples used.
    bounds : ``((x_min, x_max), (y_min, y_max))`` [m], the fitted domain.
    condition : condition number of the regularized least-squares normal matrix (LAPACK's 1-norm estimate;
        ``None`` for the other methods).
    fit_time : seconds the fit took (both fields and the KD-tree of the orientation samples).
    """

    def __init__(self, grid=(16, 12), width: float = 1.5, weights: str = "least_squares", ridge: float = 1e-3,
                 lwr_ridge: float = 1e-6, radius: float = 0.02, origin=None, scale=None):
        self.grid = _grid_size(grid)
        self.width = _positive(width, "width", "centre spacings")
        if weights not in WEIGHT_METHODS:
            raise ValueError(f"weights: expected one of {WEIGHT_METHODS}, got {weights!r}")
        self.weights = weights
        for name, val in (("ridge", ridge), ("lwr_ridge", lwr_ridge)):
            if not isinstance(val, (int, float, np.floating, np.integer)) or not np.isfinite(val) or val < 0.0:
                raise ValueError(f"{name}: expected a finite number >= 0, got {val!r}")
        self.ridge = float(ridge)
        self.lwr_ridge = float(lwr_ridge)
        self.radius = _positive(radius, "radius", "m")
        self.origin = None if origin is None else _finite(origin, "origin", 2).reshape(2)
        if scale is None:
            self.scale = None
        else:
            s = _finite(scale, "scale", 2).reshape(2)
            if np.any(s <= 0.0):
                raise ValueError(f"scale: expected two scale factors > 0 1/m, got {scale!r}")
            self.scale = s
        self.height_field: KernelField | None = None
        self.force_field: KernelField | None = None
        self.condition = None
        self.fit_time = None

    # -- fitting -------------------------------------------------------------------------------------------
    @property
    def fitted(self) -> bool:
        return self.height_field is not None

    def _require_fit(self):
        if not self.fitted:
            raise ValueError("SurfaceModel: expected a fitted model, got one without fit()")

    def fit(self, demos) -> "SurfaceModel":
        """Encode the surface, the force field and the orientation data of ``demos``.

        Parameters
        ----------
        demos : a :class:`Demonstration` or a non-empty list of them (world frame, all samples are used).
        """
        t0 = time.perf_counter()
        p, q, f = self._collect(demos)
        (x0, x1), (y0, y1) = bounds = ((float(p[:, 0].min()), float(p[:, 0].max())),
                                       (float(p[:, 1].min()), float(p[:, 1].max())))
        if x1 - x0 <= 1e-9 or y1 - y0 <= 1e-9:
            raise ValueError(f"demos: expected positions spanning an area in x and y, got x in [{x0:.6g}, {x1:.6g}] "
                             f"m and y in [{y0:.6g}, {y1:.6g}] m")
        self._origin = self.origin if self.origin is not None else np.array([x0, y0])
        self._scale = self.scale if self.scale is not None else np.array([1.0 / (x1 - x0), 1.0 / (y1 - y0)])
        self.bounds = bounds
        u, v = self._project(p[:, 0], p[:, 1])
        self._uv_bounds = ((float(u.min()), float(u.max())), (float(v.min()), float(v.max())))
        (u0, u1), (v0, v1) = self._uv_bounds
        cu, cv = np.linspace(u0, u1, self.grid[0]), np.linspace(v0, v1, self.grid[1])
        du, dv = cu[1] - cu[0], cv[1] - cv[0]
        hu, hv = 0.5 / (self.width * du) ** 2, 0.5 / (self.width * dv) ** 2
        w, cond = self._fit_weights(u, v, np.column_stack([p[:, 2], f]), cu, cv, hu, hv)
        w_z, w_f = w[:, 0], w[:, 1]
        for name, w in (("height", w_z), ("force", w_f)):
            if not np.all(np.isfinite(w)):
                raise ValueError(f"weights: the {self.weights!r} fit of the {name} gave non-finite weights "
                                 f"(grid {self.grid}, width {self.width}); try 'least_squares' or a coarser grid")
        shape = self.grid
        self.height_field = KernelField(cu, cv, hu, hv, w_z.reshape(shape))
        self.force_field = KernelField(cu, cv, hu, hv, w_f.reshape(shape))
        self.condition = cond
        self.positions, self.quaternions, self.forces = p, q, f
        self._tree = cKDTree(p)
        self.fit_time = time.perf_counter() - t0
        return self

    @staticmethod
    def _collect(demos):
        if isinstance(demos, Demonstration):
            demos = [demos]
        try:
            demos = list(demos)
        except TypeError:
            raise ValueError(f"demos: expected a Demonstration or a list of them, got {type(demos).__name__}") from None
        if not demos:
            raise ValueError("demos: expected at least one Demonstration, got an empty list")
        for i, d in enumerate(demos):
            if not isinstance(d, Demonstration):
                raise ValueError(f"demos[{i}]: expected a Demonstration, got {type(d).__name__}")
        p = np.concatenate([d.position for d in demos])
        q = np.concatenate([d.quaternion for d in demos])
        f = np.concatenate([d.force for d in demos])
        return p, q, f

    def _fit_weights(self, u, v, z, cu, cv, hu, hv):
        """Weights (n_u n_v, m) for each column of the sample values ``z`` (K, m), and the condition number."""
        psi = _raw_kernels(u, v, cu, cv, hu, hv)
        w0 = _zero_order(psi, z)
        if self.weights == "zero_order":
            return w0, None
        cu_flat, cv_flat = np.repeat(cu, len(cv)), np.tile(cv, len(cu))
        if self.weights == "lwr":
            return np.column_stack([_lwr(psi, u, v, zc, cu_flat, cv_flat, cu[1] - cu[0], cv[1] - cv[0],
                                         self.lwr_ridge) for zc in z.T]), None
        a = KernelField.axis_basis(u, cu, hu)
        b = KernelField.axis_basis(v, cv, hv)
        return _least_squares(_design(a, b), z, w0, self.ridge)

    # -- the XOY frame (eq. 2) -----------------------------------------------------------------------------
    def _project(self, x, y):
        return self._scale[0] * (x - self._origin[0]), self._scale[1] * (y - self._origin[1])

    def to_uv(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Surface parameters ``(u, v)`` of world ``(x, y)`` [m] (eq. 2); arrays broadcast."""
        self._require_fit()
        x, y = np.broadcast_arrays(_finite(x, "x"), _finite(y, "y"))
        return self._project(x, y)

    def from_uv(self, u, v) -> tuple[np.ndarray, np.ndarray]:
        """World ``(x, y)`` [m] of the surface parameters ``(u, v)``."""
        self._require_fit()
        u, v = np.broadcast_arrays(_finite(u, "u"), _finite(v, "v"))
        return u / self._scale[0] + self._origin[0], v / self._scale[1] + self._origin[1]

    def _check_uv(self, u, v, extrapolate: bool, what: str = "u/v"):
        """Flattened (u, v) inside the fitted domain (unless ``extrapolate``), else ValueError naming the point."""
        u, v = np.broadcast_arrays(_finite(u, "u"), _finite(v, "v"))
        shape = u.shape
        u, v = u.ravel(), v.ravel()
        if not extrapolate and len(u):
            (u0, u1), (v0, v1) = self._uv_bounds
            tu, tv = _DOMAIN_TOL * max(1.0, u1 - u0), _DOMAIN_TOL * max(1.0, v1 - v0)
            out = (u < u0 - tu) | (u > u1 + tu) | (v < v0 - tv) | (v > v1 + tv)
            if out.any():
                k = int(np.argmax(out))
                x, y = self.from_uv(u[k], v[k])
                (bx0, bx1), (by0, by1) = self.bounds
                raise ValueError(f"{what}: expected points inside the fitted domain x in [{bx0:.4f}, {bx1:.4f}] m, "
                                 f"y in [{by0:.4f}, {by1:.4f}] m (the demonstrations' bounding box), got "
                                 f"(x, y) = ({float(x):.4f}, {float(y):.4f}) m at index {k} "
                                 f"(pass extrapolate=True to evaluate anyway)")
        return u, v, shape

    # -- queries ---------------------------------------------------------------------------------------------
    def height(self, u, v, *, extrapolate: bool = False) -> np.ndarray:
        """``z = S(u, v)`` [m] (eq. 3) at surface parameters ``(u, v)``; arrays broadcast."""
        self._require_fit()
        u, v, shape = self._check_uv(u, v, extrapolate)
        return self.height_field.value(u, v).reshape(shape)

    def height_at(self, x, y, *, extrapolate: bool = False) -> np.ndarray:
        """``z`` [m] of the encoded surface above world ``(x, y)`` [m]."""
        return self.height(*self.to_uv(x, y), extrapolate=extrapolate)

    def point(self, x, y, *, extrapolate: bool = False) -> np.ndarray:
        """Encoded surface points (..., 3) [m] above world ``(x, y)``."""
        x, y = np.broadcast_arrays(_finite(x, "x"), _finite(y, "y"))
        return np.stack([x, y, self.height_at(x, y, extrapolate=extrapolate)], axis=-1)

    def gradient(self, x, y, *, extrapolate: bool = False) -> np.ndarray:
        """``(dz/dx, dz/dy)`` (..., 2) of the encoded surface (analytic: ``dS/du s_x``, ``dS/dv s_y``)."""
        self._require_fit()
        u, v, shape = self._check_uv(*self.to_uv(x, y), extrapolate)
        g = self.height_field.gradient(u, v) * self._scale[None, :]
        return g.reshape(shape + (2,))

    def normal(self, x, y, *, extrapolate: bool = False) -> np.ndarray:
        """Unit upward normals (..., 3) of the encoded surface at world ``(x, y)``."""
        g = self.gradient(x, y, extrapolate=extrapolate)
        n = np.concatenate([-g, np.ones(g.shape[:-1] + (1,))], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def force(self, x, y, *, extrapolate: bool = False) -> np.ndarray:
        """Encoded normal force [N] at world ``(x, y)``."""
        self._require_fit()
        u, v, shape = self._check_uv(*self.to_uv(x, y), extrapolate)
        return self.force_field.value(u, v).reshape(shape)

    def coverage(self, points) -> np.ndarray:
        """Distance [m] from each of the (K, 3) points to the nearest demonstration sample."""
        self._require_fit()
        pts = _finite(points, "points", 3).reshape(-1, 3)
        return self._tree.query(pts)[0]

    def orientation(self, points, *, radius: float | None = None, fallback: str | None = None) -> np.ndarray:
        """Orientation field (eq. 6-7): the distance-weighted intrinsic mean of nearby demonstrated orientations.

        Parameters
        ----------
        points : (3,) or (K, 3) query points ``y_D`` [m] (on the surface, e.g. from :meth:`point`), or (2,) /
            (K, 2) world ``(x, y)``, lifted onto the encoded surface first.
        radius : ``d`` [m], default the model's ``radius``.
        fallback : ``None`` (default) raises if no demonstration sample lies within ``d`` of a point;
            ``"nearest"`` returns the nearest sample's orientation there instead.

        Returns
        -------
        (4,) or (K, 4) unit quaternions (w >= 0), whatever the signs of the demonstrated ones.
        """
        self._require_fit()
        d = self.radius if radius is None else _positive(radius, "radius", "m")
        if fallback not in (None, "nearest"):
            raise ValueError(f"fallback: expected None or 'nearest', got {fallback!r}")
        pts = _finite(points, "points")
        if pts.ndim not in (1, 2) or pts.shape[-1] not in (2, 3):
            raise ValueError(f"points: expected shape (3,), (K, 3), (2,) or (K, 2), got shape {pts.shape}")
        single = pts.ndim == 1
        pts = pts.reshape(-1, pts.shape[-1])
        if pts.shape[1] == 2:
            pts = self.point(pts[:, 0], pts[:, 1])
        out = np.empty((len(pts), 4))
        neighbours = self._tree.query_ball_point(pts, d)
        for k, idx in enumerate(neighbours):
            idx = np.asarray(idx, dtype=int)
            dist = np.linalg.norm(self.positions[idx] - pts[k], axis=1) if len(idx) else np.empty(0)
            w = (d - dist) / d
            keep = w > 0.0
            if not keep.any():
                near_d, near_i = self._tree.query(pts[k])
                if fallback == "nearest":
                    out[k] = self.quaternions[near_i]
                    continue
                raise ValueError(f"points: no demonstration sample within d = {d:.4g} m of point {k} "
                                 f"({pts[k, 0]:.4f}, {pts[k, 1]:.4f}, {pts[k, 2]:.4f}) m (nearest is "
                                 f"{near_d:.4g} m away); use a larger radius or fallback='nearest'")
            out[k] = quat.weighted_mean(self.quaternions[idx[keep]], w[keep])
        out = np.where(out[:, :1] < 0.0, -out, out)
        return out[0] if single else out

    # -- paths between surface points (eq. 13) ----------------------------------------------------------------
    def _surface_xy(self, point, name: str, tolerance: float) -> np.ndarray:
        p = _finite(point, name).ravel()
        if p.shape not in ((2,), (3,)):
            raise ValueError(f"{name}: expected a surface point (x, y, z) or (x, y) [m], got shape {p.shape}")
        u, v = self._project(p[0], p[1])
        self._check_uv(u, v, False, what=name)
        if len(p) == 3:
            z = float(self.height_field.value(np.atleast_1d(u), np.atleast_1d(v))[0])
            if abs(p[2] - z) > tolerance:
                raise ValueError(f"{name}: expected a point on the encoded surface (within {tolerance:.3g} m), got "
                                 f"z = {p[2]:.5f} m where the surface is at z = {z:.5f} m")
        return p[:2]

    def path(self, A, B, n_points: int | None = None, *, feed_rate: float = 0.02, step: float = 5e-4,
             radius: float | None = None, fallback: str | None = None,
             surface_tolerance: float = 0.005) -> Demonstration:
        """A grinding path from surface point ``A`` to ``B`` (eq. 13), as a :class:`Demonstration`.

        The ``(u, v)`` of the path interpolate linearly between those of ``A`` and ``B`` (``N_u + 1`` points),
        the positions are lifted onto the encoded surface ``S``, the orientations come from the mean field
        (:meth:`orientation`) and the forces from the force field.  Time runs at ``feed_rate`` along the lifted
        path's length, so ``GrindingSkill().fit(path)`` learns it directly.

        Parameters
        ----------
        A, B : (3,) surface points or (2,) world ``(x, y)`` [m], inside the fitted domain; a 3-D point must lie
            within ``surface_tolerance`` [m] of the encoded surface (its z is then replaced by ``S``).
        n_points : number of points ``N_u + 1`` (>= 2); default one every ``step`` [m] of the plan length, at
            least 100.
        feed_rate : tool speed [m/s] along the path used for the time stamps.
        radius, fallback : as in :meth:`orientation`.
        """
        self._require_fit()
        tol = _positive(surface_tolerance, "surface_tolerance", "m")
        a, b = self._surface_xy(A, "A", tol), self._surface_xy(B, "B", tol)
        plan = float(np.linalg.norm(b - a))
        if plan <= 1e-6:
            raise ValueError(f"A/B: expected two distinct surface points, got (x, y) {a.tolist()} and "
                             f"{b.tolist()} ({plan:.3g} m apart)")
        feed = _positive(feed_rate, "feed_rate", "m/s")
        if n_points is None:
            n_points = max(100, int(np.ceil(plan / _positive(step, "step", "m"))) + 1)
        elif isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or n_points < 2:
            raise ValueError(f"n_points: expected an integer >= 2, got {n_points!r}")
        tu = np.linspace(0.0, 1.0, int(n_points))
        xy = (1.0 - tu)[:, None] * a + tu[:, None] * b
        pos = self.point(xy[:, 0], xy[:, 1])
        q = self.orientation(pos, radius=radius, fallback=fallback)
        f = self.force(xy[:, 0], xy[:, 1])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))])
        return Demonstration(s / feed, pos, q, f)

    def coverage_paths(self, n_passes: int = 7, direction: str = "x", *, margin: float = 0.01,
                       alternate: bool = True, **path_options) -> list[Demonstration]:
        """Parallel passes over the fitted area (the paper's a1-a7 along one axis, b1-b6 along the other).

        Parameters
        ----------
        n_passes : number of passes (>= 1), evenly spaced across the domain, ``margin`` [m] inside its edges.
        direction : ``"x"`` (passes along x, stepping in y) or ``"y"``.
        alternate : reverse every other pass (a raster) instead of all running the same way.
        path_options : passed to :meth:`path` (``feed_rate``, ``n_points``, ``radius``, ``fallback``, ...).
        """
        self._require_fit()
        if isinstance(n_passes, bool) or not isinstance(n_passes, (int, np.integer)) or n_passes < 1:
            raise ValueError(f"n_passes: expected an integer >= 1, got {n_passes!r}")
        if direction not in ("x", "y"):
            raise ValueError(f"direction: expected 'x' or 'y', got {direction!r}")
        if not isinstance(margin, (int, float, np.floating)) or not np.isfinite(margin) or margin < 0.0:
            raise ValueError(f"margin: expected a finite number >= 0 m, got {margin!r}")
        (x0, x1), (y0, y1) = self.bounds
        if 2 * margin >= min(x1 - x0, y1 - y0):
            raise ValueError(f"margin: expected less than half the domain's smaller side "
                             f"({0.5 * min(x1 - x0, y1 - y0):.4g} m), got {margin}")
        xs, ys = (x0 + margin, x1 - margin), (y0 + margin, y1 - margin)
        along, across = (xs, ys) if direction == "x" else (ys, xs)
        offsets = np.linspace(*across, int(n_passes)) if n_passes > 1 else [0.5 * (across[0] + across[1])]
        out = []
        for k, c in enumerate(offsets):
            s0, s1 = along if not (alternate and k % 2) else along[::-1]
            A, B = ((s0, c), (s1, c)) if direction == "x" else ((c, s0), (c, s1))
            out.append(self.path(A, B, **path_options))
        return out
