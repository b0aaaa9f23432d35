//! Helpers shared by the unit tests of this crate.

use crate::bounds::RegionBounds;
use crate::region::{Bound, HalfPlane, Limit, Source};

/// The bounds of the regions of the unit tests (the defaults).
pub(crate) const BOUNDS: RegionBounds = RegionBounds::DEFAULT;

/// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
pub(crate) struct Lcg(pub(crate) u64);

impl Lcg {
    /// The next number in [-1, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The half-plane `alpha a + beta b <= gamma` as the upper bound of `row`.
pub(crate) fn upper(alpha: f64, beta: f64, gamma: f64, row: usize) -> HalfPlane {
    HalfPlane {
        alpha,
        beta,
        gamma,
        source: Source::Row(Limit {
            row,
            bound: Bound::Upper,
        }),
    }
}
