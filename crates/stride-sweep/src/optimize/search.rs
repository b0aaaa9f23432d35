//! Multi-start Nelder–Mead over the unit cube `[0, 1]^n`, maximizing an objective that may
//! be undefined (a constraint violated): the search engine of `stride optimize`, generic so
//! that its behaviour is tested on synthetic objectives.
//!
//! - **Bounds**: the simplex moves freely; a point `u` is evaluated at its projection
//!   `clamp(u)` onto the cube, and its value is lowered by [`SearchOptions::penalty`] times
//!   the distance `|u - clamp(u)|_1`, so that the simplex returns into the cube and a
//!   maximum on a face is reached from inside.
//! - **Constraints**: a point whose objective is undefined (`None`) takes the value
//!   [`SearchOptions::worst`], below every defined value; the simplex contracts away from it.
//! - **Starts**: start 0 begins at the given point, start `k > 0` at a uniform random point
//!   of stream `k` of the seed ([`SplitMix64::stream`]); a start whose first point is
//!   undefined draws further random points, at most [`SearchOptions::probes`] in all, and
//!   gives up if none is defined. After a converged run the method restarts from its best
//!   point with a fresh simplex, until a restart gains less than the value tolerance or the
//!   budget is spent.
//! - **Determinism**: each start has its own generator, budget and cache and runs on its
//!   own, so the result does not depend on the number of threads or their timing.

use std::collections::HashMap;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::nelder_mead::{minimize, Tolerances};
use super::rng::SplitMix64;

/// Options of the search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchOptions {
    /// Number of starts (default 4).
    pub starts: usize,
    /// Evaluations of the objective for all starts together (default 1000), shared evenly
    /// (the first starts take the remainder); a point already evaluated by its start is
    /// not evaluated again and costs nothing.
    pub budget: usize,
    /// Seed of the random start points (default 1).
    pub seed: u64,
    /// Edge of the first simplex in each coordinate, as a fraction of the range (default
    /// 0.1), towards the inside of the cube.
    pub initial_step: f64,
    /// Convergence: every vertex within this fraction of the range of the best in each
    /// coordinate (default 1e-4) ...
    pub x_tolerance: f64,
    /// ... and within this of the best value (default 1e-6, in the objective's unit).
    pub f_tolerance: f64,
    /// Most random points a start draws to find a defined first point (default 40).
    pub probes: usize,
    /// The value of a point whose objective is undefined (default 0: a speed of 0 km/h).
    pub worst: f64,
    /// Value lost per unit of distance outside the cube (default 1).
    pub penalty: f64,
}

impl Default for SearchOptions {
    fn default() -> SearchOptions {
        SearchOptions {
            starts: 4,
            budget: 1000,
            seed: 1,
            initial_step: 0.1,
            x_tolerance: 1e-4,
            f_tolerance: 1e-6,
            probes: 40,
            worst: 0.0,
            penalty: 1.0,
        }
    }
}

/// One evaluation of the objective: the point, its value, and what the objective recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial<T> {
    /// The point in the unit cube.
    pub u: Vec<f64>,
    /// The objective's value (`None`: a constraint is violated).
    pub value: Option<f64>,
    /// The objective's record of the evaluation.
    pub record: T,
}

/// What one start did.
#[derive(Debug, Clone, PartialEq)]
pub struct StartRun<T> {
    /// Its index, from 0.
    pub start: usize,
    /// The first point of its simplex (`None`: no defined point was found).
    pub first: Option<Vec<f64>>,
    /// Every evaluation, in order.
    pub trials: Vec<Trial<T>>,
    /// How many times the method restarted from its best point.
    pub restarts: usize,
    /// Whether it stopped converged (a restart gained less than the value tolerance)
    /// rather than for the spent budget.
    pub converged: bool,
}

impl<T> StartRun<T> {
    /// The index of the trial with the highest defined value (the first of equal ones).
    pub fn best(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, t) in self.trials.iter().enumerate() {
            if let Some(v) = t.value {
                if best.is_none_or(|(_, b)| v > b) {
                    best = Some((i, v));
                }
            }
        }
        best.map(|(i, _)| i)
    }
}

/// The objective of a search: the value at a point of the unit cube (`None`: undefined)
/// and a record of the evaluation.
pub type SearchObjective<'a, T> = dyn Fn(&[f64]) -> (Option<f64>, T) + Sync + 'a;

