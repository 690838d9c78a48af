//! Representatives of features at a threshold, by flood fill on the array: the voxels of a
//! component (26-connected), of a cavity (void, 6-connected, not reaching the border), and a
//! loop of voxels through the birth voxel of a tunnel.

use std::collections::VecDeque;

use bitvec::vec::BitVec;

use crate::grid2d::Direction;
use crate::{Error, ErrorKind};

use super::check;
use super::sort::signed;

/// The voxels of a cavity at a threshold.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Cavity {
    /// Void voxels inside the cavity (6-connected, not touching the array's border),
    /// increasing.
    pub interior: Vec<u32>,
    /// Retained voxels touching the interior (sharing a face, an edge or a corner),
    /// increasing.
    pub boundary: Vec<u32>,
}

/// Neighbourhood of a flood fill.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Around {
    /// 26 voxels: sharing a face, an edge or a corner.
    All,
    /// 6 voxels: sharing a face.
    Faces,
}

fn neighbours([nx, ny, nz]: [usize; 3], c: usize, around: Around, mut visit: impl FnMut(usize)) {
    let (i, j, k) = (c % nx, c / nx % ny, c / nx / ny);
    for kk in k.saturating_sub(1)..=(k + 1).min(nz - 1) {
        for jj in j.saturating_sub(1)..=(j + 1).min(ny - 1) {
            for ii in i.saturating_sub(1)..=(i + 1).min(nx - 1) {
                let off = (ii != i) as u8 + (jj != j) as u8 + (kk != k) as u8;
                if off == 0 || (around == Around::Faces && off > 1) {
                    continue;
                }
                visit((kk * ny + jj) * nx + ii);
            }
        }
    }
}

/// Voxels reachable from `seed` through voxels satisfying `inside`, increasing, and
/// whether any of them is on the border of the array.
fn flood(
    shape: [usize; 3],
    seed: usize,
    around: Around,
    inside: impl Fn(usize) -> bool,
) -> (Vec<u32>, bool) {
    if !inside(seed) {
        return (Vec::new(), false);
    }
    let [nx, ny, nz] = shape;
    let mut seen = BitVec::<usize>::repeat(false, nx * ny * nz);
    let mut stack = vec![seed];
    seen.set(seed, true);
    let mut out = Vec::new();
    let mut border = false;
    while let Some(c) = stack.pop() {
        out.push(c as u32);
        let (i, j, k) = (c % nx, c / nx % ny, c / nx / ny);
        border |= i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == ny || k + 1 == nz;
        neighbours(shape, c, around, |d| {
            if !seen[d] && inside(d) {
                seen.set(d, true);
                stack.push(d);
            }
        });
    }
    out.sort_unstable();
    (out, border)
}

fn check_seed(shape: [usize; 3], values: &[f64], seed: usize) -> Result<(), Error> {
    check(shape, values)?;
    if seed >= values.len() {
        return Err(ErrorKind::CellOutOfRange {
            cell: seed,
            len: values.len(),
        }
        .into());
    }
    Ok(())
}

/// The retained voxels of the component holding voxel `seed` at threshold `t` (26-connected:
/// voxels sharing a face, an edge or a corner), increasing; empty when `seed` is not
/// retained at `t`.
///
/// For an interval `iv` of dimension 0 alive at `t`, `component(.., t, iv.birth_index())`
/// is the component the interval stands for (its birth voxel is its eldest, retained while
/// it lives).
pub fn component(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
    t: f64,
    seed: usize,
) -> Result<Vec<u32>, Error> {
    check_seed(shape, values, seed)?;
    Ok(flood(shape, seed, Around::All, |c| dir.retains(values[c], t)).0)
}

