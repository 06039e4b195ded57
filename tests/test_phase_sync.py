"""The phase map: orientation and force read where the position primitive is (geodmp_drake.phase_sync)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from geodmp_drake.metrics import PathReference, orientation_error_at_position
from geodmp_drake.phase_sync import MAX_SHIFT, MIN_SLOPE, position_phase_map
from geodmp_drake.skill import GrindingSkill
from geodmp_drake.synthetic import chamfer_demonstration

SIGMA = np.linspace(0.0, 1.0, 2001)
CAP = MAX_SHIFT / 29  # the largest shift for 30 bases


def expected(shift):
    """The shift the map takes: 1 % shorter (eps^2 = 1 % of |rate|^2), limited to CAP."""
    return CAP * np.tanh(shift / 1.01 / CAP)


def line(s):
    return np.column_stack([0.3 * s, 0.1 * s, np.zeros_like(s)])


def test_a_rollout_on_its_demonstration_maps_to_itself():
    m = position_phase_map(SIGMA, line(SIGMA), line(SIGMA), 30)
    np.testing.assert_allclose(m.value, SIGMA, atol=1e-12)
    np.testing.assert_allclose(m.slope, 1.0, atol=1e-9)


def test_a_position_ahead_along_the_path_is_read_ahead():
    shift = 0.004 * np.sin(np.pi * SIGMA) ** 2  # ahead by up to 0.004 of the phase, zero at both ends
    m = position_phase_map(SIGMA, line(SIGMA), line(SIGMA + shift), 30)
    inner = (SIGMA > 0.1) & (SIGMA < 0.9)
    np.testing.assert_allclose(m.value[inner], (SIGMA + expected(shift))[inner], atol=5e-6)
    assert (m.value - SIGMA).max() > 0.5 * CAP
    assert m.value[0] == 0.0 and m.value[-1] == pytest.approx(1.0)


def turning(s):
    from geodmp_drake import quaternion as quat
    return quat.from_rotation_vector(np.column_stack([np.zeros_like(s), np.zeros_like(s), 1.5 * s]))


def test_position_and_orientation_shifted_alike_map_to_themselves():
    # both primitives run ahead along their paths by the same amount (R-LASA: one shape in both): no shift at all
    shift = 0.004 * np.sin(np.pi * SIGMA) ** 2
    m = position_phase_map(SIGMA, line(SIGMA), line(SIGMA + shift), 30, turning(SIGMA), turning(SIGMA + shift))
    np.testing.assert_allclose(m.value, SIGMA, atol=2e-5)
    # the orientation alone ahead: it is read that much earlier
    m = position_phase_map(SIGMA, line(SIGMA), line(SIGMA), 30, turning(SIGMA), turning(SIGMA + shift))
    inner = (SIGMA > 0.1) & (SIGMA < 0.9)
    np.testing.assert_allclose(m.value[inner], (SIGMA - expected(shift))[inner], atol=5e-6)
    with pytest.raises(ValueError, match="both or neither"):
        position_phase_map(SIGMA, line(SIGMA), line(SIGMA), 30, turning(SIGMA), None)


def test_no_translation_no_shift_and_always_increasing():
    # the tool stands still over the middle third (a pure rotation there): any position error maps to ~nothing
    s = np.clip((SIGMA - 1 / 3) * 0.0 + SIGMA, 0, 1)
    p = line(np.where(SIGMA < 1 / 3, SIGMA, np.where(SIGMA < 2 / 3, 1 / 3, SIGMA - 1 / 3)))
    noise = np.random.default_rng(0).normal(0.0, 1e-4, p.shape)
    m = position_phase_map(s, p, p + noise, 30)
    middle = (SIGMA > 0.4) & (SIGMA < 0.6)
    assert np.abs(m.value[middle] - SIGMA[middle]).max() < 1e-3
    assert np.all(np.diff(m.value) >= MIN_SLOPE * (SIGMA[1] - SIGMA[0]) * (1 - 1e-9) / m.value[-1])


def test_phase_of_a_moving_phase_follows_the_chain_rule():
    shift = 0.004 * np.sin(np.pi * SIGMA) ** 2
    m = position_phase_map(SIGMA, line(SIGMA), line(SIGMA + shift), 30)
    # sigma(t) = s + rate t + acc t^2 / 2 around t = 0, over several grid steps (the map is linear within one)
    s, rate, acc, h = 0.37, 0.05, 0.01, 0.1
    v = [m.phase([s + rate * t + 0.5 * acc * t * t, rate + acc * t, acc])[0] for t in (-h, 0.0, h)]
    got = m.phase([s, rate, acc])
    assert got[1] == pytest.approx((v[2] - v[0]) / (2 * h), rel=1e-3)
    assert got[2] == pytest.approx((v[2] - 2 * v[1] + v[0]) / h ** 2, rel=2e-2, abs=1e-7)


@pytest.fixture(scope="module")
def chamfer():
    return chamfer_demonstration(100.0)


def test_synchronized_skill_keeps_its_path_and_lowers_the_orientation_error_at_the_tool(chamfer):
    on, off = GrindingSkill(30).fit(chamfer), GrindingSkill(30, synchronize=False).fit(chamfer)
    ref = PathReference(on.samples.position, on.samples.quaternion)
    a, b = on.rollout(), off.rollout()
    np.testing.assert_array_equal(a.position, b.position)
    e_on = orientation_error_at_position(ref, a.position, a.quaternion)[0]
    e_off = orientation_error_at_position(ref, b.position, b.quaternion)[0]
    assert e_on.max() < 0.95 * e_off.max()
    assert np.sqrt(np.mean(e_on ** 2)) < 0.95 * np.sqrt(np.mean(e_off ** 2))
    # the end orientations are still the goal
    assert abs(abs(float(a.quaternion[-1] @ on.orientation.goal)) - 1.0) < 1e-12


def test_synchronize_is_validated_and_saved(chamfer, tmp_path):
    with pytest.raises(ValueError, match="synchronize"):
        GrindingSkill(30, synchronize="yes")
    skill = GrindingSkill(30).fit(chamfer)
    skill.save(tmp_path / "s.npz")
    assert GrindingSkill.load(tmp_path / "s.npz").config.synchronize is True
    # a file written before the phase map existed loads without it
    data = dict(np.load(tmp_path / "s.npz", allow_pickle=False))
    cfg = json.loads(str(data["config"]))
    del cfg["synchronize"]
    data["config"] = np.array(json.dumps(cfg))
    np.savez(tmp_path / "old.npz", **data)
    old = GrindingSkill.load(tmp_path / "old.npz")
    assert old.config.synchronize is False and old.phase_map() is None
