//! The `solve`, `verify`, `sweep`, `merge`, `optimize` and `index` commands: file input and output
//! around the library calls.

mod index;
mod optimize;
mod solve;
mod sweep;
mod tree;
mod tree_sweep;
mod verify;
mod verify_tree;

pub use index::index;
pub use optimize::{optimize, OptimizeArgs};
pub use solve::solve;
pub use sweep::{merge, sweep, SweepArgs};
pub use tree::{inspect as inspect_tree, is_tree_robot};
pub use verify::{verify_dir, VerificationFailed};

/// The exit code of a step that was solved but is not certified ok: the files are written,
/// the status says why (`summary.json`), and the process ends with this code.
#[derive(Debug)]
pub struct StatusExit {
    /// The status of the step.
    pub status: stride_biped::Status,
}

impl StatusExit {
    /// The exit for `status`, `None` for a certified step (exit 0).
    pub fn of(status: stride_biped::Status) -> Option<StatusExit> {
        (!status.is_ok()).then_some(StatusExit { status })
    }

    /// The documented exit code: 2 a check failed or was not run, 3 infeasible, 4 unbounded.
    pub fn code(&self) -> u8 {
        use stride_biped::Status;
        match self.status {
            Status::Ok => 0,
            Status::CheckFailed { .. } | Status::NotCertified { .. } => 2,
            Status::Infeasible => 3,
            Status::Unbounded => 4,
        }
    }
}

impl std::fmt::Display for StatusExit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "not certified ok: {} (see summary.json)", self.status)
    }
}

impl std::error::Error for StatusExit {}

#[cfg(test)]
mod tests {
    use stride_biped::{Check, Status};

    use super::StatusExit;

    #[test]
    fn exit_codes_follow_the_documented_table() {
        let code = |s| StatusExit::of(s).map_or(0, |e| e.code());
        assert_eq!(code(Status::Ok), 0);
        for which in [
            Check::ExactCheck,
            Check::Export,
            Check::IndependentCheck,
            Check::CrossCheck,
        ] {
            assert_eq!(code(Status::CheckFailed { which }), 2);
        }
        let skipped = Check::CrossCheck;
        assert_eq!(code(Status::NotCertified { skipped }), 2);
        assert_eq!(code(Status::Infeasible), 3);
        assert_eq!(code(Status::Unbounded), 4);
    }
}
