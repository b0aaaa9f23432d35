//! Cheap synthetic region fields for the solver tests: regions from a few half-planes
//! `alpha(s) a + beta(s) b <= gamma(s)` whose coefficients are given functions of `s` (and of
//! the side at a breakpoint).
#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(dead_code)]

pub mod synthetic;

use std::sync::atomic::{AtomicUsize, Ordering};

use stride_phase::RegionField;
use stride_polygon::{Bound, HalfPlane, Limit, Region, RegionBounds, Side, Source};

/// Coefficients `(alpha, beta, gamma)` of one half-plane at `(s, side)`; `None` when the row
/// does not apply there (e.g. only on one side of a breakpoint).
pub type Coefficients = Box<dyn Fn(f64, Side) -> Option<(f64, f64, f64)> + Send + Sync>;

/// A field of regions from rows.
pub struct Field {
    pub rows: Vec<(Source, Coefficients)>,
    pub breakpoints: Vec<f64>,
    pub evaluations: AtomicUsize,
}

/// The source of row `row` at its upper bound.
pub fn upper(row: usize) -> Source {
    Source::Row(Limit {
        row,
        bound: Bound::Upper,
    })
}

/// The source of row `row` at its lower bound.
pub fn lower(row: usize) -> Source {
    Source::Row(Limit {
        row,
        bound: Bound::Lower,
    })
}

impl Field {
    pub fn new(breakpoints: &[f64]) -> Field {
        Field {
            rows: Vec::new(),
            breakpoints: breakpoints.to_vec(),
            evaluations: AtomicUsize::new(0),
        }
    }

    /// Adds `alpha a + beta b <= gamma` with the given source.
    pub fn row(
        mut self,
        source: Source,
        f: impl Fn(f64, Side) -> Option<(f64, f64, f64)> + Send + Sync + 'static,
    ) -> Field {
        self.rows.push((source, Box::new(f)));
        self
    }

    /// `a <= hi(s)` (row `row`, upper).
    pub fn a_max(self, row: usize, hi: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Field {
        self.row(upper(row), move |s, _| Some((1.0, 0.0, hi(s))))
    }

    /// `a >= lo(s)` (row `row`, lower).
    pub fn a_min(self, row: usize, lo: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Field {
        self.row(lower(row), move |s, _| Some((-1.0, 0.0, -lo(s))))
    }

    /// `b <= cap(s)` (row `row`, upper).
    pub fn cap(self, row: usize, cap: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Field {
        self.row(upper(row), move |s, _| Some((0.0, 1.0, cap(s))))
    }

    /// `b >= floor(s)` (row `row`, lower).
    pub fn floor(self, row: usize, floor: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Field {
        self.row(lower(row), move |s, _| Some((0.0, -1.0, -floor(s))))
    }

    pub fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }
}

impl RegionField for Field {
    type Error = std::convert::Infallible;

    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, Self::Error> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let hps: Vec<HalfPlane> = self
            .rows
            .iter()
            .filter_map(|(source, f)| {
                f(s, side).map(|(alpha, beta, gamma)| HalfPlane {
                    alpha,
                    beta,
                    gamma,
                    source: *source,
                })
            })
            .collect();
        Ok(Region::from_half_planes(&hps, bounds))
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}

/// Whether `s` is on the side of a breakpoint `s_c` that `side` and `s` select: before it
/// (`s < s_c`, or `s == s_c` from before).
pub fn before(s: f64, side: Side, s_c: f64) -> bool {
    s < s_c || (s == s_c && side == Side::Before)
}

/// Time for constant acceleration from `(s0, b0)` to `(s1, b1)` (the independent closed form
/// `integral ds / sqrt(b)` with `b` linear).
pub fn linear_time(s0: f64, b0: f64, s1: f64, b1: f64) -> f64 {
    2.0 * (s1 - s0) / (b0.sqrt() + b1.sqrt())
}

/// `integral_x0^x1 f` by adaptive Simpson quadrature (for integrands with closed forms but
/// no elementary antiderivative).
pub fn integrate(f: &dyn Fn(f64) -> f64, x0: f64, x1: f64, tol: f64) -> f64 {
    fn simpson(f: &dyn Fn(f64) -> f64, a: f64, fa: f64, b: f64, fb: f64) -> (f64, f64, f64) {
        let m = 0.5 * (a + b);
        let fm = f(m);
        (m, fm, (b - a) / 6.0 * (fa + 4.0 * fm + fb))
    }
    #[allow(clippy::too_many_arguments)]
    fn rec(
        f: &dyn Fn(f64) -> f64,
        a: f64,
        fa: f64,
        b: f64,
        fb: f64,
        m: f64,
        fm: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let (lm, flm, left) = simpson(f, a, fa, m, fm);
        let (rm, frm, right) = simpson(f, m, fm, b, fb);
        let delta = left + right - whole;
        if depth == 0 || delta.abs() <= 15.0 * tol {
            return left + right + delta / 15.0;
        }
        rec(f, a, fa, m, fm, lm, flm, left, 0.5 * tol, depth - 1)
            + rec(f, m, fm, b, fb, rm, frm, right, 0.5 * tol, depth - 1)
    }
    let (fa, fb) = (f(x0), f(x1));
    let (m, fm, whole) = simpson(f, x0, fa, x1, fb);
    rec(f, x0, fa, x1, fb, m, fm, whole, tol, 40)
}

/// Root of `f` on `[a, b]` (sign change) by bisection.
pub fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Relative difference.
pub fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / y.abs()
}
