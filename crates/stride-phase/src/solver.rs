//! The numerical-integration (NI) solver: Section 4.1 Steps 1-6 of the paper on any
//! [`RegionField`] (docs/algorithm.md).
//!
//! 1. The region at every node and midpoint of the integration grid (in parallel): the NFB
//!    `b_max(s)` and the lower boundary `b_min(s)`; an empty region or disjoint one-sided
//!    bands at a breakpoint end the solve as [`Infeasible`].
//! 2. Critical points and the other seeds of the switching curve (`critical.rs`).
//! 3. (Steps 3-5) From the lowest seed not inside a trapped or locked area (not on or above a branch
//!    integrated before), integrate backward with `a_min` and forward with `a_max` until
//!    `s = 0` / `s = 1`, the NFB, or an earlier branch; repeat. A branch that falls to the
//!    lower boundary makes the step infeasible (every state before a backward branch's hit,
//!    or after a forward branch's, is trapped or locked). The lower envelope of the branches
//!    and the followable arcs of the NFB is the switching curve.
//! 6. `sdot_i_max`, `sdot_f_max` where it meets `s = 0` and `s = 1` (the NFB there if no
//!    branch does); the prescribed ends per [`Boundary`] (periodic: `v = min(sdot_i_max,
//!    sdot_f_max)`); integrate forward from the start and backward from the end until they
//!    meet the switching curve; the lower envelope of all is the profile.
//!
//! A profile that reaches the bounds of the regions (or comes from a branch that starts on
//! them) is not an answer of the problem: the outcome is then [`Outcome::Unbounded`]
//! (`unbounded.rs`).

use serde::{Deserialize, Serialize};
use stride_polygon::{Region, RegionBounds, Source};

use crate::boundary::Boundary;
use crate::branch::{Branch, BranchNode, BranchRole, Control, Termination};
use crate::critical::{analyse, refine, CriticalPoint, Seed};
use crate::envelope::{lower_envelope, lowest_at, Piece};
use crate::error::SolveError;
use crate::field::RegionField;
use crate::grid::Probe;
use crate::infeasible::{Infeasible, InfeasibleReason};
use crate::integrate::Integrator;
use crate::nfb::{tops, NfbSample, Top};
use crate::profile::{build, ProfileSample, SwitchPoint};
use crate::root::illinois;
use crate::search::GoldenSection;
use crate::unbounded::{beyond_bounds, end_speed, first_on_bounds, Unbounded};

/// Relative tolerance of the periodic end speed `w = b(0) = b(1)`: of the search for it and
/// of the test that the trajectory from `w` at one end reaches `w` at the other.
const PERIODIC_TOL: f64 = 1.0e-12;

/// Most evaluations of a bracketed secant search for the periodic end speed.
const PERIODIC_ITERATIONS: usize = 100;

/// Fraction of [`PERIODIC_TOL`] to which the periodic speed is located where the two
/// conditions on it only touch ([`touching`]): it must meet the other within the whole.
const TOUCH_TOL: f64 = 1.0e-3;

/// Options of the NI solver; [`NiOptions::default`] gives the defaults stated on each field,
/// and the `with_*` methods change one of them (the struct is `#[non_exhaustive]`: build it
/// from the default).
///
/// `derivative_step`, `s_tolerance` and `b_tolerance` are the solver's tolerances; `solve`
/// rejects values outside the ranges given on each field ([`SolveError::InvalidOption`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct NiOptions {
    /// RK4 step in `s` (each segment between breakpoints gets `ceil(length / step)` equal
    /// steps); the NFB is sampled at the nodes and midpoints, i.e. every `step / 2`.
    /// Default `2e-3`, in `(0, 0.5]`.
    pub step: f64,
    /// Conditions on the speeds at the ends. Default [`Boundary::Periodic`].
    pub boundary: Boundary,
    /// Finite-difference step in `s` for `b_max'` at located points. Default `1e-5`, in
    /// `(0, step / 10]`.
    pub derivative_step: f64,
    /// Tolerance in `s` of located events and critical points. Default `1e-11`, in
    /// `(0, 1e-4)`.
    pub s_tolerance: f64,
    /// Relative tolerance in `b` of the band checks (`b > b_max (1 + tol) + tol` is out).
    /// Default `1e-10`, in `(0, 1e-3)`.
    pub b_tolerance: f64,
    /// The box every region is clipped to; a profile that reaches it is
    /// [`Outcome::Unbounded`]. Default [`RegionBounds::DEFAULT`].
    pub bounds: RegionBounds,
}

impl NiOptions {
    /// These options with the RK4 step `step`.
    pub fn with_step(mut self, step: f64) -> NiOptions {
        self.step = step;
        self
    }

