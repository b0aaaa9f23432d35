//! The whole solution, not only each row: the time series covers the step from `s = 0`,
//! `t = 0` to `s = 1`, `t = T` of `summary.json`, in order, without a gap larger than the
//! export's own interval, and the summary's end speeds and end conditions are those of the
//! series.
//!
//! The export repeats an instant on purpose where the acceleration may jump or kink (a
//! switch, the heel strike, a breakpoint, a change of the saturated constraint): the two rows
//! hold the one-sided values and can be identical. Such a row starts a new smooth piece,
//! and the export writes the piece's index in every row (`piece`). A repeated instant is
//! allowed exactly where the piece index goes up by one; anywhere else it is a duplicated
//! row, and a piece index that changes without a repeated instant is an altered series.
//! A series that does not mark its pieces (a tree robot's `trajectory.csv`, [`StepRow`])
//! may repeat an instant anywhere; the rest of the check is the same.

use std::fmt;

use serde::{Deserialize, Serialize};
use stride_phase::Boundary;

use super::export::CROWDED;
use super::ProfileRow;

/// Largest admissible difference between the last row's time and the summary's step time,
/// relative to the step time: the accuracy to which the summary states `T`. The export
/// integrates `ds / sdot` along its own interpolant, the solver along its branches; they
/// agree to `1e-11 .. 1e-10` on periodic steps and `1e-8 .. 1e-7` to rest, but only to
/// `2e-7 .. 1e-6` from rest at the default `ds = 2e-3`, where the solver's time converges as
/// `ds^1.5` and the export's is converged (`docs/verification.md`).
pub const TIME_TOLERANCE: f64 = 1.0e-6;

/// Largest admissible difference between a speed of the summary and the series' speed, or
/// between two speeds that an end condition makes equal (or zero), relative to the series'
/// largest `sdot`: the solver's root-finding tolerance.
pub const SPEED_TOLERANCE: f64 = 1.0e-6;

/// Largest admissible distance of the first row from `s = 0`, of the last from `s = 1`, and
/// of the first row's time from `t = 0` (relative to the step time): round-off only, the
/// export starts and ends at the solver's end nodes.
pub const END_TOLERANCE: f64 = 1.0e-12;

/// At most this many defects are listed ([`WholeStep::defects`]); the rest are counted.
pub const MAX_DEFECTS: usize = 20;

/// What `stride verify` reads of `summary.json` (other keys are ignored).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SummaryRecord {
    /// The status of the run (`None` in a summary without one).
    #[serde(default)]
    pub status: Option<crate::certify::Status>,
    /// The end conditions solved for.
    pub boundary: Boundary,
    /// The minimum step time `T`, s (`None` for a step that was not solved).
    pub step_time_s: Option<f64>,
    /// `sdot(0)` of the solution.
    pub sdot_start: Option<f64>,
    /// `sdot(1)` of the solution.
    pub sdot_end: Option<f64>,
}

/// How densely the export samples the path: each interval of the solver (its integration
/// step `solver_step` in `s` or shorter) is divided into `refinement` equal parts, and a
/// sample the export leaves out as crowded (closer than `CROWDED` of the median interval to
/// a neighbour) lengthens one interval by at most that much.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExportSpacing {
    /// The solver's integration step in `s`.
    pub solver_step: f64,
    /// Parts per solver interval.
    pub refinement: usize,
}

impl ExportSpacing {
    /// The largest interval in `s` the export writes: `(1 + CROWDED) solver_step /
    /// refinement`.
    pub fn max_interval(&self) -> f64 {
        (1.0 + CROWDED) * self.solver_step / self.refinement.max(1) as f64
    }
}

/// Which end of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum End {
    /// `s = 0`.
    Start,
    /// `s = 1`.
    End,
}

