//! The admissible region at one path sample: a convex polygon in the `(a, b) = (sddot,
//! sdot^2)` plane, the intersection of half-planes `alpha a + beta b <= gamma` and `b >= 0`
//! (Appendix, Eq 40; Pfeiffer and Johanni).
//!
//! Every edge remembers the constraint it came from ([`Source`]), so that the region can say
//! which limits bound the speed at its top (the NFB), which limit saturates at `a_min(b)` and
//! `a_max(b)` (the paper's Fig. 17), and which limits conflict where it closes.

use std::fmt;

use crate::bounds::RegionBounds;
use crate::workspace::with_workspace;

/// Which side of a two-sided limit `lo <= value <= hi` a half-plane encodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Bound {
    /// `value >= lo`.
    Lower,
    /// `value <= hi`.
    Upper,
}

/// One bound of one constrained row, `Lambda_row` at its `bound`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Limit {
    /// Index of the constrained quantity (row of the canonical form).
    pub row: usize,
    /// Which of its bounds.
    pub bound: Bound,
}

/// Where a half-plane of a [`Region`] comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Source {
    /// A single row at one of its bounds (serial form, Eq 40).
    Row(Limit),
    /// Two rows saturated together (parallel form, docs/algorithm.md): a Fourier-Motzkin
    /// combination of a lower and an upper bound on the eliminated null-space coordinate, or an
    /// edge of the subset polygon `P_j,bound` (row `j` fixed at `bound`, the other row at its
    /// bound).
    /// Built with [`Source::pair`], which stores the two limits in increasing order so that
    /// both constructions name an edge the same way.
    Pair(Limit, Limit),
    /// `b = sdot^2 >= 0`.
    NonNegativeSpeed,
    /// An edge of the artificial box of the [`RegionBounds`] (`|a| <= a_bound`,
    /// `b <= b_bound`): no constraint bounds the true region there. A solution that reaches
    /// it is shaped by the box ([`RegionBounds::reached`]).
    BoundingBox,
}

impl Source {
    /// The source of an edge on which the limits `l1` and `l2` are both saturated, with the
    /// two stored in increasing order (`Limit` order: row, then `Lower` before `Upper`).
    pub fn pair(l1: Limit, l2: Limit) -> Source {
        if l1 <= l2 {
            Source::Pair(l1, l2)
        } else {
            Source::Pair(l2, l1)
        }
    }

    /// The constraint limits this source saturates (none for `b >= 0` and the box).
    pub fn limits(&self) -> Vec<Limit> {
        match *self {
            Source::Row(l) => vec![l],
            Source::Pair(l, u) => vec![l, u],
            Source::NonNegativeSpeed | Source::BoundingBox => Vec::new(),
        }
    }
}

/// The half-plane `alpha a + beta b <= gamma`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    /// Coefficient of `a = sddot`.
    pub alpha: f64,
    /// Coefficient of `b = sdot^2`.
    pub beta: f64,
    /// Right-hand side.
    pub gamma: f64,
    /// The constraint it comes from.
    pub source: Source,
}

impl HalfPlane {
    /// Signed distance-like residual `alpha a + beta b - gamma` (<= 0 inside).
    #[inline]
    pub fn residual(&self, a: f64, b: f64) -> f64 {
        self.alpha * a + self.beta * b - self.gamma
    }

    /// The length of the normal, `sqrt(alpha^2 + beta^2)`, that the clipper divides by (and
    /// scales its tolerances by, [`CLIP_TOL`]).
    #[inline]
    pub(crate) fn normal_length(&self) -> f64 {
        (self.alpha * self.alpha + self.beta * self.beta).sqrt()
    }
}

/// Rows whose normal `(alpha, beta)` is shorter than this (relative to `1 + |gamma|`) carry no
/// information about `(a, b)`: they are either always true or make the region empty.
pub const DEGENERATE_NORMAL: f64 = 1.0e-14;

/// A vertex of the polygon and the two edges that meet there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// `a = sddot` coordinate.
    pub a: f64,
    /// `b = sdot^2` coordinate.
    pub b: f64,
    /// Source of the edge arriving at this vertex (counter-clockwise order).
    pub incoming: Source,
    /// Source of the edge leaving this vertex.
    pub outgoing: Source,
}

/// The admissible `a` at one `b`: `[a_min, a_max]` and the constraints that bound it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slice {
    /// Least admissible `sddot`.
    pub a_min: f64,
    /// Greatest admissible `sddot`.
    pub a_max: f64,
    /// Constraint saturated at `a_min`.
    pub at_min: Source,
    /// Constraint saturated at `a_max`.
    pub at_max: Source,
}

/// A convex polygon in the `(a, b)` plane, stored as its vertices in counter-clockwise order
/// with the source of each edge. Empty when no `(a, b)` satisfies every half-plane.
///
/// Two regions are equal when their vertices are (the range of `b` kept with them is a
/// function of the vertices); `Debug` shows the vertices.
#[derive(Clone, PartialEq, Default)]
pub struct Region {
    /// Vertices `v_0 .. v_{k-1}`; edge `i` runs from `v_i` to `v_{i+1}` and has source
    /// `v_i.outgoing == v_{i+1}.incoming`.
    vertices: Vec<Vertex>,
    /// `(b_min, b_max)` of the vertices, `None` when empty: computed once, read by most
    /// queries.
    b_range: Option<(f64, f64)>,
}

