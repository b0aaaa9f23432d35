//! Path projection of the dynamics (Section 4, SPEC 5).
//!
//! Along the path `qd = q' sdot` and `qdd = q' sddot + q'' sdot^2`, and
//! `C(q, q' sdot) q' sdot = sdot^2 C(q, q') q'`, so the equations of motion (Eq 6)
//! `M qdd + C(q, qd) qd + G = A u`, `A = [B J^T]`, `u = [tau; F]`, become
//! `c a + d b + e = A u` in `a = sddot`, `b = sdot^2` with `c = M q'`,
//! `d = M q'' + C(q, q') q'`, `e = G(q)`. The contact equations need no extra term: the path
//! keeps the contacts (`J q' = 0`, `J q'' + Jdot(q, q') q' = 0`), so `J qdd + Jdot qd = 0`
//! holds for every `(a, b)`.
//!
//! With `Lambda = T u = [tau; E]`, `E = D F` (Eq 11):
//! - SSP (Eqs 12, 29): `A` is 9x9 and invertible, `Lambda = cbar a + dbar b + ebar` with
//!   `[cbar dbar ebar] = T A^-1 [c d e]`, `T = blockdiag(I_6, D_ssp)` (10x9): ten serial rows.
//! - DSP (Eqs 13, 30): `A` is 9x10, `c a + d b + e = Abar Lambda` with `Abar = A T^-1`,
//!   `T = blockdiag(I_6, D_dsp)` (10x10); the solutions `Lambda` form a line
//!   ([`DspFamily`]).
//!
//! Everything is fixed-size and on the stack.

use nalgebra::{SMatrix, SVector};
use stride_dynamics::eom::EquationsOfMotion;
use stride_dynamics::{actuation, contact, Coords, Robot};

use crate::error::GaitError;
use crate::path_point::{PathPoint, Phase};
use crate::walking_pattern::WalkingPattern;

/// The ten serial rows of the SSP (Eq 29): `Lambda_i = cbar_i a + dbar_i b + ebar_i`, with
/// bounds `lo_i <= Lambda_i <= hi_i` (Eq 14), in the order of [`lambda_names`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SspRows {
    /// Coefficient of `a = sddot`.
    pub cbar: [f64; 10],
    /// Coefficient of `b = sdot^2`.
    pub dbar: [f64; 10],
    /// Constant term (gravity).
    pub ebar: [f64; 10],
    /// Lower bounds `Lambda_min = [-tau_max; 0]`.
    pub lo: [f64; 10],
    /// Upper bounds `Lambda_max = [tau_max; +inf]`.
    pub hi: [f64; 10],
    /// `A^-1 c`, `A^-1 d`, `A^-1 e`: `u = [tau; F]` per unit `a`, per unit `b`, and at rest.
    pub u: [Coords; 3],
}

impl SspRows {
    /// `Lambda = cbar a + dbar b + ebar` at `a = sddot`, `b = sdot^2`.
    pub fn lambda(&self, a: f64, b: f64) -> [f64; 10] {
        std::array::from_fn(|i| self.cbar[i] * a + self.dbar[i] * b + self.ebar[i])
    }

    /// The unique joint torques `tau` and contact forces `F = [F_A^z, F_B^z, F_AB^x]`,
    /// `u = A^-1 (c a + d b + e)`, at `a = sddot`, `b = sdot^2`.
    pub fn actuation(&self, a: f64, b: f64) -> (SVector<f64, 6>, SVector<f64, 3>) {
        let u = self.u[0] * a + self.u[1] * b + self.u[2];
        (
            u.fixed_rows::<6>(0).into_owned(),
            u.fixed_rows::<3>(6).into_owned(),
        )
    }
}

/// The parallel form of the DSP (Eq 30): `c a + d b + e = Abar Lambda`, with bounds
/// `lo_i <= Lambda_i <= hi_i` (Eq 14), `Lambda` in the order of [`lambda_names`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DspRows {
    /// `c = M q'`.
    pub c: [f64; 9],
    /// `d = M q'' + C(q, q') q'`.
    pub d: [f64; 9],
    /// `e = G(q)`.
    pub e: [f64; 9],
    /// `Abar = A T^-1 = [B, J^T D^-1]`, 9x10.
    pub abar: SMatrix<f64, 9, 10>,
    /// Lower bounds `Lambda_min = [-tau_max; 0]`.
    pub lo: [f64; 10],
    /// Upper bounds `Lambda_max = [tau_max; +inf]`.
    pub hi: [f64; 10],
    /// `D^-1`: contact forces `F = [F_B^x, F_B^z, F_C^x, F_C^z] = D^-1 E`.
    pub stability_inverse: SMatrix<f64, 4, 4>,
}

