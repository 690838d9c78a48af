//! Volume fractions: the cell average of the winding number.

use crate::{Error, ErrorKind, Grid};

/// How volume fractions are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Method {
    /// The cell integral of the winding number divided by the cell area, in closed form.
    Exact,
    /// The note's method: the mean winding number at `k × k` points per cell, at the centres
    /// of a `k × k` split of the cell.
    Sampled {
        /// Samples per axis.
        k: usize,
    },
    /// Values that came from elsewhere (a file, a test).
    Given,
}

/// The volume fraction of every cell of a grid, row-major (index `j * nx + i`).
///
/// Values are raw cell averages of the winding number: overlapping or duplicated geometry
/// can push them above 1 and reversed orientation below 0; nothing is clamped.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VolumeFractions {
    grid: Grid,
    method: Method,
    values: Vec<f64>,
}

impl VolumeFractions {
    /// Wraps given values; errors when their count is not `grid.len()`.
    pub fn from_values(grid: Grid, method: Method, values: Vec<f64>) -> Result<Self, Error> {
        if values.len() != grid.len() {
            return Err(Error::new(ErrorKind::ShapeMismatch {
                expected: grid.len(),
                found: values.len(),
            }));
        }
        Ok(VolumeFractions {
            grid,
            method,
            values,
        })
    }

    /// The grid the fractions live on.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// How they were computed.
    pub fn method(&self) -> Method {
        self.method
    }

    /// All values, row-major from the bottom row.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The fraction of cell `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[self.grid.cell_index(i, j)]
    }

    /// The values, consuming `self`.
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }
}
