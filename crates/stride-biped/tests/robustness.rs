//! Robustness suite: seeded random robots and walking patterns, from small perturbations of
//! the paper's to inputs far outside them, each solved end to end and certified.
//!
//! Every case must end in one of these ways:
//! - certified: status `ok` (the exact check within `1e-6`, the independent check of the
//!   exported time series, and the cross-check: the reachability solver, extrapolated to a
//!   zero grid interval, within 0.2 % of the NI solver), with every number finite;
//! - infeasible: status `infeasible` with a non-empty reason and message, confirmed by the
//!   reachability solver finding no step either;
//! - unbounded: status `unbounded` with where and in which direction, confirmed by the
//!   reachability solver;
//! - rejected input: `Step::new` refuses the robot or gait (a leg cannot reach the step, an
//!   impossible pattern, or a value the loader rejects by name);
//! - reported not certified: status `check_failed` naming the check that does not certify
//!   the step (never `ok`). These are tallied by what failed; with
//!   `STRIDE_ROBUSTNESS_STRICT=1` each is a failure (the criterion of a clean suite).
//!
//! A panic (caught per case), a NaN, a solver error, a certified step whose numbers do not
//! hold, or a pattern that puts the swing foot below the ground in single support
//! (found here independently of the loader, which must reject it) is a failure, reported
//! with the case's seed and its robot and gait as JSON. The ranges are documented
//! in `docs/robustness.md` and in [`perturbed_case`]. Environment: `STRIDE_ROBUSTNESS_CASES`
//! (default [`DEFAULT_CASES`]), `STRIDE_ROBUSTNESS_SEED` (default [`DEFAULT_SEED`]),
//! `STRIDE_ROBUSTNESS_FIRST` (index of the first case, default 0; one case:
//! `STRIDE_ROBUSTNESS_FIRST=417 STRIDE_ROBUSTNESS_CASES=1`), `STRIDE_ROBUSTNESS_VERBOSE=1`
//! (one line per case with its robot and gait as JSON), `STRIDE_ROBUSTNESS_NI_STEP` (the NI
//! solver's step, default 2e-3).

#![allow(clippy::unwrap_used)]

mod common;

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use rayon::prelude::*;
use stride_biped::{
    Check, CrossCheck, CrossCheckOptions, Solution, SolveOptions, Status, Step, StepError,
    Verification,
};
use stride_dynamics::{kinematics, FootCom, Robot};
use stride_gait::{Gait, GaitError};
use stride_polygon::Side;

use common::Rng;

/// Cases run by `cargo test`.
const DEFAULT_CASES: usize = 500;
/// Base seed of the suite; case `k` uses the stream seeded by `splitmix(seed + k)`.
const DEFAULT_SEED: u64 = 0x5354_5249_4445; // "STRIDE"
/// Probability that a quantity is drawn from its wide range rather than near the paper's
/// value ([`perturbed_case`]).
const WIDE: f64 = 0.25;

/// The suite's draws on top of the shared generator ([`common::Rng`]).
impl Rng {
    /// Whether this draw takes the wide range (probability [`WIDE`]).
    fn wide(&mut self) -> bool {
        self.uniform(0.0, 1.0) < WIDE
    }

    /// `narrow` or, with probability [`WIDE`], `wide`: two ranges of one quantity.
    fn either(&mut self, narrow: (f64, f64), wide: (f64, f64)) -> f64 {
        let (lo, hi) = if self.wide() { wide } else { narrow };
        self.uniform(lo, hi)
    }

    /// A factor uniform in `[1 - rel, 1 + rel)` or, with probability [`WIDE`], log-uniform
    /// in `wide`.
    fn factor(&mut self, rel: f64, wide: (f64, f64)) -> f64 {
        if self.wide() {
            self.log_uniform(wide.0, wide.1)
        } else {
            self.uniform(1.0 - rel, 1.0 + rel)
        }
    }
}

/// One perturbed input.
struct Case {
    index: usize,
    seed: u64,
    robot: Robot,
    gait: Gait,
}

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name} must be a number, got {v:?}")),
        Err(_) => default,
    }
}

