"""Several demonstrations of one motion: aligned on the shared phase by dynamic time warping and averaged.

Each demonstration is first resampled at equal steps of its own pose-path length
(:func:`~geodmp_drake.resampling.resample_by_length`), which already removes pace and pauses; what is left to
align are the local differences of length (a repeat wanders sideways, noise lengthens a path locally).
:func:`dtw_path` aligns two such sample sets under the pose metric ``|dp|^2 + (l dtheta)^2`` of the phase (the
paper's DTW of multiple demonstrations), on a coarse grid inside a band around the diagonal; the matched pairs
become a smooth monotone warping ``sigma_i(sigma)`` of each demonstration onto a reference.  The reference is the
first demonstration, then the mean itself (a second pass, DBA-style).  :func:`average_demonstrations` returns the
mean -- positions and forces averaged, orientations by their intrinsic (Karcher) mean per sample -- resampled at
equal steps of its own length, and the spread across the demonstrations.

No maintained DTW package on PyPI beats this: the cost matrix of a coarse grid in a band is a few hundred thousand
cells, filled by anti-diagonals in numpy.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import quaternion as quat
from .phase import pose_path_length
from .resampling import LengthSamples

__all__ = ["dtw_path", "screen", "AlignedDemonstrations", "average_demonstrations", "intrinsic_mean"]


def dtw_path(a: np.ndarray, b: np.ndarray, band: float = 0.15) -> tuple[np.ndarray, float]:
    """Dynamic time warping of feature rows ``a (n, D)`` and ``b (m, D)`` (squared Euclidean cost).

    Only cells within ``band`` (a fraction of the length) of the diagonal are considered.  Returns the warping path
    as index pairs ``(K, 2)`` from ``(0, 0)`` to ``(n-1, m-1)`` and the RMS distance along it.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    if n < 2 or m < 2 or a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError(f"a/b: expected two arrays of shape (>= 2, D), got {a.shape} and {b.shape}")
    cost = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=-1)
    i_idx = np.arange(n)[:, None] / (n - 1)
    j_idx = np.arange(m)[None, :] / (m - 1)
    cost = np.where(np.abs(i_idx - j_idx) <= band, cost, np.inf)
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    # Fill by anti-diagonals d = i + j (1-based in acc): every cell of one depends only on the two before.
    for d in range(2, n + m + 1):
        i = np.arange(max(1, d - m), min(n, d - 1) + 1)
        j = d - i
        best = np.minimum(np.minimum(acc[i - 1, j - 1], acc[i - 1, j]), acc[i, j - 1])
        acc[i, j] = cost[i - 1, j - 1] + best
    if not np.isfinite(acc[n, m]):
        raise ValueError("a/b: no warping path within the band")
    path = [(n - 1, m - 1)]
    i, j = n, m
    while (i, j) != (1, 1):
        steps = ((i - 1, j - 1), (i - 1, j), (i, j - 1))
        i, j = min(steps, key=lambda s: acc[s])
        path.append((i - 1, j - 1))
    path = np.array(path[::-1])
    return path, float(np.sqrt(acc[n, m] / len(path)))


def intrinsic_mean(q: np.ndarray, iterations: int = 8) -> np.ndarray:
    """Per-sample intrinsic (Karcher) mean of ``q (K, M, 4)``: ``K`` orientations at each of ``M`` samples.

    Iterates ``m <- exp(mean_k log(q_k * conj(m))) * m`` from the first member; independent of the inputs' signs.
    """
    q = np.asarray(q, dtype=float)
    m = q[0].copy()
    for _ in range(iterations):
        rel = quat.multiply(q, quat.conjugate(m)[None])
        rel = np.where(rel[..., :1] < 0.0, -rel, rel)
        step = quat.log(rel.reshape(-1, 4)).reshape(rel.shape[:-1] + (3,)).mean(axis=0)
        m = quat.normalize(quat.multiply(quat.exp(step), m))
        if np.max(np.linalg.norm(step, axis=-1)) < 1e-12:
            break
    return m


