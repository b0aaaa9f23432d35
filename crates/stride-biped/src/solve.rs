//! One biped step solved: the biped as a [`RegionField`], the NI solver, the trajectory with
//! its exact check, the certification ([`mod@crate::certify`]: the exported time series with
//! its independent check, and the cross-check by the reachability solver), and the
//! `summary.json` record.

use serde::Serialize;
use stride_gait::projection::lambda_names;
use stride_gait::Phase;
use stride_phase::{
    solve, Boundary, CriticalPoint, Infeasible, InfeasibleReason, NiOptions, Outcome, PhasePlane,
    RegionField, SwitchPoint, Unbounded,
};
use stride_polygon::{Bound, Direction, Region, RegionBounds, Side, Source};

use crate::certify::{
    certify_beside, exact_passes, Beside, BesideFn, CertifyOptions, Status, NOTHING,
};
use crate::cross_check::CrossCheck;
use crate::diagnosis::{diagnose, Diagnosis};
use crate::error::StepError;
use crate::simulate::Simulation;
use crate::step::Step;
use crate::trajectory::{trajectory, ProfilePoint, Trajectory};
use crate::verify::Verification;

/// The biped step seen by the generic solvers: the exact region at any `s`, and its
/// breakpoints: the swing ankle's apex (where the two cubics of Eq 23 join, so the third
/// path derivative and the slope of `a_max(s, b)` jump although the region itself is
/// continuous) and `s_c`, where single support ends and the constraints jump; for a knot
/// path, every knot of its splines (`s_c` among them: the third derivative jumps at each).
#[derive(Debug)]
pub struct BipedField<'a> {
    step: &'a Step,
    breakpoints: Vec<f64>,
}

impl<'a> BipedField<'a> {
    /// The field of `step`.
    pub fn new(step: &'a Step) -> BipedField<'a> {
        let mut breakpoints = Vec::with_capacity(2);
        if let Some(apex) = apex_s(step) {
            breakpoints.push(apex);
        }
        breakpoints.push(step.pattern().s_c());
        if let Some(path) = step.pattern().knots() {
            // A knot path's splines have a jump of the third derivative at every knot.
            breakpoints = path.interior_knots();
        }
        BipedField { step, breakpoints }
    }
}

/// The `s` in `(0, s_c)` at which the swing ankle passes its apex, `x_a(s) = d` (Eq 23), by
/// bisection on the increasing quintic `x_a(s)`; `None` unless it lies strictly inside.
fn apex_s(step: &Step) -> Option<f64> {
    let pattern = step.pattern().table_i()?;
    let (d, s_c) = (pattern.table_i().d, pattern.s_c());
    let x_a = |s: f64| pattern.trajectories().x_a.jet(s).value - d;
    let (mut lo, mut hi) = (0.0, s_c);
    if !(x_a(lo) < 0.0 && x_a(hi) > 0.0) {
        return None;
    }
    while hi - lo > 1e-15 {
        let mid = 0.5 * (lo + hi);
        if x_a(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = 0.5 * (lo + hi);
    // Too close to an end to bound a segment of its own.
    (s > 1e-6 && s < s_c - 1e-6).then_some(s)
}

impl RegionField for BipedField<'_> {
    /// The model's error at a sample that cannot be evaluated (which a validated step never
    /// produces inside `[0, 1]`): the solve fails with it ([`StepError`] from the solvers'
    /// error), rather than reading it as an empty region.
    type Error = StepError;

    /// The region of [`Step::region_within`].
    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, StepError> {
        self.step.region_within(s, side, bounds)
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}

/// Options of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveOptions {
    /// Options of the NI solver (integration step, boundary conditions, tolerances); the
    /// cross-check solves for the same boundary conditions.
    pub ni: NiOptions,
    /// Options of the certification (default: every check).
    pub certify: CertifyOptions,
}

impl SolveOptions {
    /// Options with `boundary` for both solvers.
    pub fn with_boundary(mut self, boundary: Boundary) -> SolveOptions {
        self.ni.boundary = boundary;
        self
    }
}

/// Why a step cannot be walked, with the constraints named for people.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InfeasibleSummary {
    /// Where the admissible band closes.
    pub s: f64,
    /// Machine-readable reason (`empty_region`, `disjoint_at_breakpoint`, ...).
    pub reason: String,
    /// Constraints bounding the speed from above there.
    pub upper: Vec<String>,
    /// Constraints bounding the speed from below there.
    pub lower: Vec<String>,
    /// Where no motion is admissible at all (`empty_region`): the limits that cannot hold
    /// together there, none of them redundant ([`crate::diagnosis`]); empty otherwise.
    pub conflict: Vec<String>,
    /// What would admit a motion there, each change alone with the other limits as they are
    /// (a torque limit, `mu`); empty otherwise.
    pub remedies: Vec<String>,
    /// One sentence for people.
    pub message: String,
}

/// A step that no constraint limits (its solution reaches the bounds of the regions), for
/// people.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnboundedSummary {
    /// The least `s` where the solution reaches the bounds.
    pub s: f64,
    /// Which quantity no constraint bounds there (`speed_above`, `acceleration_above`,
    /// `acceleration_below`).
    pub direction: Direction,
    /// One sentence for people.
    pub message: String,
}

