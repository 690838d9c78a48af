//! The fast path for 2D grids: the persistence diagram of the union of closed grid squares,
//! by union-find, identical to reducing the cubical complex (T-construction).
//!
//! A grid is `nx × ny` cells with one value per cell, row-major (`j * nx + i` is cell
//! `(i, j)`); `phom` knows nothing else about it. The stage at `t` is the union of the closed
//! squares of the *retained* cells: value `<= t` ([`Direction::Sublevel`]) or `>= t`
//! ([`Direction::Superlevel`]). Cells touching only at a corner are connected
//! ([`Connectivity::Corners`]; [`Connectivity::Edges`] gives the V-construction instead, with
//! 4- and 8-connectivity swapped below). Outside the grid is void and the grid is not padded,
//! so the last stage is one component with no hole: one essential class in dimension 0,
//! none in dimension 1.
//!
//! # Algorithm
//! One radix sort of the cells by (value, index), then two union-find passes (run in parallel,
//! each with its own parent array):
//! - H0: retained cells in order, 8-connected; when cell `x` joins components, all but the
//!   eldest die at `x` (elder rule; a component's age is that of its first cell, which is
//!   also its union-find root).
//! - H1 by Alexander duality: void cells in reverse order plus one *outside* node joined to
//!   every border cell, 4-connected. When cell `y` (in reverse) joins void regions, every
//!   region but the eldest (the outside is eldest of all) is a hole of the retained set that
//!   was born at `y` and dies at the last of its cells to be retained, its root.
//!
//! Ties are broken by cell index, as the total order `(value, index)`. Near `O(n α(n))` after
//! the sort. Memory: 16 bytes per cell during the sort, then 20 bytes per cell (order and
//! two `[parent, position]` arrays with a frame of sentinel cells), besides the input and
//! the diagram.

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

use crate::diagram::{Diagram, Interval};
use crate::{Error, ErrorKind};

/// Which cells enter first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Direction {
    /// A smaller value enters earlier; the stage at `t` retains cells with value `<= t`.
    /// Diagram values are the cell values.
    #[default]
    Sublevel,
    /// A larger value enters earlier; the stage at `t` retains cells with value `>= t`.
    /// Diagram values are the *negated* cell values, so that every [`Diagram`] reads in the
    /// sublevel convention (`birth <= death`); negation is exact.
    Superlevel,
}

impl Direction {
    #[inline]
    fn signed(self, v: f64) -> f64 {
        // `+ 0.0` turns -0.0 into +0.0 so that equal values get equal keys.
        match self {
            Direction::Sublevel => v + 0.0,
            Direction::Superlevel => -v + 0.0,
        }
    }

    /// True when a cell of value `v` is retained at threshold `t`.
    #[inline]
    pub fn retains(self, v: f64, t: f64) -> bool {
        match self {
            Direction::Sublevel => v <= t,
            Direction::Superlevel => v >= t,
        }
    }
}

/// How retained cells connect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Connectivity {
    /// Cells touching at a corner are connected (8-neighbourhood; void is 4-connected): the
    /// union of closed squares, the T-construction and the note's dual complex.
    #[default]
    Corners,
    /// Only cells sharing an edge are connected (4-neighbourhood; void is 8-connected): the
    /// V-construction, where a pinch point is a cut.
    Edges,
}

/// The grid cells of a hole at a threshold.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Hole {
    /// Void cells inside the hole (4-connected, not touching the grid border), increasing.
    pub interior: Vec<u32>,
    /// Retained cells touching the interior (sharing an edge or a corner), increasing.
    pub boundary: Vec<u32>,
}

