//! Positions, Jacobians and velocity-product accelerations of the points of the biped
//! (docs/model.md).
//!
//! Every point `p` of the model is the hip plus a chain of rotated body vectors,
//! `p = (x, z) + sum_i R(q_i) r_i`, with `R(θ)(u_x, u_z) = (u_x cos θ + u_z sin θ,
//! -u_x sin θ + u_z cos θ)`. Hence, in closed form,
//! `∂p/∂q_i = R'(q_i) r_i`, `∂p/∂(x, z) = I`, and the velocity part of the acceleration is
//! `Jdot qd = -sum_i R(q_i) r_i qd_i^2` (because `R'' = -R`).

use nalgebra::{SMatrix, Vector2};

use crate::coords::{self, Coords, Segment, ANGLES};
use crate::params::Robot;

/// The 2x9 Jacobian `∂p/∂q` of a point `p = (x, z)` of the model.
pub type PointJacobian = SMatrix<f64, 2, 9>;

/// Ground-frame positions `(x, z)` of the landmarks of the biped and of its whole-body
/// centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Points {
    /// Hip joint (equal to `(q[X], q[Z])`).
    pub hip: Vector2<f64>,
    /// Stance knee.
    pub stance_knee: Vector2<f64>,
    /// Stance ankle.
    pub stance_ankle: Vector2<f64>,
    /// Stance heel (contact point A in SSP).
    pub stance_heel: Vector2<f64>,
    /// Stance toe (contact point B in SSP and DSP).
    pub stance_toe: Vector2<f64>,
    /// Swing knee.
    pub swing_knee: Vector2<f64>,
    /// Swing ankle.
    pub swing_ankle: Vector2<f64>,
    /// Swing heel (contact point C in DSP).
    pub swing_heel: Vector2<f64>,
    /// Swing toe.
    pub swing_toe: Vector2<f64>,
    /// Whole-body centre of mass.
    pub com: Vector2<f64>,
}

impl Points {
    /// The points with their output names (README.md "Inputs") (`hip`, `stance_knee`, ..., `com`),
    /// in that order.
    pub fn named(&self) -> [(&'static str, Vector2<f64>); 10] {
        [
            ("hip", self.hip),
            ("stance_knee", self.stance_knee),
            ("stance_ankle", self.stance_ankle),
            ("stance_heel", self.stance_heel),
            ("stance_toe", self.stance_toe),
            ("swing_knee", self.swing_knee),
            ("swing_ankle", self.swing_ankle),
            ("swing_heel", self.swing_heel),
            ("swing_toe", self.swing_toe),
            ("com", self.com),
        ]
    }
}

/// A landmark of the biped whose position, Jacobian and `Jdot qd` are available through
/// [`point`], [`point_jacobian`] and [`point_jdot_qd`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyPoint {
    /// Stance knee.
    StanceKnee,
    /// Stance ankle.
    StanceAnkle,
    /// Stance heel (A).
    StanceHeel,
    /// Stance toe (B).
    StanceToe,
    /// Swing knee.
    SwingKnee,
    /// Swing ankle.
    SwingAnkle,
    /// Swing heel (C).
    SwingHeel,
    /// Swing toe.
    SwingToe,
    /// Centre of mass of one segment.
    SegmentCom(Segment),
}

/// `sin` and `cos` of the seven absolute angles `q1 .. q7` of one configuration, computed
/// once and shared by every quantity evaluated there (the path dynamics of
/// [`crate::eom::PathDynamics::at`] and the contact Jacobians of
/// [`crate::contact::jacobian_ssp_at`] and [`crate::contact::jacobian_dsp_at`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angles {
    sin: [f64; ANGLES],
    cos: [f64; ANGLES],
}

impl Angles {
    /// Evaluate the trigonometric functions of `q1 .. q7`.
    pub fn new(q: &Coords) -> Angles {
        let mut sin = [0.0; ANGLES];
        let mut cos = [0.0; ANGLES];
        for i in 0..ANGLES {
            let (s, c) = q[i].sin_cos();
            sin[i] = s;
            cos[i] = c;
        }
        Angles { sin, cos }
    }

