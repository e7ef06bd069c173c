//! Projections and images of a [`VPoly`]: onto the first `k` coordinates by the hull of the
//! projected vertices (`k <= 2`) or by Fourier–Motzkin elimination with vertex-filtered rows,
//! and the image under an invertible affine map.

use super::*;

impl VPoly {
    /// Projection onto the first `k` coordinates (bounded, so exact by Fourier–Motzkin with
    /// vertex-filtered rows; onto 1 or 2 coordinates — the input sets of systems with one or two
    /// inputs, the pre-sets of planar ones — the hull of the projected vertices, which needs
    /// no elimination at all); `None` when not full-dimensional in `R^k`.
    pub fn project(&self, k: usize) -> Result<Option<VPoly>> {
        let n = self.dim();
        if k == n {
            return Ok(Some(self.clone()));
        }
        let s = self.scale;
        if k <= 2 {
            let mut pts = Points::with_capacity(k, self.verts.len());
            for v in &self.verts {
                pts.push(&v[..k]);
            }
            let out = low_dim_hull(&dedup_points(pts, s), k, s);
            flush_steps();
            return out;
        }
        self.project_fm(k)
    }

    /// [`VPoly::project`] by Fourier–Motzkin elimination (any `k < n`).
    pub(super) fn project_fm(&self, k: usize) -> Result<Option<VPoly>> {
        let n = self.dim();
        let s = self.scale;
        let mut cur = self.rows.clone();
        let mut pts = self.verts.clone();
        let mut sc = FacetScratch::default();
        let mut slack = Vec::new();
        while cur.n > k {
            let j = cur.n - 1;
            let mut cut = Points::with_capacity(j, pts.len());
            for p in &pts {
                cut.push(&p[..j]);
            }
            pts = dedup_points(cut, s);
            let raw = fm_step(&cur, j);
            let Ok(unit) = unit_rows(&raw, s) else {
                return Ok(None);
            };
            // keep the rows that are facets of the projection (the hull of `pts`)
            slack_matrix(&unit, &pts, &mut slack);
            facet_rows(&unit, &pts, &slack, s, None, &mut sc);
            let keep = &sc.keep;
            cur = unit.select(keep);
            if keep.len() > 4096 {
                return Err(too_complex("projection", n));
            }
        }
        let out = VPoly::finish(cur, pts, s);
        flush_steps();
        out
    }

    /// The image `{M x + t}` under an invertible map, given by its inverse `Minv` (rows
    /// `a·x <= b` become `a Minv · (y - t) <= b`).
    pub fn affine_image(&self, m: &[f64], minv: &[f64], t: &[f64]) -> VPoly {
        let n = self.dim();
        let mut rows = Rows::new(n);
        let mut buf = vec![0.0; n];
        for i in 0..self.rows.m() {
            let a = self.rows.row(i);
            for c in 0..n {
                buf[c] = (0..n).map(|r| a[r] * minv[r * n + c]).sum();
            }
            let b = self.rows.b[i] + dot(&buf, t);
            rows.push(&buf, b);
        }
        let rows = unit_rows(&rows, self.scale).unwrap_or_else(|_| Rows::new(n));
        let mut verts = Points::with_capacity(n, self.verts.len());
        for v in &self.verts {
            verts
                .push_iter((0..n).map(|r| (0..n).map(|c| m[r * n + c] * v[c]).sum::<f64>() + t[r]));
        }
        VPoly {
            rows,
            verts: dedup_points(verts, self.scale),
            tight: Vec::new(),
            apart: VERTEX_MERGE_TOL * self.scale,
            scale: self.scale,
        }
    }
}

/// One Fourier–Motzkin step eliminating the last coordinate `j` (rows unit normal).
pub(super) fn fm_step(r: &Rows, j: usize) -> Rows {
    let n = r.n;
    let mut out = Rows::new(n - 1);
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for i in 0..r.m() {
        let v = r.row(i)[j];
        if v > super::super::FM_ZERO {
            pos.push(i);
        } else if v < -super::super::FM_ZERO {
            neg.push(i);
        } else {
            out.push(&r.row(i)[..j], r.b[i]);
        }
    }
    let mut buf = vec![0.0; n - 1];
    for &p in &pos {
        let cp = r.row(p)[j];
        for &q in &neg {
            let cq = -r.row(q)[j];
            for c in 0..n - 1 {
                buf[c] = r.row(p)[c] / cp + r.row(q)[c] / cq;
            }
            out.push(&buf, r.b[p] / cp + r.b[q] / cq);
        }
    }
    out
}
