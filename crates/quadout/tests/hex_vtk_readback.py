"""Reads quadout's hex VTU, legacy VTK and Exodus II files with VTK itself (ParaView's
readers; the Exodus reader is SEACAS libexodus) and compares with expected.json.

Usage: python3 hex_vtk_readback.py DIR (as written by hexreadback.rs). Prints `ok` lines.
"""

import json
import sys
from pathlib import Path

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main():
    d = Path(sys.argv[1])
    exp = json.loads((d / "expected.json").read_text())
    points = np.asarray(exp["points"], dtype=float).reshape(-1, 3)
    hexes = np.asarray(exp["hexes"], dtype=np.int64).reshape(-1, 8)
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
        assert np.array_equal(vtk_to_numpy(ug.GetPoints().GetData()), points), fmt
        conn = vtk_to_numpy(ug.GetCells().GetConnectivityArray()).reshape(-1, 8)
        assert np.array_equal(conn, hexes), fmt
        assert (vtk_to_numpy(ug.GetCellTypesArray()) == 12).all(), fmt
        assert np.array_equal(vtk_to_numpy(ug.GetCellData().GetArray("volume_fraction")), vf), fmt
        # VTK's own hexahedron volume is positive: the node order is VTK's.
        q = vtk.vtkMeshQuality()
        q.SetInputData(ug)
        q.SetHexQualityMeasureToVolume()
        q.Update()
        vols = vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality"))
        assert (vols > 0).all(), (fmt, vols.min())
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
        assert [n.split(":")[0] for n in got] == names, (got, names)
    mb = r.GetOutput()

    def sub(index):
        group = mb.GetBlock(index)
        return [group.GetBlock(k) for k in range(group.GetNumberOfBlocks())]

    (block,) = sub(0)
    assert block.GetNumberOfCells() == len(hexes)
    assert block.GetNumberOfPoints() == len(points)
    assert np.array_equal(vtk_to_numpy(block.GetCellData().GetArray("volume_fraction")), vf)

    # Side sets: VTK turns each (element, side) into a quad by the Exodus HEX8 side table;
    # its corners must be the face's (float32 in VTK: compare rounded), in an order whose
    # normal points the same way as the face's.
    def r4(p):
        return tuple(round(float(x), 4) for x in p)

    for b, want in zip(sub(4), exp["face_points"]):
        assert b.GetNumberOfCells() == len(want), (b.GetNumberOfCells(), len(want))
        pts = vtk_to_numpy(b.GetPoints().GetData())
        got = {}
        for c in range(b.GetNumberOfCells()):
            ids = b.GetCell(c).GetPointIds()
            corners = [pts[ids.GetId(k)] for k in range(ids.GetNumberOfIds())]
            n = np.cross(corners[1] - corners[0], corners[2] - corners[1])
            got[frozenset(r4(p) for p in corners)] = n / np.linalg.norm(n)
        for face in want:
            face = np.asarray(face)
            key = frozenset(r4(p) for p in face)
            assert key in got, ("side set face missing", key)
            n = np.cross(face[1] - face[0], face[2] - face[1])
            assert np.dot(got[key], n / np.linalg.norm(n)) > 0.99, ("side orientation", key)
    nodes = [b.GetNumberOfPoints() for b in sub(7)]
    assert nodes == [len(exp["node_sets"][n]) for n in names], nodes
    print("ok exodus")


if __name__ == "__main__":
    main()
