//! Step 2: the critical points of the NFB and the other points the switching curve is built
//! from (docs/algorithm.md). Each is a point of the NFB from which the backward branch with
//! `a_min`, the forward branch with `a_max`, or both stay feasible:
//! - tangent points: where `g_lo` (backward) or `g_hi` (forward) changes sign from positive
//!   to non-positive between two samples with the same top vertex, located by a bracketed
//!   secant search with the exact region and a finite-difference slope of the top vertex
//!   (for a vertex top `g_lo = g_hi = f`, the sink-to-source change of the paper);
//! - corners: where the top vertex changes to a neighbouring vertex (the edge between them is
//!   horizontal there, `b_max` has a convex kink and `a*` jumps from `a_P` to `a_Q`), located
//!   by a secant search on `b_P - b_Q` where both vertices exist at both samples, else by
//!   bisection on which vertex is the top (a vertex joins or leaves the region next to the
//!   change), and critical when some `a` between `a_P` and `a_Q` has `b_max'(s-) <= 2 a <=
//!   b_max'(s+)`. Where a new constraint cuts the top instead (the old vertex is gone at the
//!   next sample, the new one absent at the previous), `b_max` has a concave kink, which is
//!   not located unless a tangent test changes sign beside it. Several changes inside one sample interval are separated by
//!   halving it; a region found empty next to a change ends the solve as infeasible;
//! - discontinuities: at a breakpoint the effective limit is the lower of `b_max(s_c-)` and
//!   `b_max(s_c+)`; it is critical unless the NFB is a source just before it or a sink just
//!   after it (on a side where it is the NFB: only there is its slope needed, that of `b_max`
//!   itself where the top vertex does not last for the difference), and the backward
//!   (forward) branch is integrated where the side before (after) is inside its band or a
//!   sink (source), a followable side being covered by its arc;
//! - the ends `s = 0` (if a source) and `s = 1` (if a sink), where the NFB meets the ends of
//!   the path (the paper's `D_f` of Fig. 8(b)); not reported as critical points;
//! - followable arcs: runs of samples where the top is a horizontal edge wide enough for
//!   `a = b_max'/2` (e.g. a pure speed limit), which are part of the switching curve
//!   themselves, bounded by the tangent points of `g_lo` and `g_hi`.

use serde::{Deserialize, Serialize};
use stride_polygon::Region;

use crate::branch::{Branch, BranchNode, BranchRole, Control, Termination};
use crate::field::RegionField;
use crate::grid::{vertex_with, Difference, Pair, Probe};
use crate::nfb::{top_vertex, Class, Top};
use crate::root::illinois;

/// What makes a point of the NFB critical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum CriticalKind {
    /// `f = 2 a* - b_max'` changes from positive (sink) to negative (source), or the end of
    /// a sink or the start of a source at a followable arc.
    Tangent,
    /// A convex kink of the NFB where the active pair of constraints changes.
    Corner,
    /// The jump of the NFB at a breakpoint.
    Discontinuity,
}

/// A critical point of the NFB (Step 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CriticalPoint {
    /// Path parameter.
    pub s: f64,
    /// `sdot = sqrt(b_max)` there (the effective limit at a breakpoint).
    pub sdot: f64,
    /// Its kind.
    pub kind: CriticalKind,
}

/// A point of the NFB to integrate from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seed {
    /// Path parameter.
    pub s: f64,
    /// `b` on the NFB.
    pub b: f64,
    /// Segment of the backward branch, if one is integrated.
    pub backward: Option<usize>,
    /// Segment of the forward branch, if one is integrated.
    pub forward: Option<usize>,
}

/// The result of Step 2.
pub(crate) struct Analysis {
    /// Critical points in increasing `s`.
    pub critical: Vec<CriticalPoint>,
    /// Points to integrate from.
    pub seeds: Vec<Seed>,
    /// Followable arcs of the NFB.
    pub arcs: Vec<Branch>,
    /// An empty region found between two samples (where the band closes just past a change
    /// of the top vertex): its segment and an interval `[lo, hi]` with the region non-empty
    /// at `lo` and empty at `hi`.
    pub empty: Option<(usize, f64, f64)>,
}

/// How many times a sample interval is halved to separate several changes of the top
/// vertex inside it.
const MAX_SPLITS: usize = 8;

/// The width, as a fraction of the sample interval, to which a change of the top vertex is
/// first located by bisection (enough to decide whether the corner is critical).
const COARSE: f64 = 1.0e-2;

/// How many sample intervals a tangent point's bracket is widened by at most.
const MAX_WIDEN: usize = 4;

