"""Reversals of a demonstrated motion: where the tool slows down and comes back the way it came.

In arc length a reversal is a curvature singularity (the path's direction flips within a vanishing length), a spike
no set of Gaussian bases represents; a time phase passes it smoothly.  :func:`find_reversals` finds them so that
:func:`~geodmp_drake.resampling.resample_by_length` can add a time term to the phase's metric there and nowhere
else (a slow-down that keeps its direction, such as an approach to a pause, keeps the pure pose-path length).

A *slow stretch* is a maximal run of samples whose translation speed is below ``level`` x the median moving speed;
it is a reversal when samples move faster on both sides of it and the chord travelled just before it (over the
stretch's own duration, at least one sample) and the chord just after it point more than ``min_turn_deg`` apart.
The reversal's window reaches from the fastest sample since the previous slow stretch to the fastest sample before
the next one; :func:`reversal_weight` is 1 over the slow stretch and falls to 0 at the window's ends along a
quintic smoothstep (continuous with two derivatives), so the metric bends smoothly into and out of the time term.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import finite_array

__all__ = ["Reversal", "find_reversals", "reversal_weight"]


@dataclass(frozen=True)
class Reversal:
    """One reversal: its window ``[start, end]`` [s], the slow stretch ``[slow_start, slow_end]`` [s] inside it, the
    time of its speed minimum ``at`` [s] and the turn of the direction of motion across it ``turn_deg``."""

    start: float
    slow_start: float
    at: float
    slow_end: float
    end: float
    turn_deg: float


def _check(t, position, level: float, min_turn_deg: float):
    t = finite_array(t, "t", (None,))
    p = finite_array(position, "position", (len(t), 3))
    if len(t) < 3:
        raise ValueError(f"t: expected at least 3 samples, got {len(t)}")
    if np.any(np.diff(t) <= 0.0):
        k = int(np.argmax(np.diff(t) <= 0.0))
        raise ValueError(f"t: expected strictly increasing times, got t[{k + 1}] = {t[k + 1]} after {t[k]}")
    if not np.isfinite(level) or not 0.0 < level < 1.0:
        raise ValueError(f"level: expected a fraction of the median moving speed in (0, 1), got {level}")
    if not np.isfinite(min_turn_deg) or not 0.0 < min_turn_deg < 180.0:
        raise ValueError(f"min_turn_deg: expected an angle in (0, 180) deg, got {min_turn_deg}")
    return t, p


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[i0, i1]`` (inclusive) of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def find_reversals(t, position, *, level: float = 0.5, min_turn_deg: float = 90.0) -> list[Reversal]:
    """The reversals of the translation ``position (K, 3)`` sampled at times ``t (K,)`` (see the module)."""
    t, p = _check(t, position, level, min_turn_deg)
    step = np.linalg.norm(np.diff(p, axis=0), axis=1)
    scale = max(float(np.ptp(p, axis=0).max()), 1e-12)
    speed_steps = step / np.diff(t)
    moving = speed_steps > 1e-12 * scale / max(float(np.median(np.diff(t))), 1e-300)
    if not moving.any():
        return []
    # speed at each sample: the mean of the steps on either side
    speed = np.concatenate([[speed_steps[0]], 0.5 * (speed_steps[1:] + speed_steps[:-1]), [speed_steps[-1]]])
    slow = _runs(speed < level * float(np.median(speed_steps[moving])))
    found = []
    for j, (i0, i1) in enumerate(slow):
        if i0 == 0 or i1 == len(t) - 1:
            continue  # the motion's start or end: no direction on one side
        span = max(t[i1] - t[i0], t[i0] - t[i0 - 1], t[i1 + 1] - t[i1])
        a = int(np.searchsorted(t, t[i0] - span, side="right")) - 1
        b = int(np.searchsorted(t, t[i1] + span, side="left"))
        before, after = p[i0] - p[max(a, 0)], p[min(b, len(t) - 1)] - p[i1]
        nb, na = float(np.linalg.norm(before)), float(np.linalg.norm(after))
        if nb <= 0.0 or na <= 0.0:
            continue
        turn = float(np.rad2deg(np.arccos(np.clip(before @ after / (nb * na), -1.0, 1.0))))
        if turn <= min_turn_deg:
            continue
        lo = slow[j - 1][1] + 1 if j > 0 else 0
        hi = slow[j + 1][0] - 1 if j + 1 < len(slow) else len(t) - 1
        first = lo + int(np.argmax(speed[lo:i0]))
        last = i1 + 1 + int(np.argmax(speed[i1 + 1:hi + 1]))
        at = i0 + int(np.argmin(speed[i0:i1 + 1]))
        found.append(Reversal(float(t[first]), float(t[i0]), float(t[at]), float(t[i1]), float(t[last]), turn))
    return found


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


def reversal_weight(t, reversals: list[Reversal]) -> np.ndarray:
    """Weight (K,) in [0, 1] of the time term at times ``t``: the largest over ``reversals`` (0 without any)."""
    t = finite_array(t, "t", (None,))
    w = np.zeros(len(t))
    for r in reversals:
        if not isinstance(r, Reversal):
            raise ValueError(f"reversals: expected Reversal entries, got {type(r).__name__}")
        rise = _smoothstep((t - r.start) / max(r.slow_start - r.start, 1e-300))
        fall = _smoothstep((r.end - t) / max(r.end - r.slow_end, 1e-300))
        inside = (t >= r.start) & (t <= r.end)
        w = np.maximum(w, np.where(inside, np.minimum(rise, fall), 0.0))
    return w
