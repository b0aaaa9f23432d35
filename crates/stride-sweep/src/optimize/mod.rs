//! The fastest gait within bounds (`stride optimize`): the walking speed maximized over
//! the step length, `s_c` and any numeric key of the walking pattern, every candidate
//! solved and certified as a sweep point is ([`solve_gait`], [`point_of`]), by multi-start
//! Nelder–Mead ([`search()`]); then what limits the best gait (the saturated constraints,
//! the active bounds, its neighbours along each key), a 1-D slice through it along each
//! key, and the paper-pattern optimum it is compared with: the gait's own pattern at its
//! best step length, by the sweep's grid and refinement ([`sweep`], [`refine`]).
//!
//! A candidate that is infeasible, unbounded, out of reach, geometrically impossible, or
//! solved but not certified is a violated constraint: it takes the value
//! [`SearchOptions::worst`] (0 km/h) and the simplex moves away from it.

pub mod keys;
pub mod nelder_mead;
pub mod report;
pub mod rng;
pub mod search;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stride_biped::{Solution, Step};
use stride_gait::Gait;

pub use keys::{check_bounds, default_bounds, gait_at, Bound, Key};
pub use report::{saturation, ActiveBound, KeyReport, Probe, Saturation, SlicePoint};
pub use search::{search, SearchOptions, StartRun, Trial};

use crate::error::OptimizeError;
use crate::log::SweepResult;
use crate::sweep::{
    point_of, refine, solve_gait, sweep, GridPoint, SweepGrid, SweepInputs, SweepPoint,
};

/// Most evaluations of one search.
pub const MAX_BUDGET: usize = 1_000_000;
/// Most starts.
pub const MAX_STARTS: usize = 1024;

/// Options of an optimization, with their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeOptions {
    /// The search: starts, budget, seed, simplex and tolerances ([`SearchOptions`]'s
    /// defaults: 4 starts, 1000 evaluations, seed 1).
    pub search: SearchOptions,
    /// Points of each 1-D slice, evenly spaced over the key's range (default 21).
    pub slice_points: usize,
    /// The neighbours of the best gait along each key: the key moved by this fraction of
    /// its range (default 1e-3).
    pub probe_step: f64,
    /// A bound is active when the best value lies within this fraction of the range of it
    /// (default 1e-3).
    pub active_tolerance: f64,
    /// Step lengths of the paper-pattern sweep, evenly spaced over the step-length range,
    /// before the refinement (default 11).
    pub baseline_count: usize,
}

impl Default for OptimizeOptions {
    fn default() -> OptimizeOptions {
        OptimizeOptions {
            search: SearchOptions::default(),
            slice_points: 21,
            probe_step: 1e-3,
            active_tolerance: 1e-3,
            baseline_count: 11,
        }
    }
}

impl OptimizeOptions {
    /// Check the counts and fractions: 1 to [`MAX_STARTS`] starts, a budget of at least
    /// one evaluation per start and at most [`MAX_BUDGET`], 2 to 10000 slice points, 2 to
    /// 10000 baseline step lengths, the fractions in `(0, 1)`.
    pub fn check(&self) -> Result<(), OptimizeError> {
        let s = &self.search;
        let fail = |option, range, value: String| {
            Err(OptimizeError::Option {
                option,
                range,
                value,
            })
        };
        if !(1..=MAX_STARTS).contains(&s.starts) {
            return fail("--starts", "1 to 1024", s.starts.to_string());
        }
        if !(s.starts..=MAX_BUDGET).contains(&s.budget) {
            return fail(
                "--budget",
                "at least --starts and at most 1000000",
                s.budget.to_string(),
            );
        }
        if !(2..=10_000).contains(&self.slice_points) {
            return fail("slice_points", "2 to 10000", self.slice_points.to_string());
        }
        if !(2..=10_000).contains(&self.baseline_count) {
            return fail(
                "baseline_count",
                "2 to 10000",
                self.baseline_count.to_string(),
            );
        }
        for (option, v) in [
            ("initial_step", s.initial_step),
            ("x_tolerance", s.x_tolerance),
            ("probe_step", self.probe_step),
            ("active_tolerance", self.active_tolerance),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return fail(option, "between 0 and 1", v.to_string());
            }
        }
        Ok(())
    }
}

