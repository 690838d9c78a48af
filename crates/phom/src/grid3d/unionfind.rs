//! The union-find passes: H0 over retained voxels (26-connected) and H2 by duality over void
//! voxels and the outside (6-connected), after a parallel pass that prepares, per rank, what
//! each voxel's neighbourhood looks like.
//!
//! The serial passes are bound by memory latency (the sorted order jumps around the
//! volume), so everything that depends only on the ranks of a voxel's 26 neighbours is
//! computed beforehand in index order, in parallel, and stored by rank ([`prepare`]): the
//! mask of earlier neighbours and, when those form a single local component, the voxel's
//! positive entering edges. The serial passes then read it sequentially and only do the
//! `find`s.

use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

use super::cells::{Frame, SENTINEL};
use super::local::{self, NEIGHBOURS};
use crate::grid2d::find;

/// Bit of a prepared word: the earlier neighbours form two or more local components (the
/// positive edges depend on their roots and are filled in by [`h0`]).
const SPLIT: u64 = 1 << 27;
/// Shift of the positive-edge mask in a prepared word.
const MASK_SHIFT: u32 = 32;

/// Positions of the six face neighbours.
const FACES: [u32; 6] = [4, 10, 12, 14, 16, 22];

/// The framed offset of each neighbour position (the centre's is 0).
fn offsets(f: &Frame) -> [isize; 27] {
    let mut at = [0isize; 27];
    for &(q, [dx, dy, dz]) in &NEIGHBOURS {
        at[q as usize] = f.step(dx as isize, dy as isize, dz as isize);
    }
    at
}

/// For each rank `k`: the mask of the voxel's neighbours of smaller rank (bits 0..27), the
/// [`SPLIT`] bit, and (bits 32..44, when not split) its positive entering edges.
pub(crate) fn prepare(f: &Frame, rank: &[u32], n: usize) -> Vec<u64> {
    let at = offsets(f);
    let out: Vec<AtomicU64> = (0..n).into_par_iter().map(|_| AtomicU64::new(0)).collect();
    (0..f.nz * f.ny).into_par_iter().for_each(|row| {
        let (j, k) = (row % f.ny, row / f.ny);
        let base = (k + 1) * f.plane + (j + 1) * f.w + 1;
        let mut comps = [0u32; 26];
        let same = [0u32; 27];
        for x in base..base + f.nx {
            let r = rank[x];
            let mut earlier = 0u32;
            for &(q, _) in &NEIGHBOURS {
                if rank[x.wrapping_add_signed(at[q as usize])] < r {
                    earlier |= 1 << q;
                }
            }
            let word = if local::components(earlier, &mut comps) >= 2 {
                earlier as u64 | SPLIT
            } else {
                // One label for every old vertex: the mask does not depend on the root.
                earlier as u64 | (local::positive_edges(earlier, &same) as u64) << MASK_SHIFT
            };
            out[r as usize].store(word, Relaxed);
        }
    });
    out.into_par_iter().map(AtomicU64::into_inner).collect()
}

/// The mask of earlier neighbours recorded in a prepared word.
#[inline]
pub(crate) fn earlier(word: u64) -> u32 {
    (word & (SPLIT - 1)) as u32
}

/// The positive entering edges recorded in a prepared word.
#[inline]
pub(crate) fn positive_mask(word: u64) -> u16 {
    (word >> MASK_SHIFT) as u16
}

/// H0: voxels in order, 26-connected; when voxel `x` joins components, all but the eldest
/// (its root has the smallest rank) die at `x`. Roots are the eldest voxel of their
/// component. Returns the pairs `[birth root, x]` (framed indices) and, for each split
/// voxel (by rank, increasing), its positive entering edges.
///
/// Earlier neighbours that touch each other within the voxel's 3 × 3 × 3 block are in one
/// component, so one `find` per local component ([`local::components`]) suffices.
pub(crate) fn h0(
    f: &Frame,
    order: &[u32],
    rank: &[u32],
    prep: &[u64],
    parent: &mut [u32],
) -> (Vec<[u32; 2]>, Vec<(u32, u16)>) {
    let at = offsets(f);
    let mut out = Vec::new();
    let mut split = Vec::new();
    let mut roots = [0u32; 27];
    let mut comps = [0u32; 26];
    for (k, &x) in order.iter().enumerate() {
        let word = prep[k];
        let earlier = (word & (SPLIT - 1)) as u32;
        if earlier == 0 {
            continue; // a new component, born at x
        }
        let x = x as usize;
        if word & SPLIT == 0 {
            // One local component: x joins it.
            let y = x.wrapping_add_signed(at[earlier.trailing_zeros() as usize]);
            parent[x] = find(parent, y as u32);
            continue;
        }
        let nc = local::components(earlier, &mut comps);
        let mut eldest = u32::MAX;
        for &c in &comps[..nc] {
            let y = x.wrapping_add_signed(at[c.trailing_zeros() as usize]);
            let r = find(parent, y as u32);
            let mut m = c;
            while m != 0 {
                roots[m.trailing_zeros() as usize] = r;
                m &= m - 1;
            }
            if eldest == u32::MAX || rank[r as usize] < rank[eldest as usize] {
                eldest = r;
            }
        }
        split.push((k as u32, local::positive_edges(earlier, &roots)));
        // Link every other root to the eldest (local components may share a root: then
        // the voxel closes loops instead of merging).
        for &c in &comps[..nc] {
            let r = roots[c.trailing_zeros() as usize];
            if parent[r as usize] == r && r != eldest {
                parent[r as usize] = eldest;
                out.push([r, x as u32]);
            }
        }
        parent[x] = eldest;
    }
    (out, split)
}

/// Records the positive edges of the split voxels (from [`h0`]) in the prepared words.
pub(crate) fn complete(prep: &mut [u64], split: &[(u32, u16)]) {
    for &(k, m) in split {
        prep[k as usize] |= (m as u64) << MASK_SHIFT;
    }
}

/// H2 by Alexander duality: void voxels in reverse order plus the outside node (index
/// `f.len()`, eldest of all; the frame voxels point to it), 6-connected. When void voxel `y`
/// (in reverse) joins void regions, every region but the eldest is a cavity of the retained
/// set born at `y` that dies at the last of its voxels to be retained, its root. Returns the
/// pairs `[y, root]`.
pub(crate) fn h2(
    f: &Frame,
    order: &[u32],
    rank: &[u32],
    prep: &[u64],
    parent: &mut [u32],
) -> Vec<[u32; 2]> {
    let at = offsets(f);
    let outside = f.len() as u32;
    let age = |r: u32| rank.get(r as usize).copied().unwrap_or(SENTINEL);
    let mut out = Vec::new();
    for k in (0..order.len()).rev() {
        let earlier = prep[k] as u32;
        let y = order[k] as usize;
        let mut ry = y as u32;
        for q in FACES {
            if earlier >> q & 1 == 1 {
                continue; // still retained
            }
            // Void: a later voxel, or a frame voxel (its parent is the outside).
            let rz = find(parent, y.wrapping_add_signed(at[q as usize]) as u32);
            if rz == ry {
                continue;
            }
            // Elder = entered earlier in reverse = larger rank; the outside first. The new
            // voxel's own region is the youngest of all.
            let (elder, younger) = if ry == y as u32 || rz == outside || age(rz) > age(ry) {
                (rz, ry)
            } else {
                (ry, rz)
            };
            parent[younger as usize] = elder;
            if younger != y as u32 {
                out.push([y as u32, younger]);
            }
            ry = elder;
        }
    }
    out
}
