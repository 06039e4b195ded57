"""Preston removal core (numpy): sliding speeds, the dose map, coating layers, the chamfer cross-sections."""
from __future__ import annotations

import math

import numpy as np
import pytest

from geodmp_drake.chamfer_process import (EdgeCrossSections, chamfer_from_area, clip_half_plane, edge_parameter,
                                          polygon_area, predicted_width)
from geodmp_drake.removal import (CoatingStack, ContactFaces, DoseMap, check_k_p, check_resolution,
                                  preston_volume, rpm_to_rad_s, sliding_speeds)
from geodmp_drake.synthetic import ChamferGeometry


def test_flat_pad_by_hand():
    """A 40 x 40 mm pad pressed with 20 N, sliding at 20 mm/s for 2 s: V = k_p F v t; the map holds it all."""
    k_p, F, v, t = 1e-9, 20.0, 0.02, 2.0
    n = 20
    xs = (np.arange(n) + 0.5) / n * 0.04 - 0.02
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    area = np.full(n * n, (0.04 / n) ** 2)
    pressure = np.full(n * n, F / 0.04 ** 2)
    dmap = DoseMap((-0.1, -0.1), (0.2, 0.1), 0.002)
    dt, total = 4e-3, 0.0
    for k in range(int(t / dt)):
        c = np.column_stack([X.ravel() + v * k * dt, Y.ravel(), np.zeros(n * n)])
        speed = sliding_speeds(c, np.tile([0, 0, 1.0], (n * n, 1)), np.zeros(3), [v, 0, 0], [v * k * dt, 0, 0.005],
                               [0, 0, 1.0], 0.0)
        faces = ContactFaces(c, area, pressure, np.tile([0, 0, 1.0], (n * n, 1)), speed)
        total += preston_volume(k_p, faces.pressure, faces.speed, faces.area, dt)
        dmap.deposit(c[:, :2], faces.dose_rate() * dt, faces.area)
    assert total == pytest.approx(k_p * F * v * t, rel=1e-9)
    assert k_p * dmap.integral() == pytest.approx(total, rel=1e-9)
    assert abs(dmap.lost) <= 1e-9 * dmap.integral()
    # the dose is a band along the path, deepest in the middle of the pad's width
    assert dmap.dose[:, dmap.shape[1] // 2].max() > 0.0 and dmap.dose[:, 0].max() == 0.0


def test_sliding_speed_spindle_and_axis():
    """On the spin axis a face slides at the feed only; off it at omega r (+ feed)."""
    c = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]])
    n = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    s = sliding_speeds(c, n, np.zeros(3), [0.02, 0, 0], [0, 0, 0.1], [0, 0, 1.0], 100.0)
    assert s[0] == pytest.approx(0.02)
    assert s[1] == pytest.approx(math.hypot(0.02, 100.0 * 0.01))
    # motion along the face normal does not slide
    assert sliding_speeds(c[:1], n[:1], np.zeros(3), [0, 0, 0.5], [0, 0, 0.1], [0, 0, 1.0], 0.0)[0] == 0.0
    assert rpm_to_rad_s(60.0) == pytest.approx(2 * math.pi)


def test_coating_layers_piecewise():
    stack = CoatingStack(("paint", "putty"), (2e-3, 2.5e-3), (1e-8, 2e-9), substrate_k_p=0.0)
    dose = np.array([0.0, 1e5, 2e5, 2e5 + 5e5, 1e7])
    rem = stack.removed(dose)
    np.testing.assert_allclose(rem["paint"], [0, 1e-3, 2e-3, 2e-3, 2e-3])
    np.testing.assert_allclose(rem["putty"], [0, 0, 0, 1e-3, 2.5e-3])
    left = stack.remaining(dose)
    np.testing.assert_allclose(left["paint"], [2e-3, 1e-3, 0, 0, 0], atol=1e-15)


@pytest.mark.parametrize("bad", [-1e-9, float("nan"), float("inf"), "x"])
def test_bad_k_p_and_thickness(bad):
    with pytest.raises(ValueError, match="k_p"):
        check_k_p(bad)
    with pytest.raises(ValueError, match="paint.thickness"):
        CoatingStack(("paint",), (bad if bad != "x" else -1.0,), (1e-9,))
    with pytest.raises(ValueError, match="spindle_speed"):
        rpm_to_rad_s(bad)


def test_map_resolution_and_coverage_refused():
    with pytest.raises(ValueError, match="removal.resolution.*coarser than the patch"):
        check_resolution(0.02, 0.03)
    assert check_resolution(0.01, 0.03) == 0.01
    dmap = DoseMap((0.0, 0.0), (0.1, 0.1), 0.002)
    with pytest.raises(ValueError, match="cover the path"):
        dmap.check_covers([[0.05, 0.05], [0.12, 0.05]], 0.0)
    dmap.check_covers([[0.05, 0.05]], 0.03)


