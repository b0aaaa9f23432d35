//! A point of the walking pattern: the phase and the exact path derivatives of `q` at `s`.

use std::fmt;

use serde::Serialize;
use stride_dynamics::Coords;

/// The contact phase of the step (docs/model.md): single support for `s in [0, s_c]`, double
/// support for `s in [s_c, 1]` (both are evaluable at `s_c`, as one-sided limits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Single support: the stance foot flat on the ground (contacts heel A and toe B).
    Ssp,
    /// Double support: rear toe B and front heel C on the ground.
    Dsp,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Ssp => "ssp",
            Phase::Dsp => "dsp",
        })
    }
}

/// The posture and its path derivatives at one `s` (Eqs 26-28): `q(s)`, `q'(s)`, `q''(s)`
/// with `q = [q1 .. q7, x, z]` (docs/model.md), derivatives with respect to `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Path parameter `s in [0, 1]`.
    pub s: f64,
    /// The phase whose constraints hold (at `s_c` either, as requested).
    pub phase: Phase,
    /// Generalised coordinates `q(s)`.
    pub q: Coords,
    /// `q'(s) = dq/ds`.
    pub dq: Coords,
    /// `q''(s) = d^2 q/ds^2`.
    pub ddq: Coords,
}
