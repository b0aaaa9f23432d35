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
//!
//! The rows are those of `trajectory.csv` in a run folder ([`read_trajectory_csv`]), whose
//! columns are [`trajectory_layout`]'s.

use nalgebra::{DVector, Matrix2xX};
use stride_dynamics::{Data, Model};
use stride_gait::tree_path::coordinate_names;
use stride_gait::Contact;

use crate::tree_step::TreeStep;
use crate::tree_trajectory::{contact_load, TreeSample, TreeTrajectory};
use crate::verify::derivative::{balanced_levels, Sampled};
use crate::verify::whole::{RowAt, StepRow};
use crate::verify::{
    eom_check_of, verification, EomCheck, Found, Verification, VerifyError, Violation,
};

/// One row of a tree robot's exported time series (a row of `trajectory.csv`): what the
/// independent check reads (`t`, `phase`, `q`, `tau`, `forces`), the whole-step check
/// (`s`, `t`, `sdot`) and the forward simulation (`qd` of the first row, then the phases,
/// torques and forces).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeRow {
    /// Time since the start of the step, s.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// The phase's index in the schedule.
    pub phase: usize,
    /// Path speed `sdot`, 1/s.
    pub sdot: f64,
    /// The posture `q`.
    pub q: DVector<f64>,
    /// The exported velocity `qd = q' sdot` (not read by the independent check, which
    /// differentiates `q(t)`; the forward simulation starts from it).
    pub qd: DVector<f64>,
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

impl StepRow for TreeRow {
    fn place(&self) -> RowAt {
        RowAt {
            s: self.s,
            t: self.t,
            sdot: self.sdot,
        }
    }

    /// `trajectory.csv` does not mark the smooth pieces.
    fn piece(&self) -> Option<usize> {
        None
    }
}

/// The rows of an exported trajectory, as `trajectory.csv` holds them.
pub fn tree_rows_of(trajectory: &TreeTrajectory) -> Vec<TreeRow> {
    trajectory
        .samples
        .iter()
        .map(|p| TreeRow {
            t: p.t,
            s: p.s,
            phase: p.phase,
            sdot: p.sdot,
            q: p.q.clone(),
            qd: p.qd.clone(),
            tau: p.tau.clone(),
            forces: p.contact_forces.clone(),
        })
        .collect()
}

/// What one column of a tree robot's `trajectory.csv` holds ([`trajectory_layout`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrajectoryColumn {
    /// `t`: time since the start of the step, s.
    Time,
    /// `s`: the path parameter.
    Path,
    /// `phase`: the phase's index in the schedule.
    Phase,
    /// `sdot`, 1/s.
    Speed,
    /// `sddot`, 1/s^2.
    Acceleration,
    /// `q_<coordinate>`: coordinate `k` of `q`.
    Posture(usize),
    /// `qd_<coordinate>`: coordinate `k` of `qd`.
    Velocity(usize),
    /// `tau_<actuator>`: the torque of actuator `k`, N m.
    Torque(usize),
    /// `<point>_normal`: the normal ground force on contact point `k`, N.
    Normal(usize),
    /// `<point>_tangential`: the tangential ground force on contact point `k`, N.
    Tangential(usize),
}

impl TrajectoryColumn {
    /// The cell of this column for `sample`, as `trajectory.csv` holds it: the phase as its
    /// index, every other value with Rust's shortest representation that reads back to the
    /// same `f64`.
    pub fn cell(self, sample: &TreeSample) -> String {
        let value = match self {
            TrajectoryColumn::Phase => return sample.phase.to_string(),
            TrajectoryColumn::Time => sample.t,
            TrajectoryColumn::Path => sample.s,
            TrajectoryColumn::Speed => sample.sdot,
            TrajectoryColumn::Acceleration => sample.sddot,
            TrajectoryColumn::Posture(k) => sample.q[k],
            TrajectoryColumn::Velocity(k) => sample.qd[k],
            TrajectoryColumn::Torque(k) => sample.tau[k],
            TrajectoryColumn::Normal(k) => sample.contact_forces[k][0],
            TrajectoryColumn::Tangential(k) => sample.contact_forces[k][1],
        };
        value.to_string()
    }

