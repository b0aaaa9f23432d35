//! The artificial bounds every region is clipped to, and the directions in which a region
//! may reach them.
//!
//! A region of the `(a, b) = (sddot, sdot^2)` plane need not be bounded (no constraint may
//! limit the speed, or the acceleration in one direction), but a [`crate::Region`] is a
//! polygon: every construction intersects the half-planes with `b >= 0` and the box
//! `|a| <= a_bound`, `b <= b_bound` of a [`RegionBounds`]. The edges of that box are
//! labelled [`crate::Source::BoundingBox`]; an answer that depends on them is not an answer
//! of the problem but of the box, and a solver reports it as unbounded in the
//! [`Direction`] of the edge ([`RegionBounds::reached`]).

use serde::{Deserialize, Serialize};

use crate::error::PolygonError;

/// Largest admissible bound: products of two coordinates must stay finite.
pub const MAX_REGION_BOUND: f64 = 1.0e100;

/// Relative tolerance of [`RegionBounds::reached`]: a point within `REACH_TOL * bound` of a
/// bound is on it.
pub const REACH_TOL: f64 = 1.0e-9;

/// The box every region is clipped to: `|a| <= a_bound` and `0 <= b <= b_bound`.
///
/// The defaults, `a_bound = b_bound = 1e6`, are far beyond problems whose accelerations
/// and `sdot^2` are of order 1-100 in path units; a problem of other scales sets bounds beyond its own physical limits, so that no answer of its solvers touches
/// them. Both bounds are positive and at most [`MAX_REGION_BOUND`] (checked by
/// [`RegionBounds::new`] and on deserialisation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UncheckedBounds")]
pub struct RegionBounds {
    a_bound: f64,
    b_bound: f64,
}

/// The fields of [`RegionBounds`] as read, before they are checked.
#[derive(Deserialize)]
struct UncheckedBounds {
    a_bound: f64,
    b_bound: f64,
}

impl TryFrom<UncheckedBounds> for RegionBounds {
    type Error = PolygonError;

    fn try_from(raw: UncheckedBounds) -> Result<RegionBounds, PolygonError> {
        RegionBounds::new(raw.a_bound, raw.b_bound)
    }
}

impl Default for RegionBounds {
    /// [`RegionBounds::DEFAULT`].
    fn default() -> Self {
        RegionBounds::DEFAULT
    }
}

impl RegionBounds {
    /// The default box: `|a| <= 1e6`, `b <= 1e6`.
    pub const DEFAULT: RegionBounds = RegionBounds {
        a_bound: 1.0e6,
        b_bound: 1.0e6,
    };

    /// The box `|a| <= a_bound`, `0 <= b <= b_bound`; both must be finite, positive and at
    /// most [`MAX_REGION_BOUND`].
    pub fn new(a_bound: f64, b_bound: f64) -> Result<RegionBounds, PolygonError> {
        let valid = |x: f64| x > 0.0 && x <= MAX_REGION_BOUND;
        if valid(a_bound) && valid(b_bound) {
            Ok(RegionBounds { a_bound, b_bound })
        } else {
            Err(PolygonError::InvalidRegionBounds { a_bound, b_bound })
        }
    }

    /// The bound on `|a| = |sddot|`.
    pub fn a_bound(&self) -> f64 {
        self.a_bound
    }

    /// The bound on `b = sdot^2`.
    pub fn b_bound(&self) -> f64 {
        self.b_bound
    }

    /// The edge of the box that `(a, b)` lies on (within [`REACH_TOL`] relative), if any:
    /// `b >= b_bound (1 - REACH_TOL)` is [`Direction::SpeedAbove`], else
    /// `a >= a_bound (1 - REACH_TOL)` [`Direction::AccelerationAbove`] and
    /// `a <= -a_bound (1 - REACH_TOL)` [`Direction::AccelerationBelow`]. A point of a
    /// solution there is shaped by the box, not by a constraint (unless a constraint lies
    /// exactly on the bound: bounds are to be set beyond every physical limit).
    pub fn reached(&self, a: f64, b: f64) -> Option<Direction> {
        let near = |x: f64, bound: f64| x >= bound * (1.0 - REACH_TOL);
        if near(b, self.b_bound) {
            Some(Direction::SpeedAbove)
        } else if near(a, self.a_bound) {
            Some(Direction::AccelerationAbove)
        } else if near(-a, self.a_bound) {
            Some(Direction::AccelerationBelow)
        } else {
            None
        }
    }
}

/// A direction in which no constraint bounds a region: the edge of the [`RegionBounds`] box
/// that a solution reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Direction {
    /// `b = sdot^2` is unbounded above: the top edge `b = b_bound`.
    SpeedAbove,
    /// `a = sddot` is unbounded above: the right edge `a = a_bound`.
    AccelerationAbove,
    /// `a = sddot` is unbounded below: the left edge `a = -a_bound`.
    AccelerationBelow,
}

impl Direction {
    /// A short description for people ("the speed above", ...).
    pub fn describe(self) -> &'static str {
        match self {
            Direction::SpeedAbove => "the speed above",
            Direction::AccelerationAbove => "the acceleration above",
            Direction::AccelerationBelow => "the acceleration below (the deceleration)",
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_checked_and_reached() {
        assert!(RegionBounds::new(0.0, 1.0).is_err());
        assert!(RegionBounds::new(1.0, f64::NAN).is_err());
        assert!(RegionBounds::new(1.0, f64::INFINITY).is_err());
        assert!(RegionBounds::new(1.0, 2.0 * MAX_REGION_BOUND).is_err());
        let b = RegionBounds::new(10.0, 100.0).unwrap();
        assert_eq!((b.a_bound(), b.b_bound()), (10.0, 100.0));
        assert_eq!(b.reached(0.0, 100.0), Some(Direction::SpeedAbove));
        assert_eq!(b.reached(10.0, 5.0), Some(Direction::AccelerationAbove));
        assert_eq!(b.reached(-10.0, 5.0), Some(Direction::AccelerationBelow));
        assert_eq!(b.reached(9.99, 99.9), None);
        let read: RegionBounds =
            serde_json::from_str(r#"{"a_bound": 10, "b_bound": 100}"#).unwrap();
        assert_eq!(read, b);
        assert_eq!(
            serde_json::to_string(&b).unwrap(),
            r#"{"a_bound":10.0,"b_bound":100.0}"#
        );
        let bad = serde_json::from_str::<RegionBounds>(r#"{"a_bound": -1, "b_bound": 100}"#);
        assert!(bad.unwrap_err().to_string().contains("a_bound"));
    }
}