/// Case `index` of the suite with base seed `base`. Each quantity is drawn independently,
/// near the paper's value or, with probability [`WIDE`], from its wide range (log-uniform
/// for the factors and `mu`, uniform otherwise):
/// - the base robot is Table II or Table III with equal probability;
/// - every link's length, inertia and (shin, thigh, trunk) centre-of-mass distance, and the
///   foot geometry (heel, toe, height): +-20 %;
/// - every link's mass: +-20 %, or x [0.01, 100] (its inertia scaled with it);
/// - the foot's centre of mass: `[forward, below]` with forward in [-0.02, 0.02] m and below
///   in [0, l_a];
/// - gravity: 9.81, or x [0.01, 100];
/// - the three torque limits: +-20 %, or x [0.5, 1e4] each;
/// - step length `D_s`: [0.2, 0.6] m, or [0.02, 1.2] m; `s_c`: [0.6, 0.9], or [0.02, 0.98];
///   `mu`: [0.15, 1], or [1e-3, 1e4];
/// - Table I: `theta` +-20 % or [-1, 1.5]; `apex_height` +-20 % or [0.005, 0.6] m;
///   `hip_margin` +-20 % or [0, 0.3] m; `hip_bob` +-20 % or [0, 0.15] m; `x_s` +-10 % or
///   [-1.2, 0.2] (with `x_e = 1 + x_s`); `apex_x` +-10 % or [-1.5, 1].
fn perturbed_case(bases: &[Robot; 2], gait: &Gait, base: u64, index: usize) -> Case {
    let seed = Rng(base.wrapping_add(index as u64)).next_u64();
    let mut rng = Rng(seed);
    let mut robot = bases[(rng.next_u64() & 1) as usize].clone();
    robot.name = format!("robustness case {index} (seed {seed:#018x})");
    let mass_range = (0.01, 100.0);
    let l = &mut robot.links;
    l.foot.length = rng.scale(l.foot.length, 0.2);
    let m = rng.factor(0.2, mass_range);
    l.foot.mass *= m;
    l.foot.inertia = rng.scale(l.foot.inertia * m, 0.2);
    for link in [&mut l.shin, &mut l.thigh, &mut l.trunk] {
        link.length = rng.scale(link.length, 0.2);
        let m = rng.factor(0.2, mass_range);
        link.mass *= m;
        link.inertia = rng.scale(link.inertia * m, 0.2);
        link.com = rng.scale(link.com, 0.2);
    }
    let g = &mut robot.foot_geometry;
    g.heel = rng.scale(g.heel, 0.2);
    g.toe = rng.scale(g.toe, 0.2);
    g.height = rng.scale(g.height, 0.2);
    robot.links.foot.com = FootCom::Offset([
        rng.uniform(-0.02, 0.02),
        rng.uniform(0.0, robot.foot_geometry.height),
    ]);
    if rng.wide() {
        robot.gravity *= rng.log_uniform(0.01, 100.0);
    }
    let t = &mut robot.torque_limits;
    for limit in [&mut t.ankle, &mut t.knee, &mut t.hip] {
        *limit *= rng.factor(0.2, (0.5, 1.0e4));
    }

    let mut gait = *gait;
    gait.step_length = rng.either((0.2, 0.6), (0.02, 1.2));
    gait.s_c = rng.either((0.6, 0.9), (0.02, 0.98));
    gait.mu = if rng.wide() {
        rng.log_uniform(1.0e-3, 1.0e4)
    } else {
        rng.uniform(0.15, 1.0)
    };
    let p = &mut gait.pattern;
    p.theta = rng.either((0.8 * p.theta, 1.2 * p.theta), (-1.0, 1.5));
    p.apex_height = if rng.wide() {
        rng.log_uniform(0.005, 0.6)
    } else {
        rng.scale(p.apex_height, 0.2)
    };
    p.hip_margin = rng.either((0.8 * p.hip_margin, 1.2 * p.hip_margin), (0.0, 0.3));
    p.hip_bob = rng.either((0.8 * p.hip_bob, 1.2 * p.hip_bob), (0.0, 0.15));
    p.x_s = rng.either((1.1 * p.x_s, 0.9 * p.x_s), (-1.2, 0.2));
    p.x_e = 1.0 + p.x_s;
    p.apex_x = rng.either((1.1 * p.apex_x, 0.9 * p.apex_x), (-1.5, 1.0));
    Case {
        index,
        seed,
        robot,
        gait,
    }
}