    /// Store `value`, read from this column, into `row` (the acceleration, which no check
    /// reads, is dropped; the phase is stored by [`read_trajectory_csv`]).
    fn store(self, row: &mut TreeRow, value: f64) {
        match self {
            TrajectoryColumn::Time => row.t = value,
            TrajectoryColumn::Path => row.s = value,
            TrajectoryColumn::Speed => row.sdot = value,
            TrajectoryColumn::Phase | TrajectoryColumn::Acceleration => {}
            TrajectoryColumn::Posture(k) => row.q[k] = value,
            TrajectoryColumn::Velocity(k) => row.qd[k] = value,
            TrajectoryColumn::Torque(k) => row.tau[k] = value,
            TrajectoryColumn::Normal(k) => row.forces[k][0] = value,
            TrajectoryColumn::Tangential(k) => row.forces[k][1] = value,
        }
    }
}

/// The columns of a tree robot's `trajectory.csv` for `model`, in order, with their names:
/// `t, s, phase, sdot, sddot`, then `q_<c>` and `qd_<c>` for every coordinate `c`
/// ([`coordinate_names`]), `tau_<a>` for every actuator `a`, and `<p>_normal`,
/// `<p>_tangential` for every contact point `p`. The one layout of the file: `stride solve`
/// writes it, [`read_trajectory_csv`] reads it.
pub fn trajectory_layout(model: &Model) -> Vec<(String, TrajectoryColumn)> {
    let named = |name: &str, column| (name.to_string(), column);
    let mut out = vec![
        named("t", TrajectoryColumn::Time),
        named("s", TrajectoryColumn::Path),
        named("phase", TrajectoryColumn::Phase),
        named("sdot", TrajectoryColumn::Speed),
        named("sddot", TrajectoryColumn::Acceleration),
    ];
    let coordinates = coordinate_names(model);
    for (prefix, column) in [
        (
            "q",
            TrajectoryColumn::Posture as fn(usize) -> TrajectoryColumn,
        ),
        ("qd", TrajectoryColumn::Velocity),
    ] {
        out.extend(
            coordinates
                .iter()
                .enumerate()
                .map(|(k, c)| (format!("{prefix}_{c}"), column(k))),
        );
    }
    out.extend(
        model
            .actuators()
            .iter()
            .enumerate()
            .map(|(k, a)| (format!("tau_{}", a.name), TrajectoryColumn::Torque(k))),
    );
    for (k, c) in model.contacts().iter().enumerate() {
        out.push((format!("{}_normal", c.name), TrajectoryColumn::Normal(k)));
        out.push((
            format!("{}_tangential", c.name),
            TrajectoryColumn::Tangential(k),
        ));
    }
    out
}

/// Fewest rows [`read_trajectory_csv`] accepts: the second derivatives need three.
pub const MIN_TRAJECTORY_ROWS: usize = 3;

/// Read a tree robot's `trajectory.csv` text for `step`: the header exactly
/// [`trajectory_layout`]'s names, then one row per line (blank lines skipped), every cell a
/// finite number, `phase` the index of a phase of the step's schedule, at least
/// [`MIN_TRAJECTORY_ROWS`] rows. `origin` names the file in errors.
///
/// Errors: [`VerifyError::Trajectory`] naming the file, the line, the column and what is
/// wrong (a header that differs names the column expected there);
/// [`VerifyError::ShortTrajectory`] for too few rows.
pub fn read_trajectory_csv(
    step: &TreeStep,
    text: &str,
    origin: &str,
) -> Result<Vec<TreeRow>, VerifyError> {
    let layout = trajectory_layout(step.model());
    let mut lines = text.lines().enumerate();
    let header = lines.next().map_or("", |(_, h)| h);
    check_header(&layout, header, origin)?;
    let reader = RowReader {
        layout: &layout,
        origin,
        phases: step.path().phases().len(),
        blank: blank_row(step.model()),
    };
    let rows = lines
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| reader.row(line, i + 1))
        .collect::<Result<Vec<_>, _>>()?;
    if rows.len() < MIN_TRAJECTORY_ROWS {
        return Err(VerifyError::ShortTrajectory {
            file: origin.to_string(),
            rows: rows.len(),
        });
    }
    Ok(rows)
}