@dataclass(frozen=True)
class AlignedDemonstrations:
    """The mean of several aligned demonstrations and how much they differ.

    mean : the averaged motion at equal steps of its own pose-path length.
    warps : (K, M) the progress ``sigma_k`` of each demonstration matched to each ``mean.sigma``.
    spread_position : (M,) RMS distance [m] of the aligned demonstrations from the mean position at each sample.
    spread_rotation : (M,) RMS angle [rad] from the mean orientation; spread_force : (M,) std of the force [N].
    deviation : (K,) RMS pose distance [m] of each aligned demonstration from the mean of the others.
    """

    mean: LengthSamples
    warps: np.ndarray
    spread_position: np.ndarray
    spread_rotation: np.ndarray
    spread_force: np.ndarray
    deviation: np.ndarray

    def summary(self) -> dict:
        """Max and RMS of each spread, and each demonstration's deviation (SI units)."""
        def mr(x):
            return {"max": float(np.max(x)), "rms": float(np.sqrt(np.mean(x * x)))}
        return {"demonstrations": int(len(self.warps)), "position_m": mr(self.spread_position),
                "rotation_rad": mr(self.spread_rotation), "force_n": mr(self.spread_force),
                "deviation_m": [float(v) for v in self.deviation]}


def _warp(ref: LengthSamples, s: LengthSamples, length_scale: float, coarse: int, band: float) -> np.ndarray:
    """Monotone ``sigma_s(ref.sigma)`` from DTW on ``coarse`` samples of each."""
    idx = np.linspace(0, len(ref.sigma) - 1, coarse).round().astype(int)
    # Quaternion components (signs matched to the reference) scaled so that their distance is the angle for
    # small differences: no cut locus, unlike rotation vectors across a half turn.
    q_ref = ref.quaternion[idx]
    fa, fb = _features(ref, q_ref, length_scale, idx), _features(s, q_ref, length_scale, idx)
    path, _ = dtw_path(fa, fb, band)
    u = ref.sigma[idx]
    # Average the matched progress of s at each reference sample, then keep it monotone and pinned at the ends.
    matched = np.bincount(path[:, 0], weights=s.sigma[idx][path[:, 1]], minlength=coarse) / np.bincount(
        path[:, 0], minlength=coarse)
    matched = np.maximum.accumulate(matched)
    matched[0], matched[-1] = 0.0, 1.0
    return np.interp(ref.sigma, u, matched)


def _features(s: LengthSamples, q_ref: np.ndarray, length_scale: float, idx: np.ndarray) -> np.ndarray:
    q = s.quaternion[idx]
    q = np.where(np.sum(q * q_ref, axis=1, keepdims=True) < 0.0, -q, q)
    return np.hstack([s.position[idx], 2.0 * length_scale * q])


def screen(samples: list[LengthSamples], max_deviation: float = 0.02, coarse: int = 150,
           band: float = 0.15) -> np.ndarray:
    """Refuse demonstrations that are not repeats of one motion; returns each one's aligned RMS distance [m] to
    its nearest other demonstration.

    All pairs are aligned by DTW (pose metric, ``coarse`` samples each).  A demonstration whose distance to its
    nearest other exceeds both five times the median of these distances and ``max_deviation`` x the path's
    extent is not a repeat of the same motion: ``ValueError`` naming it (and all of them when none is close to
    another).
    """
    k = len(samples)
    l = samples[0].length_scale
    idx = np.linspace(0, len(samples[0].sigma) - 1, coarse).round().astype(int)
    q_ref = samples[0].quaternion[idx]
    feats = [_features(s, q_ref, l, idx) for s in samples]
    dist = np.full((k, k), np.inf)
    for i in range(k):
        for j in range(i + 1, k):
            dist[i, j] = dist[j, i] = dtw_path(feats[i], feats[j], band)[1]
    nearest = dist.min(axis=1)
    p = samples[0].position
    extent = float(np.linalg.norm(np.ptp(p, axis=0))) + l * float(np.max(quat.distance(samples[0].quaternion,
                                                                                      samples[0].quaternion[0])))
    floor = max_deviation * extent
    limit = max(5.0 * float(np.median(nearest)), floor)
    bad = np.flatnonzero(nearest > limit)
    if np.all(nearest > floor):
        raise ValueError(f"demos: demonstrations {list(range(k))} are not repeats of one motion (aligned RMS distance "
                         f"to the nearest other {', '.join(f'{1e3 * d:.1f}' for d in nearest)} mm; limit "
                         f"{1e3 * floor:.1f} mm)")
    if bad.size:
        good = np.setdiff1d(np.arange(k), bad)
        raise ValueError(f"demos: demonstration{'s' if bad.size > 1 else ''} {', '.join(str(i) for i in bad)} "
                         f"{'are' if bad.size > 1 else 'is'} not the same motion as the others (aligned RMS distance "
                         f"{', '.join(f'{1e3 * nearest[i]:.1f}' for i in bad)} mm to the nearest other, the others "
                         f"at most {1e3 * nearest[good].max():.2f} mm; limit {1e3 * limit:.1f} mm)")
    return nearest


