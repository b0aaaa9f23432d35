//! The NFB on a grid: parallel and sequential construction give bitwise identical results;
//! the grid has both one-sided samples at breakpoints; failures name the sample.

#![allow(clippy::unwrap_used)]

mod support;

use std::convert::Infallible;

use stride_polygon::{
    sample_grid, sample_regions, Constraints, Method, RegionBounds, RegionSamples, SampleError,
    SerialRows, Side,
};
use support::{biped_like_parallel, biped_like_serial, Rng};

/// A synthetic path: serial rows before `s_c = 0.8` (and at `0.8-`), parallel after, each
/// sample's data drawn from a generator seeded by the bits of `s` and the side.
fn sample(s: f64, side: Side) -> Constraints {
    let mut rng = Rng::new(s.to_bits() ^ (side as u64) << 63);
    if s < 0.8 || (s == 0.8 && side == Side::Before) {
        Constraints::Serial(biped_like_serial(&mut rng))
    } else {
        Constraints::Parallel(biped_like_parallel(&mut rng))
    }
}

/// Every `f64` of the NFB, as bits, for an exact comparison.
fn bits(nfb: &RegionSamples) -> Vec<u64> {
    let mut out = Vec::new();
    for p in &nfb.samples {
        out.push(p.s.to_bits());
        out.push(p.side as u64);
        if let Some(band) = &p.band {
            out.extend([band.b_max, band.b_min, band.a_star].map(f64::to_bits));
            out.push(band.top_sources.len() as u64);
        }
        for v in p.region.vertices() {
            out.extend([v.a.to_bits(), v.b.to_bits()]);
        }
    }
    out
}

#[test]
fn parallel_and_sequential_are_bitwise_identical() {
    let samples = sample_grid(300, &[0.8]);
    for method in [Method::Exact, Method::Subsets] {
        let f = |s, side| Ok::<_, Infallible>(sample(s, side));
        let seq = sample_regions(&samples, f, method, RegionBounds::DEFAULT, false).unwrap();
        let par = sample_regions(&samples, f, method, RegionBounds::DEFAULT, true).unwrap();
        assert_eq!(seq.samples.len(), samples.len());
        assert_eq!(bits(&seq), bits(&par), "{method:?}");
        assert_eq!(seq, par);
        for (p, &(s, side)) in seq.samples.iter().zip(&samples) {
            assert_eq!((p.s, p.side), (s, side));
            let band = p.band.as_ref().expect("generated feasible");
            assert_eq!(Some(band.b_max), p.region.b_max());
            assert!(band.b_min <= band.b_max && !band.top_sources.is_empty());
        }
    }
}

#[test]
fn grid_has_both_sides_at_breakpoints() {
    let g = sample_grid(10, &[0.8, 0.35, 2.0, f64::NAN]);
    // 11 points, 0.8 replaced by its pair, 0.35 added as a pair; 2.0 and NaN ignored.
    assert_eq!(g.len(), 14);
    assert_eq!(g[0], (0.0, Side::Before));
    assert_eq!(*g.last().unwrap(), (1.0, Side::Before));
    let at = |s: f64| {
        g.iter()
            .filter(|p| p.0 == s)
            .map(|p| p.1)
            .collect::<Vec<_>>()
    };
    assert_eq!(at(0.8), vec![Side::Before, Side::After]);
    assert_eq!(at(0.35), vec![Side::Before, Side::After]);
    assert!(g.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(sample_grid(0, &[]).len(), 2);
}

#[derive(Debug, thiserror::Error)]
#[error("no model at {0}")]
struct NoModel(f64);

#[test]
fn errors_name_the_first_failing_sample() {
    let samples = sample_grid(20, &[]);
    let f = |s: f64, side| {
        if s > 0.5 {
            Err(NoModel(s))
        } else {
            Ok(sample(s, side))
        }
    };
    for parallel in [false, true] {
        match sample_regions(&samples, f, Method::Exact, RegionBounds::DEFAULT, parallel) {
            Err(SampleError::Sample { s, source, .. }) => {
                assert_eq!(s, 0.55);
                assert_eq!(source.0, 0.55);
            }
            other => panic!("expected a sample error, got {other:?}"),
        }
    }
    let bad = |_: f64, _| {
        Ok::<_, Infallible>(SerialRows {
            c: vec![1.0],
            ..SerialRows::default()
        })
    };
    assert!(matches!(
        sample_regions(&samples, bad, Method::Exact, RegionBounds::DEFAULT, true),
        Err(SampleError::Region { s, .. }) if s == 0.0
    ));
}

#[test]
fn empty_regions_are_marked_not_errors() {
    // Feasible for s < 0.5 (b <= 1 - s), empty after (b <= -1).
    let f = |s: f64, _| {
        let hi = if s < 0.5 { 1.0 - s } else { -1.0 };
        Ok::<_, Infallible>(
            SerialRows {
                c: vec![0.0, 1.0],
                d: vec![1.0, 0.0],
                e: vec![0.0, 0.0],
                lo: vec![f64::NEG_INFINITY, -1.0],
                hi: vec![hi, 1.0],
            }
            .region(RegionBounds::DEFAULT)
            .unwrap(),
        )
    };
    let out = sample_regions(
        &sample_grid(10, &[]),
        f,
        Method::Subsets,
        RegionBounds::DEFAULT,
        true,
    )
    .unwrap();
    assert_eq!(out.first_empty().map(|p| p.s), Some(0.5));
    let b = out.samples[3].band.as_ref().unwrap();
    assert!((b.b_max - 0.7).abs() < 1e-15 && b.b_min == 0.0);
}
