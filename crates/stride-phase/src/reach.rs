//! The second, independent solver: reachability analysis in the manner of TOPP-RA (Pham and
//! Pham 2018) on the same [`RegionField`].
//!
//! Grid `s_0 = 0 < ... < s_N = 1` with the breakpoints among the nodes. On interval `i`
//! (length `Delta`) the acceleration is constant, `b_{i+1} = b_i + 2 Delta a_i`, and the
//! constraints are imposed at its middle `m_i`: the middle state `(a_i, beta_i)`,
//! `beta_i = (b_i + b_{i+1}) / 2 = b_i + Delta a_i`, lies in the region at `m_i` (the
//! implicit midpoint rule for `b' = 2 a`, second order), and every `b_i` lies in the band of
//! the node's region (of both one-sided regions at a breakpoint). All constraints are linear
//! in `(a_i, b_i)`, so:
//! - the backward controllable sets `K_i` (the `b_i` from which some admissible sequence
//!   reaches the target set at `s_N`) are intervals, each the projection of the middle's
//!   region on `b_i = beta - Delta a`, clipped by the strip `beta + Delta a in K_{i+1}`;
//! - the greedy forward pass that takes the largest `b_{i+1}` in `K_{i+1}` is time-optimal;
//! - the set of feasible pairs `(b_0, b_N)` is a convex polygon, so the periodic speeds `v`
//!   with `v^2` reachable from `v^2` form an interval.
//!
//! Periodic bracketing: with `K_0` the controllable set for a free end and `[lo(w), hi(w)]`
//! the set reachable at `s_N` from `b_0 = w` (forward reachable sets), `w` is periodic iff
//! `phi(w) = min(hi(w) - w, w - lo(w)) >= 0`. `phi` is concave on `K_0` (`hi` concave, `lo`
//! convex: edges of a convex set). If `phi(max K_0) >= 0` that is the answer; otherwise a
//! golden-section search for the maximum of `phi` gives a feasible `w` (or proves there is
//! none, `v = 0` included, which matters when `b_min > 0`), and bisection between it and
//! `max K_0` gives the largest. Where the regions have zero width all along the path
//! (segments: the motion from a start speed is unique), the reachable set from `w` is one
//! point `F(w)`, `phi` is negative but at the fixed point, and that is found as the root of
//! `F(w) - w` instead ([`fixed_point`]).
//!
//! The clipping is the regions' own exact clipper ([`Region::extent`]). A greedy profile
//! that reaches the bounds of the regions is [`Outcome::Unbounded`] (see
//! `unbounded.rs`).
//!
//! With [`ReachOptions::deferred_correction`] a second pass moves each middle state by the
//! first pass's estimate of what it misses (the mean acceleration against the one at the
//! middle, `c_i = Delta^2 a'' / 24`, and `b` at the middle against the mean of the ends',
//! `e_i`): the middle state is `(a_i - c_i, (b_i + b_{i+1}) / 2 + e_i)`, still linear.
//! The step time is `integral ds / sqrt(b)` over a profile rebuilt from the nodes
//! (`reach_time.rs`): exact across a switch inside an interval where the accelerations are
//! constant, second order elsewhere. The solver is second order in the interval length,
//! order 2.5 with the correction where an end is at rest, more on smooth stretches
//! (docs/algorithm.md).

use rayon::prelude::*;
use stride_polygon::{Direction, HalfPlane, Region, RegionBounds, Side, Source};

use crate::boundary::Boundary;
use crate::error::SolveError;
use crate::field::{region_of, segments, RegionField};
use crate::infeasible::{Infeasible, InfeasibleReason};
use crate::reach_time::NodeProfile;
use crate::root::illinois;
use crate::search::GoldenSection;
use crate::solver::Outcome;
use crate::unbounded::{beyond_bounds, end_speed, first_on_bounds, Unbounded};

