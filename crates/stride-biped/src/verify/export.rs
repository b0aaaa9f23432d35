//! The exported time series: the solver's profile resampled densely enough for the
//! numerical derivatives of the certificate, with the efforts recovered at every sample and
//! times integrated along the solver's own interpolant.

use stride_gait::Phase;
use stride_phase::{Control, ProfileSample, GAUSS_LEGENDRE_8};
use stride_polygon::{Region, Side};

use super::SolvedInputs;
use crate::error::StepError;
use crate::solve::Solution;
use crate::step::Step;
use crate::trajectory::{trajectory, ProfilePoint, Sample, Trajectory};

/// Profile points inserted per solver interval in the exported time series by default
/// ([`dense_trajectory`] with `refinement = EXPORT_REFINEMENT`).
pub const EXPORT_REFINEMENT: usize = 4;

/// How far (relative to `1 + |a|`) the admissible acceleration nearest to the interpolant's
/// may lie from it at an inserted sample before the interval counts as holding a kink the
/// solver stepped over ([`dense_trajectory`]): the interpolant is fourth-order accurate, so
/// on a smooth interval it is off by round-off and the solver's tolerances only.
pub const INTERPOLANT_TOLERANCE: f64 = 1.0e-6;

/// The cubic Hermite interpolant of `b(s)` through two profile points (slopes `2 a`), and
/// its `a = b'/2`, at `s` — the solver's own representation of a branch between nodes.
fn hermite(p: &ProfilePoint, q: &ProfilePoint, s: f64) -> (f64, f64) {
    let h = q.s - p.s;
    let u = (s - p.s) / h;
    let (u2, u3) = (u * u, u * u * u);
    let (m0, m1) = (2.0 * p.a, 2.0 * q.a);
    let b = (2.0 * u3 - 3.0 * u2 + 1.0) * p.b
        + (u3 - 2.0 * u2 + u) * h * m0
        + (-2.0 * u3 + 3.0 * u2) * q.b
        + (u3 - u2) * h * m1;
    let db = (6.0 * u2 - 6.0 * u) / h * p.b
        + (3.0 * u2 - 4.0 * u + 1.0) * m0
        + (-6.0 * u2 + 6.0 * u) / h * q.b
        + (3.0 * u2 - 2.0 * u) * m1;
    (b, 0.5 * db)
}

/// The time `integral ds / sqrt(b(s))` from profile point `p` to `q` along the cubic
/// Hermite `b(s)` of the two, by 8-point Gauss-Legendre quadrature; where one end is at rest
/// (`b` below `1e-12` of the other end's) the integrand is singular there and the
/// substitution `s = s_rest + (s_other - s_rest) u^2` makes it smooth first.
fn hermite_time(p: &ProfilePoint, q: &ProfilePoint) -> f64 {
    let h = q.s - p.s;
    let b_at = |s: f64| hermite(p, q, s).0.max(0.0);
    let (lo, hi) = (p.b.min(q.b), p.b.max(q.b));
    if lo <= 1.0e-12 * hi {
        let (rest, other) = if p.b <= q.b { (p.s, q.s) } else { (q.s, p.s) };
        let d = other - rest;
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(u, w)| w * 2.0 * u / b_at(rest + d * u * u).sqrt())
            .sum::<f64>()
            * d.abs()
    } else {
        GAUSS_LEGENDRE_8
            .iter()
            .map(|&(u, w)| w / b_at(p.s + h * u).sqrt())
            .sum::<f64>()
            * h
    }
}

/// Sub-intervals per export interval where the solver's interpolant is re-integrated
/// ([`dense_trajectory`]): enough that a kink of `a(s, b)` close to the start of a phase
/// still has a full derivative stencil of samples between the two.
pub const ROUGH_REFINEMENT: usize = 4;

