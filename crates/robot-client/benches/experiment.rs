//! The whole-experiment benchmark (being written).
fn main() {}
