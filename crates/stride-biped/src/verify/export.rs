//! The exported time series: the solver's profile resampled densely enough for the
//! numerical derivatives of the certificate, with the efforts recovered at every sample and
//! times integrated along the solver's own interpolant ([`HermiteInterval`],
//! [`DenseProfile`]), re-integrated where needed with the solver's own RK4
//! ([`integrate_control`]).

use std::collections::HashMap;
use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;

use stride_gait::Phase;
use stride_phase::{
    control_acceleration, integrate_control, Control, DenseProfile, HermiteInterval, Knot,
    ProfileSample, RegionField, Rk4Options,
};
use stride_polygon::{Region, RegionBounds, Side};

use super::SolvedInputs;
use crate::error::StepError;
use crate::solve::{BipedField, Solution};
use crate::step::Step;
use crate::trajectory::{trajectory_with, Evaluation, ProfilePoint, Sample, Trajectory};

/// Profile points inserted per solver interval in the exported time series by default
/// ([`dense_trajectory`] with `refinement = EXPORT_REFINEMENT`).
pub const EXPORT_REFINEMENT: usize = 4;

/// How far (relative to `1 + |a|`) the admissible acceleration nearest to the interpolant's
/// may lie from it at an inserted sample before the interval counts as holding a kink the
/// solver stepped over ([`dense_trajectory`]): the interpolant is fourth-order accurate, so
/// on a smooth interval it is off by round-off and the solver's tolerances only.
pub const INTERPOLANT_TOLERANCE: f64 = 1.0e-6;

/// Sub-intervals per export interval where the solver's interpolant is re-integrated
/// ([`dense_trajectory`]): enough that a kink of `a(s, b)` close to the start of a phase
/// still has a full derivative stencil of samples between the two.
pub const ROUGH_REFINEMENT: usize = 4;

/// Halvings of an export step the re-integration may take (at most `2^12` sub-steps;
/// [`Rk4Options::max_halvings`]): next to a corner of the NFB the extremal acceleration
/// changes by tens of percent within a few `1e-5` of `s` (a stiff stretch), and a step of
/// the export's spacing overshoots the NFB, where no effort is admissible.
pub const MAX_HALVINGS: u32 = 12;

/// The step's rows and default region ([`Evaluation`]) at every `(s, side)` evaluated for
/// one interval of the export, each computed once: the re-integration's RK4 evaluates the
/// regions at its nodes, where the samples are then recovered, and a forward
/// re-integration's nodes fall on the interval's inserted points (the same `s` to the bit).
/// As a [`RegionField`] it is the step's ([`BipedField`]); regions within other bounds are
/// the step's, not kept.
struct Evaluated<'a> {
    step: &'a Step,
    field: BipedField<'a>,
    kept: Mutex<HashMap<(u64, Side), Evaluation>>,
}

impl<'a> Evaluated<'a> {
    fn new(step: &'a Step) -> Evaluated<'a> {
        Evaluated {
            step,
            field: BipedField::new(step),
            kept: Mutex::new(HashMap::new()),
        }
    }

    /// The evaluation at `(s, side)` ([`Evaluation::at`]), kept from before if it was made.
    fn at(&self, s: f64, side: Side) -> Result<Evaluation, StepError> {
        let key = (s.to_bits(), side);
        let kept = || self.kept.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(e) = kept().get(&key) {
            return Ok(e.clone());
        }
        let e = Evaluation::at(self.step, s, side)?;
        kept().insert(key, e.clone());
        Ok(e)
    }

    /// The region within the default bounds at `(s, side)`.
    fn region_at(&self, s: f64, side: Side) -> Result<Region, StepError> {
        Ok(self.at(s, side)?.region)
    }

    /// The trajectory of `profile` ([`crate::trajectory::trajectory`]) from the kept
    /// evaluations.
    fn trajectory(&self, profile: &[ProfilePoint]) -> Result<Trajectory, StepError> {
        trajectory_with(self.step, profile, |p| self.at(p.s, p.side))
    }

    /// Forget the evaluations (at the start of another interval).
    fn forget(&mut self) {
        self.kept
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .clear();
    }
}

impl RegionField for Evaluated<'_> {
    type Error = StepError;

    fn region(&self, s: f64, side: Side, bounds: RegionBounds) -> Result<Region, StepError> {
        if bounds == RegionBounds::default() {
            self.region_at(s, side)
        } else {
            self.field.region(s, side, bounds)
        }
    }

