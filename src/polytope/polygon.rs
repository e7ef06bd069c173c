//! The planar kernel: exact convex polygons as vertex lists, with no LP.
//!
//! This is the one polygon kernel of pwac. The abstraction's planar backend
//! (`abstraction/planar.rs`), the input-set helper (`abstraction/input.rs`), the synthesis'
//! grid classes and the engine's own 2-D row sets (`polytope/planar.rs`) all work on the
//! polygons and the vertex-list helpers defined here.
//!
//! A [`Polygon`] is a bounded convex polygon kept as its vertices in counter-clockwise order,
//! without repeated or collinear vertices. Everything the abstraction needs in 2-D is exact
//! vertex arithmetic: intersection with half-planes (one clip core, Sutherland–Hodgman on a
//! convex polygon, behind the tolerant [`Polygon::clip`] and the exact two-sided cut
//! [`split_line`] of the union volume), Minkowski sums (the hull of pairwise vertex sums),
//! affine images, the H-representation from the edges, one area formula ([`shoelace`] about a
//! reference point: the origin for [`Polygon::area`], the first vertex for [`area_of`];
//! [`area_centroid_of`] with the centroid), perimeters, bounding boxes,
//! and one exact Chebyshev-ball search ([`chebyshev_ball`]) for the planar backend's inradius
//! and the engine's 2-D Chebyshev ball.
//!
//! **Full-dimensionality** has one rule: a polygon counts iff it contains a disc of radius
//! greater than `tol = FULLDIM_TOL × scale` ([`crate::polytope::FULLDIM_TOL`], docs/semantics.md),
//! decided by the sandwich `area / perimeter <= r <= 2 area / perimeter` that holds for every
//! convex set ([`inradius_bracket`], shared with the engine's `ops::full_dim`), and by the
//! exact inradius only when the sandwich cannot decide ([`Polygon::is_full_dim`]). The caller
//! passes the scale: the abstraction passes the system's (the largest coordinate of X's box);
//! the engine's standalone row sets have no system and measure themselves (`polytope/ops.rs`:
//! the extent `‖c‖∞ + r` of their Chebyshev ball).

use super::halfspace::{HalfPlane, HalfSpace};
pub use super::linalg::line_meet;
use super::linalg::solve;
use super::{Polytope, Result};

/// Relative tolerance under which a vertex counts as lying on a clipping line, and two
/// vertices as one (scaled by the problem's scale).
pub const PLANAR_EPS: f64 = 1e-12;

/// Two boundary lines are parallel (no vertex) when the determinant of their normals is at
/// most this fraction of the product of the normals' lengths.
pub const PARALLEL_REL: f64 = 1e-14;

/// Relative slack with which a candidate inscribed disc must satisfy every row.
pub const INRADIUS_SLACK: f64 = 1e-12;

/// A point of the plane.
pub type P2 = [f64; 2];

/// A bounded convex polygon, vertices counter-clockwise (possibly degenerate: fewer than three
/// vertices, or zero area, after a clip; such polygons are not full-dimensional).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    /// Vertices in counter-clockwise order.
    pub v: Vec<P2>,
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(o: P2, a: P2, b: P2) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}

/// The convex hull of points (Andrew's monotone chain), counter-clockwise, with repeated and
/// collinear points (within the absolute tolerance `eps`) dropped. The chain itself uses the
/// exact orientation sign, because a tolerance inside the chain can drop a true vertex when
/// nearly vertical points arrive in an order decided by rounding noise; the tolerance is
/// applied afterwards, on the finished convex polygon.
pub fn hull(mut pts: Vec<P2>, eps: f64) -> Vec<P2> {
    // The chain needs the points in lexicographic order *by value*; `total_cmp` alone puts
    // `-0.0` before `0.0`, so `(-0, 10)` would sort before `(0, 5)` and the chain would start
    // at the wrong point and lose a vertex (a mode whose domain repeats a bound of X, such as
    // `x1 >= 0` read as `-x1 <= -0`, vanished that way). Adding `0.0` turns `-0.0` into `0.0`.
    for p in &mut pts {
        *p = [p[0] + 0.0, p[1] + 0.0];
    }
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return Polygon { v: pts }.cleaned(eps).v;
    }
    let mut lower: Vec<P2> = Vec::with_capacity(pts.len());
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<P2> = Vec::with_capacity(pts.len());
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    Polygon { v: lower }.cleaned(eps).v
}

