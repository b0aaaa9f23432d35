//! The walking pattern of Section 3: Table I quantities, the trajectories of Eqs 15-23 and the
//! posture `q(s)` with its exact path derivatives.
//!
//! Task space (Eq 24): the hip `(x(s), z(s))`, the trunk `q4 = 0`, the foot angles `q1(s)`
//! (DSP) and `q7(s)`, and the two ankles. In SSP the stance ankle is fixed at `(0, l_a)`
//! (foot flat) and the swing ankle follows `(x_a(s), z_a(x_a(s)))`; in DSP the rear foot
//! pivots on its toe B at `(l_f, 0)` and the front foot on its heel C at `(D_s - l_h, 0)`, so
//! the ankles follow from the foot angles. Both legs then follow by two-link inverse
//! kinematics (module [`crate::two_link`]).

use nalgebra::Vector2;
use stride_dynamics::contact::FrictionCones;
use stride_dynamics::{Angles, Coords, Num, Robot};

use crate::check::{self, CheckOptions};
use crate::error::{GaitError, Leg};
use crate::extremum::{self, Refinement};
use crate::gait::{Gait, Pattern};
use crate::jet::{Jet, PointJet};
use crate::path_point::{PathPoint, Phase};
use crate::polynomial::Polynomial;
use crate::two_link::{self, LegAngles};

/// Relative margin below the straight-leg reach `l_th + l_sh` (and above the folded reach
/// `|l_th - l_sh|`) that the hip-ankle distance must keep along the whole step, so that the
/// knee is never exactly straight and the inverse kinematics stays differentiable.
pub const REACH_MARGIN: f64 = 1e-6;

/// The dimensional quantities of Table I for one robot and gait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableI {
    /// Hip position at the start of SSP relative to the stance ankle, `x_s = x_s_coef s_c D_s`
    /// (m). Also `x_i`, the hip's position at `s = 0` in the ground frame (docs/model.md).
    pub x_s: f64,
    /// Hip position at the end of SSP relative to the stance ankle, `x_e = x_e_coef s_c D_s`
    /// (m).
    pub x_e: f64,
    /// Rear-foot angle at toe-off, `theta_s = theta D_s / (l_a + l_sh + l_th)` (rad).
    pub theta_s: f64,
    /// Front-foot angle at heel strike, `theta_e = -theta_s` (rad).
    pub theta_e: f64,
    /// Horizontal position of the swing ankle's apex, `d = apex_x D_s` (m).
    pub d: f64,
    /// Height of the swing ankle's apex, `h` (m).
    pub h: f64,
    /// Highest hip height (at `s = s_c / 2`),
    /// `H_max = sqrt((l_sh + l_th)^2 - (D_s / 2)^2) + l_a - hip_margin` (m).
    pub h_max: f64,
    /// Lowest hip height (at the middle of DSP), `H_min = H_max - hip_bob` (m).
    pub h_min: f64,
}

/// The polynomial trajectories of Eqs 15-23 (the printed forms are Eqs 33-38).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectories {
    /// Hip horizontal position `x(s) = x_s + D_s s` (Eqs 15, 33).
    pub x: Polynomial,
    /// Hip height in SSP, `alpha (s - s_c/2)^2 + H_max` (Eq 18).
    pub z_ssp: Polynomial,
    /// Hip height in DSP, `beta (s - s_c - (1 - s_c)/2)^2 + H_min` (Eq 18).
    pub z_dsp: Polynomial,
    /// Rear-foot angle in DSP, quintic from 0 at `s_c` to `theta_s` at 1 (Eq 20).
    pub q1_dsp: Polynomial,
    /// Swing-foot angle in SSP, quintic from `theta_s` at 0 to `theta_e` at `s_c` (Eq 21).
    pub q7_ssp: Polynomial,
    /// Front-foot angle in DSP, quintic from `theta_e` at `s_c` to 0 at 1 (Eq 21).
    pub q7_dsp: Polynomial,
    /// Swing-ankle horizontal position in SSP, quintic in `s` (Eq 22).
    pub x_a: Polynomial,
    /// Swing-ankle height as a cubic in `x_a` for `x_a <= d` (Eq 23, first branch).
    pub z_a_rise: Polynomial,
    /// Swing-ankle height as a cubic in `x_a` for `x_a > d` (Eq 23, second branch).
    pub z_a_fall: Polynomial,
}

