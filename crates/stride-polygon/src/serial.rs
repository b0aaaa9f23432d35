//! The serial form (Eq 40): every constrained quantity is an affine function of `(a, b)`,
//! `lo_i <= c_i a + d_i b + e_i <= hi_i`. Each finite bound is one half-plane, so the region
//! is the intersection of strips (Pfeiffer and Johanni).

use crate::bounds::RegionBounds;
use crate::error::PolygonError;
use crate::region::{clip_box, Bound, HalfPlane, Limit, Region, Source};
use crate::workspace::with_workspace;

/// Rows `lo_i <= c_i a + d_i b + e_i <= hi_i` in `a = sddot`, `b = sdot^2` (Eq 40).
///
/// `lo_i` may be `-inf` and `hi_i` may be `+inf` (a one-sided or absent limit).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SerialRows {
    /// Coefficients of `a`.
    pub c: Vec<f64>,
    /// Coefficients of `b`.
    pub d: Vec<f64>,
    /// Constant terms.
    pub e: Vec<f64>,
    /// Lower bounds (may be `-inf`).
    pub lo: Vec<f64>,
    /// Upper bounds (may be `+inf`).
    pub hi: Vec<f64>,
}

impl SerialRows {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether there are no rows (the region is then `b >= 0`, clipped by the bounds).
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// The same rows borrowed as slices.
    pub fn view(&self) -> SerialView<'_> {
        SerialView {
            c: &self.c,
            d: &self.d,
            e: &self.e,
            lo: &self.lo,
            hi: &self.hi,
        }
    }

    /// Check lengths, finiteness of the coefficients and validity of the bounds.
    pub fn validate(&self) -> Result<(), PolygonError> {
        self.view().validate()
    }

    /// The half-planes of every finite bound, with sources `Source::Row`.
    pub fn half_planes(&self) -> Result<Vec<HalfPlane>, PolygonError> {
        self.view().half_planes()
    }

    /// The admissible region: the intersection of the strips of Eq 40 with `b >= 0`, within
    /// `bounds`.
    pub fn region(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.view().region(bounds)
    }
}

/// The serial form (Eq 40) borrowed from slices, e.g. fixed-size arrays of the caller: the
/// rows of [`SerialRows`] without copying them into vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialView<'a> {
    /// Coefficients of `a`.
    pub c: &'a [f64],
    /// Coefficients of `b`.
    pub d: &'a [f64],
    /// Constant terms.
    pub e: &'a [f64],
    /// Lower bounds (may be `-inf`).
    pub lo: &'a [f64],
    /// Upper bounds (may be `+inf`).
    pub hi: &'a [f64],
}

impl SerialView<'_> {
    /// Check lengths, finiteness of the coefficients and validity of the bounds.
    pub fn validate(&self) -> Result<(), PolygonError> {
        let n = self.c.len();
        for (what, v) in [
            ("d", self.d),
            ("e", self.e),
            ("lo", self.lo),
            ("hi", self.hi),
        ] {
            if v.len() != n {
                return Err(PolygonError::DimensionMismatch {
                    what,
                    expected: n,
                    found: v.len(),
                });
            }
        }
        check_finite("c", self.c)?;
        check_finite("d", self.d)?;
        check_finite("e", self.e)?;
        check_bounds(self.lo, self.hi)
    }

    /// The half-planes of every finite bound, with sources `Source::Row`.
    pub fn half_planes(&self) -> Result<Vec<HalfPlane>, PolygonError> {
        self.validate()?;
        let mut out = Vec::with_capacity(2 * self.c.len());
        self.push_half_planes(&mut out);
        Ok(out)
    }

    /// The admissible region: the intersection of the strips of Eq 40 with `b >= 0`, within
    /// `bounds`, allocating nothing but the region.
    pub fn region(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        self.validate()?;
        Ok(with_workspace(|w| {
            w.half_planes.clear();
            self.push_half_planes(&mut w.half_planes);
            clip_box(&w.half_planes, bounds, &mut w.clip)
        }))
    }

    /// The half-planes of every finite bound, row by row, appended to `out` (the slices
    /// have the same length, [`SerialView::validate`]).
    fn push_half_planes(&self, out: &mut Vec<HalfPlane>) {
        let rows = self
            .c
            .iter()
            .zip(self.d)
            .zip(self.e)
            .zip(self.lo)
            .zip(self.hi);
        for (i, ((((&c, &d), &e), &lo), &hi)) in rows.enumerate() {
            push_strip(out, [c, d, e], lo, hi, |bound| {
                Source::Row(Limit { row: i, bound })
            });
        }
    }
}

/// Push the half-planes of `lo <= c a + d b + e <= hi` (`row = [c, d, e]`) for its finite
/// bounds: `c a + d b <= hi - e` and `-c a - d b <= e - lo`, with the source `source(bound)`.
pub(crate) fn push_strip(
    out: &mut Vec<HalfPlane>,
    row: [f64; 3],
    lo: f64,
    hi: f64,
    source: impl Fn(Bound) -> Source,
) {
    let [c, d, e] = row;
    if hi < f64::INFINITY {
        out.push(HalfPlane {
            alpha: c,
            beta: d,
            gamma: hi - e,
            source: source(Bound::Upper),
        });
    }
    if lo > f64::NEG_INFINITY {
        out.push(HalfPlane {
            alpha: -c,
            beta: -d,
            gamma: e - lo,
            source: source(Bound::Lower),
        });
    }
}

