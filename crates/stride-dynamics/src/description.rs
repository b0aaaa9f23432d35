//! The robot description file for any planar legged robot: rigid links in a tree with
//! revolute joints on a floating planar base, the actuated joints with their torque limits,
//! and named contact points (docs/formats.md, "Robot tree file"; docs/model.md, "Generic
//! planar multibody model").
//!
//! The 7-link files of [`Robot`] keep working: [`Description::from_robot`] writes one in this
//! form, and [`Description::from_path`] reads either form.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

use crate::error::{named_fields, read_model_file, ModelError, Num};
use crate::params::{FootGeometry, Range, Robot, RobotRanges, TorqueLimits};

/// One rigid link of the tree.
///
/// Every vector is `[x, z]` in a link's own frame: origin at the link's joint (the base's
/// origin for the base), axes turned by the link's absolute angle `θ` as in docs/model.md,
/// `R(θ)(u_x, u_z) = (u_x cos θ + u_z sin θ, -u_x sin θ + u_z cos θ)`; at `θ = 0` the frame is
/// the ground frame (`x` forward, `z` up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Name of the link, unique in the file.
    pub name: String,
    /// Name of the parent link; absent for the base (exactly one link has no parent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// Position of the revolute joint to the parent, in the parent's frame, in m; absent
    /// for the base (its origin is the base position `(x, z)` of the coordinates).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<[f64; 2]>,
    /// Length of the link in m (informative: drawings and messages; the geometry is in the
    /// joint, centre-of-mass and contact positions).
    pub length: f64,
    /// Mass in kg.
    pub mass: f64,
    /// Centre of mass in the link's frame, in m.
    pub com: [f64; 2],
    /// Moment of inertia about the link's centre of mass, in kg m^2.
    pub inertia: f64,
}

/// The link a positive actuator torque turns in the positive sense relative to the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TorqueSense {
    /// The link the actuator's joint belongs to (the child): the generalised force is
    /// `tau (e_child - e_parent)` in absolute angles.
    #[default]
    Child,
    /// The parent: the generalised force is `tau (e_parent - e_child)`. The stance leg of
    /// the 7-link model uses it (its torques are positive towards the trunk, docs/model.md).
    Parent,
}

/// An actuated joint with its symmetric torque limit `|tau| <= torque_limit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Name of the actuator (e.g. `stance_ankle`), unique in the file.
    pub name: String,
    /// The link whose joint (to its parent) the actuator drives; not the base.
    pub link: String,
    /// Torque limit in N m.
    pub torque_limit: f64,
    /// Which link a positive torque turns forward relative to the other (default `child`).
    #[serde(default)]
    pub sense: TorqueSense,
}

/// A named point of a link that can touch the ground (a heel, a toe, a point foot).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Name of the point, unique in the file.
    pub name: String,
    /// The link that carries it.
    pub link: String,
    /// Position in the link's frame, in m.
    pub position: [f64; 2],
}

/// A planar legged robot: a tree of links on a floating base.
///
/// The generalised coordinates are the absolute angles of the links in the order of
/// [`Description::links`], then the base position `(x, z)` (docs/model.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    /// Human-readable name.
    pub name: String,
    /// Gravitational acceleration in m/s^2 (positive, acting along `-z`).
    pub gravity: f64,
    /// The links; their order is the order of the angle coordinates.
    pub links: Vec<LinkSpec>,
    /// The actuated joints, in the order of the torque vector.
    pub actuators: Vec<ActuatorSpec>,
    /// The named contact points.
    pub contacts: Vec<ContactSpec>,
}

/// Largest accepted coordinate of a position on a link (joint, centre of mass, contact
/// point), in m: the largest length of [`RobotRanges::MODEL`].
pub const POSITION_RANGE: f64 = 100.0;

/// Smallest accepted moment of inertia, in kg m^2: positive, because a link of zero inertia
/// whose centre of mass is at its joint makes `M` singular. (The other ranges of
/// [`Description::validate`] are those of [`RobotRanges::MODEL`].)
pub const MIN_INERTIA: f64 = 1e-9;

fn check_range(field: &str, v: f64, range: Range) -> Result<(), ModelError> {
    range
        .check(v)
        .map_err(|reason| ModelError::invalid(field, reason))
}

fn check_vector(field: &str, v: [f64; 2]) -> Result<(), ModelError> {
    for (k, c) in v.iter().enumerate() {
        if !c.is_finite() {
            return Err(ModelError::invalid(
                &format!("{field}[{k}]"),
                format!("must be a finite number, got {c}"),
            ));
        }
        if c.abs() > POSITION_RANGE {
            return Err(ModelError::invalid(
                &format!("{field}[{k}]"),
                format!(
                    "must be between -{0} and {0} m, the range of the model, got {1}",
                    Num(POSITION_RANGE),
                    Num(*c)
                ),
            ));
        }
    }
    Ok(())
}

