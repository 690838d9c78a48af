//! Cells ordered by volume fraction, highest first.

use rayon::prelude::*;

use crate::{Error, ErrorKind};

/// The note's order of cells: ordinal 1 is the highest volume fraction, and cells with equal
/// fractions share an ordinal (so ordinals run `1..=levels().len()`).
///
/// The cell with ordinal `k` is retained at threshold `t` iff its fraction `>= t`; all cells
/// with ordinal `<= k` are retained at `t = fraction(k)`. Fractions are compared exactly (no
/// `1 − f` rounding); `-0.0` equals `0.0`; infinite fractions are allowed, NaN is an error.
#[derive(Clone, Debug, PartialEq)]
pub struct Ordinals {
    nx: usize,
    ny: usize,
    ordinal: Vec<u32>,
    levels: Vec<f64>,
}

/// Maps an f64 (not NaN, not -0.0) to a u64 with the same order.
#[inline]
pub(crate) fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// Cells of a grid whose complex is built (16 simplices per cell must have `u32` indices).
pub(crate) const COMPLEX_CELLS: usize = u32::MAX as usize / 16;

/// Cells of a grid on the union-find path (its framed `u32` indices; `phom::grid2d` checks
/// the frame exactly).
pub(crate) const UNION_FIND_CELLS: usize = u32::MAX as usize - 1;

pub(crate) fn check_grid(
    nx: usize,
    ny: usize,
    fractions: &[f64],
    limit: usize,
) -> Result<(), Error> {
    check_shape(nx, ny, fractions, limit)?;
    check_not_nan(fractions)
}

/// NaN is an error naming the first such cell. The union-find path leaves this to
/// `phom::grid2d`, which finds NaN while it reads the values anyway.
pub(crate) fn check_not_nan(fractions: &[f64]) -> Result<(), Error> {
    if let Some(cell) = phom::first_nan(fractions) {
        return Err(ErrorKind::NotANumber { cell }.into());
    }
    Ok(())
}

/// [`check_grid`] without the NaN scan.
pub(crate) fn check_shape(
    nx: usize,
    ny: usize,
    fractions: &[f64],
    limit: usize,
) -> Result<(), Error> {
    let n = nx.checked_mul(ny);
    if nx == 0 || ny == 0 || n != Some(fractions.len()) {
        return Err(ErrorKind::ShapeMismatch {
            nx,
            ny,
            found: fractions.len(),
        }
        .into());
    }
    if fractions.len() >= limit {
        return Err(ErrorKind::TooLarge {
            len: fractions.len(),
            limit,
        }
        .into());
    }
    Ok(())
}

impl Ordinals {
    /// Orders the `nx × ny` fractions (row-major, `j * nx + i`).
    ///
    /// Errors when the count is not `nx * ny` (or zero), a fraction is NaN, or the grid is too
    /// large for the complexes' `u32` indices.
    pub fn new(nx: usize, ny: usize, fractions: &[f64]) -> Result<Ordinals, Error> {
        check_grid(nx, ny, fractions, COMPLEX_CELLS)?;
        let mut keys: Vec<u128> = fractions
            .par_iter()
            .enumerate()
            .map(|(i, &v)| ((ordered_bits(-v + 0.0) as u128) << 32) | i as u128)
            .collect();
        keys.par_sort_unstable();
        let mut ordinal = vec![0u32; fractions.len()];
        let mut levels = Vec::new();
        let mut last = None;
        for &k in &keys {
            let bits = (k >> 32) as u64;
            let cell = k as u32 as usize;
            if last != Some(bits) {
                last = Some(bits);
                levels.push(fractions[cell] + 0.0);
            }
            ordinal[cell] = levels.len() as u32;
        }
        Ok(Ordinals {
            nx,
            ny,
            ordinal,
            levels,
        })
    }

    /// Orders the fractions of a [`vfgrid::VolumeFractions`].
    pub fn from_fractions(vf: &vfgrid::VolumeFractions) -> Result<Ordinals, Error> {
        Ordinals::new(vf.grid().nx(), vf.grid().ny(), vf.values())
    }

    /// Cell columns.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Cell rows.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.ordinal.len()
    }

    /// Never true: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        self.ordinal.is_empty()
    }

    /// Ordinal of the cell with linear index `cell` (1 = highest fraction).
    pub fn ordinal(&self, cell: usize) -> u32 {
        self.ordinal[cell]
    }

    /// All ordinals, row-major.
    pub fn ordinals(&self) -> &[u32] {
        &self.ordinal
    }

    /// The distinct fractions, decreasing: `levels()[k - 1]` is the fraction of ordinal `k`.
    pub fn levels(&self) -> &[f64] {
        &self.levels
    }

    /// The fraction of ordinal `k` (`1 <= k <= levels().len()`).
    pub fn fraction(&self, k: u32) -> f64 {
        self.levels[k as usize - 1]
    }

    /// The largest ordinal retained at threshold `t` (0 when no cell is).
    pub fn ordinal_at(&self, t: f64) -> u32 {
        self.levels.partition_point(|&f| f >= t) as u32
    }
}
