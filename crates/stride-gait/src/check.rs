//! The geometric check of a walking pattern: along the whole step, from the posture `q(s)`
//! and the model's forward kinematics ([`stride_dynamics::kinematics::points`]),
//! - **contact**: the contact points of the phase are at their places on the ground (SSP:
//!   stance heel A at `(-l_h, 0)` and toe B at `(l_f, 0)`, the stance foot flat; DSP: rear
//!   toe B at `(l_f, 0)`, front heel C at `(D_s - l_h, 0)`);
//! - **knee**: both knees on the branch of the two-link inverse kinematics that the model
//!   assumes, the knee in front of the hip-ankle line with the flexion
//!   `q_shin - q_thigh` (from the angles of `q` as they are) strictly inside `(0, pi)`;
//! - **ground**: every other landmark (hip, knees, ankles, and the heels and toes that are
//!   not contact points of the phase) at or above the ground `z = 0`.
//!
//! Each is a margin, a function of `s` on each phase that must not be negative: the
//! contact offset (minus the distance of the point from its place), the knee flexion and
//! `pi` less it, the landmark's height. Its smallest value on each phase is found on a
//! uniform grid and refined by Brent's minimisation ([`crate::extremum::smallest`]).
//! Tolerances are for round-off only.

use nalgebra::Vector2;
use stride_dynamics::kinematics::{self, Points};
use stride_dynamics::{Coords, Robot};

use crate::error::{Change, GaitError, KeyChange, Leg, PatternCheck, PatternFailure, PatternKey};
use crate::extremum::{self, Refinement};
use crate::gait::Pattern;
use crate::path_point::Phase;

/// Sampling, refinement and round-off tolerances of the geometric check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// Uniform grid per phase, refinement accuracy and candidates refined. Default: 1000
    /// intervals per phase (`h = s_c / 1000` in SSP, `(1 - s_c) / 1000` in DSP, at most
    /// `1e-3`), minima located to `1e-8` in `s`, at most 8 grid minima per margin and phase.
    pub refinement: Refinement,
    /// Round-off tolerance of heights and contact offsets, relative to the leg length
    /// `l_a + l_sh + l_th`. Default `1e-12` (the offsets of the paper's patterns are below
    /// `1e-15` of it).
    pub length_tolerance: f64,
    /// Round-off tolerance of the knee flexion, rad. Default `1e-12`.
    pub angle_tolerance: f64,
    /// The scan between samples: where a link angle of `q` moves by more than
    /// `jump.angle` between two neighbouring samples of the check (a leg turning over inside
    /// one grid interval, where the inverse kinematics passes a singularity, or an angle's
    /// `2 pi` jump), that interval is sampled `jump.samples` times more densely. Default 1 rad
    /// and 64 (the margins of a walking pattern move by far less than 1 rad in `1e-3` of a
    /// phase).
    pub jump: JumpScan,
}

/// Where the check samples more densely than its grid ([`CheckOptions::jump`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpScan {
    /// Largest change of a link angle between neighbouring samples taken as smooth, rad.
    pub angle: f64,
    /// Sub-intervals of an interval where an angle changes by more.
    pub samples: usize,
}

impl Default for CheckOptions {
    fn default() -> CheckOptions {
        CheckOptions {
            refinement: Refinement {
                intervals: 1000,
                width: 1e-8,
                max_candidates: 8,
            },
            length_tolerance: 1e-12,
            angle_tolerance: 1e-12,
            jump: JumpScan {
                angle: 1.0,
                samples: 64,
            },
        }
    }
}

/// A landmark of the biped (the points of [`Points`] but the centre of mass). In DSP the
/// stance leg is the rear leg and the swing leg the front leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Landmark {
    /// The hip joint.
    Hip,
    /// The knee of a leg.
    Knee(Leg),
    /// The ankle of a leg.
    Ankle(Leg),
    /// The heel of a leg's foot.
    Heel(Leg),
    /// The toe of a leg's foot.
    Toe(Leg),
}

impl Landmark {
    /// The landmark's position among the forward-kinematics points.
    pub fn position(self, p: &Points) -> Vector2<f64> {
        match self {
            Landmark::Hip => p.hip,
            Landmark::Knee(Leg::Stance) => p.stance_knee,
            Landmark::Knee(Leg::Swing) => p.swing_knee,
            Landmark::Ankle(Leg::Stance) => p.stance_ankle,
            Landmark::Ankle(Leg::Swing) => p.swing_ankle,
            Landmark::Heel(Leg::Stance) => p.stance_heel,
            Landmark::Heel(Leg::Swing) => p.swing_heel,
            Landmark::Toe(Leg::Stance) => p.stance_toe,
            Landmark::Toe(Leg::Swing) => p.swing_toe,
        }
    }

