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

use stride_polygon::{Region, Source, Vertex};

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

/// The end of a step shortened to a change of the saturated constraint.
struct Switch {
    s: f64,
    b: f64,
    db: f64,
    source: Source,
    mid: Region,
    end: Region,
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

/// Where the right-hand side jumps at the start `(s, b)` of a branch (`range`, from
/// [`set_valued`]), the slope `db/ds` at the start that the Hermite interpolant of the first
/// step uses: not the one-sided limit the step follows but the slope of the quadratic
/// through the step's ends with the end's slope, `2 (b_1 - b) / h - b_1'`, within `range`.
fn start_slope((lo, hi): (f64, f64), (s, b): (f64, f64), (s1, b1, db1): (f64, f64, f64)) -> f64 {
    let h = s1 - s;
    if h == 0.0 {
        return lo.max(hi.min(0.0));
    }
    (2.0 * (b1 - b) / h - db1).clamp(lo, hi)
}

/// Sets the start node's acceleration by [`start_slope`], once (`range` taken).
fn set_start_slope(
    nodes: &mut [BranchNode],
    range: Option<(f64, f64)>,
    start: (f64, f64),
    end: (f64, f64, f64),
) {
    if let (Some(range), Some(n0)) = (range, nodes.first_mut()) {
        n0.a = 0.5 * start_slope(range, start, end);
    }
}

/// Whether `a` is admissible at `b` (clamped into the band) within a relative
/// [`ACCEL_TOL`].
fn admissible(region: &Region, b: f64, a: f64) -> bool {
    let (Some(lo), Some(hi)) = (region.b_min(), region.b_max()) else {
        return false;
    };
    let Some(sl) = region.slice(b.clamp(lo, hi)) else {
        return false;
    };
    let tol = ACCEL_TOL * (1.0 + sl.a_min.abs() + sl.a_max.abs());
    a >= sl.a_min - tol && a <= sl.a_max + tol
}

/// Whether `a` is the control's acceleration at `b` (clamped into the band) within a
/// relative [`ACCEL_TOL`] of the slice.
fn follows(region: &Region, b: f64, a: f64, control: Control) -> bool {
    let (Some(lo), Some(hi)) = (region.b_min(), region.b_max()) else {
        return false;
    };
    let Some(sl) = region.slice(b.clamp(lo, hi)) else {
        return false;
    };
    let tol = ACCEL_TOL * (1.0 + sl.a_min.abs() + sl.a_max.abs());
    let target = match control {
        Control::MinAcceleration => sl.a_min,
        _ => sl.a_max,
    };
    (a - target).abs() <= tol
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
    let scale = 1.0e-12 * (1.0 + x0.abs()) + g0.abs();
    let dir = -g0.signum();
    let mut step = scale;
    let mut other = (x0, g0);
    for _ in 0..200 {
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
    let tol = 1.0e-15 * (1.0 + x0.abs());
    let br = illinois(g, neg, pos, tol, 100);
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
        let forward = control != Control::MinAcceleration;
        let segs = &self.probe.segments;
        let mut seg = seg;
        let mut s = segs[seg].node_at(s0).map_or(s0, |j| segs[seg].node_s(j));
        let mut b = b0;
        let mut nodes = Vec::new();
        let node = |s: f64, b: f64, db: f64, source: Source| BranchNode {
            s,
            b,
            a: 0.5 * db,
            source,
        };
        let finish = |mut nodes: Vec<BranchNode>, termination| {
            if !forward {
                nodes.reverse();
            }
            Branch {
                role,
                control,
                nodes,
                termination,
            }
        };
        // The end of a step from `p` to `q` (each `(s, b, db/ds)`), with the start slope of
        // the branch's first step set: where it meets an earlier branch, the node there and
        // the branch's index.
        let met = |nodes: &mut Vec<BranchNode>,
                   range: Option<(f64, f64)>,
                   p: (f64, f64, f64),
                   q: (f64, f64, f64)| {
            set_start_slope(nodes, range, (p.0, p.1), q);
            let (u, bu, dbu, k) = meet(existing, p, q, forward)?;
            let src = nodes.last().map_or(Source::NonNegativeSpeed, |n| n.source);
            nodes.push(node(u, bu, dbu, src));
            Some(k)
        };
        let mut region = self.probe.region_at(seg, s);
        let start = self.band(&region, b);
        let Some((mut db, src)) = rhs(&region, b, control).filter(|_| start == Band::Inside) else {
            let (db, src) = rhs(&region, b, control).unwrap_or((0.0, Source::NonNegativeSpeed));
            nodes.push(node(s, b, db, src));
            let t = if start == Band::Below {
                Termination::LowerBoundary
            } else {
                Termination::UpperBoundary
            };
            return finish(nodes, t);
        };
        nodes.push(node(s, b, db, src));
        let mut start_range = set_valued(&region, b);
        // The longest step allowed while a step that left the band is being retried with
        // shorter ones (see `numerical_exit`); infinite on the grid.
        let mut h_max = f64::INFINITY;
        // Retries of the current step for an inadmissible acceleration of the interpolant.
        let mut retries = 0;
        loop {
            let sg = &segs[seg];
            let at_end = if forward { s >= sg.s1 } else { s <= sg.s0 };
            if at_end {
                let next = if forward {
                    (seg + 1 < segs.len()).then_some(seg + 1)
                } else {
                    seg.checked_sub(1)
                };
                let Some(next) = next else {
                    return finish(nodes, Termination::PathEnd);
                };
                let other = if forward {
                    &segs[next].samples[0]
                } else {
                    &segs[next].samples[2 * segs[next].n]
                };
                match (self.band(other, b), rhs(other, b, control)) {
                    (Band::Inside, Some((d, src))) => {
                        db = d;
                        nodes.push(node(s, b, db, src));
                        seg = next;
                        region = Cow::Borrowed(other);
                        continue;
                    }
                    (Band::Below, _) => return finish(nodes, Termination::LowerBoundary),
                    _ => return finish(nodes, Termination::UpperBoundary),
                }
            }
            let Some(j) = sg.next_node(s, forward) else {
                return finish(nodes, Termination::PathEnd);
            };
            let node_s = sg.node_s(j);
            let shortened = (node_s - s).abs() > h_max;
            let s1 = if shortened {
                s + h_max.copysign(node_s - s)
            } else {
                node_s
            };
            let h = s1 - s;
            let full = !shortened && sg.node_at(s).is_some();
            let mid: Cow<'p, Region> = if full {
                Cow::Borrowed(&sg.samples[2 * j.min(if forward { j - 1 } else { j + 1 }) + 1])
            } else {
                Cow::Owned(self.probe.region(seg, s + 0.5 * h))
            };
            let end: Cow<'p, Region> = if shortened {
                Cow::Owned(self.probe.region(seg, s1))
            } else {
                Cow::Borrowed(&sg.samples[2 * j])
            };
            // Retried steps are in a stiff stretch (see `numerical_exit`), where RK4 at the
            // lengths that keep it in the band still oscillates: an L-stable step instead.
            let stepped = if h_max.is_finite() {
                sdirk2(
                    b,
                    h,
                    &self.probe.region(seg, s + SDIRK_GAMMA * h),
                    &end,
                    control,
                )
            } else {
                rk4(b, db, h, &mid, &end, control)
            };
            let Some((b1, db1, src1)) = stepped else {
                return finish(nodes, Termination::UpperBoundary);
            };
            // A change of the saturated constraint inside the step is a kink of the
            // right-hand side: end the step there.
            let from = nodes.last().map_or(src1, |n| n.source);
            let ends = ((s, b, db), (s1, b1, db1));
            let switch = (from != src1)
                .then(|| {
                    self.locate_switch(seg, ends, (&region, &end), (from, src1), control)
                        .or_else(|| {
                            // Not a vertex of both ends' regions (the edges meet only near the
                            // switch): by which constraint a partial step ends on. Not from a
                            // seed, where the start lies on a vertex of two edges already.
                            (nodes.len() > 1)
                                .then(|| self.bisect_switch(seg, ends, from, control))
                                .flatten()
                        })
                })
                .flatten();
            let (s1, b1, db1, src1, mid, end) = match switch {
                Some(k) => (
                    k.s,
                    k.b,
                    k.db,
                    k.source,
                    Cow::Owned(k.mid),
                    Cow::Owned(k.end),
                ),
                None => (s1, b1, db1, src1, mid, end),
            };
            let h = s1 - s;
            let db0 = start_range.map_or(db, |range| start_slope(range, (s, b), (s1, b1, db1)));
            let (bm, dbm) = hermite(s, b, db0, s1, b1, db1, s + 0.5 * h);
            let (mid_band, end_band) = (self.band(&mid, bm), self.band(&end, b1));
            // The interpolant's own acceleration must be admissible at its midpoint too, or
            // the profile's `sddot` would not be the derivative of its `sdot` there (next
            // to the NFB, where the slice of admissible accelerations is narrow).
            // From a seed where the right-hand side jumps (a corner), the first step must
            // also follow the control: next to a corner where the constraint on the top edge
            // loses its dependence on `a`, the control changes from one end of the slice to
            // the other within the step, and a step the length of the grid's lands far from
            // the one trajectory through the corner.
            let off = !admissible(&mid, bm, 0.5 * dbm)
                || (start_range.is_some() && !follows(&mid, bm, 0.5 * dbm, control));
            if mid_band == Band::Inside
                && h.abs() > MIN_RETRY * sg.step()
                && retries < MAX_ACCEL_RETRIES
                && off
            {
                retries += 1;
                h_max = 0.5 * h.abs();
                continue;
            }
            if mid_band != Band::Inside || end_band != Band::Inside {
                let (t_hi, kind) = if mid_band != Band::Inside {
                    (0.5, mid_band)
                } else {
                    (1.0, end_band)
                };
                let exit_s = s + t_hi * h;
                if kind == Band::Above
                    && h.abs() > self.s_tol
                    && (h_max.is_finite() || self.numerical_exit(seg, exit_s, control))
                {
                    h_max = 0.5 * h.abs();
                    continue;
                }
                let (se, be, dbe, srce) =
                    self.locate_exit(seg, (s, b, db), &region, h, t_hi, kind, control);
                // An earlier branch met before the exit ends the branch there instead.
                if let Some(k) = met(&mut nodes, start_range.take(), (s, b, db), (se, be, dbe)) {
                    return finish(nodes, Termination::MetBranch(k));
                }
                nodes.push(node(se, be, dbe, srce));
                let t = if kind == Band::Below {
                    Termination::LowerBoundary
                } else {
                    Termination::UpperBoundary
                };
                return finish(nodes, t);
            }
            if let Some(k) = met(&mut nodes, start_range.take(), (s, b, db), (s1, b1, db1)) {
                return finish(nodes, Termination::MetBranch(k));
            }
            nodes.push(node(s1, b1, db1, src1));
            retries = 0;
            h_max = if 2.0 * h_max < sg.step() {
                2.0 * h_max
            } else {
                f64::INFINITY
            };
            s = s1;
            b = b1;
            db = db1;
            region = end;
        }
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