/// Options of the reachability solver; [`ReachOptions::default`] gives the defaults stated
/// on each field, and the `with_*` methods change one of them (the struct is
/// `#[non_exhaustive]`: build it from the default).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ReachOptions {
    /// Number of grid intervals (shared among the segments in proportion to their length,
    /// at least one each). Default `2000`.
    pub intervals: usize,
    /// Conditions on the speeds at the ends. Default [`Boundary::Periodic`].
    pub boundary: Boundary,
    /// The box every region is clipped to; a profile that reaches it is
    /// [`Outcome::Unbounded`]. Default [`RegionBounds::DEFAULT`].
    pub bounds: RegionBounds,
    /// Whether a second pass moves the middle states by the deferred corrections of the
    /// first pass's profile (the mean acceleration of an interval against the one at its
    /// middle, `h^2 a'' / 24`, and `b` at the middle against the mean of the ends',
    /// `-h^2 a' / 4`): higher order where the profile is smooth (the pendulum of
    /// `tests/grids.rs`: `3.7e-7` instead of `1.1e-6` at 200 intervals). Where the second
    /// pass finds no step (its middle states moved), the first pass's is returned. Default
    /// `true`.
    pub deferred_correction: bool,
}

impl ReachOptions {
    /// These options with `intervals` grid intervals.
    pub fn with_intervals(mut self, intervals: usize) -> ReachOptions {
        self.intervals = intervals;
        self
    }

    /// These options with the end conditions `boundary`.
    pub fn with_boundary(mut self, boundary: Boundary) -> ReachOptions {
        self.boundary = boundary;
        self
    }

    /// These options with the deferred correction on or off.
    pub fn with_deferred_correction(mut self, on: bool) -> ReachOptions {
        self.deferred_correction = on;
        self
    }

    /// These options with the region box `bounds`.
    pub fn with_bounds(mut self, bounds: RegionBounds) -> ReachOptions {
        self.bounds = bounds;
        self
    }
}

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            intervals: 2000,
            boundary: Boundary::Periodic,
            bounds: RegionBounds::default(),
            deferred_correction: true,
        }
    }
}

/// The minimum-time step found by reachability analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachabilityProfile {
    /// Grid nodes.
    pub s: Vec<f64>,
    /// `b_i = sdot^2` at the nodes.
    pub b: Vec<f64>,
    /// The constant acceleration on each interval, `(b_{i+1} - b_i) / (2 Delta_i)` (one fewer
    /// than nodes).
    pub a: Vec<f64>,
    /// `T = integral ds / sqrt(b)` over the profile rebuilt from the nodes: on each interval
    /// `b` piecewise linear through a switch, or the parabola through `b_i`, `b_{i+1}` with
    /// `b'' = 2 a'` from the neighbouring intervals' accelerations (with `b'' = 0`,
    /// `2 Delta_i / (sqrt(b_i) + sqrt(b_{i+1}))`).
    pub step_time: f64,
    /// `sdot(0)`.
    pub sdot_start: f64,
    /// `sdot(1)`.
    pub sdot_end: f64,
    /// The largest `sdot(0)` from which `s = 1` can be reached (infinite when the fastest
    /// profile from it reaches the bounds of the regions: no constraint limits it).
    pub sdot_i_max: f64,
    /// The largest `sdot(1)` reachable from some admissible start (infinite when it is on
    /// the bounds).
    pub sdot_f_max: f64,
}

/// A grid node: its region (after a breakpoint) and the admissible band of `b` there (of
/// both one-sided regions at a breakpoint).
struct Node {
    s: f64,
    region: Region,
    lo: f64,
    hi: f64,
    /// Whether the node is a breakpoint of the field (the acceleration may jump there).
    joint: bool,
}

/// A closed interval of `b`.
type Interval = (f64, f64);

/// Relative widening of the target set of a prescribed end speed (round-off of the
/// controllable sets), and of the line of the greedy pass where it misses a region.
const CLIP: f64 = 1.0e-12;

/// Highest lower boundary `b_min` at which an end can be at rest.
const REST_TOL: f64 = 1.0e-12;

