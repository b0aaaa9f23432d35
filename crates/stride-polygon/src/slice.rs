//! The admissible accelerations at one speed straight from the rows, without building the
//! polygon: [`SerialView::a_range`] and [`FamilyView::a_range`]. A cheap method beside the
//! full region for a caller that needs only `[a_min(b), a_max(b)]` at one `b` (e.g. to
//! clamp a located profile point into its slice).

use crate::elimination::FamilyView;
use crate::serial::SerialView;

/// The interval of `a` with `lo <= g a + r <= hi` (`g != 0`), or the whole line when
/// `g == 0` and `r` obeys the bounds, or `None` when it does not.
fn row_a_interval(g: f64, r: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    if g == 0.0 {
        return (lo <= r && r <= hi).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (from_lo, from_hi) = ((lo - r) / g, (hi - r) / g);
    Some(if g > 0.0 {
        (from_lo, from_hi)
    } else {
        (from_hi, from_lo)
    })
}

impl SerialView<'_> {
    /// `[a_min(b), a_max(b)]` of the region of these rows at `b`, not clipped to any box
    /// (an unbounded end is infinite); `None` when no `a` obeys every row there (to
    /// round-off: a `b` at the region's top or bottom may come out empty). The same interval
    /// as [`crate::Region::slice`] of [`SerialView::region`] inside the box, to round-off,
    /// in `O(rows)` operations.
    pub fn a_range(&self, b: f64) -> Option<(f64, f64)> {
        let (mut a_lo, mut a_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for j in 0..self.c.len() {
            let r = self.d[j] * b + self.e[j];
            let (l, h) = row_a_interval(self.c[j], r, self.lo[j], self.hi[j])?;
            a_lo = a_lo.max(l);
            a_hi = a_hi.min(h);
        }
        (a_lo <= a_hi).then_some((a_lo, a_hi))
    }
}

/// One bound on the null-space coordinate `t` of a family row, `w t >= g0 + g1 a` (a lower
/// bound) or `w t <= g0 + g1 a` (an upper one), with `w > 0`.
#[derive(Debug, Clone, Copy)]
struct TBound {
    w: f64,
    g0: f64,
    g1: f64,
}

impl FamilyView<'_> {
    /// The lower and the upper bound on `t` of row `j` at `b` (`n_j != 0`), each `None`
    /// where the row's bound is infinite.
    fn t_bounds(&self, j: usize, b: f64) -> (Option<TBound>, Option<TBound>) {
        let [p0, pa, pb] = self.particular[j];
        let (n, p, lo, hi) = (self.null[j], p0 + pb * b, self.lo[j], self.hi[j]);
        // n t >= lo - p - pa a and n t <= hi - p - pa a, divided by |n| in sign.
        let (w, sign) = (n.abs(), n.signum());
        let bound = |c: f64| TBound {
            w,
            g0: sign * (c - p),
            g1: -sign * pa,
        };
        let (from_lo, from_hi) = (
            lo.is_finite().then(|| bound(lo)),
            hi.is_finite().then(|| bound(hi)),
        );
        if n > 0.0 {
            (from_lo, from_hi)
        } else {
            (from_hi, from_lo)
        }
    }

    /// `[a_min(b), a_max(b)]` of the region of this family at `b`, not clipped to any box
    /// (an unbounded end is infinite); `None` when no `(a, t)` obeys every row there (to
    /// round-off: a `b` at the region's top or bottom may come out empty).
    ///
    /// At fixed `b` the rows `lo_j <= p_j(b) + a q_j + t n_j <= hi_j` bound a polygon in
    /// `(a, t)`; its extent in `a` is that of the Fourier-Motzkin elimination of `t` (every
    /// lower bound on `t` below every upper one, and the rows free of `t` as they are), the
    /// same pairs [`FamilyView::region`] clips, here evaluated at one `b`: `O(rows^2)`
    /// operations and no allocation.
    pub fn a_range(&self, b: f64) -> Option<(f64, f64)> {
        let (mut a_lo, mut a_hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let m = self.particular.len();
        for j in (0..m).filter(|&j| self.null[j] == 0.0) {
            let [p0, pa, pb] = self.particular[j];
            let (l, h) = row_a_interval(pa, p0 + pb * b, self.lo[j], self.hi[j])?;
            a_lo = a_lo.max(l);
            a_hi = a_hi.min(h);
        }
        // The upper bounds of CHUNK rows at a time on the stack, against every lower bound.
        let mut upper = [None; CHUNK];
        for from in (0..m).step_by(CHUNK) {
            let rows = from..m.min(from + CHUNK);
            for (slot, k) in upper.iter_mut().zip(rows.clone()) {
                *slot = (self.null[k] != 0.0)
                    .then(|| self.t_bounds(k, b).1)
                    .flatten();
            }
            let chunk = &upper[..rows.len()];
            for j in (0..m).filter(|&j| self.null[j] != 0.0) {
                let Some(l) = self.t_bounds(j, b).0 else {
                    continue;
                };
                for u in chunk.iter().flatten() {
                    // l.g0 / l.w + l.g1 / l.w a <= u.g0 / u.w + u.g1 / u.w a, times l.w u.w.
                    let coef = u.w * l.g1 - l.w * u.g1;
                    let rhs = l.w * u.g0 - u.w * l.g0;
                    let (lo_k, hi_k) = row_a_interval(coef, 0.0, f64::NEG_INFINITY, rhs)?;
                    a_lo = a_lo.max(lo_k);
                    a_hi = a_hi.min(hi_k);
                }
            }
        }
        (a_lo <= a_hi).then_some((a_lo, a_hi))
    }
}

/// The number of rows whose upper bounds on `t` [`FamilyView::a_range`] keeps on the stack
/// at a time (a family of more rows is taken in chunks).
const CHUNK: usize = 16;

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use crate::test_support::{Lcg, BOUNDS};
    use crate::{FamilyView, SerialView};

    /// Random rows around `(a0, b0)` (two-sided for the first `two_sided`, one-sided below
    /// for the rest): particular `[p0, pa, pb]`, null vector and bounds.
    fn family(rng: &mut Lcg, m: usize) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let p: Vec<[f64; 3]> = (0..m)
            .map(|_| [rng.next(), rng.next(), rng.next()])
            .collect();
        let null: Vec<f64> = (0..m)
            .map(|j| if j == 3 { 0.0 } else { rng.next() })
            .collect();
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
        (p, null, lo, hi)
    }

    /// Compare `range` at speeds across the region's band with the slice of `region`:
    /// the same interval inside the band, nothing well above or below it.
    fn compare(region: &crate::Region, range: impl Fn(f64) -> Option<(f64, f64)>) -> usize {
        let (Some(b_min), Some(b_max)) = (region.b_min(), region.b_max()) else {
            return 0;
        };
        let mut compared = 0;
        for k in 1..20 {
            let b = b_min + (b_max - b_min) * k as f64 / 20.0;
            let sl = region.slice(b).unwrap();
            let (lo, hi) = range(b).unwrap();
            let scale = 1.0 + sl.a_min.abs() + sl.a_max.abs();
            assert!(
                (lo - sl.a_min).abs() <= 1e-9 * scale,
                "b = {b}: {lo} vs {}",
                sl.a_min
            );
            assert!(
                (hi - sl.a_max).abs() <= 1e-9 * scale,
                "b = {b}: {hi} vs {}",
                sl.a_max
            );
            compared += 1;
        }
        let margin = 1e-3 * (1.0 + b_max - b_min);
        assert!(range(b_max + margin).is_none());
        if b_min > margin {
            assert!(range(b_min - margin).is_none());
        }
        compared
    }

    /// The family's slice from the rows equals the slice of its polygon.
    #[test]
    fn family_range_is_the_slice_of_the_region() {
        let mut rng = Lcg(7);
        let mut compared = 0;
        for _ in 0..200 {
            let (particular, null, lo, hi) = family(&mut rng, 10);
            let view = FamilyView {
                particular: &particular,
                null: &null,
                lo: &lo,
                hi: &hi,
            };
            let region = view.region(BOUNDS).unwrap();
            if region.touches_box() {
                continue;
            }
            compared += compare(&region, |b| view.a_range(b));
        }
        assert!(compared > 1000, "{compared}");
    }

    /// The serial slice from the rows equals the slice of its polygon.
    #[test]
    fn serial_range_is_the_slice_of_the_region() {
        let mut rng = Lcg(11);
        let mut compared = 0;
        for _ in 0..200 {
            let (p, _, lo, hi) = family(&mut rng, 9);
            let c: Vec<f64> = p.iter().map(|r| r[1]).collect();
            let d: Vec<f64> = p.iter().map(|r| r[2]).collect();
            let e: Vec<f64> = p.iter().map(|r| r[0]).collect();
            let view = SerialView {
                c: &c,
                d: &d,
                e: &e,
                lo: &lo,
                hi: &hi,
            };
            let region = view.region(BOUNDS).unwrap();
            if region.touches_box() {
                continue;
            }
            compared += compare(&region, |b| view.a_range(b));
        }
        assert!(compared > 1000, "{compared}");
    }
}