/// Largest violations of the exact check (docs/verification.md) over the trajectory's samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MaxViolation {
    /// Relative residual of `M qdd + H = B tau + J^T F`.
    pub equations_of_motion: f64,
    /// Largest violation of a torque limit, normal force or friction cone, relative to the
    /// bound's scale (torque limit, or the robot's weight for forces).
    pub inequalities: f64,
}

/// `summary.json`: results only, no timings, so the same input gives the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Certified, infeasible, or which check failed ([`Status`]).
    pub status: Status,
    /// Step length `D_s`, m.
    pub step_length_m: f64,
    /// End of single support.
    pub s_c: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Boundary condition solved for.
    pub boundary: Boundary,
    /// Minimum step time, s.
    pub step_time_s: Option<f64>,
    /// Walking speed `D_s / T`, km/h.
    pub speed_kmh: Option<f64>,
    /// `sdot(0)` of the optimal step.
    pub sdot_start: Option<f64>,
    /// `sdot(1)` of the optimal step.
    pub sdot_end: Option<f64>,
    /// Largest admissible `sdot(0)` (switching curve at `s = 0`; `None` when no constraint
    /// limits it).
    pub sdot_i_max: Option<f64>,
    /// Largest admissible `sdot(1)` (switching curve at `s = 1`; `None` when no constraint
    /// limits it).
    pub sdot_f_max: Option<f64>,
    /// Critical points of the NFB with their kind.
    pub critical_points: Vec<CriticalPoint>,
    /// Where the optimal profile switches between maximum and minimum acceleration.
    pub switch_points: Vec<SwitchPoint>,
    /// Number of NFB samples used.
    pub samples: usize,
    /// The NI solver's integration step in `s` of this answer: the requested one, or a
    /// finer one when a coarser solve was not certified ([`solve_step`]).
    pub ni_step: f64,
    /// Exact check of the solution (docs/verification.md).
    pub max_violation: Option<MaxViolation>,
    /// Step time found by the reachability solver on the cross-check's first grid (`None`
    /// if it finds no step there or the cross-check was not run).
    pub reachability_step_time_s: Option<f64>,
    /// The cross-check with the reachability solver, refined (`None` when not run).
    pub cross_check: Option<CrossCheck>,
    /// Why no step exists, when it does not.
    pub infeasible: Option<InfeasibleSummary>,
    /// Where and in which direction no constraint limits the step, when none does.
    pub unbounded: Option<UnboundedSummary>,
    /// The independent certificate of the exported time series ([`mod@crate::verify`]);
    /// `None` when there is none (infeasible, unbounded, or the export failed).
    pub verification: Option<Verification>,
    /// The forward simulation of the exported time series ([`mod@crate::simulate`]), filled by
    /// whoever exports it (`stride solve`); `None` here.
    pub forward_simulation: Option<Simulation>,
}

