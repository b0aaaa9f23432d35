//! Forward simulation of the optimal step of any planar tree robot: the constrained
//! dynamics integrated open loop from the trajectory's first sample with its torques, to see
//! how far the robot drifts from the planned motion (the 7-link biped's [`crate::simulate()`]
//! for any [`TreeStep`]; docs/verification.md, "Forward simulation of any tree robot").
//!
//! In each phase its contacts hold: a [`Contact::Point`] pins both coordinates of its point
//! (rows `x` and `z` of the point's Jacobian), a [`Contact::Line`] the two points' `z` and the
//! first point's `x` (the rows of [`contact_jacobian`]). The accelerations and the contact
//! forces solve the KKT system
//!
//! ```text
//! [ M(q)  -J(q)^T ] [ qdd ]   [ B tau(t) - h(q, qd) ]
//! [ J(q)     0    ] [  F  ] = [ -Jdot(q, qd) qd     ]
//! ```
//!
//! with `M` by the composite rigid body algorithm, `h` by recursive Newton-Euler
//! ([`Model::dynamics`]), `Jdot qd` from [`Model::contact_jdot_qd`] in the rows' order, by the
//! LU factorisation of the whole matrix. `tau(t)` is the trajectory's torques interpolated
//! linearly in time (the feed-forward of the plan, open loop). The state `(q, qd)` is
//! integrated with classical RK4, a fixed number of steps per interval between two samples,
//! so that every sample time is a step boundary; a jump of the torques at a switch of the
//! profile is at a sample pair of equal time.
//!
//! The phases are the samples' (an interval is integrated in the phase of its later sample;
//! a trajectory of the NI solver has a sample on each side of a phase boundary at the same
//! time). At a phase change where a new point touches down, a plastic impact projects the velocity
//! onto `J qd = 0` of the new phase, M-orthogonally,
//! `qd+ = qd- - M^-1 J^T (J M^-1 J^T)^-1 J qd-`, the solution of
//! `[M -J^T; J 0] [qd+; P] = [M qd-; 0]` (the same matrix, `P` the impulse); the new contacts
//! are pinned where the simulated points are. The initial velocity is the first sample's `qd`
//! projected onto the first phase's constraints the same way.
//!
//! The torques' linear interpolation between samples `h` apart errs by at most
//! `h^2 / 8 |tau''|`, so the drift from the plan shrinks like `h^2` when the sampling is
//! refined (the test of consistency, as for the 7-link biped).

use nalgebra::{DMatrix, DVector, Vector2};
use serde::Serialize;
use stride_dynamics::{Data, Model};
use stride_gait::tree_rows::contact_jacobian;
use stride_gait::Contact;

use crate::error::StepError;
use crate::simulate::SUBSTEPS;
use crate::tree_step::TreeStep;
use crate::tree_trajectory::point_forces;
use crate::tree_verify::TreeRow;

/// Options of [`tree_simulate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TreeSimulateOptions {
    /// RK4 steps per interval between two samples (default [`SUBSTEPS`], at least 1).
    pub substeps: usize,
}

impl Default for TreeSimulateOptions {
    fn default() -> Self {
        TreeSimulateOptions { substeps: SUBSTEPS }
    }
}

/// The simulated state at the time of one sample of the trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeSimulatedSample {
    /// Time, s.
    pub t: f64,
    /// Index of the phase simulated.
    pub phase: usize,
    /// Simulated `q`.
    pub q: DVector<f64>,
    /// Simulated `qd`.
    pub qd: DVector<f64>,
    /// Simulated `[normal, tangential]` ground force on every contact point of the model, N,
    /// in the layout of [`TreeRow::forces`].
    pub contact_forces: Vec<[f64; 2]>,
}

/// The least simulated normal force of one contact point over the samples where it is on
/// the ground.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeastNormalForce {
    /// Index of the point in [`Model::contacts`].
    pub point: usize,
    /// Its name.
    pub name: String,
    /// The least normal force, N (negative: the point would pull on the ground).
    pub force_n: f64,
    /// Its time, s.
    pub t: f64,
}

