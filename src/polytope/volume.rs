//! Exact volumes and centroids (dimensions 1–4) and the exact volume of a union.
//!
//! In 1-D and 2-D the interval and the shoelace formula are exact. In dimension `n >= 3` the
//! divergence theorem gives `vol(P) = (1/n) Σ_i h_i vol_{n-1}(F_i)` for unit normals, where
//! `F_i` is the facet on row `i` and `h_i = b_i - a_i · c` its signed distance from any point
//! `c`; the facet is the `(n-1)`-dimensional polytope obtained by restricting the other rows to
//! the hyperplane (an orthonormal basis of `a_i^⊥` from a Householder reflection), so the
//! recursion ends at the exact polygon. Cones from `c` over the facets also give the centroid:
//! the cone over `F_i` has centroid `c + n/(n+1) (g_i - c)` for `g_i` the facet's centroid.
//!
//! The volume of a union is the sum of the volumes of disjoint pieces: polytope `i` minus all
//! earlier ones (in 2-D by the planar kernel's exact cut `polygon::split_line`, elsewhere on
//! rows), where `P \ Q` for `Q = {q_1 <= d_1, …, q_r <= d_r}` is the union of the convex
//! pieces `P ∩ {q_1 <= d_1, …, q_{k-1} <= d_{k-1}, q_k >= d_k}`, which meet only on faces.

use super::linalg::{dot, norm};
use super::ops::{chebyshev, irredundant};
use super::planar::{interval, planar, PlanarSet};
use super::polygon::{area_of, split_line};
use super::rows::{Rows, FEAS_TOL, PARALLEL_TOL};
use super::{Polytope, PolytopeError, Result};

/// Largest dimension of the exact volume and centroid ([`Polytope::volume`], [`Polytope::centroid`]).
pub const MAX_VOLUME_DIM: usize = 4;

/// Volume and centroid of a bounded normalised row set (centroid `None` for zero volume).
/// Boundedness must have been checked by the caller for `n >= 3`.
pub(crate) fn vol_centroid(r: &Rows) -> Result<(f64, Option<Vec<f64>>)> {
    let n = r.n;
    match n {
        0 => Ok((1.0, Some(Vec::new()))),
        1 => {
            let (lo, hi, _, _) = interval(r);
            if !lo.is_finite() || !hi.is_finite() {
                if lo > hi {
                    return Ok((0.0, None));
                }
                return Err(PolytopeError::Unbounded);
            }
            if hi > lo {
                Ok((hi - lo, Some(vec![0.5 * (lo + hi)])))
            } else {
                Ok((0.0, None))
            }
        }
        2 => match planar(r) {
            PlanarSet::Empty => Ok((0.0, None)),
            PlanarSet::Poly(p) => {
                let (a, c) = p.area_centroid();
                Ok((a, c.map(|c| c.to_vec())))
            }
            PlanarSet::Unbounded => Err(PolytopeError::Unbounded),
        },
        _ => facets(r),
    }
}

/// The facet recursion for `n >= 3`.
fn facets(r: &Rows) -> Result<(f64, Option<Vec<f64>>)> {
    let (v, c, _) = facets_surface(r)?;
    Ok((v, c))
}