fn check(nx: usize, ny: usize, values: &[f64]) -> Result<(), Error> {
    if nx == 0 || ny == 0 {
        return Err(ErrorKind::EmptyGrid { nx, ny }.into());
    }
    let n = nx.checked_mul(ny).ok_or(ErrorKind::TooLarge {
        len: usize::MAX,
        limit: crate::matrix::MAX_COLUMNS - 1,
    })?;
    if n > crate::matrix::MAX_COLUMNS - 1 {
        return Err(ErrorKind::TooLarge {
            len: n,
            limit: crate::matrix::MAX_COLUMNS - 1,
        }
        .into());
    }
    if values.len() != n {
        return Err(ErrorKind::ShapeMismatch {
            what: "cell values (nx * ny)",
            expected: n,
            found: values.len(),
        }
        .into());
    }
    if let Some(index) = values.par_iter().position_first(|v| v.is_nan()) {
        return Err(ErrorKind::NotANumber {
            what: "cell",
            index,
        }
        .into());
    }
    Ok(())
}

/// Maps an f64 (not NaN, not -0.0) to a u64 with the same order.
#[inline]
fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// The persistence diagram (H0 and H1) of the sublevel filtration of a grid.
///
/// Same as [`persistence_with`] with [`Direction::Sublevel`].
pub fn persistence(nx: usize, ny: usize, values: &[f64]) -> Result<Diagram, Error> {
    persistence_with(nx, ny, values, Direction::Sublevel)
}

/// The persistence diagram (H0 and H1) of a grid filtered in direction `dir`; interval
/// indices are cell indices. Zero-persistence pairs are counted, not listed.
///
/// Errors when `nx * ny` is zero, does not match `values.len()` or exceeds `u32` indices, or
/// a value is NaN.
///
/// # Examples
/// ```
/// use phom::grid2d;
/// // A ring of 8 cells at 0 around a centre cell at 5 (3 × 3 grid).
/// let v = [0., 0., 0., 0., 5., 0., 0., 0., 0.];
/// let d = grid2d::persistence(3, 3, &v)?;
/// assert_eq!(d.essential(0), vec![0.0]);
/// assert_eq!(d.finite(1), vec![(0.0, 5.0)]); // the hole is filled at 5
/// assert_eq!(d.in_dim(1).next().unwrap().death_index(), Some(4)); // by the centre cell
/// # Ok::<(), phom::Error>(())
/// ```
pub fn persistence_with(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
) -> Result<Diagram, Error> {
    persistence_connected(nx, ny, values, dir, Connectivity::Corners)
}

