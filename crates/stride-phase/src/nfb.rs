//! Step 1 and the nature of the NFB: the top of the region at each sample, the slope of
//! `b_max(s)` and whether a point of the NFB is a sink, a source or can be followed
//! (Section 4, Fig. 8; docs/algorithm.md).
//!
//! At the top `b_max(s)` the admissible accelerations are `[a_lo, a_hi]` (a single `a*` when
//! the top is a vertex, an interval when it is a horizontal edge, e.g. a pure speed limit).
//! With `b' = d b_max / d s`:
//! - `g_lo = 2 a_lo - b' > 0`: a sink (every trajectory through it leaves going forward; the
//!   backward branch with `a_min` stays feasible),
//! - `g_hi = 2 a_hi - b' < 0`: a source (the forward branch with `a_max` stays feasible),
//! - otherwise `2 a_lo <= b' <= 2 a_hi`: the NFB itself is a feasible trajectory there (a
//!   boundary arc, possible only on a horizontal top edge).
//!
//! For a vertex `g_lo = g_hi = f = 2 a* - b'`, the paper's sink/source test.

use serde::{Deserialize, Serialize};
use stride_polygon::tolerances::CLIP_TOL;
use stride_polygon::{Region, Source, Vertex};

use crate::grid::{vertex_with, Pair, Segment};

/// Relative width above which the top of a region is an edge rather than a vertex.
pub(crate) const EDGE_TOL: f64 = 1.0e-9;

/// One sample of the NFB (Step 1), for plotting and export.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NfbSample {
    /// Path parameter (breakpoints appear twice: the limits from before and after).
    pub s: f64,
    /// `sdot_max^2`, the NFB.
    pub b_max: f64,
    /// The lower boundary of the admissible band (0 unless low speeds are inadmissible).
    pub b_min: f64,
    /// The admissible acceleration at the NFB (the middle of the top edge if it is one).
    pub a_star: f64,
    /// `f = 2 a* - b_max'(s)`: positive at a sink, negative at a source.
    pub f: f64,
}

/// The nature of a point of the NFB.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Class {
    /// `g_lo > 0`.
    Sink,
    /// `g_hi < 0`.
    Source,
    /// `g_lo <= 0 <= g_hi`.
    Followable,
}

/// The top of the region at one path parameter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Top {
    /// Path parameter.
    pub s: f64,
    /// The top vertex (the one with smaller `a` on a horizontal top edge).
    pub pair: Pair,
    /// The constraint saturated at the top (the edge's, if the top is an edge).
    pub source: Source,
    /// `b_max`.
    pub b_max: f64,
    /// `b_min`.
    pub b_min: f64,
    /// Least admissible acceleration at `b_max`.
    pub a_lo: f64,
    /// Greatest admissible acceleration at `b_max`.
    pub a_hi: f64,
    /// `d b_max / d s` (NaN if it could not be estimated).
    pub slope: f64,
    /// Whether `slope` is only a rough estimate: a one-sided difference inside the segment,
    /// next to a change of the top vertex (where the next samples may lie past another
    /// corner), to be recomputed with a short difference where it matters.
    pub rough: bool,
}

impl Top {
    /// The top of a non-empty region, without its slope.
    pub fn of(region: &Region, s: f64) -> Option<Top> {
        let v = top_vertex(region)?;
        let slice = region.slice(v.b)?;
        Some(Top {
            s,
            pair: (v.incoming, v.outgoing),
            // The top vertex is the left end of a horizontal top edge, which (counter-
            // clockwise) arrives at it.
            source: v.incoming,
            b_max: v.b,
            b_min: region.b_min()?,
            a_lo: slice.a_min,
            a_hi: slice.a_max,
            slope: f64::NAN,
            rough: false,
        })
    }

    /// Whether the top is a horizontal edge.
    pub fn is_edge(&self) -> bool {
        self.a_hi - self.a_lo > EDGE_TOL * (1.0 + self.a_lo.abs() + self.a_hi.abs())
    }

    /// `a*`, the middle of the top.
    pub fn a_star(&self) -> f64 {
        0.5 * (self.a_lo + self.a_hi)
    }