/// Names must be non-empty and unique within their list.
fn check_names<'a>(
    list: &str,
    names: impl Iterator<Item = &'a str>,
) -> Result<HashMap<&'a str, usize>, ModelError> {
    let mut index = HashMap::new();
    for (k, name) in names.enumerate() {
        if name.trim().is_empty() {
            return Err(ModelError::invalid(
                &format!("{list}[{k}].name"),
                "must not be empty".to_string(),
            ));
        }
        if let Some(first) = index.insert(name, k) {
            return Err(ModelError::invalid(
                &format!("{list}[{k}].name"),
                format!("`{name}` is already the name of {list}[{first}]"),
            ));
        }
    }
    Ok(index)
}

impl Description {
    /// Parse and validate a tree description from JSON text. `origin` names the source.
    ///
    /// Errors: [`ModelError::Parse`] for malformed JSON, a missing, unknown or duplicate
    /// field, a value of the wrong type, or an object given as an array (only the lists
    /// `links`, `actuators`, `contacts` and the `[x, z]` vectors are arrays), each naming the
    /// field; [`ModelError::Invalid`] from [`Description::validate`].
    pub fn from_json_str(text: &str, origin: &str) -> Result<Description, ModelError> {
        let description: Description =
            serde_json::from_str(text).map_err(|e| ModelError::parse(origin, text, &e))?;
        named_fields_of_tree(text).map_err(|message| ModelError::Parse {
            origin: origin.to_string(),
            message,
        })?;
        description.validate()?;
        Ok(description)
    }

    /// Read a robot file of either form: a tree description (its `links` is an array) or a
    /// 7-link [`Robot`] file (its `links` is an object), which is read by
    /// [`Robot::from_json_str`] and converted by [`Description::from_robot`].
    pub fn from_path(path: &Path) -> Result<Description, ModelError> {
        let (origin, text) = read_model_file(path)?;
        Description::from_json_any(&text, &origin)
    }

    /// [`Description::from_path`] on text already read.
    pub fn from_json_any(text: &str, origin: &str) -> Result<Description, ModelError> {
        let is_tree = serde_json::from_str::<serde_json::Value>(text)
            .map(|v| v.get("links").is_some_and(serde_json::Value::is_array))
            .unwrap_or(false);
        if is_tree {
            Description::from_json_str(text, origin)
        } else {
            let robot = Robot::from_json_str(text, origin)?;
            let description = Description::from_robot(&robot);
            description.validate()?;
            Ok(description)
        }
    }

    /// The 7-link biped of a [`Robot`] as a tree: the trunk is the base (origin at the hip);
    /// the links in the order of `q1 .. q7` (stance foot, shin, thigh, trunk, swing thigh,
    /// shin, foot), so the coordinates are exactly those of [`crate::coords`]; the six
    /// actuators in the order and with the signs of [`crate::actuation::actuation_matrix`]
    /// (the stance leg's with [`TorqueSense::Parent`]); the contact points `stance_heel`,
    /// `stance_toe`, `swing_heel`, `swing_toe`.
    pub fn from_robot(robot: &Robot) -> Description {
        let l = &robot.links;
        let (forward, below) = l.foot.com.offsets();
        let (th, sh, tr, ft) = (&l.thigh, &l.shin, &l.trunk, &l.foot);
        let foot = |name: &str, parent: &str| LinkSpec {
            name: name.to_string(),
            parent: Some(parent.to_string()),
            joint: Some([0.0, -sh.length]),
            length: ft.length,
            mass: ft.mass,
            com: [forward, -below],
            inertia: ft.inertia,
        };
        let shin = |name: &str, parent: &str| LinkSpec {
            name: name.to_string(),
            parent: Some(parent.to_string()),
            joint: Some([0.0, -th.length]),
            length: sh.length,
            mass: sh.mass,
            com: [0.0, -sh.com],
            inertia: sh.inertia,
        };
        let thigh = |name: &str| LinkSpec {
            name: name.to_string(),
            parent: Some("trunk".to_string()),
            joint: Some([0.0, 0.0]),
            length: th.length,
            mass: th.mass,
            com: [0.0, -th.com],
            inertia: th.inertia,
        };
        let trunk = LinkSpec {
            name: "trunk".to_string(),
            parent: None,
            joint: None,
            length: tr.length,
            mass: tr.mass,
            com: [0.0, tr.com],
            inertia: tr.inertia,
        };
        let links = vec![
            foot("stance_foot", "stance_shin"),
            shin("stance_shin", "stance_thigh"),
            thigh("stance_thigh"),
            trunk,
            thigh("swing_thigh"),
            shin("swing_shin", "swing_thigh"),
            foot("swing_foot", "swing_shin"),
        ];
        Description {
            name: robot.name.clone(),
            gravity: robot.gravity,
            links,
            actuators: seven_link_actuators(&robot.torque_limits),
            contacts: seven_link_contacts(&robot.foot_geometry),
        }
    }

