//! The minimum-time profile of one step: the lower envelope of the start branch, the
//! switching curve and the end branch (Step 6), sampled at the nodes of its branches, with
//! the switch points and the step time `T = integral ds / sdot`.

use serde::{Deserialize, Serialize};
use stride_polygon::Source;

use crate::branch::{Branch, Control};
use crate::envelope::Piece;

/// A switch of the profile between extremal accelerations (`a_max`, `a_min`, or following
/// the speed limit on an arc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SwitchPoint {
    /// Path parameter.
    pub s: f64,
    /// `sdot` there.
    pub sdot: f64,
}

/// A sample of the profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSample {
    /// Time since the start of the step.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// `b = sdot^2`.
    pub b: f64,
    /// `sdot`.
    pub sdot: f64,
    /// `a = sddot` (at a switch or a breakpoint the profile has a sample with each value).
    pub a: f64,
    /// Which acceleration the profile applies here.
    pub control: Control,
    /// The constraint saturated (at an interpolated point: that of the nearest node).
    pub saturated: Source,
}

/// The time to go from `(s0, b0)` to `(s1, b1)` if `b` is linear in `s` (constant `a`):
/// `integral ds / sqrt(b) = 2 (s1 - s0) / (sqrt(b0) + sqrt(b1))`, exact from rest.
pub fn linear_b_time(s0: f64, b0: f64, s1: f64, b1: f64) -> f64 {
    let ds = s1 - s0;
    if ds == 0.0 {
        return 0.0;
    }
    let den = b0.max(0.0).sqrt() + b1.max(0.0).sqrt();
    if den == 0.0 {
        f64::INFINITY
    } else {
        2.0 * ds.abs() / den
    }
}

/// Ends below this fraction of the other end's `b` count as at rest.
const REST: f64 = 1.0e-9;

/// Gauss-Legendre nodes and weights of order 8 on `[0, 1]` (exact for polynomials of degree
/// 15), used for the step time along a branch.
#[allow(clippy::excessive_precision)]
pub const GAUSS_LEGENDRE_8: [(f64, f64); 8] = [
    (0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
    (0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (0.408_282_678_752_175_1, 0.181_341_891_689_180_99),
    (0.591_717_321_247_824_9, 0.181_341_891_689_180_99),
    (0.762_766_204_958_164_5, 0.156_853_322_938_943_64),
    (0.898_333_238_706_813_4, 0.111_190_517_226_687_24),
    (0.980_144_928_248_768_2, 0.050_614_268_145_188_13),
];

/// The time from `(s0, b0)` to `(s1, b1)` along `br`.
///
/// Where `b > 0` at both ends: Richardson extrapolation of [`linear_b_time`] over the whole
/// interval and over its two halves (with the branch's Hermite value at the middle),
/// `(4 T_halves - T_whole) / 3`, exact for constant `a` and fourth order otherwise. Where
/// one end is at rest the integrand `1 / sqrt(b)` is singular there; with
/// `s = s_rest + (s_other - s_rest) u^2` it becomes smooth and Gauss-Legendre quadrature of
/// the Hermite interpolant is used instead.
fn interval_time(br: &Branch, s0: f64, b0: f64, s1: f64, b1: f64) -> f64 {
    let whole = linear_b_time(s0, b0, s1, b1);
    if s1 == s0 {
        return 0.0;
    }
    let (lo, hi) = (b0.min(b1), b0.max(b1));
    if lo <= REST * hi {
        let (rest, other) = if b0 <= b1 { (s0, s1) } else { (s1, s0) };
        let d = other - rest;
        let mut t = 0.0;
        for (u, w) in GAUSS_LEGENDRE_8 {
            let b = br.value_at(rest + d * u * u).map_or(f64::NAN, |v| v.0);
            t += w * 2.0 * u / b.max(0.0).sqrt();
        }
        return if t.is_finite() { t * d.abs() } else { whole };
    }
    let sm = 0.5 * (s0 + s1);
    let Some((bm, _)) = br.value_at(sm) else {
        return whole;
    };
    let halves = linear_b_time(s0, b0, sm, bm) + linear_b_time(sm, bm, s1, b1);
    if !(whole.is_finite() && halves.is_finite()) {
        return halves;
    }
    (4.0 * halves - whole) / 3.0
}

/// The samples, the switch points and the step time of the envelope `pieces` of `branches`
/// (the time over each interval between samples by `interval_time`).
pub(crate) fn build(
    branches: &[Branch],
    pieces: &[Piece],
) -> (Vec<ProfileSample>, Vec<SwitchPoint>, f64) {
    let mut samples: Vec<ProfileSample> = Vec::new();
    let mut switches = Vec::new();
    let mut t = 0.0;
    let mut previous: Option<(usize, Control)> = None;
    for piece in pieces {
        let br = &branches[piece.branch];
        let mut points: Vec<(f64, f64, f64, Source)> = Vec::new();
        let at = |s: f64| {
            let (b, db) = br.value_at(s).unwrap_or((f64::NAN, f64::NAN));
            let src = br
                .nearest_node(s)
                .map_or(Source::NonNegativeSpeed, |n| n.source);
            (s, b, db, src)
        };
        points.push(at(piece.s0));
        points.extend(
            br.nodes
                .iter()
                .filter(|n| n.s > piece.s0 && n.s < piece.s1)
                .map(|n| (n.s, n.b, 2.0 * n.a, n.source)),
        );
        points.push(at(piece.s1));
        if let Some((_, control)) = previous {
            if control != br.control {
                switches.push(SwitchPoint {
                    s: piece.s0,
                    sdot: points[0].1.max(0.0).sqrt(),
                });
            }
        }
        if let Some(last) = samples.last() {
            t += linear_b_time(last.s, last.b, points[0].0, points[0].1);
        }
        for (k, &(s, b, db, src)) in points.iter().enumerate() {
            if k > 0 {
                let (s0, b0) = (points[k - 1].0, points[k - 1].1);
                t += interval_time(br, s0, b0, s, b);
            }
            samples.push(ProfileSample {
                t,
                s,
                b,
                sdot: b.max(0.0).sqrt(),
                a: 0.5 * db,
                control: br.control,
                saturated: src,
            });
        }
        previous = Some((piece.branch, br.control));
    }
    (samples, switches, t)
}
