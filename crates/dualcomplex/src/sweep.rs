//! The threshold sweep behind [`crate::VfDiagram::ranges`] and [`crate::VfDiagram3::ranges`]:
//! the births and deaths of a diagram in `D` dimensions, merged from the highest value down.
//!
//! # Conventions
//! A diagram is stored negated (see [`crate::VfDiagram::inner`]): a feature of fraction
//! `birth` is born at the inner value `−birth`. Lowering the threshold `t` from 1 meets a
//! birth when `t` reaches it (`birth >= t`) and a death when `t` reaches it (`t <= death`: the
//! feature is gone). A range is `above < t <= at_most` with constant Betti numbers; `at_most`
//! is the first threshold (1) or an event value, `above` the next lower event value or 0.
//! Ranges are maximal: events that cancel at one value (a birth and a death of the same
//! dimension) do not split one.
//!
//! # Parallel sweeps
//! [`Events::widest`] cuts the values into chunks at event values and sweeps them in
//! parallel. A chunk starting at `top` begins with every event above `top` applied (their
//! counts are binary searches in the sorted lists), which is the state a single sweep from 1
//! has there, so each chunk yields exactly the single sweep's ranges in its part, except that
//! the first and last may continue into the neighbouring chunks; they are joined afterwards.

use std::cmp::Ordering;

use phom::{Diagram, Interval};
use rayon::prelude::*;

use crate::diagram::THRESHOLDS;

/// One range of constant Betti numbers: `above < t <= at_most`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Span<const D: usize> {
    pub at_most: f64,
    pub above: f64,
    pub betti: [usize; D],
}

impl<const D: usize> Span<D> {
    /// Wider first; among equally wide ones the higher (a total order: `at_most` differs
    /// between the ranges of one diagram).
    pub fn wider(&self, other: &Span<D>) -> Ordering {
        let width = |s: &Span<D>| s.at_most - s.above;
        width(other)
            .total_cmp(&width(self))
            .then(other.at_most.total_cmp(&self.at_most))
    }
}

/// The event lists of a diagram, each sorted from the highest fraction down: births of
/// dimensions `0..D` (lists `0..D`, read in place: the diagram is sorted by dimension, then
/// birth), then deaths (lists `D..2D`, sorted here).
pub(crate) struct Events<'a, const D: usize> {
    births: [&'a [Interval]; D],
    /// Inner (negated) values, ascending.
    deaths: [Vec<f64>; D],
}

