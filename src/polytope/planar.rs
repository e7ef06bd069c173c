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
//! interval). From the polygon every
//! question the engine asks is answered exactly: emptiness, bounding box, diameters, area and
//! centroid (shoelace), irredundant rows (those that carry an edge of positive length), and the
//! Chebyshev ball (the best of the balls tangent to three edge lines — an LP in `(x, y, r)` has
//! an optimal vertex where three constraints are tight, and only edge rows can be tight).
//! Areas, perimeters and bounding boxes are the kernel's vertex-list helpers; what stays here
//! is what needs the rows: the edge labels, the clip of the large square that keeps them, and
//! the Chebyshev ball on the original rows.

use super::polygon::{self, bbox_of, fan_area, perimeter_of};
use super::rows::{dot, inf_norm, Rows, FEAS_TOL, MERGE_TOL, SING_TOL};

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

/// A convex polygon, counter-clockwise; edge `i` runs from `v[i]` to `v[i+1]` on row `lab[i]`.
/// May be degenerate (one or two vertices, zero area).
#[derive(Debug, Clone)]
pub(crate) struct EdgePolygon {
    pub v: Vec<[f64; 2]>,
    pub lab: Vec<usize>,
}

/// The shape of a 2-D row set.
#[derive(Debug, Clone)]
pub(crate) enum Planar {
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
pub(crate) fn planar(r: &Rows) -> Planar {
    if !normals_bounded(r) {
        return Planar::Unbounded;
    }
    let s = r.scale();
    let big = CLIP_BOX * s;
    let tol = CLIP_TOL * big;
    let mut v = vec![[-big, -big], [big, -big], [big, big], [-big, big]];
    let mut lab = vec![BOX; 4];
    let mut sl: Vec<f64> = Vec::with_capacity(16);
    let mut nv: Vec<[f64; 2]> = Vec::with_capacity(16);
    let mut nl: Vec<usize> = Vec::with_capacity(16);
    for k in 0..r.m() {
        let (a0, a1, bk) = (r.a[2 * k], r.a[2 * k + 1], r.b[k]);
        sl.clear();
        sl.extend(v.iter().map(|p| a0 * p[0] + a1 * p[1] - bk));
        let nout = sl.iter().filter(|x| **x > tol).count();
        if nout == 0 {
            continue;
        }
        if nout == sl.len() {
            return Planar::Empty;
        }
        nv.clear();
        nl.clear();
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
                    nl.push(lab[i]);
                }
                (true, false) => {
                    nv.push(v[i]);
                    nl.push(lab[i]);
                    nv.push(cross());
                    nl.push(k);
                }
                (false, true) => {
                    nv.push(cross());
                    nl.push(lab[i]);
                }
                (false, false) => {}
            }
        }
        std::mem::swap(&mut v, &mut nv);
        std::mem::swap(&mut lab, &mut nl);
    }
    if lab.contains(&BOX) {
        return from_points(r);
    }
    refine(r, &mut v, &lab);
    let mut p = EdgePolygon { v, lab };
    merge(&mut p, MERGE_TOL * s);
    Planar::Poly(p)
}