def test_polygon_clip_and_area():
    sq = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    assert polygon_area(sq) == pytest.approx(1.0)
    half = clip_half_plane(sq, 1.0, 1.0, 1.0)
    assert polygon_area(half) == pytest.approx(0.5)


def test_cross_section_against_closed_form():
    """Depositing a known volume at a known cut direction gives the closed-form width and angle."""
    geo = ChamferGeometry(bevel=4e-4)
    xs = EdgeCrossSections(geo, (0.0, 0.0, 0.0), k_p=1.0, spacing=1e-3)
    k = int(xs.nearest(0.05))
    area = 1.5e-6
    for theta in (math.radians(45.0), math.radians(50.0)):
        xs.reset()
        xs.volume[k] = area * xs.spacing
        xs.cut_sum[k] = [math.sin(theta), math.cos(theta)]
        w, a = xs.chamfer(k)
        assert w == pytest.approx(chamfer_from_area(area, theta, 4e-4), rel=1e-6)
        assert a == pytest.approx(theta, abs=1e-6)
    # untouched: the supplied 0.4 mm break, 45 deg
    w0, a0 = xs.chamfer(k + 3)
    assert w0 == pytest.approx(4e-4 * math.sqrt(2)) and a0 == pytest.approx(math.pi / 4)
    assert predicted_width(1e-10, 10.0, 9.0, 0.01, break_leg=0.0) == pytest.approx(2 * math.sqrt(1e-10 * 10 * 9 / 0.01))


def test_edge_parameter_inverts_edge():
    geo = ChamferGeometry()
    u = np.linspace(0.0, geo.length, 57)
    p, _, _ = geo.edge(u)
    np.testing.assert_allclose(edge_parameter(geo, p), u, atol=1e-12)


def test_cut_normal_from_spin_axis_tilt():
    """A burr whose spin axis lies in the 45 deg plane cuts at 45 deg; tilted by 5 deg about the edge, at 50."""
    geo = ChamferGeometry(bevel=4e-4)
    xs = EdgeCrossSections(geo, (0.0, 0.0, 0.0), k_p=1.0, spacing=1e-3)
    k = np.array([int(xs.nearest(0.05))])  # first leg: tangent +x, outward -y
    for tilt in (0.0, 5.0):
        th = math.radians(45.0 + tilt)
        axis = np.array([0.0, -math.cos(th), -math.sin(th)])  # outward-down along the cut plane
        na, nb = xs.cut_normals(k, axis)[0]
        assert math.degrees(math.atan2(na, nb)) == pytest.approx(45.0 + tilt, abs=1e-9)


def test_footprint_and_coating_metrics():
    from geodmp_drake.experiments.surface import coating_metrics, footprint_mask
    from geodmp_drake.scenario import Removal

    dmap = DoseMap((0.0, -0.05), (0.2, 0.05), 0.002)
    X, Y = dmap.centres()
    fp = footprint_mask(X, Y, [[0.02, 0.0], [0.18, 0.0]], 0.03)
    assert fp[(np.abs(Y) < 0.029) & (X > 0.02) & (X < 0.18)].all()
    assert not fp[np.abs(Y) > 0.031].any()
    r = Removal()
    k_paint, k_putty = r.coating_k_p
    # left half (x < 0.1): a dose that removes exactly the 2 mm of paint and 0.1 mm of putty; right: only the paint
    dose = np.where(X < 0.1, 2e-3 / k_paint + 1e-4 / k_putty, 1e-3 / k_paint)
    m = coating_metrics(r, dose, X, fp, 0.1)
    assert m["paint_removed_pct"] == pytest.approx(100.0)
    assert m["putty_worn_pct"] == 0.0
    dose = np.where(X < 0.1, 2e-3 / k_paint + 3e-4 / k_putty, 0.5e-3 / k_paint)
    m = coating_metrics(r, dose, X, fp, 0.1)
    assert m["putty_worn_pct_left"] == pytest.approx(100.0) and m["putty_worn_pct_right"] == 0.0
    assert m["paint_removed_pct_right"] == 0.0 and m["paint_removed_pct_left"] == pytest.approx(100.0)


class _FlatModel:
    """What plan_passes reads of a SurfaceModel: its bounds and straight coverage passes over them."""
    bounds = ((0.4599, 0.6401), (-0.0686, 0.0686))

    def coverage_paths(self, n, direction, margin, feed_rate):
        (x0, x1), (y0, y1) = self.bounds
        along, across = ((x0 + margin, x1 - margin), (y0 + margin, y1 - margin))
        if direction == "y":
            along, across = across, along
        out = []
        for k, c in enumerate(np.linspace(*across, n)):
            s = np.linspace(*along, 5)[:: (-1 if k % 2 else 1)]
            xy = np.column_stack([s, np.full(5, c)]) if direction == "x" else np.column_stack([np.full(5, c), s])
            out.append(type("P", (), {"position": np.column_stack([xy, np.zeros(5)])}))
        return out


