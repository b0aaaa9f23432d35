//! The `solve`, `verify`, `sweep`, `merge` and `index` commands: file input and output
//! around the library calls.

mod index;
mod solve;
mod sweep;
mod verify;

pub use index::index;
pub use solve::solve;
pub use sweep::{merge, sweep, SweepArgs};
pub use verify::{verify_dir, VerificationFailed};
