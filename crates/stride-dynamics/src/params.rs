//! Constant robot parameters (Tables II and III of the paper), read from JSON and validated.
//!
//! The model is immutable: everything that depends on the state `q` is computed by the
//! functions of the other modules from a [`Robot`] and plain values.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

use crate::coords::Segment;
use crate::error::{named_fields, read_model_file, ModelError, Num};

/// Centre-of-mass position of a foot, in the foot's own frame.
///
/// JSON accepts either a number (forward offset from the ankle joint, at the ankle's height)
/// or a pair `[forward, below]` (forward offset from the ankle and depth below it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FootCom {
    /// Forward offset from the ankle joint, at the ankle's height.
    Forward(f64),
    /// `[forward, below]`: forward offset from the ankle and depth below it.
    Offset([f64; 2]),
}

impl FootCom {
    /// `(forward, below)` offsets from the ankle joint, in the foot's frame.
    pub fn offsets(self) -> (f64, f64) {
        match self {
            FootCom::Forward(f) => (f, 0.0),
            FootCom::Offset([f, b]) => (f, b),
        }
    }
}

/// Reads a number or a pair; any other JSON value is rejected with a message that says what
/// the foot's `com` must look like.
impl<'de> Deserialize<'de> for FootCom {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<FootCom, D::Error> {
        struct FootComVisitor;

        impl<'de> Visitor<'de> for FootComVisitor {
            type Value = FootCom;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "the foot's centre of mass `com`: a number (forward offset from the ankle) \
                     or a pair [forward, below]",
                )
            }

            fn visit_f64<E: de::Error>(self, v: f64) -> Result<FootCom, E> {
                Ok(FootCom::Forward(v))
            }

            fn visit_i64<E: de::Error>(self, v: i64) -> Result<FootCom, E> {
                Ok(FootCom::Forward(v as f64))
            }

            fn visit_u64<E: de::Error>(self, v: u64) -> Result<FootCom, E> {
                Ok(FootCom::Forward(v as f64))
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FootCom, A::Error> {
                let forward: f64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let below: f64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(FootCom::Offset([forward, below]))
            }
        }

        deserializer.deserialize_any(FootComVisitor)
    }
}

/// One rigid link of the leg or the trunk.
///
/// `com` is the distance of the centre of mass from the proximal joint along the link
/// (shin: from the knee; thigh: from the hip; trunk: from the hip upward).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Length of the link in m.
    pub length: f64,
    /// Mass in kg.
    pub mass: f64,
    /// Moment of inertia about the link's own centre of mass, in kg m^2.
    pub inertia: f64,
    /// Centre-of-mass distance from the proximal joint along the link, in m.
    pub com: f64,
}

/// The foot link: same physical quantities as [`Link`], with a centre of mass given in the
/// foot's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootLink {
    /// Length of the foot (heel to toe) in m; informative, the contact geometry is in
    /// [`FootGeometry`].
    pub length: f64,
    /// Mass in kg.
    pub mass: f64,
    /// Moment of inertia about the foot's centre of mass, in kg m^2.
    pub inertia: f64,
    /// Centre-of-mass position relative to the ankle joint.
    pub com: FootCom,
}

/// The four link types of the 7-link biped; both legs are identical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Links {
    /// Foot (two of them).
    pub foot: FootLink,
    /// Shin (two of them).
    pub shin: Link,
    /// Thigh (two of them).
    pub thigh: Link,
    /// Trunk (one).
    pub trunk: Link,
}

/// Contact geometry of the foot: heel `l_h` behind, toe `l_f` ahead of, and sole `l_a`
/// below the ankle joint (Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootGeometry {
    /// `l_h`: heel distance behind the ankle, in m.
    pub heel: f64,
    /// `l_f`: toe distance ahead of the ankle, in m.
    pub toe: f64,
    /// `l_a`: height of the ankle above the sole, in m.
    pub height: f64,
}

/// Symmetric joint torque limits `|tau| <= tau_max`, in N m, the same on both legs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueLimits {
    /// Ankle torque limit.
    pub ankle: f64,
    /// Knee torque limit.
    pub knee: f64,
    /// Hip torque limit.
    pub hip: f64,
}

impl TorqueLimits {
    /// The six limits in the order of the joint torques: stance ankle, knee, hip; swing hip,
    /// knee, ankle.
    pub fn as_array(&self) -> [f64; 6] {
        [
            self.ankle, self.knee, self.hip, self.hip, self.knee, self.ankle,
        ]
    }
}