impl fmt::Debug for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Region")
            .field("vertices", &self.vertices)
            .finish()
    }
}

/// Relative tolerance used to decide that a vertex lies on a clipping line. Points whose
/// residual is within `CLIP_TOL * (1 + |a| + |b|)` of a line are kept as on the line.
pub const CLIP_TOL: f64 = 1.0e-12;

impl Region {
    /// The empty region.
    pub fn empty() -> Region {
        Region::default()
    }

    /// A region from vertices already in counter-clockwise order with consistent edge
    /// sources (used by the convex hull of the subset polygons and by the clipper).
    pub(crate) fn from_vertices(vertices: Vec<Vertex>) -> Region {
        let b_min = vertices.iter().map(|v| v.b).reduce(f64::min);
        let b_max = vertices.iter().map(|v| v.b).reduce(f64::max);
        Region {
            vertices,
            b_range: b_min.zip(b_max),
        }
    }

    /// Intersection of the half-planes with `b >= 0` and the box of `bounds`
    /// (`|a| <= a_bound`, `b <= b_bound`), by successive clipping (Sutherland-Hodgman) of the
    /// box.
    ///
    /// Each half-plane is normalised so that `(alpha, beta)` has unit length; rows whose
    /// normal is degenerate ([`DEGENERATE_NORMAL`]) are dropped when `gamma >= 0` and make the
    /// region empty otherwise.
    pub fn from_half_planes(half_planes: &[HalfPlane], bounds: RegionBounds) -> Region {
        with_workspace(|w| clip_box(half_planes, bounds, &mut w.clip))
    }

    /// The range `[min, max]` of `wa a + wb b` over this region intersected with
    /// `half_planes`, or `None` if the intersection is empty.
    ///
    /// The same clipper as the construction ([`Region::from_half_planes`]), started from
    /// this polygon: the line of every edge is recovered from its two vertices, and new
    /// vertices are intersections of two lines, exact to round-off even on the long edges of
    /// the box (an interpolation along an edge of length `1e6` would lose six digits of a
    /// vertex near its end).
    pub fn extent(&self, half_planes: &[HalfPlane], (wa, wb): (f64, f64)) -> Option<(f64, f64)> {
        if self.is_empty() {
            return None;
        }
        with_workspace(|w| {
            let clip = &mut w.clip;
            clip.load(self);
            for hp in half_planes {
                if clip.add(hp) == Clip::Empty {
                    return None;
                }
            }
            clip.extent((wa, wb))
        })
    }

    /// Whether no `(a, b)` is admissible.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The vertices in counter-clockwise order.
    pub fn vertices(&self) -> &[Vertex] {
        &self.vertices
    }

    /// Whether an edge of the artificial bounding box is part of the boundary, i.e. the true
    /// region is unbounded (in `a`, or in `b` above the box).
    pub fn touches_box(&self) -> bool {
        self.vertices
            .iter()
            .any(|v| v.outgoing == Source::BoundingBox)
    }

    /// `b_max = sdot_max^2`, the highest admissible `b` (a point of the NFB), or `None` if
    /// empty.
    pub fn b_max(&self) -> Option<f64> {
        self.b_range.map(|(_, hi)| hi)
    }

    /// `b_min`, the lowest admissible `b` (0 unless low speeds are inadmissible,
    /// docs/algorithm.md).
    pub fn b_min(&self) -> Option<f64> {
        self.b_range.map(|(lo, _)| lo)
    }

    /// The edges `(v_i, v_{i+1})` in order, the last one closing the polygon.
    fn edges(&self) -> impl Iterator<Item = (&Vertex, &Vertex)> {
        self.vertices
            .iter()
            .zip(self.vertices.iter().skip(1).chain(self.vertices.first()))
    }

    /// The top of the region: the vertex of greatest `b`. On the NFB the admissible `a` is a
    /// single value `a*(s)` (generically a vertex); when the top is a horizontal edge the
    /// vertex with the smaller `a` is returned and [`Region::slice`] at `b_max` gives the
    /// whole edge.
    pub fn top(&self) -> Option<Vertex> {
        self.vertices.iter().copied().reduce(|best, v| {
            if v.b > best.b || (v.b == best.b && v.a < best.a) {
                v
            } else {
                best
            }
        })
    }

    /// The bottom of the region: the vertex of least `b` (and least `a` among ties).
    pub fn bottom(&self) -> Option<Vertex> {
        self.vertices.iter().copied().reduce(|best, v| {
            if v.b < best.b || (v.b == best.b && v.a < best.a) {
                v
            } else {
                best
            }
        })
    }

    /// The constraints saturated at the top of the region (the NFB point): the single edge
    /// when the top is horizontal (within [`CLIP_TOL`]), else the two edges meeting at the
    /// top vertex. Empty for an empty region.
    pub fn top_sources(&self) -> Vec<Source> {
        self.extreme_sources(true)
    }

    /// The constraints saturated at the bottom of the region (`b_min`): the single edge when
    /// the bottom is horizontal (within [`CLIP_TOL`]), else the two edges meeting at the
    /// bottom vertex. Empty for an empty region.
    pub fn bottom_sources(&self) -> Vec<Source> {
        self.extreme_sources(false)
    }

