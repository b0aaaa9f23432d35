//! The joint-space inertia matrix `M(q)` of Eq. (5).

use crate::coords::{self, Coords, MassMatrix, Segment};
use crate::kinematics::{segment_com_chains, Angles, Chain};
use crate::params::Robot;

/// `M(q) = sum_k m_k J_k^T J_k + sum_k I_k e_k e_k^T` (9x9, symmetric positive definite),
/// with `J_k` the Jacobian of segment `k`'s centre of mass and `e_k` the unit vector of its
/// absolute angle. Because the angles are absolute, the rotational part is diagonal.
///
/// Closed form on the stack: only the non-zero columns of each `J_k` are visited.
pub fn mass_matrix(robot: &Robot, q: &Coords) -> MassMatrix {
    mass_matrix_from(robot, &Angles::new(q), &segment_com_chains(robot))
}

/// [`mass_matrix`] from precomputed angles and segment chains.
pub(crate) fn mass_matrix_from(robot: &Robot, angles: &Angles, chains: &[Chain; 7]) -> MassMatrix {
    let mut m = MassMatrix::zeros();
    for (segment, chain) in Segment::ALL.iter().zip(chains.iter()) {
        let mass = robot.segment_mass(*segment);
        let (cols, n) = chain.partials(angles);
        let cols = &cols[..n];
        for &(i, a) in cols {
            for &(j, b) in cols {
                m[(i, j)] += mass * a.dot(&b);
            }
            m[(i, coords::X)] += mass * a.x;
            m[(i, coords::Z)] += mass * a.y;
            m[(coords::X, i)] += mass * a.x;
            m[(coords::Z, i)] += mass * a.y;
        }
        m[(coords::X, coords::X)] += mass;
        m[(coords::Z, coords::Z)] += mass;
        let k = segment.index();
        m[(k, k)] += robot.segment_inertia(*segment);
    }
    m
}
