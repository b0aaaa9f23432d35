//! `stride inspect`: the model along the path at one `s` (README.md "Inputs").

use std::collections::BTreeMap;

use serde::Serialize;
use stride_dynamics::eom::EquationsOfMotion;
use stride_dynamics::kinematics;
use stride_gait::Phase;
use stride_polygon::Side;

use crate::error::StepError;
use crate::step::Step;

/// The model at one `s`: posture, path derivatives, `M`, `H(q, q')`, `G`, the named points
/// and `b_max = sdot_max^2`. Field names are the output keys of README.md "Inputs".
#[derive(Debug, Clone, Serialize)]
pub struct Inspection {
    /// Path parameter.
    pub s: f64,
    /// "ssp" or "dsp".
    pub phase: Phase,
    /// What each entry of `q`, `dq_ds`, `d2q_ds2`, `bias_at_unit_speed`, `gravity` and each
    /// row and column of `mass_matrix` is: the coordinate's name and unit (the unit of `q`;
    /// `dq_ds` and `d2q_ds2` are per unit of `s`, the generalised forces in N m or N).
    pub coordinates: Vec<Coordinate>,
    /// `q(s)`.
    pub q: Vec<f64>,
    /// `q'(s)`.
    pub dq_ds: Vec<f64>,
    /// `q''(s)`.
    pub d2q_ds2: Vec<f64>,
    /// `M(q)`, 9x9, by rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// `H(q, q')`: the bias at `sdot = 1`, `C(q, q') q' + G(q)`.
    pub bias_at_unit_speed: Vec<f64>,
    /// `G(q)`.
    pub gravity: Vec<f64>,
    /// Ground-frame `[x, z]` of the named points.
    pub points: BTreeMap<&'static str, [f64; 2]>,
    /// `sdot_max^2` at `s`, or `None` if no speed is admissible there.
    pub b_max: Option<f64>,
    /// `sdot_min^2` at `s` (positive where low speeds are inadmissible), or `None`.
    pub b_min: Option<f64>,
}

/// One generalised coordinate: its name and its unit.
#[derive(Debug, Clone, Serialize)]
pub struct Coordinate {
    /// E.g. `q1 stance foot angle`, `x hip position forward`.
    pub name: &'static str,
    /// `rad` or `m`.
    pub unit: &'static str,
}

/// Inspect `step` at `s` (at `s_c`, `side` picks the phase).
pub fn inspect(step: &Step, s: f64, side: Side) -> Result<Inspection, StepError> {
    let point = step.path_point(s, side)?;
    let eom = EquationsOfMotion::new(step.robot(), &point.q, &point.dq);
    let m = eom.mass_matrix;
    let region = step.region(s, side)?;
    let pts = kinematics::points(step.robot(), &point.q);
    Ok(Inspection {
        s,
        phase: point.phase,
        coordinates: stride_dynamics::coords::NAMES
            .iter()
            .map(|&(name, unit)| Coordinate { name, unit })
            .collect(),
        q: point.q.iter().copied().collect(),
        dq_ds: point.dq.iter().copied().collect(),
        d2q_ds2: point.ddq.iter().copied().collect(),
        mass_matrix: (0..9)
            .map(|i| (0..9).map(|j| m[(i, j)]).collect())
            .collect(),
        bias_at_unit_speed: eom.bias().iter().copied().collect(),
        gravity: eom.gravity.iter().copied().collect(),
        points: pts.named().iter().map(|(n, p)| (*n, [p.x, p.y])).collect(),
        b_max: region.b_max(),
        b_min: region.b_min().map(|b| b + 0.0),
    })
}