/// What the forward simulation of a tree robot's step found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreeSimulation {
    /// RK4 steps per interval between samples.
    pub substeps: usize,
    /// Largest distance of the simulated base position `(x, z)` from the planned one, m.
    pub base_drift_m: f64,
    /// Time of the largest base drift, s.
    pub base_drift_t: f64,
    /// The base drift at the last sample, m.
    pub base_drift_end_m: f64,
    /// Largest `|theta_k - theta_k,planned|` over the links and samples, rad.
    pub angle_drift_rad: f64,
    /// Largest distance of a simulated contact force `[normal, tangential]` from the planned
    /// one over the contact points and the samples of each phase of the schedule, N.
    pub force_gap_n: Vec<f64>,
    /// The least simulated normal force of every contact point that is on the ground in some
    /// phase, in the order of [`Model::contacts`].
    pub least_normal_forces: Vec<LeastNormalForce>,
    /// Largest displacement of a contact point from where its phase pinned it, m (the
    /// integration drift of the constraints).
    pub contact_drift_m: f64,
    /// Largest `|J qd|` of a new phase's constraints just before a touchdown, m/s: the
    /// velocity the plastic impacts remove.
    pub impact_velocity_m_s: f64,
    /// The simulated states at the sample times (not serialised: the record keeps the
    /// figures above).
    #[serde(skip)]
    pub samples: Vec<TreeSimulatedSample>,
}

impl TreeSimulation {
    /// A few lines for a person: the drifts of the base and the angles, the force gap, the
    /// least normal force of each contact point, the contact drift and the impact velocity.
    pub fn summary(&self) -> String {
        let mut out = format!(
            "forward simulation, {} RK4 steps per sample interval, {} samples\n\
             base drift: largest {:.3e} m at t = {:.4} s, at the end {:.3e} m\n\
             angle drift: largest {:.3e} rad\n\
             contact forces: largest distance from the plan per phase {} N\n",
            self.substeps,
            self.samples.len(),
            self.base_drift_m,
            self.base_drift_t,
            self.base_drift_end_m,
            self.angle_drift_rad,
            self.force_gap_n
                .iter()
                .map(|g| format!("{g:.3e}"))
                .collect::<Vec<_>>()
                .join(", "),
        );
        for f in &self.least_normal_forces {
            out.push_str(&format!(
                "least normal force at {}: {:.4} N at t = {:.4} s\n",
                f.name, f.force_n, f.t
            ));
        }
        out.push_str(&format!(
            "contact drift {:.1e} m, impact velocity {:.1e} m/s\n",
            self.contact_drift_m, self.impact_velocity_m_s
        ));
        out
    }
}

/// The state `(q, qd)`.
type State = (DVector<f64>, DVector<f64>);

/// `x` and `y` of `[m -j^T; j 0] [x; y] = [top; bottom]` by LU of the whole matrix; `None`
/// when it is singular or the solution is not finite.
fn kkt_solve(
    m: &DMatrix<f64>,
    j: &DMatrix<f64>,
    top: &DVector<f64>,
    bottom: &DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let (n, k) = (m.nrows(), j.nrows());
    let mut a = DMatrix::zeros(n + k, n + k);
    a.view_mut((0, 0), (n, n)).copy_from(m);
    a.view_mut((0, n), (n, k)).copy_from(&(-j.transpose()));
    a.view_mut((n, 0), (k, n)).copy_from(j);
    let mut rhs = DVector::zeros(n + k);
    rhs.rows_mut(0, n).copy_from(top);
    rhs.rows_mut(n, k).copy_from(bottom);
    let x = a.lu().solve(&rhs)?;
    x.iter()
        .all(|v| v.is_finite())
        .then(|| (x.rows(0, n).into_owned(), x.rows(n, k).into_owned()))
}

/// The model of one step with its buffers: the constrained dynamics of its phases.
struct Simulator<'a> {
    model: &'a Model,
    step: &'a TreeStep,
    data: Data,
}

