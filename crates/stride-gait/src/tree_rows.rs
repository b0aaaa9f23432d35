//! Path projection of the dynamics of any planar tree robot on a [`TreePath`]
//! (docs/model.md "Path projection", docs/own_robot.md).
//!
//! Along the path the equations of motion `M qdd + h = B tau + J^T F` become
//! `c a + d b + e = A u` with `a = sddot`, `b = sdot^2`, `c = M q'`, `d = M q'' + C(q, q') q'`,
//! `e = G(q)` ([`Model::path_dynamics`]), `A = [B J^T]` (`dof x (m + k)`, `m` actuators, `k`
//! force components of the phase's [`Contact`]s) and `u = [tau; F]`. The contact equations
//! need no extra term: the path keeps the contacts, so `J qdd + Jdot qd = 0` for every
//! `(a, b)`. With the singular value decomposition `A = U S V^T` of rank `r`:
//!
//! - `u = A^+ (c a + d b + e) + t n`, `A^+` the pseudo-inverse and `n` the null vector of `A`
//!   when `m + k = r + 1` (the internal force of a closed chain, the paper's double support);
//!   no `t` when `m + k = r`;
//! - when `dof = r + 1` (an underactuated phase, e.g. a point foot without ankle torque) the
//!   left null vector `w` (`w^T A = 0`) gives the equation `w^T c a + w^T d b + w^T e = 0`
//!   that every admissible `(a, b)` satisfies (the zero dynamics): one more row, with bounds
//!   `0 <= . <= 0`;
//! - more than one free internal force or more than one unactuated equation is not
//!   supported ([`GaitError::UnsupportedContacts`]).
//!
//! The bounded quantities are `Lambda = [tau; E]`, `E = D F`: a point contact has
//! `E = [mu F_z + F_x, mu F_z - F_x]` (friction backward and forward, both `>= 0`, which
//! also gives `F_z >= 0`), a line contact `E = [N_1, N_2, mu N + F_x, mu N - F_x]`,
//! `N = N_1 + N_2`; `|tau_i| <= tau_max,i`. Each row of `Lambda` is affine in `(a, b)` and
//! in `t`: the serial form when there is no `t`, the solution family of a parallel form
//! otherwise (`stride-polygon`'s `SerialView` and `FamilyView`).

use nalgebra::{DMatrix, DVector, Matrix2xX};
use stride_dynamics::{Data, Model};

use crate::error::GaitError;
use crate::projection::RowKind;
use crate::tree_path::{Contact, TreePath, TreePoint};

/// Singular values below this fraction of the largest count as zero in the rank of `A`.
pub const RANK_TOL: f64 = 1.0e-10;

/// The path-projected constraint rows of a tree robot at one path point (module
/// documentation): `Lambda_i = c_i a + d_i b + e_i + t null_i`, `lo_i <= Lambda_i <= hi_i`,
/// in the order of [`lambda_names`], followed by the zero-dynamics equation in an
/// underactuated phase.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeRows {
    /// Coefficients of `a = sddot`.
    pub c: Vec<f64>,
    /// Coefficients of `b = sdot^2`.
    pub d: Vec<f64>,
    /// Constant terms.
    pub e: Vec<f64>,
    /// Coefficients of the free internal force `t`, when the phase has one.
    pub null: Option<Vec<f64>>,
    /// Lower bounds.
    pub lo: Vec<f64>,
    /// Upper bounds.
    pub hi: Vec<f64>,
    /// Whether the last row is the zero-dynamics equation of an underactuated phase.
    pub underactuated: bool,
    /// `u = [tau; F]` per unit `a`, per unit `b`, at rest, and per unit `t` (zero without a
    /// free internal force).
    pub u: [DVector<f64>; 4],
}

impl TreeRows {
    /// `u = [tau; F]` at `(a, b)` with internal force `t`.
    pub fn efforts(&self, a: f64, b: f64, t: f64) -> DVector<f64> {
        &self.u[0] * a + &self.u[1] * b + &self.u[2] + &self.u[3] * t
    }

    /// `Lambda` at `(a, b)` with internal force `t`.
    pub fn lambda(&self, a: f64, b: f64, t: f64) -> Vec<f64> {
        let n = |i: usize| self.null.as_ref().map_or(0.0, |v| v[i]);
        (0..self.c.len())
            .map(|i| self.c[i] * a + self.d[i] * b + self.e[i] + t * n(i))
            .collect()
    }
}

/// The names of the force components `F` of `contacts`, in the order of `u`.
pub fn force_names(model: &Model, contacts: &[Contact]) -> Vec<String> {
    let name = |c: usize| model.contacts()[c].name.clone();
    let mut out = Vec::new();
    for contact in contacts {
        match *contact {
            Contact::Point { point } => {
                out.push(format!("{} tangential force", name(point)));
                out.push(format!("{} normal force", name(point)));
            }
            Contact::Line { first, second } => {
                out.push(format!("{} normal force", name(first)));
                out.push(format!("{} normal force", name(second)));
                out.push(format!(
                    "{} tangential force",
                    model.link_names()[model.contacts()[first].link]
                ));
            }
        }
    }
    out
}