    /// These options with the end conditions `boundary`.
    pub fn with_boundary(mut self, boundary: Boundary) -> NiOptions {
        self.boundary = boundary;
        self
    }

    /// These options with the finite-difference step `derivative_step`.
    pub fn with_derivative_step(mut self, derivative_step: f64) -> NiOptions {
        self.derivative_step = derivative_step;
        self
    }

    /// These options with the tolerance in `s` `s_tolerance`.
    pub fn with_s_tolerance(mut self, s_tolerance: f64) -> NiOptions {
        self.s_tolerance = s_tolerance;
        self
    }

    /// These options with the relative tolerance in `b` `b_tolerance`.
    pub fn with_b_tolerance(mut self, b_tolerance: f64) -> NiOptions {
        self.b_tolerance = b_tolerance;
        self
    }

    /// These options with the region box `bounds`.
    pub fn with_bounds(mut self, bounds: RegionBounds) -> NiOptions {
        self.bounds = bounds;
        self
    }
}

impl Default for NiOptions {
    fn default() -> Self {
        NiOptions {
            step: 2.0e-3,
            boundary: Boundary::Periodic,
            derivative_step: 1.0e-5,
            s_tolerance: 1.0e-11,
            b_tolerance: 1.0e-10,
            bounds: RegionBounds::default(),
        }
    }
}

/// A result that is either feasible, or says why not, or that no constraint limits it.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome<T> {
    /// A step exists.
    Feasible(T),
    /// No step exists.
    Infeasible(Infeasible),
    /// No constraint limits the step: its solution reaches the bounds of the regions.
    Unbounded(Unbounded),
}

impl<T> Outcome<T> {
    /// The feasible value, if any.
    pub fn feasible(&self) -> Option<&T> {
        match self {
            Outcome::Feasible(t) => Some(t),
            _ => None,
        }
    }

    /// The reason for infeasibility, if any.
    pub fn infeasible(&self) -> Option<&Infeasible> {
        match self {
            Outcome::Infeasible(i) => Some(i),
            _ => None,
        }
    }

    /// Where and in which direction the step is unbounded, if it is.
    pub fn unbounded(&self) -> Option<&Unbounded> {
        match self {
            Outcome::Unbounded(u) => Some(u),
            _ => None,
        }
    }
}

/// The minimum-time step found by the NI solver.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimumTimeProfile {
    /// `sdot(0)` of the profile.
    pub sdot_start: f64,
    /// `sdot(1)` of the profile.
    pub sdot_end: f64,
    /// The largest admissible `sdot(0)`: where the switching curve meets `s = 0` (infinite
    /// when that is on the bounds of the regions, or on a branch that starts there: no
    /// constraint limits it).
    pub sdot_i_max: f64,
    /// The largest admissible `sdot(1)`: where the switching curve meets `s = 1` (infinite
    /// as `sdot_i_max`).
    pub sdot_f_max: f64,
    /// `T = integral_0^1 ds / sdot`.
    pub step_time: f64,
    /// Where the profile switches between `a_max`, `a_min` and following the boundary.
    pub switch_points: Vec<SwitchPoint>,
    /// The profile at the nodes of its branches (every `step` or closer), at its events and
    /// switches.
    pub samples: Vec<ProfileSample>,
}

/// Everything the NI solver found: the phase plane and the outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PhasePlane {
    /// The NFB samples of Step 1 (breakpoints twice: before and after), where the region is
    /// non-empty and the slope of `b_max` can be estimated (everywhere but at a sample
    /// whose region is non-empty within less than the difference step only).
    pub nfb: Vec<NfbSample>,
    /// The critical points of Step 2, in increasing `s`.
    pub critical_points: Vec<CriticalPoint>,
    /// The branches: those of the switching curve in the order integrated, then the start
    /// and end branches (Step 6), then the followable arcs of the NFB.
    pub branches: Vec<Branch>,
    /// The step, or why none exists.
    pub outcome: Outcome<MinimumTimeProfile>,
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), SolveError> {
    if ok {
        Ok(())
    } else {
        Err(SolveError::InvalidOption {
            name,
            value,
            expected,
        })
    }
}

/// [`SolveError::InvalidOption`] for the first option outside its documented range.
fn validate(opts: &NiOptions) -> Result<(), SolveError> {
    check(
        "step",
        opts.step,
        opts.step > 0.0 && opts.step <= 0.5,
        "(0, 0.5]",
    )?;
    let d = opts.derivative_step;
    check(
        "derivative_step",
        d,
        d > 0.0 && d <= 0.1 * opts.step,
        "(0, step / 10]",
    )?;
    let st = opts.s_tolerance;
    check("s_tolerance", st, st > 0.0 && st < 1.0e-4, "(0, 1e-4)")?;
    let bt = opts.b_tolerance;
    check("b_tolerance", bt, bt > 0.0 && bt < 1.0e-3, "(0, 1e-3)")?;
    Ok(())
}

