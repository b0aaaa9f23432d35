//! Ready fields: a [`RegionField`] from a closure that yields constraints (or regions), and
//! one from a closure that yields serial rows.

use stride_polygon::{IntoRegion, Method, PolygonError, Region, RegionBounds, SerialRows, Side};

use crate::field::RegionField;

/// Why a [`FnField`] could not give its region: the closure's own error, or constraints that
/// do not make a region.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FnFieldError<E: std::error::Error + 'static> {
    /// The closure failed.
    #[error(transparent)]
    Sample(E),
    /// The closure's constraints are malformed.
    #[error("the constraints do not make a region: {0}")]
    Region(#[source] PolygonError),
}

/// A field from a closure `f(s, side)` that returns constraints ([`SerialRows`],
/// [`stride_polygon::ParallelRows`], [`stride_polygon::Constraints`]) or a region already
/// built (taken as it is: build it within the solver's [`RegionBounds`]), or its own error.
/// Parallel rows are turned into a region with [`Method::Exact`] unless
/// [`FnField::with_method`] says otherwise.
///
/// ```
/// use std::convert::Infallible;
/// use stride_phase::fields::FnField;
/// use stride_phase::prelude::*;
///
/// // |a| <= 1 and sdot^2 <= 4 everywhere.
/// let field = FnField::new(|_s: f64, _side: Side| {
///     Ok::<_, Infallible>(SerialRows {
///         c: vec![1.0, 0.0],
///         d: vec![0.0, 1.0],
///         e: vec![0.0, 0.0],
///         lo: vec![-1.0, f64::NEG_INFINITY],
///         hi: vec![1.0, 4.0],
///     })
/// });
/// let region = field.region(0.5, Side::Before, RegionBounds::DEFAULT).unwrap();
/// assert_eq!(region.b_max(), Some(4.0));
/// ```
#[derive(Debug, Clone)]
pub struct FnField<F> {
    f: F,
    breakpoints: Vec<f64>,
    method: Method,
}

impl<F> FnField<F> {
    /// The field of `f`, continuous on `[0, 1]` (no breakpoints).
    pub fn new(f: F) -> FnField<F> {
        FnField {
            f,
            breakpoints: Vec::new(),
            method: Method::Exact,
        }
    }

    /// This field with the interior `breakpoints` where its constraints jump (strictly
    /// increasing, inside `(0, 1)`; the solvers check).
    pub fn with_breakpoints(mut self, breakpoints: Vec<f64>) -> FnField<F> {
        self.breakpoints = breakpoints;
        self
    }

    /// This field with `method` for the regions of parallel rows.
    pub fn with_method(mut self, method: Method) -> FnField<F> {
        self.method = method;
        self
    }
}

impl<F, R, E> RegionField for FnField<F>
where
    F: Fn(f64, Side) -> Result<R, E> + Sync,
    R: IntoRegion,
    E: std::error::Error + Send + Sync + 'static,
{
    type Error = FnFieldError<E>;

    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, Self::Error> {
        (self.f)(s, side)
            .map_err(FnFieldError::Sample)?
            .into_region(self.method, bounds)
            .map_err(FnFieldError::Region)
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}

/// A field from a closure `rows(s, side)` that returns the serial rows
/// `lo <= c a + d b + e <= hi` at `s` (an intersection of strips); malformed rows are its
/// error.
///
/// ```
/// use stride_phase::fields::SerialRowsField;
/// use stride_phase::prelude::*;
///
/// // |a| <= 1 + s.
/// let field = SerialRowsField::new(|s: f64, _side: Side| SerialRows {
///     c: vec![1.0],
///     d: vec![0.0],
///     e: vec![0.0],
///     lo: vec![-1.0 - s],
///     hi: vec![1.0 + s],
/// });
/// let region = field.region(1.0, Side::Before, RegionBounds::DEFAULT).unwrap();
/// let slice = region.slice(0.0).unwrap();
/// assert_eq!((slice.a_min, slice.a_max), (-2.0, 2.0));
/// ```
#[derive(Debug, Clone)]
pub struct SerialRowsField<F> {
    rows: F,
    breakpoints: Vec<f64>,
}

impl<F> SerialRowsField<F> {
    /// The field of `rows`, continuous on `[0, 1]` (no breakpoints).
    pub fn new(rows: F) -> SerialRowsField<F> {
        SerialRowsField {
            rows,
            breakpoints: Vec::new(),
        }
    }

    /// This field with the interior `breakpoints` where its rows jump.
    pub fn with_breakpoints(mut self, breakpoints: Vec<f64>) -> SerialRowsField<F> {
        self.breakpoints = breakpoints;
        self
    }
}

impl<F> RegionField for SerialRowsField<F>
where
    F: Fn(f64, Side) -> SerialRows + Sync,
{
    type Error = PolygonError;

    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, PolygonError> {
        (self.rows)(s, side).region(bounds)
    }

    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}
