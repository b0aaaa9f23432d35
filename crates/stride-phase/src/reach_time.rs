//! The step time of a reachability profile: `T = integral ds / sqrt(b)` over a continuous
//! profile rebuilt from the node values `b_i` and the mean accelerations `a_i` of the
//! intervals, second order in the interval length where the profile is smooth and exact for
//! a profile of constant accelerations with one switch inside an interval.
//!
//! On interval `i` (length `h`, `t = (s - s_i) / h`) the profile is either
//! - a **switch** (`b` piecewise linear, a kink at `t_k`): where the mean accelerations of
//!   the two neighbouring intervals differ by more than [`KINK`] times their own changes
//!   (`|a_{i+1} - a_{i-1}| > KINK (|a_{i-1} - a_{i-2}| + |a_{i+2} - a_{i+1}|)`), the lines
//!   of slope `2 a_{i-1}` through `b_i` and `2 a_{i+1}` through `b_{i+1}`, which meet at
//!   `t_k = (a_i - a_{i+1}) / (a_{i-1} - a_{i+1})` in `[0, 1]`;
//! - otherwise **smooth**: the parabola `b = b_i + (b_{i+1} - b_i - r) t + r t^2` through
//!   both nodes, with `r = h^2 a'` (`b'' = 2 a'`) and `h a'` the limited difference of the
//!   neighbours' mean accelerations (the monotonised central difference: zero where the
//!   one-sided differences `a_i - a_{i-1}`, `a_{i+1} - a_i` differ in sign, else the
//!   central one, at most twice either).
//!
//! Neighbours across a breakpoint (where the acceleration may jump) are not used. The
//! parabola's time is Gauss-Legendre quadrature ([`GAUSS_LEGENDRE_8`]) in `t` where `b`
//! changes by less than a factor 2 over the interval, and otherwise (next to rest, where
//! `1 / sqrt(b)` is singular) in `v = sqrt(b)`: with `b` increasing (the interval mirrored
//! if not) and `|r| <= (hi - lo) / 2` (so `b` is monotone), `dt = 2 v dv / b'(t)` and
//! `b'(t)^2 = q^2 + 4 r (v^2 - b_lo)`, `q = hi - lo - r`, so
//! `T_i = 2 h integral dv / sqrt(q^2 + 4 r (v^2 - b_lo))` over `[sqrt(lo), sqrt(hi)]`, a
//! smooth integrand even from rest. With `r = 0` both are the exact time of a linear `b`,
//! `2 h / (sqrt(b_i) + sqrt(b_{i+1}))`.

use crate::profile::{linear_b_time, GAUSS_LEGENDRE_8};

/// How much larger than the neighbours' own changes of acceleration the change across an
/// interval must be for the interval to hold a switch.
const KINK: f64 = 4.0;

/// Ratio of the lower to the higher end's `b` above which the quadrature is in `t`.
const T_QUADRATURE: f64 = 0.5;

/// A profile on a grid: nodes `s`, `b = sdot^2` at the nodes, the mean acceleration of each
/// interval, and the nodes where the acceleration may jump (breakpoints).
pub(crate) struct NodeProfile<'a> {
    pub s: &'a [f64],
    pub b: &'a [f64],
    pub a: &'a [f64],
    pub joints: &'a [bool],
}