/// What one case gave.
enum Verdict {
    Certified {
        step_time: f64,
        eom: f64,
        inequalities: f64,
        /// Relative step-time difference of the reachability solver on its first grid
        /// (`None` if it finds no step there).
        raw_disagreement: Option<f64>,
        /// The same for its extrapolation to a zero grid interval.
        disagreement: f64,
        /// The finest grid the extrapolation needed.
        finest_grid: usize,
        /// The independent check's worst equations-of-motion residual not explained by the
        /// resolution.
        unexplained: f64,
    },
    Infeasible {
        /// The reason's kind (`empty_region`, ...).
        reason: String,
        /// The limits broken at rest there, or the constraints bounding the speed.
        constraints: String,
    },
    Rejected {
        /// The kind of rejection (a leg out of reach, or the field rejected).
        group: String,
    },
    /// No constraint limits the step somewhere, confirmed by the cross-check.
    Unbounded {
        /// In which direction.
        direction: String,
    },
    /// A step the checks do not certify, which the tool reports as such (`check_failed`,
    /// exit 2), never as `ok`: tallied by what failed, a failure of the suite only with
    /// `STRIDE_ROBUSTNESS_STRICT=1`.
    NotCertified {
        /// What failed.
        kind: String,
    },
}

/// A failed case: a short kind (for the tally) and the details.
struct Failure {
    kind: String,
    detail: String,
}

fn fail<T>(kind: &str, detail: String) -> Result<T, Failure> {
    Err(Failure {
        kind: kind.to_string(),
        detail,
    })
}

fn finite(what: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() {
        Ok(())
    } else {
        fail("non-finite number", format!("{what} is not finite: {v}"))
    }
}

fn finite_all<'a>(what: &str, vs: impl IntoIterator<Item = &'a f64>) -> Result<(), Failure> {
    for (i, v) in vs.into_iter().enumerate() {
        finite(&format!("{what}[{i}]"), *v)?;
    }
    Ok(())
}

fn present<T>(what: &str, v: Option<T>) -> Result<T, Failure> {
    match v {
        Some(v) => Ok(v),
        None => fail("missing result", format!("{what} is missing")),
    }
}

/// The kind of a rejected input: the leg out of reach, or the field the loader names.
fn rejection_group(e: &StepError) -> String {
    match e {
        StepError::Gait(GaitError::StepTooLong { .. }) => "step too long for H_max".to_string(),
        StepError::Gait(GaitError::ImpossiblePattern(p)) => {
            format!("impossible pattern: {:?} check", p.check)
        }
        StepError::Gait(GaitError::OutOfReach { leg, .. }) => format!("{leg} leg out of reach"),
        StepError::Gait(GaitError::TooFolded { leg, .. }) => format!("{leg} leg too folded"),
        StepError::Gait(GaitError::Invalid { field, .. }) => format!("invalid {field}"),
        StepError::Gait(GaitError::Robot(stride_dynamics::ModelError::Invalid {
            field, ..
        }))
        | StepError::Model(stride_dynamics::ModelError::Invalid { field, .. }) => {
            format!("invalid {field}")
        }
        other => format!("other: {other}"),
    }
}

/// Where the swing heel or toe goes deepest below the ground in single support (more than
/// `1e-9` of the leg length), on 1000 points of `[0, s_c]`: a walking pattern no robot can
/// walk, found here independently of the loader's own pattern check (which must reject it).
fn ground_fault(step: &Step) -> Option<String> {
    let robot = step.robot();
    let l = &robot.links;
    let leg = robot.foot_geometry.height + l.shin.length + l.thigh.length;
    let s_c = step.pattern().s_c();
    let mut worst: Option<(f64, f64, &str)> = None;
    for k in 0..=1000 {
        let s = s_c * k as f64 / 1000.0;
        let Ok(point) = step.path_point(s, Side::Before) else {
            continue;
        };
        let p = kinematics::points(robot, &point.q);
        for (name, y) in [("swing heel", p.swing_heel.y), ("swing toe", p.swing_toe.y)] {
            if y < -1e-9 * leg && worst.is_none_or(|w| y < w.1) {
                worst = Some((s, y, name));
            }
        }
    }
    worst.map(|(s, y, name)| {
        format!(
            "{name} {:.3} % of the leg below the ground at s = {s:.4}",
            -100.0 * y / leg
        )
    })
}