impl<'a, const D: usize> Events<'a, D> {
    pub fn new(inner: &'a Diagram) -> Events<'a, D> {
        Events {
            births: std::array::from_fn(|dim| inner.dim_slice(dim as u8)),
            deaths: std::array::from_fn(|dim| inner.deaths_ascending(dim as u8)),
        }
    }

    fn len(&self, list: usize) -> usize {
        if list < D {
            self.births[list].len()
        } else {
            self.deaths[list - D].len()
        }
    }

    /// Event `at` of list `list` in fraction units; −∞ past the end.
    #[inline]
    fn value(&self, list: usize, at: usize) -> f64 {
        let inner = if list < D {
            self.births[list].get(at).map(Interval::birth)
        } else {
            self.deaths[list - D].get(at).copied()
        };
        inner.map_or(f64::NEG_INFINITY, |v| -v + 0.0)
    }

    /// How many events of `list` are above `t` (the lists are sorted, highest first).
    fn count_above(&self, list: usize, t: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len(list));
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.value(list, mid) > t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Calls `visit` with each range from the highest down, in one sweep.
    pub fn for_each(&self, mut visit: impl FnMut(Span<D>)) {
        let (lo, hi) = THRESHOLDS;
        self.sweep(hi, lo, &mut visit);
    }

    /// Sweeps the thresholds from `top` down to `floor` (an event value below `top`, or the
    /// lowest threshold), calling `visit` with each range, the first starting at `top` and
    /// the last ending at `floor` (each may continue past its end in a longer sweep).
    fn sweep(&self, mut top: f64, floor: f64, visit: &mut impl FnMut(Span<D>)) {
        let lo = THRESHOLDS.0;
        // The state of a sweep from the first threshold when it reaches `top`: every event
        // above it applied.
        let mut heads: [[usize; 2]; D] =
            std::array::from_fn(|dim| [dim, D + dim].map(|list| self.count_above(list, top)));
        let mut next: [[f64; 2]; D] =
            std::array::from_fn(|dim| [0, 1].map(|s| self.value(s * D + dim, heads[dim][s])));
        let mut betti: [isize; D] =
            std::array::from_fn(|dim| heads[dim][0] as isize - heads[dim][1] as isize);
        let mut open: Option<Span<D>> = None;
        loop {
            // Apply every event at or above `top`. A round takes at most one event from each
            // list without branching on which (on a noisy grid the lists interleave at
            // random); rounds repeat only for ties within a list.
            loop {
                for dim in 0..D {
                    for side in 0..2 {
                        let taken = next[dim][side] >= top;
                        betti[dim] += if side == 0 { 1 } else { -1 } * taken as isize;
                        heads[dim][side] += taken as usize;
                        next[dim][side] = self.value(side * D + dim, heads[dim][side]);
                    }
                }
                if next.iter().flatten().all(|&v| v < top) {
                    break;
                }
            }
            let below = next
                .iter()
                .flatten()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max)
                .max(lo);
            let b = betti.map(|x| x.max(0) as usize);
            match &mut open {
                Some(r) if r.betti == b => r.above = below,
                _ => {
                    if let Some(done) = open.take() {
                        visit(done);
                    }
                    open = Some(Span {
                        at_most: top,
                        above: below,
                        betti: b,
                    });
                }
            }
            if below <= floor {
                break;
            }
            top = below;
        }
        if let Some(done) = open {
            visit(done);
        }
    }

    /// The `k` widest ranges, widest first ([`Span::wider`]), and the number of ranges, by
    /// parallel sweeps over chunks of the values; the same as sorting every range and
    /// keeping `k`.
    pub fn widest(&self, k: usize) -> (Vec<Span<D>>, usize) {
        self.widest_in_chunks(k, 8 * rayon::current_num_threads())
    }

    /// [`Events::widest`] with about `chunks` chunks (for tests: the result does not depend
    /// on it).
    fn widest_in_chunks(&self, k: usize, chunks: usize) -> (Vec<Span<D>>, usize) {
        let (lo, hi) = THRESHOLDS;
        // Chunk bounds: event values strictly inside the thresholds, strictly decreasing,
        // taken at even steps through the longest list.
        let longest = (0..2 * D).max_by_key(|&l| self.len(l)).unwrap_or(0);
        let n = self.len(longest);
        let mut bounds = vec![hi];
        for c in 1..chunks {
            let v = self.value(longest, c * n / chunks);
            if v > lo && v < *bounds.last().unwrap_or(&hi) {
                bounds.push(v);
            }
        }
        bounds.push(lo);
        struct Chunk<const D: usize> {
            first: Option<Span<D>>,
            last: Option<Span<D>>,
            best: Vec<Span<D>>,
            count: usize,
        }
        let outs: Vec<Chunk<D>> = bounds
            .par_windows(2)
            .map(|w| {
                let mut out = Chunk {
                    first: None,
                    last: None,
                    best: Vec::new(),
                    count: 0,
                };
                self.sweep(w[0], w[1], &mut |s| {
                    out.count += 1;
                    if out.first.is_none() {
                        out.first = Some(s);
                    } else if let Some(inner) = out.last.replace(s) {
                        // No longer the last: complete, and inside the chunk.
                        keep_widest(&mut out.best, inner, k);
                    }
                });
                out
            })
            .collect();
        // Join the ranges that continue across chunk bounds.
        let mut best = Vec::new();
        let mut count = 0;
        let mut open: Option<Span<D>> = None;
        for chunk in outs {
            count += chunk.count;
            best.extend(chunk.best);
            for s in [chunk.first, chunk.last].into_iter().flatten() {
                match &mut open {
                    Some(r) if r.betti == s.betti && r.above == s.at_most => {
                        r.above = s.above;
                        count -= 1;
                    }
                    _ => {
                        if let Some(done) = open.replace(s) {
                            best.push(done);
                        }
                    }
                }
            }
        }
        best.extend(open);
        best.sort_by(Span::wider);
        best.truncate(k);
        (best, count)
    }
}

