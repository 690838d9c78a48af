//! `grid3d` against the twist reduction of the cubical complex (T-construction) of the same
//! array, built here without `dualcomplex` and naively: every cell of the closed box, valued
//! by its earliest incident voxel, sorted by (entering voxel's rank, dimension, canonical
//! index `vertex * 8 + type`).

use std::collections::HashMap;

use phom::column::VecColumn;
use phom::grid2d::Direction;
use phom::{BoundaryMatrix, Diagram, Interval, grid3d, reduce};
use proptest::prelude::*;

/// The cubical complex of an array: its boundary matrix, and for each column the entering
/// voxel and the canonical index.
pub struct Cubical {
    pub matrix: BoundaryMatrix,
    pub entering: Vec<u32>,
    pub ids: Vec<u64>,
}

fn signed(dir: Direction, x: f64) -> f64 {
    match dir {
        Direction::Sublevel => x + 0.0,
        Direction::Superlevel => -x + 0.0,
    }
}

pub fn cubical(shape: [usize; 3], v: &[f64], dir: Direction) -> Cubical {
    let [nx, ny, nz] = shape;
    let mut by_rank: Vec<usize> = (0..v.len()).collect();
    by_rank.sort_by(|&a, &b| {
        signed(dir, v[a])
            .total_cmp(&signed(dir, v[b]))
            .then(a.cmp(&b))
    });
    let mut rank = vec![0usize; v.len()];
    for (r, &c) in by_rank.iter().enumerate() {
        rank[c] = r;
    }
    let vid = |a: usize, b: usize, c: usize| (c * (ny + 1) + b) * (nx + 1) + a;
    let dims = [nx, ny, nz];
    // (rank, dim, id, entering voxel) of every cell of the box.
    let mut cells = Vec::new();
    for c in 0..=nz {
        for b in 0..=ny {
            for a in 0..=nx {
                let p = [a, b, c];
                for t in 0..8usize {
                    if (0..3).any(|u| t >> u & 1 == 1 && p[u] >= dims[u]) {
                        continue; // spans past the box
                    }
                    // Incident voxels: along an axis of t, coordinate p; else p - 1 or p.
                    let mut best: Option<usize> = None;
                    for delta in 0..8usize {
                        if delta & t != 0 {
                            continue;
                        }
                        let q: Vec<isize> = (0..3)
                            .map(|u| p[u] as isize - (delta >> u & 1) as isize)
                            .collect();
                        if (0..3).any(|u| q[u] < 0 || q[u] >= dims[u] as isize) {
                            continue;
                        }
                        let cell = (q[2] as usize * ny + q[1] as usize) * nx + q[0] as usize;
                        if best.is_none_or(|b| rank[cell] < rank[b]) {
                            best = Some(cell);
                        }
                    }
                    let Some(x) = best else { continue };
                    let dim = (t as u32).count_ones() as u8;
                    cells.push((rank[x], dim, vid(a, b, c) * 8 + t, x));
                }
            }
        }
    }
    cells.sort_unstable();
    let pos: HashMap<usize, u32> = cells
        .iter()
        .enumerate()
        .map(|(k, c)| (c.2, k as u32))
        .collect();
    let mut m = BoundaryMatrix::builder();
    for &(_, dim, id, x) in &cells {
        let (vert, t) = (id / 8, id % 8);
        let (a, b, c) = (
            vert % (nx + 1),
            vert / (nx + 1) % (ny + 1),
            vert / (nx + 1) / (ny + 1),
        );
        let mut faces = Vec::new();
        for u in 0..3 {
            if t >> u & 1 == 1 {
                let tt = t ^ (1 << u);
                let mut q = [a, b, c];
                faces.push(pos[&(vid(q[0], q[1], q[2]) * 8 + tt)]);
                q[u] += 1;
                faces.push(pos[&(vid(q[0], q[1], q[2]) * 8 + tt)]);
            }
        }
        faces.sort_unstable();
        m.push(dim, &faces, signed(dir, v[x])).unwrap();
    }
    Cubical {
        matrix: m.build(),
        entering: cells.iter().map(|c| c.3 as u32).collect(),
        ids: cells.iter().map(|c| c.2 as u64).collect(),
    }
}

/// The reference diagram in voxel terms (pairs between distinct voxels; those of equal
/// values counted as zero persistence) and the cell-level H1 pairs as canonical indices.
pub fn reference(shape: [usize; 3], v: &[f64], dir: Direction) -> (Diagram, Vec<(u64, u64)>) {
    let cx = cubical(shape, v, dir);
    let m = &cx.matrix;
    let p = reduce::twist::<VecColumn>(m);
    let mut zero = vec![0usize; 3];
    let mut out = Vec::new();
    let mut h1 = Vec::new();
    for &(b, d) in &p.pairs {
        let dim = m.dim(b as usize);
        if dim == 1 {
            h1.push((cx.ids[b as usize], cx.ids[d as usize]));
        }
        let (xb, xd) = (cx.entering[b as usize], cx.entering[d as usize]);
        if xb == xd {
            continue;
        }
        let (vb, vd) = (m.value(b as usize), m.value(d as usize));
        if vb == vd {
            zero[dim as usize] += 1;
        } else {
            out.push(Interval::finite(dim, vb, vd, xb, xd));
        }
    }
    for &e in &p.essential {
        out.push(Interval::essential(
            m.dim(e as usize),
            m.value(e as usize),
            cx.entering[e as usize],
        ));
    }
    h1.sort_unstable();
    (Diagram::from_intervals(out, zero), h1)
}

pub fn check(shape: [usize; 3], v: &[f64]) {
    for dir in [Direction::Sublevel, Direction::Superlevel] {
        let fast = grid3d::persistence_with(shape, v, dir).unwrap();
        let (slow, h1) = reference(shape, v, dir);
        assert_eq!(fast, slow, "{shape:?} {dir:?}: {v:?}");
        // The whole cell-level H1 pairing, rank-zero pairs included: the same order of
        // cells has one pairing.
        let cells = grid3d::h1_cell_pairs(shape, v, dir).unwrap();
        assert_eq!(cells, h1, "H1 cells of {shape:?} {dir:?}: {v:?}");
    }
}

proptest! {
    #[test]
    fn grid3d_matches_the_cubical_reduction(
        nx in 1usize..=5, ny in 1usize..=5, nz in 1usize..=5, levels in 1u32..=6,
        raw in proptest::collection::vec(0u32..1000, 125),
    ) {
        let v: Vec<f64> = raw[..nx * ny * nz].iter().map(|&r| (r % levels) as f64).collect();
        check([nx, ny, nz], &v);
    }
}
