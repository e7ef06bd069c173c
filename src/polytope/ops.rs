//! The basic questions about one row set, each answered by the cheapest exact method:
//! closed forms in 1-D, the polygon in 2-D (`planar.rs`), vertex enumeration for bounded sets
//! in small dimensions (`enumerate.rs`), and clarabel LPs (`lp.rs`) otherwise.
//!
//! Full-dimensionality (docs/semantics.md): a set counts iff its Chebyshev radius `r` exceeds
//! `FULLDIM_TOL × max(1, ‖c‖∞ + r)`, where `c` is the Chebyshev centre — the scale is the size
//! of the largest inscribed ball's extent from the origin, which does not depend on redundant
//! rows. In 2-D the inradius is bracketed by `A/L <= r <= 2A/L` (area `A`, perimeter `L`; the
//! upper bound because the triangles from an inscribed centre to the edges have heights at
//! least `r`, the lower one because the inner parallel sets have perimeter at most `L`), so the
//! exact radius is only computed when the bracket straddles the threshold. In 3-D the same
//! argument gives `V/S <= r <= 3V/S` (volume `V`, surface area `S`), so bounded 3-D sets need
//! the Chebyshev LP only near the threshold.

use super::enumerate::{enumerable, walk, Walk, MAX_WALK_DIM};
use super::linalg::{affine_rank_partial, inf_norm};
use super::lp::{minimize, Lp};
use super::planar::{interval, planar, PlanarSet};
use super::polygon::inradius_bracket;
use super::rows::{Rows, CONTAIN_TOL, EMPTY_TOL, MERGE_TOL, REDUND_TOL, TIGHT_TOL};
use super::{PolytopeError, Result, FULLDIM_TOL};

/// Polygons with more edges than this get their Chebyshev ball from the LP (the exact search
/// costs `C(edges, 3)` small solves).
pub const MAX_EXACT_CHEB_EDGES: usize = 24;

/// The Chebyshev ball `(centre, radius)` of a normalised row set, `None` when empty. The radius
/// is `∞` when the set contains arbitrarily large balls.
pub(crate) fn chebyshev(r: &Rows) -> Result<Option<(Vec<f64>, f64)>> {
    let n = r.n;
    let s = r.scale();
    if n == 0 {
        return Ok(Some((Vec::new(), 0.0)));
    }
    if n == 1 {
        let (lo, hi, _, _) = interval(r);
        if lo > hi + EMPTY_TOL * s {
            return Ok(None);
        }
        return Ok(Some(match (lo.is_finite(), hi.is_finite()) {
            (true, true) => (vec![0.5 * (lo + hi)], (0.5 * (hi - lo)).max(0.0)),
            (true, false) => (vec![lo + 1.0], f64::INFINITY),
            (false, true) => (vec![hi - 1.0], f64::INFINITY),
            (false, false) => (vec![0.0], f64::INFINITY),
        }));
    }
    if n == 2 {
        match planar(r) {
            PlanarSet::Empty => return Ok(None),
            // the exact search tries every triple of edges: polygons with many edges use the LP
            PlanarSet::Poly(p) if p.v.len() <= MAX_EXACT_CHEB_EDGES => {
                let (c, rad) = p.chebyshev(r);
                return Ok(Some((c.to_vec(), rad)));
            }
            _ => {}
        }
    }
    chebyshev_lp(r)
}

