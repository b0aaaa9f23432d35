//! Dense output of a profile in the `(s, b = sdot^2)` plane: between consecutive knots
//! `(s, b, a)` the solver's own cubic Hermite interpolant of `b(s)` with slopes
//! `db/ds = 2 a` (how a branch is represented between its nodes, fourth-order accurate for
//! RK4 nodes), the time `t(s) = integral ds / sdot` along it, its inverse `s(t)`, and the
//! profile resampled at a fixed time step.

use crate::branch::{hermite, hermite_unit};
use crate::profile::{ProfileSample, GAUSS_LEGENDRE_8};
use crate::root::illinois;
use crate::solver::MinimumTimeProfile;

/// An end of an interval whose `b` is at most this fraction of the other end's counts as
/// at rest ([`HermiteInterval::time`]).
const REST: f64 = 1.0e-12;

/// Most samples [`DenseProfile::resample`] returns.
pub const MAX_RESAMPLED: usize = 10_000_000;

/// A point of a profile: `s`, `b = sdot^2` and `a = sddot = (db/ds) / 2` there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// Path parameter.
    pub s: f64,
    /// `b = sdot^2`.
    pub b: f64,
    /// `a = sddot`.
    pub a: f64,
}

impl Knot {
    /// The knot `(s, b, a)`.
    pub fn new(s: f64, b: f64, a: f64) -> Knot {
        Knot { s, b, a }
    }

    /// `sdot = sqrt(b)` (0 where `b` is negative by round-off).
    pub fn sdot(&self) -> f64 {
        self.b.max(0.0).sqrt()
    }
}

/// The profile between two knots `p` and `q` (`p.s <= q.s`): the cubic Hermite interpolant
///
/// ```text
/// b(s) = h00(u) b_p + h10(u) h 2 a_p + h01(u) b_q + h11(u) h 2 a_q,
/// u = (s - s_p) / h,  h = s_q - s_p,
/// h00 = 2u^3 - 3u^2 + 1,  h10 = u^3 - 2u^2 + u,  h01 = -2u^3 + 3u^2,  h11 = u^3 - u^2,
/// ```
///
/// the one cubic with the knots' values and slopes `b' = 2 a` (so it reproduces every
/// cubic `b(s)` exactly), and `a(s) = b'(s) / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HermiteInterval {
    /// The left knot.
    pub from: Knot,
    /// The right knot.
    pub to: Knot,
}

impl HermiteInterval {
    /// The interval from `from` to `to`.
    pub fn new(from: Knot, to: Knot) -> HermiteInterval {
        HermiteInterval { from, to }
    }

    /// `b` and `a = b' / 2` of the interpolant at `s` (the left knot's if the interval has
    /// no length).
    pub fn at(&self, s: f64) -> Knot {
        let (p, q) = (self.from, self.to);
        let (b, db) = hermite(p.s, p.b, 2.0 * p.a, q.s, q.b, 2.0 * q.a, s);
        Knot::new(s, b, 0.5 * db)
    }

    /// The time `integral_{s_p}^{s_q} ds / sqrt(b(s))` along the interpolant by 8-point
    /// Gauss-Legendre quadrature (`b` clamped at 0). Where one end is at rest (its `b` at
    /// most `1e-12` of the other's) the integrand is singular there, and the substitution
    /// `s = s_rest + (s_other - s_rest) u^2`, `ds / sqrt(b) = 2 u |s_other - s_rest| du /
    /// sqrt(b)`, makes it smooth first: exact for `b` linear from rest (constant `a`),
    /// `t = sqrt(2 (s_q - s_p) / a)`.
    pub fn time(&self) -> f64 {
        let (p, q) = (self.from, self.to);
        match self.rest() {
            Some(Rest::From) => self.rest_integral(p.s, q.s),
            Some(Rest::To) => self.rest_integral(q.s, p.s),
            None => self.quadrature(p.s, q.s),
        }
    }

    /// The time from the left knot to `s` along the interpolant ([`Self::time`] up to `s`;
    /// 0 before the interval, the whole interval's time after it).
    pub fn time_to(&self, s: f64) -> f64 {
        let (p, q) = (self.from, self.to);
        if s <= p.s {
            return 0.0;
        }
        if s >= q.s {
            return self.time();
        }
        match self.rest() {
            Some(Rest::From) => self.near_rest(Rest::From, s - p.s),
            Some(Rest::To) => self.time() - self.near_rest(Rest::To, q.s - s),
            None => self.quadrature(p.s, s),
        }
    }

