//! Exact LP-free geometry of row sets in dimensions 1 and 2: the engine's view of the planar
//! kernel (`polygon.rs`).
//!
//! In 1-D a row set is an interval. In 2-D a bounded row set is a convex polygon, computed by
//! clipping a large square (side `2 · CLIP_BOX × scale`) with each halfplane in turn
//! (Sutherland–Hodgman on a convex polygon), remembering for every edge the row it lies on;
//! each vertex is then recomputed as the intersection of its two edge lines, so clipping
//! round-off does not survive. Boundedness is decided first and exactly from the normals (they
//! positively span the plane iff no angular gap between consecutive normals reaches π). If the
//! polygon still touches the square (a very long thin wedge) the polygon is rebuilt as the hull
//! of the vertices found by the edge walk of `enumerate.rs` (in 2-D: each line's feasible
//! interval). From the polygon every question the engine asks is answered exactly: emptiness,
//! bounding box, diameters, area and centroid (the kernel's fan from the first vertex),
//! irredundant rows (those that carry an edge of positive length), and the Chebyshev ball (the
//! kernel's search over the balls tangent to three edge lines — an LP in `(x, y, r)` has an
//! optimal vertex where three constraints are tight, and only edge rows can be tight). Areas,
//! perimeters, bounding boxes, line meets and the Chebyshev-ball search are the kernel's; what
//! stays here is what needs the rows: the edge rows (the row each edge lies on), the clip of the
//! large square that keeps them, and which rows (the original ones carrying an edge) and tolerance
//! the Chebyshev search gets.

use super::halfspace::{HalfPlane, HalfSpace};
use super::linalg::{inf_norm, SING_TOL};
use super::polygon::{self, area_centroid_of, area_of, bbox_of, perimeter_of};
use super::rows::{Rows, FEAS_TOL, MERGE_TOL};

/// The clipping square has half-side `CLIP_BOX × scale`.
pub const CLIP_BOX: f64 = 1e4;
/// A vertex of the clipped polygon is inside a halfplane if its violation is at most this ×
/// the square's half-side (a few ulps of the square's coordinates).
pub const CLIP_TOL: f64 = 1e-14;
/// Hull vertices within this × scale of the chord of their neighbours are dropped.
pub const HULL_TOL: f64 = 1e-12;
/// Edges shorter than this × scale are not edges (their rows are redundant).
pub const EDGE_TOL: f64 = 1e-9;

/// Marks an edge of the clipping square.
const BOX: usize = usize::MAX;

/// A convex polygon, counter-clockwise; edge `i` runs from `v[i]` to `v[i+1]` on row `edge_row[i]`.
/// May be degenerate (one or two vertices, zero area).
#[derive(Debug, Clone)]
pub(crate) struct EdgePolygon {
    pub v: Vec<[f64; 2]>,
    pub edge_row: Vec<usize>,
}

/// The shape of a 2-D row set.
#[derive(Debug, Clone)]
pub(crate) enum PlanarSet {
    Empty,
    Poly(EdgePolygon),
    Unbounded,
}

/// The interval `[lo, hi]` of a normalised 1-D row set (`±∞` for missing sides), with the
/// indices of the rows attaining the bounds (first on ties).
pub(crate) fn interval(r: &Rows) -> (f64, f64, Option<usize>, Option<usize>) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut ilo, mut ihi) = (None, None);
    for i in 0..r.m() {
        let a = r.a[i];
        let v = r.b[i] / a;
        if a > 0.0 {
            if v < hi {
                hi = v;
                ihi = Some(i);
            }
        } else if v > lo {
            lo = v;
            ilo = Some(i);
        }
    }
    (lo, hi, ilo, ihi)
}

/// Whether the unit normals of a 2-D row set positively span the plane.
pub(crate) fn normals_bounded(r: &Rows) -> bool {
    if r.m() < 3 {
        return false;
    }
    let mut ang: Vec<f64> = (0..r.m())
        .map(|i| r.a[2 * i + 1].atan2(r.a[2 * i]))
        .collect();
    ang.sort_by(f64::total_cmp);
    let mut gap = ang[0] + 2.0 * std::f64::consts::PI - ang[ang.len() - 1];
    for w in ang.windows(2) {
        gap = gap.max(w[1] - w[0]);
    }
    gap < std::f64::consts::PI
}

