//! Inverse kinematics of a two-link leg (thigh and shin) from hip and ankle, with exact first
//! and second derivatives along the path.
//!
//! A link of absolute pitch `q` points from its proximal joint along `u(q) = (-sin q, -cos q)`
//! (docs/model.md), so the leg closes when `hip + l_th u(q_th) + l_sh u(q_sh) = ankle`. The branch
//! is the human one: the knee lies in front of the hip-ankle line, i.e. the knee flexion
//! `q_sh - q_th` is positive. Differentiating the closure equation once and twice in `s` gives
//! two 2x2 linear systems with the same matrix `[l_th u'(q_th), l_sh u'(q_sh)]`, whose
//! determinant `l_th l_sh sin(q_th - q_sh)` vanishes only for a straight knee.

use nalgebra::Vector2;

use crate::jet::{Jet, PointJet};

/// Unit vector of a link of absolute pitch `q`, from its proximal to its distal joint.
pub fn link_direction(q: f64) -> Vector2<f64> {
    Vector2::new(-q.sin(), -q.cos())
}

/// Absolute pitch angles of thigh and shin, each as a jet in `s`, with their sines and
/// cosines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegAngles {
    /// Thigh pitch `q_th`.
    pub thigh: Jet,
    /// Shin pitch `q_sh`.
    pub shin: Jet,
    /// `(sin q_th, cos q_th)`.
    pub thigh_sin_cos: (f64, f64),
    /// `(sin q_sh, cos q_sh)`.
    pub shin_sin_cos: (f64, f64),
}

/// The geometric failure of [`solve`]: the hip-ankle distance is outside
/// `[|l_th - l_sh|, l_th + l_sh]` (or the knee is exactly straight or folded, where the
/// derivatives do not exist).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    /// The hip-ankle distance, in m.
    pub distance: f64,
}

/// Solve the two-link leg for hip and ankle trajectories (knee in front of the hip-ankle
/// line) and differentiate the closure equation for the angles' first and second
/// derivatives.
pub fn solve(
    thigh: f64,
    shin: f64,
    hip: &PointJet,
    ankle: &PointJet,
) -> Result<LegAngles, Unreachable> {
    let r = ankle.minus(hip);
    let distance = r.value.norm();
    if !(distance < thigh + shin && distance > (thigh - shin).abs()) {
        return Err(Unreachable { distance });
    }
    // Direction of the hip-ankle line, r = L u(phi): sin phi = -r_x / L, cos phi = -r_z / L.
    let phi = (-r.value.x).atan2(-r.value.y);
    let (sin_phi, cos_phi) = (-r.value.x / distance, -r.value.y / distance);
    // Angle between thigh and the line (law of cosines); the knee goes in front, i.e. the
    // thigh is rotated towards negative pitch.
    let cos_hip = ((thigh * thigh + distance * distance - shin * shin) / (2.0 * thigh * distance))
        .clamp(-1.0, 1.0);
    let sin_hip = (1.0 - cos_hip * cos_hip).sqrt();
    let q_th = phi - cos_hip.acos();
    // sin and cos of q_th = phi - hip by the difference formulas, of q_sh from the direction
    // of the shin: no further trigonometric calls.
    let sin_th = sin_phi * cos_hip - cos_phi * sin_hip;
    let cos_th = cos_phi * cos_hip + sin_phi * sin_hip;
    let u_th = Vector2::new(-sin_th, -cos_th);
    let knee_to_ankle = r.value - thigh * u_th;
    let q_sh = (-knee_to_ankle.x).atan2(-knee_to_ankle.y);
    let u_sh = knee_to_ankle / knee_to_ankle.norm();
    let (sin_sh, cos_sh) = (-u_sh.x, -u_sh.y);

    // du/dq = (-cos q, sin q).
    let du_th = thigh * Vector2::new(-cos_th, sin_th);
    let du_sh = shin * Vector2::new(-cos_sh, sin_sh);
    let det = du_th.x * du_sh.y - du_th.y * du_sh.x;
    if det == 0.0 {
        return Err(Unreachable { distance });
    }
    let solve2 = |rhs: Vector2<f64>| {
        (
            (rhs.x * du_sh.y - rhs.y * du_sh.x) / det,
            (du_th.x * rhs.y - du_th.y * rhs.x) / det,
        )
    };
    let (d1_th, d1_sh) = solve2(r.d1);
    // u'' = -u: l u' q'' = r'' + l u q'^2 (summed over both links).
    let rhs2 = r.d2 + thigh * u_th * d1_th * d1_th + shin * u_sh * d1_sh * d1_sh;
    let (d2_th, d2_sh) = solve2(rhs2);
    Ok(LegAngles {
        thigh: Jet {
            value: q_th,
            d1: d1_th,
            d2: d2_th,
        },
        shin: Jet {
            value: q_sh,
            d1: d1_sh,
            d2: d2_sh,
        },
        thigh_sin_cos: (sin_th, cos_th),
        shin_sin_cos: (sin_sh, cos_sh),
    })
}