/// The parts of the independent check that fail their thresholds.
fn verification_fault(v: &Verification) -> String {
    use stride_biped::verify::{
        CONTACT_THRESHOLD, EOM_THRESHOLD, EOM_TYPICAL_THRESHOLD, INEQUALITY_THRESHOLD,
    };
    let e = &v.equations_of_motion;
    let mut parts = Vec::new();
    if e.unexplained > EOM_THRESHOLD {
        parts.push("equations of motion (worst row)".to_string());
    }
    if e.typical > EOM_TYPICAL_THRESHOLD {
        parts.push("equations of motion (typical)".to_string());
    }
    if e.unresolved > 0 {
        parts.push("unresolved rows".to_string());
    }
    for (name, x, limit) in [
        ("torque limits", &v.torque_limits, INEQUALITY_THRESHOLD),
        ("normal forces", &v.normal_forces, INEQUALITY_THRESHOLD),
        ("friction", &v.friction, INEQUALITY_THRESHOLD),
        ("contacts", &v.contacts, CONTACT_THRESHOLD),
    ] {
        if x.max > limit {
            parts.push(format!("{name} ({})", x.at));
        }
    }
    parts.join(", ")
}

/// The failure of a step a check does not certify: the kind names the check and, for the
/// independent check and the cross-check, what failed in it.
fn uncertified(sol: &Solution) -> Failure {
    let s = &sol.summary;
    let (kind, detail) = match s.status {
        Status::CheckFailed {
            which: Check::IndependentCheck,
        } => match &s.verification {
            Some(v) => (
                format!(
                    "not certified: independent check: {}",
                    verification_fault(v)
                ),
                format!("{:?}", v.equations_of_motion),
            ),
            None => (
                "not certified: independent check did not run".to_string(),
                String::new(),
            ),
        },
        Status::CheckFailed {
            which: Check::CrossCheck,
        } => {
            let kind = match s.cross_check {
                Some(CrossCheck::Disagree { .. }) => "solvers disagree on the step time",
                Some(CrossCheck::NoReachabilityStep { .. }) => {
                    "solvers disagree on feasibility (reachability: no step)"
                }
                Some(CrossCheck::ReachabilityStep { .. }) => {
                    "solvers disagree on feasibility (NI: no step)"
                }
                _ => "cross-check",
            };
            (
                format!("not certified: cross-check: {kind}"),
                format!(
                    "NI {:?} s, reachability {:?} s on its first grid: {:?}",
                    s.step_time_s, s.reachability_step_time_s, s.cross_check
                ),
            )
        }
        other => (
            format!("not certified: {other}"),
            format!(
                "{:?}; export: {:?}; T = {:?} s",
                s.max_violation, sol.export_error, s.step_time_s
            ),
        ),
    };
    Failure { kind, detail }
}

