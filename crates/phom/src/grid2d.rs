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
//! The filtration is the total order `(signed value, cell index)` (ties broken by index);
//! two union-find passes read the diagram off it:
//! - H0: retained cells in order, 8-connected; when cell `x` joins components, all but the
//!   eldest die at `x` (elder rule; a component's age is that of its first cell, which is
//!   also its union-find root), and `x`'s own class dies at once (zero persistence).
//! - H1 by Alexander duality: void cells in reverse order plus one *outside* node joined to
//!   every cell on the grid's border, 4-connected. When cell `y` (in reverse) joins void
//!   regions, every region but the eldest (the outside is eldest of all) is a hole of the
//!   retained set that was born at `y` and dies at the last of its cells to be retained, its
//!   root.
//!
//! Both run *tiled* (the boundary-tree scheme of distributed merge trees), so that the
//! random accesses of union-find stay in cache:
//! 1. In parallel over tiles of [`TILE`]² cells: sort the tile's cells by the same order
//!    (LSD radix sort), then run both passes on the tile alone, ignoring every neighbour
//!    outside it. (Which neighbours enter before each cell comes from one sweep over the
//!    tile; neighbours that touch each other are in one component, so a pass finds one root
//!    per touching group.) A cell on the tile's perimeter (which includes the grid's border)
//!    is a *border cell*; a component is *dirty* once it holds one, else *clean*.
//! 2. A clean component is a whole component of the grid's stage too (no path leaves the
//!    tile but through a border cell). So when `x` joins components, every clean one other
//!    than the eldest dies at `x` for good (the eldest's component in the grid is at least
//!    as old), and so does `x`'s own class unless `x` is kept (below). A pair whose birth
//!    and death values are equal is counted as zero persistence (a tie), the others are
//!    finished intervals. The rest is decided globally.
//! 3. Each tile *keeps* nodes: its border cells; every cell where two or more of the
//!    *lineages* meet, a lineage being a dirty component, or a clean eldest when the merged
//!    component is dirty (a border `x`, or a dirty component joined); and the root (birth)
//!    of every component that becomes dirty. Each component tracks its latest kept node;
//!    a kept `x` becomes the parent of the latest kept nodes of the lineages it joins: the
//!    tile's merge tree restricted to its kept nodes. Other cells are contracted away.
//! 4. Globally, the kept nodes of all tiles (a few per cent of the cells) in the same order
//!    (reversed for H1, after the outside node), union-find along those tree edges (a node
//!    joins its children) and the edges between border cells of adjacent tiles (and, for
//!    H1, from the grid's border cells to the outside). Its elder rule gives the remaining
//!    pairs and zero-persistence counts (a kept cell's own class is counted here). By
//!    induction over the order, the kept nodes of each dirty component of the grid's stage
//!    are exactly one global component, whose eldest node is the component's eldest cell.
//! 5. Intervals are sorted by a bucket sort on the order-preserving bits of their births
//!    (buckets per binade, so they stay small where values crowd), in cache-sized chunks.
//!
//! Tiles are independent and merged in a fixed order, so the diagram does not depend on the
//! thread count, nor on the tile size ([`persistence_tiled`]; the untiled algorithm is kept
//! as [`persistence_reference`]). Near `O(n α(n))` after the sorts, which are `O(n)`.
//! Memory besides the input (8 bytes per cell) and the diagram (32 bytes per interval):
//! per thread, about 3.5 MiB of scratch for a tile; per nonzero-persistence pair, 24 bytes
//! until the intervals are written; per kept node (2–5 % of the cells per pass), about 16
//! bytes, and about 80 bytes during the global pass. On the noisy fields of `BENCHMARKS.md`
//! (0.28 nonzero-persistence pairs per cell) the peak is 25–27 bytes per cell, input
//! included.

use crate::diagram::Diagram;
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
    pub(crate) fn signed(self, v: f64) -> f64 {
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
    check_shape(nx, ny, values)?;
    crate::first_nan(values).map_or(Ok(()), |index| Err(nan_error(index)))
}

/// The error for a NaN at cell `index`.
fn nan_error(index: usize) -> Error {
    ErrorKind::NotANumber {
        what: "cell",
        index,
    }
    .into()
}

/// As [`check`] without looking for NaN.
fn check_shape(nx: usize, ny: usize, values: &[f64]) -> Result<(), Error> {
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
    Ok(())
}

/// Maps an f64 (not NaN, not -0.0) to a u64 with the same order.
#[inline]
pub(crate) fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// Inverse of [`ordered_bits`].
#[inline]
pub(crate) fn from_ordered_bits(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// The root of `x` in the union-find forest `parent` (path halving).
#[inline]
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    loop {
        let p = parent[x as usize];
        if p == x {
            return x;
        }
        let g = parent[p as usize];
        parent[x as usize] = g;
        x = g;
    }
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
    persistence_tiled(nx, ny, values, dir, conn, TILE, TILE)
}

/// The side of the square tiles [`persistence_connected`] works in: 256 × 256 cells, whose
/// working set during a pass (about 2 MiB) stays in a core's L2 cache; 128 and 320 measured
/// no faster.
pub const TILE: usize = 256;

