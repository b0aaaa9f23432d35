//! The step-length sweep (Fig. 19): every point of a grid over step length (x `s_c` x `mu`)
//! solved in parallel with `rayon`, each either solved or marked with its reason, then the
//! fastest and the longest feasible step lengths refined to 1 mm by bracketing.
//!
//! A sweep records what it was computed from ([`Provenance`]: the robot, the walking
//! pattern, the solver options, the grid and the shard), so that a resumed or merged sweep
//! can refuse points computed from other inputs ([`SweepInputs::difference`]) and a merge
//! can refine exactly as the unsharded sweep does.

use std::fmt;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stride_dynamics::error::significant;
use stride_dynamics::{Num, Robot};
use stride_gait::{Gait, Pattern};
use stride_phase::NiOptions;
use stride_polygon::Method;

use stride_biped::{
    screened_speed, solve_step, Check, Solution, SolveOptions, Status, Step, StepError,
};

use crate::error::SweepError;

/// Most step lengths of one sweep.
pub const MAX_COUNT: usize = 10_000;
/// Most points of one sweep: step lengths x `s_c` values x `mu` values.
pub const MAX_POINTS: usize = 100_000;
/// Most worker threads.
pub const MAX_THREADS: usize = 256;

/// The status of one point of a sweep. In JSON: `"ok"`, `"infeasible"`, `"out_of_reach"`,
/// `"solver_failed"`, `"invalid"`, and `{"check_failed": {"which": ...}}` or
/// `{"not_certified": {"skipped": ...}}` as in [`Status`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointStatus {
    /// Solved and certified.
    Ok,
    /// Solved, but a check does not certify it.
    CheckFailed {
        /// The check that failed.
        which: Check,
    },
    /// Solved, but a check was not run on request.
    NotCertified {
        /// The check that was not run.
        skipped: Check,
    },
    /// No step exists within the limits (the reason says where and which constraints).
    Infeasible,
    /// No constraint limits the speed or the time of the step somewhere (the reason says
    /// where and in which direction).
    Unbounded,
    /// A leg cannot reach the step.
    OutOfReach,
    /// The walking pattern is geometrically impossible at this point (a foot below the
    /// ground, a contact point off its place, a knee bent backward).
    ImpossiblePattern,
    /// The phase-plane solver failed on a valid step (its limitation, not the input's).
    SolverFailed,
    /// The input is rejected.
    Invalid,
}

impl From<Status> for PointStatus {
    fn from(status: Status) -> PointStatus {
        match status {
            Status::Ok => PointStatus::Ok,
            Status::CheckFailed { which } => PointStatus::CheckFailed { which },
            Status::NotCertified { skipped } => PointStatus::NotCertified { skipped },
            Status::Infeasible => PointStatus::Infeasible,
            Status::Unbounded => PointStatus::Unbounded,
        }
    }
}

impl fmt::Display for PointStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PointStatus::Ok => f.write_str("ok"),
            PointStatus::CheckFailed { which } => write!(f, "check failed: {which}"),
            PointStatus::NotCertified { skipped } => {
                write!(f, "not certified ({skipped} not run)")
            }
            PointStatus::Infeasible => f.write_str("infeasible"),
            PointStatus::Unbounded => f.write_str("unbounded"),
            PointStatus::OutOfReach => f.write_str("out_of_reach"),
            PointStatus::ImpossiblePattern => f.write_str("impossible_pattern"),
            PointStatus::SolverFailed => f.write_str("solver_failed"),
            PointStatus::Invalid => f.write_str("invalid"),
        }
    }
}

/// One point of a sweep; `reason` says why when its status is not [`PointStatus::Ok`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPoint {
    /// Step length `D_s`, m.
    pub step_length_m: f64,
    /// End of single support.
    pub s_c: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Minimum step time, s (`None` unless a step was found).
    pub step_time_s: Option<f64>,
    /// Walking speed, km/h (`None` unless a step was found).
    pub speed_kmh: Option<f64>,
    /// Periodic speed `sdot(0) = sdot(1)` (`None` unless a step was found).
    pub sdot_start: Option<f64>,
    /// Certified, or why not.
    pub status: PointStatus,
    /// Where and which constraints, as `stride solve` gives it.
    pub reason: Option<String>,
}

