//! Conditions on the speed at the ends of the step (Step 6 of Section 4.1).

use serde::{Deserialize, Serialize};

/// What is required of `sdot(0)` and `sdot(1)`. A free end takes the largest admissible speed
/// (`sdot_i_max` or `sdot_f_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Boundary {
    /// A step of a periodic gait: `sdot(0) = sdot(1) = v`, the largest such `v`
    /// (Step 6: `v = min(sdot_i_max, sdot_f_max)`).
    #[default]
    Periodic,
    /// The first step of a walk: `sdot(0) = 0`, `sdot(1)` free.
    FromRest,
    /// The last step of a walk: `sdot(0)` free, `sdot(1) = 0`.
    ToRest,
    /// A single motion from rest to rest: `sdot(0) = sdot(1) = 0`.
    RestToRest,
}

impl Boundary {
    /// Whether the step starts at rest.
    pub fn starts_at_rest(self) -> bool {
        matches!(self, Boundary::FromRest | Boundary::RestToRest)
    }

    /// Whether the step ends at rest.
    pub fn ends_at_rest(self) -> bool {
        matches!(self, Boundary::ToRest | Boundary::RestToRest)
    }
}
