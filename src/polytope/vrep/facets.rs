//! A [`VPoly`] from rows and candidate vertices: the enumeration of every `n`-subset of
//! rows, the product of two polytopes, and the step every construction ends with, which
//! keeps the facets among the rows (the rows whose tight vertices span `n - 1` dimensions),
//! the extreme points among the candidates, and decides full-dimensionality.

use super::*;

/// The slacks `b_i - a_i · v_k` of every row at every point, row-major (`i * verts.len() + k`),
/// into `out`: computed once and read by the facet, vertex and full-dimensionality tests of a
/// result.
pub(super) fn slack_matrix(r: &Rows, verts: &Points, out: &mut Vec<f64>) {
    out.clear();
    out.reserve(r.m() * verts.len());
    for i in 0..r.m() {
        let (a, b) = (r.row(i), r.b[i]);
        out.extend(verts.iter().map(|v| b - dot(a, v)));
    }
}

/// Indices of the rows that carry facets of the hull of `verts` (rows valid for it): the
/// vertices tight on the row span `n - 1` dimensions. Rows with the same tight set (parallel
/// duplicates) count once, the first. `slack`: [`slack_matrix`] of `r` and `verts`.
///
/// `kept` (after a clip, the clipping row last): the points strictly inside the clipping row,
/// which are vertices of the parent polytope. A facet of the parent (any row but the last)
/// tight at one of them keeps a neighbourhood of that vertex in its plane, so it is a facet
/// of the clipped polytope without the rank test.
pub(super) fn facet_rows(
    r: &Rows,
    verts: &Points,
    slack: &[f64],
    s: f64,
    kept: Option<&[bool]>,
    sc: &mut FacetScratch,
) {
    let n = r.n;
    let nv = verts.len();
    let tol = VERTEX_TIGHT_TOL * s;
    let FacetScratch {
        keep,
        seen,
        bits,
        tight,
        buf,
    } = sc;
    keep.clear();
    // the tight sets of the rows kept so far, as bit sets of `words` words each
    let words = nv.div_ceil(64).max(1);
    seen.clear();
    bits.clear();
    bits.resize(words, 0);
    let last = r.m().saturating_sub(1);
    for i in 0..r.m() {
        tight.clear();
        tight.extend((0..nv).filter(|&k| slack[i * nv + k].abs() <= tol));
        if tight.len() < n.max(1) {
            continue;
        }
        bits.iter_mut().for_each(|w| *w = 0);
        for &k in tight.iter() {
            bits[k / 64] |= 1 << (k % 64);
        }
        if seen.chunks_exact(words).any(|w| w == bits.as_slice()) {
            continue;
        }
        // A facet of the clipped polytope's parent with a vertex strictly inside the clipping
        // row keeps an (n-1)-dimensional part: a facet still.
        let whole = kept.is_some_and(|kept| i < last && tight.iter().any(|&k| kept[k]));
        let mut spans = || {
            let t = &*tight;
            affine_dim_buf(t.len(), |j| &verts[t[j]], n, AFFINE_RANK_TOL, buf)
        };
        if whole || spans() + 1 == n {
            keep.push(i);
            seen.extend_from_slice(bits);
        }
    }
}

/// The buffers of [`facet_rows`]; `keep` holds its result, the indices of the facet rows.
#[derive(Default)]
pub(super) struct FacetScratch {
    pub(super) keep: Vec<usize>,
    seen: Vec<u64>,
    bits: Vec<u64>,
    tight: Vec<usize>,
    buf: Vec<f64>,
}

/// The buffers of [`VPoly::finish_clip`].
#[derive(Default)]
pub(super) struct FinishScratch {
    order: [Vec<usize>; 3],
    verts: Points,
    kept: Vec<bool>,
    slack: Vec<f64>,
    extreme: Vec<bool>,
    flat: Vec<f64>,
    facets: FacetScratch,
}

impl VPoly {
    /// The bounded set `{x : rows}` by trying every `n`-subset of rows. The caller guarantees
    /// that the rows bound the set (X's rows, say). `None` when the set is not
    /// full-dimensional.
    pub fn from_bounded_rows(p: &Polytope, scale: f64) -> Result<Option<VPoly>> {
        VPoly::enumerate_rows(&Rows::raw(p), scale)
    }

    /// [`VPoly::from_bounded_rows`] on rows in any scaling.
    pub(super) fn enumerate_rows(r: &Rows, scale: f64) -> Result<Option<VPoly>> {
        let Ok(r) = unit_rows(r, scale) else {
            return Ok(None);
        };
        let (n, m) = (r.n, r.m());
        if n == 0 {
            return Ok(None);
        }
        if binom(m, n) > MAX_VREP_SUBSETS {
            return Err(too_complex("vertex enumeration", n));
        }
        let feas = VERTEX_FEAS_TOL * scale;
        let mut cand = Points::new(n);
        let mut mat = vec![0.0; n * n];
        let mut rhs = vec![0.0; n];
        for_each_subset(m, n, |idx| {
            for (k, &i) in idx.iter().enumerate() {
                mat[k * n..(k + 1) * n].copy_from_slice(r.row(i));
                rhs[k] = r.b[i];
            }
            if solve(n, &mut mat, &mut rhs).is_some()
                && rhs.iter().all(|v| v.is_finite())
                && (0..m).all(|k| r.slack(k, &rhs) <= feas)
            {
                cand.push(&rhs);
            }
            true
        });
        let out = VPoly::finish(r, cand, scale);
        flush_steps();
        out
    }

