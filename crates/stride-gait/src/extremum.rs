//! The smallest values of several functions of `s` on an interval: a uniform grid, then
//! Brent's minimisation on every grid minimum that could hold the smallest value or a value
//! below the tolerance.

/// Sampling and refinement of [`smallest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// Intervals of the uniform grid on the interval.
    pub intervals: usize,
    /// Absolute accuracy in `s` to which a minimum is located (plus `sqrt(eps) |s|`).
    pub width: f64,
    /// Most grid minima refined per function, those with the lowest lower bounds first.
    pub max_candidates: usize,
}

/// The smallest value of one function on the interval and where it is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// Where the smallest value is taken.
    pub s: f64,
    /// The smallest value.
    pub value: f64,
}

/// The smallest value of each of the `M` functions `f(s)[m]` on `[a, b]`, within
/// `tolerance[m]` of where it matters.
///
/// `f` is sampled on `refinement.intervals` equal intervals (the ends exactly). A grid point
/// `i` is a candidate of function `m` when its value `v_i` is no larger than its neighbours'
/// (an end needs only its one neighbour). Its lower bound is `v_i - r_i`, `r_i` the larger
/// rise to a neighbour: for a function that is quadratic over the two intervals around `i`,
/// the minimum there is at least `v_i - r_i / 4`. A candidate is refined when its lower
/// bound is at most `max(grid minimum, -tolerance[m])` (it may hold the smallest value, or a
/// value below `-tolerance[m]` that the grid missed) and `r_i > tolerance[m]` (otherwise the
/// function is flat there to within its tolerance and refining would lower the value by less
/// than a quarter of it): lowest lower bound first, at most `refinement.max_candidates` of
/// them, by Brent's minimisation on their two intervals.
pub fn smallest<const M: usize, E>(
    f: impl Fn(f64) -> Result<[f64; M], E>,
    (a, b): (f64, f64),
    tolerance: [f64; M],
    refinement: &Refinement,
) -> Result<[Extreme; M], E> {
    let n = refinement.intervals.max(1);
    let at = |i: usize| {
        if i == n {
            b
        } else {
            a + (b - a) * i as f64 / n as f64
        }
    };
    let values = (0..=n)
        .map(|i| f(at(i)))
        .collect::<Result<Vec<[f64; M]>, E>>()?;
    let mut result = [Extreme {
        s: a,
        value: f64::INFINITY,
    }; M];
    for (m, extreme) in result.iter_mut().enumerate() {
        let v = |i: usize| values[i][m];
        for i in 0..=n {
            if v(i) < extreme.value {
                *extreme = Extreme {
                    s: at(i),
                    value: v(i),
                };
            }
        }
        let threshold = extreme.value.max(-tolerance[m]);
        let mut candidates: Vec<(f64, usize)> = (0..=n)
            .filter_map(|i| {
                let left = (i > 0).then(|| v(i - 1) - v(i));
                let right = (i < n).then(|| v(i + 1) - v(i));
                let rises = [left, right].into_iter().flatten();
                let rise = rises.clone().fold(0.0_f64, f64::max);
                let minimum = rises.clone().all(|r| r >= 0.0);
                let refine = minimum && rise > tolerance[m] && v(i) - rise <= threshold;
                refine.then_some((v(i) - rise, i))
            })
            .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(_, i) in candidates.iter().take(refinement.max_candidates) {
            let bracket = (at(i.saturating_sub(1)), at((i + 1).min(n)));
            let refined = brent(|s| f(s).map(|values| values[m]), bracket, refinement.width)?;
            if refined.value < extreme.value {
                *extreme = refined;
            }
        }
    }
    Ok(result)
}

/// The step towards the bracket's larger part, `(3 - sqrt 5) / 2` of it (golden section).
const GOLDEN_STEP: f64 = 0.381_966_011_250_105_1;

/// Brent's minimisation (Brent 1973, *Algorithms for Minimization without Derivatives*,
/// ch. 5, `localmin`): golden-section search on `[lo, hi]` accelerated by parabolic
/// interpolation through the three best points, stopping when the smallest value is located
/// to `sqrt(eps) |s| + width / 3` on either side; the smallest value evaluated.
fn brent<E>(
    g: impl Fn(f64) -> Result<f64, E>,
    (mut a, mut b): (f64, f64),
    width: f64,
) -> Result<Extreme, E> {
    let mut x = a + GOLDEN_STEP * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = g(x)?;
    let (mut fw, mut fv) = (fx, fx);
    // `d` the last step, `e` the one before.
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    loop {
        let m = 0.5 * (a + b);
        let tol = f64::EPSILON.sqrt() * x.abs() + width / 3.0;
        if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) {
            return Ok(Extreme { s: x, value: fx });
        }
        let mut parabolic = None;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let (p, q) = ((x - v) * q - (x - w) * r, 2.0 * (q - r));
            let (p, q) = if q > 0.0 { (-p, q) } else { (p, -q) };
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                parabolic = Some(p / q);
            }
        }
        match parabolic {
            Some(step) => {
                e = d;
                d = step;
                if x + d - a < 2.0 * tol || b - (x + d) < 2.0 * tol {
                    d = if x < m { tol } else { -tol };
                }
            }
            None => {
                e = if x < m { b - x } else { a - x };
                d = GOLDEN_STEP * e;
            }
        }
        let u = x + if d.abs() >= tol { d } else { tol.copysign(d) };
        let fu = g(u)?;
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REFINEMENT: Refinement = Refinement {
        intervals: 20,
        width: 1e-12,
        max_candidates: 8,
    };

    /// A minimum between grid points is found to the refinement width; the grid alone
    /// misses it by the square of the distance to the nearest sample.
    #[test]
    fn a_minimum_between_samples_is_refined() {
        let f = |s: f64| Ok::<_, ()>([(s - 0.3333).powi(2) - 1e-4]);
        let [e] = smallest(f, (0.0, 1.0), [0.0], &REFINEMENT).unwrap();
        assert!((e.s - 0.3333).abs() < 1e-6, "{e:?}");
        assert!((e.value + 1e-4).abs() < 1e-15, "{e:?}");
    }

    /// Of two local minima the deeper is returned, even when the grid ranks them the other
    /// way round.
    #[test]
    fn the_deeper_of_two_minima_wins() {
        // Minima at 0.21 (depth -1, sampled at 0.2 and 0.25) and 0.5 (depth -0.99, sampled
        // exactly); the grid sees -0.99 at 0.5 and about -0.9 near 0.21.
        let f = |s: f64| {
            let a = -1.0 + 1000.0 * (s - 0.21).powi(2);
            let b = -0.99 + 1000.0 * (s - 0.5).powi(2);
            Ok::<_, ()>([a.min(b)])
        };
        let [e] = smallest(f, (0.0, 1.0), [0.0], &REFINEMENT).unwrap();
        assert!(
            (e.s - 0.21).abs() < 1e-6 && (e.value + 1.0).abs() < 1e-9,
            "{e:?}"
        );
    }

    /// A minimum at an end of the interval is its end value.
    #[test]
    fn a_minimum_at_an_end_is_exact() {
        let f = |s: f64| Ok::<_, ()>([s * s * s, 1.0 - s]);
        let [cube, line] = smallest(f, (0.0, 1.0), [0.0, 0.0], &REFINEMENT).unwrap();
        assert_eq!((cube.s, cube.value), (0.0, 0.0));
        assert_eq!((line.s, line.value), (1.0, 0.0));
    }
}
