//! H1 by persistent cohomology with clearing and apparent pairs on the implicit cubical
//! complex ([`Cubes`]).
//!
//! The columns are the coboundaries of the positive edges that are in no apparent pair,
//! reduced in reverse filtration order (youngest first): while the pivot (the oldest face
//! of the column) is the pivot of a column already reduced, add that column. The reduced
//! columns of apparent pairs are their coboundaries (nothing younger reaches their pivot),
//! so they are recomputed when needed and never stored; the others are stored, found by
//! their pivot through the face's owner word.
//!
//! The reduction runs block by block (blocks of [`BLOCK`] columns in reduction order):
//! first every column of the block in parallel against the apparent pairs and the stored
//! columns of earlier blocks (all younger, so each addition is a step the serial reduction
//! would also take, in the same order of pivots), then the block serially against its own
//! columns. The pairing of a filtration is unique, so the result is that of the serial
//! reduction whatever the thread count.

use std::sync::atomic::Ordering::Relaxed;

use rayon::prelude::*;

use super::cells::{Cubes, FREE, MAX_SLOT, NONE};

/// Counters of the reduction, for benchmarks.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Stats {
    pub columns: usize,
    pub parallel_additions: usize,
    pub parallel_stored: usize,
    pub serial_additions: usize,
    pub serial_stored: usize,
    pub stored: usize,
    /// Seconds in the parallel and the serial phases.
    pub seconds: [f64; 2],
}

/// What a parallel task leaves of its columns: their entries, `(index in the block, start,
/// length)` of each, and the (all, stored) columns added.
type Task = (Vec<u64>, Vec<(u32, u32, u32)>, (usize, usize));

/// Columns per block of the reduction.
const BLOCK: usize = 1 << 13;
/// Columns per parallel task within a block.
const TASK: usize = 1 << 8;

/// Symmetric difference of the sorted `col` with the sorted `other`, into `col`.
#[inline]
fn add(col: &mut Vec<u64>, other: &[u64], scratch: &mut Vec<u64>) {
    scratch.clear();
    scratch.reserve(col.len() + other.len());
    let (mut i, mut j) = (0, 0);
    while i < col.len() && j < other.len() {
        let (x, y) = (col[i], other[j]);
        if x < y {
            scratch.push(x);
            i += 1;
        } else if y < x {
            scratch.push(y);
            j += 1;
        } else {
            i += 1;
            j += 1;
        }
    }
    scratch.extend_from_slice(&col[i..]);
    scratch.extend_from_slice(&other[j..]);
    std::mem::swap(col, scratch);
}

/// The stored reduced columns, by slot.
struct Store {
    entries: Vec<u64>,
    starts: Vec<usize>,
}

impl Store {
    fn get(&self, slot: u32) -> &[u64] {
        &self.entries[self.starts[slot as usize]..self.starts[slot as usize + 1]]
    }
}

impl Cubes<'_> {
    /// The coboundary of edge `(p, t)`: its cofaces' keys, increasing (at most four).
    #[inline]
    fn coboundary_of(&self, p: usize, t: u32) -> ([u64; 4], usize) {
        let mut c = self.cofaces(p, t);
        c.sort_unstable();
        let n = c.iter().take_while(|&&k| k != NONE).count();
        (c, n)
    }

    /// Reduces `col` while its pivot (first entry) is the pivot of a stored column or of an
    /// apparent pair. Returns the numbers of columns added, and of those stored ones.
    #[inline]
    fn reduce(&self, col: &mut Vec<u64>, store: &Store, scratch: &mut Vec<u64>) -> (usize, usize) {
        let (mut added, mut stored) = (0, 0);
        while let Some(&p) = col.first() {
            let (q, s) = self.cell(p);
            let owner = self.owner(q, s).load(Relaxed);
            if owner != FREE {
                add(col, store.get(owner), scratch);
                stored += 1;
            } else if let Some((e, t)) = self.apparent_edge(p) {
                let (c, n) = self.coboundary_of(e, t);
                add(col, &c[..n], scratch);
            } else {
                break;
            }
            added += 1;
        }
        (added, stored)
    }
}

