//! Exact elimination of the null-space coordinate of the parallel form (SPEC 6).
//!
//! With `Abar` of full row rank and `m = n + 1`, every solution of
//! `Abar Lambda = c a + d b + e` is `Lambda = Lambda_p(a, b) + t n`, where
//! `Lambda_p = Lambda_0 + a Lambda_a + b Lambda_b` is one particular solution and `n` spans
//! the null space of `Abar`. Row `j`, `lo_j <= Lambda_pj(a, b) + t n_j <= hi_j`, is a lower
//! and an upper bound on `t` (or, when `n_j = 0`, a direct half-plane in `(a, b)`). A `t`
//! exists iff every lower bound is at most every upper bound (Fourier-Motzkin); each such
//! pair is one half-plane in `(a, b)`, and the region is their intersection.

use crate::echelon::solution_family;
use crate::error::PolygonError;
use crate::parallel::ParallelRows;
use crate::region::{Bound, HalfPlane, Limit, Region, Source};
use crate::serial::push_strip;

/// Null-vector components with `|n_j| <= NULL_TINY` (after scaling `n` to `max_j |n_j| = 1`)
/// are treated as zero: row `j` then does not involve `t` and is a direct half-plane in
/// `(a, b)`. The Fourier-Motzkin half-planes are written without dividing by `n_j` and tend
/// to the direct ones as `n_j -> 0`, so this threshold moves the region by `O(NULL_TINY)`
/// only; it exists so that a row with `n_j = 0` is not lost.
pub const NULL_TINY: f64 = 1.0e-12;

/// Relative slack used by [`Elimination::choose_lambda`] when `(a, b)` lies on the boundary of
/// the region up to round-off: a bound `lo_j` (or `hi_j`) is then relaxed by
/// `FEASIBILITY_TOL * (1 + |lo_j|)`.
pub const FEASIBILITY_TOL: f64 = 1.0e-9;

/// The parallel form solved for its null-space parametrisation,
/// `Lambda(a, b, t) = Lambda_0 + a Lambda_a + b Lambda_b + t n`, with the bounds it must obey.
///
/// Computed by one Gaussian elimination with full pivoting of `[Abar | e c d]` to
/// `[U_1 u_2 | r]` (column order permuted): the particular solutions set the last pivot
/// column's `Lambda` to zero (`U_1 y_1 = r`), and the null vector is `y = [-U_1^-1 u_2; 1]`,
/// scaled to `max_j |n_j| = 1` with its largest component positive. When `m = n` the null vector is
/// zero and every row is direct.
#[derive(Debug, Clone, PartialEq)]
pub struct Elimination {
    lambda0: Vec<f64>,
    lambda_a: Vec<f64>,
    lambda_b: Vec<f64>,
    null: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// One bound on `t`: `w t >= g` (lower) or `w t <= g` (upper), `w > 0`, with
/// `g = g0 + ga a + gb b`.
#[derive(Debug, Clone, Copy)]
struct TBound {
    w: f64,
    g: [f64; 3],
    limit: Limit,
}

impl Elimination {
    pub(crate) fn new(rows: &ParallelRows) -> Result<Elimination, PolygonError> {
        rows.validate()?;
        let [lambda0, lambda_a, lambda_b, mut null] =
            solution_family(rows.abar.as_ref(), &rows.e, &rows.c, &rows.d)?;
        let (k_max, scale) = null
            .iter()
            .enumerate()
            .fold((0, 0.0_f64), |(k, s), (j, v)| {
                if v.abs() > s {
                    (j, v.abs())
                } else {
                    (k, s)
                }
            });
        if scale > 0.0 {
            let f = null[k_max].signum() / scale;
            null.iter_mut().for_each(|v| *v *= f);
        }
        Ok(Elimination {
            lambda0,
            lambda_a,
            lambda_b,
            null,
            lo: rows.lo.clone(),
            hi: rows.hi.clone(),
        })
    }

    /// The particular solution `Lambda_p(a, b) = Lambda_0 + a Lambda_a + b Lambda_b`.
    pub fn particular(&self, a: f64, b: f64) -> Vec<f64> {
        (0..self.null.len()).map(|j| self.p(j, a, b)).collect()
    }

    /// The null vector `n` of `Abar` (`max_j |n_j| = 1`; zero when `m = n`).
    pub fn null(&self) -> &[f64] {
        &self.null
    }

    /// `Lambda(a, b, t) = Lambda_p(a, b) + t n`.
    pub fn lambda(&self, a: f64, b: f64, t: f64) -> Vec<f64> {
        (0..self.null.len())
            .map(|j| self.p(j, a, b) + t * self.null[j])
            .collect()
    }

    #[inline]
    fn p(&self, j: usize, a: f64, b: f64) -> f64 {
        self.lambda0[j] + a * self.lambda_a[j] + b * self.lambda_b[j]
    }

    /// The interval `[t_lo, t_hi]` of null-space coordinates for which `Lambda_p(a, b) + t n`
    /// obeys every bound relaxed by `tol * (1 + |bound|)` (`tol = 0`: the exact bounds).
    /// `None` when it is empty, including when a direct row (`|n_j| <= NULL_TINY`) is
    /// violated; `(-inf, inf)` when no row involves `t`.
    pub fn t_interval(&self, a: f64, b: f64, tol: f64) -> Option<(f64, f64)> {
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..self.null.len() {
            let p = self.p(j, a, b);
            let lo = self.lo[j] - tol * (1.0 + self.lo[j].abs());
            let hi = self.hi[j] + tol * (1.0 + self.hi[j].abs());
            let nj = self.null[j];
            if nj.abs() <= NULL_TINY {
                if p < lo || p > hi {
                    return None;
                }
                continue;
            }
            let (from_lo, from_hi) = ((lo - p) / nj, (hi - p) / nj);
            let (l, h) = if nj > 0.0 {
                (from_lo, from_hi)
            } else {
                (from_hi, from_lo)
            };
            t_lo = t_lo.max(l);
            t_hi = t_hi.min(h);
        }
        (t_lo <= t_hi).then_some((t_lo, t_hi))
    }

