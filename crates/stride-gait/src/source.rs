//! The path interface of a step, and the gait file that gives it (docs/own_gait.md).
//!
//! A step needs from its walking pattern the posture and its path derivatives at any `s`
//! of a phase, the end `s_c` of single support, the step length and the friction
//! coefficient: the [`StepPath`] trait. Two producers implement it: the paper's Table I
//! pattern ([`WalkingPattern`]) and a knot path ([`KnotPath`]); [`AnyPath`] holds either, a
//! plain enum matched per call, so the Table I hot path is the same code as before and
//! allocates nothing. [`GaitSpec`] reads either kind of gait file.

use std::path::Path;

use serde::{Deserialize, Serialize};
use stride_dynamics::error::{json_error_message, named_fields};

use crate::gait::read_gait_file;
use stride_dynamics::contact::FrictionCones;
use stride_dynamics::{Angles, Robot};

use crate::error::GaitError;
use crate::gait::Gait;
use crate::knots::{KnotGait, KnotPath, KnotTable};
use crate::path_point::{PathPoint, Phase};
use crate::walking_pattern::WalkingPattern;

/// What the step assembly and the path projection need of a walking pattern.
pub trait StepPath {
    /// End `s_c` of the single support phase.
    fn s_c(&self) -> f64;
    /// Coulomb friction coefficient `mu`.
    fn mu(&self) -> f64;
    /// Step length `D_s`, in m.
    fn step_length(&self) -> f64;
    /// The friction-dependent matrices of the constraint rows at `mu`
    /// ([`FrictionCones::new`], kept from the construction).
    fn friction(&self) -> &FrictionCones;
    /// `q`, `q'`, `q''` at `s` in `phase` with the sines and cosines of the seven angles.
    fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError>;
}

impl StepPath for WalkingPattern {
    fn s_c(&self) -> f64 {
        WalkingPattern::s_c(self)
    }
    fn mu(&self) -> f64 {
        WalkingPattern::mu(self)
    }
    fn step_length(&self) -> f64 {
        WalkingPattern::step_length(self)
    }
    fn friction(&self) -> &FrictionCones {
        WalkingPattern::friction(self)
    }
    fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        WalkingPattern::point_and_angles(self, s, phase)
    }
}

impl StepPath for KnotPath {
    fn s_c(&self) -> f64 {
        KnotPath::s_c(self)
    }
    fn mu(&self) -> f64 {
        KnotPath::mu(self)
    }
    fn step_length(&self) -> f64 {
        KnotPath::step_length(self)
    }
    fn friction(&self) -> &FrictionCones {
        KnotPath::friction(self)
    }
    fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        KnotPath::point_and_angles(self, s, phase)
    }
}

/// The terms every gait has: step length, end of single support, friction coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepTerms {
    /// Step length `D_s`, in m.
    pub step_length: f64,
    /// End `s_c` of the single support phase.
    pub s_c: f64,
    /// Coulomb friction coefficient `mu`.
    pub mu: f64,
}

impl From<&Gait> for StepTerms {
    fn from(g: &Gait) -> StepTerms {
        StepTerms {
            step_length: g.step_length,
            s_c: g.s_c,
            mu: g.mu,
        }
    }
}

impl From<&StepTerms> for StepTerms {
    fn from(t: &StepTerms) -> StepTerms {
        *t
    }
}

/// A knot gait with its knots read and its `s_c` from the schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotSpec {
    /// The gait file's content.
    pub gait: KnotGait,
    /// The knot file's rows.
    pub table: KnotTable,
    /// End of single support (the schedule's first phase).
    pub s_c: f64,
}

/// A gait file of either kind: a Table I pattern (`"pattern"`) or a knot path (`"path"`).
#[derive(Debug, Clone, PartialEq)]
pub enum GaitSpec {
    /// The paper's Table I pattern.
    Pattern(Gait),
    /// A knot path with its contact schedule.
    Knots(KnotSpec),
}

impl From<Gait> for GaitSpec {
    fn from(g: Gait) -> GaitSpec {
        GaitSpec::Pattern(g)
    }
}

impl GaitSpec {
    /// Parse a gait file's text: a knot gait if it has the key `path`
    /// ([`KnotGait`], its knot file read relative to `base`), else a Table I gait
    /// ([`Gait::from_json_str`]). `origin` names the source in errors.
    ///
    /// Errors: those of [`Gait::from_json_str`]; for a knot gait the same parse errors
    /// naming the field, [`GaitError::Invalid`] from [`KnotGait::validate`] or when both
    /// `pattern` and `path` are given, and the knot file's errors ([`KnotTable::from_path`]).
    pub fn from_json_str(text: &str, origin: &str, base: &Path) -> Result<GaitSpec, GaitError> {
        let parse_error = |message: String| GaitError::Parse {
            origin: origin.to_string(),
            message,
        };
        let keys = serde_json::from_str::<serde_json::Value>(text).ok();
        let has = |k: &str| keys.as_ref().and_then(|v| v.get(k)).is_some();
        if !has("path") {
            return Gait::from_json_str(text, origin).map(GaitSpec::Pattern);
        }
        if has("pattern") {
            return Err(GaitError::invalid(
                "path",
                "give either `pattern` (a Table I gait) or `path` (a knot path), not both"
                    .to_string(),
            ));
        }
        named_fields(text, &["path.schedule"], "a knot gait").map_err(parse_error)?;
        let gait: KnotGait =
            serde_json::from_str(text).map_err(|e| parse_error(json_error_message(text, &e)))?;
        gait.validate()?;
        let table = KnotTable::from_path(&gait.knot_file(base))?;
        let s_c = gait.s_c()?;
        Ok(GaitSpec::Knots(KnotSpec { gait, table, s_c }))
    }

