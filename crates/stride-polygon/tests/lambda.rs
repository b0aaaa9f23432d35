//! The solution family `Lambda_p(a, b) + t n` and the weighted least-squares choice of
//! `Lambda`, checked against the equations and by sampling the admissible interval.

#![allow(clippy::unwrap_used)]

mod support;

use proptest::prelude::*;
use stride_polygon::{ParallelRows, RegionBounds};
use support::{parallel_problem, Rng};

/// `max_i |(Abar x)_i - rhs_i|`.
fn residual(rows: &ParallelRows, x: &[f64], rhs: &[f64]) -> f64 {
    (0..rows.c.len())
        .map(|i| {
            let ax: f64 = (0..x.len()).map(|j| rows.abar[(i, j)] * x[j]).sum();
            (ax - rhs[i]).abs()
        })
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn family_solves_the_equations(seed in any::<u64>(), a in -3.0..3.0f64, b in 0.0..4.0f64) {
        let mut rng = Rng::new(seed);
        let rows = parallel_problem(&mut rng, 9, 6);
        let (p, n) = rows.lambda_family(a, b).unwrap();
        let rhs: Vec<f64> = (0..9).map(|i| rows.c[i] * a + rows.d[i] * b + rows.e[i]).collect();
        prop_assert!(residual(&rows, &p, &rhs) < 1e-12);
        prop_assert!(residual(&rows, &n, &[0.0; 9]) < 1e-13);
        let n_max = n.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        prop_assert!((n_max - 1.0).abs() < 1e-15);
    }

    #[test]
    fn chosen_lambda_is_admissible_and_optimal(seed in any::<u64>(), u in 0.05..0.95f64, w in prop::collection::vec(0.0..2.0f64, 10)) {
        let mut rng = Rng::new(seed);
        let rows = parallel_problem(&mut rng, 9, 6);
        let el = rows.elimination().unwrap();
        let region = el.region(RegionBounds::DEFAULT);
        // A point inside: between the mean of the vertices and the top vertex.
        let vs = region.vertices();
        let k = vs.len() as f64;
        let (ma, mb) = (vs.iter().map(|v| v.a).sum::<f64>() / k, vs.iter().map(|v| v.b).sum::<f64>() / k);
        let top = region.top().unwrap();
        let (a, b) = (ma + u * (top.a - ma), mb + u * (top.b - mb));
        let lambda = el.choose_lambda(a, b, &w).unwrap().expect("interior point is admissible");
        let rhs: Vec<f64> = (0..9).map(|i| rows.c[i] * a + rows.d[i] * b + rows.e[i]).collect();
        prop_assert!(residual(&rows, &lambda, &rhs) < 1e-12);
        for ((l, lo), hi) in lambda.iter().zip(&rows.lo).zip(&rows.hi) {
            prop_assert!(*l >= lo - 1e-12 && *l <= hi + 1e-12);
        }
        let cost = |l: &[f64]| l.iter().zip(&w).map(|(x, w)| w * x * x).sum::<f64>();
        let best = cost(&lambda);
        let (t_lo, t_hi) = el.t_interval(a, b, 0.0).unwrap();
        for k in 0..=100 {
            let t = t_lo + (t_hi - t_lo) * k as f64 / 100.0;
            prop_assert!(cost(&el.lambda(a, b, t)) >= best - 1e-12 * (1.0 + best));
        }
        // The top vertex is on the boundary: admissible up to round-off.
        let at_top = el.choose_lambda(top.a, top.b, &w).unwrap();
        prop_assert!(at_top.is_some());
        // Well above the top: not admissible.
        prop_assert!(el.choose_lambda(top.a, top.b + 0.1, &w).unwrap().is_none());
    }
}
