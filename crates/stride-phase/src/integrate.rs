//! Integration of `db/ds = 2 a(s, b)` in the `(s, b = sdot^2)` plane (docs/algorithm.md): forward
//! with `a = a_max`, backward with `a = a_min`, by classical RK4 on the nodes of the sample grid
//! (never across a breakpoint: a branch stops exactly at `s_c` and continues with the region
//! of the other side), with events located inside the step:
//! - leaving the admissible band (`b > b_max` or `b < b_min`), by a bracketed secant search
//!   over the length of a partial RK4 step with the exact region at its end,
//! - meeting an earlier branch, by a bracketed search on the difference of the two cubic
//!   Hermite interpolants,
//! - reaching `s = 0` or `s = 1`.
//!
//! The right-hand side clamps `b` into `[b_min(s), b_max(s)]` before taking the slice, so
//! that RK4 stages that overshoot the NFB by round-off (a branch starting on it) see the
//! acceleration at the boundary; the band itself is checked at the midpoint and the end of
//! every step.

use std::borrow::Cow;
use std::ops::ControlFlow;

use stride_polygon::{Region, Slice, Source, Vertex};

use crate::branch::{hermite, Branch, BranchNode, BranchRole, Control, Termination};
use crate::extremal::{rhs, rk4};
use crate::field::RegionField;
use crate::grid::{vertex_with, Difference, Probe};
use crate::nfb::{Class, Top, EDGE_TOL};
use crate::root::illinois;

/// Where `b` lies relative to the admissible band at one `s`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Band {
    Inside,
    Above,
    Below,
}

/// Tolerance, as a fraction of the step, of the location of a change of the saturated
/// constraint (its error enters the solution only at second order).
const SWITCH_TOL: f64 = 1.0e-7;

/// Relative tolerance on the admissibility of the interpolant's acceleration at the
/// midpoint of a step (and, for the first step from a corner, on its being the control's).
const ACCEL_TOL: f64 = 1.0e-4;

/// Shortest retried step, as a fraction of the grid's, for an inadmissible acceleration of
/// the interpolant.
const MIN_RETRY: f64 = 1.0e-6;

/// Most retries of one step for an inadmissible acceleration of the interpolant (where
/// shorter steps do not help, e.g. into a vertex that the slice's bound approaches fast).
const MAX_ACCEL_RETRIES: usize = 4;

/// Relative tolerance within which a vertex bounds the control's side of the slice.
const SNAP_TOL: f64 = 1.0e-9;

/// Tolerance, as a fraction of the step, of [`Integrator::bisect_switch`].
const SWITCH_BRACKET: f64 = 1.0e-5;

/// Most evaluations of a bracketed secant search for a switch of the saturated constraint
/// ([`Integrator::locate_switch`]).
const SWITCH_ITERATIONS: usize = 30;

/// Most evaluations of a bracketed secant search for where a step leaves the band
/// ([`Integrator::locate_exit`]).
const EXIT_ITERATIONS: usize = 60;

/// Fraction of the step within which a located switch counts as at an end of the step
/// (and is not used: the step is taken whole).
const AT_END: f64 = 1.0e-6;

/// Relative length of the first step of the search that brackets the root of an implicit
/// stage (added to the residual at the explicit guess).
const STAGE_FIRST_STEP: f64 = 1.0e-12;

/// Most doublings of that step.
const STAGE_DOUBLINGS: usize = 200;

/// Relative tolerance of the root of an implicit stage.
const STAGE_TOL: f64 = 1.0e-15;

/// Most evaluations of a bracketed secant search for an implicit stage or a crossing of an
/// earlier branch.
const ROOT_ITERATIONS: usize = 100;

/// Shortest overlap in `s` of a step and an earlier branch that is searched for a crossing.
const OVERLAP_TOL: f64 = 1.0e-14;

/// Tolerance in `s` of where a step crosses an earlier branch.
const CROSSING_TOL: f64 = 1.0e-14;

/// A point of a branch: the path parameter `s`, `b = sdot^2` and the slope `db/ds`.
#[derive(Debug, Clone, Copy)]
struct Point {
    s: f64,
    b: f64,
    db: f64,
}

impl Point {
    /// The branch node at this point, with the constraint `source` saturated.
    fn node(self, source: Source) -> BranchNode {
        BranchNode {
            s: self.s,
            b: self.b,
            a: 0.5 * self.db,
            source,
        }
    }
}