/// The polygon of a normalised 2-D row set.
pub(crate) fn planar(r: &Rows) -> PlanarSet {
    if !normals_bounded(r) {
        return PlanarSet::Unbounded;
    }
    let s = r.scale();
    let big = CLIP_BOX * s;
    let tol = CLIP_TOL * big;
    let mut v = vec![[-big, -big], [big, -big], [big, big], [-big, big]];
    let mut edge_row = vec![BOX; 4];
    let mut sl: Vec<f64> = Vec::with_capacity(16);
    let mut nv: Vec<[f64; 2]> = Vec::with_capacity(16);
    let mut next_row: Vec<usize> = Vec::with_capacity(16);
    for k in 0..r.m() {
        let (a0, a1, bk) = (r.a[2 * k], r.a[2 * k + 1], r.b[k]);
        sl.clear();
        sl.extend(v.iter().map(|p| a0 * p[0] + a1 * p[1] - bk));
        let nout = sl.iter().filter(|x| **x > tol).count();
        if nout == 0 {
            continue;
        }
        if nout == sl.len() {
            return PlanarSet::Empty;
        }
        nv.clear();
        next_row.clear();
        let len = v.len();
        for i in 0..len {
            let j = (i + 1) % len;
            let (si, sj) = (sl[i], sl[j]);
            let (ini, inj) = (si <= tol, sj <= tol);
            let cross = || {
                let t = (si / (si - sj)).clamp(0.0, 1.0);
                [
                    v[i][0] + t * (v[j][0] - v[i][0]),
                    v[i][1] + t * (v[j][1] - v[i][1]),
                ]
            };
            match (ini, inj) {
                (true, true) => {
                    nv.push(v[i]);
                    next_row.push(edge_row[i]);
                }
                (true, false) => {
                    nv.push(v[i]);
                    next_row.push(edge_row[i]);
                    nv.push(cross());
                    next_row.push(k);
                }
                (false, true) => {
                    nv.push(cross());
                    next_row.push(edge_row[i]);
                }
                (false, false) => {}
            }
        }
        std::mem::swap(&mut v, &mut nv);
        std::mem::swap(&mut edge_row, &mut next_row);
    }
    if edge_row.contains(&BOX) {
        return from_points(r);
    }
    refine(r, &mut v, &edge_row);
    let mut p = EdgePolygon { v, edge_row };
    merge(&mut p, MERGE_TOL * s);
    PlanarSet::Poly(p)
}

/// Recomputes each vertex as the intersection of its two edge lines.
fn refine(r: &Rows, v: &mut [[f64; 2]], edge_row: &[usize]) {
    let len = v.len();
    if len < 3 {
        return;
    }
    for i in 0..len {
        let (p, q) = (edge_row[(i + len - 1) % len], edge_row[i]);
        if p == q {
            continue;
        }
        if let Some(x) = meet(r, p, q) {
            // only accept a nearby intersection (guards against nearly parallel lines)
            let d = (x[0] - v[i][0]).abs().max((x[1] - v[i][1]).abs());
            if d <= 1e-6 * (1.0 + inf_norm(&v[i])) {
                v[i] = x;
            }
        }
    }
}

/// The intersection of the lines of rows `p` and `q` (the kernel's [`polygon::line_meet`]);
/// `None` when the determinant is below [`SING_TOL`].
pub(crate) fn meet(r: &Rows, p: usize, q: usize) -> Option<[f64; 2]> {
    let row = |k: usize| HalfSpace::new([r.a[2 * k], r.a[2 * k + 1]], r.b[k]);
    // `line_meet` rejects `|det| <= parallel`; the largest float below SING_TOL keeps `< SING_TOL`.
    polygon::line_meet(row(p), row(q), SING_TOL.next_down())
}

/// Merges consecutive vertices closer than `tol` (the merged vertex keeps the outgoing edge of
/// the second one).
fn merge(p: &mut EdgePolygon, tol: f64) {
    let mut i = 0;
    while p.v.len() > 1 && i < p.v.len() {
        let j = (i + 1) % p.v.len();
        let (a, b) = (p.v[i], p.v[j]);
        if (a[0] - b[0]).abs().max((a[1] - b[1]).abs()) <= tol {
            p.edge_row[i] = p.edge_row[j];
            p.v.remove(j);
            p.edge_row.remove(j);
            if j < i {
                i -= 1;
            }
        } else {
            i += 1;
        }
    }
}

