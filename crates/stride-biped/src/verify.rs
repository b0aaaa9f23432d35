//! The independent certificate of a solution (docs/verification.md, second level): from the
//! exported time series alone — times, postures, joint torques and contact forces, as
//! `profile.csv` holds them — recompute the equations of motion and every inequality.
//!
//! Nothing of the solver is reused: the velocities and accelerations are numerical
//! derivatives of `q(t)` in time ([`derivatives`]), not the path derivatives `q'(s)`,
//! `q''(s)`; the model terms come from `stride-dynamics` at the exported `q`. The checks:
//!
//! - equations of motion (Eq 5): `r = M(q) qdd + H(q, qd) - B tau - J^T F`, with `F` the
//!   phase's contact forces taken from the exported columns, relative to `|G(q)|` (the
//!   generalised weight, at least `m g`);
//! - torque limits `|tau_j| <= tau_max_j`, relative to `tau_max_j`;
//! - normal forces `>= 0` and friction cones `|F_x| <= mu F_z` (SSP: the flat foot's one
//!   tangential force against the sum of its heel and toe normal forces; DSP: per contact,
//!   rear toe and front heel), relative to the weight `m g`;
//! - contacts: the points in contact where docs/model.md puts them (SSP: stance heel at
//!   `(-l_h, 0)`, toe at `(l_f, 0)`; DSP: rear toe at `(l_f, 0)`, front heel at
//!   `(D_s - l_h, 0)`), the other heel and toe points not below the ground, and no force at a
//!   point that is not in contact; relative to the leg length (positions) or `m g` (forces).
//!
//! [`verify_step`] also checks that the series is the whole step of its summary
//! ([`whole`]); [`run`] checks that every file of a solution folder belongs to one run.
//!
//! The time series is written densely enough for this by [`export::dense_trajectory`]; the
//! derivatives are those of [`derivative`]. They limit what the residual can resolve. Their
//! resolution is estimated by doubling the sampling interval (every second sample) and by
//! doubling it again: a residual that is derivative error shrinks with the interval at the
//! order of the stencil; a modelling error does not shrink at all ([`EomCheck`]).

pub mod derivative;
pub mod export;
pub mod run;
pub mod sha256;
pub mod whole;

use std::collections::HashMap;

use nalgebra::SVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use stride_dynamics::bias::velocity_terms;
use stride_dynamics::eom::EquationsOfMotion;
use stride_dynamics::kinematics::{self, Points};
use stride_dynamics::{actuation, Coords, MassMatrix, Robot};
use stride_gait::projection::lambda_names;
use stride_gait::{Gait, Phase, StepTerms};
use thiserror::Error;

use crate::trajectory::{ContactForces, Trajectory};

pub use derivative::{balanced_derivatives, derivatives, Posture, Sampled, STENCIL};
pub use export::{dense_trajectory, inputs_of, EXPORT_REFINEMENT};
pub use run::{check_folder, FileProblem, FolderCheck, Manifest, RunId, MANIFEST};
pub use whole::{check_whole_step, Defect, ExportSpacing, StepRow, SummaryRecord, WholeStep};

/// Largest admissible unexplained equations-of-motion residual at any row
/// ([`EomCheck::unexplained`], relative to `|G(q)|`). At the default export the worst rows
/// of the paper's examples sit next to kinks of the acceleration that the solver steps over
/// (up to `5e-4`, see `docs/verification.md`); a torque or a mass off by 5 % gives `1e-2` and
/// more at every row.
pub const EOM_THRESHOLD: f64 = 1.0e-3;

/// Largest admissible typical equations-of-motion residual ([`EomCheck::typical`], relative
/// to `|G(q)|`): a correct export is at `1e-8 .. 1e-7` there (derivative and round-off
/// error), a systematic modelling error of 0.01 % or more is above it.
pub const EOM_TYPICAL_THRESHOLD: f64 = 1.0e-6;

/// The quantile of the rows' residuals reported as typical ([`EomCheck::typical`],
/// [`EomCheck::resolution`]): 90 % of the rows are at or below it.
pub const TYPICAL_QUANTILE: f64 = 0.9;

/// Largest admissible violation of a torque limit (relative to the limit), a normal force or
/// a friction cone (relative to `m g`): the solver's exact check is at round-off, the
/// solver's root-finding tolerance is `1e-6`.
pub const INEQUALITY_THRESHOLD: f64 = 1.0e-6;

/// Largest admissible contact violation, relative to the leg length (positions) or `m g`
/// (forces at a point that is not in contact): the postures are exact, so this is round-off.
pub const CONTACT_THRESHOLD: f64 = 1.0e-9;

