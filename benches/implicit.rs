//! Benchmarks: implicit (placeholder until its issue lands).
fn main() {}
