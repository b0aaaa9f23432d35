//! Generic phase-plane minimum-time solver (Section 4.1 of the paper, docs/algorithm.md): given the
//! admissible region in the `(a, b) = (sddot, sdot^2)` plane at any path parameter
//! ([`RegionField`]), find the critical points of the NFB, the switching curve, and the
//! fastest step for given end conditions ([`Boundary`], periodic by default), or say where
//! and why no step exists ([`Infeasible`]). A second, independent solver ([`reach`]) does the
//! same by reachability analysis. Knows nothing about bipeds. A step that no constraint
//! limits (its solution reaches the bounds of the regions) is reported as [`Unbounded`]
//! rather than answered with numbers of the artificial box.
//!
//! - [`solve`]: numerical integration (NI) of `db/ds = 2 a` with the paper's Steps 1-6.
//! - [`solve_reachability`]: TOPP-RA-style controllable sets on a grid.

pub mod boundary;
pub mod branch;
pub mod critical;
mod envelope;
pub mod error;
pub mod field;
mod grid;
pub mod infeasible;
mod integrate;
pub mod nfb;
pub mod profile;
pub mod reach;
mod root;
pub mod solver;
pub mod unbounded;

pub use boundary::Boundary;
pub use branch::{Branch, BranchNode, BranchRole, Control, Termination};
pub use critical::{CriticalKind, CriticalPoint};
pub use error::SolveError;
pub use field::RegionField;
pub use infeasible::{Infeasible, InfeasibleReason};
pub use nfb::NfbSample;
pub use profile::{linear_b_time, ProfileSample, SwitchPoint, GAUSS_LEGENDRE_8};
pub use reach::{solve_reachability, ReachOptions, ReachabilityProfile};
pub use solver::{solve, MinimumTimeProfile, NiOptions, Outcome, PhasePlane};
pub use unbounded::Unbounded;