/// The end of a step: the point, the constraint saturated there, and the regions at the
/// step's midpoint and end.
struct StepEnd<'r> {
    at: Point,
    source: Source,
    mid: Cow<'r, Region>,
    end: Cow<'r, Region>,
}

/// A step that leaves the band, for [`Integrator::locate_exit`].
#[derive(Clone, Copy)]
struct Leaving<'r> {
    /// The segment of the step.
    seg: usize,
    /// Where the step starts.
    from: Point,
    /// The region there.
    start: &'r Region,
    /// The step's signed length.
    h: f64,
    /// The fraction of the step at which it is found outside the band.
    t_hi: f64,
    /// On which side of the band it is.
    kind: Band,
    /// The branch's control.
    control: Control,
}

/// The state of one branch while [`Integrator::integrate`] steps it.
struct Run<'i, 'p, 'a, F: ?Sized> {
    integ: &'i Integrator<'p, 'a, F>,
    control: Control,
    role: BranchRole,
    /// Whether the branch goes forward (`a_max`) rather than backward (`a_min`).
    forward: bool,
    /// The earlier branches it may meet.
    existing: &'i [Branch],
    /// The segment the branch is in.
    seg: usize,
    /// The branch's last point.
    at: Point,
    /// The region at `at`.
    region: Cow<'p, Region>,
    /// The nodes so far, in the direction of integration.
    nodes: Vec<BranchNode>,
    /// Where the right-hand side jumps at the start ([`set_valued`]), until the first step
    /// is taken.
    start_range: Option<(f64, f64)>,
    /// The longest step allowed while a step that left the band is being retried with
    /// shorter ones (see `numerical_exit`); infinite on the grid.
    h_max: f64,
    /// Retries of the current step for an inadmissible acceleration of the interpolant.
    retries: usize,
}

/// The integrator over a probe's grid.
pub(crate) struct Integrator<'p, 'a, F: ?Sized> {
    /// Field and sample grid.
    pub probe: &'p Probe<'a, F>,
    /// Relative tolerance on `b` for the band checks.
    pub b_tol: f64,
    /// Tolerance on `s` for event location.
    pub s_tol: f64,
}

/// `2 [a_min, a_max]` at `b` (clamped into the band) where that is an interval wider than
/// [`EDGE_TOL`]: a point on a horizontal top edge, e.g. a corner of the NFB, where the
/// right-hand side jumps.
fn set_valued(region: &Region, b: f64) -> Option<(f64, f64)> {
    let (lo, hi) = (region.b_min()?, region.b_max()?);
    let sl = region.slice(b.clamp(lo, hi))?;
    let wide = sl.a_max - sl.a_min > EDGE_TOL * (1.0 + sl.a_min.abs() + sl.a_max.abs());
    wide.then_some((2.0 * sl.a_min, 2.0 * sl.a_max))
}

/// Whether `region` has no width: `a_min(b) = a_max(b)` (within [`EDGE_TOL`]) at the middle
/// of a band of positive height, and so at every `b` of it (the width of a convex polygon
/// is concave in `b`). Such a region is a segment, e.g. the admissible set of an equality
/// row `c a + d b + e = 0`: the slice is the one point on it, whose two edges (both sides of
/// the row) are the same line, so a change between them is no kink of the right-hand side.
fn zero_width(region: &Region) -> bool {
    let (Some(lo), Some(hi)) = (region.b_min(), region.b_max()) else {
        return false;
    };
    hi > lo
        && region.slice(0.5 * (lo + hi)).is_some_and(|sl| {
            sl.a_max - sl.a_min <= EDGE_TOL * (1.0 + sl.a_min.abs() + sl.a_max.abs())
        })
}

/// Where the right-hand side jumps at the start `p` of a branch (`range`, from
/// [`set_valued`]), the slope `db/ds` at the start that the Hermite interpolant of the first
/// step uses: not the one-sided limit the step follows but the slope of the quadratic
/// through the step's ends `p`, `q` with the end's slope, `2 (b_q - b_p) / h - b_q'`, within
/// `range`.
fn start_slope((lo, hi): (f64, f64), p: Point, q: Point) -> f64 {
    let h = q.s - p.s;
    if h == 0.0 {
        return lo.max(hi.min(0.0));
    }
    (2.0 * (q.b - p.b) / h - q.db).clamp(lo, hi)
}