/// An error reading or checking an exported solution.
#[derive(Debug, Error)]
pub enum VerifyError {
    /// The time series is not a table of the expected form.
    #[error("profile.csv line {line}: {message}")]
    Csv {
        /// 1-based line number (the header is line 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A column the check needs is missing.
    #[error("profile.csv has no column `{0}`")]
    MissingColumn(String),
    /// The header or a cell of a tree robot's `trajectory.csv` does not fit the robot's
    /// layout ([`crate::tree_verify::trajectory_layout`]).
    #[error("{file} line {line}, column {column} (`{name}`): {message}")]
    Trajectory {
        /// The file.
        file: String,
        /// 1-based line number (the header is line 1).
        line: usize,
        /// 1-based column number.
        column: usize,
        /// The column's name in the robot's layout (for the header: the one expected there,
        /// or the one found beyond the layout's last).
        name: String,
        /// What is wrong.
        message: String,
    },
    /// A tree robot's `trajectory.csv` has too few rows
    /// ([`crate::tree_verify::MIN_TRAJECTORY_ROWS`]).
    #[error(
        "{file}: {rows} rows; at least {} are needed for second derivatives",
        crate::tree_verify::MIN_TRAJECTORY_ROWS
    )]
    ShortTrajectory {
        /// The file.
        file: String,
        /// Its rows after the header.
        rows: usize,
    },
    /// The time series cannot be checked.
    #[error("profile: {0}")]
    Profile(String),
    /// A file of the solution folder cannot be read.
    #[error("cannot read {path}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file of the solution folder (`inputs.json`, `summary.json`, `run.json`) is
    /// malformed.
    #[error("{origin}: {message}")]
    Inputs {
        /// The file or source that was parsed.
        origin: String,
        /// The parser's or validator's message.
        message: String,
    },
}

/// The robot and gait a solution was solved for, written by `stride solve` as
/// `inputs.json` beside `profile.csv` so that `stride verify DIR` needs nothing else.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolvedInputs {
    /// The robot (the robot file of README.md "Inputs").
    pub robot: Robot,
    /// The gait, with the step length actually solved (the gait file of README.md
    /// "Inputs"), or for a knot gait its terms.
    pub gait: SolvedGait,
}

/// The gait of `inputs.json`: a Table I gait file's content, or the terms of a knot gait
/// (all the checks need: the front heel's place and the friction cones).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SolvedGait {
    /// A Table I gait.
    Pattern(Gait),
    /// A knot gait.
    Knots(KnotTerms),
}

/// The terms of a knot gait in `inputs.json`: `{"knot_path": {"step_length", "s_c", "mu"}}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnotTerms {
    /// Step length, `s_c` and `mu` of the knot gait.
    pub knot_path: StepTerms,
}

impl SolvedGait {
    /// Step length, `s_c` and `mu`.
    pub fn terms(&self) -> StepTerms {
        match self {
            SolvedGait::Pattern(g) => g.into(),
            SolvedGait::Knots(k) => k.knot_path,
        }
    }

    /// The Table I gait's [`Gait::validate`]; a knot gait's terms in the ranges of
    /// [`stride_gait::GaitRanges::MODEL`] and `0 < s_c < 1`, each error naming its field.
    pub fn validate(&self) -> Result<(), stride_gait::GaitError> {
        match self {
            SolvedGait::Pattern(g) => g.validate(),
            SolvedGait::Knots(k) => {
                let (t, r) = (k.knot_path, stride_gait::GaitRanges::MODEL);
                let invalid = stride_gait::GaitError::invalid;
                r.step_length
                    .check(t.step_length)
                    .map_err(|e| invalid("knot_path.step_length", e))?;
                r.mu.check(t.mu).map_err(|e| invalid("knot_path.mu", e))?;
                if !(t.s_c > 0.0 && t.s_c < 1.0) {
                    return Err(invalid(
                        "knot_path.s_c",
                        format!("must lie strictly between 0 and 1, got {}", t.s_c),
                    ));
                }
                Ok(())
            }
        }
    }
}

impl SolvedInputs {
    /// Parse and validate `inputs.json` text; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<SolvedInputs, VerifyError> {
        let err = |message: String| VerifyError::Inputs {
            origin: origin.to_string(),
            message,
        };
        let inputs: SolvedInputs = serde_json::from_str(text).map_err(|e| err(e.to_string()))?;
        inputs.validated(origin)
    }

    /// Parse and validate the `inputs.json` text of a run: its run id
    /// ([`run::RUN_ID_KEY`]) and the inputs; `origin` names the source in errors.
    pub fn from_run_json(text: &str, origin: &str) -> Result<(RunId, SolvedInputs), VerifyError> {
        let (id, inputs) = run::read_stamped::<SolvedInputs>(text, origin)?;
        Ok((id, inputs.validated(origin)?))
    }

    /// The inputs if the robot and the gait are valid.
    fn validated(self, origin: &str) -> Result<SolvedInputs, VerifyError> {
        let err = |message: String| VerifyError::Inputs {
            origin: origin.to_string(),
            message,
        };
        self.robot.validate().map_err(|e| err(e.to_string()))?;
        self.gait.validate().map_err(|e| err(e.to_string()))?;
        Ok(self)
    }
}