/// Relative tolerance within which the greedy pass is at the top of a band or of a
/// controllable set (where an acceleration no constraint limits is found).
const TOP_TOL: f64 = 1.0e-9;

/// Relative tolerance of the periodic speed `w = v^2` (the golden-section and bisection
/// searches; ten of it is the margin inside the top of `K_0`).
const PERIODIC_TOL: f64 = 1.0e-13;

/// Most evaluations of the bracketed secant search for a periodic speed of zero-width
/// regions ([`fixed_point`]).
const ROOT_ITERATIONS: usize = 100;

/// The extent of `wa a + wb b` over `region` clipped by the strip
/// `lo <= ca a + cb b <= hi`, or `None` if the clip is empty ([`Region::extent`]).
fn extent(
    region: &Region,
    (ca, cb): (f64, f64),
    (lo, hi): Interval,
    direction: (f64, f64),
) -> Option<Interval> {
    let side = |sign: f64, gamma: f64| HalfPlane {
        alpha: sign * ca,
        beta: sign * cb,
        gamma,
        source: Source::NonNegativeSpeed,
    };
    region.extent(&[side(1.0, hi), side(-1.0, -lo)], direction)
}

fn intersect((a, b): Interval, (c, d): Interval) -> Option<Interval> {
    let (lo, hi) = (a.max(c), b.min(d));
    (lo <= hi).then_some((lo, hi))
}

/// What a region of the grid is evaluated for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Job {
    /// The region before a breakpoint (its band only).
    Before,
    /// A node.
    Node,
    /// The middle of an interval.
    Mid,
}

/// The grid: its nodes, the regions at the middles of its intervals and the deferred
/// corrections `(c_i, e_i)` of the middle states (zero on the first pass).
struct Grid {
    nodes: Vec<Node>,
    mids: Vec<Region>,
    corrections: Vec<(f64, f64)>,
}

/// Where on the grid a step fails: at a node or in the middle of an interval.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    Node(usize),
    Mid(usize),
}

impl Grid {
    /// The regions to evaluate, in grid order: every node (and the side before each
    /// breakpoint) and the middle of every interval.
    fn jobs(ends: &[(f64, f64)], intervals: usize) -> Vec<(f64, Side, Job)> {
        let mut jobs = Vec::new();
        for (k, &(s0, s1)) in ends.iter().enumerate() {
            let n = ((intervals as f64) * (s1 - s0)).round().max(1.0) as usize;
            let node = |j: usize| match j {
                0 => s0,
                j if j == n => s1,
                j => s0 + (s1 - s0) * (j as f64 / n as f64),
            };
            for j in 0..n {
                if j == 0 && k > 0 {
                    jobs.push((s0, Side::Before, Job::Before));
                }
                jobs.push((node(j), Side::After, Job::Node));
                jobs.push((0.5 * (node(j) + node(j + 1)), Side::After, Job::Mid));
            }
        }
        jobs.push((1.0, Side::Before, Job::Node));
        jobs
    }

    fn build<F: RegionField + ?Sized>(
        field: &F,
        intervals: usize,
        bounds: RegionBounds,
    ) -> Result<Self, SolveError> {
        let jobs = Self::jobs(&segments(field.breakpoints())?, intervals);
        // The first error in grid order, whatever the order of the threads.
        let regions: Vec<Result<Region, SolveError>> = jobs
            .par_iter()
            .map(|&(s, side, _)| region_of(field, s, side, bounds))
            .collect();
        let regions = regions.into_iter().collect::<Result<Vec<Region>, _>>()?;
        let mut grid = Grid {
            nodes: Vec::new(),
            mids: Vec::new(),
            corrections: Vec::new(),
        };
        let mut pending: Option<Region> = None;
        for (&(s, _, job), r) in jobs.iter().zip(regions) {
            if r.vertices()
                .iter()
                .any(|v| !v.a.is_finite() || !v.b.is_finite())
            {
                return Err(SolveError::NonFiniteRegion { s });
            }
            match job {
                Job::Before => pending = Some(r),
                Job::Mid => grid.mids.push(r),
                Job::Node => {
                    let mut lo = r.b_min().unwrap_or(f64::INFINITY);
                    let mut hi = r.b_max().unwrap_or(f64::NEG_INFINITY);
                    let joint = pending.is_some();
                    if let Some(p) = pending.take() {
                        lo = lo.max(p.b_min().unwrap_or(f64::INFINITY));
                        hi = hi.min(p.b_max().unwrap_or(f64::NEG_INFINITY));
                    }
                    grid.nodes.push(Node {
                        s,
                        region: r,
                        lo,
                        hi,
                        joint,
                    });
                }
            }
        }
        grid.corrections = vec![(0.0, 0.0); grid.mids.len()];
        Ok(grid)
    }