    /// [`Region::top_sources`] (`top`) or [`Region::bottom_sources`].
    fn extreme_sources(&self, top: bool) -> Vec<Source> {
        let v = &self.vertices;
        let n = v.len();
        let Some(level) = (if top { self.b_max() } else { self.b_min() }) else {
            return Vec::new();
        };
        let tol = CLIP_TOL * (1.0 + level.abs());
        let at = |i: usize| (v[i].b - level).abs() <= tol;
        // Counter-clockwise: the top edge runs towards smaller `a`, the bottom edge towards
        // larger `a` (which tells them apart in a region thinner than the tolerance).
        let along = |i: usize| {
            let da = v[(i + 1) % n].a - v[i].a;
            if top {
                da < 0.0
            } else {
                da > 0.0
            }
        };
        if let Some(i) = (0..n).find(|&i| n > 1 && at(i) && at((i + 1) % n) && along(i)) {
            return vec![v[i].outgoing];
        }
        let extreme = (0..n).reduce(|i, j| {
            if (top && v[j].b > v[i].b) || (!top && v[j].b < v[i].b) {
                j
            } else {
                i
            }
        });
        match extreme {
            Some(i) if v[i].incoming == v[i].outgoing => vec![v[i].incoming],
            Some(i) => vec![v[i].incoming, v[i].outgoing],
            None => Vec::new(),
        }
    }

    /// `a*` at the NFB: the midpoint of the admissible `a` at `b_max` (a single value unless
    /// the top is a horizontal edge).
    pub fn a_at_b_max(&self) -> Option<f64> {
        let b = self.b_max()?;
        self.slice(b).map(|s| 0.5 * (s.a_min + s.a_max))
    }

    /// The admissible accelerations at speed `b = sdot^2`: `[a_min(b), a_max(b)]` with the
    /// constraints saturated at each end, or `None` if `b` is outside `[b_min, b_max]`.
    pub fn slice(&self, b: f64) -> Option<Slice> {
        if !b.is_finite() {
            return None;
        }
        let (b_lo, b_hi) = self.b_range?;
        let tol = CLIP_TOL * (1.0 + b.abs());
        if b < b_lo - tol || b > b_hi + tol {
            return None;
        }
        // (a_min, at_min, a_max, at_max), the sources borrowed until the end.
        let mut best: Option<(f64, &Source, f64, &Source)> = None;
        let mut consider = |a: f64, src| {
            best = Some(match best {
                None => (a, src, a, src),
                Some((mut lo, mut at_lo, mut hi, mut at_hi)) => {
                    if a < lo {
                        (lo, at_lo) = (a, src);
                    }
                    if a > hi {
                        (hi, at_hi) = (a, src);
                    }
                    (lo, at_lo, hi, at_hi)
                }
            });
        };
        for (p, q) in self.edges() {
            if (p.b - b).abs() <= tol {
                // A vertex at this height: saturates both of its edges; report the edge
                // arriving at it (the one that continues below or above is found on its own).
                consider(p.a, &p.outgoing);
                consider(p.a, &p.incoming);
            }
            let (lo, hi) = if p.b <= q.b { (p.b, q.b) } else { (q.b, p.b) };
            if b > lo + tol && b < hi - tol {
                let t = (b - p.b) / (q.b - p.b);
                consider(p.a + t * (q.a - p.a), &p.outgoing);
            }
        }
        best.map(|(a_min, at_min, a_max, at_max)| Slice {
            a_min,
            a_max,
            at_min: *at_min,
            at_max: *at_max,
        })
    }

    /// Whether `(a, b)` lies in the region, up to `tol` in the normalised residual of every
    /// edge.
    pub fn contains(&self, a: f64, b: f64, tol: f64) -> bool {
        let n = self.vertices.len();
        if n == 0 {
            return false;
        }
        if n == 1 {
            let v = self.vertices[0];
            return (v.a - a).hypot(v.b - b) <= tol;
        }
        (0..n).all(|i| {
            let p = self.vertices[i];
            let q = self.vertices[(i + 1) % n];
            let (ex, eb) = (q.a - p.a, q.b - p.b);
            let len = ex.hypot(eb);
            if len == 0.0 {
                return true;
            }
            // Counter-clockwise: inside is on the left of each edge.
            let cross = ex * (b - p.b) - eb * (a - p.a);
            cross / len >= -tol
        })
    }
}

/// The polygon being clipped, the buffer its next version is written to, and the lines of
/// its edges.
#[derive(Debug, Default)]
pub(crate) struct ClipBuffers {
    poly: Vec<Corner>,
    next: Vec<Corner>,
    lines: Vec<Line>,
}

/// [`Region::from_half_planes`] with the working buffers `buffers` (any contents).
pub(crate) fn clip_box(
    half_planes: &[HalfPlane],
    bounds: RegionBounds,
    buffers: &mut ClipBuffers,
) -> Region {
    buffers.reset(bounds);
    for hp in half_planes {
        if buffers.add(hp) == Clip::Empty {
            return Region::empty();
        }
    }
    buffers.region()
}

/// What [`ClipBuffers::add`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Clip {
    /// The half-plane cut the polygon.
    Cut,
    /// The polygon is inside the half-plane (to [`CLIP_TOL`]), or its normal is degenerate
    /// with `gamma >= 0`: nothing changed.
    Unchanged,
    /// The polygon is now empty.
    Empty,
}