impl Simulator<'_> {
    /// The contacts of `phase`.
    fn contacts(&self, phase: usize) -> &[Contact] {
        &self.step.path().phases()[phase].contacts
    }

    /// `qdd` and the force components `F` of the KKT system (module documentation) in
    /// `phase` at `(q, qd)` with torques `tau`.
    fn accelerations(
        &mut self,
        phase: usize,
        (q, qd): &State,
        tau: &DVector<f64>,
    ) -> Result<(DVector<f64>, DVector<f64>), StepError> {
        let (model, step) = (self.model, self.step);
        let contacts = &step.path().phases()[phase].contacts;
        model.dynamics(&mut self.data, q.as_slice(), qd.as_slice());
        let j = contact_jacobian(model, &self.data, contacts);
        let rows: Vec<(usize, usize)> = contacts.iter().flat_map(|c| c.jacobian_rows()).collect();
        let jdot_qd = DVector::from_iterator(
            rows.len(),
            rows.iter()
                .map(|&(p, axis)| model.contact_jdot_qd(&self.data, p, qd.as_slice())[axis]),
        );
        let top = model.actuation_matrix() * tau - self.data.generalized_forces();
        kkt_solve(self.data.mass_matrix(), &j, &top, &(-jdot_qd)).ok_or_else(singular)
    }

    /// The M-orthogonal projection of `qd` onto `J qd = 0` of `phase` at `q` (a plastic
    /// impact) and `|J qd|` before it.
    fn project(
        &mut self,
        phase: usize,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<(DVector<f64>, f64), StepError> {
        let (model, step) = (self.model, self.step);
        let m = model.mass_matrix(&mut self.data, q.as_slice()).clone();
        let j = contact_jacobian(model, &self.data, &step.path().phases()[phase].contacts);
        let before = (&j * qd).norm();
        let (after, _) =
            kkt_solve(&m, &j, &(&m * qd), &DVector::zeros(j.nrows())).ok_or_else(singular)?;
        Ok((after, before))
    }

    /// Switch from phase `from` to `to` at `state`: where `to` brings a point down that
    /// `from` does not have, the plastic impact ([`Self::project`]) onto `to`'s constraints.
    /// Returns `|J qd|` before the impact (0 without one).
    fn change_phase(
        &mut self,
        from: usize,
        to: usize,
        state: &mut State,
    ) -> Result<f64, StepError> {
        let old: Vec<usize> = self
            .contacts(from)
            .iter()
            .flat_map(|c| c.points())
            .collect();
        let touchdown = self
            .contacts(to)
            .iter()
            .flat_map(|c| c.points())
            .any(|p| !old.contains(&p));
        if !touchdown {
            return Ok(0.0);
        }
        let (qd, jump) = self.project(to, &state.0, &state.1)?;
        state.1 = qd;
        Ok(jump)
    }

    /// Where the contact points of `phase` are at `q`.
    fn contact_points(&mut self, phase: usize, q: &DVector<f64>) -> Vec<(usize, Vector2<f64>)> {
        self.model.kinematics(&mut self.data, q.as_slice());
        let (model, data) = (self.model, &self.data);
        self.step.path().phases()[phase]
            .contacts
            .iter()
            .flat_map(|c| c.points())
            .map(|p| (p, model.contact_position(data, p)))
            .collect()
    }

    /// RK4 from sample `a` to sample `b` in `phase` with `tau` linear in time between
    /// theirs, `substeps` equal steps.
    fn integrate(
        &mut self,
        phase: usize,
        start: State,
        (a, b): (&TreeRow, &TreeRow),
        substeps: usize,
    ) -> Result<State, StepError> {
        let (tau_a, tau_b) = (
            DVector::from_column_slice(&a.tau),
            DVector::from_column_slice(&b.tau),
        );
        let span = b.t - a.t;
        let tau_at = |t: f64| &tau_a + (&tau_b - &tau_a) * ((t - a.t) / span);
        let h = span / substeps as f64;
        let add = |s: &State, d: &State, f: f64| (&s.0 + &d.0 * f, &s.1 + &d.1 * f);
        let mut state = start;
        for i in 0..substeps {
            let t = a.t + h * i as f64;
            let mut rate = |t: f64, s: &State| -> Result<State, StepError> {
                let (qdd, _) = self.accelerations(phase, s, &tau_at(t))?;
                Ok((s.1.clone(), qdd))
            };
            let k1 = rate(t, &state)?;
            let k2 = rate(t + 0.5 * h, &add(&state, &k1, 0.5 * h))?;
            let k3 = rate(t + 0.5 * h, &add(&state, &k2, 0.5 * h))?;
            let k4 = rate(t + h, &add(&state, &k3, h))?;
            state = (
                &state.0 + (&k1.0 + (&k2.0 + &k3.0) * 2.0 + &k4.0) * (h / 6.0),
                &state.1 + (&k1.1 + (&k2.1 + &k3.1) * 2.0 + &k4.1) * (h / 6.0),
            );
        }
        Ok(state)
    }
}