/// Every entry of `v` must be finite.
///
/// The common case, all finite, is one pass without an early exit (which the compiler
/// vectorises); the first offending index is looked for only after it fails.
pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<(), PolygonError> {
    if v.iter().fold(true, |ok, x| ok & x.is_finite()) {
        return Ok(());
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PolygonError::NotFinite { what, index }),
        None => Ok(()),
    }
}

/// `lo_i <= hi_i`, no NaN, `lo_i < +inf`, `hi_i > -inf`. Lengths must already match.
///
/// As [`check_finite`], one pass without an early exit first.
pub(crate) fn check_bounds(lo: &[f64], hi: &[f64]) -> Result<(), PolygonError> {
    // `l <= h` is false when either is NaN.
    let valid = |l: f64, h: f64| (l <= h) & (l != f64::INFINITY) & (h != f64::NEG_INFINITY);
    if lo
        .iter()
        .zip(hi)
        .fold(true, |ok, (&l, &h)| ok & valid(l, h))
    {
        return Ok(());
    }
    match lo.iter().zip(hi).position(|(&l, &h)| !valid(l, h)) {
        Some(row) => Err(PolygonError::InvalidBounds {
            row,
            lo: lo[row],
            hi: hi[row],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn strips_make_a_box_with_row_sources() {
        // 0 <= a + 1 <= 2 (a in [-1, 1]), b <= 3 from the second row, b - a >= -10.
        let rows = SerialRows {
            c: vec![1.0, 0.0, -1.0],
            d: vec![0.0, 1.0, 1.0],
            e: vec![1.0, 0.0, 0.0],
            lo: vec![0.0, f64::NEG_INFINITY, -10.0],
            hi: vec![2.0, 3.0, f64::INFINITY],
        };
        let r = rows.region(RegionBounds::DEFAULT).unwrap();
        assert_eq!(r.vertices().len(), 4);
        assert_eq!(r.b_max(), Some(3.0));
        let s = r.slice(1.0).unwrap();
        assert_eq!((s.a_min, s.a_max), (-1.0, 1.0));
        assert_eq!(
            s.at_max,
            Source::Row(Limit {
                row: 0,
                bound: Bound::Upper
            })
        );
        assert_eq!(
            s.at_min,
            Source::Row(Limit {
                row: 0,
                bound: Bound::Lower
            })
        );
    }

    /// The input checks report the first offending index, as a scan that stops there
    /// (the definition), for one bad value (NaN, an infinity, or bounds out of order) at
    /// every position of rows of every length up to 9, and none when all are valid.
    #[test]
    fn checks_report_the_first_bad_index() {
        let first_bad = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        for n in 0..10 {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for k in 0..=n {
                    let mut v: Vec<f64> = (0..n).map(|i| i as f64 - 3.5).collect();
                    let mut lo = v.clone();
                    let mut hi: Vec<f64> = v.iter().map(|x| x + 1.0).collect();
                    if k < n {
                        v[k] = bad;
                        v[n - 1 - k.min(n - 1)] = bad;
                        lo[k] = if bad == f64::NEG_INFINITY {
                            hi[k] + 1.0
                        } else {
                            bad
                        };
                        hi[n - 1] = if bad == f64::INFINITY {
                            f64::NEG_INFINITY
                        } else {
                            hi[n - 1]
                        };
                    }
                    let expected = first_bad(&v);
                    match check_finite("v", &v) {
                        Ok(()) => assert_eq!(expected, None),
                        Err(PolygonError::NotFinite { what, index }) => {
                            assert_eq!((what, Some(index)), ("v", expected));
                        }
                        Err(e) => panic!("{e}"),
                    }
                    let expected = lo.iter().zip(&hi).position(|(&l, &h)| {
                        l.is_nan()
                            || h.is_nan()
                            || l > h
                            || l == f64::INFINITY
                            || h == f64::NEG_INFINITY
                    });
                    match check_bounds(&lo, &hi) {
                        Ok(()) => assert_eq!(expected, None),
                        Err(PolygonError::InvalidBounds { row, lo: l, hi: h }) => {
                            assert_eq!(Some(row), expected);
                            assert_eq!(
                                (l.to_bits(), h.to_bits()),
                                (lo[row].to_bits(), hi[row].to_bits())
                            );
                        }
                        Err(e) => panic!("{e}"),
                    }
                }
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut rows = SerialRows {
            c: vec![1.0],
            d: vec![0.0],
            e: vec![0.0],
            lo: vec![0.0],
            hi: vec![1.0],
        };
        rows.e = vec![];
        assert!(matches!(
            rows.region(RegionBounds::DEFAULT),
            Err(PolygonError::DimensionMismatch { what: "e", .. })
        ));
        rows.e = vec![f64::NAN];
        assert!(matches!(
            rows.region(RegionBounds::DEFAULT),
            Err(PolygonError::NotFinite {
                what: "e",
                index: 0
            })
        ));
        rows.e = vec![0.0];
        rows.lo = vec![2.0];
        assert!(matches!(
            rows.region(RegionBounds::DEFAULT),
            Err(PolygonError::InvalidBounds { row: 0, .. })
        ));
        rows.lo = vec![f64::NAN];
        assert!(rows.region(RegionBounds::DEFAULT).is_err());
    }
}
