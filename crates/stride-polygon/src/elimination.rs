//! Exact elimination of the null-space coordinate of the parallel form (docs/algorithm.md).
//!
//! With `Abar` of full row rank and `m = n + 1`, every solution of
//! `Abar Lambda = c a + d b + e` is `Lambda = Lambda_p(a, b) + t n`, where
//! `Lambda_p = Lambda_0 + a Lambda_a + b Lambda_b` is one particular solution and `n` spans
//! the null space of `Abar`. Row `j`, `lo_j <= Lambda_pj(a, b) + t n_j <= hi_j`, is a lower
//! and an upper bound on `t` (or, when `n_j = 0`, a direct half-plane in `(a, b)`). A `t`
//! exists iff every lower bound is at most every upper bound (Fourier-Motzkin); each such
//! pair is one half-plane in `(a, b)`, and the region is their intersection.

use crate::bounds::RegionBounds;
use crate::echelon::solution_family;
use crate::error::PolygonError;
use crate::parallel::ParallelRows;
use crate::region::{clip_box, Bound, Clip, ClipBuffers, HalfPlane, Limit, Region, Source};
use crate::serial::{check_bounds, check_finite, push_strip};
use crate::workspace::{with_workspace, Workspace};

/// Null-vector components with `|n_j| <= NULL_TINY` (after scaling `n` to `max_j |n_j| = 1`)
/// are treated as zero: row `j` then does not involve `t` and is a direct half-plane in
/// `(a, b)`. The Fourier-Motzkin half-planes are written without dividing by `n_j` and tend
/// to the direct ones as `n_j -> 0`, so this threshold moves the region by `O(NULL_TINY)`
/// only; it exists so that a row with `n_j = 0` is not lost.
pub const NULL_TINY: f64 = 1.0e-12;

/// Relative slack used by [`Elimination::choose_lambda`] when `(a, b)` lies on the boundary of
/// the region up to round-off: a bound `lo_j` (or `hi_j`) is then relaxed by
/// `FEASIBILITY_TOL * (1 + |lo_j|)`.
pub const FEASIBILITY_TOL: f64 = 1.0e-9;

/// The parallel form solved for its null-space parametrisation,
/// `Lambda(a, b, t) = Lambda_0 + a Lambda_a + b Lambda_b + t n`, with the bounds it must obey.
///
/// Computed by one Gaussian elimination with full pivoting of `[Abar | e c d]` to
/// `[U_1 u_2 | r]` (column order permuted): the particular solutions set the last pivot
/// column's `Lambda` to zero (`U_1 y_1 = r`), and the null vector is `y = [-U_1^-1 u_2; 1]`,
/// scaled to `max_j |n_j| = 1` with its largest component positive. When `m = n` the null vector is
/// zero and every row is direct.
#[derive(Debug, Clone, PartialEq)]
pub struct Elimination {
    rows: Vec<RowFamily>,
    null: Vec<f64>,
}

/// Row `j` of the family: `Lambda_j = p[0] + a p[1] + b p[2] + t n`, `lo <= Lambda_j <= hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RowFamily {
    p: [f64; 3],
    n: f64,
    lo: f64,
    hi: f64,
}

/// One bound on `t`: `w t >= g` (lower) or `w t <= g` (upper), `w > 0`, with
/// `g = g0 + ga a + gb b`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TBound {
    lower: bool,
    w: f64,
    /// `1 / w`, to evaluate the bound `g / w` at a point.
    inv_w: f64,
    g: [f64; 3],
    limit: Limit,
}

impl TBound {
    /// The bound on `t` at `(a, b)`: `g(a, b) / w` (to round-off).
    fn at(&self, a: f64, b: f64) -> f64 {
        (self.g[0] + self.g[1] * a + self.g[2] * b) * self.inv_w
    }
}

