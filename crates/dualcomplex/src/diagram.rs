//! Diagrams in volume-fraction units.

use phom::{Diagram, Interval};

use crate::sweep::{Events, Span};

/// One feature in volume-fraction units: born at fraction `birth` while lowering the
/// threshold, dead at the lower fraction `death` (`birth > death`), or never (`None`), with
/// the grid cells `[i, j]` that create and destroy it.
///
/// The feature is present at every threshold `t` with `birth >= t > death`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VfInterval {
    /// 0: a component, 1: a hole.
    pub dim: u8,
    /// Fraction at which it appears.
    pub birth: f64,
    /// Fraction at which it disappears; `None` for the essential component.
    pub death: Option<f64>,
    /// Cell `[i, j]` whose retention creates it.
    pub birth_cell: [usize; 2],
    /// Cell `[i, j]` whose retention destroys it.
    pub death_cell: Option<[usize; 2]>,
}

impl VfInterval {
    /// `birth − death`: how far the threshold moves while the feature lives; infinite for
    /// the essential component.
    pub fn persistence(&self) -> f64 {
        self.death.map_or(f64::INFINITY, |d| self.birth - d)
    }

    /// True when the feature is present at threshold `t`: `birth >= t > death`.
    pub fn is_alive_at(&self, t: f64) -> bool {
        self.birth >= t && self.death.is_none_or(|d| t > d)
    }
}

/// A range of thresholds `above < t <= at_most` over which the Betti numbers of the
/// retained cells are constant.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BettiRange {
    /// The highest threshold of the range (inclusive).
    pub at_most: f64,
    /// The next lower event (exclusive).
    pub above: f64,
    /// Components.
    pub b0: usize,
    /// Holes.
    pub b1: usize,
}

impl BettiRange {
    /// `at_most − above`.
    pub fn width(&self) -> f64 {
        self.at_most - self.above
    }

    /// A threshold well inside the range: its midpoint.
    pub fn representative_threshold(&self) -> f64 {
        0.5 * (self.above + self.at_most)
    }
}

impl From<Span<2>> for BettiRange {
    fn from(s: Span<2>) -> BettiRange {
        BettiRange {
            at_most: s.at_most,
            above: s.above,
            b0: s.betti[0],
            b1: s.betti[1],
        }
    }
}

/// The thresholds a user can ask for: `(0, 1]`. A volume fraction is a fraction; a cell
/// "retained at 0" would be every cell, and above 1 none.
pub const THRESHOLDS: (f64, f64) = (0.0, 1.0);

/// A persistence diagram of a grid in volume-fraction units.
///
/// Internally a [`phom::Diagram`] of the sublevel filtration of `−fraction` (exact) whose
/// interval indices are cell indices; [`VfDiagram::inner`] exposes it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VfDiagram {
    nx: usize,
    inner: Diagram,
}

impl VfDiagram {
    /// Wraps a diagram of the sublevel filtration of `−fraction` whose indices are cells of a
    /// grid `nx` cells wide.
    pub fn from_negated(nx: usize, inner: Diagram) -> VfDiagram {
        VfDiagram { nx, inner }
    }

    /// The underlying diagram (values are `−fraction`, indices are cell indices).
    pub fn inner(&self) -> &Diagram {
        &self.inner
    }

    fn cell(&self, c: u32) -> [usize; 2] {
        [c as usize % self.nx, c as usize / self.nx]
    }

    fn convert(&self, i: &Interval) -> VfInterval {
        VfInterval {
            dim: i.dim(),
            birth: -i.birth() + 0.0,
            death: i.death().map(|d| -d + 0.0),
            birth_cell: self.cell(i.birth_index()),
            death_cell: i.death_index().map(|c| self.cell(c)),
        }
    }

    /// All features, by dimension, then decreasing birth fraction, then decreasing death.
    pub fn intervals(&self) -> Vec<VfInterval> {
        self.iter().collect()
    }

