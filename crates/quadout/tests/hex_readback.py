"""Reads every hex file quadout wrote with meshio and compares it with the mesh's own arrays.

Usage: python3 hex_readback.py DIR (as written by hexreadback.rs: expected.json and the
files). Prints one `ok <format>` line per format; exits non-zero on the first mismatch.
"""

import json
import sys
import warnings
from pathlib import Path

import meshio
import numpy as np


def blocks(mesh, kind):
    return [c.data for c in mesh.cells if c.type == kind]


def cell_field(mesh, name, kind="hexahedron"):
    data = mesh.cell_data[name]
    kinds = [c.type for c in mesh.cells]
    # Legacy VTK SCALARS come back with shape (n, 1).
    return np.concatenate([np.asarray(d).ravel() for d, k in zip(data, kinds) if k == kind])


def check(fmt, path, exp):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = meshio.read(path)
    points = np.asarray(exp["points"], dtype=float).reshape(-1, 3)
    got_points = np.asarray(mesh.points)
    assert got_points.shape == points.shape, (fmt, got_points.shape, points.shape)
    assert np.array_equal(got_points, points), (fmt, "coordinates differ")
    faces = [np.asarray(f, dtype=np.int64).reshape(-1, 4) for f in exp["faces"]]
    if fmt == "obj_boundary":
        got = np.concatenate(blocks(mesh, "quad"))
        assert np.array_equal(got, np.concatenate(faces)), (fmt, "faces differ")
        print("ok", fmt, len(got))
        return
    hexes = np.asarray(exp["hexes"], dtype=np.int64).reshape(-1, 8)
    (got,) = blocks(mesh, "hexahedron")
    assert got.shape == hexes.shape, (fmt, got.shape, hexes.shape)
    assert np.array_equal(got, hexes), (fmt, "connectivity differs")
    if fmt in ("vtk_ascii", "vtk_binary", "vtu", "vtu_base64", "exodus", "msh"):
        vf, comp = np.asarray(exp["volume_fraction"]), np.asarray(exp["component"])
        assert np.array_equal(cell_field(mesh, "volume_fraction"), vf), (fmt, "vf")
        assert np.array_equal(cell_field(mesh, "component"), comp), (fmt, "component")
        node_z = np.asarray(mesh.point_data["node_z"]).ravel()
        assert np.array_equal(node_z, np.asarray(exp["node_z"])), (fmt, "node_z")
    if fmt in ("exodus", "abaqus"):
        assert sorted(mesh.point_sets) == sorted(exp["node_sets"]), (fmt, list(mesh.point_sets))
        for name, nodes in exp["node_sets"].items():
            got_set = np.sort(np.asarray(mesh.point_sets[name]).ravel())
            assert np.array_equal(got_set, np.asarray(nodes)), (fmt, name)
    if fmt == "abaqus":
        for name, elems in exp["elsets"].items():
            (got_set,) = mesh.cell_sets[name]
            assert np.array_equal(np.sort(got_set) + 1, np.asarray(elems)), (fmt, name)
    if fmt == "msh":
        quads = blocks(mesh, "quad")
        assert len(quads) == len(faces), (fmt, len(quads), len(faces))
        for got_faces, want in zip(quads, faces):
            assert np.array_equal(got_faces, want), (fmt, "boundary faces differ")
        for name in ["block_1"] + exp["set_names"]:
            assert name in mesh.field_data, (fmt, name, list(mesh.field_data))
            assert name in mesh.cell_sets, (fmt, name, list(mesh.cell_sets))
        dims = {name: int(v[1]) for name, v in mesh.field_data.items()}
        assert dims["block_1"] == 3 and all(dims[n] == 2 for n in exp["set_names"]), dims
    print("ok", fmt, len(points), len(hexes))


def main():
    d = Path(sys.argv[1])
    exp = json.loads((d / "expected.json").read_text())
    for fmt, name in exp["files"].items():
        check(fmt, str(d / name), exp)


if __name__ == "__main__":
    main()