/// What an optimization was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeProvenance {
    /// The robot, the gait file's pattern and the solver options.
    pub inputs: SweepInputs,
    /// The gait file: the start of the search and the values of the keys not varied.
    pub gait: Gait,
    /// The varied keys and their ranges.
    pub bounds: Vec<Bound>,
    /// The options.
    pub options: OptimizeOptions,
}

/// The best gait found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestGait {
    /// The gait (`best_gait.json`).
    pub gait: Gait,
    /// Its walking speed, km/h.
    pub speed_kmh: f64,
    /// Its step time, s.
    pub step_time_s: f64,
    /// The start that found it, from 0.
    pub start: usize,
    /// Its evaluation within that start, from 0.
    pub evaluation: usize,
    /// Each varied key: its value, the bound it rests on, its neighbours.
    pub keys: Vec<KeyReport>,
    /// The constraints saturated along its optimal step.
    pub saturated: Vec<Saturation>,
}

/// How much faster the best gait walks than the paper-pattern optimum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Improvement {
    /// The difference of the speeds, km/h.
    pub speed_kmh: f64,
    /// The same, in per cent of the paper-pattern optimum.
    pub percent: f64,
}

/// What one start did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSummary {
    /// Its index, from 0.
    pub start: usize,
    /// The values of the varied keys at its first point, in the order of the bounds
    /// (`None`: no certified first point was found).
    pub first: Option<Vec<f64>>,
    /// Its evaluations.
    pub evaluations: usize,
    /// Its restarts from its best point.
    pub restarts: usize,
    /// Whether it converged (rather than spent its budget).
    pub converged: bool,
    /// The highest certified speed it found, km/h.
    pub best_speed_kmh: Option<f64>,
}

/// `optimize.json`: the summary of an optimization.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeReport {
    /// What it was computed from.
    pub provenance: OptimizeProvenance,
    /// The best certified gait (`None`: no candidate was certified).
    pub best: Option<BestGait>,
    /// The paper-pattern optimum: the fastest certified point of the gait file's pattern
    /// over the step length, refined to 1 mm as a sweep refines it.
    pub baseline: Option<SweepPoint>,
    /// The best gait against the baseline.
    pub improvement: Option<Improvement>,
    /// Each start.
    pub starts: Vec<StartSummary>,
    /// Evaluations of the search, all starts.
    pub evaluations: usize,
}

/// The result of an optimization: the summary, every evaluation, the slices, and the best
/// step solved.
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The summary (`optimize.json`).
    pub report: OptimizeReport,
    /// Each start with its evaluations.
    pub runs: Vec<StartRun<SweepPoint>>,
    /// The 1-D slices through the best gait, key by key in increasing value.
    pub slices: Vec<SlicePoint>,
    /// The best gait's step, solved and certified.
    pub best: Option<(Step, Solution)>,
}

/// The part of an optimization a solve belongs to (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The paper-pattern sweep over step length and its refinement.
    Baseline,
    /// The search.
    Search,
    /// The slices and the neighbours of the best gait.
    Slices,
}

/// Call-back after each solve, with its stage and point.
pub type Progress<'a> = dyn Fn(Stage, &SweepPoint) + Sync + 'a;