/// Sets the start node's acceleration by [`start_slope`], once (`range` taken).
fn set_start_slope(nodes: &mut [BranchNode], range: Option<(f64, f64)>, p: Point, q: Point) {
    if let (Some(range), Some(n0)) = (range, nodes.first_mut()) {
        n0.a = 0.5 * start_slope(range, p, q);
    }
}

/// The slice of `region` at `b` clamped into its band, with the relative [`ACCEL_TOL`] of
/// its accelerations; `None` for an empty region.
fn band_slice(region: &Region, b: f64) -> Option<(Slice, f64)> {
    let (lo, hi) = (region.b_min()?, region.b_max()?);
    let sl = region.slice(b.clamp(lo, hi))?;
    let tol = ACCEL_TOL * (1.0 + sl.a_min.abs() + sl.a_max.abs());
    Some((sl, tol))
}

/// Whether `a` is admissible at `b` (clamped into the band) within a relative
/// [`ACCEL_TOL`].
fn admissible(region: &Region, b: f64, a: f64) -> bool {
    band_slice(region, b).is_some_and(|(sl, tol)| a >= sl.a_min - tol && a <= sl.a_max + tol)
}

/// Whether `a` is the control's acceleration at `b` (clamped into the band) within a
/// relative [`ACCEL_TOL`] of the slice.
fn follows(region: &Region, b: f64, a: f64, control: Control) -> bool {
    band_slice(region, b).is_some_and(|(sl, tol)| {
        let target = match control {
            Control::MinAcceleration => sl.a_min,
            _ => sl.a_max,
        };
        (a - target).abs() <= tol
    })
}

/// The vertex of `region` between the edges `from` and `to`, in either order.
fn between(region: &Region, from: Source, to: Source) -> Option<Vertex> {
    vertex_with(region, (from, to)).or_else(|| vertex_with(region, (to, from)))
}

/// The node of a located switch: on the vertex `v` (its height, and `db/ds = 2 a` of the
/// vertex, the same along both edges) where the control's acceleration at that height is
/// the vertex's (the vertex bounds the slice on the control's side), else at `b` from the
/// step with the control's `db/ds` there.
fn on_vertex(region: &Region, v: Option<Vertex>, b: f64, control: Control) -> Option<(f64, f64)> {
    if let Some(v) = v {
        let (db, _) = rhs(region, v.b, control)?;
        if (0.5 * db - v.a).abs() <= SNAP_TOL * (1.0 + v.a.abs()) {
            return Some((v.b, 2.0 * v.a));
        }
    }
    rhs(region, b, control).map(|(db, _)| (b, db))
}

/// `gamma = 1 - 1/sqrt(2)` of the two-stage L-stable SDIRK method.
const SDIRK_GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;

/// The stage value `x = base + gh F(x)` of an implicit step, with `F(x) = db/ds` at `x` in
/// `region` (`b` clamped into the band, so `F` is bounded and piecewise linear in `x`):
/// a root of `x - base - gh F(x)`, bracketed from the explicit Euler guess by doubling
/// steps and located by a bracketed secant search. Returns `x` and `F(x)`.
fn implicit_stage(region: &Region, base: f64, gh: f64, control: Control) -> Option<(f64, f64)> {
    let f = |x: f64| rhs(region, x, control).map(|v| v.0);
    let g = |x: f64| f(x).map(|fx| x - base - gh * fx);
    let x0 = base + gh * f(base)?;
    let g0 = g(x0)?;
    if g0 == 0.0 {
        return Some((x0, f(x0)?));
    }
    let scale = STAGE_FIRST_STEP * (1.0 + x0.abs()) + g0.abs();
    let dir = -g0.signum();
    let mut step = scale;
    let mut other = (x0, g0);
    for _ in 0..STAGE_DOUBLINGS {
        let x = x0 + dir * step;
        let gx = g(x)?;
        other = (x, gx);
        if gx.signum() != g0.signum() {
            break;
        }
        step *= 2.0;
    }
    if other.1.signum() == g0.signum() {
        return None;
    }
    let (neg, pos) = if g0 < 0.0 {
        ((x0, g0), other)
    } else {
        (other, (x0, g0))
    };
    let tol = STAGE_TOL * (1.0 + x0.abs());
    let br = illinois(g, neg, pos, tol, ROOT_ITERATIONS);
    let x = 0.5 * (br.neg + br.pos);
    Some((x, f(x)?))
}

