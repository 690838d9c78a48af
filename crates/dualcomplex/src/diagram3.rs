//! Diagrams of 3D arrays in volume-fraction units: the shape of [`crate::VfDiagram`] with
//! three dimensions (components, tunnels, cavities).

use phom::{Diagram, Interval};

use crate::sweep::{Events, Span};

/// One feature of a 3D array in volume-fraction units: born at fraction `birth` while
/// lowering the threshold, dead at the lower fraction `death` (`birth > death`), or never
/// (`None`), with the voxels `[i, j, k]` that create and destroy it.
///
/// The voxels: for a component (dim 0), its eldest voxel and the voxel that merges it into
/// an elder one; for a tunnel (dim 1), the voxel that closes the loop and the voxel that
/// fills it; for a cavity (dim 2), the voxel that closes it and the last of its voxels to
/// be retained (in the cavity while it lives: [`crate::cavity_at`] starts there). The
/// feature is present at every threshold `t` with `birth >= t > death`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VfInterval3 {
    /// 0: a component, 1: a tunnel, 2: a cavity.
    pub dim: u8,
    /// Fraction at which it appears.
    pub birth: f64,
    /// Fraction at which it disappears; `None` for the essential component.
    pub death: Option<f64>,
    /// Voxel `[i, j, k]` whose retention creates it.
    pub birth_cell: [usize; 3],
    /// Voxel `[i, j, k]` whose retention destroys it.
    pub death_cell: Option<[usize; 3]>,
}

impl VfInterval3 {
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
/// retained voxels are constant.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BettiRange3 {
    /// The highest threshold of the range (inclusive).
    pub at_most: f64,
    /// The next lower event (exclusive).
    pub above: f64,
    /// Components.
    pub b0: usize,
    /// Tunnels.
    pub b1: usize,
    /// Cavities.
    pub b2: usize,
}

impl BettiRange3 {
    /// `at_most − above`.
    pub fn width(&self) -> f64 {
        self.at_most - self.above
    }

    /// A threshold well inside the range: its midpoint.
    pub fn representative_threshold(&self) -> f64 {
        0.5 * (self.above + self.at_most)
    }

    /// `[b0, b1, b2]`.
    pub fn betti(&self) -> [usize; 3] {
        [self.b0, self.b1, self.b2]
    }
}

impl From<Span<3>> for BettiRange3 {
    fn from(s: Span<3>) -> BettiRange3 {
        let [b0, b1, b2] = s.betti;
        BettiRange3 {
            at_most: s.at_most,
            above: s.above,
            b0,
            b1,
            b2,
        }
    }
}

/// A persistence diagram of a 3D array in volume-fraction units.
///
/// Internally a [`phom::Diagram`] of the sublevel filtration of `−fraction` (exact) whose
/// interval indices are voxel indices `(k * ny + j) * nx + i`; [`VfDiagram3::inner`] exposes
/// it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VfDiagram3 {
    shape: [usize; 3],
    inner: Diagram,
}

impl VfDiagram3 {
    /// Wraps a diagram of the sublevel filtration of `−fraction` whose indices are voxels of
    /// an array of `shape = [nx, ny, nz]`.
    pub fn from_negated(shape: [usize; 3], inner: Diagram) -> VfDiagram3 {
        VfDiagram3 { shape, inner }
    }

    /// The underlying diagram (values are `−fraction`, indices are voxel indices).
    pub fn inner(&self) -> &Diagram {
        &self.inner
    }

    /// `[nx, ny, nz]`.
    pub fn shape(&self) -> [usize; 3] {
        self.shape
    }

    fn cell(&self, c: u32) -> [usize; 3] {
        let [nx, ny, _] = self.shape;
        let c = c as usize;
        [c % nx, c / nx % ny, c / nx / ny]
    }

    fn convert(&self, i: &Interval) -> VfInterval3 {
        VfInterval3 {
            dim: i.dim(),
            birth: -i.birth() + 0.0,
            death: i.death().map(|d| -d + 0.0),
            birth_cell: self.cell(i.birth_index()),
            death_cell: i.death_index().map(|c| self.cell(c)),
        }
    }

    /// All features, by dimension, then decreasing birth fraction, then decreasing death.
    pub fn intervals(&self) -> Vec<VfInterval3> {
        self.iter().collect()
    }