/// As [`persistence_connected`] with tiles of `tile_nx × tile_ny` cells (the last tile of a
/// row or column may be smaller). The diagram does not depend on the tile size: this is for
/// tests and tuning. Tiles of 1 or 2 cells put every cell through the global phase (see
/// `# Algorithm`).
///
/// Errors as [`persistence_with`], and when a tile side is zero.
///
/// # Examples
/// ```
/// use phom::grid2d::{self, Connectivity, Direction};
/// let v: Vec<f64> = (0..35).map(|k| ((k * 7) % 5) as f64).collect();
/// let (dir, conn) = (Direction::Superlevel, Connectivity::Corners);
/// let whole = grid2d::persistence_reference(7, 5, &v, dir, conn)?;
/// for (tx, ty) in [(1, 1), (2, 3), (7, 5)] {
///     assert_eq!(grid2d::persistence_tiled(7, 5, &v, dir, conn, tx, ty)?, whole);
/// }
/// # Ok::<(), phom::Error>(())
/// ```
pub fn persistence_tiled(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
    conn: Connectivity,
    tile_nx: usize,
    tile_ny: usize,
) -> Result<Diagram, Error> {
    // The tiles look for NaN as they read the values.
    check_shape(nx, ny, values)?;
    if tile_nx == 0 || tile_ny == 0 {
        return Err(ErrorKind::EmptyTile {
            nx: tile_nx,
            ny: tile_ny,
        }
        .into());
    }
    tiled::persistence(nx, ny, values, dir, conn, tile_nx.min(nx), tile_ny.min(ny))
        .ok_or_else(|| nan_error(crate::first_nan(values).unwrap_or(0)))
}