    /// Its name in `phase`: `stance`/`swing` in SSP, `rear`/`front` in DSP.
    pub fn name(self, phase: Phase) -> String {
        let (leg, part) = match self {
            Landmark::Hip => return "hip".to_string(),
            Landmark::Knee(leg) => (leg, "knee"),
            Landmark::Ankle(leg) => (leg, "ankle"),
            Landmark::Heel(leg) => (leg, "heel"),
            Landmark::Toe(leg) => (leg, "toe"),
        };
        format!("{} {part}", leg_name(leg, phase))
    }
}

/// `stance`/`swing` in SSP, `rear`/`front` in DSP.
pub fn leg_name(leg: Leg, phase: Phase) -> &'static str {
    match (phase, leg) {
        (Phase::Ssp, Leg::Stance) => "stance",
        (Phase::Ssp, Leg::Swing) => "swing",
        (Phase::Dsp, Leg::Stance) => "rear",
        (Phase::Dsp, Leg::Swing) => "front",
    }
}

/// What a margin measures; each must be non-negative (to its tolerance) along the phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Minus the distance (m) of a contact point of the phase from its place on the ground.
    ContactOffset(Landmark),
    /// The knee flexion `q_shin - q_thigh` of a leg (rad): positive when the knee is bent
    /// forward.
    KneeFlexion(Leg),
    /// `pi - (q_shin - q_thigh)` (rad): positive while the knee is folded less than `pi`.
    KneeFold(Leg),
    /// The height `z` (m) of a landmark that the phase keeps off the ground.
    Height(Landmark),
}

impl Quantity {
    /// The check the margin belongs to.
    pub fn check(self) -> PatternCheck {
        match self {
            Quantity::ContactOffset(_) => PatternCheck::Contact,
            Quantity::KneeFlexion(_) | Quantity::KneeFold(_) => PatternCheck::Knee,
            Quantity::Height(_) => PatternCheck::Ground,
        }
    }
}

/// The smallest value of one margin over one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// What is measured.
    pub quantity: Quantity,
    /// The phase.
    pub phase: Phase,
    /// Where the smallest value is taken.
    pub s: f64,
    /// The smallest value (m, or rad for the knee).
    pub value: f64,
    /// The round-off tolerance: the margin fails when `value < -tolerance`.
    pub tolerance: f64,
}

impl Margin {
    /// Whether the margin is negative beyond its round-off tolerance (or not a number).
    pub fn fails(&self) -> bool {
        self.value < -self.tolerance || self.value.is_nan()
    }
}

/// Number of margins per phase: two contacts, two knees twice, seven heights.
const MARGINS: usize = 13;

/// The contact points of `phase` with their places on the ground, and the landmarks that
/// must stay at or above it.
fn layout(
    phase: Phase,
    robot: &Robot,
    step_length: f64,
) -> ([(Landmark, Vector2<f64>); 2], [Landmark; 7]) {
    let g = &robot.foot_geometry;
    let (stance, swing) = (Leg::Stance, Leg::Swing);
    match phase {
        Phase::Ssp => (
            [
                (Landmark::Heel(stance), Vector2::new(-g.heel, 0.0)),
                (Landmark::Toe(stance), Vector2::new(g.toe, 0.0)),
            ],
            [
                Landmark::Hip,
                Landmark::Knee(stance),
                Landmark::Ankle(stance),
                Landmark::Knee(swing),
                Landmark::Ankle(swing),
                Landmark::Heel(swing),
                Landmark::Toe(swing),
            ],
        ),
        Phase::Dsp => (
            [
                (Landmark::Toe(stance), Vector2::new(g.toe, 0.0)),
                (
                    Landmark::Heel(swing),
                    Vector2::new(step_length - g.heel, 0.0),
                ),
            ],
            [
                Landmark::Hip,
                Landmark::Knee(stance),
                Landmark::Ankle(stance),
                Landmark::Heel(stance),
                Landmark::Knee(swing),
                Landmark::Ankle(swing),
                Landmark::Toe(swing),
            ],
        ),
    }
}

