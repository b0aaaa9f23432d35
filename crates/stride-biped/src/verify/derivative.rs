//! Numerical first and second time derivatives of the exported postures `q(t)` on their
//! non-uniform time grid: local interpolating polynomials (Fornberg's weights) on the
//! smoothest window of samples around each row (essentially non-oscillatory selection), one
//! smooth piece of the time series at a time; and the choice, at each row, of the rows'
//! stride of the stencil that balances its round-off against its truncation error
//! ([`balanced_levels`]).

use nalgebra::DVector;
use rayon::prelude::*;
use stride_dynamics::Coords;

use super::ProfileRow;

/// A posture vector of a time series: what the stencils combine.
pub trait Posture:
    Clone
    + std::ops::Sub<Output = Self>
    + std::ops::Div<f64, Output = Self>
    + std::ops::Mul<f64, Output = Self>
    + std::ops::AddAssign
{
    /// The zero vector of the same length.
    fn zeros_like(&self) -> Self;
    /// The Euclidean norm.
    fn magnitude(&self) -> f64;
}

impl Posture for Coords {
    fn zeros_like(&self) -> Coords {
        Coords::zeros()
    }
    fn magnitude(&self) -> f64 {
        self.norm()
    }
}

impl Posture for DVector<f64> {
    fn zeros_like(&self) -> DVector<f64> {
        DVector::zeros(self.len())
    }
    fn magnitude(&self) -> f64 {
        self.norm()
    }
}

/// One row of a time series of postures: its time, the contact phase it belongs to (a
/// smooth piece never spans two), and its posture.
pub trait Sampled: Clone + Sync {
    /// The posture vector.
    type Q: Posture + Send;
    /// Time, s.
    fn time(&self) -> f64;
    /// The contact phase, as a number.
    fn phase_key(&self) -> usize;
    /// The posture `q`.
    fn posture(&self) -> &Self::Q;
}

impl Sampled for ProfileRow {
    type Q = Coords;
    fn time(&self) -> f64 {
        self.t
    }
    fn phase_key(&self) -> usize {
        usize::from(self.phase == stride_gait::Phase::Dsp)
    }
    fn posture(&self) -> &Coords {
        &self.q
    }
}

/// `qd`, `qdd` of a row.
pub type Rates<Q> = Option<(Q, Q)>;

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
fn roughness<R: Sampled>(window: &[R]) -> f64 {
    let mut table: Vec<R::Q> = window.iter().map(|r| r.posture().clone()).collect();
    for order in 1..window.len() {
        for i in 0..window.len() - order {
            table[i] = (table[i + 1].clone() - table[i].clone())
                / (window[i + order].time() - window[i].time());
        }
    }
    table[0].magnitude()
}

