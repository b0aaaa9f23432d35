//! The gait file (README.md "Inputs"): step length, SSP ratio, friction coefficient and the Table I
//! walking-pattern coefficients, read from JSON and validated.

use serde::{Deserialize, Serialize};
use std::path::Path;

use stride_dynamics::error::{json_error_message, named_fields, read_text, TextError};
use stride_dynamics::{Num, Range};

use crate::error::GaitError;

/// Tolerance on the consistency `x_e - x_s = 1` of the Table I hip coefficients.
const HIP_TRAVEL_TOLERANCE: f64 = 1e-9;

/// The dimensionless coefficients of Table I. Every key is required in JSON (a missing one is
/// an error naming it); [`Pattern::default`] holds the paper's values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pattern {
    /// Hip position at the start of SSP relative to the stance ankle, in units of the SSP
    /// hip travel `s_c D_s`: `x_s = x_s_coef s_c D_s` (Table I: -0.545).
    pub x_s: f64,
    /// Hip position at the end of SSP relative to the stance ankle, in units of `s_c D_s`
    /// (Table I: 0.455). Must equal `1 + x_s` since the hip travels `s_c D_s` during SSP.
    pub x_e: f64,
    /// Toe-off foot angle in units of `D_s / (l_a + l_sh + l_th)`: `theta_s = theta D_s /
    /// (l_a + l_sh + l_th)`, `theta_e = -theta_s` (Table I: 0.28).
    pub theta: f64,
    /// Horizontal position of the swing ankle's apex in units of `D_s`: `d = apex_x D_s`
    /// (Table I: -0.37).
    pub apex_x: f64,
    /// Height `h` of the swing ankle's apex, in m (Table I: 0.2).
    pub apex_height: f64,
    /// `H_max` is the straight-leg hip height at half a step less this, in m (Table I: 0.06).
    pub hip_margin: f64,
    /// `H_max - H_min`, the hip's vertical travel, in m (Table I: 0.02).
    pub hip_bob: f64,
}

impl Default for Pattern {
    /// The values of Table I.
    fn default() -> Pattern {
        Pattern {
            x_s: -0.545,
            x_e: 0.455,
            theta: 0.28,
            apex_x: -0.37,
            apex_height: 0.2,
            hip_margin: 0.06,
            hip_bob: 0.02,
        }
    }
}

/// One step's walking specification: the gait file of README.md "Inputs".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gait {
    /// Step length `D_s`, in m.
    pub step_length: f64,
    /// Fraction `s_c` of the step spent in single support, in `(0, 1)`.
    pub s_c: f64,
    /// Coulomb friction coefficient `mu` of the feet on the ground.
    pub mu: f64,
    /// Table I coefficients (required in JSON, every key).
    pub pattern: Pattern,
}

/// The ranges [`Gait::validate`] accepts, beyond which the walking pattern overflows (an
/// apex height or a hip margin of 1e308) or degenerates (a step of 1e-6 m); conditions that
/// involve the robot's dimensions are [`crate::WalkingPattern::new`]'s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitRanges {
    /// Step length `D_s`: 0.001 to 400 m (and shorter than the straight legs allow).
    pub step_length: Range,
    /// Friction coefficient `mu`: 0.001 to 10000.
    pub mu: Range,
    /// The dimensionless coefficients `x_s`, `theta` and `apex_x`: -10 to 10.
    pub coefficient: Range,
    /// Height of the swing ankle's apex: 0.001 to 100 m.
    pub apex_height: Range,
    /// `hip_margin` and `hip_bob`: 0 to 100 m.
    pub hip_offset: Range,
}

impl GaitRanges {
    /// The ranges of the model (documented in `docs/bad_input.md`).
    pub const MODEL: GaitRanges = GaitRanges {
        step_length: Range {
            min: 1e-3,
            max: 400.0,
            unit: "m",
        },
        mu: Range {
            min: 1e-3,
            max: 1e4,
            unit: "",
        },
        coefficient: Range {
            min: -10.0,
            max: 10.0,
            unit: "",
        },
        apex_height: Range {
            min: 1e-3,
            max: 100.0,
            unit: "m",
        },
        hip_offset: Range {
            min: 0.0,
            max: 100.0,
            unit: "m",
        },
    };
}

/// `v` in `range`, or the error naming `field`.
pub(crate) fn in_range(field: &str, v: f64, range: Range) -> Result<(), GaitError> {
    range
        .check(v)
        .map_err(|reason| GaitError::invalid(field, reason))
}

