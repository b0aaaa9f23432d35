//! One biped step assembled from robot and gait, and the step-length sweep.
//!
//! This crate joins the biped (`stride-dynamics`, `stride-gait`) to the generic solvers
//! (`stride-polygon`, `stride-phase`): [`Step`] produces the canonical constraints at any `s`.

pub mod error;
pub mod inspect;
pub mod step;

pub use error::StepError;
pub use inspect::{inspect, Inspection};
pub use step::Step;