/// As [`persistence_with`], with the retained cells connected as `conn` says (and the void
/// cells the other way, by duality). [`Connectivity::Edges`] gives the V-construction's
/// diagram.
///
/// # Examples
/// ```
/// use phom::grid2d::{self, Connectivity, Direction};
/// // Two cells touching at a corner: one component, or two.
/// let v = [0., 1., 1., 0.];
/// let corners = grid2d::persistence_connected(2, 2, &v, Direction::Sublevel, Connectivity::Corners)?;
/// let edges = grid2d::persistence_connected(2, 2, &v, Direction::Sublevel, Connectivity::Edges)?;
/// assert_eq!((corners.betti(0.0)[0], edges.betti(0.0)[0]), (1, 2));
/// # Ok::<(), phom::Error>(())
/// ```
pub fn persistence_connected(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
    conn: Connectivity,
) -> Result<Diagram, Error> {
    check(nx, ny, values)?;
    let n = values.len();
    // The union-find arrays have a frame of sentinel cells around the grid, so that the
    // passes need no border tests: never retained in H0, part of the outside in H1.
    let w = nx + 2;
    let padded = w * (ny + 2);
    if padded >= u32::MAX as usize - 1 {
        return Err(ErrorKind::TooLarge {
            len: padded,
            limit: u32::MAX as usize - 2,
        }
        .into());
    }
    let order: Vec<u32> = sorted_cells(values, dir)
        .into_par_iter()
        .map(|c| ((c as usize / nx + 1) * w + c as usize % nx + 1) as u32)
        .collect();
    // Per cell: [union-find parent, position in the order], interleaved so that reading a
    // neighbour's position brings its parent along and a find that reaches a root reads its
    // age from the same cache line. One array per pass, so the passes run in parallel.
    let outside = padded as u32;
    // Positions by a parallel scatter (relaxed atomic stores are plain stores), then both
    // arrays in parallel from them.
    let pos: Vec<AtomicU32> = (0..n).into_par_iter().map(|_| AtomicU32::new(0)).collect();
    order.par_iter().enumerate().for_each(|(k, &p)| {
        let p = p as usize;
        pos[(p / w - 1) * nx + p % w - 1].store(k as u32, Relaxed);
    });
    let framed = |p: usize| -> Option<u32> {
        let (i, j) = (p % w, p / w);
        (i >= 1 && i <= nx && j >= 1 && j <= ny).then(|| pos[(j - 1) * nx + i - 1].load(Relaxed))
    };
    let mut node0: Vec<[u32; 2]> = (0..padded)
        .into_par_iter()
        .map(|p| [p as u32, framed(p).unwrap_or(u32::MAX)])
        .collect();
    drop(pos);
    let mut node1: Vec<[u32; 2]> = (0..=padded)
        .into_par_iter()
        .map(|p| match node0.get(p) {
            Some(&[q, k]) if k != u32::MAX => [q, k],
            _ => [outside, u32::MAX], // frame cells and the outside: eldest of all
        })
        .collect();
    let g = Ctx {
        nx,
        w,
        n,
        values,
        dir,
        order: &order,
    };
    let wi = w as isize;
    let eight = [-wi - 1, -wi, -wi + 1, -1, 1, wi - 1, wi, wi + 1];
    let four = [-1, 1, -wi, wi];
    let ((h0, z0), (h1, z1)) = match conn {
        Connectivity::Corners => rayon::join(|| g.h0(&mut node0, eight), || g.h1(&mut node1, four)),
        Connectivity::Edges => rayon::join(|| g.h0(&mut node0, four), || g.h1(&mut node1, eight)),
    };
    drop((node0, node1));
    let first = order[0];
    // Pairs were kept as compact (birth, death) framed indices; read their values now, with
    // the union-find arrays gone, and count the zero-persistence ones (ties).
    let g = &g;
    let read = |dim: u8, pairs: &[[u32; 2]], out: &mut Vec<Interval>| -> usize {
        let before = out.len();
        out.par_extend(pairs.par_iter().filter_map(|&[b, d]| {
            let (vb, vd) = (g.s(b), g.s(d));
            (vb != vd).then(|| Interval::finite(dim, vb, vd, g.cell(b), g.cell(d)))
        }));
        pairs.len() - (out.len() - before)
    };
    let mut intervals = Vec::new();
    let ties0 = read(0, &h0, &mut intervals);
    drop(h0);
    intervals.reserve_exact(h1.len() + 1);
    let ties1 = read(1, &h1, &mut intervals);
    drop(h1);
    intervals.push(Interval::essential(0, g.s(first), g.cell(first)));
    drop(order);
    Ok(Diagram::from_intervals(
        intervals,
        vec![z0 + ties0, z1 + ties1],
    ))
}

/// Cells sorted by (signed value, index).
///
/// Keys are `u64`: the cell index in the low `b` bits (`b` = bits needed for `n` cells) and
/// the top `64 − b` order-preserving value bits above it. A stable LSD radix sort on the
/// value part keeps equal parts in index order; the rare runs of equal parts (values that
/// agree in their top bits) are then re-sorted by the full value. Exact, a few `O(n)`
/// passes, 8 bytes per cell.
fn sorted_cells(values: &[f64], dir: Direction) -> Vec<u32> {
    let b = (usize::BITS - values.len().saturating_sub(1).leading_zeros()).max(1);
    let low = (1u64 << b) - 1;
    let full = |i: u32| ordered_bits(dir.signed(values[i as usize]));
    let keys: Vec<u64> = values
        .par_iter()
        .enumerate()
        .map(|(i, &v)| (ordered_bits(dir.signed(v)) & !low) | i as u64)
        .collect();
    let mut keys = radix_sort_above(keys, b);
    keys.par_chunk_by_mut(|x, y| x >> b == y >> b)
        .for_each(|run| {
            if run.len() < 2 {
                return;
            }
            let first = full((run[0] & low) as u32);
            // Exact ties (common in volume fractions: runs of 0 and 1) are already in order.
            if run.iter().any(|&k| full((k & low) as u32) != first) {
                // Indices are increasing within the run, so ties stay in index order.
                run.sort_by_cached_key(|&k| (full((k & low) as u32), k & low));
            }
        });
    keys.into_par_iter().map(|k| (k & low) as u32).collect()
}

