#!/usr/bin/env python3
"""Generate the chamfer workpiece mesh and SDF from :class:`geodmp_drake.synthetic.ChamferGeometry`.

The plate is the D shape of the demonstration (rectangle ``x in [-leg_length, 0], y in [-radius, radius]``
united with the half disc ``x >= 0`` of ``radius``), top face at ``z = 0``, bottom at ``z = -thickness``.  A 45 deg
bevel of leg ``bevel`` is cut along the outer top edge of the three outer sides (both legs and the half circle);
the flat end at ``x = -leg_length`` stays square (its face is a hexagon).  The model frame is the workpiece frame
of ``ChamferGeometry``, so ``ChamferGeometry().tool_pose(u)`` lies on the bevel's mid-line.

Usage (from the repository root)::

    python models/generate_chamfer_workpiece.py [--arc-segments 64]

writes ``models/meshes/chamfer_workpiece.obj`` and ``models/chamfer_workpiece.sdf``.  Both files are committed;
rerun the script whenever ``ChamferGeometry``'s defaults change.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

MODELS_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(MODELS_DIR.parent))

from geodmp_drake.synthetic import ChamferGeometry  # noqa: E402

MESH_NAME = "meshes/chamfer_workpiece.obj"
SDF_NAME = "chamfer_workpiece.sdf"


def outline_parameters(geometry: ChamferGeometry, arc_segments: int) -> np.ndarray:
    """Edge-length samples of the outer outline: the two leg ends and ``arc_segments`` pieces of the half circle.

    The samples are symmetric (sample ``i`` mirrors sample ``N-1-i`` about ``y = 0``).
    """
    if int(arc_segments) != arc_segments or arc_segments < 4:
        raise ValueError(f"arc_segments: expected an integer >= 4, got {arc_segments}")
    L, arc = geometry.leg_length, np.pi * geometry.radius
    arc_u = L + arc * np.arange(int(arc_segments) + 1) / int(arc_segments)
    return np.concatenate([[0.0], arc_u, [2.0 * L + arc]])


def vertex_rings(geometry: ChamferGeometry, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three outline rings (N, 3): top-face border (inset by ``bevel``, z=0), bevel foot (z=-bevel), bottom."""
    p, _, nrm = geometry.edge(u)
    top = p - geometry.bevel * nrm
    foot = p + np.array([0.0, 0.0, -geometry.bevel])
    bottom = p + np.array([0.0, 0.0, -geometry.thickness])
    return top, foot, bottom


