//! The sample grid of the numerical-integration solver: the path cut at the breakpoints into
//! segments, each with uniform integration nodes and their midpoints (the RK4 stages), and
//! the exact region evaluated once at every sample (in parallel). The same samples are the
//! NFB grid of Step 1. Off-grid regions (event location, critical points) are evaluated on
//! demand through [`Probe`].

use std::borrow::Cow;
use std::sync::Mutex;

use rayon::prelude::*;
use stride_polygon::{Region, RegionBounds, Source, Vertex};

use crate::error::SolveError;
use crate::field::{region_of, segments, side_in_segment, RegionField};

/// Tolerance, as a fraction of a step, within which a path parameter is on a node.
const NODE_TOL: f64 = 1.0e-9;

/// A vertex named by the two edges meeting there: `(incoming, outgoing)`.
pub(crate) type Pair = (Source, Source);

/// The vertex of `region` where the edges `pair` meet, if it has one.
pub(crate) fn vertex_with(region: &Region, pair: Pair) -> Option<Vertex> {
    region
        .vertices()
        .iter()
        .copied()
        .find(|v| (v.incoming, v.outgoing) == pair)
}

/// One interval between breakpoints with `n` integration steps.
pub(crate) struct Segment {
    /// Left end.
    pub s0: f64,
    /// Right end.
    pub s1: f64,
    /// Number of integration steps.
    pub n: usize,
    /// Regions at the `2n + 1` samples: index `2j` is node `j`, index `2j + 1` the midpoint of
    /// step `j`. The first is the limit from after `s0`, the last from before `s1`.
    pub samples: Vec<Region>,
}

impl Segment {
    /// Path parameter of sample `i` (exact at both ends).
    pub fn sample_s(&self, i: usize) -> f64 {
        if i >= 2 * self.n {
            self.s1
        } else {
            self.s0 + (self.s1 - self.s0) * (i as f64 / (2 * self.n) as f64)
        }
    }

    /// Length of one integration step.
    pub fn step(&self) -> f64 {
        (self.s1 - self.s0) / self.n as f64
    }

    /// Path parameter of node `j`.
    pub fn node_s(&self, j: usize) -> f64 {
        self.sample_s(2 * j)
    }

    /// Position of `s` in units of steps from `s0`.
    fn position(&self, s: f64) -> f64 {
        (s - self.s0) / (self.s1 - self.s0) * self.n as f64
    }

    /// The node `s` lies on (within [`NODE_TOL`] of a step), if any.
    pub fn node_at(&self, s: f64) -> Option<usize> {
        let x = self.position(s);
        let j = x.round();
        ((x - j).abs() <= NODE_TOL && j >= 0.0 && j <= self.n as f64).then_some(j as usize)
    }

    /// The first node strictly after `s` (forward) or strictly before it (backward).
    pub fn next_node(&self, s: f64, forward: bool) -> Option<usize> {
        if let Some(j) = self.node_at(s) {
            return if forward {
                (j < self.n).then_some(j + 1)
            } else {
                j.checked_sub(1)
            };
        }
        let x = self.position(s).clamp(0.0, self.n as f64);
        let j = if forward { x.ceil() } else { x.floor() };
        Some(j as usize)
    }
}

/// Which finite difference to use for a slope.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Difference {
    /// Central, falling back to one-sided near the segment's ends or where the vertex is
    /// missing.
    Central,
    /// One-sided from the left, `(3 b(s) - 4 b(s - d) + b(s - 2d)) / 2d`.
    Left,
    /// One-sided from the right.
    Right,
}

/// The field with its sample grid: cached regions at the samples, exact regions anywhere.
pub(crate) struct Probe<'a, F: ?Sized> {
    /// The problem.
    pub field: &'a F,
    /// The segments between breakpoints, in order.
    pub segments: Vec<Segment>,
    /// Difference step for slopes of the NFB.
    pub delta: f64,
    /// The bounds every region is clipped to.
    pub bounds: RegionBounds,
    /// The first error of the field after the samples (the region is then taken as empty
    /// and the solve returns the error, [`Probe::take_error`]).
    pub error: Mutex<Option<SolveError>>,
}

impl<'a, F: RegionField + ?Sized> Probe<'a, F> {
    /// Cuts the path at the field's breakpoints, puts `ceil(length / step)` steps in every
    /// segment and evaluates the region (within `bounds`) at all nodes and midpoints in
    /// parallel.
    pub fn build(
        field: &'a F,
        step: f64,
        delta: f64,
        bounds: RegionBounds,
    ) -> Result<Self, SolveError> {
        let ends = segments(field.breakpoints())?;
        let mut segs: Vec<Segment> = ends
            .iter()
            .map(|&(s0, s1)| Segment {
                s0,
                s1,
                n: ((s1 - s0) / step).ceil().max(1.0) as usize,
                samples: Vec::new(),
            })
            .collect();
        let jobs: Vec<(usize, f64)> = segs
            .iter()
            .enumerate()
            .flat_map(|(k, sg)| (0..=2 * sg.n).map(move |i| (k, sg.sample_s(i))))
            .collect();
        // The first error in grid order, whatever the order of the threads.
        let regions: Vec<Result<Region, SolveError>> = jobs
            .par_iter()
            .map(|&(k, s)| region_of(field, s, side_in_segment(s, ends[k].0), bounds))
            .collect();
        let regions = regions.into_iter().collect::<Result<Vec<Region>, _>>()?;
        for (&(k, s), r) in jobs.iter().zip(regions) {
            check_finite(&r, s)?;
            segs[k].samples.push(r);
        }
        Ok(Probe {
            field,
            segments: segs,
            delta,
            bounds,
            error: Mutex::new(None),
        })
    }