/// True when `a` lies (within `eps`) on the segment `o–b` between its neighbours, so that
/// dropping it keeps the hull: its height over the chord is at most `eps` *and* it projects
/// inside the chord. The second condition matters for flat point sets (the image of a cell
/// under a rank-1 map): there every vertex has a tiny height over the chord of its neighbours,
/// and dropping an end point of the segment shrank the image and made input sets too small.
fn turn(o: P2, a: P2, b: P2, eps: f64) -> bool {
    let c = cross(o, a, b);
    let ob = sub(b, o);
    let base2 = ob[0] * ob[0] + ob[1] * ob[1];
    let base = base2.sqrt().max(f64::MIN_POSITIVE);
    if c / base > eps {
        return false;
    }
    let oa = sub(a, o);
    let t = (oa[0] * ob[0] + oa[1] * ob[1]) / base2.max(f64::MIN_POSITIVE);
    let slack = eps / base;
    (-slack..=1.0 + slack).contains(&t)
}

impl Polygon {
    /// The box `[lo, hi]`.
    pub fn from_box(lo: P2, hi: P2) -> Polygon {
        Polygon {
            v: vec![lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]],
        }
    }

    /// The polygon `{x : a_k · x <= b_k}` of bounded rows, by enumerating the intersections
    /// of pairs of boundary lines (exact; no clipping of a large box). `None` when the set is
    /// unbounded or has fewer than three vertices.
    ///
    /// Why the engine's `planar::planar` (clip a large square, each edge with its row)
    /// does not serve the callers of this one (the planar backend's X and mode domains, the
    /// input set U, `abstraction::vertices_of`): those callers want the vertices of the rows as
    /// given, at *their* tolerance `eps` (the system's scale), and no edge rows; `planar` works on
    /// rows normalised to unit normals at the row set's own scale (its square, its merge and
    /// refinement tolerances), so its vertices differ in the last bits and every cell of the
    /// planar backend, hence its outputs, would move. What both need is shared: the vertex as
    /// the meet of two lines ([`line_meet`]) and the hull ([`hull`]).
    pub fn from_rows(rows: &[HalfPlane], eps: f64) -> Option<Polygon> {
        let mut pts = Vec::new();
        for i in 0..rows.len() {
            for j in i + 1..rows.len() {
                let (a, b) = (rows[i].a, rows[j].a);
                let parallel = PARALLEL_REL * (norm(a) * norm(b)).max(f64::MIN_POSITIVE);
                let Some(x) = line_meet(rows[i], rows[j], parallel) else {
                    continue;
                };
                let ok = rows
                    .iter()
                    .all(|h| h.a[0] * x[0] + h.a[1] * x[1] - h.b <= eps * norm(h.a).max(1.0));
                if ok {
                    pts.push(x);
                }
            }
        }
        let v = hull(pts, eps);
        let poly = Polygon { v };
        // A bounded set is the hull of its vertices; check the hull satisfies nothing more than
        // the rows by testing that each row is attained or slack, and that the hull is closed
        // (an unbounded set would show an edge whose line is not one of the rows).
        if poly.v.len() < 3 || !poly.edges_on_rows(rows, eps) {
            return None;
        }
        Some(poly)
    }

    /// [`Polygon::from_rows`] on the rows of a 2-D polytope as stored (the polytope's
    /// [`Polytope::half_planes`]): the one construction of a polygon from an H-polytope.
    pub fn of_polytope(p: &Polytope, eps: f64) -> Option<Polygon> {
        Polygon::from_rows(&p.half_planes(), eps)
    }

    /// Every edge of the polygon lies on one of the rows' boundary lines (true for the hull of
    /// the vertices of a bounded polyhedron; false when the rows leave a direction open).
    fn edges_on_rows(&self, rows: &[HalfPlane], eps: f64) -> bool {
        let n = self.v.len();
        (0..n).all(|i| {
            let p = self.v[i];
            let q = self.v[(i + 1) % n];
            rows.iter().any(|&HalfSpace { a: r, b: c }| {
                let s = norm(r).max(f64::MIN_POSITIVE);
                ((r[0] * p[0] + r[1] * p[1] - c) / s).abs() <= eps * 1e3
                    && ((r[0] * q[0] + r[1] * q[1] - c) / s).abs() <= eps * 1e3
            })
        })
    }

    /// `self ∩ {x : a · x <= b}`; `eps` is the absolute on-the-line tolerance (on the signed
    /// distances, `a` need not be a unit normal).
    pub fn clip(&self, a: P2, b: f64, eps: f64) -> Polygon {
        if self.v.is_empty() {
            return self.clone();
        }
        let s = norm(a);
        if s == 0.0 {
            return if b >= -eps {
                self.clone()
            } else {
                Polygon { v: vec![] }
            };
        }
        let d = distances(&self.v, a, b, s);
        if d.iter().all(|&x| x <= eps) {
            return self.clone();
        }
        if d.iter().all(|&x| x >= -eps) {
            // At most an edge touches the line: nothing of volume remains.
            let v = self
                .v
                .iter()
                .zip(&d)
                .filter(|(_, &x)| x <= eps)
                .map(|(p, _)| *p)
                .collect();
            return Polygon { v };
        }
        let mut out = Vec::with_capacity(self.v.len() + 2);
        cut(&self.v, &d, eps, &mut out, None);
        Polygon { v: out }.cleaned(eps)
    }

    /// The same polygon without repeated or collinear vertices.
    pub fn cleaned(mut self, eps: f64) -> Polygon {
        // Repeated vertices (cyclically).
        let mut v: Vec<P2> = Vec::with_capacity(self.v.len());
        for p in self.v.drain(..) {
            if let Some(l) = v.last() {
                if (l[0] - p[0]).abs() <= eps && (l[1] - p[1]).abs() <= eps {
                    continue;
                }
            }
            v.push(p);
        }
        while v.len() > 1 {
            let (f, l) = (v[0], v[v.len() - 1]);
            if (l[0] - f[0]).abs() <= eps && (l[1] - f[1]).abs() <= eps {
                v.pop();
            } else {
                break;
            }
        }
        // Collinear vertices: drop a vertex whose height over its neighbours' chord is tiny.
        let mut changed = true;
        while changed && v.len() >= 3 {
            changed = false;
            let n = v.len();
            for i in 0..n {
                let (o, a, b) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
                if turn(o, a, b, eps) {
                    v.remove(i);
                    changed = true;
                    break;
                }
            }
        }
        Polygon { v }
    }

    /// Signed area (positive for counter-clockwise vertices): [`shoelace`] about the origin.
    /// The planar backend's volumes are these numbers (about the origin, not [`area_of`]'s
    /// first vertex: the two round differently, and the emitted cell volumes keep theirs).
    pub fn area(&self) -> f64 {
        shoelace(&self.v, [0.0, 0.0])
    }

    /// Perimeter.
    pub fn perimeter(&self) -> f64 {
        perimeter_of(&self.v)
    }

    /// Does the polygon contain a disc of radius greater than `tol`? Decided by the sandwich
    /// [`inradius_bracket`], and exactly by [`Polygon::inradius`] in between.
    pub fn is_full_dim(&self, tol: f64) -> bool {
        inradius_bracket(2, self.area(), self.perimeter(), tol, tol)
            .unwrap_or_else(|| self.inradius() > tol)
    }

    /// The exact inradius (Chebyshev radius): [`chebyshev_ball`] on the polygon's own edge rows,
    /// each allowed the relative slack [`INRADIUS_SLACK`]; 0 when no disc fits.
    pub fn inradius(&self) -> f64 {
        chebyshev_ball(&self.rows(), |b| INRADIUS_SLACK * (1.0 + b.abs())).map_or(0.0, |(_, r)| r)
    }

    /// The edges as rows `a · x <= b` with unit outward normals, in vertex order.
    pub fn rows(&self) -> Vec<HalfPlane> {
        let n = self.v.len();
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let (p, q) = (self.v[i], self.v[(i + 1) % n]);
            let d = sub(q, p);
            let l = norm(d);
            if l == 0.0 {
                continue;
            }
            let a = [d[1] / l, -d[0] / l];
            out.push(HalfSpace::new(a, a[0] * p[0] + a[1] * p[1]));
        }
        out
    }

    /// The axis-aligned bounding box `(lo, hi)`.
    pub fn bbox(&self) -> (P2, P2) {
        bbox_of(&self.v)
    }

    /// Diameter in the infinity norm (the longest side of the bounding box).
    pub fn diam_inf(&self) -> f64 {
        let (lo, hi) = self.bbox();
        (hi[0] - lo[0]).max(hi[1] - lo[1]).max(0.0)
    }

    /// Diameter in the Euclidean norm (the largest distance between two vertices).
    pub fn diam_euclid(&self) -> f64 {
        let mut d = 0.0f64;
        for (i, p) in self.v.iter().enumerate() {
            for q in &self.v[i + 1..] {
                d = d.max(norm(sub(*p, *q)));
            }
        }
        d
    }

    /// `{M x + t : x ∈ self}` as a point set (hull; may be degenerate when `M` is singular).
    pub fn image(&self, m: [[f64; 2]; 2], t: P2, eps: f64) -> Vec<P2> {
        let pts = self
            .v
            .iter()
            .map(|p| {
                [
                    m[0][0] * p[0] + m[0][1] * p[1] + t[0],
                    m[1][0] * p[0] + m[1][1] * p[1] + t[1],
                ]
            })
            .collect();
        hull(pts, eps)
    }

    /// The vertex list rotated to start at its smallest vertex on the grid `q` (lexicographic
    /// in `(x1, x2)`), so that equal polygons give equal lists.
    pub fn canonical(&self, q: f64) -> Polygon {
        let n = self.v.len();
        if n == 0 {
            return self.clone();
        }
        let keyed: Vec<(i64, i64)> = self
            .v
            .iter()
            .map(|p| (quant(p[0], q), quant(p[1], q)))
            .collect();
        let start = (0..n).min_by_key(|&i| keyed[i]).unwrap_or(0);
        let mut v = Vec::with_capacity(n);
        for i in 0..n {
            v.push(self.v[(start + i) % n]);
        }
        Polygon { v }
    }

    /// A hashable key of the (canonical) polygon: its vertices on the grid `q`.
    pub fn key(&self, q: f64) -> Vec<i64> {
        let c = self.canonical(q);
        c.v.iter()
            .flat_map(|p| [quant(p[0], q), quant(p[1], q)])
            .collect()
    }
}

