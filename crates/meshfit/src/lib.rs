//! Meshes that follow the geometry: the quad mesh of the retained cells of a grid, its
//! boundary projected onto the material interface, pillowed and smoothed to a guaranteed
//! quality, with the topology of the chosen cells kept.
//!
//! `quadout` meshes the retained cells as they are, a staircase. [`fit`] turns that mesh
//! into one an analyst would run, as Sculpt does after choosing its cells: a layer of
//! elements along the boundary (pillowing), boundary nodes on the interface (with corners
//! kept, every boundary side split in three), smoothing until every element passes a
//! scaled-Jacobian target. The interface is
//! the level set `w = ½` of the generalized winding number of the input soup
//! ([`SoupInterface`]) or, for a fraction grid without geometry, the one reconstructed from
//! the fractions ([`FractionInterface`]).
//!
//! # Guarantees
//! Every mesh [`fit`] returns has every element strictly convex and counter-clockwise
//! (every corner's orientation positive by exact predicate, scaled Jacobian > 0), an
//! embedded boundary (no two boundary edges meet except consecutive ones at their shared
//! node; pinch wedges apart; no component inside another), and the Betti numbers of the
//! cells it was fitted to. Where smoothing cannot give that, nodes move back toward their
//! staircase positions (nodes added on split sides toward their side's chord) and the
//! report says which; the fully relaxed mesh (the pillowed staircase, refined or not)
//! always qualifies. Quality targets are targets: elements below are reported
//! with their position and shortfall.
//!
//! # Conventions
//! - y up; elements counter-clockwise; loops with the material on the left (outer loops
//!   counter-clockwise, holes clockwise), as in `quadout`.
//! - Level functions are positive inside the material, negative outside, zero on the
//!   interface ([`Interface::level`]).
//! - Lengths relative to "the cell" use the grid's cell size `(hx, hy)`; the projection
//!   radius is the cell diagonal `|(hx, hy)|` (`h√2` for square cells).
//! - Node and element numbering: the staircase's nodes and elements keep their ids; with
//!   the boundary refinement, the nodes and elements of the cells' templates follow them
//!   (cell by cell; a refined cell's first template element keeps the cell's element id);
//!   pillow copies follow all these nodes (by node, then wedge), pillow elements follow
//!   the elements (loop by loop, side by side). Provenance (the grid node of every node,
//!   the grid cell of every element) is the staircase's; a template node comes from the
//!   grid node of its cell's nearest corner.
//! - Results do not depend on the number of rayon threads.
//!
//! # Example
//! ```
//! use glam::DVec2;
//! use meshfit::{FitOptions, Interface, SoupInterface};
//! use quadout::DefectOptions;
//! use vfgrid::{BBox, Grid, Method, VolumeFractions};
//! use winding::Soup;
//!
//! // A circle of radius 1 as a 1024-gon, on a 24 x 24 grid.
//! let ring: Vec<DVec2> = (0..=1024)
//!     .map(|k| DVec2::from_angle(k as f64 * std::f64::consts::TAU / 1024.0))
//!     .collect();
//! let (soup, _) = Soup::from_polylines(&[ring])?;
//! let grid = Grid::new(BBox::new(DVec2::splat(-1.2), DVec2::splat(1.2)), 24, 24)?;
//! let vf = VolumeFractions::compute(&soup, &grid, Method::Exact)?;
//! let mask: bitvec::vec::BitVec = vf.values().iter().map(|&f| f >= 0.5).collect();
//! let (staircase, _) =
//!     quadout::build_mesh(&grid, &mask, Some(vf.values()), &DefectOptions::default())?;
//!
//! let interface = SoupInterface::new(&soup, &grid);
//! let exact_area = vf.values().iter().sum::<f64>() * grid.cell_area();
//! let options = FitOptions { exact_area: Some(exact_area), ..FitOptions::default() };
//! let fitted = meshfit::fit(&staircase, &interface, &options)?;
//!
//! let report = &fitted.report;
//! assert!(report.quality.min_scaled_jacobian.unwrap() >= 0.5);
//! assert_eq!(report.betti, [1, 0]);
//! const ON_CURVE: f64 = 1e-9 * 0.1; // relative to the cell size 0.1
//! assert!(report.boundary.max_distance <= ON_CURVE);
//! assert!(report.area.relative_error.unwrap().abs() < 5e-3);
//! // Writers take the fitted mesh like any other.
//! let mut vtu = Vec::new();
//! quadout::write_mesh(&mut vtu, &fitted.mesh, quadout::Format::Vtu)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Crate features
//! - `serde`: `Serialize`/`Deserialize` for the options and reports.
#![deny(missing_docs)]

mod check;
mod error;
mod fit;
mod index;
pub mod interface;
mod project;
mod refine;
mod report;
mod smooth;
mod topology;

pub use error::{Error, ErrorKind};
pub use fit::{FitOptions, Fitted, fit};
pub use interface::{Corner, Crossing, FractionInterface, Interface, SoupInterface};
pub use report::{AreaReport, BoundaryReport, FitReport, Hausdorff, NodeNote, Quality, Shortfall};
