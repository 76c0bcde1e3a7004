#!/usr/bin/env python3
"""Reads every mesh file we write with meshio 5 and checks it against the others.

Usage: python3 docs/meshio-check.py FILE [FILE ...]

Each file (.vtu, .vtk, .ply; any other extension meshio knows) is read with meshio.read. The
script checks, for every file:
  - triangles only, at least one point and one cell, every connectivity index in range;
  - the labels `vertex_class` (per point) and `region` (per cell) present, with codes 0-2 and 0-1;
  - the per-vertex fields of xtask's `--mesh-out` (mesh_out::VERTEX_FIELDS) present, finite,
    one value per point;
and, across files of one mesh (the same stem), equal point and cell counts, equal connectivity
and positions equal to 1e-12 (every writer prints 17 significant digits).
It prints one line per file and exits with 1 on the first failed check.
"""

import sys
from pathlib import Path

import meshio
import numpy as np

VERTEX_FIELDS = [
    "mean_curvature_per_r",
    "gaussian_curvature_per_r2",
    "angle_deficit_rad",
    "bending_energy_density_b_per_r2",
    "strain_energy_density_b_per_r2",
]


def fail(path, message):
    print(f"FAIL {path}: {message}")
    sys.exit(1)


def point_field(mesh, name):
    if name in mesh.point_data:
        return np.asarray(mesh.point_data[name]).reshape(-1)
    return None


def cell_field(mesh, name):
    # meshio keeps cell data per cell block (a list); PLY face properties land in cell_data too.
    if name in mesh.cell_data:
        return np.concatenate([np.asarray(b).reshape(-1) for b in mesh.cell_data[name]])
    return None


def check(path):
    mesh = meshio.read(path)
    kinds = [block.type for block in mesh.cells]
    if kinds != ["triangle"]:
        fail(path, f"cell blocks {kinds}, expected one block of triangles")
    tri = mesh.cells[0].data
    n_points, n_cells = len(mesh.points), len(tri)
    if n_points == 0 or n_cells == 0:
        fail(path, "empty mesh")
    if tri.min() < 0 or tri.max() >= n_points:
        fail(path, "connectivity index out of range")
    classes = point_field(mesh, "vertex_class")
    regions = cell_field(mesh, "region")
    if classes is None or len(classes) != n_points or not set(np.unique(classes)) <= {0, 1, 2}:
        fail(path, f"vertex_class missing or not 0/1/2 (point data: {list(mesh.point_data)})")
    if regions is None or len(regions) != n_cells or not set(np.unique(regions)) <= {0, 1}:
        fail(path, f"region missing or not 0/1 (cell data: {list(mesh.cell_data)})")
    for name in VERTEX_FIELDS:
        values = point_field(mesh, name)
        if values is None:
            fail(path, f"point field {name} missing (point data: {list(mesh.point_data)})")
        if len(values) != n_points or not np.all(np.isfinite(values)):
            fail(path, f"point field {name}: {len(values)} values for {n_points} points, or not finite")
    print(
        f"ok   {path}: {n_points} points, {n_cells} triangles, "
        f"{int((regions == 1).sum())} solid; point data {sorted(mesh.point_data)}; "
        f"cell data {sorted(mesh.cell_data)}"
    )
    return mesh


def main(paths):
    if not paths:
        print(__doc__)
        sys.exit(2)
    print(f"meshio {meshio.__version__}, numpy {np.__version__}")
    by_stem = {}
    for p in paths:
        by_stem.setdefault(Path(p).stem, []).append((p, check(p)))
    for stem, meshes in by_stem.items():
        (p0, m0), rest = meshes[0], meshes[1:]
        for p, m in rest:
            if len(m.points) != len(m0.points) or len(m.cells[0].data) != len(m0.cells[0].data):
                fail(p, f"counts differ from {p0}")
            if not np.array_equal(m.cells[0].data, m0.cells[0].data):
                fail(p, f"connectivity differs from {p0}")
            if not np.allclose(m.points, m0.points, rtol=0, atol=1e-12):
                fail(p, f"positions differ from {p0}")
            for name in VERTEX_FIELDS:
                if not np.allclose(point_field(m, name), point_field(m0, name), rtol=1e-12, atol=1e-300):
                    fail(p, f"{name} differs from {p0}")
        if rest:
            print(f"same {stem}: {', '.join(p for p, _ in meshes)} agree")
    print("all files pass")


if __name__ == "__main__":
    main(sys.argv[1:])
