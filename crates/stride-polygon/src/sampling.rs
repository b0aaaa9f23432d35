//! Regions on a grid of path samples (Step 1 of the phase-plane method, docs/algorithm.md):
//! at each sample the region and its band of admissible speeds, the non-feasible boundary
//! (NFB) `b_max(s)` and the lower boundary `b_min(s)`, each sample's region built
//! independently (in parallel with `rayon`, or sequentially, with identical results).

use rayon::prelude::*;
use thiserror::Error;

use crate::bounds::RegionBounds;
use crate::constraints::{IntoRegion, Method};
use crate::error::PolygonError;
use crate::region::{Region, Source, CLIP_TOL};
use crate::side::Side;

/// Grid points closer than this to a breakpoint are replaced by its two one-sided samples.
pub const BREAKPOINT_MERGE: f64 = 1.0e-12;

/// The admissible speeds at one sample: `b = sdot^2` in `[b_min, b_max]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// `b_max = sdot_max^2`: the NFB.
    pub b_max: f64,
    /// `b_min`: the lowest admissible `b` (positive where low speeds are inadmissible).
    pub b_min: f64,
    /// `a*`, the admissible `sddot` at `b_max` ([`Region::a_at_b_max`]).
    pub a_star: f64,
    /// The constraints saturated at the top ([`Region::top_sources`]).
    pub top_sources: Vec<Source>,
    /// Whether the region reaches the artificial bounding box (truly unbounded there).
    pub unbounded: bool,
}

/// The region and its band of admissible speeds at one path sample.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionSample {
    /// Path parameter.
    pub s: f64,
    /// Which one-sided limit (matters at breakpoints only).
    pub side: Side,
    /// The band of admissible speeds; `None` when the region is empty (no admissible motion).
    pub band: Option<Band>,
    /// The region itself, for slices `[a_min(b), a_max(b)]` at this sample.
    pub region: Region,
}

/// The regions on a grid: one [`RegionSample`] per requested sample, in the same order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RegionSamples {
    /// The samples.
    pub samples: Vec<RegionSample>,
}

impl RegionSamples {
    /// The first sample (in grid order) whose region is empty.
    pub fn first_empty(&self) -> Option<&RegionSample> {
        self.samples.iter().find(|p| p.band.is_none())
    }
}

/// Why the regions on a grid could not be built.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SampleError<E: std::error::Error + 'static> {
    /// The sample function failed.
    #[error("sample s = {s} ({side:?}): {source}")]
    Sample {
        /// Path parameter.
        s: f64,
        /// Side.
        side: Side,
        /// The error returned by the sample function.
        source: E,
    },
    /// The constraints returned for a sample were malformed.
    #[error("region at s = {s} ({side:?}): {source}")]
    Region {
        /// Path parameter.
        s: f64,
        /// Side.
        side: Side,
        /// The construction error.
        source: PolygonError,
    },
}

