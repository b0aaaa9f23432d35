//! Benchmarks on the paper's Example 1: the uncertified solve (`solve_uncertified`: NI solver,
//! trajectory and exact check, the figure compared with toppra by `cargo xtask bench`), the
//! certified `solve_step`, each solver, the NFB construction
//! (exact elimination against the subset polygons, sequential against `rayon`), and no
//! sweep (stride-sweep's benchmark), and the generic tree pipeline against the hand-written
//! model. Run with `cargo xtask bench` (criterion without plots).

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use stride_biped::{solve_step, solve_uncertified, BipedField, SolveOptions, Step, TreeStep};
use stride_dynamics::Robot;
use stride_gait::{Gait, GaitSpec};
use stride_phase::{solve, solve_reachability, NiOptions, ReachOptions};
use stride_polygon::{sample_grid, sample_regions, Method, RegionBounds};

fn inputs() -> (Robot, Gait) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    (
        Robot::from_path(&root.join("data/robots/table2.json")).expect("robot"),
        Gait::from_path(&root.join("data/gaits/example1.json")).expect("gait"),
    )
}

fn solves(c: &mut Criterion) {
    let (robot, gait) = inputs();
    let step = Step::new(robot, gait).expect("step");
    let field = BipedField::new(&step);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut g = c.benchmark_group("example1");
    g.sample_size(20);
    g.bench_function(
        "solve_uncertified (NI + trajectory + exact check), 1 thread",
        |b| b.iter(|| one.install(|| solve_uncertified(&step, &NiOptions::default()))),
    );
    g.bench_function("solve_step (certified), 1 thread", |b| {
        b.iter(|| one.install(|| solve_step(&step, &SolveOptions::default())))
    });
    g.bench_function("solve_step (certified), 2 threads", |b| {
        b.iter(|| solve_step(&step, &SolveOptions::default()))
    });
    g.bench_function("NI solver only, 1 thread", |b| {
        b.iter(|| one.install(|| solve(&field, &NiOptions::default())))
    });
    g.bench_function("reachability solver (2000 intervals), 1 thread", |b| {
        b.iter(|| one.install(|| solve_reachability(&field, &ReachOptions::default())))
    });
    g.finish();
}

fn nfbs(c: &mut Criterion) {
    let (robot, gait) = inputs();
    let step = Step::new(robot, gait).expect("step");
    let s_c = step.pattern().s_c();
    let mut g = c.benchmark_group("nfb_example1");
    g.sample_size(15);
    for n in [250usize, 1000, 4000] {
        let samples = sample_grid(n, &[s_c]);
        for (method, name) in [(Method::Exact, "exact"), (Method::Subsets, "subsets")] {
            for parallel in [false, true] {
                let id = format!("{name}/{}", if parallel { "rayon" } else { "sequential" });
                g.bench_with_input(BenchmarkId::new(id, n), &samples, |b, samples| {
                    b.iter(|| {
                        sample_regions(
                            samples,
                            |s, side| step.constraints(s, side),
                            method,
                            RegionBounds::default(),
                            parallel,
                        )
                    })
                });
            }
        }
    }
    g.finish();
}

/// The generic tree pipeline against the hand-written 7-link model on the same knot gait
/// (`example1_knots.json`): the NI solver through each field, and 1000 region evaluations.
fn tree(c: &mut Criterion) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let (robot, _) = inputs();
    let spec = GaitSpec::from_path(&root.join("data/gaits/example1_knots.json")).expect("gait");
    let hand = Step::from_spec(robot, spec).expect("step");
    let hand_field = BipedField::new(&hand);
    let tree = TreeStep::read(
        &root.join("data/robots/table2_tree.json"),
        &root.join("data/gaits/example1_knots.json"),
    )
    .expect("tree step");
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let samples = sample_grid(1000, &[0.8]);
    let mut g = c.benchmark_group("example1_knots");
    g.sample_size(10);
    g.bench_function("NI solver, hand-written 7-link model, 1 thread", |b| {
        b.iter(|| one.install(|| solve(&hand_field, &NiOptions::default())))
    });
    g.bench_function("NI solver, generic tree model, 1 thread", |b| {
        b.iter(|| one.install(|| solve(&tree, &NiOptions::default())))
    });
    g.bench_function("1000 regions, hand-written 7-link model", |b| {
        b.iter(|| {
            samples
                .iter()
                .map(|&(s, side)| hand.region(s, side).map(|r| r.vertices().len()))
                .collect::<Vec<_>>()
        })
    });
    g.bench_function("1000 regions, generic tree model", |b| {
        b.iter(|| {
            samples
                .iter()
                .map(|&(s, side)| {
                    tree.region_within(s, side, RegionBounds::default())
                        .map(|r| r.vertices().len())
                })
                .collect::<Vec<_>>()
        })
    });
    g.finish();
}

criterion_group!(benches, solves, nfbs, tree);
criterion_main!(benches);
