//! Sweeps of a biped step over a grid of step length `D_s` (x `s_c` x `mu`): every point
//! solved and certified by `stride-biped` in parallel with `rayon`, or marked with its
//! reason; the fastest and the longest certified step refined to 1 mm; the records of a
//! sweep folder with the provenance that lets a resumed or merged sweep refuse points of
//! other inputs; the merge of shards; the sweep of a tree robot over knot gait files x
//! `mu` ([`tree_sweep()`]); and the fastest gait within bounds over the step
//! length, `s_c` and the walking pattern's keys ([`optimize`]).

pub mod error;
pub mod log;
pub mod merge;
pub mod optimize;
pub mod sweep;
pub mod tree_sweep;

pub use error::{OptimizeError, SweepError};
pub use log::{
    keep_in, log_text, resumable, sort_points, SkippedLine, SweepLog, SweepResult, LOG_FILE,
};
pub use merge::{check_shards, merge_shards, Merged, ShardLog};
pub use sweep::{
    difference, point_of, refine, refine_grid, solve_gait, solve_point, sweep, Best, Difference,
    GridPoint, PointStatus, Provenance, Shard, SweepGrid, SweepInputs, SweepPoint, SweepSolver,
    MAX_COUNT, MAX_POINTS, MAX_THREADS,
};
pub use tree_sweep::{
    tree_sweep, SweptGait, TreeGridPoint, TreeSweep, TreeSweepError, TreeSweepPoint,
    TreeSweepResult,
};

/// The examples of the crate's README, compiled as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