/// A solved step: the phase plane, the trajectory, its export and the summary.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Everything the NI solver found (NFB, critical points, branches, outcome).
    pub phase_plane: PhasePlane,
    /// The optimal step at the solver's samples (empty when infeasible).
    pub trajectory: Trajectory,
    /// The exported time series the independent check certified or not
    /// ([`crate::dense_trajectory`]; empty when infeasible or the export failed).
    pub export: Trajectory,
    /// Why the export failed, when it did.
    pub export_error: Option<String>,
    /// The summary record.
    pub summary: Summary,
}

/// The name of the constraint `sdot^2 >= 0`.
const NON_NEGATIVE_SPEED: &str = "sdot^2 >= 0";

/// Human names of the constraints in `sources` at `(s, side)` of `step`.
pub fn source_names(step: &Step, s: f64, side: Side, sources: &[Source]) -> Vec<String> {
    named_sources(&lambda_names(step.phase(s, side)), sources)
}

/// Human names of the constraints in `sources`, row `j` named `names[j]` ("stance knee
/// torque (upper limit)", a pair joined by ` + `, "sdot^2 >= 0", "unbounded"), each once.
pub fn named_sources<S: AsRef<str>>(names: &[S], sources: &[Source]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for src in sources {
        let text = match src {
            Source::NonNegativeSpeed => NON_NEGATIVE_SPEED.to_string(),
            Source::BoundingBox => "unbounded".to_string(),
            other => other
                .limits()
                .iter()
                .map(|l| {
                    let side = match l.bound {
                        Bound::Lower => "lower limit",
                        Bound::Upper => "upper limit",
                    };
                    let name = names.get(l.row).map_or("?", |n| n.as_ref());
                    format!("{name} ({side})")
                })
                .collect::<Vec<_>>()
                .join(" + "),
        };
        if !out.contains(&text) {
            out.push(text);
        }
    }
    out
}

/// What the infeasibility message says.
struct InfeasibleWords<'a> {
    s: f64,
    phase: &'static str,
    reason: &'a str,
    upper: &'a [String],
    lower: &'a [String],
    diagnosis: Option<&'a Diagnosis>,
}

/// The infeasibility for people: where the band closes and why. A region empty at every
/// speed is said so ("no motion is admissible"), with the limits that conflict there
/// ([`diagnose`]) and what would have to change; a band that closes names the constraints
/// that bound it from above and below.
fn infeasible_message(w: &InfeasibleWords) -> String {
    let head = format!("no step: at s = {:.4} ({})", w.s, w.phase);
    if let Some(d) = w.diagnosis {
        return format!("{head} {}", d.sentence());
    }
    if w.upper.is_empty() && w.lower.is_empty() {
        return format!(
            "{head} no motion is admissible ({}: no speed and acceleration satisfy the limits \
             together)",
            w.reason.replace('_', " ")
        );
    }
    let list = |names: &[String]| {
        if names.is_empty() {
            "nothing".to_string()
        } else {
            names.join(", ")
        }
    };
    let lower_can_move = w.lower.iter().any(|n| n != NON_NEGATIVE_SPEED);
    let change = match (w.upper.is_empty(), lower_can_move) {
        (false, true) => {
            "; to pass, the constraints above would have to allow a higher speed \
             there or those below a lower one"
        }
        (false, false) => {
            "; to pass, the constraints above would have to allow a higher speed there"
        }
        (true, true) => "; to pass, the constraints below would have to allow a lower speed there",
        (true, false) => "",
    };
    format!(
        "{head} the admissible speeds close ({}); bounded above by {} and below by {}{change}",
        w.reason.replace('_', " "),
        list(w.upper),
        list(w.lower)
    )
}

