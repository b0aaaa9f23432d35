//! The lower envelope of a set of branches over `[0, 1]` (the switching curve of Step 5 and
//! the final profile of Step 6): on every interval between consecutive nodes of any branch
//! each covering branch is one cubic, and the lowest one is found from its values at the
//! ends, with crossings located by a bracketed search on the difference of two cubics.

use crate::branch::Branch;
use crate::error::SolveError;
use crate::root::illinois;

/// Gaps in the coverage shorter than this are ignored (ends of branches computed by
/// different events at the same point).
const GAP_TOL: f64 = 1.0e-9;

/// Fraction of an interval inside its end at which branches of equal value there are
/// compared, to break the tie.
const TIE_PROBE: f64 = 1.0e-6;

/// Most levels of subdivision of an interval where different branches are the lowest.
const MAX_DEPTH: usize = 6;

/// Shortest interval in `s` that is subdivided.
const MIN_SPLIT: f64 = 1.0e-13;

/// Tolerance in `s` of where two branches cross.
const CROSSING_TOL: f64 = 1.0e-14;

/// Most evaluations of the bracketed secant search for that crossing.
const CROSSING_ITERATIONS: usize = 100;

/// A piece of the envelope: branch `branch` is the lowest on `[s0, s1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    /// Index into the branches.
    pub branch: usize,
    /// Start.
    pub s0: f64,
    /// End.
    pub s1: f64,
}

/// The lowest value at `s` of the branches of positive length, and the branch attaining it.
pub(crate) fn lowest_at(branches: &[Branch], s: f64) -> Option<(f64, usize)> {
    branches
        .iter()
        .enumerate()
        .filter(|(_, br)| br.has_length())
        .filter_map(|(k, br)| br.value_at(s).map(|(v, _)| (v, k)))
        .min_by(|x, y| x.0.total_cmp(&y.0))
}

/// The lower envelope of `branches` (those with positive length) over `[0, 1]`, or the
/// first interval no branch covers.
pub(crate) fn lower_envelope(branches: &[Branch]) -> Result<Vec<Piece>, SolveError> {
    let live: Vec<usize> = (0..branches.len())
        .filter(|&k| branches[k].has_length())
        .collect();
    // The union of the nodes, by merging the (sorted) node lists.
    let mut xs: Vec<f64> = vec![0.0, 1.0];
    let mut merged: Vec<f64> = Vec::new();
    for &k in &live {
        let nodes = &branches[k].nodes;
        merged.clear();
        merged.reserve(xs.len() + nodes.len());
        let (mut i, mut j) = (0, 0);
        while i < xs.len() || j < nodes.len() {
            let take_x = j >= nodes.len() || (i < xs.len() && xs[i] <= nodes[j].s);
            let v = if take_x {
                i += 1;
                xs[i - 1]
            } else {
                j += 1;
                nodes[j - 1].s
            };
            if (0.0..=1.0).contains(&v) && merged.last() != Some(&v) {
                merged.push(v);
            }
        }
        std::mem::swap(&mut xs, &mut merged);
    }
    let mut pieces: Vec<Piece> = Vec::new();
    let mut gap: Option<(f64, f64)> = None;
    let ranges: Vec<(f64, f64)> = live.iter().map(|&k| branches[k].s_range()).collect();
    let mut cover: Vec<usize> = Vec::with_capacity(live.len());
    for w in xs.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        cover.clear();
        cover.extend(
            live.iter()
                .zip(&ranges)
                .filter(|(_, &(a, b))| a <= lo && b >= hi)
                .map(|(&k, _)| k),
        );
        if cover.is_empty() {
            gap = Some(gap.map_or((lo, hi), |(g0, _)| (g0, hi)));
            continue;
        }
        if let Some((g0, g1)) = gap.take() {
            if g1 - g0 > GAP_TOL {
                return Err(SolveError::Uncovered { from: g0, to: g1 });
            }
        }
        envelope_on(branches, &cover, lo, hi, 0, &mut pieces);
    }
    if let Some((g0, g1)) = gap {
        if g1 - g0 > GAP_TOL {
            return Err(SolveError::Uncovered { from: g0, to: g1 });
        }
    }
    Ok(pieces)
}

/// Appends the envelope of the `cover` branches on `[lo, hi]` (each a single cubic there).
fn envelope_on(
    branches: &[Branch],
    cover: &[usize],
    lo: f64,
    hi: f64,
    depth: usize,
    out: &mut Vec<Piece>,
) {
    if cover.len() == 1 {
        push(out, cover[0], lo, hi);
        return;
    }
    let value = |k: usize, s: f64| branches[k].value_at(s).map_or(f64::INFINITY, |v| v.0);
    // The lowest at `s`, ties broken by the value a little inside the interval.
    let lowest = |s: f64, toward: f64| -> usize {
        let probe = s + TIE_PROBE * (toward - s);
        let mut best = cover[0];
        for &k in &cover[1..] {
            let (vk, vb) = (value(k, s), value(best, s));
            if vk < vb || (vk == vb && value(k, probe) < value(best, probe)) {
                best = k;
            }
        }
        best
    };
    let (first, last) = (lowest(lo, hi), lowest(hi, lo));
    let mid = 0.5 * (lo + hi);
    let middle = lowest(mid, hi);
    if (first == last && first == middle) || depth >= MAX_DEPTH || hi - lo <= MIN_SPLIT {
        push(out, first, lo, hi);
        return;
    }
    let other = if first != last { last } else { middle };
    let end = if first != last { hi } else { mid };
    let diff = |s: f64| Some(value(first, s) - value(other, s));
    let x = match (diff(lo), diff(end)) {
        (Some(d0), Some(d1)) if d0 < 0.0 && d1 >= 0.0 => {
            illinois(diff, (lo, d0), (end, d1), CROSSING_TOL, CROSSING_ITERATIONS).pos
        }
        _ => mid,
    };
    let x = x.clamp(lo, hi);
    envelope_on(branches, cover, lo, x, depth + 1, out);
    envelope_on(branches, cover, x, hi, depth + 1, out);
}

fn push(out: &mut Vec<Piece>, branch: usize, s0: f64, s1: f64) {
    if s1 <= s0 {
        return;
    }
    match out.last_mut() {
        Some(p) if p.branch == branch && p.s1 == s0 => p.s1 = s1,
        _ => out.push(Piece { branch, s0, s1 }),
    }
}