impl ClipBuffers {
    /// Start again from the box of `bounds` (`|a| <= a_bound`, `0 <= b <= b_bound`).
    pub(crate) fn reset(&mut self, bounds: RegionBounds) {
        let (a, b) = (bounds.a_bound(), bounds.b_bound());
        // Counter-clockwise box; the bottom edge is b >= 0 (line -b <= 0).
        self.lines.clear();
        self.lines.extend_from_slice(&[
            Line::new([0.0, -1.0, 0.0], Source::NonNegativeSpeed),
            Line::new([1.0, 0.0, a], Source::BoundingBox),
            Line::new([0.0, 1.0, b], Source::BoundingBox),
            Line::new([-1.0, 0.0, a], Source::BoundingBox),
        ]);
        self.poly.clear();
        self.poly.extend_from_slice(&[
            Corner::new(-a, 0.0, 0),
            Corner::new(a, 0.0, 1),
            Corner::new(a, b, 2),
            Corner::new(-a, b, 3),
        ]);
    }

    /// Start from the polygon of `region` (non-empty), the line of each edge through its two
    /// vertices (outward unit normal; a zero-length edge gets no line and its crossings are
    /// interpolated), with the edge's source.
    fn load(&mut self, region: &Region) {
        self.lines.clear();
        self.poly.clear();
        for (k, (p, q)) in region.edges().enumerate() {
            let (ea, eb) = (q.a - p.a, q.b - p.b);
            let len = ea.hypot(eb);
            let coef = if len > 0.0 {
                let (na, nb) = (eb / len, -ea / len);
                [na, nb, na * p.a + nb * p.b]
            } else {
                [0.0; 3]
            };
            self.lines.push(Line::new(coef, p.outgoing));
            self.poly.push(Corner::new(p.a, p.b, k));
        }
    }

    /// The range of `wa a + wb b` over the polygon, `None` if it is empty.
    fn extent(&self, (wa, wb): (f64, f64)) -> Option<(f64, f64)> {
        self.poly
            .iter()
            .map(|c| wa * c.a + wb * c.b)
            .fold(None, |r, v| {
                Some(r.map_or((v, v), |(lo, hi): (f64, f64)| (lo.min(v), hi.max(v))))
            })
    }

    /// Clip the polygon by `hp` (its edge, if any, has the source of `hp`). The half-plane is
    /// normalised so that
    /// `(alpha, beta)` has unit length; a degenerate normal ([`DEGENERATE_NORMAL`]) leaves the
    /// polygon unchanged when `gamma >= 0` and empties it otherwise.
    #[inline]
    pub(crate) fn add(&mut self, hp: &HalfPlane) -> Clip {
        let norm = match self.normal_length(hp) {
            Ok(norm) => norm,
            Err(outcome) => return outcome,
        };
        // Redundant half-planes (the common case once the polygon is small) cost one
        // residual per vertex, tested before normalising, and no copy.
        if self.is_inside(hp, norm) {
            return Clip::Unchanged;
        }
        self.cut(hp, norm)
    }

    /// [`ClipBuffers::add`] of a half-plane that a vertex `c` of the polygon violates,
    /// `hp.residual(c.a, c.b) > c.tol * hp.normal_length()` (the cutting planes of
    /// [`crate::Elimination::region`]): the redundancy test of `add`, which evaluates the
    /// same expression at every vertex and so fails at `c` at the latest, is skipped.
    pub(crate) fn add_violated(&mut self, hp: &HalfPlane) -> Clip {
        let norm = match self.normal_length(hp) {
            Ok(norm) => norm,
            Err(outcome) => return outcome,
        };
        debug_assert!(!self.is_inside(hp, norm));
        self.cut(hp, norm)
    }

    /// The length of the normal of `hp`, or what [`ClipBuffers::add`] does when it is
    /// degenerate ([`DEGENERATE_NORMAL`], or NaN): nothing when `gamma >= 0`, else empty the
    /// polygon.
    #[inline]
    fn normal_length(&mut self, hp: &HalfPlane) -> Result<f64, Clip> {
        let norm = hp.normal_length();
        if norm.is_nan() || hp.gamma.is_nan() || norm <= DEGENERATE_NORMAL * (1.0 + hp.gamma.abs())
        {
            if hp.gamma < 0.0 || hp.gamma.is_nan() || norm.is_nan() {
                self.poly.clear();
                return Err(Clip::Empty);
            }
            return Err(Clip::Unchanged);
        }
        Ok(norm)
    }

    /// Whether every vertex is inside `hp` to its tolerance (`norm`: the length of the
    /// normal of `hp`).
    #[inline]
    fn is_inside(&self, hp: &HalfPlane, norm: f64) -> bool {
        self.poly
            .iter()
            .all(|c| hp.residual(c.a, c.b) <= c.tol * norm)
    }

    /// Clip the polygon by `hp` (normal of length `norm`, not degenerate).
    #[inline]
    fn cut(&mut self, hp: &HalfPlane, norm: f64) -> Clip {
        let inv = 1.0 / norm;
        self.lines.push(Line::new(
            [hp.alpha * inv, hp.beta * inv, hp.gamma * inv],
            hp.source,
        ));
        clip(&self.poly, &self.lines, &mut self.next);
        std::mem::swap(&mut self.poly, &mut self.next);
        if self.poly.is_empty() {
            Clip::Empty
        } else {
            Clip::Cut
        }
    }