/// Offset, as a fraction of the segment, of the one-sided tops looked up on either side of a
/// located change of the top.
const SIDE_OFFSET: f64 = 1.0e-8;

/// Relative tolerance below the top of a side's band at a breakpoint within which the
/// speed there is at that top (so that the nature of its NFB matters).
const BREAKPOINT_TOP_TOL: f64 = 1.0e-10;

/// Which sign test a tangent point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Test {
    /// `g_lo`: the end of a sink (backward branch).
    Lo,
    /// `g_hi`: the start of a source (forward branch).
    Hi,
    /// `f`, both at a vertex top.
    Both,
}

impl Test {
    fn value(self, t: &Top) -> f64 {
        match self {
            Test::Lo => t.g_lo(),
            Test::Hi => t.g_hi(),
            Test::Both => t.f(),
        }
    }
}

/// A located tangent point.
struct Tangent {
    top: Top,
    test: Test,
}

struct Analyser<'p, 'a, F: ?Sized> {
    probe: &'p Probe<'a, F>,
    s_tol: f64,
    out: Analysis,
}

/// Recomputes, by central differences of step `delta` (two region evaluations each), the
/// rough slopes of the tops (`tops[k]` for segment `k`) where they can matter: where the
/// sign of `g_lo` or `g_hi` differs from a neighbour's (a wrong sign there would make or hide
/// a tangent point); and the slopes the samples could not give at all (a non-empty region
/// between two empty ones), by the nearest difference that stays on non-empty regions.
pub(crate) fn refine<F: RegionField + ?Sized>(probe: &Probe<'_, F>, tops: &mut [Vec<Top>]) {
    let signs = |t: &Top| (t.g_lo() > 0.0, t.g_hi() > 0.0);
    for (seg, ts) in tops.iter_mut().enumerate() {
        let m = ts.len();
        let todo: Vec<usize> = (0..m)
            .filter(|&i| {
                if ts[i].slope.is_nan() {
                    return true;
                }
                if !ts[i].rough {
                    return false;
                }
                let own = signs(&ts[i]);
                let left = i.checked_sub(1).map(|j| signs(&ts[j]));
                let right = (i + 1 < m).then(|| signs(&ts[i + 1]));
                left.is_some_and(|x| x != own) || right.is_some_and(|x| x != own)
            })
            .collect();
        for i in todo {
            let t = &mut ts[i];
            if let Some(slope) = probe.slope(seg, t.s, t.pair, t.b_max, Difference::Central) {
                t.slope = slope;
                t.rough = false;
            }
        }
    }
}

/// Runs Step 2 on the tops of every segment (`tops[k]` for segment `k`, all regions
/// non-empty).
pub(crate) fn analyse<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    tops: &[Vec<Top>],
    s_tol: f64,
) -> Analysis {
    let mut an = Analyser {
        probe,
        s_tol,
        out: Analysis {
            critical: Vec::new(),
            seeds: Vec::new(),
            arcs: Vec::new(),
            empty: None,
        },
    };
    for (k, t) in tops.iter().enumerate() {
        an.segment(k, t);
    }
    an.ends(tops);
    an.out
        .critical
        .sort_by(|x, y| x.s.total_cmp(&y.s).then(x.sdot.total_cmp(&y.sdot)));
    an.out
}

impl<F: RegionField + ?Sized> Analyser<'_, '_, F> {
    /// The top at `s` in segment `seg` as seen from vertex `pair`, with the slope of its
    /// height by the difference `diff`.
    fn top_with(&self, seg: usize, s: f64, pair: Pair, diff: Difference) -> Option<Top> {
        let r = self.probe.region(seg, s);
        let v = vertex_with(&r, pair)?;
        let mut top = Top::of(&r, s)?;
        if top.pair != pair {
            let slice = r.slice(v.b)?;
            top.pair = pair;
            top.b_max = v.b;
            top.a_lo = slice.a_min;
            top.a_hi = slice.a_max;
        }
        top.slope = self.probe.slope(seg, s, pair, v.b, diff)?;
        Some(top)
    }

