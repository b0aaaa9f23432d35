//! A 5-link biped with point feet (RABBIT, Chevallereau et al. 2003, `data/robots/rabbit.json`)
//! walking a gait designed here (docs/own_robot.md): single support on the stance foot without
//! ankle torque (underactuated: the motion follows the zero dynamics), then a finite double
//! support on both feet (one free internal force).
//!
//! The knot file `data/gaits/rabbit_knots.csv` is written by this file's generator: run
//! `STRIDE_WRITE_KNOTS=1 cargo test --release --workspace --test rabbit` to rewrite it;
//! without the variable the test checks that the committed file is what the generator gives.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::{solve_tree_step, Status, TreeSolveOptions, TreeStep};
use stride_gait::knots::Knot;
use stride_gait::KnotTable;
use stride_phase::{solve_reachability, Outcome, ReachOptions, ReachabilityProfile};
use stride_polygon::{RegionBounds, Side};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

/// The gait's design: step length, end of single support, hip height, torso lean, swing
/// apex, and the hip's position at the start relative to the stance foot.
struct Design {
    step: f64,
    s_c: f64,
    hip_height: f64,
    lean: f64,
    apex: f64,
    hip_start: f64,
    /// Thigh and shin length of RABBIT, m.
    leg: f64,
}

const DESIGN: Design = Design {
    step: 0.4,
    s_c: 0.5,
    hip_height: 0.72,
    lean: 0.05,
    apex: 0.04,
    hip_start: -0.1,
    leg: 0.4,
};

/// Thigh and shin angles (absolute, positive swinging the lower end backward) of a leg from
/// the hip `h` to the foot `f`, knee in front of the hip-foot line.
fn leg_angles(d: &Design, h: (f64, f64), f: (f64, f64)) -> (f64, f64) {
    let (dx, dz) = (f.0 - h.0, f.1 - h.1);
    let r = (dx * dx + dz * dz).sqrt();
    let phi = (-dx).atan2(-dz);
    let alpha = (r / (2.0 * d.leg)).acos();
    (phi - alpha, phi + alpha)
}

/// `q = [stance shin, stance thigh, torso, swing thigh, swing shin, x, z]` at `s`: the hip
/// moves forward at constant rate from `hip_start` to `hip_start + step`, the torso leans by
/// `lean`; in single support the swing foot goes from `(-step, 0)` to `(step, 0)` (smoothstep
/// in `x`, a quartic bump of height `apex` in `z`, at rest at both ends), in double support
/// it stays at `(step, 0)`; each leg by two-link inverse kinematics.
fn posture(d: &Design, s: f64) -> [f64; 7] {
    let hip = (d.hip_start + d.step * s, d.hip_height);
    let swing_foot = if s <= d.s_c {
        let u = s / d.s_c;
        let x = -d.step + 2.0 * d.step * u * u * (3.0 - 2.0 * u);
        let z = d.apex * 16.0 * u * u * (1.0 - u) * (1.0 - u);
        (x, z)
    } else {
        (d.step, 0.0)
    };
    let (stance_thigh, stance_shin) = leg_angles(d, hip, (0.0, 0.0));
    let (swing_thigh, swing_shin) = leg_angles(d, hip, swing_foot);
    let torso = d.lean;
    [
        stance_shin,
        stance_thigh,
        torso,
        swing_thigh,
        swing_shin,
        hip.0,
        hip.1,
    ]
}

/// `q'(s)` by a central difference of step 1e-6 within the phase of `s`.
fn slope(d: &Design, s: f64, phase_start: f64, phase_end: f64) -> [f64; 7] {
    let h = 1e-6;
    let (lo, hi) = ((s - h).max(phase_start), (s + h).min(phase_end));
    let (a, b) = (posture(d, lo), posture(d, hi));
    std::array::from_fn(|i| (b[i] - a[i]) / (hi - lo))
}

/// The knots: `h = 0.01` in both phases, with `q'`.
fn knots(d: &Design) -> Vec<Knot> {
    let mut out = Vec::new();
    let comments = 2;
    for (from, to, skip) in [(0.0, d.s_c, 0), (d.s_c, 1.0, 1)] {
        let n = ((to - from) / 0.01_f64).round() as usize;
        for k in skip..=n {
            let s = if k == n {
                to
            } else {
                from + (to - from) * k as f64 / n as f64
            };
            out.push(Knot {
                line: comments + 2 + out.len(),
                s,
                q: posture(d, s).to_vec(),
                dq: Some(slope(d, s, from, to).to_vec()),
            });
        }
    }
    out
}

const NAMES: [&str; 7] = [
    "stance_shin",
    "stance_thigh",
    "torso",
    "swing_thigh",
    "swing_shin",
    "x",
    "z",
];

