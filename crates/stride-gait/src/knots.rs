//! A walking pattern from data (docs/own_gait.md): the coordinates `q = [q1 .. q7, x, z]` as
//! knots over `s` (a CSV file), a contact schedule, and the path they define.
//!
//! Each phase of the schedule is interpolated by its own clamped C2 cubic spline
//! ([`crate::spline`]), the phase boundary `s_c` a knot of both, so `q''` is continuous inside
//! a phase and may jump at `s_c`. The contact points of a phase are then kept exactly where
//! the schedule puts them by the inverse kinematics of the paper's walking pattern (the
//! projection): the legs in contact follow from the splined hip `(x, z)` and foot angles by
//! two-link inverse kinematics, in single support the stance foot flat (`q1 = 0`, ankle at
//! `(0, l_a)`), in double support the rear foot pivoting on its toe at `(l_f, 0)` and the
//! front foot on its heel at `(D_s - l_h, 0)`. The splined coordinates are `x`, `z`, `q4` and,
//! in single support, the swing leg `q5, q6, q7`, in double support the foot angles `q1`,
//! `q7`; the knots' other coordinates are the projection's to reproduce.
//!
//! [`KnotPath::new`] checks the knots before it accepts them ([`GaitError`] variants name the
//! file, line, phase, point, `s` and the size of the violation): every knot's contact points
//! within [`PathSpec::tolerance`] of their places (the projection then moves the knot by that
//! order, reported per knot in [`KnotPath::moves`]); `q` and `q'` continuous at `s_c` to the
//! same tolerance; and along the whole path the checks of [`crate::check`] (contact points
//! in place, knees bent forward, every other point above the ground), to the same tolerance
//! (the spline may dip a point that touches down tangentially, as the swing heel at heel
//! strike, by its interpolation error: 1.3e-10 m for Example 1 at `h = 0.01`).

use std::path::{Path, PathBuf};

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use stride_dynamics::contact::FrictionCones;
use stride_dynamics::kinematics;
use stride_dynamics::{Angles, Coords, Robot};

use crate::check::{self, CheckOptions, Margin, Quantity};
use crate::error::{GaitError, Leg};
use crate::gait::in_range;
use crate::jet::{Jet, PointJet};
use crate::path_point::{PathPoint, Phase};
use crate::source::StepPath;
use crate::spline::{CubicSpline, SplineJets, COORDINATES};
use crate::walking_pattern::{leg_angles, pivoting_ankle, reach_of, Geometry};

/// The names of the coordinates in the knot file's header, in the order of `q`.
pub const COORDINATE_NAMES: [&str; COORDINATES] =
    ["q1", "q2", "q3", "q4", "q5", "q6", "q7", "x", "z"];

/// Default of [`PathSpec::tolerance`]: 1 µm (and 1 µrad).
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// Fewest knots per phase: the end slopes without `q'` need four.
pub const MIN_KNOTS_PER_PHASE: usize = 4;

/// A contact point of the 7-link biped, by its name in the gait file (the names of
/// [`stride_dynamics::kinematics::Points::named`]); in double support the stance leg is the
/// rear leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPoint {
    /// The stance (rear) foot's heel A.
    StanceHeel,
    /// The stance (rear) foot's toe B.
    StanceToe,
    /// The swing (front) foot's heel C.
    SwingHeel,
    /// The swing (front) foot's toe.
    SwingToe,
}

/// One phase of the contact schedule: it ends at `end` (and starts where the previous one
/// ends, the first at 0) with `contacts` on the ground: [`ContactPoint`]s of the 7-link
/// biped, or a tree robot's contact names (`C = String`, [`crate::tree_path`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulePhase<C = ContactPoint> {
    /// The phase's last `s`; the last phase ends at 1.
    pub end: f64,
    /// The points on the ground, by name.
    pub contacts: Vec<C>,
}

