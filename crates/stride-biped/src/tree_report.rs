//! Why a tree robot's step has no answer, for people: where the admissible band closes and
//! which named rows bound it, or where no constraint limits the step (the `infeasible` and
//! `unbounded` of `stride solve`'s summary, and the reason of a sweep point).

use stride_phase::{Infeasible, InfeasibleReason, Unbounded};
use stride_polygon::{RegionBounds, Side};

use crate::diagnosis::diagnose_tree;
use crate::solve::{named_sources, unbounded_in, InfeasibleSummary, UnboundedSummary};
use crate::tree_solve::{TreeOutcome, TreeSolution};
use crate::tree_step::TreeStep;

/// The names of the rows of the region at `(s, side)` (none where the rows fail).
fn rows_at(step: &TreeStep, s: f64, side: Side) -> Vec<String> {
    let phase = step.phase(s, side);
    step.rows(s, side)
        .map(|(_, r)| step.row_names(phase, r.underactuated))
        .unwrap_or_default()
}

/// Why no step exists, with the rows named: where the band closes (`inf.s`, its phase and
/// the points on the ground) and the rows that bound the speeds from above and below there;
/// where no motion is admissible at all (`empty_region`), the limits that conflict there and
/// what would have to change ([`diagnose_tree`], within the regions' `bounds`).
pub fn infeasible_summary(
    step: &TreeStep,
    inf: &Infeasible,
    bounds: &RegionBounds,
) -> InfeasibleSummary {
    let s = inf.s.clamp(0.0, 1.0);
    let names = rows_at(step, s, Side::Before);
    let (upper, lower) = (
        named_sources(&names, &inf.upper),
        named_sources(&names, &inf.lower),
    );
    // An empty region found at the start of a segment lies on the later side of its
    // breakpoint; the rows bounding the band are those of the last region before it.
    let diagnosis = matches!(inf.reason, InfeasibleReason::EmptyRegion)
        .then(|| diagnose_tree(step, s, Side::After, bounds))
        .flatten();
    let side = match diagnosis {
        Some(_) => Side::After,
        None => Side::Before,
    };
    let phase = step.phase(s, side);
    let on_ground = step
        .contact_names(&step.path().phases()[phase].contacts)
        .join(", ");
    let head = format!(
        "no step: at s = {:.4} (phase {phase}, on {on_ground})",
        inf.s
    );
    let reason = inf.reason.code().replace('_', " ");
    let message = if let Some(d) = &diagnosis {
        format!("{head} {}", d.sentence())
    } else if upper.is_empty() && lower.is_empty() {
        format!(
            "{head} no motion is admissible ({reason}: no speed and acceleration satisfy the \
             limits together)"
        )
    } else {
        let list = |v: &[String]| {
            if v.is_empty() {
                "nothing".to_string()
            } else {
                v.join(", ")
            }
        };
        format!(
            "{head} the admissible speeds close ({reason}); bounded above by {} and below by {}",
            list(&upper),
            list(&lower)
        )
    };
    let (conflict, remedies) =
        diagnosis.map_or_else(Default::default, |d| (d.conflict, d.remedies));
    InfeasibleSummary {
        s: inf.s,
        reason: inf.reason.code().to_string(),
        upper,
        lower,
        conflict,
        remedies,
        message,
    }
}

/// Where no constraint limits the step (its phase named), within the regions' `bounds`.
pub fn unbounded_summary(
    step: &TreeStep,
    u: &Unbounded,
    bounds: &RegionBounds,
) -> UnboundedSummary {
    let phase = format!("phase {}", step.phase(u.s.clamp(0.0, 1.0), Side::Before));
    unbounded_in(&phase, u, bounds)
}

/// Why the solved step `sol` of `step` (solved within the regions' `bounds`) is not
/// certified ok: the infeasible or unbounded message, or the status text of a step that a
/// check does not certify; `None` for a certified step.
pub fn not_ok_reason(step: &TreeStep, sol: &TreeSolution, bounds: &RegionBounds) -> Option<String> {
    match &sol.outcome {
        TreeOutcome::Infeasible(i) => Some(infeasible_summary(step, i, bounds).message),
        TreeOutcome::Unbounded(u) => Some(unbounded_summary(step, u, bounds).message),
        TreeOutcome::Step(_) => (!sol.status.is_ok()).then(|| sol.status.to_string()),
    }
}