def _at(s: LengthSamples, sigma: np.ndarray):
    """Position, quaternion, force and time of ``s`` at progress ``sigma`` (linear / slerp)."""
    k = np.clip(np.searchsorted(s.sigma, sigma, side="right") - 1, 0, len(s.sigma) - 2)
    a = np.clip((sigma - s.sigma[k]) / (s.sigma[k + 1] - s.sigma[k]), 0.0, 1.0)
    return (s.position[k] + a[:, None] * (s.position[k + 1] - s.position[k]),
            quat.slerp(s.quaternion[k], s.quaternion[k + 1], a),
            s.force[k] + a * (s.force[k + 1] - s.force[k]), s.t[k] + a * (s.t[k + 1] - s.t[k]))


def _by_own_length(sigma, p, q, f, t, length_scale: float, template: LengthSamples) -> LengthSamples:
    s = pose_path_length(p, q, length_scale)
    u = s / s[-1]
    keep = np.concatenate([[True], np.diff(u) > 0.0])
    u, p, q, f, t = u[keep], p[keep], q[keep], f[keep], t[keep]
    tmp = LengthSamples(u, p, q, f, t, 0.0, 0.0, 0.0, length_scale, 0.0)
    pp, qq, ff, tt = _at(tmp, sigma)
    arc = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    geo = float(quat.distance(q[1:], q[:-1]).sum())
    return LengthSamples(sigma=sigma, position=pp, quaternion=quat.make_continuous(qq), force=ff, t=tt,
                         length=float(s[-1]), arc_length=arc, geodesic_length=geo, length_scale=length_scale,
                         duration=template.duration)


def average_demonstrations(samples: list[LengthSamples], *, coarse: int = 300, band: float = 0.15,
                           passes: int = 2, max_deviation: float = 0.02) -> AlignedDemonstrations:
    """Align ``samples`` (each a demonstration resampled by its own length, same grid) and average them.

    Demonstrations that are not repeats of one motion are refused first (:func:`screen` with ``max_deviation``).
    ``duration`` and the times ``t(sigma)`` are the demonstrations' means.
    """
    k = len(samples)
    if k < 2:
        raise ValueError(f"samples: expected at least 2 resampled demonstrations, got {k}")
    sigma = samples[0].sigma
    l = samples[0].length_scale
    for i, s in enumerate(samples):
        if len(s.sigma) != len(sigma) or s.length_scale != l:
            raise ValueError(f"samples[{i}]: expected the grid and length scale of samples[0], got {len(s.sigma)} "
                             f"samples at {s.length_scale} m/rad")
    screen(samples, max_deviation, band=band)
    ref = samples[0]
    for _ in range(max(1, int(passes))):
        warps = np.array([_warp(ref, s, l, coarse, band) for s in samples])
        parts = [_at(s, w) for s, w in zip(samples, warps)]
        p = np.array([x[0] for x in parts])
        q = np.array([quat.make_continuous(x[1]) for x in parts])
        f = np.array([x[2] for x in parts])
        t = np.array([x[3] - s.t[0] for x, s in zip(parts, samples)])
        pm, qm, fm, tm = p.mean(axis=0), intrinsic_mean(q), f.mean(axis=0), t.mean(axis=0)
        ref = LengthSamples(sigma, pm, qm, fm, tm, ref.length, ref.arc_length, ref.geodesic_length, l, ref.duration)
    dp = np.linalg.norm(p - pm[None], axis=-1)
    dq = quat.distance(q.reshape(-1, 4), np.broadcast_to(qm, q.shape).reshape(-1, 4)).reshape(k, -1)
    # Leave-one-out: the mean of the others is (k m - x_i) / (k - 1), so x_i - it = k / (k - 1) (x_i - m).
    deviation = k / (k - 1) * np.sqrt(np.mean(dp ** 2 + (l * dq) ** 2, axis=1))
    mean = _by_own_length(sigma, pm, qm, fm, tm, l, samples[0])
    mean = LengthSamples(mean.sigma, mean.position, mean.quaternion, mean.force, mean.t, mean.length,
                         mean.arc_length, mean.geodesic_length, l, float(np.mean([s.duration for s in samples])))
    return AlignedDemonstrations(mean, warps, np.sqrt(np.mean(dp ** 2, axis=0)), np.sqrt(np.mean(dq ** 2, axis=0)),
                                 f.std(axis=0), deviation)
