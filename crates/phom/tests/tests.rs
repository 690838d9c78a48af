//! Tests of `phom`. A table of contents:

// Every (reduction × column) combination agrees on random filtered complexes.
mod differential;

// Known spaces (sphere, torus, PHAT ASCII fixtures) have their known Betti numbers.
mod spaces;

// The union-find grid path against the reduction of the cubical complex.
mod grid;

// The tiled union-find against the untiled reference, tile sizes down to one cell.
mod tiled;

// The 3D fast path against the reduction of the cubical complex of the array.
mod grid3d;

// Bad matrices and grids are errors, never panics.
mod errors;
