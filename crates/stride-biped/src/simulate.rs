//! Forward simulation of a solution: the constrained dynamics integrated open loop from the
//! solution's initial state with its recovered joint torques, to see how far the hip drifts
//! from the planned path.
//!
//! In each phase the contact set holds (SSP: the stance heel and toe on the ground; DSP: the
//! rear toe and the front heel pinned), and the accelerations and contact forces solve
//!
//! ```text
//! [ M(q)  -J(q)^T ] [ qdd ]   [ B tau(t) - H(q, qd) ]
//! [ J(q)     0    ] [  F  ] = [ -Jdot(q, qd) qd     ]
//! ```
//!
//! (Eq 5 with the second time derivative of the contact constraints, Eqs 1-4). The state
//! `(q, qd)` is integrated with classical RK4, a fixed number of steps per interval between
//! two samples of the exported time series, so that every sample time is a step boundary.
//!
//! The torques are the exported samples interpolated linearly in time: `tau(t)` is the
//! feed-forward of the plan, applied open loop. (Indexing them by the simulated hip position
//! instead, through `s = (x - x_i) / D_s`, would feed back the hip's progress and hide part
//! of the drift this simulation measures.) At the switches of the profile the torques jump;
//! the time series has a sample on each side of such an instant and the jump happens at a
//! step boundary.
//!
//! At heel strike (the first DSP sample) the contact set switches; the swing foot arrives
//! with zero planned velocity, so the simulated state carries only the drift `J_dsp qd`,
//! which a plastic impact removes: `qd+ = qd- - M^-1 J^T (J M^-1 J^T)^-1 J qd-` (the
//! M-orthogonal projection onto `J qd = 0`). The DSP contacts are pinned where the simulated
//! rear toe and front heel are at that instant.
//!
//! The initial velocity is the numerical derivative of the exported `q(t)` at the first
//! sample ([`crate::verify::derivatives`]), projected onto the SSP contact constraint the
//! same way, so the simulation, like the certificate, uses the exported time series only.
//!
//! The system is an open-loop inverted pendulum: any error in the initial state or in the
//! torques grows along the step. With exact torques the simulation would reproduce the plan
//! to the integrator's accuracy; with torques interpolated linearly between samples spaced
//! `h` apart the torque error is at most `h^2 / 8 |tau''|`, so the drift shrinks like `h^2`
//! when the sampling is refined. That convergence is the test of consistency.

use nalgebra::{SMatrix, SVector, Vector2};
use serde::Serialize;
use stride_dynamics::eom::EomCoefficients;
use stride_dynamics::kinematics;
use stride_dynamics::{actuation, contact, Angles, Coords, Robot};
use stride_gait::{Phase, StepTerms};

use crate::trajectory::ContactForces;
use crate::verify::derivative::first_derivatives;
use crate::verify::{Profile, ProfileRow, VerifyError};

/// RK4 steps per interval between two samples of the time series, by default.
pub const SUBSTEPS: usize = 2;

/// One sample of the simulation, at the time of a sample of the time series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimulatedSample {
    /// Time, s.
    pub t: f64,
    /// The contact phase.
    pub phase: Phase,
    /// Simulated hip position `(x, z)`, m.
    pub hip: [f64; 2],
    /// Planned hip position `(x, z)` (the exported `q`), m.
    pub planned_hip: [f64; 2],
    /// Simulated contact forces, N, in the layout of the exported ones.
    pub forces: ContactForces,
}

/// What the forward simulation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Simulation {
    /// RK4 steps per interval between samples.
    pub substeps: usize,
    /// Largest `|hip(t) - hip_planned(t)|` over the sample times, m.
    pub hip_drift_max_m: f64,
    /// Time of the largest drift, s.
    pub hip_drift_max_t: f64,
    /// `|hip - hip_planned|` at the end of the step, m.
    pub hip_drift_end_m: f64,
    /// Smallest simulated normal force of a contact in use, N (negative: the foot would
    /// lift off or tip).
    pub min_normal_force_n: f64,
    /// Time of the smallest simulated normal force, s.
    pub min_normal_force_t: f64,
    /// Smallest planned (exported) normal force of a contact in use, N, for comparison.
    pub planned_min_normal_force_n: f64,
    /// Largest `|F_x| - mu F_z` of the simulated forces over the friction cones of the
    /// contacts in use, N (positive: the foot would slip).
    pub friction_excess_n: f64,
    /// The same of the planned (exported) forces, N, for comparison.
    pub planned_friction_excess_n: f64,
    /// Largest displacement of a contact point from where its phase pinned it, m
    /// (integration drift of the constraints).
    pub contact_drift_m: f64,
    /// `|J_dsp qd|` just before heel strike, m/s: the velocity the plastic impact removes.
    pub heel_strike_velocity_m_s: f64,
    /// The simulated samples (not serialised: the record keeps the figures above).
    #[serde(skip)]
    pub samples: Vec<SimulatedSample>,
}

