//! Problems with a known region, independent of every construction.

#![allow(clippy::unwrap_used)]

use faer::Mat;
use stride_polygon::{
    Bound, Constraints, Limit, Method, ParallelRows, PolygonError, RegionBounds, SerialRows, Source,
};

/// Two motors on one axis, `a = Lambda_1 + Lambda_2` with `|Lambda_{1,2}| <= 1`, and a speed
/// limit `b = Lambda_3`, `0 <= Lambda_3 <= 4`: the region is `|a| <= 2`, `0 <= b <= 4`. The
/// null vector is `(1, -1, 0)`, so `Lambda_3` is a direct row and its subset blocks are
/// singular. Each `P_j,bound` of the motors is one half of the rectangle; their intersection
/// (the Appendix's reading) is the segment `a = 0`.
fn two_motors() -> ParallelRows {
    ParallelRows {
        c: vec![1.0, 0.0],
        d: vec![0.0, 1.0],
        e: vec![0.0, 0.0],
        abar: Mat::from_fn(2, 3, |i, j| [[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]][i][j]),
        lo: vec![-1.0, -1.0, 0.0],
        hi: vec![1.0, 1.0, 4.0],
    }
}

#[test]
fn two_motors_union_is_the_rectangle() {
    let rows = two_motors();
    for method in [Method::Exact, Method::Subsets] {
        let r = Constraints::Parallel(rows.clone())
            .region(method, RegionBounds::DEFAULT)
            .unwrap();
        assert_eq!(r.vertices().len(), 4, "{method:?}");
        assert!((r.b_max().unwrap() - 4.0).abs() < 1e-14);
        assert_eq!(r.b_min(), Some(0.0));
        let s = r.slice(2.0).unwrap();
        assert!((s.a_min + 2.0).abs() < 1e-14 && (s.a_max - 2.0).abs() < 1e-14);
        // Both motors saturate at a_max: the pair (Lambda_1 upper, Lambda_2 upper).
        let up = |row| Limit {
            row,
            bound: Bound::Upper,
        };
        let low = |row| Limit {
            row,
            bound: Bound::Lower,
        };
        assert_eq!(s.at_max, Source::Pair(up(0), up(1)), "{method:?}");
        assert_eq!(s.at_min, Source::Pair(low(0), low(1)), "{method:?}");
        let top = r.top_sources();
        assert_eq!(top, vec![Source::Row(up(2))], "{method:?}");
    }
    // 4 polygons: the blocks without column 3 are singular and skipped.
    assert_eq!(
        rows.subset_polygons(RegionBounds::DEFAULT).unwrap().len(),
        4
    );
}

#[test]
fn two_motors_intersection_is_a_segment() {
    let r = two_motors()
        .region_by_intersection(RegionBounds::DEFAULT)
        .unwrap();
    let s = r.slice(2.0).unwrap();
    assert!(s.a_min.abs() < 1e-14 && s.a_max.abs() < 1e-14);
    assert!((r.b_max().unwrap() - 4.0).abs() < 1e-14);
}

#[test]
fn two_motors_lambda_choice() {
    let el = two_motors().elimination().unwrap();
    // Null vector (1, -1, 0) up to sign, scaled to max 1 with largest component positive.
    let n = el.null();
    assert!((n[0].abs() - 1.0).abs() < 1e-15 && (n[0] + n[1]).abs() < 1e-15 && n[2] == 0.0);
    // At a = 1, equal weights: the least-norm split is Lambda_1 = Lambda_2 = 1/2.
    let l = el
        .choose_lambda(1.0, 3.0, &[1.0, 1.0, 1.0])
        .unwrap()
        .unwrap();
    assert!((l[0] - 0.5).abs() < 1e-14 && (l[1] - 0.5).abs() < 1e-14 && (l[2] - 3.0).abs() < 1e-14);
    // Weight only on Lambda_1: it goes to zero, Lambda_2 = 1 at its bound.
    let l = el
        .choose_lambda(1.0, 3.0, &[1.0, 0.0, 0.0])
        .unwrap()
        .unwrap();
    assert!(l[0].abs() < 1e-14 && (l[1] - 1.0).abs() < 1e-14);
    // At a = 1.5 with weight only on Lambda_1, the free optimum (0, 1.5) is clamped: (0.5, 1).
    let l = el
        .choose_lambda(1.5, 3.0, &[1.0, 0.0, 0.0])
        .unwrap()
        .unwrap();
    assert!((l[0] - 0.5).abs() < 1e-14 && (l[1] - 1.0).abs() < 1e-14);
    // Outside the region: no Lambda.
    assert_eq!(el.choose_lambda(2.5, 3.0, &[1.0; 3]).unwrap(), None);
    assert_eq!(el.choose_lambda(1.0, 4.5, &[1.0; 3]).unwrap(), None);
    assert!(matches!(
        el.choose_lambda(1.0, 3.0, &[1.0, -1.0, 1.0]),
        Err(PolygonError::InvalidWeight { index: 1, .. })
    ));
    assert!(matches!(
        el.choose_lambda(1.0, 3.0, &[1.0]),
        Err(PolygonError::DimensionMismatch { .. })
    ));
    let (lo, hi) = el.t_interval(1.0, 3.0, 0.0).unwrap();
    // Lambda_1 = 0.5 + t' in [0, 1] around the symmetric split: an interval of length 1.
    assert!(((hi - lo) - 1.0).abs() < 1e-14);
}

