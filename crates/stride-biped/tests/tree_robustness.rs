//! Robustness over robots from the tree description (docs/robustness.md, "Tree robots"):
//! seeded random perturbations of the masses, centres of mass, inertias and torque limits
//! of the tree robots in `data/robots/` (the 7-link bipeds of Tables II and III as trees,
//! RABBIT) and of the friction coefficient of their knot gaits (Examples 1 and 2 sampled
//! from Table I, the leaning gait that is no Table I pattern, RABBIT's), solved end to end with
//! `solve_tree_step`. Every case must end in one outcome:
//!
//! - **certified**: status `ok`, which needs the exact check (equations of motion and every
//!   bound within `1e-6`, relative), the independent check of the exported rows and the
//!   cross-check with the reachability solver to pass; the suite also requires the exact
//!   check's numbers and every sample finite;
//! - **infeasible** or **unbounded**, confirmed by the reachability solver; where the region
//!   is empty (`empty_region`) the suite counts the cases whose diagnosis names a conflict
//!   (`diagnose_tree`) and those with a remedy;
//! - **rejected**: a robot the description's validation refuses, with a message.
//!
//! Anything else fails the suite: a panic, a solver error, a check that fails (a step that
//! is not certified), a number that is not finite. `STRIDE_TREE_CASES` sets the number of cases (default 60),
//! `STRIDE_TREE_FIRST` the first case.

#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};

use stride_biped::diagnosis::diagnose_tree;
use stride_biped::{solve_tree_step, CrossCheck, Status, TreeOutcome, TreeSolveOptions, TreeStep};
use stride_dynamics::{Description, Model};
use stride_gait::TreePath;
use stride_phase::{Infeasible, InfeasibleReason};
use stride_polygon::{RegionBounds, Side};

use common::Rng;

/// Cases run by `cargo test`.
const DEFAULT_CASES: usize = 60;
/// Base seed of the suite.
const SEED: u64 = 0x5452_4545; // "TREE"

impl Rng {
    /// Log-uniform factor in `[1 / spread, spread)`.
    fn factor(&mut self, spread: f64) -> f64 {
        let unit = self.unit();
        (spread.ln() * (2.0 * unit - 1.0)).exp()
    }
}

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

/// A base robot and its gait.
struct Base {
    description: Description,
    path: TreePath,
}

fn base(robot: &str, gait: &str) -> Base {
    let description = Description::from_path(&root().join(robot)).unwrap();
    let model = Model::new(&description).unwrap();
    let path = TreePath::read(&model, &root().join(gait)).unwrap();
    Base { description, path }
}

/// The case's robot: every mass, inertia and torque limit scaled by a log-uniform factor in
/// `[1/2, 2)`, every centre of mass moved by up to 2 cm, and its path with `mu` scaled in
/// `[1/3, 3)`.
fn perturbed(base: &Base, rng: &mut Rng) -> (Description, TreePath) {
    let mut d = base.description.clone();
    for link in &mut d.links {
        link.mass *= rng.factor(2.0);
        link.inertia *= rng.factor(2.0);
        for c in &mut link.com {
            *c += 0.02 * (rng.factor(std::f64::consts::E) - 1.0).clamp(-1.0, 1.0);
        }
    }
    for a in &mut d.actuators {
        a.torque_limit *= rng.factor(2.0);
    }
    let mu = base.path.mu() * rng.factor(3.0);
    (d, base.path.with_mu(mu))
}

#[derive(Debug, Default)]
struct Tally {
    certified: usize,
    infeasible: usize,
    unbounded: usize,
    rejected: usize,
    failures: Vec<String>,
    /// Largest exact-check violations (equations of motion, bounds) and NI-reachability
    /// difference over the certified cases.
    worst: (f64, f64, f64),
    /// Largest unexplained equations-of-motion residual of the independent check.
    unexplained: f64,
    /// Infeasible with `empty_region`; of those, with a diagnosis (a conflict) where the band
    /// closes, and with at least one remedy.
    empty_region: usize,
    diagnosed: usize,
    remedied: usize,
}

impl Tally {
    /// Add the counts of `other`, keep the largest of its worst values.
    fn merge(&mut self, other: Tally) {
        self.certified += other.certified;
        self.infeasible += other.infeasible;
        self.unbounded += other.unbounded;
        self.rejected += other.rejected;
        self.failures.extend(other.failures);
        self.worst = (
            self.worst.0.max(other.worst.0),
            self.worst.1.max(other.worst.1),
            self.worst.2.max(other.worst.2),
        );
        self.unexplained = self.unexplained.max(other.unexplained);
        self.empty_region += other.empty_region;
        self.diagnosed += other.diagnosed;
        self.remedied += other.remedied;
    }

