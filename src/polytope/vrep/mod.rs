//! Bounded polytopes kept in both representations — irredundant rows (facets) *and*
//! vertices — for the general engine in any small dimension.
//!
//! Why this exists: the edge walk of `enumerate.rs` decides boundedness with absolute
//! tolerances, and redundancy removal built on it dropped facets of ordinary 3-D cells, which
//! then were "unbounded". Here boundedness is never decided numerically. It is a structural
//! precondition: a [`VPoly`] starts from a bounded set (X, or a product of bounded sets, or an
//! invertible linear image of one) and is only ever *clipped* by half-spaces, and a clip of a
//! bounded polytope is bounded. Clipping needs no LP: the vertices of `P ∩ {a·x <= b}` are the
//! vertices of `P` that satisfy the row plus the points where the hyperplane meets the edges of
//! `P`, and every such point is the unique solution of `n - 1` facet rows of `P` and the new row:
//! the facets of an edge from a kept to a cut-off vertex, which are the facets tight at both
//! ends (a double-description step). The facets of the result are the rows whose tight
//! vertices span an `(n-1)`-dimensional affine set.
//!
//! Projections (pre-sets, input sets) use Fourier–Motzkin elimination whose candidate rows are
//! filtered by the same vertex test against the projected vertices (the projection of a polytope
//! is the hull of its projected vertices), so redundancy removal needs no LP either.
//!
//! Full-dimensionality is the one rule of the whole crate: the Chebyshev radius exceeds
//! `tol = FULLDIM_TOL × scale`, with `scale` the system's scale that the caller passes. It is
//! decided by two bounds from the vertices (half the smallest facet width is an upper bound
//! of the radius; the depth of the vertex centroid a lower one) and by one Chebyshev LP only
//! when they straddle `tol`. All tolerances below are relative to the same `scale`.

use super::linalg::{dot, inf_dist, inf_norm};
use super::lp::{minimize, Lp};
use super::rows::{binom, for_each_subset, Rows};
use super::{HalfSpace, Polytope, PolytopeError, Result};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

mod clip;
mod dedup;
mod facets;
mod fulldim;
mod points;
mod project;
mod steps;
mod support;
#[cfg(test)]
mod tests;
mod union;
mod volume;

use clip::with_scratch;
use dedup::{dedup_into, dedup_points};
use facets::{facet_rows, slack_matrix, FacetScratch, FinishScratch};
pub use points::Points;
pub(crate) use steps::affine_dim;
pub use steps::vrep_step_count;
use steps::{affine_dim_buf, flush_steps, rank_in_place, solve, solve_pivot, unit_rows};
use support::low_dim_hull;
pub use union::union_volume;

/// A candidate vertex is feasible when no row is violated by more than this × scale.
pub const VERTEX_FEAS_TOL: f64 = 1e-9;
/// Two vertices within this × scale (∞-norm) are one.
pub const VERTEX_MERGE_TOL: f64 = 1e-9;
/// A vertex lies on a row when its slack is at most this × scale (facet and face detection).
pub const VERTEX_TIGHT_TOL: f64 = 1e-8;
/// Rank tolerance of the affine-hull tests (on unit difference vectors).
pub const AFFINE_RANK_TOL: f64 = 1e-9;
/// The smallest pivot (a sine between unit normals) of the solve that places a clip's crossing
/// point; below it the solve's error can pass [`VERTEX_TIGHT_TOL`], and the crossing is
/// interpolated along its edge instead.
pub const CROSSING_PIVOT_TOL: f64 = 1e-6;
/// A row whose normal has norm below this (after the map that produced it) is constant.
pub const CONST_ROW_TOL: f64 = 1e-12;
/// Most subsets (or vertex pairs) one enumeration tries before it stops with an error that
/// names it.
pub const MAX_VREP_SUBSETS: usize = 2_000_000;

/// A bounded polytope with its facets and vertices (see the module docs).
#[derive(Debug, Clone)]
pub struct VPoly {
    /// Facet rows with unit normals, in the order they were found.
    rows: Rows,
    /// Vertices, sorted lexicographically.
    verts: Points,
    /// The facets tight at each vertex (slack within [`VERTEX_TIGHT_TOL`] × scale), as bit
    /// sets of `rows.m().div_ceil(64).max(1)` words per vertex; empty when not known. A clip
    /// reads them, and its result's come free from the slacks its facet test computed (so a
    /// chain of clips, as in an input set, computes them once).
    tight: Vec<u64>,
    /// The vertices are pairwise farther apart than this (∞-norm; 0 when not known): the
    /// merge tolerance of the deduplication that made them. A clip's deduplication skips
    /// the pairs of them (see [`dedup_into`]).
    apart: f64,
    /// The scale of every tolerance.
    scale: f64,
}