/// The untiled single-pass union-find over the whole grid (the algorithm before tiling):
/// the same diagram as [`persistence_connected`], kept as the reference it is tested
/// against. Slower on large grids (its passes jump across the whole grid), and 20 bytes
/// per cell besides the input and the diagram.
///
/// Errors as [`persistence_with`].
pub fn persistence_reference(
    nx: usize,
    ny: usize,
    values: &[f64],
    dir: Direction,
    conn: Connectivity,
) -> Result<Diagram, Error> {
    check(nx, ny, values)?;
    untiled::persistence(nx, ny, values, dir, conn)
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

pub(crate) mod sort {
    //! Sorting cells by the filtration's total order: signed value, then cell index.

    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

    use rayon::prelude::*;

    use super::{Direction, ordered_bits};

    /// Cells sorted by (signed value, index).
    ///
    /// Keys are `u64`: the cell index in the low `b` bits (`b` = bits needed for `n` cells) and
    /// the top `64 − b` order-preserving value bits above it. A stable LSD radix sort on the
    /// value part keeps equal parts in index order; the rare runs of equal parts (values that
    /// agree in their top bits) are then re-sorted by the full value. Exact, a few `O(n)`
    /// passes, 8 bytes per cell.
    pub(crate) fn sorted_cells(values: &[f64], dir: Direction) -> Vec<u32> {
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

    /// Sorts `keys` in place by their bits from `from` up, stably (serial LSD radix sort, 12-bit
    /// digits, one histogram pass for all digits; a digit that is the same for all keys is
    /// skipped). `tmp` is scratch space. For one tile's keys, which stay in cache.
    pub(super) fn sort_keys_above(keys: &mut Vec<u64>, tmp: &mut Vec<u64>, from: u32) {
        const BITS: u32 = 12;
        const RADIX: usize = 1 << BITS;
        const MASK: u64 = RADIX as u64 - 1;
        let n = keys.len();
        let ndig = (64 - from).div_ceil(BITS) as usize;
        let mut hist = vec![0u32; RADIX * ndig];
        if ndig == 4 {
            // The common case (tiles of up to 256 × 256), unrolled.
            let (h0, rest) = hist.split_at_mut(RADIX);
            let (h1, rest) = rest.split_at_mut(RADIX);
            let (h2, h3) = rest.split_at_mut(RADIX);
            for &k in keys.iter() {
                let v = k >> from;
                h0[(v & MASK) as usize] += 1;
                h1[(v >> BITS & MASK) as usize] += 1;
                h2[(v >> (2 * BITS) & MASK) as usize] += 1;
                h3[(v >> (3 * BITS) & MASK) as usize] += 1;
            }
        } else {
            for &k in keys.iter() {
                let v = k >> from;
                for d in 0..ndig {
                    hist[d * RADIX + (v >> (d as u32 * BITS) & MASK) as usize] += 1;
                }
            }
        }
        tmp.resize(n, 0);
        for (d, h) in hist.chunks_exact_mut(RADIX).enumerate() {
            if h.iter().any(|&c| c as usize == n) {
                continue; // every key has this digit
            }
            let mut at = 0u32;
            for c in h.iter_mut() {
                let count = *c;
                *c = at;
                at += count;
            }
            let shift = from + d as u32 * BITS;
            for &k in keys.iter() {
                let r = (k >> shift & MASK) as usize;
                tmp[h[r] as usize] = k;
                h[r] += 1;
            }
            std::mem::swap(keys, tmp);
        }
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
                        5 => {
                            [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY][((r >> 16) % 4) as usize]
                        }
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
}

mod tiled {
    //! The tiled union-find: a local pass per tile, then a global pass over the nodes the tiles
    //! keep (see the parent module's `# Algorithm` for the scheme and why it is exact).

    use rayon::prelude::*;

    use super::sort::sort_keys_above;
    use super::{Connectivity, Direction, find, from_ordered_bits, ordered_bits};
    use crate::diagram::{Diagram, Interval};

    /// No node, no parent.
    const NONE: u32 = u32::MAX;

    /// Largest tile side; larger requests are clamped (the diagram does not depend on it), so
    /// that a tile's framed index, shifted by three bits (see `Scratch::order`), fits a `u32`.
    pub(super) const MAX_TILE: usize = 4096;

    /// The tiling of an `nx × ny` grid into `tw × th` tiles, row-major; the last tile of a row
    /// or column may be smaller.
    #[derive(Clone, Copy)]
    struct Tiles {
        nx: usize,
        ny: usize,
        tw: usize,
        th: usize,
        ntx: usize,
    }

    /// A tile: its first cell `(i0, j0)` and its size.
    #[derive(Clone, Copy)]
    struct Rect {
        i0: usize,
        j0: usize,
        w: usize,
        h: usize,
    }

    impl Tiles {
        fn len(&self) -> usize {
            self.ntx * self.ny.div_ceil(self.th)
        }

        fn rect(&self, t: usize) -> Rect {
            let (i0, j0) = (t % self.ntx * self.tw, t / self.ntx * self.th);
            Rect {
                i0,
                j0,
                w: self.tw.min(self.nx - i0),
                h: self.th.min(self.ny - j0),
            }
        }

        /// The tile holding cell `(i, j)`.
        fn of(&self, i: usize, j: usize) -> usize {
            j / self.th * self.ntx + i / self.tw
        }
    }

    impl Rect {
        /// Cells on the tile's perimeter (all of them when a side is at most 2).
        fn perimeter(&self) -> usize {
            if self.w <= 2 || self.h <= 2 {
                self.w * self.h
            } else {
                2 * (self.w + self.h) - 4
            }
        }

        /// The perimeter slot of local cell `(li, lj)`: top row, bottom row, left column, right
        /// column (corners in the rows); `None` inside. Row-major when a side is at most 2.
        fn slot(&self, li: usize, lj: usize) -> Option<usize> {
            let (w, h) = (self.w, self.h);
            if w <= 2 || h <= 2 {
                Some(lj * w + li)
            } else if lj == 0 {
                Some(li)
            } else if lj == h - 1 {
                Some(w + li)
            } else if li == 0 {
                Some(2 * w + lj - 1)
            } else if li == w - 1 {
                Some(2 * w + h - 2 + lj - 1)
            } else {
                None
            }
        }

        /// The local cell of perimeter slot `s` (inverse of [`Rect::slot`]).
        fn slot_cell(&self, s: usize) -> (usize, usize) {
            let (w, h) = (self.w, self.h);
            if w <= 2 || h <= 2 {
                (s % w, s / w)
            } else if s < w {
                (s, 0)
            } else if s < 2 * w {
                (s - w, h - 1)
            } else if s < 2 * w + h - 2 {
                (0, s - 2 * w + 1)
            } else {
                (w - 1, s - (2 * w + h - 2) + 1)
            }
        }
    }

    /// A finished interval as it is sorted: order-preserving bits of its birth and death
    /// values, then its cells (`d` is [`NONE`] for the essential class). The derived order is the
    /// diagram's order within a dimension.
    #[derive(Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
    struct Rec {
        kb: u64,
        kd: u64,
        b: u32,
        d: u32,
    }

    impl Rec {
        fn interval(&self, dim: u8) -> Interval {
            let birth = from_ordered_bits(self.kb);
            if self.d == NONE {
                Interval::essential(dim, birth, self.b)
            } else {
                Interval::finite(dim, birth, from_ordered_bits(self.kd), self.b, self.d)
            }
        }
    }

    /// A kept node: its cell, its [`ordered_bits`] key and its parent, a kept id of the same tile
    /// or [`NONE`].
    #[derive(Clone, Copy)]
    struct Kept {
        key: u64,
        cell: u32,
        parent: u32,
    }

    /// What one pass (H0 or H1) of one tile leaves for the rest.
    #[derive(Default)]
    struct Pass {
        /// Finished intervals of nonzero persistence.
        pairs: Vec<Rec>,
        /// Zero-persistence pairs finished here: new cells' own classes and ties.
        zero: usize,
        /// Kept nodes.
        kept: Vec<Kept>,
        /// The kept id of each perimeter cell, by [`Rect::slot`].
        slots: Vec<u32>,
    }

    struct TileOut {
        pass: [Pass; 2],
        /// The tile's first cell in the filtration order.
        first: u32,
    }

    /// Per-thread working memory for one tile, reused from tile to tile.
    #[derive(Default)]
    struct Scratch {
        keys: Vec<u64>,
        tmp: Vec<u64>,
        /// In filtration order: `framed index << 3 | ends a run of equal values << 2 | starts one
        /// << 1 | on the perimeter`.
        order: Vec<u32>,
        /// Per framed cell: its union-find parent (alone in its array, so that finds touch as
        /// few cache lines as possible).
        parent: Vec<u32>,
        /// Per framed root: the latest kept node of its component, or [`NONE`] (clean).
        low: Vec<u32>,
        /// Per framed cell: [`ordered_bits`] of its signed value.
        key: Vec<u64>,
        /// Per framed cell: its cell index in the grid (a table, not two divisions).
        cell: Vec<u32>,
        /// Per framed cell: its step in the filtration order (frame: [`NONE`]).
        step: Vec<u32>,
        /// Per step: which of the cell's 8 neighbours (bit `i`: neighbour `i` in the cyclic
        /// order N, NE, E, SE, S, SW, W, NW) enter before it (low byte) and after it (high
        /// byte; the frame never enters).
        earlier: Vec<u16>,
        /// Per framed cell: the masks of `earlier` and the perimeter flag (bit 16), before they
        /// are put in order.
        masks: Vec<u32>,
    }

    /// The grid and one tile of it, with the framed layout of the tile's arrays.
    struct Ctx {
        nx: usize,
        rect: Rect,
        /// Framed width `w + 2`.
        fw: usize,
    }

    impl Ctx {
        /// Local coordinates of framed index `p`.
        #[inline]
        fn local(&self, p: u32) -> (usize, usize) {
            let p = p as usize;
            (p % self.fw - 1, p / self.fw - 1)
        }

        /// Cell index of framed index `p`.
        #[inline]
        fn cell(&self, p: u32) -> u32 {
            let (li, lj) = self.local(p);
            ((self.rect.j0 + lj) * self.nx + self.rect.i0 + li) as u32
        }
    }

    /// The diagram of a grid of checked shape in `tw × th` tiles (both at least 1, at most the
    /// grid); `None` when a value is NaN.
    pub(super) fn persistence(
        nx: usize,
        ny: usize,
        values: &[f64],
        dir: Direction,
        conn: Connectivity,
        tw: usize,
        th: usize,
    ) -> Option<Diagram> {
        let (tw, th) = (tw.min(MAX_TILE), th.min(MAX_TILE));
        let tiles = Tiles {
            nx,
            ny,
            tw,
            th,
            ntx: nx.div_ceil(tw),
        };
        // Low key bits: a framed index.
        let bits = u32::BITS - (((tw + 2) * (th + 2)) as u32).leading_zeros();
        let mut outs: Vec<TileOut> = (0..tiles.len())
            .into_par_iter()
            .map_init(Scratch::default, |sc, t| {
                tile(sc, nx, values, dir, conn, tiles.rect(t), bits)
            })
            .collect::<Option<_>>()?;
        let key = |c: u32| ordered_bits(dir.signed(values[c as usize]));
        let first = outs
            .iter()
            .map(|o| o.first)
            .min_by_key(|&c| (key(c), c))
            .expect("a checked grid has a cell");
        // The pass's connectivity as the forward half of its offsets (each cross-tile edge once).
        let eight: &[(isize, isize)] = &[(1, 0), (-1, 1), (0, 1), (1, 1)];
        let four: &[(isize, isize)] = &[(1, 0), (0, 1)];
        let (c0, c1) = match conn {
            Connectivity::Corners => (eight, four),
            Connectivity::Edges => (four, eight),
        };
        let ((mut g0, z0), (g1, z1)) = rayon::join(
            || global(&tiles, &outs, 0, c0),
            || global(&tiles, &outs, 1, c1),
        );
        g0.push(Rec {
            kb: key(first),
            kd: ordered_bits(f64::INFINITY),
            b: first,
            d: NONE,
        });
        let zero = |d: usize| outs.iter().map(|o| o.pass[d].zero).sum::<usize>();
        let zero = vec![zero(0) + z0, zero(1) + z1];
        let mut parts: [Vec<Vec<Rec>>; 2] = [vec![g0], vec![g1]];
        for o in &mut outs {
            for (d, part) in parts.iter_mut().enumerate() {
                part.push(std::mem::take(&mut o.pass[d].pairs));
            }
        }
        drop(outs);
        let (n0, n1) = (
            parts[0].iter().map(Vec::len).sum::<usize>(),
            parts[1].iter().map(Vec::len).sum::<usize>(),
        );
        // Every slot is overwritten by `Dealt::write`; filled in parallel (the pages are new).
        let mut intervals = Vec::with_capacity(n0 + n1);
        let blank = Interval::essential(0, 0.0, 0);
        intervals.par_extend((0..n0 + n1).into_par_iter().map(|_| blank));
        let [p0, p1] = parts;
        let (d0, d1) = (Dealt::new(p0), Dealt::new(p1));
        let (i0, i1) = intervals.split_at_mut(n0);
        d0.write(0, i0);
        d1.write(1, i1);
        Some(Diagram::from_sorted_intervals(intervals, zero))
    }

    /// The records of one dimension, in their parts (one per tile, and the global pass's), made
    /// ready for a bucket sort on `kb`, whose order-preserving bits are a binade (sign and
    /// exponent, the top 12 bits) then a mantissa: each binade gets about one bucket per
    /// [`PER_BUCKET`] records in it, split by its top mantissa bits, so that buckets stay small
    /// wherever the values crowd. Consecutive buckets form chunks of about [`CHUNK`] records.
    /// [`Dealt::new`] orders each part by chunk, in place (in parallel over parts);
    /// [`Dealt::write`] then, in parallel over chunks, gathers each chunk's runs from all parts
    /// in bucket order into a buffer that stays in cache, sorts each bucket, and writes the chunk
    /// to its slice of the intervals in one sequential sweep. No second copy of the records.
    struct Dealt {
        /// Mantissa bits kept per binade, and the binade's first bucket.
        keep: Vec<u32>,
        base: Vec<usize>,
        /// Records per bucket.
        counts: Vec<u32>,
        /// First bucket of each chunk, then the number of buckets.
        first: Vec<usize>,
        /// The parts, each ordered by chunk, and where each chunk's run starts in each.
        parts: Vec<Vec<Rec>>,
        starts: Vec<Vec<u32>>,
    }

    impl Dealt {
        #[inline]
        fn bucket(keep: &[u32], base: &[usize], r: &Rec) -> usize {
            let b = (r.kb >> 52) as usize;
            base[b] + ((r.kb & ((1 << 52) - 1)) >> (52 - keep[b])) as usize
        }

        fn new(mut parts: Vec<Vec<Rec>>) -> Dealt {
            let groups = rayon::current_num_threads().max(1);
            let per = parts.len().div_ceil(groups).max(1);
            let per_binade = histogram(&parts, per, BINADES, |r| (r.kb >> 52) as usize);
            let mut keep = vec![0u32; BINADES];
            let mut base = vec![0usize; BINADES + 1];
            for b in 0..BINADES {
                let c = per_binade[b] as usize;
                keep[b] = (usize::BITS - (c / PER_BUCKET).leading_zeros()).min(24);
                base[b + 1] = base[b] + if c == 0 { 0 } else { 1 << keep[b] };
            }
            let nb = base[BINADES];
            let bucket = |r: &Rec| Dealt::bucket(&keep, &base, r);
            let counts = histogram(&parts, per, nb, bucket);
            // Chunks of consecutive buckets: the first bucket of each, and each bucket's chunk.
            let mut first = vec![0usize];
            let mut chunk_of = vec![0u32; nb];
            let mut acc = 0usize;
            for (b, &c) in counts.iter().enumerate() {
                if acc + c as usize > CHUNK && acc > 0 {
                    first.push(b);
                    acc = 0;
                }
                acc += c as usize;
                chunk_of[b] = (first.len() - 1) as u32;
            }
            first.push(nb);
            let nchunks = first.len() - 1;
            // Each part by chunk: a counting sort through a reused buffer.
            let starts = parts
                .par_iter_mut()
                .map_init(Vec::new, |tmp: &mut Vec<Rec>, part| {
                    let mut at = vec![0u32; nchunks + 1];
                    for r in part.iter() {
                        at[chunk_of[bucket(r)] as usize + 1] += 1;
                    }
                    for c in 0..nchunks {
                        at[c + 1] += at[c];
                    }
                    let mut cur = at.clone();
                    tmp.clear();
                    tmp.resize(part.len(), Rec::default());
                    for r in part.iter() {
                        let c = chunk_of[bucket(r)] as usize;
                        tmp[cur[c] as usize] = *r;
                        cur[c] += 1;
                    }
                    part.copy_from_slice(tmp);
                    at
                })
                .collect();
            Dealt {
                keep,
                base,
                counts,
                first,
                parts,
                starts,
            }
        }

        /// Writes the records as intervals of dimension `dim` into `out` (as long as all of
        /// them), in the diagram's order.
        fn write(self, dim: u8, out: &mut [Interval]) {
            let nchunks = self.first.len() - 1;
            let mut outs = Vec::with_capacity(nchunks);
            let mut rest = out;
            for c in 0..nchunks {
                let len: usize = self.counts[self.first[c]..self.first[c + 1]]
                    .iter()
                    .map(|&k| k as usize)
                    .sum();
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
                outs.push(head);
                rest = tail;
            }
            let d = &self;
            outs.into_par_iter().enumerate().for_each_init(
                Vec::new,
                |buf: &mut Vec<Rec>, (c, out)| {
                    let (b0, b1) = (d.first[c], d.first[c + 1]);
                    let mut at = Vec::with_capacity(b1 - b0 + 1);
                    at.push(0usize);
                    for &k in &d.counts[b0..b1] {
                        at.push(at[at.len() - 1] + k as usize);
                    }
                    buf.clear();
                    buf.resize(out.len(), Rec::default());
                    let mut cur = at.clone();
                    for (part, s) in d.parts.iter().zip(&d.starts) {
                        for r in &part[s[c] as usize..s[c + 1] as usize] {
                            let b = Dealt::bucket(&d.keep, &d.base, r) - b0;
                            buf[cur[b]] = *r;
                            cur[b] += 1;
                        }
                    }
                    for k in 0..b1 - b0 {
                        if at[k + 1] - at[k] > 1 {
                            buf[at[k]..at[k + 1]].sort_unstable();
                        }
                    }
                    for (o, r) in out.iter_mut().zip(buf.iter()) {
                        *o = r.interval(dim);
                    }
                },
            );
        }
    }

    /// Records per bucket of [`Dealt`], on average.
    const PER_BUCKET: usize = 16;

    /// Records per chunk of [`Dealt`], at most (unless one bucket has more): its buffer
    /// (24 bytes each) and its slice of intervals (32 bytes each) stay in a core's L2 cache.
    const CHUNK: usize = 16 * 1024;

    /// Binades of [`Dealt`]: sign and exponent, 12 bits.
    const BINADES: usize = 1 << 12;

    /// How many records of `parts` fall in each of `len` classes, counted over chunks of
    /// `chunk` parts in parallel (one array per chunk, not per part).
    fn histogram(
        parts: &[Vec<Rec>],
        chunk: usize,
        len: usize,
        of: impl Fn(&Rec) -> usize + Sync,
    ) -> Vec<u32> {
        parts
            .par_chunks(chunk)
            .map(|c| {
                let mut h = vec![0u32; len];
                for r in c.iter().flatten() {
                    h[of(r)] += 1;
                }
                h
            })
            .reduce(
                || vec![0u32; len],
                |mut a, b| {
                    for (x, y) in a.iter_mut().zip(&b) {
                        *x += y;
                    }
                    a
                },
            )
    }

    /// Sorts one tile, then runs its H0 and H1 passes; `None` if it has a NaN.
    fn tile(
        sc: &mut Scratch,
        nx: usize,
        values: &[f64],
        dir: Direction,
        conn: Connectivity,
        rect: Rect,
        bits: u32,
    ) -> Option<TileOut> {
        let (w, h) = (rect.w, rect.h);
        let fw = w + 2;
        let g = Ctx { nx, rect, fw };
        let low = (1u64 << bits) - 1;
        sc.keys.clear();
        sc.key.resize((w + 2) * (h + 2), 0);
        let mut nan = false;
        sc.cell.resize((w + 2) * (h + 2), 0);
        for lj in 0..h {
            let first_cell = (rect.j0 + lj) * nx + rect.i0;
            let row = &values[first_cell..][..w];
            let at = (lj + 1) * fw + 1;
            for (c, slot) in (first_cell as u32..).zip(&mut sc.cell[at..at + w]) {
                *slot = c;
            }
            for (p, &v) in (at..).zip(row) {
                nan |= v.is_nan();
                let k = ordered_bits(dir.signed(v));
                sc.key[p] = k;
                sc.keys.push((k & !low) | p as u64);
            }
        }
        if nan {
            return None;
        }
        sort_keys_above(&mut sc.keys, &mut sc.tmp, bits);
        // Runs of equal value parts whose full values differ are re-sorted (rare).
        let key = &sc.key;
        let full = |k: u64| key[(k & low) as usize];
        for run in sc.keys.chunk_by_mut(|x, y| x >> bits == y >> bits) {
            if run.len() > 1 && run.iter().any(|&k| full(k) != full(run[0])) {
                run.sort_by_key(|&k| (full(k), k & low));
            }
        }
        sc.neighbours(w, h, low);
        let first = g.cell(sc.order[0] >> 3);
        let wi = fw as isize;
        // Neighbours in cyclic order (N, NE, E, SE, S, SW, W, NW), as `REPS8` expects.
        let around = [-wi, -wi + 1, 1, wi + 1, wi, wi - 1, -1, -wi - 1];
        let (h0, h1) = match conn {
            Connectivity::Corners => (
                sc.pass::<false>(&g, around, &REPS8),
                sc.pass::<true>(&g, around, &REPS4),
            ),
            Connectivity::Edges => (
                sc.pass::<false>(&g, around, &REPS4),
                sc.pass::<true>(&g, around, &REPS8),
            ),
        };
        Some(TileOut {
            pass: [h0, h1],
            first,
        })
    }

    /// For each set of entered neighbours (bit `i`: neighbour `i` in the cyclic order N, NE, E,
    /// SE, S, SW, W, NW), one neighbour per group of them that are 8-connected among themselves
    /// (neighbours next to each other in the cycle, and two edge neighbours around a corner
    /// neighbour), which are therefore in one component: packed as `count | rep_k << (3 + 3k)`.
    const REPS8: [u16; 256] = reps(true);

    /// As [`REPS8`] for the 4-neighbourhood N, E, S, W (even bits): two of them are in one
    /// group when the corner neighbour between them has entered too (they are 4-connected
    /// through it). The corner neighbours are never representatives.
    const REPS4: [u16; 256] = reps(false);

    /// Whether neighbour `i` (cyclically) is in `mask`.
    const fn on(mask: usize, i: usize) -> bool {
        mask >> (i % 8) & 1 == 1
    }

    /// The table [`REPS8`] (`eight`) or [`REPS4`].
    const fn reps(eight: bool) -> [u16; 256] {
        let mut t = [0u16; 256];
        let mut mask = 0usize;
        while mask < 256 {
            // Smallest index of each neighbour's group, by relaxation.
            let mut label = [0usize, 1, 2, 3, 4, 5, 6, 7];
            let mut round = 0;
            while round < 8 {
                let mut a = 0;
                while a < 8 {
                    // 8: next in the cycle, and the next edge neighbour after an edge neighbour.
                    // 4: the next edge neighbour, through the corner between them.
                    let mut step = 1;
                    while step <= 2 {
                        let b = (a + step) % 8;
                        let linked = if eight {
                            step == 1 || a % 2 == 0
                        } else {
                            step == 2 && a % 2 == 0 && on(mask, a + 1)
                        };
                        if linked && on(mask, a) && on(mask, b) {
                            let m = if label[a] < label[b] {
                                label[a]
                            } else {
                                label[b]
                            };
                            label[a] = m;
                            label[b] = m;
                        }
                        step += 1;
                    }
                    a += 1;
                }
                round += 1;
            }
            let (mut count, mut packed) = (0u16, 0u16);
            let mut i = 0;
            while i < 8 {
                if on(mask, i) && label[i] == i && (eight || i % 2 == 0) {
                    packed |= (i as u16) << (3 + 3 * count);
                    count += 1;
                }
                i += 1;
            }
            t[mask] = count | packed;
            mask += 1;
        }
        t
    }

    impl Scratch {
        /// Fills `order`, `step` and `earlier` from the sorted `keys` (framed indices in their
        /// low `low` bits), in one sweep over the tile's rows.
        fn neighbours(&mut self, w: usize, h: usize, low: u64) {
            let fw = w + 2;
            self.step.clear();
            self.step.resize(fw * (h + 2), NONE);
            for (k, &key) in self.keys.iter().enumerate() {
                self.step[(key & low) as usize] = k as u32;
            }
            let mut masks = std::mem::take(&mut self.masks);
            masks.clear();
            masks.resize(fw * (h + 2), 0);
            for fj in 1..=h {
                let above = &self.step[(fj - 1) * fw..][..fw];
                let row = &self.step[fj * fw..][..fw];
                let below = &self.step[(fj + 1) * fw..][..fw];
                let out = &mut masks[fj * fw..][..fw];
                // Branch-free, so that it vectorises: `t + 1 > s + 1` is `t > s` but false for
                // the frame (`t == NONE` wraps to 0).
                let bit = |t: u32, s: u32, b: u32| {
                    ((t < s) as u32) << b | ((t.wrapping_add(1) > s + 1) as u32) << (8 + b)
                };
                for i in 1..fw - 1 {
                    let s = row[i];
                    out[i] = bit(above[i], s, 0)
                        | bit(above[i + 1], s, 1)
                        | bit(row[i + 1], s, 2)
                        | bit(below[i + 1], s, 3)
                        | bit(below[i], s, 4)
                        | bit(below[i - 1], s, 5)
                        | bit(row[i - 1], s, 6)
                        | bit(above[i - 1], s, 7);
                }
                // The perimeter flag, bit 16.
                if fj == 1 || fj == h {
                    out[1..fw - 1].iter_mut().for_each(|m| *m |= 1 << 16);
                } else {
                    out[1] |= 1 << 16;
                    out[fw - 2] |= 1 << 16;
                }
            }
            self.earlier.clear();
            self.order.clear();
            let n = self.keys.len();
            for (k, &key) in self.keys.iter().enumerate() {
                let p = (key & low) as usize;
                let m = masks[p];
                self.earlier.push(m as u16);
                // Keys with different value parts differ; equal ones are looked up.
                let differ = |j: usize| {
                    let other = self.keys[j];
                    (other | low) != (key | low) || self.key[(other & low) as usize] != self.key[p]
                };
                let starts = k == 0 || differ(k - 1);
                let ends = k + 1 == n || differ(k + 1);
                self.order
                    .push((p as u32) << 3 | (ends as u32) << 2 | (starts as u32) << 1 | m >> 16);
            }
            self.masks = masks;
        }

        /// One union-find pass over the tile, cells in order (`rev`: reverse order, for H1),
        /// neighbours at framed offsets `around` (cyclic order) grouped by `reps` (see
        /// [`REPS8`]), ignoring everything outside the tile.
        ///
        /// Invariants, for every root `r` of a component (its eldest cell): `low[r]` is
        /// [`NONE`] iff the component is *clean* (has no perimeter cell; then it is a whole
        /// component of the grid's stage too), else the latest kept node of the component, the
        /// top of its kept tree, which holds `r`.
        fn pass<const REV: bool>(
            &mut self,
            g: &Ctx,
            around: [isize; 8],
            reps: &[u16; 256],
        ) -> Pass {
            let rev = REV;
            let n = self.order.len();
            let (w, h) = (g.rect.w, g.rect.h);
            let cells = (w + 2) * (h + 2);
            self.parent.clear();
            self.parent.extend(0..cells as u32);
            self.low.resize(cells, NONE);
            let node = &mut self.parent[..];
            // A cell's step in this pass's order (not for the frame, which never enters).
            let last = n as u32 - 1;
            let step = &self.step[..];
            let at = |p: u32| {
                let k = step[p as usize];
                if rev { last - k } else { k }
            };
            let low = &mut self.low[..];
            let key = &self.key[..];
            let cell = &self.cell[..];
            let mut out = Pass {
                slots: vec![NONE; g.rect.perimeter()],
                ..Pass::default()
            };
            let mut run_first = 0u32;
            for s in 0..n {
                let k = if rev { n - 1 - s } else { s };
                let o = self.order[k];
                let (x, edge) = (o >> 3, o & 1 == 1);
                // The first step (in this pass's order) of the run of cells whose value equals
                // x's: a root entered since has x's value.
                if o >> (1 + rev as u32) & 1 == 1 {
                    run_first = s as u32;
                }
                // The entered neighbours (the frame never enters), one per touching group.
                let mask = if rev {
                    self.earlier[k] >> 8
                } else {
                    self.earlier[k] & 0xff
                };
                let t = reps[mask as usize] as usize;
                let rep = |k: usize| (x as isize + around[(t >> (3 + 3 * k)) & 7]) as u32;
                if t & 7 == 1 && !edge {
                    // One touching group (the common case): x joins its component, whose root
                    // is found later through x's parent; x's own class dies at once.
                    node[x as usize] = rep(0);
                    out.zero += 1;
                    continue;
                }
                // The distinct components among them.
                let mut roots = [0u32; 4];
                let mut m = 0;
                for k in 0..t & 7 {
                    let r = find(node, rep(k));
                    if !roots[..m].contains(&r) {
                        roots[m] = r;
                        m += 1;
                    }
                }
                if m == 1 && !edge {
                    node[x as usize] = roots[0];
                    out.zero += 1;
                    continue;
                }
                if m == 0 {
                    // A birth; kept (as a leaf) if on the perimeter.
                    low[x as usize] = if edge {
                        let q = out.kept.len() as u32;
                        out.kept.push(Kept {
                            key: key[x as usize],
                            cell: cell[x as usize],
                            parent: NONE,
                        });
                        let (li, lj) = g.local(x);
                        out.slots[g.rect.slot(li, lj).expect("an edge cell")] = q;
                        q
                    } else {
                        NONE
                    };
                    continue;
                }
                let roots = &roots[..m];
                let mut e = roots[0];
                for &r in &roots[1..] {
                    if at(r) < at(e) {
                        e = r;
                    }
                }
                // Clean components other than the eldest die here, for good: the eldest's
                // component in the grid is at least as old. The dirty ones and a clean eldest
                // meet the outside of the tile in the global pass.
                let mut dirty = 0;
                for &r in roots {
                    if low[r as usize] != NONE {
                        dirty += 1;
                    } else if r != e {
                        if at(r) >= run_first {
                            out.zero += 1; // a tie
                        } else {
                            let (b, d) = if rev { (x, r) } else { (r, x) };
                            let (kb, kd) = (key[b as usize], key[d as usize]);
                            out.pairs.push(Rec {
                                kb,
                                kd,
                                b: cell[b as usize],
                                d: cell[d as usize],
                            });
                        }
                    }
                }
                let e_clean = low[e as usize] == NONE;
                for &r in roots {
                    node[r as usize] = e;
                }
                node[x as usize] = e;
                if edge || dirty >= 2 || (dirty == 1 && e_clean) {
                    // A kept node: a perimeter cell or a join of dirty lineages (or of a dirty
                    // one with a clean eldest). Its own zero-persistence class is counted in the
                    // global pass, which sees all its neighbours.
                    let q = out.kept.len() as u32;
                    out.kept.push(Kept {
                        key: key[x as usize],
                        cell: cell[x as usize],
                        parent: NONE,
                    });
                    for &r in roots {
                        let l = low[r as usize];
                        if l != NONE {
                            out.kept[l as usize].parent = q;
                        }
                    }
                    if e_clean {
                        out.kept.push(Kept {
                            key: key[e as usize],
                            cell: cell[e as usize],
                            parent: q,
                        });
                    }
                    low[e as usize] = q;
                    if edge {
                        let (li, lj) = g.local(x);
                        out.slots[g.rect.slot(li, lj).expect("an edge cell")] = q;
                    }
                } else {
                    out.zero += 1; // x's own class, born and killed at x
                }
            }
            out
        }
    }

    /// The global pass of dimension `dim` over the kept nodes of all tiles: union-find in the
    /// filtration order (reversed for H1, with the outside node eldest of all) along the kept
    /// trees and the edges `forward` (each neighbour offset or its opposite) between perimeter
    /// cells of different tiles. Returns its intervals of nonzero persistence and its
    /// zero-persistence count.
    fn global(
        tiles: &Tiles,
        outs: &[TileOut],
        dim: usize,
        forward: &[(isize, isize)],
    ) -> (Vec<Rec>, usize) {
        let rev = dim == 1;
        let mut off = Vec::with_capacity(outs.len() + 1);
        off.push(0usize);
        for o in outs {
            off.push(off[off.len() - 1] + o.pass[dim].kept.len());
        }
        let k = off[outs.len()];
        let off = &off;
        // Global ids (tile offset + kept id) in the filtration order, as `key, cell, id` bits.
        let mut sorted: Vec<u128> = Vec::with_capacity(k);
        for (t, o) in outs.iter().enumerate() {
            sorted.extend(o.pass[dim].kept.iter().enumerate().map(|(q, n)| {
                (n.key as u128) << 64 | (n.cell as u128) << 32 | (off[t] + q) as u128
            }));
        }
        sorted.par_sort_unstable();
        // Processing index: position in the order (H0), or reversed after the outside (H1).
        let base = rev as usize;
        let mut rank = vec![0u32; k];
        let mut cell = vec![NONE; k + base];
        let mut ckey = vec![0u64; k + base];
        for (pos, &bits) in sorted.iter().enumerate() {
            let at = if rev { k - pos } else { pos };
            rank[bits as u32 as usize] = at as u32;
            cell[at] = (bits >> 32) as u32;
            ckey[at] = (bits >> 64) as u64;
        }
        drop(sorted);
        // Edges `[later, earlier]` by processing index: kept trees, then across tiles.
        let (nx, ny) = (tiles.nx as isize, tiles.ny as isize);
        let mut edges: Vec<[u32; 2]> = Vec::with_capacity(2 * k);
        for (t, o) in outs.iter().enumerate() {
            let p = &o.pass[dim];
            for (q, n) in p.kept.iter().enumerate() {
                if n.parent != NONE {
                    let (a, b) = (rank[off[t] + n.parent as usize], rank[off[t] + q]);
                    debug_assert!(a > b, "a parent enters after its children");
                    edges.push([a, b]);
                }
            }
            let r = tiles.rect(t);
            for (s, &q) in p.slots.iter().enumerate() {
                let (li, lj) = r.slot_cell(s);
                let (i, j) = ((r.i0 + li) as isize, (r.j0 + lj) as isize);
                let u = rank[off[t] + q as usize];
                if rev && (i == 0 || j == 0 || i == nx - 1 || j == ny - 1) {
                    edges.push([u, 0]);
                }
                for &(di, dj) in forward {
                    let (i2, j2) = (i + di, j + dj);
                    if i2 < 0 || i2 >= nx || j2 >= ny {
                        continue;
                    }
                    let (i2, j2) = (i2 as usize, j2 as usize);
                    let t2 = tiles.of(i2, j2);
                    if t2 == t {
                        continue;
                    }
                    let r2 = tiles.rect(t2);
                    let s2 = r2
                        .slot(i2 - r2.i0, j2 - r2.j0)
                        .expect("a neighbour in another tile is on its perimeter");
                    let v = rank[off[t2] + outs[t2].pass[dim].slots[s2] as usize];
                    edges.push([u.max(v), u.min(v)]);
                }
            }
        }
        // Compressed adjacency by later node.
        let nodes = k + base;
        let mut start = vec![0u32; nodes + 1];
        for &[a, _] in &edges {
            start[a as usize + 1] += 1;
        }
        for x in 0..nodes {
            start[x + 1] += start[x];
        }
        let mut fill = start.clone();
        let mut adj = vec![0u32; edges.len()];
        for &[a, b] in &edges {
            adj[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
        }
        drop((edges, fill));
        // Union-find; the elder of two roots is the one with the smaller processing index.
        let mut parent: Vec<u32> = (0..nodes as u32).collect();
        let mut pairs = Vec::new();
        let mut zero = 0usize;
        for x in base..nodes {
            let mut rx = x as u32;
            for &y in &adj[start[x] as usize..start[x + 1] as usize] {
                let ry = find(&mut parent, y);
                if ry == rx {
                    continue;
                }
                let (elder, younger) = if ry < rx { (ry, rx) } else { (rx, ry) };
                parent[younger as usize] = elder;
                rx = elder;
                if younger == x as u32 {
                    zero += 1;
                } else {
                    let (y, x) = (younger as usize, x);
                    let (b, d) = if rev { (x, y) } else { (y, x) };
                    if ckey[b] == ckey[d] {
                        zero += 1;
                    } else {
                        pairs.push(Rec {
                            kb: ckey[b],
                            kd: ckey[d],
                            b: cell[b],
                            d: cell[d],
                        });
                    }
                }
            }
        }
        (pairs, zero)
    }
}

mod untiled {
    //! The untiled single-pass union-find: one radix sort of all cells, then the H0 and H1
    //! passes over the whole grid. The reference the tiled path is tested against (see the
    //! parent module's `# Algorithm`).

    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

    use rayon::prelude::*;

    use super::sort::sorted_cells;
    use super::{Connectivity, Direction};
    use crate::diagram::{Diagram, Interval};
    use crate::{Error, ErrorKind};

    /// The diagram of a checked grid (see [`super::persistence_reference`]).
    pub(super) fn persistence(
        nx: usize,
        ny: usize,
        values: &[f64],
        dir: Direction,
        conn: Connectivity,
    ) -> Result<Diagram, Error> {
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
            (i >= 1 && i <= nx && j >= 1 && j <= ny)
                .then(|| pos[(j - 1) * nx + i - 1].load(Relaxed))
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
            Connectivity::Corners => {
                rayon::join(|| g.h0(&mut node0, eight), || g.h1(&mut node1, four))
            }
            Connectivity::Edges => {
                rayon::join(|| g.h0(&mut node0, four), || g.h1(&mut node1, eight))
            }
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
}
