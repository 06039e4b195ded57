"""Kinks in a demonstrated orientation (geodmp_drake.primitives.kinks): found where the turn rate jumps, none on a
smooth motion (then the primitive is the plain one, bit for bit), a closer fit at the same basis count, a continuous
command, saved and loaded with the skill, and the online integrator reading the same forcing."""
from __future__ import annotations

import json

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake.primitives import GeoDmp
from geodmp_drake.primitives.dmp import quaternion_euler_targets
from geodmp_drake.primitives.kinks import Kinks, detect_kinks
from geodmp_drake.primitives.online import OnlineGeoDmp
from geodmp_drake.skill import GrindingSkill

SIGMA = np.linspace(0.0, 1.0, 2000)
KINK = 0.6


def _smoothed_ramp(sigma, center, width):
    """The integral of a rate that ramps from 1 to 0 over ``width`` around ``center`` (a low-passed kink)."""
    from scipy.special import erf

    d = sigma - center
    phi = 0.5 * (1.0 + erf(d / (np.sqrt(2.0) * width)))
    # int_0^s (1 - Phi) du, numerically on the fine grid
    rate = 1.0 - phi
    return np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(sigma))])


def kinked(noise_deg: float = 0.0, seed: int = 0) -> np.ndarray:
    """A tool that turns about z at 1.2 rad per unit of phase and stops turning at ``KINK`` (the jump low-passed
    over 0.002 of the phase, as a demonstration's smoothing leaves it), with a slow 2-degree tilt wobble about x
    throughout and optional noise."""
    rng = np.random.default_rng(seed)
    yaw = 1.2 * _smoothed_ramp(SIGMA, KINK, 0.002)
    tilt = np.deg2rad(2.0) * np.sin(2.0 * np.pi * 1.5 * SIGMA)
    rv = np.column_stack([tilt, np.zeros_like(SIGMA), yaw])
    if noise_deg:
        rv = rv + np.deg2rad(noise_deg) * rng.normal(size=rv.shape)
    return quat.from_rotation_vector(rv)


def smooth() -> np.ndarray:
    yaw = 0.8 * np.sin(np.pi * SIGMA) + 0.3 * SIGMA
    tilt = np.deg2rad(2.0) * np.sin(2.0 * np.pi * 1.5 * SIGMA)
    return quat.from_rotation_vector(np.column_stack([tilt, 0.2 * SIGMA ** 2, yaw]))


def _rate(q):
    return quaternion_euler_targets(quat.make_continuous(q), float(SIGMA[1] - SIGMA[0]))[0]


def test_a_jump_in_turn_rate_is_found_where_it_is():
    k = detect_kinks(SIGMA, _rate(kinked()), 30)
    assert len(k) == 1
    assert abs(k.center[0] - KINK) < 1e-3
    assert k.width[0] == pytest.approx(0.25 / 29)  # the demonstrated ramp is narrower: the floor holds
    # a rate that changes smoothly (turning and a wobble, no jump) has none
    assert len(detect_kinks(SIGMA, _rate(smooth()), 30)) == 0
    # below 20 basis functions none are allowed
    assert len(detect_kinks(SIGMA, _rate(kinked()), 15)) == 0


def test_no_kinks_found_means_the_plain_primitive_bit_for_bit():
    q = smooth()
    plain = GeoDmp(30).fit(SIGMA, q)
    with_kinks = GeoDmp(30, kinks=True).fit(SIGMA, q)
    assert len(with_kinks.found_kinks) == 0
    a, b = plain.rollout(SIGMA), with_kinks.rollout(SIGMA)
    for x, y in zip(a[:3], b[:3]):
        assert x.tobytes() == y.tobytes()
    assert plain.forcing.weights.tobytes() == with_kinks.forcing.weights.tobytes()