def strip(a: np.ndarray, b: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles joining two index polylines ``a`` and ``b`` of equal length (quad i = a_i a_i+1 b_i+1 b_i)."""
    tris = []
    for i in range(len(a) - 1):
        tris.append((a[i], a[i + 1], b[i + 1]))
        tris.append((a[i], b[i + 1], b[i]))
    return tris


def cap(ring: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles of a planar face bounded by a mirror-symmetric ring: strips between sample i and N-1-i."""
    n = len(ring)
    tris = []
    for i in range((n - 1) // 2):
        j = n - 1 - i
        if j - 1 > i + 1:
            tris.append((ring[i], ring[i + 1], ring[j - 1]))
            tris.append((ring[i], ring[j - 1], ring[j]))
        else:  # the last, odd sample meets both sides
            tris.append((ring[i], ring[i + 1], ring[j]))
    return tris


def build_mesh(geometry: ChamferGeometry, arc_segments: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and outward-wound triangles (F, 3) of the closed, watertight workpiece surface."""
    u = outline_parameters(geometry, arc_segments)
    n = len(u)
    top, foot, bottom = vertex_rings(geometry, u)
    vertices = np.vstack([top, foot, bottom])
    it, jf, kb = np.arange(n), np.arange(n) + n, np.arange(n) + 2 * n
    # The outline runs counter-clockwise seen from above (+z), so strips from a lower to an upper ring face out.
    faces = strip(jf, it) + strip(kb, jf)
    faces += [tuple(t) for t in cap(it)]                         # top, seen from +z: counter-clockwise
    faces += [(c, b, a) for a, b, c in cap(kb)]                 # bottom: reversed
    end = [kb[0], jf[0], it[0], it[-1], jf[-1], kb[-1]]         # x = -leg_length, a convex hexagon
    faces += [(end[0], end[k], end[k + 1]) for k in range(1, 5)]
    tris = np.array(faces, dtype=int)
    check_outward(vertices, tris)
    return vertices, tris


def check_outward(vertices: np.ndarray, tris: np.ndarray, name: str = "chamfer") -> None:
    """Raise if the surface is not closed with outward normals (divergence theorem: volume must be positive)."""
    a, b, c = vertices[tris[:, 0]], vertices[tris[:, 1]], vertices[tris[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    consistent = len(np.unique(directed, axis=0)) == len(directed)  # each edge once in each direction
    if volume <= 0.0 or np.any(counts != 2) or not consistent:
        raise RuntimeError(f"{name} mesh is not closed and outward (volume {volume:.3g}, edge uses {set(counts)}, "
                           f"consistently wound: {consistent})")


def write_obj(path: Path, vertices: np.ndarray, tris: np.ndarray,
              header: str = "chamfer workpiece, generated by models/generate_chamfer_workpiece.py; units: m") -> None:
    """Write a Wavefront OBJ (1-based indices) with a one-line ``header`` comment."""
    lines = [f"# {header}"]
    lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in tris]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def static_mesh_sdf(comment: str, model: str, link: str, mesh_name: str, diffuse: str) -> str:
    """SDF of a static workpiece: one link at the model frame with the mesh ``mesh_name`` as its visual and as its
    rigid-hydroelastic collision (friction 0.3); ``comment`` (already indented lines) heads the file."""
    return f"""<?xml version="1.0"?>
<!--
{comment}
-->
<sdf version="1.7" xmlns:drake="http://drake.mit.edu">
  <model name="{model}">
    <link name="{link}">
      <inertial>
        <mass>2.0</mass>
        <inertia><ixx>1e-3</ixx><ixy>0</ixy><ixz>0</ixz><iyy>1e-3</iyy><iyz>0</iyz><izz>1e-3</izz></inertia>
      </inertial>
      <visual name="visual">
        <geometry><mesh><uri>{mesh_name}</uri></mesh></geometry>
        <material><diffuse>{diffuse}</diffuse></material>
      </visual>
      <collision name="collision">
        <geometry><mesh><uri>{mesh_name}</uri></mesh></geometry>
        <drake:proximity_properties>
          <drake:rigid_hydroelastic/>
          <drake:hunt_crossley_dissipation>5.0</drake:hunt_crossley_dissipation>
          <drake:mu_dynamic>0.3</drake:mu_dynamic>
          <drake:mu_static>0.3</drake:mu_static>
        </drake:proximity_properties>
      </collision>
    </link>
  </model>
</sdf>
"""


def sdf_text(geometry: ChamferGeometry, mesh_name: str = MESH_NAME) -> str:
    """SDF of the static workpiece: one link at the model frame, the mesh as visual and rigid-hydroelastic collision."""
    comment = f"""  Chamfer workpiece for geodmp_drake, generated by models/generate_chamfer_workpiece.py from
  geodmp_drake.synthetic.ChamferGeometry(leg_length={geometry.leg_length}, radius={geometry.radius},
  bevel={geometry.bevel}, thickness={geometry.thickness}).  Do not edit by hand: rerun the script.
  Model frame = link `workpiece` frame = the workpiece frame of ChamferGeometry (z up, top face at z = 0,
  half-circle centre at the origin, legs towards -x).  Weld it to the world at the workpiece pose."""
    return static_mesh_sdf(comment, "chamfer_workpiece", "workpiece", mesh_name, "0.72 0.74 0.78 1")


def generate(out_dir: Path = MODELS_DIR, geometry: ChamferGeometry | None = None, arc_segments: int = 64) -> Path:
    """Write the mesh and the SDF into ``out_dir``; return the SDF path."""
    geometry = geometry or ChamferGeometry()
    vertices, tris = build_mesh(geometry, arc_segments)
    write_obj(Path(out_dir) / MESH_NAME, vertices, tris)
    sdf_path = Path(out_dir) / SDF_NAME
    sdf_path.write_text(sdf_text(geometry))
    return sdf_path


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arc-segments", type=int, default=64, help="pieces of the half circle (default 64)")
    parser.add_argument("--out-dir", type=Path, default=MODELS_DIR, help="models directory to write into")
    args = parser.parse_args(argv)
    path = generate(args.out_dir, arc_segments=args.arc_segments)
    print(f"wrote {path} and {Path(args.out_dir) / MESH_NAME}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