/// Checks of a certified step: finite numbers everywhere, time increasing along the profile,
/// and the numbers of the certificate.
fn check_solved(sol: &Solution) -> Result<Verdict, Failure> {
    let s = &sol.summary;
    let t = present("step_time_s", s.step_time_s)?;
    finite("step_time_s", t)?;
    if t <= 0.0 {
        return fail(
            "non-physical result",
            format!("step time {t} is not positive"),
        );
    }
    finite("speed_kmh", present("speed_kmh", s.speed_kmh)?)?;
    for (name, x) in [
        ("sdot_start", s.sdot_start),
        ("sdot_end", s.sdot_end),
        ("sdot_i_max", s.sdot_i_max),
        ("sdot_f_max", s.sdot_f_max),
    ] {
        let x = present(name, x)?;
        finite(name, x)?;
        if x < 0.0 {
            return fail("non-physical result", format!("{name} = {x} is negative"));
        }
    }
    for c in &s.critical_points {
        finite_all("critical point (s, sdot)", &[c.s, c.sdot])?;
    }
    for c in &s.switch_points {
        finite_all("switch point (s, sdot)", &[c.s, c.sdot])?;
    }
    check_samples(&sol.trajectory.samples)?;
    check_samples(&sol.export.samples)?;
    let m = present("max_violation", s.max_violation)?;
    if !(m.equations_of_motion <= 1e-6 && m.inequalities <= 1e-6) {
        return fail("certified above the exact bound", format!("{m:?}"));
    }
    let v = present("verification", s.verification.as_ref())?;
    let Some(CrossCheck::Agree { relative, grid, .. }) = s.cross_check else {
        return fail(
            "certified without agreement",
            format!("{:?}", s.cross_check),
        );
    };
    if !(v.passed && relative <= CrossCheckOptions::default().bound) {
        return fail("certified without a passed check", format!("{relative}"));
    }
    Ok(Verdict::Certified {
        step_time: t,
        eom: m.equations_of_motion,
        inequalities: m.inequalities,
        raw_disagreement: s.reachability_step_time_s.map(|r| (r - t).abs() / t),
        disagreement: relative,
        finest_grid: grid,
        unexplained: v.equations_of_motion.unexplained,
    })
}

/// Every number of every sample finite, time non-decreasing, `sdot >= 0`, `s` in `[0, 1]`.
fn check_samples(samples: &[stride_biped::Sample]) -> Result<(), Failure> {
    if samples.is_empty() {
        return fail(
            "missing result",
            "status ok with an empty profile".to_string(),
        );
    }
    let mut last_t = f64::NEG_INFINITY;
    for (k, p) in samples.iter().enumerate() {
        let what = format!("profile sample {k}");
        finite_all(&what, &[p.t, p.s, p.sdot, p.sddot])?;
        finite_all(&format!("{what} q"), p.q.iter())?;
        finite_all(&format!("{what} qd"), p.qd.iter())?;
        finite_all(&format!("{what} qdd"), p.qdd.iter())?;
        finite_all(&format!("{what} lambda"), p.lambda.iter())?;
        let f = &p.forces;
        finite_all(
            &format!("{what} forces"),
            &[
                f.stance_heel_z,
                f.stance_toe_z,
                f.stance_x,
                f.swing_heel_z,
                f.swing_x,
            ],
        )?;
        if let Some(z) = p.zmp_x {
            finite(&format!("{what} zmp_x"), z)?;
        }
        finite_all(
            &format!("{what} check"),
            &[p.eom_residual, p.bound_violation],
        )?;
        if p.t < last_t || p.sdot < 0.0 || !(0.0..=1.0).contains(&p.s) {
            return fail(
                "non-physical result",
                format!(
                    "{what}: t = {} after {last_t}, s = {}, sdot = {}",
                    p.t, p.s, p.sdot
                ),
            );
        }
        last_t = p.t;
    }
    Ok(())
}

/// Checks of an infeasible step: a reason, confirmed by the cross-check.
fn check_infeasible(sol: &Solution) -> Result<Verdict, Failure> {
    let s = &sol.summary;
    let Some(inf) = s.infeasible.as_ref() else {
        return fail(
            "missing result",
            "status infeasible without a reason".to_string(),
        );
    };
    if inf.reason.trim().is_empty() || inf.message.trim().is_empty() {
        return fail("empty reason", format!("{inf:?}"));
    }
    finite("infeasible.s", inf.s)?;
    if !matches!(s.cross_check, Some(CrossCheck::BothInfeasible { .. })) {
        return fail(
            "infeasible without the cross-check's confirmation",
            format!("{:?}", s.cross_check),
        );
    }
    let join = |v: &[String]| {
        if v.is_empty() {
            "-".to_string()
        } else {
            v.join(" & ")
        }
    };
    // The conflicting limits explain an empty region; else the constraints that bound the
    // speed from above and below where the band closes.
    let constraints = if inf.conflict.is_empty() {
        format!("upper: {} / lower: {}", join(&inf.upper), join(&inf.lower))
    } else {
        // The names without their limits, so that cases group by the kind of conflict.
        let names: Vec<String> = inf
            .conflict
            .iter()
            .map(|c| c.split(['<', '>']).next().unwrap_or(c).trim().to_string())
            .collect();
        format!("conflict: {}", join(&names))
    };
    Ok(Verdict::Infeasible {
        reason: inf.reason.clone(),
        constraints,
    })
}