/// Lengths of the leg and foot that the pattern needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Geometry {
    pub(crate) thigh: f64,
    pub(crate) shin: f64,
    pub(crate) heel: f64,
    pub(crate) toe: f64,
    pub(crate) height: f64,
}

impl Geometry {
    /// The leg and foot lengths of `robot`.
    pub(crate) fn of(robot: &Robot) -> Geometry {
        Geometry {
            thigh: robot.links.thigh.length,
            shin: robot.links.shin.length,
            heel: robot.foot_geometry.heel,
            toe: robot.foot_geometry.toe,
            height: robot.foot_geometry.height,
        }
    }
}

/// Table I's values of `gait` for a leg of `g`: `H_max = sqrt(L^2 - D_s^2 / 4) + l_a -
/// hip_margin` ([`GaitError::StepTooLong`] when the root is undefined), the hip's end
/// positions, the foot angles and the swing ankle's apex.
fn table_i(g: &Geometry, gait: &Gait) -> Result<TableI, GaitError> {
    let (p, ds, s_c) = (&gait.pattern, gait.step_length, gait.s_c);
    let leg = g.thigh + g.shin;
    let square = leg * leg - 0.25 * ds * ds;
    if square <= 0.0 {
        return Err(GaitError::StepTooLong {
            step_length: ds,
            span: 2.0 * leg,
        });
    }
    let h_max = square.sqrt() + g.height - p.hip_margin;
    let theta_s = p.theta * ds / (g.height + g.shin + g.thigh);
    Ok(TableI {
        x_s: p.x_s * s_c * ds,
        x_e: p.x_e * s_c * ds,
        theta_s,
        theta_e: -theta_s,
        d: p.apex_x * ds,
        h: p.apex_height,
        h_max,
        h_min: h_max - p.hip_bob,
    })
}

/// The hip height of Eq 18 in single and double support: `z = alpha (s - a1)^2 + H_max` on
/// `[0, s_c]`, `beta (s - s_c - a2)^2 + H_min` on `[s_c, 1]`, `a1 = s_c/2`, `a2 = (1 - s_c)/2`;
/// value and slope continuous at `s_c` give `alpha a1 = -beta a2` and
/// `alpha a1 (a1 + a2) = -(H_max - H_min)`.
fn hip_heights(table: &TableI, s_c: f64) -> (Polynomial, Polynomial) {
    let a1 = 0.5 * s_c;
    let a2 = 0.5 * (1.0 - s_c);
    let alpha = -(table.h_max - table.h_min) / (a1 * (a1 + a2));
    let beta = -alpha * a1 / a2;
    let parabola = |origin: f64, top: f64, curvature: f64| Polynomial {
        origin,
        coefficients: [top, 0.0, curvature, 0.0, 0.0, 0.0],
    };
    (
        parabola(a1, table.h_max, alpha),
        parabola(s_c + a2, table.h_min, beta),
    )
}

/// The swing ankle's path in single support: its horizontal quintic and the two cubics of
/// its height.
struct SwingAnkle {
    x_a: Polynomial,
    z_rise: Polynomial,
    z_fall: Polynomial,
}