/// The `k` widest ranges of a diagram, widest first ([`Span::wider`]): by buckets when they
/// decide it, else by sorting the deaths and sweeping ([`Events::widest`]). The same either
/// way.
pub(crate) fn widest<const D: usize>(inner: &Diagram, k: usize) -> Vec<Span<D>> {
    widest_by_buckets(inner, k).unwrap_or_else(|| Events::<D>::new(inner).widest(k).0)
}

/// What one bucket of [`widest_by_buckets`] knows of the events whose fraction falls in it:
/// their net change of the Betti numbers, and the lowest and highest of their values with the
/// net change of the events at exactly that value.
#[derive(Clone, Copy)]
struct Bucket<const D: usize> {
    net: [i64; D],
    min: f64,
    at_min: [i64; D],
    max: f64,
    at_max: [i64; D],
}

impl<const D: usize> Bucket<D> {
    const EMPTY: Bucket<D> = Bucket {
        net: [0; D],
        min: f64::INFINITY,
        at_min: [0; D],
        max: f64::NEG_INFINITY,
        at_max: [0; D],
    };

    fn add(&mut self, v: f64, dim: usize, change: i64) {
        self.net[dim] += change;
        if v < self.min {
            self.min = v;
            self.at_min = [0; D];
        }
        if v == self.min {
            self.at_min[dim] += change;
        }
        if v > self.max {
            self.max = v;
            self.at_max = [0; D];
        }
        if v == self.max {
            self.at_max[dim] += change;
        }
    }

    fn merge(&mut self, o: &Bucket<D>) {
        for d in 0..D {
            self.net[d] += o.net[d];
        }
        let add = |a: &mut [i64; D], b: &[i64; D]| {
            for d in 0..D {
                a[d] += b[d];
            }
        };
        if o.min < self.min {
            (self.min, self.at_min) = (o.min, o.at_min);
        } else if o.min == self.min {
            add(&mut self.at_min, &o.at_min);
        }
        if o.max > self.max {
            (self.max, self.at_max) = (o.max, o.at_max);
        } else if o.max == self.max {
            add(&mut self.at_max, &o.at_max);
        }
    }

    fn is_empty(&self) -> bool {
        self.min > self.max
    }
}

/// Buckets per event at most, and in all at most, for [`widest_by_buckets`]: enough that the
/// ranges inside a bucket are narrow on a noisy 4096² grid, few enough to stay in a core's
/// cache.
const EVENTS_PER_BUCKET: usize = 8;
const MAX_BUCKETS: usize = 1 << 16;

