//! One biped step assembled from robot and gait, and the step-length sweep.
//!
//! This crate joins the biped (`stride-dynamics`, `stride-gait`) to the generic solvers
//! (`stride-polygon`, `stride-phase`): [`Step`] produces the canonical constraints at any `s`.

pub mod certify;
pub mod cross_check;
pub mod error;
pub mod inspect;
pub mod simulate;
pub mod solve;
pub mod step;
pub mod sweep;
pub mod trajectory;
pub mod verify;

pub use certify::{certify, Certificate, CertifyOptions, Check, Status};
pub use cross_check::{cross_check, CrossCheck, CrossCheckOptions, NiAnswer, Reach};
pub use error::StepError;
pub use inspect::{inspect, Inspection};
pub use simulate::{simulate, Simulation};
pub use solve::{solve_step, BipedField, Solution, SolveOptions, Summary};
pub use step::Step;
pub use sweep::{
    difference, refine, refine_grid, solve_point, sweep, Best, Difference, GridPoint, PointStatus,
    Provenance, Shard, SweepGrid, SweepInputs, SweepPoint, SweepSolver,
};
pub use trajectory::{trajectory, ProfilePoint, Sample, Trajectory};
pub use verify::{dense_trajectory, verify, Profile, SolvedInputs, Verification, VerifyError};