impl SweepPoint {
    /// The walking speed of a certified point (`None` for any other status).
    pub fn certified_speed(&self) -> Option<f64> {
        self.speed_kmh.filter(|_| self.status == PointStatus::Ok)
    }

    /// The grid values of this point.
    pub fn grid_point(&self) -> GridPoint {
        GridPoint {
            step_length: self.step_length_m,
            s_c: self.s_c,
            mu: self.mu,
        }
    }
}

/// One combination of the grid's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// Step length `D_s`, m.
    pub step_length: f64,
    /// End of single support.
    pub s_c: f64,
    /// Friction coefficient.
    pub mu: f64,
}

impl GridPoint {
    /// The bits of the three values: equal keys are equal points (for hashing).
    pub fn key(self) -> [u64; 3] {
        [self.step_length, self.s_c, self.mu].map(f64::to_bits)
    }
}

/// Significant decimal digits kept by [`SweepGrid::linspace`].
pub const GRID_DIGITS: usize = 15;

/// The grid of a sweep: every combination of the three axes, step length varying fastest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    /// Step lengths, m.
    pub step_lengths: Vec<f64>,
    /// Values of `s_c`.
    pub s_c: Vec<f64>,
    /// Values of `mu`.
    pub mu: Vec<f64>,
}

impl SweepGrid {
    /// `count` evenly spaced values from `from` to `to` inclusive: `from + i (to - from) /
    /// (count - 1)`, each rounded to [`GRID_DIGITS`] significant digits. The rounding
    /// removes the last-bit error of the floating-point formula, so a value that has a
    /// decimal form of at most 15 digits is exactly the number a user would type (0.45, not
    /// 0.45000000000000007), and grids of different counts share the values where their
    /// points coincide (0.30, 0.325 ... with 11 and with 21 points from 0.30 to 0.55).
    pub fn linspace(from: f64, to: f64, count: usize) -> Vec<f64> {
        match count {
            0 => Vec::new(),
            1 => vec![from],
            n => (0..n)
                .map(|i| significant(from + (to - from) * i as f64 / (n - 1) as f64, GRID_DIGITS))
                .collect(),
        }
    }

    /// The combinations in a fixed order: `mu` slowest, step length fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        let mut out = Vec::with_capacity(self.len());
        for &mu in &self.mu {
            for &s_c in &self.s_c {
                for &step_length in &self.step_lengths {
                    out.push(GridPoint {
                        step_length,
                        s_c,
                        mu,
                    });
                }
            }
        }
        out
    }

    /// The number of combinations.
    pub fn len(&self) -> usize {
        self.step_lengths.len() * self.s_c.len() * self.mu.len()
    }

    /// Whether the grid has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Serde form of [`Method`] (`"exact"`, `"subsets"`).
#[derive(Serialize, Deserialize)]
#[serde(remote = "Method", rename_all = "snake_case")]
enum MethodName {
    Exact,
    Subsets,
}

/// The solver options every point of a sweep is solved with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSolver {
    /// Options of the phase-plane solver (integration step `step`, `boundary`, tolerances).
    pub ni: NiOptions,
    /// Construction of the double-support region.
    #[serde(with = "MethodName")]
    pub method: Method,
}

impl Default for SweepSolver {
    /// The defaults of [`NiOptions`] with exact elimination.
    fn default() -> SweepSolver {
        SweepSolver {
            ni: NiOptions::default(),
            method: Method::Exact,
        }
    }
}

/// The inputs every point of a sweep shares: the robot, the walking pattern (the gait
/// without its step length, `s_c` and `mu`, which are the grid's) and the solver options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepInputs {
    /// The robot.
    pub robot: Robot,
    /// The Table I coefficients of the gait.
    pub pattern: Pattern,
    /// The solver options.
    pub solver: SweepSolver,
}