    /// The first vertex not yet marked checked: its index, coordinates and clipping
    /// tolerance. Vertices created by a cut are unchecked; kept vertices keep their mark.
    pub(crate) fn unchecked(&self) -> Option<(usize, f64, f64, f64)> {
        self.poly
            .iter()
            .enumerate()
            .find(|(_, c)| !c.checked)
            .map(|(k, c)| (k, c.a, c.b, c.tol))
    }

    /// Mark vertex `k` checked.
    pub(crate) fn check(&mut self, k: usize) {
        self.poly[k].checked = true;
    }

    /// The polygon as a [`Region`], with the source of the line of every edge.
    pub(crate) fn region(&self) -> Region {
        let source = |c: &Corner| self.lines[c.line].source;
        let Some(last) = self.poly.last() else {
            return Region::empty();
        };
        let mut incoming = source(last);
        let vertices = self
            .poly
            .iter()
            .map(|c| {
                let outgoing = source(c);
                let v = Vertex {
                    a: c.a,
                    b: c.b,
                    incoming,
                    outgoing,
                };
                incoming = outgoing;
                v
            })
            .collect();
        Region::from_vertices(vertices)
    }
}

/// The line `alpha a + beta b = gamma` (unit normal) of an edge of the polygon being
/// clipped, with the edge's source: `b >= 0`, the box of the [`RegionBounds`], a clipping
/// half-plane, or an edge of the region the clipping started from ([`ClipBuffers::load`]).
/// New vertices are exact line intersections rather than interpolations along the huge
/// bounding-box edges.
#[derive(Debug, Clone, Copy)]
struct Line {
    coef: [f64; 3],
    source: Source,
}

impl Line {
    fn new(coef: [f64; 3], source: Source) -> Line {
        Line { coef, source }
    }
}

/// A vertex of the polygon being clipped and its outgoing edge, the index of its [`Line`]
/// in [`ClipBuffers::lines`]; sources are attached at the end. The incoming edge of a
/// vertex is the outgoing edge of the previous one.
#[derive(Debug, Clone, Copy)]
struct Corner {
    a: f64,
    b: f64,
    /// Clipping tolerance at this vertex: residuals up to this count as on a line.
    tol: f64,
    line: usize,
    /// Marked by [`ClipBuffers::check`] (for the cutting-plane construction).
    checked: bool,
}

impl Corner {
    fn new(a: f64, b: f64, line: usize) -> Corner {
        Corner {
            a,
            b,
            tol: CLIP_TOL * (1.0 + a.abs() + b.abs()),
            line,
            checked: false,
        }
    }
}

/// Clip the convex polygon `poly` by the last line of `lines` (the clipping half-plane,
/// normalised) into `out`.
fn clip(poly: &[Corner], lines: &[Line], out: &mut Vec<Corner>) {
    out.clear();
    let id = lines.len() - 1;
    let line = &lines[id].coef;
    let residual = |c: &Corner| line[0] * c.a + line[1] * c.b - line[2];
    let Some(first) = poly.first() else {
        return;
    };
    let r_first = residual(first);
    let mut rp = r_first;
    // Whether the last vertex of `out` is an unmerged copy of the previous vertex of `poly`:
    // consecutive vertices of `poly` are never the same point (they were merged when it was
    // built), so the next vertex, if kept, is appended without the comparison of [`push`].
    let mut copied = false;
    for (i, p) in poly.iter().enumerate() {
        let (q, rq) = match poly.get(i + 1) {
            Some(q) => (q, residual(q)),
            None => (first, r_first),
        };
        let p_in = rp <= p.tol;
        let q_in = rq <= q.tol;
        if p_in {
            if copied {
                out.push(*p);
            } else {
                copied = push(out, *p);
            }
        }
        if p_in != q_in {
            let (a, b) = crossing(p, q, rp, rq, &lines[p.line].coef, line);
            // Leaving (p in): the clipping line leaves the new vertex. Entering: the edge
            // p -> q leaves it, and the clipping line arrives (it is the previous outgoing).
            let c = Corner::new(a, b, if p_in { id } else { p.line });
            push(out, c);
            copied = false;
        } else if !p_in {
            copied = false;
        }
        rp = rq;
    }
    // The last vertex may coincide with the first: keep the first (its outgoing edge is
    // the one of positive length).
    if out.len() >= 2 && same_point(&out[0], &out[out.len() - 1]) {
        out.pop();
    }
}

/// Where the clipping line crosses the edge `p -> q` (residuals `rp`, `rq` of opposite
/// status). The intersection of the two lines is exact to round-off even on the huge
/// bounding-box edges, but it is ill-conditioned along the lines when they are nearly
/// parallel; a point off the segment is then replaced by interpolation along the segment,
/// which always stays on it (so the polygon stays convex).
fn crossing(
    p: &Corner,
    q: &Corner,
    rp: f64,
    rq: f64,
    p_line: &[f64; 3],
    line: &[f64; 3],
) -> (f64, f64) {
    let (ea, eb) = (q.a - p.a, q.b - p.b);
    let len2 = ea * ea + eb * eb;
    if let Some((a, b)) = intersect(p_line, line) {
        // On the segment (parameter t in [-slack, 1 + slack]), without dividing by len2.
        let along = (a - p.a) * ea + (b - p.b) * eb;
        let on_segment = if len2 > 0.0 {
            along >= -SEGMENT_SLACK * len2 && along <= (1.0 + SEGMENT_SLACK) * len2
        } else {
            true
        };
        if on_segment {
            return (a, b);
        }
    }
    let t = if rp == rq {
        0.5
    } else {
        (rp / (rp - rq)).clamp(0.0, 1.0)
    };
    (p.a + t * ea, p.b + t * eb)
}

