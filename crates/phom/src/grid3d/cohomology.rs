//! H1 by persistent cohomology with clearing and apparent pairs on the implicit cubical
//! complex ([`Cubes`]).

use std::sync::atomic::Ordering::Relaxed;

use rayon::prelude::*;

use super::cells::{APPARENT, Cubes, FREE, MAX_SLOT, NONE};
use super::local::EDGES;

/// Counters of the reduction, for benchmarks.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Stats {
    pub positive: usize,
    pub apparent: usize,
    pub columns: usize,
    pub parallel_additions: usize,
    pub parallel_stored: usize,
    pub serial_additions: usize,
    pub serial_stored: usize,
    pub stored: usize,
    /// Seconds in the apparent pass, the parallel and the serial phases of the reduction.
    pub seconds: [f64; 3],
}

/// What a parallel task leaves of its columns: their entries, `(index in the block,
/// start, length)` of each, and the (all, stored) columns added.
type Task = (Vec<u64>, Vec<(u32, u32, u32)>, (usize, usize));

/// Columns per block of the reduction: reduced in parallel against the blocks before,
/// then serially among themselves.
const BLOCK: usize = 1 << 15;
/// Columns per parallel task within a block.
const TASK: usize = 1 << 9;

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

    /// Reduces `col` while its pivot (first entry) is owned by an apparent pair or by a
    /// stored column. Returns the numbers of columns added, and of those stored ones.
    #[inline]
    fn reduce(&self, col: &mut Vec<u64>, store: &Store, scratch: &mut Vec<u64>) -> (usize, usize) {
        let mut added = 0;
        let mut stored = 0usize;
        while let Some(&p) = col.first() {
            let (q, s) = self.cell(p);
            let owner = self.owner(q, s).load(Relaxed);
            if owner == FREE {
                break;
            }
            if owner <= MAX_SLOT {
                stored += 1;
                add(col, store.get(owner), scratch);
            } else {
                let (e, t) = self.edges_of(q, s)[(APPARENT - owner) as usize];
                let (c, n) = self.coboundary_of(e, t);
                add(col, &c[..n], scratch);
            }
            added += 1;
        }
        (added, stored)
    }
}

/// H1 pairs `[birth voxel, death voxel]` (framed) whose voxels differ, from the positive
/// entering edges of the voxel of each rank (`masks(rank)`, bits of [`EDGES`]).
///
/// With `cells`, also every cell-level pair `(edge key, face key)`, rank-zero ones included
/// (for tests).
pub(crate) fn h1(
    c: &Cubes,
    masks: impl Fn(u32) -> u16 + Sync,
    mut cells: Option<&mut Vec<(u64, u64)>>,
) -> (Vec<[u32; 2]>, Stats) {
    let keep = cells.is_some();
    let clock = std::time::Instant::now();
    let f = c.f;
    // 1. Apparent pairs (their faces marked with their edge), and the other positive
    //    edges, row by row in index order.
    type Row = (Vec<[u32; 2]>, Vec<u64>, usize, Vec<(u64, u64)>);
    let rows: Vec<Row> = (0..f.nz * f.ny)
        .into_par_iter()
        .map(|row| {
            let (j, k) = (row % f.ny, row / f.ny);
            let base = (k + 1) * f.plane + (j + 1) * f.w + 1;
            let mut pairs = Vec::new();
            let mut rest = Vec::new();
            let mut positive = 0;
            let mut all = Vec::new();
            for x in base..base + f.nx {
                let r = c.rank(x);
                let mut m = masks(r);
                if m == 0 {
                    continue;
                }
                positive += m.count_ones() as usize;
                while m != 0 {
                    let e = EDGES[m.trailing_zeros() as usize];
                    m &= m - 1;
                    let p = x + f.offs[e.d as usize];
                    let key = c.make_key(r, e.d, e.t, p);
                    debug_assert_eq!(key, c.key(p, e.t));
                    match c.apparent_face(p, e.t, key) {
                        Some((face, k)) => {
                            let (q, s) = c.cell(face);
                            c.owner(q, s).store(APPARENT - k as u32, Relaxed);
                            if keep {
                                all.push((key, face));
                            }
                            let y = c.entering(face);
                            if y != x as u32 {
                                pairs.push([x as u32, y]);
                            }
                        }
                        None => rest.push(key),
                    }
                }
            }
            (pairs, rest, positive, all)
        })
        .collect();
    let mut stats = Stats {
        positive: rows.iter().map(|r| r.2).sum(),
        ..Stats::default()
    };
    let mut pairs: Vec<[u32; 2]> = Vec::with_capacity(rows.iter().map(|r| r.0.len()).sum());
    let mut rest: Vec<u64> = Vec::with_capacity(rows.iter().map(|r| r.1.len()).sum());
    for (p, r, _, all) in rows {
        pairs.extend_from_slice(&p);
        rest.extend_from_slice(&r);
        if let Some(cells) = cells.as_deref_mut() {
            cells.extend_from_slice(&all);
        }
    }
    stats.apparent = stats.positive - rest.len();
    stats.columns = rest.len();
    stats.seconds[0] = clock.elapsed().as_secs_f64();
    // 2. The other columns in reverse filtration order (the order of the reduction).
    rest.par_sort_unstable_by(|a, b| b.cmp(a));
    // 3. Block by block: each column of a block reduced in parallel against the apparent
    //    pairs and the columns of the blocks before it (all younger, so each addition is
    //    a step of the serial reduction), then serially against the block's own.
    let mut store = Store {
        entries: Vec::new(),
        starts: vec![0],
    };
    let mut col = Vec::new();
    let mut scratch = Vec::new();
    for block in rest.chunks(BLOCK) {
        let tt = std::time::Instant::now();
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
        for p in &pre {
            stats.parallel_additions += p.2.0;
            stats.parallel_stored += p.2.1;
        }
        // Where each column of the block was left: (task, start, length).
        let mut at = vec![(0u32, 0u32, 0u32); block.len()];
        for (t, (_, spans, _)) in pre.iter().enumerate() {
            for &(i, start, len) in spans {
                at[i as usize] = (t as u32, start, len);
            }
        }
        stats.seconds[1] += tt.elapsed().as_secs_f64();
        let tt = std::time::Instant::now();
        {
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
        }
        stats.seconds[2] += tt.elapsed().as_secs_f64();
    }
    stats.stored = store.entries.len();
    (pairs, stats)
}
