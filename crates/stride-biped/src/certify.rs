//! The certification of a solved step: an `ok` is true only when every check passes.
//!
//! Three checks, each independent of the solver's own bookkeeping:
//! - the exact check: the equations of motion and every inequality at the solver's samples
//!   with the recovered efforts ([`mod@crate::trajectory`]), within [`CertifyOptions::exact_bound`];
//! - the independent check: the exported time series ([`dense_trajectory`]) checked from its
//!   rows alone by [`verify`], the certificate `stride verify` gives;
//! - the cross-check: the reachability solver refined until its grid error is below the
//!   agreement bound, within it of the NI solver ([`mod@crate::cross_check`]).

use std::fmt;

use serde::{Deserialize, Serialize};
use stride_phase::Boundary;

use crate::cross_check::{coarse_answer, cross_check, CrossCheck, CrossCheckOptions, NiAnswer};
use crate::error::StepError;
use crate::solve::{BipedField, MaxViolation, Solution};
use crate::step::Step;
use crate::trajectory::Trajectory;
use crate::verify::{dense_trajectory, verify, Profile, Verification, EXPORT_REFINEMENT};

/// One of the checks a solved step must pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// The exact check at the solver's samples.
    ExactCheck,
    /// The export of the time series (it could not be written).
    Export,
    /// The independent check of the exported time series (`stride verify`'s).
    IndependentCheck,
    /// The cross-check with the reachability solver.
    CrossCheck,
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Check::ExactCheck => "exact check",
            Check::Export => "export",
            Check::IndependentCheck => "independent check",
            Check::CrossCheck => "cross-check",
        })
    }
}

/// The status of a solved step. In JSON: `"ok"`, `"infeasible"`, `{"check_failed":
/// {"which": "exact_check"}}`, `{"not_certified": {"skipped": "cross_check"}}`.
///
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A step exists and every check certifies it.
    Ok,
    /// A step was found but a check does not certify it (the first that fails, in the
    /// order exact check, export, independent check, cross-check).
    CheckFailed {
        /// The check that failed.
        which: Check,
    },
    /// A step was found and passed the checks that ran, but one was not run on request.
    NotCertified {
        /// The check that was not run.
        skipped: Check,
    },
    /// No step exists (the reason is in the summary); confirmed by the cross-check.
    Infeasible,
    /// No constraint limits the speed or the time of the step somewhere (where and in which
    /// direction are in the summary); confirmed by the cross-check.
    Unbounded,
}

impl Status {
    /// Whether the step is certified.
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("ok"),
            Status::CheckFailed { which } => write!(f, "check failed: {which}"),
            Status::NotCertified { skipped } => write!(f, "not certified ({skipped} not run)"),
            Status::Infeasible => f.write_str("infeasible"),
            Status::Unbounded => f.write_str("unbounded"),
        }
    }
}

/// Options of the certification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifyOptions {
    /// Largest admissible relative violation of the exact check, equations of motion and
    /// inequalities (default `1e-6`, the solver's root-finding tolerance).
    pub exact_bound: f64,
    /// Profile points per solver interval in the exported time series (default
    /// [`EXPORT_REFINEMENT`]).
    pub export_refinement: usize,
    /// The cross-check's options; `None` skips it, and the step is then not certified.
    pub cross_check: Option<CrossCheckOptions>,
    /// How many times [`crate::solve_step`] halves the NI step and solves again when the
    /// solver fails or a check does not certify its answer (default 5: down to a 32nd of
    /// the requested step). The error of the NI solver's nodes, and so of the exported
    /// rows, shrinks with its step; the answer kept is the first one certified, or the
    /// finest one.
    pub refinements: usize,
}

impl Default for CertifyOptions {
    fn default() -> Self {
        CertifyOptions {
            exact_bound: 1.0e-6,
            export_refinement: EXPORT_REFINEMENT,
            cross_check: Some(CrossCheckOptions::default()),
            refinements: 5,
        }
    }
}

/// What the certification found.
#[derive(Debug, Clone)]
pub struct Certificate {
    /// The verdict.
    pub status: Status,
    /// The exported time series (empty when the step is infeasible or the export failed).
    pub export: Trajectory,
    /// Why the export failed, when it did.
    pub export_error: Option<String>,
    /// The independent check of the export (`None` without an export).
    pub verification: Option<Verification>,
    /// The reachability solver's step time on the cross-check's first grid.
    pub reachability_step_time_s: Option<f64>,
    /// The cross-check (`None` when skipped).
    pub cross_check: Option<CrossCheck>,
}

/// Whether the exact check's largest violations are within `bound`.
pub(crate) fn exact_passes(m: Option<&MaxViolation>, bound: f64) -> bool {
    m.is_some_and(|m| m.equations_of_motion <= bound && m.inequalities <= bound)
}

