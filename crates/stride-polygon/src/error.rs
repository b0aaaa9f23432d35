//! Errors for bad input to the region constructions. An empty region is not an error: it is a
//! normal answer ([`crate::Region::is_empty`]).

use thiserror::Error;

/// Why a set of constraints could not be turned into a region.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// Two arrays that must have matching lengths do not.
    #[error("dimension mismatch: {what} has length {found}, expected {expected}")]
    DimensionMismatch {
        /// Which array.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// The parallel form needs `m - n` in `{0, 1}` (`m` unknowns `Lambda`, `n` equations):
    /// at most a one-dimensional null space of `Abar`.
    #[error("unsupported shape: Abar is {rows}x{cols}; need cols - rows in {{0, 1}}")]
    UnsupportedShape {
        /// `n`, the number of equations.
        rows: usize,
        /// `m`, the number of constrained quantities.
        cols: usize,
    },
    /// `Abar` does not have full row rank (full-pivoting LU pivot ratio below
    /// [`crate::tolerances::RANK_PIVOT_RATIO`]), so `c a + d b + e = Abar Lambda` cannot be solved for every
    /// `(a, b)` and its null space is not one-dimensional.
    #[error("Abar is rank deficient (pivot ratio {pivot_ratio:e})")]
    RankDeficient {
        /// `min |u_kk| / max |u_kk|` of the full-pivoting LU.
        pivot_ratio: f64,
    },
    /// A coefficient (`c`, `d`, `e`, `Abar`) is NaN or infinite.
    #[error("{what}[{index}] is not finite")]
    NotFinite {
        /// Which array.
        what: &'static str,
        /// Flat index of the entry (column-major for `Abar`).
        index: usize,
    },
    /// A bound is NaN, `lo = +inf`, `hi = -inf`, or `lo > hi`.
    #[error("row {row}: invalid bounds [{lo}, {hi}]")]
    InvalidBounds {
        /// The row.
        row: usize,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// A weight of [`crate::Elimination::choose_lambda`] is negative or not finite.
    #[error("weight {index} is {value}; weights must be finite and >= 0")]
    InvalidWeight {
        /// Index of the weight.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The bounds of the box regions are clipped to ([`crate::RegionBounds`]) are not
    /// positive or exceed [`crate::MAX_REGION_BOUND`].
    #[error(
        "region bounds a_bound = {a_bound}, b_bound = {b_bound}: both must be positive and at \
         most 1e100"
    )]
    InvalidRegionBounds {
        /// The bound on `|a|`.
        a_bound: f64,
        /// The bound on `b`.
        b_bound: f64,
    },
}