    fn breakpoints(&self) -> &[f64] {
        self.field.breakpoints()
    }
}

/// The profile from `p` to `q` (same side, `q.s > p.s`) re-integrated under `control` in the
/// direction the solver integrates it (maximum acceleration forward from `p`, minimum
/// acceleration backward from `q`: the stable direction next to the NFB, where the other
/// one leaves the band at once): the solver's classical RK4 on `db/ds = 2 a(s, b)` with
/// `intervals` equal steps, each halved while it ends outside the band (up to
/// [`MAX_HALVINGS`] times; [`integrate_control`]), and the mismatch with the far end's `b` (the solver's own step error)
/// spread linearly over the interval (`b` corrected in proportion to the distance from the
/// start, `a` by half its slope), so that the points join `p` and `q` exactly. Returns the
/// points strictly inside, in increasing `s`; `None` if the region empties on the way.
fn reintegrate(
    at: &Evaluated,
    p: &ProfilePoint,
    q: &ProfilePoint,
    control: Control,
    intervals: usize,
) -> Result<Option<Vec<ProfilePoint>>, StepError> {
    let (from, to) = match control {
        Control::MinAcceleration => (q, p),
        _ => (p, q),
    };
    let options = Rk4Options::default()
        .with_intervals(intervals)
        .with_max_halvings(MAX_HALVINGS);
    let start = Knot::new(from.s, from.b, from.a);
    let Some(mut nodes) = integrate_control(at, from.side, start, to.s, control, &options)? else {
        return Ok(None);
    };
    let Some(b_end) = nodes.last().map(|n| n.b) else {
        return Ok(None);
    };
    let mismatch = to.b - b_end;
    let length = to.s - from.s;
    nodes.pop();
    if control == Control::MinAcceleration {
        nodes.reverse();
    }
    Ok(Some(
        nodes
            .into_iter()
            .map(|n| ProfilePoint {
                s: n.s,
                side: p.side,
                b: n.b + mismatch * (n.s - from.s) / length,
                a: n.a + 0.5 * mismatch / length,
            })
            .collect(),
    ))
}

/// The solver's profile of a feasible `solution` as profile points (the sides as the
/// trajectory's phases) with the control applied on each, and whether the point is a kink
/// of the acceleration: a change of the saturated constraint along one branch (a vertex of
/// the region the branch passes, where `a` is continuous but `da/ds` jumps).
fn solver_profile(solution: &Solution) -> Result<Vec<(ProfilePoint, Control, bool)>, StepError> {
    let Some(st) = solution.phase_plane.outcome.feasible() else {
        return Ok(Vec::new());
    };
    if st.samples.len() != solution.trajectory.samples.len() {
        return Err(StepError::Export {
            reason: "the trajectory does not match the solver's profile".to_string(),
        });
    }
    let kink = |k: usize| {
        let p = &st.samples[k];
        let differs = |q: Option<&ProfileSample>| {
            q.is_some_and(|q| q.s != p.s && q.control == p.control && q.saturated != p.saturated)
        };
        // The solver puts the node on the vertex and labels it with the constraint after
        // it in the direction of integration: forward, the first node of the new one;
        // backward, the last (in increasing `s`).
        // Not where the profile is split already (a switch or a breakpoint at the same
        // `s`), which would leave a piece of one row.
        let (prev, next) = (
            k.checked_sub(1).and_then(|j| st.samples.get(j)),
            st.samples.get(k + 1),
        );
        let inside = prev.is_some_and(|q| q.s != p.s) && next.is_some_and(|q| q.s != p.s);
        inside
            && match p.control {
                Control::MaxAcceleration => differs(prev),
                Control::MinAcceleration => differs(next),
                Control::FollowBoundary => false,
            }
    };
    Ok(st
        .samples
        .iter()
        .zip(&solution.trajectory.samples)
        .enumerate()
        .map(|(k, (p, sample))| {
            let side = match sample.phase {
                Phase::Ssp => Side::Before,
                Phase::Dsp => Side::After,
            };
            (
                ProfilePoint {
                    s: p.s,
                    side,
                    b: p.b,
                    a: p.a,
                },
                p.control,
                kink(k),
            )
        })
        .collect())
}

