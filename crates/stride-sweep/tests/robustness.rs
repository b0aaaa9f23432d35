//! Robustness suite (issue 6, part 3): seeded random perturbations of the paper's robots and
//! walking pattern, each solved end to end with the reachability solver as a cross-check.
//!
//! Every case must end in one of three ways:
//! - solved: status `"ok"`, every number finite (step time, speeds, the whole profile), the
//!   exact check of SPEC 10 below [`VIOLATION_BOUND`] (relative), and the reachability
//!   solver's step time, extrapolated to a zero grid interval, within [`AGREEMENT_BOUND`] of
//!   the NI solver's;
//! - infeasible: status `"infeasible"` with a non-empty reason and message, and the
//!   reachability solver finding no step either;
//! - out of reach: `Step::new` refuses the step because a leg cannot reach it.
//!
//! A panic (caught per case), a NaN, any other error or a disagreement is a failure,
//! reported with the case's seed and its robot and gait as JSON. The ranges are documented
//! in `docs/robustness.md` and in [`perturbed_case`]. Environment: `STRIDE_ROBUSTNESS_CASES`
//! (default [`DEFAULT_CASES`]), `STRIDE_ROBUSTNESS_SEED` (default [`DEFAULT_SEED`]),
//! `STRIDE_ROBUSTNESS_FIRST` (index of the first case, default 0; one case:
//! `STRIDE_ROBUSTNESS_FIRST=417 STRIDE_ROBUSTNESS_CASES=1`), `STRIDE_ROBUSTNESS_VERBOSE=1`
//! (one line per case with its robot and gait as JSON), `STRIDE_ROBUSTNESS_NI_STEP` (the NI
//! solver's step, default 2e-3).

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use rayon::prelude::*;
use stride_dynamics::{FootCom, Robot};
use stride_gait::{Gait, GaitError};
use stride_phase::{solve_reachability, Outcome, ReachOptions};
use stride_sweep::verify::EXPORT_REFINEMENT;
use stride_sweep::{
    dense_trajectory, solve_step, verify, BipedField, Profile, Solution, SolveOptions, Step,
    StepError,
};

/// Cases run by `cargo test` (about 6 s in release on 2 idle cores).
const DEFAULT_CASES: usize = 500;
/// Base seed of the suite; case `k` uses the stream seeded by `splitmix(seed + k)`.
const DEFAULT_SEED: u64 = 0x5354_5249_4445; // "STRIDE"
/// Largest admissible relative violation of the exact check (equations of motion and
/// inequalities, SPEC 10).
const VIOLATION_BOUND: f64 = 1e-6;
/// Largest admissible relative difference between the two solvers' step times.
const AGREEMENT_BOUND: f64 = 2e-3;
/// Finer grids of the reachability solver: each is extrapolated with the one before it
/// (the first with the default 2000 intervals), the finer ones only when needed. The
/// solver converges at first order, and slowly where the admissible band is thin (docs/
/// robustness.md: a corridor the default grid misses altogether).
const REFINED_INTERVALS: [usize; 7] = [4000, 8000, 16000, 32000, 64000, 128000, 256000];
/// The grid on which the reachability solver must find no step either for an infeasible
/// case (a coarse grid checks the constraints at its nodes only).
const INFEASIBLE_INTERVALS: usize = 16000;

