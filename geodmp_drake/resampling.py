"""Resampling a demonstration at equal steps of pose-path length (the phase of :mod:`geodmp_drake.phase`).

:func:`resample_by_length` drops the samples where the pose does not advance (pauses) and resamples the motion at
equal steps of the pose-path length, optionally with a time term at the motion's reversals; it keeps the
demonstration's timing as ``t(sigma)`` for replay on the demonstrator's own timing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quaternion as quat
from .demonstration import Demonstration
from .phase import pose_path_length
from .reversals import find_reversals, reversal_weight
from .smoothing import smooth_keep_ends

__all__ = ["LengthSamples", "resample_by_length"]


@dataclass(frozen=True)
class LengthSamples:
    """A motion sampled at ``M`` equal steps of the normalized pose-path length ``sigma`` in [0, 1].

    Attributes
    ----------
    sigma : (M,) equally spaced from 0 to 1.
    position, quaternion, force : the motion at ``sigma``.
    t : (M,) the demonstration's time at ``sigma`` (pauses removed: ``t`` jumps across them).
    length : total pose-path length [m] (with rotations counted as ``length_scale * angle``).
    arc_length : total translation arc length [m]; geodesic_length : total rotation angle [rad].
    length_scale : the metre-per-radian weight used.
    duration : demonstration duration [s] including pauses.
    reversals : the reversals the metric's time term was added at (:mod:`geodmp_drake.reversals`).
    pose_fraction : (M,) the share of the metric's step at ``sigma`` that is the demonstration's pose-path length,
        or None where the metric is the pose-path length throughout (the execution then bounds the acceleration on
        ``sigma``; otherwise along the command's pose path, :meth:`geodmp_drake.skill.GrindingSkill.execute`).
    """

    sigma: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    force: np.ndarray
    t: np.ndarray
    length: float
    arc_length: float
    geodesic_length: float
    length_scale: float
    duration: float
    reversals: tuple = ()
    pose_fraction: np.ndarray | None = None


def resample_by_length(demo: Demonstration, n_samples: int = 2000, *, length_scale: float = 0.1,
                       pause_fraction: float = 0.05, speed_floor: float = 0.0,
                       reversal_floor: float = 0.0) -> LengthSamples:
    """Resample ``demo`` at ``n_samples`` equal steps of pose-path length (see :mod:`geodmp_drake.phase`).

    Pauses are removed first: samples whose pose speed is below ``pause_fraction`` times the median moving
    speed do not advance the path and are dropped (their time is kept in ``t``, which jumps across a pause).
    Position and force are interpolated linearly in length, orientation by slerp, and the result is smoothed
    over a few samples in length so the second derivatives the primitives learn from are not polluted by the
    corners of the interpolation.  Smooth noisy recordings with :func:`smooth` first.

    ``speed_floor`` adds a time term to the metric everywhere, ``reversal_floor`` only at the reversals of the
    motion (:func:`~geodmp_drake.reversals.find_reversals`, weighted by their window; ``reversals`` lists them):
    ``ds^2 = |dp|^2 + l^2 dtheta^2 + (c dt)^2``, ``c`` the larger of the two times the median moving speed.  With
    neither (or no reversal found) the phase is the pure pose-path length, bit for bit.

    Raises ``ValueError`` if the path has zero length.
    """
    if int(n_samples) != n_samples or n_samples < 10:
        raise ValueError(f"n_samples: expected an integer >= 10, got {n_samples}")
    if not np.isfinite(length_scale) or length_scale <= 0.0:
        raise ValueError(f"length_scale: expected a finite value > 0 m/rad, got {length_scale}")
    if not 0.0 <= pause_fraction < 1.0:
        raise ValueError(f"pause_fraction: expected a value in [0, 1), got {pause_fraction}")
    if not np.isfinite(speed_floor) or speed_floor < 0.0:
        raise ValueError(f"speed_floor: expected a finite fraction >= 0, got {speed_floor}")
    if not np.isfinite(reversal_floor) or reversal_floor < 0.0:
        raise ValueError(f"reversal_floor: expected a finite fraction >= 0, got {reversal_floor}")
    n_samples = int(n_samples)
    p, q, f, t = demo.position, demo.quaternion, demo.force, demo.t
    ds = np.diff(pose_path_length(p, q, length_scale))
    total = float(ds.sum())
    scale = max(float(np.ptp(p, axis=0).max()), length_scale * np.pi)
    if total <= 1e-9 * scale or total <= 1e-12:
        raise ValueError(f"position/quaternion: expected a path that moves, got a path of length {total:.3g} m")
    speed = ds / np.diff(t)
    moving = speed > 1e-12 * scale
    threshold = pause_fraction * float(np.median(speed[moving])) if moving.any() else 0.0
    step_keep = speed > threshold
    # Both end samples are kept, so a motion that slows to rest still ends at its last pose (and time); the
    # length is that of the kept polyline, so dropped slow steps are bridged by their chord, not lost.
    found = tuple(find_reversals(t, p)) if reversal_floor > 0.0 and moving.any() else ()
    keep = np.concatenate([[True], step_keep])
    keep[-1] = True
    p, q, f, t = p[keep], q[keep], f[keep], t[keep]
    s = pose_path_length(p, q, length_scale)
    step_fraction = None
    if (speed_floor > 0.0 or found) and moving.any():
        # A time term in the metric: ds^2 = |dp|^2 + l^2 dtheta^2 + (c dt)^2 with c = the floor x the median
        # moving speed.  A bridged pause counts one median sample step of time, not its duration.
        w = reversal_weight(t, found)
        c = float(np.median(speed[moving])) * np.maximum(speed_floor, reversal_floor * 0.5 * (w[1:] + w[:-1]))
        dt = np.minimum(np.diff(t), float(np.median(np.diff(demo.t))))
        ds_pose = np.diff(s)
        ds_metric = np.hypot(ds_pose, c * dt)
        s = np.concatenate([[0.0], np.cumsum(ds_metric)])
        step_fraction = np.where(ds_metric > 0.0, ds_pose / np.where(ds_metric > 0.0, ds_metric, 1.0), 1.0)
    if s[-1] <= 0.0:
        raise ValueError("position/quaternion: expected a path that moves, got no moving samples")
    sigma_k = s / s[-1]
    sigma = np.linspace(0.0, 1.0, n_samples)
    idx = np.clip(np.searchsorted(sigma_k, sigma, side="right") - 1, 0, len(sigma_k) - 2)
    span = sigma_k[idx + 1] - sigma_k[idx]
    # A zero-length interval (the end sample after an exact rest) resolves to its later sample: time runs on.
    frac = np.clip(np.where(span > 0.0, (sigma - sigma_k[idx]) / np.where(span > 0.0, span, 1.0), 1.0), 0.0, 1.0)
    pos = p[idx] + frac[:, None] * (p[idx + 1] - p[idx])
    qs = quat.slerp(q[idx], q[idx + 1], frac)
    fs = f[idx] + frac * (f[idx + 1] - f[idx])
    ts = t[idx] + frac * (t[idx + 1] - t[idx])
    # how much of each metric step is pose-path length (1 where the time term is zero)
    fraction = None if step_fraction is None else step_fraction[idx]
    # Light smoothing in length removes the kinks of piecewise-linear interpolation (width ~ one input step).
    width = max(1.0, 0.5 * n_samples / len(sigma_k))
    pos = smooth_keep_ends(pos, width)
    qs = quat.normalize(smooth_keep_ends(quat.make_continuous(qs), width))
    fs = smooth_keep_ends(fs, width)
    arc = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    geo = float(quat.distance(q[1:], q[:-1]).sum())
    return LengthSamples(sigma=sigma, position=pos, quaternion=qs, force=fs, t=ts, length=float(s[-1]),
                         arc_length=arc, geodesic_length=geo, length_scale=float(length_scale),
                         duration=demo.duration, reversals=found, pose_fraction=fraction)
