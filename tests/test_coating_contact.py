"""Layer-aware coating removal (numpy): the disc's elastic foundation on the coating that remains."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake.coating_contact import CoatingSink, DiscTool, foundation_pressure
from geodmp_drake.removal import CoatingStack, DoseMap, ToolMotion

K_PAINT, K_PUTTY = 6e-9, 1.2e-9


def _sink(height=None, stiffness=1e8, paint=1e-3):
    dmap = DoseMap((-0.1, -0.1), (0.1, 0.1), 0.002)
    h = np.zeros(dmap.shape) if height is None else height(*dmap.centres())
    stack = CoatingStack(("paint", "putty"), (paint, 2.5e-3), (K_PAINT, K_PUTTY))
    return CoatingSink(dmap, stack, h, DiscTool(0.03, 0.09, stiffness))


def _tool(x, y=0.0, v=(0.0, 0.0, 0.0), spindle=0.0):
    """The disc facing down, its face on z = 0 at (x, y)."""
    return ToolMotion(np.array([x, y, 0.09]), np.array([0.0, 0.0, -1.0]), np.array(v, dtype=float), np.zeros(3),
                      spindle)


def test_foundation_pressure_carries_the_force():
    rng = np.random.default_rng(0)
    g = rng.normal(0.0, 1e-4, 500)
    w = np.full(500, 4e-6)
    p = foundation_pressure(g, w, 20.0, 1e8)
    assert np.sum(p * w) == pytest.approx(20.0, rel=1e-12)
    s = p[p > 0][0] / 1e8 - g[p > 0][0]  # the common offset
    np.testing.assert_allclose(p, 1e8 * np.maximum(g + s, 0.0), atol=1e-9)
    # brute force: bisection on the offset
    lo, hi = -1.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.sum(1e8 * np.maximum(g + mid, 0) * w) < 20.0 else (lo, mid)
    assert s == pytest.approx(lo, abs=1e-12)
    assert not foundation_pressure(g, w, 0.0, 1e8).any()


def test_flat_pad_preston_by_hand():
    """The disc pressed flat with F sliding at v (no spin) for t on a flat coat: removed volume k_p F v t, and the
    map's integral times k_p is that volume."""
    F, v, dt, n = 20.0, 0.02, 0.01, 100
    sink = _sink()
    total = 0.0
    for k in range(n):
        total += sink.add_tool(_tool(-0.02 + v * k * dt, v=(v, 0, 0)), F, dt)
    assert total == pytest.approx(K_PAINT * F * v * n * dt, rel=0.02)
    assert K_PAINT * sink.map.integral() == pytest.approx(total, rel=1e-9)
    # a flat coat and a flat disc: the pressure is the same under the whole face
    _, inside, p, _ = _sink().pressure(_tool(0.05), F)
    assert np.ptp(p) <= 1e-6 * p.max()


def test_cleaned_strip_carries_no_pressure_and_putty_waits_for_the_paint():
    sink = _sink(paint=1e-3)
    X, Y = sink.map.centres()
    sink.start_from(np.where(Y < 0.0, 1e-3 / K_PAINT, 0.0))  # paint gone where y < 0: 1 mm lower there
    sl, inside, p, pts = sink.pressure(_tool(0.0, 0.0), 20.0)
    assert np.all(p[pts[:, 1] < -0.002] == 0.0) and p[pts[:, 1] > 0.002].min() > 0.0
    # grind on the painted half: the putty under the cleaned strip is not touched
    for _ in range(20):  # about half the paint
        sink.add_tool(_tool(0.0, 0.0, spindle=1000.0), 20.0, 0.02)
    lost = sink.removed_depth(sink.map.dose) - np.where(Y < 0.0, 1e-3, 0.0)
    assert lost[Y < -0.004].max() == 0.0 and lost[np.abs(X) < 0.02].max() > 0.0
    sink.reset()  # back to the state it started from
    np.testing.assert_array_equal(sink.map.dose, np.where(Y < 0.0, 1e-3 / K_PAINT, 0.0))


def test_high_spot_carries_the_force_soft_pad_spreads_it():
    bump = lambda X, Y: 1e-3 * np.exp(-(X ** 2 + Y ** 2) / (2 * 0.008 ** 2))  # noqa: E731
    stiff, soft = _sink(bump, 1e8), _sink(bump, 1e6)
    _, _, ps, pts = stiff.pressure(_tool(0.0), 20.0)
    _, _, pw, _ = soft.pressure(_tool(0.0), 20.0)
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert ps[r > 0.02].max() == 0.0  # the stiff pad rides on the bump
    assert pw[r > 0.02].min() > 0.0   # the soft one presses everywhere