impl NodeProfile<'_> {
    /// The mean acceleration of interval `i + k`, if it lies in the same segment as `i`.
    fn near(&self, i: usize, k: isize) -> Option<f64> {
        let j = i.checked_add_signed(k).filter(|&j| j < self.a.len())?;
        let (lo, hi) = (i.min(j), i.max(j));
        (!self.joints[lo + 1..=hi].iter().any(|&x| x)).then(|| self.a[j])
    }

    /// `T = integral ds / sqrt(b)` over the rebuilt profile.
    pub(crate) fn step_time(&self) -> f64 {
        (0..self.a.len()).map(|i| self.interval_time(i)).sum()
    }

    /// The shape of the profile over interval `i`.
    fn shape(&self, i: usize) -> Shape {
        let h = self.s[i + 1] - self.s[i];
        let before = self.near(i, -1);
        let after = self.near(i, 1);
        if let (Some(l), Some(r)) = (before, after) {
            let jump = r - l;
            let own = self.near(i, -2).map_or(0.0, |x| (l - x).abs())
                + self.near(i, 2).map_or(0.0, |x| (x - r).abs());
            if jump != 0.0 && jump.abs() > KINK * own {
                let tk = (self.a[i] - r) / (l - r);
                if (0.0..=1.0).contains(&tk) {
                    return Shape::Switch { tk, before: l };
                }
            }
        }
        Shape::Smooth {
            r: h * self.slope(i),
        }
    }

    /// `h a'` at the middle of interval `i`: the limited central difference
    /// ([`limited_difference`]) inside a segment, the one-sided difference of second order
    /// ([`one_sided`]) at its ends.
    fn slope(&self, i: usize) -> f64 {
        let a = self.a[i];
        match (self.near(i, -1), self.near(i, 1)) {
            (Some(l), Some(r)) => limited_difference(a - l, r - a),
            (None, Some(r)) => one_sided(r - a, self.near(i, 2).map(|x| x - r)),
            (Some(l), None) => one_sided(a - l, self.near(i, -2).map(|x| l - x)),
            (None, None) => 0.0,
        }
    }

    /// The time over interval `i`.
    fn interval_time(&self, i: usize) -> f64 {
        let (s0, s1, b0, b1) = (self.s[i], self.s[i + 1], self.b[i], self.b[i + 1]);
        let h = s1 - s0;
        match self.shape(i) {
            Shape::Switch { tk, before } => {
                let (sk, bk) = (s0 + tk * h, b0 + 2.0 * before * tk * h);
                linear_b_time(s0, b0, sk, bk) + linear_b_time(sk, bk, s1, b1)
            }
            Shape::Smooth { r } => parabola_time(h, b0, b1, r),
        }
    }

    /// The second difference `a_{i+1} - 2 a_i + a_{i-1}` of the mean accelerations, if
    /// both neighbours are in the segment of `i`.
    fn second_difference(&self, i: usize) -> Option<f64> {
        Some(self.near(i, 1)? - 2.0 * self.a[i] + self.near(i, -1)?)
    }

    /// The deferred corrections `(c_i, e_i)` of every interval: the mean acceleration
    /// exceeds the one at the middle by `c_i = h^2 a'' / 24`, and `b` at the middle exceeds
    /// the mean of the ends' by `e_i = -r_i / 4` (the parabola's); `h^2 a''` is the minmod
    /// of the second differences at `i - 1`, `i` and `i + 1` that lie in the segment (at
    /// its ends, `i + 2` or `i - 2` instead of the missing one; zero unless two exist and
    /// all agree in sign), and both are zero on an interval that holds a switch.
    pub(crate) fn corrections(&self) -> Vec<(f64, f64)> {
        (0..self.a.len())
            .map(|i| match self.shape(i) {
                Shape::Switch { .. } => (0.0, 0.0),
                Shape::Smooth { r } => {
                    let mut d: Vec<f64> = [-1, 0, 1]
                        .into_iter()
                        .filter_map(|k| self.near_difference(i, k))
                        .collect();
                    if d.len() == 2 {
                        d.extend(
                            [-2, 2]
                                .into_iter()
                                .filter_map(|k| self.near_difference(i, k)),
                        );
                    }
                    let c = if d.len() >= 2 { minmod(&d) } else { 0.0 } / 24.0;
                    (c, -0.25 * r)
                }
            })
            .collect()
    }

    /// The second difference at interval `i + k`, if that lies in the segment of `i`.
    fn near_difference(&self, i: usize, k: isize) -> Option<f64> {
        self.near(i, k)?;
        self.second_difference(i.checked_add_signed(k)?)
    }
}

/// The profile over one interval (module documentation).
enum Shape {
    /// Piecewise linear with a kink at `tk`, the slope `2 before` ahead of it.
    Switch { tk: f64, before: f64 },
    /// The parabola of coefficient `r`.
    Smooth { r: f64 },
}

/// The value of least magnitude of `d` if all have the same sign, else zero.
fn minmod(d: &[f64]) -> f64 {
    if d.iter().all(|&x| x > 0.0) || d.iter().all(|&x| x < 0.0) {
        d.iter()
            .copied()
            .fold(d[0], |m, x| if x.abs() < m.abs() { x } else { m })
    } else {
        0.0
    }
}

