//! Table of contents of meshfit's integration tests. Add a module per topic; try not to add
//! more topics.

/// Shapes, fixtures, measurements.
mod util;

/// Circles and ellipses over the whole range of cell sizes: nodes on the curve, area
/// converging at second order, quality.
mod convergence;
