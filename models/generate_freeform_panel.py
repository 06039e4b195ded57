#!/usr/bin/env python3
"""Generate the free-form panel mesh and SDF from :class:`geodmp_drake.synthetic.FreeformPanel`.

The panel is a closed, outward-wound triangle mesh in the *panel frame* (``FreeformPanel`` with its origin at 0:
z up, centred on the panel): the top surface ``z = h(x, y)``, four vertical sides and a flat bottom at
``z = -thickness`` (fanned from its centre: it is never in contact).

Top surface: every vertex lies exactly on ``h``; the triangles are refined where the surface is curved.  The start
is a grid of :data:`BASE_CELL` (12.5 mm) squares, each split into two right triangles (diagonals alternating); any
triangle whose linear interpolation deviates from ``h`` by more than 95 % of ``tolerance`` somewhere (sampled on a
barycentric lattice of :data:`ERROR_SAMPLES` steps per edge, so that the maximum between the samples stays below
``tolerance``) is bisected at its longest edge, together with the neighbour across that edge (newest-vertex
bisection: no hanging vertices, the triangles stay right triangles of legs 12.5 / sqrt(2)^k mm), until none does.
With the default :data:`FACET_TOLERANCE` = 0.1 mm this gives legs of 4.4-6.3 mm at the crest of the bump and in the
dip (curvature up to 10 1/m), 8.8 mm on most of the panel and 12.5 mm on its flattest parts: 868 top triangles
(1036 in all), largest deviation 0.095 mm.

Why this tolerance: a compliant disc on a rigid mesh makes one contact polygon per piece of a tetrahedron cut by
a triangle, and the plant step's cost grows with their number (3.5-4 us per polygon here).  Measured on the whole
``diagrams/surface.yaml`` run (pydrake 1.51.1, the disc's resolution hint 0.02 m): this mesh gives a real-time
factor of 1.20 (about 100 contact polygons, 0.37 ms per contact query); a 0.02 mm tolerance (4600 triangles) gives
0.75 (about 240 polygons) and, with the disc's hint at 0.01 m, 0.57 (315 polygons, 1.0 ms per query).  The force
tracking is the same on all of them (normal-force RMS error 0.93 / 0.86 / 0.88 %): the 30 mm disc spans several
facets and its compliant pad averages their 0.1 mm.

Usage (from the repository root)::

    python models/generate_freeform_panel.py [--tolerance 1e-4] [--thickness 0.03]

writes ``models/meshes/freeform_panel.obj`` and ``models/freeform_panel.sdf``.  Both files are committed; rerun
the script whenever ``FreeformPanel``'s defaults change (``tests/test_models.py`` checks that they match).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

MODELS_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(MODELS_DIR.parent))
sys.path.insert(0, str(MODELS_DIR))

from generate_chamfer_workpiece import check_outward, static_mesh_sdf, strip, write_obj  # noqa: E402

from geodmp_drake.synthetic import FreeformPanel  # noqa: E402

MESH_NAME = "meshes/freeform_panel.obj"
SDF_NAME = "freeform_panel.sdf"
FACET_TOLERANCE = 1e-4  # [m] largest deviation of the top triangles from h(x, y)
BASE_CELL = 0.0125  # [m] side of the squares the refinement starts from (rounded to whole cells over the panel)
ERROR_SAMPLES = 8  # barycentric lattice steps per triangle edge at which the deviation is checked ...
SAMPLE_MARGIN = 0.95  # ... against this fraction of the tolerance (the maximum may fall between the samples)
THICKNESS = 0.03  # [m] depth of the flat bottom below the panel frame's z = 0 (the surface is -12 .. +15 mm)
MAX_TRIANGLES = 200_000


def panel_frame(panel: FreeformPanel | None = None) -> FreeformPanel:
    """The panel with its origin at 0, so its coordinates are panel-frame coordinates."""
    return dataclasses.replace(panel or FreeformPanel(), origin=(0.0, 0.0, 0.0))


def _lattice(samples: int) -> np.ndarray:
    """Barycentric weights (S, 3) of a lattice with ``samples`` steps per edge (corners included)."""
    k = np.arange(samples + 1)
    a, b = np.meshgrid(k, k, indexing="ij")
    keep = a + b <= samples
    return np.column_stack([a[keep], b[keep], samples - a[keep] - b[keep]]) / samples


def facet_errors(panel: FreeformPanel, xy: np.ndarray, tris: np.ndarray, samples: int = ERROR_SAMPLES) -> np.ndarray:
    """Per triangle, the largest ``|linear interpolation - h|`` [m] on its barycentric lattice (panel frame).

    ``xy`` (V, 2) are the vertices' plan positions (their heights are ``h`` there), ``tris`` (F, 3) indices."""
    w = _lattice(samples)
    z = panel.height(xy[:, 0], xy[:, 1])
    p = np.einsum("sk,fkd->fsd", w, xy[tris])
    return np.abs(np.einsum("sk,fk->fs", w, z[tris]) - panel.height(p[..., 0], p[..., 1])).max(axis=1)


