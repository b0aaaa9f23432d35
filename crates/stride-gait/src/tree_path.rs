//! A walking pattern from data for any planar tree robot (docs/own_robot.md): the
//! coordinates `q = [θ_1 .. θ_n, x, z]` of a [`Model`] as knots over `s`, a contact schedule
//! naming the model's contact points, and the path they define.
//!
//! The gait file has the form of a 7-link knot gait ([`crate::KnotGait`]) with the model's
//! contact names in the schedule ([`TreeGait`]). Each phase is interpolated by its own
//! clamped C2 cubic spline ([`CubicSpline`], `q''` continuous inside a phase), the phase
//! boundaries knots of both neighbours. How a link touches the ground follows from the
//! points listed ([`Contact`]): one point of a link is a point contact (a normal and a
//! tangential force), two points of one link a flat (line) contact such as a foot on its heel
//! and toe (a normal force at each, one tangential force). Nothing is projected: the knots
//! must already keep their contacts.
//!
//! [`TreePath::new`] checks the path before it accepts it, at every knot and at
//! [`SAMPLES_PER_INTERVAL`] points inside every knot interval: each contact point of a phase
//! within [`crate::PathSpec::tolerance`] of the ground (`z = 0`) and of the place it has at
//! the phase's start (no sliding); every other contact point not below the ground by more
//! than the tolerance; `q` and `q'` continuous at the phase boundaries to the same tolerance.
//! A violation is a [`GaitError`] naming the phase, the point, the `s` and its size.

use std::path::Path;

use nalgebra::{DVector, Vector2};
use stride_dynamics::error::{json_error_message, named_fields};
use stride_dynamics::{Data, Model};

use crate::error::GaitError;
use crate::gait::read_gait_file;
use crate::knots::{check_jump, phase_spline, KnotGait, KnotTable};
use crate::spline::CubicSpline;

/// A knot gait of a tree robot: step length, friction coefficient and a path whose schedule
/// names the robot's contact points (docs/formats.md "Knot gait file").
pub type TreeGait = KnotGait<String>;

/// Points inside each knot interval at which [`TreePath::new`] checks the contacts.
pub const SAMPLES_PER_INTERVAL: usize = 8;

/// How one link touches the ground in a phase (indices into [`Model::contacts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// One point: forces `[F_x, F_z]`, friction `|F_x| <= mu F_z`.
    Point {
        /// The contact point.
        point: usize,
    },
    /// Two points of one link (a flat foot): forces `[N_1, N_2, F_x]`, `N_1, N_2 >= 0`,
    /// `|F_x| <= mu (N_1 + N_2)`.
    Line {
        /// The first point as listed.
        first: usize,
        /// The second point.
        second: usize,
    },
}

impl Contact {
    /// Number of force components: 2 for a point, 3 for a line.
    pub fn force_count(self) -> usize {
        match self {
            Contact::Point { .. } => 2,
            Contact::Line { .. } => 3,
        }
    }

    /// Number of bounded entries of `E = D F`: 2 for a point (friction backward and
    /// forward), 4 for a line (two normal forces, friction backward and forward).
    pub fn limit_count(self) -> usize {
        match self {
            Contact::Point { .. } => 2,
            Contact::Line { .. } => 4,
        }
    }

    /// The `(point, axis)` of each of its rows of the contact Jacobian, in the order of its
    /// forces (`axis` 0 is `x`, 1 is `z`): a point's `x` and `z`; a line's two `z` and its
    /// first point's `x`.
    pub fn jacobian_rows(self) -> Vec<(usize, usize)> {
        match self {
            Contact::Point { point } => vec![(point, 0), (point, 1)],
            Contact::Line { first, second } => vec![(first, 1), (second, 1), (first, 0)],
        }
    }

    /// The contact points on the ground.
    pub fn points(self) -> Vec<usize> {
        match self {
            Contact::Point { point } => vec![point],
            Contact::Line { first, second } => vec![first, second],
        }
    }
}

/// One phase of a tree path: `[start, end]` with its contacts and spline.
#[derive(Debug, Clone, PartialEq)]
pub struct TreePhase {
    /// First `s` of the phase.
    pub start: f64,
    /// Last `s` of the phase.
    pub end: f64,
    /// The contacts, in the order of the schedule.
    pub contacts: Vec<Contact>,
    spline: CubicSpline,
}