    fn delta(&self, i: usize) -> f64 {
        self.nodes[i + 1].s - self.nodes[i].s
    }

    /// Interval `i`: its length `h` and the offsets `(o_0, o_1)` of its ends,
    /// `b_i = beta - h alpha + o_0` and `b_{i+1} = beta + h alpha + o_1` for the middle
    /// state `(alpha, beta)`: with the corrections `(c, e)`, `o_0 = -(e + h c)` and
    /// `o_1 = h c - e` (then `a_i = alpha + c` and `beta = (b_i + b_{i+1}) / 2 + e`).
    fn span(&self, i: usize) -> (f64, f64, f64) {
        let h = self.delta(i);
        let (c, e) = self.corrections[i];
        (h, -(e + h * c), h * c - e)
    }

    /// Backward controllable sets for the target `target` at the last node; `Err(i)` if the
    /// set at node `i` is empty. On interval `i` the middle state `(alpha, beta)` lies in
    /// the middle's region, and the ends are as [`Grid::span`] says.
    fn controllable(&self, target: Interval) -> Result<Vec<Interval>, usize> {
        let n = self.nodes.len();
        let last = &self.nodes[n - 1];
        let mut k = vec![(0.0, 0.0); n];
        k[n - 1] = intersect(target, (last.lo, last.hi)).ok_or(n - 1)?;
        for i in (0..n - 1).rev() {
            let node = &self.nodes[i];
            let (h, o0, o1) = self.span(i);
            let target = (k[i + 1].0 - o1, k[i + 1].1 - o1);
            let e = extent(&self.mids[i], (h, 1.0), target, (-h, 1.0)).ok_or(i)?;
            k[i] = intersect((e.0 + o0, e.1 + o0), (node.lo, node.hi)).ok_or(i)?;
        }
        Ok(k)
    }

    /// The set reachable at the last node from `start` at the first.
    fn reachable(&self, start: Interval) -> Option<Interval> {
        let n = self.nodes.len();
        let mut l = intersect(start, (self.nodes[0].lo, self.nodes[0].hi))?;
        for i in 0..n - 1 {
            let (h, o0, o1) = self.span(i);
            let e = extent(&self.mids[i], (-h, 1.0), (l.0 - o0, l.1 - o0), (h, 1.0))?;
            let next = &self.nodes[i + 1];
            l = intersect((e.0 + o1, e.1 + o1), (next.lo, next.hi))?;
        }
        Some(l)
    }

    /// The highest `b_{i+1}` an admissible middle state of interval `i` reaches from `b_i`
    /// (the line `beta - Delta a = b_i` widened by [`CLIP`] where round-off makes it miss
    /// the region), or `b_i` if none does.
    fn highest_next(&self, i: usize, bi: f64) -> f64 {
        let (h, o0, o1) = self.span(i);
        let x = bi - o0;
        let line = |e: f64| extent(&self.mids[i], (-h, 1.0), (x - e, x + e), (h, 1.0));
        line(0.0)
            .or_else(|| line(CLIP * (1.0 + bi.abs())))
            .map_or(bi, |e| e.1 + o1)
    }

