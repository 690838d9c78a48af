//! Table of contents of quadout's integration tests. Add a module per topic; try not to add
//! more topics.

/// Fixture loading and the `check` helper.
mod util;

/// Extraction, defects and quality of each fixture, as snapshots (data driven).
mod extract;

/// Text formats of each fixture, as snapshots.
mod formats;

/// Every format read back by real readers: meshio (Python) and Gmsh.
mod readback;

/// SVG pictures: vector snapshot and raster for large grids.
mod svg;

/// Properties on random masks: loops count components and holes, split is manifold,
/// resolution leaves no defect.
mod invariants;

/// Targeted behaviour: errors, fill iteration, quality after moving nodes, atomic writes.
mod behaviour;

/// What an output path holds: files replaced atomically, links followed, devices and FIFOs
/// written through, directories refused, stale temporaries removed.
mod atomic;

/// Voxel fixtures, the hex `check` helper, and independent references (homology by ranks
/// over Z/2, a mesh-level manifold check).
mod hexutil;

/// Hex extraction, defects, Betti numbers and quality of each voxel fixture (data driven).
mod hexextract;

/// Properties of hex meshes on random voxel masks: Betti numbers against the labelling and
/// the ranks, the voxel defect rule against the mesh, resolution leaves no defect.
mod hexinvariants;

/// Targeted hex behaviour: errors, node order and sides, split and its fallback, fill choice.
mod hexbehaviour;

/// Every hex format read back by meshio, Gmsh and VTK.
mod hexreadback;