/// The acceleration `control` applies at `b` in `region`: `a_max` or `a_min` of the slice at
/// `b` clamped into the region's band of speeds; `None` for an empty region.
fn control_acceleration(region: &Region, b: f64, control: Control) -> Option<f64> {
    let (lo, hi) = (region.b_min()?, region.b_max()?);
    region.slice(b.clamp(lo, hi)).map(|sl| match control {
        Control::MinAcceleration => sl.a_min,
        _ => sl.a_max,
    })
}

/// The profile from `p` to `q` (same side, `q.s > p.s`) re-integrated under `control` in the
/// direction the solver integrates it (maximum acceleration forward from `p`, minimum
/// acceleration backward from `q`: the stable direction next to the NFB, where the other
/// one leaves the band at once): classical RK4 on `db/ds = 2 a(s, b)` with `intervals`
/// equal steps, and the mismatch with the far end's `b` (the solver's own step error)
/// spread linearly over the interval (`b` corrected in proportion to the distance from the
/// start, `a` by half its slope), so that the points join `p` and `q` exactly. Returns the
/// points strictly inside, in increasing `s`; `None` if the region empties on the way.
fn reintegrate(
    step: &Step,
    p: &ProfilePoint,
    q: &ProfilePoint,
    control: Control,
    intervals: usize,
) -> Result<Option<Vec<ProfilePoint>>, StepError> {
    let (from, to) = match control {
        Control::MinAcceleration => (q, p),
        _ => (p, q),
    };
    let Some(mut nodes) = rk4_nodes(step, from, to.s, control, intervals)? else {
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

/// A node of a re-integration: `s`, `b = sdot^2` and the control's acceleration there.
#[derive(Debug, Clone, Copy)]
struct RkNode {
    s: f64,
    b: f64,
    a: f64,
}

/// Classical RK4 on `db/ds = 2 a(s, b)` under `control` from `from` to `s_end` (either
/// direction) in `intervals` equal steps, each taken by [`adaptive_rk4`]: the nodes after each
/// step, the last at `s_end`; `None` if the region empties on the way.
fn rk4_nodes(
    step: &Step,
    from: &ProfilePoint,
    s_end: f64,
    control: Control,
    intervals: usize,
) -> Result<Option<Vec<RkNode>>, StepError> {
    let h = (s_end - from.s) / intervals as f64;
    let mut nodes = Vec::with_capacity(intervals);
    let mut node = RkNode {
        s: from.s,
        b: from.b,
        a: from.a,
    };
    for k in 1..=intervals {
        let s1 = if k == intervals {
            s_end
        } else {
            from.s + h * k as f64
        };
        let Some(next) = adaptive_rk4(step, from.side, node, s1, control, 0)? else {
            return Ok(None);
        };
        node = next;
        nodes.push(node);
    }
    Ok(Some(nodes))
}

/// Halvings of an export step `adaptive_rk4` may take (at most `2^12` sub-steps).
pub const MAX_HALVINGS: u32 = 12;

/// The RK4 step from `start` to `s1` under `control`, halved recursively while it ends
/// outside the band of admissible speeds at `s1` (up to [`MAX_HALVINGS`] times): next to a
/// corner of the NFB the extremal acceleration changes by tens of percent within a few
/// `1e-5` of `s` (a stiff stretch), and a step of the export's spacing overshoots the NFB,
/// where no effort is admissible. `None` if the region empties on the way.
fn adaptive_rk4(
    step: &Step,
    side: Side,
    start: RkNode,
    s1: f64,
    control: Control,
    depth: u32,
) -> Result<Option<RkNode>, StepError> {
    let Some(full) = rk4_step(step, side, start, s1, control)? else {
        return Ok(None);
    };
    let region = step.region(s1, side)?;
    let (Some(lo), Some(hi)) = (region.b_min(), region.b_max()) else {
        return Ok(None);
    };
    if depth >= MAX_HALVINGS || (lo..=hi).contains(&full.b) {
        return Ok(Some(full));
    }
    let mid_s = 0.5 * (start.s + s1);
    let Some(half) = adaptive_rk4(step, side, start, mid_s, control, depth + 1)? else {
        return Ok(None);
    };
    adaptive_rk4(step, side, half, s1, control, depth + 1)
}

/// One classical RK4 step on `db/ds = 2 a(s, b)` under `control` from `start` (with its
/// acceleration as the first stage) to `s1`; `None` if the region empties on the way.
fn rk4_step(
    step: &Step,
    side: Side,
    start: RkNode,
    s1: f64,
    control: Control,
) -> Result<Option<RkNode>, StepError> {
    let (s, b, db) = (start.s, start.b, 2.0 * start.a);
    let hk = s1 - s;
    let mid = step.region(s + 0.5 * hk, side)?;
    let end = step.region(s1, side)?;
    let Some(k2) = control_acceleration(&mid, b + 0.5 * hk * db, control) else {
        return Ok(None);
    };
    let Some(k3) = control_acceleration(&mid, b + hk * k2, control) else {
        return Ok(None);
    };
    let Some(k4) = control_acceleration(&end, b + 2.0 * hk * k3, control) else {
        return Ok(None);
    };
    // k2, k3, k4 above are accelerations a; the slopes are 2 a.
    let b1 = b + hk / 6.0 * (db + 4.0 * k2 + 4.0 * k3 + 2.0 * k4);
    let Some(a1) = control_acceleration(&end, b1, control) else {
        return Ok(None);
    };
    Ok(Some(RkNode {
        s: s1,
        b: b1,
        a: a1,
    }))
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
fn trim_negligible_ends(step: &Step, nodes: &mut Vec<Node>) -> Result<(), StepError> {
    let n = nodes.len();
    if n < 4 {
        return Ok(());
    }
    if let Some(j) = (0..n - 2).find(|&k| split_at(nodes, k)) {
        if negligible(nodes, 0, j) {
            let start = nodes[0].point.s;
            nodes.drain(..=j);
            move_node(step, &mut nodes[0], start)?;
        }
    }
    let n = nodes.len();
    if let Some(j) = (1..n - 1).rev().find(|&k| split_at(nodes, k)) {
        if negligible(nodes, j + 1, n - 1) {
            let end = nodes[n - 1].point.s;
            nodes.truncate(j + 1);
            move_node(step, &mut nodes[j], end)?;
        }
    }
    Ok(())
}

/// `node` moved to `s` (a negligible distance) with its `b`, its control's acceleration there
/// and its efforts recovered.
fn move_node(step: &Step, node: &mut Node, s: f64) -> Result<(), StepError> {
    let region = step.region(s, node.point.side)?;
    let a = control_acceleration(&region, node.point.b, node.control).unwrap_or(node.point.a);
    node.point = ProfilePoint { s, a, ..node.point };
    node.kink = false;
    let t = node.sample.t;
    node.sample = trajectory(step, &[node.point])?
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
    step: &Step,
    nodes: &[Node],
    j: usize,
    control: Control,
) -> Result<Option<Node>, StepError> {
    let (k, piece_end) = match control {
        Control::MinAcceleration => (j + 1, j + 2 == nodes.len() || split_at(nodes, j + 1)),
        _ => (j, j == 0 || split_at(nodes, j - 1)),
    };
    let node = &nodes[k];
    if !piece_end || node.kink {
        return Ok(None);
    }
    let region = step.region(node.point.s, node.point.side)?;
    let Some(a) = control_acceleration(&region, node.point.b, control) else {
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
    move_node(step, &mut start, node.point.s)?;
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
/// representation of its branches), and torques and forces recovered there as at the
/// solver's samples. Where that interpolant leaves the admissible slice by more than
/// [`INTERPOLANT_TOLERANCE`] (an interval that holds a kink of `a(s, b)` the solver stepped
/// over, where a cubic cannot follow the extremal acceleration), the interval is instead
/// re-integrated under the solver's control with `ROUGH_REFINEMENT * refinement` RK4 steps
/// (the mismatch with the far node spread linearly over the interval). The times of all
/// samples are the integral of `ds / sdot` along the interpolant of consecutive samples
/// (8-point Gauss-Legendre), so that `t`, `s(t)` and the accelerations the efforts were
/// recovered for are one motion to the quadrature's accuracy. An infeasible solution gives
/// an empty trajectory.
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
    trim_negligible_ends(step, &mut nodes)?;
    let lone = in_short_pieces(&nodes);
    let mut profile: Vec<ProfilePoint> = Vec::with_capacity(nodes.len() * refinement);
    let mut samples: Vec<Sample> = Vec::with_capacity(nodes.len() * refinement);
    for j in 0..nodes.len() {
        let node = &nodes[j];
        let (point, control) = (node.point, node.control);
        let (p, control) = (&point, &control);
        // The solver's own sample, with the efforts `solve_step` recovered there; twice at a
        // kink, so that the series is smooth between repeated rows.
        for _ in 0..if node.kink { 2 } else { 1 } {
            profile.push(*p);
            samples.push(node.sample.clone());
        }
        let Some(q) = nodes.get(j + 1).map(|n| n.point) else {
            break;
        };
        let q = &q;
        // A crowded interval is not refined, unless its piece has too few rows to
        // differentiate without it.
        let crowded = q.s - p.s < min_gap && !lone[j];
        if !(q.s > p.s && q.side == p.side) || refinement == 1 || crowded {
            continue;
        }
        let inserted: Vec<ProfilePoint> = (1..refinement)
            .map(|j| {
                let s = p.s + (q.s - p.s) * j as f64 / refinement as f64;
                let (b, a) = hermite(p, q, s);
                ProfilePoint {
                    s,
                    side: p.side,
                    b,
                    a,
                }
            })
            .collect();
        let recovered = trajectory(step, &inserted)?.samples;
        let admissible = inserted
            .iter()
            .zip(&recovered)
            .all(|(p, r)| (r.sddot - p.a).abs() <= INTERPOLANT_TOLERANCE * (1.0 + p.a.abs()));
        let redone = match control {
            Control::MaxAcceleration | Control::MinAcceleration if !admissible => {
                let start = branch_start(step, &nodes, j, *control)?;
                let (p, q) = match (&start, *control) {
                    (Some(n), Control::MinAcceleration) => (*p, n.point),
                    (Some(n), _) => (n.point, *q),
                    (None, _) => (*p, *q),
                };
                reintegrate(step, &p, &q, *control, ROUGH_REFINEMENT * refinement)?
                    .map(|fine| (fine, start))
            }
            _ => None,
        };
        match redone {
            Some((fine, start)) => {
                if let Some(start) = start {
                    if *control == Control::MinAcceleration {
                        nodes[j + 1] = start;
                    } else {
                        if let (Some(last), Some(sample)) = (profile.last_mut(), samples.last_mut())
                        {
                            *last = start.point;
                            *sample = start.sample.clone();
                        }
                        nodes[j] = start;
                    }
                }
                samples.extend(trajectory(step, &fine)?.samples);
                profile.extend(fine);
            }
            None => {
                samples.extend(recovered);
                profile.extend(inserted);
            }
        }
    }
    unwrap_angles(&mut samples);
    let mut t = 0.0;
    for k in 0..samples.len() {
        if k > 0 && profile[k].s > profile[k - 1].s {
            t += hermite_time(&profile[k - 1], &profile[k]);
        }
        if !t.is_finite() {
            return Err(StepError::Export {
                reason: format!(
                    "the speed vanishes on an interval ending at s = {}",
                    profile[k].s
                ),
            });
        }
        samples[k].t = t;
    }
    Ok(Trajectory { samples })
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
        gait: *step.gait(),
    }
}
