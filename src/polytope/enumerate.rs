//! LP-free vertex and recession-ray enumeration for small dimensions.
//!
//! A vertex of `{x : A x <= b}` is a feasible point where `n` linearly independent rows are
//! tight, so trying every `n`-subset of rows finds them all (`C(m, n)` small dense solves; at
//! most [`MAX_SUBSETS`]). The set is bounded iff its recession cone `{d : A d <= 0}` is `{0}`:
//! the cone is `{0}` iff `A` has rank `n` and the cone has no extreme ray, and an extreme ray
//! spans the null space of `n - 1` independent rows, so trying every `(n - 1)`-subset decides
//! boundedness exactly (up to [`RAY_TOL`]).

use super::rows::{
    binom, for_each_subset, inf_dist, inf_norm, rank_and_null, solve, Rows, FEAS_TOL, MAX_SUBSETS,
    MERGE_TOL, RAY_TOL, SING_TOL,
};
use super::{PolytopeError, Result};

/// Whether vertex enumeration of these rows is within [`MAX_SUBSETS`].
pub(crate) fn enumerable(r: &Rows) -> bool {
    binom(r.m(), r.n) <= MAX_SUBSETS && binom(r.m(), r.n.saturating_sub(1)) <= MAX_SUBSETS
}

/// The vertices of a normalised row set, lexicographically sorted, without duplicates (no
/// boundedness check: an unbounded set yields the vertices it has).
pub(crate) fn vertices(r: &Rows) -> Result<Vec<Vec<f64>>> {
    let n = r.n;
    if !enumerable(r) {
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

/// Whether the recession cone `{d : A d <= 0}` contains a non-zero direction.
pub(crate) fn has_recession(r: &Rows) -> Result<bool> {
    let n = r.n;
    if n == 0 {
        return Ok(false);
    }
    if r.m() < n + 1 {
        return Ok(true);
    }
    if !enumerable(r) {
        return Err(PolytopeError::UnsupportedDimension {
            op: "boundedness test",
            dim: n,
            max: 4,
        });
    }
    let (rank, _) = rank_and_null(r.m(), n, &r.a, SING_TOL);
    if rank < n {
        return Ok(true);
    }
    let mut found = false;
    let mut sub = vec![0.0; (n - 1) * n];
    for_each_subset(r.m(), n - 1, |idx| {
        let d = if n == 1 {
            vec![1.0]
        } else {
            for (k, &i) in idx.iter().enumerate() {
                sub[k * n..(k + 1) * n].copy_from_slice(r.row(i));
            }
            match rank_and_null(n - 1, n, &sub, SING_TOL) {
                (_, Some(d)) => d,
                _ => return true,
            }
        };
        for sign in [1.0, -1.0] {
            if (0..r.m()).all(|k| sign * super::rows::dot(r.row(k), &d) <= RAY_TOL) {
                found = true;
                return false;
            }
        }
        true
    });
    Ok(found)
}
