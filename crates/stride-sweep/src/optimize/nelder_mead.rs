//! The Nelder–Mead simplex method (J. A. Nelder and R. Mead, *A simplex method for function
//! minimization*, The Computer Journal 7(4), 308–313, 1965), in the form of J. C. Lagarias,
//! J. A. Reeds, M. H. Wright and P. E. Wright, *Convergence properties of the Nelder–Mead
//! simplex method in low dimensions*, SIAM Journal on Optimization 9(1), 112–147, 1998:
//! reflection `rho = 1`, expansion `chi = 2`, outside and inside contraction `gamma = 1/2`,
//! shrink `sigma = 1/2`; a new vertex is ranked after the vertices of equal value (their
//! tie-breaking rule), and the method stops when every vertex lies within `x_tolerance` of
//! the best in each coordinate and within `f_tolerance` of it in value (the test of MATLAB's
//! `fminsearch`).
//!
//! The objective returns `None` to stop the search (a spent budget); the best vertex so far
//! is then the answer.

/// Coefficients of Lagarias et al. (Section 2).
const REFLECTION: f64 = 1.0;
/// Expansion coefficient `chi`.
const EXPANSION: f64 = 2.0;
/// Contraction coefficient `gamma`.
const CONTRACTION: f64 = 0.5;
/// Shrink coefficient `sigma`.
const SHRINK: f64 = 0.5;

/// When the simplex counts as converged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Largest distance of a vertex from the best in any coordinate.
    pub x_tolerance: f64,
    /// Largest difference of a vertex's value from the best's.
    pub f_tolerance: f64,
}

/// The outcome of one run of the method.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    /// The best vertex.
    pub x: Vec<f64>,
    /// Its value.
    pub f: f64,
    /// Calls of the objective that returned a value.
    pub calls: usize,
    /// Whether the simplex met the [`Tolerances`] (`false`: the objective stopped it).
    pub converged: bool,
}

/// The simplex: its vertices, in increasing value, and the calls made.
struct Simplex {
    x: Vec<Vec<f64>>,
    f: Vec<f64>,
    calls: usize,
}

impl Simplex {
    /// Sort the vertices by value, keeping the order of equal ones (the new vertex is last
    /// before sorting, so it ranks after the vertices of its value).
    fn sort(&mut self) {
        let mut order: Vec<usize> = (0..self.f.len()).collect();
        order.sort_by(|&a, &b| self.f[a].total_cmp(&self.f[b]));
        self.x = order.iter().map(|&i| self.x[i].clone()).collect();
        self.f = order.iter().map(|&i| self.f[i]).collect();
    }

    /// Replace the worst vertex by `x` with value `f` and re-rank.
    fn replace_worst(&mut self, x: Vec<f64>, f: f64) {
        let n = self.f.len() - 1;
        self.x.remove(n);
        self.f.remove(n);
        self.x.push(x);
        self.f.push(f);
        self.sort();
    }

    fn converged(&self, tol: &Tolerances) -> bool {
        let (best, fb) = (&self.x[0], self.f[0]);
        self.x.iter().zip(&self.f).skip(1).all(|(v, &fv)| {
            (fv - fb).abs() <= tol.f_tolerance
                && v.iter()
                    .zip(best)
                    .all(|(a, b)| (a - b).abs() <= tol.x_tolerance)
        })
    }

    /// The point `c + t (c - worst)` with `c` the centroid of all vertices but the worst.
    fn along(&self, t: f64) -> Vec<f64> {
        let n = self.f.len() - 1;
        let worst = &self.x[n];
        (0..worst.len())
            .map(|j| {
                let c = self.x[..n].iter().map(|v| v[j]).sum::<f64>() / n as f64;
                c + t * (c - worst[j])
            })
            .collect()
    }

    fn best(&self, converged: bool) -> Minimum {
        Minimum {
            x: self.x[0].clone(),
            f: self.f[0],
            calls: self.calls,
            converged,
        }
    }
}

/// The objective: a value, or `None` to stop.
pub type Objective<'a> = dyn FnMut(&[f64]) -> Option<f64> + 'a;

