//! The solution family of the parallel form's equations by Gaussian elimination with full
//! pivoting, written for the small systems of one path sample (such as `n = 9`,
//! `m = 10`): one pass over the augmented matrix `[Abar | e c d]`, in buffers reused per thread
//! (no allocation). At `9 x 10` it built the whole [`crate::Elimination`] in about 1.3 us
//! against 2.0 us
//! with `faer`'s `FullPivLu` and triangular solves (criterion, `region/parallel_factor`);
//! the subset construction keeps `faer`, so the two constructions share no linear-algebra
//! code and check each other.

use faer::MatRef;

use crate::error::PolygonError;
use crate::parallel::RANK_PIVOT_RATIO;

/// The buffers of [`solution_family`]; `family` holds its result.
#[derive(Debug, Default)]
pub(crate) struct EchelonBuffers {
    /// Row-major augmented matrix `[Abar | e c d]`.
    aug: Vec<f64>,
    /// `cols[k]`: the original column stored at position `k`.
    cols: Vec<usize>,
    /// The solution in pivot order.
    y: Vec<[f64; 4]>,
    /// The result: one `[Lambda_0j, Lambda_aj, Lambda_bj, n_j]` per column `j`.
    pub(crate) family: Vec<[f64; 4]>,
}

/// For every column `j`, `[Lambda_0j, Lambda_aj, Lambda_bj, n_j]` (into `buffers.family`)
/// such that every solution of `Abar Lambda = c a + d b + e` is
/// `Lambda_0 + a Lambda_a + b Lambda_b + t n` (`n = 0` when `m = n`; otherwise unscaled). The
/// particular solution sets the `Lambda` of the last pivot column to zero. Requires `m` in
/// `{n, n + 1}` and finite entries (checked by the caller). Fails with
/// [`PolygonError::RankDeficient`] when the pivot ratio `min |pivot| / max |pivot|` is below
/// [`RANK_PIVOT_RATIO`].
pub(crate) fn solution_family(
    abar: MatRef<'_, f64>,
    e: &[f64],
    c: &[f64],
    d: &[f64],
    buffers: &mut EchelonBuffers,
) -> Result<(), PolygonError> {
    let (n, m) = (abar.nrows(), abar.ncols());
    let w = m + 3;
    let EchelonBuffers {
        aug,
        cols,
        y,
        family,
    } = buffers;
    // Row-major augmented matrix [Abar | e c d].
    aug.clear();
    aug.resize(n * w, 0.0);
    for i in 0..n {
        let row = &mut aug[i * w..(i + 1) * w];
        for (j, x) in row.iter_mut().take(m).enumerate() {
            *x = abar[(i, j)];
        }
        row[m] = e[i];
        row[m + 1] = c[i];
        row[m + 2] = d[i];
    }
    // cols[k]: the original column now stored at position k (columns are swapped in place,
    // so the updates run over contiguous memory).
    cols.clear();
    cols.extend(0..m);
    let (mut p_min, mut p_max) = (f64::INFINITY, 0.0_f64);
    for k in 0..n {
        let (mut best, mut bi, mut bj) = (-1.0, k, k);
        for i in k..n {
            for (j, v) in aug[i * w + k..i * w + m].iter().enumerate() {
                if v.abs() > best {
                    (best, bi, bj) = (v.abs(), i, k + j);
                }
            }
        }
        if bi != k {
            for l in 0..w {
                aug.swap(k * w + l, bi * w + l);
            }
        }
        if bj != k {
            for i in 0..n {
                aug.swap(i * w + k, i * w + bj);
            }
            cols.swap(k, bj);
        }
        let pivot = aug[k * w + k];
        p_min = p_min.min(pivot.abs());
        p_max = p_max.max(pivot.abs());
        if pivot == 0.0 {
            break;
        }
        let (top, below) = aug.split_at_mut((k + 1) * w);
        let prow = &top[k * w + k..];
        for row in below.chunks_exact_mut(w) {
            let row = &mut row[k..];
            let f = row[0] / pivot;
            if f == 0.0 {
                continue;
            }
            for (x, p) in row.iter_mut().zip(prow) {
                *x -= f * p;
            }
        }
    }
    if n > 0 && !(p_max > 0.0 && p_min >= RANK_PIVOT_RATIO * p_max) {
        return Err(PolygonError::RankDeficient {
            pivot_ratio: if p_max > 0.0 { p_min / p_max } else { 0.0 },
        });
    }
    // Back substitution on U y = rhs for the right-hand sides e, c, d (free y = 0) and
    // -u_free (free y = 1), in pivot order.
    y.clear();
    y.resize(m, [0.0; 4]);
    if m > n {
        y[n][3] = 1.0;
    }
    for k in (0..n).rev() {
        let row = &aug[k * w..(k + 1) * w];
        let mut acc = [row[m], row[m + 1], row[m + 2], 0.0];
        for l in k + 1..m {
            let u = row[l];
            for (r, a) in acc.iter_mut().enumerate() {
                *a -= u * y[l][r];
            }
        }
        y[k] = acc.map(|a| a / row[k]);
    }
    family.clear();
    family.resize(m, [0.0; 4]);
    for (l, &col) in cols.iter().enumerate() {
        family[col] = y[l];
    }
    Ok(())
}
