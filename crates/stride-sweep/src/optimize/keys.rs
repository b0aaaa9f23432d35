//! The keys of a gait that an optimization varies, and their bounds.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use stride_dynamics::error::significant;
use stride_gait::Gait;

use crate::error::OptimizeError;
use crate::sweep::GRID_DIGITS;

/// A numeric key of the gait file that can be varied: the step length, `s_c`, or a key of
/// the walking pattern (`x_s` and `x_e` are one key: setting either sets the other by
/// `x_e = 1 + x_s`). `mu` is not one: it is the ground's, not the gait's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Key {
    /// `step_length`, m.
    StepLength,
    /// `s_c`.
    SC,
    /// `pattern.x_s` (with `x_e = 1 + x_s`).
    XS,
    /// `pattern.x_e` (with `x_s = x_e - 1`).
    XE,
    /// `pattern.theta`.
    Theta,
    /// `pattern.apex_x`.
    ApexX,
    /// `pattern.apex_height`, m.
    ApexHeight,
    /// `pattern.hip_margin`, m.
    HipMargin,
    /// `pattern.hip_bob`, m.
    HipBob,
}

impl Key {
    /// Every key, in the order of the gait file.
    pub const ALL: [Key; 9] = [
        Key::StepLength,
        Key::SC,
        Key::XS,
        Key::XE,
        Key::Theta,
        Key::ApexX,
        Key::ApexHeight,
        Key::HipMargin,
        Key::HipBob,
    ];

    /// The names of [`Key::ALL`], as `--vary` and the JSON files spell them.
    pub const NAMES: [&'static str; 9] = [
        "step_length",
        "s_c",
        "x_s",
        "x_e",
        "theta",
        "apex_x",
        "apex_height",
        "hip_margin",
        "hip_bob",
    ];

    /// The key's name (the gait file's key without `pattern.`).
    pub fn name(self) -> &'static str {
        match self {
            Key::StepLength => "step_length",
            Key::SC => "s_c",
            Key::XS => "x_s",
            Key::XE => "x_e",
            Key::Theta => "theta",
            Key::ApexX => "apex_x",
            Key::ApexHeight => "apex_height",
            Key::HipMargin => "hip_margin",
            Key::HipBob => "hip_bob",
        }
    }

    /// The key's unit (`m` or empty).
    pub fn unit(self) -> &'static str {
        match self {
            Key::StepLength | Key::ApexHeight | Key::HipMargin | Key::HipBob => "m",
            _ => "",
        }
    }

    /// The key's value in `gait`.
    pub fn get(self, gait: &Gait) -> f64 {
        let p = &gait.pattern;
        match self {
            Key::StepLength => gait.step_length,
            Key::SC => gait.s_c,
            Key::XS => p.x_s,
            Key::XE => p.x_e,
            Key::Theta => p.theta,
            Key::ApexX => p.apex_x,
            Key::ApexHeight => p.apex_height,
            Key::HipMargin => p.hip_margin,
            Key::HipBob => p.hip_bob,
        }
    }

    /// Set the key to `v` in `gait` (`x_s` and `x_e` together).
    pub fn set(self, gait: &mut Gait, v: f64) {
        let p = &mut gait.pattern;
        match self {
            Key::StepLength => gait.step_length = v,
            Key::SC => gait.s_c = v,
            Key::XS => {
                p.x_s = v;
                p.x_e = 1.0 + v;
            }
            Key::XE => {
                p.x_e = v;
                p.x_s = v - 1.0;
            }
            Key::Theta => p.theta = v,
            Key::ApexX => p.apex_x = v,
            Key::ApexHeight => p.apex_height = v,
            Key::HipMargin => p.hip_margin = v,
            Key::HipBob => p.hip_bob = v,
        }
    }

    /// The key with the tied one named alike (`x_e` counts as `x_s`), to find a key varied
    /// twice.
    fn root(self) -> Key {
        if self == Key::XE {
            Key::XS
        } else {
            self
        }
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Key {
    type Err = OptimizeError;

    /// A name of [`Key::NAMES`] (with or without `pattern.`).
    fn from_str(text: &str) -> Result<Key, OptimizeError> {
        let name = text.trim();
        let name = name.strip_prefix("pattern.").unwrap_or(name);
        Key::NAMES
            .iter()
            .position(|&n| n == name)
            .map(|i| Key::ALL[i])
            .ok_or_else(|| OptimizeError::UnknownKey {
                key: text.trim().to_string(),
            })
    }
}

/// A varied key and its range `lo..hi`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// The key.
    pub key: Key,
    /// The lower bound.
    pub lo: f64,
    /// The upper bound.
    pub hi: f64,
}

