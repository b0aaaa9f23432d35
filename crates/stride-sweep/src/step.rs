//! One step of the biped as a producer of canonical constraints: the robot, the gait and
//! its walking pattern, and the admissible region at any `s` (SPEC 5-6).

use faer::Mat;
use stride_dynamics::Robot;
use stride_gait::projection::{self, ConstraintRows, DspRows, SspRows};
use stride_gait::{Gait, PathPoint, Phase, WalkingPattern};
use stride_polygon::{Constraints, Method, ParallelRows, Region, SerialRows, Side};

use crate::error::StepError;

/// A biped step: constant robot and gait, the walking pattern computed from them, and the
/// construction used for the DSP region.
#[derive(Debug, Clone)]
pub struct Step {
    robot: Robot,
    gait: Gait,
    pattern: WalkingPattern,
    method: Method,
}

impl Step {
    /// Assemble a step; fails if the gait is invalid for this robot or out of reach.
    pub fn new(robot: Robot, gait: Gait) -> Result<Step, StepError> {
        robot.validate()?;
        gait.validate()?;
        let pattern = WalkingPattern::new(&robot, &gait)?;
        Ok(Step {
            robot,
            gait,
            pattern,
            method: Method::Exact,
        })
    }

    /// Use `method` for the DSP region (exact elimination by default).
    pub fn with_method(mut self, method: Method) -> Step {
        self.method = method;
        self
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The gait.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    /// The walking pattern.
    pub fn pattern(&self) -> &WalkingPattern {
        &self.pattern
    }

    /// The DSP region construction in use.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The phase whose constraints hold at `s` on `side`: SSP before `s_c`, DSP after, and
    /// at `s_c` the one `side` names.
    pub fn phase(&self, s: f64, side: Side) -> Phase {
        let s_c = self.pattern.s_c();
        if s < s_c || (s == s_c && side == Side::Before) {
            Phase::Ssp
        } else {
            Phase::Dsp
        }
    }

    /// `q`, `q'`, `q''` at `s` in the phase of `(s, side)`.
    pub fn path_point(&self, s: f64, side: Side) -> Result<PathPoint, StepError> {
        Ok(self.pattern.point(s, self.phase(s, side))?)
    }

    /// The path point and its projected rows (Eqs 29-30) at `(s, side)`.
    pub fn rows(&self, s: f64, side: Side) -> Result<(PathPoint, ConstraintRows), StepError> {
        let point = self.path_point(s, side)?;
        let rows = projection::rows(&self.robot, &self.pattern, &point)?;
        Ok((point, rows))
    }

    /// The canonical form at `(s, side)`: serial rows in SSP, the parallel form in DSP.
    pub fn constraints(&self, s: f64, side: Side) -> Result<Constraints, StepError> {
        let (_, rows) = self.rows(s, side)?;
        Ok(canonical(&rows))
    }

    /// The admissible region in the `(sddot, sdot^2)` plane at `(s, side)`.
    pub fn region(&self, s: f64, side: Side) -> Result<Region, StepError> {
        Ok(self.constraints(s, side)?.region(self.method)?)
    }
}

/// The biped's rows in the generic canonical form of `stride-polygon`.
pub fn canonical(rows: &ConstraintRows) -> Constraints {
    match rows {
        ConstraintRows::Ssp(r) => Constraints::Serial(serial_rows(r)),
        ConstraintRows::Dsp(r) => Constraints::Parallel(parallel_rows(r)),
    }
}

/// SSP rows (Eq 29) as the serial form (Eq 40).
pub fn serial_rows(r: &SspRows) -> SerialRows {
    SerialRows {
        c: r.cbar.to_vec(),
        d: r.dbar.to_vec(),
        e: r.ebar.to_vec(),
        lo: r.lo.to_vec(),
        hi: r.hi.to_vec(),
    }
}

/// DSP rows (Eq 30) as the parallel form (Eq 41).
pub fn parallel_rows(r: &DspRows) -> ParallelRows {
    ParallelRows {
        c: r.c.to_vec(),
        d: r.d.to_vec(),
        e: r.e.to_vec(),
        abar: Mat::from_fn(9, 10, |i, j| r.abar[(i, j)]),
        lo: r.lo.to_vec(),
        hi: r.hi.to_vec(),
    }
}
