//! The NI and reachability solvers on a cheap synthetic field with tangent points, corners
//! and a jump (the problem of the convergence test). Region evaluations of the synthetic
//! field cost well under a microsecond, so the times are the solvers' own overhead; the
//! evaluation count, printed once, gives the cost on a field with expensive regions
//! (evaluations x cost per region). Run with
//! `cargo bench -p stride-phase -- --noplot --warm-up-time 1 --measurement-time 3`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use stride_phase::{solve, solve_reachability, Boundary, NiOptions, ReachOptions};

fn solvers(c: &mut Criterion) {
    let field = common::synthetic::fixed().field();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    for step in [4.0e-3, 2.0e-3, 1.0e-3] {
        let before = field.evaluations();
        let plane = solve(&field, &NiOptions::default().with_step(step)).expect("solve");
        println!(
            "NI step {step:e}: {} region evaluations, {} NFB samples, T = {:.9}",
            field.evaluations() - before,
            plane.nfb.len(),
            plane.outcome.feasible().map_or(f64::NAN, |s| s.step_time)
        );
    }
    let mut g = c.benchmark_group("synthetic");
    g.bench_function("1000 region evaluations (the field's own cost)", |b| {
        b.iter(|| {
            (0..1000)
                .map(|i| {
                    stride_phase::RegionField::region(
                        &field,
                        i as f64 / 1000.0,
                        stride_polygon::Side::Before,
                        stride_polygon::RegionBounds::DEFAULT,
                    )
                })
                .filter(|r| r.as_ref().is_ok_and(|r| !r.is_empty()))
                .count()
        })
    });
    for step in [4.0e-3, 2.0e-3] {
        let opts = NiOptions::default().with_step(step);
        g.bench_function(format!("NI solve, step {step:e}, 1 thread"), |b| {
            b.iter(|| one.install(|| solve(&field, &opts)))
        });
    }
    g.bench_function("NI solve, step 2e-3, rayon", |b| {
        b.iter(|| solve(&field, &NiOptions::default()))
    });
    let rest = NiOptions::default().with_boundary(Boundary::RestToRest);
    g.bench_function("NI solve rest to rest, step 2e-3, 1 thread", |b| {
        b.iter(|| one.install(|| solve(&field, &rest)))
    });
    for intervals in [2000, 4000] {
        let opts = ReachOptions::default()
            .with_intervals(intervals)
            .with_boundary(Boundary::Periodic);
        g.bench_function(
            format!("reachability periodic, N = {intervals}, 1 thread"),
            |b| b.iter(|| one.install(|| solve_reachability(&field, &opts))),
        );
    }
    g.finish();
}

criterion_group!(benches, solvers);
criterion_main!(benches);