/// The Chebyshev LP `max t  s.t.  a_i · x + t <= b_i` (`t` free, so the LP is always feasible
/// and its optimum is the signed depth of the set).
pub(crate) fn chebyshev_lp(r: &Rows) -> Result<Option<(Vec<f64>, f64)>> {
    let n = r.n;
    let s = r.scale();
    let mut a = Vec::with_capacity(r.m() * (n + 1) + n + 1);
    for i in 0..r.m() {
        a.extend_from_slice(r.row(i));
        a.push(1.0);
    }
    let mut b = r.b.clone();
    let mut c = vec![0.0; n + 1];
    c[n] = -1.0;
    let mut capped = false;
    loop {
        match minimize(&c, &a, &b)? {
            Lp::Optimal { x, .. } => {
                let t = x[n];
                let centre = x[..n].to_vec();
                if capped {
                    return Ok(Some((centre, f64::INFINITY)));
                }
                if t < -EMPTY_TOL * s {
                    return Ok(None);
                }
                return Ok(Some((centre, t.max(0.0))));
            }
            Lp::Unbounded if !capped => {
                // arbitrarily large balls: find a centre of a ball of radius 1
                a.extend(std::iter::repeat_n(0.0, n));
                a.push(1.0);
                b.push(1.0);
                capped = true;
            }
            _ => {
                return Err(PolytopeError::Solver(
                    "the Chebyshev LP has no answer although it is always feasible".into(),
                ))
            }
        }
    }
}

/// `r > FULLDIM_TOL × max(1, ‖c‖∞ + r)`.
fn ball_counts(c: &[f64], rad: f64) -> bool {
    rad.is_infinite() || rad > FULLDIM_TOL * (inf_norm(c) + rad).max(1.0)
}

/// Full-dimensionality of a normalised row set.
pub(crate) fn full_dim(r: &Rows) -> Result<bool> {
    if r.n == 2 {
        match planar(r) {
            PlanarSet::Empty => return Ok(false),
            PlanarSet::Poly(p) => {
                let (lo, hi) = p.bbox();
                let box_scale = inf_norm(&lo).max(inf_norm(&hi)).max(1.0);
                let (below, above) = (0.5 * FULLDIM_TOL, 2.0 * FULLDIM_TOL * box_scale);
                if let Some(d) = inradius_bracket(2, p.area(), p.perimeter(), below, above) {
                    return Ok(d);
                }
                if p.v.len() > MAX_EXACT_CHEB_EDGES {
                    return Ok(chebyshev_lp(r)?.is_some_and(|(c, rad)| ball_counts(&c, rad)));
                }
                let (c, rad) = p.chebyshev(r);
                return Ok(ball_counts(&c, rad));
            }
            PlanarSet::Unbounded => {}
        }
    }
    if r.n == 3 && enumerable(r) {
        // the same bracket in 3-D: vol/S <= r <= 3 vol/S (S the surface area)
        match walk(r)? {
            Walk::Empty => return Ok(false),
            Walk::Vertices(v) => {
                let (vol, _, surf) = super::volume::facets_surface(r)?;
                let box_scale = v.iter().fold(1.0f64, |m, p| m.max(inf_norm(p)));
                let (below, above) = (0.5 * FULLDIM_TOL, 2.0 * FULLDIM_TOL * box_scale);
                if let Some(d) = inradius_bracket(3, vol, surf, below, above) {
                    return Ok(d);
                }
            }
            Walk::Unbounded | Walk::Lineality => {}
        }
    }
    Ok(match chebyshev(r)? {
        None => false,
        Some((c, rad)) => r.n == 0 || ball_counts(&c, rad),
    })
}

/// Emptiness of a normalised row set.
pub(crate) fn empty(r: &Rows) -> Result<bool> {
    if r.n == 2 {
        match planar(r) {
            PlanarSet::Empty => return Ok(true),
            PlanarSet::Poly(_) => return Ok(false),
            PlanarSet::Unbounded => {}
        }
    }
    Ok(chebyshev(r)?.is_none())
}

