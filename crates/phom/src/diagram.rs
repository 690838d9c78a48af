//! Persistence diagrams: intervals in filtration units, Betti numbers, Betti curves.

use rayon::prelude::*;

use crate::BoundaryMatrix;
use crate::reduce::Pairing;

/// One persistence interval `[birth, death)` of a class of dimension `dim`, in filtration
/// units (sublevel: `birth <= death`), with the indices of the cells (columns, or grid cells
/// for [`grid2d`](crate::grid2d)) that create and destroy it. Essential classes never die.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Interval {
    dim: u8,
    birth_index: u32,
    death_index: u32,
    birth: f64,
    death: f64,
}

const NO_INDEX: u32 = u32::MAX;

impl Interval {
    /// A class of dimension `dim` born at `birth` by cell `birth_index` and killed at `death`
    /// by cell `death_index`.
    pub fn finite(dim: u8, birth: f64, death: f64, birth_index: u32, death_index: u32) -> Self {
        Interval {
            dim,
            birth_index,
            death_index,
            birth,
            death,
        }
    }

    /// A class of dimension `dim` born at `birth` by cell `birth_index` that never dies.
    pub fn essential(dim: u8, birth: f64, birth_index: u32) -> Self {
        Interval {
            dim,
            birth_index,
            death_index: NO_INDEX,
            birth,
            death: f64::INFINITY,
        }
    }

    /// Homological dimension (0: components, 1: holes).
    pub fn dim(&self) -> u8 {
        self.dim
    }

    /// Filtration value at which the class appears.
    pub fn birth(&self) -> f64 {
        self.birth
    }

    /// Filtration value at which it dies, `None` for an essential class.
    pub fn death(&self) -> Option<f64> {
        (self.death_index != NO_INDEX).then_some(self.death)
    }

    /// The cell that creates the class.
    pub fn birth_index(&self) -> u32 {
        self.birth_index
    }

    /// The cell that destroys it, `None` for an essential class.
    pub fn death_index(&self) -> Option<u32> {
        (self.death_index != NO_INDEX).then_some(self.death_index)
    }

    /// True for a class that never dies.
    pub fn is_essential(&self) -> bool {
        self.death_index == NO_INDEX
    }

    /// `death − birth`, infinite for an essential class.
    pub fn persistence(&self) -> f64 {
        self.death - self.birth
    }

    /// True when the class is alive at `t`: `birth <= t < death`.
    pub fn is_alive_at(&self, t: f64) -> bool {
        self.birth <= t && (self.is_essential() || t < self.death)
    }

    /// The diagram's order: by dimension, birth, death, then cells.
    pub(crate) fn sort_key(&self, other: &Self) -> std::cmp::Ordering {
        (self.dim)
            .cmp(&other.dim)
            .then(self.birth.total_cmp(&other.birth))
            .then(self.death.total_cmp(&other.death))
            .then(self.birth_index.cmp(&other.birth_index))
            .then(self.death_index.cmp(&other.death_index))
    }
}

/// A persistence diagram: intervals sorted by (dimension, birth, death, cells), and the
/// number of zero-persistence pairs per dimension that were left out.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Diagram {
    intervals: Vec<Interval>,
    zero_persistence: Vec<usize>,
}

impl Diagram {
    /// The diagram of a reduced matrix; pairs of zero persistence (birth value equal to death
    /// value) are counted and left out, as GUDHI and CubicalRipser do.
    pub fn from_pairing(m: &BoundaryMatrix, p: &Pairing) -> Diagram {
        Diagram::build(m, p, false)
    }

    /// The diagram of a reduced matrix with the zero-persistence pairs kept as intervals.
    pub fn from_pairing_with_zero(m: &BoundaryMatrix, p: &Pairing) -> Diagram {
        Diagram::build(m, p, true)
    }

    fn build(m: &BoundaryMatrix, p: &Pairing, keep_zero: bool) -> Diagram {
        let dims = if m.is_empty() {
            0
        } else {
            m.max_dim() as usize + 1
        };
        let mut zero = vec![0usize; dims];
        let mut intervals = Vec::new();
        for &(b, d) in &p.pairs {
            let (vb, vd) = (m.value(b as usize), m.value(d as usize));
            let dim = m.dim(b as usize);
            if vb == vd {
                zero[dim as usize] += 1;
                if !keep_zero {
                    continue;
                }
            }
            intervals.push(Interval::finite(dim, vb, vd, b, d));
        }
        for &e in &p.essential {
            intervals.push(Interval::essential(
                m.dim(e as usize),
                m.value(e as usize),
                e,
            ));
        }
        Diagram::from_intervals(intervals, zero)
    }

    /// A diagram from intervals (sorted here) and zero-persistence counts per dimension.
    pub fn from_intervals(mut intervals: Vec<Interval>, zero_persistence: Vec<usize>) -> Self {
        intervals.par_sort_unstable_by(Interval::sort_key);
        Diagram::from_sorted_intervals(intervals, zero_persistence)
    }

