//! Why no motion is admissible at a path sample: the smallest set of limits that cannot
//! hold together, and how far each would have to move.
//!
//! At a sample the ten constrained quantities are affine in `a = sddot`, `b = sdot^2` (and,
//! in double support, the internal force `t` of the closed chain, [`DspFamily`](stride_gait::projection::DspFamily)):
//! `Lambda_j = c_j a + d_j b + e_j + n_j t`, with `lo_j <= Lambda_j <= hi_j` and `b >= 0`.
//! When no `(a, b, t)` satisfies them all, a *deletion filter* (Chinneck and Dravnieks,
//! ORSA J. Computing 3(2), 1991) finds an irreducible infeasible subset: drop each limit in
//! turn and keep it dropped if the rest is still infeasible. What is left conflicts, and
//! every limit in it is needed for the conflict: these are the constraints that close the
//! band, and no others. Each test is a linear program (`microlp`).
//!
//! What would have to change, each alone with every other limit as it is: a torque limit
//! `|tau_j| <= tau_max` would have to reach `min |Lambda_j|` over the rest (a linear
//! program), the friction coefficient the least `mu` at which the rows admit a motion (by
//! bisection; the friction cones only widen with `mu`). A normal force `>= 0` is the
//! contact's own condition, not a limit one can raise.

use microlp::{ComparisonOp, OptimizationDirection, Problem, Variable};
use stride_gait::projection::{self, lambda_names, ConstraintRows};
use stride_gait::Phase;
use stride_polygon::{Bound, Limit, RegionBounds, Side};

use crate::solve::effort;
use crate::step::Step;

/// Number of constrained quantities: six torques, then four contact-force rows.
const ROWS: usize = 10;

/// Bisection steps on `mu` (relative resolution `2^-40` of the bracket's logarithm).
const MU_BISECTIONS: usize = 40;

/// The rows of one sample as affine functions of `(a, b, t)`.
#[derive(Debug, Clone)]
struct AffineRows {
    c: [f64; ROWS],
    d: [f64; ROWS],
    e: [f64; ROWS],
    /// The null direction of the double support (zero in single support).
    n: [f64; ROWS],
    lo: [f64; ROWS],
    hi: [f64; ROWS],
}

impl AffineRows {
    /// The rows of `rows`; `None` for a double support without a well-conditioned family.
    fn of(rows: &ConstraintRows) -> Option<AffineRows> {
        match rows {
            ConstraintRows::Ssp(r) => Some(AffineRows {
                c: r.cbar,
                d: r.dbar,
                e: r.ebar,
                n: [0.0; ROWS],
                lo: r.lo,
                hi: r.hi,
            }),
            ConstraintRows::Dsp(r) => r.family().map(|f| AffineRows {
                c: f.lambda_c,
                d: f.lambda_d,
                e: f.lambda_e,
                n: f.null,
                lo: r.lo,
                hi: r.hi,
            }),
        }
    }

    /// Every finite limit of the rows.
    fn limits(&self) -> Vec<Limit> {
        (0..ROWS)
            .flat_map(|row| {
                let lower = self.lo[row].is_finite().then_some(Limit {
                    row,
                    bound: Bound::Lower,
                });
                let upper = self.hi[row].is_finite().then_some(Limit {
                    row,
                    bound: Bound::Upper,
                });
                [lower, upper].into_iter().flatten()
            })
            .collect()
    }
}

/// A linear program over `(a, b, t)` within `bounds` with the limits `kept` of `rows`.
struct Program {
    problem: Problem,
    vars: [Variable; 3],
}