/// Maximize the walking speed of `gait` on `inputs`' robot over `bounds` (see the module
/// documentation); `progress` is called after each solve. Errors only for a bad request
/// ([`check_bounds`], [`OptimizeOptions::check`]); run it in a `rayon` pool to choose the
/// threads (the result does not depend on them).
pub fn optimize(
    inputs: &SweepInputs,
    gait: &Gait,
    bounds: &[Bound],
    options: &OptimizeOptions,
    progress: &Progress<'_>,
) -> Result<Optimized, OptimizeError> {
    check_bounds(bounds, gait)?;
    options.check()?;
    let baseline = baseline(inputs, gait, bounds, options, progress);
    let objective = |u: &[f64]| {
        let g = gait_at(gait, bounds, u);
        let point = point_of(&g, &solve_gait(inputs, g));
        progress(Stage::Search, &point);
        (point.certified_speed(), point)
    };
    let first: Vec<f64> = bounds.iter().map(|b| b.fraction(b.key.get(gait))).collect();
    let runs = search(&objective, &first, &options.search);
    let starts = runs.iter().map(|r| start_summary(r, bounds)).collect();
    let evaluations = runs.iter().map(|r| r.trials.len()).sum();
    let found = best_trial(&runs);
    let (best, slices, solved) = match found {
        Some((start, evaluation)) => {
            let trial = &runs[start].trials[evaluation];
            let best_gait = gait_at(gait, bounds, &trial.u);
            let (keys, slices) = explore(inputs, &best_gait, bounds, trial, options, progress);
            let solved = solve_gait(inputs, best_gait).ok();
            let best = BestGait {
                gait: best_gait,
                speed_kmh: trial.value.unwrap_or(f64::NAN),
                step_time_s: trial.record.step_time_s.unwrap_or(f64::NAN),
                start,
                evaluation,
                keys,
                saturated: solved
                    .as_ref()
                    .map(|(_, sol)| saturation(&sol.trajectory))
                    .unwrap_or_default(),
            };
            (Some(best), slices, solved)
        }
        None => (None, Vec::new(), None),
    };
    let improvement = improvement(best.as_ref(), baseline.as_ref());
    let report = OptimizeReport {
        provenance: OptimizeProvenance {
            inputs: inputs.clone(),
            gait: *gait,
            bounds: bounds.to_vec(),
            options: *options,
        },
        best,
        baseline,
        improvement,
        starts,
        evaluations,
    };
    Ok(Optimized {
        report,
        runs,
        slices,
        best: solved,
    })
}

/// The step-length range of the paper-pattern sweep: the varied one, or the default one
/// ([`default_bounds`]) when the step length is not varied.
fn step_length_range(gait: &Gait, bounds: &[Bound]) -> Bound {
    bounds
        .iter()
        .chain(&default_bounds(gait))
        .find(|b| b.key == Key::StepLength)
        .copied()
        .unwrap_or(Bound {
            key: Key::StepLength,
            lo: gait.step_length,
            hi: gait.step_length,
        })
}

/// The paper-pattern optimum: the gait file's pattern, `s_c` and `mu` swept over the
/// step-length range and refined ([`sweep`], [`refine`], [`SweepResult::best_of`]).
fn baseline(
    inputs: &SweepInputs,
    gait: &Gait,
    bounds: &[Bound],
    options: &OptimizeOptions,
    progress: &Progress<'_>,
) -> Option<SweepPoint> {
    let range = step_length_range(gait, bounds);
    let paper = SweepInputs {
        pattern: gait.pattern,
        ..inputs.clone()
    };
    let points: Vec<GridPoint> = SweepGrid::linspace(range.lo, range.hi, options.baseline_count)
        .into_iter()
        .map(|step_length| GridPoint {
            step_length,
            s_c: gait.s_c,
            mu: gait.mu,
        })
        .collect();
    let solved = sweep(&paper, &points, &|p| progress(Stage::Baseline, p));
    let refined: Vec<_> = refine(&paper, &solved).into_iter().collect();
    SweepResult::best_of(&solved, &refined)
}