def test_bad_inputs():
    with pytest.raises(ValueError, match="coating_stiffness"):
        DiscTool(0.03, 0.09, -1.0)
    dmap = DoseMap((-0.1, -0.1), (0.1, 0.1), 0.002)
    stack = CoatingStack(("paint",), (1e-3,), (K_PAINT,))
    with pytest.raises(ValueError, match="surface_height"):
        CoatingSink(dmap, stack, np.zeros((3, 3)), DiscTool(0.03, 0.09, 1e8))
    with pytest.raises(ValueError, match="coating"):
        CoatingSink(dmap, {"paint": 1e-3}, np.zeros(dmap.shape), DiscTool(0.03, 0.09, 1e8))
    sink = _sink()
    with pytest.raises(ValueError, match="force"):
        sink.add_tool(_tool(0.0), float("nan"), 0.01)
    with pytest.raises(ValueError, match="dose"):
        sink.start_from(np.full(sink.map.shape, -1.0))


def test_trim_dwell_drops_the_standing_ends_and_sees_the_face():
    from geodmp_drake.coating_contact import face_speed, trim_dwell

    still, move = _tool(0.0), _tool(0.0, v=(0.02, 0.0, 0.0))
    steps = [(still, 0.0, 0.02), (still, 5.0, 0.02), (move, 20.0, 0.02), (still, 20.0, 0.02), (move, 20.0, 0.02),
             (still, 12.0, 0.02), (still, 12.0, 0.02)]
    kept = trim_dwell(steps, 0.09, 2e-3)
    assert [s[0] for s in kept] == [move, still, move]  # a stop within the pass is ground, the ends are not
    assert trim_dwell(steps[:2], 0.09, 2e-3) == []
    # the body origin at rest while the disc tilts: its face (0.09 m down the axis) slides at w x 0.09
    tilting = ToolMotion(np.array([0.0, 0.0, 0.09]), np.array([0.0, 0.0, -1.0]), np.zeros(3),
                         np.array([0.0, 0.1, 0.0]), 0.0)
    assert face_speed(tilting, 0.09) == pytest.approx(0.009, rel=1e-12)
    assert face_speed(tilting, 0.0) == 0.0
    # motion along the axis (pressing down) is not feed
    assert face_speed(_tool(0.0, v=(0.0, 0.0, -0.05)), 0.09) == 0.0
    with pytest.raises(ValueError, match="min_speed"):
        trim_dwell(steps, 0.09, 0.0)
    with pytest.raises(ValueError, match="face_offset"):
        trim_dwell(steps, float("nan"), 2e-3)


def test_overhanging_disc_presses_only_the_part():
    """Half the disc beyond the part's edge: the force goes onto the part's cells under the face, at twice the
    pressure of the disc fully on the part; nothing is dosed beyond the edge."""
    dmap = DoseMap((-0.1, -0.1), (0.1, 0.1), 0.002)
    X, _ = dmap.centres()
    stack = CoatingStack(("paint", "putty"), (1e-3, 2.5e-3), (K_PAINT, K_PUTTY))
    on = X < 0.05
    sink = CoatingSink(dmap, stack, np.zeros(dmap.shape), DiscTool(0.03, 0.09, 1e8), on_part=on)
    _, _, p_on, _ = sink.pressure(_tool(-0.03), 20.0)
    sl, inside, p_edge, _ = sink.pressure(_tool(0.05), 20.0)
    assert np.sum(p_edge) * dmap.cell_area == pytest.approx(20.0, rel=1e-9)
    assert np.mean(p_edge) == pytest.approx(2.0 * np.mean(p_on), rel=0.08)
    sink.add_tool(_tool(0.05, v=(0.0, 0.02, 0.0), spindle=100.0), 20.0, 0.1)
    assert not sink.map.dose[~on].any() and sink.map.dose[on].any()
    for bad in (np.ones((3, 3), dtype=bool), np.zeros(dmap.shape, dtype=bool), np.ones(dmap.shape)):
        with pytest.raises(ValueError, match="on_part"):
            CoatingSink(dmap, stack, np.zeros(dmap.shape), DiscTool(0.03, 0.09, 1e8), on_part=bad)


def test_pass_spacing_where_the_doses_sum_flat():
    from geodmp_drake.coating_plan import flattest_spacing, lattice_ripple, pass_dose_profile

    R = 0.03
    d = pass_dose_profile([0.0, 0.5 * R, R, 1.5 * R], R)
    assert d[0] == pytest.approx(R * R, rel=1e-4)  # int |x| dx over the diameter
    assert d[1] > 0.0 and d[2] == 0.0 and d[3] == 0.0  # off its line the face slides faster, to the rim
    # passes far closer than the disc overlap to a nearly flat sum; a diameter apart they leave gaps
    assert lattice_ripple(0.1 * R, R) < 0.05 < lattice_ripple(2.0 * R, R)
    for near in (0.0145, 0.026):
        s = flattest_spacing(R, near)
        assert abs(s - near) < 0.005
        assert lattice_ripple(s, R) <= lattice_ripple(near, R)
        assert lattice_ripple(s, R) <= min(lattice_ripple(s - 2.5e-4, R), lattice_ripple(s + 2.5e-4, R))
    with pytest.raises(ValueError, match="near"):
        flattest_spacing(R, 0.07)
    with pytest.raises(ValueError, match="radius"):
        pass_dose_profile([0.0], -1.0)
    with pytest.raises(ValueError, match="spacing"):
        lattice_ripple(float("nan"), R)