/// The vertices of a bounded normalised row set (`None` when empty); 2-D vertices come
/// counter-clockwise from the lexicographically smallest, others sorted lexicographically.
pub(crate) fn points(r: &Rows) -> Result<Option<Vec<Vec<f64>>>> {
    let n = r.n;
    match n {
        0 => Ok(Some(vec![Vec::new()])),
        1 => {
            let (lo, hi, _, _) = interval(r);
            let s = r.scale();
            if lo > hi + EMPTY_TOL * s {
                return Ok(None);
            }
            if !lo.is_finite() || !hi.is_finite() {
                return Err(PolytopeError::Unbounded);
            }
            if hi - lo <= MERGE_TOL * s {
                Ok(Some(vec![vec![0.5 * (lo + hi)]]))
            } else {
                Ok(Some(vec![vec![lo], vec![hi]]))
            }
        }
        2 => match planar(r) {
            PlanarSet::Empty => Ok(None),
            PlanarSet::Poly(p) => Ok(Some(
                p.ordered_vertices().iter().map(|v| v.to_vec()).collect(),
            )),
            PlanarSet::Unbounded => {
                if empty(r)? {
                    Ok(None)
                } else {
                    Err(PolytopeError::Unbounded)
                }
            }
        },
        _ => match walk(r)? {
            Walk::Empty => Ok(None),
            Walk::Vertices(v) => Ok(Some(v)),
            Walk::Unbounded => Err(PolytopeError::Unbounded),
            Walk::Lineality => {
                if chebyshev_lp(r)?.is_none() {
                    Ok(None)
                } else {
                    Err(PolytopeError::Unbounded)
                }
            }
        },
    }
}

/// Whether [`points`] can answer without LPs.
fn cheap_points(r: &Rows) -> bool {
    r.n <= 2 || (r.n <= MAX_WALK_DIM && enumerable(r))
}

/// `min` and `max` of `d · x` over the set by LP (`None` when empty).
fn support_lp(r: &Rows, d: &[f64]) -> Result<Option<f64>> {
    let neg: Vec<f64> = d.iter().map(|v| -v).collect();
    match minimize(&neg, &r.a, &r.b)? {
        Lp::Optimal { value, .. } => Ok(Some(-value)),
        Lp::Infeasible => Ok(None),
        Lp::Unbounded => Ok(Some(f64::INFINITY)),
    }
}