/// A point mass on a circle of radius `r`: tangential force `m r a` and normal force
/// `m r b` (centripetal, `b = omega^2`), each bounded, with gravity tangential `m g`. Serial
/// rows: `|m r a + m g| <= F_t`, `m r b <= F_n`. Region: `a in [(-F_t - m g)/(m r),
/// (F_t - m g)/(m r)]`, `b <= F_n / (m r)`.
#[test]
fn point_mass_on_a_circle() {
    let (m, r, g, ft, f_n) = (2.0, 0.5, 9.81, 30.0, 40.0);
    let rows = SerialRows {
        c: vec![m * r, 0.0],
        d: vec![0.0, m * r],
        e: vec![m * g, 0.0],
        lo: vec![-ft, f64::NEG_INFINITY],
        hi: vec![ft, f_n],
    };
    let region = rows.region(RegionBounds::DEFAULT).unwrap();
    assert!((region.b_max().unwrap() - f_n / (m * r)).abs() < 1e-12);
    let s = region.slice(10.0).unwrap();
    assert!((s.a_max - (ft - m * g) / (m * r)).abs() < 1e-12);
    assert!((s.a_min - (-ft - m * g) / (m * r)).abs() < 1e-12);
    // The same problem as a square parallel form (m = n): one subset, no null space.
    let square = ParallelRows {
        c: rows.c.clone(),
        d: rows.d.clone(),
        e: rows.e.clone(),
        abar: Mat::identity(2, 2),
        lo: rows.lo.clone(),
        hi: rows.hi.clone(),
    };
    for method in [Method::Exact, Method::Subsets] {
        let p = Constraints::Parallel(square.clone())
            .region(method, RegionBounds::DEFAULT)
            .unwrap();
        assert_eq!(p, region, "{method:?}");
    }
}

#[test]
fn malformed_parallel_input_is_an_error() {
    let mut rows = two_motors();
    rows.abar = Mat::zeros(2, 3);
    assert!(matches!(
        rows.region_exact(RegionBounds::DEFAULT),
        Err(PolygonError::RankDeficient { .. })
    ));
    assert!(matches!(
        rows.region_by_subsets(RegionBounds::DEFAULT),
        Err(PolygonError::RankDeficient { .. })
    ));
    // Equal rows: rank 1.
    let mut rows = two_motors();
    rows.abar = Mat::from_fn(2, 3, |_, j| [1.0, 2.0, 3.0][j]);
    assert!(matches!(
        rows.region_exact(RegionBounds::DEFAULT),
        Err(PolygonError::RankDeficient { .. })
    ));
    assert!(matches!(
        rows.lambda_family(0.0, 1.0),
        Err(PolygonError::RankDeficient { .. })
    ));
    let mut rows = two_motors();
    rows.abar = Mat::zeros(2, 4);
    assert!(matches!(
        rows.region_exact(RegionBounds::DEFAULT),
        Err(PolygonError::DimensionMismatch { .. })
    ));
    rows.lo.push(0.0);
    rows.hi.push(1.0);
    assert!(matches!(
        rows.region_exact(RegionBounds::DEFAULT),
        Err(PolygonError::UnsupportedShape { rows: 2, cols: 4 })
    ));
    let mut rows = two_motors();
    rows.abar[(1, 2)] = f64::NAN;
    assert!(matches!(
        rows.region_exact(RegionBounds::DEFAULT),
        Err(PolygonError::NotFinite {
            what: "abar",
            index: 5
        })
    ));
    let mut rows = two_motors();
    rows.lo[2] = 5.0;
    assert!(matches!(
        rows.region_by_subsets(RegionBounds::DEFAULT),
        Err(PolygonError::InvalidBounds { row: 2, .. })
    ));
}
