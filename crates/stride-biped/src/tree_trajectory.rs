//! The optimal step of a tree robot as a trajectory: from the phase-plane profile to time,
//! joint motion, torques and contact forces, with the exact check of docs/verification.md
//! at every sample (docs/own_robot.md).

use nalgebra::DVector;
use stride_dynamics::{Data, Model};
use stride_gait::tree_rows::contact_jacobian;
use stride_gait::{Contact, TreeRows};
use stride_phase::{DenseError, MinimumTimeProfile};
use stride_polygon::{RegionBounds, Side};

use crate::error::StepError;
use crate::trajectory::{
    admissible_acceleration, bound_scales, bounds_check, times, FamilyLine, ProfilePoint,
};
use crate::tree_step::{region_of_rows, TreeStep};
use crate::verify::export::interpolant_times;

/// The state and the efforts at one sample of the optimal step of a tree robot.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeSample {
    /// Time since the start of the step, s.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// Index of the phase in the schedule.
    pub phase: usize,
    /// `sdot`, 1/s.
    pub sdot: f64,
    /// `sddot`, 1/s^2.
    pub sddot: f64,
    /// `q`.
    pub q: DVector<f64>,
    /// `qd = q' sdot`.
    pub qd: DVector<f64>,
    /// `qdd = q' sddot + q'' sdot^2`.
    pub qdd: DVector<f64>,
    /// Joint torques in the order of the model's actuators, N m.
    pub tau: Vec<f64>,
    /// `[normal, tangential]` ground force on every contact point of the model, N (zero off
    /// the ground; a flat contact's tangential force is given at its first point).
    pub contact_forces: Vec<[f64; 2]>,
    /// The bounded quantities `Lambda` of the phase ([`mod@stride_gait::tree_rows`]).
    pub lambda: Vec<f64>,
    /// Indices into `lambda` of the saturated constraints.
    pub saturated: Vec<usize>,
    /// Relative residual of the equations of motion,
    /// `|M qdd + h - B tau - J^T F| / (1 + m g + |M qdd + h|)`.
    pub eom_residual: f64,
    /// Largest violation of a bound of `lambda`, relative to the bound's scale.
    pub bound_violation: f64,
}

/// The optimal step of a tree robot sampled along the path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TreeTrajectory {
    /// Samples in path order.
    pub samples: Vec<TreeSample>,
}

impl TreeTrajectory {
    /// Largest relative equations-of-motion residual and bound violation over the samples.
    pub fn max_violation(&self) -> (f64, f64) {
        self.samples.iter().fold((0.0_f64, 0.0_f64), |(r, v), p| {
            (r.max(p.eom_residual), v.max(p.bound_violation))
        })
    }
}

/// Recover torques, forces and the exact check at each profile point of `step`.
///
/// Errors: those of the step's rows ([`TreeStep::rows`]).
pub fn tree_trajectory(
    step: &TreeStep,
    profile: &[ProfilePoint],
) -> Result<TreeTrajectory, StepError> {
    let mut data = Data::new(step.model());
    let samples = profile
        .iter()
        .zip(times(profile))
        .map(|(p, t)| tree_sample(step, &mut data, p, t))
        .collect::<Result<_, _>>()?;
    Ok(TreeTrajectory { samples })
}

/// The profile points of the NI solver's `profile` with `refinement - 1` points of its dense
/// output inserted inside every solver interval of positive length (spacing `h /
/// refinement`); at a phase boundary the second of the two samples at the same `s` is on
/// the later side.
///
/// Errors: [`StepError::Export`] when the profile has no dense output.
pub fn dense_points(
    step: &TreeStep,
    profile: &MinimumTimeProfile,
    refinement: usize,
) -> Result<Vec<ProfilePoint>, StepError> {
    let export = |e: DenseError| StepError::Export {
        reason: e.to_string(),
    };
    let dense = profile.dense().map_err(export)?;
    let mut nodes: Vec<(f64, f64, f64)> = Vec::new();
    for (k, p) in profile.samples.iter().enumerate() {
        if let Some(prev) = k.checked_sub(1).map(|j| &profile.samples[j]) {
            for j in (1..refinement).filter(|_| p.s > prev.s) {
                let s = prev.s + (p.s - prev.s) * j as f64 / refinement as f64;
                if let Some(knot) = dense.at(s) {
                    nodes.push((s, knot.b, knot.a));
                }
            }
        }
        nodes.push((p.s, p.b, p.a));
    }
    Ok(with_sides(&step.path().breakpoints(), nodes))
}

/// The exported time series of the NI solver's `profile` of `step`: the trajectory at its
/// [`dense_points`] with `refinement`, each at the time of the profile's interpolant
/// (`integral ds / sdot` along it), as the 7-link biped's export.
///
/// Errors: those of [`dense_points`] and [`tree_trajectory`].
pub fn dense_tree_trajectory(
    step: &TreeStep,
    profile: &MinimumTimeProfile,
    refinement: usize,
) -> Result<TreeTrajectory, StepError> {
    let points = dense_points(step, profile, refinement)?;
    let mut trajectory = tree_trajectory(step, &points)?;
    for (sample, t) in trajectory
        .samples
        .iter_mut()
        .zip(interpolant_times(&points)?)
    {
        sample.t = t;
    }
    Ok(trajectory)
}

