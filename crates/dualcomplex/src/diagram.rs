//! Diagrams in volume-fraction units.

use phom::{Diagram, Interval};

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
        self.inner
            .intervals()
            .iter()
            .map(|i| self.convert(i))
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
        let b = self.inner.betti(-t);
        [
            b.first().copied().unwrap_or(0),
            b.get(1).copied().unwrap_or(0),
        ]
    }

    /// The Betti curve: at each fraction where a feature is born or dies, from the highest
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