    /// The features in the order of [`intervals`](VfDiagram::intervals), converted one at a
    /// time (no copy of the diagram).
    pub fn iter(&self) -> impl ExactSizeIterator<Item = VfInterval> + '_ {
        self.inner.intervals().iter().map(|i| self.convert(i))
    }

    /// Number of features (of nonzero persistence).
    pub fn len(&self) -> usize {
        self.inner.intervals().len()
    }

    /// True when the diagram has no feature (an empty grid).
    pub fn is_empty(&self) -> bool {
        self.inner.intervals().is_empty()
    }

    /// The `k` most persistent features of dimension `dim` (any dimension when `None`), most
    /// persistent first; equal persistence keeps diagram order. By selection: `O(n log k)`
    /// time and `O(k)` memory, however large the diagram.
    pub fn most_persistent(&self, k: usize, dim: Option<u8>) -> Vec<VfInterval> {
        if k == 0 {
            return Vec::new();
        }
        // A min-heap of the best k so far, keyed by (persistence, reversed position) so that
        // the earlier of two equally persistent features ranks higher.
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        #[derive(PartialEq)]
        struct Key(f64, Reverse<usize>);
        impl Eq for Key {}
        impl PartialOrd for Key {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }
        impl Ord for Key {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
            }
        }
        let mut heap: BinaryHeap<Reverse<Key>> = BinaryHeap::with_capacity(k + 1);
        for (pos, iv) in self.inner.intervals().iter().enumerate() {
            if dim.is_some_and(|d| d != iv.dim()) {
                continue;
            }
            let key = Key(iv.persistence(), Reverse(pos));
            if heap.len() < k {
                heap.push(Reverse(key));
            } else if heap.peek().is_some_and(|Reverse(min)| key > *min) {
                heap.pop();
                heap.push(Reverse(key));
            }
        }
        let mut best: Vec<Key> = heap.into_iter().map(|Reverse(k)| k).collect();
        best.sort_by(|a, b| b.cmp(a));
        best.iter()
            .map(|Key(_, Reverse(pos))| self.convert(&self.inner.intervals()[*pos]))
            .collect()
    }

    /// Features of dimension `dim` (0: components, 1: holes).
    pub fn in_dim(&self, dim: u8) -> Vec<VfInterval> {
        self.inner.in_dim(dim).map(|i| self.convert(i)).collect()
    }

    /// `(dim, birth, death)` of every feature in fraction units, sorted as [`intervals`].
    ///
    /// [`intervals`]: VfDiagram::intervals
    pub fn values(&self) -> Vec<(u8, f64, Option<f64>)> {
        self.intervals()
            .iter()
            .map(|i| (i.dim, i.birth, i.death))
            .collect()
    }

    /// The diagram in the note's figure-3 parameter `1 − fraction` (for display: the
    /// subtraction rounds, so nearby fractions may print alike). Births are then below deaths;
    /// essential deaths are `None`.
    pub fn one_minus(&self) -> Vec<(u8, f64, Option<f64>)> {
        self.intervals()
            .iter()
            .map(|i| (i.dim, 1.0 - i.birth, i.death.map(|d| 1.0 - d)))
            .collect()
    }

    /// Number of zero-persistence pairs of dimension `dim` left out.
    pub fn zero_persistence(&self, dim: u8) -> usize {
        self.inner.zero_persistence(dim)
    }

    /// `[b0, b1]` of the retained set at threshold `t` (cells with fraction `>= t`).
    pub fn betti(&self, t: f64) -> [usize; 2] {
        self.betti_at(&[t])[0]
    }

    /// `[b0, b1]` at each of `thresholds`, in one pass over the diagram (no Betti curve).
    pub fn betti_at(&self, thresholds: &[f64]) -> Vec<[usize; 2]> {
        use rayon::prelude::*;
        let n = thresholds.len();
        // Counts add up in any order: the same for any thread count.
        self.inner
            .intervals()
            .par_iter()
            .fold(
                || vec![[0usize; 2]; n],
                |mut out, iv| {
                    let dim = iv.dim() as usize;
                    if dim <= 1 {
                        // In the inner (negated) units a feature is alive at −t when
                        // birth <= −t < death.
                        for (b, &t) in out.iter_mut().zip(thresholds) {
                            if iv.is_alive_at(-t) {
                                b[dim] += 1;
                            }
                        }
                    }
                    out
                },
            )
            .reduce(
                || vec![[0usize; 2]; n],
                |mut a, b| {
                    for (x, y) in a.iter_mut().zip(&b) {
                        x[0] += y[0];
                        x[1] += y[1];
                    }
                    a
                },
            )
    }

    /// The maximal ranges of constant `(b0, b1)` that partition the thresholds `(0, 1]`
    /// ([`THRESHOLDS`]), from the highest down: birth and death values inside `(0, 1)` bound
    /// them, and neighbours always differ. Features born above 1 or dying at or below 0 (raw
    /// fractions of messy input) change nothing here, since no threshold in `(0, 1]` sees
    /// them come or go. Sorts the events once: `O(n log n)`.
    pub fn ranges(&self) -> Vec<BettiRange> {
        let mut ranges = Vec::new();
        self.for_each_range(|r| ranges.push(r));
        ranges
    }

    /// Calls `visit` with each of [`ranges`](VfDiagram::ranges) in turn, from the highest
    /// down, without collecting them (a noisy grid has millions).
    pub fn for_each_range(&self, mut visit: impl FnMut(BettiRange)) {
        Events::<2>::new(&self.inner).for_each(|s| visit(s.into()));
    }

    /// The `k` widest of [`ranges`](VfDiagram::ranges), widest first, and the highest first
    /// among equally wide ones: the ranges a user would pick. Never a sort of every range:
    /// usually one pass over the features into buckets of thresholds decides them; else the
    /// deaths are sorted and swept in parallel (both in `sweep.rs`).
    pub fn widest_ranges(&self, k: usize) -> Vec<BettiRange> {
        crate::sweep::widest::<2>(&self.inner, k)
            .into_iter()
            .map(BettiRange::from)
            .collect()
    }

    /// How many [`ranges`](VfDiagram::ranges) there are (a sort of the deaths and a sweep).
    pub fn range_count(&self) -> usize {
        Events::<2>::new(&self.inner).widest(0).1
    }

    /// The widest of [`ranges`](VfDiagram::ranges) with Betti numbers `(b0, b1)` (the
    /// highest one among equally wide ranges), or `None` when no threshold in `(0, 1]` gives
    /// them.
    pub fn widest_range(&self, b0: usize, b1: usize) -> Option<BettiRange> {
        widest_with(&self.ranges(), b0, b1)
    }

    /// The Betti curve over every value, including any outside `(0, 1]`: at each fraction where a feature is born or dies, from the highest
    /// down, `[b0, b1]` at that threshold (constant down to the next one).
    pub fn betti_curve(&self) -> Vec<(f64, [usize; 2])> {
        self.inner
            .betti_curve()
            .into_iter()
            .map(|(t, b)| {
                (
                    -t + 0.0,
                    [
                        b.first().copied().unwrap_or(0),
                        b.get(1).copied().unwrap_or(0),
                    ],
                )
            })
            .collect()
    }
}

/// The widest of `ranges` with Betti numbers `(b0, b1)`; the first among equally wide ones.
pub fn widest_with(ranges: &[BettiRange], b0: usize, b1: usize) -> Option<BettiRange> {
    ranges
        .iter()
        .filter(|r| r.b0 == b0 && r.b1 == b1)
        .fold(None, |best: Option<&BettiRange>, r| match best {
            Some(b) if b.width() >= r.width() => Some(b),
            _ => Some(r),
        })
        .copied()
}
