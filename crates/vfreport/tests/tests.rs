//! Tests of `vfreport`. A table of contents:

// Fixture reports (real geometry through winding and vfgrid) and the expectations helpers.
mod util;

// The embedded data decoded back in Rust against the library's fractions, diagram, ranges
// and curves; a snapshot of a small report's JSON part; options and errors.
mod embed;

// The 3D report's embedded data decoded back against VfDiagram3 (betti, ranges, widest
// ranges) on the solid fixtures; its errors.
mod volume;

// The file is self-contained: no reference to anything outside it.
mod selfcontained;

// The page in Debian's chromium (Playwright, network blocked): live (b0, b1), kept cells,
// highlights, targets, command, timing; needs node + chromium (CI requires them).
mod browser;