    /// The root of `test` between `left` (value > 0) and `right` (value <= 0), tops of the
    /// same vertex. The search sees the slope by the short difference of [`Probe::slope`]
    /// only; where that and the samples' longer differences disagree on a sign at an end
    /// (the root is within the long difference's error of a sample), the bracket is widened
    /// by sample intervals, at most [`MAX_WIDEN`] times, until the short differences bracket
    /// it.
    fn tangent(&self, seg: usize, left: &Top, right: &Top, test: Test) -> Option<Tangent> {
        let pair = left.pair;
        let value = |s: f64| {
            self.top_with(seg, s, pair, Difference::Central)
                .map(|t| test.value(&t))
        };
        let width = right.s - left.s;
        let (s0, s1) = (self.probe.segments[seg].s0, self.probe.segments[seg].s1);
        let (mut l, mut r) = ((left.s, value(left.s)?), (right.s, value(right.s)?));
        for _ in 0..MAX_WIDEN {
            if l.1 > 0.0 && r.1 <= 0.0 {
                break;
            }
            if l.1 <= 0.0 {
                r = l;
                let s = (l.0 - width).max(s0);
                l = (s, value(s)?);
            } else {
                l = r;
                let s = (r.0 + width).min(s1);
                r = (s, value(s)?);
            }
        }
        if !(l.1 > 0.0 && r.1 <= 0.0) {
            return None;
        }
        let bracket = illinois(
            |s| value(s).map(|v| -v),
            (l.0, -l.1),
            (r.0, -r.1),
            self.s_tol,
            60,
        );
        let s = 0.5 * (bracket.neg + bracket.pos);
        let top = self.top_with(seg, s, pair, Difference::Central)?;
        Some(Tangent { top, test })
    }

    /// Sign changes of the tests between two tops of the same vertex.
    fn tangents(&self, seg: usize, left: &Top, right: &Top) -> Vec<Tangent> {
        if !left.slope.is_finite() || !right.slope.is_finite() {
            return Vec::new();
        }
        let tests: &[Test] = if !left.is_edge() && !right.is_edge() {
            &[Test::Both]
        } else {
            &[Test::Lo, Test::Hi]
        };
        tests
            .iter()
            .filter(|t| t.value(left) > 0.0 && t.value(right) <= 0.0)
            .filter_map(|&t| self.tangent(seg, left, right, t))
            .collect()
    }

    fn add_tangent(&mut self, seg: usize, t: &Tangent) {
        let (backward, forward) = match t.test {
            Test::Lo => (Some(seg), None),
            Test::Hi => (None, Some(seg)),
            Test::Both => (Some(seg), Some(seg)),
        };
        self.out.seeds.push(Seed {
            s: t.top.s,
            b: t.top.b_max,
            backward,
            forward,
        });
        self.out.critical.push(CriticalPoint {
            s: t.top.s,
            sdot: t.top.b_max.max(0.0).sqrt(),
            kind: CriticalKind::Tangent,
        });
    }

    fn segment(&mut self, seg: usize, tops: &[Top]) {
        // Arc starts (from a `g_lo` root) and ends (from a `g_hi` root) by cell.
        let m = tops.len();
        let mut arc_start: Vec<Option<Top>> = vec![None; m];
        let mut arc_end: Vec<Option<Top>> = vec![None; m];
        for i in 0..m.saturating_sub(1) {
            let (l, r) = (&tops[i], &tops[i + 1]);
            let found = if l.pair == r.pair {
                self.tangents(seg, l, r)
            } else {
                self.changes(seg, l, r, MAX_SPLITS)
            };
            for t in &found {
                self.add_tangent(seg, t);
                match t.test {
                    Test::Lo => arc_start[i] = Some(t.top),
                    Test::Hi => arc_end[i] = Some(t.top),
                    Test::Both => {}
                }
            }
        }
        let followable = |t: &Top| t.is_edge() && t.class() == Class::Followable;
        let mut i = 0;
        while i < m {
            if !followable(&tops[i]) {
                i += 1;
                continue;
            }
            let i0 = i;
            while i + 1 < m && followable(&tops[i + 1]) {
                i += 1;
            }
            let i1 = i;
            let mut nodes: Vec<Top> = Vec::new();
            if i0 > 0 {
                nodes.push(arc_start[i0 - 1].unwrap_or(tops[i0 - 1]));
            }
            nodes.extend_from_slice(&tops[i0..=i1]);
            if i1 + 1 < m {
                nodes.push(arc_end[i1].unwrap_or(tops[i1 + 1]));
            }
            self.out.arcs.push(Branch {
                role: BranchRole::Switching,
                control: Control::FollowBoundary,
                nodes: nodes
                    .iter()
                    .filter(|t| t.slope.is_finite())
                    .map(|t| BranchNode {
                        s: t.s,
                        b: t.b_max,
                        a: 0.5 * t.slope,
                        source: t.source,
                    })
                    .collect(),
                termination: Termination::ArcEnd,
            });
            i += 1;
        }
    }

