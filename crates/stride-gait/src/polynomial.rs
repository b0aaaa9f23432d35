//! Polynomials of degree at most five in a shifted variable, the building block of the
//! walking pattern's trajectories (Eqs 17-23).

use crate::jet::Jet;

/// `p(s) = sum_k c_k (s - origin)^k`, `k = 0..=5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polynomial {
    /// The point about which the polynomial is expanded.
    pub origin: f64,
    /// Coefficients `c_0 .. c_5` of the powers of `(s - origin)`.
    pub coefficients: [f64; 6],
}

impl Polynomial {
    /// The quintic from `v0` at `s0` to `v1` at `s1` with zero first and second derivatives
    /// at both ends (the form of Eqs 20-22): `v0 + (v1 - v0) (10 t^3 - 15 t^4 + 6 t^5)`,
    /// `t = (s - s0) / (s1 - s0)`, expanded about `s0`. Needs `s1 != s0`.
    pub fn quintic_transition(s0: f64, v0: f64, s1: f64, v1: f64) -> Polynomial {
        let l = s1 - s0;
        let dv = v1 - v0;
        Polynomial {
            origin: s0,
            coefficients: [
                v0,
                0.0,
                0.0,
                10.0 * dv / l.powi(3),
                -15.0 * dv / l.powi(4),
                6.0 * dv / l.powi(5),
            ],
        }
    }

    /// The value and the first two derivatives at `s` (Horner's scheme).
    pub fn jet(&self, s: f64) -> Jet {
        let y = s - self.origin;
        let c = &self.coefficients;
        let mut value = 0.0;
        let mut d1 = 0.0;
        let mut d2 = 0.0;
        for k in (0..6).rev() {
            d2 = d2 * y + 2.0 * d1;
            d1 = d1 * y + value;
            value = value * y + c[k];
        }
        Jet { value, d1, d2 }
    }

    /// The coefficients `m_0 .. m_5` of the same polynomial in powers of `s` itself
    /// (`p(s) = sum_k m_k s^k`), the form in which the paper prints Eqs 36-38.
    pub fn monomial_coefficients(&self) -> [f64; 6] {
        // Binomial expansion of (s - o)^k.
        let o = self.origin;
        let mut m = [0.0; 6];
        for (k, &c) in self.coefficients.iter().enumerate() {
            let mut binomial = 1.0;
            for (j, m_j) in m.iter_mut().enumerate().take(k + 1) {
                // term c * C(k, j) s^j (-o)^(k-j)
                *m_j += c * binomial * (-o).powi((k - j) as i32);
                binomial = binomial * (k - j) as f64 / (j + 1) as f64;
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_derivatives_match_the_expanded_sum() {
        let p = Polynomial {
            origin: 0.3,
            coefficients: [1.0, -2.0, 0.5, 3.0, -1.5, 0.25],
        };
        let s = 0.9_f64;
        let y = s - 0.3;
        let c = p.coefficients;
        let value: f64 = (0..6).map(|k| c[k] * y.powi(k as i32)).sum();
        let d1: f64 = (1..6).map(|k| k as f64 * c[k] * y.powi(k as i32 - 1)).sum();
        let d2: f64 = (2..6)
            .map(|k| (k * (k - 1)) as f64 * c[k] * y.powi(k as i32 - 2))
            .sum();
        let j = p.jet(s);
        assert!((j.value - value).abs() < 1e-14);
        assert!((j.d1 - d1).abs() < 1e-13);
        assert!((j.d2 - d2).abs() < 1e-12);
        let m = p.monomial_coefficients();
        let direct: f64 = (0..6).map(|k| m[k] * s.powi(k as i32)).sum();
        assert!((direct - value).abs() < 1e-13);
    }

    #[test]
    fn quintic_transition_meets_its_end_conditions() {
        let p = Polynomial::quintic_transition(0.2, 1.0, 0.7, -0.5);
        let a = p.jet(0.2);
        let b = p.jet(0.7);
        assert_eq!((a.value, a.d1, a.d2), (1.0, 0.0, 0.0));
        assert!((b.value + 0.5).abs() < 1e-14);
        assert!(b.d1.abs() < 1e-12 && b.d2.abs() < 1e-10);
    }
}