/// `x` on the grid of step `q`.
pub fn quant(x: f64, q: f64) -> i64 {
    (x / q).round() as i64
}

/// The inradius sandwich of a bounded convex set of dimension `n` with volume `content` and
/// boundary measure `boundary` (area and perimeter in 2-D, volume and surface area in 3-D):
/// `content / boundary <= r <= n · content / boundary` (the upper bound because the cones from
/// an inscribed centre over the facets have heights at least `r`, the lower one because the
/// inner parallel sets have boundary at most `boundary`). For a threshold known to lie in
/// `[lo, hi]` it decides `r > threshold`: `Some(false)` without content or when
/// `n · content / boundary <= lo`, `Some(true)` when `content / boundary > hi`, `None` when only
/// the exact radius can tell. The one full-dimensionality bracket: [`Polygon::is_full_dim`]
/// (threshold known, `lo = hi`) and the engine's `ops::full_dim` in 2-D and 3-D (threshold
/// scaled by the unknown Chebyshev centre, bracketed by the set's box) use it.
pub fn inradius_bracket(n: usize, content: f64, boundary: f64, lo: f64, hi: f64) -> Option<bool> {
    if content <= 0.0 || boundary <= 0.0 || n as f64 * content / boundary <= lo {
        return Some(false);
    }
    if content / boundary > hi {
        return Some(true);
    }
    None
}

