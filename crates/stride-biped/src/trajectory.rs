//! The optimal step as a trajectory: from the phase-plane profile `(s, sdot^2, sddot)` to
//! time, joint motion, torques, contact forces, ZMP and the saturated constraints, with the
//! exact check of docs/verification.md at every sample.

use nalgebra::SVector;
use rayon::prelude::*;
use serde::Serialize;
use stride_dynamics::eom::EquationsOfMotion;
use stride_dynamics::{actuation, contact, kinematics, zmp, Coords, Robot};
use stride_gait::projection::{lambda_names, ConstraintRows, DspRows};
use stride_gait::{PathPoint, Phase};
use stride_polygon::{row_t_interval, ParallelRows, Region, RegionBounds, Side};

use crate::error::StepError;
use crate::step::{parallel_rows, Step};

/// Relative distance to a bound within which a constraint counts as saturated
/// (`|Lambda_j - bound_j| <= SATURATION_TOL (1 + |bound_j| + |Lambda_j|)`, and for the
/// unbounded-above entries of `E`, relative to the largest normal force scale).
pub const SATURATION_TOL: f64 = 1.0e-6;

/// One point of the profile the solver returns: `s` (with its side at a breakpoint),
/// `b = sdot^2` and `a = sddot` there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Path parameter.
    pub s: f64,
    /// Which one-sided constraints hold (matters at `s_c` only).
    pub side: Side,
    /// `sdot^2`.
    pub b: f64,
    /// `sddot`.
    pub a: f64,
}

/// Contact forces in one layout for both phases (N). SSP: stance heel and toe normal forces
/// and the stance foot's tangential force; DSP: rear (stance) toe `B` and front (swing)
/// heel `C`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ContactForces {
    /// Normal force at the stance heel (0 in DSP).
    pub stance_heel_z: f64,
    /// Normal force at the stance toe (`F_B^z`).
    pub stance_toe_z: f64,
    /// Tangential force on the stance foot (`F_AB^x` in SSP, `F_B^x` in DSP).
    pub stance_x: f64,
    /// Normal force at the swing heel (`F_C^z`, 0 in SSP).
    pub swing_heel_z: f64,
    /// Tangential force at the swing heel (`F_C^x`, 0 in SSP).
    pub swing_x: f64,
}

impl ContactForces {
    /// Sum of the normal forces.
    pub fn normal(&self) -> f64 {
        self.stance_heel_z + self.stance_toe_z + self.swing_heel_z
    }

    /// The forces from the vector `F` of the equations of motion of `phase`: SSP
    /// `[F_A^z, F_B^z, F_AB^x]`, DSP `[F_B^x, F_B^z, F_C^x, F_C^z]` (missing entries read as 0).
    pub fn from_phase_vector(phase: Phase, f: &[f64]) -> ContactForces {
        let at = |i: usize| f.get(i).copied().unwrap_or(0.0);
        match phase {
            Phase::Ssp => ContactForces {
                stance_heel_z: at(0),
                stance_toe_z: at(1),
                stance_x: at(2),
                ..ContactForces::default()
            },
            Phase::Dsp => ContactForces {
                stance_x: at(0),
                stance_toe_z: at(1),
                swing_x: at(2),
                swing_heel_z: at(3),
                ..ContactForces::default()
            },
        }
    }

    /// The generalised force `J(q)^T F` of these forces in `phase` at `q`, with `F` in the
    /// layout of [`ContactForces::from_phase_vector`].
    pub fn generalised(&self, robot: &Robot, q: &Coords, phase: Phase) -> Coords {
        match phase {
            Phase::Ssp => {
                contact::jacobian_ssp(robot, q).transpose()
                    * SVector::<f64, 3>::new(self.stance_heel_z, self.stance_toe_z, self.stance_x)
            }
            Phase::Dsp => {
                contact::jacobian_dsp(robot, q).transpose()
                    * SVector::<f64, 4>::new(
                        self.stance_x,
                        self.stance_toe_z,
                        self.swing_x,
                        self.swing_heel_z,
                    )
            }
        }
    }
}

