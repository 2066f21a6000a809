//! Benchmarks: particles (placeholder until its issue lands).
fn main() {}
