//! A step that no constraint limits, as a value: where its solution reaches the bounds of
//! the regions ([`RegionBounds`]) and in which [`Direction`].
//!
//! The regions are polygons clipped to an artificial box; an answer that touches an edge of
//! the box is the box's answer, not the problem's. The rule applied by both solvers: the
//! step is unbounded when the optimal profile, or the initial point of a branch one of its
//! pieces comes from, lies on the bounds ([`RegionBounds::reached`]). A region unbounded
//! above whose box edge the profile never reaches gives a true answer (rest to rest under
//! `|sddot| <= 1`: `T = 2`); the largest end speeds `sdot_i_max` and `sdot_f_max` are then
//! reported as infinite when they are the box's.

use serde::{Deserialize, Serialize};
use stride_polygon::{Direction, Region, RegionBounds, Side, MAX_REGION_BOUND};

use crate::field::RegionField;

/// No constraint limits the minimum-time step: its solution reaches the bounds of the
/// regions at `s`, in `direction` (e.g. a periodic step with no speed limit, whose optimum
/// is an infinite speed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Unbounded {
    /// The least path parameter where the solution reaches the bounds.
    pub s: f64,
    /// The edge of the box it reaches: which quantity no constraint bounds there.
    pub direction: Direction,
}

/// The first (least `s`) of the points `(s, a, b)` that lies on `bounds`, as an
/// [`Unbounded`]; `None` if none does.
pub(crate) fn first_on_bounds(
    points: impl IntoIterator<Item = (f64, f64, f64)>,
    bounds: &RegionBounds,
) -> Option<Unbounded> {
    points
        .into_iter()
        .filter_map(|(s, a, b)| {
            bounds
                .reached(a, b)
                .map(|direction| Unbounded { s, direction })
        })
        .min_by(|x, y| x.s.total_cmp(&y.s))
}

/// `sdot = sqrt(b)` of a largest end speed, infinite when `on_bounds` (the box decides it,
/// not a constraint).
pub(crate) fn end_speed(b: f64, on_bounds: bool) -> f64 {
    if on_bounds {
        f64::INFINITY
    } else {
        b.max(0.0).sqrt()
    }
}

/// Whether the region of `field` at `s`, found empty within `bounds`, is empty only because it
/// lies beyond them: within the largest bounds ([`MAX_REGION_BOUND`]) it is not empty (on
/// either side of `s`) and lies wholly past one edge of `bounds`. The step is then
/// [`Unbounded`] at `s` in that edge's direction, not infeasible: its answer needs speeds or
/// accelerations the box does not hold. `None` otherwise (or if the field fails there).
pub(crate) fn beyond_bounds<F: RegionField + ?Sized>(
    field: &F,
    s: f64,
    bounds: &RegionBounds,
) -> Option<Unbounded> {
    let wide = RegionBounds::new(MAX_REGION_BOUND, MAX_REGION_BOUND).ok()?;
    [Side::Before, Side::After].into_iter().find_map(|side| {
        let region = field.region(s, side, wide).ok()?;
        past_edge(&region, bounds).map(|direction| Unbounded { s, direction })
    })
}

/// The edge of `bounds` that all of the non-empty `region` lies beyond, if any.
fn past_edge(region: &Region, bounds: &RegionBounds) -> Option<Direction> {
    let v = region.vertices();
    if region.b_min()? > bounds.b_bound() {
        Some(Direction::SpeedAbove)
    } else if v.iter().all(|p| p.a > bounds.a_bound()) {
        Some(Direction::AccelerationAbove)
    } else if v.iter().all(|p| p.a < -bounds.a_bound()) {
        Some(Direction::AccelerationBelow)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_point_on_the_bounds() {
        let bounds = RegionBounds::DEFAULT;
        let points = [(0.5, 0.0, 1.0e6), (0.2, -1.0e6, 3.0), (0.1, 0.0, 1.0)];
        let u = first_on_bounds(points, &bounds);
        assert_eq!(
            u,
            Some(Unbounded {
                s: 0.2,
                direction: Direction::AccelerationBelow
            })
        );
        assert_eq!(first_on_bounds([(0.1, 0.0, 1.0)], &bounds), None);
        assert_eq!(end_speed(4.0, false), 2.0);
        assert_eq!(end_speed(4.0, true), f64::INFINITY);
    }
}