/// The constant parameters of the planar 7-link biped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Human-readable name of the parameter set.
    pub name: String,
    /// Gravitational acceleration in m/s^2 (positive, acting along `-z`).
    pub gravity: f64,
    /// Link parameters.
    pub links: Links,
    /// Foot contact geometry.
    pub foot_geometry: FootGeometry,
    /// Joint torque limits.
    pub torque_limits: TorqueLimits,
}

/// The closed interval of values a quantity may take, with its unit for messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Unit of the quantity (empty when dimensionless).
    pub unit: &'static str,
}

impl Range {
    /// Why `v` is rejected, or `Ok` when it lies in the range: not finite; not positive
    /// (for a range above zero) or negative (for one from zero), which names the sign; or
    /// outside the range, which states it (`must be between 0.01 and 1000 m/s^2, the range
    /// of the model, got 1e-20`).
    pub fn check(&self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("must be a finite number, got {v}"));
        }
        if self.min > 0.0 && v <= 0.0 {
            return Err(format!("must be positive, got {}", Num(v)));
        }
        if self.min == 0.0 && v < 0.0 {
            return Err(format!("must not be negative, got {}", Num(v)));
        }
        if !(self.min..=self.max).contains(&v) {
            return Err(format!(
                "must be {self}, the range of the model, got {}",
                Num(v)
            ));
        }
        Ok(())
    }
}

/// `between MIN and MAX UNIT`.
impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "between {} and {}", Num(self.min), Num(self.max))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// The ranges [`Robot::validate`] accepts. They are wide (the paper's robot is well inside
/// each) and keep every product of the model finite and its tolerances meaningful: outside
/// them a gravity of 1e-20 stalls the profile, a mass or a length of 1e308 overflows the
/// mass matrix, and the solver would report a box artefact as a diagnosis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotRanges {
    /// Gravitational acceleration: 0.01 to 1000 m/s^2.
    pub gravity: Range,
    /// Link lengths, ankle height: 0.001 to 100 m.
    pub length: Range,
    /// Heel and toe distances: 0 to 100 m.
    pub foot_offset: Range,
    /// Link masses: 1e-6 to 1e6 kg.
    pub mass: Range,
    /// Moments of inertia: 0 to 1e6 kg m^2.
    pub inertia: Range,
    /// Torque limits: 1e-6 to 1e9 N m.
    pub torque_limit: Range,
}

impl RobotRanges {
    /// The ranges of the model (documented in `docs/bad_input.md`).
    pub const MODEL: RobotRanges = RobotRanges {
        gravity: Range {
            min: 0.01,
            max: 1000.0,
            unit: "m/s^2",
        },
        length: Range {
            min: 1e-3,
            max: 100.0,
            unit: "m",
        },
        foot_offset: Range {
            min: 0.0,
            max: 100.0,
            unit: "m",
        },
        mass: Range {
            min: 1e-6,
            max: 1e6,
            unit: "kg",
        },
        inertia: Range {
            min: 0.0,
            max: 1e6,
            unit: "kg m^2",
        },
        torque_limit: Range {
            min: 1e-6,
            max: 1e9,
            unit: "N m",
        },
    };
}

/// `v` in `range`, or the error naming `field`.
fn check_range(field: &str, v: f64, range: Range) -> Result<(), ModelError> {
    range
        .check(v)
        .map_err(|reason| ModelError::invalid(field, reason))
}

fn check_finite(field: &str, v: f64) -> Result<(), ModelError> {
    if !v.is_finite() {
        return Err(ModelError::invalid(
            field,
            format!("must be a finite number, got {v}"),
        ));
    }
    Ok(())
}

/// `0 <= v <= hi`, for a centre of mass that must lie on its link.
fn check_within(field: &str, v: f64, hi: f64, what: &str) -> Result<(), ModelError> {
    check_finite(field, v)?;
    if (0.0..=hi).contains(&v) {
        Ok(())
    } else {
        Err(ModelError::invalid(
            field,
            format!(
                "must lie between 0 and {} ({what}), got {}",
                Num(hi),
                Num(v)
            ),
        ))
    }
}

impl Robot {
    /// Parse and validate a robot from JSON text. `origin` names the source in errors.
    ///
    /// Errors: [`ModelError::Parse`] for malformed JSON, a missing, unknown or duplicate
    /// field, a value of the wrong type, a NaN or infinity token, or a JSON array where an
    /// object with named keys is expected (only the foot's `com` may be an array), each
    /// naming the field (see [`crate::error::json_error_message`]);
    /// [`ModelError::Invalid`] from [`Robot::validate`].
    pub fn from_json_str(text: &str, origin: &str) -> Result<Robot, ModelError> {
        let robot: Robot =
            serde_json::from_str(text).map_err(|e| ModelError::parse(origin, text, &e))?;
        named_fields(text, &["links.foot.com"], "a robot").map_err(|message| {
            ModelError::Parse {
                origin: origin.to_string(),
                message,
            }
        })?;
        robot.validate()?;
        Ok(robot)
    }

