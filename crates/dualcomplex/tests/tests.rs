//! Tests of `dualcomplex` (and, through it, of `phom` on grids). A table of contents:

// Helpers: seeded grids, flood fill, Euler characteristic, the one `check` helper.
mod util;

// Standard vs twist vs T-construction vs the note's complex vs union-find: same diagrams.
mod equivalence;

// Betti numbers at every threshold against flood fill; b0 − b1 against V − E + F.
mod flood;

// insta snapshots of the fixture grids' diagrams.
mod snapshots;

// Cross-check with GUDHI's CubicalComplex (needs python3 + gudhi; CI requires it).
mod gudhi;

// Bad input is an error, never a panic.
mod errors;

// 3D: helpers, and the fast path against the reductions, flood fill, summaries.
mod util3;
mod volume;

// 3D cross-check with GUDHI and CubicalRipser (T- and V-constructions).
mod peers3;

// Threshold ranges, Betti numbers at many thresholds, most persistent, clamping.
mod summary;