/// A key whose value differs between two [`SweepInputs`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// Dotted path of the key, e.g. `robot.links.shin.mass` or `solver.ni.boundary`.
    pub key: String,
    /// Its value in the recorded inputs (`missing` if the key is absent there).
    pub recorded: String,
    /// Its value in the other inputs.
    pub given: String,
}

impl SweepInputs {
    /// The inputs of a sweep of `gait`'s pattern on `robot` with `solver`.
    pub fn new(robot: Robot, gait: &Gait, solver: SweepSolver) -> SweepInputs {
        SweepInputs {
            robot,
            pattern: gait.pattern,
            solver,
        }
    }

    /// The gait of the grid point `at`.
    pub fn gait(&self, at: GridPoint) -> Gait {
        Gait {
            step_length: at.step_length,
            s_c: at.s_c,
            mu: at.mu,
            pattern: self.pattern,
        }
    }

    /// The step of `gait` on the inputs' robot, its double support built by the recorded
    /// method.
    pub fn step(&self, gait: Gait) -> Result<Step, StepError> {
        Ok(Step::new(self.robot.clone(), gait)?.with_method(self.solver.method))
    }

    /// The options of one solve: the recorded NI options, and every check of the
    /// certification with its defaults (a point is `ok` only when certified).
    pub fn solve_options(&self) -> SolveOptions {
        SolveOptions {
            ni: self.solver.ni,
            ..SolveOptions::default()
        }
    }

    /// The first key whose value differs between `self` (the recorded inputs) and
    /// `other` (see [`difference`]).
    pub fn difference(&self, other: &SweepInputs) -> Option<Difference> {
        difference(self, other)
    }
}

/// The first key, in the order of the JSON records, whose value differs between `recorded`
/// and `given` (an array of another length differs at its own key, one of the same length
/// at its first differing element), or `None` when they are equal.
pub fn difference<T: Serialize>(recorded: &T, given: &T) -> Option<Difference> {
    let recorded = serde_json::to_value(recorded).unwrap_or_default();
    let given = serde_json::to_value(given).unwrap_or_default();
    first_difference(&recorded, &given, "")
}

/// The first path at which the JSON values `a` and `b` differ.
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<Difference> {
    use serde_json::Value;
    let child = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => x
            .iter()
            .find_map(|(k, v)| match y.get(k) {
                Some(w) => first_difference(v, w, &child(k)),
                None => Some(differs(&child(k), Some(v), None)),
            })
            .or_else(|| {
                y.iter()
                    .find(|(k, _)| !x.contains_key(*k))
                    .map(|(k, w)| differs(&child(k), None, Some(w)))
            }),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (v, w))| first_difference(v, w, &format!("{path}[{i}]"))),
        (Value::Array(x), Value::Array(y)) => Some(Difference {
            key: path.to_string(),
            recorded: format!("{} values", x.len()),
            given: format!("{} values", y.len()),
        }),
        _ if a == b => None,
        _ => Some(differs(path, Some(a), Some(b))),
    }
}

fn differs(key: &str, a: Option<&serde_json::Value>, b: Option<&serde_json::Value>) -> Difference {
    let show = |v: Option<&serde_json::Value>| match v {
        None => "missing".to_string(),
        Some(serde_json::Value::Number(n)) => {
            n.as_f64().map_or(n.to_string(), |x| Num(x).to_string())
        }
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    };
    Difference {
        key: key.to_string(),
        recorded: show(a),
        given: show(b),
    }
}

/// Slice `index` of `count` of a sweep (1-based): the points `i` of the grid's order with
/// `i mod count = index - 1`. The whole sweep is slice 1 of 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// Which slice, from 1 to `count`.
    pub index: usize,
    /// Number of slices.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Whether `1 <= index <= count`.
    pub fn is_valid(self) -> bool {
        (1..=self.count).contains(&self.index)
    }

    /// The points of `grid` in this slice (none if the slice is not [`Shard::is_valid`]).
    pub fn points(self, grid: &SweepGrid) -> Vec<GridPoint> {
        grid.points()
            .into_iter()
            .enumerate()
            .filter(|(i, _)| self.is_valid() && i % self.count + 1 == self.index)
            .map(|(_, p)| p)
            .collect()
    }
}

