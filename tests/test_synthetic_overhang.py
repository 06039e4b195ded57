"""The operator's disc run past the panel's edge (numpy): the share of the face on the panel, the face held flat on
the panel beyond its edge, and demonstrations that ease the force to keep the pressure."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake.synthetic import FreeformPanel, surface_demonstrations
from geodmp_drake.synthetic_overhang import disc_share_on, overhang_pose

R = 0.03
P = FreeformPanel()
OX, OY = P.origin[0], P.origin[1]
EX, EY = OX + 0.5 * P.size_x, OY + 0.5 * P.size_y  # the +x edge, the +y edge


def _segment_share(d):
    """Share of a disc of radius R beyond a chord at distance d from its centre (by hand)."""
    return (np.arccos(d / R) - (d / R) * np.sqrt(1 - (d / R) ** 2)) / np.pi


def test_share_of_the_disc_on_the_panel():
    share = disc_share_on(P, [OX, EX, EX, EX + 0.01, EX - 0.01, EX + R], [OY, OY, EY, OY, OY, OY], R)
    expected = [1.0, 0.5, 0.25, _segment_share(0.01), 1.0 - _segment_share(0.01), 0.0]
    np.testing.assert_allclose(share, expected, atol=0.01)
    with pytest.raises(ValueError, match="disc_radius"):
        disc_share_on(P, OX, OY, -0.03)
    with pytest.raises(ValueError, match="x/y"):
        disc_share_on(P, np.nan, OY, R)


def test_face_beyond_the_edge_lies_in_the_edge_tangent_plane():
    y = OY + 0.02
    pts, q, (cx, cy) = overhang_pose(P, [OX, EX, EX + 0.01, EX + 0.02], [y] * 4)
    np.testing.assert_allclose(pts[:2], P.point([OX, EX], [y, y]), atol=1e-15)
    np.testing.assert_allclose(q, P.orientation([EX] * 4 if False else cx, cy), atol=0)
    slope = P.gradient(EX, y)[0]
    np.testing.assert_allclose(pts[2:, 2] - pts[1, 2], slope * np.array([0.01, 0.02]), rtol=1e-12)
    np.testing.assert_allclose(q[1:], np.repeat(P.orientation(EX, y)[None], 3, axis=0), atol=1e-15)


def test_demonstrations_past_the_edges_keep_the_pressure():
    quiet = dict(position_noise=0.0, orientation_noise_deg=0.0, force_noise=0.0, force_drift=0.0)
    demos = surface_demonstrations(2, seed=1, margin_x=-0.02, margin_y=0.0075, disc_radius=R, **quiet)
    x = demos[0].position[:, 0]
    assert x.min() == pytest.approx(OX - 0.5 * P.size_x - 0.02) and x.max() == pytest.approx(EX + 0.02)
    d = demos[0]
    share = disc_share_on(P, d.position[:, 0], d.position[:, 1], R)
    cx = np.clip(d.position[:, 0], OX - 0.5 * P.size_x, EX)
    np.testing.assert_allclose(d.force, share * P.force(cx, d.position[:, 1]), rtol=1e-12)
    assert d.force[-1] < 0.35 * d.force[len(d.t) // 2]  # 20 mm past the edge with 7.5 mm to spare at the side
    plain = surface_demonstrations(2, seed=1, **quiet)  # without disc_radius: as before, the force unchanged
    np.testing.assert_allclose(plain[0].force, P.force(plain[0].position[:, 0], plain[0].position[:, 1]), rtol=1e-12)
    with pytest.raises(ValueError, match="margin_x/margin_y"):
        surface_demonstrations(2, margin_x=-0.01)  # past the edges only with the disc's radius
    with pytest.raises(ValueError, match="margin_x/margin_y"):
        surface_demonstrations(2, margin_x=-0.04, disc_radius=R)
    with pytest.raises(ValueError, match="disc_radius"):
        surface_demonstrations(2, disc_radius=0.0)