/// Minimize `f` from the simplex `x0`, `x0 + steps[i] e_i`, until the [`Tolerances`] are
/// met or `f` returns `None`. Returns `None` only if `f` stops at `x0` already.
pub fn minimize(
    f: &mut Objective<'_>,
    x0: &[f64],
    steps: &[f64],
    tol: &Tolerances,
) -> Option<Minimum> {
    let mut s = Simplex {
        x: vec![x0.to_vec()],
        f: vec![f(x0)?],
        calls: 1,
    };
    for (i, step) in steps.iter().enumerate() {
        let mut v = x0.to_vec();
        v[i] += step;
        let Some(fv) = f(&v) else {
            s.sort();
            return Some(s.best(false));
        };
        s.calls += 1;
        s.x.push(v);
        s.f.push(fv);
    }
    s.sort();
    loop {
        if s.converged(tol) {
            return Some(s.best(true));
        }
        if iterate(&mut s, f).is_none() {
            return Some(s.best(false));
        }
    }
}

/// One iteration of Lagarias et al.'s algorithm (reflect, expand, contract outside or
/// inside, or shrink); `None` when the objective stops.
fn iterate(s: &mut Simplex, f: &mut Objective<'_>) -> Option<()> {
    let n = s.f.len() - 1;
    let mut eval = |s: &mut Simplex, x: &[f64]| {
        let v = f(x);
        s.calls += usize::from(v.is_some());
        v
    };
    let xr = s.along(REFLECTION);
    let fr = eval(s, &xr)?;
    if fr < s.f[0] {
        let xe = s.along(REFLECTION * EXPANSION);
        let fe = eval(s, &xe)?;
        if fe < fr {
            s.replace_worst(xe, fe);
        } else {
            s.replace_worst(xr, fr);
        }
        return Some(());
    }
    if fr < s.f[n - 1] {
        s.replace_worst(xr, fr);
        return Some(());
    }
    let (xc, limit) = if fr < s.f[n] {
        (s.along(REFLECTION * CONTRACTION), fr)
    } else {
        (s.along(-CONTRACTION), s.f[n])
    };
    let fc = eval(s, &xc)?;
    let accept = if fr < s.f[n] { fc <= limit } else { fc < limit };
    if accept {
        s.replace_worst(xc, fc);
        return Some(());
    }
    let best = s.x[0].clone();
    for i in 1..=n {
        let v: Vec<f64> = best
            .iter()
            .zip(&s.x[i])
            .map(|(b, x)| b + SHRINK * (x - b))
            .collect();
        let fv = eval(s, &v)?;
        s.x[i] = v;
        s.f[i] = fv;
    }
    s.sort();
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIGHT: Tolerances = Tolerances {
        x_tolerance: 1e-10,
        f_tolerance: 1e-14,
    };

    #[test]
    fn the_rosenbrock_valley_is_followed_to_its_minimum() {
        // f = 100 (y - x^2)^2 + (1 - x)^2: the minimum 0 at (1, 1), from the classic
        // start (-1.2, 1).
        let mut f = |x: &[f64]| Some(100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2));
        let m = minimize(&mut f, &[-1.2, 1.0], &[0.1, 0.1], &TIGHT)
            .unwrap_or_else(|| panic!("stopped"));
        assert!(m.converged);
        assert!(
            (m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] - 1.0).abs() < 1e-6,
            "{m:?}"
        );
        assert!(m.f < 1e-12, "{m:?}");
    }

    #[test]
    fn a_quadratic_in_five_dimensions_converges_to_its_centre() {
        let centre = [0.3, -0.7, 1.1, 0.05, -0.2];
        let mut f = |x: &[f64]| {
            Some(
                x.iter()
                    .zip(&centre)
                    .enumerate()
                    .map(|(i, (a, c))| (i + 1) as f64 * (a - c).powi(2))
                    .sum(),
            )
        };
        let m = minimize(&mut f, &[0.0; 5], &[0.5; 5], &TIGHT).unwrap_or_else(|| panic!("stopped"));
        assert!(m.converged);
        for (a, c) in m.x.iter().zip(&centre) {
            assert!((a - c).abs() < 1e-6, "{m:?}");
        }
    }

    #[test]
    fn a_stopping_objective_ends_the_run_with_the_best_vertex_so_far() {
        let mut calls = 0;
        let mut f = |x: &[f64]| {
            calls += 1;
            (calls <= 20).then(|| (x[0] - 2.0).powi(2) + (x[1] + 1.0).powi(2))
        };
        let m = minimize(&mut f, &[0.0, 0.0], &[0.5, 0.5], &TIGHT)
            .unwrap_or_else(|| panic!("stopped at once"));
        assert!(!m.converged);
        assert_eq!(m.calls, 20);
        // The best of the 20 values is below the start's value (5).
        assert!(m.f < 5.0, "{m:?}");
        let mut never = |_: &[f64]| None;
        assert!(minimize(&mut never, &[0.0], &[1.0], &TIGHT).is_none());
    }
}
