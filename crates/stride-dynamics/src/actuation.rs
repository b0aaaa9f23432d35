//! The actuation matrix `B` of Eq. (5) for the six relative joint torques.

use nalgebra::SMatrix;

/// The 9x6 matrix `B` mapping the joint torques `tau = [stance ankle, stance knee, stance
/// hip, swing hip, swing knee, swing ankle]` to generalised forces (SPEC 2).
///
/// The torque at the joint between proximal link `i` (towards the stance foot) and distal
/// link `j` does virtual work `tau (dq_j - dq_i)`: its column has `-1` at row `i` and `+1` at
/// row `j`, for the pairs `(q1, q2), (q2, q3), (q3, q4), (q4, q5), (q5, q6), (q6, q7)`. The
/// rows of `x` and `z` are zero (internal torques exert no net force).
pub fn actuation_matrix() -> SMatrix<f64, 9, 6> {
    let mut b = SMatrix::<f64, 9, 6>::zeros();
    for k in 0..6 {
        b[(k, k)] = -1.0;
        b[(k + 1, k)] = 1.0;
    }
    b
}