/// The state and the efforts at one sample of the optimal step.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time since the start of the step, s.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// Contact phase.
    pub phase: Phase,
    /// `sdot`, 1/s.
    pub sdot: f64,
    /// `sddot`, 1/s^2.
    pub sddot: f64,
    /// `q`.
    pub q: Coords,
    /// `qd = q' sdot`.
    pub qd: Coords,
    /// `qdd = q' sddot + q'' sdot^2`.
    pub qdd: Coords,
    /// Joint torques (stance ankle, knee, hip; swing hip, knee, ankle), N m.
    pub tau: [f64; 6],
    /// Contact forces, N.
    pub forces: ContactForces,
    /// `Lambda = [tau; E]`.
    pub lambda: [f64; 10],
    /// ZMP x-coordinate, m (`None` if the normal forces vanish).
    pub zmp_x: Option<f64>,
    /// Indices into `Lambda` of the saturated constraints.
    pub saturated: Vec<usize>,
    /// Relative residual of the equations of motion, `|M qdd + H - B tau - J^T F| / scale`.
    pub eom_residual: f64,
    /// Largest violation of a bound of `Lambda`, relative to the bound's scale.
    pub bound_violation: f64,
}

/// The optimal step sampled along the path.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Samples in path order.
    pub samples: Vec<Sample>,
}

impl Trajectory {
    /// No samples (an infeasible step).
    pub fn empty() -> Trajectory {
        Trajectory {
            samples: Vec::new(),
        }
    }

    /// Largest relative equations-of-motion residual and bound violation over the samples.
    pub fn max_violation(&self) -> (f64, f64) {
        self.samples.iter().fold((0.0_f64, 0.0_f64), |(r, v), p| {
            (r.max(p.eom_residual), v.max(p.bound_violation))
        })
    }

    /// Names of the saturated constraints at sample `k` ("stance knee torque", ...).
    pub fn saturated_names(&self, k: usize) -> Vec<&'static str> {
        let p = &self.samples[k];
        let names = lambda_names(p.phase);
        p.saturated.iter().map(|&j| names[j]).collect()
    }
}

/// Time along the profile: `t_{k+1} = t_k + 2 (s_{k+1} - s_k) / (sdot_k + sdot_{k+1})`, exact
/// for constant `sddot` on each interval (then `sdot` is linear in `t`).
pub fn times(profile: &[ProfilePoint]) -> Vec<f64> {
    let mut t = Vec::with_capacity(profile.len());
    let mut now = 0.0;
    for (k, p) in profile.iter().enumerate() {
        if k > 0 {
            let prev = &profile[k - 1];
            let v = prev.b.max(0.0).sqrt() + p.b.max(0.0).sqrt();
            if v > 0.0 {
                now += 2.0 * (p.s - prev.s) / v;
            }
        }
        t.push(now);
    }
    t
}

/// The weights of the DSP force-distribution rule: `Lambda` in its one-dimensional family
/// minimising `|tau|^2` (the internal squeeze of the closed chain costs no weight itself),
/// within the admissible interval.
pub const DSP_WEIGHTS: [f64; 10] = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0];

/// The fewest profile points [`trajectory`] hands to one thread: a few points (the export's
/// inserted points of one interval) cost less than waking another thread.
const MIN_PARALLEL_POINTS: usize = 32;

/// Recover torques, forces, ZMP and the exact check at each profile point of `step`.
///
/// The points are independent of one another once their times are known, so they are
/// computed in parallel; an error is that of the first failing point in profile order.
pub fn trajectory(step: &Step, profile: &[ProfilePoint]) -> Result<Trajectory, StepError> {
    trajectory_with(step, profile, |p| Evaluation::at(step, p.s, p.side))
}

