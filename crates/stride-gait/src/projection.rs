//! Path projection of the dynamics (Section 4, docs/model.md).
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
//! Neither solve factors a 9x9 matrix: `B` is the constant 0/±1 matrix of the relative joint
//! torques, so the three rows `W` of [`actuation::torque_free_rows`] (`W B = 0`) give the
//! contact forces from a 3x3 (SSP) or 3x4 (DSP) system and the torques follow by cumulative
//! sums ([`actuation::torques_for`]). Everything is fixed-size and on the stack.

use nalgebra::{SMatrix, SVector};
use stride_dynamics::{actuation, contact, Angles, Coords, PathDynamics, Robot};

use crate::error::GaitError;
use crate::path_point::{PathPoint, Phase};
use crate::source::StepPath;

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

/// Relative size of the largest 3x3 minor of `S = W G` (see [`DspRows::family`]) below
/// which `Abar` is treated as rank-deficient and no family is returned.
pub const FAMILY_RANK_TOL: f64 = 1.0e-12;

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

impl DspRows {
    /// The line of solutions `Lambda` ([`DspFamily`]); `None` if `Abar` is rank-deficient
    /// (numerically: the largest 3x3 minor of `S` below [`FAMILY_RANK_TOL`] times the
    /// product of the row norms of `S`).
    ///
    /// With `Abar = [B, G]`, `G = J^T D^-1`, and `W` the rows of
    /// [`actuation::torque_free_rows`] (`W B = 0`), `Abar Lambda = r` splits into the three
    /// equations `S E = W r`, `S = W G` (3x4), for the contact part `E`, and
    /// `tau = `[`actuation::torques_for`]`(r - G E)`. The null vector is
    /// `[torques_for(-G n_E); n_E]` with `n_E` the generalised cross product of the rows of
    /// `S` (`n_E,k = (-1)^k det S_{-k}`, `S_{-k}` without column `k`), normalised with its
    /// largest component positive; the particular solutions set the component of `E` where
    /// `|n_E|` is largest to zero (the best-conditioned 3x3 block of `S`) and are then made
    /// orthogonal to the null vector.
    pub fn family(&self) -> Option<DspFamily> {
        let g = self.abar.fixed_columns::<4>(6);
        let s = SMatrix::<f64, 3, 4>::from_columns(&[
            actuation::torque_free(&g.column(0).into_owned()),
            actuation::torque_free(&g.column(1).into_owned()),
            actuation::torque_free(&g.column(2).into_owned()),
            actuation::torque_free(&g.column(3).into_owned()),
        ]);
        let minor = |k: usize| -> SMatrix<f64, 3, 3> {
            SMatrix::from_fn(|i, j| s[(i, if j < k { j } else { j + 1 })])
        };
        let n_e: [f64; 4] = std::array::from_fn(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            sign * minor(k).determinant()
        });
        // Rank: the largest 3x3 minor against Hadamard's bound (the product of the row
        // norms of S), which it reaches for orthogonal rows.
        let hadamard: f64 = (0..3).map(|i| s.row(i).norm()).product();
        let largest_minor = n_e.iter().fold(0.0_f64, |m, n| m.max(n.abs()));
        let regular = largest_minor > FAMILY_RANK_TOL * hadamard;
        if !regular {
            return None;
        }
        let n_e_vec = SVector::<f64, 4>::from_column_slice(&n_e);
        let tau_n = actuation::torques_for(&(-(g * n_e_vec)));
        let mut null: [f64; 10] =
            std::array::from_fn(|k| if k < 6 { tau_n[k] } else { n_e[k - 6] });
        let norm = null.iter().map(|n| n * n).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        let largest = null
            .iter()
            .fold(0.0_f64, |m, &n| if n.abs() > m.abs() { n } else { m });
        let scale = largest.signum() / norm;
        null.iter_mut().for_each(|n| *n *= scale);
        let pivot = (0..4).fold(0, |best, k| {
            if n_e[k].abs() > n_e[best].abs() {
                k
            } else {
                best
            }
        });
        let inverse = minor(pivot).try_inverse()?;
        let particular = |rhs: &[f64; 9]| -> [f64; 10] {
            let r = SVector::<f64, 9>::from_column_slice(rhs);
            let y = inverse * actuation::torque_free(&r);
            let e = SVector::<f64, 4>::from_fn(|k, _| match k.cmp(&pivot) {
                std::cmp::Ordering::Less => y[k],
                std::cmp::Ordering::Equal => 0.0,
                std::cmp::Ordering::Greater => y[k - 1],
            });
            let tau = actuation::torques_for(&(r - g * e));
            let mut lambda: [f64; 10] =
                std::array::from_fn(|k| if k < 6 { tau[k] } else { e[k - 6] });
            let along: f64 = lambda.iter().zip(&null).map(|(l, n)| l * n).sum();
            lambda
                .iter_mut()
                .zip(&null)
                .for_each(|(l, n)| *l -= along * n);
            lambda
        };
        Some(DspFamily {
            lambda_c: particular(&self.c),
            lambda_d: particular(&self.d),
            lambda_e: particular(&self.e),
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
/// The torques are relative joint torques (docs/model.md). SSP (Eq 7): `E = [F_A^z, F_B^z,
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

/// What one row of `Lambda` bounds: the structure the diagnosis of an empty region reads
/// (which limits a remedy can move, and in which unit a limit is stated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// An actuator's torque, `|tau| <= tau_max` (N m).
    Torque,
    /// A normal force, `>= 0` (N).
    NormalForce,
    /// A friction-cone entry `mu N +- F_t >= 0` (N): it widens with `mu`.
    Friction,
    /// The zero dynamics of an underactuated phase, `= 0` (the unactuated equation of
    /// motion).
    ZeroDynamics,
}

/// What each of the ten entries of `Lambda` bounds in `phase`, in the order of
/// [`lambda_names`]: six torques, then SSP's two normal forces and two friction entries, or
/// DSP's four friction entries.
pub fn row_kinds(phase: Phase) -> [RowKind; 10] {
    let normal_forces = match phase {
        Phase::Ssp => 2,
        Phase::Dsp => 0,
    };
    std::array::from_fn(|i| match i {
        0..6 => RowKind::Torque,
        _ if i < 6 + normal_forces => RowKind::NormalForce,
        _ => RowKind::Friction,
    })
}

/// The path-projected constraint rows at `point` (docs/model.md, Eqs 29-30) for `robot` walking
/// `pattern` (any [`StepPath`]; it supplies `mu`).
///
/// Errors with [`GaitError::SingularContact`] if `A = [B J^T]` (SSP) or `D` (DSP) cannot be
/// inverted, which does not happen for a validated robot (heel and toe distinct) and gait
/// (`mu > 0`).
pub fn rows<P: StepPath + ?Sized>(
    robot: &Robot,
    pattern: &P,
    point: &PathPoint,
) -> Result<ConstraintRows, GaitError> {
    rows_at(robot, pattern, point, &Angles::new(&point.q))
}

/// [`rows`] with the sines and cosines of `point.q` already known (from
/// [`StepPath::point_and_angles`]).
pub fn rows_at<P: StepPath + ?Sized>(
    robot: &Robot,
    pattern: &P,
    point: &PathPoint,
    angles: &Angles,
) -> Result<ConstraintRows, GaitError> {
    let PathDynamics { c, d, e } = PathDynamics::at(robot, angles, &point.dq, &point.ddq);
    let (lo, hi) = contact::lambda_bounds(robot);
    let friction = pattern.friction();
    let singular = GaitError::SingularContact {
        s: point.s,
        phase: point.phase,
    };
    match point.phase {
        Phase::Ssp => {
            // A u = r with A = [B J^T]: the rows W of `torque_free_rows` (W B = 0) give the
            // 3x3 system (W J^T) F = W r for the forces, then tau = torques_for(r - J^T F).
            let jt = contact::jacobian_ssp_at(robot, angles).transpose();
            let s_inv = SMatrix::<f64, 3, 3>::from_columns(&[
                actuation::torque_free(&jt.column(0).into_owned()),
                actuation::torque_free(&jt.column(1).into_owned()),
                actuation::torque_free(&jt.column(2).into_owned()),
            ])
            .try_inverse()
            .ok_or(singular)?;
            let solve = |r: &Coords| -> Coords {
                let f = s_inv * actuation::torque_free(r);
                let tau = actuation::torques_for(&(r - jt * f));
                Coords::from_fn(|i, _| if i < 6 { tau[i] } else { f[i - 6] })
            };
            let u = [solve(&c), solve(&d), solve(&e)];
            let dm = friction.ssp;
            let project = |col: &Coords| -> [f64; 10] {
                let e = dm * col.fixed_rows::<3>(6);
                std::array::from_fn(|i| if i < 6 { col[i] } else { e[i - 6] })
            };
            Ok(ConstraintRows::Ssp(SspRows {
                cbar: project(&u[0]),
                dbar: project(&u[1]),
                ebar: project(&u[2]),
                lo,
                hi,
                u,
            }))
        }
        Phase::Dsp => {
            let jt = contact::jacobian_dsp_at(robot, angles).transpose();
            let d_inv = friction.dsp_inverse.ok_or(singular)?;
            let jt_d_inv = jt * d_inv;
            let b = actuation::actuation_matrix();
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
