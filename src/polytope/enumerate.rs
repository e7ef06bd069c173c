//! LP-free vertex and recession-ray enumeration for small dimensions.
//!
//! A vertex of `{x : A x <= b}` is a feasible point where `n` linearly independent rows are
//! tight, so trying every `n`-subset of rows finds them all (`C(m, n)` small dense solves; at
//! most [`MAX_SUBSETS`]); [`vertices`] does that (the 2-D fallback uses it).
//!
//! [`walk`] enumerates candidate *edges* instead: every `(n - 1)`-subset of
//! independent rows defines a line, and the line's feasible interval (one pass over the other
//! rows) is an edge, a vertex or nothing. A non-empty bounded polytope of dimension >= 1 has
//! every vertex on an edge, and every edge lies on such a line, so the interval ends are all
//! the vertices; an interval that is infinite at one end is an unbounded edge, which a pointed
//! unbounded polyhedron always has. One pass therefore gives the vertices and decides
//! boundedness with `C(m, n - 1)` small solves.

use super::rows::{
    binom, for_each_subset, inf_dist, inf_norm, rank_and_null, solve, Rows, FEAS_TOL, MAX_SUBSETS,
    MERGE_TOL, RAY_TOL, SING_TOL,
};
use super::{PolytopeError, Result};

/// Whether [`walk`] on these rows is within [`MAX_SUBSETS`].
pub(crate) fn enumerable(r: &Rows) -> bool {
    binom(r.m(), r.n.saturating_sub(1)) <= MAX_SUBSETS
}

/// The vertices of a normalised row set, lexicographically sorted, without duplicates (no
/// boundedness check: an unbounded set yields the vertices it has).
pub(crate) fn vertices(r: &Rows) -> Result<Vec<Vec<f64>>> {
    let n = r.n;
    if binom(r.m(), n) > MAX_SUBSETS {
        return Err(PolytopeError::UnsupportedDimension {
            op: "vertex enumeration",
            dim: n,
            max: 4,
        });
    }
    let s = r.scale();
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut mat = vec![0.0; n * n];
    let mut rhs = vec![0.0; n];
    for_each_subset(r.m(), n, |idx| {
        for (k, &i) in idx.iter().enumerate() {
            mat[k * n..(k + 1) * n].copy_from_slice(r.row(i));
            rhs[k] = r.b[i];
        }
        if solve(n, &mut mat, &mut rhs).is_none() {
            return true;
        }
        let x = &rhs;
        let sc = s.max(inf_norm(x));
        if (0..r.m()).any(|k| r.slack(k, x) > FEAS_TOL * sc) {
            return true;
        }
        if !out.iter().any(|y| inf_dist(x, y) <= MERGE_TOL * sc) {
            out.push(x.clone());
        }
        true
    });
    out.sort_by(|a, b| lex(a, b));
    Ok(out)
}

/// Lexicographic order of points.
pub(crate) fn lex(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            std::cmp::Ordering::Equal => continue,
            o => return o,
        }
    }
    std::cmp::Ordering::Equal
}

/// The result of [`walk`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Walk {
    /// No point satisfies the rows (given rank `n`).
    Empty,
    /// The set is bounded with these vertices (lexicographically sorted).
    Vertices(Vec<Vec<f64>>),
    /// The set is non-empty and unbounded.
    Unbounded,
    /// The rows have rank `< n`: the set, if non-empty, contains a line.
    Lineality,
}

/// Vertex enumeration by edges (see the module docs), for `n >= 1`.
pub(crate) fn walk(r: &Rows) -> Result<Walk> {
    let n = r.n;
    let m = r.m();
    if binom(m, n.saturating_sub(1)) > MAX_SUBSETS {
        return Err(PolytopeError::UnsupportedDimension {
            op: "vertex enumeration",
            dim: n,
            max: 4,
        });
    }
    if m < n {
        return Ok(Walk::Lineality);
    }
    let (rank, _) = rank_and_null(m, n, &r.a, SING_TOL);
    if rank < n {
        return Ok(Walk::Lineality);
    }
    let s = r.scale();
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut unbounded = false;
    let mut sub = vec![0.0; n * n];
    let mut rhs = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut in_sub = vec![false; m];
    for_each_subset(m, n - 1, |idx| {
        // the line's direction
        let d = if n == 1 {
            vec![1.0]
        } else {
            for (k, &i) in idx.iter().enumerate() {
                sub[k * n..(k + 1) * n].copy_from_slice(r.row(i));
            }
            match rank_and_null(n - 1, n, &sub[..(n - 1) * n], SING_TOL) {
                (_, Some(d)) => d,
                _ => return true,
            }
        };
        // a point on it: rows of the subset tight, and d · x = 0
        for (k, &i) in idx.iter().enumerate() {
            sub[k * n..(k + 1) * n].copy_from_slice(r.row(i));
            rhs[k] = r.b[i];
        }
        sub[(n - 1) * n..n * n].copy_from_slice(&d);
        rhs[n - 1] = 0.0;
        if solve(n, &mut sub, &mut rhs).is_none() {
            return true;
        }
        x.copy_from_slice(&rhs);
        let sc = s.max(inf_norm(&x));
        let tol = FEAS_TOL * sc;
        for &i in idx {
            in_sub[i] = true;
        }
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut feasible = true;
        for k in 0..m {
            if in_sub[k] {
                continue;
            }
            let row = r.row(k);
            let alpha = super::rows::dot(row, &d);
            let beta = r.b[k] - super::rows::dot(row, &x);
            if alpha.abs() <= RAY_TOL {
                if beta < -tol {
                    feasible = false;
                    break;
                }
            } else if alpha > 0.0 {
                hi = hi.min(beta / alpha);
            } else {
                lo = lo.max(beta / alpha);
            }
            if lo > hi + MERGE_TOL * sc {
                feasible = false;
                break;
            }
        }
        for &i in idx {
            in_sub[i] = false;
        }
        if !feasible {
            return true;
        }
        if !lo.is_finite() || !hi.is_finite() {
            unbounded = true;
            return false;
        }
        let hi = hi.max(lo);
        for t in [lo, hi] {
            let p: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + t * b).collect();
            let sp = s.max(inf_norm(&p));
            if !out.iter().any(|y| inf_dist(&p, y) <= MERGE_TOL * sp) {
                out.push(p);
            }
        }
        true
    });
    if unbounded {
        return Ok(Walk::Unbounded);
    }
    if out.is_empty() {
        return Ok(Walk::Empty);
    }
    out.sort_by(|a, b| lex(a, b));
    Ok(Walk::Vertices(out))
}
