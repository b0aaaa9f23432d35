//! Clamped cubic splines of several coordinates on one set of knots (docs/own_gait.md).
//!
//! The phase-plane method needs `q`, `q'` and `q''` along a phase, `q''` continuous (the
//! path-dynamics coefficients `c = M q'` and `d = M q'' + C(q, q') q'` enter the maximum
//! velocity curve and the integration, which must not jump inside a phase); it never uses
//! `q'''`. The cubic spline with continuous second derivative (C2) is the lowest-degree
//! piecewise polynomial with that property; its error is `O(h^4)` in the value, `O(h^3)` in
//! the slope and `O(h^2)` in the second derivative for knot spacing `h`. It is clamped: the
//! slopes at the two ends are the given `q'` of the end knots, or, without them, the slope
//! of the cubic through the four knots nearest to the end (error `O(h^3)`, the order of the
//! spline's own slope error).

/// Number of coordinates of the 7-link biped's knots (`q = [q1 .. q7, x, z]`).
pub const COORDINATES: usize = 9;

/// A clamped C2 cubic spline of `width` coordinates through `(s_k, y_k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    s: Vec<f64>,
    width: usize,
    /// The knots' values, `width` per knot.
    y: Vec<f64>,
    /// Second derivatives at the knots (the spline's moments), `width` per knot.
    m: Vec<f64>,
}

/// The knots of `splines` strictly inside `(0, 1)`, increasing, each once (the splines in
/// order of `s`, each starting where the previous ends).
pub fn interior_knots<'a>(splines: impl IntoIterator<Item = &'a CubicSpline>) -> Vec<f64> {
    let mut out: Vec<f64> = splines
        .into_iter()
        .flat_map(|sp| sp.knots().iter().copied())
        .filter(|&s| s > 0.0 && s < 1.0)
        .collect();
    out.dedup();
    out
}

/// Value, first and second derivative of every coordinate of the 7-link biped at one `s`.
pub type SplineJets = [[f64; 3]; COORDINATES];

/// The slope at `s[0]` of the cubic through the first four knots (Lagrange form).
fn end_slope(s: &[f64], y: &[f64]) -> f64 {
    let x = s[0];
    (0..4)
        .map(|j| {
            let mut denom = 1.0;
            let mut deriv = 0.0;
            for k in (0..4).filter(|&k| k != j) {
                denom *= s[j] - s[k];
                let mut prod = 1.0;
                for l in (0..4).filter(|&l| l != j && l != k) {
                    prod *= x - s[l];
                }
                deriv += prod;
            }
            y[j] * deriv / denom
        })
        .sum()
}

/// The moments of the clamped spline through `(s, y)` with end slopes `(d0, dn)`, by the
/// Thomas algorithm on the symmetric, diagonally dominant tridiagonal system.
fn moments(s: &[f64], y: &[f64], (d0, dn): (f64, f64)) -> Vec<f64> {
    let n = s.len() - 1;
    let h: Vec<f64> = s.windows(2).map(|w| w[1] - w[0]).collect();
    let slope = |i: usize| (y[i + 1] - y[i]) / h[i];
    let mut diag = vec![0.0; n + 1];
    let mut rhs = vec![0.0; n + 1];
    diag[0] = 2.0 * h[0];
    rhs[0] = 6.0 * (slope(0) - d0);
    for i in 1..n {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i] = 6.0 * (slope(i) - slope(i - 1));
    }
    diag[n] = 2.0 * h[n - 1];
    rhs[n] = 6.0 * (dn - slope(n - 1));
    // Forward elimination: the sub-diagonal of row i is h[i-1], the super-diagonal h[i].
    for i in 1..=n {
        let w = h[i - 1] / diag[i - 1];
        diag[i] -= w * h[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n + 1];
    m[n] = rhs[n] / diag[n];
    for i in (0..n).rev() {
        m[i] = (rhs[i] - h[i] * m[i + 1]) / diag[i];
    }
    m
}

impl CubicSpline {
    /// The spline of the 7-link biped's nine coordinates ([`CubicSpline::from_rows`]).
    pub fn new(
        s: Vec<f64>,
        y: Vec<[f64; COORDINATES]>,
        slopes: Option<([f64; COORDINATES], [f64; COORDINATES])>,
    ) -> CubicSpline {
        let rows = y.iter().map(|v| v.to_vec()).collect();
        CubicSpline::from_rows(s, rows, slopes.map(|(a, b)| (a.to_vec(), b.to_vec())))
    }

