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

use cells::{Cubes, Frame, Rec, SENTINEL};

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
    if let Some(index) = values.par_iter().position_first(|v| v.is_nan()) {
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
    Ok(run(shape, values, dir, None)?.0)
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
    run(shape, values, dir, None)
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
    run(shape, values, dir, Some(&mut cells))?;
    Ok(cells)
}

fn run(
    shape: [usize; 3],
    values: &[f64],
    dir: Direction,
    cells: Option<&mut Vec<(u64, u64)>>,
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
    let rec: Vec<Rec> = rank.par_iter().map(|&r| Rec::new(r)).collect();
    drop(rank);
    let cubes = Cubes::new(f, &rec);
    let masks = |r: u32| unionfind::positive_mask(prep[r as usize]);
    let (h1, st) = match cells {
        Some(out) => {
            let mut keys = Vec::new();
            let r = cohomology::h1(&cubes, masks, Some(&mut keys));
            out.extend(
                keys.iter()
                    .map(|&(e, f)| (cubes.canonical(e), cubes.canonical(f))),
            );
            out.sort_unstable();
            r
        }
        None => cohomology::h1(&cubes, masks, None),
    };
    lap(&mut seconds, "h1 serial phases, sort");
    drop((prep, rec));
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
    let start = seconds
        .iter()
        .rev()
        .find(|s| s.0 == "h0/h2")
        .map_or(0.0, |s| s.1);
    seconds.insert(
        seconds.len() - 1,
        ("h1 apparent pass", start + st.seconds[0]),
    );
    seconds.insert(
        seconds.len() - 1,
        (
            "h1 parallel phases (sum)",
            start + st.seconds[0] + st.seconds[1],
        ),
    );
    lap(&mut seconds, "diagram");
    let stats = RunStats {
        positive: st.positive,
        apparent: st.apparent,
        columns: st.columns,
        parallel_additions: [st.parallel_additions, st.parallel_stored],
        serial_additions: [st.serial_additions, st.serial_stored],
        stored: st.stored,
        seconds,
    };
    Ok((Diagram::from_intervals(intervals, zero), stats))
}
