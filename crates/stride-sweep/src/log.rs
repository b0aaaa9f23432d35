//! The records of a sweep folder: the log `points.jsonl` (a provenance record, then one point
//! per line, appended as each point finishes) and the result `sweep.json`.
//!
//! A line cut short by an interrupted run is skipped when the log is read
//! ([`SweepLog::skipped`]), so its point is solved again.

use std::collections::HashSet;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::SweepError;
use crate::sweep::{Best, GridPoint, Provenance, SweepPoint};

/// The name of the log in a sweep folder.
pub const LOG_FILE: &str = "points.jsonl";

/// The first record of the log.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    provenance: Provenance,
}

/// A line of the log that is not a complete record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedLine {
    /// Its line number, from 1.
    pub line: usize,
    /// Why it does not read.
    pub reason: String,
}

/// What a log holds.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLog {
    /// The provenance record (`None` in a log without one).
    pub provenance: Option<Provenance>,
    /// The complete point records, in the file's order.
    pub points: Vec<SweepPoint>,
    /// The lines that are not complete records.
    pub skipped: Vec<SkippedLine>,
}

impl SweepLog {
    /// The log in `text`: the provenance record if the first line is one, then every line
    /// that reads as a point; blank lines are ignored, other lines are [`SweepLog::skipped`].
    pub fn parse(text: &str) -> SweepLog {
        let mut log = SweepLog {
            provenance: None,
            points: Vec::new(),
            skipped: Vec::new(),
        };
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            if i == 0 {
                if let Ok(h) = serde_json::from_str::<Header>(line) {
                    log.provenance = Some(h.provenance);
                    continue;
                }
            }
            match serde_json::from_str::<SweepPoint>(line) {
                Ok(p) => log.points.push(p),
                Err(e) => log.skipped.push(SkippedLine {
                    line: i + 1,
                    reason: e.to_string(),
                }),
            }
        }
        log
    }

    /// The log at `path` ([`SweepLog::parse`]).
    pub fn read(path: &Path) -> Result<SweepLog, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(SweepLog::parse(&text))
    }

    /// The provenance record, or [`SweepError::NoProvenance`] naming `path`.
    pub fn provenance_of(&self, path: &Path) -> Result<&Provenance, SweepError> {
        self.provenance
            .as_ref()
            .ok_or_else(|| SweepError::NoProvenance {
                path: path.to_path_buf(),
            })
    }
}

/// The log text: the provenance record, then one line per point.
pub fn log_text(provenance: &Provenance, points: &[SweepPoint]) -> Result<String, SweepError> {
    let mut text = serde_json::to_string(&Header {
        provenance: provenance.clone(),
    })?;
    text.push('\n');
    for p in points {
        text.push_str(&serde_json::to_string(p)?);
        text.push('\n');
    }
    Ok(text)
}

/// The first record of each point of `wanted` found in `points`, in the order of `points`.
pub fn keep_in(points: Vec<SweepPoint>, wanted: &[GridPoint]) -> Vec<SweepPoint> {
    let mut open: HashSet<[u64; 3]> = wanted.iter().map(|p| p.key()).collect();
    points
        .into_iter()
        .filter(|p| open.remove(&p.grid_point().key()))
        .collect()
}

/// `points` in the order of the grid: `mu`, then `s_c`, then step length.
pub fn sort_points(points: &mut [SweepPoint]) {
    points.sort_by(|a, b| {
        a.mu.total_cmp(&b.mu)
            .then(a.s_c.total_cmp(&b.s_c))
            .then(a.step_length_m.total_cmp(&b.step_length_m))
    });
}

/// The points of a log that a resumed sweep `now` keeps: those of its grid and shard,
/// provided the log was computed from the same inputs ([`SweepError::OtherInputs`] names the
/// first key that differs, [`SweepError::NoProvenance`] a log without a record).
pub fn resumable(
    log: SweepLog,
    path: &Path,
    now: &Provenance,
) -> Result<Vec<SweepPoint>, SweepError> {
    let recorded = log.provenance_of(path)?;
    if let Some(difference) = recorded.inputs.difference(&now.inputs) {
        return Err(SweepError::OtherInputs {
            difference,
            first: "the log".to_string(),
            second: "this run".to_string(),
        });
    }
    Ok(keep_in(log.points, &now.shard.points(&now.grid)))
}