/// One way in which the series does not cover the step or does not match the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Defect {
    /// The summary has no step time: there is no solution to compare.
    NoStepTime,
    /// The first row is not at `s = 0`, `t = 0`.
    StartsOff {
        /// Its `s`.
        s: f64,
        /// Its `t`, s.
        t: f64,
    },
    /// The last row is not at `s = 1`, `t = T`.
    EndsOff {
        /// Its `s`.
        s: f64,
        /// Its `t`, s.
        t: f64,
        /// The summary's step time `T`, s.
        step_time_s: f64,
    },
    /// `s` or `t` does not increase from the row before within one smooth piece.
    NotIncreasing {
        /// 0-based row of the series.
        row: usize,
        /// Its `s`.
        s: f64,
        /// Its `t`, s.
        t: f64,
    },
    /// The row repeats the instant of the row before without starting a new piece: a
    /// duplicated row.
    UnmarkedRepeat {
        /// 0-based row of the series.
        row: usize,
        /// Its `t`, s.
        t: f64,
    },
    /// The piece index does not start at 0, or changes where the instant is not repeated,
    /// or jumps by more than one.
    PieceOutOfStep {
        /// 0-based row of the series.
        row: usize,
        /// Its piece index.
        piece: usize,
    },
    /// The interval in `s` from the row before is larger than the export's own
    /// ([`ExportSpacing::max_interval`]): rows are missing.
    Gap {
        /// 0-based row of the series (the end of the interval).
        row: usize,
        /// Its `s`.
        s: f64,
        /// The interval, in `s`.
        ds: f64,
        /// The export's largest interval, in `s`.
        limit: f64,
    },
    /// The summary's speed at an end is not the series'.
    SpeedMismatch {
        /// Which end.
        end: End,
        /// The summary's `sdot` there (`None`: missing).
        summary: Option<f64>,
        /// The series' `sdot` there.
        profile: f64,
    },
    /// The series' end speeds break the end condition the summary says was solved for.
    BoundaryBroken {
        /// The end condition.
        boundary: Boundary,
        /// The series' `sdot(0)`.
        sdot_start: f64,
        /// The series' `sdot(1)`.
        sdot_end: f64,
    },
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Defect::NoStepTime => write!(f, "summary.json has no step time"),
            Defect::StartsOff { s, t } => {
                write!(f, "the series starts at s = {s:e}, t = {t:e} s, not at 0, 0")
            }
            Defect::EndsOff { s, t, step_time_s } => write!(
                f,
                "the series ends at s = {s}, t = {t} s, not at s = 1, t = {step_time_s} s (summary.json)"
            ),
            Defect::NotIncreasing { row, s, t } => {
                write!(f, "row {row}: s = {s} or t = {t} s does not increase")
            }
            Defect::UnmarkedRepeat { row, t } => write!(
                f,
                "row {row} repeats the instant t = {t} s without starting a new piece (a duplicated row)"
            ),
            Defect::PieceOutOfStep { row, piece } => {
                write!(f, "row {row}: piece {piece} out of step with the repeated instants")
            }
            Defect::Gap { row, s, ds, limit } => write!(
                f,
                "row {row}: a gap of {ds:.3e} in s before s = {s:.6}, larger than the export's interval {limit:.3e} (rows missing)"
            ),
            Defect::SpeedMismatch { end, summary, profile } => write!(
                f,
                "summary.json says sdot at the {} is {}, the series {profile}",
                match end {
                    End::Start => "start",
                    End::End => "end",
                },
                summary.map_or_else(|| "missing".to_string(), |v| v.to_string())
            ),
            Defect::BoundaryBroken {
                boundary,
                sdot_start,
                sdot_end,
            } => write!(
                f,
                "end condition {boundary:?} broken: sdot(0) = {sdot_start}, sdot(1) = {sdot_end}"
            ),
        }
    }
}

/// A row of the series by its place in the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RowAt {
    /// Path parameter.
    pub s: f64,
    /// Time, s.
    pub t: f64,
    /// Path speed `sdot`.
    pub sdot: f64,
}

/// A row of a time series as the whole-step check reads it.
pub trait StepRow {
    /// Where the row is: its `s`, `t` and `sdot`.
    fn place(&self) -> RowAt;
    /// Its smooth piece where the series marks them (the 7-link biped's `piece` column);
    /// `None` where it does not (a tree robot's `trajectory.csv`): a repeated instant is
    /// then allowed anywhere.
    fn piece(&self) -> Option<usize>;
}

impl StepRow for ProfileRow {
    fn place(&self) -> RowAt {
        RowAt {
            s: self.s,
            t: self.t,
            sdot: self.sdot,
        }
    }

    fn piece(&self) -> Option<usize> {
        Some(self.piece)
    }
}

/// The whole-step check: where the series starts and ends, its largest interval in `s`
/// against the export's, and every defect found ([`Defect`]); passed when there is none.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WholeStep {
    /// The first row.
    pub first: RowAt,
    /// The last row.
    pub last: RowAt,
    /// The summary's step time, s.
    pub step_time_s: Option<f64>,
    /// Smooth pieces of the series (repeated instants + 1).
    pub pieces: usize,
    /// Largest interval in `s` between consecutive rows.
    pub largest_ds: f64,
    /// The export's largest interval in `s` ([`ExportSpacing::max_interval`]).
    pub ds_limit: f64,
    /// The first [`MAX_DEFECTS`] defects, in the order found.
    pub defects: Vec<Defect>,
    /// Defects found beyond those listed.
    pub more_defects: usize,
}

impl WholeStep {
    /// No defect.
    pub fn passed(&self) -> bool {
        self.defects.is_empty()
    }

    fn push(&mut self, defect: Defect) {
        if self.defects.len() < MAX_DEFECTS {
            self.defects.push(defect);
        } else {
            self.more_defects += 1;
        }
    }
}

