//! Background grids and the volume fraction of every cell: the cell average of the
//! generalized winding number, computed exactly (closed form) or by sampling as Sculpt does.
//!
//! # Conventions
//! - [`Grid`]: cell `(i, j)` is column `i` from `xmin`, row `j` from `ymin` (y up), linear
//!   index `j * nx + i`; cells are closed boxes computed from the origin, never accumulated.
//! - [`VolumeFractions`] holds raw cell averages of the winding number: overlapping or
//!   duplicated geometry can give values above 1, reversed orientation values below 0.
//!   Nothing is clamped; a cell is *retained* at threshold `t` when its fraction is `>= t`.
//! - Exact and sampled fractions share one API ([`Method`]); results are bit-identical for
//!   any number of rayon threads.
//!
//! # Example
//! ```
//! use glam::DVec2;
//! use vfgrid::{BBox, Grid, Method, VolumeFractions};
//! use winding::Soup;
//!
//! // A triangle covering half of a 2 × 2 box, on a 2 × 2 grid.
//! let ring = vec![DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0), DVec2::ZERO];
//! let (soup, _) = Soup::from_polylines(&[ring])?;
//! let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::splat(2.0)), 2, 2)?;
//! let vf = VolumeFractions::compute(&soup, &grid, Method::Exact)?;
//! const TOLERANCE: f64 = 1e-12;
//! for (got, want) in vf.values().iter().zip([1.0, 0.5, 0.5, 0.0]) {
//!     assert!((got - want).abs() < TOLERANCE);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod chordterm;
mod compute;
mod error;
mod fractions;
mod grid;
pub mod npy;

pub use error::{Error, ErrorKind};
pub use fractions::{Method, OutOfRange, VolumeFractions};
pub use grid::Grid;
pub use winding::BBox;
