//! All terms of the equations of motion (Eq 5) at one state, sharing one evaluation of the
//! trigonometric functions, and the same equations projected on a path (docs/model.md).

use nalgebra::Vector2;

use crate::bias::{gravity_from, velocity_terms_from};
use crate::coords::{self, Coords, MassMatrix, Segment, ANGLES};
use crate::inertia::mass_matrix_from;
use crate::kinematics::{segment_com_chains, Angles, Chain};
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

/// Number of pairs `i < j` of the seven link angles.
const PAIRS: usize = ANGLES * (ANGLES - 1) / 2;

/// The constant coefficients of a closed form of [`EquationsOfMotion`] in the differences of
/// the link angles, for evaluating it at many states of one robot (the forward simulation).
///
/// With `p_k = (x, z) + sum_i R(q_i) r_ki` the centre of mass of segment `k` (mass `m_k`,
/// inertia `I_k`), `A_ij = sum_k m_k r_ki . r_kj`, `B_ij = sum_k m_k (r_ki x r_kj)` (the
/// planar cross product `u_x v_z - u_z v_x`) and the first moments `c_i = sum_k m_k r_ki`.
/// Because `R'(q_i)^T R'(q_j) = R(q_j - q_i)` and `R'(q_i)^T R(q_j) = sin δ I - cos δ K`
/// (`δ = q_j - q_i`, `K = R(π/2)`, so that `r^T K s = r x s`), Eq 5's terms are, for link angles
/// `i`, `j`,
///
/// ```text
/// M_ij        = A_ij cos δ_ij + B_ij sin δ_ij          (+ I_i on the diagonal)
/// M_i,(x,z)   = R'(q_i) c_i,   M_(x,z),(x,z) = m I
/// (C qd)_i    = -sum_j qd_j^2 (A_ij sin δ_ij - B_ij cos δ_ij)
/// (C qd)_(x,z) = -sum_j qd_j^2 R(q_j) c_j
/// G_i = g (R'(q_i) c_i)_z,   G_x = 0,   G_z = g m
/// ```
///
/// with `m` the total mass; `sin δ` and `cos δ` come from the sines and cosines of the
/// angles, and only the pairs that share a segment (non-zero `A_ij` or `B_ij`) are visited.
/// Equal to [`EquationsOfMotion::new`] to round-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EomCoefficients {
    /// The coupled pairs `(i, j, A_ij, B_ij)`, `i < j`; the first `len` are in use.
    pairs: [(usize, usize, f64, f64); PAIRS],
    len: usize,
    /// `M_ii = A_ii + I_i`, constant.
    diagonal: [f64; ANGLES],
    /// The first moments `c_i`.
    moments: [Vector2<f64>; ANGLES],
    /// The total mass `m`.
    mass: f64,
    /// The gravitational acceleration `g`.
    gravity: f64,
}

impl EomCoefficients {
    /// The coefficients of `robot`.
    pub fn new(robot: &Robot) -> EomCoefficients {
        let mut a = [[0.0; ANGLES]; ANGLES];
        let mut b = [[0.0; ANGLES]; ANGLES];
        let mut moments = [Vector2::zeros(); ANGLES];
        let mut diagonal = [0.0; ANGLES];
        for (segment, chain) in Segment::ALL.iter().zip(segment_com_chains(robot).iter()) {
            let mass = robot.segment_mass(*segment);
            for &(i, r) in chain.terms() {
                moments[i] += r * mass;
                for &(j, s) in chain.terms() {
                    a[i][j] += mass * r.dot(&s);
                    b[i][j] += mass * (r.x * s.y - r.y * s.x);
                }
            }
            diagonal[segment.index()] += robot.segment_inertia(*segment);
        }
        let mut pairs = [(0, 0, 0.0, 0.0); PAIRS];
        let mut len = 0;
        for i in 0..ANGLES {
            diagonal[i] += a[i][i];
            for j in i + 1..ANGLES {
                if a[i][j] != 0.0 || b[i][j] != 0.0 {
                    pairs[len] = (i, j, a[i][j], b[i][j]);
                    len += 1;
                }
            }
        }
        EomCoefficients {
            pairs,
            len,
            diagonal,
            moments,
            mass: robot.total_mass(),
            gravity: robot.gravity,
        }
    }