/// A solution family of the parallel form known to the caller (e.g. from the structure of
/// its `Abar`), borrowed: every admissible `Lambda` is
/// `Lambda_j = p_j[0] + a p_j[1] + b p_j[2] + t n_j` with `lo_j <= Lambda_j <= hi_j`, where
/// `p_j = particular[j]` and `n = null` spans the null space of `Abar` (any scale and sign;
/// zero when `Abar` is square). Gives the same [`Elimination`] and region as
/// [`ParallelRows::elimination`] up to round-off (the Fourier-Motzkin half-planes do not
/// depend on which particular solution is used), without factoring `Abar`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyView<'a> {
    /// `[Lambda_0j, Lambda_aj, Lambda_bj]` for every row `j`: the constant and the
    /// coefficients of `a` and `b` of one particular solution.
    pub particular: &'a [[f64; 3]],
    /// The null vector `n` of `Abar`.
    pub null: &'a [f64],
    /// Lower bounds on `Lambda` (may be `-inf`).
    pub lo: &'a [f64],
    /// Upper bounds on `Lambda` (may be `+inf`).
    pub hi: &'a [f64],
}

impl FamilyView<'_> {
    /// Check lengths, finiteness of the family and validity of the bounds.
    pub fn validate(&self) -> Result<(), PolygonError> {
        let m = self.particular.len();
        for (what, v) in [("null", self.null), ("lo", self.lo), ("hi", self.hi)] {
            if v.len() != m {
                return Err(PolygonError::DimensionMismatch {
                    what,
                    expected: m,
                    found: v.len(),
                });
            }
        }
        if let Some(j) = self
            .particular
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(PolygonError::NotFinite {
                what: "particular",
                index: j,
            });
        }
        check_finite("null", self.null)?;
        check_bounds(self.lo, self.hi)
    }

    /// The [`Elimination`] of this family.
    pub fn elimination(&self) -> Result<Elimination, PolygonError> {
        self.validate()?;
        let mut rows = Vec::with_capacity(self.particular.len());
        family_rows(self.family(), self.lo, self.hi, &mut rows);
        Ok(Elimination::from_rows(rows))
    }

    /// The admissible region within `bounds` ([`Elimination::region`]), allocating nothing
    /// but the region.
    pub fn region(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.validate()?;
        Ok(with_workspace(|w| {
            family_rows(self.family(), self.lo, self.hi, &mut w.rows);
            region_of_rows(w, bounds)
        }))
    }

    fn family(&self) -> impl Iterator<Item = [f64; 4]> + Clone + '_ {
        self.particular
            .iter()
            .zip(self.null)
            .map(|(p, &n)| [p[0], p[1], p[2], n])
    }
}

/// The rows of a family `[Lambda_0j, Lambda_aj, Lambda_bj, n_j]` with bounds into `out`, the
/// null vector scaled to `max_j |n_j| = 1` with its largest component positive (zero stays
/// zero).
fn family_rows(
    family: impl Iterator<Item = [f64; 4]> + Clone,
    lo: &[f64],
    hi: &[f64],
    out: &mut Vec<RowFamily>,
) {
    let (largest, scale) = family.clone().fold((0.0, 0.0_f64), |(n, s), f| {
        if f[3].abs() > s {
            (f[3], f[3].abs())
        } else {
            (n, s)
        }
    });
    let factor = if scale > 0.0 {
        f64::signum(largest) / scale
    } else {
        0.0
    };
    out.clear();
    out.extend(
        family
            .zip(lo.iter().zip(hi))
            .map(|(f, (&lo, &hi))| RowFamily {
                p: [f[0], f[1], f[2]],
                n: f[3] * factor,
                lo,
                hi,
            }),
    );
}

/// The region of the family in `w.rows` within `bounds` ([`region_of`]).
fn region_of_rows(w: &mut Workspace, bounds: RegionBounds) -> Region {
    region_of(
        &w.rows,
        bounds,
        &mut w.half_planes,
        &mut w.bounds,
        &mut w.clip,
    )
}

