//! One-sided evaluation at a breakpoint of the path, where the constraints jump (`s_c`).

/// Which one-sided limit to take at a breakpoint `s_k`: the constraints that hold just
/// before it (`Before`, `s -> s_k-`) or just after it (`After`, `s -> s_k+`). Away from
/// breakpoints both give the same region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum Side {
    /// The limit from below, `s -> s_k-`.
    #[default]
    Before,
    /// The limit from above, `s -> s_k+`.
    After,
}