/// The swing ankle of Eqs 22-23 with `x_i = x_s` and `x_c = x_e` (the frame is under the
/// stance ankle): toe-off with the toe at `-D_s + l_f`, heel strike with the heel at
/// `D_s - l_h`; [`GaitError::Invalid`] on `pattern.apex_x` unless the apex `d` lies strictly
/// between lift-off and touch-down. In `y = x_a - d` the height is `z = h + c2 y^2 + c3 y^3`
/// on both sides: `z(d) = h`, `z'(d) = 0` and `z''` continuous at `d`; `z(y_e) = z_e` and
/// `z''(y_e) = 0` (the eighth condition, docs/model.md) give `c2` and the falling `c3`,
/// `z(y_s) = z_s` the rising one.
fn swing_ankle(g: &Geometry, table: &TableI, gait: &Gait) -> Result<SwingAnkle, GaitError> {
    let ds = gait.step_length;
    let (sin_s, cos_s) = table.theta_s.sin_cos();
    let (sin_e, cos_e) = table.theta_e.sin_cos();
    let xa_start = -ds + g.toe - g.toe * cos_s + g.height * sin_s;
    let xa_end = ds - g.heel + g.heel * cos_e + g.height * sin_e;
    let za_start = g.toe * sin_s + g.height * cos_s;
    let za_end = -g.heel * sin_e + g.height * cos_e;
    if !(xa_start < table.d && table.d < xa_end) {
        return Err(GaitError::invalid(
            "pattern.apex_x",
            format!(
                "the swing ankle's apex d = apex_x D_s = {} m must lie strictly between its \
                 lift-off position {} m and its touch-down position {} m",
                Num(table.d),
                Num(xa_start),
                Num(xa_end)
            ),
        ));
    }
    let y_start = xa_start - table.d;
    let y_end = xa_end - table.d;
    let c2 = 1.5 * (za_end - table.h) / (y_end * y_end);
    let c3_fall = -c2 / (3.0 * y_end);
    let c3_rise = (za_start - table.h - c2 * y_start * y_start) / y_start.powi(3);
    let cubic = |c3: f64| Polynomial {
        origin: table.d,
        coefficients: [table.h, 0.0, c2, c3, 0.0, 0.0],
    };
    Ok(SwingAnkle {
        x_a: Polynomial::quintic_transition(0.0, xa_start, gait.s_c, xa_end),
        z_rise: cubic(c3_rise),
        z_fall: cubic(c3_fall),
    })
}

/// The task-space targets at one `s` (Eq 24) from which the posture follows.
#[derive(Debug, Clone, Copy)]
struct Targets {
    hip: PointJet,
    stance_foot: Jet,
    stance_ankle: PointJet,
    swing_foot: Jet,
    swing_ankle: PointJet,
    /// `(sin, cos)` of the stance-foot angle.
    stance_foot_sin_cos: (f64, f64),
    /// `(sin, cos)` of the swing-foot angle when already evaluated (DSP).
    swing_foot_sin_cos: Option<(f64, f64)>,
}

/// The fixed walking pattern of one step: `q(s)` and its path derivatives for `s in [0, 1]`
/// (Section 3), for one robot and one [`Gait`].
#[derive(Debug, Clone, PartialEq)]
pub struct WalkingPattern {
    step_length: f64,
    s_c: f64,
    friction: FrictionCones,
    pattern: Pattern,
    geometry: Geometry,
    table: TableI,
    trajectories: Trajectories,
    reach: (f64, f64),
}

/// The ankle of a foot of pitch `angle` whose sole point `contact` (in the foot frame,
/// relative to the ankle) is pinned at `pivot`: `ankle = pivot - R(angle) contact`, with
/// `d/dq R v = (w_z, -w_x)` and `d^2/dq^2 R v = -R v` for `w = R v`; with `(sin, cos)` of the
/// angle.
pub(crate) fn pivoting_ankle(
    pivot: Vector2<f64>,
    contact: Vector2<f64>,
    angle: Jet,
) -> (PointJet, (f64, f64)) {
    let (sin, cos) = angle.value.sin_cos();
    let w = Vector2::new(
        contact.x * cos + contact.y * sin,
        -contact.x * sin + contact.y * cos,
    );
    let dw = Vector2::new(w.y, -w.x);
    let jet = PointJet {
        value: pivot - w,
        d1: -dw * angle.d1,
        d2: w * (angle.d1 * angle.d1) - dw * angle.d2,
    };
    (jet, (sin, cos))
}

