//! Persistent homology over Z/2 of any filtered complex given as boundary columns, by
//! sparse column reduction (standard and twist), plus a union-find fast path for 2D grids.
//!
//! # Conventions
//! - A filtered complex is a [`BoundaryMatrix`]: column `k` is a cell with a dimension, the
//!   strictly increasing indices of its faces (all smaller than `k`) and a filtration value.
//!   Values are non-decreasing in column order (sublevel: a smaller value enters earlier).
//!   `phom` sees only indices, dimensions and values: it knows nothing of grids.
//! - Indices are `u32` (at most [`matrix::MAX_COLUMNS`] columns) to keep memory lean.
//! - A [`Diagram`] lists intervals `[birth, death)` in filtration units with the cells that
//!   create and destroy them; essential classes never die (`death()` is `None`). Pairs of
//!   zero persistence are counted and left out by default, as GUDHI and CubicalRipser do.
//! - Results are deterministic and do not depend on rayon's thread count.
//!
//! # Algorithms
//! - [`reduce::standard`]: the column algorithm of Edelsbrunner, Letscher and Zomorodian
//!   (doi:10.1007/s00454-002-2885-2), columns left to right.
//! - [`reduce::twist`]: clearing, dimensions descending (Chen and Kerber, *Persistent
//!   homology computation with a twist*, EuroCG 2011), PHAT's default.
//! - Both are generic over the working [`column::Column`]: [`column::VecColumn`] (sorted
//!   `Vec<u32>`) or [`column::BitColumn`] (bit tree on `bitvec`). Finished columns are
//!   stored once, compactly, and found through a pivot lookup table.
//! - [`grid2d`]: union-find for 2D grids (H0 directly, H1 by Alexander duality), identical
//!   to reducing the cubical complex of the grid, in near-linear time after one radix sort.
//!
//! # Example: a filled triangle, then a grid
//! ```
//! use phom::{BoundaryMatrix, Diagram, column::VecColumn, reduce};
//!
//! // Vertices at 0, edges at 1, the triangle's interior at 2 (PHAT's format plus values).
//! let mut b = BoundaryMatrix::builder();
//! for (dim, faces, value) in [
//!     (0, &[][..], 0.0), (0, &[], 0.0), (0, &[], 0.0),
//!     (1, &[0, 1], 1.0), (1, &[1, 2], 1.0), (1, &[0, 2], 1.0),
//!     (2, &[3, 4, 5], 2.0),
//! ] {
//!     b.push(dim, faces, value)?;
//! }
//! let m = b.build();
//! let d = Diagram::from_pairing(&m, &reduce::twist::<VecColumn>(&m));
//! assert_eq!(d.finite(0), vec![(0.0, 1.0), (0.0, 1.0)]);
//! assert_eq!(d.finite(1), vec![(1.0, 2.0)]); // the loop closes at 1, is filled at 2
//! assert_eq!(d.essential(0), vec![0.0]);
//! assert_eq!(d.betti(1.0), vec![1, 1, 0]);
//!
//! // The same loop as a 3 × 3 grid whose centre enters last, by the union-find fast path.
//! let g = phom::grid2d::persistence(3, 3, &[0., 0., 0., 0., 2., 0., 0., 0., 0.])?;
//! assert_eq!(g.finite(1), vec![(0.0, 2.0)]);
//! # Ok::<(), phom::Error>(())
//! ```
#![deny(missing_docs)]

pub mod column;
pub mod diagram;
mod error;
pub mod grid2d;
pub mod grid3d;
pub mod matrix;
pub mod reduce;

pub use diagram::{Diagram, Interval};
pub use error::{Error, ErrorKind};
pub use matrix::{BoundaryMatrix, Builder};
pub use reduce::{Algorithm, Pairing};

use rayon::prelude::*;

/// The index of the first NaN in `values`, by a parallel scan in chunks. (A search item by
/// item, `par_iter().position_first`, consults the other threads' progress at every value:
/// ten times slower on a 4096² grid than reading the grid from disk.)
pub fn first_nan(values: &[f64]) -> Option<usize> {
    const CHUNK: usize = 1 << 14;
    let chunk = values
        .par_chunks(CHUNK)
        .position_first(|c| c.iter().fold(false, |nan, v| nan | v.is_nan()))?;
    let start = chunk * CHUNK;
    values[start..]
        .iter()
        .position(|v| v.is_nan())
        .map(|k| start + k)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_first_nan_is_found_in_any_chunk() {
        let n = 5 << 14;
        for at in [0, 1, (1 << 14) - 1, 1 << 14, (3 << 14) + 5, n - 1] {
            let mut values = vec![0.5; n];
            values[at] = f64::NAN;
            values[n - 1] = f64::NAN; // a later one too
            values[0] = if at == 0 { f64::NAN } else { f64::INFINITY }; // infinity is a value
            assert_eq!(super::first_nan(&values), Some(at), "at {at}");
        }
        assert_eq!(super::first_nan(&vec![0.0; n]), None);
        assert_eq!(super::first_nan(&[]), None);
    }
}
