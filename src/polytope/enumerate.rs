//! LP-free vertex enumeration and boundedness test for small dimensions.
//!
//! A vertex of `{x : A x <= b}` is a feasible point where `n` linearly independent rows are
//! tight. Rather than trying every `n`-subset of rows, [`walk`] enumerates candidate *edges*
//! (at most [`MAX_SUBSETS`] of them): every `(n - 1)`-subset of
//! independent rows defines a line, and the line's feasible interval (one pass over the other
//! rows) is an edge, a vertex or nothing. A non-empty bounded polytope of dimension >= 1 has
//! every vertex on an edge, and every edge lies on such a line, so the interval ends are all
//! the vertices; an interval that is infinite at one end is an unbounded edge, which a pointed
//! unbounded polyhedron always has. One pass therefore gives the vertices and decides
//! boundedness with `C(m, n - 1)` small solves.

use super::linalg::{dot, inf_dist, inf_norm, null_dir, rank_and_null, solve, SING_TOL};
use super::rows::{binom, for_each_subset, Rows, FEAS_TOL, MAX_SUBSETS, MERGE_TOL, RAY_TOL};
use super::{PolytopeError, Result};

/// Whether [`walk`] on these rows is within [`MAX_SUBSETS`].
pub(crate) fn enumerable(r: &Rows) -> bool {
    binom(r.m(), r.n.saturating_sub(1)) <= MAX_SUBSETS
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

/// Largest dimension in which the engine prefers vertex enumeration to LPs (bounding boxes,
/// redundancy, containment, projections onto 1 or 2 coordinates).
pub const MAX_WALK_DIM: usize = 4;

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
    // interval ends, n coordinates each
    let mut cand: Vec<f64> = Vec::with_capacity(8 * n * m);
    let mut unbounded = false;
    let mut sub = vec![0.0; n * n];
    let mut rhs = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut in_sub = vec![false; m];
    for_each_subset(m, n - 1, |idx| {
        if !null_dir(n, |k| r.row(idx[k]), &mut d) {
            return true;
        }
        // a point on the line: rows of the subset tight, and d · x = 0
        for (k, &i) in idx.iter().enumerate() {
            sub[k * n..(k + 1) * n].copy_from_slice(r.row(i));
            rhs[k] = r.b[i];
        }
        sub[(n - 1) * n..n * n].copy_from_slice(&d);
        rhs[n - 1] = 0.0;
        if solve(n, &mut sub, &mut rhs).is_none() {
            return true;
        }
        let x = &rhs;
        let sc = s.max(inf_norm(x));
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
            let alpha = dot(row, &d);
            let beta = r.b[k] - dot(row, x);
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
            cand.extend(x.iter().zip(d.iter()).map(|(a, b)| a + t * b));
        }
        true
    });
    if unbounded {
        return Ok(Walk::Unbounded);
    }
    if cand.is_empty() {
        return Ok(Walk::Empty);
    }
    Ok(Walk::Vertices(dedup_points(cand, n, s)))
}

/// The distinct points (within [`MERGE_TOL`] × scale, ∞-norm) of a flat list, sorted
/// lexicographically: a sweep over the points sorted by their first coordinate compares each
/// point only with kept points whose first coordinate is within the tolerance.
fn dedup_points(flat: Vec<f64>, n: usize, s: f64) -> Vec<Vec<f64>> {
    let mut pts: Vec<&[f64]> = flat.chunks_exact(n).collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut kept: Vec<Vec<f64>> = Vec::new();
    for p in pts {
        let tol = MERGE_TOL * s.max(inf_norm(p));
        let dup = kept
            .iter()
            .rev()
            .take_while(|k| k[0] >= p[0] - tol)
            .any(|k| inf_dist(k, p) <= tol);
        if !dup {
            kept.push(p.to_vec());
        }
    }
    kept.sort_by(|a, b| lex(a, b));
    kept
}