    /// The changes of the top vertex between two tops `l` and `r` of different vertices:
    /// [`Self::corner`] if the top at the midpoint is one of theirs (a single change), else
    /// the two halves, up to `splits` more times (several vertices take the top within one
    /// sample interval, e.g. a new constraint cutting it just before a corner).
    fn changes(&mut self, seg: usize, l: &Top, r: &Top, splits: usize) -> Vec<Tangent> {
        let mid = 0.5 * (l.s + r.s);
        let m = (splits > 0 && r.s - l.s > self.s_tol)
            .then(|| {
                let v = top_vertex(&self.probe.region(seg, mid))?;
                let pair = (v.incoming, v.outgoing);
                (pair != l.pair && pair != r.pair)
                    .then(|| self.top_with(seg, mid, pair, Difference::Central))
                    .flatten()
            })
            .flatten();
        match m {
            Some(m) => {
                let mut found = self.changes(seg, l, &m, splits - 1);
                found.extend(self.changes(seg, &m, r, splits - 1));
                found
            }
            None => self.corner(seg, l, r),
        }
    }

    /// The top at `s` with the slope of its vertex's height by the difference `diff`, or of
    /// `b_max` itself where the vertex does not last for the difference.
    fn top_at(&self, seg: usize, s: f64, diff: Difference) -> Option<Top> {
        let mut top = Top::of(&self.probe.region(seg, s), s)?;
        top.slope = self
            .probe
            .slope(seg, s, top.pair, top.b_max, diff)
            .or_else(|| self.probe.top_slope(seg, s, top.b_max, diff))?;
        Some(top)
    }