/// The first row of the stencil for row `k` of the smooth piece `start..end`: among the
/// windows of `width` consecutive rows of the piece that contain `k`, the one over which
/// `q(t)` is smoothest ([`roughness`], essentially non-oscillatory selection), so that a
/// stencil does not straddle a kink of the acceleration (a change of the saturated
/// constraint) when a window on one side of it exists; the centred window when it is within
/// a factor [`ENO_PREFERENCE`] of the smoothest. `scores[f - start]` is the roughness of the
/// window from row `f` ([`window_roughness`]), computed once for every row of the piece.
fn stencil_start(scores: &[f64], start: usize, end: usize, k: usize, width: usize) -> usize {
    let lo = k.saturating_sub(width - 1).max(start);
    let hi = k.min(end - width);
    let centred = k.saturating_sub(width / 2).clamp(lo, hi);
    let score = |first: usize| scores[first - start];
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

/// The [`roughness`] of every window of `width` consecutive rows of the piece `start..end`,
/// by its first row (`start ..= end - width`).
fn window_roughness<R: Sampled>(rows: &[R], start: usize, end: usize, width: usize) -> Vec<f64> {
    (start..=end - width)
        .map(|first| roughness(&rows[first..first + width]))
        .collect()
}

/// A centred stencil is kept unless another window is this many times smoother.
pub const ENO_PREFERENCE: f64 = 4.0;

/// The maximal runs `start..end` of rows with strictly increasing times in one phase: the
/// smooth pieces of the time series.
pub(crate) fn pieces<R: Sampled>(rows: &[R]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < rows.len() {
        let mut end = start + 1;
        while end < rows.len()
            && rows[end].time() > rows[end - 1].time()
            && rows[end].phase_key() == rows[start].phase_key()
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
pub fn derivatives<R: Sampled>(rows: &[R]) -> Vec<Rates<R::Q>> {
    let mut out = vec![None; rows.len()];
    for (start, end) in pieces(rows) {
        let n = end - start;
        if n < 3 {
            continue;
        }
        let scores = window_roughness(rows, start, end, n.min(STENCIL));
        for (k, slot) in out.iter_mut().enumerate().take(end).skip(start) {
            *slot = Some(rates_in_piece(rows, &scores, (start, end), k));
        }
    }
    out
}

/// `qd` and `qdd` at row `k` of the smooth piece `start..end` (at least 3 rows), as
/// [`derivatives`] computes them.
fn rates_in_piece<R: Sampled>(
    rows: &[R],
    scores: &[f64],
    (start, end): (usize, usize),
    k: usize,
) -> (R::Q, R::Q) {
    let width = (end - start).min(STENCIL);
    let first = stencil_start(scores, start, end, k, width);
    let window = &rows[first..first + width];
    let x: Vec<f64> = window.iter().map(|r| r.time()).collect();
    let w = derivative_weights(rows[k].time(), &x);
    let mut qd = rows[k].posture().zeros_like();
    let mut qdd = qd.clone();
    for (j, r) in window.iter().enumerate() {
        qd += r.posture().clone() * w[1][j];
        qdd += r.posture().clone() * w[2][j];
    }
    (qd, qdd)
}

/// The first row's entry of [`derivatives`], computed alone (from the first smooth piece).
pub(crate) fn first_derivatives<R: Sampled>(rows: &[R]) -> Rates<R::Q> {
    let &(start, end) = pieces(rows).first()?;
    (end - start >= 3).then(|| {
        // The first row's window is the piece's first: its score is the one needed.
        let width = (end - start).min(STENCIL);
        let scores = window_roughness(rows, start, start + width, width);
        rates_in_piece(rows, &scores, (start, end), start)
    })
}

/// Numerical `qd` and `qdd` at every row from every `stride`-th row: each smooth piece
/// (`pieces`) is split into `stride` interleaved sub-series (rows `start + o`,
/// `start + o + stride`, ... for `o = 0 .. stride`), each differentiated on its own by
/// [`derivatives`], so that every row gets derivatives from the `stride` times coarser
/// sampling. `None` at rows whose sub-series has fewer than 3 samples.
pub fn derivatives_at_stride<R: Sampled>(rows: &[R], stride: usize) -> Vec<Rates<R::Q>> {
    let series: Vec<Vec<usize>> = pieces(rows)
        .into_iter()
        .flat_map(|(start, end)| {
            (0..stride.min(end - start))
                .map(move |offset| (start + offset..end).step_by(stride).collect())
        })
        .collect();
    // Each sub-series is differentiated on its own, so they are in parallel.
    let derived: Vec<Vec<Rates<R::Q>>> = series
        .par_iter()
        .map(|picked| {
            let sub: Vec<R> = picked.iter().map(|&k| rows[k].clone()).collect();
            derivatives(&sub)
        })
        .collect();
    let mut out = vec![None; rows.len()];
    for (picked, rates) in series.iter().zip(derived) {
        for (&k, d) in picked.iter().zip(rates) {
            out[k] = d;
        }
    }
    out
}

/// The largest level [`balanced_levels`] chooses: strides `1, 2, 4, ..., 2^MAX_LEVEL` rows.
pub const MAX_LEVEL: usize = 6;

/// A row's stride is doubled only while the change under doubling shrinks at least by this
/// factor ([`balanced_levels`]): round-off shrinks it by 4 per doubling, truncation grows it
/// by `2^p`, and near a kink of the acceleration it grows or stays.
pub const ROUND_OFF_SHRINK: f64 = 0.5;

/// The derivatives at the strides `2^j` (level `j`) and the level chosen at every row.
#[derive(Debug, Clone, PartialEq)]
pub struct Levels<Q = Coords> {
    /// `derivatives[j][k]`: `qd`, `qdd` at row `k` from every `2^j`-th row
    /// ([`derivatives_at_stride`]); levels up to two above the highest chosen one, so that
    /// every chosen level has its doubled and quadrupled stride.
    pub derivatives: Vec<Vec<Rates<Q>>>,
    /// The level chosen at every row.
    pub chosen: Vec<usize>,
}

impl<Q: Clone> Levels<Q> {
    /// `qd`, `qdd` at row `k` from the stride `2^(chosen + up)`, if there are as many levels
    /// and the sub-series has enough rows.
    pub fn at(&self, k: usize, up: usize) -> Rates<Q> {
        self.derivatives
            .get(self.chosen[k] + up)
            .and_then(|level| level[k].clone())
    }
}

/// `|qdd_(j+1) - qdd_j|` at every row: the change of the second derivative when the stride
/// is doubled (`None` where either level has no derivative).
fn doubling_change<Q: Posture>(fine: &[Rates<Q>], coarse: &[Rates<Q>]) -> Vec<Option<f64>> {
    fine.iter()
        .zip(coarse)
        .map(|(f, c)| Some((c.as_ref()?.1.clone() - f.as_ref()?.1.clone()).magnitude()))
        .collect()
}

/// The largest `change` over the rows within `reach` of each row of the same smooth piece
/// (`None` where the row's own change is `None`): a sliding maximum, one pass per piece.
fn neighbourhood_max<R: Sampled>(
    rows: &[R],
    change: &[Option<f64>],
    reach: usize,
) -> Vec<Option<f64>> {
    let mut out = vec![None; rows.len()];
    for (start, end) in pieces(rows) {
        // Indices of the window's candidates, their changes decreasing.
        let mut window = std::collections::VecDeque::new();
        let mut next = start;
        for k in start..end {
            while next < end && next <= k + reach {
                if let Some(c) = change[next] {
                    while window.back().is_some_and(|&i: &usize| change[i] <= Some(c)) {
                        window.pop_back();
                    }
                    window.push_back(next);
                }
                next += 1;
            }
            while window.front().is_some_and(|&i| i + reach < k) {
                window.pop_front();
            }
            if change[k].is_some() {
                out[k] = window.front().and_then(|&i| change[i]);
            }
        }
    }
    out
}

/// The stride of the stencil at every row that balances its two errors, and the
/// derivatives at that stride and the next two.
///
/// On rows `h` apart, the second derivative of the `STENCIL`-point polynomial errs by
/// truncation, `C_t h^p |q^(p+2)|` (`p = 3` one-sided, `4` centred on an even grid), and by
/// the round-off `delta` of the exported `q`, amplified by the weights (their sum is
/// `C_r / h^2`): `e(h) = C_t |q^(p+2)| h^p + C_r delta / h^2`, smallest at
/// `h* = (2 C_r delta / (p C_t |q^(p+2)|))^(1 / (p + 2))`. Neither `delta` nor `q^(p+2)` is
/// known, but both parts show in the change under a doubled stride, `|qdd_2h - qdd_h|`:
/// where round-off dominates it shrinks by 4 per doubling (the doubled stride has a quarter
/// of it), where truncation dominates it grows by `2^p`. So every row starts at stride 1 and
/// its stride is doubled, up to `2^MAX_LEVEL`, while the change under the next doubling is
/// at most [`ROUND_OFF_SHRINK`] times the change under this one, both taken at their
/// largest over the rows the coarser stencil spans (so a kink or a short stretch of fast
/// change anywhere under the wider stencil stops the row at the finer stride). The stride
/// kept is at or below the change's minimum, below `h*` by less than a factor 2 or so; where
/// no coarser sub-series has enough rows it is the finest. Levels are added while some row
/// still climbs. The choice reads `q(t)` only, never the model, the torques or the forces,
/// so an error in them is not chosen away: it is the same at every stride.
pub fn balanced_levels<R: Sampled>(rows: &[R]) -> Levels<R::Q> {
    let mut derivatives = vec![
        derivatives_at_stride(rows, 1),
        derivatives_at_stride(rows, 2),
    ];
    let mut changes = vec![doubling_change(&derivatives[0], &derivatives[1])];
    let mut chosen = vec![0; rows.len()];
    for j in 1..=MAX_LEVEL {
        let next = derivatives_at_stride(rows, 2 << j);
        changes.push(doubling_change(&derivatives[j], &next));
        derivatives.push(next);
        // Both changes at their largest over the rows the coarser stencil spans.
        let reach = (STENCIL / 2) << (j + 1);
        let finer = neighbourhood_max(rows, &changes[j - 1], reach);
        let coarser = neighbourhood_max(rows, &changes[j], reach);
        let mut climbed = false;
        for (k, level) in chosen.iter_mut().enumerate() {
            if let (true, Some(f), Some(c)) = (*level + 1 == j, finer[k], coarser[k]) {
                if c <= ROUND_OFF_SHRINK * f {
                    *level = j;
                    climbed = true;
                }
            }
        }
        if !climbed {
            break;
        }
    }
    let top = chosen.iter().copied().max().unwrap_or(0);
    while derivatives.len() < top + 3 {
        derivatives.push(derivatives_at_stride(rows, 1 << derivatives.len()));
    }
    Levels {
        derivatives,
        chosen,
    }
}

/// Numerical `qd` and `qdd` at every row at the stride [`balanced_levels`] chooses there:
/// [`derivatives`] where the rows are far enough apart for round-off not to matter, a
/// coarser sub-series where they are so close that it would.
pub fn balanced_derivatives<R: Sampled>(rows: &[R]) -> Vec<Rates<R::Q>> {
    let levels = balanced_levels(rows);
    (0..rows.len()).map(|k| levels.at(k, 0)).collect()
}