/// `sweep.json`: what the sweep was computed from, its points in grid order, the fastest
/// point (refined if refined), and the refinements.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// What the points were computed from.
    pub provenance: Provenance,
    /// The points, in the order of the grid.
    pub points: Vec<SweepPoint>,
    /// The fastest certified point, refined or of the grid (`None` when no point is
    /// certified).
    pub best: Option<SweepPoint>,
    /// The refined fastest and longest steps, one per `(s_c, mu)` of the grid.
    pub refined: Vec<Best>,
}

impl SweepResult {
    /// The result of `points` (sorted into grid order here) with their refinements; the best
    /// point is the fastest certified one ([`SweepPoint::certified_speed`]) among the refined
    /// and the grid points.
    pub fn new(
        provenance: Provenance,
        mut points: Vec<SweepPoint>,
        refined: Vec<Best>,
    ) -> SweepResult {
        sort_points(&mut points);
        let best = SweepResult::best_of(&points, &refined);
        SweepResult {
            provenance,
            points,
            best,
            refined,
        }
    }

    /// The fastest certified point among the refined ones and `points`.
    pub fn best_of(points: &[SweepPoint], refined: &[Best]) -> Option<SweepPoint> {
        refined
            .iter()
            .map(|b| &b.fastest)
            .chain(points)
            .filter_map(|p| p.certified_speed().map(|v| (v, p)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p.clone())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::sweep::{PointStatus, Shard};

    fn point(step_length_m: f64) -> SweepPoint {
        SweepPoint {
            step_length_m,
            s_c: 0.8,
            mu: 0.2,
            status: PointStatus::Infeasible,
            step_time_s: None,
            speed_kmh: None,
            sdot_start: None,
            reason: Some("closed".to_string()),
        }
    }

    #[test]
    fn a_line_cut_short_is_skipped_and_the_rest_kept() {
        let a = serde_json::to_string(&point(0.3)).unwrap();
        let b = serde_json::to_string(&point(0.4)).unwrap();
        let text = format!("{a}\n\n{b}\n{}\n", &a[..a.len() / 2]);
        let log = SweepLog::parse(&text);
        assert_eq!(log.provenance, None);
        assert_eq!(log.points, vec![point(0.3), point(0.4)]);
        assert_eq!(log.skipped.len(), 1);
        assert_eq!(log.skipped[0].line, 4);
        let missing = log.provenance_of(Path::new("p.jsonl")).unwrap_err();
        assert!(
            matches!(missing, SweepError::NoProvenance { .. }),
            "{missing}"
        );
    }

    #[test]
    fn keep_in_keeps_the_first_record_of_each_wanted_point() {
        let mut again = point(0.3);
        again.reason = Some("again".to_string());
        let kept = keep_in(
            vec![point(0.5), point(0.3), again],
            &[point(0.3).grid_point()],
        );
        assert_eq!(kept, vec![point(0.3)]);
    }

    #[test]
    fn the_best_point_is_the_fastest_certified_one() {
        let at = |step_length_m: f64, speed: f64, status: PointStatus| SweepPoint {
            speed_kmh: Some(speed),
            step_time_s: Some(3.6 * step_length_m / speed),
            status,
            reason: None,
            ..point(step_length_m)
        };
        let failed = PointStatus::CheckFailed {
            which: stride_biped::Check::IndependentCheck,
        };
        let points = vec![
            at(0.5, 3.0, failed),
            at(0.4, 2.5, PointStatus::Ok),
            at(0.3, 2.0, PointStatus::Ok),
        ];
        let best = SweepResult::best_of(&points, &[]);
        assert_eq!(best.map(|p| p.step_length_m), Some(0.4));
    }

    #[test]
    fn shards_read_from_text() {
        assert_eq!(
            "2/3".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 3 }
        );
        assert_eq!(" 1 / 1 ".parse::<Shard>().unwrap(), Shard::WHOLE);
        for bad in ["3/2", "0/2", "1/0"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(matches!(e, SweepError::ShardRange { .. }), "{bad}: {e}");
        }
        for bad in ["x", "a/2", "1/", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(matches!(e, SweepError::ShardSyntax { .. }), "{bad}: {e}");
        }
    }
}