impl std::str::FromStr for Shard {
    type Err = SweepError;

    /// `K/N` with `1 <= K <= N` (spaces around the numbers allowed).
    fn from_str(text: &str) -> Result<Shard, SweepError> {
        let syntax = || SweepError::ShardSyntax {
            text: text.to_string(),
        };
        let (k, n) = text.split_once('/').ok_or_else(syntax)?;
        let index = k.trim().parse().map_err(|_| syntax())?;
        let count = n.trim().parse().map_err(|_| syntax())?;
        let shard = Shard { index, count };
        if shard.is_valid() {
            Ok(shard)
        } else {
            Err(SweepError::ShardRange { shard })
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What the points of a sweep were computed from: the first record of `points.jsonl` and
/// the `provenance` of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The robot, pattern and solver options shared by every point.
    pub inputs: SweepInputs,
    /// The whole grid of the sweep (of every shard).
    pub grid: SweepGrid,
    /// The slice of the grid this folder holds.
    pub shard: Shard,
}

/// Solve one point: the gait of `at` with the shared `inputs`.
pub fn solve_point(inputs: &SweepInputs, at: GridPoint) -> SweepPoint {
    let gait = inputs.gait(at);
    point_of(&gait, &solve_gait(inputs, gait))
}

/// Solve and certify the step of `gait` (its own pattern, not `inputs.pattern`) on the
/// inputs' robot with their solver options, as every point of a sweep is solved.
pub fn solve_gait(inputs: &SweepInputs, gait: Gait) -> Result<(Step, Solution), StepError> {
    let step = inputs.step(gait)?;
    let solution = solve_step(&step, &inputs.solve_options())?;
    Ok((step, solution))
}

/// The point record of the solve `solved` of `gait`: its status, and its speed and times
/// or the reason why there are none.
pub fn point_of(gait: &Gait, solved: &Result<(Step, Solution), StepError>) -> SweepPoint {
    let mut point = SweepPoint {
        step_length_m: gait.step_length,
        s_c: gait.s_c,
        mu: gait.mu,
        step_time_s: None,
        speed_kmh: None,
        sdot_start: None,
        status: PointStatus::Ok,
        reason: None,
    };
    match solved {
        Ok((_, sol)) => {
            let s = &sol.summary;
            point.status = s.status.into();
            if let Some(inf) = &s.infeasible {
                point.reason = Some(inf.message.clone());
            } else if let Some(u) = &s.unbounded {
                point.reason = Some(u.message.clone());
            } else {
                if !s.status.is_ok() {
                    point.reason = Some(s.status.to_string());
                }
                point.step_time_s = s.step_time_s;
                point.speed_kmh = s.speed_kmh;
                point.sdot_start = s.sdot_start;
            }
        }
        Err(e) => {
            point.status = if e.is_out_of_reach() {
                PointStatus::OutOfReach
            } else if e.is_impossible_pattern() {
                PointStatus::ImpossiblePattern
            } else if matches!(e, StepError::Solver(_)) {
                PointStatus::SolverFailed
            } else {
                PointStatus::Invalid
            };
            point.reason = Some(e.to_string());
        }
    }
    point
}

/// Solve every point of `points` in parallel (results in the input order, identical
/// whatever the number of threads: each point is solved on its own), calling `done` as
/// each finishes.
pub fn sweep(
    inputs: &SweepInputs,
    points: &[GridPoint],
    done: &(dyn Fn(&SweepPoint) + Sync),
) -> Vec<SweepPoint> {
    points
        .par_iter()
        .map(|&p| {
            let r = solve_point(inputs, p);
            done(&r);
            r
        })
        .collect()
}

/// The refined answers of a sweep (for one `s_c`, `mu`), among certified points only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Best {
    /// The fastest point found by golden-section search around the best grid point
    /// (to [`REFINE_TOL`] in step length).
    pub fastest: SweepPoint,
    /// The longest feasible step length, by bisection between the last certified and the
    /// first other grid point above the fastest (`None` if every grid point above is
    /// certified).
    pub longest_feasible_m: Option<f64>,
}

/// Step-length tolerance of the refinement: 1 mm.
pub const REFINE_TOL: f64 = 1.0e-3;

/// Refine the fastest step length and the longest feasible one around the grid `points`
/// (all of one `s_c` and `mu`, in increasing step length).
///
/// Both searches are guided by the screened speed of each step length they try
/// ([`screened_speed`]: the NI solver and its exact check, without the export, the
/// independent check and the cross-check), and the point each settles on is then solved and
/// certified as every grid point is. Where that certification fails, the search is run again
/// on certified solves alone, so every answer is a certified point. The screen never rejects
/// a step length that certifies (a certified solve passes the same NI solve and exact check
/// at one of the same NI steps), so where it agrees with certification wherever it accepts,
/// the answers are those of the searches on certified solves. The two searches, and their
/// two certifications, run side by side.
pub fn refine(inputs: &SweepInputs, points: &[SweepPoint]) -> Option<Best> {
    let (k, _) = points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| p.certified_speed().map(|v| (k, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let at = |d: f64| GridPoint {
        step_length: d,
        ..points[k].grid_point()
    };
    let certified = |d: f64| solve_point(inputs, at(d)).certified_speed();
    let screened = |d: f64| screen_point(inputs, at(d));
    let lo = points[k.saturating_sub(1)].step_length_m;
    let hi = points[(k + 1).min(points.len() - 1)].step_length_m;
    let above = (k..points.len())
        .find(|&j| points[j].certified_speed().is_none())
        .map(|j| (points[j - 1].step_length_m, points[j].step_length_m));
    let (fastest, longest) = rayon::join(
        || fastest_certified(inputs, &points[k], (lo, hi), &screened, &certified),
        || above.map(|(ok, bad)| longest_certified((ok, bad), &screened, &certified)),
    );
    Some(Best {
        fastest,
        longest_feasible_m: longest,
    })
}

/// The speed of a step length by the cheap solve ([`screened_speed`]); a step that cannot
/// be built or solved has none.
fn screen_point(inputs: &SweepInputs, at: GridPoint) -> Option<f64> {
    let step = inputs.step(inputs.gait(at)).ok()?;
    screened_speed(&step, &inputs.solve_options())
        .ok()
        .flatten()
}

/// A speed function of the step length (`None`: no admissible step).
type SpeedOf<'a> = dyn Fn(f64) -> Option<f64> + Sync + 'a;

/// The fastest certified point: golden section on the screened speeds in `(lo, hi)` around
/// the grid's best point `best`, the step length it settles on certified; where that is not
/// certified, golden section on certified solves.
fn fastest_certified(
    inputs: &SweepInputs,
    best: &SweepPoint,
    bracket: (f64, f64),
    screened: &SpeedOf,
    certified: &SpeedOf,
) -> SweepPoint {
    let grid = (best.step_length_m, best.certified_speed());
    let solved = |d: f64| {
        solve_point(
            inputs,
            GridPoint {
                step_length: d,
                ..best.grid_point()
            },
        )
    };
    let (d, _) = golden_section(screened, bracket, grid);
    if d == best.step_length_m {
        return best.clone();
    }
    let point = solved(d);
    if point.certified_speed().is_some() {
        return better(point, best);
    }
    let (d, _) = golden_section(certified, bracket, grid);
    if d == best.step_length_m {
        best.clone()
    } else {
        solved(d)
    }
}

/// The faster of two points, `grid` when they are equally fast.
fn better(point: SweepPoint, grid: &SweepPoint) -> SweepPoint {
    let speed = |p: &SweepPoint| p.certified_speed().unwrap_or(f64::NEG_INFINITY);
    if speed(&point) > speed(grid) {
        point
    } else {
        grid.clone()
    }
}

/// The step length of the fastest `speed` found by golden-section search of the bracket
/// `(lo, hi)` to [`REFINE_TOL`], starting from the grid's best `(step length, speed)`.
fn golden_section(
    speed: &SpeedOf,
    (lo, hi): (f64, f64),
    start: (f64, Option<f64>),
) -> (f64, Option<f64>) {
    let key = |v: Option<f64>| v.unwrap_or(f64::NEG_INFINITY);
    let mut best = start;
    let (mut a, mut b) = (lo, hi);
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut v1, mut v2) = (speed(x1), speed(x2));
    while b - a > REFINE_TOL {
        if key(v1) >= key(v2) {
            b = x2;
            (x2, v2) = (x1, v1);
            x1 = b - g * (b - a);
            v1 = speed(x1);
        } else {
            a = x1;
            (x1, v1) = (x2, v2);
            x2 = a + g * (b - a);
            v2 = speed(x2);
        }
        for (x, v) in [(x1, v1), (x2, v2)] {
            if key(v) > key(best.1) {
                best = (x, v);
            }
        }
    }
    best
}

/// The longest certified step length between the certified `ok` and the uncertified `bad`:
/// bisection on the screened speeds, its answer certified; where that is not certified,
/// bisection on certified solves.
fn longest_certified((ok, bad): (f64, f64), screened: &SpeedOf, certified: &SpeedOf) -> f64 {
    let d = longest_feasible(screened, ok, bad);
    if d == ok || certified(d).is_some() {
        d
    } else {
        longest_feasible(certified, ok, bad)
    }
}

/// The longest step length with a `speed` between `ok` (which has one) and `bad`, by
/// bisection to [`REFINE_TOL`].
fn longest_feasible(speed: &SpeedOf, mut ok: f64, mut bad: f64) -> f64 {
    while bad - ok > REFINE_TOL {
        let mid = 0.5 * (ok + bad);
        if speed(mid).is_some() {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    ok
}

/// [`refine`] on every line of `grid` (each `s_c` and `mu`, in the grid's order) of the
/// solved `points`; lines without a solved point give nothing.
pub fn refine_grid(inputs: &SweepInputs, grid: &SweepGrid, points: &[SweepPoint]) -> Vec<Best> {
    let lines: Vec<(f64, f64)> = grid
        .mu
        .iter()
        .flat_map(|&mu| grid.s_c.iter().map(move |&s_c| (mu, s_c)))
        .collect();
    // Lines are refined in parallel; `collect` keeps the grid's order.
    lines
        .par_iter()
        .filter_map(|&(mu, s_c)| {
            let mut line: Vec<SweepPoint> = points
                .iter()
                .filter(|p| p.mu == mu && p.s_c == s_c)
                .cloned()
                .collect();
            line.sort_by(|a, b| a.step_length_m.total_cmp(&b.step_length_m));
            refine(inputs, &line)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_values_are_the_decimals_a_user_types() {
        let eleven = SweepGrid::linspace(0.30, 0.55, 11);
        assert_eq!(eleven[6], 0.45);
        assert_eq!(eleven[5], 0.425);
        assert_eq!(eleven[10], 0.55);
        let twenty_one = SweepGrid::linspace(0.30, 0.55, 21);
        for (i, v) in eleven.iter().enumerate() {
            assert_eq!(twenty_one[2 * i], *v, "point {i}");
        }
        assert_eq!(twenty_one[1], 0.3125);
        // A third does not terminate: the same rational gives the same value in both grids.
        let four = SweepGrid::linspace(0.1, 0.2, 4);
        let seven = SweepGrid::linspace(0.1, 0.2, 7);
        assert_eq!(four[1], seven[2]);
        assert_eq!(four[2], seven[4]);
    }

    fn inputs() -> SweepInputs {
        let robot: Robot = serde_json::from_str(include_str!("../../../data/robots/table2.json"))
            .unwrap_or_else(|e| panic!("{e}"));
        SweepInputs {
            robot,
            pattern: Pattern::default(),
            solver: SweepSolver::default(),
        }
    }

    #[test]
    fn a_wrong_screen_still_gives_the_certified_answer() {
        // Feasible below 0.4672 m, fastest at 0.4548 m: a certified speed of this shape.
        let certified = |d: f64| (d < 0.4672).then(|| 2.75 - (d - 0.4548).powi(2));
        let truth = longest_feasible(&certified, 0.45, 0.475);
        assert!((truth - 0.4672).abs() <= REFINE_TOL, "{truth}");
        // The screen never rejects what certifies (module documentation of `refine`), but it
        // may accept what does not.
        let everywhere = |_: f64| Some(1.0);
        let right = |d: f64| certified(d);
        for screen in [&everywhere as &SpeedOf, &right] {
            assert_eq!(longest_certified((0.45, 0.475), screen, &certified), truth);
        }
        let start = (0.45, certified(0.45));
        let (d, v) = golden_section(&certified, (0.425, 0.475), start);
        assert!((d - 0.4548).abs() <= REFINE_TOL && v > start.1, "{d} {v:?}");
    }

    #[test]
    fn the_screened_refinement_settles_where_the_certified_one_does() {
        let inputs = inputs();
        let grid = SweepGrid {
            step_lengths: SweepGrid::linspace(0.425, 0.475, 3),
            s_c: vec![0.8],
            mu: vec![0.2],
        };
        let points: Vec<SweepPoint> = grid
            .points()
            .into_iter()
            .map(|p| solve_point(&inputs, p))
            .collect();
        let best = refine(&inputs, &points).unwrap_or_else(|| panic!("no certified point"));
        let certified = |d: f64| {
            let at = GridPoint {
                step_length: d,
                ..points[1].grid_point()
            };
            solve_point(&inputs, at).certified_speed()
        };
        let start = (points[1].step_length_m, points[1].certified_speed());
        let (d, v) = golden_section(&certified, (0.425, 0.475), start);
        assert_eq!(best.fastest.step_length_m, d);
        assert_eq!(best.fastest.certified_speed(), v);
        assert_eq!(best.fastest.status, PointStatus::Ok);
    }

    #[test]
    fn a_difference_names_its_key() {
        let a = inputs();
        assert_eq!(a.difference(&a.clone()), None);
        let mut b = a.clone();
        b.robot.links.shin.mass = 1e308;
        let d = a.difference(&b).unwrap_or_else(|| panic!("no difference"));
        assert_eq!(d.key, "robot.links.shin.mass");
        assert_eq!((d.recorded.as_str(), d.given.as_str()), ("5.7", "1e308"));
        let mut c = a.clone();
        c.solver.ni.boundary = stride_phase::Boundary::ToRest;
        let d = a.difference(&c).unwrap_or_else(|| panic!("no difference"));
        assert_eq!(d.key, "solver.ni.boundary");
        assert_eq!(
            (d.recorded.as_str(), d.given.as_str()),
            ("periodic", "to_rest")
        );
        let mut m = a.clone();
        m.solver.method = Method::Subsets;
        let d = a.difference(&m).unwrap_or_else(|| panic!("no difference"));
        assert_eq!(
            (d.key.as_str(), d.given.as_str()),
            ("solver.method", "subsets")
        );
    }

    #[test]
    fn a_provenance_reads_back_what_it_wrote() {
        let p = Provenance {
            inputs: inputs(),
            grid: SweepGrid {
                step_lengths: SweepGrid::linspace(0.3, 0.55, 11),
                s_c: vec![0.8],
                mu: vec![0.2],
            },
            shard: Shard { index: 2, count: 3 },
        };
        let text = serde_json::to_string(&p).unwrap_or_default();
        let back: Provenance = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, p);
        assert_eq!(p.shard.points(&p.grid).len(), 4);
        let broken = Shard { index: 0, count: 0 };
        assert!(!broken.is_valid());
        assert!(broken.points(&p.grid).is_empty());
        assert!(serde_json::from_str::<SweepPoint>(&text).is_err());
    }
}