    /// The admissible `Lambda` at `(a, b)` minimising `sum_j w_j Lambda_j^2` (for the
    /// trajectory stage: e.g. the least internal force of a closed chain).
    ///
    /// On the family `Lambda_p + t n` the objective is the convex quadratic
    /// `sum_j w_j (p_j + t n_j)^2`, minimised without bounds at
    /// `t* = -sum_j w_j p_j n_j / sum_j w_j n_j^2` (`t* = 0` when the denominator is zero:
    /// the objective does not depend on `t`), then clamped to the admissible interval
    /// [`Elimination::t_interval`] with exact bounds, or, if that is empty, with bounds
    /// relaxed by [`FEASIBILITY_TOL`] (a point on the boundary up to round-off). `None` when
    /// even the relaxed interval is empty: `(a, b)` is not admissible. Weights must be finite
    /// and non-negative, one per `Lambda_j`.
    pub fn choose_lambda(
        &self,
        a: f64,
        b: f64,
        weights: &[f64],
    ) -> Result<Option<Vec<f64>>, PolygonError> {
        let m = self.null.len();
        if weights.len() != m {
            return Err(PolygonError::DimensionMismatch {
                what: "weights",
                expected: m,
                found: weights.len(),
            });
        }
        if let Some((index, &value)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
        {
            return Err(PolygonError::InvalidWeight { index, value });
        }
        let Some((t_lo, t_hi)) = self
            .t_interval(a, b, 0.0)
            .or_else(|| self.t_interval(a, b, FEASIBILITY_TOL))
        else {
            return Ok(None);
        };
        let (mut num, mut den) = (0.0, 0.0);
        for (j, w) in weights.iter().enumerate() {
            num += w * self.p(j, a, b) * self.null[j];
            den += w * self.null[j] * self.null[j];
        }
        let t_free = if den > 0.0 { -num / den } else { 0.0 };
        Ok(Some(self.lambda(a, b, t_free.clamp(t_lo, t_hi))))
    }

    /// The half-planes of the region: direct rows (`|n_j| <= NULL_TINY`, `Source::Row`) first,
    /// then one Fourier-Motzkin half-plane `w_U g_L(a, b) - w_L g_U(a, b) <= 0` for every
    /// lower bound `w_L t >= g_L` and upper bound `w_U t <= g_U` from different rows
    /// (`Source::Pair`). A lower and an upper bound from the same row combine to
    /// `lo_j <= hi_j`, always true for valid input, and are skipped.
    pub fn half_planes(&self) -> Vec<HalfPlane> {
        let m = self.null.len();
        let mut out = Vec::with_capacity(m * m);
        let mut lowers: Vec<TBound> = Vec::with_capacity(m);
        let mut uppers: Vec<TBound> = Vec::with_capacity(m);
        for j in 0..m {
            let p = [self.lambda0[j], self.lambda_a[j], self.lambda_b[j]];
            let (lo, hi) = (self.lo[j], self.hi[j]);
            let nj = self.null[j];
            if nj.abs() <= NULL_TINY {
                let row = [self.lambda_a[j], self.lambda_b[j], self.lambda0[j]];
                push_strip(&mut out, row, lo, hi, |bound| {
                    Source::Row(Limit { row: j, bound })
                });
                continue;
            }
            let w = nj.abs();
            // `bound - p` (for `n_j t >= or <= bound - p`) and its negative.
            let minus = |bound: f64| [bound - p[0], -p[1], -p[2]];
            let plus = |bound: f64| [p[0] - bound, p[1], p[2]];
            let limit = |bound| Limit { row: j, bound };
            if lo > f64::NEG_INFINITY {
                // n_j > 0: n_j t >= lo - p (lower). n_j < 0: |n_j| t <= p - lo (upper).
                let (list, g) = if nj > 0.0 {
                    (&mut lowers, minus(lo))
                } else {
                    (&mut uppers, plus(lo))
                };
                list.push(TBound {
                    w,
                    g,
                    limit: limit(Bound::Lower),
                });
            }
            if hi < f64::INFINITY {
                // n_j > 0: n_j t <= hi - p (upper). n_j < 0: |n_j| t >= p - hi (lower).
                let (list, g) = if nj > 0.0 {
                    (&mut uppers, minus(hi))
                } else {
                    (&mut lowers, plus(hi))
                };
                list.push(TBound {
                    w,
                    g,
                    limit: limit(Bound::Upper),
                });
            }
        }
        for l in &lowers {
            for u in &uppers {
                if l.limit.row == u.limit.row {
                    continue;
                }
                // w_U g_L - w_L g_U <= 0 with g = g0 + ga a + gb b.
                out.push(HalfPlane {
                    alpha: u.w * l.g[1] - l.w * u.g[1],
                    beta: u.w * l.g[2] - l.w * u.g[2],
                    gamma: -(u.w * l.g[0] - l.w * u.g[0]),
                    source: Source::pair(l.limit, u.limit),
                });
            }
        }
        out
    }

    /// The admissible region: the intersection of [`Elimination::half_planes`] with `b >= 0`.
    pub fn region(&self) -> Region {
        Region::from_half_planes(&self.half_planes())
    }
}