/// `q`, `q'`, `q''` at one `s` of a phase of a [`TreePath`].
#[derive(Debug, Clone, PartialEq)]
pub struct TreePoint {
    /// Path parameter.
    pub s: f64,
    /// Index of the phase in [`TreePath::phases`].
    pub phase: usize,
    /// `q(s)`.
    pub q: DVector<f64>,
    /// `q'(s)`.
    pub dq: DVector<f64>,
    /// `q''(s)`.
    pub ddq: DVector<f64>,
}

/// The walking pattern of a tree gait: per-phase splines over the coordinates of a model,
/// checked against its contacts (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct TreePath {
    coordinates: Vec<String>,
    phases: Vec<TreePhase>,
    step_length: f64,
    mu: f64,
    tolerance: f64,
}

/// The names of the coordinates of `model`: its link names, then `x` and `z`.
pub fn coordinate_names(model: &Model) -> Vec<String> {
    let mut names = model.link_names().to_vec();
    names.extend(["x".to_string(), "z".to_string()]);
    names
}

/// The alternative names `q1 .. qn, x, z` of the coordinates of `model`.
fn numbered_names(model: &Model) -> Vec<String> {
    let mut names: Vec<String> = (1..=model.link_count()).map(|k| format!("q{k}")).collect();
    names.extend(["x".to_string(), "z".to_string()]);
    names
}

/// The contacts of schedule phase `k` from the point names `names`: grouped by link, one
/// point a [`Contact::Point`], two a [`Contact::Line`].
fn contacts_of(model: &Model, names: &[String], k: usize) -> Result<Vec<Contact>, GaitError> {
    let field = format!("path.schedule[{k}].contacts");
    let known = || {
        let all: Vec<&str> = model.contacts().iter().map(|c| c.name.as_str()).collect();
        all.join(", ")
    };
    if names.is_empty() {
        return Err(GaitError::invalid(
            &field,
            format!(
                "a phase needs at least one contact point (the robot has {})",
                known()
            ),
        ));
    }
    let mut by_link: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let point = model.contact_index(name).ok_or_else(|| {
            GaitError::invalid(
                &field,
                format!("`{name}` is not a contact point of the robot ({})", known()),
            )
        })?;
        if names[..i].contains(name) {
            return Err(GaitError::invalid(
                &field,
                format!("`{name}` is listed twice"),
            ));
        }
        let link = model.contacts()[point].link;
        match by_link.iter_mut().find(|(l, _)| *l == link) {
            Some((_, points)) => points.push(point),
            None => by_link.push((link, vec![point])),
        }
    }
    by_link
        .into_iter()
        .map(|(link, points)| match points[..] {
            [point] => Ok(Contact::Point { point }),
            [first, second] => Ok(Contact::Line { first, second }),
            _ => Err(GaitError::invalid(
                &field,
                format!(
                    "{} points of the link `{}` are listed; a link touches the ground at one \
                     point or at two (a flat foot)",
                    points.len(),
                    model.link_names()[link]
                ),
            )),
        })
        .collect()
}

/// The phases' `[start, end]` of the schedule, or [`GaitError::Invalid`] on the end that is
/// out of order.
fn phase_ends(gait: &TreeGait) -> Result<Vec<(f64, f64)>, GaitError> {
    let schedule = &gait.path.schedule;
    let mut start = 0.0;
    let mut out = Vec::with_capacity(schedule.len());
    for (k, phase) in schedule.iter().enumerate() {
        let last = k + 1 == schedule.len();
        let ok = if last {
            phase.end == 1.0
        } else {
            phase.end > start && phase.end < 1.0
        };
        if !ok {
            let want = if last {
                "the last phase must end at 1".to_string()
            } else {
                format!("must lie strictly between the previous end {start} and 1")
            };
            return Err(GaitError::invalid(
                &format!("path.schedule[{k}].end"),
                format!("{want}, got {}", phase.end),
            ));
        }
        out.push((start, phase.end));
        start = phase.end;
    }
    if out.is_empty() {
        return Err(GaitError::invalid(
            "path.schedule",
            "the schedule has no phase".to_string(),
        ));
    }
    Ok(out)
}