    /// Check the description: gravity in range; at least one link; names non-empty and
    /// unique (links, actuators, contacts); exactly one base (a link without `parent`),
    /// which has no `joint`, while every other link has one; every parent an existing other
    /// link, and no cycle (every link reaches the base through its parents); lengths, masses
    /// and torque limits positive and in the ranges of [`RobotRanges::MODEL`], inertias
    /// at least [`MIN_INERTIA`]; every vector finite and within [`POSITION_RANGE`]; every
    /// actuator on an existing link other than the base, at most one per joint; every
    /// contact on an existing link.
    pub fn validate(&self) -> Result<(), ModelError> {
        check_range("gravity", self.gravity, RobotRanges::MODEL.gravity)?;
        if self.links.is_empty() {
            return Err(ModelError::invalid(
                "links",
                "must hold at least one link (the base)".to_string(),
            ));
        }
        let index = check_names("links", self.links.iter().map(|l| l.name.as_str()))?;
        for (k, link) in self.links.iter().enumerate() {
            self.validate_link(k, link, &index)?;
        }
        self.tree_order(&index)?;
        self.validate_actuators(&index)?;
        check_names("contacts", self.contacts.iter().map(|c| c.name.as_str()))?;
        for (k, c) in self.contacts.iter().enumerate() {
            if !index.contains_key(c.link.as_str()) {
                return Err(unknown_link(&format!("contacts[{k}].link"), &c.link));
            }
            check_vector(&format!("contacts[{k}].position"), c.position)?;
        }
        Ok(())
    }

    fn validate_link(
        &self,
        k: usize,
        link: &LinkSpec,
        index: &HashMap<&str, usize>,
    ) -> Result<(), ModelError> {
        let r = RobotRanges::MODEL;
        let field = |f: &str| format!("links[{k}].{f}");
        check_range(&field("length"), link.length, r.length)?;
        check_range(&field("mass"), link.mass, r.mass)?;
        let inertia = Range {
            min: MIN_INERTIA,
            ..r.inertia
        };
        check_range(&field("inertia"), link.inertia, inertia)?;
        check_vector(&field("com"), link.com)?;
        match (&link.parent, link.joint) {
            (None, Some(_)) => Err(ModelError::invalid(
                &field("joint"),
                format!(
                    "the base `{}` (the link without a parent) has no joint: its origin is \
                     the base position (x, z); remove `joint` or give a `parent`",
                    link.name
                ),
            )),
            (Some(_), None) => Err(ModelError::invalid(
                &field("joint"),
                "missing: every link but the base needs the position of its joint on the \
                 parent"
                    .to_string(),
            )),
            (Some(parent), Some(joint)) => {
                if parent == &link.name {
                    return Err(ModelError::invalid(
                        &field("parent"),
                        "a link cannot be its own parent".to_string(),
                    ));
                }
                if !index.contains_key(parent.as_str()) {
                    return Err(unknown_link(&field("parent"), parent));
                }
                check_vector(&field("joint"), joint)
            }
            (None, None) => Ok(()),
        }
    }

    fn validate_actuators(&self, index: &HashMap<&str, usize>) -> Result<(), ModelError> {
        check_names("actuators", self.actuators.iter().map(|a| a.name.as_str()))?;
        let mut driven: HashMap<usize, usize> = HashMap::new();
        for (k, a) in self.actuators.iter().enumerate() {
            let field = format!("actuators[{k}].link");
            let Some(&link) = index.get(a.link.as_str()) else {
                return Err(unknown_link(&field, &a.link));
            };
            if self.links[link].parent.is_none() {
                return Err(ModelError::invalid(
                    &field,
                    format!(
                        "`{}` is the base, which has no joint to drive (the base moves \
                         freely)",
                        a.link
                    ),
                ));
            }
            if let Some(first) = driven.insert(link, k) {
                return Err(ModelError::invalid(
                    &field,
                    format!(
                        "the joint of `{}` is already driven by actuators[{first}]",
                        a.link
                    ),
                ));
            }
            check_range(
                &format!("actuators[{k}].torque_limit"),
                a.torque_limit,
                RobotRanges::MODEL.torque_limit,
            )?;
        }
        Ok(())
    }

