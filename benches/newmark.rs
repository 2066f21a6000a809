//! Benchmarks: newmark (placeholder until its issue lands).
fn main() {}