/// One step of signed length `h` from `b` by the two-stage, second-order, L-stable SDIRK
/// method (Alexander), `X_1 = b + gamma h F(s + gamma h, X_1)`, `X_2 = b + (1 - gamma) h
/// F_1 + gamma h F(s + h, X_2)`, `b_1 = X_2` (stiffly accurate), with the regions at
/// `s + gamma h` and `s + h`; returns `b`, `db/ds` and the saturated constraint at the end.
fn sdirk2(
    b: f64,
    h: f64,
    stage: &Region,
    end: &Region,
    control: Control,
) -> Option<(f64, f64, Source)> {
    let gh = SDIRK_GAMMA * h;
    let (_, k1) = implicit_stage(stage, b, gh, control)?;
    let (b1, _) = implicit_stage(end, b + (1.0 - SDIRK_GAMMA) * h * k1, gh, control)?;
    let (db1, src) = rhs(end, b1, control)?;
    Some((b1, db1, src))
}

impl<'p, 'a, F: RegionField + ?Sized> Integrator<'p, 'a, F> {
    fn band(&self, region: &Region, b: f64) -> Band {
        let tol = self.b_tol * (1.0 + b.abs());
        match (region.b_min(), region.b_max()) {
            (Some(lo), Some(hi)) if b > hi + tol => {
                if b < lo - tol {
                    Band::Below
                } else {
                    Band::Above
                }
            }
            (Some(lo), Some(_)) if b < lo - tol => Band::Below,
            (Some(_), Some(_)) => Band::Inside,
            _ => Band::Above,
        }
    }

    /// Integrates from `(s0, b0)` in segment `seg` (the segment on the side the branch goes
    /// to, for a start at a breakpoint): forward with `a_max` or backward with `a_min`, until
    /// an event; `existing` are the earlier branches it may meet.
    pub fn integrate(
        &self,
        s0: f64,
        b0: f64,
        seg: usize,
        control: Control,
        role: BranchRole,
        existing: &[Branch],
    ) -> Branch {
        let sg = &self.probe.segments[seg];
        let s = sg.node_at(s0).map_or(s0, |j| sg.node_s(j));
        let mut run = Run {
            integ: self,
            control,
            role,
            forward: control != Control::MinAcceleration,
            existing,
            seg,
            at: Point { s, b: b0, db: 0.0 },
            region: self.probe.region_at(seg, s),
            nodes: Vec::new(),
            start_range: None,
            h_max: f64::INFINITY,
            retries: 0,
        };
        let termination = match run.begin() {
            ControlFlow::Break(t) => t,
            ControlFlow::Continue(()) => loop {
                if let ControlFlow::Break(t) = run.step() {
                    break t;
                }
            },
        };
        run.finish(termination)
    }

    /// Whether a step that left the band above near `s` did so only numerically: where the
    /// NFB is a sink (`g_lo > 0`) no exact backward `a_min` trajectory reaches it from
    /// below, and where it is a source (`g_hi < 0`) no forward `a_max` one does. It happens
    /// where the edge below the top vertex is nearly horizontal (next to a corner of the
    /// NFB), so that `a_min` (`a_max`) changes fast with `b` just below the NFB and a step
    /// of the grid is too long for the stiff equation; the step is then retried with
    /// shorter ones.
    fn numerical_exit(&self, seg: usize, s: f64, control: Control) -> bool {
        let region = self.probe.region(seg, s);
        let Some(mut top) = Top::of(&region, s) else {
            return false;
        };
        let Some(slope) = self
            .probe
            .slope(seg, s, top.pair, top.b_max, Difference::Central)
        else {
            return false;
        };
        top.slope = slope;
        match control {
            Control::MinAcceleration => top.class() == Class::Sink,
            Control::MaxAcceleration => top.class() == Class::Source,
            Control::FollowBoundary => false,
        }
    }