    /// The product `self × other` (facets and vertices of both, lifted).
    pub fn product(&self, other: &VPoly) -> VPoly {
        let (n1, n2) = (self.dim(), other.dim());
        let mut rows = Rows::with_capacity(n1 + n2, self.rows.m() + other.rows.m());
        let mut buf = vec![0.0; n1 + n2];
        for i in 0..self.rows.m() {
            buf.iter_mut().for_each(|v| *v = 0.0);
            buf[..n1].copy_from_slice(self.rows.row(i));
            rows.push(&buf, self.rows.b[i]);
        }
        for i in 0..other.rows.m() {
            buf.iter_mut().for_each(|v| *v = 0.0);
            buf[n1..].copy_from_slice(other.rows.row(i));
            rows.push(&buf, other.rows.b[i]);
        }
        // Both lists are sorted, so their products in this order are too.
        let mut verts = Points::with_capacity(n1 + n2, self.verts.len() * other.verts.len());
        for p in &self.verts {
            for q in &other.verts {
                verts.push_iter(p.iter().chain(q).copied());
            }
        }
        debug_assert!(verts.to_vec().windows(2).all(|w| lex(&w[0], &w[1]).is_lt()));
        VPoly {
            rows,
            verts,
            tight: Vec::new(),
            // a pair of products differs in a factor, by more than that factor's tolerance
            apart: self.apart.min(other.apart),
            scale: self.scale.max(other.scale),
        }
    }

    /// Keeps the facets among `r` for the vertices `cand` and decides full-dimensionality.
    pub(super) fn finish(r: Rows, mut cand: Points, scale: f64) -> Result<Option<VPoly>> {
        with_scratch(|sc| VPoly::finish_clip(&r, &mut cand, 0, scale, false, &mut sc.finish))
    }

    /// [`VPoly::finish`]; `clip`: `r`'s last row is the row of a clip of a polytope whose
    /// facets are the other rows, so the points strictly inside it are vertices and the
    /// facets they alone span are facets (see [`facet_rows`]).
    /// `cand` is the scratch list of candidates (its `-0.0`s become `0.0`), the first `old`
    /// of them pairwise apart ([`dedup_into`]); `sc` the buffers.
    pub(super) fn finish_clip(
        r: &Rows,
        cand: &mut Points,
        old: usize,
        scale: f64,
        clip: bool,
        sc: &mut FinishScratch,
    ) -> Result<Option<VPoly>> {
        let n = r.n;
        let FinishScratch {
            order,
            verts,
            kept,
            slack,
            extreme,
            flat,
            facets,
        } = sc;
        dedup_into(cand, scale, old, order, verts);
        let verts = &*verts;
        if verts.len() < n + 1 {
            return Ok(None);
        }
        if affine_dim_buf(verts.len(), |i| &verts[i], n, AFFINE_RANK_TOL, flat) < n {
            return Ok(None);
        }
        let tol = VERTEX_TIGHT_TOL * scale;
        kept.clear();
        if clip {
            let last = r.m() - 1;
            kept.extend(verts.iter().map(|v| r.slack(last, v) < -tol));
        }
        let nv = verts.len();
        slack_matrix(r, verts, slack);
        facet_rows(r, verts, slack, scale, clip.then_some(&kept[..]), facets);
        let keep = &facets.keep;
        let rows = r.select(keep);
        if rows.m() < n + 1 {
            return Ok(None);
        }
        // Points that are not extreme (projections of interior points of a lifted set, or
        // candidates inside a facet) are dropped: a vertex has `n` independent tight facets.
        // After a clip every candidate is a vertex (a vertex of the parent that satisfies the
        // row, or the crossing of one of the parent's edges with the row's hyperplane, which
        // meets the edge in that one point), so the test is left out.
        extreme.clear();
        extreme.extend((0..nv).map(|j| {
            if clip {
                return true;
            }
            flat.clear();
            let mut k = 0;
            for (i, &row) in keep.iter().enumerate() {
                if slack[row * nv + j].abs() <= tol {
                    flat.extend_from_slice(rows.row(i));
                    k += 1;
                }
            }
            k >= n && rank_in_place(k, n, flat, AFFINE_RANK_TOL) == n
        }));
        // The upper bound of the Chebyshev radius of `full_dim`, from the slacks: the width
        // across a facet is its largest slack at a vertex.
        let min_width = keep
            .iter()
            .map(|&row| {
                (0..nv)
                    .filter(|&j| extreme[j])
                    .map(|j| slack[row * nv + j])
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        let mut tight = Vec::new();
        let verts = if clip {
            // every candidate is a vertex: the tight sets of the result's facets are read off
            // the slacks
            let words = keep.len().div_ceil(64).max(1);
            tight.resize(nv * words, 0u64);
            for (i, &row) in keep.iter().enumerate() {
                for k in 0..nv {
                    if slack[row * nv + k].abs() <= tol {
                        tight[k * words + i / 64] |= 1 << (i % 64);
                    }
                }
            }
            verts.clone()
        } else {
            let mut out = Points::with_capacity(n, nv);
            for (v, _) in verts.iter().zip(extreme.iter()).filter(|(_, &e)| e) {
                out.push(v);
            }
            out
        };
        let p = VPoly {
            rows,
            verts,
            tight,
            apart: VERTEX_MERGE_TOL * scale,
            scale,
        };
        Ok(if p.full_dim_within(min_width)? {
            Some(p)
        } else {
            None
        })
    }
}
