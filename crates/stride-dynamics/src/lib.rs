//! The planar multibody model of the 7-link biped of the paper (Section 2, docs/model.md).
//!
//! Coordinates `q = [q1 .. q7, x, z]` (docs/model.md, [`coords`]): absolute pitch angles of stance
//! foot, stance shin, stance thigh, trunk, swing thigh, swing shin and swing foot, positive
//! about `+y` (heel up, trunk forward), then the hip position. The equations of motion are
//! `M(q) qdd + H(q, qd) = B tau + J^T F` (Eq 5):
//! [`inertia::mass_matrix`], [`bias::bias`], [`actuation::actuation_matrix`] and the contact
//! Jacobians of [`contact`]. Everything is closed form on fixed-size stack matrices.
//!
//! Any planar tree robot (a [`Description`], docs/formats.md) has the same quantities in
//! [`multibody`], by the composite rigid body and recursive Newton-Euler algorithms on a
//! constant [`Model`] and a preallocated [`Data`]; for the 7-link biped they equal the
//! closed forms above (tests/multibody.rs).

pub mod actuation;
pub mod bias;
pub mod contact;
pub mod coords;
pub mod description;
pub mod energy;
pub mod eom;
pub mod error;
pub mod inertia;
pub mod kinematics;
pub mod multibody;
pub mod params;
pub mod zmp;

pub use contact::ContactSet;
pub use coords::{Coords, MassMatrix, Segment};
pub use description::Description;
pub use eom::{EomCoefficients, EquationsOfMotion, PathDynamics};
pub use error::{ModelError, Num};
pub use kinematics::Angles;
pub use multibody::{Data, Model};
pub use params::{
    FootCom, FootGeometry, FootLink, Link, Links, Range, Robot, RobotRanges, TorqueLimits,
};