/// The committed knot file is the generator's (rewritten with `STRIDE_WRITE_KNOTS=1`).
#[test]
fn the_committed_knot_file_is_the_generators() {
    let text = KnotTable::to_csv_named(
        &knots(&DESIGN),
        &[
            "RABBIT (data/robots/rabbit.json): a gait designed in crates/stride-biped/tests/rabbit.rs",
            "(single support on the stance foot to s = 0.5, then both feet; h = 0.01, with q')",
        ],
        &NAMES,
    );
    let file = root().join("data/gaits/rabbit_knots.csv");
    if std::env::var_os("STRIDE_WRITE_KNOTS").is_some() {
        std::fs::write(&file, &text).unwrap();
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
}

fn rabbit() -> TreeStep {
    TreeStep::read(
        &root().join("data/robots/rabbit.json"),
        &root().join("data/gaits/rabbit_knots.json"),
    )
    .unwrap()
}

/// Single support on a point foot without ankle torque leaves one equation of motion
/// unactuated (a segment of admissible `(a, b)`); double support on both feet leaves one
/// internal force free.
#[test]
fn single_support_is_underactuated_and_double_support_has_an_internal_force() {
    let step = rabbit();
    let (_, ssp) = step.rows(0.3, Side::Before).unwrap();
    assert!(ssp.underactuated && ssp.null.is_none());
    let (_, dsp) = step.rows(0.8, Side::Before).unwrap();
    assert!(!dsp.underactuated && dsp.null.is_some());
    let region = step
        .region_within(0.3, Side::Before, RegionBounds::default())
        .unwrap();
    assert_eq!(region.vertices().len(), 2);
}

/// The zero dynamics `a = alpha(s) b + beta(s)` of the single support, read off the segment
/// at `s`.
fn zero_dynamics(step: &TreeStep, s: f64) -> (f64, f64) {
    let (_, r) = step.rows(s, Side::Before).unwrap();
    let k = r.c.len() - 1;
    // c a + d b + e = 0 on the last row.
    (-r.d[k] / r.c[k], -r.e[k] / r.c[k])
}

/// The largest relative distance, over the single-support nodes of `r`, of the profile from
/// the solution of the zero dynamics `db/ds = 2 (alpha b + beta)` from `b(0)`, integrated by
/// RK4 on the unactuated row (4000 steps).
fn distance_from_zero_dynamics(step: &TreeStep, r: &ReachabilityProfile) -> f64 {
    let (s_c, n) = (DESIGN.s_c, 4000);
    let h = s_c / n as f64;
    let f = |s: f64, b: f64| {
        let (alpha, beta) = zero_dynamics(step, s);
        2.0 * (alpha * b + beta)
    };
    let mut b = r.b[0];
    let mut worst = 0.0_f64;
    for i in 0..n {
        let s = i as f64 * h;
        let k1 = f(s, b);
        let k2 = f(s + h / 2.0, b + h / 2.0 * k1);
        let k3 = f(s + h / 2.0, b + h / 2.0 * k2);
        let k4 = f(s + h, b + h * k3);
        b += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if let Some(j) = r.s.iter().position(|&x| (x - (s + h)).abs() < 1e-12) {
            worst = worst.max((r.b[j] - b).abs() / b);
        }
    }
    worst
}

/// RABBIT walks the designed gait: the reachability solver finds a periodic step, and in
/// single support its profile converges (at least at second order, below 1e-6 at 4000
/// intervals) to the solution of the zero dynamics from its own start, integrated
/// independently here.
#[test]
fn rabbit_walks_along_its_zero_dynamics() {
    let step = rabbit();
    let mut distances = Vec::new();
    for n in [1000, 2000, 4000] {
        let opts = ReachOptions::default().with_intervals(n);
        let Outcome::Feasible(r) = solve_reachability(&step, &opts).unwrap() else {
            panic!("RABBIT's gait is infeasible")
        };
        let d = distance_from_zero_dynamics(&step, &r);
        println!(
            "RABBIT, {n} intervals: T = {:.7} s, {:.3} km/h, sdot(0) = {:.4}; single support \
             against the zero dynamics {d:.2e}",
            r.step_time,
            3.6 * DESIGN.step / r.step_time,
            r.sdot_start
        );
        distances.push(d);
    }
    assert!(
        distances.windows(2).all(|w| w[0] > 3.5 * w[1]),
        "{distances:?}"
    );
    assert!(distances[2] < 1e-6, "{distances:?}");
}

/// RABBIT's step by the whole tree pipeline: the NI solver on the segments of the single
/// support, the exact check at every sample and the cross-check with the reachability
/// solver pass (certified).
#[test]
fn rabbit_step_is_exactly_checked_and_cross_checked() {
    let step = rabbit();
    let sol = solve_tree_step(&step, &TreeSolveOptions::default()).unwrap();
    let (eom, bounds) = sol.max_violation;
    println!(
        "RABBIT: {:?}, {:?} km/h, status {}, eom {eom:.2e}, bounds {bounds:.2e}, {:?}",
        sol.outcome, sol.speed_kmh, sol.status, sol.cross_check
    );
    println!("{}", sol.verification.as_ref().unwrap().brief());
    assert_eq!(sol.status, Status::Ok);
    assert!(eom < 1e-9 && bounds < 1e-6, "{eom:e} {bounds:e}");
    // Every single-support sample on the zero dynamics: the unactuated row at zero.
    for p in sol.trajectory.samples.iter().filter(|p| p.phase == 0) {
        let zero_dynamics = p.lambda[p.lambda.len() - 1];
        assert!(zero_dynamics.abs() < 1e-6, "s = {}: {zero_dynamics:e}", p.s);
    }
}