/// [`trajectory`] with the rows and region at each profile point from `evaluate` (which
/// must give [`Evaluation::at`]'s, computed or kept from before; it is called from several
/// threads).
pub(crate) fn trajectory_with(
    step: &Step,
    profile: &[ProfilePoint],
    evaluate: impl Fn(&ProfilePoint) -> Result<Evaluation, StepError> + Sync,
) -> Result<Trajectory, StepError> {
    let t = times(profile);
    let samples: Vec<Result<Sample, StepError>> = profile
        .par_iter()
        .zip(t.par_iter())
        .with_min_len(MIN_PARALLEL_POINTS)
        .map(|(p, &time)| sample(step, p, time, &evaluate(p)?))
        .collect();
    Ok(Trajectory {
        samples: samples.into_iter().collect::<Result<_, _>>()?,
    })
}

/// What the efforts of a sample are recovered from: the step's posture and constraint rows
/// at `(s, side)` ([`Step::rows`]) and their region within the default bounds
/// ([`Step::region_of_rows`], the region of [`Step::region`]).
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    /// The posture and its path derivatives.
    pub(crate) point: PathPoint,
    /// The constraint rows.
    pub(crate) rows: ConstraintRows,
    /// Their admissible region within [`RegionBounds::default`].
    pub(crate) region: Region,
}

impl Evaluation {
    /// The evaluation of `step` at `(s, side)`.
    pub(crate) fn at(step: &Step, s: f64, side: Side) -> Result<Evaluation, StepError> {
        let (point, rows) = step.rows(s, side)?;
        let region = step.region_of_rows(&rows, RegionBounds::default())?;
        Ok(Evaluation {
            point,
            rows,
            region,
        })
    }
}

/// The efforts at one profile point: `Lambda`, the torques and the contact forces.
struct Efforts {
    lambda: [f64; 10],
    tau: SVector<f64, 6>,
    forces: ContactForces,
}

/// The efforts of `rows` at `(a, b)`: unique in single support, by the [`DSP_WEIGHTS`] rule
/// in double support.
fn efforts(rows: &ConstraintRows, a: f64, b: f64, weight: f64) -> Result<Efforts, StepError> {
    Ok(match rows {
        ConstraintRows::Ssp(r) => {
            let (tau, f) = r.actuation(a, b);
            Efforts {
                lambda: r.lambda(a, b),
                tau,
                forces: ContactForces::from_phase_vector(Phase::Ssp, f.as_slice()),
            }
        }
        ConstraintRows::Dsp(r) => {
            let lambda = choose(r, a, b, weight)?;
            let (tau, f) = r.actuation(&lambda);
            Efforts {
                lambda,
                tau,
                forces: ContactForces::from_phase_vector(Phase::Dsp, f.as_slice()),
            }
        }
    })
}

/// The largest violation of the bounds `lo <= lambda <= hi` (relative to each bound's
/// scale, the robot's `weight` for the unbounded entries) and the saturated entries.
pub(crate) fn bounds_check(
    lo: &[f64],
    hi: &[f64],
    lambda: &[f64],
    weight: f64,
) -> (f64, Vec<usize>) {
    let mut bound_violation = 0.0_f64;
    let mut saturated = Vec::new();
    for j in 0..lambda.len() {
        let l = lambda[j];
        let bound_scale = bound_scale(lo[j], hi[j], weight);
        let viol = ((lo[j] - l).max(l - hi[j])).max(0.0) / bound_scale;
        bound_violation = bound_violation.max(viol);
        let near = |bound: f64| (l - bound).abs() <= SATURATION_TOL * bound_scale;
        if near(lo[j]) || (hi[j].is_finite() && near(hi[j])) {
            saturated.push(j);
        }
    }
    (bound_violation, saturated)
}

/// The ZMP's `x` of `forces` at posture `q` in `phase` (its support's two contact points).
fn zmp_of(robot: &Robot, q: &Coords, phase: Phase, forces: &ContactForces) -> Option<f64> {
    let pts = kinematics::points(robot, q);
    match phase {
        Phase::Ssp => zmp::zmp_x(
            [pts.stance_heel.x, pts.stance_toe.x],
            [forces.stance_heel_z, forces.stance_toe_z],
        ),
        Phase::Dsp => zmp::zmp_x(
            [pts.stance_toe.x, pts.swing_heel.x],
            [forces.stance_toe_z, forces.swing_heel_z],
        ),
    }
}

