//! NFB construction (Step 1, docs/algorithm.md) on synthetic rows of the biped's shape: serial 10
//! rows (single support), parallel `n = 9`, `m = 10` with 6 two-sided and 4 one-sided limits
//! (double support). Exact elimination vs the paper's subsets vs an LP, sequential vs rayon,
//! on 250, 1000 and 4000 samples.
//!
//! Run: `cargo bench -p stride-polygon -- --noplot --warm-up-time 1 --measurement-time 3`.

#![allow(clippy::unwrap_used)]

#[path = "../tests/support/mod.rs"]
mod support;

use std::convert::Infallible;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use stride_polygon::{sample_grid, sample_regions, Constraints, Method, RegionBounds, Side};
use support::{biped_like_parallel, biped_like_serial, lp, Goal, Rng};

/// Distinct problems cycled through by the samples (data generation is not timed).
const POOL: usize = 97;

fn pool(parallel: bool) -> Vec<Constraints> {
    let mut rng = Rng::new(7);
    (0..POOL)
        .map(|_| {
            if parallel {
                Constraints::Parallel(biped_like_parallel(&mut rng))
            } else {
                Constraints::Serial(biped_like_serial(&mut rng))
            }
        })
        .collect()
}

/// The sample function: problem `i mod POOL` for the `i`-th grid point; with `mixed`, serial
/// rows before `s_c = 0.8` and parallel rows after (as in Example 1).
fn pick<'a>(
    serial: &'a [Constraints],
    parallel: &'a [Constraints],
    mixed: bool,
    n: usize,
) -> impl Fn(f64, Side) -> Result<&'a Constraints, Infallible> + Sync + 'a {
    move |s, side| {
        let i = (s * n as f64).round() as usize % POOL;
        let dsp = !mixed || s > 0.8 || (s == 0.8 && side == Side::After);
        Ok(if dsp { &parallel[i] } else { &serial[i] })
    }
}

fn single_region(c: &mut Criterion) {
    let serial = pool(false);
    let parallel = pool(true);
    let mut g = c.benchmark_group("region");
    let mut k = 0;
    g.bench_function("serial", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            black_box(
                serial[k]
                    .region(Method::Exact, RegionBounds::DEFAULT)
                    .unwrap(),
            )
        })
    });
    for (name, method) in [
        ("parallel_exact", Method::Exact),
        ("parallel_subsets", Method::Subsets),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % POOL;
                black_box(parallel[k].region(method, RegionBounds::DEFAULT).unwrap())
            })
        });
    }
    g.bench_function("parallel_factor", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            match &parallel[k] {
                Constraints::Parallel(p) => black_box(p.elimination().unwrap()),
                Constraints::Serial(_) => unreachable!("pool(true) is parallel"),
            }
        })
    });
    g.bench_function("parallel_lp_b_max", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            black_box(lp(&parallel[k], Goal::MaxB))
        })
    });
    g.finish();
}

fn nfb_grid(c: &mut Criterion) {
    let serial = pool(false);
    let parallel = pool(true);
    for (label, mixed) in [("nfb_dsp", false), ("nfb_mixed", true)] {
        let mut g = c.benchmark_group(label);
        g.sample_size(20);
        for n in [250usize, 1000, 4000] {
            let samples = sample_grid(n - 1, &[0.8]);
            let f = pick(&serial, &parallel, mixed, n - 1);
            for (name, method) in [("exact", Method::Exact), ("subsets", Method::Subsets)] {
                for (mode, par) in [("seq", false), ("rayon", true)] {
                    g.bench_with_input(
                        BenchmarkId::new(format!("{name}_{mode}"), n),
                        &n,
                        |b, _| {
                            b.iter(|| {
                                black_box(
                                    sample_regions(
                                        &samples,
                                        &f,
                                        method,
                                        RegionBounds::DEFAULT,
                                        par,
                                    )
                                    .unwrap(),
                                )
                            })
                        },
                    );
                }
            }
        }
        g.finish();
    }
}

/// The NFB by LP, for scale: per sample `b_max`, `b_min` and `[a_min, a_max]` at `b_max`.
fn nfb_lp(c: &mut Criterion) {
    let serial = pool(false);
    let parallel = pool(true);
    let mut g = c.benchmark_group("nfb_dsp");
    g.sample_size(10);
    let n = 250;
    let samples = sample_grid(n - 1, &[0.8]);
    let f = pick(&serial, &parallel, false, n - 1);
    g.bench_with_input(BenchmarkId::new("lp_seq", n), &n, |b, _| {
        b.iter(|| {
            for &(s, side) in &samples {
                let Ok(c) = f(s, side);
                let top = lp(c, Goal::MaxB).unwrap();
                black_box((
                    top,
                    lp(c, Goal::MinB),
                    lp(c, Goal::MinA(top)),
                    lp(c, Goal::MaxA(top)),
                ));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, single_region, nfb_grid, nfb_lp);
criterion_main!(benches);
