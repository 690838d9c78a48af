//! Integration tests of the `vfmesh` binary and pipeline. One module per topic.

// Running the CLI on fixtures and on bad input.
mod cli;