    /// The angles from their sines and cosines, known from elsewhere (e.g. the inverse
    /// kinematics that produced them): `sin[i] = sin q_{i+1}`, `cos[i] = cos q_{i+1}`. The
    /// caller is responsible for their consistency (`sin^2 + cos^2 = 1` to round-off, and the
    /// angles of the configuration the quantities are then evaluated at).
    #[inline]
    pub fn from_sin_cos(sin: [f64; ANGLES], cos: [f64; ANGLES]) -> Angles {
        Angles { sin, cos }
    }

    /// `(sin q_{i+1}, cos q_{i+1})` for `i` in `0 .. 7`.
    #[inline]
    pub fn sin_cos(&self, i: usize) -> (f64, f64) {
        (self.sin[i], self.cos[i])
    }

    /// `R(q_i) u`.
    #[inline]
    pub(crate) fn rotate(&self, i: usize, u: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = (self.sin[i], self.cos[i]);
        Vector2::new(u.x * c + u.y * s, -u.x * s + u.y * c)
    }

    /// `R'(q_i) u = ∂(R(q_i) u)/∂q_i`.
    #[inline]
    pub(crate) fn rotate_derivative(&self, i: usize, u: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = (self.sin[i], self.cos[i]);
        Vector2::new(-u.x * s + u.y * c, -u.x * c - u.y * s)
    }
}

/// A point as the hip plus at most three rotated body vectors `(angle index, r_i)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chain {
    terms: [(usize, Vector2<f64>); 3],
    len: usize,
}

impl Chain {
    fn one(a: (usize, Vector2<f64>)) -> Chain {
        Chain {
            terms: [a, a, a],
            len: 1,
        }
    }

    fn two(a: (usize, Vector2<f64>), b: (usize, Vector2<f64>)) -> Chain {
        Chain {
            terms: [a, b, b],
            len: 2,
        }
    }

    fn three(
        a: (usize, Vector2<f64>),
        b: (usize, Vector2<f64>),
        c: (usize, Vector2<f64>),
    ) -> Chain {
        Chain {
            terms: [a, b, c],
            len: 3,
        }
    }

    /// The rotated body vectors `(angle index, r_i)`.
    #[inline]
    pub(crate) fn terms(&self) -> &[(usize, Vector2<f64>)] {
        &self.terms[..self.len]
    }

    /// Position `hip + sum_i R(q_i) r_i`.
    pub(crate) fn position(&self, angles: &Angles, hip: Vector2<f64>) -> Vector2<f64> {
        self.terms()
            .iter()
            .fold(hip, |p, &(i, r)| p + angles.rotate(i, r))
    }

    /// The non-zero angle columns `(i, ∂p/∂q_i)` of the Jacobian; the `(x, z)` block is `I`.
    #[inline]
    pub(crate) fn partials(&self, angles: &Angles) -> ([(usize, Vector2<f64>); 3], usize) {
        let mut out = [(0, Vector2::zeros()); 3];
        for (o, &(i, r)) in out.iter_mut().zip(self.terms()) {
            *o = (i, angles.rotate_derivative(i, r));
        }
        (out, self.len)
    }

    /// The full 2x9 Jacobian.
    #[inline]
    pub(crate) fn jacobian(&self, angles: &Angles) -> PointJacobian {
        let mut j = PointJacobian::zeros();
        let (cols, n) = self.partials(angles);
        for &(i, a) in &cols[..n] {
            j[(0, i)] = a.x;
            j[(1, i)] = a.y;
        }
        j[(0, coords::X)] = 1.0;
        j[(1, coords::Z)] = 1.0;
        j
    }

    /// `Jdot qd = -sum_i R(q_i) r_i qd_i^2`.
    pub(crate) fn jdot_qd(&self, angles: &Angles, qd: &Coords) -> Vector2<f64> {
        self.terms().iter().fold(Vector2::zeros(), |acc, &(i, r)| {
            acc - angles.rotate(i, r) * (qd[i] * qd[i])
        })
    }
}

/// The constant body vectors of the model, in each link's own frame.
#[derive(Debug, Clone, Copy)]
struct BodyVectors {
    thigh: Vector2<f64>,
    shin: Vector2<f64>,
    heel: Vector2<f64>,
    toe: Vector2<f64>,
    thigh_com: Vector2<f64>,
    shin_com: Vector2<f64>,
    foot_com: Vector2<f64>,
    trunk_com: Vector2<f64>,
}