/// Lines whose unit normals have a cross product below this are treated as parallel.
const PARALLEL_DET: f64 = 1.0e-13;

/// Relative slack of the segment parameter within which the intersection of two lines
/// counts as on the segment between two corners.
const SEGMENT_SLACK: f64 = 1.0e-9;

/// Intersection of two lines `alpha a + beta b = gamma` with unit normals (Cramer's rule and
/// one step of iterative refinement), `None` if they are (nearly) parallel
/// ([`PARALLEL_DET`]).
///
/// Cramer's rule alone leaves residuals up to `eps |gamma| / |det|` on the lines when they
/// are nearly parallel (`1e-9` at an angle of `1e-7`), which moves the vertex off both
/// constraints by as much; the refinement solves for the correction from the residuals of
/// the first solution and brings them down to round-off of the residual itself.
fn intersect(l1: &[f64; 3], l2: &[f64; 3]) -> Option<(f64, f64)> {
    let det = l1[0] * l2[1] - l1[1] * l2[0];
    if det.abs() <= PARALLEL_DET {
        return None;
    }
    let inv = 1.0 / det;
    let solve = |g1: f64, g2: f64| {
        (
            (g1 * l2[1] - l1[1] * g2) * inv,
            (l1[0] * g2 - g1 * l2[0]) * inv,
        )
    };
    let (a, b) = solve(l1[2], l2[2]);
    let (da, db) = solve(
        l1[2] - (l1[0] * a + l1[1] * b),
        l2[2] - (l2[0] * a + l2[1] * b),
    );
    Some((a + da, b + db))
}

/// Append `c`, merging it with the previous vertex when they coincide (the merged vertex
/// keeps the later outgoing edge). Returns whether `c` was appended.
fn push(out: &mut Vec<Corner>, c: Corner) -> bool {
    if let Some(last) = out.last_mut() {
        if same_point(last, &c) {
            last.line = c.line;
            return false;
        }
    }
    out.push(c);
    true
}