/// Which checks a solution passed.
struct Checks {
    /// What the NI solver found.
    answer: NiAnswer,
    /// The exact check is within its bound.
    exact: bool,
    /// The export succeeded.
    export: bool,
    /// The independent check certifies the export.
    independent: bool,
    /// The cross-check agrees (`None`: not run).
    cross: Option<bool>,
}

impl Checks {
    /// The status: an infeasible step needs the cross-check's agreement only; a feasible one
    /// fails at the first failed check in the order exact, export, independent, cross.
    fn status(&self) -> Status {
        let failed = |which| Status::CheckFailed { which };
        let confirmed = |status| match self.cross {
            Some(false) => failed(Check::CrossCheck),
            _ => status,
        };
        match self.answer {
            NiAnswer::NoStep => return confirmed(Status::Infeasible),
            NiAnswer::Unbounded => return confirmed(Status::Unbounded),
            NiAnswer::Step(_) => {}
        }
        if !self.exact {
            failed(Check::ExactCheck)
        } else if !self.export {
            failed(Check::Export)
        } else if !self.independent {
            failed(Check::IndependentCheck)
        } else {
            match self.cross {
                Some(true) => Status::Ok,
                Some(false) => failed(Check::CrossCheck),
                None => Status::NotCertified {
                    skipped: Check::CrossCheck,
                },
            }
        }
    }
}

/// The reachability solver's step time on its first grid and the cross-check of the NI
/// solver's answer `answer` on `step` with `boundary` (both `None` without cross-check
/// options).
fn reach_cross_check(
    step: &Step,
    boundary: Boundary,
    answer: NiAnswer,
    options: &CertifyOptions,
) -> Result<(Option<f64>, Option<CrossCheck>), StepError> {
    let Some(o) = &options.cross_check else {
        return Ok((None, None));
    };
    let field = BipedField::new(step);
    let solver = StepError::Solver;
    let coarse = coarse_answer(&field, boundary, answer, o).map_err(solver)?;
    let cc = cross_check(&field, boundary, answer, coarse, o).map_err(solver)?;
    Ok((coarse.step_time(), Some(cc)))
}

/// Work on an exported series that runs beside its independent check ([`certify_beside`]),
/// each part called as `part(solution, series)`: `first` at once on the thread that
/// exported the series (the longest part, such as its forward simulation), `then` handed to
/// another thread ahead of the check (such as writing the series), the check following it
/// there, so that the check's parallel parts find the first thread free when `first` ends.
#[derive(Debug, Clone, Copy)]
pub struct Beside<F, G> {
    /// The part started at once.
    pub first: F,
    /// The part handed out ahead of the check.
    pub then: G,
}

/// A part of the work beside the independent check ([`Beside`]).
pub trait BesideFn<R>: Fn(&Solution, &Trajectory) -> R + Sync {}

impl<R, F: Fn(&Solution, &Trajectory) -> R + Sync> BesideFn<R> for F {}

/// No work beside the check.
pub(crate) type Nothing = Beside<fn(&Solution, &Trajectory), fn(&Solution, &Trajectory)>;

/// No work beside the check ([`certify`], [`crate::solve_step`]).
pub(crate) const NOTHING: Nothing = Beside {
    first: |_, _| (),
    then: |_, _| (),
};

/// The export of a solution with its independent check, and what ran beside the check.
struct Exported<R> {
    /// The series (empty on failure).
    export: Trajectory,
    /// Why the export failed, when it did.
    error: Option<String>,
    /// The independent check (`None` without a series of at least 3 rows).
    verification: Option<Verification>,
    /// What ran on the series beside its check (`None` without a series).
    beside: Option<R>,
}

impl<R> Exported<R> {
    /// No series: none to export (`error` `None`), or the export failed with `error`.
    fn none(error: Option<String>) -> Exported<R> {
        Exported {
            export: Trajectory::empty(),
            error,
            verification: None,
            beside: None,
        }
    }
}

/// The export of `solution` and its independent check, with the parts of `beside` run on
/// the series ([`Beside`]: `then` and the check handed out in that order, `first` run here).
fn export_and_verify<A: Send, B: Send>(
    step: &Step,
    solution: &Solution,
    refinement: usize,
    beside: &Beside<impl BesideFn<A>, impl BesideFn<B>>,
) -> Exported<(A, B)> {
    match dense_trajectory(step, solution, refinement) {
        Ok(export) => {
            let (mut then, mut verification) = (None, None);
            let first = rayon::scope(|s| {
                // Another thread takes the older of the two first.
                s.spawn(|_| then = Some((beside.then)(solution, &export)));
                s.spawn(|_| {
                    let profile = Profile::from_trajectory(&export);
                    verification = verify(step.robot(), step.terms(), &profile).ok();
                });
                (beside.first)(solution, &export)
            });
            Exported {
                export,
                error: None,
                verification,
                beside: then.map(|then| (first, then)),
            }
        }
        Err(e) => Exported::none(Some(e.to_string())),
    }
}