/// Read a tree gait file and its knot file (relative to the gait file's folder, the header
/// naming the coordinates of `model` by [`coordinate_names`] or as `q1 .. qn, x, z`), as
/// read: the gait and the knots, not yet checked against each other ([`TreePath::new`]).
///
/// Errors: [`GaitError::Io`] / [`GaitError::Parse`] for the files (naming the field or the
/// line), [`GaitError::Knots`] for the knot file's table.
pub fn read_tree_gait(model: &Model, path: &Path) -> Result<(TreeGait, KnotTable), GaitError> {
    let (origin, text) = read_gait_file(path)?;
    let parse_error = |message: String| GaitError::Parse {
        origin: origin.clone(),
        message,
    };
    named_fields(&text, &["path.schedule"], "a knot gait").map_err(parse_error)?;
    let gait: TreeGait =
        serde_json::from_str(&text).map_err(|e| parse_error(json_error_message(&text, &e)))?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    let knot_file = gait.knot_file(base);
    let knot_origin = knot_file.display().to_string();
    let knot_text = std::fs::read_to_string(&knot_file).map_err(|e| GaitError::Io {
        origin: knot_origin.clone(),
        message: e.to_string(),
    })?;
    let (named, numbered) = (coordinate_names(model), numbered_names(model));
    let named: Vec<&str> = named.iter().map(String::as_str).collect();
    let numbered: Vec<&str> = numbered.iter().map(String::as_str).collect();
    let table = KnotTable::from_csv_str_for(&knot_text, &knot_origin, &[&named, &numbered])?;
    Ok((gait, table))
}

impl TreePath {
    /// Read a tree gait file and its knot file ([`read_tree_gait`]) and build the checked
    /// path ([`TreePath::new`]).
    ///
    /// Errors: those of [`read_tree_gait`] and of [`TreePath::new`].
    pub fn read(model: &Model, path: &Path) -> Result<TreePath, GaitError> {
        let (gait, table) = read_tree_gait(model, path)?;
        TreePath::new(model, &gait, &table)
    }

    /// The path of `gait` with knots `table` for `model`, checked (module documentation).
    ///
    /// Errors: [`GaitError::Invalid`] for the step length, `mu`, the tolerance or the
    /// schedule (an unknown point, an end out of order); [`GaitError::Knots`] for knots of
    /// the wrong width, a phase boundary that is not a knot or a phase with too few knots;
    /// [`GaitError::PhaseJump`] and [`GaitError::TreePathViolation`] for an inconsistent
    /// path.
    pub fn new(model: &Model, gait: &TreeGait, table: &KnotTable) -> Result<TreePath, GaitError> {
        gait.validate_terms()?;
        let coordinates = coordinate_names(model);
        if let Some(k) = table.knots.iter().find(|k| k.q.len() != model.dof()) {
            return Err(GaitError::Knots {
                origin: table.origin.clone(),
                line: k.line,
                message: format!(
                    "{} coordinates, the robot has {} ({})",
                    k.q.len(),
                    model.dof(),
                    coordinates.join(", ")
                ),
            });
        }
        let mut phases = Vec::new();
        for (k, (start, end)) in phase_ends(gait)?.into_iter().enumerate() {
            phases.push(TreePhase {
                start,
                end,
                contacts: contacts_of(model, &gait.path.schedule[k].contacts, k)?,
                spline: phase_spline(table, (start, end))?,
            });
        }
        let path = TreePath {
            coordinates,
            phases,
            step_length: gait.step_length,
            mu: gait.mu,
            tolerance: gait.path.tolerance,
        };
        path.check_boundaries()?;
        path.check_contacts(model)?;
        Ok(path)
    }

    /// The coordinates' names, in the order of `q`.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }

    /// The phases in order of `s`.
    pub fn phases(&self) -> &[TreePhase] {
        &self.phases
    }

    /// The interior phase boundaries, increasing.
    pub fn breakpoints(&self) -> Vec<f64> {
        self.phases[..self.phases.len() - 1]
            .iter()
            .map(|p| p.end)
            .collect()
    }

    /// Every interior knot of every phase, increasing: where the spline's third derivative
    /// jumps.
    pub fn knots(&self) -> Vec<f64> {
        crate::spline::interior_knots(self.phases.iter().map(|p| &p.spline))
    }

    /// The phase that holds `s`; at a boundary the later one when `later`, else the earlier.
    pub fn phase_index(&self, s: f64, later: bool) -> usize {
        let last = self.phases.len() - 1;
        self.phases[..last]
            .iter()
            .position(|p| s < p.end || (s == p.end && !later))
            .unwrap_or(last)
    }

