//! The parallel form (Eqs 41-42, docs/algorithm.md): `c a + d b + e = Abar Lambda` with
//! `lo <= Lambda <= hi`, `Abar` an `n x m` matrix of full row rank, `m - n` in `{0, 1}`.
//!
//! The admissible `(a, b)` are the projection of the polytope
//! `{(a, b, Lambda) : Abar Lambda = c a + d b + e, lo <= Lambda <= hi, b >= 0}`. Two
//! constructions give it as a [`Region`]: exact elimination of the null-space coordinate
//! ([`crate::Elimination`], Fourier-Motzkin) and the paper's subsets
//! ([`ParallelRows::region_by_subsets`], convex hull of the union of the serial polygons
//! `P_j,bound`).

use faer::linalg::solvers::FullPivLu;
use faer::{Mat, MatRef};

use crate::bounds::RegionBounds;
use crate::elimination::Elimination;
use crate::error::PolygonError;
use crate::region::Region;
use crate::serial::{check_bounds, check_finite};

/// `Abar` has full row rank when the full-pivoting LU pivot ratio `min |u_kk| / max |u_kk|`
/// is at least this. Below it the system is treated as rank deficient
/// ([`PolygonError::RankDeficient`]).
pub const RANK_PIVOT_RATIO: f64 = 1.0e-12;

/// Rows `c a + d b + e = Abar Lambda`, `lo <= Lambda <= hi` (Eq 41;
/// `Abar = A T^-1`, docs/model.md).
///
/// `c`, `d`, `e` have length `n`, `Abar` is `n x m`, `lo` and `hi` have length `m`; `lo_j`
/// may be `-inf` and `hi_j` may be `+inf`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelRows {
    /// Coefficients of `a` (length `n`).
    pub c: Vec<f64>,
    /// Coefficients of `b` (length `n`).
    pub d: Vec<f64>,
    /// Constant terms (length `n`).
    pub e: Vec<f64>,
    /// The `n x m` matrix mapping the constrained quantities to the equations.
    pub abar: Mat<f64>,
    /// Lower bounds on `Lambda` (length `m`, may be `-inf`).
    pub lo: Vec<f64>,
    /// Upper bounds on `Lambda` (length `m`, may be `+inf`).
    pub hi: Vec<f64>,
}

impl ParallelRows {
    /// Number of equations `n`.
    pub fn equations(&self) -> usize {
        self.c.len()
    }

    /// Number of constrained quantities `m`.
    pub fn unknowns(&self) -> usize {
        self.lo.len()
    }

    /// Check shapes (`m - n` in `{0, 1}`), finiteness of `c`, `d`, `e`, `Abar` and validity
    /// of the bounds. Rank is checked by the factorisation ([`ParallelRows::elimination`]).
    pub fn validate(&self) -> Result<(), PolygonError> {
        let n = self.c.len();
        let m = self.lo.len();
        for (what, len, expected) in [
            ("d", self.d.len(), n),
            ("e", self.e.len(), n),
            ("hi", self.hi.len(), m),
            ("abar rows", self.abar.nrows(), n),
            ("abar cols", self.abar.ncols(), m),
        ] {
            if len != expected {
                return Err(PolygonError::DimensionMismatch {
                    what,
                    expected,
                    found: len,
                });
            }
        }
        if m < n || m > n + 1 {
            return Err(PolygonError::UnsupportedShape { rows: n, cols: m });
        }
        check_finite("c", &self.c)?;
        check_finite("d", &self.d)?;
        check_finite("e", &self.e)?;
        for j in 0..m {
            let col = self.abar.col_as_slice(j);
            if let Some(i) = col.iter().position(|x| !x.is_finite()) {
                return Err(PolygonError::NotFinite {
                    what: "abar",
                    index: j * n + i,
                });
            }
        }
        check_bounds(&self.lo, &self.hi)
    }

    /// Check that `Abar` has full row rank: the pivot ratio of its full-pivoting LU (`faer`)
    /// is at least [`RANK_PIVOT_RATIO`].
    pub(crate) fn check_rank(&self) -> Result<(), PolygonError> {
        let lu = FullPivLu::new(self.abar.as_ref());
        let ratio = pivot_ratio(lu.U(), self.equations());
        if ratio >= RANK_PIVOT_RATIO {
            Ok(())
        } else {
            Err(PolygonError::RankDeficient { pivot_ratio: ratio })
        }
    }

    /// Factor `Abar` once and express `Lambda = Lambda_p(a, b) + t n` (docs/algorithm.md): the
    /// object to keep when many `(a, b)` of the same sample are examined.
    pub fn elimination(&self) -> Result<Elimination, PolygonError> {
        Elimination::new(self)
    }

    /// The admissible region by exact elimination of the null-space coordinate
    /// (Fourier-Motzkin, docs/algorithm.md), within `bounds`.
    pub fn region_exact(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.region_by_elimination(bounds)
    }

    /// The family of solutions at `(a, b)`: `(Lambda_p(a, b), n)` with every solution of
    /// `Abar Lambda = c a + d b + e` equal to `Lambda_p + t n` (`n = 0` when `m = n`).
    /// Factors `Abar` on every call; use [`ParallelRows::elimination`] to reuse it.
    pub fn lambda_family(&self, a: f64, b: f64) -> Result<(Vec<f64>, Vec<f64>), PolygonError> {
        let el = self.elimination()?;
        Ok((el.particular(a, b), el.null().to_vec()))
    }

    /// The admissible interval of the null-space coordinate `t` at `(a, b)` (see
    /// [`Elimination::t_interval`]), exact bounds (no tolerance).
    pub fn t_interval(&self, a: f64, b: f64) -> Result<Option<(f64, f64)>, PolygonError> {
        Ok(self.elimination()?.t_interval(a, b, 0.0))
    }

    /// The admissible `Lambda` at `(a, b)` minimising `sum_j w_j Lambda_j^2` (see
    /// [`Elimination::choose_lambda`]).
    pub fn choose_lambda(
        &self,
        a: f64,
        b: f64,
        weights: &[f64],
    ) -> Result<Option<Vec<f64>>, PolygonError> {
        self.elimination()?.choose_lambda(a, b, weights)
    }
}

/// `min_k |u_kk| / max_k |u_kk|` over the first `n` diagonal entries of a full-pivoting LU
/// factor (1 for `n = 0`, 0 for a zero matrix): a rank-revealing estimate of the reciprocal
/// condition number.
pub(crate) fn pivot_ratio(u: MatRef<'_, f64>, n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let (mut d_min, mut d_max) = (f64::INFINITY, 0.0_f64);
    for k in 0..n {
        let v = u[(k, k)].abs();
        d_min = d_min.min(v);
        d_max = d_max.max(v);
    }
    if d_max > 0.0 {
        d_min / d_max
    } else {
        0.0
    }
}
