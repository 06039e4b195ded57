"""Pass spacing for a sanding disc whose overlapping passes dose the coating evenly (numpy, no Drake).

A flat disc of radius R pressing uniformly and spinning much faster than it is fed slides at ``omega r`` at a
distance r from its axis, so one straight pass doses a point at lateral offset y from its line with

    D(y) = (p omega / v_feed) int sqrt(x^2 + y^2) dx   over |x| <= sqrt(R^2 - y^2)

(:func:`pass_dose_profile`, per unit of ``p omega / v_feed``).  Parallel passes s apart sum to a dose that ripples
across them by an amount that depends on s/R, not monotonically (:func:`lattice_ripple`); a planner picks the
spacing where the sum is flat.  :func:`flattest_spacing` walks from a given spacing down the ripple to its nearest
local minimum: the plan's spacing moved as little as possible to where its passes add up evenly.
"""
from __future__ import annotations

import numpy as np

__all__ = ["pass_dose_profile", "lattice_ripple", "flattest_spacing"]


def _check(value, name: str) -> float:
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ValueError(f"{name}: expected a finite length > 0 m, got {value!r}")
    return v


def pass_dose_profile(y, radius: float, n: int = 801) -> np.ndarray:
    """One pass's dose at lateral offsets ``y`` [m] from its line (see the module docstring), [m^2] per unit of
    ``p omega / v_feed``; zero beyond the disc's ``radius``."""
    radius = _check(radius, "radius")
    y = np.abs(np.atleast_1d(np.asarray(y, dtype=float)))
    if not np.all(np.isfinite(y)):
        raise ValueError("y: expected finite offsets [m]")
    c = np.sqrt(np.clip(radius * radius - y * y, 0.0, None))
    x = np.linspace(-1.0, 1.0, n)[:, None] * c
    return np.trapezoid(np.sqrt(x * x + y * y), x, axis=0)


def lattice_ripple(spacing: float, radius: float) -> float:
    """(max - min) / mean of the dose summed over infinitely many parallel passes ``spacing`` [m] apart."""
    spacing, radius = _check(spacing, "spacing"), _check(radius, "radius")
    y = np.linspace(0.0, spacing, 201)
    k = np.arange(-int(radius / spacing) - 2, int(radius / spacing) + 3)
    tot = pass_dose_profile((y[:, None] - k[None, :] * spacing).ravel(), radius).reshape(len(y), len(k)).sum(axis=1)
    return float(np.ptp(tot) / tot.mean())


def flattest_spacing(radius: float, near: float, step: float = 2.5e-4) -> float:
    """The spacing [m] at the local minimum of :func:`lattice_ripple` reached from ``near`` by walking downhill in
    steps of ``step`` [m] (``near`` itself if it is one)."""
    radius, near, step = _check(radius, "radius"), _check(near, "near"), _check(step, "step")
    if near >= 2.0 * radius:
        raise ValueError(f"near: expected a spacing below the disc's diameter {2 * radius} m (passes that overlap), "
                         f"got {near}")
    s, r = near, lattice_ripple(near, radius)
    direction = -1.0 if lattice_ripple(near - step, radius) < min(r, lattice_ripple(near + step, radius)) else 1.0
    while step < s + direction * step < 2.0 * radius:
        r_next = lattice_ripple(s + direction * step, radius)
        if r_next >= r:
            break
        s, r = s + direction * step, r_next
    return s
