//! Numerical first and second time derivatives of the exported postures `q(t)` on their
//! non-uniform time grid: local interpolating polynomials (Fornberg's weights) on the
//! smoothest window of samples around each row (essentially non-oscillatory selection), one
//! smooth piece of the time series at a time.

use stride_dynamics::Coords;

use super::ProfileRow;

/// Number of samples of the numerical-derivative stencil (a local polynomial of degree 4:
/// fourth-order first and second derivatives on a smooth, uniformly refined grid; third
/// order at the ends of a smooth piece, where the stencil is one-sided).
pub const STENCIL: usize = 5;

/// Weights of the first and second derivative at `z` of the interpolating polynomial
/// through the abscissae `x` (Fornberg's recursion, any spacing), for `x.len() <= STENCIL`.
fn derivative_weights(z: f64, x: &[f64]) -> [[f64; STENCIL]; 3] {
    let mut c = [[0.0; STENCIL]; 3];
    let n = x.len();
    let mut c1 = 1.0;
    let mut c4 = x[0] - z;
    c[0][0] = 1.0;
    for i in 1..n {
        let mn = i.min(2);
        let mut c2 = 1.0;
        let c5 = c4;
        c4 = x[i] - z;
        for j in 0..i {
            let c3 = x[i] - x[j];
            c2 *= c3;
            if j == i - 1 {
                for k in (1..=mn).rev() {
                    c[k][i] = c1 * (k as f64 * c[k - 1][i - 1] - c5 * c[k][i - 1]) / c2;
                }
                c[0][i] = -c1 * c5 * c[0][i - 1] / c2;
            }
            for k in (1..=mn).rev() {
                c[k][j] = (c4 * c[k][j] - k as f64 * c[k - 1][j]) / c3;
            }
            c[0][j] *= c4 / c3;
        }
        c1 = c2;
    }
    c
}

/// The highest divided difference of `q` over the rows `window` (order `window.len() - 1`),
/// by its norm: small where `q(t)` is smooth over the window, large where the window
/// straddles a kink or a jump of the acceleration.
fn roughness(window: &[ProfileRow]) -> f64 {
    let mut table: Vec<Coords> = window.iter().map(|r| r.q).collect();
    for order in 1..window.len() {
        for i in 0..window.len() - order {
            table[i] = (table[i + 1] - table[i]) / (window[i + order].t - window[i].t);
        }
    }
    table[0].norm()
}

/// The first row of the stencil for row `k` of the smooth piece `start..end`: among the
/// windows of `width` consecutive rows of the piece that contain `k`, the one over which
/// `q(t)` is smoothest ([`roughness`], essentially non-oscillatory selection), so that a
/// stencil does not straddle a kink of the acceleration (a change of the saturated
/// constraint) when a window on one side of it exists; the centred window when it is within
/// a factor [`ENO_PREFERENCE`] of the smoothest.
fn stencil_start(rows: &[ProfileRow], start: usize, end: usize, k: usize, width: usize) -> usize {
    let lo = k.saturating_sub(width - 1).max(start);
    let hi = k.min(end - width);
    let centred = k.saturating_sub(width / 2).clamp(lo, hi);
    let score = |first: usize| roughness(&rows[first..first + width]);
    let (best, best_score) =
        (lo..=hi)
            .map(|f| (f, score(f)))
            .fold((centred, f64::INFINITY), |acc, (f, sc)| {
                if sc < acc.1 {
                    (f, sc)
                } else {
                    acc
                }
            });
    if score(centred) <= ENO_PREFERENCE * best_score {
        centred
    } else {
        best
    }
}

/// A centred stencil is kept unless another window is this many times smoother.
pub const ENO_PREFERENCE: f64 = 4.0;

/// The maximal runs `start..end` of rows with strictly increasing times in one phase: the
/// smooth pieces of the time series.
pub(crate) fn pieces(rows: &[ProfileRow]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < rows.len() {
        let mut end = start + 1;
        while end < rows.len()
            && rows[end].t > rows[end - 1].t
            && rows[end].phase == rows[start].phase
        {
            end += 1;
        }
        out.push((start, end));
        start = end;
    }
    out
}

/// Numerical `qd` and `qdd` at every row of `rows`, from the rows themselves: each smooth
/// piece (a maximal run of strictly increasing times in one phase) is differentiated on its
/// own with the [`STENCIL`]-point local polynomial, on the smoothest window containing the
/// row (the essentially non-oscillatory choice of the window). `None` at the rows of pieces
/// with fewer than 3 samples.
pub fn derivatives(rows: &[ProfileRow]) -> Vec<Option<(Coords, Coords)>> {
    let mut out = vec![None; rows.len()];
    for (start, end) in pieces(rows) {
        let n = end - start;
        if n < 3 {
            continue;
        }
        let width = n.min(STENCIL);
        for (k, slot) in out.iter_mut().enumerate().take(end).skip(start) {
            let first = stencil_start(rows, start, end, k, width);
            let window = &rows[first..first + width];
            let x: Vec<f64> = window.iter().map(|r| r.t).collect();
            let w = derivative_weights(rows[k].t, &x);
            let mut qd = Coords::zeros();
            let mut qdd = Coords::zeros();
            for (j, r) in window.iter().enumerate() {
                qd += r.q * w[1][j];
                qdd += r.q * w[2][j];
            }
            *slot = Some((qd, qdd));
        }
    }
    out
}