class _Bisection:
    """Newest-vertex bisection of a triangulation of the plane; each triangle is (apex, v1, v2), counter-clockwise,
    refined at its edge v1-v2 (the one opposite its newest vertex)."""

    def __init__(self, xy: list, tris: list):
        self.xy, self.tris, self.alive = xy, [], []
        self.edges: dict = {}  # undirected edge -> set of live triangles using it
        self.midpoints: dict = {}
        for t in tris:
            self._add(t)

    @staticmethod
    def _key(u: int, v: int) -> tuple:
        return (u, v) if u < v else (v, u)

    def _add(self, t: tuple) -> None:
        k = len(self.tris)
        self.tris.append(t)
        self.alive.append(True)
        for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            self.edges.setdefault(self._key(*e), set()).add(k)

    def _bisect(self, k: int) -> None:
        v0, v1, v2 = self.tris[k]
        key = self._key(v1, v2)
        if key not in self.midpoints:
            (x1, y1), (x2, y2) = self.xy[v1], self.xy[v2]
            self.xy.append((0.5 * (x1 + x2), 0.5 * (y1 + y2)))
            self.midpoints[key] = len(self.xy) - 1
        m = self.midpoints[key]
        self.alive[k] = False
        for e in ((v0, v1), (v1, v2), (v2, v0)):
            self.edges[self._key(*e)].discard(k)
        self._add((m, v0, v1))
        self._add((m, v2, v0))

    def _neighbour(self, k: int):
        _, v1, v2 = self.tris[k]
        others = [n for n in self.edges[self._key(v1, v2)] if n != k]
        return others[0] if others else None

    def refine(self, k: int) -> None:
        """Bisect triangle ``k`` and, to keep the mesh conforming, its neighbour across the refinement edge (after
        refining that neighbour first if its own refinement edge is another one)."""
        n = self._neighbour(k)
        if n is not None:
            if self._key(*self.tris[n][1:]) != self._key(*self.tris[k][1:]):
                self.refine(n)
                n = self._neighbour(k)
            self._bisect(n)
        self._bisect(k)

    def live(self) -> list:
        return [k for k, a in enumerate(self.alive) if a]


def refine_top(panel: FreeformPanel, tolerance: float = FACET_TOLERANCE,
               base_cell: float = BASE_CELL) -> tuple[np.ndarray, np.ndarray]:
    """Plan positions (V, 2) and counter-clockwise triangles (F, 3) of the top surface, refined until every
    triangle is within ``tolerance`` [m] of ``h`` (see the module docstring); panel frame."""
    if not np.isfinite(tolerance) or not 1e-7 <= tolerance <= 1e-3:
        raise ValueError(f"tolerance: expected a facet tolerance in [1e-7, 1e-3] m, got {tolerance}")
    if not np.isfinite(base_cell) or not 1e-3 <= base_cell <= 0.05:
        raise ValueError(f"base_cell: expected a cell size in [0.001, 0.05] m, got {base_cell}")
    nx = max(2, int(round(panel.size_x / base_cell)))
    ny = max(2, int(round(panel.size_y / base_cell)))
    xs = np.linspace(-0.5 * panel.size_x, 0.5 * panel.size_x, nx + 1)
    ys = np.linspace(-0.5 * panel.size_y, 0.5 * panel.size_y, ny + 1)
    xy = [(float(x), float(y)) for x in xs for y in ys]
    tris = []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = i * (ny + 1) + j, (i + 1) * (ny + 1) + j, (i + 1) * (ny + 1) + j + 1, i * (ny + 1) + j + 1
            tris += [(b, c, a), (d, a, c)] if (i + j) % 2 == 0 else [(a, b, d), (c, d, b)]
    mesh = _Bisection(xy, tris)
    while True:
        live = mesh.live()
        err = facet_errors(panel, np.array(mesh.xy), np.array([mesh.tris[k] for k in live]))
        bad = [k for k, e in zip(live, err) if e > SAMPLE_MARGIN * tolerance]
        if not bad:
            return np.array(mesh.xy), np.array([mesh.tris[k] for k in live], dtype=int)
        if len(live) > MAX_TRIANGLES:
            raise ValueError(f"tolerance: {tolerance} m needs more than {MAX_TRIANGLES} triangles")
        for k in bad:
            if mesh.alive[k]:
                mesh.refine(k)


def _boundary_ring(tris: np.ndarray) -> np.ndarray:
    """Vertices of the outer boundary in order (counter-clockwise, as the triangles' boundary edges run)."""
    directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    keys, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    single = {tuple(k) for k in keys[counts == 1]}
    nxt = {int(a): int(b) for a, b in directed if (min(a, b), max(a, b)) in single}
    ring = [min(nxt)]
    while nxt[ring[-1]] != ring[0]:
        ring.append(nxt[ring[-1]])
    return np.array(ring, dtype=int)


