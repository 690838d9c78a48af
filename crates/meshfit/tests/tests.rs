//! Table of contents of meshfit's integration tests. Add a module per topic; try not to add
//! more topics.

/// Shapes, fixtures, measurements.
mod util;

/// Circles and ellipses over the whole range of cell sizes: nodes on the curve, area
/// converging at second order, quality.
mod convergence;

/// The real fixtures: glyphs at the clean topology, messy Chesapeake.
mod fixtures;

/// Projection where a kept cell sticks out by more than half its width.
mod projection;

/// The interfaces against the direct winding-number sum and known shapes.
mod interface;

/// The guarantees on random inputs, threads, and fraction-grid inputs.
mod guarantees;

/// Fitted meshes read back by meshio and Gmsh.
mod readback;

/// Reports of small fits, as snapshots.
mod snapshots;