/// The error of a singular KKT system.
fn singular() -> StepError {
    StepError::Simulation {
        reason: "the constrained dynamics are singular (dependent contact rows)".to_string(),
    }
}

/// Reject a trajectory the simulation cannot run: fewer than 2 samples, a phase outside the
/// schedule, vectors of the wrong length, values that are not finite, decreasing times;
/// and `substeps = 0`.
fn check_inputs(
    step: &TreeStep,
    samples: &[TreeRow],
    options: &TreeSimulateOptions,
) -> Result<(), StepError> {
    if options.substeps == 0 {
        return Err(StepError::Option {
            option: "substeps",
            reason: "at least one RK4 step per sample interval is needed".to_string(),
        });
    }
    let model = step.model();
    let (dof, m) = (model.dof(), model.actuators().len());
    let phases = step.path().phases().len();
    let bad = |reason: String| {
        Err(StepError::Option {
            option: "trajectory",
            reason,
        })
    };
    if samples.len() < 2 {
        return bad(format!("{} samples; at least 2 are needed", samples.len()));
    }
    for (k, p) in samples.iter().enumerate() {
        let shaped = p.q.len() == dof && p.qd.len() == dof && p.tau.len() == m;
        if !shaped || p.phase >= phases || p.forces.len() != model.contacts().len() {
            return bad(format!(
                "sample {k} does not belong to this step's model and path"
            ));
        }
        let finite = p.q.iter().chain(&p.qd).chain(&p.tau).all(|v| v.is_finite());
        if !finite || !p.t.is_finite() {
            return bad(format!("sample {k} has a value that is not finite"));
        }
        if k > 0 && p.t < samples[k - 1].t {
            return bad(format!("sample {k}: the times decrease"));
        }
    }
    Ok(())
}

