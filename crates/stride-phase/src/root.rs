//! Bracketed root finding for event location (Illinois variant of regula falsi, with a
//! bisection step whenever the bracket fails to halve).

/// A bracket `[neg, pos]` (in either order) with `g(neg) < 0 < g(pos)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bracket {
    /// Point with a negative value.
    pub neg: f64,
    /// Point with a positive (or zero) value.
    pub pos: f64,
}

/// Shrinks the bracket of a sign change of `g` until `|pos - neg| <= tol` or `max_iter`
/// evaluations (both ends collapse onto an exact zero). `g_neg < 0 <= g_pos` are the values
/// at the ends. `g` returns `None` when it
/// cannot be evaluated, which ends the search with the bracket reached so far.
pub(crate) fn illinois(
    mut g: impl FnMut(f64) -> Option<f64>,
    neg: (f64, f64),
    pos: (f64, f64),
    tol: f64,
    max_iter: usize,
) -> Bracket {
    let (mut xn, mut gn) = neg;
    let (mut xp, mut gp) = pos;
    if gp == 0.0 {
        return Bracket { neg: xp, pos: xp };
    }
    let mut last_kept = 0i8;
    let mut width = (xp - xn).abs();
    let mut slow = 0;
    for _ in 0..max_iter {
        if (xp - xn).abs() <= tol {
            break;
        }
        let secant = (xn * gp - xp * gn) / (gp - gn);
        let inside = secant.is_finite() && (secant - xn) * (secant - xp) < 0.0;
        // Illinois steps converge superlinearly; a bisection when the bracket has failed
        // to halve over three of them keeps the worst case linear.
        let x = if slow >= 3 || !inside {
            slow = 0;
            0.5 * (xn + xp)
        } else {
            secant
        };
        let Some(gx) = g(x) else {
            break;
        };
        if gx < 0.0 {
            xn = x;
            gn = gx;
            if last_kept == 1 {
                gp *= 0.5;
            }
            last_kept = 1;
        } else {
            xp = x;
            gp = gx;
            if gx == 0.0 {
                xn = x;
                break;
            }
            if last_kept == -1 {
                gn *= 0.5;
            }
            last_kept = -1;
        }
        let new_width = (xp - xn).abs();
        if new_width > 0.5 * width {
            slow += 1;
        } else {
            slow = 0;
            width = new_width;
        }
    }
    Bracket { neg: xn, pos: xp }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_quickly() {
        let mut calls = 0;
        let b = illinois(
            |x| {
                calls += 1;
                Some(x.powi(3) - 2.0)
            },
            (0.0, -2.0),
            (2.0, 6.0),
            1e-13,
            100,
        );
        assert!((b.neg - 2f64.cbrt()).abs() < 1e-12 && (b.pos - 2f64.cbrt()).abs() < 1e-12);
        assert!(calls < 20, "{calls} evaluations");
        // Reversed bracket and a flat function.
        let b = illinois(
            |x| Some((0.3 - x).signum()),
            (0.9, -1.0),
            (0.0, 1.0),
            1e-12,
            200,
        );
        assert!((b.neg - 0.3).abs() < 1e-11);
    }
}