/// The `path` object of a knot gait file (docs/formats.md "Knot gait file").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec<C = ContactPoint> {
    /// The knot file (CSV), relative to the gait file's folder.
    pub knots: String,
    /// The phases over `s`. Supported: single support on the flat stance foot
    /// (`["stance_heel", "stance_toe"]`) ending at `s_c`, then double support on the rear toe
    /// and the front heel (`["stance_toe", "swing_heel"]`) ending at 1.
    pub schedule: Vec<SchedulePhase<C>>,
    /// Largest admissible contact offset of a knot (m), and jump of `q` (m or rad) and of `q'`
    /// (per unit `s`) at a phase boundary. Default [`DEFAULT_TOLERANCE`].
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_tolerance() -> f64 {
    DEFAULT_TOLERANCE
}

/// One row of the knot file (serialised as an object of its fields, e.g. in a run's
/// `inputs.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Knot {
    /// Its line in the file (1-based).
    pub line: usize,
    /// The path parameter.
    pub s: f64,
    /// The coordinates `q` in the order of the header (for the 7-link biped
    /// `[q1 .. q7, x, z]`).
    pub q: Vec<f64>,
    /// `q'(s)`, if the file has the columns `dq1 .. dz` (`d` and each coordinate's name).
    pub dq: Option<Vec<f64>>,
}

/// The knots of a knot file, with the file they came from (serialised as an object of its
/// fields; `f64` values read back exactly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnotTable {
    /// The file, as named in errors.
    pub origin: String,
    /// The rows in order of `s`.
    pub knots: Vec<Knot>,
}

/// A gait given as a knot path: the step length, the friction coefficient and the path
/// (docs/formats.md "Knot gait file").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnotGait<C = ContactPoint> {
    /// Step length `D_s` (m): the front heel touches down at `D_s - l_h`.
    pub step_length: f64,
    /// Coulomb friction coefficient `mu` of the feet on the ground.
    pub mu: f64,
    /// The knot file and the contact schedule.
    pub path: PathSpec<C>,
}

/// How far the projection moved one knot, and how far off its contact points were.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnotMove {
    /// The knot's line in the file.
    pub line: usize,
    /// Its `s`.
    pub s: f64,
    /// The phase it was projected in (a knot at `s_c` is projected in both).
    pub phase: Phase,
    /// The largest change of a coordinate, `max_i |q_i(projected) - q_i(knot)|` (m or rad).
    pub moved: f64,
    /// The largest distance of a contact point of the phase from its place (m).
    pub contact_offset: f64,
}

/// The header's expected columns: `s`, the coordinates `names`, and optionally their
/// derivatives.
fn header(names: &[&str], with_slopes: bool) -> Vec<String> {
    let mut h = vec!["s".to_string()];
    h.extend(names.iter().map(|n| n.to_string()));
    if with_slopes {
        h.extend(names.iter().map(|n| format!("d{n}")));
    }
    h
}

/// One row of the knot file at `line` with the header's `columns` (`width` coordinates), or
/// what is wrong.
fn parse_row(line: usize, row: &str, columns: &[&str], width: usize) -> Result<Knot, String> {
    let fields: Vec<&str> = row.split(',').map(str::trim).collect();
    if fields.len() != columns.len() {
        return Err(format!(
            "{} values, the header has {}",
            fields.len(),
            columns.len()
        ));
    }
    let mut v = Vec::with_capacity(fields.len());
    for (f, name) in fields.iter().zip(columns) {
        match f.parse::<f64>() {
            Ok(x) if x.is_finite() => v.push(x),
            _ => return Err(format!("column `{name}`: `{f}` is not a finite number")),
        }
    }
    let with_slopes = columns.len() > 1 + width;
    Ok(Knot {
        line,
        s: v[0],
        q: v[1..1 + width].to_vec(),
        dq: with_slopes.then(|| v[1 + width..1 + 2 * width].to_vec()),
    })
}

impl KnotTable {
    /// Parse knot-file text: `#` comment lines and blank lines skipped, a header
    /// `s,q1,...,q7,x,z` optionally followed by `dq1,...,dz`, then one row per knot with `s`
    /// strictly increasing from 0 to 1.
    ///
    /// Errors: [`GaitError::Knots`] naming `origin`, the line and the column.
    pub fn from_csv_str(text: &str, origin: &str) -> Result<KnotTable, GaitError> {
        KnotTable::from_csv_str_for(text, origin, &[&COORDINATE_NAMES])
    }

