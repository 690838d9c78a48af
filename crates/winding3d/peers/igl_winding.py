"""libigl's winding numbers on the mesh and points written by winding3d's `peers` example.

    cargo run -p winding3d --release --example peers -- --lattice 64 --out /tmp/peers
    python3 crates/winding3d/peers/igl_winding.py /tmp/peers

Times igl.fast_winding_number (Barill et al. 2018, default expansion order 2, beta 2) on
every point and igl.winding_number (the direct sum) on the example's sample of points, and
prints the largest differences from our direct sums on that sample: igl fast, igl direct,
and our fast values (written by the example). Needs `pip install libigl` (and numpy).
"""

import sys
import time
from pathlib import Path

import igl
import numpy as np


def load(d: Path, name: str, dtype, cols: int | None = None) -> np.ndarray:
    a = np.fromfile(d / name, dtype=np.dtype(dtype).newbyteorder("<"))
    return a.reshape(-1, cols) if cols else a


def main() -> None:
    if len(sys.argv) != 2:
        sys.exit("usage: igl_winding.py DIR  (DIR from `--example peers -- --out DIR`)")
    d = Path(sys.argv[1])
    v = np.ascontiguousarray(load(d, "V.f64", np.float64, 3))
    f = np.ascontiguousarray(load(d, "F.i64", np.int64, 3))
    q = np.ascontiguousarray(load(d, "Q.f64", np.float64, 3))
    ours_fast = load(d, "fast.f64", np.float64)
    sample = load(d, "sample.i64", np.int64)
    ours_direct = load(d, "direct.f64", np.float64)
    print(f"{len(f)} triangles, {len(q)} points, sample of {len(sample)} for the direct sums")

    t = time.perf_counter()
    fast = igl.fast_winding_number(v, f, q)
    t_fast = time.perf_counter() - t
    qs = np.ascontiguousarray(q[sample])
    t = time.perf_counter()
    direct = igl.winding_number(v, f, qs)
    t_direct = time.perf_counter() - t

    def err(values: np.ndarray) -> float:
        return float(np.max(np.abs(values - ours_direct)))

    print(
        f"igl.fast_winding_number: {t_fast:.3f} s ({1e6 * t_fast / len(q):.3f} µs/point, "
        f"tree build included); max |igl fast − our direct|: {err(fast[sample]):.2e}"
    )
    print(
        f"igl.winding_number:      {t_direct:.3f} s for {len(sample)} points "
        f"({1e6 * t_direct / len(sample):.1f} µs/point); "
        f"max |igl direct − our direct|: {err(direct):.2e}"
    )
    print(f"ours fast:               max |our fast − our direct|: {err(ours_fast[sample]):.2e}")
    print(f"max |igl fast − our fast| over all points: {np.max(np.abs(fast - ours_fast)):.2e}")


if __name__ == "__main__":
    main()
