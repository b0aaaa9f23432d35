//! The only thing the solvers see of a problem: the admissible region at any path parameter.

use stride_polygon::{Region, RegionBounds, Side};

use crate::error::SolveError;

/// A field of admissible regions over the path `s in [0, 1]`: at every `s` the convex polygon
/// of admissible `(a, b) = (sddot, sdot^2)` (docs/algorithm.md), and the interior points where the
/// constraints jump (where the set of active constraints changes, docs/algorithm.md).
///
/// `region` must be exact at any `s` (the solvers integrate with it, they never interpolate
/// between samples). At a breakpoint `side` selects the one-sided limit; elsewhere it is
/// irrelevant. An empty region means that no `(a, b)` is admissible at `s`. The region is
/// clipped to `bounds` (the solver's option): its box edges are labelled
/// [`stride_polygon::Source::BoundingBox`], and a solution that reaches them is reported as
/// unbounded ([`crate::Unbounded`]).
///
/// A field of one's own (the [`crate::fields`] adapters cover the common cases):
///
/// ```
/// use std::convert::Infallible;
/// use stride_phase::prelude::*;
///
/// /// `a <= 1`, `a >= -1` and `b <= 1 + s`: an acceleration limit and a rising speed limit.
/// struct Rising;
///
/// impl RegionField for Rising {
///     type Error = Infallible;
///
///     fn region(&self, s: f64, _side: Side, bounds: RegionBounds) -> Result<Region, Infallible> {
///         use stride_phase::polygon::{Bound, HalfPlane, Limit, Source};
///         let row = |row, bound| Source::Row(Limit { row, bound });
///         let half_planes = [
///             HalfPlane { alpha: 1.0, beta: 0.0, gamma: 1.0, source: row(0, Bound::Upper) },
///             HalfPlane { alpha: -1.0, beta: 0.0, gamma: 1.0, source: row(0, Bound::Lower) },
///             HalfPlane { alpha: 0.0, beta: 1.0, gamma: 1.0 + s, source: row(1, Bound::Upper) },
///         ];
///         Ok(Region::from_half_planes(&half_planes, bounds))
///     }
///
///     fn breakpoints(&self) -> &[f64] {
///         &[]
///     }
/// }
///
/// let plane = solve(&Rising, &NiOptions::default().with_boundary(Boundary::RestToRest))?;
/// assert!(plane.outcome.feasible().is_some());
/// # Ok::<(), SolveError>(())
/// ```
pub trait RegionField: Sync {
    /// Why the field could not evaluate its region somewhere (use
    /// [`std::convert::Infallible`] for a field that cannot fail). The solvers return it as
    /// the source of [`SolveError::Field`].
    type Error: std::error::Error + Send + Sync + 'static;

    /// The admissible region at `s` (the limit from `side` at a breakpoint) within `bounds`,
    /// or why it cannot be evaluated there.
    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, Self::Error>;

    /// Interior breakpoints, strictly increasing, each in the open interval `(0, 1)`.
    fn breakpoints(&self) -> &[f64];
}

/// The region of `field` at `(s, side)`, its error as a [`SolveError::Field`].
pub(crate) fn region_of<F: RegionField + ?Sized>(
    field: &F,
    s: f64,
    side: Side,
    bounds: RegionBounds,
) -> Result<Region, SolveError> {
    field
        .region(s, side, bounds)
        .map_err(|e| SolveError::Field {
            s,
            source: Box::new(e),
        })
}

/// The path `[0, 1]` cut at the breakpoints: the closed intervals on which the field is
/// continuous, in increasing order.
pub(crate) fn segments(breakpoints: &[f64]) -> Result<Vec<(f64, f64)>, SolveError> {
    let valid = breakpoints
        .iter()
        .all(|x| x.is_finite() && *x > 0.0 && *x < 1.0)
        && breakpoints.windows(2).all(|w| w[0] < w[1]);
    if !valid {
        return Err(SolveError::InvalidBreakpoints(breakpoints.to_vec()));
    }
    let mut ends = Vec::with_capacity(breakpoints.len() + 2);
    ends.push(0.0);
    ends.extend_from_slice(breakpoints);
    ends.push(1.0);
    Ok(ends.windows(2).map(|w| (w[0], w[1])).collect())
}

/// The region at `s` seen from the segment `[s0, s1]`: the limit from after `s0` at its left
/// end, from before `s1` elsewhere (which is the limit from before `s1` at its right end).
pub(crate) fn side_in_segment(s: f64, s0: f64) -> Side {
    if s <= s0 {
        Side::After
    } else {
        Side::Before
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_cut_at_breakpoints() {
        assert_eq!(segments(&[]).unwrap(), vec![(0.0, 1.0)]);
        assert_eq!(segments(&[0.8]).unwrap(), vec![(0.0, 0.8), (0.8, 1.0)]);
        assert!(segments(&[0.5, 0.5]).is_err());
        assert!(segments(&[0.0]).is_err());
        assert!(segments(&[f64::NAN]).is_err());
        assert!(segments(&[0.7, 0.2]).is_err());
    }
}