    /// The links in an order with every parent before its children (the base first), or
    /// the error naming the second base or a link on a cycle. The parents are known to exist.
    pub(crate) fn tree_order(
        &self,
        index: &HashMap<&str, usize>,
    ) -> Result<Vec<usize>, ModelError> {
        let bases: Vec<usize> = (0..self.links.len())
            .filter(|&k| self.links[k].parent.is_none())
            .collect();
        match bases.as_slice() {
            [] => {
                return Err(ModelError::invalid(
                    "links",
                    "no base: exactly one link must have no `parent` (the floating base)"
                        .to_string(),
                ))
            }
            [_] => {}
            [first, second, ..] => {
                return Err(ModelError::invalid(
                    &format!("links[{second}].parent"),
                    format!(
                        "missing: only one link may be the base (without a parent), and \
                         links[{first}] `{}` already is",
                        self.links[*first].name
                    ),
                ))
            }
        }
        let parent = |k: usize| {
            self.links[k]
                .parent
                .as_deref()
                .and_then(|p| index.get(p).copied())
        };
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for k in 0..self.links.len() {
            if let Some(p) = parent(k) {
                children[p].push(k);
            }
        }
        let mut order = vec![bases[0]];
        let mut next = 0;
        while next < order.len() {
            order.extend(children[order[next]].iter().copied());
            next += 1;
        }
        if let Some(k) = (0..self.links.len()).find(|k| !order.contains(k)) {
            return Err(ModelError::invalid(
                &format!("links[{k}].parent"),
                format!(
                    "`{}` does not reach the base through its parents: the parents form a \
                     cycle",
                    self.links[k].name
                ),
            ));
        }
        Ok(order)
    }

    /// The index of every link by name (the names are known to be unique).
    pub(crate) fn link_index(&self) -> HashMap<&str, usize> {
        self.links
            .iter()
            .enumerate()
            .map(|(k, l)| (l.name.as_str(), k))
            .collect()
    }
}

/// The six actuators of the 7-link biped in the order and with the signs of
/// [`crate::actuation::actuation_matrix`].
fn seven_link_actuators(t: &TorqueLimits) -> Vec<ActuatorSpec> {
    let actuator = |name: &str, link: &str, limit: f64, sense: TorqueSense| ActuatorSpec {
        name: name.to_string(),
        link: link.to_string(),
        torque_limit: limit,
        sense,
    };
    vec![
        actuator("stance_ankle", "stance_foot", t.ankle, TorqueSense::Parent),
        actuator("stance_knee", "stance_shin", t.knee, TorqueSense::Parent),
        actuator("stance_hip", "stance_thigh", t.hip, TorqueSense::Parent),
        actuator("swing_hip", "swing_thigh", t.hip, TorqueSense::Child),
        actuator("swing_knee", "swing_shin", t.knee, TorqueSense::Child),
        actuator("swing_ankle", "swing_foot", t.ankle, TorqueSense::Child),
    ]
}

/// The heels and toes of the 7-link biped's feet.
fn seven_link_contacts(g: &FootGeometry) -> Vec<ContactSpec> {
    let contact = |name: &str, link: &str, position: [f64; 2]| ContactSpec {
        name: name.to_string(),
        link: link.to_string(),
        position,
    };
    let (heel, toe) = ([-g.heel, -g.height], [g.toe, -g.height]);
    vec![
        contact("stance_heel", "stance_foot", heel),
        contact("stance_toe", "stance_foot", toe),
        contact("swing_heel", "swing_foot", heel),
        contact("swing_toe", "swing_foot", toe),
    ]
}

fn unknown_link(field: &str, name: &str) -> ModelError {
    ModelError::invalid(field, format!("no link is named `{name}`"))
}

/// Every struct of a tree file as an object with named keys: serde also reads a struct from
/// an array of its fields in order, which a configuration file must not rely on. The file
/// and every element of its lists must be objects (the fields of a link, actuator or contact
/// are numbers, strings and `[x, z]` pairs, which the typed parse checks).
fn named_fields_of_tree(text: &str) -> Result<(), String> {
    let Ok(value) = serde_json::from_str::<serde_json::Value>(text) else {
        return Ok(());
    };
    let Some(map) = value.as_object() else {
        return named_fields(text, &[], "a robot");
    };
    for (key, v) in map {
        for (k, item) in v.as_array().into_iter().flatten().enumerate() {
            if !item.is_object() {
                return Err(format!(
                    "at `{key}[{k}]`: expected an object with named keys (fields are read \
                     by name, not by position)"
                ));
            }
        }
    }
    Ok(())
}
