//! Typed errors of the assembly crate: bad input, never infeasibility (which is a value).

use thiserror::Error;

/// An error assembling or evaluating a biped step.
#[derive(Debug, Error)]
pub enum StepError {
    /// The robot file or parameters are invalid.
    #[error(transparent)]
    Model(#[from] stride_dynamics::ModelError),
    /// The gait file is invalid, the step cannot be reached by the legs, or the walking
    /// pattern is geometrically impossible.
    #[error(transparent)]
    Gait(#[from] stride_gait::GaitError),
    /// The canonical form could not be turned into a region (malformed rows).
    #[error("admissible region: {0}")]
    Polygon(#[from] stride_polygon::PolygonError),
    /// A solver failed on a well-posed problem (a limitation of the solver, not bad input).
    #[error("solver failure (not an input error): {0}")]
    Solver(#[source] stride_phase::SolveError),
    /// The time series of a solved step could not be exported (a limitation of the export,
    /// not an input error).
    #[error("export failure (not an input error): {reason}")]
    Export {
        /// What went wrong.
        reason: String,
    },
    /// The forward simulation of a solved step could not be run on (its constrained
    /// dynamics are singular): a limitation of the simulation, not an input error.
    #[error("forward simulation failure (not an input error): {reason}")]
    Simulation {
        /// What went wrong.
        reason: String,
    },
    /// An option is outside its meaningful range.
    #[error("invalid option `{option}`: {reason}")]
    Option {
        /// The option's name.
        option: &'static str,
        /// Why it is rejected.
        reason: String,
    },
}

impl From<stride_phase::SolveError> for StepError {
    /// The solver's error; an error of the biped field itself (the model failed at a sample)
    /// is that error again, not a solver failure.
    fn from(e: stride_phase::SolveError) -> StepError {
        match e {
            stride_phase::SolveError::Field { s, source } => match source.downcast::<StepError>() {
                Ok(model) => *model,
                Err(source) => StepError::Solver(stride_phase::SolveError::Field { s, source }),
            },
            other => StepError::Solver(other),
        }
    }
}

impl StepError {
    /// Whether the error says the legs cannot reach the step (a sweep marks the point
    /// `out_of_reach` and goes on).
    pub fn is_out_of_reach(&self) -> bool {
        matches!(self, StepError::Gait(g) if g.is_out_of_reach())
    }

    /// Whether the error says the walking pattern is geometrically impossible for the robot
    /// (a contact point off its place, a knee off its branch, a landmark below the ground):
    /// rejected input, which a sweep marks and goes on from, counted apart from
    /// [`StepError::is_out_of_reach`].
    pub fn is_impossible_pattern(&self) -> bool {
        matches!(self, StepError::Gait(g) if g.is_impossible_pattern())
    }
}
