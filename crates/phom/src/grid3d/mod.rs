//! The fast path for 3D arrays: the persistence diagram (H0, H1, H2) of the union of closed
//! voxel cubes, identical to reducing the cubical complex (T-construction), without ever
//! building its boundary matrix.
//!
//! (module docs completed below)

mod cells;
mod cohomology;
mod local;
mod represent;
mod sort;
mod unionfind;

pub use represent::{Cavity, cavity, component, tunnel_loop};

use rayon::prelude::*;

use crate::diagram::{Diagram, Interval};
use crate::grid2d::Direction;
use crate::{Error, ErrorKind};

use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

use cells::{Cubes, Frame, SENTINEL, Vox};
use local::EDGES;

/// One chunk's share of the H1 columns: the non-apparent positive edges' keys, the apparent
/// (edge, face) pairs (kept only when cells are asked for) and the count of positive edges.
type ChunkColumns = (Vec<u64>, Vec<(u64, u64)>, usize);

fn check(shape: [usize; 3], values: &[f64]) -> Result<(), Error> {
    let [nx, ny, nz] = shape;
    if nx == 0 || ny == 0 || nz == 0 {
        return Err(ErrorKind::EmptyVolume { nx, ny, nz }.into());
    }
    let limit = crate::matrix::MAX_COLUMNS - 1;
    let n = nx
        .checked_mul(ny)
        .and_then(|a| a.checked_mul(nz))
        .ok_or(ErrorKind::TooLarge {
            len: usize::MAX,
            limit,
        })?;
    if values.len() != n {
        return Err(ErrorKind::ShapeMismatch {
            what: "voxel values (nx * ny * nz)",
            expected: n,
            found: values.len(),
        }
        .into());
    }
    // The framed arrays (and the outside node) need u32 indices, keys need rank < 2^32.
    let f = Frame::new(nx, ny, nz);
    let framed = (nx + 2)
        .checked_mul(ny + 2)
        .and_then(|a| a.checked_mul(nz + 2))
        .unwrap_or(usize::MAX);
    if framed >= u32::MAX as usize - 16 {
        return Err(ErrorKind::TooLarge {
            len: framed,
            limit: u32::MAX as usize - 17,
        }
        .into());
    }
    if !Cubes::fits(&f, n) {
        // Cell keys are u64: rank, cell code and position (about 800³ voxels).
        return Err(ErrorKind::TooLarge {
            len: n,
            limit: 1 << 29,
        }
        .into());
    }
    if let Some(index) = crate::first_nan(values) {
        return Err(ErrorKind::NotANumber {
            what: "voxel",
            index,
        }
        .into());
    }
    Ok(())
}

/// The persistence diagram (H0, H1, H2) of the sublevel filtration of an array.
///
/// Same as [`persistence_with`] with [`Direction::Sublevel`].
pub fn persistence(shape: [usize; 3], values: &[f64]) -> Result<Diagram, Error> {
    persistence_with(shape, values, Direction::Sublevel)
}

/// The persistence diagram (H0, H1, H2) of an `[nx, ny, nz]` array (index
/// `(k * ny + j) * nx + i`) filtered in direction `dir`; interval indices are voxel indices.
pub fn persistence_with(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
) -> Result<Diagram, Error> {
    Ok(run(shape, values, dir, None, cohomology::BLOCK)?.0)
}

/// Counters and phase times of one run, for benchmarks (not part of the stable API).
#[doc(hidden)]
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    /// Positive edges (H1 births in the cell complex, rank-zero ones included).
    pub positive: usize,
    /// Of which in apparent pairs.
    pub apparent: usize,
    /// Columns reduced (the other positive edges).
    pub columns: usize,
    /// Columns added in the parallel phases, and of those stored (not apparent) ones.
    pub parallel_additions: [usize; 2],
    /// Columns added in the serial phases, and of those stored ones.
    pub serial_additions: [usize; 2],
    /// Entries of the stored reduced columns.
    pub stored: usize,
    /// Seconds from the start at the end of each phase.
    pub seconds: Vec<(&'static str, f64)>,
}

