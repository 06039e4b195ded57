"""The resolution of a surface encoding chosen from the demonstrations: the kernel grid and the relative radius."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake.demonstration import Demonstration
from geodmp_drake.surface import SurfaceModel
from geodmp_drake.surface_grid import CANDIDATES, MAX_WEIGHTS, RADIUS_FACTORS, START
from geodmp_drake.synthetic import surface_demonstrations
from geodmp_drake.synthetic_surfaces import RidgeSurface

RATE = 25.0  # Hz: a light version of the bundled demonstrations


@pytest.fixture(scope="module")
def demos():
    return surface_demonstrations(rate=RATE, seed=0)


@pytest.fixture(scope="module")
def auto(demos):
    return SurfaceModel().fit(demos)


def test_the_grid_is_the_best_held_out_pass_score_of_those_tried(auto):
    c = auto.grid_choice
    assert auto.grid == c.grid and c.grid in c.scores and START in c.scores
    assert c.grid == min(c.scores, key=c.scores.get)
    assert c.folds == 8  # ten passes, the two outer ones outside the hull of the rest
    assert all(a in CANDIDATES and b in CANDIDATES and a * b <= MAX_WEIGHTS for a, b in c.scores)
    # The search ends where no neighbour on the ladder scores better.
    i, j = CANDIDATES.index(c.grid[0]), CANDIDATES.index(c.grid[1])
    for a in (i - 1, i + 1):
        if 0 <= a < len(CANDIDATES) and (CANDIDATES[a], c.grid[1]) in c.scores:
            assert c.scores[CANDIDATES[a], c.grid[1]] >= c.scores[c.grid]
    for b in (j - 1, j + 1):
        if 0 <= b < len(CANDIDATES) and (c.grid[0], CANDIDATES[b]) in c.scores:
            assert c.scores[c.grid[0], CANDIDATES[b]] >= c.scores[c.grid]
    d = c.as_dict()
    assert d["grid"] == list(c.grid) and len(d["scores_m"]) == len(c.scores)


def test_a_given_grid_wins_and_auto_needs_least_squares(demos):
    m = SurfaceModel(grid=(16, 12)).fit(demos)
    assert m.grid == (16, 12) and m.grid_choice is None
    with pytest.raises(ValueError, match=r"^grid: 'auto' chooses the grid of the least-squares fit"):
        SurfaceModel(weights="lwr")
    with pytest.raises(ValueError, match=r"^grid:"):
        SurfaceModel(grid="fine")


def test_the_pass_spacing_bounds_the_candidates():
    # Three passes 67 mm apart: every grid scored is one the coverage check accepts, every one refused is not.
    sparse = surface_demonstrations(n_passes=3, rate=RATE, seed=1)
    m = SurfaceModel().fit(sparse)
    c = m.grid_choice
    assert c.folds == 1  # only the middle pass lies inside the others' hull
    assert all(m._covered(m.positions, m.sample_pass, g, False) for g in c.scores)
    assert not any(m._covered(m.positions, m.sample_pass, g, False) for g in c.refused)
    assert not m._covered(m.positions, m.sample_pass, (12, 48), False)
    with pytest.raises(ValueError, match=r"^grid: expected no more centres than the demonstrations support"):
        SurfaceModel(grid=(12, 48)).fit(sparse)


def test_a_radius_narrower_than_the_gap_between_passes_is_not_chosen():
    sparse = surface_demonstrations(n_passes=6, rate=RATE, seed=0)  # passes 27 mm apart
    m = SurfaceModel(orientation="normal").fit(sparse)
    assert m.radius_choice is None  # chosen at the first use of a relative field
    d = m.relative_radius
    scores = m.radius_choice.scores
    assert scores[m.radius] is None  # 20 mm: the held-out pass has no other pass within it
    assert d > 0.027 and scores[d] is not None


def test_the_ridge_gets_a_finer_grid_along_its_steep_flank_than_the_default_was(demos):
    ridge = surface_demonstrations(rate=RATE, seed=0, panel=RidgeSurface())
    m = SurfaceModel().fit(ridge)
    assert m.grid[0] > 16  # the panel's old fixed default smoothed the 27 mm-radius flank


def _tilted(demos, tilt_deg, same_phase: bool, seed: int = 3):
    """The demonstrations with an extra tilt about the tool y axis along x: the same in every pass, or with a
    random phase per pass."""
    rng = np.random.default_rng(seed)
    out = []
    for d in demos:
        phase = 0.0 if same_phase else rng.uniform(0.0, 2 * np.pi)
        a = np.deg2rad(tilt_deg) * np.sin(2 * np.pi * d.position[:, 0] / 0.09 + phase)
        rv = np.column_stack([np.zeros_like(a), a, np.zeros_like(a)])
        out.append(Demonstration(d.t, d.position, quat.multiply(d.quaternion, quat.from_rotation_vector(rv)),
                                 d.force))
    return out


def test_the_relative_radius_keeps_a_repeated_tilt_and_averages_a_wobble_out():
    base = surface_demonstrations(rate=RATE, seed=0, wobble_deg=0.0, yaw_wobble_deg=0.0)
    repeated = SurfaceModel(orientation="normal").fit(_tilted(base, 3.0, same_phase=True))
    wobbly = SurfaceModel(orientation="normal").fit(_tilted(base, 3.0, same_phase=False))
    for m in (repeated, wobbly):
        assert m.relative_radius is not None  # chosen now
        valid = {d: v for d, v in m.radius_choice.scores.items() if v is not None}
        assert m.relative_radius == min(valid, key=valid.get)
        assert len(m.radius_choice.scores) == len(RADIUS_FACTORS)
    assert repeated.relative_radius <= 2.25 * repeated.radius < 6.75 * wobbly.radius <= wobbly.relative_radius
    # With the repeated tilt the 'normal' field follows it; 'square' drops it.
    x = np.linspace(0.48, 0.62, 50)
    y = np.full_like(x, 0.01)
    q = repeated.orientation(np.column_stack([x, y]), exact=True)
    frames = repeated.orientation(np.column_stack([x, y]), mode="square", exact=True)
    tilt = np.rad2deg(quat.distance(q, frames))
    expected = 3.0 * np.abs(np.sin(2 * np.pi * x / 0.09))
    assert np.abs(tilt - expected).max() < 1.0