impl BodyVectors {
    fn new(robot: &Robot) -> BodyVectors {
        let l = &robot.links;
        let g = &robot.foot_geometry;
        let (forward, below) = l.foot.com.offsets();
        BodyVectors {
            thigh: Vector2::new(0.0, -l.thigh.length),
            shin: Vector2::new(0.0, -l.shin.length),
            heel: Vector2::new(-g.heel, -g.height),
            toe: Vector2::new(g.toe, -g.height),
            thigh_com: Vector2::new(0.0, -l.thigh.com),
            shin_com: Vector2::new(0.0, -l.shin.com),
            foot_com: Vector2::new(forward, -below),
            trunk_com: Vector2::new(0.0, l.trunk.com),
        }
    }

    /// The chain of a landmark. Stance leg: thigh `q3`, shin `q2`, foot `q1`; swing leg:
    /// thigh `q5`, shin `q6`, foot `q7`.
    #[inline]
    fn chain(&self, p: BodyPoint) -> Chain {
        use coords::{
            STANCE_FOOT as SF, STANCE_SHIN as SS, STANCE_THIGH as ST, SWING_FOOT as WF,
            SWING_SHIN as WS, SWING_THIGH as WT, TRUNK,
        };
        let v = self;
        match p {
            BodyPoint::StanceKnee => Chain::one((ST, v.thigh)),
            BodyPoint::StanceAnkle => Chain::two((ST, v.thigh), (SS, v.shin)),
            BodyPoint::StanceHeel => Chain::three((ST, v.thigh), (SS, v.shin), (SF, v.heel)),
            BodyPoint::StanceToe => Chain::three((ST, v.thigh), (SS, v.shin), (SF, v.toe)),
            BodyPoint::SwingKnee => Chain::one((WT, v.thigh)),
            BodyPoint::SwingAnkle => Chain::two((WT, v.thigh), (WS, v.shin)),
            BodyPoint::SwingHeel => Chain::three((WT, v.thigh), (WS, v.shin), (WF, v.heel)),
            BodyPoint::SwingToe => Chain::three((WT, v.thigh), (WS, v.shin), (WF, v.toe)),
            BodyPoint::SegmentCom(s) => match s {
                Segment::StanceFoot => Chain::three((ST, v.thigh), (SS, v.shin), (SF, v.foot_com)),
                Segment::StanceShin => Chain::two((ST, v.thigh), (SS, v.shin_com)),
                Segment::StanceThigh => Chain::one((ST, v.thigh_com)),
                Segment::Trunk => Chain::one((TRUNK, v.trunk_com)),
                Segment::SwingThigh => Chain::one((WT, v.thigh_com)),
                Segment::SwingShin => Chain::two((WT, v.thigh), (WS, v.shin_com)),
                Segment::SwingFoot => Chain::three((WT, v.thigh), (WS, v.shin), (WF, v.foot_com)),
            },
        }
    }
}

/// The chain of a landmark of `robot` (crate-internal building block of the dynamics).
#[inline]
pub(crate) fn body_chain(robot: &Robot, p: BodyPoint) -> Chain {
    BodyVectors::new(robot).chain(p)
}

/// The chains of the seven segment centres of mass, in the order of [`Segment::ALL`]
/// (crate-internal building block of the dynamics).
#[inline(always)]
pub(crate) fn segment_com_chains(robot: &Robot) -> [Chain; 7] {
    let v = BodyVectors::new(robot);
    // Written out (rather than mapped over `Segment::ALL`) so that each `chain` is resolved
    // at compile time: the chains are rebuilt at every path sample.
    [
        v.chain(BodyPoint::SegmentCom(Segment::StanceFoot)),
        v.chain(BodyPoint::SegmentCom(Segment::StanceShin)),
        v.chain(BodyPoint::SegmentCom(Segment::StanceThigh)),
        v.chain(BodyPoint::SegmentCom(Segment::Trunk)),
        v.chain(BodyPoint::SegmentCom(Segment::SwingThigh)),
        v.chain(BodyPoint::SegmentCom(Segment::SwingShin)),
        v.chain(BodyPoint::SegmentCom(Segment::SwingFoot)),
    ]
}

fn hip(q: &Coords) -> Vector2<f64> {
    Vector2::new(q[coords::X], q[coords::Z])
}

/// Ground-frame position of one landmark at configuration `q`.
pub fn point(robot: &Robot, q: &Coords, p: BodyPoint) -> Vector2<f64> {
    body_chain(robot, p).position(&Angles::new(q), hip(q))
}