/// The robot's weight `m g`, the scale of the force bounds without a finite value.
fn weight(model: &Model) -> f64 {
    model.total_mass() * model.gravity()
}

/// The internal force `t` of a phase that has one: the member of the family at `(a, b)`
/// with the least `|tau|^2` within the admissible interval (the rule of the 7-link biped's
/// double support); 0 without a family.
fn internal_force(model: &Model, rows: &TreeRows, a: f64, b: f64) -> f64 {
    let Some(null) = &rows.null else {
        return 0.0;
    };
    let p: Vec<f64> = (0..rows.c.len())
        .map(|j| rows.e[j] + a * rows.c[j] + b * rows.d[j])
        .collect();
    let scale = bound_scales(&rows.lo, &rows.hi, weight(model));
    let m = model.actuators().len();
    let weights: Vec<f64> = (0..p.len()).map(|j| f64::from(u8::from(j < m))).collect();
    FamilyLine {
        p: &p,
        n: null,
        lo: &rows.lo,
        hi: &rows.hi,
        scale: &scale,
    }
    .choose(&weights)
}

/// `[normal, tangential]` at every contact point from the force components `f` of
/// `contacts` (their order in [`stride_gait::tree_rows::force_names`]).
pub(crate) fn point_forces(model: &Model, contacts: &[Contact], f: &[f64]) -> Vec<[f64; 2]> {
    let mut out = vec![[0.0; 2]; model.contacts().len()];
    let mut i = 0;
    for contact in contacts {
        match *contact {
            Contact::Point { point } => out[point] = [f[i + 1], f[i]],
            Contact::Line { first, second } => {
                out[first] = [f[i], f[i + 2]];
                out[second] = [f[i + 1], 0.0];
            }
        }
        i += contact.force_count();
    }
    out
}

/// The normal force of `contact` (the sum over its points) and its tangential force (given
/// at its first point) from the `[normal, tangential]` forces of every contact point.
pub fn contact_load(contact: Contact, forces: &[[f64; 2]]) -> (f64, f64) {
    let points = contact.points();
    let normal = points.iter().map(|&p| forces[p][0]).sum();
    (normal, forces[points[0]][1])
}

fn tree_sample(
    step: &TreeStep,
    data: &mut Data,
    p: &ProfilePoint,
    t: f64,
) -> Result<TreeSample, StepError> {
    let model = step.model();
    let (point, rows) = step.rows(p.s, p.side)?;
    let b = p.b.max(0.0);
    // A point located by root finding carries the solver's tolerance; the admissible
    // acceleration nearest to it is used (as for the 7-link biped).
    let a = admissible_acceleration(&region_of_rows(&rows, RegionBounds::default())?, p.a, b);
    let sdot = b.sqrt();
    let qd = &point.dq * sdot;
    let qdd = &point.dq * a + &point.ddq * b;
    let internal = internal_force(model, &rows, a, b);
    let u = rows.efforts(a, b, internal);
    let lambda = rows.lambda(a, b, internal);
    let m = model.actuators().len();
    let contacts = &step.path().phases()[point.phase].contacts;
    // Exact check: M qdd + h = B tau + J^T F with M by the composite rigid body algorithm and
    // h by recursive Newton-Euler at the state, not the path projection's terms.
    model.dynamics(data, point.q.as_slice(), qd.as_slice());
    let lhs = data.mass_matrix() * &qdd + data.generalized_forces();
    let jacobian = contact_jacobian(model, data, contacts);
    let rhs =
        model.actuation_matrix() * u.rows(0, m) + jacobian.transpose() * u.rows(m, u.len() - m);
    let eom_residual = (&lhs - rhs).norm() / (1.0 + weight(model) + lhs.norm());
    let (bound_violation, saturated) = bounds_check(&rows.lo, &rows.hi, &lambda, weight(model));
    Ok(TreeSample {
        t,
        s: p.s,
        phase: point.phase,
        sdot,
        sddot: a,
        q: point.q,
        qd,
        qdd,
        tau: u.rows(0, m).iter().copied().collect(),
        contact_forces: point_forces(model, contacts, &u.as_slice()[m..]),
        lambda,
        saturated,
        eom_residual,
        bound_violation,
    })
}

/// Profile points from `(s, b, a)` nodes in path order, each with its side: `After` at a
/// phase boundary (one of `breakpoints`) where the node before it was already at `s` (the
/// profile has a node with each one-sided value there), `Before` elsewhere.
pub(crate) fn with_sides(
    breakpoints: &[f64],
    nodes: impl IntoIterator<Item = (f64, f64, f64)>,
) -> Vec<ProfilePoint> {
    let mut out: Vec<ProfilePoint> = Vec::new();
    for (s, b, a) in nodes {
        let later = breakpoints.contains(&s) && out.last().is_some_and(|p| p.s == s);
        let side = if later { Side::After } else { Side::Before };
        out.push(ProfilePoint { s, side, b, a });
    }
    out
}