/// Fallback: the polygon as the convex hull of the pairwise line intersections that satisfy
/// every row; each hull edge gets the first row tight at both of its ends as its edge row.
fn from_points(r: &Rows) -> PlanarSet {
    use super::enumerate::{walk, Walk};
    let pts = match walk(r) {
        Ok(Walk::Vertices(p)) => p,
        Ok(Walk::Empty) => return PlanarSet::Empty,
        _ => return PlanarSet::Unbounded,
    };
    let v = hull(pts.iter().map(|p| [p[0], p[1]]).collect());
    let len = v.len();
    let mut edge_row = Vec::with_capacity(len);
    for i in 0..len {
        let (p, q) = (v[i], v[(i + 1) % len]);
        let mut best = (f64::INFINITY, 0usize);
        for k in 0..r.m() {
            let e = r.slack(k, &p).abs().max(r.slack(k, &q).abs());
            if e < best.0 {
                best = (e, k);
            }
        }
        edge_row.push(best.1);
    }
    PlanarSet::Poly(EdgePolygon { v, edge_row })
}

/// Counter-clockwise convex hull, starting at the lexicographically smallest point: the
/// kernel's [`polygon::hull`] (exact sign tests in the chain, then repeated, collinear and
/// near-duplicate vertices dropped) at the tolerance [`HULL_TOL`] × scale, the scale being the
/// largest coordinate of the points (at least 1).
pub(crate) fn hull(pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let scale = pts.iter().fold(1.0f64, |s, p| s.max(inf_norm(p)));
    polygon::hull(pts, HULL_TOL * scale)
}

impl EdgePolygon {
    /// Area (the kernel's [`polygon::area_of`]: the fan from the first vertex, clamped at 0).
    pub fn area(&self) -> f64 {
        area_of(&self.v)
    }

    /// Perimeter.
    pub fn perimeter(&self) -> f64 {
        perimeter_of(&self.v)
    }

    /// Area and centroid (the kernel's [`polygon::area_centroid_of`]); `None` for zero area.
    pub fn area_centroid(&self) -> (f64, Option<[f64; 2]>) {
        area_centroid_of(&self.v)
    }

    /// `(lo, hi)` corners of the bounding box.
    pub fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        bbox_of(&self.v)
    }

    /// The rows that carry an edge longer than `EDGE_TOL × scale`, sorted, without repeats.
    pub fn edge_rows(&self, scale: f64) -> Vec<usize> {
        let n = self.v.len();
        let mut out: Vec<usize> = Vec::with_capacity(n);
        for i in 0..n {
            let (p, q) = (self.v[i], self.v[(i + 1) % n]);
            if (p[0] - q[0]).hypot(p[1] - q[1]) > EDGE_TOL * scale {
                out.push(self.edge_row[i]);
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The vertices counter-clockwise from the lexicographically smallest one.
    pub fn ordered_vertices(&self) -> Vec<[f64; 2]> {
        let n = self.v.len();
        let start = (0..n)
            .min_by(|&i, &j| {
                let (a, b) = (self.v[i], self.v[j]);
                a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1]))
            })
            .unwrap_or(0);
        (0..n).map(|k| self.v[(start + k) % n]).collect()
    }

    /// The exact Chebyshev ball `(centre, radius)`: the kernel's [`polygon::chebyshev_ball`] on
    /// the original rows that carry an edge, each allowed `FEAS_TOL` × scale; radius 0 at the
    /// vertex mean for degenerate polygons.
    pub fn chebyshev(&self, r: &Rows) -> ([f64; 2], f64) {
        let mut rows: Vec<usize> = self.edge_row.clone();
        rows.sort_unstable();
        rows.dedup();
        let n = self.v.len();
        let mean = {
            let mut c = [0.0; 2];
            for p in &self.v {
                c[0] += p[0] / n as f64;
                c[1] += p[1] / n as f64;
            }
            c
        };
        if n < 3 || self.area() <= 0.0 {
            return (mean, 0.0);
        }
        let tol = FEAS_TOL * r.scale();
        let rows: Vec<HalfPlane> = rows
            .iter()
            .map(|&e| HalfSpace::new([r.a[2 * e], r.a[2 * e + 1]], r.b[e]))
            .collect();
        polygon::chebyshev_ball(&rows, |_| tol).unwrap_or((mean, 0.0))
    }
}