/// One row of the exported time series: what the check reads of `profile.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileRow {
    /// Time since the start of the step, s.
    pub t: f64,
    /// Path parameter.
    pub s: f64,
    /// Path speed `sdot`, 1/s.
    pub sdot: f64,
    /// The smooth piece the row belongs to ([`pieces_of`]): 0 at the first row, one more at
    /// each instant the export repeats.
    pub piece: usize,
    /// Contact phase.
    pub phase: Phase,
    /// Generalised coordinates `q = [q1 .. q7, x, z]`.
    pub q: Coords,
    /// Joint torques (stance ankle, knee, hip; swing hip, knee, ankle), N m.
    pub tau: [f64; 6],
    /// Contact forces, N.
    pub forces: ContactForces,
}

/// The exported time series, rows in time order. An instant where the acceleration may
/// jump or kink (a switch of the profile, the heel strike, a breakpoint, a change of the
/// saturated constraint) appears twice, with the same `t`, once with each one-sided value;
/// the second starts a new smooth piece (`piece` one more).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The rows.
    pub rows: Vec<ProfileRow>,
}

/// The column of `profile.csv` with each row's smooth piece ([`ProfileRow::piece`]).
pub const PIECE_COLUMN: &str = "piece";

/// The coordinate columns of `profile.csv`, in the order of `q`.
pub const COORD_COLUMNS: [&str; 9] = ["q1", "q2", "q3", "q4", "q5", "q6", "q7", "x", "z"];

/// The torque columns of `profile.csv` (README.md "Inputs"), in the order of `tau`.
pub const TORQUE_COLUMNS: [&str; 6] = [
    "tau_stance_ankle",
    "tau_stance_knee",
    "tau_stance_hip",
    "tau_swing_hip",
    "tau_swing_knee",
    "tau_swing_ankle",
];

/// The contact-force columns of `profile.csv`, in the order of [`ContactForces`]' fields.
pub const FORCE_COLUMNS: [&str; 5] = [
    "f_stance_heel_z",
    "f_stance_toe_z",
    "f_stance_x",
    "f_swing_heel_z",
    "f_swing_x",
];

impl Profile {
    /// The time series of a trajectory, as it is exported.
    pub fn from_trajectory(trajectory: &Trajectory) -> Profile {
        Profile {
            rows: trajectory
                .samples
                .iter()
                .zip(pieces_of(trajectory))
                .map(|(p, piece)| ProfileRow {
                    t: p.t,
                    s: p.s,
                    sdot: p.sdot,
                    piece,
                    phase: p.phase,
                    q: p.q,
                    tau: p.tau,
                    forces: p.forces,
                })
                .collect(),
        }
    }

    /// Read the columns `t`, `s`, `sdot`, `phase`, `q1 .. q7, x, z`, the six torques, the
    /// five contact forces and `piece` of a `profile.csv` text (other columns are ignored).
    pub fn from_csv_str(text: &str) -> Result<Profile, VerifyError> {
        let mut lines = text.lines().enumerate();
        let Some((_, header)) = lines.next() else {
            return Err(VerifyError::Csv {
                line: 1,
                message: "empty file".to_string(),
            });
        };
        let columns = CsvColumns::of_header(header)?;
        let lines: Vec<(usize, &str)> = lines.filter(|(_, l)| !l.trim().is_empty()).collect();
        // The lines are independent of one another, so they are read in parallel, one
        // buffer of cells per thread's run of lines (the cells borrow from `text`); an
        // error is that of the first failing line.
        let rows: Vec<Result<ProfileRow, VerifyError>> = lines
            .par_iter()
            .with_min_len(MIN_PARALLEL_LINES)
            .map_init(Vec::new, |cells, &(i, line)| {
                split_cells(line, cells);
                columns.row(cells, i + 1)
            })
            .collect();
        Ok(Profile {
            rows: rows.into_iter().collect::<Result<_, _>>()?,
        })
    }
}

/// The fewest lines of a `profile.csv` one thread reads ([`Profile::from_csv_str`]): a line
/// costs a few thousand instructions, a hand-over to another thread about as much as ten.
const MIN_PARALLEL_LINES: usize = 64;

/// The smooth piece of every sample of `trajectory`: 0 at the first, one more at each
/// repeated instant (a sample at the `t` and `s` of the one before), as the export writes
/// them in the `piece` column.
pub fn pieces_of(trajectory: &Trajectory) -> Vec<usize> {
    let mut piece = 0;
    let mut out = Vec::with_capacity(trajectory.samples.len());
    for (k, p) in trajectory.samples.iter().enumerate() {
        if k > 0 {
            let q = &trajectory.samples[k - 1];
            piece += usize::from(p.t == q.t && p.s == q.s);
        }
        out.push(piece);
    }
    out
}

