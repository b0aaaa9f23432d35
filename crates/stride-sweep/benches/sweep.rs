//! Benchmark of the default 11-point sweep of the paper's Example 1 (step lengths 0.30 to
//! 0.55 m) on 1 and 2 threads. Run with `cargo xtask bench` (criterion without plots).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_sweep::{sweep, GridPoint, SweepGrid, SweepInputs, SweepSolver};

fn inputs() -> (Robot, Gait) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    (
        Robot::from_path(&root.join("data/robots/table2.json")).expect("robot"),
        Gait::from_path(&root.join("data/gaits/example1.json")).expect("gait"),
    )
}

fn sweeps(c: &mut Criterion) {
    let (robot, gait) = inputs();
    let points: Vec<GridPoint> = SweepGrid::linspace(0.30, 0.55, 11)
        .into_iter()
        .map(|step_length| GridPoint {
            step_length,
            s_c: gait.s_c,
            mu: gait.mu,
        })
        .collect();
    let inputs = SweepInputs::new(robot, &gait, SweepSolver::default());
    let mut g = c.benchmark_group("sweep_11");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        g.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| pool.install(|| sweep(&inputs, &points, &|_| {})))
        });
    }
    g.finish();
}

criterion_group!(benches, sweeps);
criterion_main!(benches);