/// The band of one region (`None` if empty): [`Region::b_max`], [`Region::b_min`],
/// [`Region::a_at_b_max`], [`Region::top_sources`] and [`Region::touches_box`]: the heights
/// and the slice at the top in two passes over the vertices, with the same results.
pub fn band(region: &Region) -> Option<Band> {
    let vertices = region.vertices();
    let first = vertices.first()?;
    let (b_min, b_max) = vertices[1..]
        .iter()
        .fold((first.b, first.b), |(lo, hi), v| (lo.min(v.b), hi.max(v.b)));
    // `Region::slice` is `None` for a non-finite height, hence `a_at_b_max` too.
    if !b_max.is_finite() {
        return None;
    }
    // At b = b_max no edge crosses strictly inside, so the slice there is spanned by the
    // vertices within the tolerance of the top (Region::slice).
    let tol = CLIP_TOL * (1.0 + b_max.abs());
    let (mut a_min, mut a_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut unbounded = false;
    for p in vertices {
        if (p.b - b_max).abs() <= tol {
            a_min = a_min.min(p.a);
            a_max = a_max.max(p.a);
        }
        unbounded |= p.outgoing == Source::BoundingBox;
    }
    let top_sources = region.top_sources();
    Some(Band {
        b_max,
        b_min,
        a_star: 0.5 * (a_min + a_max),
        top_sources,
        unbounded,
    })
}

/// Builds the region and its band at every one of `samples`: `f(s, side)` gives the constraints (or region) there, turned
/// into a region with `method` within `bounds`. With `parallel` the samples are processed by `rayon` and
/// collected in order; the result is bitwise identical to the sequential one, because every
/// sample is computed by the same code independently of the others. On failure the error of
/// the first failing sample in grid order is returned.
pub fn sample_regions<R, E, F>(
    samples: &[(f64, Side)],
    f: F,
    method: Method,
    bounds: RegionBounds,
    parallel: bool,
) -> Result<RegionSamples, SampleError<E>>
where
    R: IntoRegion,
    E: std::error::Error + Send + 'static,
    F: Fn(f64, Side) -> Result<R, E> + Sync,
{
    let one = |&(s, side): &(f64, Side)| -> Result<RegionSample, SampleError<E>> {
        let region = f(s, side)
            .map_err(|source| SampleError::Sample { s, side, source })?
            .into_region(method, bounds)
            .map_err(|source| SampleError::Region { s, side, source })?;
        Ok(RegionSample {
            s,
            side,
            band: band(&region),
            region,
        })
    };
    let results: Vec<Result<RegionSample, SampleError<E>>> = if parallel {
        samples.par_iter().map(one).collect()
    } else {
        samples.iter().map(one).collect()
    };
    Ok(RegionSamples {
        samples: results.into_iter().collect::<Result<_, _>>()?,
    })
}

/// An even grid on `[0, 1]`: `s_i = i / intervals`, `i = 0..=intervals` (at least one
/// interval), each with `Side::Before` (irrelevant away from breakpoints), plus both one-sided
/// samples `(s_k, Before)` and `(s_k, After)` at every breakpoint `s_k` strictly inside
/// `(0, 1)`; a grid point within [`BREAKPOINT_MERGE`] of a breakpoint is replaced by the pair.
/// Sorted by `s`, then `Before` before `After`. Non-finite breakpoints are ignored.
pub fn sample_grid(intervals: usize, breakpoints: &[f64]) -> Vec<(f64, Side)> {
    let intervals = intervals.max(1);
    let inner: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| b > 0.0 && b < 1.0)
        .collect();
    let near_break = |s: f64| inner.iter().any(|&b| (s - b).abs() <= BREAKPOINT_MERGE);
    let mut out: Vec<(f64, Side)> = (0..=intervals)
        .map(|i| i as f64 / intervals as f64)
        .filter(|&s| !near_break(s))
        .map(|s| (s, Side::Before))
        .collect();
    for &b in &inner {
        out.push((b, Side::Before));
        out.push((b, Side::After));
    }
    out.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
    out.dedup();
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::region::{Bound, HalfPlane, Limit};
    use crate::test_support::{Lcg, BOUNDS};

    /// The fused band against the region's own methods, on random polygons, some with a
    /// horizontal top edge, some unbounded, some empty.
    #[test]
    fn band_equals_the_region_methods() {
        let mut rng = Lcg(17);
        let mut flat = 0;
        for case in 0..2000 {
            let k = 1 + case % 7;
            let half_planes: Vec<HalfPlane> = (0..k)
                .map(|row| {
                    let flat_top = row == 0 && case % 3 == 0;
                    HalfPlane {
                        alpha: if flat_top { 0.0 } else { rng.next() },
                        beta: if flat_top { 1.0 } else { rng.next() },
                        gamma: 2.0 * rng.next() + 1.0,
                        source: Source::Row(Limit {
                            row,
                            bound: Bound::Upper,
                        }),
                    }
                })
                .collect();
            let region = Region::from_half_planes(&half_planes, BOUNDS);
            let expected = (|| {
                Some(Band {
                    b_max: region.b_max()?,
                    b_min: region.b_min()?,
                    a_star: region.a_at_b_max()?,
                    top_sources: region.top_sources(),
                    unbounded: region.touches_box(),
                })
            })();
            let got = band(&region);
            assert_eq!(got, expected, "case {case}: {region:?}");
            if got.is_some_and(|b| b.top_sources.len() == 1) {
                flat += 1;
            }
        }
        assert!(flat > 100, "only {flat} horizontal tops");
    }
}
