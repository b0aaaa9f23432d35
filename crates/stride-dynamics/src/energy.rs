//! Mechanical energy of the biped (for diagnostics; the tests use their own, independent
//! energy functions as the oracle).

use crate::coords::{Coords, Segment};
use crate::inertia::mass_matrix;
use crate::kinematics::link_coms;
use crate::params::Robot;

/// Kinetic energy `T = qd^T M(q) qd / 2`.
pub fn kinetic_energy(robot: &Robot, q: &Coords, qd: &Coords) -> f64 {
    0.5 * qd.dot(&(mass_matrix(robot, q) * qd))
}

/// Potential energy `V = g sum_k m_k z_k` (zero at ground level `z = 0`).
pub fn potential_energy(robot: &Robot, q: &Coords) -> f64 {
    Segment::ALL
        .iter()
        .zip(link_coms(robot, q).iter())
        .map(|(s, p)| robot.gravity * robot.segment_mass(*s) * p.y)
        .sum()
}