/// The sample at profile point `p` and time `t`, from the evaluation `at` of the step there.
fn sample(step: &Step, p: &ProfilePoint, t: f64, at: &Evaluation) -> Result<Sample, StepError> {
    let robot = step.robot();
    let (point, rows, region) = (at.point, &at.rows, &at.region);
    let b = p.b.max(0.0);
    // A profile point located by root finding (a switch, an event) carries the solver's
    // tolerance: its `a` can sit outside the slice `[a_min(b), a_max(b)]` by ~1e-6 relative.
    // The admissible acceleration nearest to it is used, so the recovered efforts are
    // admissible and consistent with the motion.
    let a = admissible_acceleration(region, p.a, b);
    let sdot = b.sqrt();
    let qd = point.dq * sdot;
    let qdd = point.dq * a + point.ddq * b;
    let weight = robot.total_mass() * robot.gravity;
    let e = efforts(rows, a, b, weight)?;
    // Exact check (docs/verification.md): M qdd + H = B tau + J^T F with the recovered efforts.
    let eom = EquationsOfMotion::new(robot, &point.q, &qd);
    let lhs = eom.mass_matrix * qdd + eom.bias();
    let bt = actuation::actuation_matrix() * e.tau;
    let jtf = e.forces.generalised(robot, &point.q, point.phase);
    let scale = 1.0 + eom.gravity.norm() + lhs.norm();
    let eom_residual = (lhs - bt - jtf).norm() / scale;
    let (lo, hi) = rows.bounds();
    let (bound_violation, saturated) = bounds_check(lo, hi, &e.lambda, weight);
    Ok(Sample {
        t,
        s: p.s,
        phase: point.phase,
        sdot,
        sddot: a,
        q: point.q,
        qd,
        qdd,
        tau: std::array::from_fn(|i| e.tau[i]),
        forces: e.forces,
        lambda: e.lambda,
        zmp_x: zmp_of(robot, &point.q, point.phase, &e.forces),
        saturated,
        eom_residual,
        bound_violation,
    })
}

/// The admissible acceleration of `region` at `b` nearest to `a`: `a` clamped to the slice
/// `[a_min(b), a_max(b)]` (`a` itself where there is none).
pub(crate) fn admissible_acceleration(region: &Region, a: f64, b: f64) -> f64 {
    match region.slice(b) {
        Some(sl) if sl.a_min <= sl.a_max => a.clamp(sl.a_min, sl.a_max),
        _ => a,
    }
}

/// `Lambda` in the DSP family at `(a, b)` by the [`DSP_WEIGHTS`] rule, on the family the
/// region is built from ([`DspRows::family`]: the minimum-norm particular solution and the
/// unit null vector, well conditioned however large `mu` makes the friction entries of
/// `E`); without one, on the echelon elimination of the canonical form. `weight` is the
/// scale of the bounds that are infinite above (the robot's weight).
fn choose(rows: &DspRows, a: f64, b: f64, weight: f64) -> Result<[f64; 10], StepError> {
    let Some(f) = rows.family() else {
        return choose_by_elimination(&parallel_rows(rows), a, b);
    };
    let p: [f64; 10] =
        std::array::from_fn(|j| f.lambda_e[j] + a * f.lambda_c[j] + b * f.lambda_d[j]);
    let scale = bound_scales(&rows.lo, &rows.hi, weight);
    let line = FamilyLine {
        p: &p,
        n: &f.null,
        lo: &rows.lo,
        hi: &rows.hi,
        scale: &scale,
    };
    let t = line.choose(&DSP_WEIGHTS);
    Ok(std::array::from_fn(|j| p[j] + t * f.null[j]))
}

/// The scale of the bounds `lo <= . <= hi` of one entry: the larger bound, or `weight` for
/// an entry unbounded above or bounded by zero on both sides (an equation).
pub(crate) fn bound_scale(lo: f64, hi: f64, weight: f64) -> f64 {
    let larger = hi.abs().max(lo.abs());
    if hi.is_finite() && larger > 0.0 {
        larger
    } else {
        weight
    }
}

