//! Test and bench support (not production code): a deterministic random generator of
//! well-posed serial and parallel problems, and an exact LP oracle (`microlp`) for the
//! admissible region.
#![allow(dead_code)]

use faer::Mat;
use microlp::{ComparisonOp, OptimizationDirection, Problem, SolveOptions};
use stride_polygon::{Constraints, ParallelRows, RegionBounds, SerialRows};

/// SplitMix64: small, deterministic, good enough for test data.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }
}

/// Bounds `[v - r1, v + r2]` around a feasible value `v`; `two_sided = false` drops one side
/// at random (never both).
fn bounds_around(rng: &mut Rng, v: f64, two_sided: bool) -> (f64, f64) {
    let lo = v - rng.uniform(0.2, 2.0);
    let hi = v + rng.uniform(0.2, 2.0);
    if two_sided {
        (lo, hi)
    } else if rng.chance(0.5) {
        (lo, f64::INFINITY)
    } else {
        (f64::NEG_INFINITY, hi)
    }
}

/// A serial problem with `rows` rows built around a feasible point `(a0, b0)` with `b0 > 0`,
/// so the region is non-empty; the first two rows are two-sided, which bounds it
/// (generically). The other rows are two-sided with probability 0.6.
pub fn serial_problem(rng: &mut Rng, rows: usize) -> SerialRows {
    let a0 = rng.uniform(-2.0, 2.0);
    let b0 = rng.uniform(0.5, 3.0);
    let mut p = SerialRows::default();
    for i in 0..rows {
        let (c, d, e) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let two_sided = i < 2 || rng.chance(0.6);
        let (lo, hi) = bounds_around(rng, c * a0 + d * b0 + e, two_sided);
        p.c.push(c);
        p.d.push(d);
        p.e.push(e);
        p.lo.push(lo);
        p.hi.push(hi);
    }
    p
}

/// A parallel problem with `n` equations and `m = n + 1` unknowns, around a feasible
/// `(a0, b0, Lambda0)`. `Abar` has entries uniform in `[-1, 1]`, redrawn until its
/// full-pivoting pivot ratio is above 1e-3 (well conditioned). The first `two_sided`
/// quantities have two finite bounds, the others a finite lower bound only (like the biped's
/// torques and contact conditions).
pub fn parallel_problem(rng: &mut Rng, n: usize, two_sided: usize) -> ParallelRows {
    parallel_problem_with_null_zeros(rng, n, two_sided, 0)
}

/// As [`parallel_problem`], but the null vector of `Abar` has exactly `zeros` zero components
/// (at random positions; at least two stay non-zero): the rows there do not involve the
/// null-space coordinate, and the subset blocks without those columns are singular.
pub fn parallel_problem_with_null_zeros(
    rng: &mut Rng,
    n: usize,
    two_sided: usize,
    zeros: usize,
) -> ParallelRows {
    let m = n + 1;
    let zeros = zeros.min(m - 2);
    let mut v: Vec<f64> = (0..m)
        .map(|_| rng.uniform(0.3, 1.0) * if rng.chance(0.5) { 1.0 } else { -1.0 })
        .collect();
    let mut placed = 0;
    while placed < zeros {
        let j = (rng.next_u64() % m as u64) as usize;
        if v[j] != 0.0 {
            v[j] = 0.0;
            placed += 1;
        }
    }
    let v2: f64 = v.iter().map(|x| x * x).sum();
    let abar = loop {
        let r = Mat::from_fn(n, m, |_, _| rng.uniform(-1.0, 1.0));
        // Remove the component along v from every row: Abar v = 0.
        let abar = if zeros > 0 {
            Mat::from_fn(n, m, |i, j| {
                let rv: f64 = (0..m).map(|k| r[(i, k)] * v[k]).sum();
                r[(i, j)] - rv * v[j] / v2
            })
        } else {
            r
        };
        let lu = abar.full_piv_lu();
        let diag: Vec<f64> = (0..n).map(|k| lu.U()[(k, k)].abs()).collect();
        let (mn, mx) = diag
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
        if mn > 1e-3 * mx {
            break abar;
        }
    };
    let a0 = rng.uniform(-2.0, 2.0);
    let b0 = rng.uniform(0.5, 3.0);
    let lambda0: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let c: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let d: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let e: Vec<f64> = (0..n)
        .map(|i| (0..m).map(|j| abar[(i, j)] * lambda0[j]).sum::<f64>() - c[i] * a0 - d[i] * b0)
        .collect();
    let mut lo = Vec::with_capacity(m);
    let mut hi = Vec::with_capacity(m);
    for (j, &l0) in lambda0.iter().enumerate() {
        let (l, h) = if j < two_sided {
            bounds_around(rng, l0, true)
        } else {
            (l0 - rng.uniform(0.2, 2.0), f64::INFINITY)
        };
        lo.push(l);
        hi.push(h);
    }
    ParallelRows {
        c,
        d,
        e,
        abar,
        lo,
        hi,
    }
}

