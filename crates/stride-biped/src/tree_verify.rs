//! The independent check of a tree robot's exported time series (docs/verification.md,
//! "Any tree robot"): from the rows alone — times, phases, postures, joint torques and the
//! ground force on every contact point — the equations of motion and every inequality,
//! as [`mod@crate::verify`] checks the 7-link biped's.
//!
//! Nothing of the solver is reused: `qd` and `qdd` are the numerical time derivatives of the
//! exported `q(t)` ([`crate::verify::derivative`], the same stencils and choice of stride);
//! `M` and `h` come from the composite rigid body and Newton-Euler algorithms at the
//! exported state, the contact Jacobians from the model. The checks:
//!
//! - equations of motion: `r = M qdd + h - B tau - sum_p (J_p,x^T F_t,p + J_p,z^T N_p)`,
//!   relative to `|G(q)|`, with its resolution by doubling the stride ([`EomCheck`]);
//! - torque limits `|tau_j| <= tau_max_j`, relative to the limit;
//! - in each phase, for each contact: the normal forces `>= 0` and the friction cone
//!   `|F_t| <= mu N` (a flat contact: its one tangential force against the sum of its two
//!   normal forces), relative to `m g`;
//! - contacts: every point of a phase's contacts on the ground and where it was at the
//!   phase's first row, every other point not below the ground and without force; positions
//!   in m against the path's tolerance (a knot path keeps its contacts to that tolerance
//!   between knots), forces relative to `m g`.

use nalgebra::{DVector, Matrix2xX};
use stride_dynamics::{Data, Model};
use stride_gait::Contact;

use crate::tree_step::TreeStep;
use crate::tree_trajectory::{contact_load, TreeTrajectory};
use crate::verify::derivative::{balanced_levels, Sampled};
use crate::verify::{eom_check_of, verification, EomCheck, Found, Verification, Violation};

/// One row of a tree robot's exported time series: what the check reads.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeRow {
    /// Time since the start of the step, s.
    pub t: f64,
    /// The phase's index in the schedule.
    pub phase: usize,
    /// The posture `q`.
    pub q: DVector<f64>,
    /// Joint torques in the order of the model's actuators, N m.
    pub tau: Vec<f64>,
    /// `[normal, tangential]` ground force on every contact point of the model, N.
    pub forces: Vec<[f64; 2]>,
}

impl Sampled for TreeRow {
    type Q = DVector<f64>;
    fn time(&self) -> f64 {
        self.t
    }
    fn phase_key(&self) -> usize {
        self.phase
    }
    fn posture(&self) -> &DVector<f64> {
        &self.q
    }
}

/// The rows of an exported trajectory.
pub fn tree_rows_of(trajectory: &TreeTrajectory) -> Vec<TreeRow> {
    trajectory
        .samples
        .iter()
        .map(|p| TreeRow {
            t: p.t,
            phase: p.phase,
            q: p.q.clone(),
            tau: p.tau.clone(),
            forces: p.contact_forces.clone(),
        })
        .collect()
}

/// `|G(q)|` at `row`, the scale of its residual.
fn gravity(model: &Model, data: &mut Data, row: &TreeRow) -> f64 {
    let zero = DVector::zeros(model.dof());
    model.bias(data, row.q.as_slice(), zero.as_slice()).norm()
}

/// `M qdd + h - B tau - J^T F` at `row` with the rates `(qd, qdd)`, relative to `gravity`
/// (`|G(q)|` there).
fn eom_residual(
    model: &Model,
    data: &mut Data,
    row: &TreeRow,
    gravity: f64,
    (qd, qdd): (DVector<f64>, DVector<f64>),
) -> DVector<f64> {
    model.dynamics(data, row.q.as_slice(), qd.as_slice());
    let mut r = data.mass_matrix() * qdd + data.generalized_forces()
        - model.actuation_matrix() * DVector::from_column_slice(&row.tau);
    let mut jacobian = Matrix2xX::zeros(model.dof());
    for (p, &[normal, tangential]) in row.forces.iter().enumerate() {
        model.contact_jacobian(data, p, &mut jacobian);
        r -= jacobian.row(0).transpose() * tangential + jacobian.row(1).transpose() * normal;
    }
    r / gravity.max(f64::MIN_POSITIVE)
}