/// Solver samples closer than this fraction of the median interval to their neighbours are
/// left out of the export (not a switch, a breakpoint or an end: these are where the
/// profile is split), where the solver took very short steps (a retried step next to the
/// NFB, an event just after a node): samples much closer than their neighbours would
/// amplify round-off in numerical derivatives. A kink left out is then within that
/// distance of a split or another kink.
pub const CROWDED: f64 = 1.0e-2;

/// The solver's samples to export, with their indices, without the crowded ones
/// ([`CROWDED`]); and the shortest interval worth refining.
#[allow(clippy::type_complexity)]
fn thinned(
    all: &[(ProfilePoint, Control, bool)],
) -> (Vec<(usize, &(ProfilePoint, Control, bool))>, f64) {
    let mut lengths: Vec<f64> = all
        .windows(2)
        .map(|w| w[1].0.s - w[0].0.s)
        .filter(|&d| d > 0.0)
        .collect();
    lengths.sort_by(f64::total_cmp);
    let min_gap = CROWDED * lengths.get(lengths.len() / 2).copied().unwrap_or(0.0);
    // Interior samples not at a split of the profile.
    let movable = |k: usize| {
        let p = &all[k].0;
        let split = |q: &ProfilePoint| q.s == p.s || q.side != p.side;
        k > 0 && k + 1 < all.len() && !split(&all[k - 1].0) && !split(&all[k + 1].0)
    };
    let mut out: Vec<(usize, &(ProfilePoint, Control, bool))> = Vec::with_capacity(all.len());
    for (k, point) in all.iter().enumerate() {
        if movable(k) {
            let after_last = out.last().is_some_and(|(_, q)| point.0.s - q.0.s < min_gap);
            let before_next = !point.2 && all[k + 1].0.s - point.0.s < min_gap;
            if after_last || before_next {
                continue;
            }
        }
        out.push((k, point));
    }
    (out, min_gap)
}

/// A solver sample to export: its profile point, the control applied after it, whether it
/// is a kink of the acceleration, and its efforts.
#[derive(Clone)]
struct Node {
    point: ProfilePoint,
    control: Control,
    kink: bool,
    sample: Sample,
}

/// Largest change of `b` over a piece of the profile, relative to `1 + b`, for which the
/// piece is negligible: a switch that close to an end of the step (`trim_negligible_ends`).
pub const NEGLIGIBLE_PIECE: f64 = 1.0e-9;

/// Whether the nodes `from ..= to` (one piece) move `b` by no more than
/// [`NEGLIGIBLE_PIECE`].
fn negligible(nodes: &[Node], from: usize, to: usize) -> bool {
    let (p, q) = (&nodes[from].point, &nodes[to].point);
    let a = nodes[from..=to]
        .iter()
        .fold(0.0_f64, |m, n| m.max(n.point.a.abs()));
    2.0 * a * (q.s - p.s).abs() <= NEGLIGIBLE_PIECE * (1.0 + p.b.abs().max(q.b.abs()))
}

/// Whether nodes `k` and `k + 1` are the two sides of a split of the profile (a switch or
/// the breakpoint: the same `s`, or another side).
fn split_at(nodes: &[Node], k: usize) -> bool {
    let (p, q) = (&nodes[k].point, &nodes[k + 1].point);
    q.s == p.s || q.side != p.side
}

/// A switch within a negligible piece of an end of the step (the solver switches 1e-10
/// before `s = 1`, or at `s = 0` itself): that end piece cannot be differentiated (fewer
/// than 3 rows) and does not move the step, so it is dropped and the next piece extended to
/// the end (its first node moved there, with its efforts recovered at the end).
fn trim_negligible_ends(at: &Evaluated, nodes: &mut Vec<Node>) -> Result<(), StepError> {
    let n = nodes.len();
    if n < 4 {
        return Ok(());
    }
    if let Some(j) = (0..n - 2).find(|&k| split_at(nodes, k)) {
        if negligible(nodes, 0, j) {
            let start = nodes[0].point.s;
            nodes.drain(..=j);
            move_node(at, &mut nodes[0], start)?;
        }
    }
    let n = nodes.len();
    if let Some(j) = (1..n - 1).rev().find(|&k| split_at(nodes, k)) {
        if negligible(nodes, j + 1, n - 1) {
            let end = nodes[n - 1].point.s;
            nodes.truncate(j + 1);
            move_node(at, &mut nodes[j], end)?;
        }
    }
    Ok(())
}

