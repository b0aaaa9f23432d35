//! The cross-check of the NI solver by the reachability solver, refined until its own grid
//! error is below the agreement bound.
//!
//! The reachability solver keeps `sddot` constant on each grid interval and imposes the
//! constraints at the middle of each interval: its step time converges to the exact one at
//! second order in the interval `h` (higher where the profile is smooth),
//! `T(h) = T + c h^2 + ...`. Its step time is therefore compared after Richardson
//! extrapolation of two grids, `T_0 = (4 T(N) - T(N / 2)) / 3` for `N` intervals, and only
//! where the difference of the two grids, `|T(N) - T(N / 2)|` (a bound of the finer grid's
//! own error for any order of convergence of at least one), is within the agreement bound
//! too; otherwise the next finer pair is tried, up to [`CrossCheckOptions::finest_grid`]
//! (docs/robustness.md shows the convergence).

use serde::{Deserialize, Serialize};
use stride_phase::{solve_reachability, Boundary, Outcome, ReachOptions, RegionField, SolveError};
use stride_polygon::RegionBounds;

/// Options of the cross-check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossCheckOptions {
    /// Largest admissible relative difference of the two solvers' step times (default
    /// `2e-3`, 0.2 %).
    pub bound: f64,
    /// The first, coarsest grid of the reachability solver for a step the NI solver finds
    /// (default 250 intervals); the pairs of the extrapolation are this and twice this, then
    /// twice and four times this, and so on. A pair is accepted only where the two grids
    /// differ by at most the bound, so a coarse first grid costs nothing in what agreement
    /// means: where it is too coarse for the step the next pairs are tried.
    pub first_grid: usize,
    /// The grid on which the reachability solver must confirm an NI answer of no step (it
    /// finds none there, or none on [`CrossCheckOptions::infeasible_grid`] either) or of an
    /// unlimited step (default 2000 intervals, the reachability solver's own default).
    pub confirm_grid: usize,
    /// The finest grid the refinement may use (default 256000 intervals: a corridor of the
    /// band a few per cent of `b` wide needs 128000 and 256000, docs/robustness.md).
    pub finest_grid: usize,
    /// The grid on which the reachability solver must find no step either when the NI
    /// solver finds none, if it finds one on [`CrossCheckOptions::confirm_grid`] (default
    /// 16000 intervals: a coarse grid checks the constraints at its nodes only, so it can
    /// step over a closure of the band).
    pub infeasible_grid: usize,
    /// The bounds of the reachability solver's regions (default
    /// [`RegionBounds::DEFAULT`]; [`crate::solve_step`] sets the NI solver's own, so both
    /// solvers answer the same problem).
    pub bounds: RegionBounds,
}

impl Default for CrossCheckOptions {
    fn default() -> Self {
        CrossCheckOptions {
            bound: 2.0e-3,
            first_grid: 250,
            confirm_grid: ReachOptions::default().intervals,
            finest_grid: 256_000,
            infeasible_grid: 16_000,
            bounds: RegionBounds::DEFAULT,
        }
    }
}

/// The outcome of the cross-check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CrossCheck {
    /// Both solvers find a step, the extrapolated reachability step time is within the
    /// bound of the NI solver's, and so is the difference of the two grids it comes from.
    Agree {
        /// Relative difference `|T_0 - T_NI| / T_NI` of the extrapolation.
        relative: f64,
        /// The reachability step time extrapolated to a zero interval, s.
        extrapolated_s: f64,
        /// The finer grid of the pair that agreed.
        grid: usize,
    },
    /// Both solvers find a step, and no extrapolation up to the finest grid is within the
    /// bound.
    Disagree {
        /// The smallest relative difference of any extrapolation.
        relative: f64,
        /// The finest grid tried.
        grid: usize,
    },
    /// The NI solver finds a step, the reachability solver none on any pair of grids up to
    /// the finest.
    NoReachabilityStep {
        /// The finest grid tried.
        grid: usize,
    },
    /// Neither solver finds a step.
    BothInfeasible {
        /// The finest grid on which the reachability solver found none.
        grid: usize,
    },
    /// Both solvers find that no constraint limits the step somewhere.
    BothUnbounded {
        /// The grid of the reachability solver.
        grid: usize,
    },
    /// The NI solver finds that no constraint limits the step, the reachability solver a
    /// bounded answer (a step or none).
    ReachabilityBounded {
        /// The grid of the reachability solver.
        grid: usize,
    },
    /// The NI solver finds no step, the reachability solver one (on the confirming grid and
    /// on [`CrossCheckOptions::infeasible_grid`]).
    ReachabilityStep {
        /// The reachability solver's step time on the infeasible grid, s.
        step_time_s: f64,
        /// That grid.
        grid: usize,
    },
}

impl CrossCheck {
    /// Whether the two solvers agree (on the step time, or on there being none).
    pub fn agrees(&self) -> bool {
        matches!(
            self,
            CrossCheck::Agree { .. }
                | CrossCheck::BothInfeasible { .. }
                | CrossCheck::BothUnbounded { .. }
        )
    }
}

/// What the NI solver found, as the cross-check compares it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NiAnswer {
    /// A step of this time, s.
    Step(f64),
    /// No step.
    NoStep,
    /// No constraint limits the step somewhere.
    Unbounded,
}