fn too_complex(op: &'static str, dim: usize) -> PolytopeError {
    PolytopeError::TooComplex { op, dim }
}

/// Lexicographic order by value (`-0.0 == 0.0`).
fn lex(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        match (x + 0.0).total_cmp(&(y + 0.0)) {
            std::cmp::Ordering::Equal => continue,
            o => return o,
        }
    }
    std::cmp::Ordering::Equal
}

impl VPoly {
    /// Dimension.
    pub fn dim(&self) -> usize {
        self.rows.n
    }

    /// The vertices, sorted lexicographically.
    pub fn vertices(&self) -> &Points {
        &self.verts
    }

    /// The scale of the tolerances.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The facet rows (unit normals).
    pub fn facets(&self) -> Vec<HalfSpace> {
        (0..self.rows.m())
            .map(|i| HalfSpace::new(self.rows.row(i).to_vec(), self.rows.b[i]))
            .collect()
    }

    /// The bounding box `(lo, hi)`.
    pub fn bbox(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.dim();
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        for v in &self.verts {
            for k in 0..n {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        (lo, hi)
    }

    /// Largest distance between two points, in the ∞-norm or the Euclidean norm.
    pub fn diameter(&self, euclid: bool) -> f64 {
        if !euclid {
            let (lo, hi) = self.bbox();
            return lo.iter().zip(&hi).fold(0.0, |m, (l, h)| m.max(h - l));
        }
        let mut d2 = 0.0f64;
        for (i, p) in self.verts.iter().enumerate() {
            for q in self.verts.iter().skip(i + 1) {
                d2 = d2.max(p.iter().zip(q).map(|(x, y)| (x - y) * (x - y)).sum());
            }
        }
        d2.sqrt()
    }

    /// Every vertex satisfies `p`'s rows (within the tight tolerance): `self ⊆ p`.
    pub fn inside(&self, p: &Polytope) -> bool {
        let tol = VERTEX_TIGHT_TOL * self.scale;
        (0..p.n_rows()).all(|r| {
            let a: Vec<f64> = (0..p.dim()).map(|c| p.a()[(r, c)]).collect();
            let nrm = dot(&a, &a).sqrt().max(f64::MIN_POSITIVE);
            self.verts
                .iter()
                .all(|v| (dot(&a, v) - p.b()[r]) / nrm <= tol)
        })
    }

    /// The H-representation: the facets with unit normals, sorted lexicographically. The
    /// coefficients are not rounded (rounding normals moves vertices where facets meet at a
    /// small angle by far more than the rounding); equal sets are recognised by keys on a grid.
    pub fn polytope(&self) -> Polytope {
        let n = self.dim();
        // coefficient `j` of row `i`, the right-hand side as coefficient `n` (`-0.0` is `0.0`)
        let key = |i: usize, j: usize| {
            if j < n {
                self.rows.row(i)[j] + 0.0
            } else {
                self.rows.b[i] + 0.0
            }
        };
        let mut idx: Vec<usize> = (0..self.rows.m()).collect();
        idx.sort_by(|&x, &y| {
            (0..=n)
                .map(|j| key(x, j).total_cmp(&key(y, j)))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        idx.dedup_by(|x, y| (0..=n).all(|j| key(*x, j) == key(*y, j)));
        let mut out = Rows::with_capacity(n, idx.len());
        let mut buf = vec![0.0; n];
        for &i in &idx {
            for (j, o) in buf.iter_mut().enumerate() {
                *o = key(i, j);
            }
            out.push(&buf, key(i, n));
        }
        out.to_poly()
    }

    /// `x` satisfies every facet row within the tight tolerance.
    pub fn contains_point(&self, x: &[f64]) -> bool {
        let tol = VERTEX_TIGHT_TOL * self.scale;
        (0..self.rows.m()).all(|i| self.rows.slack(i, x) <= tol)
    }
}