impl ParallelRows {
    /// The exact region ([`ParallelRows::region_exact`]) with the workspace buffers.
    pub(crate) fn region_by_elimination(
        &self,
        bounds: RegionBounds,
    ) -> Result<Region, PolygonError> {
        self.validate()?;
        with_workspace(|w| {
            solution_family(
                self.abar.as_ref(),
                &self.e,
                &self.c,
                &self.d,
                &mut w.echelon,
            )?;
            family_rows(
                w.echelon.family.iter().copied(),
                &self.lo,
                &self.hi,
                &mut w.rows,
            );
            Ok(region_of_rows(w, bounds))
        })
    }
}

impl Elimination {
    pub(crate) fn new(rows: &ParallelRows) -> Result<Elimination, PolygonError> {
        rows.validate()?;
        with_workspace(|w| {
            solution_family(
                rows.abar.as_ref(),
                &rows.e,
                &rows.c,
                &rows.d,
                &mut w.echelon,
            )?;
            let mut out = Vec::with_capacity(rows.unknowns());
            family_rows(
                w.echelon.family.iter().copied(),
                &rows.lo,
                &rows.hi,
                &mut out,
            );
            Ok(Elimination::from_rows(out))
        })
    }

    fn from_rows(rows: Vec<RowFamily>) -> Elimination {
        let null = rows.iter().map(|r| r.n).collect();
        Elimination { rows, null }
    }

    /// The particular solution `Lambda_p(a, b) = Lambda_0 + a Lambda_a + b Lambda_b`.
    pub fn particular(&self, a: f64, b: f64) -> Vec<f64> {
        (0..self.null.len()).map(|j| self.p(j, a, b)).collect()
    }

    /// The null vector `n` of `Abar` (`max_j |n_j| = 1`; zero when `m = n`).
    pub fn null(&self) -> &[f64] {
        &self.null
    }

    /// `Lambda(a, b, t) = Lambda_p(a, b) + t n`.
    pub fn lambda(&self, a: f64, b: f64, t: f64) -> Vec<f64> {
        (0..self.null.len())
            .map(|j| self.p(j, a, b) + t * self.null[j])
            .collect()
    }

    #[inline]
    fn p(&self, j: usize, a: f64, b: f64) -> f64 {
        let p = &self.rows[j].p;
        p[0] + a * p[1] + b * p[2]
    }

