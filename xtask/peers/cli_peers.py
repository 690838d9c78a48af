"""Inputs and peers for `cargo xtask bench cli`.

usage:
  python3 cli_peers.py field KIND N OUT.npy          # write a benchmark field (+ sidecar)
  python3 cli_peers.py cripser FIELD.npy [OURS.npy]  # CubicalRipser computePH_T on 1 - f
  python3 cli_peers.py cripser3 FIELD.npy [OURS.npy] # the same on a 3D field, maxdim=2
  python3 cli_peers.py gudhi FIELD.npy [OURS.npy]    # GUDHI CubicalComplex on 1 - f
  python3 cli_peers.py meshio MESH.vtu EXT           # meshio reading our mesh, then writing EXT

Each peer prints one JSON line: the seconds of the call alone (loading excluded), the peak
RSS of the process, and, when OURS.npy (vfmesh's `persistence -o diagram.npy`) is given,
whether the finite pairs and the essential classes are identical (zero-length pairs are
absent from both; vfmesh's diagram is in fraction units, the peers' in 1 - fraction).

Fields (deterministic, seed 7): `noisy` is 24 Gaussian bumps of variance 0.0025 at random
centres in the unit square, normalised to a maximum of 1, plus N(0, 0.05) per cell, clipped
to [0, 1] (the hard case: millions of pairs); `smooth` the same bumps without noise;
`uniform` uniform noise in [0, 1). `noisy3d` is the 3D noisy field: 24 bumps of variance
0.0025 in the unit cube plus N(0, 0.05) per voxel, clipped, shape (n, n, n).
"""
import json
import resource
import sys
import time

import numpy as np


def peak_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def field3(n, out):
    rng = np.random.default_rng(7)
    centres = rng.random((24, 3))
    xs = (np.arange(n) + 0.5) / n
    g = [[np.exp(-((xs - c[a]) ** 2) / (2 * 0.0025)) for a in range(3)] for c in centres]
    f = np.zeros((n, n, n))
    for k in range(n):  # slab by slab, so that 512^3 fits
        for b in range(24):
            gx, gy, gz = g[b]
            f[k] += gz[k] * np.outer(gy, gx)
    f /= f.max()
    for k in range(n):
        f[k] += rng.normal(0, 0.05, (n, n))
    np.clip(f, 0, 1, out=f)
    np.save(out, f.astype(np.float64))
    with open(out + ".json", "w") as s:
        json.dump({"bbox": [0, 0, 0, 1, 1, 1], "cells": [n, n, n], "method": "given"}, s)


def field(kind, n, out):
    if kind == "noisy3d":
        return field3(n, out)
    rng = np.random.default_rng(7)
    centres = rng.random((24, 2))
    if kind == "uniform":
        f = rng.random((n, n))
    else:
        # Row by row, so that 16384^2 fits: exp(-(dx^2 + dy^2)/2s) = exp(-dx^2/2s) exp(-dy^2/2s).
        xs = (np.arange(n) + 0.5) / n
        f = np.zeros((n, n))
        gx = [np.exp(-((xs - cx) ** 2) / (2 * 0.0025)) for cx, _ in centres]
        gy = [np.exp(-((xs - cy) ** 2) / (2 * 0.0025)) for _, cy in centres]
        for b in range(24):
            f += np.outer(gy[b], gx[b])
        f /= f.max()
        if kind == "noisy":
            for j in range(0, n, 1024):
                f[j : j + 1024] += rng.normal(0, 0.05, f[j : j + 1024].shape)
        np.clip(f, 0, 1, out=f)
    np.save(out, f.astype(np.float64))
    with open(out + ".json", "w") as s:
        json.dump({"bbox": [0, 0, 1, 1], "cells": [n, n], "method": "given"}, s)


def ours(path):
    """vfmesh's diagram.npy: rows (dim, birth, death, bi, bj, di, dj) in fraction units."""
    d = np.load(path)
    d = d[d[:, 1] != d[:, 2]]  # zero-length pairs, if any, are absent from the peers' too
    finite = d[np.isfinite(d[:, 2])]
    essential = d[~np.isfinite(d[:, 2])]
    return (
        sorted(zip(finite[:, 0].astype(int), 1.0 - finite[:, 1], 1.0 - finite[:, 2])),
        sorted(zip(essential[:, 0].astype(int), 1.0 - essential[:, 1])),
    )


def compare(theirs_finite, theirs_essential, ours_path):
    mine_finite, mine_essential = ours(ours_path)
    same = mine_finite == theirs_finite and mine_essential == theirs_essential
    first = None
    if not same:
        for a, b in zip(mine_finite, theirs_finite):
            if a != b:
                first = [list(map(float, a)), list(map(float, b))]
                break
    return {
        "identical": same,
        "pairs": [len(mine_finite), len(theirs_finite)],
        "essential": [len(mine_essential), len(theirs_essential)],
        "first_difference": first,
    }


def cripser_peer(path, ours_path, maxdim=1):
    import cripser

    f = 1.0 - np.load(path)
    t = time.perf_counter()
    ph = cripser.computePH_T(f, maxdim=maxdim)
    secs = time.perf_counter() - t
    ph = ph[ph[:, 1] != ph[:, 2]]
    out = {"peer": "CubicalRipser computePH_T", "seconds": secs, "peak_mb": peak_mb()}
    if ours_path:
        essential = ph[:, 2] >= np.finfo(np.float64).max / 2
        # Rows: dim, birth, death, ... ; births and deaths already in 1 - fraction.
        fin = ph[~essential]
        ess = ph[essential]
        out.update(
            compare(
                sorted(zip(fin[:, 0].astype(int), fin[:, 1], fin[:, 2])),
                sorted(zip(ess[:, 0].astype(int), ess[:, 1])),
                ours_path,
            )
        )
    print(json.dumps(out))


def gudhi_peer(path, ours_path):
    import gudhi

    f = 1.0 - np.load(path)
    t = time.perf_counter()
    cc = gudhi.CubicalComplex(top_dimensional_cells=f)
    pairs = cc.persistence(homology_coeff_field=2)
    secs = time.perf_counter() - t
    out = {"peer": "GUDHI CubicalComplex", "seconds": secs, "peak_mb": peak_mb()}
    if ours_path:
        fin = sorted((d, b, e) for d, (b, e) in pairs if np.isfinite(e) and b != e)
        ess = sorted((d, b) for d, (b, e) in pairs if not np.isfinite(e))
        out.update(compare(fin, ess, ours_path))
    print(json.dumps(out))


def meshio_peer(path, ext):
    import meshio

    mesh = meshio.read(path)
    target = path + ".meshio." + ext
    t = time.perf_counter()
    meshio.write(target, mesh, **({"binary": True} if ext in ("vtk", "msh") else {}))
    secs = time.perf_counter() - t
    print(json.dumps({"peer": "meshio write " + ext, "seconds": secs, "peak_mb": peak_mb()}))


def main():
    cmd = sys.argv[1]
    if cmd == "field":
        field(sys.argv[2], int(sys.argv[3]), sys.argv[4])
    elif cmd == "cripser":
        cripser_peer(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
    elif cmd == "cripser3":
        cripser_peer(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None, maxdim=2)
    elif cmd == "gudhi":
        gudhi_peer(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
    elif cmd == "meshio":
        meshio_peer(sys.argv[2], sys.argv[3])
    else:
        sys.exit("unknown command " + cmd)


if __name__ == "__main__":
    main()