/// [`persistence_with`] and the run's counters.
#[doc(hidden)]
pub fn persistence_stats(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
) -> Result<(Diagram, RunStats), Error> {
    run(shape, values, dir, None, cohomology::BLOCK)
}

/// Every cell-level H1 pair `(edge, face)` of the cubical complex, rank-zero ones included,
/// as canonical indices `vertex * 8 + type` (vertex `(c * (ny + 1) + b) * (nx + 1) + a`),
/// sorted: for tests against the reduction of the same complex.
#[doc(hidden)]
pub fn h1_cell_pairs(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
) -> Result<Vec<(u64, u64)>, Error> {
    let mut cells = Vec::new();
    run(shape, values, dir, Some(&mut cells), cohomology::BLOCK)?;
    Ok(cells)
}

fn run(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
    cells: Option<&mut Vec<(u64, u64)>>,
    block: usize,
) -> Result<(Diagram, RunStats), Error> {
    check(shape, values)?;
    let clock = std::time::Instant::now();
    let mut seconds = Vec::new();
    let lap =
        |s: &mut Vec<(&'static str, f64)>, what| s.push((what, clock.elapsed().as_secs_f64()));
    let [nx, ny, nz] = shape;
    let f = Frame::new(nx, ny, nz);
    let padded = f.len();
    let order: Vec<u32> = sort::sorted(values, dir)
        .into_par_iter()
        .map(|c| f.framed(c as usize) as u32)
        .collect();
    let rank: Vec<u32> = {
        let pos: Vec<AtomicU32> = (0..padded)
            .into_par_iter()
            .map(|_| AtomicU32::new(SENTINEL))
            .collect();
        order.par_iter().enumerate().for_each(|(k, &p)| {
            pos[p as usize].store(k as u32, Relaxed);
        });
        pos.into_par_iter().map(AtomicU32::into_inner).collect()
    };
    let mut prep = unionfind::prepare(&f, &rank, values.len());
    lap(&mut seconds, "sorted and prepared");
    // Union-find parents: every voxel its own root; for H2 the frame voxels are the
    // outside, node `padded`.
    let mut parent0: Vec<u32> = (0..padded as u32).into_par_iter().collect();
    let outside = padded as u32;
    let mut parent2: Vec<u32> = (0..=padded)
        .into_par_iter()
        .map(|p| match rank.get(p) {
            Some(&r) if r != SENTINEL => p as u32,
            _ => outside,
        })
        .collect();
    let ((h0, split), h2) = rayon::join(
        || unionfind::h0(&f, &order, &rank, &prep, &mut parent0),
        || unionfind::h2(&f, &order, &rank, &prep, &mut parent2),
    );
    lap(&mut seconds, "h0/h2");
    drop((parent0, parent2));
    unionfind::complete(&mut prep, &split);
    drop(split);
    // The columns: the positive edges in no apparent pair, by rank, then code: in key order.
    let keep = cells.is_some();
    let pb = f.position_bits();
    let parts: Vec<ChunkColumns> = prep
        .par_chunks(1 << 14)
        .enumerate()
        .map(|(chunk, words)| {
            let mut columns = Vec::new();
            let mut apparent = Vec::new();
            let mut positive = 0;
            for (i, &word) in words.iter().enumerate() {
                let k = chunk * (1 << 14) + i;
                let mut m = unionfind::positive_mask(word);
                positive += m.count_ones() as usize;
                let earlier = unionfind::earlier(word);
                let x = order[k] as usize;
                while m != 0 {
                    let e = EDGES[m.trailing_zeros() as usize];
                    m &= m - 1;
                    let key = cells::key_of(pb, k as u32, e.d, e.t, x + f.offs[e.d as usize]);
                    match local::apparent_face(earlier, e.d, e.t) {
                        Some((fd, fs)) if keep => {
                            let face = cells::key_of(pb, k as u32, fd, fs, x + f.offs[fd as usize]);
                            apparent.push((key, face));
                        }
                        Some(_) => {}
                        None => columns.push(key),
                    }
                }
            }
            (columns, apparent, positive)
        })
        .collect();
    let positive: usize = parts.iter().map(|p| p.2).sum();
    let mut columns = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
    let mut apparent_cells = Vec::new();
    for (c, a, _) in parts {
        columns.extend_from_slice(&c);
        apparent_cells.extend_from_slice(&a);
    }
    let vox: Vec<Vox> = rank
        .par_iter()
        .map(|&r| match r {
            SENTINEL => Vox::new(r, 0),
            r => Vox::new(r, unionfind::earlier(prep[r as usize])),
        })
        .collect();
    drop((prep, rank));
    lap(&mut seconds, "h1 columns");
    let cubes = Cubes::new(f, &vox);
    let (h1, st) = match cells {
        Some(out) => {
            let mut keys = apparent_cells;
            let r = cohomology::reduce(&cubes, &columns, Some(&mut keys), block);
            out.extend(
                keys.iter()
                    .map(|&(e, f)| (cubes.canonical(e), cubes.canonical(f))),
            );
            out.sort_unstable();
            r
        }
        None => cohomology::reduce(&cubes, &columns, None, block),
    };
    lap(&mut seconds, "h1 reduction (pipelined phases)");
    drop((columns, vox));
    let s = |p: u32| sort::signed(dir, values[f.unframed(p as usize) as usize]);
    let mut zero = vec![0usize; 3];
    let mut intervals = Vec::with_capacity(h0.len() + h1.len() + h2.len() + 1);
    for (dim, pairs) in [(0u8, &h0), (1, &h1), (2, &h2)] {
        let before = intervals.len();
        intervals.par_extend(pairs.par_iter().filter_map(|&[b, d]| {
            let (vb, vd) = (s(b), s(d));
            (vb != vd).then(|| {
                Interval::finite(dim, vb, vd, f.unframed(b as usize), f.unframed(d as usize))
            })
        }));
        zero[dim as usize] = pairs.len() - (intervals.len() - before);
    }
    let first = order[0];
    intervals.push(Interval::essential(0, s(first), f.unframed(first as usize)));
    lap(&mut seconds, "diagram");
    let stats = RunStats {
        positive,
        apparent: positive - st.columns,
        columns: st.columns,
        parallel_additions: [st.parallel_additions, st.parallel_stored],
        serial_additions: [st.serial_additions, st.serial_stored],
        stored: st.stored,
        seconds,
    };
    Ok((Diagram::from_intervals(intervals, zero), stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random grid of `levels + 1` distinct values (ties when few).
    fn grid(seed: u64, n: usize, levels: u64) -> Vec<f64> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x % (levels + 1)) as f64 / levels as f64
            })
            .collect()
    }

    /// The pipelined reduction gives the same diagram and the same cell pairs for any block
    /// size: blocks of one column (every column its own block, so every parallel phase
    /// runs beside the previous block's serial phase), a few columns, and one block.
    #[test]
    fn block_size_changes_nothing() {
        for seed in 0..12u64 {
            let shape = [
                7 + seed as usize % 5,
                6 + seed as usize % 4,
                5 + seed as usize % 3,
            ];
            let levels = [2, 5, 40, 1 << 30][seed as usize % 4];
            let values = grid(seed, shape.iter().product(), levels);
            for dir in [Direction::Sublevel, Direction::Superlevel] {
                let mut want_cells = Vec::new();
                let (want, _) =
                    run(shape, &values, dir, Some(&mut want_cells), usize::MAX).expect("grid");
                for block in [1, 2, 3, 17, 256] {
                    let mut cells = Vec::new();
                    let (d, _) = run(shape, &values, dir, Some(&mut cells), block).expect("grid");
                    assert_eq!(d, want, "seed {seed}, block {block}");
                    assert_eq!(cells, want_cells, "seed {seed}, block {block}");
                    let (d, _) = run(shape, &values, dir, None, block).expect("grid");
                    assert_eq!(d, want, "seed {seed}, block {block}, no cells");
                }
            }
        }
    }
}