    /// The interval `[t_lo, t_hi]` of null-space coordinates for which `Lambda_p(a, b) + t n`
    /// obeys every bound relaxed by `tol * (1 + |bound|)` (`tol = 0`: the exact bounds).
    /// `None` when it is empty, including when a direct row (`|n_j| <= NULL_TINY`) is
    /// violated; `(-inf, inf)` when no row involves `t`.
    pub fn t_interval(&self, a: f64, b: f64, tol: f64) -> Option<(f64, f64)> {
        let (mut t_lo, mut t_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..self.null.len() {
            let p = self.p(j, a, b);
            let row = &self.rows[j];
            let lo = row.lo - tol * (1.0 + row.lo.abs());
            let hi = row.hi + tol * (1.0 + row.hi.abs());
            let nj = row.n;
            if nj.abs() <= NULL_TINY {
                if p < lo || p > hi {
                    return None;
                }
                continue;
            }
            let (l, h) = row_t_interval(p, nj, lo, hi);
            t_lo = t_lo.max(l);
            t_hi = t_hi.min(h);
        }
        (t_lo <= t_hi).then_some((t_lo, t_hi))
    }

    /// The admissible `Lambda` at `(a, b)` minimising `sum_j w_j Lambda_j^2` (for the
    /// trajectory stage: e.g. the least internal force of a closed chain).
    ///
    /// On the family `Lambda_p + t n` the objective is the convex quadratic
    /// `sum_j w_j (p_j + t n_j)^2`, minimised without bounds at
    /// `t* = -sum_j w_j p_j n_j / sum_j w_j n_j^2` (`t* = 0` when the denominator is zero:
    /// the objective does not depend on `t`), then clamped to the admissible interval
    /// [`Elimination::t_interval`] with exact bounds, or, if that is empty, with bounds
    /// relaxed by [`FEASIBILITY_TOL`] (a point on the boundary up to round-off). `None` when
    /// even the relaxed interval is empty: `(a, b)` is not admissible. Weights must be finite
    /// and non-negative, one per `Lambda_j`.
    pub fn choose_lambda(
        &self,
        a: f64,
        b: f64,
        weights: &[f64],
    ) -> Result<Option<Vec<f64>>, PolygonError> {
        let m = self.rows.len();
        if weights.len() != m {
            return Err(PolygonError::DimensionMismatch {
                what: "weights",
                expected: m,
                found: weights.len(),
            });
        }
        if let Some((index, &value)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
        {
            return Err(PolygonError::InvalidWeight { index, value });
        }
        let Some((t_lo, t_hi)) = self
            .t_interval(a, b, 0.0)
            .or_else(|| self.t_interval(a, b, FEASIBILITY_TOL))
        else {
            return Ok(None);
        };
        let (mut num, mut den) = (0.0, 0.0);
        for (j, w) in weights.iter().enumerate() {
            num += w * self.p(j, a, b) * self.null[j];
            den += w * self.null[j] * self.null[j];
        }
        let t_free = if den > 0.0 { -num / den } else { 0.0 };
        Ok(Some(self.lambda(a, b, t_free.clamp(t_lo, t_hi))))
    }

    /// The half-planes of the region: direct rows (`|n_j| <= NULL_TINY`, `Source::Row`) first,
    /// then one Fourier-Motzkin half-plane `w_U g_L(a, b) - w_L g_U(a, b) <= 0` for every
    /// lower bound `w_L t >= g_L` and upper bound `w_U t <= g_U` from different rows
    /// (`Source::Pair`). A lower and an upper bound from the same row combine to
    /// `lo_j <= hi_j`, always true for valid input, and are skipped.
    pub fn half_planes(&self) -> Vec<HalfPlane> {
        let m = self.rows.len();
        let mut out = Vec::with_capacity(m * m);
        push_half_planes(&self.rows, &mut Vec::with_capacity(2 * m), &mut out);
        out
    }

    /// The admissible region: the intersection of [`Elimination::half_planes`] with `b >= 0`,
    /// within `bounds`.
    ///
    /// Built by cutting planes (`region_of`): only the Fourier-Motzkin half-planes that
    /// cut the polygon at one of its vertices are generated and clipped (about 8 of 58 for a
    /// family of 10 two-sided rows).
    pub fn region(&self, bounds: RegionBounds) -> Region {
        with_workspace(|w| {
            region_of(
                &self.rows,
                bounds,
                &mut w.half_planes,
                &mut w.bounds,
                &mut w.clip,
            )
        })
    }
}

/// The region of the family `rows`, by Fourier-Motzkin elimination with the pair half-planes
/// generated lazily (cutting planes), within `region_bounds`; `half_planes`, `bounds` and
/// `clip` are buffers.
///
/// The direct rows (`|n_j| <= NULL_TINY`) are clipped first. Then, while the polygon has a
/// vertex not yet checked, the bounds on `t` are evaluated there: if the largest lower bound
/// exceeds the smallest upper bound beyond [`CLIP_TOL`](crate::tolerances::CLIP_TOL) (in the pair's
/// normalised residual, [`violated_pair`]), the pair half-plane of those two is clipped,
/// which cuts the vertex off; otherwise every pair holds at the vertex and it is marked
/// checked.
/// Cuts are intersections with valid half-planes, so the polygon always contains the
/// region; at the end every vertex satisfies every pair, so the polygon, convex, lies in
/// every pair half-plane: it is the region, the same polygon as clipping all pairs, with
/// the same edge sources (up to round-off in degenerate cases). Should the cuts ever exceed
/// the number of pairs (round-off cycling), all pairs are clipped instead.
fn region_of(
    rows: &[RowFamily],
    region_bounds: RegionBounds,
    half_planes: &mut Vec<HalfPlane>,
    bounds: &mut Vec<TBound>,
    clip: &mut ClipBuffers,
) -> Region {
    half_planes.clear();
    split_rows(rows, bounds, half_planes);
    clip.reset(region_bounds);
    for hp in half_planes.iter() {
        if clip.add(hp) == Clip::Empty {
            return Region::empty();
        }
    }
    let lowers = bounds.iter().filter(|b| b.lower).count();
    let pairs = lowers * (bounds.len() - lowers);
    let mut cuts = 0;
    while let Some((k, a, b, tol)) = clip.unchecked() {
        let Some(hp) = violated_pair(bounds, lowers, a, b, tol) else {
            clip.check(k);
            continue;
        };
        if cuts == pairs {
            push_pairs(bounds, half_planes);
            return clip_box(half_planes, region_bounds, clip);
        }
        cuts += 1;
        half_planes.push(hp);
        match clip.add_violated(&hp) {
            Clip::Empty => return Region::empty(),
            Clip::Cut => {}
            Clip::Unchanged => clip.check(k),
        }
    }
    clip.region()
}

/// The pair of the largest lower and the smallest upper bound on `t` at `(a, b)` as a
/// half-plane, if it is violated there beyond `tol` (normalised residual). `None` means the
/// vertex is accepted: every pair holds in `t`, or the deepest one holds to `tol`, and then
/// any other pair holds to a multiple of `tol` (its `t`-gap is smaller; the multiple is the
/// ratio of the gradients of the two gaps).
fn violated_pair(bounds: &[TBound], lowers: usize, a: f64, b: f64, tol: f64) -> Option<HalfPlane> {
    let (lower, upper) = bounds.split_at(lowers);
    let (mut t_l, mut l) = (f64::NEG_INFINITY, lower.first()?);
    for bound in lower {
        let t = bound.at(a, b);
        if t > t_l {
            (t_l, l) = (t, bound);
        }
    }
    let (mut t_u, mut u) = (f64::INFINITY, upper.first()?);
    for bound in upper {
        let t = bound.at(a, b);
        if t < t_u {
            (t_u, u) = (t, bound);
        }
    }
    // A lower and an upper bound of one row never conflict (lo <= hi).
    if t_l <= t_u || l.limit.row == u.limit.row {
        return None;
    }
    let hp = pair_half_plane(l, u);
    (hp.residual(a, b) > tol * hp.normal_length()).then_some(hp)
}

/// Append the half-planes of [`Elimination::half_planes`] for `rows` to `out`, with `bounds`
/// as the buffer of the bounds on `t`.
fn push_half_planes(rows: &[RowFamily], bounds: &mut Vec<TBound>, out: &mut Vec<HalfPlane>) {
    split_rows(rows, bounds, out);
    push_pairs(bounds, out);
}

/// The direct rows of `rows` (`|n_j| <= NULL_TINY`) as half-planes appended to `out`, and the
/// bounds on `t` of the others into `bounds`, the lower bounds first (each kind in row
/// order).
fn split_rows(rows: &[RowFamily], bounds: &mut Vec<TBound>, out: &mut Vec<HalfPlane>) {
    bounds.clear();
    for (j, row) in rows.iter().enumerate() {
        if row.n.abs() <= NULL_TINY {
            let RowFamily { p, lo, hi, .. } = *row;
            push_strip(out, [p[1], p[2], p[0]], lo, hi, |bound| {
                Source::Row(Limit { row: j, bound })
            });
        }
    }
    // Lower bounds in the first pass, upper bounds in the second.
    for lower in [true, false] {
        for (j, row) in rows.iter().enumerate() {
            let RowFamily { p, n: nj, lo, hi } = *row;
            if nj.abs() <= NULL_TINY {
                continue;
            }
            let w = nj.abs();
            let inv_w = 1.0 / w;
            // `bound - p` (for `n_j t >= or <= bound - p`) and its negative.
            let g = |bound: f64| {
                if nj > 0.0 {
                    [bound - p[0], -p[1], -p[2]]
                } else {
                    [p[0] - bound, p[1], p[2]]
                }
            };
            // n_j > 0: n_j t >= lo - p (lower) and n_j t <= hi - p (upper). n_j < 0:
            // |n_j| t <= p - lo (upper) and |n_j| t >= p - hi (lower).
            for (value, bound, is_lower) in
                [(lo, Bound::Lower, nj > 0.0), (hi, Bound::Upper, nj < 0.0)]
            {
                if value.is_finite() && is_lower == lower {
                    bounds.push(TBound {
                        lower,
                        w,
                        inv_w,
                        g: g(value),
                        limit: Limit { row: j, bound },
                    });
                }
            }
        }
    }
}

/// One Fourier-Motzkin half-plane `w_U g_L - w_L g_U <= 0` for every lower bound and upper
/// bound of `bounds` from different rows, appended to `out`.
fn push_pairs(bounds: &[TBound], out: &mut Vec<HalfPlane>) {
    for l in bounds.iter().filter(|b| b.lower) {
        for u in bounds.iter().filter(|b| !b.lower) {
            if l.limit.row != u.limit.row {
                out.push(pair_half_plane(l, u));
            }
        }
    }
}

/// The half-plane `w_U g_L(a, b) - w_L g_U(a, b) <= 0` of a lower bound `w_L t >= g_L` and an
/// upper bound `w_U t <= g_U` (a `t` between them exists), `g = g0 + ga a + gb b`.
fn pair_half_plane(l: &TBound, u: &TBound) -> HalfPlane {
    HalfPlane {
        alpha: u.w * l.g[1] - l.w * u.g[1],
        beta: u.w * l.g[2] - l.w * u.g[2],
        gamma: -(u.w * l.g[0] - l.w * u.g[0]),
        source: Source::pair(l.limit, u.limit),
    }
}

/// The interval `[l, h]` of `t` on which one row of a family obeys its bounds,
/// `lo <= p + t n <= hi`, for `n != 0`: `((lo - p) / n, (hi - p) / n)`, swapped when `n < 0`.
pub fn row_t_interval(p: f64, n: f64, lo: f64, hi: f64) -> (f64, f64) {
    let (from_lo, from_hi) = ((lo - p) / n, (hi - p) / n);
    if n > 0.0 {
        (from_lo, from_hi)
    } else {
        (from_hi, from_lo)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use faer::Mat;

    use super::*;
    use crate::region::Vertex;
    use crate::test_support::{Lcg, BOUNDS};

    /// A 9 x 10 parallel problem with a known family: null vector `v`, particular solution
    /// `p` (rows `[Lambda_0, Lambda_a, Lambda_b]`), `Abar` random with `Abar v = 0`,
    /// `[e c d] = Abar p`, bounds around `Lambda(a0, b0, 0)` (six two-sided, four lower).
    fn problem(rng: &mut Lcg) -> (ParallelRows, Vec<[f64; 3]>, Vec<f64>) {
        let (n, m) = (9, 10);
        let v: Vec<f64> = (0..m).map(|_| rng.next()).collect();
        let p: Vec<[f64; 3]> = (0..m)
            .map(|_| [rng.next(), rng.next(), rng.next()])
            .collect();
        let v2: f64 = v.iter().map(|x| x * x).sum();
        let r = Mat::from_fn(n, m, |_, _| rng.next());
        let abar = Mat::from_fn(n, m, |i, j| {
            let rv: f64 = (0..m).map(|k| r[(i, k)] * v[k]).sum();
            r[(i, j)] - rv * v[j] / v2
        });
        let rhs = |k: usize| -> Vec<f64> {
            (0..n)
                .map(|i| (0..m).map(|j| abar[(i, j)] * p[j][k]).sum())
                .collect()
        };
        let (a0, b0) = (0.5 * rng.next(), 1.0 + rng.next().abs());
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for (j, pj) in p.iter().enumerate() {
            let l = pj[0] + a0 * pj[1] + b0 * pj[2];
            lo.push(l - 0.2 - rng.next().abs());
            hi.push(if j < 6 {
                l + 0.2 + rng.next().abs()
            } else {
                f64::INFINITY
            });
        }
        let rows = ParallelRows {
            e: rhs(0),
            c: rhs(1),
            d: rhs(2),
            abar,
            lo,
            hi,
        };
        (rows, p, v)
    }

    /// The same vertices (to 1e-9 relative) with the same edge sources, in the same cyclic
    /// order (the first vertex depends on the order of the cuts).
    fn assert_same_polygon(x: &Region, y: &Region) {
        let (xs, ys) = (x.vertices(), y.vertices());
        assert_eq!(xs.len(), ys.len());
        let Some(first) = xs.first() else {
            return;
        };
        let scale = 1.0 + x.b_max().unwrap_or(0.0).abs();
        let close = |p: &Vertex, q: &Vertex| (p.a - q.a).abs() + (p.b - q.b).abs() < 1e-9 * scale;
        let shift = ys.iter().position(|q| close(first, q)).unwrap();
        for (i, p) in xs.iter().enumerate() {
            let q = &ys[(i + shift) % ys.len()];
            assert!(close(p, q), "{p:?} vs {q:?}");
            assert_eq!((p.incoming, p.outgoing), (q.incoming, q.outgoing));
        }
    }

    #[test]
    fn a_given_family_gives_the_region_of_the_factorisation() {
        let mut rng = Lcg(5);
        let mut checked = 0;
        for _ in 0..200 {
            let (rows, p, v) = problem(&mut rng);
            // Another particular solution (shifted along the null vector by an affine
            // function of (a, b)) and another scale and sign of the null vector.
            let shift = [rng.next(), rng.next(), rng.next()];
            let particular: Vec<[f64; 3]> = p
                .iter()
                .zip(&v)
                .map(|(pj, vj)| std::array::from_fn(|k| pj[k] + shift[k] * vj))
                .collect();
            let null: Vec<f64> = v.iter().map(|x| -3.7 * x).collect();
            let view = FamilyView {
                particular: &particular,
                null: &null,
                lo: &rows.lo,
                hi: &rows.hi,
            };
            let given = view.region(BOUNDS).unwrap();
            let el = view.elimination().unwrap();
            // Against the factorisation of Abar, and against clipping every pair.
            let factored = rows.region_exact(BOUNDS).unwrap();
            let all_pairs = Region::from_half_planes(&el.half_planes(), BOUNDS);
            for other in [&factored, &all_pairs] {
                assert_same_polygon(&given, other);
            }
            assert_eq!(el.region(BOUNDS), given);
            let max = el.null().iter().fold(0.0_f64, |m, n| m.max(n.abs()));
            assert!((max - 1.0).abs() < 1e-15);
            if !given.is_empty() {
                // The centroid of the vertices is admissible (convexity).
                let k = given.vertices().len() as f64;
                let a = given.vertices().iter().map(|x| x.a).sum::<f64>() / k;
                let b = given.vertices().iter().map(|x| x.b).sum::<f64>() / k;
                let (t_lo, t_hi) = el.t_interval(a, b, 0.0).unwrap();
                let (u_lo, u_hi) = rows.t_interval(a, b).unwrap().unwrap();
                assert!((t_hi - t_lo - (u_hi - u_lo)).abs() < 1e-9 * (1.0 + (u_hi - u_lo)));
                checked += 1;
            }
        }
        assert!(checked > 100, "only {checked} non-empty regions");
    }

    #[test]
    fn a_malformed_family_is_an_error() {
        let particular = [[0.0, 1.0, 0.0]; 2];
        let view = FamilyView {
            particular: &particular,
            null: &[1.0, -1.0],
            lo: &[-1.0, -1.0],
            hi: &[1.0, 1.0],
        };
        assert!(view.region(BOUNDS).is_ok());
        assert!(matches!(
            FamilyView {
                null: &[1.0],
                ..view
            }
            .region(BOUNDS),
            Err(PolygonError::DimensionMismatch { what: "null", .. })
        ));
        assert!(matches!(
            FamilyView {
                particular: &[[0.0, f64::NAN, 0.0], [0.0; 3]],
                ..view
            }
            .elimination(),
            Err(PolygonError::NotFinite {
                what: "particular",
                index: 0
            })
        ));
        assert!(matches!(
            FamilyView {
                lo: &[2.0, -1.0],
                ..view
            }
            .region(BOUNDS),
            Err(PolygonError::InvalidBounds { row: 0, .. })
        ));
    }
}
