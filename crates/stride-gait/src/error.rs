//! Typed errors of the walking-pattern crate.

use std::fmt;

use stride_dynamics::Num;
use thiserror::Error;

use crate::check::{leg_name, Quantity};
use crate::path_point::Phase;

/// One of the two legs of the biped, named by its role in the step (docs/model.md): in the double
/// support phase the stance leg is the rear leg and the swing leg the front leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leg {
    /// The leg whose foot is flat on the ground in SSP (the rear leg in DSP).
    Stance,
    /// The leg that swings forward in SSP (the front leg in DSP).
    Swing,
}

impl fmt::Display for Leg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Leg::Stance => "stance",
            Leg::Swing => "swing",
        })
    }
}

/// An error reading a gait file, building a walking pattern or evaluating it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GaitError {
    /// The file could not be read.
    #[error("cannot read {origin}: {message}")]
    Io {
        /// The file that was read.
        origin: String,
        /// The operating system's message.
        message: String,
    },
    /// The JSON text is malformed, or a field is missing, unknown or of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// The file or source that was parsed.
        origin: String,
        /// The parser's message (names the field and the line).
        message: String,
    },
    /// The robot's parameters are invalid.
    #[error("invalid robot: {0}")]
    Robot(#[from] stride_dynamics::ModelError),
    /// A field has a value outside its admissible range.
    #[error("invalid value of `{field}`: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `pattern.hip_bob`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// The step is longer than the straight legs can span, so the square root in Table I's
    /// `H_max = sqrt((l_sh + l_th)^2 - (0.5 D_s)^2) + l_a - hip_margin` is undefined.
    #[error(
        "step length {} m is out of reach: Table I's H_max = sqrt((l_sh + l_th)^2 - \
         (D_s/2)^2) + l_a - hip_margin needs D_s < 2 (l_sh + l_th) = {} m",
        Num(*step_length),
        Num(*span)
    )]
    StepTooLong {
        /// The requested step length `D_s`, in m.
        step_length: f64,
        /// `2 (l_sh + l_th)`, the longest step the square root allows, in m.
        span: f64,
    },
    /// Along the step a hip-ankle distance exceeds what the leg can reach.
    #[error(
        "out of reach at s = {s:.4}: the {leg} leg's hip-ankle distance {distance:.6} m exceeds \
         its reach {reach:.6} m (l_th + l_sh less a margin)"
    )]
    OutOfReach {
        /// Path parameter of the worst point.
        s: f64,
        /// The leg that cannot reach.
        leg: Leg,
        /// Hip-ankle distance required there, in m.
        distance: f64,
        /// Longest admissible hip-ankle distance, in m.
        reach: f64,
    },
    /// Along the step a hip-ankle distance is shorter than the folded leg allows.
    #[error(
        "out of reach at s = {s:.4}: the {leg} leg's hip-ankle distance {distance:.6} m is below \
         its shortest reach {min:.6} m (|l_th - l_sh| plus a margin)"
    )]
    TooFolded {
        /// Path parameter of the worst point.
        s: f64,
        /// The leg that cannot fold that far.
        leg: Leg,
        /// Hip-ankle distance required there, in m.
        distance: f64,
        /// Shortest admissible hip-ankle distance, in m.
        min: f64,
    },
    /// The walking pattern is geometrically impossible for this robot: a contact point off
    /// its place, a knee off the branch the model assumes, or a landmark below the ground
    /// (see [`crate::check`]).
    #[error("{0}")]
    ImpossiblePattern(PatternFailure),
    /// The contact matrix `A = [B J^T]` of Eq 6 (or the stability matrix `D`) is singular
    /// at this point, so the path projection (docs/model.md) does not exist.
    #[error(
        "the contact matrix A = [B J^T] of the {phase} phase is singular at s = {}",
        Num(*s)
    )]
    SingularContact {
        /// The path parameter.
        s: f64,
        /// The phase whose contact matrix is singular.
        phase: Phase,
    },
    /// The path parameter is outside the step `[0, 1]` (or not a number).
    #[error("s = {} is outside the step [0, 1]", Num(*s))]
    OutsideStep {
        /// The requested path parameter.
        s: f64,
    },
    /// The path parameter does not belong to the requested phase (SSP is `[0, s_c]`, DSP is
    /// `[s_c, 1]`; both hold `s_c`).
    #[error(
        "s = {} is not in the {phase} phase (the single support ends at s_c = {})",
        Num(*s),
        Num(*s_c)
    )]
    WrongPhase {
        /// The requested path parameter.
        s: f64,
        /// The requested phase.
        phase: Phase,
        /// End of the single support phase.
        s_c: f64,
    },
    /// A knot file is malformed: its header, a value, the order of `s`, or the knots a
    /// phase needs.
    #[error("{origin}, line {line}: {message}")]
    Knots {
        /// The knot file.
        origin: String,
        /// The line (1-based; 0 for the whole file).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A knot's contact point is farther from its place on the ground than the tolerance.
    #[error(
        "{origin}, line {line}: in the {phase} phase the {point} is {} m off its ground point \
         at s = {} (tolerance {} m)",
        Num(*offset),
        Num(*s),
        Num(*tolerance)
    )]
    KnotOffContact {
        /// The knot file.
        origin: String,
        /// The knot's line.
        line: usize,
        /// The phase whose contact it is.
        phase: Phase,
        /// The contact point, e.g. `front heel`.
        point: String,
        /// The knot's `s`.
        s: f64,
        /// Its distance from its place, m.
        offset: f64,
        /// The admissible distance, m.
        tolerance: f64,
    },
    /// `q` or `q'` of a knot path jumps at a phase boundary.
    #[error(
        "the knot path's {order} of {coordinate} jumps by {} at the phase boundary s = {} \
         (tolerance {})",
        Num(*jump),
        Num(*s),
        Num(*tolerance)
    )]
    PhaseJump {
        /// The boundary.
        s: f64,
        /// The coordinate (`q1` .. `z`).
        coordinate: String,
        /// `q` or `q'`.
        order: String,
        /// The size of the jump (m or rad, per unit `s` for `q'`).
        jump: f64,
        /// The admissible jump.
        tolerance: f64,
    },
    /// Along a knot path a point is off its contact, below the ground, or a knee off the
    /// model's branch (the checks of [`crate::check`]).
    #[error("in the {phase} phase of the knot path the {point} by {} at s = {}", Num(*size), Num(*s))]
    KnotPathViolation {
        /// The phase.
        phase: Phase,
        /// What is violated, with its unit.
        point: String,
        /// Where the violation is largest.
        s: f64,
        /// Its size (m or rad).
        size: f64,
    },
    /// The contacts of a phase leave more than one internal force free, or more than one
    /// equation of motion unactuated (docs/own_robot.md): `A = [B J^T]` has `dof` rows,
    /// `unknowns` columns and rank `rank`.
    #[error(
        "at s = {} the contacts of phase {phase} are not supported: A = [B J^T] has {dof} \
         equations, {unknowns} unknowns (torques and contact forces) and rank {rank}; the \
         method needs at most one free internal force (unknowns <= rank + 1) and at most one \
         unactuated equation (equations <= rank + 1)",
        Num(*s)
    )]
    UnsupportedContacts {
        /// The path parameter.
        s: f64,
        /// The phase's index in the schedule.
        phase: usize,
        /// Number of equations of motion (degrees of freedom).
        dof: usize,
        /// Number of torques and force components.
        unknowns: usize,
        /// Rank of `A`.
        rank: usize,
    },
    /// Along a tree path a contact point is off the ground or slides in a phase that has it
    /// on the ground, or is below the ground in a phase that does not ([`crate::TreePath`]).
    #[error(
        "in phase {phase} of the knot path (counted from 0) the point `{point}` {what} by {} m \
         at s = {} (tolerance {} m)",
        Num(*size),
        Num(*s),
        Num(*tolerance)
    )]
    TreePathViolation {
        /// The phase's index in the schedule.
        phase: usize,
        /// The contact point.
        point: String,
        /// What it does: "is off the ground", "slides along the ground", "is below the
        /// ground".
        what: String,
        /// Where the violation is largest.
        s: f64,
        /// Its size, m.
        size: f64,
        /// The admissible size, m.
        tolerance: f64,
    },
}

