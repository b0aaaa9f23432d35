//! All terms of the equations of motion (Eq 5) at one state, sharing one evaluation of the
//! trigonometric functions, and the same equations projected on a path (docs/model.md).

use nalgebra::Vector2;

use crate::bias::{gravity_from, velocity_terms_from};
use crate::coords::{self, Coords, MassMatrix, Segment};
use crate::inertia::mass_matrix_from;
use crate::kinematics::{segment_com_chains, Angles};
use crate::params::Robot;

/// `M(q)`, `C(q, qd) qd` and `G(q)` of `M qdd + C qd + G = B tau + J^T F` (Eq 5), equal to
/// [`crate::inertia::mass_matrix`], [`crate::bias::velocity_terms`] and
/// [`crate::bias::gravity`] but computed together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquationsOfMotion {
    /// The inertia matrix `M(q)`.
    pub mass_matrix: MassMatrix,
    /// The Coriolis and centrifugal terms `C(q, qd) qd`.
    pub velocity_terms: Coords,
    /// The gravity terms `G(q)`.
    pub gravity: Coords,
}

impl EquationsOfMotion {
    /// Evaluate all terms at the state `(q, qd)`.
    pub fn new(robot: &Robot, q: &Coords, qd: &Coords) -> EquationsOfMotion {
        let angles = Angles::new(q);
        let chains = segment_com_chains(robot);
        EquationsOfMotion {
            mass_matrix: mass_matrix_from(robot, &angles, &chains),
            velocity_terms: velocity_terms_from(robot, &angles, &chains, qd),
            gravity: gravity_from(robot, &angles, &chains),
        }
    }

    /// The bias `H(q, qd) = C(q, qd) qd + G(q)`.
    pub fn bias(&self) -> Coords {
        self.velocity_terms + self.gravity
    }
}

/// The equations of motion along a path `q(s)` (docs/model.md): with `qd = q' sdot` and
/// `qdd = q' sddot + q'' sdot^2`,
/// `M qdd + C(q, qd) qd + G = c sddot + d sdot^2 + e` with `c = M q'`,
/// `d = M q'' + C(q, q') q'` and `e = G(q)`.
///
/// Computed without forming `M`: with `J_k` the Jacobian of segment `k`'s centre of mass,
/// `v_k = J_k q'` and `w_k = J_k q'' + Jdot_k(q, q') q'`,
/// `c = sum_k m_k J_k^T v_k + I_k q'_k e_k`, `d = sum_k m_k J_k^T w_k + I_k q''_k e_k` and
/// `e = sum_k m_k g J_k^T z`, which is Eq 5's `M`, `C` and `G` of [`EquationsOfMotion`]
/// applied to `q'` and `q''` (equal to round-off), one rotation per chain term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathDynamics {
    /// `c = M(q) q'`, the coefficient of `sddot`.
    pub c: Coords,
    /// `d = M(q) q'' + C(q, q') q'`, the coefficient of `sdot^2`.
    pub d: Coords,
    /// `e = G(q)`, the gravity terms.
    pub e: Coords,
}

impl PathDynamics {
    /// The path dynamics at `q` with path derivatives `dq = q'`, `ddq = q''`.
    pub fn new(robot: &Robot, q: &Coords, dq: &Coords, ddq: &Coords) -> PathDynamics {
        PathDynamics::at(robot, &Angles::new(q), dq, ddq)
    }

    /// [`PathDynamics::new`] at a configuration whose trigonometric functions are known.
    pub fn at(robot: &Robot, angles: &Angles, dq: &Coords, ddq: &Coords) -> PathDynamics {
        let chains = segment_com_chains(robot);
        let (mut c, mut d, mut e) = (Coords::zeros(), Coords::zeros(), Coords::zeros());
        for (segment, chain) in Segment::ALL.iter().zip(chains.iter()) {
            let terms = chain.terms();
            // Column i of J_k is R'(q_i) r_i = (w_z, -w_x) with w = R(q_i) r_i; the (x, z)
            // block is the identity.
            let mut partials = [(0, Vector2::zeros()); 3];
            let mut v = Vector2::new(dq[coords::X], dq[coords::Z]);
            let mut w = Vector2::new(ddq[coords::X], ddq[coords::Z]);
            for (p, &(i, r)) in partials.iter_mut().zip(terms) {
                let rot = angles.rotate(i, r);
                let col = Vector2::new(rot.y, -rot.x);
                v += col * dq[i];
                w += col * ddq[i] - rot * (dq[i] * dq[i]);
                *p = (i, col);
            }
            let mass = robot.segment_mass(*segment);
            let (fc, fd, weight) = (v * mass, w * mass, robot.gravity * mass);
            for &(i, col) in &partials[..terms.len()] {
                c[i] += col.dot(&fc);
                d[i] += col.dot(&fd);
                e[i] += weight * col.y;
            }
            c[coords::X] += fc.x;
            c[coords::Z] += fc.y;
            d[coords::X] += fd.x;
            d[coords::Z] += fd.y;
            e[coords::Z] += weight;
            let k = segment.index();
            let inertia = robot.segment_inertia(*segment);
            c[k] += inertia * dq[k];
            d[k] += inertia * ddq[k];
        }
        PathDynamics { c, d, e }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn robot(name: &str) -> Robot {
        let path = format!("{}/../../data/robots/{name}", env!("CARGO_MANIFEST_DIR"));
        Robot::from_path(std::path::Path::new(&path)).unwrap()
    }

    /// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn path_dynamics_equal_the_projected_equations_of_motion() {
        let mut state = 3;
        for name in ["table2.json", "table3.json", "table2_sole_com.json"] {
            let r = robot(name);
            for _ in 0..50 {
                let mut v = || Coords::from_fn(|_, _| 2.0 * lcg(&mut state));
                let (q, dq, ddq) = (v(), v(), v());
                let p = PathDynamics::new(&r, &q, &dq, &ddq);
                let eom = EquationsOfMotion::new(&r, &q, &dq);
                let c = eom.mass_matrix * dq;
                let d = eom.mass_matrix * ddq + eom.velocity_terms;
                for (got, want) in [(p.c, c), (p.d, d), (p.e, eom.gravity)] {
                    let err = (got - want).amax() / (1.0 + want.amax());
                    assert!(err < 1e-13, "{name}: {got} vs {want}");
                }
            }
        }
    }
}
