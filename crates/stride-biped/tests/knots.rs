//! Walking patterns from knot files (docs/own_gait.md): Example 1 through a knot file sampled
//! from its Table I pattern (the same step time; the spline's error against the knot
//! spacing), a 7-link gait that is not a Table I pattern solved and certified, and the
//! errors of inconsistent knot paths.
//!
//! The knot files under `data/gaits/` are written by this file's generators: run
//! `STRIDE_WRITE_KNOTS=1 cargo test --release --workspace --test knots` to rewrite them;
//! without the variable the tests check that the committed files are what the generators
//! give.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::{solve_step, SolveOptions, Status, Step, Summary};
use stride_dynamics::{kinematics, Robot};
use stride_gait::jet::PointJet;
use stride_gait::knots::Knot;
use stride_gait::{
    two_link, ContactPoint, Gait, GaitError, GaitSpec, KnotGait, KnotPath, KnotTable, PathSpec,
    Phase, SchedulePhase, WalkingPattern,
};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

fn example1() -> (Robot, Gait) {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    (robot, gait)
}

fn solved(step: &Step) -> Summary {
    let sol = solve_step(step, &SolveOptions::default()).unwrap();
    sol.summary
}

/// The knot gait of `knots` with the paper's schedule ending single support at `s_c`.
fn knot_gait(gait: &Gait, s_c: f64, file: &str) -> KnotGait {
    KnotGait {
        step_length: gait.step_length,
        mu: gait.mu,
        path: PathSpec {
            knots: file.to_string(),
            schedule: vec![
                SchedulePhase {
                    end: s_c,
                    contacts: vec![ContactPoint::StanceHeel, ContactPoint::StanceToe],
                },
                SchedulePhase {
                    end: 1.0,
                    contacts: vec![ContactPoint::StanceToe, ContactPoint::SwingHeel],
                },
            ],
            tolerance: stride_gait::knots::DEFAULT_TOLERANCE,
        },
    }
}

fn table(knots: Vec<Knot>) -> KnotTable {
    KnotTable {
        origin: "generated".to_string(),
        knots,
    }
}

/// Write `knots` to `file` under `data/gaits/` when `STRIDE_WRITE_KNOTS` is set; else check
/// that the committed file holds the same knots (to 1e-12, the platforms' libm aside).
fn write_or_compare(file: &str, knots: &[Knot], comments: &[&str]) {
    let path = root().join("data/gaits").join(file);
    if std::env::var_os("STRIDE_WRITE_KNOTS").is_some() {
        std::fs::write(&path, KnotTable::to_csv(knots, comments)).unwrap();
    }
    let committed = KnotTable::from_path(&path).unwrap();
    assert_eq!(committed.knots.len(), knots.len(), "{file}");
    for (a, b) in committed.knots.iter().zip(knots) {
        assert_eq!(a.s, b.s, "{file}");
        for i in 0..9 {
            assert!((a.q[i] - b.q[i]).abs() < 1e-12, "{file}, s = {}", a.s);
            assert!(
                (a.dq.as_ref().unwrap()[i] - b.dq.as_ref().unwrap()[i]).abs() < 1e-9,
                "{file}"
            );
        }
    }
}

/// Knot intervals of the committed Example 1 file: h = 0.01 in both phases.
const EXAMPLE1_INTERVALS: (usize, usize) = (80, 20);

const EXAMPLE1_COMMENTS: [&str; 2] = [
    "Example 1 (data/robots/table2.json, data/gaits/example1.json): the Table I pattern",
    "sampled at h = 0.01 with q' (crates/stride-biped/tests/knots.rs writes this file)",
];

