//! The optimizer of `stride optimize` against independent answers on the Table II robot
//! with the Example 1 pattern, at small budgets: varying the step length alone it finds
//! the sweep's refined fastest step (golden-section search on the sweep's grid) to 1 mm;
//! varying step length x `s_c` it finds the best point of a brute-force fine grid.
//! (The optimizer core on synthetic objectives with known optima: the unit tests of
//! `optimize::search` and `optimize::nelder_mead`.)

use std::path::Path;

use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_sweep::optimize::{optimize, Bound, Key, OptimizeOptions, Optimized, SearchOptions};
use stride_sweep::{
    refine_grid, solve_point, sweep, GridPoint, SweepGrid, SweepInputs, SweepPoint, SweepSolver,
};

fn example1() -> (SweepInputs, Gait) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let robot =
        Robot::from_path(&root.join("data/robots/table2.json")).unwrap_or_else(|e| panic!("{e}"));
    let gait =
        Gait::from_path(&root.join("data/gaits/example1.json")).unwrap_or_else(|e| panic!("{e}"));
    (SweepInputs::new(robot, &gait, SweepSolver::default()), gait)
}

/// Small budgets: `starts` starts sharing `budget` evaluations, three points per slice.
fn small(starts: usize, budget: usize) -> OptimizeOptions {
    OptimizeOptions {
        search: SearchOptions {
            starts,
            budget,
            ..SearchOptions::default()
        },
        slice_points: 3,
        ..OptimizeOptions::default()
    }
}

fn run(
    inputs: &SweepInputs,
    gait: &Gait,
    bounds: &[Bound],
    options: &OptimizeOptions,
) -> Optimized {
    optimize(inputs, gait, bounds, options, &|_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn varying_the_step_length_alone_finds_the_sweeps_refined_best_to_1_mm() {
    let (inputs, gait) = example1();
    // The sweep of the README: 11 step lengths from 0.30 to 0.55 m, refined.
    let grid = SweepGrid {
        step_lengths: SweepGrid::linspace(0.30, 0.55, 11),
        s_c: vec![gait.s_c],
        mu: vec![gait.mu],
    };
    let points = sweep(&inputs, &grid.points(), &|_| {});
    let refined = refine_grid(&inputs, &grid, &points);
    let reference = &refined[0].fastest;
    let bounds = [Bound {
        key: Key::StepLength,
        lo: 0.30,
        hi: 0.55,
    }];
    let result = run(&inputs, &gait, &bounds, &small(2, 60));
    let best = result
        .report
        .best
        .as_ref()
        .unwrap_or_else(|| panic!("no best gait"));
    let found = best.gait.step_length;
    assert!(
        (found - reference.step_length_m).abs() <= 1e-3,
        "optimizer {found} m, sweep {} m",
        reference.step_length_m
    );
    assert!(result.report.evaluations <= 60);
    // The paper-pattern optimum of the report is the sweep's, over the same range.
    assert_eq!(result.report.baseline.as_ref(), Some(reference));
    assert!(result
        .best
        .as_ref()
        .is_some_and(|(_, s)| s.summary.status.is_ok()));
}

#[test]
fn varying_step_length_and_s_c_finds_the_best_point_of_a_fine_grid() {
    let (inputs, gait) = example1();
    // Brute force: 1 mm x 0.005 around the optimum (11 x 5 points).
    let grid = SweepGrid {
        step_lengths: SweepGrid::linspace(0.448, 0.458, 11),
        s_c: SweepGrid::linspace(0.80, 0.82, 5),
        mu: vec![gait.mu],
    };
    let points = sweep(&inputs, &grid.points(), &|_| {});
    let top = points
        .iter()
        .filter_map(|p| p.certified_speed().map(|v| (v, p)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or_else(|| panic!("no certified grid point"));
    let bounds = [
        Bound {
            key: Key::StepLength,
            lo: 0.40,
            hi: 0.50,
        },
        Bound {
            key: Key::SC,
            lo: 0.70,
            hi: 0.90,
        },
    ];
    let result = run(&inputs, &gait, &bounds, &small(2, 160));
    let best = result
        .report
        .best
        .as_ref()
        .unwrap_or_else(|| panic!("no best gait"));
    let (d, s_c) = (best.gait.step_length, best.gait.s_c);
    assert!(
        best.speed_kmh >= top.0 - 1e-3,
        "optimizer {} km/h at ({d}, {s_c}), grid {} km/h at ({}, {})",
        best.speed_kmh,
        top.0,
        top.1.step_length_m,
        top.1.s_c
    );
    assert!((d - top.1.step_length_m).abs() <= 1e-3, "step length {d}");
    assert!((s_c - top.1.s_c).abs() <= 0.005, "s_c {s_c}");
    // The best gait solved on its own walks at the reported speed.
    let alone: SweepPoint = solve_point(
        &SweepInputs {
            pattern: best.gait.pattern,
            ..inputs.clone()
        },
        GridPoint {
            step_length: d,
            s_c,
            mu: gait.mu,
        },
    );
    assert_eq!(alone.certified_speed(), Some(best.speed_kmh));
}

#[test]
fn a_bad_request_is_a_typed_error_and_the_same_seed_the_same_answer() {
    let (inputs, gait) = example1();
    let bad = [Bound {
        key: Key::SC,
        lo: 0.5,
        hi: 1.5,
    }];
    let e = optimize(&inputs, &gait, &bad, &small(1, 4), &|_, _| {}).err();
    assert!(
        matches!(e, Some(stride_sweep::OptimizeError::OutOfRange { .. })),
        "{e:?}"
    );
    let bounds = [Bound {
        key: Key::Theta,
        lo: 0.2,
        hi: 0.35,
    }];
    let options = small(2, 12);
    let a = run(&inputs, &gait, &bounds, &options);
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
        .install(|| run(&inputs, &gait, &bounds, &options));
    assert_eq!(a.report, b.report);
    assert_eq!(a.runs, b.runs);
}