impl Bound {
    /// The value at the fraction `u` of the range, `u` clamped to `[0, 1]`, rounded to
    /// [`GRID_DIGITS`] significant digits as the sweep's grid values are (`0.585`, not
    /// `0.5850000000000001`).
    pub fn at(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u == 1.0 {
            self.hi
        } else {
            significant(self.lo + u * (self.hi - self.lo), GRID_DIGITS)
        }
    }

    /// The fraction of the range at which `v` lies (not clamped).
    pub fn fraction(&self, v: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo)
    }

    /// Check the range against `gait`: `lo < hi`, both finite, and each a value the gait
    /// file accepts for the key ([`Gait::validate`], with the other keys of `gait`).
    pub fn check(&self, gait: &Gait) -> Result<(), OptimizeError> {
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo < self.hi) {
            return Err(OptimizeError::EmptyRange {
                key: self.key.to_string(),
                lo: self.lo,
                hi: self.hi,
            });
        }
        for value in [self.lo, self.hi] {
            let mut g = *gait;
            self.key.set(&mut g, value);
            g.validate().map_err(|source| OptimizeError::OutOfRange {
                key: self.key.to_string(),
                value,
                source,
            })?;
        }
        Ok(())
    }
}

impl FromStr for Bound {
    type Err = OptimizeError;

    /// `KEY=LO..HI`, e.g. `step_length=0.3..0.6` (spaces allowed around the parts).
    fn from_str(text: &str) -> Result<Bound, OptimizeError> {
        let syntax = || OptimizeError::BoundSyntax {
            text: text.to_string(),
        };
        let (key, range) = text.split_once('=').ok_or_else(syntax)?;
        let (lo, hi) = range.split_once("..").ok_or_else(syntax)?;
        let number = |s: &str| s.trim().parse::<f64>().map_err(|_| syntax());
        Ok(Bound {
            key: key.parse()?,
            lo: number(lo)?,
            hi: number(hi)?,
        })
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}..{}", self.key, self.lo, self.hi)
    }
}

/// The default set of varied keys for `gait`: the step length from 0.5 to 1.5 times the
/// gait's, `s_c` from 0.5 to 0.95, and the pattern keys over ranges around Table I's values
/// (`x_s` -0.9..-0.1, `theta` 0..0.6, `apex_x` -0.8..0, `apex_height` 0.05..0.35 m,
/// `hip_margin` 0..0.15 m, `hip_bob` 0..0.06 m).
pub fn default_bounds(gait: &Gait) -> Vec<Bound> {
    let b = |key, lo, hi| Bound { key, lo, hi };
    vec![
        b(
            Key::StepLength,
            significant(0.5 * gait.step_length, GRID_DIGITS),
            significant(1.5 * gait.step_length, GRID_DIGITS),
        ),
        b(Key::SC, 0.5, 0.95),
        b(Key::XS, -0.9, -0.1),
        b(Key::Theta, 0.0, 0.6),
        b(Key::ApexX, -0.8, 0.0),
        b(Key::ApexHeight, 0.05, 0.35),
        b(Key::HipMargin, 0.0, 0.15),
        b(Key::HipBob, 0.0, 0.06),
    ]
}

/// Check a set of bounds against `gait`: at least one, each valid ([`Bound::check`]), no
/// key twice (`x_s` and `x_e` count as one).
pub fn check_bounds(bounds: &[Bound], gait: &Gait) -> Result<(), OptimizeError> {
    if bounds.is_empty() {
        return Err(OptimizeError::NoKeys);
    }
    for (i, b) in bounds.iter().enumerate() {
        b.check(gait)?;
        if bounds[..i].iter().any(|a| a.key.root() == b.key.root()) {
            return Err(OptimizeError::Duplicate {
                key: b.key.to_string(),
            });
        }
    }
    Ok(())
}