impl Gait {
    /// Parse and validate a gait from JSON text. `origin` names the source in errors.
    ///
    /// Errors: [`GaitError::Parse`] for malformed JSON, a missing, unknown or duplicate
    /// field, a value of the wrong type, a NaN or infinity token, or a JSON array where an
    /// object with named keys is expected, each naming the field (see
    /// [`stride_dynamics::error::json_error_message`]); [`GaitError::Invalid`] from
    /// [`Gait::validate`].
    pub fn from_json_str(text: &str, origin: &str) -> Result<Gait, GaitError> {
        let parse_error = |message: String| GaitError::Parse {
            origin: origin.to_string(),
            message,
        };
        named_fields(text, &[], "a gait").map_err(parse_error)?;
        let gait: Gait =
            serde_json::from_str(text).map_err(|e| parse_error(json_error_message(text, &e)))?;
        gait.validate()?;
        Ok(gait)
    }

    /// Read, parse and validate a gait file: UTF-8 text (see
    /// [`stride_dynamics::error::read_text`]), then [`Gait::from_json_str`].
    pub fn from_path(path: &Path) -> Result<Gait, GaitError> {
        let (origin, text) = read_gait_file(path)?;
        Gait::from_json_str(&text, &origin)
    }

    /// The same gait with another step length `D_s` (the `--step-length` override of
    /// `stride solve`), validated.
    pub fn with_step_length(self, step_length: f64) -> Result<Gait, GaitError> {
        let gait = Gait {
            step_length,
            ..self
        };
        gait.validate()?;
        Ok(gait)
    }

    /// Check the values that do not depend on the robot: each finite and in its range of
    /// [`GaitRanges::MODEL`] (`step_length`, `mu`, `apex_height` positive, `hip_margin`,
    /// `hip_bob` non-negative), `0 < s_c < 1`, and `x_e = 1 + x_s` (the hip moves `s_c D_s`
    /// during SSP, Eq 15). Conditions that involve the robot's dimensions are checked by
    /// [`crate::WalkingPattern::new`].
    pub fn validate(&self) -> Result<(), GaitError> {
        let r = GaitRanges::MODEL;
        in_range("step_length", self.step_length, r.step_length)?;
        if !self.s_c.is_finite() {
            return Err(GaitError::invalid(
                "s_c",
                format!("must be a finite number, got {}", self.s_c),
            ));
        }
        if !(self.s_c > 0.0 && self.s_c < 1.0) {
            return Err(GaitError::invalid(
                "s_c",
                format!(
                    "must lie strictly between 0 and 1 (both phases must exist), got {}",
                    Num(self.s_c)
                ),
            ));
        }
        in_range("mu", self.mu, r.mu)?;
        let p = &self.pattern;
        in_range("pattern.x_s", p.x_s, r.coefficient)?;
        in_range("pattern.x_e", p.x_e, r.coefficient)?;
        in_range("pattern.theta", p.theta, r.coefficient)?;
        in_range("pattern.apex_x", p.apex_x, r.coefficient)?;
        in_range("pattern.apex_height", p.apex_height, r.apex_height)?;
        in_range("pattern.hip_margin", p.hip_margin, r.hip_offset)?;
        in_range("pattern.hip_bob", p.hip_bob, r.hip_offset)?;
        if (p.x_e - p.x_s - 1.0).abs() > HIP_TRAVEL_TOLERANCE {
            return Err(GaitError::invalid(
                "pattern.x_e",
                format!(
                    "must equal 1 + x_s = {} (the hip travels s_c D_s during single support, \
                     from x_s s_c D_s to x_e s_c D_s), got {}",
                    Num(1.0 + p.x_s),
                    Num(p.x_e)
                ),
            ));
        }
        Ok(())
    }
}

/// The text of the gait file at `path` ([`read_text`]) with its origin (the path as text):
/// an unreadable file is [`GaitError::Io`], bytes that are not UTF-8 text
/// [`GaitError::Parse`].
pub(crate) fn read_gait_file(path: &Path) -> Result<(String, String), GaitError> {
    let origin = path.display().to_string();
    match read_text(path) {
        Ok(text) => Ok((origin, text)),
        Err(TextError::Unreadable(message)) => Err(GaitError::Io { origin, message }),
        Err(TextError::Encoding(message)) => Err(GaitError::Parse { origin, message }),
    }
}