/// The `k` widest ranges ([`Span::wider`]) without sorting the events, when that can be
/// decided; `None` when not (then [`Events::widest`] sorts).
///
/// The thresholds `(lo, hi]` are cut into equal buckets and one parallel pass over the
/// intervals gives each bucket its events' net change and its lowest and highest value. A
/// value bounds ranges when the events at it change the Betti numbers; if the lowest and
/// highest value of every bucket do, the gap between the lowest value of a bucket and the
/// highest of the next lower non-empty one is exactly a range (no event lies inside it),
/// and so are the gaps to `hi` and `lo` at the ends. Every other range lies inside one
/// bucket, no wider than its spread (highest − lowest value). So when the `k`-th widest gap
/// is wider than every bucket's spread, the `k` widest gaps are the `k` widest ranges. Ties
/// that cancel at a bucket's end (a feature born where another of the same dimension dies),
/// fewer than `k` gaps, or gaps too narrow to decide give `None`.
pub(crate) fn widest_by_buckets<const D: usize>(inner: &Diagram, k: usize) -> Option<Vec<Span<D>>> {
    let (lo, hi) = THRESHOLDS;
    let slices: [&[Interval]; D] = std::array::from_fn(|dim| inner.dim_slice(dim as u8));
    let events: usize = slices.iter().map(|s| 2 * s.len()).sum();
    let nb = (events / EVENTS_PER_BUCKET).clamp(1, MAX_BUCKETS);
    let scale = nb as f64 / (hi - lo);
    // Monotone in the value, which is all the argument above needs of it.
    let bucket = |v: f64| (((v - lo) * scale) as usize).min(nb - 1);
    // Per part of the intervals, the buckets and the events at or above `hi` (in force at
    // every threshold); events at or below `lo` are never seen.
    let parts = 2 * rayon::current_num_threads();
    let tally = |dim: usize, part: &[Interval]| {
        let mut buckets = vec![Bucket::<D>::EMPTY; nb];
        let mut initial = [0i64; D];
        let mut event = |inner_value: f64, change: i64| {
            let v = -inner_value + 0.0;
            if v >= hi {
                initial[dim] += change;
            } else if v > lo {
                buckets[bucket(v)].add(v, dim, change);
            }
        };
        for iv in part {
            event(iv.birth(), 1);
            if let Some(d) = iv.death() {
                event(d, -1);
            }
        }
        (buckets, initial)
    };
    let (buckets, initial) = (0..D)
        .flat_map(|dim| {
            let s = slices[dim];
            let len = s.len().div_ceil(parts).max(1);
            s.chunks(len).map(move |c| (dim, c))
        })
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(dim, part)| tally(dim, part))
        .reduce(
            || (vec![Bucket::<D>::EMPTY; nb], [0i64; D]),
            |(mut a, mut ia), (b, ib)| {
                for (x, y) in a.iter_mut().zip(&b) {
                    x.merge(y);
                }
                for d in 0..D {
                    ia[d] += ib[d];
                }
                (a, ia)
            },
        );
    let changes = |net: &[i64; D]| net.iter().any(|&c| c != 0);
    let mut betti = initial;
    let mut top = hi;
    let mut spread = 0.0f64;
    let mut best: Vec<Span<D>> = Vec::with_capacity(k + 1);
    let mut gaps = 0usize;
    let mut gap = |at_most: f64, above: f64, betti: &[i64; D]| {
        gaps += 1;
        let span = Span {
            at_most,
            above,
            betti: betti.map(|b| b.max(0) as usize),
        };
        keep_widest(&mut best, span, k);
    };
    for b in buckets.iter().rev().filter(|b| !b.is_empty()) {
        if !changes(&b.at_min) || !changes(&b.at_max) {
            return None;
        }
        gap(top, b.max, &betti);
        for d in 0..D {
            betti[d] += b.net[d];
        }
        spread = spread.max(b.max - b.min);
        top = b.min;
    }
    gap(top, lo, &betti);
    let decided = best.len() == k && best.last().is_some_and(|s| s.at_most - s.above > spread);
    (decided || (gaps < k && spread == 0.0) || k == 0).then_some(best)
}