/// [`bound_scale`] of every entry.
pub(crate) fn bound_scales(lo: &[f64], hi: &[f64], weight: f64) -> Vec<f64> {
    lo.iter()
        .zip(hi)
        .map(|(&l, &h)| bound_scale(l, h, weight))
        .collect()
}

/// The line `Lambda(t) = p + t n` of the solutions at one `(a, b)` of a phase with a free
/// internal force, with the bounds `lo <= Lambda <= hi` and the scale of each bound.
pub(crate) struct FamilyLine<'a> {
    pub(crate) p: &'a [f64],
    pub(crate) n: &'a [f64],
    pub(crate) lo: &'a [f64],
    pub(crate) hi: &'a [f64],
    pub(crate) scale: &'a [f64],
}

/// Golden-section iterations of [`FamilyLine::least_violation`]: the bracket shrinks by
/// `0.618^200`, far below round-off of any bracket.
const LEAST_VIOLATION_ITERATIONS: usize = 200;

impl FamilyLine<'_> {
    /// The `t` minimising `sum_j w_j Lambda_j(t)^2` (unbounded minimiser `t* = -sum w p n /
    /// sum w n^2`, or 0 when no weighted entry depends on `t`) clamped to the admissible
    /// interval of `t`; where round-off leaves that interval empty (a point on the region's
    /// boundary), the `t` of the least largest scaled violation.
    pub(crate) fn choose(&self, weights: &[f64]) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for ((w, p), n) in weights.iter().zip(self.p).zip(self.n) {
            num += w * p * n;
            den += w * n * n;
        }
        let t_free = if den > 0.0 { -num / den } else { 0.0 };
        let (t_lo, t_hi) = self.interval();
        if t_lo <= t_hi {
            t_free.clamp(t_lo, t_hi)
        } else {
            self.least_violation(t_hi, t_lo)
        }
    }

    /// The interval of `t` on which every bound holds (`t_lo > t_hi` when it is empty).
    fn interval(&self) -> (f64, f64) {
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..self.p.len() {
            let nj = self.n[j];
            if nj == 0.0 {
                continue;
            }
            let (l, h) = row_t_interval(self.p[j], nj, self.lo[j], self.hi[j]);
            t_lo = t_lo.max(l);
            t_hi = t_hi.min(h);
        }
        (t_lo, t_hi)
    }

    /// The largest violation of a bound at `t`, relative to the bound's scale.
    fn violation(&self, t: f64) -> f64 {
        (0..self.p.len()).fold(0.0_f64, |v, j| {
            let l = self.p[j] + t * self.n[j];
            v.max((self.lo[j] - l).max(l - self.hi[j]) / self.scale[j])
        })
    }

    /// The minimiser of the convex [`FamilyLine::violation`] on `[from, to]` by golden
    /// section.
    fn least_violation(&self, from: f64, to: f64) -> f64 {
        let g = 0.5 * (5.0_f64.sqrt() - 1.0);
        let (mut a, mut b) = (from, to);
        for _ in 0..LEAST_VIOLATION_ITERATIONS {
            let (x1, x2) = (b - g * (b - a), a + g * (b - a));
            let before = (a, b);
            if self.violation(x1) <= self.violation(x2) {
                b = x2;
            } else {
                a = x1;
            }
            // Once round-off stops the bracket shrinking it stays as it is: every further
            // iteration repeats this one.
            if (a, b) == before {
                break;
            }
        }
        0.5 * (a + b)
    }
}

/// `Lambda` in the DSP family at `(a, b)` by the [`DSP_WEIGHTS`] rule from the echelon
/// elimination of the canonical form; a point outside the region (beyond round-off) takes
/// the particular solution, and the bound violation then shows in the check.
fn choose_by_elimination(rows: &ParallelRows, a: f64, b: f64) -> Result<[f64; 10], StepError> {
    let elim = rows.elimination()?;
    let lambda = match elim.choose_lambda(a, b, &DSP_WEIGHTS)? {
        Some(l) => l,
        None => elim.particular(a, b),
    };
    let mut out = [0.0; 10];
    out.iter_mut().zip(&lambda).for_each(|(o, l)| *o = *l);
    Ok(out)
}