/// Integrate the constrained dynamics of `step` from the first of `samples` (the rows of a
/// trajectory, [`crate::tree_rows_of`], or of its `trajectory.csv`,
/// [`crate::tree_verify::read_trajectory_csv`]) with their torques interpolated linearly in time (module documentation), the phases as the
/// samples' phases, a plastic impact where a phase change brings a new point down.
///
/// Errors: [`StepError::Option`] for `substeps = 0` or a trajectory that does not belong to
/// `step` (fewer than 2 samples, wrong sizes, values that are not finite, decreasing times);
/// [`StepError::Simulation`] when the constrained dynamics are singular.
pub fn tree_simulate(
    step: &TreeStep,
    samples: &[TreeRow],
    options: &TreeSimulateOptions,
) -> Result<TreeSimulation, StepError> {
    check_inputs(step, samples, options)?;
    let mut sim = Simulator {
        model: step.model(),
        step,
        data: Data::new(step.model()),
    };
    let mut phase = samples[0].phase;
    let (qd0, _) = sim.project(phase, &samples[0].q, &samples[0].qd)?;
    let mut state: State = (samples[0].q.clone(), qd0);
    let mut pinned = sim.contact_points(phase, &state.0);
    let mut record = Record::new(step, options.substeps, samples.len());
    for k in 0..samples.len() {
        let sample = &samples[k];
        if k > 0 {
            if sample.phase != phase {
                let jump = sim.change_phase(phase, sample.phase, &mut state)?;
                record.sim.impact_velocity_m_s = record.sim.impact_velocity_m_s.max(jump);
                phase = sample.phase;
                pinned = sim.contact_points(phase, &state.0);
            }
            if sample.t > samples[k - 1].t {
                state = sim.integrate(phase, state, (&samples[k - 1], sample), options.substeps)?;
            }
        }
        let tau = DVector::from_column_slice(&sample.tau);
        let (_, forces) = sim.accelerations(phase, &state, &tau)?;
        let now = sim.contact_points(phase, &state.0);
        for ((_, at), (_, was)) in now.iter().zip(&pinned) {
            record.sim.contact_drift_m = record.sim.contact_drift_m.max((at - was).norm());
        }
        let got = TreeSimulatedSample {
            t: sample.t,
            phase,
            q: state.0.clone(),
            qd: state.1.clone(),
            contact_forces: point_forces(step.model(), sim.contacts(phase), forces.as_slice()),
        };
        record.add(sample, &now, got);
    }
    Ok(record.finish())
}

/// The running extremes of a simulation.
struct Record {
    sim: TreeSimulation,
    /// `(least normal force, its time)` per contact point, `None` while never on the ground.
    least: Vec<Option<(f64, f64)>>,
    names: Vec<String>,
    links: usize,
}

impl Record {
    fn new(step: &TreeStep, substeps: usize, samples: usize) -> Record {
        let model = step.model();
        Record {
            sim: TreeSimulation {
                substeps,
                base_drift_m: 0.0,
                base_drift_t: 0.0,
                base_drift_end_m: 0.0,
                angle_drift_rad: 0.0,
                force_gap_n: vec![0.0; step.path().phases().len()],
                least_normal_forces: Vec::new(),
                contact_drift_m: 0.0,
                impact_velocity_m_s: 0.0,
                samples: Vec::with_capacity(samples),
            },
            least: vec![None; model.contacts().len()],
            names: model.contacts().iter().map(|c| c.name.clone()).collect(),
            links: model.link_count(),
        }
    }

    /// Record the simulated sample `got` at the time of the planned `plan`, with the contact
    /// points `on_ground` of the simulated phase.
    fn add(
        &mut self,
        plan: &TreeRow,
        on_ground: &[(usize, Vector2<f64>)],
        got: TreeSimulatedSample,
    ) {
        let n = self.links;
        let base = (got.q[n] - plan.q[n]).hypot(got.q[n + 1] - plan.q[n + 1]);
        if base > self.sim.base_drift_m {
            self.sim.base_drift_m = base;
            self.sim.base_drift_t = got.t;
        }
        self.sim.base_drift_end_m = base;
        for k in 0..n {
            let angle = (got.q[k] - plan.q[k]).abs();
            self.sim.angle_drift_rad = self.sim.angle_drift_rad.max(angle);
        }
        for (f, p) in got.contact_forces.iter().zip(&plan.forces) {
            let gap = (f[0] - p[0]).hypot(f[1] - p[1]);
            let worst = &mut self.sim.force_gap_n[got.phase];
            *worst = worst.max(gap);
        }
        for &(point, _) in on_ground {
            let normal = got.contact_forces[point][0];
            if self.least[point].is_none_or(|(least, _)| normal < least) {
                self.least[point] = Some((normal, got.t));
            }
        }
        self.sim.samples.push(got);
    }

    fn finish(mut self) -> TreeSimulation {
        self.sim.least_normal_forces = self
            .least
            .iter()
            .enumerate()
            .filter_map(|(point, l)| {
                l.map(|(force_n, t)| LeastNormalForce {
                    point,
                    name: self.names[point].clone(),
                    force_n,
                    t,
                })
            })
            .collect();
        self.sim
    }
}