/// Whether `p` and `q` coincide to [`CLIP_TOL`] relative to their largest coordinates.
///
/// The larger coordinate is taken by a comparison rather than `f64::max`: the two differ
/// only when one is NaN, and then a difference compared below is NaN too, so that the points
/// are never the same either way.
fn same_point(p: &Corner, q: &Corner) -> bool {
    let larger = |x: f64, y: f64| if x > y { x } else { y };
    let scale = 1.0 + larger(p.a.abs(), q.a.abs()) + larger(p.b.abs(), q.b.abs());
    (p.a - q.a).abs() <= CLIP_TOL * scale && (p.b - q.b).abs() <= CLIP_TOL * scale
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::test_support::{upper as row, Lcg, BOUNDS};

    #[test]
    fn triangle_top_and_slice() {
        // b <= 2 - a, b <= 2 + a, b >= 0: top at (0, 2); slice at b = 1 is [-1, 1].
        let r = Region::from_half_planes(&[row(1.0, 1.0, 2.0, 0), row(-1.0, 1.0, 2.0, 1)], BOUNDS);
        assert_eq!(r.vertices().len(), 3);
        assert!((r.b_max().unwrap() - 2.0).abs() < 1e-12);
        assert!(r.a_at_b_max().unwrap().abs() < 1e-12);
        let s = r.slice(1.0).unwrap();
        assert!((s.a_min + 1.0).abs() < 1e-12 && (s.a_max - 1.0).abs() < 1e-12);
        assert_eq!(
            s.at_max,
            Source::Row(Limit {
                row: 0,
                bound: Bound::Upper
            })
        );
        assert_eq!(
            s.at_min,
            Source::Row(Limit {
                row: 1,
                bound: Bound::Upper
            })
        );
        assert!(r.contains(0.0, 1.0, 0.0));
        assert!(!r.contains(0.0, 2.5, 1e-9));
        assert!(!r.touches_box());
    }

    #[test]
    fn infeasible_rows_give_empty() {
        let r = Region::from_half_planes(&[row(0.0, 1.0, -1.0, 0)], BOUNDS);
        assert!(r.is_empty());
        assert!(r.b_max().is_none() && r.slice(0.0).is_none());
        let degenerate = Region::from_half_planes(&[row(0.0, 0.0, -1.0, 0)], BOUNDS);
        assert!(degenerate.is_empty());
        let harmless =
            Region::from_half_planes(&[row(0.0, 0.0, 1.0, 0), row(0.0, 1.0, 3.0, 1)], BOUNDS);
        assert!((harmless.b_max().unwrap() - 3.0).abs() < 1e-12);
        assert!(harmless.touches_box());
    }

    #[test]
    fn duplicate_and_parallel_rows() {
        let hps = [
            row(1.0, 1.0, 2.0, 0),
            row(1.0, 1.0, 2.0, 1),
            row(2.0, 2.0, 4.0 + 1e-15, 2),
            row(-1.0, 1.0, 2.0, 3),
            row(-1.0, 1.0, 5.0, 4),
        ];
        let r = Region::from_half_planes(&hps, BOUNDS);
        assert_eq!(r.vertices().len(), 3);
        assert!((r.b_max().unwrap() - 2.0).abs() < 1e-12);
    }

    /// The range of `b` over the region `|a| <= 1` (no limit on `b`: the box's top edge at
    /// `1e6`) cut by the strip `-e <= 2 d a + b <= e`, and of `2 d a + b` over it cut by
    /// `b = w`: closed forms `[0, 2 d + e]` and `[w - 2 d, w + 2 d]`, to round-off although
    /// the box edges are `1e6` long.
    #[test]
    fn extent_on_the_long_box_edges_is_exact() {
        let r = Region::from_half_planes(
            &[
                row(1.0, 0.0, 1.0, 0),
                HalfPlane {
                    alpha: -1.0,
                    beta: 0.0,
                    gamma: 1.0,
                    source: Source::Row(Limit {
                        row: 0,
                        bound: Bound::Lower,
                    }),
                },
            ],
            BOUNDS,
        );
        assert!(r.touches_box());
        let strip = |d: f64, (lo, hi): (f64, f64), src| {
            [
                HalfPlane {
                    alpha: d,
                    beta: 1.0,
                    gamma: hi,
                    source: src,
                },
                HalfPlane {
                    alpha: -d,
                    beta: -1.0,
                    gamma: -lo,
                    source: src,
                },
            ]
        };
        for d in [1e-2, 1e-3, 1e-4, 1e-5] {
            let e = 1e-12;
            let (lo, hi) = r
                .extent(
                    &strip(2.0 * d, (-e, e), Source::NonNegativeSpeed),
                    (0.0, 1.0),
                )
                .unwrap();
            assert!(
                lo.abs() <= 1e-15 && (hi - (2.0 * d + e)).abs() <= 1e-15 * hi,
                "{lo} {hi}"
            );
            let w = 3.0 * d;
            let (lo, hi) = r
                .extent(
                    &strip(0.0, (w, w), Source::NonNegativeSpeed),
                    (2.0 * d, 1.0),
                )
                .unwrap();
            assert!((lo - d).abs() <= 1e-15 * w && (hi - 5.0 * d).abs() <= 1e-15 * w);
        }
        let above = [row(0.0, -1.0, -2.0e6, 0)];
        assert!(r.extent(&above, (0.0, 1.0)).is_none());
        assert!(Region::empty().extent(&[], (0.0, 1.0)).is_none());
    }

    #[test]
    fn band_with_positive_lower_boundary() {
        // 1 <= b <= 3 - |a|: b_min = 1.
        let lower = HalfPlane {
            alpha: 0.0,
            beta: -1.0,
            gamma: -1.0,
            source: Source::Row(Limit {
                row: 2,
                bound: Bound::Lower,
            }),
        };
        let r = Region::from_half_planes(
            &[row(1.0, 1.0, 3.0, 0), row(-1.0, 1.0, 3.0, 1), lower],
            BOUNDS,
        );
        assert!((r.b_min().unwrap() - 1.0).abs() < 1e-12);
        assert!(r.slice(0.5).is_none());
        let s = r.slice(1.0).unwrap();
        assert!((s.a_max - 2.0).abs() < 1e-12 && (s.a_min + 2.0).abs() < 1e-12);
        assert_eq!(r.bottom().unwrap().b, 1.0);
    }

    /// The range of `b` kept with a region, and the queries that read it, against scans of
    /// the vertices (plain comparisons, no `f64::max`), on random regions of 0 to 12
    /// half-planes: `b_max`/`b_min` bit for bit, `slice` defined exactly between them (to
    /// its tolerance), and regions equal to themselves rebuilt from their vertices.
    #[test]
    fn b_range_matches_a_scan_of_the_vertices() {
        let mut rng = Lcg(11);
        let mut non_empty = 0;
        for case in 0..3000 {
            let hps: Vec<HalfPlane> = (0..case % 13)
                .map(|i| row(rng.next(), rng.next(), 0.5 + rng.next(), i))
                .collect();
            let r = Region::from_half_planes(&hps, BOUNDS);
            let bs = r.vertices().iter().map(|v| v.b);
            let hi = bs.clone().fold(None, |m: Option<f64>, b| match m {
                Some(m) if m >= b => Some(m),
                _ => Some(b),
            });
            let lo = bs.fold(None, |m: Option<f64>, b| match m {
                Some(m) if m <= b => Some(m),
                _ => Some(b),
            });
            assert_eq!(r.b_max().map(f64::to_bits), hi.map(f64::to_bits));
            assert_eq!(r.b_min().map(f64::to_bits), lo.map(f64::to_bits));
            assert_eq!(Region::from_vertices(r.vertices().to_vec()), r);
            assert_eq!(
                format!("{r:?}"),
                format!("Region {{ vertices: {:?} }}", r.vertices())
            );
            let (Some(lo), Some(hi)) = (lo, hi) else {
                assert!(r.is_empty() && r.slice(0.0).is_none());
                continue;
            };
            non_empty += 1;
            let tol = |b: f64| CLIP_TOL * (1.0 + b.abs());
            for b in [lo, hi, 0.5 * (lo + hi)] {
                assert!(r.slice(b).is_some(), "{b} in [{lo}, {hi}]");
            }
            for b in [lo - 4.0 * tol(lo), hi + 4.0 * tol(hi)] {
                assert!(r.slice(b).is_none(), "{b} outside [{lo}, {hi}]");
            }
        }
        assert!(non_empty > 1500, "only {non_empty} non-empty regions");
    }

    /// `add_violated` against `add` (with its redundancy test), bit for bit, on random
    /// polygons cut by random half-planes that one of their vertices violates (the
    /// precondition of `add_violated`), some of them barely, some with a degenerate normal.
    #[test]
    fn add_violated_is_add_for_a_violated_half_plane() {
        let mut rng = Lcg(17);
        let (mut cuts, mut empty) = (0, 0);
        let vertex_bits = |r: &Region| -> Vec<(u64, u64, Source, Source)> {
            r.vertices()
                .iter()
                .map(|v| (v.a.to_bits(), v.b.to_bits(), v.incoming, v.outgoing))
                .collect()
        };
        for case in 0..4000 {
            let mut with_test = ClipBuffers::default();
            let mut without = ClipBuffers::default();
            with_test.reset(BOUNDS);
            without.reset(BOUNDS);
            for i in 0..case % 6 {
                let hp = row(rng.next(), rng.next(), 1.0 + rng.next(), i);
                assert_eq!(with_test.add(&hp), without.add(&hp));
            }
            let n = with_test.poly.len();
            if n == 0 {
                continue;
            }
            let c = with_test.poly[(case / 6) % n];
            let (alpha, beta) = if case % 50 == 0 {
                (1e-16, 0.0)
            } else {
                (rng.next(), rng.next())
            };
            // Through the vertex, then moved so that it is violated by more than its
            // tolerance (by a factor between 1 and 1e6).
            let depth = c.tol * 10f64.powf(3.0 * (1.0 + rng.next()));
            let norm = (alpha * alpha + beta * beta).sqrt();
            let hp = row(alpha, beta, alpha * c.a + beta * c.b - depth * norm, 9);
            let violated = hp.residual(c.a, c.b) > c.tol * hp.normal_length();
            if !violated {
                continue;
            }
            let outcome = with_test.add(&hp);
            assert_eq!(outcome, without.add_violated(&hp), "case {case}");
            assert_eq!(
                vertex_bits(&with_test.region()),
                vertex_bits(&without.region())
            );
            match outcome {
                Clip::Cut => cuts += 1,
                Clip::Empty => empty += 1,
                Clip::Unchanged => {}
            }
        }
        assert!(cuts > 2000 && empty > 10, "{cuts} cuts, {empty} empty");
    }

    /// `same_point` against its definition with `f64::max`, on coordinates that include
    /// NaN, infinities and signed zeros (where a comparison and `f64::max` differ).
    #[test]
    fn same_point_agrees_with_its_definition() {
        let reference = |p: &Corner, q: &Corner| {
            let scale = 1.0 + p.a.abs().max(q.a.abs()) + p.b.abs().max(q.b.abs());
            (p.a - q.a).abs() <= CLIP_TOL * scale && (p.b - q.b).abs() <= CLIP_TOL * scale
        };
        let special = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            1.0 + 1e-13,
            -2.0,
        ];
        let mut rng = Lcg(3);
        let mut pick = || {
            let u = rng.next();
            if u < 0.0 {
                special[((u + 1.0) * 8.0) as usize % 8]
            } else {
                u
            }
        };
        let (mut same, mut differ) = (0, 0);
        for _ in 0..20000 {
            let p = Corner::new(pick(), pick(), 0);
            let q = Corner::new(pick(), pick(), 0);
            let expected = reference(&p, &q);
            assert_eq!(same_point(&p, &q), expected, "{p:?} {q:?}");
            if expected {
                same += 1;
            } else {
                differ += 1;
            }
        }
        assert!(same > 100 && differ > 100, "{same} {differ}");
    }

    /// Two lines at an angle of `1e-8 .. 1e-5` through a point of the biped's scales
    /// (`|a| <= 40`, `b <= 60`): the vertex lies on both to round-off of the residual
    /// (`1e-14` of the scale), where Cramer's rule alone leaves `eps |gamma| / angle`
    /// (wide5692 of docs/robustness.md: `6e-10` at an angle of `2e-7`, a friction cone
    /// broken by `2e-4` of the weight at `mu = 1854`).
    #[test]
    fn nearly_parallel_lines_meet_on_both() {
        let mut rng = Lcg(7);
        let mut worst = 0.0_f64;
        for _ in 0..2000 {
            let (a0, b0) = (40.0 * rng.next(), 30.0 * (1.0 + rng.next()));
            let phi = std::f64::consts::PI * rng.next();
            let angle = 10f64.powf(-8.0 + 1.5 * (1.0 + rng.next()));
            let line = |phi: f64| {
                let (sin, cos) = phi.sin_cos();
                [cos, sin, cos * a0 + sin * b0]
            };
            let (l1, l2) = (line(phi), line(phi + angle));
            let (a, b) = intersect(&l1, &l2).unwrap();
            let scale = 1.0 + a.abs() + b.abs();
            for l in [l1, l2] {
                worst = worst.max((l[0] * a + l[1] * b - l[2]).abs() / scale);
            }
        }
        assert!(worst <= 1e-14, "{worst:e}");
    }
}