/// The two-link inverse kinematics of `leg` at `s` for a robot of geometry `g`, its failure
/// as [`GaitError::TooFolded`] or [`GaitError::OutOfReach`] with the admissible `reach`.
pub(crate) fn leg_angles(
    g: &Geometry,
    reach: (f64, f64),
    (s, leg): (f64, Leg),
    hip: &PointJet,
    ankle: &PointJet,
) -> Result<LegAngles, GaitError> {
    two_link::solve(g.thigh, g.shin, hip, ankle).map_err(|e| {
        if e.distance < 0.5 * (g.thigh + g.shin) {
            GaitError::TooFolded {
                s,
                leg,
                distance: e.distance,
                min: reach.0,
            }
        } else {
            GaitError::OutOfReach {
                s,
                leg,
                distance: e.distance,
                reach: reach.1,
            }
        }
    })
}

/// The hip-ankle distances `(min, max)` a leg of geometry `g` may take ([`REACH_MARGIN`]).
pub(crate) fn reach_of(g: &Geometry) -> (f64, f64) {
    let leg = g.thigh + g.shin;
    (
        (g.thigh - g.shin).abs() + REACH_MARGIN * leg,
        leg * (1.0 - REACH_MARGIN),
    )
}

impl WalkingPattern {
    /// Build the walking pattern of `gait` for `robot` and check that it is geometrically
    /// possible: [`WalkingPattern::unchecked`], then [`WalkingPattern::check`] with the
    /// default [`CheckOptions`].
    ///
    /// Errors: those of [`WalkingPattern::unchecked`] and of [`WalkingPattern::check`].
    pub fn new(robot: &Robot, gait: &Gait) -> Result<WalkingPattern, GaitError> {
        let pattern = WalkingPattern::unchecked(robot, gait)?;
        pattern.check(robot, &CheckOptions::default())?;
        Ok(pattern)
    }

    /// Build the walking pattern of `gait` for `robot` without checking it along the step:
    /// the Table I quantities and the polynomial coefficients of Eqs 17-23 (the eighth
    /// condition of Eq 23 is `z_a'' = 0` at heel strike, docs/model.md). For diagnostics and for
    /// the tests of the checks; [`WalkingPattern::new`] checks.
    ///
    /// Errors: an invalid robot or gait; [`GaitError::StepTooLong`] when `H_max`'s square
    /// root is undefined; [`GaitError::Invalid`] on `pattern.apex_x` when the apex `d` does
    /// not lie strictly between the swing ankle's lift-off and touch-down positions.
    pub fn unchecked(robot: &Robot, gait: &Gait) -> Result<WalkingPattern, GaitError> {
        robot.validate()?;
        gait.validate()?;
        let geometry = Geometry::of(robot);
        let table = table_i(&geometry, gait)?;
        let (ds, s_c) = (gait.step_length, gait.s_c);
        let (z_ssp, z_dsp) = hip_heights(&table, s_c);
        let ankle = swing_ankle(&geometry, &table, gait)?;
        let trajectories = Trajectories {
            x: Polynomial {
                origin: 0.0,
                coefficients: [table.x_s, ds, 0.0, 0.0, 0.0, 0.0],
            },
            z_ssp,
            z_dsp,
            q1_dsp: Polynomial::quintic_transition(s_c, 0.0, 1.0, table.theta_s),
            q7_ssp: Polynomial::quintic_transition(0.0, table.theta_s, s_c, table.theta_e),
            q7_dsp: Polynomial::quintic_transition(s_c, table.theta_e, 1.0, 0.0),
            x_a: ankle.x_a,
            z_a_rise: ankle.z_rise,
            z_a_fall: ankle.z_fall,
        };
        Ok(WalkingPattern {
            step_length: ds,
            s_c,
            friction: FrictionCones::new(gait.mu),
            pattern: gait.pattern,
            geometry,
            table,
            trajectories,
            reach: reach_of(&geometry),
        })
    }

