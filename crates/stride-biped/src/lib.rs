//! One biped step: assembled from robot and gait, solved, certified, exported, simulated.
//!
//! This crate joins the biped (`stride-dynamics`, `stride-gait`) to the generic solvers
//! (`stride-polygon`, `stride-phase`): [`Step`] produces the canonical constraints at any
//! `s`, [`solve_step`] solves it with the NI solver and certifies the answer ([`certify()`]:
//! the exact check, the independent check of the exported time series, the cross-check
//! with the reachability solver), and [`simulate()`] runs the exported efforts forward ([`tree_simulate()`] those of
//! any tree robot's trajectory). The
//! sweeps over step length, `s_c` and `mu` are in `stride-sweep`.

pub mod certify;
pub mod cross_check;
pub mod diagnosis;
pub mod error;
pub mod inspect;
pub mod simulate;
pub mod solve;
pub mod step;
pub mod trajectory;
pub mod tree_report;
pub mod tree_simulate;
pub mod tree_solve;
pub mod tree_step;
pub mod tree_trajectory;
pub mod tree_verify;
pub mod verify;

pub use certify::{
    certify, certify_beside, Beside, BesideFn, Certificate, CertifyOptions, Check, Status,
};
pub use cross_check::{cross_check, CrossCheck, CrossCheckOptions, NiAnswer, Reach};
pub use error::StepError;
pub use inspect::{inspect, Inspection};
pub use simulate::{simulate, Simulation};
pub use solve::{
    screened_speed, solve_step, solve_step_beside, solve_uncertified, BipedField, Solution,
    SolveOptions, Summary,
};
pub use step::Step;
pub use trajectory::{trajectory, ProfilePoint, Sample, Trajectory};
pub use tree_simulate::{
    tree_simulate, LeastNormalForce, TreeSimulateOptions, TreeSimulatedSample, TreeSimulation,
};
pub use tree_solve::{solve_tree_step, TreeOutcome, TreeSolution, TreeSolveOptions};
pub use tree_step::{TreeStep, TreeStepInputs};
pub use tree_trajectory::{dense_tree_trajectory, tree_trajectory, TreeSample, TreeTrajectory};
pub use tree_verify::{
    read_trajectory_csv, trajectory_layout, tree_rows_of, tree_verify, TrajectoryColumn, TreeRow,
};
pub use verify::{
    dense_trajectory, verify, KnotTerms, Profile, SolvedGait, SolvedInputs, Verification,
    VerifyError,
};

/// The examples of the crate's README, compiled as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