/// Solves the minimum-time motion on `field` by the phase-plane method (Steps 1-6, see
/// the crate documentation and docs/algorithm.md): the phase plane (NFB samples, critical
/// points, branches) and the [`Outcome`]: a [`MinimumTimeProfile`], why none exists
/// ([`Infeasible`]) or that no constraint limits it ([`Unbounded`]). An error is bad
/// options, bad breakpoints, a failure of the field ([`SolveError::Field`]) or of the
/// solver.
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
/// let plane = solve(&field, &NiOptions::default().with_boundary(Boundary::RestToRest))?;
/// let profile = plane.outcome.feasible().expect("a motion exists");
/// assert!((profile.step_time - 2.0).abs() < 1e-9);
/// # Ok::<(), SolveError>(())
/// ```
pub fn solve<F: RegionField + ?Sized>(
    field: &F,
    opts: &NiOptions,
) -> Result<PhasePlane, SolveError> {
    validate(opts)?;
    let probe = Probe::build(field, opts.step, opts.derivative_step, opts.bounds)?;
    let plane = phase_plane(&probe, opts);
    // A region the field could not evaluate was taken as empty: the answer is its error.
    match probe.take_error() {
        Some(e) => Err(e),
        None => plane,
    }
}

/// Steps 1-6 of [`solve`] on the sampled field, with valid options.
fn phase_plane<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    opts: &NiOptions,
) -> Result<PhasePlane, SolveError> {
    let mut all_tops: Vec<Vec<Top>> = probe.segments.iter().map(tops).collect();
    refine(probe, &mut all_tops);
    let nfb = all_tops
        .iter()
        .flatten()
        .filter(|t| t.slope.is_finite())
        .map(Top::sample)
        .collect();
    let found = find(probe, opts, &all_tops)?;
    Ok(PhasePlane {
        nfb,
        critical_points: found.critical_points,
        branches: found.branches,
        outcome: found.outcome,
    })
}

/// The critical points, the branches and the outcome of Steps 2-6.
struct Found {
    critical_points: Vec<CriticalPoint>,
    branches: Vec<Branch>,
    outcome: Outcome<MinimumTimeProfile>,
}

impl Found {
    /// The band closes (`inf`) before anything else is found: infeasible, unless the region
    /// is empty only because it lies beyond the bounds ([`beyond_bounds`], tried at `inf.s`
    /// and `s_tol` past it, where the region is empty), which is [`Outcome::Unbounded`].
    fn closed<F: RegionField + ?Sized>(probe: &Probe<'_, F>, inf: Infeasible, s_tol: f64) -> Found {
        let beyond = (inf.reason == InfeasibleReason::EmptyRegion)
            .then(|| {
                [inf.s, (inf.s + s_tol).min(1.0)]
                    .into_iter()
                    .find_map(|s| beyond_bounds(probe.field, s, &probe.bounds))
            })
            .flatten();
        match beyond {
            Some(u) => Found {
                critical_points: Vec::new(),
                branches: Vec::new(),
                outcome: Outcome::Unbounded(u),
            },
            None => Found::infeasible(Vec::new(), Vec::new(), inf),
        }
    }

    /// No step exists (`inf`), with what was found up to there.
    fn infeasible(
        critical_points: Vec<CriticalPoint>,
        branches: Vec<Branch>,
        inf: Infeasible,
    ) -> Found {
        Found {
            critical_points,
            branches,
            outcome: Outcome::Infeasible(inf),
        }
    }
}

/// `first` followed by `rest`.
fn joined(mut first: Vec<Branch>, rest: Vec<Branch>) -> Vec<Branch> {
    first.extend(rest);
    first
}

