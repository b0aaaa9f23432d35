//! Placeholder until the solve benchmark lands.
fn main() {}