    /// Where the step from `p` to `q` (each `(s, b, db/ds)`) passes the vertex between the
    /// edges `from` (saturated at `p`) and `to` (at `q`): the root of the height above that
    /// vertex of a partial RK4 step from `p` (smooth up to the vertex, where only `from` is
    /// saturated), by a bracketed secant search with exact regions. The node is put on the
    /// vertex itself, `b` its height and `a` its acceleration (the same along both edges),
    /// so that the branch's `a` is continuous through the switch. `None` if the vertex is
    /// not found at both ends with a sign change, or the root is at an end.
    fn locate_switch(
        &self,
        seg: usize,
        (p, q): ((f64, f64, f64), (f64, f64, f64)),
        (start, end): (&Region, &Region),
        (from, to): (Source, Source),
        control: Control,
    ) -> Option<Switch> {
        let h = q.0 - p.0;
        let vertex = |r: &Region| between(r, from, to);
        let (g0, g1) = (p.1 - vertex(start)?.b, q.1 - vertex(end)?.b);
        // A step that starts on the vertex (a seed at a vertex of the two edges) leaves it.
        if g0 * g1 >= 0.0 || g0.abs() <= self.b_tol * (1.0 + p.1.abs()) {
            return None;
        }
        let partial = |t: f64| self.partial_step(seg, p, t * h, control);
        let probe = |t: f64| {
            let (_, end, (b, _, _)) = partial(t)?;
            Some(b - vertex(&end)?.b)
        };
        let (neg, pos) = if g0 < 0.0 {
            ((0.0, g0), (1.0, g1))
        } else {
            ((1.0, g1), (0.0, g0))
        };
        let br = illinois(probe, neg, pos, SWITCH_TOL, 30);
        let t = 0.5 * (br.neg + br.pos);
        if !(1.0e-6..=1.0 - 1.0e-6).contains(&t) {
            return None;
        }
        let (mid, end, (b, _, _)) = partial(t)?;
        let (b, db) = on_vertex(&end, vertex(&end), b, control)?;
        // At the vertex both edges are saturated; the branch continues along `to`.
        Some(Switch {
            s: p.0 + t * h,
            b,
            db,
            source: to,
            mid,
            end,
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
        (p, q): ((f64, f64, f64), (f64, f64, f64)),
        from: Source,
        control: Control,
    ) -> Option<Switch> {
        let h = q.0 - p.0;
        let partial = |t: f64| self.partial_step(seg, p, t * h, control);
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut after = partial(1.0)?;
        while hi - lo > SWITCH_BRACKET {
            let t = 0.5 * (lo + hi);
            let here = partial(t)?;
            if here.2 .2 == from {
                lo = t;
            } else {
                hi = t;
                after = here;
            }
        }
        if !(1.0e-6..=1.0 - 1.0e-6).contains(&hi) {
            return None;
        }
        let (mid, end, (b, db, to)) = after;
        let (b, db) = on_vertex(&end, between(&end, from, to), b, control).unwrap_or((b, db));
        Some(Switch {
            s: p.0 + hi * h,
            b,
            db,
            source: to,
            mid,
            end,
        })
    }

    /// The RK4 step of signed length `h` from `p = (s, b, db/ds)` with exact regions: the
    /// regions at its midpoint and end, and `b`, `db/ds` and the saturated constraint there.
    fn partial_step(
        &self,
        seg: usize,
        p: (f64, f64, f64),
        h: f64,
        control: Control,
    ) -> Option<(Region, Region, (f64, f64, Source))> {
        let mid = self.probe.region(seg, p.0 + 0.5 * h);
        let end = self.probe.region(seg, p.0 + h);
        let at_end = rk4(p.1, p.2, h, &mid, &end, control)?;
        Some((mid, end, at_end))
    }

    /// Locates where the step of signed length `h` from `(s, b, db)` leaves the band (above or
    /// below) within the fraction `(0, t_hi]` of the step: the root of the excess of a
    /// partial RK4 step of length `t h` over the exact band at `s + t h`. Returns the point on
    /// the admissible side (`b` clamped into the band), its slope and saturated constraint.
    #[allow(clippy::too_many_arguments)]
    fn locate_exit(
        &self,
        seg: usize,
        (s, b, db): (f64, f64, f64),
        start: &Region,
        h: f64,
        t_hi: f64,
        kind: Band,
        control: Control,
    ) -> (f64, f64, f64, Source) {
        let step = |t: f64| {
            let (_, end, (b1, _, _)) = self.partial_step(seg, (s, b, db), t * h, control)?;
            Some((b1, end))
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
            60,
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
        (se, bc, dbe, src)
    }
}

/// Where the step from `p` to `q` (each `(s, b, db/ds)`) first meets an existing branch:
/// `(s, b, db/ds, index)` on the step's Hermite interpolant.
fn meet(
    existing: &[Branch],
    p: (f64, f64, f64),
    q: (f64, f64, f64),
    forward: bool,
) -> Option<(f64, f64, f64, usize)> {
    let (u, k) = first_crossing(existing, p, q, forward)?;
    let (bu, dbu) = hermite(p.0, p.1, p.2, q.0, q.1, q.2, u);
    Some((u, bu, dbu, k))
}

/// The first point (in the direction of integration) in the step from `p` to `q` (each
/// `(s, b, db/ds)`) where the step's Hermite interpolant reaches an existing branch from
/// below, with that branch's index.
fn first_crossing(
    existing: &[Branch],
    p: (f64, f64, f64),
    q: (f64, f64, f64),
    forward: bool,
) -> Option<(f64, usize)> {
    let (lo, hi) = (p.0.min(q.0), p.0.max(q.0));
    let new = |u: f64| hermite(p.0, p.1, p.2, q.0, q.1, q.2, u).0;
    let mut best: Option<(f64, usize)> = None;
    for (k, br) in existing.iter().enumerate() {
        if !br.has_length() {
            continue;
        }
        let (blo, bhi) = br.s_range();
        let (olo, ohi) = (lo.max(blo), hi.min(bhi));
        if ohi - olo <= 1.0e-14 {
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
            illinois(diff, (first, d0), (last, d1), 1.0e-14, 100).pos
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