    /// Which end is at rest, if one is.
    fn rest(&self) -> Option<Rest> {
        let (p, q) = (self.from, self.to);
        let (lo, hi) = (p.b.min(q.b), p.b.max(q.b));
        (lo <= REST * hi).then_some(if p.b <= q.b { Rest::From } else { Rest::To })
    }

    /// `b` at `s`, clamped at 0.
    fn b_at(&self, s: f64) -> f64 {
        self.at(s).b.max(0.0)
    }

    /// `integral ds / sqrt(b)` between `rest` (where `b` vanishes) and `other`, with
    /// `s = rest + (other - rest) u^2`.
    fn rest_integral(&self, rest: f64, other: f64) -> f64 {
        let d = other - rest;
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(u, w)| w * 2.0 * u / self.b_at(rest + d * u * u).sqrt())
            .sum::<f64>()
            * d.abs()
    }

    /// `integral ds / sqrt(b)` over the `distance` next to the knot at rest `end`, with
    /// `s = s_end +- distance u^2` and `b` evaluated at that offset from the knot (not at a
    /// rounded `s`, whose error relative to a short `distance` would be large).
    fn near_rest(&self, end: Rest, distance: f64) -> f64 {
        let (p, q) = (self.from, self.to);
        let h = q.s - p.s;
        let b = |offset: f64| {
            let (b, _) = match end {
                Rest::From => hermite_unit(offset / h, h, (p.b, 2.0 * p.a), (q.b, 2.0 * q.a)),
                Rest::To => hermite_unit(offset / h, -h, (q.b, 2.0 * q.a), (p.b, 2.0 * p.a)),
            };
            b.max(0.0)
        };
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(u, w)| w * 2.0 * u / b(distance * u * u).sqrt())
            .sum::<f64>()
            * distance
    }

    /// `integral_{s0}^{s1} ds / sqrt(b)` where `b` is bounded away from 0.
    fn quadrature(&self, s0: f64, s1: f64) -> f64 {
        let h = s1 - s0;
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(u, w)| w / self.b_at(s0 + h * u).sqrt())
            .sum::<f64>()
            * h
    }
}

/// The end of an interval at rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rest {
    From,
    To,
}

/// Why a [`DenseProfile`] cannot be built or resampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DenseError {
    /// No knots.
    #[error("a dense profile needs at least one knot")]
    NoKnots,
    /// A knot with a non-finite `s`, `b` or `a`.
    #[error("knot {index} is not finite")]
    NonFinite {
        /// Its index.
        index: usize,
    },
    /// A knot before the one preceding it.
    #[error("knot {index} lies before the one preceding it (s must not decrease)")]
    Decreasing {
        /// Its index.
        index: usize,
    },
    /// The time to cross an interval is not finite: the speed vanishes on it (more than at
    /// one end).
    #[error("the speed vanishes on an interval ending at s = {s}")]
    Stationary {
        /// The right end of the interval.
        s: f64,
    },
    /// A time step that is not positive and finite.
    #[error("the time step must be positive and finite, got {dt}")]
    InvalidTimeStep {
        /// The step given.
        dt: f64,
    },
    /// More samples than [`MAX_RESAMPLED`] at the time step given.
    #[error("resampling at dt = {dt} would give more than {MAX_RESAMPLED} samples")]
    TooManySamples {
        /// The step given.
        dt: f64,
    },
}

/// A sample of a [`DenseProfile`] at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseSample {
    /// Time since the first knot.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// `b = sdot^2`.
    pub b: f64,
    /// `sdot`.
    pub sdot: f64,
    /// `sddot`.
    pub sddot: f64,
}