/// Split a CSV `line` at every comma into `cells` (emptied first, its allocation kept), as
/// `line.split(',')` would, in one pass over its bytes (a comma is one byte in UTF-8, never
/// part of another character).
fn split_cells<'a>(line: &'a str, cells: &mut Vec<&'a str>) {
    cells.clear();
    let mut start = 0;
    for (i, byte) in line.bytes().enumerate() {
        if byte == b',' {
            cells.push(&line[start..i]);
            start = i + 1;
        }
    }
    cells.push(&line[start..]);
}

/// The positions of the columns the check reads in a `profile.csv` header.
struct CsvColumns {
    t: usize,
    s: usize,
    sdot: usize,
    phase: usize,
    piece: usize,
    q: Vec<usize>,
    tau: Vec<usize>,
    forces: Vec<usize>,
}

impl CsvColumns {
    fn of_header(header: &str) -> Result<CsvColumns, VerifyError> {
        let names: HashMap<&str, usize> = header
            .split(',')
            .enumerate()
            .map(|(i, c)| (c.trim(), i))
            .collect();
        let column = |name: &str| {
            names
                .get(name)
                .copied()
                .ok_or_else(|| VerifyError::MissingColumn(name.to_string()))
        };
        let columns = |list: &[&str]| -> Result<Vec<usize>, VerifyError> {
            list.iter().map(|n| column(n)).collect()
        };
        Ok(CsvColumns {
            t: column("t")?,
            s: column("s")?,
            sdot: column("sdot")?,
            phase: column("phase")?,
            piece: column(PIECE_COLUMN)?,
            q: columns(&COORD_COLUMNS)?,
            tau: columns(&TORQUE_COLUMNS)?,
            forces: columns(&FORCE_COLUMNS)?,
        })
    }

    /// The row of CSV line `n` (1-based), split into `cells` ([`split_cells`]).
    fn row(&self, cells: &[&str], n: usize) -> Result<ProfileRow, VerifyError> {
        let error = |message: String| VerifyError::Csv { line: n, message };
        let cell = |c: usize| -> Result<&str, VerifyError> {
            cells.get(c).map(|s| s.trim()).ok_or_else(|| {
                error(format!(
                    "{} cells, expected at least {}",
                    cells.len(),
                    c + 1
                ))
            })
        };
        let number = |c: usize| -> Result<f64, VerifyError> {
            let text = cell(c)?;
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(error(format!("not a finite number: {text:?}"))),
                Err(_) => Err(error(format!("not a number: {text:?}"))),
            }
        };
        let phase = match cell(self.phase)? {
            "ssp" => Phase::Ssp,
            "dsp" => Phase::Dsp,
            other => {
                return Err(error(format!(
                    "phase must be \"ssp\" or \"dsp\", got {other:?}"
                )))
            }
        };
        let piece_text = cell(self.piece)?;
        let piece = piece_text.parse().map_err(|_| {
            error(format!(
                "{PIECE_COLUMN} must be a whole number, got {piece_text:?}"
            ))
        })?;
        let mut q = Coords::zeros();
        for (k, &c) in self.q.iter().enumerate() {
            q[k] = number(c)?;
        }
        let mut tau = [0.0; 6];
        for (k, &c) in self.tau.iter().enumerate() {
            tau[k] = number(c)?;
        }
        let mut f = [0.0; 5];
        for (k, &c) in self.forces.iter().enumerate() {
            f[k] = number(c)?;
        }
        Ok(ProfileRow {
            t: number(self.t)?,
            s: number(self.s)?,
            sdot: number(self.sdot)?,
            piece,
            phase,
            q,
            tau,
            forces: ContactForces {
                stance_heel_z: f[0],
                stance_toe_z: f[1],
                stance_x: f[2],
                swing_heel_z: f[3],
                swing_x: f[4],
            },
        })
    }
}

/// The largest violation of one kind of inequality over the time series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// Largest violation, relative to the kind's scale (0 when every row satisfies it).
    pub max: f64,
    /// Time of the row where it occurs.
    pub t: f64,
    /// What is violated there (the constraint's name).
    pub at: String,
}

impl Violation {
    pub(crate) fn none() -> Violation {
        Violation {
            max: 0.0,
            t: 0.0,
            at: String::new(),
        }
    }

    pub(crate) fn record(&mut self, value: f64, t: f64, at: &str) {
        if value > self.max {
            self.max = value;
            self.t = t;
            self.at = at.to_string();
        }
    }
}

