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

impl Method {
    /// The method's name as files and reports spell it: `exact`, `sampled` or `given`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Sampled { .. } => "sampled",
            Method::Given => "given",
        }
    }

    /// Samples per axis of a sampled method, `None` otherwise.
    pub fn samples(self) -> Option<usize> {
        match self {
            Method::Sampled { k } => Some(k),
            _ => None,
        }
    }
}

impl std::fmt::Display for Method {
    /// `exact`, `sampled k x k` or `given`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Method::Sampled { k } => write!(f, "sampled {k} x {k}"),
            other => f.write_str(other.name()),
        }
    }
}

/// Where raw fractions leave `[0, 1]`: the cells whose winding numbers average above 1
/// (overlapping or duplicated geometry) or below 0 (reversed pieces). These are defects of
/// the input, shown to the user; the filtration works on fractions clamped to `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OutOfRange {
    /// Cells with a fraction above 1.
    pub above_one: usize,
    /// The largest fraction and its cell `[i, j]`, when some cell is above 1.
    pub max: Option<(f64, [usize; 2])>,
    /// Cells with a fraction below 0.
    pub below_zero: usize,
    /// The smallest fraction and its cell `[i, j]`, when some cell is below 0.
    pub min: Option<(f64, [usize; 2])>,
}

impl OutOfRange {
    /// True when every fraction is in `[0, 1]`.
    pub fn is_empty(&self) -> bool {
        self.above_one == 0 && self.below_zero == 0
    }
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

    /// The cells whose raw fraction is above 1 or below 0, with the extremes (the first cell
    /// in row-major order wins a tie). In parallel over chunks, merged in order, so the result
    /// does not depend on the thread count.
    pub fn out_of_range(&self) -> OutOfRange {
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 16;
        let nx = self.grid.nx();
        let at = |k: usize| [k % nx, k / nx];
        let parts: Vec<OutOfRange> = self
            .values
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut r = OutOfRange::default();
                for (k, &v) in chunk.iter().enumerate() {
                    if v > 1.0 {
                        r.above_one += 1;
                        if r.max.is_none_or(|(m, _)| v > m) {
                            r.max = Some((v, at(c * CHUNK + k)));
                        }
                    } else if v < 0.0 {
                        r.below_zero += 1;
                        if r.min.is_none_or(|(m, _)| v < m) {
                            r.min = Some((v, at(c * CHUNK + k)));
                        }
                    }
                }
                r
            })
            .collect();
        parts.into_iter().fold(OutOfRange::default(), |mut r, p| {
            r.above_one += p.above_one;
            r.below_zero += p.below_zero;
            if let Some((v, cell)) = p.max
                && r.max.is_none_or(|(m, _)| v > m)
            {
                r.max = Some((v, cell));
            }
            if let Some((v, cell)) = p.min
                && r.min.is_none_or(|(m, _)| v < m)
            {
                r.min = Some((v, cell));
            }
            r
        })
    }
}