/// The serial rows of the biped's shape: 10 rows (6 two-sided, 4 one-sided).
pub fn biped_like_serial(rng: &mut Rng) -> SerialRows {
    serial_problem(rng, 10)
}

/// The parallel rows of the biped's shape: `n = 9`, `m = 10`, 6 two-sided and 4 one-sided.
pub fn biped_like_parallel(rng: &mut Rng) -> ParallelRows {
    parallel_problem(rng, 9, 6)
}

/// What the LP computes.
#[derive(Debug, Clone, Copy)]
pub enum Goal {
    /// Maximise `b`.
    MaxB,
    /// Minimise `b`.
    MinB,
    /// Minimise `a` at fixed `b`.
    MinA(f64),
    /// Maximise `a` at fixed `b`.
    MaxA(f64),
}

/// Solve the LP over the admissible set in `(a, b)` (serial) or `(a, b, Lambda)` (parallel),
/// with `b >= 0` and the same artificial box as the regions (the default [`RegionBounds`]).
/// `None` when infeasible.
pub fn lp(constraints: &Constraints, goal: Goal) -> Option<f64> {
    let (a_box, b_box) = (
        RegionBounds::DEFAULT.a_bound(),
        RegionBounds::DEFAULT.b_bound(),
    );
    let (dir, ca, cb, b_range) = match goal {
        Goal::MaxB => (OptimizationDirection::Maximize, 0.0, 1.0, (0.0, b_box)),
        Goal::MinB => (OptimizationDirection::Minimize, 0.0, 1.0, (0.0, b_box)),
        Goal::MinA(b) => (OptimizationDirection::Minimize, 1.0, 0.0, (b, b)),
        Goal::MaxA(b) => (OptimizationDirection::Maximize, 1.0, 0.0, (b, b)),
    };
    let mut p = Problem::new(dir);
    let a = p.add_var(ca, (-a_box, a_box));
    let b = p.add_var(cb, b_range);
    match constraints {
        Constraints::Serial(rows) => {
            for i in 0..rows.c.len() {
                let expr = [(a, rows.c[i]), (b, rows.d[i])];
                p.add_constraint(expr, ComparisonOp::Ge, rows.lo[i] - rows.e[i]);
                p.add_constraint(expr, ComparisonOp::Le, rows.hi[i] - rows.e[i]);
            }
        }
        Constraints::Parallel(rows) => {
            let lambda: Vec<_> = (0..rows.lo.len())
                .map(|j| p.add_var(0.0, (rows.lo[j], rows.hi[j])))
                .collect();
            for i in 0..rows.c.len() {
                // Abar Lambda - c a - d b = e.
                let mut expr: Vec<_> = lambda
                    .iter()
                    .enumerate()
                    .map(|(j, &v)| (v, rows.abar[(i, j)]))
                    .collect();
                expr.push((a, -rows.c[i]));
                expr.push((b, -rows.d[i]));
                p.add_constraint(expr.as_slice(), ComparisonOp::Eq, rows.e[i]);
            }
        }
    }
    let mut options = SolveOptions::default();
    options.tolerances.feasibility = 1e-10;
    match p.solve_with(options) {
        Ok(outcome) => Some(outcome.into_solution().ok()?.objective()),
        Err(microlp::Error::Infeasible) => None,
        Err(e) => panic!("LP failed: {e}"),
    }
}

/// `|x - y| / max(1, |x|, |y|)`.
pub fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / 1f64.max(x.abs()).max(y.abs())
}