/// A profile through knots `(s, b, a)` in non-decreasing `s`, with its values at any `s`
/// between them by the [`HermiteInterval`] of each two consecutive knots:
///
/// - `b(s)`, `sdot(s) = sqrt(b(s))` and `sddot(s) = b'(s) / 2` of the interpolant;
/// - `t(s) = t_k + integral_{s_k}^{s} ds / sqrt(b)` ([`HermiteInterval::time_to`]), with
///   `t_0 = 0` and `t_{k+1} = t_k + ` [`HermiteInterval::time`];
/// - `s(t)`, the inverse of the increasing `t(s)`, by a bracketed secant search;
/// - the profile at `t = 0, dt, 2 dt, ...` ([`DenseProfile::resample`]).
///
/// Two knots at the same `s` (a switch of the control, a breakpoint) split the profile
/// there: `b` is continuous, `a` may jump, and the value at that `s` is the one after it
/// (except at the last knot). From a solved profile: [`MinimumTimeProfile::dense`]. Its
/// times are those of this quadrature, which may differ from [`ProfileSample::t`] (the
/// solver's Richardson-extrapolated step time) by the error of either (both fourth order in
/// the step, exact for constant `a`).
///
/// ```
/// use std::convert::Infallible;
/// use stride_phase::fields::FnField;
/// use stride_phase::prelude::*;
///
/// // A point mass from rest to rest over s in [0, 1] with |sddot| <= 2: b(s) = 2 a s up to
/// // s = 1/2, t(s) = sqrt(2 s / a) there, T = 2 sqrt(1 / a).
/// let field = FnField::new(|_s: f64, _side: Side| {
///     Ok::<_, Infallible>(SerialRows {
///         c: vec![1.0], d: vec![0.0], e: vec![0.0], lo: vec![-2.0], hi: vec![2.0],
///     })
/// });
/// let plane = solve(&field, &NiOptions::default().with_boundary(Boundary::RestToRest))?;
/// let Outcome::Feasible(profile) = plane.outcome else { panic!("infeasible") };
/// let dense = profile.dense()?;
/// let a = 2.0;
/// for s in [0.1, 0.25, 0.4] {
///     assert!((dense.b(s).unwrap() - 2.0 * a * s).abs() < 1e-12);
///     assert!((dense.sddot(s).unwrap() - a).abs() < 1e-12);
///     assert!((dense.t(s).unwrap() - (2.0 * s / a).sqrt()).abs() < 1e-10);
/// }
/// assert!((dense.duration() - 2.0 / a.sqrt()).abs() < 1e-10);
/// // s(t) = a t^2 / 2 while accelerating.
/// assert!((dense.s_at(0.5).unwrap() - 0.25).abs() < 1e-10);
/// let samples = dense.resample(0.01)?;
/// assert_eq!(samples.len(), 143); // t = 0, 0.01, ..., 1.41 and T = 1.41421...
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DenseProfile {
    knots: Vec<Knot>,
    times: Vec<f64>,
}

impl DenseProfile {
    /// The profile through `knots` (at least one, finite, in non-decreasing `s`), with the
    /// time at each knot; [`DenseError::Stationary`] where the time to cross an interval is
    /// not finite.
    pub fn new(knots: Vec<Knot>) -> Result<DenseProfile, DenseError> {
        if knots.is_empty() {
            return Err(DenseError::NoKnots);
        }
        if let Some(index) = knots
            .iter()
            .position(|k| !(k.s.is_finite() && k.b.is_finite() && k.a.is_finite()))
        {
            return Err(DenseError::NonFinite { index });
        }
        if let Some(index) = (1..knots.len()).find(|&k| knots[k].s < knots[k - 1].s) {
            return Err(DenseError::Decreasing { index });
        }
        let mut times = Vec::with_capacity(knots.len());
        let mut t = 0.0;
        for k in 0..knots.len() {
            if k > 0 && knots[k].s > knots[k - 1].s {
                t += HermiteInterval::new(knots[k - 1], knots[k]).time();
            }
            if !t.is_finite() {
                return Err(DenseError::Stationary { s: knots[k].s });
            }
            times.push(t);
        }
        Ok(DenseProfile { knots, times })
    }

    /// The profile through the samples of a solved profile (their `s`, `b` and `a`).
    pub fn from_samples(samples: &[ProfileSample]) -> Result<DenseProfile, DenseError> {
        DenseProfile::new(samples.iter().map(|p| Knot::new(p.s, p.b, p.a)).collect())
    }

    /// The knots.
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// The time at each knot (`t_k` above; 0 at the first).
    pub fn knot_times(&self) -> &[f64] {
        &self.times
    }

    /// The time from the first knot to the last.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// The interval of `s` the knots cover.
    pub fn s_range(&self) -> (f64, f64) {
        match (self.knots.first(), self.knots.last()) {
            (Some(f), Some(l)) => (f.s, l.s),
            _ => (f64::NAN, f64::NAN),
        }
    }

    /// The index `k` of the interval `k - 1 .. k` that holds `s` (the later one at a knot),
    /// `None` outside the knots or for a single knot.
    fn interval_of(&self, s: f64) -> Option<usize> {
        let (lo, hi) = self.s_range();
        let n = self.knots.len();
        if !(s >= lo && s <= hi) || n < 2 {
            return None;
        }
        Some(self.knots.partition_point(|k| k.s <= s).clamp(1, n - 1))
    }