    /// Where the step from `p` to `q` passes the vertex between the edges `from` (saturated
    /// at `p`) and `to` (at `q`): the root of the height above that vertex of a partial RK4
    /// step from `p` (smooth up to the vertex, where only `from` is saturated), by a
    /// bracketed secant search with exact regions. The node is put on the vertex itself, `b`
    /// its height and `a` its acceleration (the same along both edges), so that the branch's
    /// `a` is continuous through the switch. `None` if the vertex is not found at both ends
    /// with a sign change, or the root is at an end.
    fn locate_switch(
        &self,
        seg: usize,
        (p, q): (Point, Point),
        (start, end): (&Region, &Region),
        (from, to): (Source, Source),
        control: Control,
    ) -> Option<StepEnd<'static>> {
        let h = q.s - p.s;
        let vertex = |r: &Region| between(r, from, to);
        let (g0, g1) = (p.b - vertex(start)?.b, q.b - vertex(end)?.b);
        // A step that starts on the vertex (a seed at a vertex of the two edges) leaves it.
        if g0 * g1 >= 0.0 || g0.abs() <= self.b_tol * (1.0 + p.b.abs()) {
            return None;
        }
        let partial = |t: f64| self.partial_step(seg, p, t * h, control);
        let probe = |t: f64| {
            let e = partial(t)?;
            Some(e.at.b - vertex(&e.end)?.b)
        };
        let (neg, pos) = if g0 < 0.0 {
            ((0.0, g0), (1.0, g1))
        } else {
            ((1.0, g1), (0.0, g0))
        };
        let br = illinois(probe, neg, pos, SWITCH_TOL, SWITCH_ITERATIONS);
        let t = 0.5 * (br.neg + br.pos);
        if !(AT_END..=1.0 - AT_END).contains(&t) {
            return None;
        }
        let e = partial(t)?;
        let (b, db) = on_vertex(&e.end, vertex(&e.end), e.at.b, control)?;
        // At the vertex both edges are saturated; the branch continues along `to`.
        Some(StepEnd {
            at: Point {
                s: p.s + t * h,
                b,
                db,
            },
            source: to,
            mid: e.mid,
            end: e.end,
        })
    }

    /// Where the step from `p` to `q` stops saturating `from`, where [`Self::locate_switch`]
    /// cannot tell (the vertex between the two edges is not one of both ends' regions): by
    /// bisection on the constraint saturated at the end of a partial RK4 step, to
    /// [`SWITCH_BRACKET`] of the step. The node is put on the vertex of `from` and the
    /// constraint saturated after it where the region there has it (the error of the
    /// location then enters at second order only).
    fn bisect_switch(
        &self,
        seg: usize,
        (p, q): (Point, Point),
        from: Source,
        control: Control,
    ) -> Option<StepEnd<'static>> {
        let h = q.s - p.s;
        let partial = |t: f64| self.partial_step(seg, p, t * h, control);
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut after = partial(1.0)?;
        while hi - lo > SWITCH_BRACKET {
            let t = 0.5 * (lo + hi);
            let here = partial(t)?;
            if here.source == from {
                lo = t;
            } else {
                hi = t;
                after = here;
            }
        }
        if !(AT_END..=1.0 - AT_END).contains(&hi) {
            return None;
        }
        let to = after.source;
        let (b, db) = on_vertex(
            &after.end,
            between(&after.end, from, to),
            after.at.b,
            control,
        )
        .unwrap_or((after.at.b, after.at.db));
        Some(StepEnd {
            at: Point {
                s: p.s + hi * h,
                b,
                db,
            },
            source: to,
            mid: after.mid,
            end: after.end,
        })
    }

    /// The RK4 step of signed length `h` from `p` with exact regions: its end, the
    /// constraint saturated there and the regions at its midpoint and end.
    fn partial_step(
        &self,
        seg: usize,
        p: Point,
        h: f64,
        control: Control,
    ) -> Option<StepEnd<'static>> {
        let mid = self.probe.region(seg, p.s + 0.5 * h);
        let end = self.probe.region(seg, p.s + h);
        let (b, db, source) = rk4(p.b, p.db, h, &mid, &end, control)?;
        Some(StepEnd {
            at: Point { s: p.s + h, b, db },
            source,
            mid: Cow::Owned(mid),
            end: Cow::Owned(end),
        })
    }

    /// Locates where the step `exit` leaves the band (above or below) within the fraction
    /// `(0, t_hi]` of the step: the root of the excess of a partial RK4 step of length
    /// `t h` over the exact band at `s + t h`. Returns the point on the admissible side (`b`
    /// clamped into the band), with its slope, and the constraint saturated there.
    fn locate_exit(&self, exit: &Leaving<'_>) -> (Point, Source) {
        let Leaving {
            seg,
            from,
            start,
            h,
            t_hi,
            kind,
            control,
        } = *exit;
        let Point { s, b, db } = from;
        let step = |t: f64| {
            let e = self.partial_step(seg, from, t * h, control)?;
            Some((e.at.b, e.end.into_owned()))
        };
        let excess = |b1: f64, r: &Region| -> f64 {
            let v = match kind {
                Band::Below => r.b_min().map(|lo| lo - b1),
                _ => r.b_max().map(|hi| b1 - hi),
            };
            v.unwrap_or(1.0 + b1.abs())
        };
        let g0 = excess(b, start).min(-f64::MIN_POSITIVE);
        let g1 = step(t_hi).map_or(1.0 + b.abs(), |(b1, r)| excess(b1, &r).max(0.0));
        let tol = self.s_tol / h.abs();
        let bracket = illinois(
            |t| step(t).map(|(b1, r)| excess(b1, &r)),
            (0.0, g0),
            (t_hi, g1),
            tol,
            EXIT_ITERATIONS,
        );
        let t = bracket.neg;
        let se = s + t * h;
        let (b1, r) = if t > 0.0 {
            step(t).unwrap_or((b, start.clone()))
        } else {
            (b, start.clone())
        };
        let (lo, hi) = (r.b_min().unwrap_or(b1), r.b_max().unwrap_or(b1));
        let bc = b1.clamp(lo.min(hi), hi.max(lo));
        let (dbe, src) = rhs(&r, bc, control).unwrap_or((db, Source::NonNegativeSpeed));
        (
            Point {
                s: se,
                b: bc,
                db: dbe,
            },
            src,
        )
    }
}