/// Maximize `objective` over the unit cube from `first` (start 0) and random points
/// (see the module documentation), the starts in parallel.
pub fn search<T: Send>(
    objective: &SearchObjective<'_, T>,
    first: &[f64],
    options: &SearchOptions,
) -> Vec<StartRun<T>> {
    (0..options.starts)
        .into_par_iter()
        .map(|k| {
            let budget =
                options.budget / options.starts + usize::from(k < options.budget % options.starts);
            let given = (k == 0).then(|| first.to_vec());
            run_start(objective, (k, first.len()), given, budget, options)
        })
        .collect()
}

/// The evaluations of one start: a budget and a cache of the points already evaluated.
struct Evaluator<'a, 'o, T> {
    objective: &'a SearchObjective<'o, T>,
    trials: Vec<Trial<T>>,
    cache: HashMap<Vec<u64>, Option<f64>>,
    budget: usize,
}

impl<T> Evaluator<'_, '_, T> {
    /// The value at `u` in the cube, `None` when the budget is spent.
    fn at(&mut self, u: &[f64]) -> Option<Option<f64>> {
        let key: Vec<u64> = u.iter().map(|x| x.to_bits()).collect();
        if let Some(&v) = self.cache.get(&key) {
            return Some(v);
        }
        if self.trials.len() >= self.budget {
            return None;
        }
        let (value, record) = (self.objective)(u);
        self.cache.insert(key, value);
        self.trials.push(Trial {
            u: u.to_vec(),
            value,
            record,
        });
        Some(value)
    }

    /// The value the simplex minimizes at `u` anywhere: minus the objective at the
    /// projection, or minus [`SearchOptions::worst`], plus the penalty for the distance.
    fn penalized(&mut self, u: &[f64], options: &SearchOptions) -> Option<f64> {
        let c: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        let outside: f64 = u.iter().zip(&c).map(|(a, b)| (a - b).abs()).sum();
        let value = self.at(&c)?.unwrap_or(options.worst);
        Some(-value + options.penalty * outside)
    }
}

/// The first simplex's edges from `u`: [`SearchOptions::initial_step`] in each coordinate,
/// towards the inside of the cube.
fn steps(u: &[f64], step: f64) -> Vec<f64> {
    u.iter()
        .map(|&x| if x + step <= 1.0 { step } else { -step })
        .collect()
}

/// Start `k`: its first point (`given`, or random), then Nelder–Mead with restarts.
fn run_start<T>(
    objective: &SearchObjective<'_, T>,
    (k, dim): (usize, usize),
    given: Option<Vec<f64>>,
    budget: usize,
    options: &SearchOptions,
) -> StartRun<T> {
    let mut e = Evaluator {
        objective,
        trials: Vec::new(),
        cache: HashMap::new(),
        budget,
    };
    let mut run = StartRun {
        start: k,
        first: None,
        trials: Vec::new(),
        restarts: 0,
        converged: false,
    };
    let first = first_point(&mut e, (k, dim), given, options);
    if let Some(u0) = &first {
        descend(&mut e, &mut run, u0, options);
    }
    run.first = first;
    run.trials = e.trials;
    run
}

/// The first defined point of start `k` in `dim` coordinates: `given` if defined, else the first defined of
/// random points, [`SearchOptions::probes`] tries in all.
fn first_point<T>(
    e: &mut Evaluator<'_, '_, T>,
    (k, dim): (usize, usize),
    given: Option<Vec<f64>>,
    options: &SearchOptions,
) -> Option<Vec<f64>> {
    let mut rng = SplitMix64::stream(options.seed, k);
    let mut candidate = given;
    for _ in 0..options.probes.max(1) {
        let u = candidate
            .take()
            .unwrap_or_else(|| (0..dim).map(|_| rng.next_f64()).collect());
        let u: Vec<f64> = u.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        if e.at(&u)?.is_some() {
            return Some(u);
        }
    }
    None
}

