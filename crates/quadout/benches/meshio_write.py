"""The meshio side of BENCHMARKS.md: writes a fully retained N x N grid (the same nodes and
quads quadout writes, built with numpy) as uncompressed binary VTU and as Exodus II, and
prints wall time, MB written, MB/s and peak RSS, in the format of examples/bench_write.rs.

Usage: python3 meshio_write.py N DIR [vtu,exodus]
"""

import resource
import sys
import time
from pathlib import Path

import meshio
import numpy as np


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
    d = Path(sys.argv[2] if len(sys.argv) > 2 else "/tmp")
    formats = (sys.argv[3] if len(sys.argv) > 3 else "vtu,exodus").split(",")
    d.mkdir(parents=True, exist_ok=True)
    t = time.perf_counter()
    # Nodes in row-major grid-node order on the unit square, as quadout numbers them.
    h = 1.0 / n
    jj, ii = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    points = np.column_stack([ii.ravel() * h, jj.ravel() * h])
    ci, cj = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    n0 = (cj * (n + 1) + ci).ravel()
    quads = np.column_stack([n0, n0 + 1, n0 + n + 2, n0 + n + 1])
    # VTU needs 3D points (meshio would append z itself); Exodus takes the 2D ones.
    mesh2 = meshio.Mesh(points, [("quad", quads)])
    mesh3 = meshio.Mesh(np.column_stack([points, np.zeros(len(points))]), [("quad", quads)])
    print(
        f"build n={n} nodes={len(points)} quads={len(quads)} "
        f"time={time.perf_counter() - t:.3f}s peak_rss={peak_rss_mb():.0f}MB"
    )
    for f in formats:
        path = d / f"meshio_{n}_{f}.{'vtu' if f == 'vtu' else 'exo'}"
        t = time.perf_counter()
        if f == "vtu":
            meshio.vtu.write(str(path), mesh3, binary=True, compression=None)
        elif f == "exodus":
            meshio.exodus.write(str(path), mesh2)
        else:
            raise SystemExit(f"unknown format {f}")
        secs = time.perf_counter() - t
        mb = path.stat().st_size / 1e6
        print(
            f"write {f} n={n} time={secs:.3f}s size={mb:.1f}MB rate={mb / secs:.0f}MB/s "
            f"peak_rss={peak_rss_mb():.0f}MB"
        )


if __name__ == "__main__":
    main()