/// The state `(q, qd)`.
type State = (Coords, Coords);

/// The robot and the constant coefficients of its equations of motion, built once per
/// simulation.
struct Plant<'a> {
    robot: &'a Robot,
    eom: EomCoefficients,
}

/// The Cholesky factor `L` (lower triangular) of a symmetric positive definite `a = L L^T`,
/// within the envelope of `a`: row `i` of `L` is zero before `first[i]`, the first column
/// where row `i` of `a` is non-zero (the factor fills in only inside the envelope), so the
/// products with those zeros are skipped. For `M` of the biped, whose link angles couple only
/// within a leg, this leaves a fourth of the dense factor's products; the result is the dense
/// factor's (the terms skipped are exact zeros).
struct Cholesky<const N: usize> {
    /// `l[i][k]`, row-major; zero above the diagonal and before `first[i]`.
    l: [[f64; N]; N],
    first: [usize; N],
}

// Index loops over the envelope: about 10 % fewer instructions of the whole simulation than
// the same loops over zipped slices (measured with callgrind on Example 1).
#[allow(clippy::needless_range_loop)]
impl<const N: usize> Cholesky<N> {
    /// The factor of `a` (its lower triangle is read); `None` when `a` is not numerically
    /// positive definite (for the contact complement: dependent contact rows).
    fn new(a: &SMatrix<f64, N, N>) -> Option<Cholesky<N>> {
        let first: [usize; N] =
            std::array::from_fn(|i| (0..i).find(|&k| a[(i, k)] != 0.0).unwrap_or(i));
        let mut l = [[0.0; N]; N];
        for i in 0..N {
            for k in first[i]..=i {
                let mut v = a[(i, k)];
                for m in first[i].max(first[k])..k {
                    v -= l[i][m] * l[k][m];
                }
                if i == k {
                    if v <= f64::EPSILON * a[(i, i)].abs() {
                        return None;
                    }
                    l[i][i] = v.sqrt();
                } else {
                    l[i][k] = v / l[k][k];
                }
            }
        }
        Some(Cholesky { l, first })
    }

    /// `L^-1 b` (forward substitution, all columns of `b` together).
    fn forward<const K: usize>(&self, b: &SMatrix<f64, N, K>) -> SMatrix<f64, N, K> {
        let mut y = [[0.0; K]; N];
        for i in 0..N {
            let mut acc: [f64; K] = std::array::from_fn(|c| b[(i, c)]);
            for m in self.first[i]..i {
                let lim = self.l[i][m];
                for (v, ym) in acc.iter_mut().zip(&y[m]) {
                    *v -= lim * ym;
                }
            }
            let d = self.l[i][i];
            y[i] = acc.map(|v| v / d);
        }
        SMatrix::<f64, N, K>::from_fn(|i, c| y[i][c])
    }

    /// `L^-T y` (back substitution, by the rows of `L`).
    fn backward(&self, y: &SVector<f64, N>) -> SVector<f64, N> {
        let mut v: [f64; N] = (*y).into();
        for i in (0..N).rev() {
            let xi = v[i] / self.l[i][i];
            v[i] = xi;
            for m in self.first[i]..i {
                v[m] -= self.l[i][m] * xi;
            }
        }
        SVector::<f64, N>::from(v)
    }

    /// `a^-1 b = L^-T L^-1 b`.
    fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        self.backward(&self.forward(b))
    }
}

/// `qdd` and the contact forces `F` of the KKT system (module documentation) by its Schur
/// complement: with `f = B tau - H` and `M = L L^T` ([`Cholesky`]), `Y = L^-1 J^T` and
/// `y = L^-1 f`, the complement is `J M^-1 J^T = Y^T Y`, `(Y^T Y) F = -Jdot qd - Y^T y`
/// (symmetric positive definite for independent contacts, by Cholesky) and
/// `qdd = M^-1 (f + J^T F) = L^-T (y + Y F)`. `None` if the complement is singular.
fn schur_solve<const C: usize>(
    m: &Cholesky<9>,
    f: &Coords,
    j: &SMatrix<f64, C, 9>,
    jdot_qd: &SVector<f64, C>,
) -> Option<(Coords, SVector<f64, C>)> {
    let y = m.forward(f);
    let y_jt = m.forward(&j.transpose());
    let complement = y_jt.transpose() * y_jt;
    let forces = Cholesky::new(&complement)?.solve(&(-jdot_qd - y_jt.transpose() * y));
    Some((m.backward(&(y + y_jt * forces)), forces))
}