/// Nelder–Mead from `u0`, restarted from its best point while a restart gains at least the
/// value tolerance and the budget lasts.
fn descend<T>(
    e: &mut Evaluator<'_, '_, T>,
    run: &mut StartRun<T>,
    u0: &[f64],
    options: &SearchOptions,
) {
    let tol = Tolerances {
        x_tolerance: options.x_tolerance,
        f_tolerance: options.f_tolerance,
    };
    let mut u = u0.to_vec();
    let mut best = f64::INFINITY;
    loop {
        let mut f = |x: &[f64]| e.penalized(x, options);
        let Some(m) = minimize(&mut f, &u, &steps(&u, options.initial_step), &tol) else {
            return;
        };
        if !m.converged {
            return;
        }
        if best - m.f < options.f_tolerance {
            run.converged = true;
            return;
        }
        best = m.f;
        u = m.x.iter().map(|x| x.clamp(0.0, 1.0)).collect();
        run.restarts += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn best_of<T: Clone>(runs: &[StartRun<T>]) -> (Vec<f64>, f64) {
        runs.iter()
            .filter_map(|r| r.best().map(|i| &r.trials[i]))
            .filter_map(|t| t.value.map(|v| (t.u.clone(), v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or_else(|| panic!("no defined value"))
    }

    #[test]
    fn a_smooth_objective_converges_to_its_known_maximum() {
        // 3 - sum_i w_i (u_i - c_i)^2 in four dimensions: the maximum 3 at c.
        let c = [0.2, 0.65, 0.4, 0.9];
        let f = |u: &[f64]| {
            let d: f64 = u
                .iter()
                .zip(&c)
                .enumerate()
                .map(|(i, (a, b))| (1.0 + i as f64) * (a - b).powi(2))
                .sum();
            (Some(3.0 - d), ())
        };
        let options = SearchOptions {
            starts: 3,
            budget: 3000,
            ..SearchOptions::default()
        };
        let runs = search(&f, &[0.5; 4], &options);
        let (u, v) = best_of(&runs);
        for (a, b) in u.iter().zip(&c) {
            assert!((a - b).abs() < 1e-3, "{u:?}");
        }
        assert!((v - 3.0).abs() < 1e-6, "{v}");
        assert!(runs.iter().all(|r| r.converged), "every start converges");
    }

    #[test]
    fn a_maximum_on_a_face_and_next_to_an_undefined_region_is_reached() {
        // u0 - (u1 - 0.3)^2, undefined where u1 < 0.1 + u0 / 2 ... the maximum lies on the
        // face u0 = 1 at u1 = 0.6 (the constraint's edge, above the unconstrained 0.3).
        let f = |u: &[f64]| {
            let ok = u[1] >= 0.1 + 0.5 * u[0];
            (ok.then(|| u[0] - (u[1] - 0.3).powi(2)), ())
        };
        let options = SearchOptions {
            starts: 2,
            budget: 1000,
            ..SearchOptions::default()
        };
        let runs = search(&f, &[0.2, 0.9], &options);
        let (u, v) = best_of(&runs);
        assert!((u[0] - 1.0).abs() < 1e-3, "{u:?}");
        assert!((u[1] - 0.6).abs() < 1e-2, "{u:?}");
        assert!((v - 0.91).abs() < 1e-2, "{v}");
    }

    #[test]
    fn the_result_does_not_depend_on_the_threads_and_follows_the_seed() {
        let f = |u: &[f64]| {
            let v = (7.0 * u[0]).sin() * (5.0 * u[1]).cos() + u[2];
            ((u[0] + u[1] < 1.5).then_some(v), u[0])
        };
        let options = SearchOptions {
            starts: 5,
            budget: 400,
            seed: 42,
            ..SearchOptions::default()
        };
        let on = |threads: usize, options: &SearchOptions| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap_or_else(|e| panic!("{e}"))
                .install(|| search(&f, &[0.5; 3], options))
        };
        let one = on(1, &options);
        assert_eq!(one, on(2, &options));
        assert_eq!(one, on(1, &options));
        let other = on(
            1,
            &SearchOptions {
                seed: 43,
                ..options
            },
        );
        assert_eq!(one[0], other[0], "start 0 begins at the given point");
        assert_ne!(one[1], other[1], "another seed, other random starts");
        let spent: usize = one.iter().map(|r| r.trials.len()).sum();
        assert!(spent <= 400, "{spent}");
    }

    #[test]
    fn an_undefined_start_draws_random_points_and_gives_up_after_the_probes() {
        let nowhere = |_: &[f64]| (None::<f64>, ());
        let options = SearchOptions {
            starts: 2,
            budget: 100,
            probes: 6,
            ..SearchOptions::default()
        };
        let runs = search(&nowhere, &[0.5, 0.5], &options);
        for r in &runs {
            assert_eq!(r.first, None);
            assert_eq!(r.trials.len(), 6);
        }
        // Defined only in a corner: start 0's given point is not, a random one is (19
        // random draws all miss a quarter of the square with probability 0.4 %).
        let corner = |u: &[f64]| ((u[0] > 0.5 && u[1] > 0.5).then_some(1.0), ());
        let more = SearchOptions {
            probes: 20,
            ..options
        };
        let runs = search(&corner, &[0.1, 0.1], &more);
        let first = runs[0]
            .first
            .clone()
            .unwrap_or_else(|| panic!("no first point"));
        assert!(first[0] > 0.5 && first[1] > 0.5);
        assert_eq!(runs[0].trials[0].u, vec![0.1, 0.1]);
    }
}