    /// Count the diagnosis of `step` where its band closes at `inf`, for an empty region (on
    /// the later side of a breakpoint, as `stride solve` takes it).
    fn diagnosis(&mut self, step: &TreeStep, inf: &Infeasible) {
        if inf.reason != InfeasibleReason::EmptyRegion {
            return;
        }
        self.empty_region += 1;
        let s = inf.s.clamp(0.0, 1.0);
        if let Some(d) = diagnose_tree(step, s, Side::After, &RegionBounds::default()) {
            assert!(!d.conflict.is_empty(), "{d:?}");
            self.diagnosed += 1;
            self.remedied += usize::from(!d.remedies.is_empty());
        }
    }
}

/// One case: solved and held to the outcomes of the module documentation.
fn run_case(base: &Base, index: usize, tally: &mut Tally) {
    let mut rng = Rng(SEED.wrapping_add(index as u64));
    let (description, path) = perturbed(base, &mut rng);
    let model = match Model::new(&description) {
        Ok(m) => m,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            tally.rejected += 1;
            return;
        }
    };
    let step = TreeStep::new(model, path);
    let fail = |why: String| format!("case {index} ({}): {why}", description.name);
    let solution = match solve_tree_step(&step, &TreeSolveOptions::default()) {
        Ok(s) => s,
        Err(e) => {
            tally.failures.push(fail(format!("error {e}")));
            return;
        }
    };
    match (&solution.outcome, solution.status) {
        (TreeOutcome::Step(t), Status::Ok) => {
            let (eom, bounds) = solution.max_violation;
            let finite = t.is_finite()
                && solution.trajectory.samples.iter().all(|p| {
                    p.t.is_finite() && p.sdot.is_finite() && p.tau.iter().all(|x| x.is_finite())
                });
            if finite && eom <= 1e-6 && bounds <= 1e-6 {
                tally.certified += 1;
                let agreement = match solution.cross_check {
                    Some(CrossCheck::Agree { relative, .. }) => relative,
                    _ => 0.0,
                };
                tally.worst = (
                    tally.worst.0.max(eom),
                    tally.worst.1.max(bounds),
                    tally.worst.2.max(agreement),
                );
                if let Some(v) = &solution.verification {
                    tally.unexplained = tally.unexplained.max(v.equations_of_motion.unexplained);
                }
            } else {
                tally
                    .failures
                    .push(fail(format!("T {t}, eom {eom:e}, bounds {bounds:e}")));
            }
        }
        (TreeOutcome::Infeasible(inf), Status::Infeasible) => {
            tally.infeasible += 1;
            tally.diagnosis(&step, inf);
        }
        (TreeOutcome::Unbounded(_), Status::Unbounded) => tally.unbounded += 1,
        (outcome, status) => tally.failures.push(fail(format!(
            "status {status} for {outcome:?}, cross-check {:?}",
            solution.cross_check
        ))),
    }
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn tree_robots_end_in_a_defined_outcome() {
    let bases = [
        base(
            "data/robots/table2_tree.json",
            "data/gaits/example1_knots.json",
        ),
        base("data/robots/rabbit.json", "data/gaits/rabbit_knots.json"),
        base(
            "data/robots/table3_tree.json",
            "data/gaits/example2_knots.json",
        ),
        base("data/robots/table2_tree.json", "data/gaits/lean_knots.json"),
    ];
    let (first, cases) = (
        env_usize("STRIDE_TREE_FIRST", 0),
        env_usize("STRIDE_TREE_CASES", DEFAULT_CASES),
    );
    let mut tally = Tally::default();
    for index in first..first + cases {
        let base = &bases[index % bases.len()];
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut local = Tally::default();
            run_case(base, index, &mut local);
            local
        }));
        match result {
            Ok(local) => tally.merge(local),
            Err(_) => tally.failures.push(format!("case {index}: panic")),
        }
    }
    println!(
        "tree robots, {cases} cases: certified {}, infeasible {}, unbounded {}, rejected {}, failed {}",
        tally.certified,
        tally.infeasible,
        tally.unbounded,
        tally.rejected,
        tally.failures.len()
    );
    println!(
        "largest over the certified cases: equations of motion {:.1e}, bounds {:.1e}, NI against \
         the extrapolated reachability solver {:.1e}, unexplained residual of the independent \
         check {:.1e}",
        tally.worst.0, tally.worst.1, tally.worst.2, tally.unexplained
    );
    println!(
        "empty_region {}: diagnosed where the band closes {}, with a remedy {}",
        tally.empty_region, tally.diagnosed, tally.remedied
    );
    for f in &tally.failures {
        println!("  {f}");
    }
    assert!(
        tally.failures.is_empty(),
        "{} failures",
        tally.failures.len()
    );
}
