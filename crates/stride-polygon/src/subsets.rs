//! The paper's subset construction of the parallel-form region (Eqs 41-42, docs/algorithm.md).
//!
//! Fix `Lambda_j` at one of its finite bounds, solve the remaining `n x n` system for the
//! other `Lambda` as affine functions of `(a, b)` (Eq 42), and get a serial-form polygon
//! `P_j,bound`. Every `P_j,bound` is admissible, and every admissible `(a, b)` lies in one of
//! them (at the end of its interval of null-space coordinates some `Lambda_j` saturates), so
//! the region is the union of the polygons, a convex set: their convex hull. The Appendix's
//! reading, their intersection, is kept for comparison ([`ParallelRows::region_by_intersection`]).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::full_pivoting::{factor, solve};
use faer::{Mat, Par};

use crate::bounds::RegionBounds;
use crate::error::PolygonError;
use crate::hull::convex_hull;
use crate::parallel::{pivot_ratio, ParallelRows};
use crate::region::{Bound, HalfPlane, Limit, Region, Source};
use crate::serial::push_strip;

/// A subset block (the `n x n` part of `Abar` left when column `j` is fixed) is skipped as
/// singular when the pivot ratio `min |u_kk| / max |u_kk|` of its full-pivoting LU is below
/// this (a rank-revealing estimate of its reciprocal condition number). A skipped block loses
/// nothing generically: every boundary point of the region has two saturated limits
/// (McCarthy and Bobrow) and lies in the polygon of the other one too.
pub const SUBSET_PIVOT_RATIO: f64 = 1.0e-10;

/// One serial polygon of the subset construction: `P_j,bound` with `Lambda_j` fixed at
/// `bound`, or (`fixed = None`, when `m = n`) the single serial polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetPolygon {
    /// The fixed limit, `None` when `Abar` is square.
    pub fixed: Option<Limit>,
    /// Its polygon; edges have `Source::Pair(fixed, other)` (or `Source::Row` when square).
    pub region: Region,
}

impl ParallelRows {
    /// Call `visit(fixed, half_planes)` for every subset polygon whose block is regular, with
    /// the half-planes of its serial rows (Eq 42).
    fn for_each_subset(
        &self,
        mut visit: impl FnMut(Option<Limit>, &[HalfPlane]),
    ) -> Result<(), PolygonError> {
        self.validate()?;
        self.check_rank()?;
        let n = self.equations();
        let m = self.unknowns();
        let mut half_planes = Vec::with_capacity(2 * m);
        let mut solver = BlockSolver::new(n);
        let mut rhs = Mat::<f64>::zeros(n, 4);
        // With m = n there is one subset: nothing fixed.
        let columns: Vec<Option<usize>> = if m == n {
            vec![None]
        } else {
            (0..m).map(Some).collect()
        };
        for column in columns {
            if !solver.solve(self, column, &mut rhs) {
                continue;
            }
            let choices: Vec<(Option<Limit>, f64)> = match column {
                None => vec![(None, 0.0)],
                Some(j) => [(Bound::Lower, self.lo[j]), (Bound::Upper, self.hi[j])]
                    .into_iter()
                    .filter(|(_, value)| value.is_finite())
                    .map(|(bound, value)| (Some(Limit { row: j, bound }), value))
                    .collect(),
            };
            for (fixed, value) in choices {
                half_planes.clear();
                for l in 0..n {
                    let i = match column {
                        Some(j) if l >= j => l + 1,
                        _ => l,
                    };
                    // Lambda_i = cbar a + dbar b + ebar - value (A_a^-1 abar_j)_l (Eq 42).
                    let row = [rhs[(l, 1)], rhs[(l, 2)], rhs[(l, 0)] - value * rhs[(l, 3)]];
                    push_strip(&mut half_planes, row, self.lo[i], self.hi[i], |bound| {
                        let limit = Limit { row: i, bound };
                        fixed.map_or(Source::Row(limit), |f| Source::pair(f, limit))
                    });
                }
                visit(fixed, &half_planes);
            }
        }
        Ok(())
    }