impl<'p, F: RegionField + ?Sized> Run<'_, 'p, '_, F> {
    /// The first node; the branch ends there if it starts outside the band.
    fn begin(&mut self) -> ControlFlow<Termination> {
        let b = self.at.b;
        let start = self.integ.band(&self.region, b);
        let inside = rhs(&self.region, b, self.control).filter(|_| start == Band::Inside);
        let Some((db, src)) = inside else {
            let (db, src) =
                rhs(&self.region, b, self.control).unwrap_or((0.0, Source::NonNegativeSpeed));
            self.at.db = db;
            self.nodes.push(self.at.node(src));
            return ControlFlow::Break(if start == Band::Below {
                Termination::LowerBoundary
            } else {
                Termination::UpperBoundary
            });
        };
        self.at.db = db;
        self.nodes.push(self.at.node(src));
        self.start_range = set_valued(&self.region, b);
        ControlFlow::Continue(())
    }

    /// One step: across the breakpoint at the end of the segment, or towards the next node
    /// of the grid (ended early at a change of the saturated constraint), taken, retried
    /// shorter or ending the branch.
    fn step(&mut self) -> ControlFlow<Termination> {
        let sg = &self.integ.probe.segments[self.seg];
        let at_end = if self.forward {
            self.at.s >= sg.s1
        } else {
            self.at.s <= sg.s0
        };
        if at_end {
            return self.cross_breakpoint();
        }
        let Some(j) = sg.next_node(self.at.s, self.forward) else {
            return ControlFlow::Break(Termination::PathEnd);
        };
        let Some(trial) = self.trial(j) else {
            return ControlFlow::Break(Termination::UpperBoundary);
        };
        let next = self.end_at_switch(trial);
        self.accept(next)
    }

    /// Continues in the next segment, with the region on its side of the breakpoint, if the
    /// branch is inside that region's band.
    fn cross_breakpoint(&mut self) -> ControlFlow<Termination> {
        let probe: &'p Probe<'_, F> = self.integ.probe;
        let segs = &probe.segments;
        let next = if self.forward {
            (self.seg + 1 < segs.len()).then_some(self.seg + 1)
        } else {
            self.seg.checked_sub(1)
        };
        let Some(next) = next else {
            return ControlFlow::Break(Termination::PathEnd);
        };
        let other = if self.forward {
            &segs[next].samples[0]
        } else {
            &segs[next].samples[2 * segs[next].n]
        };
        let b = self.at.b;
        match (self.integ.band(other, b), rhs(other, b, self.control)) {
            (Band::Inside, Some((d, src))) => {
                self.at.db = d;
                self.nodes.push(self.at.node(src));
                self.seg = next;
                self.region = Cow::Borrowed(other);
                ControlFlow::Continue(())
            }
            (Band::Below, _) => ControlFlow::Break(Termination::LowerBoundary),
            _ => ControlFlow::Break(Termination::UpperBoundary),
        }
    }