    /// The greedy forward pass from `b0` inside the controllable sets `k`.
    fn greedy(&self, b0: f64, k: &[Interval]) -> (Vec<f64>, Vec<f64>) {
        let n = self.nodes.len();
        let mut b = vec![b0.clamp(k[0].0, k[0].1)];
        let mut a = Vec::with_capacity(n - 1);
        for i in 0..n - 1 {
            let bi = b[i];
            let next = self.highest_next(i, bi).min(k[i + 1].1).max(k[i + 1].0);
            a.push((next - bi) / (2.0 * self.delta(i)));
            b.push(next);
        }
        (b, a)
    }
}

/// Solves the minimum-time motion on `field` by reachability analysis on a grid of
/// `opts.intervals` intervals (second order in the interval length, more with the deferred
/// correction; see the module documentation), independently of [`crate::solve`].
///
/// ```
/// use std::convert::Infallible;
/// use stride_phase::fields::FnField;
/// use stride_phase::prelude::*;
///
/// // A point mass over the path, |sddot| <= 1: from rest to rest in T = 2 sqrt(1 / 1).
/// let field = FnField::new(|_s: f64, _side: Side| {
///     Ok::<_, Infallible>(SerialRows {
///         c: vec![1.0],
///         d: vec![0.0],
///         e: vec![0.0],
///         lo: vec![-1.0],
///         hi: vec![1.0],
///     })
/// });
/// let opts = ReachOptions::default()
///     .with_intervals(4000)
///     .with_boundary(Boundary::RestToRest);
/// let profile = match solve_reachability(&field, &opts)? {
///     Outcome::Feasible(profile) => profile,
///     other => panic!("no motion: {other:?}"),
/// };
/// assert!((profile.step_time - 2.0).abs() < 1e-9);
/// # Ok::<(), SolveError>(())
/// ```
pub fn solve_reachability<F: RegionField + ?Sized>(
    field: &F,
    opts: &ReachOptions,
) -> Result<Outcome<ReachabilityProfile>, SolveError> {
    if opts.intervals < 2 {
        return Err(SolveError::InvalidOption {
            name: "intervals",
            value: opts.intervals as f64,
            expected: ">= 2",
        });
    }
    let mut grid = Grid::build(field, opts.intervals, opts.bounds)?;
    let first = match grid.profile(opts) {
        Ok(Outcome::Feasible(p)) if opts.deferred_correction => Ok(grid.corrected(p, opts)),
        other => other,
    };
    Ok(first.unwrap_or_else(|failure| {
        // A region empty only because it lies beyond the bounds is unbounded there.
        let beyond = (failure.1 == InfeasibleReason::EmptyRegion)
            .then(|| beyond_bounds(field, grid.place_s(failure.0), &opts.bounds))
            .flatten();
        beyond.map_or_else(|| grid.infeasible(failure), Outcome::Unbounded)
    }))
}

/// Where no step passes, and why.
type Failure = (Place, InfeasibleReason);

/// The largest end speeds of a [`ReachabilityProfile`].
struct EndSpeeds {
    sdot_i_max: f64,
    sdot_f_max: f64,
}

impl Grid {
    /// The step of a second pass with the deferred corrections of the first pass's
    /// profile `p`, or `p` itself where that pass finds no step.
    fn corrected(
        &mut self,
        p: ReachabilityProfile,
        opts: &ReachOptions,
    ) -> Outcome<ReachabilityProfile> {
        let joints: Vec<bool> = self.nodes.iter().map(|x| x.joint).collect();
        self.corrections = NodeProfile {
            s: &p.s,
            b: &p.b,
            a: &p.a,
            joints: &joints,
        }
        .corrections();
        match self.profile(opts) {
            Ok(Outcome::Feasible(q)) => Outcome::Feasible(q),
            _ => Outcome::Feasible(p),
        }
    }

