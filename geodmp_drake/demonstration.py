"""Demonstrations: a grinding motion recorded as time, TCP position, TCP orientation and normal force.

A :class:`Demonstration` holds ``t (K,)`` in seconds, ``position (K, 3)`` in metres, ``quaternion (K, 4)``
(w, x, y, z) and ``force (K,)`` in newtons, validated on construction.  CSV files use the header
``t,x,y,z,qw,qx,qy,qz,f``; an optional integer ``demo`` column holds several demonstrations in one file.

The preprocessing the method needs lives next door (each function returns new data and never modifies its input):
:func:`geodmp_drake.smoothing.smooth` low-passes a recording with a Gaussian of fixed *duration*, and
:func:`geodmp_drake.resampling.resample_by_length` resamples it at equal steps of pose-path length.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import quaternion as quat
from .validation import finite_array

__all__ = ["Demonstration", "read_csv", "write_csv", "CSV_COLUMNS"]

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