/// All solutions of the DSP's `Abar Lambda = c a + d b + e`:
/// `Lambda = lambda_c a + lambda_d b + lambda_e + t null`, `t` real. The particular part is
/// the minimum-norm solution (orthogonal to `null`), `null` a unit vector spanning the null
/// space of `Abar` (the internal force of the closed chain with the torques that hold it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DspFamily {
    /// Minimum-norm solution for the right-hand side `c`.
    pub lambda_c: [f64; 10],
    /// Minimum-norm solution for the right-hand side `d`.
    pub lambda_d: [f64; 10],
    /// Minimum-norm solution for the right-hand side `e`.
    pub lambda_e: [f64; 10],
    /// Unit vector with `Abar null = 0`.
    pub null: [f64; 10],
}

impl DspFamily {
    /// The member `lambda_c a + lambda_d b + lambda_e + t null`.
    pub fn lambda(&self, a: f64, b: f64, t: f64) -> [f64; 10] {
        std::array::from_fn(|i| {
            self.lambda_c[i] * a + self.lambda_d[i] * b + self.lambda_e[i] + t * self.null[i]
        })
    }
}

/// `Abar` without column `k`.
fn without_column(abar: &SMatrix<f64, 9, 10>, k: usize) -> SMatrix<f64, 9, 9> {
    SMatrix::from_fn(|i, j| abar[(i, if j < k { j } else { j + 1 })])
}

impl DspRows {
    /// The line of solutions `Lambda` ([`DspFamily`]); `None` if `Abar` is rank-deficient.
    ///
    /// The null vector is the generalised cross product of the rows of `Abar`
    /// (`null_k = (-1)^k det Abar_{-k}`, `Abar_{-k}` without column `k`); the particular
    /// solutions come from the best-conditioned 9x9 block (largest `|det|`), made
    /// orthogonal to the null vector.
    pub fn family(&self) -> Option<DspFamily> {
        let mut null = [0.0; 10];
        for (k, n) in null.iter_mut().enumerate() {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            *n = sign * without_column(&self.abar, k).lu().determinant();
        }
        let norm = null.iter().map(|n| n * n).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        null.iter_mut().for_each(|n| *n /= norm);
        let pivot = (0..10).fold(0, |best, k| {
            if null[k].abs() > null[best].abs() {
                k
            } else {
                best
            }
        });
        let lu = without_column(&self.abar, pivot).lu();
        let rhs = SMatrix::<f64, 9, 3>::from_fn(|i, j| [self.c, self.d, self.e][j][i]);
        let y = lu.solve(&rhs)?;
        let particular = |j: usize| -> [f64; 10] {
            let mut lambda: [f64; 10] = std::array::from_fn(|k| match k.cmp(&pivot) {
                std::cmp::Ordering::Less => y[(k, j)],
                std::cmp::Ordering::Equal => 0.0,
                std::cmp::Ordering::Greater => y[(k - 1, j)],
            });
            let along: f64 = lambda.iter().zip(&null).map(|(l, n)| l * n).sum();
            lambda
                .iter_mut()
                .zip(&null)
                .for_each(|(l, n)| *l -= along * n);
            lambda
        };
        Some(DspFamily {
            lambda_c: particular(0),
            lambda_d: particular(1),
            lambda_e: particular(2),
            null,
        })
    }

    /// Joint torques `tau = Lambda[0..6]` and contact forces
    /// `F = [F_B^x, F_B^z, F_C^x, F_C^z] = D^-1 E`, `E = Lambda[6..10]` (`u = T^-1 Lambda`).
    pub fn actuation(&self, lambda: &[f64; 10]) -> (SVector<f64, 6>, SVector<f64, 4>) {
        let tau = SVector::<f64, 6>::from_fn(|i, _| lambda[i]);
        let e = SVector::<f64, 4>::from_fn(|i, _| lambda[6 + i]);
        (tau, self.stability_inverse * e)
    }
}

/// The path-projected constraints at one point of the path.
// Plain stack values by design (no heap allocation per sample), so the DSP variant is larger.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConstraintRows {
    /// Single support: serial form (Eq 29).
    Ssp(SspRows),
    /// Double support: parallel form (Eq 30).
    Dsp(DspRows),
}

impl ConstraintRows {
    /// The phase the rows belong to.
    pub fn phase(&self) -> Phase {
        match self {
            ConstraintRows::Ssp(_) => Phase::Ssp,
            ConstraintRows::Dsp(_) => Phase::Dsp,
        }
    }

    /// Bounds `(Lambda_min, Lambda_max)` (Eq 14).
    pub fn bounds(&self) -> (&[f64; 10], &[f64; 10]) {
        match self {
            ConstraintRows::Ssp(r) => (&r.lo, &r.hi),
            ConstraintRows::Dsp(r) => (&r.lo, &r.hi),
        }
    }
}