/// `qdd` and the contact forces of the constrained dynamics (module documentation) at the
/// state `(q, qd)` with joint torques `tau`; `None` if the system is singular.
fn constrained_dynamics(
    plant: &Plant,
    phase: Phase,
    (q, qd): &State,
    tau: &[f64; 6],
) -> Option<(Coords, ContactForces)> {
    let robot = plant.robot;
    let angles = Angles::new(q);
    let eom = plant.eom.at(&angles, qd);
    let m = Cholesky::new(&eom.mass_matrix)?;
    let f = actuation::actuation_matrix() * SVector::<f64, 6>::from_column_slice(tau) - eom.bias();
    let (qdd, forces) = match phase {
        Phase::Ssp => {
            let j = contact::jacobian_ssp_at(robot, &angles);
            let jdot_qd = contact::jdot_qd_ssp_at(robot, &angles, qd);
            let (qdd, x) = schur_solve(&m, &f, &j, &jdot_qd)?;
            (qdd, ContactForces::from_phase_vector(phase, x.as_slice()))
        }
        Phase::Dsp => {
            let j = contact::jacobian_dsp_at(robot, &angles);
            let jdot_qd = contact::jdot_qd_dsp_at(robot, &angles, qd);
            let (qdd, x) = schur_solve(&m, &f, &j, &jdot_qd)?;
            (qdd, ContactForces::from_phase_vector(phase, x.as_slice()))
        }
    };
    Some((qdd, forces))
}

/// The M-orthogonal projection of `qd` onto `J qd = 0`: `qd - M^-1 J^T (J M^-1 J^T)^-1 J qd`,
/// with `M = L L^T` and `Y = L^-1 J^T` as in [`schur_solve`]; and `|J qd|` before it.
fn project_onto<const C: usize>(
    m: &Cholesky<9>,
    j: &SMatrix<f64, C, 9>,
    qd: &Coords,
) -> Option<(Coords, f64)> {
    let y_jt = m.forward(&j.transpose());
    let jv = j * qd;
    let impulse = Cholesky::new(&(y_jt.transpose() * y_jt))?.solve(&jv);
    Some((qd - m.backward(&(y_jt * impulse)), jv.norm()))
}

/// The projection of `qd` onto the contacts of `phase` at `q` (a plastic impact,
/// [`project_onto`]), and `|J qd|` before it.
fn project_velocity(plant: &Plant, phase: Phase, q: &Coords, qd: &Coords) -> Option<(Coords, f64)> {
    let angles = Angles::new(q);
    let m = Cholesky::new(&plant.eom.at(&angles, qd).mass_matrix)?;
    match phase {
        Phase::Ssp => project_onto(&m, &contact::jacobian_ssp_at(plant.robot, &angles), qd),
        Phase::Dsp => project_onto(&m, &contact::jacobian_dsp_at(plant.robot, &angles), qd),
    }
}

/// Normal forces of the two contacts in use.
fn normals(phase: Phase, f: &ContactForces) -> [f64; 2] {
    match phase {
        Phase::Ssp => [f.stance_heel_z, f.stance_toe_z],
        Phase::Dsp => [f.stance_toe_z, f.swing_heel_z],
    }
}

/// Largest `|F_x| - mu F_z` over the friction cones of the contacts in use (SSP: the whole
/// stance foot; DSP: each of the two contacts).
fn friction_excess(phase: Phase, f: &ContactForces, mu: f64) -> f64 {
    match phase {
        Phase::Ssp => f.stance_x.abs() - mu * (f.stance_heel_z + f.stance_toe_z),
        Phase::Dsp => {
            (f.stance_x.abs() - mu * f.stance_toe_z).max(f.swing_x.abs() - mu * f.swing_heel_z)
        }
    }
}

/// The contact points of `phase` and where they are at `q`.
fn contact_points(robot: &Robot, phase: Phase, q: &Coords) -> [Vector2<f64>; 2] {
    let p = kinematics::points(robot, q);
    match phase {
        Phase::Ssp => [p.stance_heel, p.stance_toe],
        Phase::Dsp => [p.stance_toe, p.swing_heel],
    }
}