    /// Check the pattern along the whole step for `robot` (the robot it was built for):
    /// first both legs within reach, then the contact points, the knees and the ground
    /// clearance of [`crate::check`], each on the grid of `options` with its extremes
    /// refined.
    ///
    /// Errors: [`GaitError::OutOfReach`] / [`GaitError::TooFolded`] at the worst point when a
    /// hip-ankle distance leaves `[|l_th - l_sh|, l_th + l_sh]` shrunk by [`REACH_MARGIN`];
    /// [`GaitError::ImpossiblePattern`] at the worst point of the first geometric check that
    /// fails.
    pub fn check(&self, robot: &Robot, options: &CheckOptions) -> Result<(), GaitError> {
        self.check_reach(&options.refinement)?;
        let margins = self.margins(robot, options)?;
        match check::failure(&margins, &self.pattern, check::leg_length(robot)) {
            Some(failure) => Err(GaitError::ImpossiblePattern(failure)),
            None => Ok(()),
        }
    }

    /// The smallest value of every margin of [`crate::check`] on each phase, for `robot`
    /// (the robot the pattern was built for).
    ///
    /// Errors: [`GaitError::OutOfReach`] / [`GaitError::TooFolded`] where the posture does not
    /// exist.
    pub fn margins(
        &self,
        robot: &Robot,
        options: &CheckOptions,
    ) -> Result<Vec<check::Margin>, GaitError> {
        let posture = |s: f64, phase: Phase| self.point(s, phase).map(|p| p.q);
        check::margins(robot, &posture, (self.s_c, self.step_length), options)
    }

    /// Step length `D_s`, in m.
    pub fn step_length(&self) -> f64 {
        self.step_length
    }

    /// End `s_c` of the single support phase.
    pub fn s_c(&self) -> f64 {
        self.s_c
    }

    /// Coulomb friction coefficient `mu` of the gait.
    pub fn mu(&self) -> f64 {
        self.friction.mu
    }

    /// The friction-dependent matrices of the constraint rows at this gait's `mu`.
    pub fn friction(&self) -> &FrictionCones {
        &self.friction
    }

    /// The same pattern with the friction coefficient `mu` (the path does not depend on it,
    /// only the friction cones of the constraint rows do).
    pub fn with_mu(&self, mu: f64) -> WalkingPattern {
        WalkingPattern {
            friction: FrictionCones::new(mu),
            ..self.clone()
        }
    }

    /// The Table I quantities in metres and radians.
    pub fn table_i(&self) -> &TableI {
        &self.table
    }

    /// The polynomial trajectories of Eqs 15-23.
    pub fn trajectories(&self) -> &Trajectories {
        &self.trajectories
    }

    /// The admissible hip-ankle distances `(min, max)` checked along the step, in m.
    pub fn reach(&self) -> (f64, f64) {
        self.reach
    }

    /// The phase that holds at `s`: [`Phase::Ssp`] for `s <= s_c`, [`Phase::Dsp`] after.
    pub fn phase_at(&self, s: f64) -> Phase {
        if s <= self.s_c {
            Phase::Ssp
        } else {
            Phase::Dsp
        }
    }

    /// Swing-ankle height `z_a` as a function of `x_a` (Eq 23): value, `dz_a/dx_a`,
    /// `d^2 z_a/dx_a^2`.
    pub fn swing_ankle_height(&self, x_a: f64) -> Jet {
        if x_a <= self.table.d {
            self.trajectories.z_a_rise.jet(x_a)
        } else {
            self.trajectories.z_a_fall.jet(x_a)
        }
    }

