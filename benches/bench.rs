//! `cargo bench`: timings of the heavy paths (G-code generation, laser files, shell solve).
fn main() {}