    /// The interval `k - 1 .. k`.
    fn interval(&self, k: usize) -> HermiteInterval {
        HermiteInterval::new(self.knots[k - 1], self.knots[k])
    }

    /// `s`, `b` and `a` at `s`; `None` outside the knots.
    pub fn at(&self, s: f64) -> Option<Knot> {
        if self.knots.len() == 1 {
            return (s == self.knots[0].s).then_some(self.knots[0]);
        }
        let k = self.interval_of(s)?;
        let (p, q) = (self.knots[k - 1], self.knots[k]);
        Some(if q.s == p.s {
            q
        } else {
            self.interval(k).at(s)
        })
    }

    /// `b = sdot^2` at `s`.
    pub fn b(&self, s: f64) -> Option<f64> {
        self.at(s).map(|k| k.b)
    }

    /// `sdot` at `s`.
    pub fn sdot(&self, s: f64) -> Option<f64> {
        self.at(s).map(|k| k.sdot())
    }

    /// `sddot` at `s`.
    pub fn sddot(&self, s: f64) -> Option<f64> {
        self.at(s).map(|k| k.a)
    }

    /// The time at `s`.
    pub fn t(&self, s: f64) -> Option<f64> {
        if self.knots.len() == 1 {
            return (s == self.knots[0].s).then_some(0.0);
        }
        let k = self.interval_of(s)?;
        Some(self.times[k - 1] + self.interval(k).time_to(s))
    }

    /// The `s` reached at time `t` (in `[0, duration]`), the root of `t(s) = t` to
    /// round-off; `None` outside.
    pub fn s_at(&self, t: f64) -> Option<f64> {
        if !(t >= 0.0 && t <= self.duration()) {
            return None;
        }
        // The first knot at or after `t`: the interval before it has positive duration.
        let k = self.times.partition_point(|&x| x < t);
        if k == 0 {
            return Some(self.knots[0].s);
        }
        let interval = self.interval(k);
        let (s0, s1) = (interval.from.s, interval.to.s);
        let target = t - self.times[k - 1];
        let g = |s: f64| Some(interval.time_to(s) - target);
        let g1 = interval.time() - target;
        if g1 <= 0.0 {
            return Some(s1);
        }
        let tol = 4.0 * f64::EPSILON * (1.0 + s0.abs().max(s1.abs()));
        let bracket = illinois(g, (s0, -target), (s1, g1), tol, 200);
        Some(0.5 * (bracket.neg + bracket.pos))
    }

    /// The profile at `t = 0, dt, 2 dt, ...` up to the duration, and at the duration itself
    /// unless the last multiple of `dt` is within `1e-9 dt` of it.
    pub fn resample(&self, dt: f64) -> Result<Vec<DenseSample>, DenseError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(DenseError::InvalidTimeStep { dt });
        }
        let duration = self.duration();
        let steps = (duration / dt).floor();
        if steps >= MAX_RESAMPLED as f64 {
            return Err(DenseError::TooManySamples { dt });
        }
        let steps = steps as usize;
        let mut times: Vec<f64> = (0..=steps).map(|j| j as f64 * dt).collect();
        if duration - steps as f64 * dt > 1.0e-9 * dt {
            times.push(duration);
        }
        Ok(times
            .into_iter()
            .filter_map(|t| {
                let knot = self.at(self.s_at(t)?)?;
                Some(DenseSample {
                    t,
                    s: knot.s,
                    b: knot.b,
                    sdot: knot.sdot(),
                    sddot: knot.a,
                })
            })
            .collect())
    }
}