    /// The serial polygons `P_j,bound` of every regular subset (up to `2 m`; 16 for 6
    /// two-sided and 4 one-sided rows), each within `bounds`.
    pub fn subset_polygons(
        &self,
        bounds: RegionBounds,
    ) -> Result<Vec<SubsetPolygon>, PolygonError> {
        let mut out = Vec::new();
        self.for_each_subset(|fixed, half_planes| {
            out.push(SubsetPolygon {
                fixed,
                region: Region::from_half_planes(half_planes, bounds),
            });
        })?;
        Ok(out)
    }

    /// The admissible region by the paper's subsets, corrected (docs/algorithm.md): the convex hull
    /// of the union of the polygons `P_j,bound` (each within `bounds`).
    pub fn region_by_subsets(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        let polygons: Vec<Region> = self
            .subset_polygons(bounds)?
            .into_iter()
            .map(|p| p.region)
            .filter(|r| !r.is_empty())
            .collect();
        Ok(convex_hull(&polygons))
    }

    /// The Appendix's reading, for comparison only: the intersection of the polygons
    /// `P_j,bound` ("the interior area of their intersection shows the area of admissible
    /// sddot, sdot"). It is contained in the true region and in general strictly smaller
    /// (docs/algorithm.md); do not use it to plan motion. Within `bounds`.
    pub fn region_by_intersection(&self, bounds: RegionBounds) -> Result<Region, PolygonError> {
        let mut all = Vec::new();
        self.for_each_subset(|_, half_planes| all.extend_from_slice(half_planes))?;
        Ok(Region::from_half_planes(&all, bounds))
    }
}

/// Factorisation workspace for the `n x n` subset blocks, allocated once per sample: faer's
/// in-place full-pivoting LU and its solve, without the allocations of the owning
/// `FullPivLu` for each of the `m` blocks.
struct BlockSolver {
    lu: Mat<f64>,
    perms: [Vec<usize>; 4],
    buffer: MemBuffer,
}

impl BlockSolver {
    fn new(n: usize) -> BlockSolver {
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            solve::solve_in_place_scratch::<usize, f64>(n, 4, Par::Seq),
        ]);
        BlockSolver {
            lu: Mat::zeros(n, n),
            perms: [vec![0; n], vec![0; n], vec![0; n], vec![0; n]],
            buffer: MemBuffer::new(req),
        }
    }

    /// Factor the block of `rows.abar` without column `fixed` and solve it for the
    /// right-hand sides `[e, c, d, abar_fixed]` (the last one zero when nothing is fixed)
    /// into `rhs`. `false` when the block is singular ([`SUBSET_PIVOT_RATIO`]).
    fn solve(&mut self, rows: &ParallelRows, fixed: Option<usize>, rhs: &mut Mat<f64>) -> bool {
        let n = rows.equations();
        if n == 0 {
            return true;
        }
        for l in 0..n {
            let col = match fixed {
                Some(j) if l >= j => l + 1,
                _ => l,
            };
            for i in 0..n {
                self.lu[(i, l)] = rows.abar[(i, col)];
            }
        }
        let [row_fwd, row_bwd, col_fwd, col_bwd] = &mut self.perms;
        let stack = MemStack::new(&mut self.buffer);
        let (_, row_perm, col_perm) = factor::lu_in_place(
            self.lu.as_mut(),
            row_fwd,
            row_bwd,
            col_fwd,
            col_bwd,
            Par::Seq,
            stack,
            Default::default(),
        );
        if pivot_ratio(self.lu.as_ref(), n) < SUBSET_PIVOT_RATIO {
            return false;
        }
        for i in 0..n {
            rhs[(i, 0)] = rows.e[i];
            rhs[(i, 1)] = rows.c[i];
            rhs[(i, 2)] = rows.d[i];
            rhs[(i, 3)] = fixed.map_or(0.0, |j| rows.abar[(i, j)]);
        }
        solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            row_perm,
            col_perm,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
        true
    }
}
