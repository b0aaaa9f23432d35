//! All terms of the equations of motion (Eq 5) at one state, sharing one evaluation of the
//! trigonometric functions.

use crate::bias::{gravity_from, velocity_terms_from};
use crate::coords::{Coords, MassMatrix};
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
