"""Reads every file meshfit's tests wrote with meshio and compares it with the mesh's arrays.

Usage: python3 readback.py DIR. DIR holds expected.json (points, quads, the volume_fraction
field, node sets, side-set group names and the file of each format) and the files. Prints
one `ok <format>` line per format; exits non-zero with a message on the first mismatch.
"""

import json
import sys
import warnings
from pathlib import Path

import meshio
import numpy as np


def quads_of(mesh):
    blocks = [c.data for c in mesh.cells if c.type == "quad"]
    return np.concatenate(blocks) if blocks else np.zeros((0, 4), dtype=int)


def cell_field(mesh, name):
    data = mesh.cell_data[name]
    kinds = [c.type for c in mesh.cells]
    return np.concatenate([np.asarray(d).ravel() for d, k in zip(data, kinds) if k == "quad"])


def check(fmt, path, exp):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = meshio.read(path)
    points = np.asarray(exp["points"], dtype=float).reshape(-1, 2)
    quads = np.asarray(exp["quads"], dtype=np.int64).reshape(-1, 4)
    got_points = np.asarray(mesh.points)[:, :2]
    assert got_points.shape == points.shape, (fmt, got_points.shape, points.shape)
    # Text formats print coordinates with enough digits to round-trip.
    assert np.array_equal(got_points, points), (fmt, "coordinates differ")
    got = quads_of(mesh)
    assert got.shape == quads.shape, (fmt, got.shape, quads.shape)
    assert np.array_equal(got, quads), (fmt, "connectivity differs")
    # Every quad counter-clockwise as read.
    p = got_points[got]
    area2 = sum(p[:, k, 0] * p[:, (k + 1) % 4, 1] - p[:, (k + 1) % 4, 0] * p[:, k, 1] for k in range(4))
    assert (area2 > 0).all(), (fmt, "a quad is not counter-clockwise")
    vf = np.asarray(exp["volume_fraction"])
    if fmt in ("vtk_ascii", "vtk_binary", "vtu", "exodus", "msh"):
        assert np.array_equal(cell_field(mesh, "volume_fraction"), vf), (fmt, "volume_fraction")
    if fmt in ("exodus", "abaqus"):
        for name, nodes in exp["node_sets"].items():
            got_set = np.sort(np.asarray(mesh.point_sets[name]).ravel())
            assert np.array_equal(got_set, np.asarray(nodes)), (fmt, name)
    if fmt == "msh":
        lines = sum(len(c.data) for c in mesh.cells if c.type == "line")
        assert lines == exp["boundary_sides"], (fmt, lines, exp["boundary_sides"])
        for name in exp["groups"]:
            assert name in mesh.field_data, (fmt, name, list(mesh.field_data))
    print("ok", fmt, len(points), len(quads))


def main():
    d = Path(sys.argv[1])
    exp = json.loads((d / "expected.json").read_text())
    for fmt, name in exp["files"].items():
        check(fmt, str(d / name), exp)


if __name__ == "__main__":
    main()
