//! The exact volume of a [`VPoly`] by its face lattice.

use super::super::linalg::Orthonormal;
use super::*;

impl VPoly {
    /// The exact volume, by the face lattice: `vol_d(F) = (1/d) Σ h(p, G) vol_{d-1}(G)` over the
    /// facets `G` of a face `F` that miss its first vertex `p`, `h` the distance of `p` to `G`.
    pub fn volume(&self) -> f64 {
        let n = self.dim();
        let tol = VERTEX_TIGHT_TOL * self.scale;
        // the vertex set of every facet
        let sets: Vec<Vec<usize>> = (0..self.rows.m())
            .map(|i| {
                (0..self.verts.len())
                    .filter(|&k| {
                        (self.rows.b[i] - dot(self.rows.row(i), &self.verts[k])).abs() <= tol
                    })
                    .collect()
            })
            .collect();
        let all: Vec<usize> = (0..self.verts.len()).collect();
        let mut memo = std::collections::HashMap::new();
        let v = face_volume(&self.verts, &sets, &all, n, &mut memo);
        flush_steps();
        v
    }
}

/// Volume of the face with vertex set `face` (indices) of dimension `d`.
pub(super) fn face_volume(
    verts: &Points,
    facets: &[Vec<usize>],
    face: &[usize],
    d: usize,
    memo: &mut std::collections::HashMap<Vec<usize>, f64>,
) -> f64 {
    if d == 0 {
        return 1.0;
    }
    if let Some(v) = memo.get(face) {
        return *v;
    }
    let n = verts.dim();
    let vol = if d == 1 {
        let mut best = 0.0f64;
        for (i, &p) in face.iter().enumerate() {
            for &q in &face[i + 1..] {
                let l: f64 = verts[p]
                    .iter()
                    .zip(&verts[q])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum();
                best = best.max(l.sqrt());
            }
        }
        best
    } else {
        // the sub-faces of dimension d - 1: intersections with the facets
        let mut subs: Vec<Vec<usize>> = Vec::new();
        for g in facets {
            let s: Vec<usize> = face.iter().filter(|k| g.contains(k)).copied().collect();
            if s.len() < d || s.len() == face.len() || subs.contains(&s) {
                continue;
            }
            let pts: Vec<&[f64]> = s.iter().map(|&k| &verts[k]).collect();
            if affine_dim(&pts, n) + 1 == d {
                subs.push(s);
            }
        }
        let apex = face[0];
        let mut total = 0.0;
        for s in &subs {
            if s.contains(&apex) {
                continue;
            }
            let h = dist_to_affine(&verts[apex], s.iter().map(|&k| &verts[k]));
            total += h * face_volume(verts, facets, s, d - 1, memo);
        }
        total / d as f64
    };
    memo.insert(face.to_vec(), vol);
    vol
}

/// Distance from `p` to the affine hull of some points (the kernel's Gram–Schmidt on their
/// differences).
pub(super) fn dist_to_affine<'a>(p: &[f64], pts: impl Iterator<Item = &'a [f64]>) -> f64 {
    let pts: Vec<&[f64]> = pts.collect();
    let o = pts[0];
    let mut basis = Orthonormal::new(AFFINE_RANK_TOL);
    for q in &pts[1..] {
        let d: Vec<f64> = q.iter().zip(o).map(|(a, b)| a - b).collect();
        basis.push(&d);
    }
    let mut r: Vec<f64> = p.iter().zip(o).map(|(a, b)| a - b).collect();
    basis.residual(&mut r);
    dot(&r, &r).sqrt()
}