/// Steps 2-6 on the tops `all_tops` of the sampled regions: a band that closes, the
/// critical points and the switching curve, the end speeds, the start and end branches, and
/// the profile.
fn find<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    opts: &NiOptions,
    all_tops: &[Vec<Top>],
) -> Result<Found, SolveError> {
    let (st, bt) = (opts.s_tolerance, opts.b_tolerance);
    if let Some(inf) = empty_region(probe, st).or_else(|| disjoint_at_breakpoint(probe, bt)) {
        return Ok(Found::closed(probe, inf, st));
    }
    let analysis = analyse(probe, all_tops, st);
    if let Some((k, lo, hi)) = analysis.empty {
        let inf = closing(probe, k, (lo, hi), st);
        return Ok(Found::closed(probe, inf, st));
    }
    let critical = analysis.critical;
    let solver = Solver {
        probe,
        integ: Integrator {
            probe,
            b_tol: bt,
            s_tol: st,
        },
        b_tol: bt,
    };
    let (switching, hit) = solver.switching_curve(analysis.seeds);
    let arcs = analysis.arcs;
    if let Some(inf) = hit {
        return Ok(Found::infeasible(critical, joined(switching, arcs), inf));
    }
    let curve = curve_ends(all_tops, &switching, &arcs, &opts.bounds);
    let ends = match solver.end_speeds(opts.boundary, &switching, curve.u0, curve.u1) {
        Ok(ends) => ends,
        Err(inf) => return Ok(Found::infeasible(critical, joined(switching, arcs), inf)),
    };
    let speeds = (ends.b0, ends.b1);
    let (all, fails) = solver.with_start_and_end(switching, arcs, ends);
    if let Some(inf) = fails {
        return Ok(Found::infeasible(critical, all, inf));
    }
    let outcome = profile_outcome(&all, speeds, &curve, opts)?;
    Ok(Found {
        critical_points: critical,
        branches: all,
        outcome,
    })
}

/// Where the switching curve meets the ends, `b = u0` at `s = 0` and `u1` at `s = 1` (the
/// NFB there if no branch does), and whether each is the box's ([`end_on_bounds`]).
struct CurveEnds {
    u0: f64,
    u1: f64,
    free0: bool,
    free1: bool,
}

/// The [`CurveEnds`] of the switching curve `switching` and the arcs of the NFB `arcs`.
fn curve_ends(
    all_tops: &[Vec<Top>],
    switching: &[Branch],
    arcs: &[Branch],
    bounds: &RegionBounds,
) -> CurveEnds {
    let nfb_end = |first: bool| {
        let t = if first {
            all_tops.first().and_then(|t| t.first())
        } else {
            all_tops.last().and_then(|t| t.last())
        };
        t.map_or(0.0, |t| t.b_max)
    };
    let curve_at = |s: f64| {
        let v = value_at(switching, s).min(value_at(arcs, s));
        if v.is_finite() {
            v
        } else {
            nfb_end(s == 0.0)
        }
    };
    let (u0, u1) = (curve_at(0.0), curve_at(1.0));
    let on_bounds = |s: f64, u: f64| end_on_bounds([switching, arcs], s, u, bounds);
    CurveEnds {
        u0,
        u1,
        free0: on_bounds(0.0, u0),
        free1: on_bounds(1.0, u1),
    }
}

/// The outcome of the branches `all`: the profile, their lower envelope, from the end
/// speeds `(b0, b1)` (used where the profile has no samples), unless it reaches the box.
fn profile_outcome(
    all: &[Branch],
    (b0, b1): (f64, f64),
    curve: &CurveEnds,
    opts: &NiOptions,
) -> Result<Outcome<MinimumTimeProfile>, SolveError> {
    let pieces = lower_envelope(all)?;
    let (samples, switch_points, step_time) = build(all, &pieces);
    if let Some(u) = profile_on_bounds(all, &pieces, &opts.bounds, opts.s_tolerance) {
        return Ok(Outcome::Unbounded(u));
    }
    let sdot = |b: f64| b.max(0.0).sqrt();
    let (b_start, b_end) = (
        samples.first().map_or(b0, |p| p.b),
        samples.last().map_or(b1, |p| p.b),
    );
    Ok(Outcome::Feasible(MinimumTimeProfile {
        sdot_start: sdot(b_start),
        sdot_end: sdot(b_end),
        sdot_i_max: end_speed(curve.u0, curve.free0),
        sdot_f_max: end_speed(curve.u1, curve.free1),
        step_time,
        switch_points,
        samples,
    }))
}

/// The point where a branch starts: the first node of a forward branch, the last of a
/// backward one (none for an arc of the NFB, whose nodes are all on the NFB).
fn seed(br: &Branch) -> Option<&BranchNode> {
    match br.control {
        Control::MaxAcceleration => br.nodes.first(),
        Control::MinAcceleration => br.nodes.last(),
        Control::FollowBoundary => None,
    }
}