/// The exact Chebyshev ball `(centre, radius)` of the rows `a_k · x <= b_k` (unit normals
/// `a_k`): the largest of the discs tangent to three of the rows' lines that satisfies every
/// row within `slack(b_k)` (the LP in `(x, y, r)` has an optimal vertex where three rows are
/// tight, so trying the `C(m, 3)` triples is exact). `None` when no such disc has a positive
/// radius. What the callers differ in is what they pass: [`Polygon::inradius`] its own edge
/// rows with a relative slack, the engine's `EdgePolygon::chebyshev` the original rows
/// carrying an edge with `FEAS_TOL` × scale.
pub fn chebyshev_ball(rows: &[HalfPlane], slack: impl Fn(f64) -> f64) -> Option<(P2, f64)> {
    let m = rows.len();
    let mut best: Option<(P2, f64)> = None;
    let mut best_r = 0.0;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let (p, q, t) = (rows[i], rows[j], rows[k]);
                // a_t · c + r = b_t for the three rows
                let mut a = [
                    p.a[0], p.a[1], 1.0, q.a[0], q.a[1], 1.0, t.a[0], t.a[1], 1.0,
                ];
                let mut rhs = [p.b, q.b, t.b];
                if solve(3, &mut a, &mut rhs).is_none() {
                    continue;
                }
                let (c, r) = ([rhs[0], rhs[1]], rhs[2]);
                if r <= best_r {
                    continue;
                }
                if rows
                    .iter()
                    .all(|h| h.a[0] * c[0] + h.a[1] * c[1] + r <= h.b + slack(h.b))
                {
                    best = Some((c, r));
                    best_r = r;
                }
            }
        }
    }
    best
}

