//! Generic phase-plane minimum-time solver (Section 4.1 of the paper, docs/algorithm.md).
//!
//! A problem is a path parameter `s in [0, 1]` and, at every `s`, the convex polygon of
//! admissible `(a, b) = (sddot, sdot^2)` (a [`RegionField`]). The solvers find the fastest
//! motion along the path for given end conditions ([`Boundary`], periodic by default), or
//! say where and why none exists ([`Infeasible`]). A motion that no constraint limits (its
//! solution reaches the artificial bounds of the regions) is reported as [`Unbounded`]
//! rather than answered with numbers of the box. Nothing here is specific to any one system.
//!
//! - [`solve`]: numerical integration (NI) of `db/ds = 2 a` with the paper's Steps 1-6: the
//!   critical points of the NFB, the switching curve and the profile ([`PhasePlane`],
//!   [`MinimumTimeProfile`]).
//! - [`solve_reachability`]: a second, independent solver, TOPP-RA-style controllable sets on
//!   a grid ([`ReachabilityProfile`]).
//!
//! The regions come from the [`polygon`] crate (re-exported, so that this crate is the only
//! dependency a user needs): linear constraints `lo <= c a + d b + e <= hi` in a
//! [`polygon::SerialRows`], or a [`polygon::ParallelRows`] family, turned into a
//! [`polygon::Region`]. The [`fields`] adapters build a field from a closure
//! ([`fields::FnField`]) or from serial rows ([`fields::SerialRowsField`]); a field may fail
//! ([`RegionField::Error`]), and the solvers then return its error as the source of
//! [`SolveError::Field`]. The [`prelude`] imports what a field and a solve need.
//!
//! A solved profile has a dense output ([`MinimumTimeProfile::dense`], a [`DenseProfile`]):
//! `sdot`, `sddot` and `t` at any `s` by the solver's own cubic Hermite interpolant, `s(t)`,
//! and resampling at a time step. [`control_acceleration`] and [`rk4_step`] are the
//! integrator's right-hand side and step ([`integrate_control`] over a field), for
//! re-integrating a profile between its samples with the solver's scheme.
//!
//! The examples in `crates/stride-phase/examples/` solve a point mass, a pendulum under a
//! torque limit and a two-link arm, each against an independent reference.

mod boundary;
mod branch;
mod critical;
mod dense;
mod envelope;
mod error;
mod extremal;
mod field;
pub mod fields;
mod grid;
mod infeasible;
mod integrate;
mod nfb;
mod profile;
mod reach;
mod reach_time;
mod root;
mod search;
mod solver;
mod unbounded;

pub use stride_polygon as polygon;

pub use boundary::Boundary;
pub use branch::{Branch, BranchNode, BranchRole, Control, Termination};
pub use critical::{CriticalKind, CriticalPoint};
pub use dense::{DenseError, DenseProfile, DenseSample, HermiteInterval, Knot, MAX_RESAMPLED};
pub use error::SolveError;
pub use extremal::{control_acceleration, integrate_control, rk4_step, Acceleration, Rk4Options};
pub use field::RegionField;
pub use infeasible::{Infeasible, InfeasibleReason};
pub use nfb::NfbSample;
pub use profile::{linear_b_time, ProfileSample, SwitchPoint, GAUSS_LEGENDRE_8};
pub use reach::{solve_reachability, ReachOptions, ReachabilityProfile};
pub use solver::{solve, MinimumTimeProfile, NiOptions, Outcome, PhasePlane};
pub use unbounded::Unbounded;

/// What a field and a solve need, in one import: `use stride_phase::prelude::*;`.
pub mod prelude {
    pub use crate::polygon::{
        Constraints, Method, ParallelRows, Region, RegionBounds, SerialRows, Side,
    };
    pub use crate::{
        solve, solve_reachability, Boundary, DenseProfile, MinimumTimeProfile, NiOptions, Outcome,
        ReachOptions, ReachabilityProfile, RegionField, SolveError,
    };
}