    /// Bisection for where the top stops being vertex `p`, from `[lo, hi]` (`p` the top at
    /// `lo`, not at `hi`) down to a width of `tol`.
    fn bisect_top(
        &self,
        seg: usize,
        p: Pair,
        (mut lo, mut hi): (f64, f64),
        tol: f64,
    ) -> (f64, f64) {
        let is_p = |s: f64| {
            top_vertex(&self.probe.region(seg, s)).map(|v| (v.incoming, v.outgoing)) == Some(p)
        };
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            if is_p(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (lo, hi)
    }

    /// A change of the top vertex between two tops `l` (vertex `P`) and `r` (vertex `Q`):
    /// the corner itself if it is critical, and the tangent points beside it. The change is
    /// located by a secant search on `b_Q - b_P` where both vertices exist at both ends,
    /// else (another vertex of the region joins or leaves next to the change) by bisection
    /// on which vertex is the top, first to [`COARSE`] of the cell and, if the corner is
    /// critical, to the `s` tolerance. Where a new constraint cuts the top the kink is
    /// concave: not located unless a tangent test changes sign beside it.
    fn corner(&mut self, seg: usize, l: &Top, r: &Top) -> Vec<Tangent> {
        let sg = &self.probe.segments[seg];
        let (p, q) = (l.pair, r.pair);
        let region = |s: f64| self.probe.region(seg, s);
        let gap_in =
            |rg: &Region| -> Option<f64> { Some(vertex_with(rg, q)?.b - vertex_with(rg, p)?.b) };
        let gap = |s: f64| gap_in(&region(s));
        let (rl, rr) = (
            self.probe.region_at(seg, l.s),
            self.probe.region_at(seg, r.s),
        );
        // A new constraint cutting the top: the old top vertex is gone after the change and
        // the new one did not exist before it. The kink is concave, never critical; it is
        // located only if a sign change of a test beside it must be resolved.
        let cut = vertex_with(&rr, p).is_none() && vertex_with(&rl, q).is_none();
        let may_have_tangent = [Test::Lo, Test::Hi]
            .iter()
            .any(|t| t.value(l) > 0.0 && t.value(r) <= 0.0);
        if cut && !may_have_tangent {
            return Vec::new();
        }
        let at_ends = (gap_in(&rl), gap_in(&rr));
        let (lo, hi, exact) = match at_ends {
            (Some(g0), Some(g1)) if g0 <= 0.0 && g1 >= 0.0 => {
                let g0 = g0.min(-f64::MIN_POSITIVE);
                let br = illinois(gap, (l.s, g0), (r.s, g1), self.s_tol, 60);
                let s_k = 0.5 * (br.neg + br.pos);
                (s_k, s_k, true)
            }
            _ => {
                let (lo, hi) = self.bisect_top(seg, p, (l.s, r.s), COARSE * (r.s - l.s));
                (lo, hi, false)
            }
        };
        let eps = SIDE_OFFSET * (sg.s1 - sg.s0);
        let (Some(left), Some(right)) = (
            self.top_at(seg, (lo - eps).max(l.s), Difference::Left),
            self.top_at(seg, (hi + eps).min(r.s), Difference::Right),
        ) else {
            let x = (hi + eps).min(r.s);
            if self.probe.region(seg, x).is_empty() {
                self.out.empty.get_or_insert((seg, lo, x));
            }
            return Vec::new();
        };
        let (a_lo, a_hi) = (
            left.a_star().min(right.a_star()),
            left.a_star().max(right.a_star()),
        );
        // The corner is critical when a trajectory through it with an admissible `a` stays
        // below the NFB on both sides: some `a` of the top's range at `s_k` (a single value
        // at a kink of a vertex, the whole edge between the two one-sided `a*` when the top
        // vertex jumps) has `b_max'(s_k-) <= 2 a <= b_max'(s_k+)`: the NFB turns from sink to
        // source there.
        let critical = left.slope.max(2.0 * a_lo) <= right.slope.min(2.0 * a_hi);
        if critical {
            let s_k = if exact {
                lo
            } else {
                let (lo, hi) = self.bisect_top(seg, p, (lo, hi), self.s_tol);
                0.5 * (lo + hi)
            };
            let b = region(s_k).b_max().unwrap_or(left.b_max);
            self.out.seeds.push(Seed {
                s: s_k,
                b,
                backward: Some(seg),
                forward: Some(seg),
            });
            self.out.critical.push(CriticalPoint {
                s: s_k,
                sdot: b.max(0.0).sqrt(),
                kind: CriticalKind::Corner,
            });
        }
        let mut found = self.tangents(seg, l, &left);
        found.extend(self.tangents(seg, &right, r));
        found
    }

    /// The discontinuities at the breakpoints and the seeds at the ends of the path.
    fn ends(&mut self, tops: &[Vec<Top>]) {
        let probe = self.probe;
        let segs = &probe.segments;
        let last = segs.len() - 1;
        let end = |seg: usize, first: bool| -> Option<Top> {
            if first {
                tops[seg].first().copied()
            } else {
                tops[seg].last().copied()
            }
        };
        let at = |seg: usize, first: bool, diff: Difference| -> Option<Top> {
            with_slope(probe, seg, end(seg, first)?, diff)
        };
        if let Some(t) = at(0, true, Difference::Right) {
            if t.g_hi() <= 0.0 {
                self.out.seeds.push(Seed {
                    s: 0.0,
                    b: t.b_max,
                    backward: None,
                    forward: Some(0),
                });
            }
        }
        if let Some(t) = at(last, false, Difference::Left) {
            if t.g_lo() >= 0.0 {
                self.out.seeds.push(Seed {
                    s: 1.0,
                    b: t.b_max,
                    backward: Some(last),
                    forward: None,
                });
            }
        }
        for (k, pair) in segs.windows(2).enumerate() {
            let (Some(before), Some(after)) = (end(k, false), end(k + 1, true)) else {
                continue;
            };
            let b = before.b_max.min(after.b_max);
            let tol = BREAKPOINT_TOP_TOL * (1.0 + b.abs());
            // `Some(None)`: `b` is inside that side's band, whose slope does not matter; else
            // the nature of its NFB there (`None` if it has no slope).
            let class = |seg: usize, t: Top, diff: Difference| {
                if b < t.b_max - tol {
                    return Some(None);
                }
                with_slope(probe, seg, t, diff).map(|t| Some(t.class()))
            };
            let (Some(left), Some(right)) = (
                class(k, before, Difference::Left),
                class(k + 1, after, Difference::Right),
            ) else {
                continue;
            };
            let backward = matches!(left, None | Some(Class::Sink));
            let forward = matches!(right, None | Some(Class::Source));
            let left_ok = left != Some(Class::Source);
            let right_ok = right != Some(Class::Sink);
            if left_ok && right_ok && (backward || forward) {
                let s = pair[0].s1;
                self.out.seeds.push(Seed {
                    s,
                    b,
                    backward: backward.then_some(k),
                    forward: forward.then_some(k + 1),
                });
                self.out.critical.push(CriticalPoint {
                    s,
                    sdot: b.max(0.0).sqrt(),
                    kind: CriticalKind::Discontinuity,
                });
            }
        }
    }
}

/// The top `t` at an end of segment `seg` with the one-sided slope `diff` of its vertex's
/// height, or of `b_max` itself where the vertex does not last for the difference (the top
/// vertex changes right next to the end).
fn with_slope<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    seg: usize,
    mut t: Top,
    diff: Difference,
) -> Option<Top> {
    t.slope = probe
        .slope(seg, t.s, t.pair, t.b_max, diff)
        .or_else(|| probe.top_slope(seg, t.s, t.b_max, diff))?;
    Some(t)
}