/// Where the profile, the envelope `pieces` of `branches`, first reaches `bounds`: a node or
/// an end of a piece longer than `s_tol` (pieces shorter than that, such as a branch that leaves the
/// NFB at once, are no part of the motion), or the speed at the seed of its branch (a
/// branch from the top of the box is the box's answer all along; the seed's acceleration is
/// the slope the branch leaves with, tested through its nodes).
fn profile_on_bounds(
    branches: &[Branch],
    pieces: &[Piece],
    bounds: &RegionBounds,
    s_tol: f64,
) -> Option<Unbounded> {
    let points = pieces.iter().filter(|p| p.s1 - p.s0 > s_tol).flat_map(|p| {
        let br = &branches[p.branch];
        let ends = [p.s0, p.s1]
            .into_iter()
            .filter_map(|s| br.value_at(s).map(|(b, db)| (s, 0.5 * db, b)));
        let nodes = br.nodes.iter().filter(move |n| n.s >= p.s0 && n.s <= p.s1);
        let seed = seed(br).map(|n| (n.s, 0.0, n.b));
        nodes.map(|n| (n.s, n.a, n.b)).chain(ends).chain(seed)
    });
    first_on_bounds(points, bounds)
}

/// Whether the value `u` of the switching curve at the end `s` (of the lowest of `sets`
/// there, or of the NFB) is the box's: on `bounds`, or on a branch seeded at the top of the
/// box.
fn end_on_bounds(sets: [&[Branch]; 2], s: f64, u: f64, bounds: &RegionBounds) -> bool {
    let lowest = sets
        .into_iter()
        .filter_map(|brs| lowest_at(brs, s).map(|(v, k)| (v, &brs[k])))
        .min_by(|x, y| x.0.total_cmp(&y.0));
    let seed_on_bounds = lowest
        .and_then(|(_, br)| seed(br))
        .is_some_and(|n| bounds.reached(0.0, n.b).is_some());
    seed_on_bounds || bounds.reached(0.0, u).is_some()
}

/// The lowest value at `s` of the branches of positive length (infinite if none covers it).
fn value_at(branches: &[Branch], s: f64) -> f64 {
    lowest_at(branches, s).map_or(f64::INFINITY, |v| v.0)
}

/// Steps 3-6 on a probed field.
struct Solver<'p, 'a, F: ?Sized> {
    probe: &'p Probe<'a, F>,
    integ: Integrator<'p, 'a, F>,
    b_tol: f64,
}

impl<F: RegionField + ?Sized> Solver<'_, '_, F> {
    fn tol(&self, b: f64) -> f64 {
        self.b_tol * (1.0 + b.abs())
    }

    /// Steps 3-5: the branches from the seeds, lowest first, skipping seeds on or above an
    /// earlier branch (in a trapped or locked area); stops at the first branch that falls to
    /// the lower boundary, which makes the step infeasible.
    fn switching_curve(&self, mut seeds: Vec<Seed>) -> (Vec<Branch>, Option<Infeasible>) {
        seeds.sort_by(|x, y| x.b.total_cmp(&y.b).then(x.s.total_cmp(&y.s)));
        let mut switching: Vec<Branch> = Vec::new();
        for seed in &seeds {
            if seed.b >= value_at(&switching, seed.s) - self.tol(seed.b) {
                continue;
            }
            // The two branches of a seed lie on either side of it, so neither can meet the
            // other: they are integrated side by side, each against the earlier branches.
            let run = |control, seg: Option<usize>| {
                seg.map(|seg| {
                    let role = BranchRole::Switching;
                    self.integ
                        .integrate(seed.s, seed.b, seg, control, role, &switching)
                })
            };
            let (backward, forward) = rayon::join(
                || run(Control::MinAcceleration, seed.backward),
                || run(Control::MaxAcceleration, seed.forward),
            );
            for br in [backward, forward].into_iter().flatten() {
                let reason = InfeasibleReason::SwitchingCurveAtLowerBoundary { seed_s: seed.s };
                let hit = self.at_lower_boundary(&br, reason);
                switching.push(br);
                if hit.is_some() {
                    return (switching, hit);
                }
            }
        }
        (switching, None)
    }

    /// Step 6: the switching curve, the start and end branches from the speeds `ends`, and
    /// the arcs of the NFB; with the infeasibility if the start or end branch falls to the
    /// lower boundary. An end branch integrated before the start branch existed is still
    /// right if the start branch has no length (nothing to meet), or if the two lie further
    /// apart in `s` than two integration steps ([`apart`]: no step of the end branch reaches
    /// the start branch's range, so it cannot have met it).
    fn with_start_and_end(
        &self,
        switching: Vec<Branch>,
        arcs: Vec<Branch>,
        ends: Ends,
    ) -> (Vec<Branch>, Option<Infeasible>) {
        let reason = InfeasibleReason::ProfileAtLowerBoundary;
        let mut all = switching;
        let start = ends
            .start
            .unwrap_or_else(|| self.start_branch(ends.b0, &all));
        let start_fails = self.at_lower_boundary(&start, reason);
        let end = match ends.end {
            Some(end) if !start.has_length() || apart(&start, &end, self.probe) => end,
            _ => {
                all.push(start.clone());
                let end = self.end_branch(ends.b1, &all);
                all.pop();
                end
            }
        };
        all.push(start);
        let end_fails = self.at_lower_boundary(&end, reason);
        all.push(end);
        all.extend(arcs);
        (all, start_fails.or(end_fails))
    }