/// `node` moved to `s` (a negligible distance) with its `b`, its control's acceleration there
/// and its efforts recovered.
fn move_node(at: &Evaluated, node: &mut Node, s: f64) -> Result<(), StepError> {
    let region = at.region_at(s, node.point.side)?;
    let a = control_acceleration(&region, node.point.b, node.control).map_or(node.point.a, |x| x.a);
    node.point = ProfilePoint { s, a, ..node.point };
    node.kink = false;
    let t = node.sample.t;
    node.sample = at
        .trajectory(&[node.point])?
        .samples
        .pop()
        .unwrap_or_else(|| node.sample.clone());
    node.sample.t = t;
    Ok(())
}

/// The node where the branch of interval `j .. j + 1` (under `control`) starts, moved onto
/// `control`'s acceleration, when the solver gave it another one: the solver starts a branch
/// at a switch or at an end of the step with the slope its first step's Hermite interpolant
/// needs (inside the slice, not the one-sided limit of the control), so where the export
/// re-integrates that interval under the control instead, the node's acceleration and efforts
/// must be the control's or the piece's acceleration jumps at its end row. The start is the
/// node the re-integration begins from (the left node forward under `a_max`, the right one
/// backward under `a_min`), at an end of its piece (an end of the step or a split of the
/// profile; not a kink, whose row is shared with the next piece). `None` where the node's
/// acceleration is the control's within [`INTERPOLANT_TOLERANCE`] or it is no branch start.
fn branch_start(
    at: &Evaluated,
    interval: &Interval,
    control: Control,
) -> Result<Option<Node>, StepError> {
    let (node, piece_end) = match control {
        Control::MinAcceleration => (&*interval.q, interval.q_ends_piece),
        _ => (&*interval.p, interval.p_starts_piece),
    };
    if !piece_end || node.kink {
        return Ok(None);
    }
    let region = at.region_at(node.point.s, node.point.side)?;
    let Some(a) = control_acceleration(&region, node.point.b, control).map(|x| x.a) else {
        return Ok(None);
    };
    if (a - node.point.a).abs() <= INTERPOLANT_TOLERANCE * (1.0 + a.abs()) {
        return Ok(None);
    }
    let mut start = Node {
        point: node.point,
        control,
        kink: false,
        sample: node.sample.clone(),
    };
    move_node(at, &mut start, node.point.s)?;
    Ok(Some(start))
}

/// For every node, whether its piece of the exported series has fewer than 3 nodes: the
/// pieces end at a split of the profile and at a kink (a repeated row, which ends one piece
/// and starts the next).
fn in_short_pieces(nodes: &[Node]) -> Vec<bool> {
    let mut out = vec![false; nodes.len()];
    let mut start = 0;
    for k in 0..nodes.len() {
        let last = k + 1 == nodes.len();
        let split = !last && split_at(nodes, k);
        let kink = nodes[k].kink && k > start;
        if last || split || kink {
            if k + 1 - start < 3 {
                out[start..=k].iter_mut().for_each(|o| *o = true);
            }
            start = if kink && !split { k } else { k + 1 };
        }
    }
    out
}

/// The solved trajectory of a `solution` of `step` resampled for export: `refinement - 1`
/// extra profile points in every interval of positive length between the solver's samples,
/// a kink of the acceleration (see `solver_profile`) repeated,
/// on the cubic Hermite interpolant of `b(s)` with slopes `2 a` (the solver's own
/// representation of its branches, [`HermiteInterval`]), and torques and forces recovered
/// there as at the solver's samples. Where that interpolant leaves the admissible slice by
/// more than [`INTERPOLANT_TOLERANCE`] (an interval that holds a kink of `a(s, b)` the
/// solver stepped over, where a cubic cannot follow the extremal acceleration), the interval
/// is instead re-integrated under the solver's control with `ROUGH_REFINEMENT * refinement`
/// RK4 steps (the mismatch with the far node spread linearly over the interval). The times
/// of all samples are the integral of `ds / sdot` along the interpolant of consecutive
/// samples (8-point Gauss-Legendre, [`DenseProfile::knot_times`]), so that `t`, `s(t)` and
/// the accelerations the efforts were recovered for are one motion to the quadrature's
/// accuracy. An infeasible solution gives an empty trajectory.
pub fn dense_trajectory(
    step: &Step,
    solution: &Solution,
    refinement: usize,
) -> Result<Trajectory, StepError> {
    if refinement == 0 {
        return Err(StepError::Option {
            option: "refinement",
            reason: "must be at least 1".to_string(),
        });
    }
    let (nodes, min_gap) = export_nodes(&Evaluated::new(step), solution)?;
    let plan = Plan::of(&nodes, refinement, min_gap);
    let mut series = Series::with_capacity(nodes.len() * refinement);
    // The runs are independent of one another (`runs`); an error is that of the first
    // failing interval in profile order.
    let parts: Vec<Result<Series, StepError>> = runs(nodes, &plan)
        .into_par_iter()
        .map(|run| run.export(step, &plan))
        .collect();
    for part in parts {
        let part = part?;
        series.extend(part.profile, part.samples);
    }
    let Series {
        profile,
        mut samples,
    } = series;
    unwrap_angles(&mut samples);
    set_times(&profile, &mut samples)?;
    Ok(Trajectory { samples })
}

