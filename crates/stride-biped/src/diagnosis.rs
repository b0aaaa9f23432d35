//! Why no motion is admissible at a path sample: the smallest set of limits that cannot
//! hold together, and how far each would have to move.
//!
//! At a sample the constrained quantities are affine in `a = sddot`, `b = sdot^2` (and, in a
//! phase with a closed chain, its free internal force `t`):
//! `Lambda_j = c_j a + d_j b + e_j + n_j t`, with `lo_j <= Lambda_j <= hi_j` and `b >= 0`: the
//! ten rows of the 7-link biped (the internal force of its double support from
//! [`DspFamily`](stride_gait::DspFamily)), or the rows of any tree robot
//! ([`TreeRows`]: its actuators' torques, its contacts' entries and,
//! in an underactuated phase, the zero dynamics, a row with `lo_j = hi_j = 0` that counts as
//! one equation `Lambda_j = 0`). Both go through the same filter and remedies.
//! When no `(a, b, t)` satisfies them all, a *deletion filter* (Chinneck and Dravnieks,
//! ORSA J. Computing 3(2), 1991) finds an irreducible infeasible subset: drop each limit in
//! turn and keep it dropped if the rest is still infeasible. What is left conflicts, and
//! every limit in it is needed for the conflict: these are the constraints that close the
//! band, and no others. Each test is a linear program (`microlp`).
//!
//! What would have to change, each alone with every other limit as it is: a torque limit
//! `|tau_j| <= tau_max` would have to reach `min |Lambda_j|` over the rest (a linear
//! program), the friction coefficient the least `mu` at which the rows admit a motion (by
//! bisection, the rows evaluated again at each `mu`; the friction cones only widen with
//! `mu`). A normal force `>= 0` is the contact's own condition and the zero dynamics the
//! equation of motion, not limits one can raise. Which row is which ([`RowKind`]) comes from
//! the structure of the rows (the actuators, the contacts), not from their names.

use microlp::{ComparisonOp, OptimizationDirection, Problem, Variable};
use stride_gait::projection::{self, lambda_names, row_kinds, ConstraintRows, RowKind};
use stride_gait::TreeRows;
use stride_polygon::{RegionBounds, Side};

use crate::solve::effort;
use crate::step::Step;
use crate::tree_step::TreeStep;

/// Bisection steps on `mu` (relative resolution `2^-40` of the bracket's logarithm).
const MU_BISECTIONS: usize = 40;

/// The rows of one sample as affine functions of `(a, b, t)`.
#[derive(Debug, Clone)]
struct AffineRows {
    c: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
    /// The direction of the free internal force (zero without one).
    n: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// One condition on one row: `Lambda_row >= lo_row`, `<= hi_row`, or `= lo_row` where the
/// two bounds coincide (the zero dynamics).
#[derive(Debug, Clone, Copy)]
struct Condition {
    row: usize,
    op: ComparisonOp,
}

impl AffineRows {
    /// The rows of the 7-link biped's `rows`; `None` for a double support without a
    /// well-conditioned family.
    fn of(rows: &ConstraintRows) -> Option<AffineRows> {
        match rows {
            ConstraintRows::Ssp(r) => Some(AffineRows {
                c: r.cbar.to_vec(),
                d: r.dbar.to_vec(),
                e: r.ebar.to_vec(),
                n: vec![0.0; r.cbar.len()],
                lo: r.lo.to_vec(),
                hi: r.hi.to_vec(),
            }),
            ConstraintRows::Dsp(r) => r.family().map(|f| AffineRows {
                c: f.lambda_c.to_vec(),
                d: f.lambda_d.to_vec(),
                e: f.lambda_e.to_vec(),
                n: f.null.to_vec(),
                lo: r.lo.to_vec(),
                hi: r.hi.to_vec(),
            }),
        }
    }

    /// The rows of a tree robot's `rows`.
    fn of_tree(rows: &TreeRows) -> AffineRows {
        AffineRows {
            c: rows.c.clone(),
            d: rows.d.clone(),
            e: rows.e.clone(),
            n: rows.null.clone().unwrap_or_else(|| vec![0.0; rows.c.len()]),
            lo: rows.lo.clone(),
            hi: rows.hi.clone(),
        }
    }