    /// The step towards node `j` (no longer than `h_max`): by RK4 on the grid, by the
    /// L-stable SDIRK method while retrying. `None` where the right-hand side is undefined.
    fn trial(&self, j: usize) -> Option<StepEnd<'p>> {
        let probe: &'p Probe<'_, F> = self.integ.probe;
        let (seg, s) = (self.seg, self.at.s);
        let sg = &probe.segments[seg];
        let node_s = sg.node_s(j);
        let shortened = (node_s - s).abs() > self.h_max;
        let s1 = if shortened {
            s + self.h_max.copysign(node_s - s)
        } else {
            node_s
        };
        let h = s1 - s;
        let full = !shortened && sg.node_at(s).is_some();
        let mid: Cow<'p, Region> = if full {
            let before = if self.forward { j - 1 } else { j + 1 };
            Cow::Borrowed(&sg.samples[2 * j.min(before) + 1])
        } else {
            Cow::Owned(probe.region(seg, s + 0.5 * h))
        };
        let end: Cow<'p, Region> = if shortened {
            Cow::Owned(probe.region(seg, s1))
        } else {
            Cow::Borrowed(&sg.samples[2 * j])
        };
        // Retried steps are in a stiff stretch (see `numerical_exit`), where RK4 at the
        // lengths that keep it in the band still oscillates: an L-stable step instead.
        let (b, db, source) = if self.h_max.is_finite() {
            let stage = probe.region(seg, s + SDIRK_GAMMA * h);
            sdirk2(self.at.b, h, &stage, &end, self.control)
        } else {
            rk4(self.at.b, self.at.db, h, &mid, &end, self.control)
        }?;
        Some(StepEnd {
            at: Point { s: s1, b, db },
            source,
            mid,
            end,
        })
    }

    /// A change of the saturated constraint inside the step `trial` is a kink of the
    /// right-hand side: the step ends there instead. Not in a region of zero width at both
    /// ends of the step ([`zero_width`]), whose two edges are one line: its only vertices
    /// are the ends of the band.
    fn end_at_switch(&self, trial: StepEnd<'p>) -> StepEnd<'p> {
        let from = self.nodes.last().map_or(trial.source, |n| n.source);
        if from == trial.source || (zero_width(&self.region) && zero_width(&trial.end)) {
            return trial;
        }
        let (seg, control) = (self.seg, self.control);
        let ends = (self.at, trial.at);
        let regions = (self.region.as_ref(), trial.end.as_ref());
        let switch = self
            .integ
            .locate_switch(seg, ends, regions, (from, trial.source), control)
            .or_else(|| {
                // Not a vertex of both ends' regions (the edges meet only near the switch):
                // by which constraint a partial step ends on. Not from a seed, where the
                // start lies on a vertex of two edges already.
                (self.nodes.len() > 1)
                    .then(|| self.integ.bisect_switch(seg, ends, from, control))
                    .flatten()
            });
        switch.unwrap_or(trial)
    }

    /// Takes the step to `next` if its interpolant stays admissible; otherwise retries it
    /// shorter, or ends the branch where it leaves the band or meets an earlier branch.
    fn accept(&mut self, next: StepEnd<'p>) -> ControlFlow<Termination> {
        let step = self.integ.probe.segments[self.seg].step();
        let (p, q) = (self.at, next.at);
        let h = q.s - p.s;
        let db0 = self
            .start_range
            .map_or(p.db, |range| start_slope(range, p, q));
        let (bm, dbm) = hermite(p.s, p.b, db0, q.s, q.b, q.db, p.s + 0.5 * h);
        let mid_band = self.integ.band(&next.mid, bm);
        let end_band = self.integ.band(&next.end, q.b);
        // The interpolant's own acceleration must be admissible at its midpoint too, or the
        // profile's `sddot` would not be the derivative of its `sdot` there (next to the
        // NFB, where the slice of admissible accelerations is narrow). From a seed where the
        // right-hand side jumps (a corner), the first step must also follow the control:
        // next to a corner where the constraint on the top edge loses its dependence on `a`,
        // the control changes from one end of the slice to the other within the step, and a
        // step the length of the grid's lands far from the one trajectory through the corner.
        let off = !admissible(&next.mid, bm, 0.5 * dbm)
            || (self.start_range.is_some() && !follows(&next.mid, bm, 0.5 * dbm, self.control));
        if mid_band == Band::Inside
            && h.abs() > MIN_RETRY * step
            && self.retries < MAX_ACCEL_RETRIES
            && off
        {
            self.retries += 1;
            self.h_max = 0.5 * h.abs();
            return ControlFlow::Continue(());
        }
        if mid_band != Band::Inside || end_band != Band::Inside {
            return self.leave_band(h, mid_band, end_band);
        }
        if let Some(k) = self.meets(q) {
            return ControlFlow::Break(Termination::MetBranch(k));
        }
        self.nodes.push(q.node(next.source));
        self.retries = 0;
        self.h_max = if 2.0 * self.h_max < step {
            2.0 * self.h_max
        } else {
            f64::INFINITY
        };
        self.at = q;
        self.region = next.end;
        ControlFlow::Continue(())
    }

    /// The step of signed length `h` is outside the band at its midpoint or end: retried
    /// shorter where that is only numerical, else the branch ends where it leaves the band
    /// (or where it meets an earlier branch before).
    fn leave_band(&mut self, h: f64, mid_band: Band, end_band: Band) -> ControlFlow<Termination> {
        let (t_hi, kind) = if mid_band != Band::Inside {
            (0.5, mid_band)
        } else {
            (1.0, end_band)
        };
        let exit_s = self.at.s + t_hi * h;
        if kind == Band::Above
            && h.abs() > self.integ.s_tol
            && (self.h_max.is_finite() || self.integ.numerical_exit(self.seg, exit_s, self.control))
        {
            self.h_max = 0.5 * h.abs();
            return ControlFlow::Continue(());
        }
        let (exit, source) = self.integ.locate_exit(&Leaving {
            seg: self.seg,
            from: self.at,
            start: &self.region,
            h,
            t_hi,
            kind,
            control: self.control,
        });
        if let Some(k) = self.meets(exit) {
            return ControlFlow::Break(Termination::MetBranch(k));
        }
        self.nodes.push(exit.node(source));
        ControlFlow::Break(if kind == Band::Below {
            Termination::LowerBoundary
        } else {
            Termination::UpperBoundary
        })
    }

    /// Where the step from the branch's last point to `q` meets an earlier branch (with the
    /// start slope of the branch's first step set): the node there is added, and the index
    /// of the branch met returned.
    fn meets(&mut self, q: Point) -> Option<usize> {
        set_start_slope(&mut self.nodes, self.start_range.take(), self.at, q);
        let (u, k) = meet(self.existing, self.at, q, self.forward)?;
        let src = self
            .nodes
            .last()
            .map_or(Source::NonNegativeSpeed, |n| n.source);
        self.nodes.push(u.node(src));
        Some(k)
    }

    /// The branch, its nodes in increasing `s`.
    fn finish(mut self, termination: Termination) -> Branch {
        if !self.forward {
            self.nodes.reverse();
        }
        Branch {
            role: self.role,
            control: self.control,
            nodes: self.nodes,
            termination,
        }
    }
}