/// The bounding box `(lo, hi)` (`None` when empty; `Unbounded` error when unbounded).
pub(crate) fn bbox(r: &Rows) -> Result<Option<(Vec<f64>, Vec<f64>)>> {
    let n = r.n;
    if cheap_points(r) {
        match points(r) {
            Ok(None) => return Ok(None),
            Ok(Some(v)) => {
                let mut lo = vec![f64::INFINITY; n];
                let mut hi = vec![f64::NEG_INFINITY; n];
                for p in &v {
                    for k in 0..n {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                return Ok(Some((lo, hi)));
            }
            Err(PolytopeError::UnsupportedDimension { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let mut lo = vec![0.0; n];
    let mut hi = vec![0.0; n];
    let mut d = vec![0.0; n];
    for k in 0..n {
        d.iter_mut().for_each(|v| *v = 0.0);
        d[k] = 1.0;
        match support_lp(r, &d)? {
            None => return Ok(None),
            Some(v) if v.is_infinite() => return Err(PolytopeError::Unbounded),
            Some(v) => hi[k] = v,
        }
        d[k] = -1.0;
        match support_lp(r, &d)? {
            None => return Ok(None),
            Some(v) if v.is_infinite() => return Err(PolytopeError::Unbounded),
            Some(v) => lo[k] = -v,
        }
    }
    Ok(Some((lo, hi)))
}

/// The indices (into `r`) of an irredundant subset of the rows describing the same set, in
/// increasing order; `None` when the set is empty.
pub(crate) fn irredundant(r: &Rows) -> Result<Option<Vec<usize>>> {
    let (d, map) = r.dedup();
    let n = d.n;
    let s = d.scale();
    let local: Option<Vec<usize>> = match n {
        0 => Some(Vec::new()),
        1 => {
            let (lo, hi, ilo, ihi) = interval(&d);
            if lo > hi + EMPTY_TOL * s {
                return Ok(None);
            }
            let mut v: Vec<usize> = ilo.into_iter().chain(ihi).collect();
            v.sort_unstable();
            Some(v)
        }
        2 => match planar(&d) {
            PlanarSet::Empty => return Ok(None),
            PlanarSet::Poly(p) if p.v.len() >= 3 && p.area() > 0.0 => Some(p.edge_rows(s)),
            _ => None,
        },
        _ if n <= MAX_WALK_DIM && enumerable(&d) => match points(&d) {
            Ok(None) => return Ok(None),
            Ok(Some(v)) => by_vertices(&d, &v),
            Err(_) => None,
        },
        _ => None,
    };
    let local = match local {
        Some(l) => l,
        None => match irredundant_lp(&d)? {
            None => return Ok(None),
            Some(l) => l,
        },
    };
    Ok(Some(local.into_iter().map(|i| map[i]).collect()))
}

/// Irredundant rows of a bounded set from its vertices: a row carries a facet iff the vertices
/// tight on it span an `(n-1)`-dimensional affine set. `None` when the vertices do not span
/// `n` dimensions (lower-dimensional sets need LPs).
fn by_vertices(r: &Rows, v: &[Vec<f64>]) -> Option<Vec<usize>> {
    let n = r.n;
    if affine_rank(v, n) < n {
        return None;
    }
    let s = v.iter().fold(r.scale(), |m, p| m.max(inf_norm(p)));
    let mut keep = Vec::new();
    for i in 0..r.m() {
        let tight: Vec<Vec<f64>> = v
            .iter()
            .filter(|p| r.slack(i, p).abs() <= TIGHT_TOL * s)
            .cloned()
            .collect();
        if tight.len() >= n && affine_rank(&tight, n) == n - 1 {
            keep.push(i);
        }
    }
    Some(keep)
}

/// The pivots below which the unit difference vectors of [`affine_rank`] are dependent.
const FACET_RANK_TOL: f64 = 1e-9;

/// The dimension of the affine hull of points in `R^n` (the kernel's partial-pivoting rank).
pub(crate) fn affine_rank(v: &[Vec<f64>], n: usize) -> usize {
    affine_rank_partial(v, n, FACET_RANK_TOL)
}

/// LP redundancy removal: row `i` is redundant iff `max a_i · x` over the remaining rows (with
/// row `i` relaxed by one unit of scale, so the LP is bounded) is at most `b_i` plus
/// [`REDUND_TOL`] × scale.
fn irredundant_lp(r: &Rows) -> Result<Option<Vec<usize>>> {
    let m = r.m();
    let n = r.n;
    let s = r.scale();
    let mut active = vec![true; m];
    for i in 0..m {
        let mut a = Vec::with_capacity(m * n);
        let mut b = Vec::with_capacity(m);
        for j in 0..m {
            if j != i && active[j] {
                a.extend_from_slice(r.row(j));
                b.push(r.b[j]);
            }
        }
        a.extend_from_slice(r.row(i));
        b.push(r.b[i] + s);
        let c: Vec<f64> = r.row(i).iter().map(|v| -v).collect();
        match minimize(&c, &a, &b)? {
            Lp::Infeasible => return Ok(None),
            Lp::Optimal { value, .. } => {
                if -value <= r.b[i] + REDUND_TOL * s {
                    active[i] = false;
                }
            }
            Lp::Unbounded => {}
        }
    }
    Ok(Some((0..m).filter(|&i| active[i]).collect()))
}

/// `inner ⊆ outer` for normalised row sets.
pub(crate) fn contains(outer: &Rows, inner: &Rows) -> Result<bool> {
    if empty(inner)? {
        return Ok(true);
    }
    let s = outer.scale().max(inner.scale());
    if cheap_points(inner) {
        match points(inner) {
            Ok(None) => return Ok(true),
            Ok(Some(v)) => {
                return Ok(v
                    .iter()
                    .all(|p| (0..outer.m()).all(|k| outer.slack(k, p) <= CONTAIN_TOL * s)))
            }
            Err(PolytopeError::Unbounded) | Err(PolytopeError::UnsupportedDimension { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    for k in 0..outer.m() {
        match support_lp(inner, outer.row(k))? {
            None => return Ok(true),
            Some(v) => {
                if v > outer.b[k] + CONTAIN_TOL * s {
                    return Ok(false);
                }
            }
        }
    }
    Ok(true)
}