/// Minkowski sum of two point sets' hulls: the hull of the pairwise sums.
pub fn minkowski(a: &[P2], b: &[P2], eps: f64) -> Vec<P2> {
    let mut pts = Vec::with_capacity(a.len() * b.len());
    for p in a {
        for q in b {
            pts.push([p[0] + q[0], p[1] + q[1]]);
        }
    }
    hull(pts, eps)
}

/// Normal angles above `-ANGLE_WRAP_TOL` count as non-negative, so that a normal along `+x1`
/// computed with a rounding error still sorts first in [`polygon_polytope`].
pub const ANGLE_WRAP_TOL: f64 = 1e-12;

/// The canonical H-representation of a full-dimensional polygon: one row per edge, scaled
/// so that the largest coefficient has magnitude 1, sorted by the angle of the outward normal
/// from the direction of `+x1` counter-clockwise (so a box reads `x1 <= hi`, `x2 <= hi`,
/// `-x1 <= -lo`, `-x2 <= -lo`).
pub fn polygon_polytope(p: &Polygon) -> Result<Polytope> {
    let mut rows: Vec<(f64, HalfSpace)> = p
        .rows()
        .into_iter()
        .map(|HalfSpace { a, b }| {
            let s = a[0].abs().max(a[1].abs());
            let mut ang = a[1].atan2(a[0]);
            if ang < -ANGLE_WRAP_TOL {
                ang += std::f64::consts::TAU;
            }
            (ang, HalfSpace::new(vec![a[0] / s, a[1] / s], b / s))
        })
        .collect();
    rows.sort_by(|x, y| x.0.total_cmp(&y.0));
    let rows: Vec<HalfSpace> = rows.into_iter().map(|(_, r)| r).collect();
    Polytope::from_rows(2, &rows)
}

/// The axis-aligned bounding box `(lo, hi)` of a vertex list (`±∞` when it is empty).
pub fn bbox_of(v: &[P2]) -> (P2, P2) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in v {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo, hi)
}

/// The perimeter of a closed vertex list.
pub fn perimeter_of(v: &[P2]) -> f64 {
    let n = v.len();
    (0..n).map(|i| norm(sub(v[(i + 1) % n], v[i]))).sum()
}