    fn targets(&self, s: f64, phase: Phase) -> Targets {
        let t = &self.trajectories;
        let g = &self.geometry;
        let x = t.x.jet(s);
        match phase {
            Phase::Ssp => {
                let x_a = t.x_a.jet(s);
                let z_a = self.swing_ankle_height(x_a.value).compose(x_a);
                Targets {
                    hip: PointJet::from_coordinates(x, t.z_ssp.jet(s)),
                    stance_foot: Jet::constant(0.0),
                    stance_ankle: PointJet::fixed(Vector2::new(0.0, g.height)),
                    swing_foot: t.q7_ssp.jet(s),
                    swing_ankle: PointJet::from_coordinates(x_a, z_a),
                    stance_foot_sin_cos: (0.0, 1.0),
                    swing_foot_sin_cos: None,
                }
            }
            Phase::Dsp => {
                let q1 = t.q1_dsp.jet(s);
                let q7 = t.q7_dsp.jet(s);
                let (stance_ankle, stance_foot_sin_cos) =
                    pivoting_ankle(Vector2::new(g.toe, 0.0), Vector2::new(g.toe, -g.height), q1);
                let (swing_ankle, swing_foot_sin_cos) = pivoting_ankle(
                    Vector2::new(self.step_length - g.heel, 0.0),
                    Vector2::new(-g.heel, -g.height),
                    q7,
                );
                Targets {
                    hip: PointJet::from_coordinates(x, t.z_dsp.jet(s)),
                    stance_foot: q1,
                    stance_ankle,
                    swing_foot: q7,
                    swing_ankle,
                    stance_foot_sin_cos,
                    swing_foot_sin_cos: Some(swing_foot_sin_cos),
                }
            }
        }
    }

    /// The reach check: the margins `max - L` and `L - min` of both legs' hip-ankle
    /// distances `L` from the task-space targets (no inverse kinematics), smallest values
    /// refined.
    fn check_reach(&self, refinement: &Refinement) -> Result<(), GaitError> {
        let (min, max) = self.reach;
        let legs = [Leg::Stance, Leg::Swing];
        // (margin, s, leg) of the worst too-long and too-short distance.
        let mut long = (f64::INFINITY, 0.0, Leg::Stance);
        let mut short = long;
        let phases = [(Phase::Ssp, (0.0, self.s_c)), (Phase::Dsp, (self.s_c, 1.0))];
        for (phase, interval) in phases {
            let margins = |s: f64| {
                let t = self.targets(s, phase);
                let [a, b] =
                    [t.stance_ankle, t.swing_ankle].map(|ankle| (ankle.value - t.hip.value).norm());
                Ok::<_, GaitError>([max - a, max - b, a - min, b - min])
            };
            let e = extremum::smallest(margins, interval, [0.0; 4], refinement)?;
            for (k, leg) in legs.into_iter().enumerate() {
                if e[k].value < long.0 {
                    long = (e[k].value, e[k].s, leg);
                }
                if e[k + 2].value < short.0 {
                    short = (e[k + 2].value, e[k + 2].s, leg);
                }
            }
        }
        if long.0 < 0.0 {
            return Err(GaitError::OutOfReach {
                s: long.1,
                leg: long.2,
                distance: max - long.0,
                reach: max,
            });
        }
        if short.0 < 0.0 {
            return Err(GaitError::TooFolded {
                s: short.1,
                leg: short.2,
                distance: min + short.0,
                min,
            });
        }
        Ok(())
    }

    fn leg(
        &self,
        s: f64,
        leg: Leg,
        hip: &PointJet,
        ankle: &PointJet,
    ) -> Result<LegAngles, GaitError> {
        leg_angles(&self.geometry, self.reach, (s, leg), hip, ankle)
    }