/// The equations-of-motion residual and the resolution of the numerical derivatives, all
/// relative to `|G(q)|`. `r_h` is the residual at a row with derivatives from every
/// `m`-th sample, `m` the stride that balances the stencil's round-off and truncation error
/// there ([`derivative::balanced_levels`]; 1 unless the rows are very close), `r_2h` and
/// `r_4h` from every `2 m`-th and `4 m`-th sample (interleaved, so that every row has all
/// three).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EomCheck {
    /// Largest `|r_h|` over the rows.
    pub max: f64,
    /// Time of the row where it occurs.
    pub t: f64,
    /// The [`TYPICAL_QUANTILE`] quantile of `|r_h|` over the rows: the level of the
    /// residual away from the few rows next to a kink of the acceleration.
    pub typical: f64,
    /// Resolution of the derivatives: the [`TYPICAL_QUANTILE`] quantile of `|r_2h - r_h|`
    /// over the rows. For a stencil of order `p` the change is `2^p - 1` times the
    /// derivative error of `r_h` where `q(t)` is smooth, and about equal to it at a kink of
    /// the acceleration; a modelling error cancels from it.
    pub resolution: f64,
    /// Largest `|r_2h - r_h|` over the rows (the resolution at the worst row, next to a
    /// kink of the acceleration).
    pub resolution_max: f64,
    /// Largest part of a row's residual that the halving does not explain,
    /// `max(0, |r_h| - |r_2h - r_h|)`: zero where the residual is derivative error (it
    /// grows when the interval is doubled), the size of the error where the model, the
    /// torques or the forces are wrong (it stays put).
    pub unexplained: f64,
    /// Time of the row where the unexplained part is largest.
    pub unexplained_t: f64,
    /// The [`TYPICAL_QUANTILE`] quantile of `|r_h|`, `|r_2h|` and `|r_4h|`: how the typical
    /// residual scales with the sampling interval `h`, `2 h`, `4 h` (by `2^p` per doubling
    /// where it is derivative error; not at all where it is a modelling error).
    pub halving: [f64; 3],
    /// Rows whose smooth piece had fewer than 3 samples (no second derivative): unchecked.
    pub unresolved: usize,
    /// The largest stride of the stencil, in rows, chosen at any row (1 where the rows are
    /// far enough apart for round-off not to matter; [`derivative::balanced_levels`]).
    pub largest_stride: usize,
}

/// A check of the certificate ([`Verification::failed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// The equations-of-motion residual ([`EomCheck`]): its unexplained or typical part
    /// above [`EOM_THRESHOLD`] or [`EOM_TYPICAL_THRESHOLD`], or rows without derivatives.
    EquationsOfMotion,
    /// A torque limit broken by more than [`INEQUALITY_THRESHOLD`].
    TorqueLimits,
    /// A normal force below zero by more than [`INEQUALITY_THRESHOLD`].
    NormalForces,
    /// A friction cone broken by more than [`INEQUALITY_THRESHOLD`].
    Friction,
    /// A contact broken by more than [`CONTACT_THRESHOLD`].
    Contacts,
    /// The series is not the whole step of the summary ([`WholeStep`]).
    WholeStep,
}

/// The certificate of one solution: the largest violation of each kind, the whole-step
/// check when a summary was given, the checks that failed (the thresholds
/// [`EOM_THRESHOLD`], [`EOM_TYPICAL_THRESHOLD`], [`INEQUALITY_THRESHOLD`],
/// [`CONTACT_THRESHOLD`]; any defect of the whole step) and whether none did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verification {
    /// Rows of the time series.
    pub samples: usize,
    /// Largest sampling interval, s.
    pub max_interval_s: f64,
    /// Equations of motion (Eq 5).
    pub equations_of_motion: EomCheck,
    /// Torque limits, relative to the limit.
    pub torque_limits: Violation,
    /// Normal forces `>= 0`, relative to `m g`.
    pub normal_forces: Violation,
    /// Friction cones, relative to `m g`.
    pub friction: Violation,
    /// Contact positions, ground penetration (relative to the leg length) and forces at
    /// points out of contact (relative to `m g`).
    pub contacts: Violation,
    /// The series against the summary ([`verify_step`]); `None` from [`verify`], which
    /// checks the rows only.
    pub whole_step: Option<WholeStep>,
    /// The checks that failed, in the order above.
    pub failed: Vec<Check>,
    /// No check failed.
    pub passed: bool,
}

impl Verification {
    /// One line for people: the rows, the equations of motion's typical and unexplained
    /// residual, the largest violation of each inequality (contacts in their unit) and the
    /// verdict.
    pub fn brief(&self) -> String {
        let e = &self.equations_of_motion;
        let verdict = if self.passed {
            "passed".to_string()
        } else {
            let failed: Vec<String> = self.failed.iter().map(|c| format!("{c:?}")).collect();
            format!("failed: {}", failed.join(", "))
        };
        format!(
            "independent check of {} rows: equations of motion typical {:.1e}, unexplained \
             {:.1e}; torques {:.1e}, normal forces {:.1e}, friction {:.1e}, contacts {:.1e}; \
             {verdict}",
            self.samples,
            e.typical,
            e.unexplained,
            self.torque_limits.max,
            self.normal_forces.max,
            self.friction.max,
            self.contacts.max,
        )
    }
}