/// Jacobian `∂p/∂q` (2x9) of one landmark at `q`, in closed form.
pub fn point_jacobian(robot: &Robot, q: &Coords, p: BodyPoint) -> PointJacobian {
    body_chain(robot, p).jacobian(&Angles::new(q))
}

/// The velocity part `Jdot(q, qd) qd` of the landmark's acceleration
/// (`pdd = J qdd + Jdot qd`), in closed form `-sum_i R(q_i) r_i qd_i^2`.
pub fn point_jdot_qd(robot: &Robot, q: &Coords, qd: &Coords, p: BodyPoint) -> Vector2<f64> {
    body_chain(robot, p).jdot_qd(&Angles::new(q), qd)
}

/// Centres of mass of the seven segments, in the order of [`Segment::ALL`] (stance foot,
/// stance shin, stance thigh, trunk, swing thigh, swing shin, swing foot).
pub fn link_coms(robot: &Robot, q: &Coords) -> [Vector2<f64>; 7] {
    let a = Angles::new(q);
    let h = hip(q);
    segment_com_chains(robot).map(|c| c.position(&a, h))
}

/// Jacobians (2x9) of the seven segment centres of mass, in the order of [`Segment::ALL`].
pub fn link_com_jacobians(robot: &Robot, q: &Coords) -> [PointJacobian; 7] {
    let a = Angles::new(q);
    segment_com_chains(robot).map(|c| c.jacobian(&a))
}

/// `Jdot qd` of the seven segment centres of mass, in the order of [`Segment::ALL`].
pub fn link_com_jdot_qd(robot: &Robot, q: &Coords, qd: &Coords) -> [Vector2<f64>; 7] {
    let a = Angles::new(q);
    segment_com_chains(robot).map(|c| c.jdot_qd(&a, qd))
}

/// Whole-body centre of mass `sum_k m_k p_k / m`.
pub fn com(robot: &Robot, q: &Coords) -> Vector2<f64> {
    weighted_sum(robot, link_coms(robot, q))
}

/// Jacobian (2x9) of the whole-body centre of mass, `sum_k m_k J_k / m`.
pub fn com_jacobian(robot: &Robot, q: &Coords) -> PointJacobian {
    let js = link_com_jacobians(robot, q);
    let mut j = PointJacobian::zeros();
    for (s, jk) in Segment::ALL.iter().zip(js.iter()) {
        j += jk * robot.segment_mass(*s);
    }
    j / robot.total_mass()
}

/// `Jdot qd` of the whole-body centre of mass, `sum_k m_k Jdot_k qd / m`.
pub fn com_jdot_qd(robot: &Robot, q: &Coords, qd: &Coords) -> Vector2<f64> {
    weighted_sum(robot, link_com_jdot_qd(robot, q, qd))
}

fn weighted_sum(robot: &Robot, v: [Vector2<f64>; 7]) -> Vector2<f64> {
    let sum = Segment::ALL
        .iter()
        .zip(v.iter())
        .fold(Vector2::zeros(), |acc, (s, p)| {
            acc + p * robot.segment_mass(*s)
        });
    sum / robot.total_mass()
}

/// All landmarks and the whole-body centre of mass at configuration `q`.
pub fn points(robot: &Robot, q: &Coords) -> Points {
    let v = BodyVectors::new(robot);
    let a = Angles::new(q);
    let hip = hip(q);
    let stance_knee = hip + a.rotate(coords::STANCE_THIGH, v.thigh);
    let stance_ankle = stance_knee + a.rotate(coords::STANCE_SHIN, v.shin);
    let swing_knee = hip + a.rotate(coords::SWING_THIGH, v.thigh);
    let swing_ankle = swing_knee + a.rotate(coords::SWING_SHIN, v.shin);
    Points {
        hip,
        stance_knee,
        stance_ankle,
        stance_heel: stance_ankle + a.rotate(coords::STANCE_FOOT, v.heel),
        stance_toe: stance_ankle + a.rotate(coords::STANCE_FOOT, v.toe),
        swing_knee,
        swing_ankle,
        swing_heel: swing_ankle + a.rotate(coords::SWING_FOOT, v.heel),
        swing_toe: swing_ankle + a.rotate(coords::SWING_FOOT, v.toe),
        com: weighted_sum(
            robot,
            Segment::ALL.map(|s| v.chain(BodyPoint::SegmentCom(s)).position(&a, hip)),
        ),
    }
}
