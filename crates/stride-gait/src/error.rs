//! Typed errors of the walking-pattern crate.

use std::fmt;

use stride_dynamics::Num;
use thiserror::Error;

use crate::path_point::Phase;

/// One of the two legs of the biped, named by its role in the step (SPEC 2): in the double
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
    /// The contact matrix `A = [B J^T]` of Eq 6 (or the stability matrix `D`) is singular
    /// at this point, so the path projection of SPEC 5 does not exist.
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
}