    /// `f = 2 a* - b'`.
    pub fn f(&self) -> f64 {
        2.0 * self.a_star() - self.slope
    }

    /// `g_lo = 2 a_lo - b'` (`f` at a vertex).
    pub fn g_lo(&self) -> f64 {
        if self.is_edge() {
            2.0 * self.a_lo - self.slope
        } else {
            self.f()
        }
    }

    /// `g_hi = 2 a_hi - b'` (`f` at a vertex).
    pub fn g_hi(&self) -> f64 {
        if self.is_edge() {
            2.0 * self.a_hi - self.slope
        } else {
            self.f()
        }
    }

    /// Sink, source or followable.
    pub fn class(&self) -> Class {
        if self.g_lo() > 0.0 {
            Class::Sink
        } else if self.g_hi() < 0.0 {
            Class::Source
        } else {
            Class::Followable
        }
    }

    /// The sample for export.
    pub fn sample(&self) -> NfbSample {
        NfbSample {
            s: self.s,
            b_max: self.b_max,
            b_min: self.b_min,
            a_star: self.a_star(),
            f: self.f(),
        }
    }
}

/// The top vertex, chosen stably on a horizontal top edge: the vertex of least `a` among
/// those within [`CLIP_TOL`] of `b_max`.
pub(crate) fn top_vertex(region: &Region) -> Option<Vertex> {
    let b_max = region.b_max()?;
    let tol = CLIP_TOL * (1.0 + b_max.abs());
    region
        .vertices()
        .iter()
        .copied()
        .filter(|v| v.b >= b_max - tol)
        .min_by(|x, y| x.a.total_cmp(&y.a))
}

/// The tops at all samples of a segment whose regions are non-empty, with slopes from
/// differences of the same vertex's height at neighbouring samples (central where possible,
/// else second-order one-sided, else first-order). A slope that no neighbouring sample gives
/// (both neighbours empty) is left NaN, for [`crate::grid::Probe::slope`] to fill.
pub(crate) fn tops(seg: &Segment) -> Vec<Top> {
    let m = seg.samples.len();
    let mut all: Vec<Option<Top>> = seg
        .samples
        .iter()
        .enumerate()
        .map(|(i, r)| Top::of(r, seg.sample_s(i)))
        .collect();
    let d = 0.5 * (seg.s1 - seg.s0) / seg.n as f64;
    let b_max: Vec<Option<f64>> = all.iter().map(|t| t.map(|t| t.b_max)).collect();
    for (i, top) in all.iter_mut().enumerate() {
        let Some(top) = top else { continue };
        let pair = top.pair;
        // Height of the same vertex at sample `i + k`, looked up only when needed.
        let at = |k: isize| -> Option<f64> {
            let j = usize::try_from(i as isize + k).ok().filter(|&j| j < m)?;
            vertex_with(&seg.samples[j], pair).map(|v| v.b)
        };
        let c = top.b_max;
        let (l, r) = (at(-1), at(1));
        let at_end = i == 0 || i + 1 == m;
        top.rough = !(at_end || (l.is_some() && r.is_some()));
        top.slope = match (l, r) {
            (Some(l), Some(r)) => (r - l) / (2.0 * d),
            // Where the vertex is not found at either neighbour (e.g. duplicate rows trading
            // the top edge), the heights of the tops themselves.
            (None, None) => {
                let left = i.checked_sub(1).and_then(|j| b_max[j]);
                match (left, b_max.get(i + 1).copied().flatten()) {
                    (Some(l), Some(r)) => (r - l) / (2.0 * d),
                    (Some(l), None) => (c - l) / d,
                    (None, Some(r)) => (r - c) / d,
                    (None, None) => f64::NAN,
                }
            }
            (None, Some(r1)) => match at(2) {
                Some(r2) => (-3.0 * c + 4.0 * r1 - r2) / (2.0 * d),
                None => (r1 - c) / d,
            },
            (Some(l1), None) => match at(-2) {
                Some(l2) => (3.0 * c - 4.0 * l1 + l2) / (2.0 * d),
                None => (c - l1) / d,
            },
        };
    }
    all.into_iter().flatten().collect()
}