/// The solver's samples of `solution` to export, as nodes with their efforts: thinned
/// (`thinned`) and with negligible end pieces trimmed (`trim_negligible_ends`); and the
/// shortest interval worth refining.
fn export_nodes(at: &Evaluated, solution: &Solution) -> Result<(Vec<Node>, f64), StepError> {
    let all = solver_profile(solution)?;
    let (points, min_gap) = thinned(&all);
    let mut nodes: Vec<Node> = points
        .iter()
        .map(|&(k, &(point, control, kink))| Node {
            point,
            control,
            kink,
            sample: solution.trajectory.samples[k].clone(),
        })
        .collect();
    trim_negligible_ends(at, &mut nodes)?;
    Ok((nodes, min_gap))
}

/// The exported series being built: the profile points and their samples, one for one.
struct Series {
    profile: Vec<ProfilePoint>,
    samples: Vec<Sample>,
}

impl Series {
    fn with_capacity(n: usize) -> Series {
        Series {
            profile: Vec::with_capacity(n),
            samples: Vec::with_capacity(n),
        }
    }

    /// The solver's own sample of `node`, with the efforts `solve_step` recovered there;
    /// twice at a kink, so that the series is smooth between repeated rows.
    fn push_node(&mut self, node: &Node) {
        for _ in 0..if node.kink { 2 } else { 1 } {
            self.profile.push(node.point);
            self.samples.push(node.sample.clone());
        }
    }

    /// The last row replaced by `node`'s.
    fn replace_last(&mut self, node: &Node) {
        if let (Some(last), Some(sample)) = (self.profile.last_mut(), self.samples.last_mut()) {
            *last = node.point;
            *sample = node.sample.clone();
        }
    }

    fn extend(&mut self, profile: Vec<ProfilePoint>, samples: Vec<Sample>) {
        self.profile.extend(profile);
        self.samples.extend(samples);
    }
}

/// One interval of the export between two consecutive nodes `p` and `q`, with whether `p`
/// starts its piece and `q` ends its piece (an end of the step or a split of the profile:
/// where a branch may start, `branch_start`).
struct Interval<'n> {
    p: &'n mut Node,
    q: &'n mut Node,
    p_starts_piece: bool,
    q_ends_piece: bool,
}

/// What every interval of the export needs of the whole profile: the refinement, the
/// shortest interval worth refining, and per node whether its piece is short
/// (`in_short_pieces`), whether it starts a piece and whether it ends one.
struct Plan {
    refinement: usize,
    min_gap: f64,
    lone: Vec<bool>,
    starts_piece: Vec<bool>,
    ends_piece: Vec<bool>,
}

impl Plan {
    /// The plan of exporting `nodes` with `refinement` and the shortest interval worth
    /// refining `min_gap`.
    fn of(nodes: &[Node], refinement: usize, min_gap: f64) -> Plan {
        let n = nodes.len();
        Plan {
            refinement,
            min_gap,
            lone: in_short_pieces(nodes),
            starts_piece: (0..n).map(|k| k == 0 || split_at(nodes, k - 1)).collect(),
            ends_piece: (0..n).map(|k| k + 1 == n || split_at(nodes, k)).collect(),
        }
    }