fn singular(t: f64) -> VerifyError {
    VerifyError::Profile(format!("the constrained dynamics are singular at t = {t}"))
}

/// Integrate the constrained dynamics of `robot` from the first sample of `profile` with
/// its torques interpolated linearly in time, `substeps` RK4 steps per sample interval,
/// SSP then DSP (module documentation); `gait` (a [`stride_gait::Gait`] or its
/// [`StepTerms`]) supplies `mu`. Errors if the time series has
/// fewer than 3 samples, does not start in SSP, or the dynamics are singular.
pub fn simulate(
    robot: &Robot,
    gait: impl Into<StepTerms>,
    profile: &Profile,
    substeps: usize,
) -> Result<Simulation, VerifyError> {
    let gait: StepTerms = gait.into();
    let rows: &[ProfileRow] = &profile.rows;
    if rows.len() < 3 || substeps == 0 {
        return Err(VerifyError::Profile(format!(
            "{} samples and {substeps} steps per interval; at least 3 and 1 are needed",
            rows.len()
        )));
    }
    if rows[0].phase != Phase::Ssp {
        return Err(VerifyError::Profile(
            "the time series must start in single support".to_string(),
        ));
    }
    let Some((qd0, _)) = first_derivatives(rows) else {
        return Err(VerifyError::Profile(
            "no velocity at the first sample: its smooth piece is too short".to_string(),
        ));
    };
    let plant = Plant {
        robot,
        eom: EomCoefficients::new(robot),
    };
    let q0 = rows[0].q;
    let (qd0, _) = project_velocity(&plant, Phase::Ssp, &q0, &qd0).ok_or_else(|| singular(0.0))?;
    let mut state: State = (q0, qd0);
    let mut phase = Phase::Ssp;
    let mut pinned = contact_points(robot, phase, &q0);
    let mut sim = Simulation {
        substeps,
        hip_drift_max_m: 0.0,
        hip_drift_max_t: 0.0,
        hip_drift_end_m: 0.0,
        min_normal_force_n: f64::INFINITY,
        min_normal_force_t: 0.0,
        planned_min_normal_force_n: f64::INFINITY,
        friction_excess_n: f64::NEG_INFINITY,
        planned_friction_excess_n: f64::NEG_INFINITY,
        contact_drift_m: 0.0,
        heel_strike_velocity_m_s: 0.0,
        samples: Vec::with_capacity(rows.len()),
    };
    for k in 0..rows.len() {
        let row = &rows[k];
        if k > 0 {
            let prev = &rows[k - 1];
            if row.phase != phase {
                // Heel strike: the DSP contacts engage where the feet are.
                let (qd, jump) = project_velocity(&plant, row.phase, &state.0, &state.1)
                    .ok_or_else(|| singular(row.t))?;
                sim.heel_strike_velocity_m_s = jump;
                state.1 = qd;
                phase = row.phase;
                pinned = contact_points(robot, phase, &state.0);
            }
            if row.t > prev.t {
                state = integrate(&plant, phase, state, prev, row, substeps)?;
            }
        }
        let (_, forces) =
            constrained_dynamics(&plant, phase, &state, &row.tau).ok_or_else(|| singular(row.t))?;
        let point = SimulatedPoint {
            phase,
            state: &state,
            row,
            forces,
            pinned: &pinned,
        };
        record(&mut sim, robot, &gait, &point);
    }
    if let Some(last) = sim.samples.last() {
        sim.hip_drift_end_m = distance(last.hip, last.planned_hip);
    }
    Ok(sim)
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The simulation at the time of one exported row.
struct SimulatedPoint<'a> {
    /// The phase simulated.
    phase: Phase,
    /// The simulated state.
    state: &'a State,
    /// The exported row at this time.
    row: &'a ProfileRow,
    /// The simulated contact forces.
    forces: ContactForces,
    /// Where the contact points were pinned when the phase began.
    pinned: &'a [Vector2<f64>],
}