impl Program {
    fn new(
        rows: &AffineRows,
        kept: &[Limit],
        bounds: &RegionBounds,
        dir: OptimizationDirection,
    ) -> Program {
        let mut problem = Problem::new(dir);
        let (ab, bb) = (bounds.a_bound(), bounds.b_bound());
        let vars = [
            problem.add_var(0.0, (-ab, ab)),
            problem.add_var(0.0, (0.0, bb)),
            problem.add_var(0.0, (f64::NEG_INFINITY, f64::INFINITY)),
        ];
        let mut program = Program { problem, vars };
        for l in kept {
            let (op, rhs) = match l.bound {
                Bound::Lower => (ComparisonOp::Ge, rows.lo[l.row]),
                Bound::Upper => (ComparisonOp::Le, rows.hi[l.row]),
            };
            program.row(rows, l.row, op, rhs, None);
        }
        program
    }

    /// `Lambda_row (- u) op rhs`, scaled so that the largest coefficient is one.
    fn row(
        &mut self,
        rows: &AffineRows,
        row: usize,
        op: ComparisonOp,
        rhs: f64,
        u: Option<Variable>,
    ) {
        let coef = [rows.c[row], rows.d[row], rows.n[row]];
        let scale = coef.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
        let mut expr: Vec<(Variable, f64)> = self
            .vars
            .iter()
            .zip(coef)
            .filter(|(_, k)| *k != 0.0)
            .map(|(&v, k)| (v, k / scale))
            .collect();
        if let Some(u) = u {
            expr.push((u, -1.0 / scale));
        }
        self.problem
            .add_constraint(expr.as_slice(), op, (rhs - rows.e[row]) / scale);
    }

    /// The optimum, `None` when infeasible or the solver gives up.
    fn solve(&self) -> Option<f64> {
        let outcome = self.problem.solve().ok()?;
        Some(outcome.into_solution().ok()?.objective())
    }
}

/// Whether some `(a, b, t)` within `bounds` satisfies the limits `kept`.
fn admits(rows: &AffineRows, kept: &[Limit], bounds: &RegionBounds) -> bool {
    Program::new(rows, kept, bounds, OptimizationDirection::Minimize)
        .solve()
        .is_some()
}

/// An irreducible infeasible subset of the limits of `rows` (deletion filter); `None` when
/// the limits admit a motion after all.
fn conflict(rows: &AffineRows, bounds: &RegionBounds) -> Option<Vec<Limit>> {
    let mut kept = rows.limits();
    if admits(rows, &kept, bounds) {
        return None;
    }
    let mut i = 0;
    while i < kept.len() {
        let without: Vec<Limit> = kept
            .iter()
            .enumerate()
            .filter_map(|(k, l)| (k != i).then_some(*l))
            .collect();
        if admits(rows, &without, bounds) {
            i += 1;
        } else {
            kept = without;
        }
    }
    Some(kept)
}

/// The least torque limit of joint `row` at which the other limits admit a motion:
/// `min u` with `-u <= Lambda_row <= u`; `None` when the others alone admit none.
fn least_torque_limit(rows: &AffineRows, row: usize, bounds: &RegionBounds) -> Option<f64> {
    let others: Vec<Limit> = rows.limits().into_iter().filter(|l| l.row != row).collect();
    let mut p = Program::new(rows, &others, bounds, OptimizationDirection::Minimize);
    let u = p.problem.add_var(1.0, (0.0, f64::INFINITY));
    p.row(rows, row, ComparisonOp::Le, 0.0, Some(u));
    let neg = rows_negated(rows, row);
    p.row(&neg, row, ComparisonOp::Le, 0.0, Some(u));
    p.solve()
}

/// `rows` with row `row` negated (`-Lambda_row`), for the lower side of `|Lambda_row| <= u`.
fn rows_negated(rows: &AffineRows, row: usize) -> AffineRows {
    let mut neg = rows.clone();
    neg.c[row] = -rows.c[row];
    neg.d[row] = -rows.d[row];
    neg.e[row] = -rows.e[row];
    neg.n[row] = -rows.n[row];
    neg
}

