//! Full-dimensionality of a [`VPoly`]: its Chebyshev radius against `FULLDIM_TOL` × scale,
//! decided by two bounds from the vertices and, only when they straddle the tolerance, by one
//! Chebyshev LP.

use super::*;

impl VPoly {
    /// Chebyshev radius `> FULLDIM_TOL × scale`, by the vertex bounds or one LP.
    pub(super) fn full_dim(&self) -> Result<bool> {
        let r = &self.rows;
        // the width across every facet
        let mut min_width = f64::INFINITY;
        for i in 0..r.m() {
            let lo = self
                .verts
                .iter()
                .map(|v| dot(r.row(i), v))
                .fold(f64::INFINITY, f64::min);
            min_width = min_width.min(r.b[i] - lo);
        }
        self.full_dim_within(min_width)
    }

    /// [`VPoly::full_dim`] given the smallest width of the set across one of its facets.
    pub(super) fn full_dim_within(&self, min_width: f64) -> Result<bool> {
        let tol = super::super::FULLDIM_TOL * self.scale;
        let n = self.dim();
        let r = &self.rows;
        // Upper bound: a ball of radius ρ inside needs width >= 2ρ across every facet.
        if min_width <= 2.0 * tol {
            return Ok(false);
        }
        // Lower bound: the depth of the vertex centroid.
        let mut c = vec![0.0; n];
        for v in &self.verts {
            for (ci, vi) in c.iter_mut().zip(v) {
                *ci += vi;
            }
        }
        c.iter_mut().for_each(|v| *v /= self.verts.len() as f64);
        let depth = (0..r.m())
            .map(|i| r.b[i] - dot(r.row(i), &c))
            .fold(f64::INFINITY, f64::min);
        if depth > tol {
            return Ok(true);
        }
        // The Chebyshev LP: max t s.t. a_i · x + t <= b_i (unit normals).
        let mut a = Vec::with_capacity(r.m() * (n + 1));
        for i in 0..r.m() {
            a.extend_from_slice(r.row(i));
            a.push(1.0);
        }
        let mut obj = vec![0.0; n + 1];
        obj[n] = -1.0;
        match minimize(&obj, &a, &r.b)? {
            Lp::Optimal { x, .. } => Ok(x[n] > tol),
            Lp::Infeasible => Ok(false),
            Lp::Unbounded => Err(PolytopeError::Solver(
                "the Chebyshev LP of a bounded cell is unbounded".into(),
            )),
        }
    }
}