/// The cavity holding void voxel `seed` at threshold `t`: the void voxels 6-connected to it
/// and the retained voxels around them; `None` when `seed` is retained or its void region
/// reaches the border of the array (then it is no cavity).
///
/// For an interval `iv` of dimension 2 alive at `t`, `cavity(.., t, iv.death_index())` is
/// the cavity the interval stands for (its death voxel is the last of it to be retained).
pub fn cavity(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
    t: f64,
    seed: usize,
) -> Result<Option<Cavity>, Error> {
    check_seed(shape, values, seed)?;
    let void = |c: usize| !dir.retains(values[c], t);
    let (interior, border) = flood(shape, seed, Around::Faces, void);
    if interior.is_empty() || border {
        return Ok(None);
    }
    let mut boundary = Vec::new();
    for &c in &interior {
        neighbours(shape, c as usize, Around::All, |d| {
            if !void(d) {
                boundary.push(d as u32);
            }
        });
    }
    boundary.sort_unstable();
    boundary.dedup();
    Ok(Some(Cavity { interior, boundary }))
}

/// A loop of voxels closed by voxel `birth` when it enters: voxels that entered before it
/// (in the total order by value, ties by index), consecutive ones 26-adjacent, from one
/// neighbour of `birth` to another through earlier voxels only, then `birth` itself; the
/// shortest such loop (by breadth-first search). `None` when `birth` closes no loop (its
/// earlier neighbours are not connected to each other except through it).
///
/// For an interval `iv` of dimension 1, `tunnel_loop(.., iv.birth_index())` is a loop that
/// goes round the tunnel when it appears (with several tunnels born at one voxel, round one
/// of them or a combination). The tunnel is filled when its death voxel enters.
pub fn tunnel_loop(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
    birth: usize,
) -> Result<Option<Vec<u32>>, Error> {
    check_seed(shape, values, birth)?;
    let key = |c: usize| (signed(dir, values[c]), c);
    let before = |c: usize| {
        let (a, b) = (key(c), key(birth));
        a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
    };
    let mut around = Vec::new();
    neighbours(shape, birth, Around::All, |d| {
        if before(d) {
            around.push(d);
        }
    });
    // Group the earlier neighbours into those adjacent to each other around `birth`, then
    // look for a path between two groups through earlier voxels.
    let [nx, ny, nz] = shape;
    let n = nx * ny * nz;
    let adjacent = |a: usize, b: usize| {
        let (ai, aj, ak) = (
            (a % nx) as isize,
            (a / nx % ny) as isize,
            (a / nx / ny) as isize,
        );
        let (bi, bj, bk) = (
            (b % nx) as isize,
            (b / nx % ny) as isize,
            (b / nx / ny) as isize,
        );
        (ai - bi).abs() <= 1 && (aj - bj).abs() <= 1 && (ak - bk).abs() <= 1
    };
    let mut group = vec![usize::MAX; around.len()];
    let mut groups = 0;
    for s in 0..around.len() {
        if group[s] != usize::MAX {
            continue;
        }
        group[s] = groups;
        let mut stack = vec![s];
        while let Some(a) = stack.pop() {
            for b in 0..around.len() {
                if group[b] == usize::MAX && adjacent(around[a], around[b]) {
                    group[b] = groups;
                    stack.push(b);
                }
            }
        }
        groups += 1;
    }
    if groups < 2 {
        return Ok(None);
    }
    // Breadth-first search from group 0's voxels through earlier voxels (not `birth`) to
    // any voxel of another group; repeat from each group until one connects.
    for g in 0..groups {
        let mut prev = vec![u32::MAX; n];
        let mut queue = VecDeque::new();
        for (a, &c) in around.iter().enumerate() {
            if group[a] == g {
                prev[c] = c as u32;
                queue.push_back(c);
            }
        }
        let target = |c: usize| {
            around
                .iter()
                .position(|&d| d == c)
                .is_some_and(|a| group[a] != g)
        };
        while let Some(c) = queue.pop_front() {
            if target(c) {
                let mut path = vec![birth as u32];
                let mut at = c;
                loop {
                    path.push(at as u32);
                    let p = prev[at] as usize;
                    if p == at {
                        break;
                    }
                    at = p;
                }
                return Ok(Some(path));
            }
            let mut next = Vec::new();
            neighbours(shape, c, Around::All, |d| {
                if d != birth && prev[d] == u32::MAX && before(d) {
                    next.push(d);
                }
            });
            for d in next {
                prev[d] = c as u32;
                queue.push_back(d);
            }
        }
    }
    Ok(None)
}