/// The equations-of-motion check of `rows` ([`EomCheck`]).
fn eom(model: &Model, rows: &[TreeRow]) -> EomCheck {
    let levels = balanced_levels(rows);
    let mut data = Data::new(model);
    let scales: Vec<f64> = rows.iter().map(|r| gravity(model, &mut data, r)).collect();
    let residuals = [0, 1, 2].map(|up| {
        rows.iter()
            .zip(&scales)
            .enumerate()
            .map(|(k, (row, &g))| Some(eom_residual(model, &mut data, row, g, levels.at(k, up)?)))
            .collect()
    });
    let top = levels.chosen.iter().copied().max().unwrap_or(0);
    let times: Vec<f64> = rows.iter().map(|r| r.t).collect();
    eom_check_of(&times, residuals, 1 << top)
}

/// The inequalities of the rows, recorded into the running maxima ([`Found`]).
struct Inequalities<'a> {
    step: &'a TreeStep,
    data: Data,
    weight: f64,
    /// The points on the ground at the previous row, with the `x` of their places.
    places: Vec<(usize, f64)>,
    found: Found,
}

impl Inequalities<'_> {
    fn torques(&mut self, row: &TreeRow) {
        for (a, tau) in self.step.model().actuators().iter().zip(&row.tau) {
            let excess = (tau.abs() - a.torque_limit) / a.torque_limit;
            self.found
                .torque
                .record(excess, row.t, &format!("{} torque", a.name));
        }
    }

    fn forces(&mut self, row: &TreeRow, contacts: &[Contact], mu: f64) {
        let names = self.step.model().contacts();
        for contact in contacts {
            let points = contact.points();
            let (normal, tangential) = contact_load(*contact, &row.forces);
            for &p in &points {
                let at = format!("{} normal force", names[p].name);
                self.found
                    .normal
                    .record(-row.forces[p][0] / self.weight, row.t, &at);
            }
            let at = format!("friction at {}", names[points[0]].name);
            let excess = (tangential.abs() - mu * normal) / self.weight;
            self.found.friction.record(excess, row.t, &at);
        }
    }

    /// Contact points on the ground where they touched down, the others above it and
    /// without force: positions in m, forces relative to `m g`. A point's place is where it
    /// is at the first row of a phase that has it on the ground and not the phase before;
    /// it stays while the point stays on the ground.
    fn contacts(&mut self, row: &TreeRow, on: &[usize]) {
        let model = self.step.model();
        model.kinematics(&mut self.data, row.q.as_slice());
        let data = &self.data;
        self.places.retain(|(p, _)| on.contains(p));
        for &p in on {
            if !self.places.iter().any(|(q, _)| *q == p) {
                self.places.push((p, model.contact_position(data, p).x));
            }
        }
        for (p, point) in model.contacts().iter().enumerate() {
            let position = model.contact_position(data, p);
            let (offset, what) = match self.places.iter().find(|(q, _)| *q == p) {
                Some(&(_, x)) => (
                    position.y.abs().max((position.x - x).abs()),
                    "off its place",
                ),
                None => (-position.y, "below the ground"),
            };
            let at_point = format!("{} {what}", point.name);
            self.found.contacts.record(offset, row.t, &at_point);
            if !on.contains(&p) {
                let force = row.forces[p][0].hypot(row.forces[p][1]) / self.weight;
                let at_force = format!("force at {} off the ground", point.name);
                self.found.contacts.record(force, row.t, &at_force);
            }
        }
    }
}

/// The independent check of `rows`, the exported time series of `step` (module
/// documentation). The contact positions are held to the path's tolerance (m), every other
/// inequality to [`crate::verify::INEQUALITY_THRESHOLD`], the equations of motion as the
/// 7-link biped's.
pub fn tree_verify(step: &TreeStep, rows: &[TreeRow]) -> Verification {
    let model = step.model();
    let mut ineq = Inequalities {
        step,
        data: Data::new(model),
        weight: model.total_mass() * model.gravity(),
        places: Vec::new(),
        found: Found {
            torque: Violation::none(),
            normal: Violation::none(),
            friction: Violation::none(),
            contacts: Violation::none(),
        },
    };
    let mu = step.path().mu();
    for row in rows {
        let contacts = &step.path().phases()[row.phase].contacts;
        let on: Vec<usize> = contacts.iter().flat_map(|c| c.points()).collect();
        ineq.torques(row);
        ineq.forces(row, contacts, mu);
        ineq.contacts(row, &on);
    }
    let max_interval = rows.windows(2).map(|w| w[1].t - w[0].t).fold(0.0, f64::max);
    let eom = eom(model, rows);
    verification(
        rows.len(),
        max_interval,
        eom,
        ineq.found,
        step.path().tolerance(),
    )
}