fn infeasible_summary(step: &Step, inf: &Infeasible, bounds: &RegionBounds) -> InfeasibleSummary {
    let side = if inf.s >= step.pattern().s_c() {
        Side::After
    } else {
        Side::Before
    };
    let reason = inf.reason.code().to_string();
    let upper = source_names(step, inf.s, side, &inf.upper);
    let lower = source_names(step, inf.s, side, &inf.lower);
    let phase = match step.phase(inf.s, side) {
        Phase::Ssp => "single support",
        Phase::Dsp => "double support",
    };
    let diagnosis = matches!(inf.reason, InfeasibleReason::EmptyRegion)
        .then(|| diagnose(step, inf.s.clamp(0.0, 1.0), side, bounds))
        .flatten();
    let message = infeasible_message(&InfeasibleWords {
        s: inf.s,
        phase,
        reason: &reason,
        upper: &upper,
        lower: &lower,
        diagnosis: diagnosis.as_ref(),
    });
    let (conflict, remedies) =
        diagnosis.map_or_else(Default::default, |d| (d.conflict, d.remedies));
    InfeasibleSummary {
        s: inf.s,
        reason,
        upper,
        lower,
        conflict,
        remedies,
        message,
    }
}

fn unbounded_summary(step: &Step, u: &Unbounded, bounds: &RegionBounds) -> UnboundedSummary {
    let phase = match step.phase(u.s, Side::Before) {
        Phase::Ssp => "single support",
        Phase::Dsp => "double support",
    };
    unbounded_in(phase, u, bounds)
}

/// The summary of an unbounded step `u` whose place is in the phase named `phase`, with the
/// bounds of the regions it reaches.
pub fn unbounded_in(phase: &str, u: &Unbounded, bounds: &RegionBounds) -> UnboundedSummary {
    let message = format!(
        "no constraint limits the step: at s = {:.4} ({phase}) the solution reaches the bounds \
         of the regions (|sddot| <= {:e}, sdot^2 <= {:e}) in {}",
        u.s,
        bounds.a_bound(),
        bounds.b_bound(),
        u.direction.describe(),
    );
    UnboundedSummary {
        s: u.s,
        direction: u.direction,
        message,
    }
}

/// An effort for people: one decimal from 0.1 to below 1e6 (`113.3`, `0.0` for zero), four
/// significant digits in exponent form outside (`1.000e-6`, not `0.0`).
pub(crate) fn effort(x: f64) -> String {
    if x == 0.0 || (0.1..1e6).contains(&x.abs()) {
        format!("{x:.1}")
    } else {
        format!("{x:.3e}")
    }
}

/// Solve one step of `step` with `options`: the minimum-time profile, the trajectory, and
/// the summary, then certify it ([`certify`](crate::certify::certify)): the status is
/// [`Status::Ok`] only when every check passes. Infeasibility is a normal result
/// ([`Status::Infeasible`] with a reason), and so is a step that no constraint limits
/// ([`Status::Unbounded`], with where and which way).
///
/// When the NI solver fails or a check does not certify its answer, the step is solved again
/// with half the NI step (and its derivative step at most a tenth of it), at most
/// [`CertifyOptions::refinements`] times; the first certified answer is returned, else the
/// finest answer the solver gave (its status says which check failed), else the solver's
/// error. [`Summary::ni_step`] records the step used.
pub fn solve_step(step: &Step, options: &SolveOptions) -> Result<Solution, StepError> {
    solve_step_beside(step, options, NOTHING).map(|(sol, _)| sol)
}

