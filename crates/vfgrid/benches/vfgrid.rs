//! Benchmarks of `vfgrid`.
fn main() {}
