//! The canonical form at one path sample, serial (Eq 40) or parallel (Eq 41), and the choice
//! of construction for the parallel region.

use crate::bounds::RegionBounds;
use crate::error::PolygonError;
use crate::parallel::ParallelRows;
use crate::region::Region;
use crate::serial::SerialRows;

/// How to build the region of a parallel form (docs/algorithm.md). The serial form has one
/// construction and ignores it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Exact elimination of the null-space coordinate ([`ParallelRows::region_exact`]).
    #[default]
    Exact,
    /// The paper's subsets, corrected to the convex hull of the union of the polygons
    /// `P_j,bound` ([`ParallelRows::region_by_subsets`]).
    Subsets,
}

/// The path-projected constraints at one sample.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraints {
    /// `lo <= c a + d b + e <= hi` (Eq 40; every row constrains the path directly).
    Serial(SerialRows),
    /// `c a + d b + e = Abar Lambda`, `lo <= Lambda <= hi` (Eq 41; rows coupled through a redundant vector `Lambda`).
    Parallel(ParallelRows),
}

impl Constraints {
    /// The admissible region in the `(a, b)` plane within `bounds`, by `method` for the
    /// parallel form.
    pub fn region(&self, method: Method, bounds: RegionBounds) -> Result<Region, PolygonError> {
        match self {
            Constraints::Serial(rows) => rows.region(bounds),
            Constraints::Parallel(rows) => match method {
                Method::Exact => rows.region_exact(bounds),
                Method::Subsets => rows.region_by_subsets(bounds),
            },
        }
    }
}

impl From<SerialRows> for Constraints {
    fn from(rows: SerialRows) -> Constraints {
        Constraints::Serial(rows)
    }
}

impl From<ParallelRows> for Constraints {
    fn from(rows: ParallelRows) -> Constraints {
        Constraints::Parallel(rows)
    }
}

/// Anything a sample function may return for the NFB ([`crate::sample_regions`]): constraints to turn
/// into a region with the given method and bounds, or a region already built.
pub trait IntoRegion {
    /// The region, built with `method` within `bounds` where that applies.
    fn into_region(self, method: Method, bounds: RegionBounds) -> Result<Region, PolygonError>;
}

impl IntoRegion for Region {
    fn into_region(self, _method: Method, _bounds: RegionBounds) -> Result<Region, PolygonError> {
        Ok(self)
    }
}

impl IntoRegion for Constraints {
    fn into_region(self, method: Method, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.region(method, bounds)
    }
}

impl IntoRegion for SerialRows {
    fn into_region(self, _method: Method, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.region(bounds)
    }
}

impl IntoRegion for ParallelRows {
    fn into_region(self, method: Method, bounds: RegionBounds) -> Result<Region, PolygonError> {
        Constraints::Parallel(self).region(method, bounds)
    }
}

impl IntoRegion for &Constraints {
    fn into_region(self, method: Method, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.region(method, bounds)
    }
}