/// Example 1 through its knot file: the committed file is the sampled Table I pattern, and
/// its step time is the Table I pattern's to 0.05 % (both solved here, certified).
#[test]
fn example1_through_knots_has_the_table_i_step_time() {
    let (robot, gait) = example1();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    let knots = KnotTable::sample(&pattern, EXAMPLE1_INTERVALS, EXAMPLE1_COMMENTS.len()).unwrap();
    write_or_compare("example1_knots.csv", &knots, &EXAMPLE1_COMMENTS);

    let table_i = solved(&Step::new(robot.clone(), gait).unwrap());
    let spec = GaitSpec::from_path(&root().join("data/gaits/example1_knots.json")).unwrap();
    let step = Step::from_spec(robot, spec).unwrap();
    let via_knots = solved(&step);
    assert_eq!(table_i.status, Status::Ok);
    assert_eq!(via_knots.status, Status::Ok, "{:?}", via_knots.infeasible);
    let (t0, t1) = (table_i.step_time_s.unwrap(), via_knots.step_time_s.unwrap());
    let rel = (t1 - t0).abs() / t0;
    eprintln!("Example 1: T(Table I) = {t0:.6} s, T(knots, h = 0.01) = {t1:.6} s, rel {rel:.2e}");
    assert!(rel < 5e-4, "T = {t1} via knots against {t0}");
    // The committed knots are consistent: the projection moves none beyond round-off.
    let moved = step.pattern().knots().unwrap().moves();
    assert!(moved
        .iter()
        .all(|m| m.moved < 1e-12 && m.contact_offset < 1e-12));
}

