//! The paper's examples solved end to end, against the independent implementation in
//! docs/validation.md (Pinocchio dynamics, exact LP regions, a reachability solver, converged to
//! 1e-4 s) and between this crate's two solvers.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::{solve_step, BipedField, SolveOptions, Status, Step, Summary};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_phase::{solve_reachability, Outcome, ReachOptions};
use stride_polygon::{Method, RegionBounds, Side};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn step(robot: &str, gait: &str) -> Step {
    let robot = Robot::from_path(&root().join(robot)).unwrap();
    let gait = Gait::from_path(&root().join(gait)).unwrap();
    Step::new(robot, gait).unwrap()
}

fn summary(step: &Step) -> Summary {
    let sol = solve_step(step, &SolveOptions::default()).unwrap();
    assert_eq!(
        sol.summary.status,
        Status::Ok,
        "{:?}",
        sol.summary.infeasible
    );
    sol.summary
}

/// Whether a critical point lies within 0.01 in `s` of each of the paper's `expected`.
fn has_critical_points_near(s: &Summary, expected: &[f64]) -> Result<(), String> {
    for &e in expected {
        if !s.critical_points.iter().any(|c| (c.s - e).abs() < 0.01) {
            return Err(format!(
                "no critical point near {e}: {:?}",
                s.critical_points
            ));
        }
    }
    Ok(())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// The bar (docs/validation.md) is agreement "to a fraction of a per cent" with the independent
// figures, which are themselves converged to 1e-4 s (0.02 % of T): 0.2 % on the step time
// and 0.5 % on the boundary speeds (which sit where the switching curve meets s = 0 and 1,
// a single point and so more sensitive than the integral).

#[test]
fn example1_matches_the_independent_implementation() {
    let s = summary(&step("data/robots/table2.json", "data/gaits/example1.json"));
    let t = s.step_time_s.unwrap();
    assert!(rel(t, 0.5925) < 2e-3, "T = {t}");
    assert!(rel(s.speed_kmh.unwrap(), 2.734) < 2e-3);
    assert!(
        rel(s.sdot_i_max.unwrap(), 2.066) < 5e-3,
        "{:?}",
        s.sdot_i_max
    );
    assert!(
        rel(s.sdot_f_max.unwrap(), 3.027) < 5e-3,
        "{:?}",
        s.sdot_f_max
    );
    // Periodic: starts and ends at min(sdot_i_max, sdot_f_max).
    assert_eq!(s.sdot_start, s.sdot_end);
    let v = s.sdot_i_max.unwrap().min(s.sdot_f_max.unwrap());
    assert!(rel(s.sdot_start.unwrap(), v) < 1e-9);
    // The paper's two switches: near C1 = (0.075, 1.599) and S2' = (0.396, 1.575).
    assert_eq!(s.switch_points.len(), 2, "{:?}", s.switch_points);
    assert!((s.switch_points[0].s - 0.075).abs() < 0.01);
    assert!((s.switch_points[1].s - 0.396).abs() < 0.02);
    // Five of the paper's six critical points (0.829 appears only with the foot's centre of
    // mass at the sole, docs/validation.md); 0.559 is a corner of the NFB here.
    has_critical_points_near(&s, &[0.075, 0.559, 0.665, 0.841, 0.968]).unwrap();
    let m = s.max_violation.unwrap();
    assert!(m.equations_of_motion < 1e-9, "{m:?}");
    assert!(m.inequalities < 1e-6, "{m:?}");
}

#[test]
fn example1_with_the_foot_mass_at_the_sole() {
    let s = summary(&step(
        "data/robots/table2_sole_com.json",
        "data/gaits/example1.json",
    ));
    assert!(
        rel(s.step_time_s.unwrap(), 0.5951) < 2e-3,
        "{:?}",
        s.step_time_s
    );
    assert!(
        rel(s.sdot_i_max.unwrap(), 2.025) < 5e-3,
        "{:?}",
        s.sdot_i_max
    );
    assert!(
        rel(s.sdot_f_max.unwrap(), 3.061) < 5e-3,
        "{:?}",
        s.sdot_f_max
    );
}

#[test]
fn example2_matches_the_independent_implementation() {
    let s = summary(&step("data/robots/table3.json", "data/gaits/example2.json"));
    assert!(rel(s.speed_kmh.unwrap(), 6.01) < 2e-3, "{:?}", s.speed_kmh);
    assert!(
        rel(s.sdot_start.unwrap(), 2.994) < 5e-3,
        "{:?}",
        s.sdot_start
    );
}

#[test]
fn the_two_solvers_agree_on_both_examples() {
    for (robot, gait) in [
        ("data/robots/table2.json", "data/gaits/example1.json"),
        (
            "data/robots/table2_sole_com.json",
            "data/gaits/example1.json",
        ),
        ("data/robots/table3.json", "data/gaits/example2.json"),
    ] {
        let st = step(robot, gait);
        let ni = summary(&st).step_time_s.unwrap();
        let field = BipedField::new(&st);
        let Outcome::Feasible(r) = solve_reachability(&field, &ReachOptions::default()).unwrap()
        else {
            panic!("reachability found no step for {robot}");
        };
        assert!(
            rel(r.step_time, ni) < 2e-3,
            "{robot}: NI {ni}, reachability {}",
            r.step_time
        );
    }
}

#[test]
fn halving_the_step_changes_the_step_time_by_less_than_0_05_percent() {
    let st = step("data/robots/table2.json", "data/gaits/example1.json");
    let mut o = SolveOptions::default();
    let coarse = solve_step(&st, &o).unwrap().summary.step_time_s.unwrap();
    o.ni.step /= 2.0;
    let fine = solve_step(&st, &o).unwrap().summary.step_time_s.unwrap();
    assert!(rel(coarse, fine) < 5e-4, "{coarse} vs {fine}");
}

#[test]
fn subsets_and_exact_elimination_give_the_same_step() {
    let exact = step("data/robots/table2.json", "data/gaits/example1.json");
    let subsets = exact.clone().with_method(Method::Subsets);
    let a = summary(&exact).step_time_s.unwrap();
    let b = summary(&subsets).step_time_s.unwrap();
    assert!(rel(a, b) < 1e-6, "{a} vs {b}");
    // And the regions agree at DSP samples.
    for s in [0.81, 0.85, 0.9, 0.95, 1.0] {
        let ra = exact.region(s, Side::After).unwrap();
        let rb = subsets.region(s, Side::After).unwrap();
        assert!(
            rel(ra.b_max().unwrap(), rb.b_max().unwrap()) < 1e-9,
            "s = {s}"
        );
    }
}

#[test]
fn the_appendix_intersection_is_strictly_smaller_than_the_true_dsp_region() {
    // docs/algorithm.md: the admissible set is the convex hull of the union of the subset polygons;
    // the Appendix's intersection reading loses admissible speeds.
    let st = step("data/robots/table2.json", "data/gaits/example1.json");
    let mut smaller = 0;
    for s in [0.82, 0.86, 0.9, 0.94, 0.98] {
        let stride_polygon::Constraints::Parallel(rows) = st.constraints(s, Side::After).unwrap()
        else {
            panic!("DSP rows are parallel");
        };
        let truth = rows
            .region_exact(RegionBounds::default())
            .unwrap()
            .b_max()
            .unwrap();
        let inter = rows
            .region_by_intersection(RegionBounds::default())
            .unwrap()
            .b_max()
            .unwrap_or(0.0);
        assert!(inter <= truth * (1.0 + 1e-12), "s = {s}: {inter} > {truth}");
        if inter < truth * (1.0 - 1e-6) {
            smaller += 1;
        }
    }
    assert!(smaller > 0, "the intersection was never strictly smaller");
}
