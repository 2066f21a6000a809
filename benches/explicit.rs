//! Benchmarks: explicit (placeholder until its issue lands).
fn main() {}