/// Solve one case and check everything the suite promises.
fn check(case: &Case) -> Result<Verdict, Failure> {
    let step = match Step::new(case.robot.clone(), case.gait) {
        Ok(step) => step,
        Err(e) => {
            if e.to_string().trim().is_empty() {
                return fail("empty reason", "rejected input".to_string());
            }
            return Ok(Verdict::Rejected {
                group: rejection_group(&e),
            });
        }
    };
    let mut options = SolveOptions::default();
    options.ni.step = env_or("STRIDE_ROBUSTNESS_NI_STEP", options.ni.step);
    let sol = match stride_biped::solve_step(&step, &options) {
        Ok(sol) => sol,
        Err(e) => return fail("solve_step error", e.to_string()),
    };
    // The NFB is exported as nfb.csv: no NaN there either.
    if let Some(n) = sol.phase_plane.nfb.iter().find(|n| {
        [n.s, n.b_max, n.b_min, n.a_star, n.f]
            .iter()
            .any(|v| !v.is_finite())
    }) {
        return fail("non-finite value in the NFB (nfb.csv)", format!("{n:?}"));
    }
    if let Some(fault) = ground_fault(&step) {
        return fail("a pattern below the ground accepted by the loader", fault);
    }
    match sol.summary.status {
        Status::Ok => check_solved(&sol),
        Status::Infeasible => check_infeasible(&sol),
        Status::Unbounded => check_unbounded(&sol),
        _ if strict() => Err(uncertified(&sol)),
        _ => Ok(Verdict::NotCertified {
            kind: uncertified(&sol).kind,
        }),
    }
}

/// Whether a step the checks do not certify fails the suite (`STRIDE_ROBUSTNESS_STRICT=1`).
fn strict() -> bool {
    std::env::var("STRIDE_ROBUSTNESS_STRICT").is_ok_and(|v| v == "1")
}

/// Checks of an unbounded step: where and in which direction, a message, and no step time.
fn check_unbounded(sol: &Solution) -> Result<Verdict, Failure> {
    let s = &sol.summary;
    let u = present("unbounded", s.unbounded.as_ref())?;
    finite("unbounded.s", u.s)?;
    if u.message.trim().is_empty() || s.step_time_s.is_some() {
        return fail(
            "unbounded without a message or with a step time",
            u.message.clone(),
        );
    }
    Ok(Verdict::Unbounded {
        direction: format!("{:?}", u.direction),
    })
}

/// [`check`] with a panic turned into a failure that carries its message.
fn run(case: &Case) -> Result<Verdict, Failure> {
    match catch_unwind(AssertUnwindSafe(|| check(case))) {
        Ok(result) => result,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "(non-string payload)".to_string());
            fail("panic", msg)
        }
    }
}

/// One line about a case's outcome.
fn describe(result: &Result<Verdict, Failure>) -> String {
    match result {
        Ok(v) => describe_verdict(v),
        Err(f) => format!("FAILED: {}", f.kind),
    }
}

fn describe_verdict(verdict: &Verdict) -> String {
    match verdict {
        Verdict::Certified {
            step_time,
            disagreement,
            unexplained,
            ..
        } => format!(
            "certified, T = {step_time:.4} s, solvers within {disagreement:.2e}, unexplained \
             residual {unexplained:.2e}"
        ),
        Verdict::Infeasible {
            reason,
            constraints,
        } => format!("infeasible, {reason}: {constraints}"),
        Verdict::Rejected { group } => format!("rejected input, {group}"),
        Verdict::Unbounded { direction } => format!("unbounded ({direction})"),
        Verdict::NotCertified { kind } => {
            format!("reported not certified ({kind})")
        }
    }
}

