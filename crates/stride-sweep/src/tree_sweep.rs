//! The sweep of a tree robot over knot gaits (docs/own_robot.md, "A sweep of knot gaits"):
//! a knot gait fixes its path and its step length, so the sweep is over a family of gait
//! files (the same design at several step lengths, or several designs) times a list of
//! friction coefficients `mu`. Every point (gait file x `mu`) is solved and certified by
//! [`solve_tree_step`] in parallel with `rayon`, or marked with its [`PointStatus`] and the
//! reason; the sweep goes on past it. The set is discrete: nothing is refined.
//!
//! Every input is read and checked before anything is solved ([`TreeSweep::read`]): a gait
//! file that does not read, names a contact point the robot lacks or breaks its contacts,
//! and a `mu` out of range are errors naming the file or the value.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stride_biped::tree_report::not_ok_reason;
use stride_biped::{solve_tree_step, StepError, TreeOutcome, TreeSolveOptions, TreeStep};
use stride_dynamics::{Description, Model, ModelError};
use stride_gait::{GaitError, GaitRanges, TreePath};
use thiserror::Error;

use crate::sweep::{PointStatus, MAX_POINTS};

/// An input of a knot-gait sweep that cannot be swept (nothing is solved).
#[derive(Debug, Error)]
pub enum TreeSweepError {
    /// No gait file was given.
    #[error("no gait file to sweep")]
    NoGait,
    /// The robot tree file cannot be read or is not a valid robot.
    #[error("cannot sweep the robot file {}", .file.display())]
    Robot {
        /// The robot file.
        file: PathBuf,
        /// Why, naming the key.
        #[source]
        source: ModelError,
    },
    /// A gait file cannot be read or is inconsistent with the robot.
    #[error("cannot sweep the gait file {}", .file.display())]
    Gait {
        /// The gait file.
        file: PathBuf,
        /// Why, naming the key, the line or the phase.
        #[source]
        source: GaitError,
    },
    /// A friction coefficient out of the model's range.
    #[error("mu {reason}")]
    Mu {
        /// The value.
        value: f64,
        /// The range it breaks.
        reason: String,
    },
    /// More points than one sweep may have.
    #[error("the sweep has {points} points ({gaits} gait files x {mu} mu values); at most {MAX_POINTS} are allowed")]
    TooManyPoints {
        /// Gait files x `mu` values.
        points: usize,
        /// Gait files.
        gaits: usize,
        /// `mu` values.
        mu: usize,
    },
}

/// One gait file of a sweep, read and checked against the robot.
#[derive(Debug, Clone)]
pub struct SweptGait {
    /// The file as given.
    pub file: PathBuf,
    /// Its step on the robot (with the file's own `mu`).
    pub step: TreeStep,
}

/// A knot-gait sweep: the robot's step for every gait file, the `mu` values and the solver
/// options every point is solved with.
#[derive(Debug, Clone)]
pub struct TreeSweep {
    /// The gait files in the order given.
    pub gaits: Vec<SweptGait>,
    /// The friction coefficients swept; empty: each gait file's own `mu`.
    pub mu: Vec<f64>,
    /// The options of every solve (a point is `ok` only when certified: keep the
    /// cross-check).
    pub options: TreeSolveOptions,
}

/// One point of the sweep to solve: a gait file (its index in [`TreeSweep::gaits`]) at one
/// `mu`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeGridPoint {
    /// Index of the gait file.
    pub gait: usize,
    /// Friction coefficient.
    pub mu: f64,
}

/// One solved point of a knot-gait sweep; `reason` says why when its status is not
/// [`PointStatus::Ok`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeSweepPoint {
    /// The gait file, as given.
    pub gait: PathBuf,
    /// Step length `D_s` of the gait file, m.
    pub step_length_m: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Minimum step time, s (`None` unless a step was found).
    pub step_time_s: Option<f64>,
    /// Walking speed `3.6 D_s / T`, km/h (`None` unless a step was found).
    pub speed_kmh: Option<f64>,
    /// `sdot(0)`, 1/s (`None` unless a step was found).
    pub sdot_start: Option<f64>,
    /// Certified, or why not.
    pub status: PointStatus,
    /// Where and which constraints, as `stride solve` gives it.
    pub reason: Option<String>,
}

impl TreeSweepPoint {
    /// The walking speed of a certified point (`None` for any other status).
    pub fn certified_speed(&self) -> Option<f64> {
        self.speed_kmh.filter(|_| self.status == PointStatus::Ok)
    }
}

/// The finished sweep: every point, and the fastest certified one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TreeSweepResult {
    /// Every point, `mu` slowest, the gait files in their order fastest.
    pub points: Vec<TreeSweepPoint>,
    /// The certified point of the highest speed (the first of equal ones), `None` when no
    /// point is certified.
    pub best: Option<TreeSweepPoint>,
}