/// Certify `solution` of `step` with `options`: the exact check, the export with its
/// independent check, and the cross-check, and the status they give. An infeasible
/// solution is checked by the cross-check alone (the reachability solver must find no step
/// either). Errors only if the reachability solver fails on the field.
pub fn certify(
    step: &Step,
    solution: &Solution,
    options: &CertifyOptions,
) -> Result<Certificate, StepError> {
    certify_beside(step, solution, options, &NOTHING).map(|(c, _)| c)
}

/// [`certify`], with the parts of `beside` run on the exported series as soon as it exists,
/// beside its independent check and the cross-check ([`Beside`]), and their results
/// (`None` where there is no series: an infeasible step, or the export failed). What they
/// compute must not be taken for the certified series' until the certificate says so.
pub fn certify_beside<A: Send, B: Send>(
    step: &Step,
    solution: &Solution,
    options: &CertifyOptions,
    beside: &Beside<impl BesideFn<A>, impl BesideFn<B>>,
) -> Result<(Certificate, Option<(A, B)>), StepError> {
    let outcome = &solution.phase_plane.outcome;
    let feasible = outcome.feasible();
    let answer = match (feasible, outcome.unbounded()) {
        (Some(st), _) => NiAnswer::Step(st.step_time),
        (None, Some(_)) => NiAnswer::Unbounded,
        (None, None) => NiAnswer::NoStep,
    };
    // The cross-check and the export with its check are independent of each other.
    let (cross_checked, exported) = rayon::join(
        || reach_cross_check(step, solution.summary.boundary, answer, options),
        || match feasible {
            Some(_) => export_and_verify(step, solution, options.export_refinement, beside),
            None => Exported::none(None),
        },
    );
    let (coarse, cross) = cross_checked?;
    let status = Checks {
        answer,
        exact: exact_passes(solution.summary.max_violation.as_ref(), options.exact_bound),
        export: exported.error.is_none(),
        independent: exported.verification.as_ref().is_some_and(|v| v.passed),
        cross: cross.map(|c| c.agrees()),
    }
    .status();
    let certificate = Certificate {
        status,
        export: exported.export,
        export_error: exported.error,
        verification: exported.verification,
        reachability_step_time_s: coarse,
        cross_check: cross,
    };
    Ok((certificate, exported.beside))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn checks(exact: bool, export: bool, independent: bool, cross: Option<bool>) -> Checks {
        Checks {
            answer: NiAnswer::Step(1.0),
            exact,
            export,
            independent,
            cross,
        }
    }

    #[test]
    fn the_json_spelling_of_ok_and_infeasible_is_kept() {
        let json = |s: Status| serde_json::to_string(&s).unwrap();
        assert_eq!(json(Status::Ok), "\"ok\"");
        assert_eq!(json(Status::Infeasible), "\"infeasible\"");
        let failed = Status::CheckFailed {
            which: Check::IndependentCheck,
        };
        assert_eq!(
            json(failed),
            r#"{"check_failed":{"which":"independent_check"}}"#
        );
        let back: Status = serde_json::from_str(&json(failed)).unwrap();
        assert_eq!(back, failed);
    }

    #[test]
    fn ok_only_when_every_check_passes() {
        assert_eq!(checks(true, true, true, Some(true)).status(), Status::Ok);
        let failed = |which| Status::CheckFailed { which };
        assert_eq!(
            checks(false, false, false, Some(false)).status(),
            failed(Check::ExactCheck)
        );
        assert_eq!(
            checks(true, false, false, Some(true)).status(),
            failed(Check::Export)
        );
        assert_eq!(
            checks(true, true, false, Some(true)).status(),
            failed(Check::IndependentCheck)
        );
        assert_eq!(
            checks(true, true, true, Some(false)).status(),
            failed(Check::CrossCheck)
        );
        assert_eq!(
            checks(true, true, true, None).status(),
            Status::NotCertified {
                skipped: Check::CrossCheck
            }
        );
    }

    #[test]
    fn an_infeasible_step_needs_the_cross_check_to_agree() {
        let infeasible = |cross| Checks {
            answer: NiAnswer::NoStep,
            exact: false,
            export: false,
            independent: false,
            cross,
        };
        assert_eq!(infeasible(Some(true)).status(), Status::Infeasible);
        assert_eq!(
            infeasible(Some(false)).status(),
            Status::CheckFailed {
                which: Check::CrossCheck
            }
        );
    }

    #[test]
    fn an_unbounded_step_needs_the_cross_check_to_agree() {
        let unbounded = |cross| Checks {
            answer: NiAnswer::Unbounded,
            exact: false,
            export: false,
            independent: false,
            cross,
        };
        assert_eq!(unbounded(Some(true)).status(), Status::Unbounded);
        assert_eq!(unbounded(None).status(), Status::Unbounded);
        assert_eq!(
            unbounded(Some(false)).status(),
            Status::CheckFailed {
                which: Check::CrossCheck
            }
        );
    }
}