    /// The spline through the knots `s` (strictly increasing, at least four) with values
    /// `y` (one row of equal width per knot), clamped to the slopes `slopes` at the first and
    /// last knot when given, else to the slopes of the end cubics (module documentation).
    /// The caller checks the knots and the widths.
    pub fn from_rows(
        s: Vec<f64>,
        y: Vec<Vec<f64>>,
        slopes: Option<(Vec<f64>, Vec<f64>)>,
    ) -> CubicSpline {
        let n = s.len();
        let width = y.first().map_or(0, Vec::len);
        let mut m = vec![0.0; n * width];
        for i in 0..width {
            let yi: Vec<f64> = y.iter().map(|v| v[i]).collect();
            let ends = match &slopes {
                Some((first, last)) => (first[i], last[i]),
                None => {
                    let rs: Vec<f64> = s.iter().rev().copied().collect();
                    let ry: Vec<f64> = yi.iter().rev().copied().collect();
                    (end_slope(&s, &yi), end_slope(&rs, &ry))
                }
            };
            for (k, mk) in moments(&s, &yi, ends).into_iter().enumerate() {
                m[k * width + i] = mk;
            }
        }
        CubicSpline {
            s,
            width,
            y: y.concat(),
            m,
        }
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.s
    }

    /// The number of coordinates.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The values at knot `k`.
    pub fn values(&self, k: usize) -> &[f64] {
        &self.y[k * self.width..(k + 1) * self.width]
    }

    /// Value, slope and second derivative of the nine coordinates of a 7-link spline at `s`
    /// ([`CubicSpline::eval_into`]).
    pub fn eval(&self, s: f64) -> SplineJets {
        let mut out = [[0.0; 3]; COORDINATES];
        self.eval_into(s, &mut out);
        out
    }

    /// Value, slope and second derivative of every coordinate at `s` (clamped to the
    /// knots' interval) into `out` (the first [`CubicSpline::width`] entries). No
    /// allocation: one binary search and a loop over the coordinates.
    pub fn eval_into(&self, s: f64, out: &mut [[f64; 3]]) {
        let last = self.s.len() - 2;
        let i = self
            .s
            .partition_point(|&k| k <= s)
            .saturating_sub(1)
            .min(last);
        let h = self.s[i + 1] - self.s[i];
        let t = (s - self.s[i]).clamp(0.0, h);
        let u = h - t;
        let w = self.width;
        for (c, jet) in out.iter_mut().enumerate().take(w) {
            let (m0, m1) = (self.m[i * w + c], self.m[(i + 1) * w + c]);
            let (y0, y1) = (self.y[i * w + c], self.y[(i + 1) * w + c]);
            let value = (m0 * u * u * u + m1 * t * t * t) / (6.0 * h)
                + (y0 / h - m0 * h / 6.0) * u
                + (y1 / h - m1 * h / 6.0) * t;
            let d1 = (m1 * t * t - m0 * u * u) / (2.0 * h) + (y1 - y0) / h - (m1 - m0) * h / 6.0;
            let d2 = (m0 * u + m1 * t) / h;
            *jet = [value, d1, d2];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic is reproduced exactly (value, slope, second derivative) by the clamped spline
    /// with its true end slopes, and by the end-cubic slopes, which are exact for a cubic.
    #[test]
    fn reproduces_a_cubic() {
        let f = |s: f64| {
            [
                1.0 - 2.0 * s + 3.0 * s * s - 4.0 * s.powi(3),
                -2.0 + 6.0 * s - 12.0 * s * s,
                6.0 - 24.0 * s,
            ]
        };
        let s: Vec<f64> = (0..=7)
            .map(|k| 0.1 + 0.13 * k as f64 + 0.01 * (k % 2) as f64)
            .collect();
        let y: Vec<[f64; COORDINATES]> = s.iter().map(|&x| [f(x)[0]; COORDINATES]).collect();
        let (a, b) = (s[0], s[s.len() - 1]);
        for slopes in [Some(([f(a)[1]; COORDINATES], [f(b)[1]; COORDINATES])), None] {
            let spline = CubicSpline::new(s.clone(), y.clone(), slopes);
            for k in 0..=50 {
                let x = a + (b - a) * k as f64 / 50.0;
                let got = spline.eval(x)[4];
                let want = f(x);
                for j in 0..3 {
                    assert!((got[j] - want[j]).abs() < 1e-10, "{x}: {got:?} vs {want:?}");
                }
            }
        }
    }

    /// The error on a smooth function falls as `h^4` in the value and `h^2` in the second
    /// derivative (halving `h` divides them by about 16 and 4).
    #[test]
    fn converges_at_the_orders_of_a_cubic_spline() {
        let errors = |n: usize| {
            let s: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
            let y: Vec<[f64; COORDINATES]> =
                s.iter().map(|&x| [x.sin().exp(); COORDINATES]).collect();
            let spline = CubicSpline::new(s, y, None);
            let (mut e0, mut e2) = (0.0_f64, 0.0_f64);
            for k in 0..=997 {
                let x = k as f64 / 997.0;
                let g = spline.eval(x)[0];
                let (sn, cs) = x.sin_cos();
                let v = sn.exp();
                e0 = e0.max((g[0] - v).abs());
                e2 = e2.max((g[2] - v * (cs * cs - sn)).abs());
            }
            (e0, e2)
        };
        let (a, b) = (errors(40), errors(80));
        assert!(
            (12.0..20.0).contains(&(a.0 / b.0)),
            "value ratio {}",
            a.0 / b.0
        );
        assert!(
            (3.0..5.0).contains(&(a.1 / b.1)),
            "second derivative ratio {}",
            a.1 / b.1
        );
    }
}