    /// Step length `D_s`, m.
    pub fn step_length(&self) -> f64 {
        self.step_length
    }

    /// Coulomb friction coefficient `mu`.
    pub fn mu(&self) -> f64 {
        self.mu
    }

    /// The same path with another friction coefficient.
    pub fn with_mu(&self, mu: f64) -> TreePath {
        TreePath { mu, ..self.clone() }
    }

    /// The contact and continuity tolerance (m or rad).
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// `q`, `q'`, `q''` at `s` in phase `phase` (clamped to the phase's interval).
    ///
    /// Errors: [`GaitError::OutsideStep`] for `s` outside `[0, 1]`.
    pub fn point(&self, s: f64, phase: usize) -> Result<TreePoint, GaitError> {
        if !(0.0..=1.0).contains(&s) {
            return Err(GaitError::OutsideStep { s });
        }
        let p = &self.phases[phase.min(self.phases.len() - 1)];
        let n = self.coordinates.len();
        let mut jets = vec![[0.0; 3]; n];
        p.spline.eval_into(s, &mut jets);
        Ok(TreePoint {
            s,
            phase,
            q: DVector::from_fn(n, |i, _| jets[i][0]),
            dq: DVector::from_fn(n, |i, _| jets[i][1]),
            ddq: DVector::from_fn(n, |i, _| jets[i][2]),
        })
    }

    /// `q` and `q'` continuous at every phase boundary.
    fn check_boundaries(&self) -> Result<(), GaitError> {
        let names: Vec<&str> = self.coordinates.iter().map(String::as_str).collect();
        for k in 1..self.phases.len() {
            let s = self.phases[k].start;
            let (a, b) = (self.point(s, k - 1)?, self.point(s, k)?);
            check_jump(
                s,
                &names,
                [a.q.as_slice(), a.dq.as_slice()],
                [b.q.as_slice(), b.dq.as_slice()],
                self.tolerance,
            )?;
        }
        Ok(())
    }

    /// The points at which the contacts of a phase are checked: its knots and
    /// [`SAMPLES_PER_INTERVAL`] points inside each knot interval.
    fn check_points(phase: &TreePhase) -> Vec<f64> {
        let knots = phase.spline.knots();
        let mut out = vec![knots[0]];
        for w in knots.windows(2) {
            let n = SAMPLES_PER_INTERVAL + 1;
            out.extend((1..n).map(|j| w[0] + (w[1] - w[0]) * j as f64 / n as f64));
            out.push(w[1]);
        }
        out
    }

    /// Every contact point of each phase on the ground where the phase starts, every other
    /// point above it (module documentation), or the largest violation of the first phase
    /// that has one.
    fn check_contacts(&self, model: &Model) -> Result<(), GaitError> {
        let mut data = Data::new(model);
        for (k, phase) in self.phases.iter().enumerate() {
            let on: Vec<usize> = phase.contacts.iter().flat_map(|c| c.points()).collect();
            let start = self.point(phase.start, k)?;
            model.kinematics(&mut data, start.q.as_slice());
            let places: Vec<Vector2<f64>> = on
                .iter()
                .map(|&c| model.contact_position(&data, c))
                .collect();
            let mut worst: Option<(f64, usize, &str, f64)> = None;
            for s in TreePath::check_points(phase) {
                let p = self.point(s, k)?;
                model.kinematics(&mut data, p.q.as_slice());
                for c in 0..model.contacts().len() {
                    let at = model.contact_position(&data, c);
                    let (what, size) = match on.iter().position(|&o| o == c) {
                        Some(i) if at.y.abs() >= (at.x - places[i].x).abs() => {
                            ("is off the ground", at.y.abs())
                        }
                        Some(i) => ("slides along the ground", (at.x - places[i].x).abs()),
                        None => ("is below the ground", -at.y),
                    };
                    if size > worst.map_or(self.tolerance, |w| w.3) || size.is_nan() {
                        worst = Some((s, c, what, size));
                    }
                }
            }
            if let Some((s, c, what, size)) = worst {
                return Err(GaitError::TreePathViolation {
                    phase: k,
                    point: model.contacts()[c].name.clone(),
                    what: what.to_string(),
                    s,
                    size,
                    tolerance: self.tolerance,
                });
            }
        }
        Ok(())
    }
}