    /// Every condition of the rows: one equation where `lo = hi`, else each finite bound.
    fn conditions(&self) -> Vec<Condition> {
        (0..self.c.len())
            .flat_map(|row| {
                let (lo, hi) = (self.lo[row], self.hi[row]);
                let at = |op| Condition { row, op };
                let (lower, upper) = if lo == hi {
                    (Some(at(ComparisonOp::Eq)), None)
                } else {
                    (
                        lo.is_finite().then(|| at(ComparisonOp::Ge)),
                        hi.is_finite().then(|| at(ComparisonOp::Le)),
                    )
                };
                [lower, upper].into_iter().flatten()
            })
            .collect()
    }

    /// The right-hand side of `condition`: its row's upper bound for `<=`, else the lower.
    fn bound(&self, condition: Condition) -> f64 {
        match condition.op {
            ComparisonOp::Le => self.hi[condition.row],
            ComparisonOp::Ge | ComparisonOp::Eq => self.lo[condition.row],
        }
    }
}

/// A linear program over `(a, b, t)` within `bounds` with the conditions `kept` of `rows`.
struct Program {
    problem: Problem,
    vars: [Variable; 3],
}

impl Program {
    fn new(
        rows: &AffineRows,
        kept: &[Condition],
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
        for &l in kept {
            program.row(rows, l.row, l.op, rows.bound(l), None);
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

/// Whether some `(a, b, t)` within `bounds` satisfies the conditions `kept`.
fn admits(rows: &AffineRows, kept: &[Condition], bounds: &RegionBounds) -> bool {
    Program::new(rows, kept, bounds, OptimizationDirection::Minimize)
        .solve()
        .is_some()
}

/// An irreducible infeasible subset of the conditions of `rows` (deletion filter); `None`
/// when they admit a motion after all.
fn conflict(rows: &AffineRows, bounds: &RegionBounds) -> Option<Vec<Condition>> {
    let mut kept = rows.conditions();
    if admits(rows, &kept, bounds) {
        return None;
    }
    let mut i = 0;
    while i < kept.len() {
        let without: Vec<Condition> = kept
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

/// The least torque limit of row `row` at which the other conditions admit a motion:
/// `min u` with `-u <= Lambda_row <= u`; `None` when the others alone admit none.
fn least_torque_limit(rows: &AffineRows, row: usize, bounds: &RegionBounds) -> Option<f64> {
    let others: Vec<Condition> = rows
        .conditions()
        .into_iter()
        .filter(|l| l.row != row)
        .collect();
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

/// The least friction coefficient, from `mu_now` up to `mu_max`, at which the rows
/// `rows_at(mu)` admit a motion; `None` when even `mu_max` admits none.
fn least_mu(
    rows_at: &dyn Fn(f64) -> Option<AffineRows>,
    mu_now: f64,
    bounds: &RegionBounds,
    mu_max: f64,
) -> Option<f64> {
    let admits_at = |mu: f64| rows_at(mu).is_some_and(|r| admits(&r, &r.conditions(), bounds));
    let (mut lo, mut hi) = (mu_now, mu_max);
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
    /// `"stance ankle torque <= 70 N m"`, `"toe normal force >= 0 N"`, for a tree robot
    /// `"stance_knee torque <= 15.0 N m"`, `"zero dynamics (...) = 0.0"`.
    pub conflict: Vec<String>,
    /// What would admit a motion, each change alone with the other limits as they are:
    /// `"stance ankle torque limit 113.3 N m (now 70.0)"`, `"mu 0.094 (now 0.05)"`.
    pub remedies: Vec<String>,
}

impl Diagnosis {
    /// The diagnosis for people: `"no motion is admissible: A, B cannot hold together at
    /// any speed and acceleration; it would take one of (...): R1; R2"`.
    pub fn sentence(&self) -> String {
        let remedies = if self.remedies.is_empty() {
            "no single limit can be relaxed enough (a normal force must stay >= 0)".to_string()
        } else {
            format!(
                "it would take one of (each alone, the other limits as they are): {}",
                self.remedies.join("; ")
            )
        };
        format!(
            "no motion is admissible: {} cannot hold together at any speed and acceleration; \
             {remedies}",
            self.conflict.join(", ")
        )
    }
}

/// Largest friction coefficient the remedy search tries (the largest a gait accepts).
const MU_MAX: f64 = 1.0e4;

/// One sample to diagnose: its rows, what each is called and bounds, the friction
/// coefficient they were written with, and the same rows at another `mu`.
struct Sample<'a> {
    rows: AffineRows,
    names: Vec<String>,
    kinds: Vec<RowKind>,
    mu: f64,
    rows_at: &'a dyn Fn(f64) -> Option<AffineRows>,
}

/// The diagnosis of `sample` (module documentation); `None` when its rows admit a motion.
fn diagnose_sample(sample: &Sample, bounds: &RegionBounds) -> Option<Diagnosis> {
    let rows = &sample.rows;
    let limits = conflict(rows, bounds)?;
    let conflict_names = limits
        .iter()
        .map(|&l| limit_name(rows, &sample.names[l.row], sample.kinds[l.row], l));
    let mut remedies = Vec::new();
    let mut joints: Vec<usize> = limits
        .iter()
        .map(|l| l.row)
        .filter(|&r| sample.kinds[r] == RowKind::Torque)
        .collect();
    joints.dedup();
    for row in joints {
        if let Some(u) = least_torque_limit(rows, row, bounds) {
            remedies.push(format!(
                "{} limit {} N m (now {})",
                sample.names[row],
                effort(u),
                effort(rows.hi[row])
            ));
        }
    }
    if limits
        .iter()
        .any(|l| sample.kinds[l.row] == RowKind::Friction)
    {
        if let Some(mu) = least_mu(sample.rows_at, sample.mu, bounds, MU_MAX) {
            remedies.push(format!("mu {} (now {})", short(mu), short(sample.mu)));
        }
    }
    Some(Diagnosis {
        conflict: conflict_names.collect(),
        remedies,
    })
}

/// The diagnosis of `step` at `(s, side)` where its region is empty; `None` when the rows
/// cannot be written as one affine family or the limits admit a motion after all (the
/// region was empty only to the region's tolerance).
pub fn diagnose(step: &Step, s: f64, side: Side, bounds: &RegionBounds) -> Option<Diagnosis> {
    let (_, rows) = step.rows(s, side).ok()?;
    let phase = rows.phase();
    let rows_at = |mu: f64| {
        let pattern = step.pattern().with_mu(mu);
        let (point, angles) = pattern.point_and_angles(s, step.phase(s, side)).ok()?;
        let rows = projection::rows_at(step.robot(), &pattern, &point, &angles).ok()?;
        AffineRows::of(&rows)
    };
    let sample = Sample {
        rows: AffineRows::of(&rows)?,
        names: lambda_names(phase).map(str::to_string).to_vec(),
        kinds: row_kinds(phase).to_vec(),
        mu: step.pattern().mu(),
        rows_at: &rows_at,
    };
    diagnose_sample(&sample, bounds)
}

/// The diagnosis of the tree robot's `step` at `(s, side)` where its region is empty, with
/// the rows named by [`TreeStep::row_names`] and the torque limits of the model's
/// actuators; `None` when the rows cannot be evaluated or the limits admit a motion after
/// all (the region was empty only to the region's tolerance).
pub fn diagnose_tree(
    step: &TreeStep,
    s: f64,
    side: Side,
    bounds: &RegionBounds,
) -> Option<Diagnosis> {
    let (point, rows) = step.rows(s, side).ok()?;
    let rows_at = |mu: f64| {
        step.rows_with_mu(&point, mu)
            .ok()
            .map(|r| AffineRows::of_tree(&r))
    };
    let sample = Sample {
        rows: AffineRows::of_tree(&rows),
        names: step.row_names(point.phase, rows.underactuated),
        kinds: step.row_kinds(point.phase, rows.underactuated),
        mu: step.path().mu(),
        rows_at: &rows_at,
    };
    diagnose_sample(&sample, bounds)
}

/// `"name <= hi unit"`, `"name >= lo unit"` or `"name = lo unit"`, the unit that of `kind`.
fn limit_name(rows: &AffineRows, name: &str, kind: RowKind, l: Condition) -> String {
    let unit = match kind {
        RowKind::Torque => " N m",
        RowKind::NormalForce | RowKind::Friction => " N",
        RowKind::ZeroDynamics => "",
    };
    let sign = match l.op {
        ComparisonOp::Ge => ">=",
        ComparisonOp::Le => "<=",
        ComparisonOp::Eq => "=",
    };
    format!("{name} {sign} {}{unit}", effort(rows.bound(l)))
}

/// Three significant digits, for a friction coefficient.
fn short(x: f64) -> String {
    format!("{}", format!("{x:.3e}").parse::<f64>().unwrap_or(x))
}
