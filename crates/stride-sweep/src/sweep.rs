//! The step-length sweep (Fig. 19): every point of a grid over step length (x `s_c` x `mu`)
//! solved in parallel with `rayon`, each either solved or marked with its reason, then the
//! fastest and the longest feasible step lengths refined to 1 mm by bracketing.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stride_dynamics::Robot;
use stride_gait::Gait;

use std::fmt;

use crate::certify::{Check, Status};
use crate::error::StepError;
use crate::solve::{solve_step, SolveOptions};
use crate::step::Step;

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
    /// No step exists.
    Infeasible,
    /// A leg cannot reach the step.
    OutOfReach,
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
            PointStatus::OutOfReach => f.write_str("out_of_reach"),
            PointStatus::SolverFailed => f.write_str("solver_failed"),
            PointStatus::Invalid => f.write_str("invalid"),
        }
    }
}

/// One point of a sweep; `reason` says why when its status is not [`PointStatus::Ok`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
}

/// The grid of a sweep: every combination of the three axes, step length varying fastest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepGrid {
    /// Step lengths, m.
    pub step_lengths: Vec<f64>,
    /// Values of `s_c`.
    pub s_c: Vec<f64>,
    /// Values of `mu`.
    pub mu: Vec<f64>,
}

impl SweepGrid {
    /// `count` evenly spaced values from `from` to `to` inclusive.
    pub fn linspace(from: f64, to: f64, count: usize) -> Vec<f64> {
        match count {
            0 => Vec::new(),
            1 => vec![from],
            n => (0..n)
                .map(|i| from + (to - from) * i as f64 / (n - 1) as f64)
                .collect(),
        }
    }

    /// The `(step_length, s_c, mu)` combinations in a fixed order.
    pub fn points(&self) -> Vec<(f64, f64, f64)> {
        let mut out = Vec::new();
        for &mu in &self.mu {
            for &s_c in &self.s_c {
                for &d in &self.step_lengths {
                    out.push((d, s_c, mu));
                }
            }
        }
        out
    }
}

/// Solve one point: the gait with this step length, `s_c` and `mu`.
pub fn solve_point(
    robot: &Robot,
    gait: &Gait,
    (d, s_c, mu): (f64, f64, f64),
    options: &SolveOptions,
) -> SweepPoint {
    let mut point = SweepPoint {
        step_length_m: d,
        s_c,
        mu,
        step_time_s: None,
        speed_kmh: None,
        sdot_start: None,
        status: PointStatus::Ok,
        reason: None,
    };
    let mut g = *gait;
    g.step_length = d;
    g.s_c = s_c;
    g.mu = mu;
    let solved = Step::new(robot.clone(), g).and_then(|step| solve_step(&step, options));
    match solved {
        Ok(sol) => {
            let s = sol.summary;
            point.status = s.status.into();
            if let Some(inf) = s.infeasible {
                point.reason = Some(inf.message);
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
    robot: &Robot,
    gait: &Gait,
    points: &[(f64, f64, f64)],
    options: &SolveOptions,
    done: &(dyn Fn(&SweepPoint) + Sync),
) -> Vec<SweepPoint> {
    points
        .par_iter()
        .map(|&p| {
            let r = solve_point(robot, gait, p, options);
            done(&r);
            r
        })
        .collect()
}

/// The refined answers of a sweep (for one `s_c`, `mu`), among certified points only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
pub fn refine(
    robot: &Robot,
    gait: &Gait,
    points: &[SweepPoint],
    options: &SolveOptions,
) -> Option<Best> {
    let (k, _) = points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| p.certified_speed().map(|v| (k, v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let (s_c, mu) = (points[k].s_c, points[k].mu);
    let eval = |d: f64| solve_point(robot, gait, (d, s_c, mu), options);
    let speed = |p: &SweepPoint| p.certified_speed().unwrap_or(f64::NEG_INFINITY);
    // Golden-section search on the bracket of the neighbours of the best grid point.
    let lo = points[k.saturating_sub(1)].step_length_m;
    let hi = points[(k + 1).min(points.len() - 1)].step_length_m;
    let (mut a, mut b) = (lo, hi);
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut p1, mut p2) = (eval(x1), eval(x2));
    let mut best = points[k].clone();
    while b - a > REFINE_TOL {
        if speed(&p1) >= speed(&p2) {
            b = x2;
            x2 = x1;
            p2 = p1.clone();
            x1 = b - g * (b - a);
            p1 = eval(x1);
        } else {
            a = x1;
            x1 = x2;
            p1 = p2.clone();
            x2 = a + g * (b - a);
            p2 = eval(x2);
        }
        for p in [&p1, &p2] {
            if speed(p) > speed(&best) {
                best = p.clone();
            }
        }
    }
    // Longest feasible: bisection between the last feasible and the first infeasible point.
    let mut longest = None;
    if let Some(j) = (k..points.len()).find(|&j| points[j].certified_speed().is_none()) {
        let (mut ok, mut bad) = (points[j - 1].step_length_m, points[j].step_length_m);
        while bad - ok > REFINE_TOL {
            let mid = 0.5 * (ok + bad);
            if eval(mid).certified_speed().is_some() {
                ok = mid;
            } else {
                bad = mid;
            }
        }
        longest = Some(ok);
    }
    Some(Best {
        fastest: best,
        longest_feasible_m: longest,
    })
}