    /// `Some` infeasibility if `br` ended at the lower boundary.
    fn at_lower_boundary(&self, br: &Branch, reason: InfeasibleReason) -> Option<Infeasible> {
        if br.termination != Termination::LowerBoundary {
            return None;
        }
        let end = end_node(br);
        let region = region_near(self.probe, end.s, br.control);
        Some(Infeasible {
            s: end.s,
            reason,
            upper: vec![end.source],
            lower: region.bottom_sources(),
        })
    }

    /// The branch from `(0, w)` forward with `a_max` until it meets an earlier branch (a
    /// single node if it starts on or above one).
    fn start_branch(&self, w: f64, existing: &[Branch]) -> Branch {
        self.boundary_branch(
            0.0,
            w,
            0,
            Control::MaxAcceleration,
            BranchRole::Start,
            existing,
        )
    }

    /// The branch from `(1, w)` backward with `a_min`.
    fn end_branch(&self, w: f64, existing: &[Branch]) -> Branch {
        let last = self.probe.segments.len() - 1;
        self.boundary_branch(
            1.0,
            w,
            last,
            Control::MinAcceleration,
            BranchRole::End,
            existing,
        )
    }

    fn boundary_branch(
        &self,
        s: f64,
        w: f64,
        seg: usize,
        control: Control,
        role: BranchRole,
        existing: &[Branch],
    ) -> Branch {
        let lowest = lowest_at(existing, s);
        match lowest {
            Some((v, k)) if w >= v - self.tol(w) => Branch {
                role,
                control,
                nodes: vec![BranchNode {
                    s,
                    b: w,
                    a: 0.0,
                    source: Source::NonNegativeSpeed,
                }],
                termination: Termination::MetBranch(k),
            },
            _ => self.integ.integrate(s, w, seg, control, role, existing),
        }
    }

    /// Step 6: the speeds `b = sdot^2` at the two ends, given where the switching curve meets
    /// them (`u0`, `u1`). A periodic step takes `w = min(u0, u1)` (the paper's rule) when
    /// the fastest trajectory from `(0, w)` can still reach `(1, w)`; otherwise (the curve at
    /// one end comes from a branch the other end's trajectory never meets) the largest `w`
    /// for which it can (see [`periodic_speed`]).
    fn end_speeds(
        &self,
        boundary: Boundary,
        switching: &[Branch],
        u0: f64,
        u1: f64,
    ) -> Result<Ends, Infeasible> {
        let last = self.probe.segments.len() - 1;
        let first_region = &self.probe.segments[0].samples[0];
        let last_region = &self.probe.segments[last].samples[2 * self.probe.segments[last].n];
        for (rest, region, s) in [
            (boundary.starts_at_rest(), first_region, 0.0),
            (boundary.ends_at_rest(), last_region, 1.0),
        ] {
            if rest && region.b_min().is_some_and(|lo| lo > self.tol(0.0)) {
                return Err(Infeasible {
                    s,
                    reason: InfeasibleReason::BoundaryNotAdmissible,
                    upper: Vec::new(),
                    lower: region.bottom_sources(),
                });
            }
        }
        let given = |b0, b1| Ends {
            b0,
            b1,
            start: None,
            end: None,
        };
        match boundary {
            Boundary::FromRest => Ok(given(0.0, u1)),
            Boundary::ToRest => Ok(given(u0, 0.0)),
            Boundary::RestToRest => Ok(given(0.0, 0.0)),
            Boundary::Periodic => self
                .periodic_ends(switching, u0, u1)
                .ok_or_else(|| Infeasible {
                    s: 1.0,
                    reason: InfeasibleReason::NoPeriodicSpeed,
                    upper: last_region.top_sources(),
                    lower: last_region.bottom_sources(),
                }),
        }
    }