    /// Whether the intervals on either side of node `k` leave it as it is: it neither
    /// starts nor ends a piece, so no branch starts there (`branch_start`).
    fn fixed(&self, k: usize) -> bool {
        !self.starts_piece[k] && !self.ends_piece[k]
    }
}

/// About how many intervals of the export one run holds (`runs`): enough that a run's
/// bookkeeping is small against its intervals, few enough that the runs keep both cores
/// busy beside the cross-check.
const RUN_INTERVALS: usize = 4;

/// A run of consecutive nodes, the first at index `first` of all, exported on its own: the
/// interval from each node to the next, the last one to `next` (the first node of the next
/// run, a copy: no interval moves it, `Plan::fixed`).
struct Run {
    first: usize,
    nodes: Vec<Node>,
    next: Option<Node>,
}

/// `nodes` cut into runs of about [`RUN_INTERVALS`] intervals at nodes that neither interval
/// around them moves (`Plan::fixed`): each interval depends on its two nodes only, and a
/// node moves only as the start of a branch, so the runs are exported independently and
/// give, in order, the series of one pass over all intervals.
fn runs(mut nodes: Vec<Node>, plan: &Plan) -> Vec<Run> {
    let mut firsts = vec![0];
    let mut k = RUN_INTERVALS;
    while k + 1 < nodes.len() {
        if plan.fixed(k) {
            firsts.push(k);
            k += RUN_INTERVALS;
        } else {
            k += 1;
        }
    }
    let mut out = Vec::with_capacity(firsts.len());
    let mut next = None;
    for &first in firsts.iter().rev() {
        let run = nodes.split_off(first);
        let head = run.first().cloned();
        out.push(Run {
            first,
            nodes: run,
            next,
        });
        next = head;
    }
    out.reverse();
    out
}

impl Run {
    /// The run's rows: each node's, then the refined interval to the next
    /// (`refine_interval`), as `dense_trajectory` describes.
    fn export(self, step: &Step, plan: &Plan) -> Result<Series, StepError> {
        let Run {
            first,
            mut nodes,
            mut next,
        } = self;
        let mut at = Evaluated::new(step);
        let mut series = Series::with_capacity(nodes.len() * plan.refinement);
        for i in 0..nodes.len() {
            series.push_node(&nodes[i]);
            let (left, right) = nodes.split_at_mut(i + 1);
            let Some(q) = right.first_mut().or(next.as_mut()) else {
                break;
            };
            let (j, p) = (first + i, &mut left[i]);
            // A crowded interval is not refined, unless its piece has too few rows to
            // differentiate without it.
            let crowded = q.point.s - p.point.s < plan.min_gap && !plan.lone[j];
            let refined = q.point.s > p.point.s && q.point.side == p.point.side;
            if refined && plan.refinement > 1 && !crowded {
                at.forget();
                let mut interval = Interval {
                    p,
                    q,
                    p_starts_piece: plan.starts_piece[j],
                    q_ends_piece: plan.ends_piece[j + 1],
                };
                refine_interval(&at, &mut interval, plan.refinement, &mut series)?;
            }
        }
        Ok(series)
    }
}

/// The rows strictly inside `interval` appended to `series`: `refinement - 1` points of
/// the interpolant, or, where it leaves the admissible slice (`follows_interpolant`), the
/// interval re-integrated under the control (`reintegrated`), with the branch's start node
/// moved onto the control (`branch_start`) in the interval and `series`.
fn refine_interval(
    at: &Evaluated,
    interval: &mut Interval,
    refinement: usize,
    series: &mut Series,
) -> Result<(), StepError> {
    let (p, q, control) = (interval.p.point, interval.q.point, interval.p.control);
    let inserted = interpolated(&p, &q, refinement);
    let recovered = at.trajectory(&inserted)?.samples;
    let redone = if follows_interpolant(&inserted, &recovered) {
        None
    } else {
        reintegrated(at, interval, control, refinement)?
    };
    let Some((fine, start)) = redone else {
        series.extend(inserted, recovered);
        return Ok(());
    };
    if let Some(start) = start {
        if control == Control::MinAcceleration {
            *interval.q = start;
        } else {
            series.replace_last(&start);
            *interval.p = start;
        }
    }
    let samples = at.trajectory(&fine)?.samples;
    series.extend(fine, samples);
    Ok(())
}

