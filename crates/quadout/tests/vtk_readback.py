"""Reads quadout's VTU, legacy VTK and Exodus II files with VTK itself (the readers ParaView
uses; VTK's Exodus reader is built on SEACAS libexodus) and compares with expected.json.

Usage: python3 vtk_readback.py DIR (as written by readback.rs). Prints `ok <format>` lines.
"""

import json
import sys
from pathlib import Path

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def grid_arrays(ug):
    pts = vtk_to_numpy(ug.GetPoints().GetData())[:, :2]
    conn = vtk_to_numpy(ug.GetCells().GetConnectivityArray()).reshape(-1, 4)
    types = vtk_to_numpy(ug.GetCellTypesArray())
    return pts, conn, types


def main():
    d = Path(sys.argv[1])
    exp = json.loads((d / "expected.json").read_text())
    points = np.asarray(exp["points"], dtype=float).reshape(-1, 2)
    quads = np.asarray(exp["quads"], dtype=np.int64).reshape(-1, 4)
    vf = np.asarray(exp["volume_fraction"])
    readers = {
        "vtu": vtk.vtkXMLUnstructuredGridReader,
        "vtu_base64": vtk.vtkXMLUnstructuredGridReader,
        "vtk_binary": vtk.vtkUnstructuredGridReader,
        "vtk_ascii": vtk.vtkUnstructuredGridReader,
    }
    for fmt, cls in readers.items():
        r = cls()
        r.SetFileName(str(d / exp["files"][fmt]))
        r.Update()
        ug = r.GetOutput()
        pts, conn, types = grid_arrays(ug)
        assert np.array_equal(pts, points), fmt
        assert np.array_equal(conn, quads), fmt
        assert (types == 9).all(), fmt
        got_vf = vtk_to_numpy(ug.GetCellData().GetArray("volume_fraction"))
        assert np.array_equal(got_vf, vf), fmt
        print("ok", fmt)

    r = vtk.vtkExodusIIReader()
    r.SetFileName(str(d / exp["files"]["exodus"]))
    r.UpdateInformation()
    for kind in (r.NODE_SET, r.SIDE_SET):
        for i in range(r.GetNumberOfObjects(kind)):
            r.SetObjectStatus(kind, i, 1)
    r.SetElementResultArrayStatus("volume_fraction", 1)
    r.Update()
    names = exp["set_names"]
    for kind in (r.NODE_SET, r.SIDE_SET):
        got = [r.GetObjectName(kind, i) for i in range(r.GetNumberOfObjects(kind))]
        # VTK names sets "<name>" or "<name>: ..." depending on the version.
        assert [n.split(":")[0] for n in got] == names, (got, names)
    mb = r.GetOutput()

    def sub(index):
        group = mb.GetBlock(index)
        return [group.GetBlock(k) for k in range(group.GetNumberOfBlocks())]

    # The multiblock's groups: 0 element blocks, 4 side sets, 7 node sets.
    (block,) = sub(0)
    assert block.GetNumberOfCells() == len(quads), block.GetNumberOfCells()
    assert block.GetNumberOfPoints() == len(points)
    got_vf = vtk_to_numpy(block.GetCellData().GetArray("volume_fraction"))
    assert np.array_equal(got_vf, vf)
    sides = [b.GetNumberOfCells() for b in sub(4)]
    assert sides == exp["side_set_sizes"], (sides, exp["side_set_sizes"])
    # VTK stores side set points as float32: compare rounded.
    def edge(x0, y0, x1, y1):
        r = lambda v: round(float(v), 4)
        return tuple(sorted([(r(x0), r(y0)), (r(x1), r(y1))]))

    # Each side is the right edge of the right element (Exodus QUAD4 side numbering).
    for b, want in zip(sub(4), exp["side_set_edges"]):
        pts = vtk_to_numpy(b.GetPoints().GetData())[:, :2]
        got = set()
        for c in range(b.GetNumberOfCells()):
            ids = b.GetCell(c).GetPointIds()
            p0, p1 = pts[ids.GetId(0)], pts[ids.GetId(1)]
            got.add(edge(*p0, *p1))
        want = {edge(*e) for e in want}
        assert got == want, ("side set edges differ", len(got), len(want), sorted(got - want)[:4], sorted(want - got)[:4])
    nodes = [b.GetNumberOfPoints() for b in sub(7)]
    assert nodes == [len(exp["node_sets"][n]) for n in names], nodes
    print("ok exodus")


if __name__ == "__main__":
    main()