    /// Parse knot-file text whose coordinates are named by one of `namings` (e.g. a
    /// model's link names, or `q1 .. qn`, each followed by `x, z`): the header is `s` and
    /// the names of one naming, optionally followed by `d` and each name; otherwise as
    /// [`KnotTable::from_csv_str`].
    ///
    /// Errors: [`GaitError::Knots`] naming `origin`, the line and the column.
    pub fn from_csv_str_for(
        text: &str,
        origin: &str,
        namings: &[&[&str]],
    ) -> Result<KnotTable, GaitError> {
        let err = |line: usize, message: String| GaitError::Knots {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let first_naming = namings.first().copied().unwrap_or(&[]);
        let (hline, head) = lines.next().ok_or_else(|| {
            err(
                0,
                format!(
                    "no header: expected {}",
                    header(first_naming, false).join(",")
                ),
            )
        })?;
        let columns: Vec<&str> = head.split(',').map(str::trim).collect();
        let width = namings
            .iter()
            .find(|names| columns == header(names, false) || columns == header(names, true))
            .map(|names| names.len())
            .ok_or_else(|| {
                let forms: Vec<String> = namings
                    .iter()
                    .map(|names| {
                        format!(
                            "`{}`, optionally followed by `,{}`",
                            header(names, false).join(","),
                            header(names, true)[1 + names.len()..].join(",")
                        )
                    })
                    .collect();
                err(hline, format!("the header must be {}", forms.join(" or ")))
            })?;
        let mut knots: Vec<Knot> = Vec::new();
        for (line, row) in lines {
            let knot = parse_row(line, row, &columns, width).map_err(|m| err(line, m))?;
            if let Some(prev) = knots.last() {
                if knot.s <= prev.s {
                    return Err(err(
                        line,
                        format!("s = {} does not increase (previous {})", knot.s, prev.s),
                    ));
                }
            }
            knots.push(knot);
        }
        let (first, last) = match (knots.first(), knots.last()) {
            (Some(f), Some(l)) => (f, l),
            _ => return Err(err(hline, "no knots after the header".to_string())),
        };
        if first.s != 0.0 || last.s != 1.0 {
            return Err(err(
                if first.s != 0.0 {
                    first.line
                } else {
                    last.line
                },
                format!(
                    "the knots must span the step: first s = 0 and last s = 1, got {} and {}",
                    first.s, last.s
                ),
            ));
        }
        Ok(KnotTable {
            origin: origin.to_string(),
            knots,
        })
    }

    /// Read a knot file (UTF-8 text) and parse it ([`KnotTable::from_csv_str`]).
    pub fn from_path(path: &Path) -> Result<KnotTable, GaitError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| GaitError::Io {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        KnotTable::from_csv_str(&text, &origin)
    }

    /// Knots sampled from any path (e.g. the Table I pattern): `intervals.0` uniform
    /// intervals on `[0, s_c]` and `intervals.1` on `[s_c, 1]`, with `q'`; the knot at
    /// `s_c` from single support (the path is continuous there). Lines are numbered as
    /// [`KnotTable::to_csv`] writes them after `comments` comment lines.
    ///
    /// Errors: the path's, where it cannot be evaluated.
    pub fn sample<P: StepPath + ?Sized>(
        path: &P,
        intervals: (usize, usize),
        comments: usize,
    ) -> Result<Vec<Knot>, GaitError> {
        let s_c = path.s_c();
        let mut out = Vec::with_capacity(intervals.0 + intervals.1 + 1);
        let phases = [
            (Phase::Ssp, 0.0, s_c, intervals.0, 0),
            (Phase::Dsp, s_c, 1.0, intervals.1, 1),
        ];
        for (phase, from, to, n, skip) in phases {
            for k in skip..=n {
                let s = if k == n {
                    to
                } else {
                    from + (to - from) * k as f64 / n as f64
                };
                let (p, _) = path.point_and_angles(s, phase)?;
                out.push(Knot {
                    line: comments + 2 + out.len(),
                    s,
                    q: p.q.as_slice().to_vec(),
                    dq: Some(p.dq.as_slice().to_vec()),
                });
            }
        }
        Ok(out)
    }

    /// The knot file's text for `knots` (with the `q'` columns when every knot has them),
    /// after the comment lines `comments`; full precision, so that reading it back gives
    /// the same numbers.
    pub fn to_csv(knots: &[Knot], comments: &[&str]) -> String {
        KnotTable::to_csv_named(knots, comments, &COORDINATE_NAMES)
    }

    /// [`KnotTable::to_csv`] with the coordinates named `names`.
    pub fn to_csv_named(knots: &[Knot], comments: &[&str], names: &[&str]) -> String {
        let with_slopes = knots.iter().all(|k| k.dq.is_some());
        let mut out: String = comments.iter().map(|c| format!("# {c}\n")).collect();
        out.push_str(&header(names, with_slopes).join(","));
        out.push('\n');
        for k in knots {
            let mut row = vec![format!("{:?}", k.s)];
            row.extend(k.q.iter().map(|v| format!("{v:?}")));
            if let (true, Some(dq)) = (with_slopes, &k.dq) {
                row.extend(dq.iter().map(|v| format!("{v:?}")));
            }
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }
}

/// The end `s_c` of single support of a supported schedule, or [`GaitError::Invalid`] on
/// the `path.schedule` field that is not supported, saying what is.
pub fn schedule_s_c(schedule: &[SchedulePhase]) -> Result<f64, GaitError> {
    use ContactPoint::{StanceHeel, StanceToe, SwingHeel};
    const SUPPORTED: &str = "the 7-link model supports two phases: single support on the \
        flat stance foot, contacts [\"stance_heel\", \"stance_toe\"], ending at s_c in (0, 1), \
        then double support on the rear toe and the front heel, contacts [\"stance_toe\", \
        \"swing_heel\"], ending at 1";
    if schedule.len() != 2 {
        return Err(GaitError::invalid(
            "path.schedule",
            format!("{} phases given; {SUPPORTED}", schedule.len()),
        ));
    }
    let same = |given: &[ContactPoint], want: [ContactPoint; 2]| {
        given.len() == 2 && want.iter().all(|w| given.contains(w))
    };
    for (k, want) in [[StanceHeel, StanceToe], [StanceToe, SwingHeel]]
        .iter()
        .enumerate()
    {
        if !same(&schedule[k].contacts, *want) {
            return Err(GaitError::invalid(
                &format!("path.schedule[{k}].contacts"),
                format!("{:?} is not supported; {SUPPORTED}", schedule[k].contacts),
            ));
        }
    }
    let s_c = schedule[0].end;
    if !(s_c > 0.0 && s_c < 1.0) {
        return Err(GaitError::invalid(
            "path.schedule[0].end",
            format!("must lie strictly between 0 and 1, got {s_c}; {SUPPORTED}"),
        ));
    }
    if schedule[1].end != 1.0 {
        return Err(GaitError::invalid(
            "path.schedule[1].end",
            format!("the last phase must end at 1, got {}", schedule[1].end),
        ));
    }
    Ok(s_c)
}

impl<C> KnotGait<C> {
    /// The knot file of this gait for a gait file in folder `base`.
    pub fn knot_file(&self, base: &Path) -> PathBuf {
        base.join(&self.path.knots)
    }

    /// Check `step_length` and `mu` in the ranges of the model
    /// ([`crate::GaitRanges::MODEL`]) and the tolerance in `(0, 1)`.
    pub(crate) fn validate_terms(&self) -> Result<(), GaitError> {
        let ranges = crate::gait::GaitRanges::MODEL;
        in_range("step_length", self.step_length, ranges.step_length)?;
        in_range("mu", self.mu, ranges.mu)?;
        let t = self.path.tolerance;
        if !(t > 0.0 && t < 1.0) {
            return Err(GaitError::invalid(
                "path.tolerance",
                format!("must lie strictly between 0 and 1 (m or rad), got {t}"),
            ));
        }
        Ok(())
    }
}

impl KnotGait {
    /// The end of single support of the schedule ([`schedule_s_c`]).
    pub fn s_c(&self) -> Result<f64, GaitError> {
        schedule_s_c(&self.path.schedule)
    }

    /// Check the values that do not depend on the robot or the knots: `step_length` and `mu`
    /// in the ranges of a Table I gait, the schedule supported, the tolerance positive.
    pub fn validate(&self) -> Result<(), GaitError> {
        self.validate_terms()?;
        self.s_c().map(|_| ())
    }
}

/// The walking pattern of a knot gait: per-phase splines and the projection onto the
/// contacts (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct KnotPath {
    ssp: CubicSpline,
    dsp: CubicSpline,
    s_c: f64,
    step_length: f64,
    friction: FrictionCones,
    tolerance: f64,
    geometry: Geometry,
    reach: (f64, f64),
    moves: Vec<KnotMove>,
}

/// `[q, q']` at a phase boundary `s` from before and after the same to `tolerance` in every
/// coordinate (named `names`), or [`GaitError::PhaseJump`] on the first that jumps.
pub(crate) fn check_jump(
    s: f64,
    names: &[&str],
    before: [&[f64]; 2],
    after: [&[f64]; 2],
    tolerance: f64,
) -> Result<(), GaitError> {
    for (i, name) in names.iter().enumerate() {
        for (k, order) in ["q", "q'"].iter().enumerate() {
            let jump = (before[k][i] - after[k][i]).abs();
            if jump > tolerance || jump.is_nan() {
                return Err(GaitError::PhaseJump {
                    s,
                    coordinate: name.to_string(),
                    order: order.to_string(),
                    jump,
                    tolerance,
                });
            }
        }
    }
    Ok(())
}

/// The spline of the knots of one phase on `[from, to]`, or [`GaitError::Knots`] if the
/// boundary is not a knot or there are too few.
pub(crate) fn phase_spline(
    table: &KnotTable,
    (from, to): (f64, f64),
) -> Result<CubicSpline, GaitError> {
    let knots: Vec<&Knot> = table
        .knots
        .iter()
        .filter(|k| k.s >= from && k.s <= to)
        .collect();
    let err = |message: String| GaitError::Knots {
        origin: table.origin.clone(),
        line: knots.first().map_or(0, |k| k.line),
        message,
    };
    let (Some(first), Some(last)) = (knots.first(), knots.last()) else {
        return Err(err(format!("no knots in [{from}, {to}]")));
    };
    if first.s != from || last.s != to {
        return Err(err(format!(
            "the phase boundaries must be knots: the phase [{from}, {to}] has its first knot \
             at s = {} and its last at s = {}",
            first.s, last.s
        )));
    }
    if knots.len() < MIN_KNOTS_PER_PHASE {
        return Err(err(format!(
            "the phase [{from}, {to}] has {} knots, at least {MIN_KNOTS_PER_PHASE} are needed",
            knots.len()
        )));
    }
    let slopes = first.dq.clone().zip(last.dq.clone());
    Ok(CubicSpline::from_rows(
        knots.iter().map(|k| k.s).collect(),
        knots.iter().map(|k| k.q.clone()).collect(),
        slopes,
    ))
}

fn jet(j: &SplineJets, i: usize) -> Jet {
    Jet {
        value: j[i][0],
        d1: j[i][1],
        d2: j[i][2],
    }
}

impl KnotPath {
    /// The path of `gait` with knots `table` for `robot`, checked (module documentation).
    ///
    /// Errors: those of [`KnotGait::validate`]; [`GaitError::Knots`] if a phase boundary is
    /// not a knot or a phase has fewer than [`MIN_KNOTS_PER_PHASE`] knots;
    /// [`GaitError::KnotOffContact`], [`GaitError::PhaseJump`], [`GaitError::KnotPathViolation`]
    /// for an inconsistent path; [`GaitError::OutOfReach`] / [`GaitError::TooFolded`] where a
    /// leg in contact cannot reach.
    pub fn new(robot: &Robot, gait: &KnotGait, table: &KnotTable) -> Result<KnotPath, GaitError> {
        let mut path = KnotPath::unchecked(robot, gait, table)?;
        path.moves = path.project_knots(robot, table)?;
        path.check_boundary()?;
        path.check_along(robot)?;
        Ok(path)
    }