    /// The outcome on the grid, unless no step passes a node.
    fn profile(&self, opts: &ReachOptions) -> Result<Outcome<ReachabilityProfile>, Failure> {
        let free = self.free_sets()?;
        let k0 = free[0];
        let b_f_max = self.reachable(k0).map_or(k0.1, |l| l.1);
        self.check_rest(opts.boundary)?;
        let (b0, target) = self.prescribed(opts.boundary, k0)?;
        let (b0, k) = self.towards(b0, target)?;
        let (b, a) = self.greedy(b0, &k);
        let unbounded = [
            self.on_bounds(&b, &a, &opts.bounds),
            self.unlimited(&b, &a, &k),
        ];
        if let Some(u) = unbounded
            .into_iter()
            .flatten()
            .min_by(|x, y| x.s.total_cmp(&y.s))
        {
            return Ok(Outcome::Unbounded(u));
        }
        // The largest start speed is the box's if the fastest profile from it reaches the box.
        let (b_top, a_top) = self.greedy(k0.1, &free);
        let ends = EndSpeeds {
            sdot_i_max: end_speed(k0.1, self.on_bounds(&b_top, &a_top, &opts.bounds).is_some()),
            sdot_f_max: end_speed(b_f_max, opts.bounds.reached(0.0, b_f_max).is_some()),
        };
        Ok(Outcome::Feasible(self.step(b, a, ends)))
    }

    /// No step passes node `i`, for `reason`: with the constraints at the top and bottom of
    /// its region.
    fn infeasible(&self, (place, reason): Failure) -> Outcome<ReachabilityProfile> {
        let r = match place {
            Place::Node(i) => &self.nodes[i].region,
            Place::Mid(i) => &self.mids[i],
        };
        Outcome::Infeasible(Infeasible {
            s: self.place_s(place),
            reason,
            upper: r.top_sources(),
            lower: r.bottom_sources(),
        })
    }

    /// The path parameter of `place`.
    fn place_s(&self, place: Place) -> f64 {
        match place {
            Place::Node(i) => self.nodes[i].s,
            Place::Mid(i) => 0.5 * (self.nodes[i].s + self.nodes[i + 1].s),
        }
    }

    /// The whole band at the last node.
    fn full(&self) -> Interval {
        let last = &self.nodes[self.nodes.len() - 1];
        (last.lo, last.hi)
    }

    /// The controllable sets for a free end, where every node's band and every middle's
    /// region is non-empty.
    fn free_sets(&self) -> Result<Vec<Interval>, Failure> {
        let empty = (0..self.nodes.len()).find_map(|i| {
            let x = &self.nodes[i];
            if x.region.is_empty() || x.lo > x.hi {
                Some(Place::Node(i))
            } else {
                self.mids
                    .get(i)
                    .is_some_and(Region::is_empty)
                    .then_some(Place::Mid(i))
            }
        });
        if let Some(place) = empty {
            return Err((place, InfeasibleReason::EmptyRegion));
        }
        self.controllable(self.full())
            .map_err(|i| (Place::Node(i), InfeasibleReason::NotControllable))
    }

    /// Rest is admissible at the ends where `boundary` prescribes it.
    fn check_rest(&self, boundary: Boundary) -> Result<(), Failure> {
        let n = self.nodes.len();
        let rest = |i: usize| self.nodes[i].lo <= REST_TOL;
        if (boundary.starts_at_rest() && !rest(0)) || (boundary.ends_at_rest() && !rest(n - 1)) {
            let i = if boundary.starts_at_rest() && !rest(0) {
                0
            } else {
                n - 1
            };
            return Err((Place::Node(i), InfeasibleReason::BoundaryNotAdmissible));
        }
        Ok(())
    }

    /// The start speed (an upper bound of it) and the target set at the end that
    /// `boundary` prescribes, given the free-end controllable set `k0` at the start.
    fn prescribed(&self, boundary: Boundary, k0: Interval) -> Result<(f64, Interval), Failure> {
        Ok(match boundary {
            Boundary::Periodic => match periodic(self, k0) {
                Some(w) => (w, (w, w)),
                None => return Err((Place::Node(0), InfeasibleReason::NoPeriodicSpeed)),
            },
            Boundary::FromRest => (0.0, self.full()),
            Boundary::ToRest => (f64::INFINITY, (0.0, 0.0)),
            Boundary::RestToRest => (0.0, (0.0, 0.0)),
        })
    }