/// Stable LSD radix sort of `keys` by their bits from `from` up (11-bit digits; a digit that
/// is the same for all keys is skipped). Histograms and scatters run in parallel over fixed
/// chunks; each chunk writes its own disjoint ranges, so the result is the unique stable
/// order whatever the thread count.
fn radix_sort_above(keys: Vec<u64>, from: u32) -> Vec<u64> {
    const BITS: u32 = 11;
    const RADIX: usize = 1 << BITS;
    const CHUNK: usize = 1 << 16;
    let n = keys.len();
    let digits: Vec<(u32, u32)> = (from..64)
        .step_by(BITS as usize)
        .map(|shift| (shift, BITS.min(64 - shift)))
        .collect();
    let mut src: Vec<AtomicU64> = keys.into_par_iter().map(AtomicU64::new).collect();
    let mut dst: Vec<AtomicU64> = (0..n).into_par_iter().map(|_| AtomicU64::new(0)).collect();
    for &(shift, bits) in &digits {
        let digit = |k: u64| ((k >> shift) & ((1 << bits) - 1)) as usize;
        let hist: Vec<Vec<usize>> = src
            .par_chunks(CHUNK)
            .map(|c| {
                let mut h = vec![0usize; RADIX];
                for k in c {
                    h[digit(k.load(Relaxed))] += 1;
                }
                h
            })
            .collect();
        let mut total = vec![0usize; RADIX];
        for h in &hist {
            for (t, &x) in total.iter_mut().zip(h) {
                *t += x;
            }
        }
        if total.contains(&n) {
            continue; // every key has this digit
        }
        // starts[c][r]: where chunk c writes its first key of digit r.
        let mut starts = hist;
        let mut base = 0usize;
        for r in 0..RADIX {
            for h in starts.iter_mut() {
                let count = h[r];
                h[r] = base;
                base += count;
            }
        }
        src.par_chunks(CHUNK)
            .zip(starts.into_par_iter())
            .for_each(|(c, mut at)| {
                for k in c {
                    let k = k.load(Relaxed);
                    let d = digit(k);
                    dst[at[d]].store(k, Relaxed);
                    at[d] += 1;
                }
            });
        std::mem::swap(&mut src, &mut dst);
    }
    drop(dst);
    src.into_par_iter().map(AtomicU64::into_inner).collect()
}

struct Ctx<'a> {
    nx: usize,
    /// Width of the framed arrays, `nx + 2`.
    w: usize,
    n: usize,
    values: &'a [f64],
    dir: Direction,
    /// Framed indices of the cells, in filtration order.
    order: &'a [u32],
}

/// How many cells ahead the sorted passes touch the memory they will need, so that cache
/// misses overlap (the sorted order jumps around the grid).
const LOOKAHEAD: usize = 16;

#[inline]
fn find(node: &mut [[u32; 2]], mut x: u32) -> u32 {
    loop {
        let p = node[x as usize][0];
        if p == x {
            return x;
        }
        let g = node[p as usize][0];
        node[x as usize][0] = g; // path halving
        x = g;
    }
}

