//! Generic admissible regions in the `(a, b) = (sddot, sdot^2)` plane from path-projected
//! linear constraints (the paper's Appendix, SPEC 6). Knows nothing about bipeds.

pub mod region;
pub mod side;

pub use region::{Bound, HalfPlane, Limit, Region, Slice, Source, Vertex};
pub use side::Side;
