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
//! columns. The two phases are pipelined: the serial phase of a block runs beside the
//! parallel phase of the next, which sees the columns of the blocks before it; a pivot
//! owned by a column being stored meanwhile ends that column's parallel part early, and
//! its block's serial phase goes on from there (again a step of the serial reduction). The
//! pairing of a filtration is unique, so the result is that of the serial reduction
//! whatever the thread count and the block size.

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
}

/// What a parallel task leaves of its columns: their entries, `(index in the block, start,
/// length)` of each, and the (all, stored) columns added.
type Task = (Vec<u64>, Vec<(u32, u32, u32)>, (usize, usize));

/// Columns per block of the reduction.
pub(crate) const BLOCK: usize = 1 << 13;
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

/// The stored reduced columns, by slot: `starts[slot]..starts[slot + 1]` in `entries`.
#[derive(Default)]
struct Store {
    entries: Vec<u64>,
    /// One more than the columns stored (the first is 0).
    starts: Vec<usize>,
}

impl Store {
    fn new() -> Store {
        Store {
            entries: Vec::new(),
            starts: vec![0],
        }
    }

    fn len(&self) -> u32 {
        (self.starts.len() - 1) as u32
    }

    fn get(&self, slot: u32) -> &[u64] {
        &self.entries[self.starts[slot as usize]..self.starts[slot as usize + 1]]
    }

    fn push(&mut self, col: &[u64]) {
        self.entries.extend_from_slice(col);
        self.starts.push(self.entries.len());
    }

    /// Appends `other`'s columns after this store's (their slots follow on).
    fn append(&mut self, other: &Store) {
        let base = self.entries.len();
        self.entries.extend_from_slice(&other.entries);
        self.starts
            .extend(other.starts[1..].iter().map(|&s| base + s));
    }
}

/// The stored columns a reduction may add: those of `done` (slots below `done.len()`) and,
/// in a block's serial phase, the block's own (`own`, slots from `done.len()` on). A slot
/// beyond both is a column being stored by another phase right now: the reduction stops
/// there and the serial phase of its block goes on from that pivot.
struct Stored<'a> {
    done: &'a Store,
    own: Option<&'a Store>,
}

impl Stored<'_> {
    #[inline]
    fn get(&self, slot: u32) -> Option<&[u64]> {
        let frozen = self.done.len();
        if slot < frozen {
            Some(self.done.get(slot))
        } else {
            let own = self.own?;
            (slot - frozen < own.len()).then(|| own.get(slot - frozen))
        }
    }
}

impl Cubes<'_> {
    /// The coboundary of edge `(p, t)`: its cofaces' keys, increasing (at most four).
    #[inline]
    fn coboundary_of(&self, p: usize, t: u32) -> ([u64; 4], usize) {
        let mut c = self.cofaces(p, t);
        // A sorting network of five compare-exchanges, without branches.
        for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
            let (x, y) = (c[i], c[j]);
            c[i] = x.min(y);
            c[j] = x.max(y);
        }
        let n = c.iter().take_while(|&&k| k != NONE).count();
        (c, n)
    }

    /// Reduces `col` while its pivot (first entry) is the pivot of a stored column it may
    /// add ([`Stored`]) or of an apparent pair. Returns the numbers of columns added, and of
    /// those stored ones.
    #[inline]
    fn reduce(
        &self,
        col: &mut Vec<u64>,
        stored: &Stored,
        scratch: &mut Vec<u64>,
    ) -> (usize, usize) {
        let (mut added, mut from_store) = (0, 0);
        while let Some(&p) = col.first() {
            let (q, s) = self.cell(p);
            let owner = self.owner(q, s).load(Relaxed);
            if owner != FREE {
                // A face owned by a column is in no apparent pair (pivots are unique).
                let Some(other) = stored.get(owner) else {
                    break;
                };
                add(col, other, scratch);
                from_store += 1;
            } else if let Some((e, t)) = self.apparent_edge(p) {
                let (c, n) = self.coboundary_of(e, t);
                add(col, &c[..n], scratch);
            } else {
                break;
            }
            added += 1;
        }
        (added, from_store)
    }
}

/// A block's columns after its parallel phase: their entries and, per column of the block
/// (in reduction order), `(task, start, length)` in the tasks' arenas.
struct Prepared {
    block: Vec<u64>,
    tasks: Vec<Task>,
    at: Vec<(u32, u32, u32)>,
}

