//! The cost of `M(q)` and `h(q, qd)` at one state: the generic multibody dynamics
//! (`Model::dynamics`: composite rigid body + recursive Newton-Euler on a preallocated
//! `Data`) against the hand-written closed form of the 7-link biped
//! (`EquationsOfMotion::new`), on the Table II robot and the same random states; and the
//! same for the path coefficients `c, d, e` (`Model::path_dynamics` against
//! `PathDynamics::new`, the form the solver's hot path uses).
//!
//! Before criterion's two benchmarks, an interleaved A/B measurement: rounds of `BLOCK`
//! evaluations of each, alternating (and alternating which goes first), so both see the same
//! load; it prints the median and best time per evaluation of each, the median of the
//! per-round ratios and the ratio of the bests. Instruction counts, independent of the
//! load: `valgrind --tool=callgrind --toggle-collect='*generic_block*'` (or
//! `'*hand_written_block*'`, `'*generic_path_block*'`, `'*hand_written_path_block*'`) on
//! the bench binary with a filter that matches no criterion
//! benchmark (docs/performance.md).
//! Run with `cargo xtask bench -- dynamics` (or `cargo bench --workspace --bench dynamics`).

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use stride_dynamics::{Coords, Data, EquationsOfMotion, Model, PathDynamics, Robot};

/// Distinct states cycled through (generation is not timed).
const POOL: usize = 64;
/// Evaluations per round and variant of the interleaved measurement.
const BLOCK: usize = 4096;
/// Rounds of the interleaved measurement.
const ROUNDS: usize = 61;

fn robot() -> Robot {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    Robot::from_path(&root.join("data/robots/table2.json")).expect("robot")
}

/// Deterministic states: angles in [-1, 1], hip near (0, 0.7), rates in [-2, 2].
fn states() -> Vec<(Coords, Coords)> {
    let mut seed: u64 = 12345;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    (0..POOL)
        .map(|_| {
            let mut q = Coords::from_fn(|_, _| next());
            q[8] += 0.7;
            (q, Coords::from_fn(|_, _| 2.0 * next()))
        })
        .collect()
}

#[inline(never)]
fn generic_block(model: &Model, data: &mut Data, states: &[(Coords, Coords)], n: usize) -> f64 {
    let mut acc = 0.0;
    for k in 0..n {
        let (q, qd) = &states[k % POOL];
        model.dynamics(data, black_box(q.as_slice()), black_box(qd.as_slice()));
        acc += data.mass_matrix()[(0, 0)] + data.generalized_forces()[8];
    }
    acc
}

#[inline(never)]
fn hand_written_block(robot: &Robot, states: &[(Coords, Coords)], n: usize) -> f64 {
    let mut acc = 0.0;
    for k in 0..n {
        let (q, qd) = &states[k % POOL];
        // The whole result through black_box, so that no unused entry is optimised away.
        let eom = black_box(EquationsOfMotion::new(robot, black_box(q), black_box(qd)));
        acc += eom.mass_matrix[(0, 0)] + eom.bias()[8];
    }
    acc
}

#[inline(never)]
fn generic_path_block(
    model: &Model,
    data: &mut Data,
    states: &[(Coords, Coords)],
    n: usize,
) -> f64 {
    let mut acc = 0.0;
    for k in 0..n {
        let (q, dq) = &states[k % POOL];
        let ddq = &states[(k + 1) % POOL].1;
        model.path_dynamics(data, black_box(q.as_slice()), dq.as_slice(), ddq.as_slice());
        let (c, d, e) = data.path_terms();
        acc += c[0] + d[1] + e[8];
    }
    acc
}

#[inline(never)]
fn hand_written_path_block(robot: &Robot, states: &[(Coords, Coords)], n: usize) -> f64 {
    let mut acc = 0.0;
    for k in 0..n {
        let (q, dq) = &states[k % POOL];
        let ddq = &states[(k + 1) % POOL].1;
        let p = black_box(PathDynamics::new(robot, black_box(q), dq, ddq));
        acc += p.c[0] + p.d[1] + p.e[8];
    }
    acc
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The interleaved A/B measurement of `generic` against `hand` (each runs a block of `n`
/// evaluations), printed under `label`.
fn interleaved(
    label: &str,
    mut generic: impl FnMut(usize) -> f64,
    mut hand: impl FnMut(usize) -> f64,
) {
    let (mut tg, mut th, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let time = |f: &mut dyn FnMut(usize) -> f64| {
        let t = Instant::now();
        black_box(f(BLOCK));
        t.elapsed().as_secs_f64() / BLOCK as f64
    };
    for round in 0..ROUNDS {
        // Alternate which variant goes first.
        let (g, h) = if round % 2 == 0 {
            let g = time(&mut generic);
            (g, time(&mut hand))
        } else {
            let h = time(&mut hand);
            (time(&mut generic), h)
        };
        tg.push(g);
        th.push(h);
        ratio.push(g / h);
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "interleaved {label}, {ROUNDS} rounds of {BLOCK}: per evaluation generic {:.0} ns \
         (best {:.0}), hand-written {:.0} ns (best {:.0}); generic/hand-written: median of \
         the per-round ratios {:.2}, ratio of the bests {:.2}",
        median(tg.clone()) * 1e9,
        best(&tg) * 1e9,
        median(th.clone()) * 1e9,
        best(&th) * 1e9,
        median(ratio),
        best(&tg) / best(&th)
    );
}

fn benches(c: &mut Criterion) {
    let robot = robot();
    let model = Model::from_robot(&robot).expect("model");
    let states = states();
    let mut data = Data::new(&model);
    interleaved(
        "M+h",
        |n| generic_block(&model, &mut data, &states, n),
        |n| hand_written_block(&robot, &states, n),
    );
    interleaved(
        "path dynamics c, d, e",
        |n| generic_path_block(&model, &mut data, &states, n),
        |n| hand_written_path_block(&robot, &states, n),
    );
    let mut g = c.benchmark_group("M+h (Table II, 7 links)");
    let mut k = 0;
    g.bench_function("generic (CRBA + RNEA)", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            let (q, qd) = &states[k];
            model.dynamics(&mut data, black_box(q.as_slice()), black_box(qd.as_slice()));
            black_box(data.mass_matrix()[(0, 0)])
        })
    });
    g.bench_function("hand-written (closed form)", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            let (q, qd) = &states[k];
            black_box(EquationsOfMotion::new(&robot, black_box(q), black_box(qd)))
        })
    });
    g.finish();
    let mut p = c.benchmark_group("path dynamics c, d, e (Table II, 7 links)");
    p.bench_function("generic (3 RNEA passes)", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            let (q, qd) = &states[k];
            let (dq, ddq) = (qd.as_slice(), states[(k + 1) % POOL].1.as_slice());
            model.path_dynamics(&mut data, black_box(q.as_slice()), dq, ddq);
            black_box(data.path_terms().0[0])
        })
    });
    p.bench_function("hand-written (PathDynamics)", |b| {
        b.iter(|| {
            k = (k + 1) % POOL;
            let (q, qd) = &states[k];
            let ddq = &states[(k + 1) % POOL].1;
            black_box(PathDynamics::new(&robot, black_box(q), qd, ddq))
        })
    });
    p.finish();
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