/// The terms of the residual at one row that depend on `q`, `tau` and `F` only, not on the
/// stride's `qd` and `qdd`: computed once per row for every stride.
struct RowTerms {
    /// `M(q)`.
    mass_matrix: MassMatrix,
    /// `G(q)`.
    gravity: Coords,
    /// `B tau`.
    actuation: Coords,
    /// `J^T F`.
    contact: Coords,
}

impl RowTerms {
    /// The terms of `row`, with `M(q)` and `G(q)` of `eom` (evaluated at `row.q`).
    fn new(robot: &Robot, row: &ProfileRow, eom: &EquationsOfMotion) -> RowTerms {
        let tau = SVector::<f64, 6>::from_column_slice(&row.tau);
        RowTerms {
            mass_matrix: eom.mass_matrix,
            gravity: eom.gravity,
            actuation: actuation::actuation_matrix() * tau,
            contact: row.forces.generalised(robot, &row.q, row.phase),
        }
    }

    /// The relative residual vector `(M(q) qdd + C(q, qd) qd + G(q) - B tau - J^T F) / |G(q)|`
    /// with the velocity terms `velocity_terms = C(q, qd) qd`.
    fn residual(&self, velocity_terms: &Coords, qdd: &Coords) -> Coords {
        let r = self.mass_matrix * qdd + (velocity_terms + self.gravity)
            - self.actuation
            - self.contact;
        r / self.gravity.norm()
    }
}

/// The relative residual vector at one row for each of its strides' `qd`, `qdd` (`None`
/// where a stride has none): `M(q)`, `G(q)`, `B tau` and `J^T F` evaluated once
/// ([`RowTerms`]), `C(q, qd) qd` at every stride.
fn row_residuals(
    robot: &Robot,
    row: &ProfileRow,
    rates: [derivative::Rates<Coords>; 3],
) -> [Option<Coords>; 3] {
    let Some((qd, _)) = rates.iter().flatten().next() else {
        return [None, None, None];
    };
    let (first_qd, eom) = (*qd, EquationsOfMotion::new(robot, &row.q, qd));
    let terms = RowTerms::new(robot, row, &eom);
    rates.map(|rate| {
        let (qd, qdd) = rate?;
        let velocity_terms = if qd == first_qd {
            eom.velocity_terms
        } else {
            velocity_terms(robot, &row.q, &qd)
        };
        Some(terms.residual(&velocity_terms, &qdd))
    })
}

/// The relative residual vector at every row at the stride of the stencil chosen there
/// ([`derivative::balanced_levels`]) and at its double and quadruple (`r_h`, `r_2h`,
/// `r_4h`); `None` where the sub-series at that stride has fewer than 3 samples, or there
/// is no such level. Also the largest stride chosen, in rows.
fn residuals(robot: &Robot, rows: &[ProfileRow]) -> ([Vec<Option<Coords>>; 3], usize) {
    let levels = derivative::balanced_levels(rows);
    // Each row's residuals depend on that row and its derivatives only.
    let per_row: Vec<_> = rows
        .par_iter()
        .enumerate()
        .map(|(k, row)| row_residuals(robot, row, [0, 1, 2].map(|up| levels.at(k, up))))
        .collect();
    let mut out = [0, 1, 2].map(|_| Vec::with_capacity(rows.len()));
    for residuals in per_row {
        for (level, r) in out.iter_mut().zip(residuals) {
            level.push(r);
        }
    }
    let top = levels.chosen.iter().copied().max().unwrap_or(0);
    (out, 1 << top)
}

/// The `q` quantile (`0 <= q <= 1`, nearest rank) of `values`; 0 for none.
pub(crate) fn quantile(mut values: Vec<f64>, q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let rank = ((values.len() - 1) as f64 * q).round() as usize;
    values[rank.min(values.len() - 1)]
}

fn eom_check(robot: &Robot, rows: &[ProfileRow]) -> EomCheck {
    let (levels, largest_stride) = residuals(robot, rows);
    let times: Vec<f64> = rows.iter().map(|r| r.t).collect();
    eom_check_of(&times, levels, largest_stride)
}