/// Record the simulated sample at `point`'s time and update the running extremes.
fn record(sim: &mut Simulation, robot: &Robot, gait: &StepTerms, point: &SimulatedPoint) {
    let SimulatedPoint {
        phase,
        state: (q, _),
        row,
        forces,
        pinned,
    } = *point;
    let sample = SimulatedSample {
        t: row.t,
        phase,
        hip: [q[7], q[8]],
        planned_hip: [row.q[7], row.q[8]],
        forces,
    };
    let drift = distance(sample.hip, sample.planned_hip);
    if drift > sim.hip_drift_max_m {
        sim.hip_drift_max_m = drift;
        sim.hip_drift_max_t = row.t;
    }
    for n in normals(phase, &forces) {
        if n < sim.min_normal_force_n {
            sim.min_normal_force_n = n;
            sim.min_normal_force_t = row.t;
        }
    }
    sim.friction_excess_n = sim
        .friction_excess_n
        .max(friction_excess(phase, &forces, gait.mu));
    for n in normals(row.phase, &row.forces) {
        sim.planned_min_normal_force_n = sim.planned_min_normal_force_n.min(n);
    }
    sim.planned_friction_excess_n =
        sim.planned_friction_excess_n
            .max(friction_excess(row.phase, &row.forces, gait.mu));
    for (now, at) in contact_points(robot, phase, q).iter().zip(pinned) {
        sim.contact_drift_m = sim.contact_drift_m.max((now - at).norm());
    }
    sim.samples.push(sample);
}

/// RK4 over the interval from sample `a` to sample `b` with `tau` linear in time between
/// theirs.
fn integrate(
    plant: &Plant,
    phase: Phase,
    start: State,
    a: &ProfileRow,
    b: &ProfileRow,
    substeps: usize,
) -> Result<State, VerifyError> {
    let tau_at = |t: f64| -> [f64; 6] {
        let u = (t - a.t) / (b.t - a.t);
        std::array::from_fn(|j| a.tau[j] + u * (b.tau[j] - a.tau[j]))
    };
    let rate = |t: f64, s: &State| -> Result<State, VerifyError> {
        let (qdd, _) =
            constrained_dynamics(plant, phase, s, &tau_at(t)).ok_or_else(|| singular(t))?;
        Ok((s.1, qdd))
    };
    let h = (b.t - a.t) / substeps as f64;
    let mut state = start;
    for i in 0..substeps {
        let t = a.t + h * i as f64;
        let add = |s: &State, d: &State, f: f64| (s.0 + d.0 * f, s.1 + d.1 * f);
        let k1 = rate(t, &state)?;
        let k2 = rate(t + 0.5 * h, &add(&state, &k1, 0.5 * h))?;
        let k3 = rate(t + 0.5 * h, &add(&state, &k2, 0.5 * h))?;
        let k4 = rate(t + h, &add(&state, &k3, h))?;
        state = (
            state.0 + (k1.0 + (k2.0 + k3.0) * 2.0 + k4.0) * (h / 6.0),
            state.1 + (k1.1 + (k2.1 + k3.1) * 2.0 + k4.1) * (h / 6.0),
        );
    }
    Ok(state)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use stride_dynamics::EquationsOfMotion;

    /// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// The envelope Cholesky of the biped's `M` (legs uncoupled: zeros in its envelope's
    /// complement) reproduces `M = L L^T`, its substitutions invert `L`, and its solve agrees
    /// with nalgebra's LU; a singular matrix is refused.
    #[test]
    fn the_envelope_cholesky_factors_and_solves_the_mass_matrix() {
        let path = format!(
            "{}/../../data/robots/table2.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let robot = Robot::from_path(std::path::Path::new(&path)).unwrap();
        let mut state = 5;
        for _ in 0..50 {
            let mut v = || Coords::from_fn(|_, _| 2.0 * lcg(&mut state));
            let (q, qd, b) = (v(), v(), v());
            let m = EquationsOfMotion::new(&robot, &q, &qd).mass_matrix;
            let factor = Cholesky::new(&m).unwrap();
            assert!(factor.first.iter().any(|&f| f > 0), "{:?}", factor.first);
            let l = SMatrix::<f64, 9, 9>::from_fn(|i, k| factor.l[i][k]);
            let err = (l * l.transpose() - m).amax() / m.amax();
            assert!(err < 1e-14, "L L^T - M: {err}");
            let rhs = SMatrix::<f64, 9, 3>::from_fn(|_, _| lcg(&mut state));
            let err = (l * factor.forward(&rhs) - rhs).amax();
            assert!(err < 1e-13, "L L^-1 B - B: {err}");
            let err = (l.transpose() * factor.backward(&b) - b).amax();
            assert!(err < 1e-13, "L^T L^-T b - b: {err}");
            let want = m.lu().solve(&b).unwrap();
            let err = (factor.solve(&b) - want).amax() / want.amax();
            assert!(err < 1e-10, "against LU: {err}");
        }
        let singular = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0);
        assert!(Cholesky::new(&singular).is_none());
    }
}
