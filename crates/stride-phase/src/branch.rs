//! Solution curves in the `(s, b = sdot^2)` plane: the branches of the switching curve
//! (Steps 3-5), the trajectories from the prescribed start and end speeds (Step 6), and the
//! followable arcs of the NFB. Between its nodes a branch is the cubic Hermite interpolant of
//! `b` and `db/ds = 2a` (fourth-order accurate for RK4 nodes).

use stride_polygon::Source;

/// Which acceleration a branch applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Control {
    /// `a = a_max(s, b)`, integrated forward.
    MaxAcceleration,
    /// `a = a_min(s, b)`, integrated backward.
    MinAcceleration,
    /// On the NFB, `a = b_max'(s) / 2`, where the top of the region is an edge wide enough
    /// for it (a boundary arc, e.g. a speed limit).
    FollowBoundary,
}

/// What a branch is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchRole {
    /// Part of the switching curve (from a critical point, an end of the NFB or an arc).
    Switching,
    /// From the prescribed speed at `s = 0` (Step 6).
    Start,
    /// From the prescribed speed at `s = 1` (Step 6).
    End,
}

/// Why a branch stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Termination {
    /// It reached `s = 0` (backward) or `s = 1` (forward).
    PathEnd,
    /// It crossed the NFB (`b > b_max`, including the lower of the two limits at a
    /// breakpoint): it entered the non-feasible region.
    UpperBoundary,
    /// It fell below the lower boundary `b_min` (or `b = 0`).
    LowerBoundary,
    /// It met the earlier branch with this index (in [`crate::PhasePlane::branches`]).
    MetBranch(usize),
    /// A followable arc of the NFB ends here.
    ArcEnd,
}

/// A node of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchNode {
    /// Path parameter.
    pub s: f64,
    /// `b = sdot^2`.
    pub b: f64,
    /// `a = sddot = (db/ds) / 2`.
    pub a: f64,
    /// The constraint saturated by `a` (the speed limit on an arc).
    pub source: Source,
}

/// A solution curve of the phase plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// What it is for.
    pub role: BranchRole,
    /// Which acceleration it applies.
    pub control: Control,
    /// Nodes in increasing `s` (a breakpoint appears twice, with the accelerations before
    /// and after it).
    pub nodes: Vec<BranchNode>,
    /// Why it stops (at its last node in the direction of integration).
    pub termination: Termination,
}

impl Branch {
    /// The interval of `s` it covers.
    pub fn s_range(&self) -> (f64, f64) {
        match (self.nodes.first(), self.nodes.last()) {
            (Some(f), Some(l)) => (f.s, l.s),
            _ => (f64::NAN, f64::NAN),
        }
    }

    /// Whether it covers an interval of positive length.
    pub fn has_length(&self) -> bool {
        let (lo, hi) = self.s_range();
        hi > lo
    }

    /// `b(s)` and `db/ds` by cubic Hermite interpolation, `None` outside its range.
    pub fn value_at(&self, s: f64) -> Option<(f64, f64)> {
        let n = &self.nodes;
        let (lo, hi) = self.s_range();
        if !(s >= lo && s <= hi) {
            return None;
        }
        if n.len() == 1 {
            return Some((n[0].b, 2.0 * n[0].a));
        }
        let k = n.partition_point(|x| x.s <= s).clamp(1, n.len() - 1);
        let (p, q) = (n[k - 1], n[k]);
        Some(hermite(p.s, p.b, 2.0 * p.a, q.s, q.b, 2.0 * q.a, s))
    }

    /// The node nearest to `s` (for the saturated constraint at interpolated points).
    pub fn nearest_node(&self, s: f64) -> Option<BranchNode> {
        self.nodes
            .iter()
            .copied()
            .min_by(|x, y| (x.s - s).abs().total_cmp(&(y.s - s).abs()))
    }
}

/// The cubic Hermite interpolant through `(x0, y0)` with slope `m0` and `(x1, y1)` with slope
/// `m1`, and its derivative, at `x` (the left value if `x1 == x0`).
pub(crate) fn hermite(x0: f64, y0: f64, m0: f64, x1: f64, y1: f64, m1: f64, x: f64) -> (f64, f64) {
    let h = x1 - x0;
    if h == 0.0 {
        return (y0, m0);
    }
    hermite_unit((x - x0) / h, h, (y0, m0), (y1, m1))
}

/// [`hermite`] at `t = (x - x0) / h` given directly, `h = x1 - x0 != 0` (so that a point
/// next to an end need not be rounded to an `x` first).
pub(crate) fn hermite_unit(
    t: f64,
    h: f64,
    (y0, m0): (f64, f64),
    (y1, m1): (f64, f64),
) -> (f64, f64) {
    let (t2, t3) = (t * t, t * t * t);
    let value = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * h * m0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * h * m1;
    let slope = (6.0 * t2 - 6.0 * t) / h * y0
        + (3.0 * t2 - 4.0 * t + 1.0) * m0
        + (-6.0 * t2 + 6.0 * t) / h * y1
        + (3.0 * t2 - 2.0 * t) * m1;
    (value, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_reproduces_cubics() {
        let c = |x: f64| 1.0 + 2.0 * x - 3.0 * x * x + 0.5 * x * x * x;
        let dc = |x: f64| 2.0 - 6.0 * x + 1.5 * x * x;
        let (x0, x1) = (0.2, 0.7);
        for x in [0.2, 0.33, 0.5, 0.7] {
            let (v, d) = hermite(x0, c(x0), dc(x0), x1, c(x1), dc(x1), x);
            assert!((v - c(x)).abs() < 1e-14 && (d - dc(x)).abs() < 1e-13);
        }
    }

    #[test]
    fn value_between_nodes() {
        let node = |s: f64, b: f64, a: f64| BranchNode {
            s,
            b,
            a,
            source: Source::NonNegativeSpeed,
        };
        // b = 1 + 2 s (a = 1), with a breakpoint node repeated at 0.5.
        let br = Branch {
            role: BranchRole::Start,
            control: Control::MaxAcceleration,
            nodes: vec![
                node(0.0, 1.0, 1.0),
                node(0.5, 2.0, 1.0),
                node(0.5, 2.0, 1.0),
                node(1.0, 3.0, 1.0),
            ],
            termination: Termination::PathEnd,
        };
        for s in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let (b, db) = br.value_at(s).unwrap();
            assert!((b - 1.0 - 2.0 * s).abs() < 1e-14 && (db - 2.0).abs() < 1e-13);
        }
        assert!(br.value_at(1.1).is_none());
        assert!(br.has_length());
    }
}