/// The facet recursion, also returning the surface area (the sum of the facet volumes).
pub(crate) fn facets_surface(r: &Rows) -> Result<(f64, Option<Vec<f64>>, f64)> {
    let n = r.n;
    let (r, _) = r.dedup();
    let s = r.scale();
    let mut parts: Vec<(usize, f64, Vec<f64>)> = Vec::new();
    for i in 0..r.m() {
        let a = r.row(i);
        let x0: Vec<f64> = a.iter().map(|v| v * r.b[i]).collect();
        let q = basis(a);
        let mut sub = Rows::new(n - 1);
        let mut empty = false;
        let mut buf = vec![0.0; n - 1];
        for k in 0..r.m() {
            if k == i {
                continue;
            }
            let ak = r.row(k);
            for (j, col) in q.iter().enumerate() {
                buf[j] = dot(ak, col);
            }
            let bk = r.b[k] - dot(ak, &x0);
            let l = norm(&buf);
            if l <= PARALLEL_TOL {
                if bk < -FEAS_TOL * s {
                    empty = true;
                    break;
                }
                continue;
            }
            buf.iter_mut().for_each(|v| *v /= l);
            sub.push(&buf, bk / l);
        }
        if empty {
            continue;
        }
        let (vf, gf) = match vol_centroid(&sub) {
            Ok(x) => x,
            Err(PolytopeError::Unbounded) => {
                return Err(PolytopeError::Solver(
                    "a facet of a bounded polytope came out unbounded".into(),
                ))
            }
            Err(e) => return Err(e),
        };
        if let Some(g) = gf {
            if vf > 0.0 {
                let mut x = x0.clone();
                for (j, col) in q.iter().enumerate() {
                    for (xv, cv) in x.iter_mut().zip(col) {
                        *xv += g[j] * cv;
                    }
                }
                parts.push((i, vf, x));
            }
        }
    }
    let total: f64 = parts.iter().map(|p| p.1).sum();
    if total <= 0.0 {
        return Ok((0.0, None, 0.0));
    }
    // a point inside: the area-weighted mean of the facet centroids
    let mut c = vec![0.0; n];
    for (_, vf, g) in &parts {
        for (cv, gv) in c.iter_mut().zip(g) {
            *cv += vf / total * gv;
        }
    }
    let nf = n as f64;
    let mut vol = 0.0;
    let mut cen = vec![0.0; n];
    for (i, vf, g) in &parts {
        let h = r.b[*i] - dot(r.row(*i), &c);
        let w = h * vf / nf;
        vol += w;
        for ((ce, gv), cv) in cen.iter_mut().zip(g).zip(&c) {
            *ce += w * (cv + nf / (nf + 1.0) * (gv - cv));
        }
    }
    if vol <= 0.0 {
        return Ok((0.0, None, total));
    }
    cen.iter_mut().for_each(|v| *v /= vol);
    Ok((vol, Some(cen), total))
}

/// An orthonormal basis of `a^⊥` (`a` unit): the columns `j != p` of the Householder
/// reflection that maps `a` to `∓e_p`, `p` the largest entry of `a`.
fn basis(a: &[f64]) -> Vec<Vec<f64>> {
    let n = a.len();
    let p = (0..n)
        .max_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    let mut v = a.to_vec();
    v[p] += if a[p] >= 0.0 { 1.0 } else { -1.0 };
    let vv = dot(&v, &v);
    (0..n)
        .filter(|&j| j != p)
        .map(|j| {
            (0..n)
                .map(|i| (if i == j { 1.0 } else { 0.0 }) - 2.0 * v[i] * v[j] / vv)
                .collect()
        })
        .collect()
}

/// Volume of a normalised row set with the boundedness check (dimensions 1–4).
pub(crate) fn volume_checked(r: &Rows) -> Result<(f64, Option<Vec<f64>>)> {
    if r.n > MAX_VOLUME_DIM {
        return Err(PolytopeError::UnsupportedDimension {
            op: "volume",
            dim: r.n,
            max: MAX_VOLUME_DIM,
        });
    }
    if r.n >= 3 {
        use super::enumerate::{walk, Walk};
        match walk(r)? {
            Walk::Empty => return Ok((0.0, None)),
            Walk::Vertices(_) => {}
            Walk::Unbounded => return Err(PolytopeError::Unbounded),
            Walk::Lineality => {
                if chebyshev(r)?.is_none() {
                    return Ok((0.0, None));
                }
                return Err(PolytopeError::Unbounded);
            }
        }
    }
    match vol_centroid(r) {
        Err(PolytopeError::Unbounded) if chebyshev(r)?.is_none() => Ok((0.0, None)),
        other => other,
    }
}

