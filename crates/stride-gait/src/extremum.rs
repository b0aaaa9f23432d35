//! The smallest values of several functions of `s` on an interval: a uniform grid, then a
//! golden-section refinement of every grid minimum that could hold the smallest value or a
//! value below the tolerance.

/// Sampling and refinement of [`smallest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// Intervals of the uniform grid on the interval.
    pub intervals: usize,
    /// Width in `s` of the bracket at which the golden-section search stops.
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

/// The golden ratio's conjugate `(sqrt 5 - 1) / 2`.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// The smallest value of each of the `M` functions `f(s)[m]` on `[a, b]`, within
/// `tolerance[m]` of where it matters.
///
/// `f` is sampled on `refinement.intervals` equal intervals (the ends exactly). A grid point
/// `i` is a candidate of function `m` when its value `v_i` is no larger than its neighbours'
/// (an end needs only its one neighbour). Its lower bound is `v_i - r_i`, `r_i` the larger
/// rise to a neighbour: for a function that is quadratic over the two intervals around `i`,
/// the minimum there is at least `v_i - r_i / 4`. The candidates whose lower bound is at most
/// `max(grid minimum, -tolerance[m])` (those that may hold the smallest value, or a value
/// below `-tolerance[m]` that the grid missed) are refined, lowest lower bound first and at
/// most `refinement.max_candidates` of them, by golden-section search on their two
/// intervals down to `refinement.width`.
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
                (minimum && v(i) - rise <= threshold).then_some((v(i) - rise, i))
            })
            .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(_, i) in candidates.iter().take(refinement.max_candidates) {
            let bracket = (at(i.saturating_sub(1)), at((i + 1).min(n)));
            let refined = golden(|s| f(s).map(|values| values[m]), bracket, refinement.width)?;
            if refined.value < extreme.value {
                *extreme = refined;
            }
        }
    }
    Ok(result)
}

/// Golden-section search for the smallest value of `g` on `[lo, hi]`, stopping when the
/// bracket is narrower than `width`; the smallest value evaluated.
fn golden<E>(
    g: impl Fn(f64) -> Result<f64, E>,
    (mut lo, mut hi): (f64, f64),
    width: f64,
) -> Result<Extreme, E> {
    let mut x1 = hi - GOLDEN * (hi - lo);
    let mut x2 = lo + GOLDEN * (hi - lo);
    let (mut g1, mut g2) = (g(x1)?, g(x2)?);
    let mut best = if g1 <= g2 {
        Extreme { s: x1, value: g1 }
    } else {
        Extreme { s: x2, value: g2 }
    };
    while hi - lo > width {
        if g1 <= g2 {
            hi = x2;
            (x2, g2) = (x1, g1);
            x1 = hi - GOLDEN * (hi - lo);
            g1 = g(x1)?;
        } else {
            lo = x1;
            (x1, g1) = (x2, g2);
            x2 = lo + GOLDEN * (hi - lo);
            g2 = g(x2)?;
        }
        for (s, value) in [(x1, g1), (x2, g2)] {
            if value < best.value {
                best = Extreme { s, value };
            }
        }
    }
    Ok(best)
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