def test_a_kink_takes_one_basis_function_and_the_fit_follows_the_corner():
    q = kinked()
    plain = GeoDmp(30).fit(SIGMA, q)
    dmp = GeoDmp(30, kinks=True).fit(SIGMA, q)
    assert len(dmp.found_kinks) == 1
    assert dmp.forcing.basis.n_basis == 29 and dmp.forcing.weights.shape == (30, 3)
    e_plain = np.rad2deg(quat.distance(plain.rollout(SIGMA)[0], q))
    qk, eta, _, _ = dmp.rollout(SIGMA)
    e_kink = np.rad2deg(quat.distance(qk, q))
    near = np.abs(SIGMA - KINK) < 0.05
    assert e_kink[near].max() < 0.5 * e_plain[near].max()
    assert e_kink.max() < e_plain.max()
    # the command is continuous and its rate bounded by the demonstration's own
    step = np.rad2deg(quat.distance(qk[1:], qk[:-1]))
    assert step.max() < 1.5 * np.rad2deg(quat.distance(q[1:], q[:-1])).max()
    assert np.linalg.norm(eta, axis=1).max() < 1.2 * np.linalg.norm(_rate(q), axis=1).max()


def test_the_kinks_are_found_on_the_chamfer_junctions_and_saved_with_the_skill(chamfer_100, tmp_path):
    skill = GrindingSkill(30).fit(chamfer_100)
    k = skill.orientation.found_kinks
    assert len(k) == 2  # the two leg / half-circle junctions
    skill.save(tmp_path / "s.npz")
    loaded = GrindingSkill.load(tmp_path / "s.npz")
    np.testing.assert_array_equal(loaded.orientation.found_kinks.center, k.center)
    assert loaded.rollout().quaternion.tobytes() == skill.rollout().quaternion.tobytes()
    # a file written before the kinks existed: no kink keys, no config field -> the plain primitive, kinks off
    data = dict(np.load(tmp_path / "s.npz", allow_pickle=False))
    plain = GrindingSkill(30, kinks=False).fit(chamfer_100)
    plain.save(tmp_path / "p.npz")
    old = dict(np.load(tmp_path / "p.npz", allow_pickle=False))
    assert not any("kink" in key for key in old)
    cfg = json.loads(str(old["config"]))
    del cfg["kinks"]
    old["config"] = np.array(json.dumps(cfg))
    np.savez(tmp_path / "old.npz", **old)
    o = GrindingSkill.load(tmp_path / "old.npz")
    assert o.config.kinks is False and len(o.orientation.found_kinks) == 0
    assert o.rollout().quaternion.tobytes() == plain.rollout().quaternion.tobytes()
    assert "orientation.kink_center" in data


def test_the_online_integrator_reads_the_kinked_forcing_node_for_node(chamfer_100):
    skill = GrindingSkill(30, synchronize=False).fit(chamfer_100)
    assert len(skill.orientation.found_kinks) == 2
    s, c = skill.samples.sigma, skill.config.converge
    core = OnlineGeoDmp(skill.orientation, s, c)
    x = core.initial_state()
    ro = skill.rollout()
    for k in (0, 345, 1000, 1655, 1999):
        x = core.advance(x, s[k])
        np.testing.assert_allclose(core.sample(x, s[k])["quaternion"], ro.quaternion[k], atol=1e-12)


@pytest.mark.parametrize("center, width, alpha_z, fragment", [
    ([0.5], [0.0], 25.0, "kinks.width"), ([0.5, 0.6], [0.01], 25.0, "one length"),
    ([np.nan], [0.01], 25.0, "finite"), ([0.5], [0.01], -1.0, "kinks.alpha_z")])
def test_bad_kinks_are_refused(center, width, alpha_z, fragment):
    with pytest.raises(ValueError, match=fragment):
        Kinks(np.array(center), np.array(width), alpha_z)


def test_a_bad_rate_is_refused():
    with pytest.raises(ValueError, match="rate"):
        detect_kinks(SIGMA, np.full((len(SIGMA), 3), np.nan), 30)
    with pytest.raises(ValueError, match="rate"):
        detect_kinks(SIGMA, np.zeros((10, 3)), 30)


def test_a_bad_grid_or_basis_count_is_refused():
    with pytest.raises(ValueError, match="n_basis"):
        detect_kinks(SIGMA, _rate(smooth()), 1)
    with pytest.raises(ValueError, match="u: expected a uniform grid"):
        detect_kinks(SIGMA ** 2, _rate(smooth()), 30)