/// The names of the rows of [`TreeRows`] for `contacts`: the actuators' torques, the entries
/// of `E`, and the zero-dynamics equation when `underactuated`.
pub fn lambda_names(model: &Model, contacts: &[Contact], underactuated: bool) -> Vec<String> {
    labelled_rows(model, contacts, underactuated)
        .into_iter()
        .map(|(_, name)| name)
        .collect()
}

/// What each row of [`TreeRows`] for `contacts` bounds, in the order of [`lambda_names`]:
/// one [`RowKind::Torque`] per actuator, per point contact two [`RowKind::Friction`], per
/// line contact two [`RowKind::NormalForce`] and two [`RowKind::Friction`], and the
/// [`RowKind::ZeroDynamics`] when `underactuated`.
pub fn row_kinds(model: &Model, contacts: &[Contact], underactuated: bool) -> Vec<RowKind> {
    labelled_rows(model, contacts, underactuated)
        .into_iter()
        .map(|(kind, _)| kind)
        .collect()
}

/// Each row's kind and name, from the actuators and the contacts' structure.
fn labelled_rows(
    model: &Model,
    contacts: &[Contact],
    underactuated: bool,
) -> Vec<(RowKind, String)> {
    let mut out: Vec<(RowKind, String)> = model
        .actuators()
        .iter()
        .map(|a| (RowKind::Torque, format!("{} torque", a.name)))
        .collect();
    for contact in contacts {
        let (points, holder) = match *contact {
            Contact::Point { point } => (vec![], model.contacts()[point].name.clone()),
            Contact::Line { first, second } => (
                vec![first, second],
                model.link_names()[model.contacts()[first].link].clone(),
            ),
        };
        for p in points {
            let name = format!("{} normal force", model.contacts()[p].name);
            out.push((RowKind::NormalForce, name));
        }
        for side in ["backward", "forward"] {
            out.push((RowKind::Friction, format!("{holder} friction ({side})")));
        }
    }
    if underactuated {
        out.push((
            RowKind::ZeroDynamics,
            "zero dynamics (the unactuated equation of motion)".to_string(),
        ));
    }
    out
}

/// The contact Jacobian rows of `contacts` (`k x dof`, the order of [`force_names`]) after
/// [`Model::kinematics`].
pub fn contact_jacobian(model: &Model, data: &Data, contacts: &[Contact]) -> DMatrix<f64> {
    let dof = model.dof();
    let k: usize = contacts.iter().map(|c| c.force_count()).sum();
    let mut out = DMatrix::zeros(k, dof);
    let mut point = Matrix2xX::zeros(dof);
    for (row, (p, axis)) in contacts.iter().flat_map(|c| c.jacobian_rows()).enumerate() {
        model.contact_jacobian(data, p, &mut point);
        out.row_mut(row).copy_from(&point.row(axis));
    }
    out
}

/// `Lambda = T u` of one vector `u = [tau; F]` (module documentation).
fn lambda_of(u: &DVector<f64>, m: usize, contacts: &[Contact], mu: f64) -> Vec<f64> {
    let mut out: Vec<f64> = u.iter().take(m).copied().collect();
    let mut i = m;
    for contact in contacts {
        match contact {
            Contact::Point { .. } => {
                let (fx, fz) = (u[i], u[i + 1]);
                out.extend([mu * fz + fx, mu * fz - fx]);
            }
            Contact::Line { .. } => {
                let (n1, n2, fx) = (u[i], u[i + 1], u[i + 2]);
                out.extend([n1, n2, mu * (n1 + n2) + fx, mu * (n1 + n2) - fx]);
            }
        }
        i += contact.force_count();
    }
    out
}

/// The bounds of `Lambda`: `|tau_i| <= tau_max,i`, `E >= 0`.
fn lambda_bounds(model: &Model, contacts: &[Contact]) -> (Vec<f64>, Vec<f64>) {
    let e: usize = contacts.iter().map(|c| c.limit_count()).sum();
    let mut lo: Vec<f64> = model.actuators().iter().map(|a| -a.torque_limit).collect();
    let mut hi: Vec<f64> = model.actuators().iter().map(|a| a.torque_limit).collect();
    lo.extend(std::iter::repeat_n(0.0, e));
    hi.extend(std::iter::repeat_n(f64::INFINITY, e));
    (lo, hi)
}

/// A unit vector with its largest component positive.
fn normalised(v: DVector<f64>) -> DVector<f64> {
    let largest = v
        .iter()
        .fold(0.0_f64, |m, &x| if x.abs() > m.abs() { x } else { m });
    &v * (largest.signum() / v.norm())
}