    /// `M(q)`, `C(q, qd) qd` and `G(q)` at the configuration with trigonometric functions
    /// `angles` and the velocities `qd` (the closed form of the type's documentation).
    pub fn at(&self, angles: &Angles, qd: &Coords) -> EquationsOfMotion {
        let (x, z) = (coords::X, coords::Z);
        let mut m = MassMatrix::zeros();
        let mut h = Coords::zeros();
        let mut g = Coords::zeros();
        let w: [f64; ANGLES] = std::array::from_fn(|i| qd[i] * qd[i]);
        for i in 0..ANGLES {
            m[(i, i)] = self.diagonal[i];
            // R'(q_i) c_i = (u_z, -u_x) with u = R(q_i) c_i.
            let u = angles.rotate(i, self.moments[i]);
            m[(i, x)] = u.y;
            m[(x, i)] = u.y;
            m[(i, z)] = -u.x;
            m[(z, i)] = -u.x;
            g[i] = -self.gravity * u.x;
            h[x] -= u.x * w[i];
            h[z] -= u.y * w[i];
        }
        m[(x, x)] = self.mass;
        m[(z, z)] = self.mass;
        g[z] = self.gravity * self.mass;
        for &(i, j, a, b) in &self.pairs[..self.len] {
            let (si, ci) = angles.sin_cos(i);
            let (sj, cj) = angles.sin_cos(j);
            let (sin, cos) = (sj * ci - cj * si, cj * ci + sj * si);
            let mij = a * cos + b * sin;
            m[(i, j)] = mij;
            m[(j, i)] = mij;
            // The (j, i) term of (C qd)_j is the negative of the (i, j) term of (C qd)_i.
            let t = a * sin - b * cos;
            h[i] -= w[j] * t;
            h[j] += w[i] * t;
        }
        EquationsOfMotion {
            mass_matrix: m,
            velocity_terms: h,
            gravity: g,
        }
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
        let [stance_foot, stance_shin, stance_thigh, trunk, swing_thigh, swing_shin, swing_foot] =
            segment_com_chains(robot);
        let mut sums = PathDynamics {
            c: Coords::zeros(),
            d: Coords::zeros(),
            e: Coords::zeros(),
        };
        let path = (angles, dq, ddq);
        // Written out (rather than a loop over `Segment::ALL`) so that the length and the
        // angle indices of every chain are known at compile time and its loops unroll.
        sums.add_segment(robot, Segment::StanceFoot, &stance_foot, path);
        sums.add_segment(robot, Segment::StanceShin, &stance_shin, path);
        sums.add_segment(robot, Segment::StanceThigh, &stance_thigh, path);
        sums.add_segment(robot, Segment::Trunk, &trunk, path);
        sums.add_segment(robot, Segment::SwingThigh, &swing_thigh, path);
        sums.add_segment(robot, Segment::SwingShin, &swing_shin, path);
        sums.add_segment(robot, Segment::SwingFoot, &swing_foot, path);
        sums
    }

    /// Add segment `segment`'s terms (centre of mass `chain`) to `c`, `d` and `e`:
    /// `m_k J_k^T v_k + I_k q'_k e_k`, `m_k J_k^T w_k + I_k q''_k e_k` and `m_k g J_k^T z` at
    /// `(angles, q', q'')`.
    #[inline(always)]
    fn add_segment(
        &mut self,
        robot: &Robot,
        segment: Segment,
        chain: &Chain,
        (angles, dq, ddq): (&Angles, &Coords, &Coords),
    ) {
        let PathDynamics { c, d, e } = self;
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
        let mass = robot.segment_mass(segment);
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
        let inertia = robot.segment_inertia(segment);
        c[k] += inertia * dq[k];
        d[k] += inertia * ddq[k];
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
    fn the_closed_form_in_angle_differences_equals_the_equations_of_motion() {
        let mut state = 11;
        for name in ["table2.json", "table3.json", "table2_sole_com.json"] {
            let r = robot(name);
            let coefficients = EomCoefficients::new(&r);
            for _ in 0..50 {
                let mut v = || Coords::from_fn(|_, _| 4.0 * lcg(&mut state));
                let (q, qd) = (v(), v());
                let got = coefficients.at(&Angles::new(&q), &qd);
                let want = EquationsOfMotion::new(&r, &q, &qd);
                let err =
                    (got.mass_matrix - want.mass_matrix).amax() / (1.0 + want.mass_matrix.amax());
                assert!(
                    err < 1e-13,
                    "{name}: M {} vs {}",
                    got.mass_matrix,
                    want.mass_matrix
                );
                for (got, want) in [
                    (got.velocity_terms, want.velocity_terms),
                    (got.gravity, want.gravity),
                ] {
                    let err = (got - want).amax() / (1.0 + want.amax());
                    assert!(err < 1e-13, "{name}: {got} vs {want}");
                }
            }
        }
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
