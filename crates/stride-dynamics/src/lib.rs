//! The planar multibody model of the 7-link biped of the paper.
//!
//! Coordinates `q = [q1 .. q7, x, z]` (SPEC 2): absolute pitch angles of stance foot, stance
//! shin, stance thigh, trunk, swing thigh, swing shin and swing foot, positive about `+y`
//! (heel up, trunk forward), then the hip position. See `docs/model.md`.

pub mod error;
pub mod params;

pub use error::ModelError;
pub use params::{FootCom, FootGeometry, FootLink, Link, Links, Robot, TorqueLimits};