/// The names of the ten entries of `Lambda = [tau; E]` in `phase`, for diagnostics.
///
/// The torques are relative joint torques (SPEC 2). SSP (Eq 7): `E = [F_A^z, F_B^z,
/// mu N + F^x, mu N - F^x]` with `N = F_A^z + F_B^z`; the third entry is zero when the
/// ground's friction force on the foot is at its backward limit `F^x = -mu N`
/// ("friction (backward)"), the fourth at its forward limit. DSP (Eq 9): for the rear toe B
/// and the front heel C, `E = [mu F_B^z + F_B^x, mu F_B^z - F_B^x, mu F_C^z + F_C^x,
/// mu F_C^z - F_C^x]`, named the same way.
pub fn lambda_names(phase: Phase) -> [&'static str; 10] {
    const TORQUES: [&str; 6] = [
        "stance ankle torque",
        "stance knee torque",
        "stance hip torque",
        "swing hip torque",
        "swing knee torque",
        "swing ankle torque",
    ];
    let e = match phase {
        Phase::Ssp => [
            "heel normal force",
            "toe normal force",
            "friction (backward)",
            "friction (forward)",
        ],
        Phase::Dsp => [
            "rear toe friction (backward)",
            "rear toe friction (forward)",
            "front heel friction (backward)",
            "front heel friction (forward)",
        ],
    };
    std::array::from_fn(|i| if i < 6 { TORQUES[i] } else { e[i - 6] })
}

/// `c = M q'`, `d = M q'' + C(q, q') q'`, `e = G(q)` at a path point (SPEC 5).
fn path_dynamics(robot: &Robot, point: &PathPoint) -> [Coords; 3] {
    // At qd = q' the velocity terms are C(q, q') q'.
    let eom = EquationsOfMotion::new(robot, &point.q, &point.dq);
    let m = eom.mass_matrix;
    [
        m * point.dq,
        m * point.ddq + eom.velocity_terms,
        eom.gravity,
    ]
}

/// The path-projected constraint rows at `point` (SPEC 5, Eqs 29-30) for `robot` walking
/// `pattern` (which supplies `mu`).
///
/// Errors with [`GaitError::SingularContact`] if `A = [B J^T]` (SSP) or `D` (DSP) cannot be
/// inverted, which does not happen for a validated robot (heel and toe distinct) and gait
/// (`mu > 0`).
pub fn rows(
    robot: &Robot,
    pattern: &WalkingPattern,
    point: &PathPoint,
) -> Result<ConstraintRows, GaitError> {
    let [c, d, e] = path_dynamics(robot, point);
    let b = actuation::actuation_matrix();
    let (lo, hi) = contact::lambda_bounds(robot);
    let singular = GaitError::SingularContact {
        s: point.s,
        phase: point.phase,
    };
    match point.phase {
        Phase::Ssp => {
            let jt = contact::jacobian_ssp(robot, &point.q).transpose();
            let a = SMatrix::<f64, 9, 9>::from_fn(
                |i, j| if j < 6 { b[(i, j)] } else { jt[(i, j - 6)] },
            );
            let rhs = SMatrix::<f64, 9, 3>::from_columns(&[c, d, e]);
            let u = a.lu().solve(&rhs).ok_or(singular)?;
            let dm = contact::stability_matrix_ssp(pattern.mu());
            let project = |k: usize| -> [f64; 10] {
                let col = u.column(k);
                let e = dm * col.fixed_rows::<3>(6);
                std::array::from_fn(|i| if i < 6 { col[i] } else { e[i - 6] })
            };
            Ok(ConstraintRows::Ssp(SspRows {
                cbar: project(0),
                dbar: project(1),
                ebar: project(2),
                lo,
                hi,
                u: [
                    u.column(0).into_owned(),
                    u.column(1).into_owned(),
                    u.column(2).into_owned(),
                ],
            }))
        }
        Phase::Dsp => {
            let jt = contact::jacobian_dsp(robot, &point.q).transpose();
            let d_inv = contact::stability_matrix_dsp(pattern.mu())
                .try_inverse()
                .ok_or(singular)?;
            let jt_d_inv = jt * d_inv;
            let abar = SMatrix::<f64, 9, 10>::from_fn(|i, j| {
                if j < 6 {
                    b[(i, j)]
                } else {
                    jt_d_inv[(i, j - 6)]
                }
            });
            Ok(ConstraintRows::Dsp(DspRows {
                c: c.into(),
                d: d.into(),
                e: e.into(),
                abar,
                lo,
                hi,
                stability_inverse: d_inv,
            }))
        }
    }
}