/// The one area formula in 2-D: the signed area (positive for counter-clockwise vertices) of a
/// closed vertex list by the shoelace about the reference point `o`, `½ Σ (p_i − o) × (p_{i+1} − o)`
/// (0 for fewer than three vertices). The reference only changes the round-off, which grows with
/// the vertices' distance from it: [`Polygon::area`] takes the origin (`p − 0` is exact, so this
/// is the plain shoelace), [`area_of`] the first vertex (whose two edge terms are exact zeros, so
/// this is the fan from it).
pub fn shoelace(v: &[P2], o: P2) -> f64 {
    let n = v.len();
    if n < 3 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let (p, q) = (v[i], v[(i + 1) % n]);
        s += (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
    }
    0.5 * s
}

/// The area of a counter-clockwise vertex list by the fan from its first vertex ([`shoelace`]
/// about `v[0]`), clamped at 0. Its round-off does not grow with the distance from the origin;
/// the engine's volumes, its 2-D full-dimensionality bracket and the union volume use it.
pub fn area_of(v: &[P2]) -> f64 {
    match v.first() {
        Some(&o) => shoelace(v, o).max(0.0),
        None => 0.0,
    }
}

/// Area and centroid of a counter-clockwise vertex list by the same fan as [`area_of`] (each
/// triangle's centroid weighted by its area); `(0, None)` without positive area.
pub fn area_centroid_of(v: &[P2]) -> (f64, Option<P2>) {
    let n = v.len();
    if n < 3 {
        return (0.0, None);
    }
    let o = v[0];
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for w in v[1..].windows(2) {
        let (p, q) = (w[0], w[1]);
        let t = (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
        a += t;
        cx += t * (o[0] + p[0] + q[0]);
        cy += t * (o[1] + p[1] + q[1]);
    }
    if a <= 0.0 {
        return (0.0, None);
    }
    (0.5 * a, Some([cx / (3.0 * a), cy / (3.0 * a)]))
}

/// The signed distances `(a · p - b) / s` of the vertices from the line `a · x = b` (`s = |a|`
/// for Euclidean distances, `1` for the plain slacks: dividing by `1.0` is exact).
fn distances(v: &[P2], a: P2, b: f64, s: f64) -> Vec<f64> {
    v.iter()
        .map(|p| (a[0] * p[0] + a[1] * p[1] - b) / s)
        .collect()
}

/// The halfplane-clip core (Sutherland–Hodgman on a convex vertex list), given the vertices'
/// signed distances `d` from the cutting line: the vertices with `d <= eps` go to `lo` and, when
/// `hi` is asked for, those with `d >= -eps` go there; the crossing point of every edge whose
/// ends lie more than `eps` on opposite sides goes to both. [`Polygon::clip`] uses it with its
/// on-the-line tolerance and one side, [`split_line`] exactly (`eps = 0`) with both.
// Always inlined: the clip's `hi = None` then drops the second side's tests from its hot loop
// (out of line, the shared core cost the planar backend 0.3 % more instructions).
#[inline(always)]
fn cut(v: &[P2], d: &[f64], eps: f64, lo: &mut Vec<P2>, mut hi: Option<&mut Vec<P2>>) {
    let n = v.len();
    for i in 0..n {
        let j = (i + 1) % n;
        let (p, q, dp, dq) = (v[i], v[j], d[i], d[j]);
        if dp <= eps {
            lo.push(p);
        }
        if let Some(h) = hi.as_deref_mut() {
            if dp >= -eps {
                h.push(p);
            }
        }
        if (dp < -eps && dq > eps) || (dp > eps && dq < -eps) {
            let t = dp / (dp - dq);
            let x = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            lo.push(x);
            if let Some(h) = hi.as_deref_mut() {
                h.push(x);
            }
        }
    }
}

/// The parts of a convex vertex list with `a · x <= b` and with `a · x >= b`, exactly (no
/// tolerance, no cleaning: the union volume sums the pieces' areas and needs nothing lost).
pub fn split_line(v: &[P2], a: P2, b: f64) -> (Vec<P2>, Vec<P2>) {
    let s = distances(v, a, b, 1.0);
    if s.iter().all(|x| *x <= 0.0) {
        return (v.to_vec(), Vec::new());
    }
    if s.iter().all(|x| *x >= 0.0) {
        return (Vec::new(), v.to_vec());
    }
    let (mut lo, mut hi) = (
        Vec::with_capacity(v.len() + 1),
        Vec::with_capacity(v.len() + 1),
    );
    cut(v, &s, 0.0, &mut lo, Some(&mut hi));
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: f64 = 1e-12;

    #[test]
    fn clip_box_halves() {
        let b = Polygon::from_box([0.0, 0.0], [2.0, 1.0]);
        let l = b.clip([1.0, 0.0], 1.0, E);
        assert!((l.area() - 1.0).abs() < 1e-12);
        assert_eq!(l.v.len(), 4);
        let none = b.clip([1.0, 0.0], 0.0, E);
        assert!(!none.is_full_dim(1e-7));
        let all = b.clip([1.0, 0.0], 5.0, E);
        assert_eq!(all, b);
    }

    #[test]
    fn inradius_sandwich_agrees_with_exact() {
        // A right triangle with legs 3, 4: inradius (3 + 4 - 5) / 2 = 1.
        let t = Polygon {
            v: vec![[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]],
        };
        assert!((t.inradius() - 1.0).abs() < 1e-12);
        let a = t.area();
        let p = t.perimeter();
        assert!(a / p <= 1.0 + 1e-12 && 1.0 <= 2.0 * a / p + 1e-12);
        assert!(t.is_full_dim(0.99) && !t.is_full_dim(1.01));
    }

    #[test]
    fn from_rows_matches_box_and_detects_unbounded() {
        let rows = [
            HalfSpace::new([1.0, 0.0], 2.0),
            HalfSpace::new([-1.0, 0.0], 1.0),
            HalfSpace::new([0.0, 1.0], 3.0),
            HalfSpace::new([0.0, -1.0], 0.0),
            HalfSpace::new([1.0, 1.0], 10.0),
        ];
        let p = Polygon::from_rows(&rows, E).expect("bounded");
        assert!((p.area() - 9.0).abs() < 1e-12);
        assert_eq!(p.v.len(), 4);
        assert!(Polygon::from_rows(&rows[..3], E).is_none());
    }

    #[test]
    fn minkowski_of_boxes_is_a_box() {
        let a = Polygon::from_box([0.0, 0.0], [1.0, 1.0]);
        let b = Polygon::from_box([-0.5, -0.25], [0.5, 0.25]);
        let s = Polygon {
            v: minkowski(&a.v, &b.v, E),
        };
        assert_eq!(s.v.len(), 4);
        assert!((s.area() - 2.0 * 1.5).abs() < 1e-12);
    }

    #[test]
    fn signed_zeros_do_not_break_the_hull() {
        // The corners of [0, 10] × [5, 10] as the pairwise line intersections of
        // `-x1 <= 0`, `-x1 <= -0`, … produce them: with `-0.0` sorted before `0.0` the chain
        // started at (-0, 10) and returned a triangle.
        let pts = vec![
            [0.0, 5.0],
            [-0.0, 10.0],
            [-0.0, 10.0],
            [10.0, 5.0],
            [0.0, 5.0],
            [10.0, 10.0],
            [0.0, 10.0],
        ];
        let h = hull(pts, E);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!((Polygon { v: h }.area() - 50.0).abs() < 1e-12);
        let rows = [
            HalfSpace::new([-1.0, 0.0], 0.0),
            HalfSpace::new([0.0, -1.0], -5.0),
            HalfSpace::new([1.0, 0.0], 10.0),
            HalfSpace::new([-1.0, 0.0], -0.0),
            HalfSpace::new([0.0, 1.0], 10.0),
            HalfSpace::new([0.0, -1.0], -0.0),
        ];
        let p = Polygon::from_rows(&rows, 10.0 * E).expect("a bounded rectangle");
        assert!((p.area() - 50.0).abs() < 1e-12);
    }

    #[test]
    fn split_line_and_clip_share_the_cut() {
        // The box [0, 2] × [0, 1] cut by x1 + x2 <= 1: a triangle of area 1/2 below, the rest
        // (area 3/2) above; the tolerant clip keeps the same triangle.
        let b = Polygon::from_box([0.0, 0.0], [2.0, 1.0]);
        let (lo, hi) = split_line(&b.v, [1.0, 1.0], 1.0);
        assert!((area_of(&lo) - 0.5).abs() < 1e-15, "{lo:?}");
        assert!((area_of(&hi) - 1.5).abs() < 1e-15, "{hi:?}");
        let c = b.clip([1.0, 1.0], 1.0, E);
        assert_eq!(c.v.len(), 3);
        assert!((c.area() - 0.5).abs() < 1e-15);
        // A polygon on one side is returned whole by both.
        assert_eq!(split_line(&b.v, [1.0, 0.0], 3.0), (b.v.clone(), Vec::new()));
        assert_eq!(b.clip([1.0, 0.0], 3.0, E), b);
    }

    #[test]
    fn area_and_centroid_far_from_the_origin() {
        // The fan from the first vertex keeps a unit square at 1e8 exact; the shoelace about
        // the origin is within its round-off of the products (~1e16, ulp 2).
        let s = Polygon::from_box([1e8, 1e8], [1e8 + 1.0, 1e8 + 1.0]);
        assert_eq!(area_of(&s.v), 1.0);
        assert!((s.area() - 1.0).abs() <= 4.0);
        let (a, c) = area_centroid_of(&s.v);
        assert_eq!(a, 1.0);
        assert_eq!(c, Some([1e8 + 0.5, 1e8 + 0.5]));
        // A triangle's centroid is the mean of its vertices.
        let t = [[0.0, 0.0], [3.0, 0.0], [0.0, 6.0]];
        let (a, c) = area_centroid_of(&t);
        assert!((a - 9.0).abs() < 1e-12);
        let c = c.expect("positive area");
        assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 2.0).abs() < 1e-12);
        assert_eq!(area_centroid_of(&t[..2]), (0.0, None));
    }

    #[test]
    fn chebyshev_ball_and_bracket_of_known_sets() {
        // The box [0, 4] × [0, 2]: radius 1, centre on the line x2 = 1 with 1 <= x1 <= 3.
        let b = Polygon::from_box([0.0, 0.0], [4.0, 2.0]);
        let (c, r) = chebyshev_ball(&b.rows(), |_| 0.0).expect("a disc fits");
        assert!((r - 1.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12);
        assert!((1.0 - 1e-12..=3.0 + 1e-12).contains(&c[0]), "{c:?}");
        // The 3-4-5 triangle: incentre (1, 1), inradius 1.
        let t = Polygon {
            v: vec![[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]],
        };
        let (c, r) = chebyshev_ball(&t.rows(), |_| 1e-12).expect("a disc fits");
        assert!((r - 1.0).abs() < 1e-12);
        assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12);
        // Two parallel strips bound no disc of positive radius by three tangent lines.
        let strip = [
            HalfSpace::new([1.0, 0.0], 1.0),
            HalfSpace::new([-1.0, 0.0], 1.0),
        ];
        assert_eq!(chebyshev_ball(&strip, |_| 0.0), None);
        // The unit square: A/P = 1/4 <= r = 1/2 <= 2A/P = 1/2.
        assert_eq!(inradius_bracket(2, 1.0, 4.0, 0.2, 0.2), Some(true));
        assert_eq!(inradius_bracket(2, 1.0, 4.0, 0.5, 0.5), Some(false));
        assert_eq!(inradius_bracket(2, 1.0, 4.0, 0.3, 0.3), None);
        assert_eq!(inradius_bracket(2, 0.0, 4.0, 0.0, 0.0), Some(false));
    }

    #[test]
    fn key_is_rotation_invariant() {
        let a = Polygon::from_box([0.0, 0.0], [1.0, 1.0]);
        let mut b = a.clone();
        b.v.rotate_left(2);
        assert_eq!(a.key(1e-9), b.key(1e-9));
    }
}
