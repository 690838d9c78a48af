//! Volume fractions: the cell average of the winding number.

use crate::{Error, ErrorKind, Grid3};

/// How volume fractions are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Method {
    /// The cell integral of the winding number over the cell volume: exact crossing part,
    /// cap part within a stated bound.
    Exact,
    /// The mean winding number at the centres of a `k × k × k` split of each cell.
    Sampled {
        /// Samples per axis.
        k: usize,
    },
    /// Values that came from elsewhere (a file, a segmentation).
    Given,
}

impl Method {
    /// The method's name as files and reports spell it: `exact`, `sampled` or `given`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Sampled { .. } => "sampled",
            Method::Given => "given",
        }
    }

    /// Samples per axis of a sampled method.
    pub fn samples(self) -> Option<usize> {
        match self {
            Method::Sampled { k } => Some(k),
            _ => None,
        }
    }
}

impl std::fmt::Display for Method {
    /// `exact`, `sampled k x k x k` or `given`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Method::Sampled { k } => write!(f, "sampled {k} x {k} x {k}"),
            other => f.write_str(other.name()),
        }
    }
}

/// Where raw fractions leave `[0, 1]`: overlapping or duplicated geometry (above 1),
/// reversed pieces (below 0).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OutOfRange3 {
    /// Cells above 1.
    pub above_one: usize,
    /// The largest fraction and its cell `[i, j, k]`.
    pub max: Option<(f64, [usize; 3])>,
    /// Cells below 0.
    pub below_zero: usize,
    /// The smallest fraction and its cell `[i, j, k]`.
    pub min: Option<(f64, [usize; 3])>,
}

impl OutOfRange3 {
    /// True when every fraction is in `[0, 1]`.
    pub fn is_empty(&self) -> bool {
        self.above_one == 0 && self.below_zero == 0
    }
}

/// The volume fraction of every cell of a 3D grid, index `(k·ny + j)·nx + i`.
///
/// Values are raw cell averages of the winding number: nothing is clamped.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VolumeFractions3 {
    grid: Grid3,
    method: Method,
    values: Vec<f64>,
}

impl VolumeFractions3 {
    /// Wraps given values; errors when their count is not `grid.len()`.
    pub fn from_values(grid: Grid3, method: Method, values: Vec<f64>) -> Result<Self, Error> {
        if values.len() != grid.len() {
            return Err(Error::new(ErrorKind::ShapeMismatch {
                expected: grid.len(),
                found: values.len(),
            }));
        }
        Ok(VolumeFractions3 {
            grid,
            method,
            values,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid3 {
        &self.grid
    }

    /// How the values were computed.
    pub fn method(&self) -> Method {
        self.method
    }

    /// All values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The fraction of cell `(i, j, k)`.
    pub fn get(&self, i: usize, j: usize, k: usize) -> f64 {
        self.values[self.grid.cell_index(i, j, k)]
    }

    /// The values, consuming `self`.
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// Cells above 1 or below 0, with the extremes (the first cell in index order wins a tie).
    pub fn out_of_range(&self) -> OutOfRange3 {
        let mut r = OutOfRange3::default();
        for (k, &v) in self.values.iter().enumerate() {
            let (a, b, c) = self.grid.cell_coords(k);
            if v > 1.0 {
                r.above_one += 1;
                if r.max.is_none_or(|(m, _)| v > m) {
                    r.max = Some((v, [a, b, c]));
                }
            } else if v < 0.0 {
                r.below_zero += 1;
                if r.min.is_none_or(|(m, _)| v < m) {
                    r.min = Some((v, [a, b, c]));
                }
            }
        }
        r
    }
}
