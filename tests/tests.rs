//! Integration tests of the `vfmesh` binary and pipeline. One module per topic.

// Helpers: the binary, fixtures, scratch directories, JSON, peers.
mod util;

// Running the CLI on fixtures and on bad input.
mod cli;
// Predictions from the diagram against meshes, --betti and --keep, on every input format.
mod pipeline;
// One test per reported problem, named after its issue and item.
mod regression;
// ARCHITECTURE.md kept true: every source file named, every named path real.
mod tidy;
// The hostile corpus of fixtures/hostile/: each case's stated outcome.
mod hostile;
// Invariances over random soups (proptest) and byte-identical outputs over thread counts.
mod properties;
// `vfmesh report` embeds what `persistence` computes.
mod report;
// Volumetric input: STL/OBJ and 3D .npy through every command, meshes against diagrams.
mod volume;