impl GaitError {
    /// Shorthand for [`GaitError::Invalid`].
    pub fn invalid(field: &str, reason: String) -> GaitError {
        GaitError::Invalid {
            field: field.to_string(),
            reason,
        }
    }

    /// Whether the error says that the legs cannot realise the pattern at this step length
    /// ([`GaitError::StepTooLong`], [`GaitError::OutOfReach`], [`GaitError::TooFolded`]):
    /// the condition a step-length sweep reports as `out_of_reach`.
    pub fn is_out_of_reach(&self) -> bool {
        matches!(
            self,
            GaitError::StepTooLong { .. }
                | GaitError::OutOfReach { .. }
                | GaitError::TooFolded { .. }
        )
    }

    /// Whether the error says that the walking pattern is geometrically impossible
    /// ([`GaitError::ImpossiblePattern`]): rejected input, to be counted apart from steps out
    /// of reach.
    pub fn is_impossible_pattern(&self) -> bool {
        matches!(self, GaitError::ImpossiblePattern(_))
    }
}

/// The three geometric checks of a walking pattern ([`crate::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatternCheck {
    /// The contact points of the phase at their places on the ground.
    Contact,
    /// Both knees on the forward-bending branch of the two-link inverse kinematics.
    Knee,
    /// Every other landmark at or above the ground.
    Ground,
}

