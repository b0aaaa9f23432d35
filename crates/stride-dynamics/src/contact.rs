//! Holonomic ground contacts (Eqs 1-4), their Jacobians, and the stability and non-slip
//! conditions `E = D F >= 0` (Eqs 7-9) with the bounds of `Lambda = [tau; E]` (Eqs 11-14).

use nalgebra::{SMatrix, SVector};

use crate::coords::Coords;
use crate::kinematics::{body_chain, Angles, BodyPoint};
use crate::params::Robot;

/// Which feet touch the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactSet {
    /// Single support (Eqs 1-2): stance heel A and toe B on the ground, foot flat;
    /// `F = [F_A^z, F_B^z, F_AB^x]`.
    Ssp,
    /// Double support (Eqs 3-4): rear (stance) toe B and front (swing) heel C pinned;
    /// `F = [F_B^x, F_B^z, F_C^x, F_C^z]`.
    Dsp,
}

impl ContactSet {
    /// Number of contact-force components: 3 in SSP, 4 in DSP.
    pub const fn force_count(self) -> usize {
        match self {
            ContactSet::Ssp => 3,
            ContactSet::Dsp => 4,
        }
    }

    /// The phase name used in outputs: `"ssp"` or `"dsp"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            ContactSet::Ssp => "ssp",
            ContactSet::Dsp => "dsp",
        }
    }
}

/// SSP constraint Jacobian `J = ∂φ/∂q` (3x9) of `φ = [z_A, z_B, x_B - c1]` (Eq 1), A the
/// stance heel and B the stance toe.
pub fn jacobian_ssp(robot: &Robot, q: &Coords) -> SMatrix<f64, 3, 9> {
    jacobian_ssp_at(robot, &Angles::new(q))
}

/// [`jacobian_ssp`] at a configuration whose trigonometric functions are already known.
#[inline]
pub fn jacobian_ssp_at(robot: &Robot, angles: &Angles) -> SMatrix<f64, 3, 9> {
    let ja = body_chain(robot, BodyPoint::StanceHeel).jacobian(angles);
    let jb = body_chain(robot, BodyPoint::StanceToe).jacobian(angles);
    SMatrix::<f64, 3, 9>::from_rows(&[
        ja.row(1).into_owned(),
        jb.row(1).into_owned(),
        jb.row(0).into_owned(),
    ])
}

/// SSP `Jdot(q, qd) qd` (3-vector), exact: the velocity part of `φ̈`.
pub fn jdot_qd_ssp(robot: &Robot, q: &Coords, qd: &Coords) -> SVector<f64, 3> {
    jdot_qd_ssp_at(robot, &Angles::new(q), qd)
}

/// [`jdot_qd_ssp`] at a configuration whose trigonometric functions are already known.
pub fn jdot_qd_ssp_at(robot: &Robot, angles: &Angles, qd: &Coords) -> SVector<f64, 3> {
    let aa = body_chain(robot, BodyPoint::StanceHeel).jdot_qd(angles, qd);
    let ab = body_chain(robot, BodyPoint::StanceToe).jdot_qd(angles, qd);
    SVector::<f64, 3>::new(aa.y, ab.y, ab.x)
}

/// DSP constraint Jacobian `J = ∂φ/∂q` (4x9) of `φ = [x_B - c2, z_B, x_C - c3, z_C]`
/// (Eq 3), B the rear (stance) toe and C the front (swing) heel.
pub fn jacobian_dsp(robot: &Robot, q: &Coords) -> SMatrix<f64, 4, 9> {
    jacobian_dsp_at(robot, &Angles::new(q))
}

/// [`jacobian_dsp`] at a configuration whose trigonometric functions are already known.
#[inline]
pub fn jacobian_dsp_at(robot: &Robot, angles: &Angles) -> SMatrix<f64, 4, 9> {
    let jb = body_chain(robot, BodyPoint::StanceToe).jacobian(angles);
    let jc = body_chain(robot, BodyPoint::SwingHeel).jacobian(angles);
    SMatrix::<f64, 4, 9>::from_rows(&[
        jb.row(0).into_owned(),
        jb.row(1).into_owned(),
        jc.row(0).into_owned(),
        jc.row(1).into_owned(),
    ])
}

