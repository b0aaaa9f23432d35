//! Convex hull of a union of convex polygons (the subset construction, docs/algorithm.md), with the
//! source of every hull edge taken from the polygon edge it lies on.

use crate::region::{Region, Source, Vertex};

/// The convex hull of the union of `polygons` as a [`Region`] (Andrew's monotone chain on all
/// their vertices).
///
/// Vertices closer than [`HULL_MERGE`] (relative) are merged first, and nearly collinear
/// points are dropped. Each hull edge `u -> v` is given the source of the polygon edge, among all edges
/// of all polygons pointing the same way, that passes closest to both `u` and `v`: on the
/// true region every edge is an edge of some polygon (two limits saturated), so this recovers
/// it exactly up to round-off.
pub(crate) fn convex_hull(polygons: &[Region]) -> Region {
    let mut pts: Vec<(f64, f64)> = polygons
        .iter()
        .flat_map(|r| r.vertices().iter().map(|v| (v.a, v.b)))
        .collect();
    if pts.is_empty() {
        return Region::empty();
    }
    pts.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    // Merge copies of one vertex before the chain: a pair of near-duplicates has a noise
    // direction that can make the chain keep a point that is not on the hull. Copies are
    // close in `a`, so only the kept points within the tolerance in `a` are compared.
    let mut unique: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    for &p in &pts {
        let duplicate = unique
            .iter()
            .rev()
            .take_while(|q| p.0 - q.0 <= HULL_MERGE * (1.0 + p.0.abs() + p.1.abs() + q.1.abs()))
            .any(|&q| close(p, q));
        if !duplicate {
            unique.push(p);
        }
    }
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(unique.len() + 1);
    half_chain(&mut hull, unique.iter());
    half_chain(&mut hull, unique.iter().rev());
    if hull.is_empty() {
        // A single distinct point.
        hull.push(unique[0]);
    }
    let merged = hull;
    let edges: Vec<Edge> = polygons
        .iter()
        .flat_map(|r| {
            let vs = r.vertices();
            (0..vs.len()).map(move |i| {
                let (p, q) = (&vs[i], &vs[(i + 1) % vs.len()]);
                let d = (q.a - p.a, q.b - p.b);
                Edge {
                    p: (p.a, p.b),
                    d,
                    len: d.0.hypot(d.1),
                    source: p.outgoing,
                }
            })
        })
        .collect();
    let k = merged.len();
    let sources: Vec<Source> = (0..k)
        .map(|i| edge_source(&edges, merged[i], merged[(i + 1) % k]))
        .collect();
    let vertices = (0..k)
        .map(|i| Vertex {
            a: merged[i].0,
            b: merged[i].1,
            incoming: sources[(i + k - 1) % k],
            outgoing: sources[i],
        })
        .collect();
    Region::from_vertices(vertices)
}