    /// The splines of `gait` with knots `table` for `robot`, without any check of the
    /// knots' consistency (for [`KnotPath::project`]).
    fn unchecked(robot: &Robot, gait: &KnotGait, table: &KnotTable) -> Result<KnotPath, GaitError> {
        robot.validate()?;
        gait.validate()?;
        let s_c = gait.s_c()?;
        if let Some(k) = table.knots.iter().find(|k| k.q.len() != COORDINATES) {
            return Err(GaitError::Knots {
                origin: table.origin.clone(),
                line: k.line,
                message: format!(
                    "{} coordinates, the 7-link biped has {COORDINATES} ({})",
                    k.q.len(),
                    COORDINATE_NAMES.join(", ")
                ),
            });
        }
        let geometry = Geometry::of(robot);
        Ok(KnotPath {
            ssp: phase_spline(table, (0.0, s_c))?,
            dsp: phase_spline(table, (s_c, 1.0))?,
            s_c,
            step_length: gait.step_length,
            friction: FrictionCones::new(gait.mu),
            tolerance: gait.path.tolerance,
            geometry,
            reach: reach_of(&geometry),
            moves: Vec::new(),
        })
    }

    /// The projection of a nearly consistent knot table onto the contacts: every knot
    /// replaced by the projected posture at its `s` (module documentation; the knot at
    /// `s_c` by its double-support projection, where both feet are on the ground), its
    /// `q'` (if the table has them) by the projected path's, with how far each knot moved.
    /// The result passes the contact check of [`KnotPath::new`] by construction; the other
    /// checks still apply.
    ///
    /// Errors: those of [`KnotGait::validate`], [`GaitError::Knots`] for too few knots, and
    /// a leg that cannot reach a knot's contacts.
    pub fn project(
        robot: &Robot,
        gait: &KnotGait,
        table: &KnotTable,
    ) -> Result<(KnotTable, Vec<KnotMove>), GaitError> {
        let path = KnotPath::unchecked(robot, gait, table)?;
        let mut knots = Vec::with_capacity(table.knots.len());
        let mut moves = Vec::with_capacity(table.knots.len());
        for knot in &table.knots {
            let phase = if knot.s < path.s_c {
                Phase::Ssp
            } else {
                Phase::Dsp
            };
            let p = path.point(knot.s, phase)?;
            let q = p.q.as_slice().to_vec();
            let moved = largest_move(&q, &knot.q);
            moves.push(KnotMove {
                line: knot.line,
                s: knot.s,
                phase,
                moved,
                contact_offset: path.knot_offset(robot, &knot.q, phase),
            });
            knots.push(Knot {
                line: knot.line,
                s: knot.s,
                q,
                dq: knot.dq.as_ref().map(|_| p.dq.as_slice().to_vec()),
            });
        }
        let table = KnotTable {
            origin: table.origin.clone(),
            knots,
        };
        Ok((table, moves))
    }