def build_mesh(panel: FreeformPanel | None = None, tolerance: float = FACET_TOLERANCE,
               thickness: float = THICKNESS) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and outward-wound triangles (F, 3) of the closed panel surface, in the panel frame."""
    panel = panel_frame(panel)
    xy, top_tris = refine_top(panel, tolerance)
    z = panel.height(xy[:, 0], xy[:, 1])
    if not np.isfinite(thickness) or thickness <= -z.min():
        raise ValueError(f"thickness: expected a depth below the lowest point of the surface "
                         f"({-z.min():.4f} m), got {thickness}")
    top = np.column_stack([xy, z])
    ring = _boundary_ring(top_tris)
    base = len(top) + np.arange(len(ring))  # bottom vertex k lies below ring[k]
    centre = len(top) + len(ring)
    vertices = np.vstack([top, top[ring] * [1.0, 1.0, 0.0] - [0.0, 0.0, thickness], [[0.0, 0.0, -thickness]]])
    closed = np.append(np.arange(len(ring)), 0)
    faces = [tuple(t) for t in top_tris]
    faces += strip(base[closed], ring[closed])  # sides: the ring runs counter-clockwise, so lower -> upper faces out
    faces += [(centre, base[(k + 1) % len(ring)], base[k]) for k in range(len(ring))]  # bottom, seen from -z
    tris = np.array(faces, dtype=int)
    check_outward(vertices, tris, "freeform panel")
    return vertices, tris


def top_surface_error(vertices: np.ndarray, tris: np.ndarray, panel: FreeformPanel | None = None,
                      samples: int = 3 * ERROR_SAMPLES) -> float:
    """Largest ``|mesh - h|`` [m] over the upward-facing triangles of a finished mesh (its own vertex heights,
    so it checks a mesh read back from a file too), on a barycentric lattice of ``samples`` steps per edge."""
    panel = panel_frame(panel)
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(tris, dtype=int)
    normal_z = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])[:, 2]
    top = t[normal_z > 1e-12]
    w = _lattice(samples)
    p = np.einsum("sk,fkd->fsd", w, v[top])
    return float(np.abs(p[..., 2] - panel.height(p[..., 0], p[..., 1])).max())


def sdf_text(panel: FreeformPanel, tolerance: float = FACET_TOLERANCE, thickness: float = THICKNESS,
             mesh_name: str = MESH_NAME) -> str:
    """SDF of the static panel: one link at the model frame, the mesh as visual and rigid-hydroelastic collision."""
    comment = f"""  Free-form panel for geodmp_drake, generated by models/generate_freeform_panel.py from
  geodmp_drake.synthetic.FreeformPanel(size_x={panel.size_x}, size_y={panel.size_y}, bumps={panel.bumps},
  saddle={panel.saddle}): top surface within {tolerance * 1e3:g} mm of h(x, y), bottom at z = -{thickness}.
  Do not edit by hand: rerun the script.
  Model frame = link `panel` frame = the panel frame of FreeformPanel (z up, centred on the panel, axes parallel to
  the world's).  Weld it to the world at FreeformPanel.origin (the scenario's workpiece_position)."""
    return static_mesh_sdf(comment, "freeform_panel", "panel", mesh_name, "0.60 0.62 0.66 1")


def generate(out_dir: Path = MODELS_DIR, panel: FreeformPanel | None = None, tolerance: float = FACET_TOLERANCE,
             thickness: float = THICKNESS) -> Path:
    """Write the mesh and the SDF into ``out_dir``; return the SDF path."""
    panel = panel_frame(panel)
    vertices, tris = build_mesh(panel, tolerance, thickness)
    write_obj(Path(out_dir) / MESH_NAME, vertices, tris,
              f"free-form panel, generated by models/generate_freeform_panel.py; units: m; {len(tris)} triangles")
    sdf_path = Path(out_dir) / SDF_NAME
    sdf_path.write_text(sdf_text(panel, tolerance, thickness))
    return sdf_path


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, default=FACET_TOLERANCE,
                        help=f"facet tolerance [m] of the top surface (default {FACET_TOLERANCE})")
    parser.add_argument("--thickness", type=float, default=THICKNESS, help=f"bottom depth [m] (default {THICKNESS})")
    parser.add_argument("--out-dir", type=Path, default=MODELS_DIR, help="models directory to write into")
    args = parser.parse_args(argv)
    path = generate(args.out_dir, tolerance=args.tolerance, thickness=args.thickness)
    vertices, tris = build_mesh(None, args.tolerance, args.thickness)
    print(f"wrote {path} and {Path(args.out_dir) / MESH_NAME}: {len(tris)} triangles, top surface within "
          f"{top_surface_error(vertices, tris) * 1e3:.4f} mm of h(x, y)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