#[derive(Default)]
struct Tally {
    certified: usize,
    /// Infeasible cases by reason kind, and by reason and constraints.
    infeasible_reasons: BTreeMap<String, usize>,
    infeasible: BTreeMap<String, usize>,
    rejected: BTreeMap<String, usize>,
    /// Unbounded steps by direction, and steps reported as not certified by what failed.
    unbounded: BTreeMap<String, usize>,
    not_certified: BTreeMap<String, usize>,
    failure_kinds: BTreeMap<String, usize>,
    failures: Vec<String>,
    /// Largest exact-check violation (equations of motion, inequalities) and its case.
    max_eom: (f64, usize),
    max_inequalities: (f64, usize),
    /// Largest relative solver disagreement on the first grid, and after refinement.
    max_raw_disagreement: (f64, usize),
    max_disagreement: (f64, usize),
    /// Certified cases whose extrapolation needed grids finer than the first pair, and
    /// those the reachability solver finds no step for on its first grid.
    refined: usize,
    missed_on_first_grid: Vec<usize>,
    /// The largest unexplained equations-of-motion residual of the independent check.
    max_unexplained: (f64, usize),
    /// Shortest and longest step time.
    step_times: (f64, f64),
}

fn raise(slot: &mut (f64, usize), value: f64, index: usize) {
    if value > slot.0 {
        *slot = (value, index);
    }
}

impl Tally {
    fn add(&mut self, case: &Case, result: Result<Verdict, Failure>) {
        match result {
            Ok(verdict) => self.add_verdict(case, verdict),
            Err(f) => {
                *self.failure_kinds.entry(f.kind.clone()).or_default() += 1;
                self.failures.push(format!(
                    "case {} (seed {:#018x}): {}: {}\n  robot: {}\n  gait: {}",
                    case.index,
                    case.seed,
                    f.kind,
                    f.detail,
                    serde_json::to_string(&case.robot).unwrap(),
                    serde_json::to_string(&case.gait).unwrap()
                ));
            }
        }
    }

    fn add_verdict(&mut self, case: &Case, verdict: Verdict) {
        match verdict {
            Verdict::Certified {
                step_time,
                eom,
                inequalities,
                raw_disagreement,
                disagreement,
                finest_grid,
                unexplained,
            } => {
                self.certified += 1;
                raise(&mut self.max_unexplained, unexplained, case.index);
                raise(&mut self.max_eom, eom, case.index);
                raise(&mut self.max_inequalities, inequalities, case.index);
                match raw_disagreement {
                    Some(d) => raise(&mut self.max_raw_disagreement, d, case.index),
                    None => self.missed_on_first_grid.push(case.index),
                }
                raise(&mut self.max_disagreement, disagreement, case.index);
                let first = CrossCheckOptions::default().first_grid;
                self.refined += usize::from(finest_grid > 2 * first);
                self.step_times.0 = self.step_times.0.min(step_time);
                self.step_times.1 = self.step_times.1.max(step_time);
            }
            Verdict::Infeasible {
                reason,
                constraints,
            } => {
                *self.infeasible_reasons.entry(reason.clone()).or_default() += 1;
                *self
                    .infeasible
                    .entry(format!("{reason}: {constraints}"))
                    .or_default() += 1;
            }
            Verdict::Rejected { group } => *self.rejected.entry(group).or_default() += 1,
            Verdict::Unbounded { direction } => *self.unbounded.entry(direction).or_default() += 1,
            Verdict::NotCertified { kind } => *self.not_certified.entry(kind).or_default() += 1,
        }
    }