impl MinimumTimeProfile {
    /// The dense output of this profile: [`DenseProfile::from_samples`] of its samples.
    pub fn dense(&self) -> Result<DenseProfile, DenseError> {
        DenseProfile::from_samples(&self.samples)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Knots of `b(s) = b(s)` with `a = b'(s) / 2` at `ss`.
    fn knots(b: impl Fn(f64) -> f64, db: impl Fn(f64) -> f64, ss: &[f64]) -> Vec<Knot> {
        ss.iter()
            .map(|&s| Knot::new(s, b(s), 0.5 * db(s)))
            .collect()
    }

    #[test]
    fn the_interpolant_reproduces_cubics() {
        let b = |s: f64| 1.0 + 2.0 * s - 3.0 * s * s + 2.5 * s * s * s;
        let db = |s: f64| 2.0 - 6.0 * s + 7.5 * s * s;
        let dense = DenseProfile::new(knots(b, db, &[0.0, 0.3, 0.35, 1.0])).unwrap();
        for s in [0.0, 0.1, 0.3, 0.32, 0.6, 0.99, 1.0] {
            let k = dense.at(s).unwrap();
            assert!((k.b - b(s)).abs() < 1e-14, "s = {s}");
            assert!((k.a - 0.5 * db(s)).abs() < 1e-13, "s = {s}");
        }
        assert_eq!(dense.at(1.01), None);
        assert_eq!(dense.t(-0.01), None);
    }

    #[test]
    fn constant_acceleration_from_rest_is_exact() {
        // b(s) = 2 a s, t(s) = sqrt(2 s / a), s(t) = a t^2 / 2.
        let a = 1.7;
        let dense =
            DenseProfile::new(vec![Knot::new(0.0, 0.0, a), Knot::new(0.8, 1.6 * a, a)]).unwrap();
        for s in [0.0, 1e-9, 0.05, 0.4, 0.8] {
            assert!((dense.b(s).unwrap() - 2.0 * a * s).abs() < 1e-15);
            assert!((dense.sddot(s).unwrap() - a).abs() < 1e-15);
            let t = (2.0 * s / a).sqrt();
            assert!((dense.t(s).unwrap() - t).abs() < 1e-15, "s = {s}");
            assert!((dense.s_at(t).unwrap() - s).abs() < 1e-15, "s = {s}");
        }
        assert!((dense.duration() - (1.6 / a).sqrt()).abs() < 1e-15);
        assert_eq!(dense.s_at(dense.duration() * 1.001), None);
    }

    #[test]
    fn braking_to_rest_is_exact() {
        // b(s) = 2 a (1 - s) on [0.5, 1]: t(s) = T - sqrt(2 (1 - s) / a).
        let a = 0.5;
        let dense =
            DenseProfile::new(vec![Knot::new(0.5, a, -a), Knot::new(1.0, 0.0, -a)]).unwrap();
        // The quadrature nodes `s = 1 - d u^2` next to the rest end are rounded to 1e-16
        // absolute, 5e-13 relative to the distance `1 - s = 2e-4` from the first node to
        // rest, and the Hermite form sums terms of size `b_p` to a small `b` there: the time
        // is exact to about 1e-14 (1.5e-14 measured), not to the last bit.
        let total = (1.0 / a).sqrt();
        let error = (dense.duration() - total).abs();
        assert!(error < 1e-13, "T off by {error:e}");
        for s in [0.5, 0.6, 0.9, 0.999_999, 1.0] {
            let t = total - (2.0 * (1.0 - s) / a).sqrt();
            let error = (dense.t(s).unwrap() - t).abs();
            assert!(error < 1e-13, "s = {s}: t off by {error:e}");
        }
    }

    #[test]
    fn constant_speed_and_resampling() {
        // b = 4: sdot = 2, t(s) = s / 2, s(t) = 2 t; a switch of the control at 0.5.
        let dense = DenseProfile::new(vec![
            Knot::new(0.0, 4.0, 0.0),
            Knot::new(0.5, 4.0, 0.0),
            Knot::new(0.5, 4.0, 0.0),
            Knot::new(1.0, 4.0, 0.0),
        ])
        .unwrap();
        assert_eq!(dense.knot_times()[1], dense.knot_times()[2]);
        let samples = dense.resample(0.03).unwrap();
        // t = 0, 0.03, ..., 0.48 and T = 0.5.
        assert_eq!(samples.len(), 18);
        for x in &samples {
            assert!((x.s - 2.0 * x.t).abs() < 1e-14 && (x.sdot - 2.0).abs() < 1e-15);
        }
        assert_eq!(samples.last().map(|x| x.t), Some(0.5));
        assert_eq!(
            dense.resample(0.0),
            Err(DenseError::InvalidTimeStep { dt: 0.0 })
        );
    }

    #[test]
    fn invalid_knots_are_refused() {
        assert_eq!(DenseProfile::new(vec![]), Err(DenseError::NoKnots));
        let k = |s: f64, b: f64| Knot::new(s, b, 0.0);
        assert_eq!(
            DenseProfile::new(vec![k(0.0, 1.0), k(f64::NAN, 1.0)]),
            Err(DenseError::NonFinite { index: 1 })
        );
        assert_eq!(
            DenseProfile::new(vec![k(0.5, 1.0), k(0.4, 1.0)]),
            Err(DenseError::Decreasing { index: 1 })
        );
        assert_eq!(
            DenseProfile::new(vec![k(0.0, 0.0), k(0.5, 0.0)]),
            Err(DenseError::Stationary { s: 0.5 })
        );
    }
}