/// Where the swing ankle of `pattern` passes its apex, `x_a(s) = d` (bisection): there the
/// two cubics of Eq 23 meet with a jump of the third derivative, so the interpolated `q` is
/// only C2 at that `s`.
fn apex_s(pattern: &WalkingPattern) -> f64 {
    let d = pattern.table_i().d;
    let (mut lo, mut hi) = (0.0, pattern.s_c());
    while hi - lo > 1e-14 {
        let mid = 0.5 * (lo + hi);
        if pattern.trajectories().x_a.jet(mid).value < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The largest error of the knot path of Example 1 sampled with `intervals` against the
/// Table I pattern, on 2000 points per phase, over all coordinates: `[q, q'']` away from
/// the apex (more than two knot spacings) and `[q, q'']` within two spacings of it.
fn interpolation_error(intervals: (usize, usize)) -> [[f64; 2]; 2] {
    let (robot, gait) = example1();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    let knots = KnotTable::sample(&pattern, intervals, 0).unwrap();
    let path = KnotPath::new(&robot, &knot_gait(&gait, gait.s_c, "-"), &table(knots)).unwrap();
    let (apex, h) = (apex_s(&pattern), gait.s_c / intervals.0 as f64);
    let mut e = [[0.0_f64; 2]; 2];
    for (phase, from, to) in [(Phase::Ssp, 0.0, gait.s_c), (Phase::Dsp, gait.s_c, 1.0)] {
        for k in 0..=2000 {
            let s = from + (to - from) * k as f64 / 2000.0;
            let (a, b) = (
                path.point(s, phase).unwrap(),
                pattern.point(s, phase).unwrap(),
            );
            let near = usize::from(phase == Phase::Ssp && (s - apex).abs() < 2.0 * h);
            e[near][0] = e[near][0].max((a.q - b.q).amax());
            e[near][1] = e[near][1].max((a.ddq - b.ddq).amax());
        }
    }
    e
}

/// The clamped cubic spline's error against the knot spacing: away from the swing apex
/// (where Table I's `q` is smooth) halving `h` divides the error in `q` by about 16 (`h^4`)
/// and in `q''` by about 4 (`h^2`); next to the apex, where `q'''` jumps between knots, the
/// error falls more slowly and irregularly (it depends on where the apex falls between two
/// knots), and it is the largest error at `h = 0.01`.
#[test]
fn interpolation_error_falls_with_the_knot_spacing_at_the_splines_orders() {
    let e: Vec<[[f64; 2]; 2]> = [1, 2, 4]
        .iter()
        .map(|&k| interpolation_error((40 * k, 10 * k)))
        .collect();
    for (h, [away, near]) in [0.02, 0.01, 0.005].iter().zip(&e) {
        eprintln!(
            "h = {h}: away from the apex |dq| = {:.3e}, |dq''| = {:.3e}; \
             near it |dq| = {:.3e}, |dq''| = {:.3e}",
            away[0], away[1], near[0], near[1]
        );
    }
    for w in e.windows(2) {
        let (r0, r2) = (w[0][0][0] / w[1][0][0], w[0][0][1] / w[1][0][1]);
        assert!((12.0..20.0).contains(&r0), "q error ratio {r0}");
        assert!((3.0..5.0).contains(&r2), "q'' error ratio {r2}");
        assert!(
            w[1][1][1] < w[0][1][1],
            "the error next to the apex does not fall"
        );
    }
    assert!(
        e[1][1][1] > e[1][0][1],
        "at h = 0.01 the largest q'' error is at the apex"
    );
}

/// Knot intervals of the leaning gait: h = 0.005 in both phases.
const LEAN_INTERVALS: (usize, usize) = (140, 60);

/// End of single support of the leaning gait (Example 1's is 0.8).
const LEAN_S_C: f64 = 0.7;

/// Trunk lean of the leaning gait, rad.
const LEAN: f64 = 0.05;

/// How much lower the leaning gait's hip is at mid-step, m.
const LEAN_DROP: f64 = 0.01;

const LEAN_COMMENTS: [&str; 3] = [
    "A 7-link gait that is no Table I pattern: the trunk leaning 0.05 rad, the hip lowered",
    "by 0.01 sin^2(pi s) m, single support ending at s_c = 0.7, feet as in Table I, h = 0.005",
    "(generated by crates/stride-biped/tests/knots.rs)",
];

/// The leaning gait's posture at `s` in `phase`: the feet of the Table I pattern with
/// `s_c = 0.7`, the hip lowered by `0.01 sin^2(pi s)`, the trunk at [`LEAN`], both legs by
/// inverse kinematics from the hip to the ankles.
fn lean_posture(
    robot: &Robot,
    pattern: &WalkingPattern,
    s: f64,
    phase: Phase,
    (lean, bob): (f64, f64),
) -> [f64; 9] {
    let q = pattern.point(s, phase).unwrap().q;
    let p = kinematics::points(robot, &q);
    let drop = bob * (std::f64::consts::PI * s).sin().powi(2);
    let mut hip = PointJet::fixed(p.hip);
    hip.value.y -= drop;
    let (thigh, shin) = (robot.links.thigh.length, robot.links.shin.length);
    let leg = |ankle| two_link::solve(thigh, shin, &hip, &PointJet::fixed(ankle)).unwrap();
    let (stance, swing) = (leg(p.stance_ankle), leg(p.swing_ankle));
    [
        q[0],
        stance.shin.value,
        stance.thigh.value,
        lean,
        swing.thigh.value,
        swing.shin.value,
        q[6],
        hip.value.x,
        hip.value.y,
    ]
}

/// `d/ds` of `f` at `s` on `[from, to]` by fourth-order differences (one-sided at the ends).
fn derivative(f: &dyn Fn(f64) -> [f64; 9], s: f64, (from, to): (f64, f64)) -> [f64; 9] {
    let e = 1e-4;
    let (w, o): (&[f64], f64) = if s - 2.0 * e < from {
        (&[-25.0, 48.0, -36.0, 16.0, -3.0], 0.0)
    } else if s + 2.0 * e > to {
        (&[3.0, -16.0, 36.0, -48.0, 25.0], -4.0)
    } else {
        (&[1.0, -8.0, 0.0, 8.0, -1.0], -2.0)
    };
    let v: Vec<[f64; 9]> = (0..5).map(|k| f(s + (o + k as f64) * e)).collect();
    std::array::from_fn(|i| (0..5).map(|k| w[k] * v[k][i]).sum::<f64>() / (12.0 * e))
}

/// The leaning gait's knots ([`lean_posture`] with its derivative) at [`LEAN_INTERVALS`].
fn lean_knots(robot: &Robot, gait: &Gait, shape: (f64, f64)) -> Vec<Knot> {
    lean_knots_at(robot, gait, shape, LEAN_INTERVALS)
}

/// The leaning gait's knots on `intervals` knot intervals per phase.
fn lean_knots_at(
    robot: &Robot,
    gait: &Gait,
    shape: (f64, f64),
    intervals: (usize, usize),
) -> Vec<Knot> {
    let base = Gait {
        s_c: LEAN_S_C,
        ..*gait
    };
    let pattern = WalkingPattern::new(robot, &base).unwrap();
    let grid = KnotTable::sample(&pattern, intervals, LEAN_COMMENTS.len()).unwrap();
    grid.into_iter()
        .map(|k| {
            let (phase, span) = if k.s < LEAN_S_C {
                (Phase::Ssp, (0.0, LEAN_S_C))
            } else {
                (Phase::Dsp, (LEAN_S_C, 1.0))
            };
            let f = |s: f64| lean_posture(robot, &pattern, s, phase, shape);
            Knot {
                q: f(k.s).to_vec(),
                dq: Some(derivative(&f, k.s, span).to_vec()),
                ..k
            }
        })
        .collect()
}

/// A 7-link gait from a knot file that is not a Table I pattern (trunk leaning, hip lower,
/// longer double support), solved and certified: status ok is the exact check, the
/// independent check of `stride verify` and the cross-check all passing.
#[test]
fn a_leaning_gait_from_knots_is_solved_and_certified() {
    let (robot, gait) = example1();
    write_or_compare(
        "lean_knots.csv",
        &lean_knots(&robot, &gait, (LEAN, LEAN_DROP)),
        &LEAN_COMMENTS,
    );
    let spec = GaitSpec::from_path(&root().join("data/gaits/lean_knots.json")).unwrap();
    let step = Step::from_spec(robot, spec).unwrap();
    let q = step.pattern().point(0.5, Phase::Ssp).unwrap().q;
    assert!((q[3] - LEAN).abs() < 1e-12);
    let s = solved(&step);
    eprintln!(
        "leaning gait: status {:?}, T = {:?} s, {:?} km/h",
        s.status, s.step_time_s, s.speed_kmh
    );
    assert_eq!(s.status, Status::Ok, "{:?}", s.infeasible);
    assert!(s.verification.is_some() && s.cross_check.is_some());
}

/// The leaning gait at twice the knot spacing (`h = 0.01`) is solved and certified too, its
/// step time within 0.05 % of the committed gait's: the knots are the field's breakpoints,
/// so the solver's critical-point search never spans a jump of the spline's `q'''` (without
/// them it missed a critical point near `s = 0.03`).
#[test]
fn the_leaning_gait_at_twice_the_knot_spacing_is_certified_too() {
    let (robot, gait) = example1();
    let fine = GaitSpec::from_path(&root().join("data/gaits/lean_knots.json")).unwrap();
    let t_fine = solved(&Step::from_spec(robot.clone(), fine.clone()).unwrap()).step_time_s;
    let GaitSpec::Knots(spec) = fine else {
        panic!("a knot gait")
    };
    let knots = lean_knots_at(&robot, &gait, (LEAN, LEAN_DROP), (70, 30));
    let coarse = GaitSpec::Knots(stride_gait::KnotSpec {
        table: table(knots),
        ..spec
    });
    let s = solved(&Step::from_spec(robot, coarse).unwrap());
    assert_eq!(s.status, Status::Ok, "{:?}", s.infeasible);
    let (t0, t1) = (t_fine.unwrap(), s.step_time_s.unwrap());
    eprintln!("leaning gait: T = {t0} s at h = 0.005, {t1} s at h = 0.01");
    assert!((t1 - t0).abs() < 5e-4 * t0, "{t0} {t1}");
}

/// Example 1's knots with `edit` applied, through [`KnotPath::new`].
fn edited(edit: impl Fn(&mut Vec<Knot>)) -> Result<KnotPath, GaitError> {
    let (robot, gait) = example1();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    let mut knots = KnotTable::sample(&pattern, EXAMPLE1_INTERVALS, 0).unwrap();
    edit(&mut knots);
    KnotPath::new(&robot, &knot_gait(&gait, gait.s_c, "-"), &table(knots))
}

/// A knot whose stance leg is bent 1 mrad off the foot is refused with its line, phase,
/// point, `s` and offset; the projection puts it back and reports how far it moved it.
#[test]
fn a_knot_off_its_contact_is_refused_and_the_projection_makes_it_exact() {
    let e = edited(|k| k[30].q[1] += 1e-3).unwrap_err();
    let text = e.to_string();
    match e {
        GaitError::KnotOffContact {
            phase,
            s,
            offset,
            line,
            ..
        } => {
            assert_eq!((phase, s, line), (Phase::Ssp, 0.3, 32), "{text}");
            assert!(offset > 1e-4 && offset < 1e-3, "{text}");
        }
        other => panic!("{other}"),
    }
    assert!(
        text.contains("line 32") && text.contains("stance"),
        "{text}"
    );
    let (robot, gait) = example1();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    let mut knots = KnotTable::sample(&pattern, EXAMPLE1_INTERVALS, 0).unwrap();
    knots[30].q[1] += 1e-3;
    let kg = knot_gait(&gait, gait.s_c, "-");
    let (fixed, moves) = KnotPath::project(&robot, &kg, &table(knots)).unwrap();
    assert!((moves[30].moved - 1e-3).abs() < 1e-9, "{:?}", moves[30]);
    assert!(moves
        .iter()
        .enumerate()
        .all(|(k, m)| k == 30 || m.moved < 1e-12));
    let path = KnotPath::new(&robot, &kg, &fixed).unwrap();
    let q = path.point(0.3, Phase::Ssp).unwrap().q;
    let want = pattern.point(0.3, Phase::Ssp).unwrap().q;
    assert!((q - want).amax() < 1e-12);
}

/// A rotating rear foot that starts to turn at once (a jump of `q1'` at `s_c`) is refused
/// naming the coordinate, the boundary and the jump.
#[test]
fn a_velocity_jump_at_the_phase_boundary_is_refused() {
    let e = edited(|k| {
        let b = k.iter_mut().find(|k| k.s == 0.8).unwrap();
        b.dq.as_mut().unwrap()[0] = 0.1;
    })
    .unwrap_err();
    assert!(
        matches!(&e, GaitError::PhaseJump { coordinate, order, jump, .. }
            if coordinate == "q1" && order == "q'" && (jump - 0.1).abs() < 1e-9),
        "{e}"
    );
}

/// A swing foot dragged below the ground mid-swing is refused naming the phase, the point,
/// the `s` and the depth.
#[test]
fn a_swing_foot_below_the_ground_is_refused() {
    let e = edited(|knots| {
        for k in knots.iter_mut().filter(|k| k.s > 0.03 && k.s < 0.13) {
            k.q[6] -= 0.8 * (std::f64::consts::PI * (k.s - 0.03) / 0.1).sin();
        }
    })
    .unwrap_err();
    match &e {
        GaitError::KnotPathViolation {
            phase,
            point,
            s,
            size,
        } => {
            assert_eq!(*phase, Phase::Ssp, "{e}");
            assert!(point.contains("below the ground"), "{e}");
            assert!(*s > 0.03 && *s < 0.13 && *size > 0.0, "{e}");
        }
        other => panic!("{other}"),
    }
}

/// Schedules the 7-link model does not support are refused saying what it supports.
#[test]
fn an_unsupported_schedule_is_refused_with_what_is_supported() {
    let (_, gait) = example1();
    let mut point_contact = knot_gait(&gait, 0.8, "-");
    point_contact.path.schedule[0].contacts = vec![ContactPoint::StanceToe];
    let mut three = knot_gait(&gait, 0.8, "-");
    three.path.schedule.push(three.path.schedule[1].clone());
    for (g, field) in [
        (point_contact, "path.schedule[0].contacts"),
        (three, "path.schedule"),
    ] {
        let e = g.validate().unwrap_err();
        assert!(
            matches!(&e, GaitError::Invalid { field: f, reason } if f == field
                && reason.contains("supports two phases")),
            "{e}"
        );
    }
}

/// Malformed knot files are refused naming the file, the line and the column.
#[test]
fn malformed_knot_files_name_the_line() {
    let head = "s,q1,q2,q3,q4,q5,q6,q7,x,z\n";
    let row = |s: &str| format!("{s},0,0,0,0,0,0,0,0,1\n");
    let cases = [
        ("s,q1\n".to_string(), "line 1", "header"),
        (
            format!("{head}{}0.5,0,x,0,0,0,0,0,0,1\n", row("0")),
            "line 3",
            "`q2`",
        ),
        (
            format!("{head}{}{}", row("0"), row("0")),
            "line 3",
            "does not increase",
        ),
        (
            format!("# c\n{head}{}{}", row("0"), row("0.9")),
            "line 4",
            "last s = 1",
        ),
    ];
    for (text, line, what) in cases {
        let e = KnotTable::from_csv_str(&text, "k.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("k.csv") && e.contains(line) && e.contains(what),
            "{e}"
        );
    }
    let gait = root().join("data/gaits/example1_knots.json");
    let text = std::fs::read_to_string(&gait).unwrap();
    let both = text.replacen("\"mu\"", "\"pattern\": {}, \"mu\"", 1);
    let e = GaitSpec::from_json_str(&both, "g.json", &root()).unwrap_err();
    assert!(e.to_string().contains("not both"), "{e}");
    let s_c = text.replacen("\"mu\"", "\"s_c\": 0.8, \"mu\"", 1);
    let e = GaitSpec::from_json_str(&s_c, "g.json", &root()).unwrap_err();
    assert!(e.to_string().contains("s_c"), "{e}");
}