/// The margins of `phase` in a fixed order, with their tolerances.
fn quantities(
    phase: Phase,
    robot: &Robot,
    step_length: f64,
    options: &CheckOptions,
) -> [(Quantity, f64); MARGINS] {
    let (contacts, free) = layout(phase, robot, step_length);
    let length = options.length_tolerance * leg_length(robot);
    let angle = options.angle_tolerance;
    let knees = [Leg::Stance, Leg::Swing].map(|leg| {
        [
            (Quantity::KneeFlexion(leg), angle),
            (Quantity::KneeFold(leg), angle),
        ]
    });
    std::array::from_fn(|k| match k {
        0 | 1 => (Quantity::ContactOffset(contacts[k].0), length),
        2..=5 => knees[(k - 2) / 2][(k - 2) % 2],
        _ => (Quantity::Height(free[k - 6]), length),
    })
}

/// The leg length `l_a + l_sh + l_th` (ankle height included), the scale of the length
/// tolerances and of the fractions in the messages.
pub fn leg_length(robot: &Robot) -> f64 {
    robot.foot_geometry.height + robot.links.shin.length + robot.links.thigh.length
}

/// The values of the margins of `phase` at posture `q` (the order of [`quantities`]).
fn margin_values(q: &Coords, phase: Phase, robot: &Robot, step_length: f64) -> [f64; MARGINS] {
    let points = kinematics::points(robot, q);
    let (contacts, free) = layout(phase, robot, step_length);
    let flexion = [q[1] - q[2], q[5] - q[4]];
    std::array::from_fn(|k| match k {
        0 | 1 => -(contacts[k].0.position(&points) - contacts[k].1).norm(),
        2..=5 => {
            let f = flexion[(k - 2) / 2];
            if k % 2 == 0 {
                f
            } else {
                std::f64::consts::PI - f
            }
        }
        _ => free[k - 6].position(&points).y,
    })
}

/// The posture of a step as a function of `s` in a phase (the walking pattern's
/// [`crate::WalkingPattern::point`], or any other for the tests of the check).
pub type PostureFn<'a> = dyn Fn(f64, Phase) -> Result<Coords, GaitError> + 'a;

/// The smallest value of every margin on each phase (SSP on `[0, s_c]`, DSP on `[s_c, 1]`)
/// of the posture `posture` of a step of length `step_length` walked by `robot`.
///
/// Errors: whatever `posture` returns (e.g. a leg out of reach).
pub fn margins(
    robot: &Robot,
    posture: &PostureFn<'_>,
    (s_c, step_length): (f64, f64),
    options: &CheckOptions,
) -> Result<Vec<Margin>, GaitError> {
    let mut out = Vec::with_capacity(2 * MARGINS);
    for (phase, interval) in [(Phase::Ssp, (0.0, s_c)), (Phase::Dsp, (s_c, 1.0))] {
        let quantities = quantities(phase, robot, step_length, options);
        let sampled = std::cell::RefCell::new(Vec::new());
        let values = |s: f64| {
            posture(s, phase).map(|q| {
                sampled.borrow_mut().push((s, q));
                margin_values(&q, phase, robot, step_length)
            })
        };
        let tolerances = quantities.map(|(_, t)| t);
        let mut extremes = extremum::smallest(values, interval, tolerances, &options.refinement)?;
        let values =
            |s: f64| posture(s, phase).map(|q| margin_values(&q, phase, robot, step_length));
        lower_at_jumps(&mut extremes, sampled.into_inner(), &values, &options.jump)?;
        for ((quantity, tolerance), e) in quantities.into_iter().zip(extremes) {
            out.push(Margin {
                quantity,
                phase,
                s: e.s,
                value: e.value,
                tolerance,
            });
        }
    }
    Ok(out)
}

/// The number of link angles at the start of `q` (all coordinates but the hip's position
/// `x`, `z`).
const LINK_ANGLES: usize = 7;