    /// The largest distance of a contact point of `phase` from its place, for posture `q`.
    fn knot_offset(&self, robot: &Robot, q: &[f64], phase: Phase) -> f64 {
        self.contact_offsets(robot, q, phase)
            .iter()
            .fold(0.0, |m, (_, o)| m.max(*o))
    }

    /// The distance of each contact point of `phase` from its place, for posture `q`.
    fn contact_offsets(&self, robot: &Robot, q: &[f64], phase: Phase) -> [(&'static str, f64); 2] {
        let p = kinematics::points(robot, &Coords::from_column_slice(q));
        self.contacts(phase).map(|(name, place)| {
            let at = match name {
                "stance heel" => p.stance_heel,
                "stance toe" | "rear toe" => p.stance_toe,
                _ => p.swing_heel,
            };
            (name, (at - place).norm())
        })
    }

    /// The places on the ground of the contact points of `phase`.
    fn contacts(&self, phase: Phase) -> [(&'static str, Vector2<f64>); 2] {
        let g = &self.geometry;
        match phase {
            Phase::Ssp => [
                ("stance heel", Vector2::new(-g.heel, 0.0)),
                ("stance toe", Vector2::new(g.toe, 0.0)),
            ],
            Phase::Dsp => [
                ("rear toe", Vector2::new(g.toe, 0.0)),
                ("front heel", Vector2::new(self.step_length - g.heel, 0.0)),
            ],
        }
    }

    /// Every knot's contact offset (an error beyond the tolerance) and how far the
    /// projection moves it.
    fn project_knots(&self, robot: &Robot, table: &KnotTable) -> Result<Vec<KnotMove>, GaitError> {
        let mut moves = Vec::with_capacity(table.knots.len() + 1);
        for knot in &table.knots {
            for phase in [Phase::Ssp, Phase::Dsp] {
                if (phase == Phase::Ssp && knot.s > self.s_c)
                    || (phase == Phase::Dsp && knot.s < self.s_c)
                {
                    continue;
                }
                let mut offset = 0.0_f64;
                for (name, off) in self.contact_offsets(robot, &knot.q, phase) {
                    if off > self.tolerance || off.is_nan() {
                        return Err(GaitError::KnotOffContact {
                            origin: table.origin.clone(),
                            line: knot.line,
                            phase,
                            point: name.to_string(),
                            s: knot.s,
                            offset: off,
                            tolerance: self.tolerance,
                        });
                    }
                    offset = offset.max(off);
                }
                let projected = self.point(knot.s, phase)?.q;
                let moved = largest_move(projected.as_slice(), &knot.q);
                moves.push(KnotMove {
                    line: knot.line,
                    s: knot.s,
                    phase,
                    moved,
                    contact_offset: offset,
                });
            }
        }
        Ok(moves)
    }

    /// `q` and `q'` continuous at `s_c` to the tolerance.
    fn check_boundary(&self) -> Result<(), GaitError> {
        let before = self.point(self.s_c, Phase::Ssp)?;
        let after = self.point(self.s_c, Phase::Dsp)?;
        check_jump(
            self.s_c,
            &COORDINATE_NAMES,
            [before.q.as_slice(), before.dq.as_slice()],
            [after.q.as_slice(), after.dq.as_slice()],
            self.tolerance,
        )
    }

    /// The geometric checks of [`crate::check`] along both phases.
    fn check_along(&self, robot: &Robot) -> Result<(), GaitError> {
        let posture = |s: f64, phase: Phase| self.point(s, phase).map(|p| p.q);
        let options = CheckOptions {
            length_tolerance: self.tolerance / check::leg_length(robot),
            angle_tolerance: self.tolerance,
            ..CheckOptions::default()
        };
        let margins = check::margins(robot, &posture, (self.s_c, self.step_length), &options)?;
        let worst = margins
            .iter()
            .filter(|m| m.fails())
            .min_by(|a, b| a.value.total_cmp(&b.value));
        match worst {
            Some(m) => Err(GaitError::KnotPathViolation {
                phase: m.phase,
                point: violation_name(m),
                s: m.s,
                size: -m.value,
            }),
            None => Ok(()),
        }
    }

    /// How far the projection moved each knot (a knot at `s_c` twice, once per phase).
    pub fn moves(&self) -> &[KnotMove] {
        &self.moves
    }

    /// Step length `D_s`, in m.
    pub fn step_length(&self) -> f64 {
        self.step_length
    }

    /// End `s_c` of the single support phase.
    pub fn s_c(&self) -> f64 {
        self.s_c
    }

    /// Coulomb friction coefficient `mu`.
    pub fn mu(&self) -> f64 {
        self.friction.mu
    }

    /// The friction-dependent matrices of the constraint rows at this gait's `mu`.
    pub fn friction(&self) -> &FrictionCones {
        &self.friction
    }

    /// The same path with friction coefficient `mu`.
    pub fn with_mu(&self, mu: f64) -> KnotPath {
        KnotPath {
            friction: FrictionCones::new(mu),
            ..self.clone()
        }
    }

    /// The knots of both phases strictly inside `(0, 1)`, increasing (`s_c` among them).
    pub fn interior_knots(&self) -> Vec<f64> {
        crate::spline::interior_knots([&self.ssp, &self.dsp])
    }

    /// The splines of single and double support.
    pub fn splines(&self) -> (&CubicSpline, &CubicSpline) {
        (&self.ssp, &self.dsp)
    }

    /// `q(s)`, `q'(s)`, `q''(s)` in `phase` ([`KnotPath::point_and_angles`]).
    pub fn point(&self, s: f64, phase: Phase) -> Result<PathPoint, GaitError> {
        Ok(self.point_and_angles(s, phase)?.0)
    }

    /// [`GaitError::OutsideStep`] unless `s` is in `[0, 1]`, [`GaitError::WrongPhase`]
    /// unless it is in `phase`.
    fn in_phase(&self, s: f64, phase: Phase) -> Result<(), GaitError> {
        if !(0.0..=1.0).contains(&s) {
            return Err(GaitError::OutsideStep { s });
        }
        if (phase == Phase::Ssp && s > self.s_c) || (phase == Phase::Dsp && s < self.s_c) {
            return Err(GaitError::WrongPhase {
                s,
                phase,
                s_c: self.s_c,
            });
        }
        Ok(())
    }

    /// The projected posture and its path derivatives at `s` in `phase` (module
    /// documentation), with the sines and cosines of its angles. No allocation.
    ///
    /// Errors: [`GaitError::OutsideStep`], [`GaitError::WrongPhase`], and
    /// [`GaitError::OutOfReach`] / [`GaitError::TooFolded`] where a leg cannot reach.
    pub fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        self.in_phase(s, phase)?;
        let g = &self.geometry;
        let j = match phase {
            Phase::Ssp => self.ssp.eval(s),
            Phase::Dsp => self.dsp.eval(s),
        };
        let hip = PointJet::from_coordinates(jet(&j, 7), jet(&j, 8));
        let (q1, stance_ankle, sc1) = match phase {
            Phase::Ssp => (
                Jet::constant(0.0),
                PointJet::fixed(Vector2::new(0.0, g.height)),
                (0.0, 1.0),
            ),
            Phase::Dsp => {
                let q1 = jet(&j, 0);
                let pivot = Vector2::new(g.toe, 0.0);
                let (a, sc) = pivoting_ankle(pivot, Vector2::new(g.toe, -g.height), q1);
                (q1, a, sc)
            }
        };
        let stance = leg_angles(g, self.reach, (s, Leg::Stance), &hip, &stance_ankle)?;
        let q7 = jet(&j, 6);
        let (q5, q6, sc5, sc6, sc7) = match phase {
            Phase::Ssp => {
                let (q5, q6) = (jet(&j, 4), jet(&j, 5));
                let sc = |x: Jet| x.value.sin_cos();
                (q5, q6, sc(q5), sc(q6), sc(q7))
            }
            Phase::Dsp => {
                let pivot = Vector2::new(self.step_length - g.heel, 0.0);
                let (ankle, sc7) = pivoting_ankle(pivot, Vector2::new(-g.heel, -g.height), q7);
                let swing = leg_angles(g, self.reach, (s, Leg::Swing), &hip, &ankle)?;
                (
                    swing.thigh,
                    swing.shin,
                    swing.thigh_sin_cos,
                    swing.shin_sin_cos,
                    sc7,
                )
            }
        };
        let q4 = jet(&j, 3);
        let jets = [
            q1,
            stance.shin,
            stance.thigh,
            q4,
            q5,
            q6,
            q7,
            jet(&j, 7),
            jet(&j, 8),
        ];
        let trig = [
            sc1,
            stance.shin_sin_cos,
            stance.thigh_sin_cos,
            q4.value.sin_cos(),
            sc5,
            sc6,
            sc7,
        ];
        let point = PathPoint {
            s,
            phase,
            q: Coords::from_fn(|i, _| jets[i].value),
            dq: Coords::from_fn(|i, _| jets[i].d1),
            ddq: Coords::from_fn(|i, _| jets[i].d2),
        };
        let angles = Angles::from_sin_cos(trig.map(|(sin, _)| sin), trig.map(|(_, cos)| cos));
        Ok((point, angles))
    }
}

/// What a failing margin says, for [`GaitError::KnotPathViolation`].
fn violation_name(m: &Margin) -> String {
    match m.quantity {
        Quantity::ContactOffset(l) => format!("{} off its ground point (m)", l.name(m.phase)),
        Quantity::Height(l) => format!("{} below the ground (m)", l.name(m.phase)),
        Quantity::KneeFlexion(leg) => format!(
            "{} knee bent backwards (rad)",
            check::leg_name(leg, m.phase)
        ),
        Quantity::KneeFold(leg) => format!(
            "{} knee folded beyond pi (rad)",
            check::leg_name(leg, m.phase)
        ),
    }
}

/// `max_i |a_i - b_i|` over the coordinates: how far a projection moved a knot.
fn largest_move(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
