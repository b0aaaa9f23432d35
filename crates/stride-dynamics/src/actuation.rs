//! The actuation matrix `B` of Eq. (5) for the six relative joint torques.

use nalgebra::{SMatrix, SVector};

/// The 9x6 matrix `B` mapping the joint torques `tau = [stance ankle, stance knee, stance
/// hip, swing hip, swing knee, swing ankle]` to generalised forces (docs/model.md).
///
/// The torque at the joint between proximal link `i` (towards the stance foot) and distal
/// link `j` does virtual work `tau (dq_j - dq_i)`: its column has `-1` at row `i` and `+1` at
/// row `j`, for the pairs `(q1, q2), (q2, q3), (q3, q4), (q4, q5), (q5, q6), (q6, q7)`. The
/// rows of `x` and `z` are zero (internal torques exert no net force).
#[inline]
pub fn actuation_matrix() -> SMatrix<f64, 9, 6> {
    let mut b = SMatrix::<f64, 9, 6>::zeros();
    for k in 0..6 {
        b[(k, k)] = -1.0;
        b[(k + 1, k)] = 1.0;
    }
    b
}

/// The left null space of [`actuation_matrix`]: the 3x9 matrix `W` with `W B = 0`, rows
/// "sum of the seven angle rows", "`x` row" and "`z` row". Internal torques do no net work on
/// a common rotation of all links and exert no net force, so `W (B tau + J^T F) = W J^T F`:
/// these three equations of Eq 5 involve the contact forces only.
pub fn torque_free_rows() -> SMatrix<f64, 3, 9> {
    let mut w = SMatrix::<f64, 3, 9>::zeros();
    for i in 0..7 {
        w[(0, i)] = 1.0;
    }
    w[(1, 7)] = 1.0;
    w[(2, 8)] = 1.0;
    w
}

/// `W r` for the rows `W` of [`torque_free_rows`]: the sum of the seven angle entries of `r`,
/// its `x` entry and its `z` entry.
#[inline]
pub fn torque_free(r: &SVector<f64, 9>) -> SVector<f64, 3> {
    SVector::<f64, 3>::new(r.fixed_rows::<7>(0).sum(), r[7], r[8])
}

/// The torques `tau` with `B tau = r` for a generalised force `r` in the range of `B`
/// ([`torque_free`]`(r) = 0`): row `k` of `B tau` is `tau_{k-1} - tau_k` (with
/// `tau_{-1} = 0`), so `tau_k = -(r_0 + ... + r_k)` for `k = 0 .. 5`. The last angle row and
/// the `(x, z)` rows hold by the assumption on `r` and are not used.
#[inline]
pub fn torques_for(r: &SVector<f64, 9>) -> SVector<f64, 6> {
    let mut tau = SVector::<f64, 6>::zeros();
    let mut sum = 0.0;
    for k in 0..6 {
        sum += r[k];
        tau[k] = -sum;
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_free_rows_annihilate_b() {
        assert_eq!(
            torque_free_rows() * actuation_matrix(),
            SMatrix::<f64, 3, 6>::zeros()
        );
        // Rank 3: the rows are independent (disjoint supports).
        assert_eq!(torque_free_rows().rank(0.0), 3);
    }

    #[test]
    fn torque_free_applies_the_rows() {
        let r = SVector::<f64, 9>::from_fn(|i, _| (i * i) as f64 - 3.0);
        assert_eq!(torque_free(&r), torque_free_rows() * r);
    }

    #[test]
    fn torques_for_inverts_b_on_its_range() {
        let tau = SVector::<f64, 6>::from_column_slice(&[1.5, -2.0, 0.25, 7.0, -3.5, 0.5]);
        let r = actuation_matrix() * tau;
        assert_eq!(torques_for(&r), tau);
    }
}