    /// The periodic end speeds (`None` if there are none), given where the switching curve
    /// meets the ends (see [`Self::end_speeds`]).
    fn periodic_ends(&self, switching: &[Branch], u0: f64, u1: f64) -> Option<Ends> {
        // The highest speed reachable at one end from `w` at the other (the end of the
        // trajectory from `w`, or the switching curve's if it meets it), less `w`.
        let reach_end = |br: &Branch, w: f64| reached(br, br.nodes.last(), u1) - w;
        let reach_start = |br: &Branch, w: f64| reached(br, br.nodes.first(), u0) - w;
        let w0 = u0.min(u1);
        let tol = PERIODIC_TOL * (1.0 + w0.abs());
        let (start, end) = rayon::join(
            || self.start_branch(w0, switching),
            || self.end_branch(w0, switching),
        );
        if reach_end(&start, w0) >= -tol && reach_start(&end, w0) >= -tol {
            return Some(Ends {
                b0: w0,
                b1: w0,
                start: Some(start),
                end: Some(end),
            });
        }
        let g_end = |w: f64| reach_end(&self.start_branch(w, switching), w);
        let g_start = |w: f64| reach_start(&self.end_branch(w, switching), w);
        let w = periodic_speed(g_end, w0, tol)?.min(periodic_speed(g_start, w0, tol)?);
        let w = if g_end(w) < -tol {
            touching(g_start, g_end, w, tol)?
        } else if g_start(w) < -tol {
            touching(g_end, g_start, w, tol)?
        } else {
            w
        };
        Some(Ends {
            b0: w,
            b1: w,
            start: None,
            end: None,
        })
    }
}

/// Whether the start branch `start` ends further than two of the longest integration steps
/// of `probe` before the end branch `end` begins.
fn apart<F: RegionField + ?Sized>(start: &Branch, end: &Branch, probe: &Probe<'_, F>) -> bool {
    let longest = probe
        .segments
        .iter()
        .map(|sg| sg.step())
        .fold(0.0, f64::max);
    end.s_range().0 - start.s_range().1 > 2.0 * longest
}

/// The speeds `b = sdot^2` prescribed at the ends, with the start and end branches if they
/// were integrated on the way.
struct Ends {
    b0: f64,
    b1: f64,
    start: Option<Branch>,
    end: Option<Branch>,
}

/// Where a start (end) branch leaves the other end: its own last node if it got there, the
/// switching curve's value `curve` if it met it, nothing if it fell to the lower boundary.
fn reached(br: &Branch, node: Option<&BranchNode>, curve: f64) -> f64 {
    match br.termination {
        Termination::PathEnd => node.map_or(curve, |n| n.b.min(curve)),
        Termination::LowerBoundary => f64::NEG_INFINITY,
        _ => curve,
    }
}

/// The largest `w <= w0` with `g(w) >= 0`, for `g` concave (the feasible pairs of end speeds
/// form a convex set): `w0` itself if `g(w0) >= 0`; else a point with `g >= 0` below it, by
/// steps that double from `|g(w0)|` down to `w = 0` and, failing that, a golden-section search
/// for the maximum of `g` on `[0, w0]`; then a bracketed secant search between it and the
/// nearest point above with `g < 0`. `None` if `g < 0` throughout.
fn periodic_speed(mut g: impl FnMut(f64) -> f64, w0: f64, tol: f64) -> Option<f64> {
    let g0 = g(w0);
    if g0 >= 0.0 {
        return Some(w0);
    }
    let mut above = (w0, g0);
    let mut below: Option<(f64, f64)> = None;
    let mut step = g0.abs().max(tol);
    while below.is_none() && above.0 > 0.0 {
        let w = (w0 - step).max(0.0);
        let gw = g(w);
        if gw >= 0.0 {
            below = Some((w, gw));
        } else {
            above = (w, gw);
        }
        step *= 2.0;
    }
    if below.is_none() {
        let mut search = GoldenSection::new(&mut g, 0.0, w0);
        while search.width() > tol {
            let [(x1, f1), (x2, f2)] = search.points();
            if f1 >= 0.0 || f2 >= 0.0 {
                below = Some(if f2 >= 0.0 { (x2, f2) } else { (x1, f1) });
                above = (w0, g0);
                break;
            }
            search.narrow(&mut g);
        }
    }
    let (wb, gb) = below?;
    let bracket = illinois(
        |w| Some(-g(w)),
        (wb, -gb.max(f64::MIN_POSITIVE)),
        (above.0, -above.1),
        tol,
        PERIODIC_ITERATIONS,
    );
    Some(bracket.neg)
}