/// What the reachability solver finds on one grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    /// A step of this time, s.
    Step(f64),
    /// No step.
    NoStep,
    /// No constraint limits the step somewhere.
    Unbounded,
}

impl Reach {
    /// The step time, if a step was found.
    pub fn step_time(self) -> Option<f64> {
        match self {
            Reach::Step(t) => Some(t),
            Reach::NoStep | Reach::Unbounded => None,
        }
    }
}

/// The reachability solver's answer on `intervals`.
fn reachability<F: RegionField + ?Sized>(
    field: &F,
    boundary: Boundary,
    intervals: usize,
    bounds: RegionBounds,
) -> Result<Reach, SolveError> {
    let options = ReachOptions::default()
        .with_intervals(intervals)
        .with_boundary(boundary)
        .with_bounds(bounds);
    Ok(match solve_reachability(field, &options)? {
        Outcome::Feasible(r) => Reach::Step(r.step_time),
        Outcome::Infeasible(_) => Reach::NoStep,
        Outcome::Unbounded(_) => Reach::Unbounded,
    })
}

/// The grid of the reachability solver's first answer for the NI solver's answer `ni`:
/// [`CrossCheckOptions::first_grid`] for a step, [`CrossCheckOptions::confirm_grid`]
/// otherwise.
pub fn coarse_grid(ni: NiAnswer, options: &CrossCheckOptions) -> usize {
    match ni {
        NiAnswer::Step(_) => options.first_grid,
        NiAnswer::NoStep | NiAnswer::Unbounded => options.confirm_grid,
    }
}

/// The reachability solver's answer on the first grid for the NI solver's answer `ni`
/// ([`coarse_grid`]): its step time is the raw value `stride solve` prints beside the
/// cross-check.
pub fn coarse_answer<F: RegionField + ?Sized>(
    field: &F,
    boundary: Boundary,
    ni: NiAnswer,
    options: &CrossCheckOptions,
) -> Result<Reach, SolveError> {
    reachability(field, boundary, coarse_grid(ni, options), options.bounds)
}

/// Cross-check the NI solver's answer `ni` on `field` with `boundary`, given the
/// reachability solver's answer `coarse` on the first grid for it ([`coarse_answer`]): for a
/// step, the extrapolations `(4 T(2N) - T(N)) / 3` of the grids `N = first_grid,
/// 2 first_grid, ...` up to `finest_grid`, until one is within `bound` relative to the NI
/// step time and `|T(2N) - T(N)|` is too; for an infeasible step,
/// no reachability step on the confirming grid or on the infeasible grid; for an unbounded
/// one, an unbounded reachability answer on the confirming grid.
pub fn cross_check<F: RegionField + ?Sized>(
    field: &F,
    boundary: Boundary,
    ni: NiAnswer,
    coarse: Reach,
    options: &CrossCheckOptions,
) -> Result<CrossCheck, SolveError> {
    let grid = options.confirm_grid;
    match ni {
        NiAnswer::Step(t) => refine(field, boundary, t, coarse.step_time(), options),
        NiAnswer::NoStep => confirm_infeasible(field, boundary, coarse.step_time(), options),
        NiAnswer::Unbounded => Ok(match coarse {
            Reach::Unbounded => CrossCheck::BothUnbounded { grid },
            Reach::Step(_) | Reach::NoStep => CrossCheck::ReachabilityBounded { grid },
        }),
    }
}

/// [`cross_check`] of a step the NI solver finds, of time `t`.
fn refine<F: RegionField + ?Sized>(
    field: &F,
    boundary: Boundary,
    t: f64,
    coarse: Option<f64>,
    options: &CrossCheckOptions,
) -> Result<CrossCheck, SolveError> {
    let rel = |r: f64| (r - t).abs() / t;
    let mut previous = coarse;
    let mut best: Option<f64> = None;
    let mut grid = options.first_grid;
    while grid < options.finest_grid {
        grid = (2 * grid).min(options.finest_grid);
        let current = reachability(field, boundary, grid, options.bounds)?.step_time();
        if let (Some(p), Some(c)) = (previous, current) {
            let extrapolated = (4.0 * c - p) / 3.0;
            let d = rel(extrapolated);
            if d <= options.bound && (c - p).abs() <= options.bound * t {
                return Ok(CrossCheck::Agree {
                    relative: d,
                    extrapolated_s: extrapolated,
                    grid,
                });
            }
            best = Some(best.map_or(d, |b: f64| b.min(d)));
        }
        previous = current;
    }
    Ok(match best {
        Some(relative) => CrossCheck::Disagree { relative, grid },
        None => CrossCheck::NoReachabilityStep { grid },
    })
}

/// [`cross_check`] of a step the NI solver finds none for.
fn confirm_infeasible<F: RegionField + ?Sized>(
    field: &F,
    boundary: Boundary,
    coarse: Option<f64>,
    options: &CrossCheckOptions,
) -> Result<CrossCheck, SolveError> {
    if coarse.is_none() {
        return Ok(CrossCheck::BothInfeasible {
            grid: options.confirm_grid,
        });
    }
    let grid = options.infeasible_grid;
    Ok(
        match reachability(field, boundary, grid, options.bounds)?.step_time() {
            Some(step_time_s) => CrossCheck::ReachabilityStep { step_time_s, grid },
            None => CrossCheck::BothInfeasible { grid },
        },
    )
}
