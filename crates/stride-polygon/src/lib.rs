//! Generic admissible regions in the `(a, b) = (sddot, sdot^2)` plane from path-projected
//! linear constraints (the paper's Appendix, docs/algorithm.md). Knows nothing about the system the
//! constraints come from.
//!
//! - [`SerialRows`] (Eq 40): `lo <= c a + d b + e <= hi`, an intersection of strips.
//! - [`ParallelRows`] (Eqs 41-42): `c a + d b + e = Abar Lambda`, `lo <= Lambda <= hi`, with
//!   a one-dimensional null space of `Abar`; built exactly by eliminating the null-space
//!   coordinate ([`Elimination`], Fourier-Motzkin) or by the paper's subsets (convex hull of
//!   the union of the serial polygons `P_j,bound`, docs/algorithm.md).
//! - [`Region`]: the convex polygon, with `b_max` (the NFB), `b_min`, slices
//!   `[a_min(b), a_max(b)]` and the constraint behind every edge.
//! - [`sample_regions`]: the regions and their bands on a grid of samples ([`sample_grid`]), sequential or parallel.
//! - [`SerialView`] and [`FamilyView`]: the same regions from borrowed slices (e.g. a
//!   caller's fixed-size arrays), the parallel one from a null-space family the caller
//!   already knows, so that `Abar` is not factored.
//!
//! The serial and exact constructions allocate nothing but the region's vertex list: their
//! working buffers are kept per thread and reused.
//!
//! Every construction clips to the box of a [`RegionBounds`] (`|a| <= a_bound`,
//! `b <= b_bound`, defaults `1e6`); its edges are labelled [`Source::BoundingBox`], and a
//! solution that reaches them is reported by the solvers as unbounded in a [`Direction`].
//!
//! The numerical tolerances of the constructions are fixed constants, not options: they are
//! listed with their values in [`tolerances`] (see `docs/algorithm.md`, "The admissible
//! region"). [`faer`] is re-exported for the matrix `Abar` of a [`ParallelRows`].

mod bounds;
mod constraints;
mod echelon;
mod elimination;
mod error;
mod hull;
mod parallel;
mod region;
mod sampling;
mod serial;
mod side;
mod subsets;
#[cfg(test)]
mod test_support;
mod workspace;

pub use faer;

pub use bounds::{Direction, RegionBounds, MAX_REGION_BOUND};
pub use constraints::{Constraints, IntoRegion, Method};
pub use elimination::{row_t_interval, Elimination, FamilyView};
pub use error::PolygonError;
pub use parallel::ParallelRows;
pub use region::{Bound, HalfPlane, Limit, Region, Slice, Source, Vertex};
pub use sampling::{
    band, sample_grid, sample_regions, Band, RegionSample, RegionSamples, SampleError,
};
pub use serial::{SerialRows, SerialView};
pub use side::Side;
pub use subsets::SubsetPolygon;

/// The fixed numerical tolerances of the constructions (all relative to the scale of the
/// quantity compared). They are not options: the results of the crate are defined with
/// these values.
pub mod tolerances {
    pub use crate::bounds::REACH_TOL;
    pub use crate::elimination::{FEASIBILITY_TOL, NULL_TINY};
    pub use crate::hull::HULL_MERGE;
    pub use crate::parallel::RANK_PIVOT_RATIO;
    pub use crate::region::{CLIP_TOL, DEGENERATE_NORMAL};
    pub use crate::sampling::BREAKPOINT_MERGE;
    pub use crate::subsets::SUBSET_PIVOT_RATIO;
}
