//! Exact elimination, the corrected subset construction and an exact LP agree on random
//! well-posed problems (docs/algorithm.md): on `b_max`, `b_min` and the slice `[a_min, a_max]` at
//! random `b`, to 1e-9 relative.

#![allow(clippy::unwrap_used)]

mod support;

use proptest::prelude::*;
use stride_polygon::SerialRows;
use stride_polygon::{Constraints, Method, Region, RegionBounds};
use support::{
    lp, parallel_problem, parallel_problem_with_null_zeros, rel, serial_problem, Goal, Rng,
};

const TOL: f64 = 1e-9;

/// Assert agreement and return the relative disagreement.
fn note(x: f64, y: f64, what: &str) -> f64 {
    let r = rel(x, y);
    assert!(r <= TOL, "{what}: {x} vs {y} (rel {r:e})");
    r
}

/// Compare `regions` (named) with the LP on `constraints` at `b_max`, `b_min` and slices at
/// the given fractions of `[b_min, b_max]`; returns the worst relative disagreement.
fn agree(constraints: &Constraints, regions: &[(&str, Region)], fractions: &[f64]) -> f64 {
    let mut worst = 0.0_f64;
    let b_max = lp(constraints, Goal::MaxB).expect("problem built feasible");
    let b_min = lp(constraints, Goal::MinB).expect("problem built feasible");
    for (name, r) in regions {
        assert!(!r.is_empty(), "{name}: empty");
        assert!(!r.touches_box(), "{name}: unbounded");
        worst = worst.max(note(r.b_max().unwrap(), b_max, &format!("{name} b_max")));
        worst = worst.max(note(r.b_min().unwrap(), b_min, &format!("{name} b_min")));
    }
    for &f in fractions {
        let b = b_min + f * (b_max - b_min);
        let a_min = lp(constraints, Goal::MinA(b)).expect("b in range");
        let a_max = lp(constraints, Goal::MaxA(b)).expect("b in range");
        for (name, r) in regions {
            let s = r
                .slice(b)
                .unwrap_or_else(|| panic!("{name}: no slice at {b}"));
            worst = worst.max(note(s.a_min, a_min, &format!("{name} a_min({b})")));
            worst = worst.max(note(s.a_max, a_max, &format!("{name} a_max({b})")));
        }
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn serial_region_matches_lp(seed in any::<u64>(), rows in 2usize..12, f in prop::collection::vec(0.0..1.0f64, 3)) {
        let mut rng = Rng::new(seed);
        let c = Constraints::Serial(serial_problem(&mut rng, rows));
        let r = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        let _ = agree(&c, &[("serial", r)], &f);
    }

    #[test]
    fn parallel_exact_and_subsets_match_lp(seed in any::<u64>(), n in 2usize..10, f in prop::collection::vec(0.0..1.0f64, 3)) {
        let mut rng = Rng::new(seed);
        let two_sided = 3 + (seed as usize % (n - 1));
        let c = Constraints::Parallel(parallel_problem(&mut rng, n, two_sided.min(n + 1)));
        let exact = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        let subsets = c.region(Method::Subsets, RegionBounds::DEFAULT).unwrap();
        // Both constructions name the constraints at the top the same way.
        let (te, ts) = (exact.top_sources(), subsets.top_sources());
        prop_assert!(te.len() == ts.len() && te.iter().all(|s| ts.contains(s)), "{te:?} vs {ts:?}");
        // The Appendix's intersection lies inside the region.
        if let Constraints::Parallel(rows) = &c {
            let inter = rows.region_by_intersection(RegionBounds::DEFAULT).unwrap();
            for v in inter.vertices() {
                prop_assert!(exact.contains(v.a, v.b, 1e-9));
            }
        }
        let _ = agree(&c, &[("exact", exact), ("subsets", subsets)], &f);
    }

    #[test]
    fn serial_with_duplicate_parallel_and_flat_rows_matches_lp(seed in any::<u64>(), f in prop::collection::vec(0.0..1.0f64, 3)) {
        let mut rng = Rng::new(seed);
        let mut p = serial_problem(&mut rng, 6);
        degenerate_copies(&mut p, &mut rng);
        let c = Constraints::Serial(p);
        let r = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        let _ = agree(&c, &[("serial (degenerate rows)", r)], &f);
    }

    #[test]
    fn parallel_with_zero_null_components_matches_lp(seed in any::<u64>(), n in 3usize..10, zeros in 1usize..4, f in prop::collection::vec(0.0..1.0f64, 3)) {
        let mut rng = Rng::new(seed);
        let c = Constraints::Parallel(parallel_problem_with_null_zeros(&mut rng, n, n + 1, zeros));
        let exact = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        let subsets = c.region(Method::Subsets, RegionBounds::DEFAULT).unwrap();
        let _ = agree(&c, &[("exact (zero null comps)", exact), ("subsets (zero null comps)", subsets)], &f);
    }
}

/// Append to `p`: an exact duplicate of row 0, row 1 scaled by 3 (bounds too), a row
/// parallel to row 0 whose upper bound is looser by 1e-13 (relative), and a row with no
/// `(a, b)` dependence whose bounds hold.
fn degenerate_copies(p: &mut SerialRows, rng: &mut Rng) {
    let copy = |p: &mut SerialRows, i: usize, k: f64, shift: f64| {
        p.c.push(k * p.c[i]);
        p.d.push(k * p.d[i]);
        p.e.push(k * p.e[i]);
        let (lo, hi) = (k * p.lo[i], k * p.hi[i]);
        p.lo.push(lo);
        p.hi.push(hi + shift * (1.0 + hi.abs()));
    };
    copy(p, 0, 1.0, 0.0);
    copy(p, 1, 3.0, 0.0);
    copy(p, 0, 1.0, 1e-13);
    let e = rng.uniform(-1.0, 1.0);
    p.c.push(0.0);
    p.d.push(0.0);
    p.e.push(e);
    p.lo.push(e - 0.5);
    p.hi.push(e + 0.5);
}

/// A fixed sweep of the biped's shapes (serial 10 rows; parallel `n = 9`, `m = 10` with 6
/// two-sided and 4 one-sided limits), reporting the worst disagreement (`--nocapture`).
#[test]
fn biped_shapes_fixed_seeds_worst_disagreement() {
    let fractions = [0.0, 0.13, 0.5, 0.87, 1.0];
    let (mut serial, mut exact, mut subsets) = (0.0_f64, 0.0_f64, 0.0_f64);
    for seed in 0..150 {
        let mut rng = Rng::new(seed);
        let c = Constraints::Serial(support::biped_like_serial(&mut rng));
        let r = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        serial = serial.max(agree(&c, &[("serial", r)], &fractions));
        let c = Constraints::Parallel(support::biped_like_parallel(&mut rng));
        let e = c.region(Method::Exact, RegionBounds::DEFAULT).unwrap();
        let s = c.region(Method::Subsets, RegionBounds::DEFAULT).unwrap();
        exact = exact.max(agree(&c, &[("exact", e)], &fractions));
        subsets = subsets.max(agree(&c, &[("subsets", s)], &fractions));
    }
    eprintln!(
        "worst relative disagreement with the LP over 150 seeds: serial {serial:e}, \
         exact {exact:e}, subsets {subsets:e}"
    );
}

/// The Appendix's reading (intersection of the subset polygons) against the truth on the
/// biped's shape: always inside the region and strictly smaller on every one of 200 fixed
/// seeds (usually empty).
#[test]
fn appendix_intersection_is_strictly_smaller() {
    let mut empty = 0;
    for seed in 0..200 {
        let mut rng = Rng::new(seed);
        let rows = support::biped_like_parallel(&mut rng);
        let truth = rows.region_exact(RegionBounds::DEFAULT).unwrap();
        let inter = rows.region_by_intersection(RegionBounds::DEFAULT).unwrap();
        let b_truth = truth.b_max().unwrap();
        match inter.b_max() {
            None => empty += 1,
            Some(b) => {
                assert!(inter
                    .vertices()
                    .iter()
                    .all(|v| truth.contains(v.a, v.b, 1e-9)));
                assert!(b < b_truth - 1e-6, "seed {seed}: {b} vs {b_truth}");
            }
        }
    }
    eprintln!("Appendix intersection empty in {empty} of 200 cases");
}