/// SplitMix64 (Steele, Lea and Flood 2014): a small, well-mixed deterministic generator.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)` (53 random bits).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    /// `v` scaled by a factor uniform in `[1 - rel, 1 + rel)`.
    fn scale(&mut self, v: f64, rel: f64) -> f64 {
        v * self.uniform(1.0 - rel, 1.0 + rel)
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

/// Case `index` of the suite with base seed `base`. Ranges (each draw independent):
/// - the base robot is Table II or Table III with equal probability;
/// - every link's length, mass, inertia and (shin, thigh, trunk) centre-of-mass distance,
///   the foot geometry (heel, toe, height) and the three torque limits: +-20 %;
/// - the foot's centre of mass: `[forward, below]` with forward in [-0.02, 0.02] m and below
///   in [0, l_a] (both readings of SPEC 3 and everything between);
/// - gravity stays 9.81;
/// - step length `D_s` in [0.2, 0.6] m, `s_c` in [0.6, 0.9], `mu` in [0.15, 1];
/// - Table I: `theta`, `apex_height`, `hip_margin`, `hip_bob` +-20 %, `x_s` and `apex_x`
///   +-10 % (with `x_e = 1 + x_s`).
fn perturbed_case(bases: &[Robot; 2], gait: &Gait, base: u64, index: usize) -> Case {
    let seed = Rng(base.wrapping_add(index as u64)).next_u64();
    let mut rng = Rng(seed);
    let mut robot = bases[(rng.next_u64() & 1) as usize].clone();
    robot.name = format!("robustness case {index} (seed {seed:#018x})");
    let l = &mut robot.links;
    l.foot.length = rng.scale(l.foot.length, 0.2);
    l.foot.mass = rng.scale(l.foot.mass, 0.2);
    l.foot.inertia = rng.scale(l.foot.inertia, 0.2);
    for link in [&mut l.shin, &mut l.thigh, &mut l.trunk] {
        link.length = rng.scale(link.length, 0.2);
        link.mass = rng.scale(link.mass, 0.2);
        link.inertia = rng.scale(link.inertia, 0.2);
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
    let t = &mut robot.torque_limits;
    t.ankle = rng.scale(t.ankle, 0.2);
    t.knee = rng.scale(t.knee, 0.2);
    t.hip = rng.scale(t.hip, 0.2);

    let mut gait = *gait;
    gait.step_length = rng.uniform(0.2, 0.6);
    gait.s_c = rng.uniform(0.6, 0.9);
    gait.mu = rng.uniform(0.15, 1.0);
    let p = &mut gait.pattern;
    p.theta = rng.scale(p.theta, 0.2);
    p.apex_height = rng.scale(p.apex_height, 0.2);
    p.hip_margin = rng.scale(p.hip_margin, 0.2);
    p.hip_bob = rng.scale(p.hip_bob, 0.2);
    p.x_s = rng.scale(p.x_s, 0.1);
    p.x_e = 1.0 + p.x_s;
    p.apex_x = rng.scale(p.apex_x, 0.1);
    Case {
        index,
        seed,
        robot,
        gait,
    }
}

/// What one case gave.
enum Verdict {
    Solved {
        step_time: f64,
        eom: f64,
        inequalities: f64,
        /// Relative step-time difference of the reachability solver on its default grid
        /// (`None` if it finds no step there).
        raw_disagreement: Option<f64>,
        /// The same for its extrapolation to a zero grid interval.
        disagreement: f64,
        /// The finest grid the extrapolation needed.
        finest_grid: usize,
        /// The independent check of `stride verify` on the exported time series, when
        /// asked for (`STRIDE_ROBUSTNESS_VERIFY=1`): whether it certifies the step, and the
        /// part of its worst equations-of-motion residual not explained by the resolution.
        independent: Option<(bool, f64)>,
    },
    Infeasible {
        /// The reason's kind (`empty_region`, ...).
        reason: String,
        /// The limits broken at rest there, or the constraints bounding the speed.
        constraints: String,
    },
    OutOfReach {
        /// The kind of reach error and the leg.
        group: String,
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

fn reach_group(e: &StepError) -> String {
    match e {
        StepError::Gait(GaitError::StepTooLong { .. }) => "step too long for H_max".to_string(),
        StepError::Gait(GaitError::OutOfReach { leg, .. }) => format!("{leg} leg out of reach"),
        StepError::Gait(GaitError::TooFolded { leg, .. }) => format!("{leg} leg too folded"),
        other => format!("{other}"),
    }
}

/// The reachability solver's step time on a grid of `intervals` (`None`: no step).
fn reachability(step: &Step, intervals: usize) -> Result<Option<f64>, Failure> {
    let options = ReachOptions {
        intervals,
        ..ReachOptions::default()
    };
    match solve_reachability(&BipedField::new(step), &options) {
        Ok(Outcome::Feasible(r)) => Ok(Some(r.step_time)),
        Ok(Outcome::Infeasible(_)) => Ok(None),
        Ok(Outcome::Unbounded(u)) => fail("reachability solver: unbounded", format!("{u:?}")),
        Err(e) => fail("reachability solver error", e.to_string()),
    }
}

/// Agreement of the NI step time `t` with the reachability solver, whose step time on the
/// default grid is `coarse` (`None`: it found no step there). The reachability solver's grid
/// error is first order (it halves as the intervals double, see `docs/robustness.md`), so
/// its step time is compared after Richardson extrapolation `2 T(2N) - T(N)` of two grids:
/// the default and [`REFINED_INTERVALS`]`[0]`, and, when that is not within
/// [`AGREEMENT_BOUND`], the next finer pairs. Returns the relative difference of the
/// extrapolation and the finest grid it needed.
fn agreement(step: &Step, t: f64, coarse: Option<f64>) -> Result<(f64, usize), Failure> {
    let rel = |r: f64| (r - t).abs() / t;
    if let Some(r) = coarse {
        finite("reachability_step_time_s", r)?;
    }
    let mut previous = coarse;
    let mut best = f64::INFINITY;
    for intervals in REFINED_INTERVALS {
        let current = reachability(step, intervals)?;
        if let (Some(p), Some(c)) = (previous, current) {
            let d = rel(2.0 * c - p);
            best = best.min(d);
            if d <= AGREEMENT_BOUND {
                return Ok((d, intervals));
            }
        }
        previous = current;
    }
    match coarse {
        Some(r) => fail(
            "solvers disagree on the step time",
            format!(
                "NI {t} s, reachability {r} s at {} intervals ({:.3} %), extrapolated from \
                 grids up to {:?} intervals at best {:.3} %",
                ReachOptions::default().intervals,
                100.0 * rel(r),
                REFINED_INTERVALS,
                100.0 * best
            ),
        ),
        None => fail(
            "solvers disagree on feasibility",
            format!(
                "the NI solver finds a step of {t} s, the reachability solver none at {} \
                 intervals (extrapolated from grids up to {:?} intervals at best {:.3} %)",
                ReachOptions::default().intervals,
                REFINED_INTERVALS,
                100.0 * best
            ),
        ),
    }
}

/// Checks of a solved step: finite numbers everywhere, the exact check, the cross-check.
fn check_solved(step: &Step, sol: &Solution) -> Result<Verdict, Failure> {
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
    let samples = &sol.trajectory.samples;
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
    let m = present("max_violation", s.max_violation)?;
    finite("max_violation.equations_of_motion", m.equations_of_motion)?;
    finite("max_violation.inequalities", m.inequalities)?;
    if m.equations_of_motion > VIOLATION_BOUND || m.inequalities > VIOLATION_BOUND {
        return fail(
            "exact check violated",
            format!("above {VIOLATION_BOUND:e}: {m:?}"),
        );
    }
    let coarse = s.reachability_step_time_s;
    let (disagreement, finest_grid) = agreement(step, t, coarse)?;
    let independent = if std::env::var("STRIDE_ROBUSTNESS_VERIFY").is_ok_and(|v| v == "1") {
        let export = dense_trajectory(step, sol, EXPORT_REFINEMENT)
            .or_else(|e| fail("export failed", e.to_string()))?;
        let v = verify(
            step.robot(),
            step.gait(),
            &Profile::from_trajectory(&export),
        )
        .or_else(|e| fail("independent check failed to run", e.to_string()))?;
        Some((v.passed, v.equations_of_motion.unexplained))
    } else {
        None
    };
    Ok(Verdict::Solved {
        step_time: t,
        eom: m.equations_of_motion,
        inequalities: m.inequalities,
        raw_disagreement: coarse.map(|r| (r - t).abs() / t),
        disagreement,
        finest_grid,
        independent,
    })
}

/// Checks of an infeasible step: a reason, and no step found by the reachability solver
/// (on the default grid, or else on [`INFEASIBLE_INTERVALS`]).
fn check_infeasible(step: &Step, sol: &Solution) -> Result<Verdict, Failure> {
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
    if let Some(r) = s.reachability_step_time_s {
        let finest = INFEASIBLE_INTERVALS;
        if let Some(fine) = reachability(step, finest)? {
            return fail(
                "solvers disagree on feasibility",
                format!(
                    "the NI solver finds no step ({}), the reachability solver one of {r} s \
                     ({fine} s at {finest} intervals)",
                    inf.message
                ),
            );
        }
    }
    let join = |v: &[String]| {
        if v.is_empty() {
            "-".to_string()
        } else {
            v.join(" & ")
        }
    };
    // The limits broken even at rest explain the closure best; else the constraints that
    // bound the speed from above and below there.
    let constraints = match inf.message.split_once("even at rest: ") {
        Some((_, rest)) => format!("broken at rest: {}", rest_names(rest)),
        None => format!("upper: {} / lower: {}", join(&inf.upper), join(&inf.lower)),
    };
    Ok(Verdict::Infeasible {
        reason: inf.reason.clone(),
        constraints,
    })
}

/// The names of the limits broken at rest, from the message's "even at rest: stance knee
/// torque 141.2 N m > 100.0 N m, ..." (the words before each number).
fn rest_names(rest: &str) -> String {
    rest.split(", ")
        .map(|item| {
            item.split(' ')
                .take_while(|w| w.parse::<f64>().is_err())
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect::<Vec<_>>()
        .join(" & ")
}

/// Solve one case and check everything the suite promises.
fn check(case: &Case) -> Result<Verdict, Failure> {
    let step = match Step::new(case.robot.clone(), case.gait) {
        Ok(step) => step,
        Err(e) if e.is_out_of_reach() => {
            if e.to_string().trim().is_empty() {
                return fail("empty reason", "out-of-reach error".to_string());
            }
            return Ok(Verdict::OutOfReach {
                group: reach_group(&e),
            });
        }
        Err(e) => return fail("input in range rejected", e.to_string()),
    };
    let mut options = SolveOptions {
        cross_check: Some(ReachOptions::default()),
        ..SolveOptions::default()
    };
    options.ni.step = env_or("STRIDE_ROBUSTNESS_NI_STEP", options.ni.step);
    let sol = match solve_step(&step, &options) {
        Ok(sol) => sol,
        Err(e) => return fail("solve_step error", e.to_string()),
    };
    let verdict = match sol.summary.status.as_str() {
        "ok" => check_solved(&step, &sol)?,
        "infeasible" => check_infeasible(&step, &sol)?,
        other => return fail("unknown status", other.to_string()),
    };
    // The NFB is exported as nfb.csv: no NaN there either.
    if let Some(n) = sol.phase_plane.nfb.iter().find(|n| {
        [n.s, n.b_max, n.b_min, n.a_star, n.f]
            .iter()
            .any(|v| !v.is_finite())
    }) {
        return fail("non-finite value in the NFB (nfb.csv)", format!("{n:?}"));
    }
    Ok(verdict)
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
        Verdict::Solved {
            step_time,
            disagreement,
            independent,
            ..
        } => format!(
            "solved, T = {step_time:.4} s, solvers within {disagreement:.2e}{}",
            independent.map_or_else(String::new, |(passed, unexplained)| format!(
                ", independent check {} (unexplained residual {unexplained:.2e})",
                if passed { "certified" } else { "NOT certified" }
            ))
        ),
        Verdict::Infeasible {
            reason,
            constraints,
        } => format!("infeasible, {reason}: {constraints}"),
        Verdict::OutOfReach { group } => format!("out of reach, {group}"),
    }
}

#[derive(Default)]
struct Tally {
    solved: usize,
    /// Infeasible cases by reason kind, and by reason and constraints.
    infeasible_reasons: BTreeMap<String, usize>,
    infeasible: BTreeMap<String, usize>,
    out_of_reach: BTreeMap<String, usize>,
    failure_kinds: BTreeMap<String, usize>,
    failures: Vec<String>,
    /// Largest exact-check violation (equations of motion, inequalities) and its case.
    max_eom: (f64, usize),
    max_inequalities: (f64, usize),
    /// Largest relative solver disagreement at the default grid, and after refinement.
    max_raw_disagreement: (f64, usize),
    max_disagreement: (f64, usize),
    /// Solved cases whose extrapolation needed grids finer than the first pair, and those
    /// the reachability solver finds no step for on its default grid.
    refined: usize,
    missed_on_default_grid: Vec<usize>,
    /// The independent check, when run: steps it certifies, those it does not, and the
    /// largest unexplained equations-of-motion residual.
    certified: usize,
    not_certified: Vec<usize>,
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
            Verdict::Solved {
                step_time,
                eom,
                inequalities,
                raw_disagreement,
                disagreement,
                finest_grid,
                independent,
            } => {
                self.solved += 1;
                if let Some((passed, unexplained)) = independent {
                    if passed {
                        self.certified += 1;
                    } else {
                        self.not_certified.push(case.index);
                    }
                    raise(&mut self.max_unexplained, unexplained, case.index);
                }
                raise(&mut self.max_eom, eom, case.index);
                raise(&mut self.max_inequalities, inequalities, case.index);
                match raw_disagreement {
                    Some(d) => raise(&mut self.max_raw_disagreement, d, case.index),
                    None => self.missed_on_default_grid.push(case.index),
                }
                raise(&mut self.max_disagreement, disagreement, case.index);
                self.refined += usize::from(finest_grid > REFINED_INTERVALS[0]);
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
            Verdict::OutOfReach { group } => *self.out_of_reach.entry(group).or_default() += 1,
        }
    }

    fn report(&self, cases: usize, seed: u64, first: usize) -> String {
        let infeasible: usize = self.infeasible.values().sum();
        let out_of_reach: usize = self.out_of_reach.values().sum();
        let mut out = format!(
            "robustness: {cases} cases from {first} (seed {seed:#x}): {} solved, {infeasible} \
             infeasible, {out_of_reach} out of reach, {} failed\n",
            self.solved,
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
            ("out of reach", &self.out_of_reach),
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
            "largest solver disagreement in step time: {:.4} % on the default {}-interval grid \
             (case {}; it finds no step there for cases {:?}); {:.4} % extrapolated to a zero \
             interval (case {}), {} cases needing grids finer than {}\n",
            100.0 * self.max_raw_disagreement.0,
            ReachOptions::default().intervals,
            self.max_raw_disagreement.1,
            self.missed_on_default_grid,
            100.0 * self.max_disagreement.0,
            self.max_disagreement.1,
            self.refined,
            REFINED_INTERVALS[0],
        ));
        if self.certified + self.not_certified.len() > 0 {
            out.push_str(&format!(
                "independent check (stride verify): {} certified, {} not (cases {:?}); largest \
                 unexplained equations-of-motion residual {:.2e} (case {})\n",
                self.certified,
                self.not_certified.len(),
                self.not_certified,
                self.max_unexplained.0,
                self.max_unexplained.1
            ));
        }
        out.push_str(&format!(
            "step times of the solved cases: {:.4} .. {:.4} s\n",
            self.step_times.0, self.step_times.1
        ));
        for f in &self.failures {
            out.push_str(&format!("FAILURE {f}\n"));
        }
        out
    }
}

#[test]
fn random_robots_and_gaits_solve_cleanly_or_say_why_not() {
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
    // A run of the suite (not the rerun of a few cases) must exercise the solved path, not
    // only rejections.
    assert!(
        cases < 50 || tally.solved > 0,
        "no case was solved:\n{report}"
    );
}