    /// Read and parse a gait file of either kind ([`GaitSpec::from_json_str`], a knot file
    /// relative to the gait file's folder).
    pub fn from_path(path: &Path) -> Result<GaitSpec, GaitError> {
        let (origin, text) = read_gait_file(path)?;
        let base = path.parent().unwrap_or_else(|| Path::new("."));
        GaitSpec::from_json_str(&text, &origin, base)
    }

    /// The Table I gait, if it is one.
    pub fn table_i(&self) -> Option<&Gait> {
        match self {
            GaitSpec::Pattern(g) => Some(g),
            GaitSpec::Knots(_) => None,
        }
    }

    /// Step length, `s_c` and `mu`.
    pub fn terms(&self) -> StepTerms {
        match self {
            GaitSpec::Pattern(g) => g.into(),
            GaitSpec::Knots(k) => StepTerms {
                step_length: k.gait.step_length,
                s_c: k.s_c,
                mu: k.gait.mu,
            },
        }
    }

    /// The same gait with another step length (`--step-length`); only a Table I gait has
    /// one to change ([`GaitError::Invalid`] on `step_length` for a knot gait, whose step
    /// is fixed by its knots).
    pub fn with_step_length(self, step_length: f64) -> Result<GaitSpec, GaitError> {
        match self {
            GaitSpec::Pattern(g) => g.with_step_length(step_length).map(GaitSpec::Pattern),
            GaitSpec::Knots(_) => Err(GaitError::invalid(
                "step_length",
                "a knot gait's step length is fixed by its knots; it cannot be overridden"
                    .to_string(),
            )),
        }
    }
}

/// Either producer of the path interface ([`StepPath`]).
// One value per step; the Table I pattern holds its polynomials inline.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum AnyPath {
    /// The Table I pattern.
    TableI(WalkingPattern),
    /// A knot path.
    Knots(KnotPath),
}

impl AnyPath {
    /// The checked path of `spec` for `robot` ([`WalkingPattern::new`], [`KnotPath::new`]).
    pub fn new(robot: &Robot, spec: &GaitSpec) -> Result<AnyPath, GaitError> {
        match spec {
            GaitSpec::Pattern(g) => WalkingPattern::new(robot, g).map(AnyPath::TableI),
            GaitSpec::Knots(k) => KnotPath::new(robot, &k.gait, &k.table).map(AnyPath::Knots),
        }
    }

    /// The Table I pattern, if it is one.
    pub fn table_i(&self) -> Option<&WalkingPattern> {
        match self {
            AnyPath::TableI(p) => Some(p),
            AnyPath::Knots(_) => None,
        }
    }

    /// The knot path, if it is one.
    pub fn knots(&self) -> Option<&KnotPath> {
        match self {
            AnyPath::TableI(_) => None,
            AnyPath::Knots(k) => Some(k),
        }
    }

    /// End `s_c` of the single support phase.
    pub fn s_c(&self) -> f64 {
        match self {
            AnyPath::TableI(p) => p.s_c(),
            AnyPath::Knots(k) => k.s_c(),
        }
    }

    /// Coulomb friction coefficient `mu`.
    pub fn mu(&self) -> f64 {
        match self {
            AnyPath::TableI(p) => p.mu(),
            AnyPath::Knots(k) => k.mu(),
        }
    }

    /// Step length `D_s`, in m.
    pub fn step_length(&self) -> f64 {
        match self {
            AnyPath::TableI(p) => p.step_length(),
            AnyPath::Knots(k) => k.step_length(),
        }
    }

    /// The friction-dependent matrices of the constraint rows at the gait's `mu`.
    pub fn friction(&self) -> &FrictionCones {
        match self {
            AnyPath::TableI(p) => p.friction(),
            AnyPath::Knots(k) => k.friction(),
        }
    }

    /// The same path with friction coefficient `mu`.
    pub fn with_mu(&self, mu: f64) -> AnyPath {
        match self {
            AnyPath::TableI(p) => AnyPath::TableI(p.with_mu(mu)),
            AnyPath::Knots(k) => AnyPath::Knots(k.with_mu(mu)),
        }
    }

    /// `q`, `q'`, `q''` at `s` in `phase`, with the sines and cosines of the angles.
    pub fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        match self {
            AnyPath::TableI(p) => p.point_and_angles(s, phase),
            AnyPath::Knots(k) => k.point_and_angles(s, phase),
        }
    }

    /// `q`, `q'`, `q''` at `s` in `phase`.
    pub fn point(&self, s: f64, phase: Phase) -> Result<PathPoint, GaitError> {
        Ok(self.point_and_angles(s, phase)?.0)
    }

    /// The phase that holds at `s`: single support for `s <= s_c`, double support after.
    pub fn phase_at(&self, s: f64) -> Phase {
        if s <= self.s_c() {
            Phase::Ssp
        } else {
            Phase::Dsp
        }
    }
}

impl StepPath for AnyPath {
    fn s_c(&self) -> f64 {
        AnyPath::s_c(self)
    }
    fn mu(&self) -> f64 {
        AnyPath::mu(self)
    }
    fn step_length(&self) -> f64 {
        AnyPath::step_length(self)
    }
    fn friction(&self) -> &FrictionCones {
        AnyPath::friction(self)
    }
    fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        AnyPath::point_and_angles(self, s, phase)
    }
}