/// The parallel phase of a block (`block`: its columns in reduction order): each column
/// reduced on its own against `done` and the apparent pairs.
fn parallel_phase(c: &Cubes, block: Vec<u64>, done: &Store) -> Prepared {
    let stored = Stored { done, own: None };
    // Columns in the order of their positions, so that consecutive ones touch nearby
    // memory; the reduction of each is independent of the others here.
    let mut by_place: Vec<u32> = (0..block.len() as u32).collect();
    by_place.sort_unstable_by_key(|&i| c.position(block[i as usize]));
    let tasks: Vec<Task> = by_place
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
                let (a, s) = c.reduce(&mut col, &stored, &mut scratch);
                added = (added.0 + a, added.1 + s);
                spans.push((i, arena.len() as u32, col.len() as u32));
                arena.extend_from_slice(&col);
            }
            (arena, spans, added)
        })
        .collect();
    let mut at = vec![(0u32, 0u32, 0u32); block.len()];
    for (t, (_, spans, _)) in tasks.iter().enumerate() {
        for &(i, start, len) in spans {
            at[i as usize] = (t as u32, start, len);
        }
    }
    Prepared { block, tasks, at }
}

/// What a block's serial phase leaves: its stored columns (slots after `done`'s), its pairs
/// and reduced cells, and its counters.
struct Finished {
    own: Store,
    pairs: Vec<[u32; 2]>,
    cells: Vec<(u64, u64)>,
    additions: (usize, usize),
}

/// The serial phase of a prepared block: its columns in order, each reduced on against
/// `done`, the block's own columns already stored, and the apparent pairs, then stored.
fn serial_phase(c: &Cubes, prep: &Prepared, done: &Store, keep_cells: bool) -> Finished {
    let mut out = Finished {
        own: Store::new(),
        pairs: Vec::new(),
        cells: Vec::new(),
        additions: (0, 0),
    };
    let mut col = Vec::new();
    let mut scratch = Vec::new();
    for (&e, &(t, start, len)) in prep.block.iter().zip(&prep.at) {
        let (start, len) = (start as usize, len as usize);
        col.clear();
        col.extend_from_slice(&prep.tasks[t as usize].0[start..start + len]);
        let stored = Stored {
            done,
            own: Some(&out.own),
        };
        let (a, s) = c.reduce(&mut col, &stored, &mut scratch);
        out.additions = (out.additions.0 + a, out.additions.1 + s);
        let Some(&p) = col.first() else {
            // A cocycle that never dies: impossible, a box is contractible.
            debug_assert!(false, "essential H1 class in a box");
            continue;
        };
        let (q, s) = c.cell(p);
        let slot = done.len() + out.own.len();
        debug_assert!(slot <= MAX_SLOT, "fewer columns than faces");
        out.own.push(&col);
        // Published after the column: a parallel phase that sees the slot and cannot read
        // it yet stops there (see `Stored`).
        c.owner(q, s).store(slot, Relaxed);
        if keep_cells {
            out.cells.push((e, p));
        }
        let (x, y) = (c.entering(e), c.entering(p));
        if x != y {
            out.pairs.push([x, y]);
        }
    }
    out
}

/// Reduces the columns of the positive edges `columns` (keys, increasing: the reverse of
/// the reduction order) and returns the pairs `[birth voxel, death voxel]` (framed) whose
/// voxels differ. With `cells`, also every reduced pair `(edge key, face key)`. Blocks of
/// `block` columns ([`BLOCK`]; the result does not depend on it).
///
/// Pipelined: the serial phase of a block runs beside the parallel phase of the next,
/// which sees the stored columns of the blocks before (a column it meets that is being
/// stored meanwhile stops its reduction early; that block's serial phase goes on).
pub(crate) fn reduce(
    c: &Cubes,
    columns: &[u64],
    mut cells: Option<&mut Vec<(u64, u64)>>,
    block: usize,
) -> (Vec<[u32; 2]>, Stats) {
    let mut stats = Stats {
        columns: columns.len(),
        ..Stats::default()
    };
    let mut pairs = Vec::new();
    let mut store = Store::new();
    // Blocks from the youngest columns down; within a block, youngest first.
    let blocks: Vec<Vec<u64>> = columns
        .rchunks(block.max(1))
        .map(|b| b.iter().rev().copied().collect())
        .collect();
    let count = |stats: &mut Stats, prep: &Prepared| {
        for (_, _, added) in &prep.tasks {
            stats.parallel_additions += added.0;
            stats.parallel_stored += added.1;
        }
    };
    let mut blocks = blocks.into_iter();
    let mut next = blocks.next().map(|b| parallel_phase(c, b, &store));
    while let Some(prep) = next.take() {
        count(&mut stats, &prep);
        let following = blocks.next();
        let keep = cells.is_some();
        let (done, prepared) = rayon::join(
            || serial_phase(c, &prep, &store, keep),
            || following.map(|b| parallel_phase(c, b, &store)),
        );
        stats.serial_additions += done.additions.0;
        stats.serial_stored += done.additions.1;
        store.append(&done.own);
        pairs.extend_from_slice(&done.pairs);
        if let Some(cells) = cells.as_deref_mut() {
            cells.extend_from_slice(&done.cells);
        }
        next = prepared;
    }
    stats.stored = store.entries.len();
    (pairs, stats)
}
