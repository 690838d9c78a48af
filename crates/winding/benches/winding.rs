//! Benchmarks of `winding`.
fn main() {}