    /// The controllable sets towards `target` and the start speed, `b0` clipped into them.
    fn towards(&self, b0: f64, target: Interval) -> Result<(f64, Vec<Interval>), Failure> {
        let n = self.nodes.len();
        let widen = |(lo, hi): Interval| {
            let e = CLIP * (1.0 + hi.abs());
            (lo - e, hi + e)
        };
        let mut k = self
            .controllable(widen(target))
            .map_err(|i| (Place::Node(i), InfeasibleReason::NotControllable))?;
        // The greedy pass ends exactly on a prescribed speed (at rest, a widening `e` of the
        // target would add `sqrt(e) / |a|` to the step time); its last acceleration may then
        // exceed its limit by `e / (2 Delta)`, the round-off the widening stands for.
        if let Some(exact) = intersect(target, k[n - 1]) {
            k[n - 1] = exact;
        }
        let b0 = b0.min(k[0].1);
        if b0 < k[0].0 - CLIP * (1.0 + b0.abs()) {
            return Err((Place::Node(0), InfeasibleReason::NotControllable));
        }
        Ok((b0, k))
    }

    /// Where the greedy profile `b` (in the controllable sets `k`) uses an acceleration that
    /// no constraint limits, although it stays inside the box: a jump over one interval,
    /// whose limit as the grid is refined is an infinite acceleration (the NI solver's
    /// profile rides the box there). Below the top of the band at node `i`, the greedy pass
    /// takes the largest acceleration of the middle's region at the middle state
    /// `beta = b_i + Delta a_i`: if that is an edge of the box, the acceleration above is
    /// unlimited. Where the pass is held below the top of the band at node `i + 1` by the
    /// controllable set (braking for what follows) and the least acceleration at `beta` is
    /// an edge of the box, the deceleration is.
    fn unlimited(&self, b: &[f64], a: &[f64], k: &[Interval]) -> Option<Unbounded> {
        let tol = |x: f64| TOP_TOL * (1.0 + x.abs());
        (0..self.nodes.len() - 1).find_map(|i| {
            let node = &self.nodes[i];
            let mid = &self.mids[i];
            let beta = b[i] + self.delta(i) * a[i] + self.corrections[i].1;
            let slice = mid.slice(beta.clamp(mid.b_min()?, mid.b_max()?))?;
            let below_top = b[i] < node.hi - tol(node.hi);
            let next = &self.nodes[i + 1];
            let braking =
                k[i + 1].1 < next.hi - tol(next.hi) && b[i + 1] >= k[i + 1].1 - tol(b[i + 1]);
            let direction = if below_top && slice.at_max == Source::BoundingBox {
                Direction::AccelerationAbove
            } else if braking && slice.at_min == Source::BoundingBox {
                Direction::AccelerationBelow
            } else {
                return None;
            };
            Some(Unbounded {
                s: node.s,
                direction,
            })
        })
    }

    /// Where the profile `(b, a)` on the grid (speeds at the nodes, accelerations on the
    /// intervals) first reaches `bounds`.
    fn on_bounds(&self, b: &[f64], a: &[f64], bounds: &RegionBounds) -> Option<Unbounded> {
        let last = (!a.is_empty()).then(|| (self.nodes[a.len()].s, a[a.len() - 1], b[a.len()]));
        let points = self
            .nodes
            .iter()
            .zip(b)
            .zip(a)
            .map(|((x, &bi), &ai)| (x.s, ai, bi));
        first_on_bounds(points.chain(last), bounds)
    }

