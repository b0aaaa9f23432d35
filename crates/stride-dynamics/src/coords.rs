//! Generalised coordinates `q = [q1 .. q7, x, z]` of docs/model.md and the rigid segments they
//! describe.
//!
//! `q1 .. q7` are ABSOLUTE pitch angles (zero upright, positive about `+y`: heel up, trunk
//! forward, the lower end of a leg link behind its upper end) of stance foot, stance shin,
//! stance thigh, trunk, swing thigh, swing shin and swing foot; `(x, z)` is the hip joint in
//! the ground frame (`x` forward, `z` up).

use nalgebra::{SMatrix, SVector};

/// A vector of the 9 generalised coordinates (or velocities, accelerations, generalised
/// forces) in the order `[q1 .. q7, x, z]`.
pub type Coords = SVector<f64, 9>;

/// The 9x9 joint-space inertia matrix `M(q)` of Eq. (5).
pub type MassMatrix = SMatrix<f64, 9, 9>;

/// Number of generalised coordinates.
pub const DOF: usize = 9;
/// Number of absolute link angles (`q1 .. q7`).
pub const ANGLES: usize = 7;

/// Index of `q1`, the stance-foot angle.
pub const STANCE_FOOT: usize = 0;
/// Index of `q2`, the stance-shin angle.
pub const STANCE_SHIN: usize = 1;
/// Index of `q3`, the stance-thigh angle.
pub const STANCE_THIGH: usize = 2;
/// Index of `q4`, the trunk angle.
pub const TRUNK: usize = 3;
/// Index of `q5`, the swing-thigh angle.
pub const SWING_THIGH: usize = 4;
/// Index of `q6`, the swing-shin angle.
pub const SWING_SHIN: usize = 5;
/// Index of `q7`, the swing-foot angle.
pub const SWING_FOOT: usize = 6;
/// Index of `x`, the hip's horizontal position.
pub const X: usize = 7;
/// Index of `z`, the hip's height.
pub const Z: usize = 8;

/// The names of the 9 coordinates, in order, with their units: the seven absolute link
/// angles (rad) and the hip's position (m).
pub const NAMES: [(&str, &str); DOF] = [
    ("q1 stance foot angle", "rad"),
    ("q2 stance shin angle", "rad"),
    ("q3 stance thigh angle", "rad"),
    ("q4 trunk angle", "rad"),
    ("q5 swing thigh angle", "rad"),
    ("q6 swing shin angle", "rad"),
    ("q7 swing foot angle", "rad"),
    ("x hip position forward", "m"),
    ("z hip height", "m"),
];

/// One of the seven rigid links; its absolute angle is the coordinate [`Segment::index`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Segment {
    /// Stance foot (angle `q1`).
    StanceFoot,
    /// Stance shin (angle `q2`).
    StanceShin,
    /// Stance thigh (angle `q3`).
    StanceThigh,
    /// Trunk (angle `q4`).
    Trunk,
    /// Swing thigh (angle `q5`).
    SwingThigh,
    /// Swing shin (angle `q6`).
    SwingShin,
    /// Swing foot (angle `q7`).
    SwingFoot,
}

impl Segment {
    /// All seven segments in coordinate order (`q1 .. q7`).
    pub const ALL: [Segment; 7] = [
        Segment::StanceFoot,
        Segment::StanceShin,
        Segment::StanceThigh,
        Segment::Trunk,
        Segment::SwingThigh,
        Segment::SwingShin,
        Segment::SwingFoot,
    ];

    /// Index of this segment's absolute angle in [`Coords`] (0 for `q1` .. 6 for `q7`).
    pub const fn index(self) -> usize {
        match self {
            Segment::StanceFoot => STANCE_FOOT,
            Segment::StanceShin => STANCE_SHIN,
            Segment::StanceThigh => STANCE_THIGH,
            Segment::Trunk => TRUNK,
            Segment::SwingThigh => SWING_THIGH,
            Segment::SwingShin => SWING_SHIN,
            Segment::SwingFoot => SWING_FOOT,
        }
    }
}