/// `gait` with the varied keys of `bounds` at the fractions `u` of their ranges.
pub fn gait_at(gait: &Gait, bounds: &[Bound], u: &[f64]) -> Gait {
    let mut g = *gait;
    for (b, &ui) in bounds.iter().zip(u) {
        b.key.set(&mut g, b.at(ui));
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_gait::Pattern;

    fn gait() -> Gait {
        Gait {
            step_length: 0.45,
            s_c: 0.8,
            mu: 0.2,
            pattern: Pattern::default(),
        }
    }

    #[test]
    fn bounds_read_from_text_and_name_what_is_wrong() {
        let b: Bound = "step_length=0.3..0.6"
            .parse()
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((b.key, b.lo, b.hi), (Key::StepLength, 0.3, 0.6));
        let b: Bound = " pattern.hip_bob = 0 .. 0.05"
            .parse()
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(b.key, Key::HipBob);
        for bad in ["step_length", "step_length=0.3", "s_c=a..0.9", "=0..1"] {
            let e = bad.parse::<Bound>().map(|_| ()).err();
            assert!(
                matches!(
                    e,
                    Some(OptimizeError::BoundSyntax { .. } | OptimizeError::UnknownKey { .. })
                ),
                "{bad}: {e:?}"
            );
        }
        let e = "mu=0.1..0.3".parse::<Bound>().err();
        assert!(matches!(e, Some(OptimizeError::UnknownKey { .. })), "{e:?}");
    }

    #[test]
    fn a_bound_is_checked_as_the_gait_value_it_becomes() {
        let g = gait();
        let ok = |text: &str| text.parse::<Bound>().and_then(|b| b.check(&g));
        assert!(ok("s_c=0.6..0.9").is_ok());
        assert!(matches!(
            ok("s_c=0.6..1.0"),
            Err(OptimizeError::OutOfRange { .. })
        ));
        assert!(matches!(
            ok("s_c=0.9..0.6"),
            Err(OptimizeError::EmptyRange { .. })
        ));
        assert!(matches!(
            ok("theta=0.2..0.2"),
            Err(OptimizeError::EmptyRange { .. })
        ));
        assert!(matches!(
            ok("apex_height=0..0.3"),
            Err(OptimizeError::OutOfRange { .. })
        ));
        let both = ["x_s=-0.6..-0.4", "x_e=0.4..0.6"].map(|t| t.parse::<Bound>());
        let both: Vec<Bound> = both
            .into_iter()
            .collect::<Result<_, _>>()
            .unwrap_or_default();
        assert!(matches!(
            check_bounds(&both, &g),
            Err(OptimizeError::Duplicate { .. })
        ));
        assert!(matches!(check_bounds(&[], &g), Err(OptimizeError::NoKeys)));
        assert!(check_bounds(&default_bounds(&g), &g).is_ok());
    }

    #[test]
    fn every_key_reads_back_from_its_name() {
        for (k, name) in Key::ALL.iter().zip(Key::NAMES) {
            assert_eq!(k.name(), name);
            assert_eq!(name.parse::<Key>().ok(), Some(*k));
            assert_eq!(format!("pattern.{name}").parse::<Key>().ok(), Some(*k));
        }
    }

    #[test]
    fn x_s_and_x_e_move_together() {
        let mut g = gait();
        Key::XE.set(&mut g, 0.5);
        assert_eq!((g.pattern.x_s, g.pattern.x_e), (-0.5, 0.5));
        Key::XS.set(&mut g, -0.3);
        assert_eq!((g.pattern.x_s, g.pattern.x_e), (-0.3, 0.7));
        assert!(g.validate().is_ok());
        let b = Bound {
            key: Key::Theta,
            lo: 0.0,
            hi: 0.5,
        };
        let at = gait_at(&gait(), &[b], &[1.7]);
        assert_eq!(at.pattern.theta, 0.5);
        assert_eq!(b.fraction(0.25), 0.5);
    }
}
