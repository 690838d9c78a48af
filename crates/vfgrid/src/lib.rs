//! Background grids and the volume fraction of every cell: the cell average of the
//! generalized winding number, computed exactly (closed form) or by sampling as Sculpt does.
//!
//! See [`Grid`] for indexing conventions and [`VolumeFractions`] for what the values mean.

mod error;
mod fractions;
mod grid;

pub use error::{Error, ErrorKind};
pub use fractions::{Method, VolumeFractions};
pub use grid::Grid;
pub use winding::BBox;
