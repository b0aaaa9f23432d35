//! Golden-section search for the maximum of a unimodal function on an interval: the bracket
//! `[lo, hi]` with two interior points `x1 < x2` at the golden ratio, narrowed by one new
//! evaluation per step towards the larger of the two values.

/// `(sqrt(5) - 1) / 2`, the fraction of the bracket between an end and the farther interior
/// point.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// The state of a golden-section search: the bracket and its two interior points with their
/// values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GoldenSection {
    lo: f64,
    hi: f64,
    x1: f64,
    f1: f64,
    x2: f64,
    f2: f64,
}

impl GoldenSection {
    /// The search on `[lo, hi]`, with `f` evaluated at the lower interior point, then the
    /// upper one.
    pub fn new(f: &mut impl FnMut(f64) -> f64, lo: f64, hi: f64) -> GoldenSection {
        let (x1, x2) = (hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo));
        let f1 = f(x1);
        let f2 = f(x2);
        GoldenSection {
            lo,
            hi,
            x1,
            f1,
            x2,
            f2,
        }
    }

    /// The width `hi - lo` of the bracket.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// The interior points with their values, the lower one first.
    pub fn points(&self) -> [(f64, f64); 2] {
        [(self.x1, self.f1), (self.x2, self.f2)]
    }

    /// Narrows the bracket to the side of the larger value (`[lo, x2]` on a tie) and
    /// evaluates `f` at the one new interior point, which is returned with its value.
    pub fn narrow(&mut self, f: &mut impl FnMut(f64) -> f64) -> (f64, f64) {
        if self.f1 >= self.f2 {
            self.hi = self.x2;
            self.x2 = self.x1;
            self.f2 = self.f1;
            self.x1 = self.hi - GOLDEN * (self.hi - self.lo);
            self.f1 = f(self.x1);
            (self.x1, self.f1)
        } else {
            self.lo = self.x1;
            self.x1 = self.x2;
            self.f1 = self.f2;
            self.x2 = self.lo + GOLDEN * (self.hi - self.lo);
            self.f2 = f(self.x2);
            (self.x2, self.f2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_is_the_golden_ratio_less_one() {
        assert_eq!(GOLDEN, 0.5 * (5f64.sqrt() - 1.0));
    }

    /// `x exp(-x)` is unimodal on `[0, 4]` with its maximum at `x = 1` (where its derivative
    /// `(1 - x) exp(-x)` vanishes): the bracket keeps it and shrinks by the golden ratio per
    /// evaluation (down to `1e-6`, well above the `sqrt(eps)` within which the values near a
    /// smooth maximum no longer differ).
    #[test]
    fn brackets_the_maximum_of_a_unimodal_function() {
        let mut evaluations = 0;
        let mut f = |x: f64| {
            evaluations += 1;
            x * (-x).exp()
        };
        let mut search = GoldenSection::new(&mut f, 0.0, 4.0);
        let mut steps = 0usize;
        while search.width() > 1.0e-6 {
            search.narrow(&mut f);
            steps += 1;
            assert!(search.lo <= 1.0 && 1.0 <= search.hi, "{search:?}");
            assert!(search.lo < search.x1 && search.x1 < search.x2 && search.x2 < search.hi);
        }
        let expected = ((1.0e-6f64 / 4.0).ln() / GOLDEN.ln()).ceil() as usize;
        assert!(
            steps.abs_diff(expected) <= 1,
            "{steps} steps, {expected} expected"
        );
        assert_eq!(evaluations, steps + 2);
        let [(x1, _), (x2, _)] = search.points();
        assert!((x1 - 1.0).abs() < 1.0e-6 && (x2 - 1.0).abs() < 1.0e-6);
    }
}
