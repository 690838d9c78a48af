//! The filtered complex as `phom` sees it: boundary columns in filtration order.

use rayon::prelude::*;

use crate::{Error, ErrorKind};

/// Largest number of columns (indices are `u32`; `u32::MAX` is reserved).
pub const MAX_COLUMNS: usize = u32::MAX as usize - 1;

/// A filtered cell complex over Z/2 as compressed sparse columns, in filtration order.
///
/// Column `k` is cell `k`: its dimension, the strictly increasing indices of its faces (each
/// of dimension one less and each smaller than `k`, so faces always come first) and its
/// filtration value. Values are non-decreasing in column order and never NaN (sublevel
/// convention: a smaller value enters earlier; equal values enter in column order).
///
/// Validated once by [`BoundaryMatrix::new`] or [`Builder::build`]; every reduction on a
/// `BoundaryMatrix` is then infallible.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryMatrix {
    dims: Vec<u8>,
    offsets: Vec<usize>,
    rows: Vec<u32>,
    values: Vec<f64>,
}

impl BoundaryMatrix {
    /// A matrix from its parts: `dims[k]`, faces `rows[offsets[k]..offsets[k + 1]]` and
    /// `values[k]` for column `k`; `offsets` has one entry more than there are columns, starts
    /// at 0 and ends at `rows.len()`.
    ///
    /// Errors when lengths disagree, a face does not come before its column, faces are not
    /// strictly increasing, a face has the wrong dimension, a value is NaN or values decrease.
    pub fn new(
        dims: Vec<u8>,
        offsets: Vec<usize>,
        rows: Vec<u32>,
        values: Vec<f64>,
    ) -> Result<BoundaryMatrix, Error> {
        let n = dims.len();
        if n > MAX_COLUMNS {
            return Err(ErrorKind::TooLarge {
                len: n,
                limit: MAX_COLUMNS,
            }
            .into());
        }
        let mismatch = |what, expected, found| {
            Err(Error::new(ErrorKind::ShapeMismatch {
                what,
                expected,
                found,
            }))
        };
        if values.len() != n {
            return mismatch("filtration values", n, values.len());
        }
        if offsets.len() != n + 1 {
            return mismatch("column offsets", n + 1, offsets.len());
        }
        if offsets[0] != 0 {
            return mismatch("first column offset", 0, offsets[0]);
        }
        if offsets[n] != rows.len() {
            return mismatch("last column offset", rows.len(), offsets[n]);
        }
        for k in 0..n {
            if offsets[k] > offsets[k + 1] {
                return mismatch(
                    "column offsets (non-decreasing)",
                    offsets[k],
                    offsets[k + 1],
                );
            }
        }
        let m = BoundaryMatrix {
            dims,
            offsets,
            rows,
            values,
        };
        // Check in parallel; report the first bad column, whatever the thread count.
        if let Some(k) = (0..n)
            .into_par_iter()
            .position_first(|k| m.check_column(k).is_err())
        {
            m.check_column(k)?;
        }
        Ok(m)
    }

    fn check_column(&self, k: usize) -> Result<(), Error> {
        let dim = self.dims[k];
        let faces = self.column(k);
        let value = self.values[k];
        if value.is_nan() {
            return Err(ErrorKind::NotANumber {
                what: "column",
                index: k,
            }
            .into());
        }
        if k > 0 && value < self.values[k - 1] {
            return Err(ErrorKind::NonMonotone {
                column: k,
                previous: self.values[k - 1],
                value,
            }
            .into());
        }
        if dim == 0 && !faces.is_empty() {
            return Err(ErrorKind::VertexWithFaces { column: k }.into());
        }
        for (a, &f) in faces.iter().enumerate() {
            if f as usize >= k {
                return Err(ErrorKind::FaceNotBefore { column: k, face: f }.into());
            }
            if a > 0 && faces[a - 1] >= f {
                return Err(ErrorKind::UnsortedFaces { column: k }.into());
            }
            let face_dim = self.dims[f as usize];
            if face_dim + 1 != dim {
                return Err(ErrorKind::FaceDimension {
                    column: k,
                    dim,
                    face: f,
                    face_dim,
                }
                .into());
            }
        }
        Ok(())
    }

    /// A builder that checks each column as it is pushed.
    pub fn builder() -> Builder {
        Builder::default()
    }

    /// Number of columns (cells).
    pub fn len(&self) -> usize {
        self.dims.len()
    }

    /// True when there are no columns.
    pub fn is_empty(&self) -> bool {
        self.dims.is_empty()
    }

