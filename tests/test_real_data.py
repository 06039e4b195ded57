"""The learning core on real demonstrations: R-LASA handwriting lifted onto S^3 (../shared/data/r_lasa_uq)."""
import numpy as np
import pytest
from conftest import shared_data_dir
import scipy.io

from geodmp_drake import quaternion as quat
from geodmp_drake.demonstration import Demonstration
from geodmp_drake.metrics import PathReference, orientation_error_at_position
from geodmp_drake.primitives import QuatDmp
from geodmp_drake.skill import GrindingSkill

DATA = shared_data_dir() / "r_lasa_uq"
SHAPES = ["CShape", "Sshape", "Angle"]
pytestmark = pytest.mark.skipif(not (DATA / "CShape_UQ.mat").is_file(), reason="R-LASA data not available")


def load(shape: str) -> list[Demonstration]:
    demos = scipy.io.loadmat(DATA / f"{shape}_UQ.mat")["demoUQ"]
    out = []
    for j in range(demos.shape[1]):
        d = demos[0, j]
        q, p = d["quat"][0, 0].T, d["tsPos"][0, 0].T
        out.append(Demonstration(np.arange(len(q)) * float(d["dt"][0, 0][0, 0]), p, q))
    return out


@pytest.mark.parametrize("shape", SHAPES)
def test_geo_dmp_reproduces_real_demonstrations_and_ends_on_the_goal(shape):
    for demo in load(shape)[:2]:
        skill = GrindingSkill(30, smoothing=0.0).fit(demo)
        run = skill.execute(demo_timing=True, dt=1e-3)
        ref = PathReference(skill.samples.position, skill.samples.quaternion)
        err, _ = orientation_error_at_position(ref, run.position, run.quaternion)
        assert np.rad2deg(err.mean()) < 0.2 and np.rad2deg(err.max()) < 2.0
        # R-LASA's goal is the identity; the primitive ends on it (on the demonstrator's timing it arrives moving,
        # as the demonstrator did; at a feed rate it arrives at rest).
        assert np.rad2deg(quat.distance(run.quaternion[-1], [1.0, 0.0, 0.0, 0.0])) < 0.1
        fed = skill.execute(skill.samples.arc_length / demo.duration, 1e-3, max_angular_rate=20.0,
                            max_acceleration=2.0)
        assert np.rad2deg(quat.distance(fed.quaternion[-1], [1.0, 0.0, 0.0, 0.0])) < 0.1
        assert np.rad2deg(quat.distance(fed.quaternion[-1], fed.quaternion[-2])) < 1e-3


def test_at_a_constant_feed_geo_dmp_keeps_the_shape_and_a_time_based_dmp_does_not():
    demo = load("Sshape")[0]
    skill = GrindingSkill(30, smoothing=0.0).fit(demo)
    feed = skill.samples.arc_length / demo.duration
    run = skill.execute(feed, 1e-3, max_angular_rate=20.0, max_acceleration=2.0)
    ref = PathReference(skill.samples.position, skill.samples.quaternion)
    geo, _ = orientation_error_at_position(ref, run.position, run.quaternion)
    _, q = QuatDmp(30).fit(demo.t, demo.quaternion).generate(skill.samples.arc_length / feed, 1e-3)
    n = min(len(q), len(run.t))
    timed, _ = orientation_error_at_position(ref, run.position[:n], q[:n])
    assert np.rad2deg(geo.mean()) < 0.2
    assert timed.mean() > 5.0 * geo.mean()
