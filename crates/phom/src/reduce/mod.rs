//! Column reductions over Z/2: [`standard`] and [`twist`] (clearing), generic over the
//! working [`Column`].
//!
//! Both compute the same unique persistence pairing of the filtration given by the column
//! order (the pairing depends on the total order only, not on the algorithm). `twist` is
//! PHAT's default and much faster on complexes whose top-dimensional columns kill most
//! lower ones (Chen and Kerber, *Persistent homology computation with a twist*, EuroCG 2011).
//!
//! # Preconditions
//! Both assume the columns form a chain complex (∂∂ = 0): clearing relies on it. A
//! [`BoundaryMatrix`] from a genuine cell complex satisfies it; an arbitrary matrix that does
//! not may give different pairings under `standard` and `twist`.

mod standard;
mod twist;

pub use standard::standard;
pub use twist::twist;

use crate::BoundaryMatrix;
use crate::column::Column;

/// Column pairs (birth, death) and unpaired (essential) columns of a reduced matrix.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pairing {
    /// `(birth, death)` column indices, `birth < death`, sorted by birth.
    pub pairs: Vec<(u32, u32)>,
    /// Columns that create a class that never dies, increasing.
    pub essential: Vec<u32>,
}

/// Which reduction to run (for callers that choose at run time).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Algorithm {
    /// [`standard`]: columns left to right.
    Standard,
    /// [`twist`]: by dimension descending, with clearing.
    #[default]
    Twist,
}

impl Algorithm {
    /// Runs the chosen reduction with working column `C`.
    pub fn run<C: Column>(self, m: &BoundaryMatrix) -> Pairing {
        match self {
            Algorithm::Standard => standard::<C>(m),
            Algorithm::Twist => twist::<C>(m),
        }
    }

    /// Short name used in benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Standard => "standard",
            Algorithm::Twist => "twist",
        }
    }
}

const NONE: u32 = u32::MAX;

/// The finished (reduced) columns that have a pivot, stored once, looked up by pivot row.
pub(crate) struct Reduced {
    /// For each row, the slot of the reduced column whose pivot it is, or `NONE`.
    slot_of_pivot: Vec<u32>,
    /// Slot `s` is `arena[starts[s]..starts[s + 1]]`.
    starts: Vec<usize>,
    arena: Vec<u32>,
    /// Set for columns that are a death (their reduced column has a pivot).
    is_death: bitvec::vec::BitVec,
    pairs: Vec<(u32, u32)>,
    work_buf: Vec<u32>,
}

impl Reduced {
    pub(crate) fn new(n: usize) -> Reduced {
        Reduced {
            slot_of_pivot: vec![NONE; n],
            starts: vec![0],
            arena: Vec::new(),
            is_death: bitvec::vec::BitVec::repeat(false, n),
            pairs: Vec::new(),
            work_buf: Vec::new(),
        }
    }

    /// True when row `r` is already the pivot of a reduced column (so column `r` is a birth
    /// and, by clearing, reduces to zero).
    #[inline]
    pub(crate) fn is_pivot(&self, r: usize) -> bool {
        self.slot_of_pivot[r] != NONE
    }

    #[inline]
    fn get(&self, pivot: u32) -> Option<&[u32]> {
        let s = self.slot_of_pivot[pivot as usize];
        (s != NONE).then(|| &self.arena[self.starts[s as usize]..self.starts[s as usize + 1]])
    }

    fn finish(&mut self, j: usize, pivot: u32) {
        let slot = (self.starts.len() - 1) as u32;
        self.starts.push(self.arena.len());
        self.slot_of_pivot[pivot as usize] = slot;
        self.is_death.set(j, true);
        self.pairs.push((pivot, j as u32));
    }

    /// Reduces column `j` of `m` with working column `work`.
    #[inline]
    pub(crate) fn reduce_column<C: Column>(&mut self, m: &BoundaryMatrix, j: usize, work: &mut C) {
        let col = m.column(j);
        let Some(&last) = col.last() else {
            return;
        };
        if self.get(last).is_none() {
            // Already reduced: its pivot is new.
            self.arena.extend_from_slice(col);
            self.finish(j, last);
            return;
        }
        work.load(col);
        while let Some(p) = work.pivot() {
            match self.get(p) {
                Some(other) => work.add(other),
                None => {
                    let mut buf = std::mem::take(&mut self.work_buf);
                    buf.clear();
                    work.drain_sorted(&mut buf);
                    self.arena.extend_from_slice(&buf);
                    self.work_buf = buf;
                    self.finish(j, p);
                    return;
                }
            }
        }
    }

    pub(crate) fn into_pairing(self) -> Pairing {
        let n = self.slot_of_pivot.len();
        let essential = (0..n)
            .filter(|&j| self.slot_of_pivot[j] == NONE && !self.is_death[j])
            .map(|j| j as u32)
            .collect();
        let mut pairs = self.pairs;
        pairs.sort_unstable();
        Pairing { pairs, essential }
    }
}