/// `refinement - 1` points of the interpolant ([`HermiteInterval`]) of `p` and `q`, equally
/// spaced in `s` strictly between them.
fn interpolated(p: &ProfilePoint, q: &ProfilePoint, refinement: usize) -> Vec<ProfilePoint> {
    let interval = HermiteInterval::new(Knot::new(p.s, p.b, p.a), Knot::new(q.s, q.b, q.a));
    (1..refinement)
        .map(|j| {
            let s = p.s + (q.s - p.s) * j as f64 / refinement as f64;
            let at = interval.at(s);
            ProfilePoint {
                s,
                side: p.side,
                b: at.b,
                a: at.a,
            }
        })
        .collect()
}

/// Whether the accelerations recovered at the `inserted` points are the interpolant's
/// within [`INTERPOLANT_TOLERANCE`] (the nearest admissible one, where it is not).
fn follows_interpolant(inserted: &[ProfilePoint], recovered: &[Sample]) -> bool {
    inserted
        .iter()
        .zip(recovered)
        .all(|(p, r)| (r.sddot - p.a).abs() <= INTERPOLANT_TOLERANCE * (1.0 + p.a.abs()))
}

/// `interval` re-integrated under `control` (`reintegrate`), from the branch's start moved
/// onto the control where the solver gave it another acceleration (`branch_start`,
/// returned too); `None` for an arc of the NFB, or if the region empties on the way.
#[allow(clippy::type_complexity)]
fn reintegrated(
    at: &Evaluated,
    interval: &Interval,
    control: Control,
    refinement: usize,
) -> Result<Option<(Vec<ProfilePoint>, Option<Node>)>, StepError> {
    if control == Control::FollowBoundary {
        return Ok(None);
    }
    let start = branch_start(at, interval, control)?;
    let (p, q) = (interval.p.point, interval.q.point);
    let (p, q) = match (&start, control) {
        (Some(n), Control::MinAcceleration) => (p, n.point),
        (Some(n), _) => (n.point, q),
        (None, _) => (p, q),
    };
    Ok(reintegrate(at, &p, &q, control, ROUGH_REFINEMENT * refinement)?.map(|fine| (fine, start)))
}

/// The time of every sample: `integral ds / sdot` along the interpolant of consecutive
/// profile points from the first ([`DenseProfile::knot_times`]).
fn set_times(profile: &[ProfilePoint], samples: &mut [Sample]) -> Result<(), StepError> {
    for (sample, t) in samples.iter_mut().zip(interpolant_times(profile)?) {
        sample.t = t;
    }
    Ok(())
}

/// The time of every profile point: `integral ds / sdot` along the interpolant of
/// consecutive points from the first ([`DenseProfile::knot_times`]); none for no points.
pub(crate) fn interpolant_times(profile: &[ProfilePoint]) -> Result<Vec<f64>, StepError> {
    if profile.is_empty() {
        return Ok(Vec::new());
    }
    let knots = profile.iter().map(|p| Knot::new(p.s, p.b, p.a)).collect();
    let dense = DenseProfile::new(knots).map_err(|e| StepError::Export {
        reason: e.to_string(),
    })?;
    Ok(dense.knot_times().to_vec())
}

/// The joint angles `q1 .. q7` of consecutive samples made continuous: the walking pattern
/// gives each angle in `(-pi, pi]`, so a link turning past `+-pi` (a swing shin folded
/// above the knee under a high apex) jumps by `2 pi` between two samples, which a
/// numerical derivative of the series reads as an enormous velocity. Adding the multiple of
/// `2 pi` that keeps each angle within `pi` of the sample before leaves every position and
/// effort unchanged.
fn unwrap_angles(samples: &mut [Sample]) {
    use std::f64::consts::{PI, TAU};
    for k in 1..samples.len() {
        let previous = samples[k - 1].q;
        let q = &mut samples[k].q;
        for j in 0..7 {
            q[j] += TAU * ((previous[j] - q[j]) / TAU).round();
            debug_assert!((q[j] - previous[j]).abs() <= PI + 1e-9);
        }
    }
}

/// The robot and gait of `step`, for `inputs.json`.
pub fn inputs_of(step: &Step) -> SolvedInputs {
    SolvedInputs {
        robot: step.robot().clone(),
        gait: match step.gait().table_i() {
            Some(g) => super::SolvedGait::Pattern(*g),
            None => super::SolvedGait::Knots(super::KnotTerms {
                knot_path: step.terms(),
            }),
        },
    }
}
