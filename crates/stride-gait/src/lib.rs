//! Walking pattern of the biped (Section 3, Table I of the paper; docs/model.md): the posture
//! `q(s)` along one step with its exact path derivatives `q'(s)`, `q''(s)`, and the
//! path-projected constraint rows (docs/model.md).
//!
//! Read a [`Gait`] (the gait file of README.md "Inputs"), build a [`WalkingPattern`] for a robot,
//! evaluate [`WalkingPattern::point`] at any `s`, project the dynamics with [`projection::rows`].
//! A walking pattern from data is a [`KnotPath`] (knots of `q` over `s` and a contact
//! schedule, docs/own_gait.md); both implement the path interface [`StepPath`], and
//! [`GaitSpec`] reads a gait file of either kind.

pub mod check;
pub mod error;
pub mod extremum;
pub mod gait;
pub mod jet;
pub mod knots;
pub mod path_point;
pub mod polynomial;
pub mod projection;
pub mod source;
pub mod spline;
pub mod tree_path;
pub mod tree_rows;
pub mod two_link;
pub mod walking_pattern;

pub use check::{CheckOptions, JumpScan, Landmark, Margin, Quantity};
pub use error::{Change, GaitError, KeyChange, Leg, PatternCheck, PatternFailure, PatternKey};
pub use gait::{Gait, GaitRanges, Pattern};
pub use jet::{Jet, PointJet};
pub use knots::{ContactPoint, KnotGait, KnotMove, KnotPath, KnotTable, PathSpec, SchedulePhase};
pub use path_point::{PathPoint, Phase};
pub use polynomial::Polynomial;
pub use projection::{
    lambda_names, row_kinds, rows, rows_at, ConstraintRows, DspFamily, DspRows, RowKind, SspRows,
    FAMILY_RANK_TOL,
};
pub use source::{AnyPath, GaitSpec, KnotSpec, StepPath, StepTerms};
pub use spline::CubicSpline;
pub use tree_path::{Contact, TreeGait, TreePath, TreePhase, TreePoint};
pub use tree_rows::{tree_rows, TreeRows};
pub use walking_pattern::{TableI, Trajectories, WalkingPattern, REACH_MARGIN};