/// Reduces the columns of the positive edges `columns` (keys, increasing: the reverse of
/// the reduction order) and returns the pairs `[birth voxel, death voxel]` (framed) whose
/// voxels differ. With `cells`, also every reduced pair `(edge key, face key)`.
pub(crate) fn reduce(
    c: &Cubes,
    columns: &[u64],
    mut cells: Option<&mut Vec<(u64, u64)>>,
) -> (Vec<[u32; 2]>, Stats) {
    let mut stats = Stats {
        columns: columns.len(),
        ..Stats::default()
    };
    let mut pairs = Vec::new();
    let mut store = Store {
        entries: Vec::new(),
        starts: vec![0],
    };
    let mut col = Vec::new();
    let mut scratch = Vec::new();
    // Blocks from the youngest columns down; within a block, youngest first.
    let mut end = columns.len();
    while end > 0 {
        let start = end.saturating_sub(BLOCK);
        let block: Vec<u64> = columns[start..end].iter().rev().copied().collect();
        end = start;
        let clock = std::time::Instant::now();
        // Columns in the order of their positions, so that consecutive ones touch nearby
        // memory; the reduction of each is independent of the others here.
        let mut by_place: Vec<u32> = (0..block.len() as u32).collect();
        by_place.sort_unstable_by_key(|&i| c.position(block[i as usize]));
        let pre: Vec<Task> = by_place
            .par_chunks(TASK)
            .map(|task| {
                let mut arena = Vec::new();
                let mut spans = Vec::with_capacity(task.len());
                let mut col = Vec::new();
                let mut scratch = Vec::new();
                let mut added = (0, 0);
                for &i in task {
                    let (p, t) = c.cell(block[i as usize]);
                    let (cob, n) = c.coboundary_of(p, t);
                    col.clear();
                    col.extend_from_slice(&cob[..n]);
                    let (a, s) = c.reduce(&mut col, &store, &mut scratch);
                    added = (added.0 + a, added.1 + s);
                    spans.push((i, arena.len() as u32, col.len() as u32));
                    arena.extend_from_slice(&col);
                }
                (arena, spans, added)
            })
            .collect();
        let mut at = vec![(0u32, 0u32, 0u32); block.len()];
        for (t, (_, spans, added)) in pre.iter().enumerate() {
            stats.parallel_additions += added.0;
            stats.parallel_stored += added.1;
            for &(i, start, len) in spans {
                at[i as usize] = (t as u32, start, len);
            }
        }
        stats.seconds[0] += clock.elapsed().as_secs_f64();
        let clock = std::time::Instant::now();
        for (&e, &(t, start, len)) in block.iter().zip(&at) {
            let (start, len) = (start as usize, len as usize);
            col.clear();
            col.extend_from_slice(&pre[t as usize].0[start..start + len]);
            let (a, s) = c.reduce(&mut col, &store, &mut scratch);
            stats.serial_additions += a;
            stats.serial_stored += s;
            let Some(&p) = col.first() else {
                // A cocycle that never dies: impossible, a box is contractible.
                debug_assert!(false, "essential H1 class in a box");
                continue;
            };
            let (q, s) = c.cell(p);
            let slot = (store.starts.len() - 1) as u32;
            debug_assert!(slot <= MAX_SLOT, "fewer columns than faces");
            c.owner(q, s).store(slot, Relaxed);
            store.entries.extend_from_slice(&col);
            store.starts.push(store.entries.len());
            if let Some(cells) = cells.as_deref_mut() {
                cells.push((e, p));
            }
            let (x, y) = (c.entering(e), c.entering(p));
            if x != y {
                pairs.push([x, y]);
            }
        }
        stats.seconds[1] += clock.elapsed().as_secs_f64();
    }
    stats.stored = store.entries.len();
    (pairs, stats)
}