/// Check that `rows` (at least one) is the whole step of `summary`, sampled as `spacing`
/// says (module documentation).
pub fn check_whole_step<R: StepRow>(
    rows: &[R],
    summary: &SummaryRecord,
    spacing: &ExportSpacing,
) -> WholeStep {
    let mut check = WholeStep {
        first: rows[0].place(),
        last: rows[rows.len() - 1].place(),
        step_time_s: summary.step_time_s,
        pieces: pieces(rows),
        largest_ds: 0.0,
        ds_limit: spacing.max_interval(),
        defects: Vec::new(),
        more_defects: 0,
    };
    ends(&mut check, summary);
    order(&mut check, rows);
    speeds(&mut check, summary, rows);
    check
}

/// The smooth pieces of `rows`: the last row's piece + 1 where the series marks them, else
/// the repeated instants + 1.
fn pieces<R: StepRow>(rows: &[R]) -> usize {
    match rows.last().and_then(StepRow::piece) {
        Some(last) => last + 1,
        None => {
            let places: Vec<RowAt> = rows.iter().map(StepRow::place).collect();
            1 + places
                .windows(2)
                .filter(|w| w[1].t == w[0].t && w[1].s == w[0].s)
                .count()
        }
    }
}

/// The first row at `s = 0`, `t = 0`; the last at `s = 1`, `t = T`.
fn ends(check: &mut WholeStep, summary: &SummaryRecord) {
    let Some(step_time) = summary.step_time_s else {
        check.push(Defect::NoStepTime);
        return;
    };
    let (first, last) = (check.first, check.last);
    if first.s.abs() > END_TOLERANCE || first.t.abs() > END_TOLERANCE * step_time {
        check.push(Defect::StartsOff {
            s: first.s,
            t: first.t,
        });
    }
    if (last.s - 1.0).abs() > END_TOLERANCE
        || (last.t - step_time).abs() > TIME_TOLERANCE * step_time
    {
        check.push(Defect::EndsOff {
            s: last.s,
            t: last.t,
            step_time_s: step_time,
        });
    }
}

/// Consecutive rows: a repeated instant exactly where a new piece starts (anywhere in a
/// series without pieces), otherwise `s` and `t` increasing within the piece, by at most the
/// export's interval in `s`.
fn order<R: StepRow>(check: &mut WholeStep, rows: &[R]) {
    if let Some(piece) = rows[0].piece().filter(|&p| p != 0) {
        check.push(Defect::PieceOutOfStep { row: 0, piece });
    }
    for (k, w) in rows.windows(2).enumerate().map(|(k, w)| (k + 1, w)) {
        let (a, b) = (w[0].place(), w[1].place());
        let repeated = b.t == a.t && b.s == a.s;
        if let (Some(pa), Some(pb)) = (w[0].piece(), w[1].piece()) {
            if repeated && pb == pa {
                check.push(Defect::UnmarkedRepeat { row: k, t: b.t });
                continue;
            }
            if pb != pa + usize::from(repeated) {
                check.push(Defect::PieceOutOfStep { row: k, piece: pb });
            }
        }
        if repeated {
            continue;
        }
        if b.t <= a.t || b.s <= a.s {
            check.push(Defect::NotIncreasing {
                row: k,
                s: b.s,
                t: b.t,
            });
        }
        let ds = b.s - a.s;
        check.largest_ds = check.largest_ds.max(ds);
        if ds > check.ds_limit {
            check.push(Defect::Gap {
                row: k,
                s: b.s,
                ds,
                limit: check.ds_limit,
            });
        }
    }
}

/// The summary's end speeds are the series', and the series' end speeds meet the end
/// condition, to [`SPEED_TOLERANCE`] of the largest speed.
fn speeds<R: StepRow>(check: &mut WholeStep, summary: &SummaryRecord, rows: &[R]) {
    let scale = rows
        .iter()
        .map(|r| r.place().sdot.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let close = |x: f64, y: f64| (x - y).abs() <= SPEED_TOLERANCE * scale;
    let (start, end) = (check.first.sdot, check.last.sdot);
    for (which, said, profile) in [
        (End::Start, summary.sdot_start, start),
        (End::End, summary.sdot_end, end),
    ] {
        if !said.is_some_and(|v| close(v, profile)) {
            check.push(Defect::SpeedMismatch {
                end: which,
                summary: said,
                profile,
            });
        }
    }
    let met = match summary.boundary {
        Boundary::Periodic => close(start, end),
        Boundary::FromRest => close(start, 0.0),
        Boundary::ToRest => close(end, 0.0),
        Boundary::RestToRest => close(start, 0.0) && close(end, 0.0),
    };
    if !met {
        check.push(Defect::BoundaryBroken {
            boundary: summary.boundary,
            sdot_start: start,
            sdot_end: end,
        });
    }
}