    /// As [`Diagram::from_intervals`], for intervals already in its order (checked in debug
    /// builds).
    pub(crate) fn from_sorted_intervals(
        intervals: Vec<Interval>,
        mut zero_persistence: Vec<usize>,
    ) -> Self {
        debug_assert!(
            intervals
                .windows(2)
                .all(|w| w[0].sort_key(&w[1]) != std::cmp::Ordering::Greater),
            "intervals in diagram order"
        );
        if let Some(top) = intervals.iter().map(|i| i.dim as usize + 1).max()
            && zero_persistence.len() < top
        {
            zero_persistence.resize(top, 0);
        }
        Diagram {
            intervals,
            zero_persistence,
        }
    }

    /// All intervals, sorted by (dimension, birth, death, cells).
    pub fn intervals(&self) -> &[Interval] {
        &self.intervals
    }

    /// Number of homological dimensions covered (the complex's dimension plus one).
    pub fn dims(&self) -> usize {
        self.zero_persistence.len()
    }

    /// Intervals of dimension `dim`.
    pub fn in_dim(&self, dim: u8) -> impl Iterator<Item = &Interval> + '_ {
        self.dim_slice(dim).iter()
    }

    /// Intervals of dimension `dim`, the run of [`intervals`](Diagram::intervals) that holds
    /// them (found by binary search: the intervals are sorted by dimension first).
    pub fn dim_slice(&self, dim: u8) -> &[Interval] {
        let start = self.intervals.partition_point(|i| i.dim < dim);
        let end = self.intervals.partition_point(|i| i.dim <= dim);
        &self.intervals[start..end]
    }

    /// The deaths of the finite intervals of dimension `dim`, ascending, with `-0.0` read as
    /// `0.0`: the order in which a sweep of the filtration meets them (births come sorted
    /// with the diagram). A parallel sort: a noisy grid has millions.
    pub fn deaths_ascending(&self, dim: u8) -> Vec<f64> {
        // Sorted as integers with the same order (faster than comparing floats).
        let mut keys: Vec<u64> = self
            .dim_slice(dim)
            .par_iter()
            .filter_map(|i| i.death().map(|d| crate::grid2d::ordered_bits(d + 0.0)))
            .collect();
        keys.par_sort_unstable();
        keys.into_par_iter()
            .map(crate::grid2d::from_ordered_bits)
            .collect()
    }

    /// `(birth, death)` of the finite intervals of dimension `dim`.
    pub fn finite(&self, dim: u8) -> Vec<(f64, f64)> {
        self.in_dim(dim)
            .filter(|i| !i.is_essential())
            .map(|i| (i.birth, i.death))
            .collect()
    }

    /// Births of the essential classes of dimension `dim`.
    pub fn essential(&self, dim: u8) -> Vec<f64> {
        self.in_dim(dim)
            .filter(|i| i.is_essential())
            .map(|i| i.birth)
            .collect()
    }

    /// Number of zero-persistence pairs of dimension `dim` (left out of the intervals unless
    /// built with [`Diagram::from_pairing_with_zero`]).
    pub fn zero_persistence(&self, dim: u8) -> usize {
        self.zero_persistence
            .get(dim as usize)
            .copied()
            .unwrap_or(0)
    }

    /// `(dim, birth, death)` of every interval, sorted, without cell indices: the form in
    /// which diagrams of different constructions of one filtration are compared.
    pub fn values(&self) -> Vec<(u8, f64, Option<f64>)> {
        self.intervals
            .iter()
            .map(|i| (i.dim, i.birth, i.death()))
            .collect()
    }

    /// Betti numbers of the stage at filtration value `t`: for each dimension, the classes
    /// with `birth <= t < death`.
    pub fn betti(&self, t: f64) -> Vec<usize> {
        let mut b = vec![0; self.dims()];
        for i in &self.intervals {
            if i.is_alive_at(t) {
                b[i.dim as usize] += 1;
            }
        }
        b
    }

    /// The Betti curve: at each distinct birth or death value `t`, in increasing order, the
    /// Betti numbers of the stage at `t` (constant until the next value).
    pub fn betti_curve(&self) -> Vec<(f64, Vec<usize>)> {
        let dims = self.dims();
        let mut events: Vec<(f64, usize, bool)> = Vec::with_capacity(2 * self.intervals.len());
        for i in &self.intervals {
            events.push((i.birth, i.dim as usize, true));
            if let Some(d) = i.death() {
                events.push((d, i.dim as usize, false));
            }
        }
        events.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut cur = vec![0isize; dims];
        let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
        let mut k = 0;
        while k < events.len() {
            let t = events[k].0;
            while k < events.len() && events[k].0 == t {
                let (_, d, birth) = events[k];
                cur[d] += if birth { 1 } else { -1 };
                k += 1;
            }
            out.push((t, cur.iter().map(|&c| c.max(0) as usize).collect()));
        }
        out
    }
}