    /// The step of the profile `(b, a)`, its time over the profile rebuilt from the nodes
    /// (`reach_time.rs`).
    fn step(&self, b: Vec<f64>, a: Vec<f64>, ends: EndSpeeds) -> ReachabilityProfile {
        let n = self.nodes.len();
        let s: Vec<f64> = self.nodes.iter().map(|x| x.s).collect();
        let joints: Vec<bool> = self.nodes.iter().map(|x| x.joint).collect();
        let step_time = NodeProfile {
            s: &s,
            b: &b,
            a: &a,
            joints: &joints,
        }
        .step_time();
        let sdot = |x: f64| x.max(0.0).sqrt();
        ReachabilityProfile {
            sdot_start: sdot(b[0]),
            sdot_end: sdot(b[n - 1]),
            sdot_i_max: ends.sdot_i_max,
            sdot_f_max: ends.sdot_f_max,
            step_time,
            s,
            b,
            a,
        }
    }
}

/// The largest `w = v^2` with `w` reachable from `w`, given the free-end controllable set
/// `k0` at the start (see the module documentation for the bracketing).
fn periodic(grid: &Grid, k0: Interval) -> Option<f64> {
    let mut phi = |w: f64| {
        grid.reachable((w, w))
            .map_or(f64::NEG_INFINITY, |(lo, hi)| (hi - w).min(w - lo))
    };
    let tol = PERIODIC_TOL * (1.0 + k0.1.abs());
    // The top of K_0 itself can lose its forward pass to round-off (the greedy pass from an
    // exact vertex of the controllable sets comes out empty): test just inside it.
    let top = (k0.1 - tol * 10.0).max(k0.0);
    if phi(top) >= 0.0 {
        return Some(top);
    }
    let mut search = GoldenSection::new(&mut phi, k0.0, k0.1);
    let mut feasible = search
        .points()
        .into_iter()
        .find(|p| p.1 >= 0.0)
        .map(|p| p.0);
    while feasible.is_none() && search.width() > tol {
        let (x, fx) = search.narrow(&mut phi);
        if fx >= 0.0 {
            feasible = Some(x);
        }
    }
    let [(x1, f1), (x2, f2)] = search.points();
    let best = if f1 >= f2 { x1 } else { x2 };
    let inside = ((k0.0 + tol * 10.0).min(top), top);
    let feasible = feasible.or_else(|| fixed_point(grid, inside, best, tol));
    let (mut ok, mut bad) = (feasible?, k0.1);
    while bad - ok > tol {
        let mid = 0.5 * (ok + bad);
        if phi(mid) >= 0.0 {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    Some(ok)
}

/// The periodic speed where the motion from a start speed is unique (regions of zero width,
/// a segment, all along the path): the set reachable at `s_N` from `w` is the single point
/// `F(w)`, `phi(w) = -|F(w) - w|` is negative but at the one fixed point, and the
/// golden-section search (its best point `best`) cannot land on it. If the set reachable
/// from `best` is a point (within [`CLIP`]), the root of `F(w) - w` on `inside` (`K_0` less
/// the margin of [`periodic`] at its ends, where the forward pass can be lost to
/// round-off), by a bracketed secant search to `tol`; `None` otherwise or without a sign
/// change there.
fn fixed_point(grid: &Grid, inside: Interval, best: f64, tol: f64) -> Option<f64> {
    let (lo, hi) = grid.reachable((best, best))?;
    if hi - lo > CLIP * (1.0 + hi.abs()) {
        return None;
    }
    let excess = |w: f64| grid.reachable((w, w)).map(|(lo, hi)| 0.5 * (lo + hi) - w);
    let (e0, e1) = (excess(inside.0)?, excess(inside.1)?);
    let ((wn, en), (wp, ep)) = match (e0 < 0.0, e1 < 0.0) {
        (true, false) => ((inside.0, e0), (inside.1, e1)),
        (false, true) => ((inside.1, e1), (inside.0, e0)),
        _ => return None,
    };
    let root = illinois(excess, (wn, en), (wp, ep), tol, ROOT_ITERATIONS);
    Some(0.5 * (root.neg + root.pos))
}