/// Where the step from `p` to `q` first meets an existing branch: the point on the step's
/// Hermite interpolant, and the branch's index.
fn meet(existing: &[Branch], p: Point, q: Point, forward: bool) -> Option<(Point, usize)> {
    let (u, k) = first_crossing(existing, p, q, forward)?;
    let (b, db) = hermite(p.s, p.b, p.db, q.s, q.b, q.db, u);
    Some((Point { s: u, b, db }, k))
}

/// The first point (in the direction of integration) in the step from `p` to `q` where the
/// step's Hermite interpolant reaches an existing branch from below, with that branch's
/// index.
fn first_crossing(existing: &[Branch], p: Point, q: Point, forward: bool) -> Option<(f64, usize)> {
    let (lo, hi) = (p.s.min(q.s), p.s.max(q.s));
    let new = |u: f64| hermite(p.s, p.b, p.db, q.s, q.b, q.db, u).0;
    let mut best: Option<(f64, usize)> = None;
    for (k, br) in existing.iter().enumerate() {
        if !br.has_length() {
            continue;
        }
        let (blo, bhi) = br.s_range();
        let (olo, ohi) = (lo.max(blo), hi.min(bhi));
        if ohi - olo <= OVERLAP_TOL {
            continue;
        }
        let (first, last) = if forward { (olo, ohi) } else { (ohi, olo) };
        let diff = |u: f64| br.value_at(u).map(|(v, _)| new(u) - v);
        let (Some(d0), Some(d1)) = (diff(first), diff(last)) else {
            continue;
        };
        let u = if d0 >= 0.0 {
            first
        } else if d1 >= 0.0 {
            illinois(diff, (first, d0), (last, d1), CROSSING_TOL, ROOT_ITERATIONS).pos
        } else {
            continue;
        };
        let earlier = match best {
            None => true,
            Some((v, _)) => (forward && u < v) || (!forward && u > v),
        };
        if earlier {
            best = Some((u, k));
        }
    }
    best
}
