//! The minimum-time step of a tree robot, solved and certified (docs/own_robot.md).
//!
//! As for the 7-link biped, an `ok` needs three checks: the exact check of the trajectory at
//! every NI sample ([`mod@crate::tree_trajectory`]), the independent check of the exported
//! time series from its rows alone ([`mod@crate::tree_verify`]), and the cross-check of the
//! step time with the reachability solver ([`mod@crate::cross_check`]).

use stride_phase::{solve, Infeasible, NiOptions, Outcome, Unbounded};

use crate::certify::{Check, Status};
use crate::cross_check::{coarse_answer, cross_check, CrossCheck, CrossCheckOptions, NiAnswer};
use crate::error::StepError;
use crate::solve::with_refinement;
use crate::trajectory::ProfilePoint;
use crate::tree_step::TreeStep;
use crate::tree_trajectory::{dense_tree_trajectory, tree_trajectory, with_sides, TreeTrajectory};
use crate::tree_verify::{tree_rows_of, tree_verify};
use crate::verify::{Verification, EXPORT_REFINEMENT};

/// Options of [`solve_tree_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeSolveOptions {
    /// The NI solver's options (its defaults: periodic, `ds = 0.002`).
    pub ni: NiOptions,
    /// Largest admissible relative violation of the exact check (default `1e-6`, as for the
    /// 7-link biped).
    pub exact_bound: f64,
    /// The cross-check's options; `None` skips it.
    pub cross_check: Option<CrossCheckOptions>,
    /// How many times the NI step is halved and the step solved again when the solver
    /// fails or a check fails (default 5, as [`crate::CertifyOptions::refinements`]).
    pub refinements: usize,
}

impl Default for TreeSolveOptions {
    fn default() -> Self {
        TreeSolveOptions {
            ni: NiOptions::default(),
            exact_bound: 1.0e-6,
            cross_check: Some(CrossCheckOptions::default()),
            refinements: 5,
        }
    }
}

/// What the NI solver found, with its explanation when there is no step.
#[derive(Debug, Clone, PartialEq)]
pub enum TreeOutcome {
    /// A step of this time, s.
    Step(f64),
    /// No step: where and why.
    Infeasible(Infeasible),
    /// No constraint limits the step somewhere.
    Unbounded(Unbounded),
}

/// The solved step of a tree robot.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeSolution {
    /// The verdict: `ok` only when every check passes (module documentation).
    pub status: Status,
    /// The NI solver's answer.
    pub outcome: TreeOutcome,
    /// Mean speed `D_s / T`, km/h, of a step.
    pub speed_kmh: Option<f64>,
    /// The trajectory at the NI solver's samples (empty without a step).
    pub trajectory: TreeTrajectory,
    /// The exported time series ([`EXPORT_REFINEMENT`] points per solver interval, at the
    /// times of the profile's interpolant; empty without a step).
    pub export: TreeTrajectory,
    /// The independent check of the export (`None` without a step).
    pub verification: Option<Verification>,
    /// Largest relative residual of the equations of motion and violation of a bound over
    /// the trajectory.
    pub max_violation: (f64, f64),
    /// The cross-check (`None` when skipped).
    pub cross_check: Option<CrossCheck>,
}

/// The NI profile's samples as profile points, with the side at each phase boundary.
fn profile_points(step: &TreeStep, samples: &[stride_phase::ProfileSample]) -> Vec<ProfilePoint> {
    let nodes = samples.iter().map(|p| (p.s, p.b, p.a));
    with_sides(&step.path().breakpoints(), nodes)
}

/// The verdict on a step: the exact check, the independent check, then the cross-check.
fn verdict(
    max_violation: (f64, f64),
    bound: f64,
    verification: Option<&Verification>,
    cross: Option<&CrossCheck>,
) -> Status {
    let exact = max_violation.0 <= bound && max_violation.1 <= bound;
    let failed = |which| Status::CheckFailed { which };
    match (exact, verification.is_some_and(|v| v.passed), cross) {
        (false, _, _) => failed(Check::ExactCheck),
        (true, false, _) => failed(Check::IndependentCheck),
        (true, true, Some(c)) if !c.agrees() => failed(Check::CrossCheck),
        (true, true, Some(_)) => Status::Ok,
        (true, true, None) => Status::NotCertified {
            skipped: Check::CrossCheck,
        },
    }
}

/// Solve the step of `step` with the NI solver, recover and check its trajectory, and
/// cross-check it with the reachability solver (module documentation); where the solver
/// fails or a check fails, again with a finer NI step, as [`crate::solve_step`] does.
///
/// Errors: the step's, where a region cannot be evaluated, and solver failures.
pub fn solve_tree_step(
    step: &TreeStep,
    options: &TreeSolveOptions,
) -> Result<TreeSolution, StepError> {
    with_refinement(
        options.ni,
        options.refinements,
        |ni| solve_once(step, ni, options),
        |sol| matches!(sol.status, Status::CheckFailed { .. }),
    )
}

/// One solve and check of `step` with the NI options `ni`.
fn solve_once(
    step: &TreeStep,
    ni: &NiOptions,
    options: &TreeSolveOptions,
) -> Result<TreeSolution, StepError> {
    let plane = solve(step, ni)?;
    let boundary = ni.boundary;
    let (outcome, ni, trajectory, export) = match plane.outcome {
        Outcome::Feasible(p) => {
            let trajectory = tree_trajectory(step, &profile_points(step, &p.samples))?;
            let export = dense_tree_trajectory(step, &p, EXPORT_REFINEMENT)?;
            let t = p.step_time;
            (TreeOutcome::Step(t), NiAnswer::Step(t), trajectory, export)
        }
        Outcome::Infeasible(i) => (
            TreeOutcome::Infeasible(i),
            NiAnswer::NoStep,
            TreeTrajectory::default(),
            TreeTrajectory::default(),
        ),
        Outcome::Unbounded(u) => (
            TreeOutcome::Unbounded(u),
            NiAnswer::Unbounded,
            TreeTrajectory::default(),
            TreeTrajectory::default(),
        ),
    };
    let verification =
        (!export.samples.is_empty()).then(|| tree_verify(step, &tree_rows_of(&export)));
    let cross = match &options.cross_check {
        Some(o) => {
            let coarse = coarse_answer(step, boundary, ni, o)?;
            Some(cross_check(step, boundary, ni, coarse, o)?)
        }
        None => None,
    };
    let max_violation = trajectory.max_violation();
    let status = match (&outcome, &cross) {
        (TreeOutcome::Step(_), c) => verdict(
            max_violation,
            options.exact_bound,
            verification.as_ref(),
            c.as_ref(),
        ),
        (TreeOutcome::Infeasible(_), Some(c)) if c.agrees() => Status::Infeasible,
        (TreeOutcome::Unbounded(_), Some(c)) if c.agrees() => Status::Unbounded,
        (_, Some(_)) => Status::CheckFailed {
            which: Check::CrossCheck,
        },
        (_, None) => Status::NotCertified {
            skipped: Check::CrossCheck,
        },
    };
    let speed_kmh = match outcome {
        TreeOutcome::Step(t) => Some(3.6 * step.path().step_length() / t),
        _ => None,
    };
    Ok(TreeSolution {
        status,
        outcome,
        speed_kmh,
        trajectory,
        export,
        verification,
        max_violation,
        cross_check: cross,
    })
}