/// [`solve_step`], with the parts of `beside` run on the exported series of every solve it
/// certifies (`part(solution, series)`, the solution not yet certified: [`Solution::export`]
/// is empty and the series is the second argument), as soon as the series exists and
/// beside its independent check and the cross-check ([`crate::certify::certify_beside`],
/// [`Beside`]): work that needs only the series, such as its forward simulation or writing
/// it, is then done while the certificate is computed. Returns the solution and the parts'
/// results on its series (`None` without one). A refined solve calls them again, so a
/// call's effects outside its result may belong to a solve that is not the one returned.
pub fn solve_step_beside<A: Send, B: Send>(
    step: &Step,
    options: &SolveOptions,
    beside: Beside<impl BesideFn<A>, impl BesideFn<B>>,
) -> Result<(Solution, Option<(A, B)>), StepError> {
    with_refinement(
        options.ni,
        options.certify.refinements,
        |ni| solve_certified(step, ni, &options.certify, &beside),
        |(sol, _)| matches!(sol.summary.status, Status::CheckFailed { .. }),
    )
}

/// The walking speed `D_s / T`, km/h, that the NI solver finds for `step` with its exact
/// check within [`CertifyOptions::exact_bound`] (`None` for no step, or one whose exact check
/// fails at every NI step tried), with the NI step refined as [`solve_step`] refines it. It is
/// the speed [`solve_step`] reports when its certification passes, at a fraction of the cost
/// (no export, independent check or cross-check): a screen for searches that certify the
/// point they settle on (the sweep's refinement), never a certified answer itself.
///
/// Errors: those of [`solve_step`] before certification.
pub fn screened_speed(step: &Step, options: &SolveOptions) -> Result<Option<f64>, StepError> {
    let bound = options.certify.exact_bound;
    let passes = |sol: &Solution| {
        sol.summary.step_time_s.is_some() && exact_passes(sol.summary.max_violation.as_ref(), bound)
    };
    let solution = with_refinement(
        options.ni,
        options.certify.refinements,
        |ni| solve_uncertified(step, ni),
        |sol| sol.summary.step_time_s.is_some() && !passes(sol),
    )?;
    Ok(solution.summary.speed_kmh.filter(|_| passes(&solution)))
}

/// `solve` with the NI options `ni`, then again with half the NI step (and its derivative
/// step at most a tenth of it) while the solver fails or `failed` says a check does not
/// certify the answer, at most `refinements` times: the first answer that does not fail,
/// else the finest answer the solver gave, else the solver's error.
pub(crate) fn with_refinement<T>(
    mut ni: NiOptions,
    refinements: usize,
    solve: impl Fn(&NiOptions) -> Result<T, StepError>,
    failed: impl Fn(&T) -> bool,
) -> Result<T, StepError> {
    let mut attempt = solve(&ni);
    let mut uncertified = None;
    for _ in 0..refinements {
        match attempt {
            Ok(sol) if failed(&sol) => uncertified = Some(sol),
            Err(StepError::Solver(_)) => {}
            done => return done,
        }
        ni.step *= 0.5;
        ni.derivative_step = ni.derivative_step.min(0.1 * ni.step);
        attempt = solve(&ni);
    }
    match (attempt, uncertified) {
        (Err(StepError::Solver(_)), Some(sol)) => Ok(sol),
        (attempt, _) => attempt,
    }
}

/// One solve of `step` with the NI options `ni`, certified with `certify`, and the results
/// of `beside`'s parts on its series ([`solve_step_beside`]).
fn solve_certified<A: Send, B: Send>(
    step: &Step,
    ni: &NiOptions,
    certify_options: &CertifyOptions,
    beside: &Beside<impl BesideFn<A>, impl BesideFn<B>>,
) -> Result<(Solution, Option<(A, B)>), StepError> {
    let mut solution = solve_uncertified(step, ni)?;
    let mut certify_options = *certify_options;
    if let Some(cross) = certify_options.cross_check.as_mut() {
        cross.bounds = ni.bounds;
    }
    let (c, beside) = certify_beside(step, &solution, &certify_options, beside)?;
    let summary = &mut solution.summary;
    summary.status = c.status;
    summary.reachability_step_time_s = c.reachability_step_time_s;
    summary.cross_check = c.cross_check;
    summary.verification = c.verification;
    solution.export = c.export;
    solution.export_error = c.export_error;
    Ok((solution, beside))
}

