"""Shared fixtures and helpers for the learning-core tests (numpy/scipy only, no Drake)."""
from __future__ import annotations

import os
from pathlib import Path

# Single-threaded BLAS in the test process (set before numpy is imported): on a 2-core machine two test runs, or a
# test run beside a simulation, with a multithreaded BLAS each oversubscribe the cores and its spinning threads
# slow the surface fits' solves by 10x and more.  A value set in the environment wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake import synthetic
from geodmp_drake.demonstration import Demonstration


def shared_data_dir() -> Path:
    """The read-only ``shared/data`` folder: $GEODMP_SHARED_DATA, else ``../shared/data`` next to the checkout,
    else the development machines' ``/work/shared/data`` (tests that need it skip when none exists)."""
    for candidate in (os.environ.get("GEODMP_SHARED_DATA"), Path(__file__).resolve().parents[2] / "shared" / "data",
                      "/work/shared/data"):
        if candidate and Path(candidate).is_dir():
            return Path(candidate)
    return Path(__file__).resolve().parents[2] / "shared" / "data"


def assert_same_rotation(q1, q2, atol=1e-9, msg=""):
    """q1 and q2 (4,) or (K, 4) are the same rotations (q and -q are the same)."""
    d = np.atleast_1d(quat.distance(np.asarray(q1, float), np.asarray(q2, float)))
    assert np.all(d <= atol), f"{msg} max rotation difference {d.max():.3g} rad > {atol:.3g}"


def all_finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


def rest_profile(n: int, dwell: int = 0) -> np.ndarray:
    """Progress 0 -> 1 with zero velocity at both ends (raised cosine), with ``dwell`` resting samples at each end."""
    s = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, n))
    return np.concatenate([np.zeros(dwell), s, np.ones(dwell)])


def make_demo(position, quaternion, duration=2.0, force=None) -> Demonstration:
    position = np.asarray(position, dtype=float)
    t = np.linspace(0.0, duration, len(position))
    if force is None:
        force = np.full(len(position), 5.0)
    return Demonstration(t, position, quaternion, force)


def rotation_about(axis, angles) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return quat.from_rotation_vector(np.outer(np.asarray(angles, dtype=float), axis))


@pytest.fixture(scope="session")
def chamfer_100():
    return synthetic.chamfer_demonstration(100.0)


@pytest.fixture(scope="session")
def chamfer_1k():
    return synthetic.chamfer_demonstration(1000.0)