    /// The posture `q(s)` and its exact derivatives `q'(s)`, `q''(s)` in `phase`
    /// (Eqs 24-28): the task-space polynomials differentiated analytically, the legs by the
    /// differentiated closure equations of [`crate::two_link`].
    ///
    /// `s` must lie in `[0, 1]` and in the phase (`[0, s_c]` for SSP, `[s_c, 1]` for DSP; at
    /// `s_c` both give the one-sided limits).
    pub fn point(&self, s: f64, phase: Phase) -> Result<PathPoint, GaitError> {
        Ok(self.point_and_angles(s, phase)?.0)
    }

    /// [`WalkingPattern::point`] with the sines and cosines of its seven angles, taken from
    /// the construction (the inverse kinematics gives them algebraically, the foot angles
    /// need at most one `sin_cos` each) rather than recomputed from `q`: equal to
    /// `Angles::new(&point.q)` to round-off, for [`crate::projection::rows_at`].
    pub fn point_and_angles(&self, s: f64, phase: Phase) -> Result<(PathPoint, Angles), GaitError> {
        if !(0.0..=1.0).contains(&s) {
            return Err(GaitError::OutsideStep { s });
        }
        let in_phase = match phase {
            Phase::Ssp => s <= self.s_c,
            Phase::Dsp => s >= self.s_c,
        };
        if !in_phase {
            return Err(GaitError::WrongPhase {
                s,
                phase,
                s_c: self.s_c,
            });
        }
        let t = self.targets(s, phase);
        let stance = self.leg(s, Leg::Stance, &t.hip, &t.stance_ankle)?;
        let swing = self.leg(s, Leg::Swing, &t.hip, &t.swing_ankle)?;
        let trunk = Jet::constant(0.0);
        let x = Jet {
            value: t.hip.value.x,
            d1: t.hip.d1.x,
            d2: t.hip.d2.x,
        };
        let z = Jet {
            value: t.hip.value.y,
            d1: t.hip.d1.y,
            d2: t.hip.d2.y,
        };
        let jets = [
            t.stance_foot,
            stance.shin,
            stance.thigh,
            trunk,
            swing.thigh,
            swing.shin,
            t.swing_foot,
            x,
            z,
        ];
        let trig = [
            t.stance_foot_sin_cos,
            stance.shin_sin_cos,
            stance.thigh_sin_cos,
            (0.0, 1.0),
            swing.thigh_sin_cos,
            swing.shin_sin_cos,
            t.swing_foot_sin_cos
                .unwrap_or_else(|| t.swing_foot.value.sin_cos()),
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

    /// [`WalkingPattern::point`] in the phase that holds at `s` ([`WalkingPattern::phase_at`]).
    pub fn point_at(&self, s: f64) -> Result<PathPoint, GaitError> {
        self.point(s, self.phase_at(s))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn construction_angles_are_the_sines_and_cosines_of_q() {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data"));
        for (robot, gait) in [
            ("robots/table2.json", "gaits/example1.json"),
            ("robots/table3.json", "gaits/example2.json"),
        ] {
            let robot = Robot::from_path(&root.join(robot)).unwrap();
            let gait = Gait::from_path(&root.join(gait)).unwrap();
            let pattern = WalkingPattern::new(&robot, &gait).unwrap();
            for i in 0..=100 {
                let s = i as f64 / 100.0;
                for phase in [Phase::Ssp, Phase::Dsp] {
                    let Ok((point, angles)) = pattern.point_and_angles(s, phase) else {
                        continue;
                    };
                    assert_eq!(point, pattern.point(s, phase).unwrap());
                    for k in 0..7 {
                        let (sin, cos) = angles.sin_cos(k);
                        let (sin_q, cos_q) = point.q[k].sin_cos();
                        assert!(
                            (sin - sin_q).abs() < 1e-14 && (cos - cos_q).abs() < 1e-14,
                            "s = {s}, angle {k}: ({sin}, {cos}) vs ({sin_q}, {cos_q})"
                        );
                    }
                }
            }
        }
    }
}
