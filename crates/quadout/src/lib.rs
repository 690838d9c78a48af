//! The quad mesh of the retained cells of a grid, its defects and quality, and writers for
//! the formats analysts load (VTK, VTU, Gmsh, Abaqus, OBJ, Exodus II) plus SVG pictures.
//!
//! The pipeline ends here: a [`vfgrid::Grid`] and a mask of retained cells (one bit per cell,
//! `mask[j * nx + i]`) become a [`QuadMesh`]; [`resolve_defects`] first drops small
//! components and fills or splits pinch points; [`quality()`] reports what Sculpt reports;
//! the writers stream the mesh to any [`std::io::Write`], and [`write_atomically`] puts the
//! result in a file without ever leaving a truncated one.
//!
//! # Conventions
//! - **Orientation:** y up; every quad is counter-clockwise, nodes `(i, j), (i+1, j),
//!   (i+1, j+1), (i, j+1)` of its cell `(i, j)`. Outer boundary loops run counter-clockwise,
//!   hole loops clockwise (material on the left).
//! - **Numbering:** nodes are the used grid nodes in row-major grid-node order
//!   (`j * (nx + 1) + i`), elements the retained cells in cell order (`j * nx + i`); both
//!   are stable. Ids are 0-based in the API and 1-based in MSH, INP, OBJ and Exodus files,
//!   0-based in VTK and VTU, as each format requires.
//! - **Sides:** local side `s` of an element runs from its node `s` to node `s + 1`
//!   (0 bottom, 1 right, 2 top, 3 left); Exodus and Abaqus call it `s + 1`.
//! - **Sets:** side set and node set `outer` (every outer loop) and `hole_<k>` (one per
//!   hole, k from 1), the element block `block_1`.
//! - **Connectivity:** components are those of the union of closed squares (cells touching
//!   at a corner are connected), as in `phom`; see [`defects`].
//!
//! # Example
//!
//! ```
//! use bitvec::prelude::*;
//! use glam::DVec2;
//! use quadout::{DefectOptions, PinchResolution, Format};
//! use vfgrid::{BBox, Grid};
//!
//! // A 3 x 3 grid; the ring around the centre cell is retained.
//! let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::new(3.0, 3.0)), 3, 3)?;
//! let mut mask = bitvec![1; 9];
//! mask.set(grid.cell_index(1, 1), false);
//! let fractions = vec![0.9; 9];
//!
//! let options = DefectOptions { pinches: PinchResolution::Fill, min_component_cells: 2 };
//! let (mesh, report) = quadout::build_mesh(&grid, &mask, Some(&fractions), &options)?;
//! assert_eq!((mesh.num_nodes(), mesh.num_elements()), (16, 8));
//! assert_eq!(report.pinches_found.len(), 0);
//! let names: Vec<String> = mesh.side_sets().into_iter().map(|s| s.name).collect();
//! assert_eq!(names, ["outer", "hole_1"]);
//!
//! let q = quadout::quality(&mesh);
//! const EPS: f64 = 1e-12;
//! assert!((q.min_scaled_jacobian.unwrap() - 1.0).abs() <= EPS);
//!
//! let mut vtu = Vec::new();
//! quadout::write_mesh(&mut vtu, &mesh, Format::Vtu)?;
//! assert!(vtu.starts_with(b"<?xml"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Formats
//! Each writer's module documents the exact version it writes: [`vtk`] (legacy 4.2, ASCII
//! and binary), [`vtu`] (XML `UnstructuredGrid` 1.0), [`msh`] (Gmsh 4.1 ASCII), [`abaqus`]
//! (`.inp`, CPS4/CPE4), [`obj`] (Wavefront), [`exodus`] (Exodus II on netCDF-3 64-bit
//! offset), and [`svg`] for people.
//!
//! # Crate features
//! - `serde`: `Serialize`/`Deserialize` for the reports and mesh metadata types.
#![deny(missing_docs)]

pub mod atomic;
mod b64;
pub mod defects;
mod error;
mod hex;
pub mod hexdefects;
mod mesh;
mod quality;
pub mod svg;
mod write;

pub use atomic::{Staged, write_atomically};
pub use defects::{
    DefectOptions, DefectReport, KeepReport, PinchResolution, Resolved, VoidRegions, build_mesh,
    keep_features, resolve_defects,
};
pub use error::{Error, ErrorKind};
pub use hex::{HEX_CORNERS, HEX_FACES, HexMesh, NonManifoldMode, VoxelGrid};
pub use hexdefects::{
    HexDefectOptions, HexDefectReport, HexResolved, NonManifoldResolution, build_hex_mesh,
    cell_betti3, resolve_hex_defects,
};
pub use mesh::{
    BoundaryLoop, Field, FieldData, LoopKind, MeshParts, NodeSet, PinchMode, QuadMesh, Side,
    SideSet,
};
pub use quality::{QualityReport, hex_quality, hex_scaled_jacobian, quality, scaled_jacobian};
pub use write::{Format, abaqus, exodus, msh, obj, vtk, vtu, write_hex_mesh, write_mesh};