impl Ctx<'_> {
    /// Cell index of framed index `p`.
    #[inline]
    fn cell(&self, p: u32) -> u32 {
        let p = p as usize;
        ((p / self.w - 1) * self.nx + p % self.w - 1) as u32
    }

    /// Signed value of the cell at framed index `p`.
    #[inline]
    fn s(&self, p: u32) -> f64 {
        self.dir.signed(self.values[self.cell(p) as usize])
    }

    /// Touches the three rows of cells around `order[k]` (see [`LOOKAHEAD`]).
    #[inline]
    fn touch(&self, node: &[[u32; 2]], k: usize) -> u32 {
        match self.order.get(k) {
            Some(&p) => {
                let p = p as usize;
                node[p][1] ^ node[p + self.w][1] ^ node[p - self.w][1]
            }
            None => 0,
        }
    }

    /// H0 pairs `[birth, death]` (framed indices) and the count of the new cells' own
    /// zero-persistence classes.
    fn h0<const N: usize>(
        &self,
        node: &mut [[u32; 2]],
        around: [isize; N],
    ) -> (Vec<[u32; 2]>, usize) {
        let mut out = Vec::new();
        let mut zero = 0usize;
        let mut sink = 0u32;
        for k in 0..self.n {
            sink ^= self.touch(node, k + LOOKAHEAD);
            let x = self.order[k];
            let mut rx = x;
            for o in around {
                let y = (x as isize + o) as u32;
                if node[y as usize][1] as usize >= k {
                    continue; // not retained yet, or a frame cell
                }
                let ry = find(node, y);
                if ry == rx {
                    continue;
                }
                let (elder, younger) = if node[ry as usize][1] < node[rx as usize][1] {
                    (ry, rx)
                } else {
                    (rx, ry)
                };
                node[younger as usize][0] = elder;
                rx = elder;
                if younger == x {
                    zero += 1; // the new cell's own class: born and killed by x
                } else {
                    out.push([younger, x]);
                }
            }
        }
        std::hint::black_box(sink);
        (out, zero)
    }

    /// H1 pairs `[birth, death]` (framed indices), as [`Ctx::h0`].
    fn h1<const N: usize>(
        &self,
        node: &mut [[u32; 2]],
        edges: [isize; N],
    ) -> (Vec<[u32; 2]>, usize) {
        let mut out = Vec::new();
        let mut zero = 0usize;
        let mut sink = 0u32;
        for k in (0..self.n).rev() {
            sink ^= self.touch(node, k.wrapping_sub(LOOKAHEAD));
            let y = self.order[k];
            let mut ry = y;
            for o in edges {
                let z = (y as isize + o) as u32;
                if node[z as usize][1] as usize <= k {
                    continue; // still retained (frame cells are void: the outside)
                }
                let rz = find(node, z);
                if rz == ry {
                    continue;
                }
                // Elder = entered earlier in reverse = larger position; the outside is eldest.
                let (elder, younger) = if node[rz as usize][1] > node[ry as usize][1] {
                    (rz, ry)
                } else {
                    (ry, rz)
                };
                node[younger as usize][0] = elder;
                ry = elder;
                if younger == y {
                    zero += 1; // the new void cell's own region: born and merged at y
                } else {
                    out.push([y, younger]);
                }
            }
        }
        std::hint::black_box(sink);
        (out, zero)
    }
}

/// The retained cells of the component holding cell `seed` at threshold `t` (8-connected),
/// increasing; empty when `seed` is not retained at `t`.
///
/// For an interval `iv` of dimension 0 alive at `t`, `component(.., t, iv.birth_index())`
/// is the component the interval stands for.
pub fn component(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
    t: f64,
    seed: usize,
) -> Result<Vec<u32>, Error> {
    check(nx, ny, values)?;
    if seed >= values.len() {
        return Err(ErrorKind::CellOutOfRange {
            cell: seed,
            len: values.len(),
        }
        .into());
    }
    let keep = |c: usize| dir.retains(values[c], t);
    Ok(flood(nx, ny, seed, true, keep).0)
}

/// The hole holding void cell `seed` at threshold `t`: the void cells 4-connected to it and
/// the retained cells around them; `None` when `seed` is retained or its void region reaches
/// the grid border (then it is no hole).
///
/// For an interval `iv` of dimension 1 alive at `t`, `hole(.., t, iv.death_index())` is the
/// hole the interval stands for.
pub fn hole(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
    t: f64,
    seed: usize,
) -> Result<Option<Hole>, Error> {
    check(nx, ny, values)?;
    if seed >= values.len() {
        return Err(ErrorKind::CellOutOfRange {
            cell: seed,
            len: values.len(),
        }
        .into());
    }
    let void = |c: usize| !dir.retains(values[c], t);
    let (interior, border) = flood(nx, ny, seed, false, void);
    if interior.is_empty() || border {
        return Ok(None);
    }
    let mut boundary = Vec::new();
    for &c in &interior {
        let (i, j) = (c as usize % nx, c as usize / nx);
        for jj in j.saturating_sub(1)..=(j + 1).min(ny - 1) {
            for ii in i.saturating_sub(1)..=(i + 1).min(nx - 1) {
                let d = jj * nx + ii;
                if !void(d) {
                    boundary.push(d as u32);
                }
            }
        }
    }
    boundary.sort_unstable();
    boundary.dedup();
    Ok(Some(Hole { interior, boundary }))
}

