//! 3D background grids and the volume fraction of every cell: the cell average of the
//! generalized winding number of a triangle soup, exact or sampled; 3D `.npy` grids and
//! segmented images.
//!
//! # Conventions
//! - [`Grid3`]: cell `(i, j, k)` ↔ index `(k·ny + j)·nx + i` (x fastest, z slowest, z up),
//!   the layout of a C-order numpy array of shape `(nz, ny, nx)`.
//! - [`VolumeFractions3`] holds raw cell averages: overlapping or duplicated geometry gives
//!   values above 1, inside-out pieces values below 0. Nothing is clamped here.
//! - Exact and sampled fractions share one API ([`Method`]); results are bit-identical for
//!   any number of rayon threads.
//!
//! # Tolerance
//! For closed soups [`Method::Exact`] is the clipped volume of surface ∩ cell, exact up to
//! rounding (relative ~1e-15 of the cell volume per triangle piece). For open soups the
//! cap part adds at most [`winding3d::CAP_TOLERANCE`] from its far and Gauss–Legendre
//! parts (a-priori bounds), plus `1e-12` per cap triangle touching or near a cell (half
//! a-priori, half estimated; see [`winding3d::CapIntegrator`]). Exact values within
//! `1e-12` of an integer are rounded to it, so that the cells inside a closed surface are
//! exactly 1 (not 1 ± 1e-16, which would order them by rounding noise in the filtration).
//!
//! # Example
//! ```
//! use glam::DVec3;
//! use vfgrid3d::{Grid3, Method, VolumeFractions3};
//! use winding3d::{BBox3, Soup};
//!
//! // The tetrahedron x, y, z >= 0, x + y + z <= 1 on a 2 × 2 × 2 grid of the unit cube.
//! let (o, x, y, z) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
//! let (soup, _) = Soup::from_triangles(&[[o, y, x], [o, x, z], [o, z, y], [x, y, z]])?;
//! let grid = Grid3::new(BBox3::new(o, DVec3::ONE), 2, 2, 2)?;
//! let vf = VolumeFractions3::compute(&soup, &grid, Method::Exact)?;
//! // The corner cell holds 1/6 − 3·(1/48) + 0 = 1/6 − 1/16 of its volume 1/8... in all:
//! let total: f64 = vf.values().iter().sum::<f64>() * grid.cell_volume();
//! const TOLERANCE: f64 = 1e-14;
//! assert!((total - 1.0 / 6.0).abs() < TOLERANCE);
//! assert!((vf.get(0, 0, 0) - (1.0 / 6.0 - 3.0 / 48.0) * 8.0).abs() < TOLERANCE);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod compute;
mod error;
mod fractions;
mod grid;
pub mod npy;

pub use error::{Error, ErrorKind};
pub use fractions::{Method, OutOfRange3, VolumeFractions3};
pub use grid::{Grid3, MAX_CELLS};
pub use winding3d::BBox3;
