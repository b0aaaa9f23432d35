//! The zero-moment point of the ground reaction (Section 2.2).

use nalgebra::SVector;

use crate::coords::Coords;
use crate::kinematics::{point, BodyPoint};
use crate::params::Robot;

/// ZMP x-coordinate `sum_i F_i^z x_i / sum_i F_i^z` of normal forces `F_i^z` acting at
/// ground contact points with x-coordinates `x_i` (contact points on the ground, `z = 0`,
/// so the tangential forces have no moment about the ZMP). `None` if the normal forces do
/// not sum to a positive value.
pub fn zmp_x<const N: usize>(contact_x: [f64; N], normal_forces: [f64; N]) -> Option<f64> {
    let total: f64 = normal_forces.iter().sum();
    if total > 0.0 {
        let moment: f64 = contact_x
            .iter()
            .zip(normal_forces.iter())
            .map(|(x, f)| x * f)
            .sum();
        Some(moment / total)
    } else {
        None
    }
}

/// SSP ZMP `(F_A^z x_A + F_B^z x_B) / (F_A^z + F_B^z)` from `F = [F_A^z, F_B^z, F_AB^x]`
/// (A stance heel, B stance toe).
pub fn zmp_ssp(robot: &Robot, q: &Coords, forces: &SVector<f64, 3>) -> Option<f64> {
    let xa = point(robot, q, BodyPoint::StanceHeel).x;
    let xb = point(robot, q, BodyPoint::StanceToe).x;
    zmp_x([xa, xb], [forces[0], forces[1]])
}

/// DSP ZMP `(F_B^z x_B + F_C^z x_C) / (F_B^z + F_C^z)` from `F = [F_B^x, F_B^z, F_C^x,
/// F_C^z]` (B rear toe, C front heel).
pub fn zmp_dsp(robot: &Robot, q: &Coords, forces: &SVector<f64, 4>) -> Option<f64> {
    let xb = point(robot, q, BodyPoint::StanceToe).x;
    let xc = point(robot, q, BodyPoint::SwingHeel).x;
    zmp_x([xb, xc], [forces[1], forces[3]])
}
