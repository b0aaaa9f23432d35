//! What the summary of an optimization says about its best gait: the constraints saturated
//! along the optimal step, the bounds it rests on, and its neighbours along each key.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use stride_biped::Trajectory;
use stride_gait::projection::lambda_names;

use super::keys::Key;
use crate::sweep::{PointStatus, SweepPoint};

/// A constraint saturated somewhere along the optimal step (from the solver's samples:
/// `Sample::saturated`, within `stride_biped::trajectory::SATURATION_TOL` of its bound).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Saturation {
    /// The constraint, as `profile.csv`'s `saturated` column names it.
    pub constraint: String,
    /// The phase it belongs to (`ssp` or `dsp`).
    pub phase: String,
    /// The share of the step time during which it is saturated (between consecutive
    /// samples that are both saturated).
    pub time_share: f64,
    /// The intervals of `s` over which it is saturated, `[from, to]` (a single sample
    /// gives `from = to`).
    pub s_ranges: Vec<[f64; 2]>,
}

/// One constraint's saturation gathered along the samples.
struct Gathered {
    constraint: &'static str,
    time: f64,
    ranges: Vec<[f64; 2]>,
    last: usize,
}

/// The saturated constraints of `trajectory`, longest saturated first.
pub fn saturation(trajectory: &Trajectory) -> Vec<Saturation> {
    let samples = &trajectory.samples;
    let total = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) if b.t > a.t => b.t - a.t,
        _ => return Vec::new(),
    };
    // By (phase, index into Lambda).
    let mut found: BTreeMap<(String, usize), Gathered> = BTreeMap::new();
    for (k, p) in samples.iter().enumerate() {
        for &j in &p.saturated {
            let g = found
                .entry((p.phase.to_string(), j))
                .or_insert_with(|| Gathered {
                    constraint: lambda_names(p.phase)[j],
                    time: 0.0,
                    ranges: Vec::new(),
                    last: usize::MAX,
                });
            match g.ranges.last_mut() {
                Some(range) if g.last.wrapping_add(1) == k => {
                    range[1] = p.s;
                    g.time += p.t - samples[k - 1].t;
                }
                _ => g.ranges.push([p.s, p.s]),
            }
            g.last = k;
        }
    }
    let mut out: Vec<Saturation> = found
        .into_iter()
        .map(|((phase, _), g)| Saturation {
            constraint: g.constraint.to_string(),
            phase,
            time_share: g.time / total,
            s_ranges: g.ranges,
        })
        .collect();
    out.sort_by(|a, b| b.time_share.total_cmp(&a.time_share));
    out
}

/// Which bound of its range a key rests on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActiveBound {
    /// The lower bound.
    Lower,
    /// The upper bound.
    Upper,
}

/// A neighbour of the best gait along one key: the key moved by the probe step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// The key's value.
    pub value: f64,
    /// Its certified speed, km/h (`None` unless certified).
    pub speed_kmh: Option<f64>,
    /// Its status.
    pub status: PointStatus,
    /// Why it is not certified, as a sweep point says it.
    pub reason: Option<String>,
}

impl Probe {
    /// The probe at `value` solved as `point`.
    pub fn new(value: f64, point: &SweepPoint) -> Probe {
        Probe {
            value,
            speed_kmh: point.certified_speed(),
            status: point.status,
            reason: point.reason.clone(),
        }
    }
}

/// One varied key at the best gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyReport {
    /// The key.
    pub key: Key,
    /// Its range's lower bound.
    pub lo: f64,
    /// Its range's upper bound.
    pub hi: f64,
    /// Its value in the best gait.
    pub value: f64,
    /// The bound it rests on (within the active tolerance of the range), if any.
    pub active_bound: Option<ActiveBound>,
    /// The key lowered by the probe step, the others at the best gait (`None` below the
    /// range).
    pub below: Option<Probe>,
    /// The key raised by the probe step (`None` above the range).
    pub above: Option<Probe>,
}

/// A point of the 1-D slice through the best gait along one key.
#[derive(Debug, Clone, PartialEq)]
pub struct SlicePoint {
    /// The key varied.
    pub key: Key,
    /// Its value.
    pub value: f64,
    /// The point solved there, the other keys at the best gait.
    pub point: SweepPoint,
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_biped::Sample;
    use stride_dynamics::Coords;
    use stride_gait::Phase;

    fn sample(t: f64, s: f64, phase: Phase, saturated: Vec<usize>) -> Sample {
        Sample {
            t,
            s,
            phase,
            sdot: 1.0,
            sddot: 0.0,
            q: Coords::zeros(),
            qd: Coords::zeros(),
            qdd: Coords::zeros(),
            tau: [0.0; 6],
            forces: Default::default(),
            lambda: [0.0; 10],
            zmp_x: None,
            saturated,
            eom_residual: 0.0,
            bound_violation: 0.0,
        }
    }

    #[test]
    fn saturated_time_and_ranges_are_summed_between_saturated_samples() {
        // The stance knee torque (1) saturated over [0, 0.2] and at 0.6 alone; friction
        // (backward, 8) of the double support over [0.8, 1]; step time 1 s.
        let ssp = Phase::Ssp;
        let dsp = Phase::Dsp;
        let t = Trajectory {
            samples: vec![
                sample(0.0, 0.0, ssp, vec![1]),
                sample(0.1, 0.1, ssp, vec![1]),
                sample(0.25, 0.2, ssp, vec![1]),
                sample(0.4, 0.4, ssp, vec![]),
                sample(0.6, 0.6, ssp, vec![1]),
                sample(0.7, 0.8, dsp, vec![8]),
                sample(1.0, 1.0, dsp, vec![8]),
            ],
        };
        let found = saturation(&t);
        assert_eq!(found.len(), 2);
        assert_eq!(found[0].constraint, "front heel friction (backward)");
        assert_eq!(found[0].phase, "dsp");
        assert!((found[0].time_share - 0.3).abs() < 1e-12);
        assert_eq!(found[0].s_ranges, vec![[0.8, 1.0]]);
        assert_eq!(found[1].constraint, "stance knee torque");
        assert!((found[1].time_share - 0.25).abs() < 1e-12);
        assert_eq!(found[1].s_ranges, vec![[0.0, 0.2], [0.6, 0.6]]);
        assert!(saturation(&Trajectory::empty()).is_empty());
    }

    #[test]
    fn a_key_serializes_under_its_name() {
        for k in Key::ALL {
            assert_eq!(
                serde_json::to_value(k).unwrap_or_default(),
                serde_json::Value::String(k.name().to_string())
            );
        }
    }
}
