//! Errors of the solvers: bad input or a numerical failure. An infeasible step is not an
//! error (see [`crate::Infeasible`]).

/// Why a solver could not produce an answer (feasible or infeasible).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// An option is out of its range.
    #[error("option {name} = {value} is out of range ({expected})")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range.
        expected: &'static str,
    },
    /// The field's breakpoints are not finite, strictly increasing and inside `(0, 1)`.
    #[error("breakpoints must be finite, strictly increasing and inside (0, 1), got {0:?}")]
    InvalidBreakpoints(Vec<f64>),
    /// The field could not evaluate its region ([`crate::RegionField::Error`], kept as the
    /// source). The first such error ends the solve.
    #[error("the field could not evaluate the region at s = {s}")]
    Field {
        /// Where.
        s: f64,
        /// The field's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The field returned a region with a non-finite vertex.
    #[error("the region at s = {s} has a non-finite vertex")]
    NonFiniteRegion {
        /// Where.
        s: f64,
    },
    /// The branches of the switching curve leave part of the path uncovered: a critical point
    /// between the NFB samples was missed (two sign changes of `f` within one sample
    /// spacing). A smaller step resolves it.
    #[error(
        "the switching curve does not cover s in [{from}, {to}]: a critical point between NFB \
         samples was missed; use a smaller step"
    )]
    Uncovered {
        /// Start of the uncovered interval.
        from: f64,
        /// End of the uncovered interval.
        to: f64,
    },
}