/// The periodic speed where the sets of `w` with `flat(w) >= 0` and with `steep(w) >= 0`
/// only touch: [`periodic_speed`] put `w` at the top of the first within `tol`, where
/// `steep` is still below `-tol`. So it is with regions of zero width all along the path:
/// the end speed `F(w)` of the one trajectory from `w` and the start `F^{-1}(w)` of the one
/// into `w` meet `w` at the same fixed point, and one of them changes faster than `w` (by
/// the factor by which the zero dynamics contracts or expands), so that `w` within `tol` of
/// the fixed point can miss the steep condition by more. The root of `steep` within `2 tol`
/// above `w`, from its side `>= 0` (located to [`TOUCH_TOL`] of `tol`), if `flat` is at
/// least `-tol` there; `None` otherwise (the sets are disjoint: no periodic speed).
fn touching(
    mut flat: impl FnMut(f64) -> f64,
    mut steep: impl FnMut(f64) -> f64,
    w: f64,
    tol: f64,
) -> Option<f64> {
    let near = w + 2.0 * tol;
    let (hw, hn) = (steep(w), steep(near));
    if hw >= 0.0 || hn < 0.0 {
        return None;
    }
    let bracket = illinois(
        |x| Some(steep(x)),
        (w, hw),
        (near, hn),
        TOUCH_TOL * tol,
        PERIODIC_ITERATIONS,
    );
    (flat(bracket.pos) >= -tol).then_some(bracket.pos)
}

/// The last node of a branch in its direction of integration.
fn end_node(br: &Branch) -> BranchNode {
    let n = if br.control == Control::MinAcceleration {
        br.nodes.first()
    } else {
        br.nodes.last()
    };
    n.copied().unwrap_or(BranchNode {
        s: f64::NAN,
        b: f64::NAN,
        a: f64::NAN,
        source: Source::NonNegativeSpeed,
    })
}

/// The region at `s` on the side a branch with `control` was going to (after a breakpoint
/// going forward, before it going backward).
fn region_near<F: RegionField + ?Sized>(probe: &Probe<'_, F>, s: f64, control: Control) -> Region {
    let forward = control != Control::MinAcceleration;
    let segs = &probe.segments;
    let k = segs
        .iter()
        .position(|sg| if forward { s < sg.s1 } else { s <= sg.s1 })
        .unwrap_or(segs.len() - 1);
    probe.region(k, s)
}

/// The first place where the region is empty: between the last non-empty and the first
/// empty sample, located by bisection, with the constraints at the top and bottom of the
/// last non-empty region (which meet where the band closes).
fn empty_region<F: RegionField + ?Sized>(probe: &Probe<'_, F>, s_tol: f64) -> Option<Infeasible> {
    for (k, sg) in probe.segments.iter().enumerate() {
        let Some(i) = sg.samples.iter().position(Region::is_empty) else {
            continue;
        };
        if i > 0 {
            return Some(closing(
                probe,
                k,
                (sg.sample_s(i - 1), sg.sample_s(i)),
                s_tol,
            ));
        }
        let (s, last) = if k > 0 {
            let prev = &probe.segments[k - 1];
            (sg.s0, prev.samples.last().cloned())
        } else {
            (0.0, None)
        };
        return Some(empty_at(s, &last.unwrap_or_default()));
    }
    None
}

/// Where the region closes in segment `k` between `lo` (non-empty) and `hi` (empty), by
/// bisection, with the constraints at the top and bottom of the last non-empty region.
fn closing<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    k: usize,
    (mut lo, mut hi): (f64, f64),
    s_tol: f64,
) -> Infeasible {
    let mut last = probe.region(k, lo);
    while hi - lo > s_tol {
        let mid = 0.5 * (lo + hi);
        let r = probe.region(k, mid);
        if r.is_empty() {
            hi = mid;
        } else {
            lo = mid;
            last = r;
        }
    }
    empty_at(0.5 * (lo + hi), &last)
}

/// The region is empty from `s` on; `last` is the last non-empty one.
fn empty_at(s: f64, last: &Region) -> Infeasible {
    Infeasible {
        s,
        reason: InfeasibleReason::EmptyRegion,
        upper: last.top_sources(),
        lower: last.bottom_sources(),
    }
}

/// A breakpoint where the one-sided bands do not overlap.
fn disjoint_at_breakpoint<F: RegionField + ?Sized>(
    probe: &Probe<'_, F>,
    b_tol: f64,
) -> Option<Infeasible> {
    probe.segments.windows(2).find_map(|w| {
        let before = w[0].samples.last()?;
        let after = w[1].samples.first()?;
        let (hb, ha) = (before.b_max()?, after.b_max()?);
        let (lb, la) = (before.b_min()?, after.b_min()?);
        let (hi, lo) = (hb.min(ha), lb.max(la));
        (lo > hi + b_tol * (1.0 + hi.abs())).then(|| Infeasible {
            s: w[0].s1,
            reason: InfeasibleReason::DisjointAtBreakpoint,
            upper: (if hb <= ha { before } else { after }).top_sources(),
            lower: (if lb >= la { before } else { after }).bottom_sources(),
        })
    })
}
