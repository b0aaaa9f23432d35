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
    let EchelonBuffers {
        aug,
        cols,
        y,
        family,
    } = buffers;
    fill_augmented(aug, abar, [e, c, d]);
    let mut matrix = Augmented { aug, n, m };
    let (p_min, p_max) = matrix.eliminate(cols);
    if n > 0 && !(p_max > 0.0 && p_min >= RANK_PIVOT_RATIO * p_max) {
        return Err(PolygonError::RankDeficient {
            pivot_ratio: if p_max > 0.0 { p_min / p_max } else { 0.0 },
        });
    }
    matrix.back_substitute(y);
    family.clear();
    family.resize(m, [0.0; 4]);
    for (l, &col) in cols.iter().enumerate() {
        family[col] = y[l];
    }
    Ok(())
}

/// Fills `aug` with the row-major augmented matrix `[Abar | e c d]` (`rhs = [e, c, d]`).
fn fill_augmented(aug: &mut Vec<f64>, abar: MatRef<'_, f64>, rhs: [&[f64]; 3]) {
    let (n, m) = (abar.nrows(), abar.ncols());
    let w = m + 3;
    aug.clear();
    aug.resize(n * w, 0.0);
    for i in 0..n {
        let row = &mut aug[i * w..(i + 1) * w];
        for (j, x) in row.iter_mut().take(m).enumerate() {
            *x = abar[(i, j)];
        }
        for (x, r) in row[m..].iter_mut().zip(rhs) {
            *x = r[i];
        }
    }
}

/// The row-major augmented matrix `[A | e c d]` of `n` equations in `m` unknowns.
struct Augmented<'b> {
    aug: &'b mut [f64],
    n: usize,
    m: usize,
}

impl Augmented<'_> {
    /// The row length `m + 3`.
    fn width(&self) -> usize {
        self.m + 3
    }

    /// Gaussian elimination with full pivoting to upper-triangular form; `cols[k]` is then
    /// the original column stored at position `k` (columns are swapped in place, so the
    /// updates run over contiguous memory). Returns the smallest and largest `|pivot|`
    /// (stopping at a zero pivot).
    fn eliminate(&mut self, cols: &mut Vec<usize>) -> (f64, f64) {
        let (n, w) = (self.n, self.width());
        cols.clear();
        cols.extend(0..self.m);
        let (mut p_min, mut p_max) = (f64::INFINITY, 0.0_f64);
        for k in 0..n {
            self.move_pivot(k, cols);
            let pivot = self.aug[k * w + k];
            p_min = p_min.min(pivot.abs());
            p_max = p_max.max(pivot.abs());
            if pivot == 0.0 {
                break;
            }
            let (top, below) = self.aug.split_at_mut((k + 1) * w);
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
        (p_min, p_max)
    }

    /// Moves the entry of largest magnitude of the remaining block (rows and columns from
    /// `k`, the first one on ties) to position `(k, k)` by swapping rows and columns.
    fn move_pivot(&mut self, k: usize, cols: &mut [usize]) {
        let (n, m, w) = (self.n, self.m, self.width());
        let aug = &mut *self.aug;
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
    }

    /// Back substitution on `U y = rhs` for the right-hand sides `e`, `c`, `d` (free
    /// `y = 0`) and `-u_free` (free `y = 1`), in pivot order, into `y`.
    fn back_substitute(&self, y: &mut Vec<[f64; 4]>) {
        let (n, m, w) = (self.n, self.m, self.width());
        y.clear();
        y.resize(m, [0.0; 4]);
        if m > n {
            y[n][3] = 1.0;
        }
        for k in (0..n).rev() {
            let row = &self.aug[k * w..(k + 1) * w];
            let mut acc = [row[m], row[m + 1], row[m + 2], 0.0];
            for l in k + 1..m {
                let u = row[l];
                for (r, a) in acc.iter_mut().enumerate() {
                    *a -= u * y[l][r];
                }
            }
            y[k] = acc.map(|a| a / row[k]);
        }
    }
}