/// The [`EomCheck`] of the relative residual vectors `levels` (`r_h`, `r_2h`, `r_4h` at the
/// rows at `times`; `None` where a row has no derivatives at that stride), the largest
/// stride chosen being `largest_stride` rows.
pub(crate) fn eom_check_of<Q: Posture>(
    times: &[f64],
    levels: [Vec<Option<Q>>; 3],
    largest_stride: usize,
) -> EomCheck {
    let mut check = EomCheck {
        max: 0.0,
        t: 0.0,
        typical: 0.0,
        resolution: 0.0,
        resolution_max: 0.0,
        unexplained: 0.0,
        unexplained_t: 0.0,
        halving: [0.0; 3],
        unresolved: levels[0].iter().filter(|r| r.is_none()).count(),
        largest_stride,
    };
    let mut changes = Vec::with_capacity(times.len());
    for (k, r1) in levels[0].iter().enumerate() {
        let Some(r1) = r1 else { continue };
        let size = r1.magnitude();
        if size > check.max {
            check.max = size;
            check.t = times[k];
        }
        // A row without a coarser residual is unexplained in full.
        let change = levels[1][k]
            .as_ref()
            .map_or(0.0, |r2| (r2.clone() - r1.clone()).magnitude());
        changes.push(change);
        check.resolution_max = check.resolution_max.max(change);
        if size - change > check.unexplained {
            check.unexplained = size - change;
            check.unexplained_t = times[k];
        }
    }
    check.resolution = quantile(changes, TYPICAL_QUANTILE);
    check.halving = [0, 1, 2].map(|l| {
        quantile(
            levels[l].iter().flatten().map(|r| r.magnitude()).collect(),
            TYPICAL_QUANTILE,
        )
    });
    check.typical = check.halving[0];
    check
}

/// Torque limits, normal forces, friction cones and contacts at one row, recorded into the
/// running maxima.
struct Inequalities<'a> {
    robot: &'a Robot,
    gait: StepTerms,
    torque: Violation,
    normal: Violation,
    friction: Violation,
    contacts: Violation,
}

impl Inequalities<'_> {
    fn row(&mut self, row: &ProfileRow) {
        let names = lambda_names(row.phase);
        let limits = self.robot.torque_limits.as_array();
        for j in 0..6 {
            self.torque
                .record((row.tau[j].abs() - limits[j]) / limits[j], row.t, names[j]);
        }
        let weight = self.robot.total_mass() * self.robot.gravity;
        let mu = self.gait.mu;
        let f = &row.forces;
        let p = kinematics::points(self.robot, &row.q);
        let leg = self.leg_length();
        let g = &self.robot.foot_geometry;
        let mut at_ground = |name: &str, point: nalgebra::Vector2<f64>, x: f64| {
            let off = (point.x - x).abs().max(point.y.abs()) / leg;
            self.contacts.record(off, row.t, name);
        };
        match row.phase {
            Phase::Ssp => {
                at_ground("stance heel off its ground point", p.stance_heel, -g.heel);
                at_ground("stance toe off its ground point", p.stance_toe, g.toe);
                self.normal
                    .record(-f.stance_heel_z / weight, row.t, "heel normal force");
                self.normal
                    .record(-f.stance_toe_z / weight, row.t, "toe normal force");
                let n = f.stance_heel_z + f.stance_toe_z;
                self.friction.record(
                    (f.stance_x.abs() - mu * n) / weight,
                    row.t,
                    "stance foot friction",
                );
                self.off_contact(
                    row,
                    &p,
                    &["swing_heel", "swing_toe"],
                    &[f.swing_heel_z, f.swing_x],
                );
            }
            Phase::Dsp => {
                at_ground("rear toe off its ground point", p.stance_toe, g.toe);
                at_ground(
                    "front heel off its ground point",
                    p.swing_heel,
                    self.gait.step_length - g.heel,
                );
                self.normal
                    .record(-f.stance_toe_z / weight, row.t, "rear toe normal force");
                self.normal
                    .record(-f.swing_heel_z / weight, row.t, "front heel normal force");
                self.friction.record(
                    (f.stance_x.abs() - mu * f.stance_toe_z) / weight,
                    row.t,
                    "rear toe friction",
                );
                self.friction.record(
                    (f.swing_x.abs() - mu * f.swing_heel_z) / weight,
                    row.t,
                    "front heel friction",
                );
                self.off_contact(row, &p, &["stance_heel", "swing_toe"], &[f.stance_heel_z]);
            }
        }
    }

    /// The named points must not be below the ground; the listed force components, which
    /// act at points out of contact, must vanish.
    fn off_contact(&mut self, row: &ProfileRow, p: &Points, free: &[&str], forces: &[f64]) {
        let leg = self.leg_length();
        let weight = self.robot.total_mass() * self.robot.gravity;
        for (name, point) in p.named() {
            if free.contains(&name) {
                self.contacts
                    .record(-point.y / leg, row.t, &format!("{name} below the ground"));
            }
        }
        for f in forces {
            self.contacts
                .record(f.abs() / weight, row.t, "force at a point out of contact");
        }
    }

    /// `l_a + l_sh + l_th`, the straight leg from hip to sole.
    fn leg_length(&self) -> f64 {
        let l = &self.robot.links;
        self.robot.foot_geometry.height + l.shin.length + l.thigh.length
    }
}