/// DSP `Jdot(q, qd) qd` (4-vector), exact: the velocity part of `φ̈`.
pub fn jdot_qd_dsp(robot: &Robot, q: &Coords, qd: &Coords) -> SVector<f64, 4> {
    jdot_qd_dsp_at(robot, &Angles::new(q), qd)
}

/// [`jdot_qd_dsp`] at a configuration whose trigonometric functions are already known.
pub fn jdot_qd_dsp_at(robot: &Robot, angles: &Angles, qd: &Coords) -> SVector<f64, 4> {
    let ab = body_chain(robot, BodyPoint::StanceToe).jdot_qd(angles, qd);
    let ac = body_chain(robot, BodyPoint::SwingHeel).jdot_qd(angles, qd);
    SVector::<f64, 4>::new(ab.x, ab.y, ac.x, ac.y)
}

/// SSP stability and non-slip matrix `D` of Eq. (8): `E = D F >= 0` with
/// `F = [F_A^z, F_B^z, F_AB^x]` states `F_A^z >= 0`, `F_B^z >= 0` and
/// `mu (F_A^z + F_B^z) >= |F_AB^x|` (Eq 7).
#[inline]
pub fn stability_matrix_ssp(mu: f64) -> SMatrix<f64, 4, 3> {
    SMatrix::<f64, 4, 3>::new(
        1.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, //
        mu, mu, 1.0, //
        mu, mu, -1.0,
    )
}

/// DSP stability and non-slip matrix `D` (Eq 9 in the form of Eq 8): `E = D F >= 0` with
/// `F = [F_B^x, F_B^z, F_C^x, F_C^z]` states `mu F_B^z >= |F_B^x|` and
/// `mu F_C^z >= |F_C^x|`.
#[inline]
pub fn stability_matrix_dsp(mu: f64) -> SMatrix<f64, 4, 4> {
    SMatrix::<f64, 4, 4>::new(
        1.0, mu, 0.0, 0.0, //
        -1.0, mu, 0.0, 0.0, //
        0.0, 0.0, 1.0, mu, //
        0.0, 0.0, -1.0, mu,
    )
}

/// The friction-dependent matrices of the constraint rows for one friction coefficient
/// `mu`, computed once per gait rather than at every path sample: the SSP's `D` of
/// [`stability_matrix_ssp`] and the inverse of the DSP's [`stability_matrix_dsp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCones {
    /// The friction coefficient `mu`.
    pub mu: f64,
    /// `D_ssp` (4x3, Eq 8).
    pub ssp: SMatrix<f64, 4, 3>,
    /// `D_dsp^-1` (4x4), `None` where `D_dsp` is singular (`mu = 0`).
    pub dsp_inverse: Option<SMatrix<f64, 4, 4>>,
}

impl FrictionCones {
    /// The matrices at `mu`.
    pub fn new(mu: f64) -> FrictionCones {
        FrictionCones {
            mu,
            ssp: stability_matrix_ssp(mu),
            dsp_inverse: stability_matrix_dsp(mu).try_inverse(),
        }
    }
}

/// Bounds of `Lambda = [tau; E]` (Eqs 11-14), the same in SSP and DSP:
/// `Lambda_min = [-tau_max; 0, 0, 0, 0]`, `Lambda_max = [tau_max; +inf x 4]`, with `tau_max`
/// in the order of [`crate::TorqueLimits::as_array`].
#[inline]
pub fn lambda_bounds(robot: &Robot) -> ([f64; 10], [f64; 10]) {
    let tau_max = robot.torque_limits.as_array();
    let mut lo = [0.0; 10];
    let mut hi = [f64::INFINITY; 10];
    for (k, t) in tau_max.iter().enumerate() {
        lo[k] = -t;
        hi[k] = *t;
    }
    (lo, hi)
}