/// The monotonised central difference of the one-sided differences `m`, `p`: zero where
/// they differ in sign, else their mean, at most twice either.
fn limited_difference(m: f64, p: f64) -> f64 {
    if m * p > 0.0 {
        m.signum() * (0.5 * (m + p)).abs().min(2.0 * m.abs()).min(2.0 * p.abs())
    } else {
        0.0
    }
}

/// The difference at the end of a segment from the nearest one, `d0`, and the next, `d1`:
/// `(3 d0 - d1) / 2` (second order) between zero and `2 d0` where both have the same sign,
/// else `d0`.
fn one_sided(d0: f64, d1: Option<f64>) -> f64 {
    match d1 {
        Some(d1) if d0 * d1 > 0.0 => {
            let x = 1.5 * d0 - 0.5 * d1;
            if x * d0 <= 0.0 {
                0.0
            } else {
                d0.signum() * x.abs().min(2.0 * d0.abs())
            }
        }
        _ => d0,
    }
}

/// `h integral_0^1 dt / sqrt(b0 + (b1 - b0 - r) t + r t^2)` (see the module documentation).
fn parabola_time(h: f64, b0: f64, b1: f64, r: f64) -> f64 {
    let (b0, b1) = (b0.max(0.0), b1.max(0.0));
    let (lo, hi) = (b0.min(b1), b0.max(b1));
    if h == 0.0 || hi <= 0.0 || !r.is_finite() {
        return linear_b_time(0.0, b0, h, b1);
    }
    if lo >= T_QUADRATURE * hi {
        let q = b1 - b0 - r;
        let mut sum = 0.0;
        for (u, w) in GAUSS_LEGENDRE_8 {
            let b = b0 + (q + r * u) * u;
            if b <= 0.0 {
                return linear_b_time(0.0, b0, h, b1);
            }
            sum += w / b.sqrt();
        }
        return h * sum;
    }
    let r = r.clamp(-0.5 * (hi - lo), 0.5 * (hi - lo));
    let q = hi - lo - r;
    let (v0, v1) = (lo.sqrt(), hi.sqrt());
    let mut sum = 0.0;
    for (u, w) in GAUSS_LEGENDRE_8 {
        let v = v0 + (v1 - v0) * u;
        sum += w / (q * q + 4.0 * r * (v * v - lo)).sqrt();
    }
    2.0 * h * (v1 - v0) * sum
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The parabola's time against closed forms of `integral ds / sqrt(b)` (`asin`): from
    /// rest (quadrature in `v`) and slowly varying (in `t`); a linear `b` against the exact
    /// formula.
    #[test]
    fn parabola_time_against_closed_forms() {
        let c: f64 = 3.0;
        // b(s) = c s (2 - s) from rest over s in [0, 0.1]: with t = s / 0.1,
        // b = c (0.2 t - 0.01 t^2), and integral ds / sqrt(c s (2 - s)) =
        // (asin(s - 1) - asin(-1)) / sqrt(c).
        let exact = ((-0.9f64).asin() + std::f64::consts::FRAC_PI_2) / c.sqrt();
        let t = parabola_time(0.1, 0.0, c * 0.19, -0.01 * c);
        assert!((t - exact).abs() < 1e-13 * exact, "{t} vs {exact}");
        let lin = parabola_time(0.3, 1.0, 1.7, 0.0);
        assert!((lin - linear_b_time(0.0, 1.0, 0.3, 1.7)).abs() < 1e-15);
        // A slowly varying parabola, quadrature in t: b = 2 + t - 0.5 t^2 over [0, 1].
        let slow = parabola_time(1.0, 2.0, 2.5, -0.5);
        let reference = {
            // integral dt / sqrt(2 + t - t^2 / 2), by the asin closed form.
            let (a, bq, cq): (f64, f64, f64) = (-0.5, 1.0, 2.0);
            let disc = (bq * bq - 4.0 * a * cq).sqrt();
            let f = |t: f64| -((2.0 * a * t + bq) / disc).asin() / (-a).sqrt();
            f(1.0) - f(0.0)
        };
        assert!((slow - reference).abs() < 1e-13, "{slow} vs {reference}");
    }
}
