//! The bias vector `H(q, qd) = C(q, qd) qd + G(q)` of Eq. (5): velocity-product and gravity
//! terms.

use crate::coords::{self, Coords, Segment};
use crate::kinematics::{segment_com_chains, Angles, Chain};
use crate::params::Robot;

/// Coriolis and centrifugal terms `C(q, qd) qd = sum_k m_k J_k^T (Jdot_k qd)`, exact, with
/// `Jdot_k qd = -sum_i R(q_i) r_ki qd_i^2` the velocity part of the acceleration of segment
/// `k`'s centre of mass. (The rotational kinetic energy `I_k qd_k^2 / 2` of an absolute angle
/// contributes no velocity-product term.)
pub fn velocity_terms(robot: &Robot, q: &Coords, qd: &Coords) -> Coords {
    velocity_terms_from(robot, &Angles::new(q), &segment_com_chains(robot), qd)
}

/// [`velocity_terms`] from precomputed angles and segment chains.
pub(crate) fn velocity_terms_from(
    robot: &Robot,
    angles: &Angles,
    chains: &[Chain; 7],
    qd: &Coords,
) -> Coords {
    let mut h = Coords::zeros();
    for (segment, chain) in Segment::ALL.iter().zip(chains.iter()) {
        let mass = robot.segment_mass(*segment);
        let acc = chain.jdot_qd(angles, qd) * mass;
        let (cols, n) = chain.partials(angles);
        for &(i, a) in &cols[..n] {
            h[i] += a.dot(&acc);
        }
        h[coords::X] += acc.x;
        h[coords::Z] += acc.y;
    }
    h
}

/// Gravity terms `G(q) = ∂V/∂q` with `V = g sum_k m_k z_k` (gravity along `-z`).
pub fn gravity(robot: &Robot, q: &Coords) -> Coords {
    gravity_from(robot, &Angles::new(q), &segment_com_chains(robot))
}

/// [`gravity`] from precomputed angles and segment chains.
pub(crate) fn gravity_from(robot: &Robot, angles: &Angles, chains: &[Chain; 7]) -> Coords {
    let g = robot.gravity;
    let mut out = Coords::zeros();
    for (segment, chain) in Segment::ALL.iter().zip(chains.iter()) {
        let weight = g * robot.segment_mass(*segment);
        let (cols, n) = chain.partials(angles);
        for &(i, a) in &cols[..n] {
            out[i] += weight * a.y;
        }
        out[coords::Z] += weight;
    }
    out
}

/// The full bias `H(q, qd) = C(q, qd) qd + G(q)` of Eq. (5).
pub fn bias(robot: &Robot, q: &Coords, qd: &Coords) -> Coords {
    let angles = Angles::new(q);
    let chains = segment_com_chains(robot);
    velocity_terms_from(robot, &angles, &chains, qd) + gravity_from(robot, &angles, &chains)
}