/// Append one monotone chain (lower for increasing, upper for decreasing `a`) to `hull`,
/// counter-clockwise, without its last point (the first of the next chain).
fn half_chain<'a>(hull: &mut Vec<(f64, f64)>, pts: impl Iterator<Item = &'a (f64, f64)>) {
    let cross = |o: (f64, f64), p: (f64, f64), q: (f64, f64)| {
        (p.0 - o.0) * (q.1 - o.1) - (p.1 - o.1) * (q.0 - o.0)
    };
    // A turn counts as left only if its sine exceeds COLLINEAR: nearly collinear points are
    // dropped rather than kept on round-off noise.
    let left = |o: (f64, f64), p: (f64, f64), q: (f64, f64)| {
        let c = cross(o, p, q);
        let norm2 = |v: (f64, f64)| (v.0 - o.0).powi(2) + (v.1 - o.1).powi(2);
        c > 0.0 && c * c > COLLINEAR * COLLINEAR * norm2(p) * norm2(q)
    };
    let start = hull.len();
    for &p in pts {
        while hull.len() >= start + 2 && !left(hull[hull.len() - 2], hull[hull.len() - 1], p) {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
}

/// Three hull points whose turn has a sine below this are treated as collinear.
const COLLINEAR: f64 = 1.0e-12;

/// Hull vertices closer than this (relative to `1 + |a| + |b|`) are one vertex. The same
/// vertex of the region is computed independently in several subset polygons (each from its
/// own block solve), so the copies differ by round-off amplified by the conditioning of the
/// blocks and of the vertex; without merging they would leave tiny hull edges with
/// ambiguous sources.
pub const HULL_MERGE: f64 = 1.0e-9;

fn close(p: (f64, f64), q: (f64, f64)) -> bool {
    let scale = 1.0 + p.0.abs().max(q.0.abs()) + p.1.abs().max(q.1.abs());
    (p.0 - q.0).abs() <= HULL_MERGE * scale && (p.1 - q.1).abs() <= HULL_MERGE * scale
}

/// An edge `p -> p + d` of a subset polygon, with its length and source.
struct Edge {
    p: (f64, f64),
    d: (f64, f64),
    len: f64,
    source: Source,
}

/// Polygon edges within this distance (relative to `1 + |u| + |v|`) of both ends of a hull
/// edge lie on it.
const ON_EDGE: f64 = 1.0e-10;

/// The source of the hull edge `u -> v`, from the polygon edges that point the same way and
/// lie on it (within [`ON_EDGE`]):
/// - if they all have the same source (the generic case: the edge of the region where
///   `Lambda_j` and `Lambda_k` saturate is an edge of both `P_j` and `P_k`), that source;
/// - if their limits have exactly one in common, `Source::Row` of it (a row that does not
///   involve the null-space coordinate bounds the region whichever `Lambda_j` is fixed);
/// - otherwise, or if none lies on it, the source of the closest such edge.
///
/// For a single-point hull (`u == v`) it is the source of an edge leaving a polygon vertex at
/// that point.
fn edge_source(edges: &[Edge], u: (f64, f64), v: (f64, f64)) -> Source {
    let (ea, eb) = (v.0 - u.0, v.1 - u.1);
    let tol = ON_EDGE * (1.0 + u.0.abs().max(v.0.abs()) + u.1.abs().max(v.1.abs()));
    let mut best: Option<(f64, Source)> = None;
    let mut on_edge: Vec<Source> = Vec::new();
    for e in edges {
        let (da, db) = e.d;
        let score = if e.len == 0.0 || (ea == 0.0 && eb == 0.0) {
            // Degenerate edge or single-point hull: distance between the points.
            (e.p.0 - u.0).hypot(e.p.1 - u.1)
        } else {
            if da * ea + db * eb <= 0.0 {
                continue;
            }
            let dist = |w: (f64, f64)| ((w.0 - e.p.0) * db - (w.1 - e.p.1) * da).abs();
            dist(u).max(dist(v)) / e.len
        };
        if score <= tol && !on_edge.contains(&e.source) {
            on_edge.push(e.source);
        }
        if best.is_none_or(|(s, _)| score < s) {
            best = Some((score, e.source));
        }
    }
    if let [only] = on_edge.as_slice() {
        return *only;
    }
    if let Some((first, rest)) = on_edge.split_first() {
        let common: Vec<_> = first
            .limits()
            .into_iter()
            .filter(|l| rest.iter().all(|s| s.limits().contains(l)))
            .collect();
        if let [l] = common.as_slice() {
            return Source::Row(*l);
        }
    }
    best.map_or(Source::BoundingBox, |(_, s)| s)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::test_support::{upper as hp, BOUNDS};

    #[test]
    fn hull_of_two_boxes_keeps_edge_sources() {
        // [0, 1] x [0, 1] and [2, 3] x [0, 2]: hull has vertices (0,0), (3,0), (3,2), (2,2),
        // (0,1); the slanted edge (2,2)-(0,1) bridges the two boxes.
        let left = Region::from_half_planes(
            &[
                hp(1.0, 0.0, 1.0, 0),
                hp(-1.0, 0.0, 0.0, 1),
                hp(0.0, 1.0, 1.0, 2),
            ],
            BOUNDS,
        );
        let right = Region::from_half_planes(
            &[
                hp(1.0, 0.0, 3.0, 3),
                hp(-1.0, 0.0, -2.0, 4),
                hp(0.0, 1.0, 2.0, 5),
            ],
            BOUNDS,
        );
        let h = convex_hull(&[left, right]);
        assert_eq!(h.vertices().len(), 5);
        assert_eq!(h.b_max(), Some(2.0));
        let s = h.slice(1.0).unwrap();
        assert_eq!(s.a_min, 0.0);
        assert_eq!(s.a_max, 3.0);
        assert_eq!(s.at_max, hp(0.0, 0.0, 0.0, 3).source);
        assert_eq!(s.at_min, hp(0.0, 0.0, 0.0, 1).source);
        assert_eq!(h.bottom().unwrap().outgoing, Source::NonNegativeSpeed);
        assert!(h.contains(1.5, 1.2, 1e-12));
        assert!(!h.contains(1.5, 1.8, 1e-12));
    }

    #[test]
    fn hull_of_identical_polygons_is_the_polygon() {
        let p = Region::from_half_planes(&[hp(1.0, 1.0, 2.0, 0), hp(-1.0, 1.0, 2.0, 1)], BOUNDS);
        let h = convex_hull(&[p.clone(), p.clone()]);
        assert_eq!(h.vertices().len(), 3);
        assert_eq!(h.b_max(), p.b_max());
        assert_eq!(h.top_sources(), p.top_sources());
        assert!(convex_hull(&[]).is_empty());
    }
}