/// Inserts `s` into `best` (sorted by [`Span::wider`]) if it is among the `k` widest.
fn keep_widest<const D: usize>(best: &mut Vec<Span<D>>, s: Span<D>, k: usize) {
    if best.len() < k || best.last().is_some_and(|last| s.wider(last).is_lt()) {
        let at = best.partition_point(|w| w.wider(&s).is_lt());
        best.insert(at, s);
        best.truncate(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagram with many ties, cancellations and ranges: a small grid of few levels.
    fn diagram(seed: u64, nx: usize, ny: usize, levels: u64) -> Diagram {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let values: Vec<f64> = (0..nx * ny)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((x >> 33) % (levels + 1)) as f64 / levels as f64
            })
            .collect();
        phom::grid2d::persistence_with(nx, ny, &values, phom::grid2d::Direction::Superlevel)
            .expect("a valid grid")
    }

    #[test]
    fn chunked_widest_equals_sorting_every_range() {
        for seed in 0..60 {
            let (nx, ny) = (3 + seed as usize % 11, 2 + seed as usize % 7);
            let levels = [1, 2, 3, 7, 50, 1 << 20][seed as usize % 6];
            let d = diagram(seed, nx, ny, levels);
            let events = Events::<2>::new(&d);
            let mut all = Vec::new();
            events.for_each(|s| all.push(s));
            // The ranges partition (0, 1], neighbours differ.
            assert_eq!(all.first().map(|s| s.at_most), Some(1.0));
            assert_eq!(all.last().map(|s| s.above), Some(0.0));
            for w in all.windows(2) {
                assert_eq!(w[0].above, w[1].at_most);
                assert_ne!(w[0].betti, w[1].betti);
            }
            let mut sorted = all.clone();
            sorted.sort_by(Span::wider);
            for k in [1, 3, 5, all.len() + 2] {
                let want: Vec<_> = sorted.iter().copied().take(k).collect();
                for chunks in [1, 2, 3, 5, 16, 1000] {
                    assert_eq!(
                        events.widest_in_chunks(k, chunks),
                        (want.clone(), all.len()),
                        "seed {seed}, k {k}, chunks {chunks}"
                    );
                }
            }
        }
    }

    /// A diagram of continuous random values with features of every persistence (few ties).
    fn smooth_and_noisy(seed: u64, n: usize) -> Diagram {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let values: Vec<f64> = (0..n * n)
            .map(|c| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let (i, j) = ((c % n) as f64 / n as f64, (c / n) as f64 / n as f64);
                let bumps = 0.5 + 0.4 * (7.0 * i).sin() * (5.0 * j).cos();
                let noise = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1;
                (bumps + noise).clamp(0.0, 1.0)
            })
            .collect();
        phom::grid2d::persistence_with(n, n, &values, phom::grid2d::Direction::Superlevel)
            .expect("a valid grid")
    }

    #[test]
    fn buckets_give_the_widest_ranges_whenever_they_decide() {
        let mut decided = 0;
        let mut cases = 0;
        let mut check = |d: &Diagram, what: &str| {
            let events = Events::<2>::new(d);
            let mut all = Vec::new();
            events.for_each(|s| all.push(s));
            all.sort_by(Span::wider);
            for k in [0, 1, 2, 5, all.len(), all.len() + 3] {
                cases += 1;
                if let Some(got) = widest_by_buckets::<2>(d, k) {
                    decided += 1;
                    let want: Vec<_> = all.iter().copied().take(k).collect();
                    assert_eq!(got, want, "{what}, k {k}");
                }
                let want: Vec<_> = all.iter().copied().take(k).collect();
                assert_eq!(widest::<2>(d, k), want, "{what}, k {k}");
            }
        };
        // Ties, cancellations and few levels: the buckets often cannot decide.
        for seed in 0..60 {
            let (nx, ny) = (3 + seed as usize % 11, 2 + seed as usize % 7);
            let levels = [1, 2, 3, 7, 50, 1 << 20][seed as usize % 6];
            check(
                &diagram(seed, nx, ny, levels),
                &format!("levels {levels}, seed {seed}"),
            );
        }
        // Continuous values at several sizes: they mostly can.
        for (seed, n) in [(1, 8), (2, 16), (3, 32), (4, 64), (5, 128), (6, 200)] {
            check(&smooth_and_noisy(seed, n), &format!("noisy {n}²"));
        }
        // The fast path is taken (else this test would check only the fallback).
        assert!(decided * 4 >= cases, "decided {decided} of {cases}");
    }

    #[test]
    fn constant_grid_is_one_range() {
        let d =
            phom::grid2d::persistence_with(4, 3, &[0.5; 12], phom::grid2d::Direction::Superlevel)
                .expect("a valid grid");
        let events = Events::<2>::new(&d);
        let want = vec![
            Span {
                at_most: 1.0,
                above: 0.5,
                betti: [0, 0],
            },
            Span {
                at_most: 0.5,
                above: 0.0,
                betti: [1, 0],
            },
        ];
        let mut all = Vec::new();
        events.for_each(|s| all.push(s));
        assert_eq!(all, want);
        assert_eq!(events.widest_in_chunks(5, 7), (want.clone(), 2));
        // One value per bucket: the buckets see every range.
        assert_eq!(widest_by_buckets::<2>(&d, 5), Some(want));
    }
}
