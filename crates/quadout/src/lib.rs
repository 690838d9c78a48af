//! The quad mesh of the retained cells of a grid (and the hex mesh of the retained voxels of
//! a 3D grid), its defects and quality, and writers for the formats analysts load (VTK, VTU,
//! Gmsh, Abaqus, OBJ, Exodus II) plus SVG pictures.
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
//! # Three dimensions: HEX8 meshes of voxels
//! A 3D grid of voxels ([`VoxelGrid`]: origin, voxel size, `nx × ny × nz`) and a mask of
//! retained voxels become a [`HexMesh`]; [`resolve_hex_defects`] drops small components and
//! keeps, fills or splits non-manifold edges and vertices; [`hex_quality`] reports the
//! scaled Jacobian; [`HexMesh::betti`] gives `[b0, b1, b2]` from the mesh itself, to check
//! against [`cell_betti3`] of the mask (what a persistence diagram predicts).
//!
//! - **Indexing:** z up, rows from the bottom. Voxel `(i, j, k)` has index
//!   `(k * ny + j) * nx + i` and spans `origin + cell * (i, j, k)` to `origin + cell *
//!   (i + 1, j + 1, k + 1)`; grid node `(i, j, k)` has index `(k * (ny + 1) + j) * (nx + 1)
//!   + i`. Mask, per-voxel fields and per-node fields use these indices.
//! - **Numbering:** nodes are the used grid nodes in grid-node order (copies of a split node
//!   follow each other), elements the retained voxels in voxel order; provenance:
//!   [`HexMesh::element_voxels`], [`HexMesh::node_grid_indices`].
//! - **Node order** ([`HEX_CORNERS`]): the bottom face counter-clockwise seen from above,
//!   `(i, j, k), (i+1, j, k), (i+1, j+1, k), (i, j+1, k)`, then the same at `k + 1`: the order
//!   of VTK's hexahedron, Exodus's and Gmsh's HEX8 and Abaqus's C3D8.
//! - **Sides** ([`HEX_FACES`]): local face `s` in `0..6` is Exodus side `s + 1`: 1 = nodes
//!   1, 2, 6, 5 (−y); 2 = 2, 3, 7, 6 (+x); 3 = 3, 4, 8, 7 (+y); 4 = 1, 5, 8, 4 (−x); 5 = 1, 4,
//!   3, 2 (−z); 6 = 5, 6, 7, 8 (+z), each ordered with its normal pointing out of the element.
//!   Abaqus numbers the same faces differently (see [`abaqus`]).
//! - **Sets:** side set and node set `outer` (faces bounding the void connected to the
//!   outside) and `cavity_<k>` (one per enclosed void region, void voxels 6-connected),
//!   the element block `block_1`.
//! - **Connectivity and defects:** retained voxels are closed cubes (26-connected), void is
//!   6-connected; the rules for non-manifold edges and vertices are in [`hexdefects`].
//!
//! ```
//! use bitvec::prelude::*;
//! use glam::DVec3;
//! use quadout::{Format, HexDefectOptions, NonManifoldResolution, VoxelGrid};
//!
//! // A 3 × 3 × 3 block with its centre voxel void: one cavity.
//! let grid = VoxelGrid::new(DVec3::ZERO, DVec3::ONE, 3, 3, 3)?;
//! let mut mask = bitvec![1; 27];
//! mask.set(grid.voxel_index(1, 1, 1), false);
//! assert_eq!(quadout::cell_betti3(&grid, &mask)?, [1, 0, 1]);
//!
//! let options = HexDefectOptions {
//!     nonmanifold: NonManifoldResolution::Split,
//!     min_component_voxels: 2,
//! };
//! let (mesh, report) = quadout::build_hex_mesh(&grid, &mask, None, &options)?;
//! assert_eq!((mesh.num_nodes(), mesh.num_elements()), (64, 26));
//! assert!(report.edges_found.is_empty() && report.vertices_found.is_empty());
//! assert_eq!(mesh.betti(), [1, 0, 1]);
//! let names: Vec<String> = mesh.side_sets().into_iter().map(|s| s.name).collect();
//! assert_eq!(names, ["outer", "cavity_1"]);
//!
//! const EPS: f64 = 1e-12;
//! let q = quadout::hex_quality(&mesh);
//! assert!((q.min_scaled_jacobian.unwrap() - 1.0).abs() <= EPS);
//!
//! let mut exo = Vec::new();
//! quadout::write_hex_mesh(&mut exo, &mesh, Format::Exodus)?;
//! assert!(exo.starts_with(b"CDF\x02"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Formats
//! Each writer's module documents the exact version it writes: [`vtk`] (legacy 4.2, ASCII
//! and binary), [`vtu`] (XML `UnstructuredGrid` 1.0), [`msh`] (Gmsh 4.1 ASCII), [`abaqus`]
//! (`.inp`, CPS4/CPE4), [`obj`] (Wavefront), [`exodus`] (Exodus II on netCDF-3 64-bit
//! offset), and [`svg`] for people. Hex meshes go to the same formats
//! ([`write_hex_mesh`], or each module's `write_hex`): VTK cell type 12, VTU cell type 12,
//! Exodus `HEX8`, Abaqus `C3D8`/`C3D8R`, MSH 8-node hexahedra (type 5) with the side sets as
//! physical surface groups of quads (type 3). OBJ holds no volume elements:
//! [`write_hex_mesh`] refuses it with [`ErrorKind::Unsupported`], and
//! [`obj::write_hex_boundary`] writes the boundary surface when that is wanted.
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
    HexDefectOptions, HexDefectReport, HexResolved, KeepReport3, NonManifoldResolution,
    build_hex_mesh, cell_betti3, keep_features3, resolve_hex_defects,
};
pub use mesh::{
    BoundaryLoop, Field, FieldData, LoopKind, MeshParts, NodeSet, PinchMode, QuadMesh, Side,
    SideSet,
};
pub use quality::{QualityReport, hex_quality, hex_scaled_jacobian, quality, scaled_jacobian};
pub use write::{Format, abaqus, exodus, msh, obj, vtk, vtu, write_hex_mesh, write_mesh};
