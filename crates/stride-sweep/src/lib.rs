//! Sweeps of a biped step over a grid of step length `D_s` (x `s_c` x `mu`): every point
//! solved and certified by `stride-biped` in parallel with `rayon`, or marked with its
//! reason; the fastest and the longest certified step refined to 1 mm; and the provenance
//! that lets a resumed or merged sweep refuse points of other inputs.

pub mod sweep;

pub use sweep::{
    difference, refine, refine_grid, solve_point, sweep, Best, Difference, GridPoint, PointStatus,
    Provenance, Shard, SweepGrid, SweepInputs, SweepPoint, SweepSolver,
};