    /// The features in the order of [`intervals`](VfDiagram3::intervals), converted one at
    /// a time.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = VfInterval3> + '_ {
        self.inner.intervals().iter().map(|i| self.convert(i))
    }

    /// Number of features (of nonzero persistence).
    pub fn len(&self) -> usize {
        self.inner.intervals().len()
    }

    /// True when the diagram has no feature.
    pub fn is_empty(&self) -> bool {
        self.inner.intervals().is_empty()
    }

    /// The `k` most persistent features of dimension `dim` (any dimension when `None`), most
    /// persistent first; equal persistence keeps diagram order. By selection: `O(n log k)`
    /// time and `O(k)` memory.
    pub fn most_persistent(&self, k: usize, dim: Option<u8>) -> Vec<VfInterval3> {
        if k == 0 {
            return Vec::new();
        }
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

    /// Features of dimension `dim` (0: components, 1: tunnels, 2: cavities).
    pub fn in_dim(&self, dim: u8) -> Vec<VfInterval3> {
        self.inner.in_dim(dim).map(|i| self.convert(i)).collect()
    }

    /// `(dim, birth, death)` of every feature in fraction units, sorted as
    /// [`intervals`](VfDiagram3::intervals).
    pub fn values(&self) -> Vec<(u8, f64, Option<f64>)> {
        self.iter().map(|i| (i.dim, i.birth, i.death)).collect()
    }

    /// The diagram in the parameter `1 − fraction` (for display: the subtraction rounds).
    pub fn one_minus(&self) -> Vec<(u8, f64, Option<f64>)> {
        self.iter()
            .map(|i| (i.dim, 1.0 - i.birth, i.death.map(|d| 1.0 - d)))
            .collect()
    }

    /// Number of zero-persistence pairs of dimension `dim` left out: pairs of distinct
    /// voxels of equal fraction (pairs of cells entering with one voxel are no pair here).
    pub fn zero_persistence(&self, dim: u8) -> usize {
        self.inner.zero_persistence(dim)
    }

    /// `[b0, b1, b2]` of the retained voxels at threshold `t` (fraction `>= t`).
    pub fn betti(&self, t: f64) -> [usize; 3] {
        self.betti_at(&[t])[0]
    }

    /// `[b0, b1, b2]` at each of `thresholds`, in one pass over the diagram.
    pub fn betti_at(&self, thresholds: &[f64]) -> Vec<[usize; 3]> {
        let mut out = vec![[0usize; 3]; thresholds.len()];
        for iv in self.inner.intervals() {
            let dim = iv.dim() as usize;
            if dim > 2 {
                continue;
            }
            for (b, &t) in out.iter_mut().zip(thresholds) {
                if iv.is_alive_at(-t) {
                    b[dim] += 1;
                }
            }
        }
        out
    }

    /// The maximal ranges of constant `(b0, b1, b2)` that partition the thresholds `(0, 1]`
    /// ([`THRESHOLDS`](crate::THRESHOLDS)), from the highest down; neighbours always differ. As
    /// [`crate::VfDiagram::ranges`].
    pub fn ranges(&self) -> Vec<BettiRange3> {
        let mut ranges = Vec::new();
        self.for_each_range(|r| ranges.push(r));
        ranges
    }

    /// Calls `visit` with each of [`ranges`](VfDiagram3::ranges) in turn, from the highest
    /// down, without collecting them.
    pub fn for_each_range(&self, mut visit: impl FnMut(BettiRange3)) {
        Events::<3>::new(&self.inner).for_each(|s| visit(s.into()));
    }

    /// The `k` widest of [`ranges`](VfDiagram3::ranges), as
    /// [`crate::VfDiagram::widest_ranges`].
    pub fn widest_ranges(&self, k: usize) -> Vec<BettiRange3> {
        crate::sweep::widest::<3>(&self.inner, k)
            .into_iter()
            .map(BettiRange3::from)
            .collect()
    }

    /// How many [`ranges`](VfDiagram3::ranges) there are (a sort of the deaths and a sweep).
    pub fn range_count(&self) -> usize {
        Events::<3>::new(&self.inner).widest(0).1
    }

    /// The widest of [`ranges`](VfDiagram3::ranges) with Betti numbers `(b0, b1, b2)` (the
    /// highest one among equally wide ranges), or `None` when no threshold in `(0, 1]` gives
    /// them.
    pub fn widest_range(&self, b0: usize, b1: usize, b2: usize) -> Option<BettiRange3> {
        widest_with3(&self.ranges(), b0, b1, b2)
    }

    /// The Betti curve over every value: at each fraction where a feature is born or dies,
    /// from the highest down, `[b0, b1, b2]` at that threshold.
    pub fn betti_curve(&self) -> Vec<(f64, [usize; 3])> {
        self.inner
            .betti_curve()
            .into_iter()
            .map(|(t, b)| {
                let at = |d: usize| b.get(d).copied().unwrap_or(0);
                (-t + 0.0, [at(0), at(1), at(2)])
            })
            .collect()
    }
}

/// The widest of `ranges` with Betti numbers `(b0, b1, b2)`; the first among equally wide
/// ones.
pub fn widest_with3(
    ranges: &[BettiRange3],
    b0: usize,
    b1: usize,
    b2: usize,
) -> Option<BettiRange3> {
    ranges
        .iter()
        .filter(|r| r.betti() == [b0, b1, b2])
        .fold(None, |best: Option<&BettiRange3>, r| match best {
            Some(b) if b.width() >= r.width() => Some(b),
            _ => Some(r),
        })
        .copied()
}