/// The start and evaluation of the highest certified speed of all starts (the first of
/// equal ones, in start order).
fn best_trial(runs: &[StartRun<SweepPoint>]) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for (k, run) in runs.iter().enumerate() {
        if let Some(i) = run.best() {
            let v = run.trials[i].value.unwrap_or(f64::NEG_INFINITY);
            if best.is_none_or(|(_, _, b)| v > b) {
                best = Some((k, i, v));
            }
        }
    }
    best.map(|(k, i, _)| (k, i))
}

fn start_summary(run: &StartRun<SweepPoint>, bounds: &[Bound]) -> StartSummary {
    StartSummary {
        start: run.start,
        first: run
            .first
            .as_ref()
            .map(|u| bounds.iter().zip(u).map(|(b, &x)| b.at(x)).collect()),
        evaluations: run.trials.len(),
        restarts: run.restarts,
        converged: run.converged,
        best_speed_kmh: run.best().and_then(|i| run.trials[i].value),
    }
}

fn improvement(best: Option<&BestGait>, baseline: Option<&SweepPoint>) -> Option<Improvement> {
    let v = best?.speed_kmh;
    let v0 = baseline?.certified_speed()?;
    Some(Improvement {
        speed_kmh: v - v0,
        percent: 100.0 * (v - v0) / v0,
    })
}

/// One solve of the slices: key `i` at the fraction `u` of its range.
struct SliceJob {
    key: usize,
    u: f64,
}

/// The slices through the best gait along each key and its neighbours, solved in
/// parallel: the [`KeyReport`] of each key and the slice points in increasing value.
fn explore(
    inputs: &SweepInputs,
    best: &Gait,
    bounds: &[Bound],
    trial: &Trial<SweepPoint>,
    options: &OptimizeOptions,
    progress: &Progress<'_>,
) -> (Vec<KeyReport>, Vec<SlicePoint>) {
    let grid = SweepGrid::linspace(0.0, 1.0, options.slice_points);
    let h = options.probe_step;
    let mut jobs = Vec::new();
    for (i, &ui) in trial.u.iter().enumerate() {
        let near = [ui - h, ui + h]
            .into_iter()
            .filter(|x| (0.0..=1.0).contains(x));
        jobs.extend(
            grid.iter()
                .copied()
                .chain(near)
                .map(|u| SliceJob { key: i, u }),
        );
    }
    let solved: Vec<SweepPoint> = jobs
        .par_iter()
        .map(|job| {
            let mut g = *best;
            bounds[job.key].key.set(&mut g, bounds[job.key].at(job.u));
            let point = point_of(&g, &solve_gait(inputs, g));
            progress(Stage::Slices, &point);
            point
        })
        .collect();
    let probe = |i: usize, u: f64| {
        jobs.iter()
            .zip(&solved)
            .find(|(j, _)| j.key == i && j.u == u)
            .map(|(_, p)| Probe::new(bounds[i].at(u), p))
    };
    let keys = bounds
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let ui = trial.u[i].clamp(0.0, 1.0);
            let active = if ui <= options.active_tolerance {
                Some(ActiveBound::Lower)
            } else if ui >= 1.0 - options.active_tolerance {
                Some(ActiveBound::Upper)
            } else {
                None
            };
            KeyReport {
                key: b.key,
                lo: b.lo,
                hi: b.hi,
                value: b.key.get(best),
                active_bound: active,
                below: probe(i, ui - h),
                above: probe(i, ui + h),
            }
        })
        .collect();
    let mut slices: Vec<SlicePoint> = jobs
        .iter()
        .zip(solved)
        .map(|(j, point)| SlicePoint {
            key: bounds[j.key].key,
            value: bounds[j.key].at(j.u),
            point,
        })
        .chain(bounds.iter().map(|b| SlicePoint {
            key: b.key,
            value: b.key.get(best),
            point: trial.record.clone(),
        }))
        .collect();
    slices.sort_by(|a, b| a.key.cmp(&b.key).then(a.value.total_cmp(&b.value)));
    (keys, slices)
}