impl fmt::Display for PatternCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PatternCheck::Contact => "contact",
            PatternCheck::Knee => "knee",
            PatternCheck::Ground => "ground",
        })
    }
}

/// A key of the gait file's `pattern` object that a failed check asks to change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatternKey {
    /// `pattern.apex_height`, the swing ankle's apex height.
    ApexHeight,
    /// `pattern.theta`, the toe-off and heel-strike foot angle coefficient.
    Theta,
    /// `pattern.hip_margin`, how far `H_max` lies below the straight-leg hip height.
    HipMargin,
}

impl fmt::Display for PatternKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PatternKey::ApexHeight => "pattern.apex_height",
            PatternKey::Theta => "pattern.theta",
            PatternKey::HipMargin => "pattern.hip_margin",
        })
    }
}

impl PatternKey {
    /// The unit of the key's value as printed after it: `" m"` for lengths, `""` for the
    /// dimensionless `theta`.
    pub fn unit(self) -> &'static str {
        match self {
            PatternKey::ApexHeight | PatternKey::HipMargin => " m",
            PatternKey::Theta => "",
        }
    }
}

/// Which way a pattern key should move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Change {
    /// Make the value larger.
    Raise,
    /// Make the value smaller.
    Lower,
}

impl fmt::Display for Change {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Change::Raise => "raise",
            Change::Lower => "lower",
        })
    }
}

/// A pattern key, which way to change it, and its current value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyChange {
    /// The key.
    pub key: PatternKey,
    /// Which way.
    pub change: Change,
    /// Its current value (m for `apex_height` and `hip_margin`, dimensionless for `theta`).
    pub value: f64,
}

/// Where and by how much a walking pattern fails one geometric check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternFailure {
    /// The check that fails.
    pub check: PatternCheck,
    /// The margin that fails (which landmark or knee).
    pub quantity: Quantity,
    /// The phase where it fails.
    pub phase: Phase,
    /// Where the margin is smallest (the worst point, refined).
    pub s: f64,
    /// By how much the margin is negative there: m below the ground or off the contact's
    /// place, rad outside the knee's range.
    pub by: f64,
    /// The leg length `l_a + l_sh + l_th`, m: the scale of the fractions in the message.
    pub leg_length: f64,
    /// The pattern key to change; `None` for a contact point off its place, which no key
    /// moves.
    pub key: Option<KeyChange>,
}

/// A number with four significant digits, in plain notation between `1e-3` and `1e4`.
fn short(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e4).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    }
}

impl fmt::Display for PatternFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let phase = match self.phase {
            Phase::Ssp => "single support",
            Phase::Dsp => "double support",
        };
        let s = self.s;
        let by = short(self.by);
        let percent = 100.0 * self.by / self.leg_length;
        let of_leg = format!(
            "{} % of the leg length l_a + l_sh + l_th = {} m",
            if percent >= 0.1 {
                format!("{percent:.1}")
            } else {
                short(percent)
            },
            short(self.leg_length)
        );
        write!(f, "impossible walking pattern: ")?;
        match self.quantity {
            Quantity::Height(landmark) => write!(
                f,
                "the {} goes below the ground in {phase}, deepest at s = {s:.4}: {by} m \
                 below ({of_leg})",
                landmark.name(self.phase)
            )?,
            Quantity::ContactOffset(landmark) => write!(
                f,
                "the {} is {by} m ({of_leg}) away from its place on the ground in {phase}, \
                 worst at s = {s:.4}",
                landmark.name(self.phase)
            )?,
            Quantity::KneeFlexion(leg) | Quantity::KneeFold(leg) => write!(
                f,
                "the {} knee leaves the forward-bending branch of the model in {phase}, worst \
                 at s = {s:.4}: its flexion q_shin - q_thigh is {by} rad {} (it must lie \
                 strictly between 0 and pi; outside, the knee is straight or bent backwards, \
                 folded past pi, or a link is turned past vertical and its angle jumps by 2 pi)",
                leg_name(leg, self.phase),
                if matches!(self.quantity, Quantity::KneeFlexion(_)) {
                    "below 0"
                } else {
                    "above pi"
                }
            )?,
        }
        match self.key {
            Some(k) => write!(
                f,
                "; {} `{}` (now {}{})",
                k.change,
                k.key,
                short(k.value),
                k.key.unit()
            ),
            None => write!(
                f,
                "; no pattern key moves this contact: the posture does not close on it"
            ),
        }
    }
}
