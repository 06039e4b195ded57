"""Demonstrations: a grinding motion recorded as time, TCP position, TCP orientation and normal force.

A :class:`Demonstration` holds ``t (K,)`` in seconds, ``position (K, 3)`` in metres, ``quaternion (K, 4)``
(w, x, y, z) and ``force (K,)`` in newtons, validated on construction.  CSV files use the header
``t,x,y,z,qw,qx,qy,qz,f``; an optional integer ``demo`` column holds several demonstrations in one file.

The preprocessing the method needs (each function returns new data and never modifies its input):

* :func:`smooth` low-passes position, orientation and force with a Gaussian of fixed *duration*, so the same
  recording sampled at 100 Hz or 1 kHz is smoothed alike (sensor noise would otherwise inflate path lengths
  with the sampling rate).
* :func:`resample_by_length` drops the samples where the pose does not advance (pauses), and resamples the
  motion at equal steps of the pose-path length of :mod:`geodmp_drake.phase`; it keeps the demonstration's
  timing as ``t(sigma)`` for replay on the demonstrator's own timing.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

from . import quaternion as quat
from .phase import pose_path_length
from .reversals import find_reversals, reversal_weight
from .validation import finite_array

__all__ = ["Demonstration", "LengthSamples", "read_csv", "write_csv", "smooth", "smoothing_for_speed",
           "smooth_for_speed", "resample_by_length"]

CSV_COLUMNS = ["t", "x", "y", "z", "qw", "qx", "qy", "qz", "f"]


def _finite_array(value, name: str, shape_tail: tuple[int, ...]) -> np.ndarray:
    return finite_array(value, name, (None, *shape_tail))


@dataclass(frozen=True)
class Demonstration:
    """One demonstrated (or generated) grinding motion.

    Parameters
    ----------
    t : (K,) strictly increasing times [s].
    position : (K, 3) TCP positions [m].
    quaternion : (K, 4) TCP orientations (w, x, y, z); normalized on construction (deviations above 1e-2
        from unit norm are refused) and made sign-continuous.
    force : (K,) normal force [N]; zeros if omitted.
    """

    t: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    force: np.ndarray = field(default=None)

    def __post_init__(self):
        t = _finite_array(self.t, "t", ())
        k = len(t)
        if k < 2:
            raise ValueError(f"t: expected at least 2 samples, got {k}")
        dt = np.diff(t)
        if np.any(dt <= 0.0):
            i = int(np.argmax(dt <= 0.0))
            raise ValueError(f"t: expected strictly increasing times, got t[{i}] = {t[i]} and t[{i + 1}] = {t[i + 1]}")
        p = _finite_array(self.position, "position", (3,))
        q = quat.as_quaternions(self.quaternion, "quaternion")
        if q.ndim != 2:
            raise ValueError(f"quaternion: expected shape (K, 4), got shape {q.shape}")
        f = np.zeros(k) if self.force is None else _finite_array(self.force, "force", ())
        for name, arr in (("position", p), ("quaternion", q), ("force", f)):
            if len(arr) != k:
                raise ValueError(f"{name}: expected {k} rows (one per time sample), got {len(arr)}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "quaternion", quat.make_continuous(q))
        object.__setattr__(self, "force", f)
        for arr in (self.t, self.position, self.quaternion, self.force):
            arr.setflags(write=False)

    def __len__(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])


def write_csv(path, demos) -> None:
    """Write one demonstration or a list of them (then with a ``demo`` column) to ``path``."""
    many = not isinstance(demos, Demonstration)
    demos = list(demos) if many else [demos]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS + (["demo"] if many else []))
        for i, d in enumerate(demos):
            block = np.column_stack([d.t, d.position, d.quaternion, d.force])
            for row in block:
                w.writerow([repr(float(v)) for v in row] + ([i] if many else []))


def read_csv(path) -> list[Demonstration]:
    """Read demonstrations from ``path``; returns a list (one element unless there is a ``demo`` column)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path: expected an existing CSV file, got {str(path)!r}")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path}: expected a header {','.join(CSV_COLUMNS)}, got an empty file")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in CSV_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: header: expected columns {CSV_COLUMNS} (+ optional 'demo'), missing {missing}")
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float)
    except ValueError as exc:
        raise ValueError(f"{path}: expected numeric values in every row: {exc}") from None
    if data.ndim != 2 or len(data) < 2:
        raise ValueError(f"{path}: expected at least 2 data rows, got {len(data)}")
    col = {c: header.index(c) for c in header}
    groups = [np.arange(len(data))]
    if "demo" in col:
        ids = data[:, col["demo"]]
        if np.any(ids != np.round(ids)):
            raise ValueError(f"{path}: demo: expected integer demonstration ids, got {ids[ids != np.round(ids)][0]}")
        groups = [np.flatnonzero(ids == i) for i in dict.fromkeys(ids.tolist())]
    out = []
    for g in groups:
        block = data[g]
        try:
            out.append(Demonstration(
                t=block[:, col["t"]],
                position=block[:, [col["x"], col["y"], col["z"]]],
                quaternion=block[:, [col["qw"], col["qx"], col["qy"], col["qz"]]],
                force=block[:, col["f"]],
            ))
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
    return out


def smooth(demo: Demonstration, time_constant: float = 0.05) -> Demonstration:
    """Low-pass a demonstration with a Gaussian of standard deviation ``time_constant`` seconds.

    Position and force are filtered componentwise; the sign-continuous quaternion is filtered componentwise and
    renormalized (for the small spread within one kernel this equals the intrinsic mean to well below 0.01 deg).
    Non-uniform sampling is first interpolated to the median step.  Ends are padded by point reflection about a
    least-squares line through the samples within four kernel widths of the end (:func:`_smooth_keep_ends`), so an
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
    p = _smooth_keep_ends(p, width, fit_ends=True)
    q = quat.normalize(_smooth_keep_ends(q, width, fit_ends=True))
    f = _smooth_keep_ends(f, width, fit_ends=True)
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


def _smooth_keep_ends(x: np.ndarray, width: float, fit_ends: bool = False) -> np.ndarray:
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
    pos = _smooth_keep_ends(pos, width)
    qs = quat.normalize(_smooth_keep_ends(quat.make_continuous(qs), width))
    fs = _smooth_keep_ends(fs, width)
    arc = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    geo = float(quat.distance(q[1:], q[:-1]).sum())
    return LengthSamples(sigma=sigma, position=pos, quaternion=qs, force=fs, t=ts, length=float(s[-1]),
                         arc_length=arc, geodesic_length=geo, length_scale=float(length_scale),
                         duration=demo.duration, reversals=found, pose_fraction=fraction)
