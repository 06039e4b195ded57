"""Smoothing a demonstration: a Gaussian low-pass of fixed *duration* that keeps the ends and their trends.

:func:`smooth` filters position, orientation and force alike, so the same recording sampled at 100 Hz or 1 kHz is
smoothed alike (sensor noise would otherwise inflate path lengths with the sampling rate);
:func:`smoothing_for_speed` shortens the duration where a fast motion would be rounded.  Each returns new data and
never modifies its input.
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d

from . import quaternion as quat
from .demonstration import Demonstration

__all__ = ["smooth", "smoothing_for_speed", "smooth_for_speed", "smooth_keep_ends"]


def smooth(demo: Demonstration, time_constant: float = 0.05) -> Demonstration:
    """Low-pass a demonstration with a Gaussian of standard deviation ``time_constant`` seconds.

    Position and force are filtered componentwise; the sign-continuous quaternion is filtered componentwise and
    renormalized (for the small spread within one kernel this equals the intrinsic mean to well below 0.01 deg).
    Non-uniform sampling is first interpolated to the median step.  Ends are padded by point reflection about a
    least-squares line through the samples within four kernel widths of the end (:func:`smooth_keep_ends`), so an
    end keeps its position *and* its trend: a motion that ends at rest keeps its end point averaged over the
    kernel like every other sample, and one that is still moving at the end is not pulled back along its path
    (mirror padding moved such an end by about 0.7 x speed x time_constant, e.g. 2 deg on R-LASA's Zshape).  An end
    that curves within that window still moves (up to 1.4 deg on R-LASA's Sshape, which turns at 21 deg/s in its
    last 50 ms): smoothing is for noisy recordings; for clean data use ``time_constant = 0``.
    ``time_constant = 0`` returns the input.
    """
    if not np.isfinite(time_constant) or time_constant < 0.0:
        raise ValueError(f"time_constant: expected a finite value >= 0 s, got {time_constant}")
    if time_constant == 0.0:
        return demo
    t = demo.t
    dt = float(np.median(np.diff(t)))
    uniform = np.allclose(np.diff(t), dt, rtol=1e-6, atol=1e-12)
    if uniform:
        tt, p, q, f = t, demo.position, demo.quaternion, demo.force
    else:
        tt = np.arange(t[0], t[-1] + 0.5 * dt, dt)
        tt = tt[tt <= t[-1]]
        p = np.column_stack([np.interp(tt, t, demo.position[:, i]) for i in range(3)])
        q = quat.normalize(np.column_stack([np.interp(tt, t, demo.quaternion[:, i]) for i in range(4)]))
        f = np.interp(tt, t, demo.force)
    width = time_constant / dt
    p = smooth_keep_ends(p, width, fit_ends=True)
    q = quat.normalize(smooth_keep_ends(q, width, fit_ends=True))
    f = smooth_keep_ends(f, width, fit_ends=True)
    return Demonstration(tt, p, q, f)


def smoothing_for_speed(demo: Demonstration, time_constant: float, max_length: float | None) -> float:
    """The time constant [s] :func:`smooth` should use on ``demo``: ``time_constant``, reduced where needed so that
    the fast part of the motion (the 95th percentile of its speed after smoothing with ``time_constant``) is not
    averaged over more than ``max_length`` [m] of path.

    A fixed duration suits a slow, noisy recording (50 ms at 20 mm/s averages over 1 mm); on a fast one it rounds
    every turn and reversal (50 ms at 0.5 m/s averages over 25 mm).  ``max_length=None`` keeps ``time_constant``.
    """
    return smooth_for_speed(demo, time_constant, max_length)[1]


def smooth_for_speed(demo: Demonstration, time_constant: float,
                     max_length: float | None) -> tuple[Demonstration, float]:
    """``demo`` smoothed at :func:`smoothing_for_speed`'s time constant, and that time constant."""
    if not np.isfinite(time_constant) or time_constant < 0.0:
        raise ValueError(f"time_constant: expected a finite value >= 0 s, got {time_constant}")
    sm = smooth(demo, time_constant)
    if max_length is None or time_constant == 0.0:
        return sm, float(time_constant)
    if not np.isfinite(max_length) or max_length <= 0.0:
        raise ValueError(f"max_length: expected a finite length > 0 m or None, got {max_length}")
    speed = np.linalg.norm(np.diff(sm.position, axis=0), axis=1) / np.diff(sm.t)
    fast = float(np.percentile(speed, 95))
    if fast * time_constant <= max_length:
        return sm, float(time_constant)
    tc = float(max_length / fast)
    return smooth(demo, tc), tc


def _end_value(x: np.ndarray, m: int) -> np.ndarray:
    """Value at index 0 of the least-squares line through ``x[:m]`` (per column).

    A line, not a higher-order fit: it averages the end sample's noise best (a quadratic fails the 2e-5 m end
    accuracy on a 1 kHz line with 5e-5 m noise); the price is a bias where the motion curves within the window.
    """
    k = np.arange(m, dtype=float)
    kc = k - k.mean()
    slope = np.tensordot(kc, x[:m] - x[:m].mean(axis=0), axes=(0, 0)) / float(kc @ kc)
    return x[:m].mean(axis=0) - slope * k.mean()


def smooth_keep_ends(x: np.ndarray, width: float, fit_ends: bool = False) -> np.ndarray:
    """Gaussian filter along axis 0 that keeps the end values and linear trends at the ends.

    The ends are padded by point reflection (``2 x_0 - x_k``), so a ramp, which is what any coordinate looks like
    near the ends when sampled in path length, is not pulled inwards (edge padding would shift the end points
    by about 0.4 x width x step).  With ``fit_ends`` the reflection centre is not the raw end sample but the
    least-squares line through the samples within four kernel widths of it, so noise on the end sample is averaged
    away like everywhere else (for noisy recordings).
    """
    n = len(x)
    pad = min(int(4.0 * width + 0.5) + 1, n - 1)
    if pad < 1:
        return x
    x0, x1 = x[:1], x[-1:]
    if fit_ends:
        m = min(max(int(4.0 * width) + 2, 3), n)
        x0 = _end_value(x, m)[None]
        x1 = _end_value(x[::-1], m)[None]
    # Odd reflection about the end samples (2 x[0] - x[k]), then moved to reflect about x0 / x1 instead.
    xp = np.pad(x, [(pad, pad)] + [(0, 0)] * (x.ndim - 1), mode="reflect", reflect_type="odd")
    if fit_ends:
        xp[:pad] += 2.0 * (x0 - x[:1])
        xp[pad + n:] += 2.0 * (x1 - x[-1:])
    return gaussian_filter1d(xp, width, axis=0, mode="nearest")[pad:pad + n]