/// Exact volume of a union of polytopes (all of dimension `n <= 4`).
pub(crate) fn union_volume(polys: &[Polytope]) -> Result<f64> {
    let Some(first) = polys.first() else {
        return Ok(0.0);
    };
    let n = first.dim();
    let mut sets: Vec<(Rows, Vec<f64>, Vec<f64>)> = Vec::new();
    for p in polys {
        super::rows::same_dim(n, p.dim())?;
        let Some((r, _)) = Rows::normalized(p) else {
            continue;
        };
        let Some(keep) = irredundant(&r)? else {
            continue;
        };
        let r = r.select(&keep);
        let Some((lo, hi)) = super::ops::bbox(&r)? else {
            continue;
        };
        if volume_checked(&r)?.0 <= 0.0 {
            continue;
        }
        sets.push((r, lo, hi));
    }
    if n == 2 {
        return Ok(union_area(&sets));
    }
    let mut total = 0.0;
    for i in 0..sets.len() {
        let mut pieces = vec![sets[i].0.clone()];
        for j in 0..i {
            let overlap =
                (0..n).all(|k| sets[i].1[k] < sets[j].2[k] && sets[j].1[k] < sets[i].2[k]);
            if !overlap {
                continue;
            }
            let mut next = Vec::new();
            for piece in &pieces {
                difference(piece, &sets[j].0, &mut next)?;
            }
            pieces = next;
            if pieces.is_empty() {
                break;
            }
        }
        for p in &pieces {
            total += vol_centroid(p)?.0;
        }
    }
    Ok(total)
}

/// Appends the convex pieces of `p \ q` with positive volume to `out`.
fn difference(p: &Rows, q: &Rows, out: &mut Vec<Rows>) -> Result<()> {
    let mut both = p.clone();
    for k in 0..q.m() {
        both.push(q.row(k), q.b[k]);
    }
    if vol_centroid(&both)?.0 <= 0.0 {
        out.push(p.clone());
        return Ok(());
    }
    let mut base = p.clone();
    for k in 0..q.m() {
        let mut piece = base.clone();
        let neg: Vec<f64> = q.row(k).iter().map(|v| -v).collect();
        piece.push(&neg, -q.b[k]);
        if let Some(keep) = irredundant(&piece)? {
            let piece = piece.select(&keep);
            if vol_centroid(&piece)?.0 > 0.0 {
                out.push(piece);
            }
        }
        base.push(q.row(k), q.b[k]);
    }
    Ok(())
}

/// The 2-D union by polygon clipping: each polygon minus the earlier ones, where
/// `P \ Q = ∪_k (P ∩ {q_1 <= d_1, …, q_{k-1} <= d_{k-1}} ∩ {q_k >= d_k})` is computed by clipping
/// vertex lists (Sutherland–Hodgman), without going back to rows.
fn union_area(sets: &[(Rows, Vec<f64>, Vec<f64>)]) -> f64 {
    let polys: Vec<Vec<[f64; 2]>> = sets
        .iter()
        .map(|(r, _, _)| match planar(r) {
            PlanarSet::Poly(p) => p.v,
            _ => Vec::new(),
        })
        .collect();
    let mut total = 0.0;
    for i in 0..sets.len() {
        let mut pieces = vec![polys[i].clone()];
        for j in 0..i {
            let (lo_i, hi_i, lo_j, hi_j) = (&sets[i].1, &sets[i].2, &sets[j].1, &sets[j].2);
            if !(0..2).all(|k| lo_i[k] < hi_j[k] && lo_j[k] < hi_i[k]) {
                continue;
            }
            let q = &sets[j].0;
            let mut next = Vec::new();
            for piece in pieces {
                let mut rest = piece;
                for k in 0..q.m() {
                    let (a, b) = ([q.a[2 * k], q.a[2 * k + 1]], q.b[k]);
                    let (inside, outside) = split_line(&rest, a, b);
                    if area_of(&outside) > 0.0 {
                        next.push(outside);
                    }
                    rest = inside;
                    if rest.len() < 3 {
                        break;
                    }
                }
                // what is left of `rest` lies in Q and is covered by polygon j
            }
            pieces = next;
            if pieces.is_empty() {
                break;
            }
        }
        total += pieces.iter().map(|p| area_of(p)).sum::<f64>();
    }
    total
}
