//! Benchmarks: adaptive (placeholder until its issue lands).
fn main() {}
