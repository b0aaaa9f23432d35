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
    rows: Vec<RowFamily>,
    null: Vec<f64>,
}

/// Row `j` of the family: `Lambda_j = p[0] + a p[1] + b p[2] + t n`, `lo <= Lambda_j <= hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RowFamily {
    p: [f64; 3],
    n: f64,
    lo: f64,
    hi: f64,
}

/// One bound on `t`: `w t >= g` (lower) or `w t <= g` (upper), `w > 0`, with
/// `g = g0 + ga a + gb b`.
#[derive(Debug, Clone, Copy)]
struct TBound {
    lower: bool,
    w: f64,
    g: [f64; 3],
    limit: Limit,
}

impl Elimination {
    pub(crate) fn new(rows: &ParallelRows) -> Result<Elimination, PolygonError> {
        rows.validate()?;
        let family = solution_family(rows.abar.as_ref(), &rows.e, &rows.c, &rows.d)?;
        // Scale n to max |n_j| = 1 with its largest component positive.
        let (k_max, scale) = family
            .iter()
            .enumerate()
            .fold((0, 0.0_f64), |(k, s), (j, f)| {
                if f[3].abs() > s {
                    (j, f[3].abs())
                } else {
                    (k, s)
                }
            });
        let factor = if scale > 0.0 {
            family[k_max][3].signum() / scale
        } else {
            0.0
        };
        let rows: Vec<RowFamily> = family
            .iter()
            .zip(rows.lo.iter().zip(&rows.hi))
            .map(|(f, (&lo, &hi))| RowFamily {
                p: [f[0], f[1], f[2]],
                n: f[3] * factor,
                lo,
                hi,
            })
            .collect();
        let null = rows.iter().map(|r| r.n).collect();
        Ok(Elimination { rows, null })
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
        let p = &self.rows[j].p;
        p[0] + a * p[1] + b * p[2]
    }

    /// The interval `[t_lo, t_hi]` of null-space coordinates for which `Lambda_p(a, b) + t n`
    /// obeys every bound relaxed by `tol * (1 + |bound|)` (`tol = 0`: the exact bounds).
    /// `None` when it is empty, including when a direct row (`|n_j| <= NULL_TINY`) is
    /// violated; `(-inf, inf)` when no row involves `t`.
    pub fn t_interval(&self, a: f64, b: f64, tol: f64) -> Option<(f64, f64)> {
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..self.null.len() {
            let p = self.p(j, a, b);
            let row = &self.rows[j];
            let lo = row.lo - tol * (1.0 + row.lo.abs());
            let hi = row.hi + tol * (1.0 + row.hi.abs());
            let nj = row.n;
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
        let m = self.rows.len();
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
        let m = self.rows.len();
        let mut out = Vec::with_capacity(m * m);
        let mut bounds: Vec<TBound> = Vec::with_capacity(2 * m);
        for (j, row) in self.rows.iter().enumerate() {
            let RowFamily { p, n: nj, lo, hi } = *row;
            if nj.abs() <= NULL_TINY {
                push_strip(&mut out, [p[1], p[2], p[0]], lo, hi, |bound| {
                    Source::Row(Limit { row: j, bound })
                });
                continue;
            }
            let w = nj.abs();
            // `bound - p` (for `n_j t >= or <= bound - p`) and its negative.
            let minus = |bound: f64| [bound - p[0], -p[1], -p[2]];
            let plus = |bound: f64| [p[0] - bound, p[1], p[2]];
            if lo > f64::NEG_INFINITY {
                // n_j > 0: n_j t >= lo - p (lower). n_j < 0: |n_j| t <= p - lo (upper).
                bounds.push(TBound {
                    lower: nj > 0.0,
                    w,
                    g: if nj > 0.0 { minus(lo) } else { plus(lo) },
                    limit: Limit {
                        row: j,
                        bound: Bound::Lower,
                    },
                });
            }
            if hi < f64::INFINITY {
                // n_j > 0: n_j t <= hi - p (upper). n_j < 0: |n_j| t >= p - hi (lower).
                bounds.push(TBound {
                    lower: nj < 0.0,
                    w,
                    g: if nj > 0.0 { minus(hi) } else { plus(hi) },
                    limit: Limit {
                        row: j,
                        bound: Bound::Upper,
                    },
                });
            }
        }
        for l in bounds.iter().filter(|b| b.lower) {
            for u in bounds.iter().filter(|b| !b.lower) {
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