/// The singular value decomposition of `A = [B J^T]` with what the rows need of it.
struct Decomposition {
    /// `U` and `V^T` of `A` padded with zeros to a square matrix.
    u: DMatrix<f64>,
    v_t: DMatrix<f64>,
    /// The singular values' indices, largest first.
    order: Vec<usize>,
    singular: DVector<f64>,
    rank: usize,
    rows: usize,
    columns: usize,
}

impl Decomposition {
    /// The decomposition of `a`, padded with zero rows or columns to a square matrix so that
    /// the null vectors of a wide `A` and the left null vectors of a tall one are among the
    /// singular vectors.
    fn new(a: &DMatrix<f64>) -> Decomposition {
        let (rows, columns) = a.shape();
        let n = rows.max(columns);
        let mut square = DMatrix::zeros(n, n);
        square.view_mut((0, 0), (rows, columns)).copy_from(a);
        let svd = square.svd(true, true);
        let singular = svd.singular_values.clone();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| singular[j].total_cmp(&singular[i]));
        let largest = singular[order[0]];
        let rank = order
            .iter()
            .filter(|&&i| singular[i] > RANK_TOL * largest)
            .count();
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            unreachable!("the decomposition was asked for U and V^T")
        };
        Decomposition {
            u,
            v_t,
            order,
            singular,
            rank,
            rows,
            columns,
        }
    }

    /// The minimum-norm least-squares solution `A^+ r`.
    fn solve(&self, r: &DVector<f64>) -> DVector<f64> {
        let mut x = DVector::zeros(self.columns);
        for &i in &self.order[..self.rank] {
            let y = self.u.column(i).rows(0, self.rows).dot(r) / self.singular[i];
            x += self.v_t.row(i).columns(0, self.columns).transpose() * y;
        }
        x
    }

    /// The null vector of `A` (unit, largest component positive) when it has exactly one.
    fn null(&self) -> Option<DVector<f64>> {
        (self.columns == self.rank + 1 && self.columns >= self.rows).then(|| {
            let i = self.order[self.rank];
            normalised(self.v_t.row(i).columns(0, self.columns).transpose())
        })
    }

    /// The left null vector `w` of `A` (`w^T A = 0`) when it has exactly one.
    fn left_null(&self) -> Option<DVector<f64>> {
        (self.rows == self.rank + 1 && self.rows >= self.columns).then(|| {
            let i = self.order[self.rank];
            normalised(self.u.column(i).rows(0, self.rows).into_owned())
        })
    }
}

/// The projected rows of `model` on `path` at `point` (module documentation), using `data`
/// for the dynamics.
///
/// Errors: [`GaitError::UnsupportedContacts`] when `A` leaves more than one internal force
/// free or more than one equation unactuated.
pub fn tree_rows(
    model: &Model,
    data: &mut Data,
    path: &TreePath,
    point: &TreePoint,
) -> Result<TreeRows, GaitError> {
    let contacts = &path.phases()[point.phase].contacts;
    model.path_dynamics(
        data,
        point.q.as_slice(),
        point.dq.as_slice(),
        point.ddq.as_slice(),
    );
    let (c, d, e) = data.path_terms();
    let (c, d, e) = (c.clone(), d.clone(), e.clone());
    let jacobian = contact_jacobian(model, data, contacts);
    let b = model.actuation_matrix();
    let (dof, m) = (model.dof(), b.ncols());
    let unknowns = m + jacobian.nrows();
    let mut a = DMatrix::zeros(dof, unknowns);
    a.columns_mut(0, m).copy_from(b);
    a.columns_mut(m, jacobian.nrows())
        .copy_from(&jacobian.transpose());
    let svd = Decomposition::new(&a);
    if unknowns > svd.rank + 1 || dof > svd.rank + 1 {
        return Err(GaitError::UnsupportedContacts {
            s: point.s,
            phase: point.phase,
            dof,
            unknowns,
            rank: svd.rank,
        });
    }
    let null_u = svd.null();
    let u = [
        svd.solve(&c),
        svd.solve(&d),
        svd.solve(&e),
        null_u.clone().unwrap_or_else(|| DVector::zeros(unknowns)),
    ];
    let mu = path.mu();
    let [mut rc, mut rd, mut re, rn] = u.clone().map(|v| lambda_of(&v, m, contacts, mu));
    let (mut lo, mut hi) = lambda_bounds(model, contacts);
    let mut null = null_u.map(|_| rn);
    let left_null = svd.left_null();
    let underactuated = left_null.is_some();
    if let Some(w) = left_null {
        rc.push(w.dot(&c));
        rd.push(w.dot(&d));
        re.push(w.dot(&e));
        lo.push(0.0);
        hi.push(0.0);
        if let Some(n) = null.as_mut() {
            n.push(0.0);
        }
    }
    Ok(TreeRows {
        c: rc,
        d: rd,
        e: re,
        null,
        lo,
        hi,
        underactuated,
        u,
    })
}
