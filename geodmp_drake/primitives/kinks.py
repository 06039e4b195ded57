"""Kinks in a demonstrated rotation: where its rate along the phase jumps, and forcing-term features that follow one.

A tool that turns along a curve and then runs straight on (the chamfer's half circle meeting a leg) turns at a rate
``eta = dq/dsigma`` that jumps at the junction: the orientation has a kink there.  The low-pass of the
demonstration rounds the jump into a narrow ramp, narrower than the spacing of the forcing term's Gaussians, and
the transformation system turns it into a narrow bump of ``deta`` plus a step of ``alpha_z eta`` in the forcing
target ``deta - alpha_z (beta_z e - eta)``: Gaussians of the basis spacing round it again, and the primitive cuts
the corner.

:func:`detect_kinks` finds such jumps in the rate of a uniformly sampled rotation: the difference between the
mean rate just after and just before each sample, over a window of an eighth of the basis spacing, compared with
its median along the motion (how fast the rate changes anyway: smooth turning, wobble, noise) and with the
motion's typical rate.  A smooth change of rate gives a difference proportional to the window; a jump gives the
jump itself whatever the window, so a jump stands out by a large factor where a smooth change does not.  Each kink
found gets a centre, from the ramp ``J Phi((u - c) / w)`` (``Phi`` the normal CDF) fitted to the rate around
it, and a width of at least a quarter of the basis spacing: the low-passed demonstration's ramp is narrower still,
and a command that follows it that closely turned the tool fast enough at the chamfer's junctions for the Drake
run's measured tool speed to ripple by more than the feed tolerance (the wider column keeps nearly all of the fit's
gain; the README has the numbers).

:class:`Kinks` turns each into one extra column of the forcing term's design: the forcing target of that ramp
itself, ``d/du + alpha_z`` applied to ``Phi((u - c) / w)``, i.e. ``N(u; c, w) + alpha_z Phi((u - c) / w)`` (``N`` the
normal density), whose least-squares weight is the jump ``J`` (one per rotation axis); multiplied by the phase ``x``
like the Gaussians (so the forcing term still decays to the goal).  A primitive with ``K`` kinks uses
``n_basis - K`` Gaussians: the total number of basis functions stays ``n_basis``.  Two free columns per kink (the
bump and the step apart) were measured worse on the chamfer (they take two Gaussians and fit the noise at the
kink).  The command stays continuous across a kink: the feature only shapes the forcing term, which the
transformation system integrates twice into ``q``; the rate ``eta`` follows the demonstrated ramp, bounded by the
demonstration's own rates on both sides.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import erf

from .validation import check_grid

__all__ = ["Kinks", "detect_kinks", "NO_KINKS"]

# A jump in rate counts as a kink when it is this many times the median rate difference along the motion ...
KINK_RATIO = 8.0
# ... and at least this fraction of the motion's typical (95th percentile) rate.
KINK_FRACTION = 0.25
# The width of a kink's column, as a fraction of the basis spacing (see detect_kinks).
KINK_WIDTH = 0.25


@dataclass(frozen=True)
class Kinks:
    """Kinks at ``center`` (K,) with ramp widths ``width`` (K,), both in units of the phase ``u`` in [0, 1], for a
    transformation system with gain ``alpha_z``."""

    center: np.ndarray
    width: np.ndarray
    alpha_z: float = 25.0

    def __post_init__(self):
        c = np.asarray(self.center, dtype=float).reshape(-1)
        w = np.asarray(self.width, dtype=float).reshape(-1)
        if c.shape != w.shape or not (np.all(np.isfinite(c)) and np.all(np.isfinite(w))):
            raise ValueError(f"kinks: expected finite centres and widths of one length, got {c.shape} and {w.shape}")
        if np.any(w <= 0.0):
            raise ValueError(f"kinks.width: expected widths > 0, got {w}")
        if not np.isfinite(self.alpha_z) or self.alpha_z <= 0.0:
            raise ValueError(f"kinks.alpha_z: expected a finite gain > 0, got {self.alpha_z}")
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "width", w)

    def __len__(self) -> int:
        return len(self.center)

    @property
    def n_features(self) -> int:
        return len(self.center)

    def fit(self, design: np.ndarray, target, n_gaussians: int, ridge: float) -> np.ndarray:
        """Least-squares weights of ``design`` (Gaussians' columns first, then these kinks'), the ridge scaled by
        the Gaussians' block alone, as without kinks (a kink column is far larger than a Gaussian)."""
        ata = design.T @ design
        lam = ridge * max(float(np.trace(ata[:n_gaussians, :n_gaussians])), 1e-300)
        return np.linalg.solve(ata + lam * np.eye(len(ata)), design.T @ np.asarray(target, dtype=float))

    def features(self, u) -> np.ndarray:
        """The ramps' forcing columns (len(u), K) at ``u``: ``N(u; c, w) + alpha_z Phi((u - c) / w)``."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        d = (u[:, None] - self.center[None, :]) / self.width[None, :]
        density = np.exp(-0.5 * d * d) / (np.sqrt(2.0 * np.pi) * self.width[None, :])
        return density + self.alpha_z * 0.5 * (1.0 + erf(d / np.sqrt(2.0)))


NO_KINKS = Kinks(np.zeros(0), np.zeros(0))


def _window_means(rate: np.ndarray, h: int):
    """Mean of ``rate`` over the ``h`` samples after and before each sample k in [h, K - h)."""
    c = np.concatenate([np.zeros((1, rate.shape[1])), np.cumsum(rate, axis=0)], axis=0)
    k = np.arange(h, len(rate) - h + 1)
    return k, (c[k + h] - c[k]) / h, (c[k] - c[k - h]) / h


def _ramp_fit(u: np.ndarray, rate: np.ndarray, center: float, width: float) -> float:
    """Residual of ``rate`` ~ a + b (u - c) + J Phi((u - c) / w) (least squares, every column alike)."""
    d = u - center
    a = np.column_stack([np.ones_like(u), d, 0.5 * (1.0 + erf(d / (np.sqrt(2.0) * width)))])
    ata = a.T @ a
    coef = np.linalg.solve(ata + 1e-12 * np.trace(ata) * np.eye(3), a.T @ rate)
    return float(np.sum((a @ coef - rate) ** 2))


def _vertex(r3: np.ndarray) -> float:
    """Offset (in grid steps, within +-0.5) of the minimum of the parabola through three equally spaced values."""
    den = r3[0] - 2.0 * r3[1] + r3[2]
    return float(np.clip(0.5 * (r3[0] - r3[2]) / den, -0.5, 0.5)) if den > 0.0 else 0.0


def detect_kinks(u: np.ndarray, rate: np.ndarray, n_basis: int, alpha_z: float = 25.0,
                 max_kinks: int | None = None) -> Kinks:
    """Kinks of a motion whose rate along the uniform grid ``u`` (K,) is ``rate`` (K, D).

    At most ``max_kinks`` (default ``(n_basis - 10) // 10``: each kink takes one of the ``n_basis`` basis
    functions, and below 20 of them every Gaussian is needed for the rest of the motion), the strongest first, at
    least a basis spacing apart and from either end (where a motion starting or stopping changes its rate fast: that
    is the end's business, the convergence blend's at the goal, not a junction between two parts of the motion);
    none when the rate changes smoothly at the basis resolution.  Widths: the fitted ramp's, but at least
    ``KINK_WIDTH`` x the basis spacing.
    """
    if int(n_basis) != n_basis or n_basis < 2:
        raise ValueError(f"n_basis: expected an integer >= 2, got {n_basis}")
    u = check_grid(u, "u", 2)
    rate = np.asarray(rate, dtype=float)
    if rate.ndim == 1:
        rate = rate[:, None]
    if rate.shape[0] != len(u) or not np.all(np.isfinite(rate)):
        raise ValueError(f"rate: expected finite values of shape ({len(u)}, D), got shape {rate.shape}")
    max_kinks = (n_basis - 10) // 10 if max_kinks is None else int(max_kinks)
    du = float(u[1] - u[0])
    spacing = 1.0 / (n_basis - 1)
    h = int(round(0.125 * spacing / du))
    if max_kinks < 1 or h < 2 or len(u) < 8 * h:
        return NO_KINKS
    k, after, before = _window_means(rate, h)
    jump = np.linalg.norm(after - before, axis=1)
    typical = float(np.percentile(np.linalg.norm(rate, axis=1), 95))
    threshold = max(KINK_RATIO * float(np.median(jump)), KINK_FRACTION * typical)
    if not threshold > 0.0:
        return NO_KINKS
    sep = int(round(spacing / du))
    centers = []
    for i in np.argsort(-jump, kind="stable"):
        if jump[i] < threshold or len(centers) >= max_kinks:
            break
        if k[i] < sep or k[i] > len(u) - 1 - sep or any(abs(k[i] - j) < sep for j in centers):
            continue  # within a basis spacing of an end (where the motion starts or stops), or of a kink found
        centers.append(int(k[i]))
    out_c, out_w = [], []
    for j in centers:
        lo, hi = max(j - 3 * h, 0), min(j + 3 * h, len(u))
        uu, rr = u[lo:hi], rate[lo:hi]
        cs = u[max(j - h // 2, 0):j + h // 2 + 1:max(h // 4, 1)]
        lw = np.linspace(0.0, np.log(h), 6)  # log(width / du)
        r = np.array([[_ramp_fit(uu, rr, c, du * np.exp(x)) for x in lw] for c in cs])
        i, m = np.unravel_index(int(np.argmin(r)), r.shape)
        # refined off the grid by a parabola through the best value and its neighbours along each axis (the fit is
        # sensitive to both at the scale of one sample, so a recording at another rate would otherwise land on
        # other grid values); kept only if it fits at least as well
        c = cs[i] + _vertex(r[i - 1:i + 2, m]) * (cs[1] - cs[0]) if 0 < i < len(cs) - 1 else cs[i]
        x = lw[m] + _vertex(r[i, m - 1:m + 2]) * (lw[1] - lw[0]) if 0 < m < len(lw) - 1 else lw[m]
        c, w = float(c), float(du * np.exp(x))
        if not _ramp_fit(uu, rr, c, w) <= r[i, m]:
            c, w = float(cs[i]), float(du * np.exp(lw[m]))
        out_c.append(c)
        out_w.append(max(w, KINK_WIDTH * spacing))
    order = np.argsort(out_c)
    return Kinks(np.asarray(out_c)[order], np.asarray(out_w)[order], alpha_z)