/// Cells reachable from `seed` through cells satisfying `inside` (8- or 4-connected),
/// increasing, and whether any of them is on the grid border.
fn flood(
    nx: usize,
    ny: usize,
    seed: usize,
    eight: bool,
    inside: impl Fn(usize) -> bool,
) -> (Vec<u32>, bool) {
    if !inside(seed) {
        return (Vec::new(), false);
    }
    let mut seen = bitvec::vec::BitVec::<usize>::repeat(false, nx * ny);
    let mut stack = vec![seed];
    seen.set(seed, true);
    let mut out = Vec::new();
    let mut border = false;
    while let Some(c) = stack.pop() {
        out.push(c as u32);
        let (i, j) = (c % nx, c / nx);
        border |= i == 0 || j == 0 || i + 1 == nx || j + 1 == ny;
        for jj in j.saturating_sub(1)..=(j + 1).min(ny - 1) {
            for ii in i.saturating_sub(1)..=(i + 1).min(nx - 1) {
                if !eight && ii != i && jj != j {
                    continue;
                }
                let d = jj * nx + ii;
                if !seen[d] && inside(d) {
                    seen.set(d, true);
                    stack.push(d);
                }
            }
        }
    }
    out.sort_unstable();
    (out, border)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order the radix sort must reproduce: by signed value (`total_cmp`), ties by index.
    fn reference(values: &[f64], dir: Direction) -> Vec<u32> {
        let mut order: Vec<u32> = (0..values.len() as u32).collect();
        order.sort_by(|&a, &b| {
            dir.signed(values[a as usize])
                .total_cmp(&dir.signed(values[b as usize]))
                .then(a.cmp(&b))
        });
        order
    }

    /// A small deterministic generator (SplitMix64), so the test needs no dependency.
    fn splitmix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    #[test]
    fn radix_sort_matches_a_comparison_sort_on_near_ties() {
        // Values that agree in their top bits and differ only in the last ones (`x` and
        // `x.next_up()`), exact ties, both zeros, infinities and huge and tiny magnitudes,
        // over sizes that span one and several sort chunks and both index widths.
        let mut state = 7;
        for &n in &[1usize, 2, 3, 17, 1000, 70_000, 200_003] {
            let mut values = Vec::with_capacity(n);
            for _ in 0..n {
                let r = splitmix(&mut state);
                let base: f64 = [0.5, 0.25, 1.0, 1e-300, 1e300, 0.3][(r % 6) as usize];
                let v = match (r >> 8) % 8 {
                    0 => base,
                    1 => base.next_up(),
                    2 => base.next_up().next_up(),
                    3 => base.next_down(),
                    4 => -base,
                    5 => [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY][((r >> 16) % 4) as usize],
                    _ => (r >> 11) as f64 / (1u64 << 53) as f64,
                };
                values.push(v);
            }
            for dir in [Direction::Sublevel, Direction::Superlevel] {
                assert_eq!(
                    sorted_cells(&values, dir),
                    reference(&values, dir),
                    "n = {n}, {dir:?}"
                );
            }
        }
    }

    #[test]
    fn the_rerun_branch_is_reached() {
        // 2^20 cells leave 44 value bits in the key: 0.5 and 0.5.next_up() share them, so
        // the radix pass alone would order them by index, not by value.
        let n = 1 << 20;
        let values: Vec<f64> = (0..n)
            .map(|k| if k % 2 == 0 { 0.5f64.next_up() } else { 0.5 })
            .collect();
        let order = sorted_cells(&values, Direction::Sublevel);
        assert!(order[..n / 2].iter().all(|&c| c % 2 == 1));
        assert_eq!(order, reference(&values, Direction::Sublevel));
    }
}