/// The rows of `step` at `(s, side)` with the friction coefficient `mu`.
fn rows_with_mu(step: &Step, s: f64, side: Side, mu: f64) -> Option<AffineRows> {
    let pattern = step.pattern().with_mu(mu);
    let (point, angles) = pattern.point_and_angles(s, step.phase(s, side)).ok()?;
    let rows = projection::rows_at(step.robot(), &pattern, &point, &angles).ok()?;
    AffineRows::of(&rows)
}

/// The least friction coefficient at which the rows of `step` at `(s, side)` admit a
/// motion, up to `mu_max`; `None` when even `mu_max` admits none.
fn least_mu(step: &Step, s: f64, side: Side, bounds: &RegionBounds, mu_max: f64) -> Option<f64> {
    let admits_at =
        |mu: f64| rows_with_mu(step, s, side, mu).is_some_and(|r| admits(&r, &r.limits(), bounds));
    let (mut lo, mut hi) = (step.pattern().mu(), mu_max);
    if !admits_at(hi) {
        return None;
    }
    for _ in 0..MU_BISECTIONS {
        let mid = (lo * hi).sqrt();
        if admits_at(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Why no motion is admissible at one sample, for people.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// The limits that cannot hold together (an irreducible infeasible subset), by name:
    /// `"stance ankle torque <= 70 N m"`, `"toe normal force >= 0 N"`.
    pub conflict: Vec<String>,
    /// What would admit a motion, each change alone with the other limits as they are:
    /// `"stance ankle torque limit 113.3 N m (now 70.0)"`, `"mu 0.094 (now 0.05)"`.
    pub remedies: Vec<String>,
}

/// Largest friction coefficient the remedy search tries (the largest a gait accepts).
const MU_MAX: f64 = 1.0e4;

/// The diagnosis of `step` at `(s, side)` where its region is empty; `None` when the rows
/// cannot be written as one affine family or the limits admit a motion after all (the
/// region was empty only to the region's tolerance).
pub fn diagnose(step: &Step, s: f64, side: Side, bounds: &RegionBounds) -> Option<Diagnosis> {
    let (_, rows) = step.rows(s, side).ok()?;
    let phase = rows.phase();
    let rows = AffineRows::of(&rows)?;
    let limits = conflict(&rows, bounds)?;
    let names = lambda_names(phase);
    let conflict_names = limits.iter().map(|l| limit_name(&rows, names[l.row], *l));
    let mut remedies = Vec::new();
    let mut joints: Vec<usize> = limits.iter().map(|l| l.row).filter(|&r| r < 6).collect();
    joints.dedup();
    for row in joints {
        if let Some(u) = least_torque_limit(&rows, row, bounds) {
            remedies.push(format!(
                "{} limit {} N m (now {})",
                names[row],
                effort(u),
                effort(rows.hi[row])
            ));
        }
    }
    if limits.iter().any(|l| is_friction(phase, l.row)) {
        if let Some(mu) = least_mu(step, s, side, bounds, MU_MAX) {
            remedies.push(format!(
                "mu {} (now {})",
                short(mu),
                short(step.pattern().mu())
            ));
        }
    }
    Some(Diagnosis {
        conflict: conflict_names.collect(),
        remedies,
    })
}

/// Whether row `row` of `phase` is a friction-cone row.
fn is_friction(phase: Phase, row: usize) -> bool {
    match phase {
        Phase::Ssp => row >= 8,
        Phase::Dsp => row >= 6,
    }
}

/// `"name <= hi unit"` or `"name >= lo unit"`.
fn limit_name(rows: &AffineRows, name: &str, l: Limit) -> String {
    let unit = if l.row < 6 { "N m" } else { "N" };
    match l.bound {
        Bound::Lower => format!("{name} >= {} {unit}", effort(rows.lo[l.row])),
        Bound::Upper => format!("{name} <= {} {unit}", effort(rows.hi[l.row])),
    }
}

/// Three significant digits, for a friction coefficient.
fn short(x: f64) -> String {
    format!("{}", format!("{x:.3e}").parse::<f64>().unwrap_or(x))
}