    /// The first error of the field since the samples, if any.
    pub fn take_error(&self) -> Option<SolveError> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// The exact region at `s` (clamped into segment `seg`) as seen from that segment.
    pub fn region(&self, seg: usize, s: f64) -> Region {
        let sg = &self.segments[seg];
        let s = s.clamp(sg.s0, sg.s1);
        match region_of(self.field, s, side_in_segment(s, sg.s0), self.bounds) {
            Ok(r) => r,
            Err(e) => {
                if let Ok(mut first) = self.error.lock() {
                    first.get_or_insert(e);
                }
                Region::empty()
            }
        }
    }

    /// The region at `s` in segment `seg`: the cached sample if `s` is one.
    pub fn region_at(&self, seg: usize, s: f64) -> Cow<'_, Region> {
        let sg = &self.segments[seg];
        let m = 2 * sg.n;
        let i = ((s - sg.s0) / (sg.s1 - sg.s0) * m as f64).round();
        if i >= 0.0 && i <= m as f64 && sg.sample_s(i as usize) == s {
            Cow::Borrowed(&sg.samples[i as usize])
        } else {
            Cow::Owned(self.region(seg, s))
        }
    }

    /// The slope `d b / d s` of the height of vertex `pair` at `s` in segment `seg`, where
    /// its height is `b`, by a finite difference of step `delta` that stays inside the
    /// segment (one-sided near its ends, or where the vertex does not exist on one side).
    pub fn slope(&self, seg: usize, s: f64, pair: Pair, b: f64, diff: Difference) -> Option<f64> {
        self.slope_of(seg, s, b, diff, |r| vertex_with(r, pair).map(|v| v.b))
    }

    /// The slope of `b_max(s)` itself, whichever vertex is the top, as [`Probe::slope`]
    /// does for one vertex (for a vertex that does not last for two difference steps).
    pub fn top_slope(&self, seg: usize, s: f64, b: f64, diff: Difference) -> Option<f64> {
        self.slope_of(seg, s, b, diff, Region::b_max)
    }

    fn slope_of(
        &self,
        seg: usize,
        s: f64,
        b: f64,
        diff: Difference,
        of: impl Fn(&Region) -> Option<f64>,
    ) -> Option<f64> {
        let sg = &self.segments[seg];
        let d = self.delta;
        let height = |x: f64| of(&self.region(seg, x));
        let right = || {
            if s + 2.0 * d > sg.s1 {
                return None;
            }
            let (b1, b2) = (height(s + d)?, height(s + 2.0 * d)?);
            Some((-3.0 * b + 4.0 * b1 - b2) / (2.0 * d))
        };
        let left = || {
            if s - 2.0 * d < sg.s0 {
                return None;
            }
            let (b1, b2) = (height(s - d)?, height(s - 2.0 * d)?);
            Some((3.0 * b - 4.0 * b1 + b2) / (2.0 * d))
        };
        match diff {
            Difference::Left => left(),
            Difference::Right => right(),
            Difference::Central => {
                if s - d >= sg.s0 && s + d <= sg.s1 {
                    if let (Some(bl), Some(br)) = (height(s - d), height(s + d)) {
                        return Some((br - bl) / (2.0 * d));
                    }
                }
                right().or_else(left)
            }
        }
    }
}

fn check_finite(r: &Region, s: f64) -> Result<(), SolveError> {
    if r.vertices()
        .iter()
        .all(|v| v.a.is_finite() && v.b.is_finite())
    {
        Ok(())
    } else {
        Err(SolveError::NonFiniteRegion { s })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_polygon::Side;

    struct Flat;
    impl RegionField for Flat {
        type Error = std::convert::Infallible;
        fn region(
            &self,
            _s: f64,
            _side: Side,
            _bounds: RegionBounds,
        ) -> Result<Region, Self::Error> {
            Ok(Region::empty())
        }
        fn breakpoints(&self) -> &[f64] {
            &[0.3]
        }
    }

    #[test]
    fn nodes_and_neighbours() {
        let p = Probe::build(&Flat, 0.1, 1e-5, RegionBounds::DEFAULT).unwrap();
        assert_eq!(p.segments.len(), 2);
        let sg = &p.segments[0];
        assert_eq!(sg.n, 3);
        assert_eq!(sg.samples.len(), 7);
        assert_eq!(sg.sample_s(6), 0.3);
        assert_eq!(sg.node_at(0.2), Some(2));
        assert_eq!(sg.node_at(0.15), None);
        assert_eq!(sg.next_node(0.15, true), Some(2));
        assert_eq!(sg.next_node(0.15, false), Some(1));
        assert_eq!(sg.next_node(0.2, true), Some(3));
        assert_eq!(sg.next_node(0.3, true), None);
        assert_eq!(sg.next_node(0.0, false), None);
    }
}