    fn report(&self, cases: usize, seed: u64, first: usize) -> String {
        let infeasible: usize = self.infeasible.values().sum();
        let rejected: usize = self.rejected.values().sum();
        let unbounded: usize = self.unbounded.values().sum();
        let not_certified: usize = self.not_certified.values().sum();
        let mut out = format!(
            "robustness: {cases} cases from {first} (seed {seed:#x}): {} certified, {infeasible} \
             infeasible, {unbounded} unbounded, {rejected} rejected input, {not_certified} \
             reported not certified, {} failed\n",
            self.certified,
            self.failures.len()
        );
        let by_count = |m: &BTreeMap<String, usize>| {
            let mut v: Vec<(String, usize)> = m.iter().map(|(k, n)| (k.clone(), *n)).collect();
            v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            v
        };
        for (title, counts) in [
            ("infeasible, by reason", &self.infeasible_reasons),
            ("infeasible, by reason and constraints", &self.infeasible),
            ("rejected input, by kind", &self.rejected),
            ("unbounded, by direction", &self.unbounded),
            (
                "reported not certified (check_failed), by what failed",
                &self.not_certified,
            ),
            ("failed, by kind", &self.failure_kinds),
        ] {
            out.push_str(&format!("{title}:\n"));
            for (g, n) in by_count(counts) {
                out.push_str(&format!("  {n:5}  {g}\n"));
            }
        }
        out.push_str(&format!(
            "largest exact-check violation: equations of motion {:.2e} (case {}), inequalities \
             {:.2e} (case {})\n",
            self.max_eom.0, self.max_eom.1, self.max_inequalities.0, self.max_inequalities.1
        ));
        out.push_str(&format!(
            "largest solver disagreement in step time: {:.4} % on the first {}-interval grid \
             (case {}; it finds no step there for cases {:?}); {:.4} % extrapolated to a zero \
             interval (case {}), {} cases needing grids finer than {}\n",
            100.0 * self.max_raw_disagreement.0,
            CrossCheckOptions::default().first_grid,
            self.max_raw_disagreement.1,
            self.missed_on_first_grid,
            100.0 * self.max_disagreement.0,
            self.max_disagreement.1,
            self.refined,
            2 * CrossCheckOptions::default().first_grid,
        ));
        out.push_str(&format!(
            "independent check: largest unexplained equations-of-motion residual {:.2e} (case \
             {})\n",
            self.max_unexplained.0, self.max_unexplained.1
        ));
        out.push_str(&format!(
            "step times of the certified cases: {:.4} .. {:.4} s\n",
            self.step_times.0, self.step_times.1
        ));
        for f in &self.failures {
            out.push_str(&format!("FAILURE {f}\n"));
        }
        out
    }
}

#[test]
fn random_robots_and_gaits_are_certified_or_say_why_not() {
    let cases: usize = env_or("STRIDE_ROBUSTNESS_CASES", DEFAULT_CASES);
    let seed: u64 = env_or("STRIDE_ROBUSTNESS_SEED", DEFAULT_SEED);
    let first: usize = env_or("STRIDE_ROBUSTNESS_FIRST", 0);
    let bases = [
        Robot::from_path(&root().join("data/robots/table2.json")).unwrap(),
        Robot::from_path(&root().join("data/robots/table3.json")).unwrap(),
    ];
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let inputs: Vec<Case> = (first..first + cases)
        .map(|k| perturbed_case(&bases, &gait, seed, k))
        .collect();
    let results: Vec<Result<Verdict, Failure>> = inputs.par_iter().map(run).collect();
    let mut tally = Tally {
        step_times: (f64::INFINITY, 0.0),
        ..Tally::default()
    };
    let verbose = std::env::var("STRIDE_ROBUSTNESS_VERBOSE").is_ok_and(|v| v == "1");
    for (case, result) in inputs.iter().zip(results) {
        if verbose {
            println!(
                "case {}: {}\n  robot: {}\n  gait: {}",
                case.index,
                describe(&result),
                serde_json::to_string(&case.robot).unwrap(),
                serde_json::to_string(&case.gait).unwrap()
            );
        }
        tally.add(case, result);
    }
    let report = tally.report(cases, seed, first);
    println!("{report}");
    assert!(tally.failures.is_empty(), "{report}");
    // A run of the suite (not the rerun of a few cases) must exercise the certified path,
    // not only rejections.
    assert!(
        cases < 50 || tally.certified > 0,
        "no case was certified:\n{report}"
    );
}
