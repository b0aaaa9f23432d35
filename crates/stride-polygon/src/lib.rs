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
//! Tolerances (all relative): [`CLIP_TOL`] (vertex on a line), [`DEGENERATE_NORMAL`]
//! (row without `(a, b)` dependence), [`RANK_PIVOT_RATIO`] (rank of `Abar`),
//! [`SUBSET_PIVOT_RATIO`] (singular subset block), [`HULL_MERGE`] (same vertex from two
//! subset polygons), [`NULL_TINY`] (null-vector component
//! treated as zero), [`FEASIBILITY_TOL`] (choice of `Lambda` on the boundary). See
//! `docs/algorithm.md`, "The admissible region".

pub mod bounds;
pub mod constraints;
mod echelon;
pub mod elimination;
pub mod error;
mod hull;
pub mod parallel;
pub mod region;
pub mod sampling;
pub mod serial;
pub mod side;
pub mod subsets;
#[cfg(test)]
mod test_support;
mod workspace;

pub use bounds::{Direction, RegionBounds, MAX_REGION_BOUND, REACH_TOL};
pub use constraints::{Constraints, IntoRegion, Method};
pub use elimination::{row_t_interval, Elimination, FamilyView, FEASIBILITY_TOL, NULL_TINY};
pub use error::PolygonError;
pub use hull::HULL_MERGE;
pub use parallel::{ParallelRows, RANK_PIVOT_RATIO};
pub use region::{
    Bound, HalfPlane, Limit, Region, Slice, Source, Vertex, CLIP_TOL, DEGENERATE_NORMAL,
};
pub use sampling::{
    band, sample_grid, sample_regions, Band, RegionSample, RegionSamples, SampleError,
};
pub use serial::{SerialRows, SerialView};
pub use side::Side;
pub use subsets::{SubsetPolygon, SUBSET_PIVOT_RATIO};