impl TreeSweepResult {
    /// The result of `points`, with the fastest certified one.
    pub fn new(points: Vec<TreeSweepPoint>) -> TreeSweepResult {
        let best = points
            .iter()
            .filter_map(|p| p.certified_speed().map(|v| (p, v)))
            .fold(None::<(&TreeSweepPoint, f64)>, |best, (p, v)| match best {
                Some((_, w)) if w >= v => best,
                _ => Some((p, v)),
            })
            .map(|(p, _)| p.clone());
        TreeSweepResult { points, best }
    }
}

impl TreeSweep {
    /// Read the robot tree file `robot` and every gait file of `gaits` against it
    /// ([`TreePath::read`]), check every value of `mu` (0.001 to 10000, as a gait file's
    /// `mu`) and the number of points, before anything is solved.
    ///
    /// Errors: [`TreeSweepError::Robot`], [`TreeSweepError::Gait`] naming the first file
    /// that fails (with the key, line or phase), [`TreeSweepError::Mu`], [`TreeSweepError::NoGait`],
    /// [`TreeSweepError::TooManyPoints`].
    pub fn read(
        robot: &Path,
        gaits: &[PathBuf],
        mu: &[f64],
        options: TreeSolveOptions,
    ) -> Result<TreeSweep, TreeSweepError> {
        if gaits.is_empty() {
            return Err(TreeSweepError::NoGait);
        }
        for &value in mu {
            GaitRanges::MODEL
                .mu
                .check(value)
                .map_err(|reason| TreeSweepError::Mu { value, reason })?;
        }
        let points = gaits.len() * mu.len().max(1);
        if points > MAX_POINTS {
            return Err(TreeSweepError::TooManyPoints {
                points,
                gaits: gaits.len(),
                mu: mu.len(),
            });
        }
        let model = Description::from_path(robot)
            .and_then(|d| Model::new(&d))
            .map_err(|source| TreeSweepError::Robot {
                file: robot.to_path_buf(),
                source,
            })?;
        let gaits = gaits
            .iter()
            .map(|file| {
                TreePath::read(&model, file)
                    .map(|path| SweptGait {
                        file: file.clone(),
                        step: TreeStep::new(model.clone(), path),
                    })
                    .map_err(|source| TreeSweepError::Gait {
                        file: file.clone(),
                        source,
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TreeSweep {
            gaits,
            mu: mu.to_vec(),
            options,
        })
    }

    /// The points in their order: `mu` slowest, the gait files fastest; without `mu`
    /// values, each gait file at its own `mu`.
    pub fn points(&self) -> Vec<TreeGridPoint> {
        if self.mu.is_empty() {
            return (0..self.gaits.len())
                .map(|gait| TreeGridPoint {
                    gait,
                    mu: self.gaits[gait].step.path().mu(),
                })
                .collect();
        }
        self.mu
            .iter()
            .flat_map(|&mu| (0..self.gaits.len()).map(move |gait| TreeGridPoint { gait, mu }))
            .collect()
    }

    /// The step of the point `at`: its gait file's path with the point's `mu`.
    pub fn step(&self, at: TreeGridPoint) -> TreeStep {
        let step = &self.gaits[at.gait].step;
        TreeStep::new(step.model().clone(), step.path().with_mu(at.mu))
    }

    /// Solve and certify the point `at` ([`solve_tree_step`]) and record it: its status,
    /// its times and speed, or why there are none.
    pub fn solve_point(&self, at: TreeGridPoint) -> TreeSweepPoint {
        let step = self.step(at);
        let mut point = TreeSweepPoint {
            gait: self.gaits[at.gait].file.clone(),
            step_length_m: step.path().step_length(),
            mu: at.mu,
            step_time_s: None,
            speed_kmh: None,
            sdot_start: None,
            status: PointStatus::Ok,
            reason: None,
        };
        match solve_tree_step(&step, &self.options) {
            Ok(sol) => {
                point.status = sol.status.into();
                point.reason = not_ok_reason(&step, &sol, &self.options.ni.bounds);
                if let TreeOutcome::Step(t) = sol.outcome {
                    point.step_time_s = Some(t);
                    point.speed_kmh = sol.speed_kmh;
                    point.sdot_start = sol.trajectory.samples.first().map(|p| p.sdot);
                }
            }
            Err(e) => {
                point.status = match e {
                    StepError::Solver(_) => PointStatus::SolverFailed,
                    _ => PointStatus::Invalid,
                };
                point.reason = Some(e.to_string());
            }
        }
        point
    }
}

/// Solve every point of `sweep` in parallel (in the order of [`TreeSweep::points`],
/// identical whatever the number of threads: each point is solved on its own), calling
/// `done` as each finishes, and find the fastest certified point.
pub fn tree_sweep(sweep: &TreeSweep, done: &(dyn Fn(&TreeSweepPoint) + Sync)) -> TreeSweepResult {
    let points = sweep
        .points()
        .par_iter()
        .map(|&at| {
            let p = sweep.solve_point(at);
            done(&p);
            p
        })
        .collect();
    TreeSweepResult::new(points)
}
