"""Side-by-side peers for `cargo xtask bench peers`: libigl's 2D winding numbers and
shapely's clipped areas, on the same fixture and points as vfmesh, with agreement checks.

usage: python3 winding_peers.py SOUP.txt N OURS_WINDING.f64 OURS_FRACTIONS.npy
"""
import sys
import time

import numpy as np


def load(path):
    rings = []
    for line in open(path):
        v = np.array(line.split(), dtype=float)
        if len(v) >= 4:
            rings.append(v.reshape(-1, 2))
    return rings


def main():
    path, n, ours_w, ours_vf = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    rings = load(path)
    pts = np.concatenate(rings)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    h = (hi - lo) / n
    ii, jj = np.meshgrid(np.arange(n), np.arange(n))
    centres = np.column_stack([(ii.ravel() + 0.5) * h[0] + lo[0], (jj.ravel() + 0.5) * h[1] + lo[1]])

    import igl
    verts, edges, k = [], [], 0
    for r in rings:
        verts.append(r)
        m = len(r)
        edges.append(np.column_stack([np.arange(k, k + m - 1), np.arange(k + 1, k + m)]))
        k += m
    V = np.ascontiguousarray(np.concatenate(verts))
    F = np.ascontiguousarray(np.concatenate(edges)).astype(np.int64)
    t0 = time.perf_counter()
    w = igl.winding_number(V, F, np.ascontiguousarray(centres))
    t_igl = time.perf_counter() - t0
    ours = np.fromfile(ours_w, dtype="<f8")
    print(f"libigl winding_number: {len(centres)} points x {len(F)} segments: {t_igl:.3f} s; "
          f"max |libigl - vfmesh| = {np.abs(w - ours).max():.2e}")

    import shapely
    boxes_all = shapely.box(centres[:, 0] - h[0] / 2, centres[:, 1] - h[1] / 2,
                            centres[:, 0] + h[0] / 2, centres[:, 1] + h[1] / 2)
    t0 = time.perf_counter()
    area = np.zeros(len(centres))
    tree = shapely.STRtree(boxes_all)
    for r in rings:
        poly = shapely.Polygon(r)
        sign = 1.0 if shapely.is_ccw(shapely.LinearRing(r)) else -1.0
        idx = tree.query(poly)
        area[idx] += sign * shapely.area(shapely.intersection(boxes_all[idx], poly))
    t_shapely = time.perf_counter() - t0
    vf = np.load(ours_vf).ravel()
    print(f"shapely clipped areas: {len(centres)} cells x {len(rings)} rings: {t_shapely:.3f} s; "
          f"max |shapely - vfmesh exact| = {np.abs(area / (h[0] * h[1]) - vf).max():.2e}")


if __name__ == "__main__":
    main()
