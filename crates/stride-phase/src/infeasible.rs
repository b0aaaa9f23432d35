//! A step that cannot be walked, as a value: where the admissible band closes and which
//! constraints conflict there (docs/algorithm.md): when no step exists, say where and why.

use serde::{Deserialize, Serialize};
use stride_polygon::Source;

/// Why no step exists.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum InfeasibleReason {
    /// No `(a, b)` is admissible at `s`: the band `[b_min, b_max]` closes there.
    EmptyRegion,
    /// At a breakpoint the one-sided bands `[b_min(s_c-), b_max(s_c-)]` and
    /// `[b_min(s_c+), b_max(s_c+)]` do not overlap, so no continuous `sdot` passes.
    DisjointAtBreakpoint,
    /// A branch of the switching curve, integrated from the NFB point at `seed_s`, falls to
    /// the lower boundary `b_min` (or `b = 0`) at `s`: every state before `s` (backward
    /// branch) or after it (forward branch) is then trapped, so no trajectory crosses `s`.
    SwitchingCurveAtLowerBoundary {
        /// Where the branch starts on the NFB.
        seed_s: f64,
    },
    /// The prescribed speed at an end (rest) is outside the admissible band there.
    BoundaryNotAdmissible,
    /// The trajectory from the prescribed start (or end) speed falls to the lower boundary
    /// before it meets the switching curve.
    ProfileAtLowerBoundary,
    /// Reachability solver: no admissible sequence passes the grid node at `s` (its
    /// controllable set is empty).
    NotControllable,
    /// Reachability solver: no speed `v` with `v^2` reachable from `v^2` (periodic step).
    NoPeriodicSpeed,
}

impl InfeasibleReason {
    /// The reason's name, as its JSON `kind` spells it (`empty_region`,
    /// `disjoint_at_breakpoint`, `switching_curve_at_lower_boundary`,
    /// `boundary_not_admissible`, `profile_at_lower_boundary`, `not_controllable`,
    /// `no_periodic_speed`).
    pub fn code(&self) -> &'static str {
        match self {
            InfeasibleReason::EmptyRegion => "empty_region",
            InfeasibleReason::DisjointAtBreakpoint => "disjoint_at_breakpoint",
            InfeasibleReason::SwitchingCurveAtLowerBoundary { .. } => {
                "switching_curve_at_lower_boundary"
            }
            InfeasibleReason::BoundaryNotAdmissible => "boundary_not_admissible",
            InfeasibleReason::ProfileAtLowerBoundary => "profile_at_lower_boundary",
            InfeasibleReason::NotControllable => "not_controllable",
            InfeasibleReason::NoPeriodicSpeed => "no_periodic_speed",
        }
    }
}

/// No step exists: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasible {
    /// Path parameter where the admissible band closes.
    pub s: f64,
    /// What closes it.
    pub reason: InfeasibleReason,
    /// The constraints that bound the speed from above there: the edges at the top of the
    /// region, or the acceleration limit that drives a branch down.
    pub upper: Vec<Source>,
    /// The constraints that bound the speed from below there: the edges at the bottom of the
    /// region (`NonNegativeSpeed` for `b >= 0`).
    pub lower: Vec<Source>,
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod code_tests {
    use super::*;

    #[test]
    fn the_code_is_the_json_kind() {
        for r in [
            InfeasibleReason::EmptyRegion,
            InfeasibleReason::DisjointAtBreakpoint,
            InfeasibleReason::SwitchingCurveAtLowerBoundary { seed_s: 0.5 },
            InfeasibleReason::BoundaryNotAdmissible,
            InfeasibleReason::ProfileAtLowerBoundary,
            InfeasibleReason::NotControllable,
            InfeasibleReason::NoPeriodicSpeed,
        ] {
            let json = serde_json::to_value(r).unwrap();
            assert_eq!(json["kind"], r.code());
        }
    }
}