    /// Dimension of column `k`.
    pub fn dim(&self, k: usize) -> u8 {
        self.dims[k]
    }

    /// All dimensions, in column order.
    pub fn dims(&self) -> &[u8] {
        &self.dims
    }

    /// The largest dimension, 0 for an empty matrix.
    pub fn max_dim(&self) -> u8 {
        self.dims.iter().copied().max().unwrap_or(0)
    }

    /// Faces of column `k`, strictly increasing.
    pub fn column(&self, k: usize) -> &[u32] {
        &self.rows[self.offsets[k]..self.offsets[k + 1]]
    }

    /// Filtration value of column `k`.
    pub fn value(&self, k: usize) -> f64 {
        self.values[k]
    }

    /// All filtration values, in column order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Number of non-zero entries.
    pub fn nnz(&self) -> usize {
        self.rows.len()
    }

    /// The matrix in PHAT's ASCII format: one column per line, its dimension then its faces.
    /// Filtration values are not part of the format.
    pub fn to_phat_ascii(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for k in 0..self.len() {
            let _ = write!(s, "{}", self.dims[k]);
            for f in self.column(k) {
                let _ = write!(s, " {f}");
            }
            s.push('\n');
        }
        s
    }

    /// Reads PHAT's ASCII format (`#` starts a comment line, blank lines are skipped). Column
    /// `k` gets filtration value `k`, so the filtration order is the column order.
    pub fn from_phat_ascii(text: &str) -> Result<BoundaryMatrix, Error> {
        let mut b = Builder::default();
        for (no, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut nums = line.split_whitespace().map(|w| {
                w.parse::<u64>().map_err(|e| {
                    Error::new(ErrorKind::Parse(format!("bad number {w:?}: {e}"))).with_line(no + 1)
                })
            });
            let dim = nums.next().expect("a non-empty line has a first word")?;
            let dim = u8::try_from(dim).map_err(|_| {
                Error::new(ErrorKind::Parse(format!("dimension {dim} is too large")))
                    .with_line(no + 1)
            })?;
            let mut faces = Vec::new();
            for f in nums {
                let f = f?;
                faces.push(u32::try_from(f).map_err(|_| {
                    Error::new(ErrorKind::Parse(format!("face {f} is too large"))).with_line(no + 1)
                })?);
            }
            let value = b.len() as f64;
            b.push(dim, &faces, value)
                .map_err(|e| e.with_line(no + 1))?;
        }
        Ok(b.build())
    }
}

/// Builds a [`BoundaryMatrix`] column by column, checking each one.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    m: BoundaryMatrix,
}

impl Default for BoundaryMatrix {
    fn default() -> Self {
        BoundaryMatrix {
            dims: Vec::new(),
            offsets: vec![0],
            rows: Vec::new(),
            values: Vec::new(),
        }
    }
}

impl Builder {
    /// A builder with room for `columns` columns and `entries` faces in all.
    pub fn with_capacity(columns: usize, entries: usize) -> Builder {
        let mut m = BoundaryMatrix::default();
        m.dims.reserve(columns);
        m.offsets.reserve(columns);
        m.values.reserve(columns);
        m.rows.reserve(entries);
        Builder { m }
    }

    /// Columns pushed so far.
    pub fn len(&self) -> usize {
        self.m.len()
    }

    /// True when no column was pushed.
    pub fn is_empty(&self) -> bool {
        self.m.is_empty()
    }

    /// Appends a column of dimension `dim` with strictly increasing `faces` and filtration
    /// `value`. Errors (leaving the builder unchanged) as [`BoundaryMatrix::new`] would.
    pub fn push(&mut self, dim: u8, faces: &[u32], value: f64) -> Result<(), Error> {
        let k = self.m.len();
        if k >= MAX_COLUMNS {
            return Err(ErrorKind::TooLarge {
                len: k + 1,
                limit: MAX_COLUMNS,
            }
            .into());
        }
        self.m.dims.push(dim);
        self.m.rows.extend_from_slice(faces);
        self.m.offsets.push(self.m.rows.len());
        self.m.values.push(value);
        if let Err(e) = self.m.check_column(k) {
            self.m.dims.pop();
            self.m.offsets.pop();
            self.m.values.pop();
            self.m.rows.truncate(self.m.offsets[k]);
            return Err(e);
        }
        Ok(())
    }

    /// The matrix.
    pub fn build(self) -> BoundaryMatrix {
        self.m
    }
}