def test_pass_plans_keep_the_paper_spacing():
    from geodmp_drake.experiments.surface import MARGIN, plan_passes

    paper = plan_passes(_FlatModel(), "paper", 0.02)
    assert [p[0] for p in paper] == [f"a{k}" for k in range(1, 8)] + [f"b{k}" for k in range(1, 7)]
    area = plan_passes(_FlatModel(), "area", 0.02)
    a = sorted(p[1][1] for p in area if p[0][0] == "a")
    b = sorted(p[1][0] for p in area if p[0][0] == "b")
    assert (len(a), len(b)) == (10, 8)
    assert a[0] == pytest.approx(-0.0686) and b[-1] == pytest.approx(0.6401)  # over the whole demonstrated area
    pa = sorted(p[1][1] for p in paper if p[0][0] == "a")
    assert np.diff(a).mean() == pytest.approx(np.diff(pa).mean(), rel=0.06)
    assert pa[0] == pytest.approx(-0.0686 + MARGIN)
    assert [p[0] for p in plan_passes(_FlatModel(), "area", 0.02, quick=True)] == ["a1", "b1"]
    # flat: the same family over the area's full length, spaced where the doses sum flat, centred across it
    from geodmp_drake.coating_plan import lattice_ripple

    flat = plan_passes(_FlatModel(), "flat", 0.02)
    fa = sorted(p[1][1] for p in flat if p[0][0] == "a")
    fb = sorted(p[1][0] for p in flat if p[0][0] == "b")
    assert fa[0] + fa[-1] == pytest.approx(0.0, abs=1e-12) and fb[0] + fb[-1] == pytest.approx(1.1, abs=1e-12)
    assert fa[0] >= -0.0686 and fb[0] >= 0.4599 and fa[0] - np.diff(fa)[0] < -0.0686  # as many as fit
    for got, paper_s in ((np.diff(fa).mean(), np.diff(pa).mean()),
                         (np.diff(fb).mean(), np.diff(sorted(p[1][0] for p in paper if p[0][0] == "b")).mean())):
        assert lattice_ripple(got, 0.03) < lattice_ripple(paper_s, 0.03)
    assert {tuple(p[1]) for p in flat if p[0] == "a1"} == {(0.4599, fa[0])}
    with pytest.raises(ValueError, match="plan"):
        plan_passes(_FlatModel(), "dense", 0.02)


def test_pass_plans_over_demonstrations_run_past_the_edges():
    """Demonstrations run 20 mm past the panel's edges: the paper plan stays where the paper's raster put it, the
    flat plan runs over the grown area (within the limit) at the spacings it had."""
    from geodmp_drake.experiments.surface import paper_inset, plan_passes
    from geodmp_drake.scenario import SurfaceEncoding

    grown = _FlatModel()
    (x0, x1), (y0, y1) = _FlatModel.bounds
    grown.bounds = ((x0 - 0.03, x1 + 0.03), (y0 - 0.0275, y1 + 0.0275))
    inset = paper_inset(SurfaceEncoding(edge_margin=[-0.02, -0.02]))
    assert inset == pytest.approx((0.03, 0.0275))
    assert paper_inset(SurfaceEncoding()) == (0.0, 0.0)
    before = plan_passes(_FlatModel(), "paper", 0.02)
    after = plan_passes(grown, "paper", 0.02, inset=inset)
    np.testing.assert_allclose([p[1] + p[2] for p in after], [p[1] + p[2] for p in before], atol=1e-12)
    flat0, flat = plan_passes(_FlatModel(), "flat", 0.02), plan_passes(grown, "flat", 0.02, inset=inset)
    for key in "ab":
        i = 1 if key == "a" else 0
        c0 = sorted(p[1][i] for p in flat0 if p[0][0] == key)
        c = sorted(p[1][i] for p in flat if p[0][0] == key)
        assert np.diff(c).mean() == pytest.approx(np.diff(c0).mean()) and len(c) > len(c0)
    limit = ((x0 - 0.01, x1 + 0.01), (y0, y1))
    ends = [v[0] for p in plan_passes(grown, "flat", 0.02, limit=limit, inset=inset) if p[0][0] == "a"
            for v in p[1:]]
    assert min(ends) == pytest.approx(x0 - 0.01) and max(ends) == pytest.approx(x1 + 0.01)
    for bad in ((-0.01, 0.0), (0.0, np.nan), (0.1, 0.1)):
        with pytest.raises(ValueError, match="inset"):
            plan_passes(grown, "paper", 0.02, inset=bad)
    with pytest.raises(ValueError, match="feed_rate"):
        plan_passes(grown, "flat", 0.0)