    /// Read, parse and validate a robot file: UTF-8 text (see
    /// [`crate::error::read_text`]), then [`Robot::from_json_str`].
    pub fn from_path(path: &Path) -> Result<Robot, ModelError> {
        let (origin, text) = read_model_file(path)?;
        Robot::from_json_str(&text, &origin)
    }

    /// Check every physical quantity: finite and in its range of [`RobotRanges::MODEL`]
    /// (gravity, lengths, masses, the ankle height and the torque limits positive; inertias,
    /// heel and toe distances non-negative), with `heel + toe > 0`; every centre of mass on its link: `0 <= com <=
    /// length` for shin, thigh and trunk, and the foot's inside the foot (`-heel <= forward
    /// <= toe`, `0 <= below <= height`). A centre of mass outside its link is most often a
    /// length in the wrong unit.
    pub fn validate(&self) -> Result<(), ModelError> {
        let r = RobotRanges::MODEL;
        check_range("gravity", self.gravity, r.gravity)?;
        let f = &self.links.foot;
        check_range("links.foot.length", f.length, r.length)?;
        check_range("links.foot.mass", f.mass, r.mass)?;
        check_range("links.foot.inertia", f.inertia, r.inertia)?;
        let (fwd, below) = f.com.offsets();
        check_finite("links.foot.com", fwd)?;
        check_finite("links.foot.com", below)?;
        for (name, l) in [
            ("shin", &self.links.shin),
            ("thigh", &self.links.thigh),
            ("trunk", &self.links.trunk),
        ] {
            check_range(&format!("links.{name}.length"), l.length, r.length)?;
            check_range(&format!("links.{name}.mass"), l.mass, r.mass)?;
            check_range(&format!("links.{name}.inertia"), l.inertia, r.inertia)?;
            check_within(
                &format!("links.{name}.com"),
                l.com,
                l.length,
                "its distance from the proximal joint along the link",
            )?;
        }
        let g = &self.foot_geometry;
        check_range("foot_geometry.heel", g.heel, r.foot_offset)?;
        check_range("foot_geometry.toe", g.toe, r.foot_offset)?;
        check_range("foot_geometry.height", g.height, r.length)?;
        if g.heel + g.toe <= 0.0 {
            return Err(ModelError::invalid(
                "foot_geometry",
                "heel + toe must be positive: the foot needs a support length".to_string(),
            ));
        }
        if !(-g.heel..=g.toe).contains(&fwd) {
            return Err(ModelError::invalid(
                "links.foot.com",
                format!(
                    "the forward offset must lie between -heel = {} and toe = {} (inside the \
                     foot), got {}",
                    Num(-g.heel),
                    Num(g.toe),
                    Num(fwd)
                ),
            ));
        }
        check_within(
            "links.foot.com",
            below,
            g.height,
            "the depth below the ankle: between the ankle and the sole",
        )?;
        let t = &self.torque_limits;
        check_range("torque_limits.ankle", t.ankle, r.torque_limit)?;
        check_range("torque_limits.knee", t.knee, r.torque_limit)?;
        check_range("torque_limits.hip", t.hip, r.torque_limit)?;
        Ok(())
    }

    /// Mass of one of the seven segments, in kg.
    pub fn segment_mass(&self, segment: Segment) -> f64 {
        let l = &self.links;
        match segment {
            Segment::StanceFoot | Segment::SwingFoot => l.foot.mass,
            Segment::StanceShin | Segment::SwingShin => l.shin.mass,
            Segment::StanceThigh | Segment::SwingThigh => l.thigh.mass,
            Segment::Trunk => l.trunk.mass,
        }
    }

    /// Moment of inertia of one segment about its own centre of mass, in kg m^2.
    pub fn segment_inertia(&self, segment: Segment) -> f64 {
        let l = &self.links;
        match segment {
            Segment::StanceFoot | Segment::SwingFoot => l.foot.inertia,
            Segment::StanceShin | Segment::SwingShin => l.shin.inertia,
            Segment::StanceThigh | Segment::SwingThigh => l.thigh.inertia,
            Segment::Trunk => l.trunk.inertia,
        }
    }

    /// Total mass of the robot (two feet, shins, thighs and the trunk), in kg.
    pub fn total_mass(&self) -> f64 {
        let l = &self.links;
        2.0 * (l.foot.mass + l.shin.mass + l.thigh.mass) + l.trunk.mass
    }
}