/// Check the exported time series `profile` of a solution for `robot` walking `gait`
/// (module documentation): the equations-of-motion residual with its resolution, and the
/// largest violation of every inequality. Errors if the time series has fewer than 3 rows
/// or its times decrease.
pub fn verify(
    robot: &Robot,
    gait: impl Into<StepTerms>,
    profile: &Profile,
) -> Result<Verification, VerifyError> {
    let gait: StepTerms = gait.into();
    let rows = &profile.rows;
    if rows.len() < 3 {
        return Err(VerifyError::Profile(format!(
            "{} rows; at least 3 are needed for second derivatives",
            rows.len()
        )));
    }
    let mut max_interval = 0.0_f64;
    for w in rows.windows(2) {
        let dt = w[1].t - w[0].t;
        if dt < 0.0 {
            return Err(VerifyError::Profile(format!(
                "time decreases from {} to {}",
                w[0].t, w[1].t
            )));
        }
        max_interval = max_interval.max(dt);
    }
    let mut ineq = Inequalities {
        robot,
        gait,
        torque: Violation::none(),
        normal: Violation::none(),
        friction: Violation::none(),
        contacts: Violation::none(),
    };
    // The inequalities beside the equations of motion (independent of each other).
    let (eom, ()) = rayon::join(
        || eom_check(robot, rows),
        || rows.iter().for_each(|r| ineq.row(r)),
    );
    let found = Found {
        torque: ineq.torque,
        normal: ineq.normal,
        friction: ineq.friction,
        contacts: ineq.contacts,
    };
    Ok(verification(
        rows.len(),
        max_interval,
        eom,
        found,
        CONTACT_THRESHOLD,
    ))
}

/// The largest violation of each inequality of a time series.
pub(crate) struct Found {
    pub(crate) torque: Violation,
    pub(crate) normal: Violation,
    pub(crate) friction: Violation,
    pub(crate) contacts: Violation,
}

/// The certificate of `samples` rows at most `max_interval` s apart with the equations of
/// motion `eom` and the inequalities `found`: the checks that fail against the thresholds
/// ([`EOM_THRESHOLD`], [`EOM_TYPICAL_THRESHOLD`], [`INEQUALITY_THRESHOLD`], and
/// `contact_threshold` for the contacts).
pub(crate) fn verification(
    samples: usize,
    max_interval: f64,
    eom: EomCheck,
    found: Found,
    contact_threshold: f64,
) -> Verification {
    let failed: Vec<Check> = [
        (
            Check::EquationsOfMotion,
            eom.unexplained <= EOM_THRESHOLD
                && eom.typical <= EOM_TYPICAL_THRESHOLD
                && eom.unresolved == 0,
        ),
        (
            Check::TorqueLimits,
            found.torque.max <= INEQUALITY_THRESHOLD,
        ),
        (
            Check::NormalForces,
            found.normal.max <= INEQUALITY_THRESHOLD,
        ),
        (Check::Friction, found.friction.max <= INEQUALITY_THRESHOLD),
        (Check::Contacts, found.contacts.max <= contact_threshold),
    ]
    .into_iter()
    .filter_map(|(check, within)| (!within).then_some(check))
    .collect();
    Verification {
        samples,
        max_interval_s: max_interval,
        equations_of_motion: eom,
        torque_limits: found.torque,
        normal_forces: found.normal,
        friction: found.friction,
        contacts: found.contacts,
        whole_step: None,
        passed: failed.is_empty(),
        failed,
    }
}

/// Check the exported time series `profile` of a solution for `robot` walking `gait` as
/// [`verify`] does, and that it is the whole step of `summary`, sampled as `spacing` says
/// ([`check_whole_step`]): the certificate of the whole solution. Errors as [`verify`].
pub fn verify_step(
    robot: &Robot,
    gait: impl Into<StepTerms>,
    profile: &Profile,
    summary: &SummaryRecord,
    spacing: &ExportSpacing,
) -> Result<Verification, VerifyError> {
    let v = verify(robot, gait, profile)?;
    Ok(with_whole_step(v, &profile.rows, summary, spacing))
}

/// The certificate `v` of the time series `rows` ([`verify`] of a `profile.csv`,
/// [`crate::tree_verify()`] of a tree robot's `trajectory.csv`), completed with the
/// whole-step check against `summary` and `spacing` ([`check_whole_step`]), as
/// [`verify_step`] does.
pub fn with_whole_step<R: StepRow>(
    mut v: Verification,
    rows: &[R],
    summary: &SummaryRecord,
    spacing: &ExportSpacing,
) -> Verification {
    let whole = check_whole_step(rows, summary, spacing);
    if !whole.passed() {
        v.failed.push(Check::WholeStep);
    }
    v.whole_step = Some(whole);
    v.passed = v.failed.is_empty();
    v
}