/// The summary of `phase_plane` before certification and before its outcome is filled in.
fn blank_summary(step: &Step, phase_plane: &PhasePlane, options: &NiOptions) -> Summary {
    let gait = step.terms();
    Summary {
        status: Status::Infeasible,
        step_length_m: gait.step_length,
        s_c: gait.s_c,
        mu: gait.mu,
        boundary: options.boundary,
        step_time_s: None,
        speed_kmh: None,
        sdot_start: None,
        sdot_end: None,
        sdot_i_max: None,
        sdot_f_max: None,
        critical_points: phase_plane.critical_points.clone(),
        switch_points: Vec::new(),
        samples: phase_plane.nfb.len(),
        ni_step: options.step,
        max_violation: None,
        reachability_step_time_s: None,
        cross_check: None,
        infeasible: None,
        unbounded: None,
        verification: None,
        forward_simulation: None,
    }
}

/// The NI solver's profile of a feasible step as profile points, with the side at `s_c`
/// taken from the order of the samples (the first sample at `s_c` is the single-support end).
fn profile_points(step: &Step, samples: &[stride_phase::ProfileSample]) -> Vec<ProfilePoint> {
    let s_c = step.pattern().s_c();
    let mut profile: Vec<ProfilePoint> = Vec::with_capacity(samples.len());
    for p in samples {
        let side = if p.s < s_c || (p.s == s_c && profile.last().is_none_or(|q| q.s < s_c)) {
            Side::Before
        } else {
            Side::After
        };
        profile.push(ProfilePoint {
            s: p.s,
            side,
            b: p.b,
            a: p.a,
        });
    }
    profile
}

/// The NI solver's step of `step` with its trajectory and exact check, not yet certified:
/// the part of [`solve_step`] that finds the answer, without the certification
/// ([`certify`](crate::certify::certify): the exported time series, its independent check
/// and the cross-check) or the refinement of the NI step. The summary's status is
/// [`Status::Infeasible`] until [`certify`](crate::certify::certify) sets it (read
/// [`Summary::step_time_s`], [`Summary::infeasible`] and [`Summary::unbounded`] for the
/// outcome), and [`Solution::export`] is empty. Used by the
/// benchmarks (`benches/example1.rs`, the comparison with toppra of `cargo xtask bench`).
pub fn solve_uncertified(step: &Step, options: &NiOptions) -> Result<Solution, StepError> {
    let field = BipedField::new(step);
    // A failure of the phase-plane solver on a valid step is its limitation (e.g. a switching
    // curve it cannot close, docs/robustness.md K2), not the user's input.
    let phase_plane = solve(&field, options)?;
    let mut summary = blank_summary(step, &phase_plane, options);
    let trajectory = match &phase_plane.outcome {
        Outcome::Infeasible(inf) => {
            summary.infeasible = Some(infeasible_summary(step, inf, &options.bounds));
            Trajectory::empty()
        }
        Outcome::Unbounded(u) => {
            summary.unbounded = Some(unbounded_summary(step, u, &options.bounds));
            Trajectory::empty()
        }
        Outcome::Feasible(st) => {
            summary.step_time_s = Some(st.step_time);
            summary.speed_kmh = Some(3.6 * summary.step_length_m / st.step_time);
            summary.sdot_start = Some(st.sdot_start);
            summary.sdot_end = Some(st.sdot_end);
            summary.sdot_i_max = Some(st.sdot_i_max).filter(|v| v.is_finite());
            summary.sdot_f_max = Some(st.sdot_f_max).filter(|v| v.is_finite());
            summary.switch_points = st.switch_points.clone();
            let traj = trajectory(step, &profile_points(step, &st.samples))?;
            let (eom, ineq) = traj.max_violation();
            summary.max_violation = Some(MaxViolation {
                equations_of_motion: eom,
                inequalities: ineq,
            });
            traj
        }
    };
    Ok(Solution {
        phase_plane,
        trajectory,
        export: Trajectory::empty(),
        export_error: None,
        summary,
    })
}