/// The header line `header` against the names of `layout`, column by column.
fn check_header(
    layout: &[(String, TrajectoryColumn)],
    header: &str,
    origin: &str,
) -> Result<(), VerifyError> {
    let found: Vec<&str> = header.split(',').map(str::trim).collect();
    let error = |column: usize, name: &str, message: String| VerifyError::Trajectory {
        file: origin.to_string(),
        line: 1,
        column: column + 1,
        name: name.to_string(),
        message,
    };
    for (k, (expected, _)) in layout.iter().enumerate() {
        match found.get(k) {
            Some(&name) if name == expected => {}
            Some(&name) => {
                return Err(error(
                    k,
                    expected,
                    format!(
                        "the header has `{name}` where this robot's trajectory has `{expected}`"
                    ),
                ))
            }
            None => {
                return Err(error(
                    k,
                    expected,
                    format!(
                        "the header ends after {} columns; this robot's trajectory has {}",
                        found.len(),
                        layout.len()
                    ),
                ))
            }
        }
    }
    match found.get(layout.len()) {
        Some(extra) => Err(error(
            layout.len(),
            extra,
            format!(
                "a column this robot's trajectory does not have (it has {})",
                layout.len()
            ),
        )),
        None => Ok(()),
    }
}

/// A row of `model`'s trajectory with every value 0, to be filled from a line.
fn blank_row(model: &Model) -> TreeRow {
    let dof = model.dof();
    TreeRow {
        t: 0.0,
        s: 0.0,
        phase: 0,
        sdot: 0.0,
        q: DVector::zeros(dof),
        qd: DVector::zeros(dof),
        tau: vec![0.0; model.actuators().len()],
        forces: vec![[0.0; 2]; model.contacts().len()],
    }
}

/// Reads the lines of one `trajectory.csv` ([`read_trajectory_csv`]).
struct RowReader<'a> {
    layout: &'a [(String, TrajectoryColumn)],
    origin: &'a str,
    phases: usize,
    blank: TreeRow,
}

impl RowReader<'_> {
    /// The row of line `n` (1-based).
    fn row(&self, line: &str, n: usize) -> Result<TreeRow, VerifyError> {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let error = |column: usize, message: String| VerifyError::Trajectory {
            file: self.origin.to_string(),
            line: n,
            column: column + 1,
            name: self
                .layout
                .get(column)
                .map_or_else(|| "(none)".to_string(), |(name, _)| name.clone()),
            message,
        };
        if cells.len() != self.layout.len() {
            // The first column missing, or the last one when there are cells beyond it.
            return Err(error(
                cells.len().min(self.layout.len() - 1),
                format!(
                    "{} cells, the header has {}",
                    cells.len(),
                    self.layout.len()
                ),
            ));
        }
        let mut row = self.blank.clone();
        for (k, ((_, column), text)) in self.layout.iter().zip(&cells).enumerate() {
            if *column == TrajectoryColumn::Phase {
                row.phase = match text.parse::<usize>() {
                    Ok(p) if p < self.phases => p,
                    _ => {
                        return Err(error(
                            k,
                            format!(
                                "`{text}` is not a phase of the schedule (0 to {})",
                                self.phases - 1
                            ),
                        ))
                    }
                };
                continue;
            }
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => column.store(&mut row, v),
                Ok(_) => return Err(error(k, format!("not a finite number: `{text}`"))),
                Err(_) => return Err(error(k, format!("not a number: `{text}`"))),
            }
        }
        Ok(row)
    }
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