/// Recomputes each vertex as the intersection of its two edge lines.
fn refine(r: &Rows, v: &mut [[f64; 2]], lab: &[usize]) {
    let len = v.len();
    if len < 3 {
        return;
    }
    for i in 0..len {
        let (p, q) = (lab[(i + len - 1) % len], lab[i]);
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

/// The intersection of the lines of rows `p` and `q`.
pub(crate) fn meet(r: &Rows, p: usize, q: usize) -> Option<[f64; 2]> {
    let (a, b, c, d) = (r.a[2 * p], r.a[2 * p + 1], r.a[2 * q], r.a[2 * q + 1]);
    let det = a * d - b * c;
    if det.abs() < SING_TOL {
        return None;
    }
    let (e, f) = (r.b[p], r.b[q]);
    Some([(e * d - b * f) / det, (a * f - e * c) / det])
}

/// Merges consecutive vertices closer than `tol` (the merged vertex keeps the outgoing edge of
/// the second one).
fn merge(p: &mut EdgePolygon, tol: f64) {
    let mut i = 0;
    while p.v.len() > 1 && i < p.v.len() {
        let j = (i + 1) % p.v.len();
        let (a, b) = (p.v[i], p.v[j]);
        if (a[0] - b[0]).abs().max((a[1] - b[1]).abs()) <= tol {
            p.lab[i] = p.lab[j];
            p.v.remove(j);
            p.lab.remove(j);
            if j < i {
                i -= 1;
            }
        } else {
            i += 1;
        }
    }
}

/// Fallback: the polygon as the convex hull of the pairwise line intersections that satisfy
/// every row; each hull edge is labelled with the first row tight at both of its ends.
fn from_points(r: &Rows) -> Planar {
    use super::enumerate::{walk, Walk};
    let pts = match walk(r) {
        Ok(Walk::Vertices(p)) => p,
        Ok(Walk::Empty) => return Planar::Empty,
        _ => return Planar::Unbounded,
    };
    let v = hull(pts.iter().map(|p| [p[0], p[1]]).collect());
    let len = v.len();
    let mut lab = Vec::with_capacity(len);
    for i in 0..len {
        let (p, q) = (v[i], v[(i + 1) % len]);
        let mut best = (f64::INFINITY, 0usize);
        for k in 0..r.m() {
            let e = r.slack(k, &p).abs().max(r.slack(k, &q).abs());
            if e < best.0 {
                best = (e, k);
            }
        }
        lab.push(best.1);
    }
    Planar::Poly(EdgePolygon { v, lab })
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
    /// Shoelace area by the fan from the first vertex (non-negative for a counter-clockwise
    /// polygon).
    pub fn area(&self) -> f64 {
        fan_area(&self.v)
    }

    /// Perimeter.
    pub fn perimeter(&self) -> f64 {
        perimeter_of(&self.v)
    }

    /// Area and centroid (fan triangulation from the first vertex); `None` for zero area.
    pub fn area_centroid(&self) -> (f64, Option<[f64; 2]>) {
        let n = self.v.len();
        if n < 3 {
            return (0.0, None);
        }
        let o = self.v[0];
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 1..n - 1 {
            let (p, q) = (self.v[i], self.v[i + 1]);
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
                out.push(self.lab[i]);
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

    /// The exact Chebyshev ball `(centre, radius)`: the best ball tangent to three edge lines
    /// that satisfies all edge rows; radius 0 at the vertex mean for degenerate polygons.
    pub fn chebyshev(&self, r: &Rows) -> ([f64; 2], f64) {
        let mut rows: Vec<usize> = self.lab.clone();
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
        let s = r.scale();
        let tol = FEAS_TOL * s;
        let mut best: ([f64; 2], f64) = (mean, 0.0);
        let k = rows.len();
        for i in 0..k {
            for j in i + 1..k {
                for l in j + 1..k {
                    let (p, q, t) = (rows[i], rows[j], rows[l]);
                    let mut m = [
                        r.a[2 * p],
                        r.a[2 * p + 1],
                        1.0,
                        r.a[2 * q],
                        r.a[2 * q + 1],
                        1.0,
                        r.a[2 * t],
                        r.a[2 * t + 1],
                        1.0,
                    ];
                    let mut rhs = [r.b[p], r.b[q], r.b[t]];
                    if super::rows::solve(3, &mut m, &mut rhs).is_none() {
                        continue;
                    }
                    let (c, rad) = ([rhs[0], rhs[1]], rhs[2]);
                    if rad <= best.1 {
                        continue;
                    }
                    if rows
                        .iter()
                        .all(|&e| dot(&r.a[2 * e..2 * e + 2], &c) + rad <= r.b[e] + tol)
                    {
                        best = (c, rad);
                    }
                }
            }
        }
        best
    }
}