/// Lower `extremes` by the margins (`values`) sampled `scan.samples` times more densely on
/// every interval between neighbouring samples of `sampled` (the postures the grid and its
/// refinement evaluated) over which a link angle moves by more than `scan.angle`: a jump the
/// grid steps over.
fn lower_at_jumps<const M: usize>(
    extremes: &mut [extremum::Extreme; M],
    mut sampled: Vec<(f64, Coords)>,
    values: &dyn Fn(f64) -> Result<[f64; M], GaitError>,
    scan: &JumpScan,
) -> Result<(), GaitError> {
    sampled.sort_by(|a, b| a.0.total_cmp(&b.0));
    for pair in sampled.windows(2) {
        let ((s0, q0), (s1, q1)) = (&pair[0], &pair[1]);
        let jumps = (0..LINK_ANGLES).any(|j| (q1[j] - q0[j]).abs() > scan.angle);
        if !jumps {
            continue;
        }
        for k in 1..scan.samples {
            let s = s0 + (s1 - s0) * k as f64 / scan.samples as f64;
            for (e, v) in extremes.iter_mut().zip(values(s)?) {
                if v < e.value {
                    *e = extremum::Extreme { s, value: v };
                }
            }
        }
    }
    Ok(())
}

/// The failure to report of `margins`: the most negative margin of the first group that
/// fails, the groups taken check by check (contacts, then the ground, then the knees) and,
/// within a check, double support before single support: the feet's angles in double support depend on `pattern.theta` alone, and
/// they are the swing foot's angles at toe-off and heel strike, so a foot tilted into the
/// ground there is reported with the key that tilts it. `pattern` holds the current values
/// of the keys, `leg_length` scales the message.
pub fn failure(margins: &[Margin], pattern: &Pattern, leg_length: f64) -> Option<PatternFailure> {
    let checks = [
        PatternCheck::Contact,
        PatternCheck::Ground,
        PatternCheck::Knee,
    ];
    let groups = checks
        .into_iter()
        .flat_map(|check| [(check, Phase::Dsp), (check, Phase::Ssp)]);
    groups
        .into_iter()
        .find_map(|(check, phase)| {
            margins
                .iter()
                .filter(|m| m.quantity.check() == check && m.phase == phase && m.fails())
                .min_by(|a, b| a.value.total_cmp(&b.value))
        })
        .map(|m| PatternFailure {
            check: m.quantity.check(),
            quantity: m.quantity,
            phase: m.phase,
            s: m.s,
            by: -m.value,
            leg_length,
            key: key_to_change(m.quantity, m.phase, pattern),
        })
}

/// The pattern key whose change moves the failing margin the right way, with the direction
/// and its current value; `None` for a contact offset, which no key moves (the posture does
/// not close on the contact).
///
/// - The swing foot below the ground in SSP: raise `pattern.apex_height` (it lifts the swing
///   ankle's path between lift-off and touch-down).
/// - A rear heel, a front toe or an ankle below the ground in DSP: the feet pivot on their
///   contacts by `q1 in [0, theta_s]` and `q7 in [-theta_s, 0]`, so `pattern.theta` must be
///   non-negative (raise it) and not so large that a foot turns over (lower it).
/// - The swing knee off its branch in SSP (its shin turned past vertical): lower
///   `pattern.apex_height`.
/// - The hip, a knee or the stance ankle below the ground, or the stance knee off its
///   branch: lower `pattern.hip_margin` (it raises the hip).
pub fn key_to_change(quantity: Quantity, phase: Phase, pattern: &Pattern) -> Option<KeyChange> {
    use Landmark::{Ankle, Heel, Toe};
    let raise = |key: PatternKey, value: f64| KeyChange {
        key,
        change: Change::Raise,
        value,
    };
    let lower = |key: PatternKey, value: f64| KeyChange {
        key,
        change: Change::Lower,
        value,
    };
    let change = match (quantity, phase) {
        (Quantity::ContactOffset(_), _) => return None,
        (Quantity::Height(Ankle(Leg::Swing) | Heel(Leg::Swing) | Toe(Leg::Swing)), Phase::Ssp) => {
            raise(PatternKey::ApexHeight, pattern.apex_height)
        }
        (Quantity::Height(Heel(_) | Toe(_) | Ankle(_)), Phase::Dsp) if pattern.theta < 0.0 => {
            raise(PatternKey::Theta, pattern.theta)
        }
        (Quantity::Height(Heel(_) | Toe(_) | Ankle(_)), Phase::Dsp) => {
            lower(PatternKey::Theta, pattern.theta)
        }
        (Quantity::KneeFlexion(Leg::Swing) | Quantity::KneeFold(Leg::Swing), Phase::Ssp) => {
            lower(PatternKey::ApexHeight, pattern.apex_height)
        }
        _ => lower(PatternKey::HipMargin, pattern.hip_margin),
    };
    Some(change)
}
