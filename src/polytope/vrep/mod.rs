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
//! Projections (pre-sets, labels) use Fourier–Motzkin elimination whose candidate rows are
//! filtered by the same vertex test against the projected vertices (the projection of a polytope
//! is the hull of its projected vertices), so redundancy removal needs no LP either.
//!
//! Full-dimensionality is the one rule of the whole crate: the Chebyshev radius exceeds
//! `tol = FULLDIM_TOL × scale`, with `scale` the system's scale that the caller passes. It is
//! decided by two bounds from the vertices (half the smallest facet width is an upper bound
//! of the radius; the depth of the vertex centroid a lower one) and by one Chebyshev LP only
//! when they straddle `tol`. All tolerances below are relative to the same `scale`.

use super::lp::{minimize, Lp};
use super::rows::{binom, dot, for_each_subset, inf_dist, inf_norm, Rows};
use super::{Polytope, PolytopeError, Result};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

mod points;
mod support;
mod union;

pub use points::Points;
use support::low_dim_hull;
pub use union::union_volume;

/// Dense solves and rank tests of this module, all threads (flushed from [`STEPS_LOCAL`] at
/// the end of every public operation, so that the hot loops do not share a counter).
static STEPS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static STEPS_LOCAL: Cell<u64> = const { Cell::new(0) };
}

/// The number of vertex-enumeration steps (dense `n × n` solves and rank tests) this module
/// has done so far, all threads; take differences to count the steps of one operation. Like
/// [`super::lp_count`], a measure of work that does not depend on the machine's load.
pub fn vrep_step_count() -> u64 {
    flush_steps();
    STEPS.load(Ordering::Relaxed)
}

fn flush_steps() {
    let k = STEPS_LOCAL.with(|c| c.replace(0));
    if k > 0 {
        STEPS.fetch_add(k, Ordering::Relaxed);
    }
}

/// [`super::rows::solve`], counted.
fn solve(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<()> {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
    super::rows::solve(n, m, r)
}

/// [`super::rows::solve_pivot`], counted.
fn solve_pivot(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<f64> {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
    super::rows::solve_pivot(n, m, r)
}

/// The rank of the row-major `m × n` matrix `a`, eliminated in place by Gaussian elimination
/// with complete pivoting (the largest remaining entry of the whole remaining block is the
/// next pivot; the rank is the number of pivots of magnitude at least `tol`). Counted.
///
/// Why complete pivoting: with pivots chosen column by column, a column whose remaining
/// entries are all round-off (the in-plane directions of a facet whose normal is nearly
/// orthogonal to a coordinate, such as a label row with tiny state coefficients) gives a tiny
/// pivot above `tol`, whose division amplifies the round-off of the other columns past `tol`:
/// eight vertices of one facet of a 4-D lifted set came out of rank 4, and the facet was lost.
fn rank_in_place(m: usize, n: usize, a: &mut [f64], tol: f64) -> usize {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
    // The columns not yet pivoted on, as a bit set: a `VPoly` has at most 64 coordinates (a
    // 64-cube has 2^64 vertices), and a wider matrix is reduced to its first 64 columns,
    // which bounds its rank from below.
    let mut free: u64 = if n >= 64 { u64::MAX } else { (1u64 << n) - 1 };
    let mut row = 0;
    while row < m && free != 0 {
        let (mut best, mut pr, mut pc) = (0.0f64, row, 0);
        for r in row..m {
            let mut f = free;
            while f != 0 {
                let c = f.trailing_zeros() as usize;
                f &= f - 1;
                let v = a[r * n + c].abs();
                if v > best {
                    (best, pr, pc) = (v, r, c);
                }
            }
        }
        if best < tol {
            break;
        }
        if pr != row {
            for j in 0..n {
                a.swap(row * n + j, pr * n + j);
            }
        }
        free &= !(1u64 << pc);
        let d = a[row * n + pc];
        for r in row + 1..m {
            let f = a[r * n + pc] / d;
            if f != 0.0 {
                let mut cols = free;
                while cols != 0 {
                    let c = cols.trailing_zeros() as usize;
                    cols &= cols - 1;
                    a[r * n + c] -= f * a[row * n + c];
                }
                a[r * n + pc] = 0.0;
            }
        }
        row += 1;
    }
    row
}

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
    /// chain of clips, as in a label, computes them once).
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

/// The distinct points of a list (within [`VERTEX_MERGE_TOL`] × scale), sorted.
fn dedup_points(mut pts: Points, s: f64) -> Points {
    let mut out = Points::new(pts.dim());
    dedup_into(&mut pts, s, 0, &mut Default::default(), &mut out);
    out
}

/// `inf_dist(x, y) <= tol`, stopping at the first coordinate that differs by more (a NaN
/// difference counts as none, as in [`inf_dist`]).
fn within(x: &[f64], y: &[f64], tol: f64) -> bool {
    // (from the last coordinate: the first ones of a lifted set, the inputs, repeat)
    let over = |d: f64| d.partial_cmp(&tol) == Some(std::cmp::Ordering::Greater);
    x.iter().zip(y).rev().all(|(a, b)| !over((a - b).abs()))
}

/// [`dedup_points`] of `pts` (whose `-0.0`s it makes `0.0`) into `out`, with `bufs` for the
/// indices. The points are sorted by their first coordinate (stably), a point within the
/// tolerance of one kept before it is dropped, and the kept ones are sorted lexicographically.
///
/// `old`: the first `old` points are sorted lexicographically and pairwise farther apart than
/// the tolerance (the vertices a clip keeps), so one of them is only compared with the kept
/// others, and both sorts only sort the others and merge: the result is the same (the kept
/// points are distinct, so their lexicographic order is one), and a clip's few new points
/// are most of the work.
fn dedup_into(pts: &mut Points, s: f64, old: usize, bufs: &mut [Vec<usize>; 3], out: &mut Points) {
    pts.coords_mut().iter_mut().for_each(|v| *v += 0.0);
    let [order, fresh, tmp] = bufs;
    let (len, old) = (pts.len(), old.min(pts.len()));
    let first = |a: usize, b: usize| pts[a][0].total_cmp(&pts[b][0]);
    debug_assert!((1..old).all(|i| lex(&pts[i - 1], &pts[i]).is_lt()));
    order.clear();
    if old == 0 {
        order.extend(0..len);
        order.sort_by(|&a, &b| first(a, b));
    } else {
        // the stable sort: the old points are in order, and come first among equal keys
        tmp.clear();
        tmp.extend(old..len);
        tmp.sort_by(|&a, &b| first(a, b));
        let (mut i, mut j) = (0, 0);
        while i < old || j < tmp.len() {
            if i < old && (j == tmp.len() || first(tmp[j], i).is_ge()) {
                order.push(i);
                i += 1;
            } else {
                order.push(tmp[j]);
                j += 1;
            }
        }
    }
    let tol = VERTEX_MERGE_TOL * s;
    // Whether `p` is within the tolerance of a kept point among `ks` (in the order above, so
    // the ones whose first coordinates are close are the last ones).
    let dup = |ks: &[usize], p: &[f64]| {
        ks.iter()
            .rev()
            .take_while(|&&k| pts[k][0] >= p[0] - tol)
            .any(|&k| within(&pts[k], p, tol))
    };
    // `order` becomes the kept indices, in place: `kept` of them come first; `fresh`, the kept
    // ones from `old` on
    fresh.clear();
    let mut kept = 0;
    for j in 0..order.len() {
        let i = order[j];
        let p = &pts[i];
        let is_dup = if i < old {
            dup(fresh, p)
        } else {
            dup(&order[..kept], p)
        };
        if !is_dup {
            order[kept] = i;
            kept += 1;
            if i >= old {
                fresh.push(i);
            }
        }
    }
    order.truncate(kept);
    out.reset(pts.dim());
    if old == 0 {
        order.sort_by(|&a, &b| lex(&pts[a], &pts[b]));
        for &i in order.iter() {
            out.push(&pts[i]);
        }
        return;
    }
    // the kept old points in index order (which is their lexicographic order), merged with
    // the kept new ones sorted
    tmp.clear();
    tmp.extend(order.iter().filter(|&&i| i < old));
    tmp.sort_unstable();
    fresh.sort_by(|&a, &b| lex(&pts[a], &pts[b]));
    let (mut i, mut j) = (0, 0);
    while i < tmp.len() || j < fresh.len() {
        if i < tmp.len() && (j == fresh.len() || lex(&pts[tmp[i]], &pts[fresh[j]]).is_lt()) {
            out.push(&pts[tmp[i]]);
            i += 1;
        } else {
            out.push(&pts[fresh[j]]);
            j += 1;
        }
    }
}

/// The dimension of the affine hull of some points of `R^n`.
pub(crate) fn affine_dim(pts: &[&[f64]], n: usize) -> usize {
    affine_dim_tol(pts, n, AFFINE_RANK_TOL)
}

/// [`affine_dim`] with a rank tolerance.
fn affine_dim_tol(pts: &[&[f64]], n: usize, tol: f64) -> usize {
    let mut buf = Vec::new();
    affine_dim_buf(pts.len(), |i| pts[i], n, tol, &mut buf)
}

/// [`affine_dim_tol`] of `count` points given by `pt`, with the difference vectors in `buf`.
fn affine_dim_buf<'a>(
    count: usize,
    pt: impl Fn(usize) -> &'a [f64],
    n: usize,
    tol: f64,
    buf: &mut Vec<f64>,
) -> usize {
    if count <= 1 {
        return 0;
    }
    buf.clear();
    let o = pt(0);
    let mut rows = 0;
    for i in 1..count {
        let p = pt(i);
        let nd = p
            .iter()
            .zip(o)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        if nd > 0.0 {
            buf.extend(p.iter().zip(o).map(|(a, b)| (a - b) / nd));
            rows += 1;
        }
    }
    rank_in_place(rows, n, buf, tol)
}

/// Unit-normal copy of rows; `Err(())` when a constant row is violated (the set is empty).
fn unit_rows(r: &Rows, s: f64) -> std::result::Result<Rows, ()> {
    let mut out = Rows::with_capacity(r.n, r.m());
    let mut buf = vec![0.0; r.n];
    for i in 0..r.m() {
        let a = r.row(i);
        let nrm = dot(a, a).sqrt();
        if nrm <= CONST_ROW_TOL * inf_norm(a).max(1.0) || !nrm.is_normal() {
            if r.b[i] < -VERTEX_FEAS_TOL * s {
                return Err(());
            }
            continue;
        }
        for (o, v) in buf.iter_mut().zip(a) {
            *o = v / nrm;
        }
        out.push(&buf, r.b[i] / nrm);
    }
    Ok(out)
}

/// The slacks `b_i - a_i · v_k` of every row at every point, row-major (`i * verts.len() + k`),
/// into `out`: computed once and read by the facet, vertex and full-dimensionality tests of a
/// result.
fn slack_matrix(r: &Rows, verts: &Points, out: &mut Vec<f64>) {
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
fn facet_rows(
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
struct FacetScratch {
    keep: Vec<usize>,
    seen: Vec<u64>,
    bits: Vec<u64>,
    tight: Vec<usize>,
    buf: Vec<f64>,
}

/// The buffers of [`VPoly::finish_clip`].
#[derive(Default)]
struct FinishScratch {
    order: [Vec<usize>; 3],
    verts: Points,
    kept: Vec<bool>,
    slack: Vec<f64>,
    extreme: Vec<bool>,
    flat: Vec<f64>,
    facets: FacetScratch,
}

/// The buffers of [`VPoly::clip_one`] and of the result it finishes.
#[derive(Default)]
struct Scratch {
    sl: Vec<f64>,
    cand: Points,
    all: Option<Rows>,
    bits: Vec<u64>,
    inside: Vec<usize>,
    outside: Vec<usize>,
    common: Vec<u64>,
    idx: Vec<usize>,
    flat: Vec<f64>,
    mat: Vec<f64>,
    rhs: Vec<f64>,
    finish: FinishScratch,
}

thread_local! {
    /// The scratch buffers of this thread, taken by one operation at a time ([`with_scratch`]).
    static SCRATCH: Cell<Scratch> = Cell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch buffers. They are taken out of [`SCRATCH`] for the
/// call and put back after it, so a nested call (none today) would get empty ones rather than
/// share them.
fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    let mut sc = SCRATCH.with(Cell::take);
    let out = f(&mut sc);
    SCRATCH.with(|c| c.set(sc));
    out
}

impl VPoly {
    /// The bounded set `{x : rows}` by trying every `n`-subset of rows. The caller guarantees
    /// that the rows bound the set (X's rows, say). `None` when the set is not
    /// full-dimensional.
    pub fn from_bounded_rows(p: &Polytope, scale: f64) -> Result<Option<VPoly>> {
        VPoly::enumerate_rows(&Rows::raw(p), scale)
    }

    /// [`VPoly::from_bounded_rows`] on rows in any scaling.
    fn enumerate_rows(r: &Rows, scale: f64) -> Result<Option<VPoly>> {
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
    fn finish(r: Rows, mut cand: Points, scale: f64) -> Result<Option<VPoly>> {
        with_scratch(|sc| VPoly::finish_clip(&r, &mut cand, 0, scale, false, &mut sc.finish))
    }

    /// [`VPoly::finish`]; `clip`: `r`'s last row is the row of a clip of a polytope whose
    /// facets are the other rows, so the points strictly inside it are vertices and the
    /// facets they alone span are facets (see [`facet_rows`]).
    /// `cand` is the scratch list of candidates (its `-0.0`s become `0.0`), the first `old`
    /// of them pairwise apart ([`dedup_into`]); `sc` the buffers.
    fn finish_clip(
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

    /// Chebyshev radius `> FULLDIM_TOL × scale`, by the vertex bounds or one LP.
    fn full_dim(&self) -> Result<bool> {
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
    fn full_dim_within(&self, min_width: f64) -> Result<bool> {
        let tol = super::FULLDIM_TOL * self.scale;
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

    /// The facet rows `(a, b)` (unit normals).
    pub fn facets(&self) -> Vec<(Vec<f64>, f64)> {
        (0..self.rows.m())
            .map(|i| (self.rows.row(i).to_vec(), self.rows.b[i]))
            .collect()
    }

    /// `self ∩ {rows}` (rows in any scaling), `None` when not full-dimensional. Rows that no
    /// vertex violates are skipped without work; the others clip one at a time.
    pub fn clip(&self, rows: &[(Vec<f64>, f64)]) -> Result<Option<VPoly>> {
        let mut raw = Rows::with_capacity(self.dim(), rows.len());
        for (a, b) in rows {
            super::rows::same_dim(self.dim(), a.len())?;
            raw.push(a, *b);
        }
        let Ok(unit) = unit_rows(&raw, self.scale) else {
            return Ok(None);
        };
        let out = with_scratch(|sc| {
            let mut cur = std::borrow::Cow::Borrowed(self);
            for i in 0..unit.m() {
                match cur.clip_one(unit.row(i), unit.b[i], sc)? {
                    Clip::Unchanged => {}
                    Clip::Empty => return Ok(Some(None)),
                    Clip::New(p) => cur = std::borrow::Cow::Owned(p),
                    Clip::Lost => return Ok(None),
                }
            }
            Ok(Some(Some(cur.into_owned())))
        });
        let out = match out {
            Ok(Some(Some(p))) if self.dim() >= 3 && !p.vertices_are_vertices() => {
                self.clip_by_enumeration(&unit)
            }
            Ok(Some(done)) => Ok(done),
            Ok(None) => self.clip_by_enumeration(&unit),
            Err(e) => Err(e),
        };
        flush_steps();
        out
    }

    /// `self ∩ {rows}` (unit rows) from `self`'s facets and the rows that cut it, by
    /// [`VPoly::from_bounded_rows`]'s enumeration of every `n`-subset: slower than the chain of
    /// double-description steps, and independent of the tight sets of its intermediate
    /// results, so [`VPoly::clip`] redoes a chain this way when a step was lost (`Clip::Lost`)
    /// or its result has a vertex that its facets do not pin down.
    fn clip_by_enumeration(&self, unit: &Rows) -> Result<Option<VPoly>> {
        let feas = VERTEX_FEAS_TOL * self.scale;
        let mut all = self.rows.clone();
        for i in 0..unit.m() {
            let (a, b) = (unit.row(i), unit.b[i]);
            // a row that no vertex violates holds on all of `self`
            if self.verts.iter().any(|v| dot(a, v) - b > feas) {
                all.push(a, b);
            }
        }
        VPoly::enumerate_rows(&all, self.scale)
    }

    /// Does every vertex have `n` independent facets tight at it? A vertex that does not is
    /// not pinned down by the facets: facets were lost on the way (see `Clip::Lost`).
    fn vertices_are_vertices(&self) -> bool {
        let n = self.dim();
        let tol = VERTEX_TIGHT_TOL * self.scale;
        let mut flat = Vec::new();
        self.verts.iter().all(|v| {
            flat.clear();
            let mut k = 0;
            for i in 0..self.rows.m() {
                if self.rows.slack(i, v).abs() <= tol {
                    flat.extend_from_slice(self.rows.row(i));
                    k += 1;
                }
            }
            k >= n && rank_in_place(k, n, &mut flat, AFFINE_RANK_TOL) == n
        })
    }

    /// One clip by a unit-normal row: a double-description step. The vertices of
    /// `P ∩ {a·x <= b}` are the vertices of `P` that satisfy the row and the points where the
    /// hyperplane crosses an edge of `P` from a kept vertex `p` to a cut-off one `q`; `p` and `q`
    /// span an edge iff the facets tight at both have rank `n - 1`. Why not every
    /// `(n-1)`-subset of facets: that costs `C(m, n-1)` solves per clip (a lifted label set of
    /// the 2-D example has ten facets: 120 solves, against the dozen edges that cross), and it
    /// was most of the engine's time.
    fn clip_one(&self, a: &[f64], b: f64, sc: &mut Scratch) -> Result<Clip> {
        let n = self.dim();
        let s = self.scale;
        let feas = VERTEX_FEAS_TOL * s;
        let tight = VERTEX_TIGHT_TOL * s;
        let Scratch {
            sl,
            cand,
            all,
            bits,
            inside,
            outside,
            common,
            idx,
            flat,
            mat,
            rhs,
            finish,
        } = sc;
        sl.clear();
        sl.extend(self.verts.iter().map(|v| dot(a, v) - b));
        if sl.iter().all(|&x| x <= feas) {
            return Ok(Clip::Unchanged);
        }
        if sl.iter().all(|&x| x >= -tight) {
            // at most a face of `self` remains
            return Ok(Clip::Empty);
        }
        let m = self.rows.m();
        cand.reset(n);
        for (v, _) in self.verts.iter().zip(sl.iter()).filter(|(_, &x)| x <= feas) {
            cand.push(v);
        }
        // the kept vertices are apart as this clip's deduplication counts it
        let old = if self.apart >= VERTEX_MERGE_TOL * s {
            cand.len()
        } else {
            0
        };
        let all = all.get_or_insert_with(|| Rows::new(n));
        all.n = n;
        all.a.clear();
        all.b.clear();
        all.a.extend_from_slice(&self.rows.a);
        all.b.extend_from_slice(&self.rows.b);
        all.push(a, b);
        // The facets tight at each vertex, as bit sets (known after a clip).
        let words = m.div_ceil(64).max(1);
        let bits: &[u64] = if self.tight.is_empty() {
            bits.clear();
            bits.resize(self.verts.len() * words, 0);
            for (k, v) in self.verts.iter().enumerate() {
                for i in 0..m {
                    if (self.rows.b[i] - dot(self.rows.row(i), v)).abs() <= tight {
                        bits[k * words + i / 64] |= 1 << (i % 64);
                    }
                }
            }
            bits
        } else {
            &self.tight
        };
        // Kept vertices strictly inside, cut-off ones strictly outside: a vertex within the
        // feasibility tolerance of the hyperplane is kept and is itself the crossing point.
        inside.clear();
        inside.extend((0..sl.len()).filter(|&k| sl[k] < -feas));
        outside.clear();
        outside.extend((0..sl.len()).filter(|&k| sl[k] > feas));
        if inside.len() * outside.len() > MAX_VREP_SUBSETS {
            return Err(too_complex("polytope clip", n));
        }
        common.clear();
        common.resize(words, 0);
        mat.clear();
        mat.resize(n * n, 0.0);
        rhs.clear();
        rhs.resize(n, 0.0);
        for &p in inside.iter() {
            for &q in outside.iter() {
                let mut count = 0u32;
                for w in 0..words {
                    common[w] = bits[p * words + w] & bits[q * words + w];
                    count += common[w].count_ones();
                }
                if (count as usize) + 1 < n {
                    continue;
                }
                idx.clear();
                idx.extend((0..m).filter(|&i| common[i / 64] >> (i % 64) & 1 == 1));
                flat.clear();
                for &i in idx.iter() {
                    flat.extend_from_slice(self.rows.row(i));
                }
                if rank_in_place(idx.len(), n, flat, AFFINE_RANK_TOL) + 1 != n {
                    continue;
                }
                // The crossing point solves the edge's facets and the new row, as the first
                // `n - 1` of them (in index order) that are independent with the row, with
                // every pivot at least CROSSING_PIVOT_TOL, give it. Where no subset is that
                // well conditioned, or its solution is not feasible (an ill-conditioned solve
                // lands off the edge), the crossing is interpolated along the edge instead:
                // a point of the segment from a kept vertex to a cut one, on the row's
                // hyperplane, is in the clipped set. Dropping it instead lost a vertex, and
                // with it the volume around it (issue 21: a 4-D pre-set clip came out empty).
                let mut found = false;
                for_each_subset(idx.len(), n - 1, |sub| {
                    for (r, &k) in sub.iter().enumerate() {
                        let i = idx[k];
                        mat[r * n..(r + 1) * n].copy_from_slice(self.rows.row(i));
                        rhs[r] = self.rows.b[i];
                    }
                    mat[(n - 1) * n..].copy_from_slice(a);
                    rhs[n - 1] = b;
                    found = solve_pivot(n, mat, rhs).is_some_and(|p| p >= CROSSING_PIVOT_TOL)
                        && rhs.iter().all(|v| v.is_finite());
                    !found
                });
                if found && (0..all.m()).all(|k| all.slack(k, rhs) <= feas) {
                    cand.push(rhs);
                } else {
                    let t = sl[p] / (sl[p] - sl[q]);
                    let (v, w) = (&self.verts[p], &self.verts[q]);
                    cand.push_iter(v.iter().zip(w).map(|(x, y)| x + t * (y - x)));
                }
            }
        }
        Ok(match VPoly::finish_clip(all, cand, old, s, true, finish)? {
            Some(p) => Clip::New(p),
            // A vertex strictly inside the row keeps a full-dimensional piece of `self` around
            // it, so an empty result means the double-description step lost vertices (see
            // `Clip::Lost`).
            None if sl.iter().any(|&x| x < -tight) => Clip::Lost,
            None => Clip::Empty,
        })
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

    /// Projection onto the first `k` coordinates (bounded, so exact by Fourier–Motzkin with
    /// vertex-filtered rows; onto 1 or 2 coordinates — the labels of systems with one or two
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
    fn project_fm(&self, k: usize) -> Result<Option<VPoly>> {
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

impl VPoly {
    /// `x` satisfies every facet row within the tight tolerance.
    pub fn contains_point(&self, x: &[f64]) -> bool {
        let tol = VERTEX_TIGHT_TOL * self.scale;
        (0..self.rows.m()).all(|i| self.rows.slack(i, x) <= tol)
    }
}

/// The outcome of one clip.
enum Clip {
    Unchanged,
    Empty,
    New(VPoly),
    /// The step found no full-dimensional result although a vertex lies strictly inside the
    /// row, which keeps a full-dimensional piece of the polytope around it: near a degenerate
    /// vertex, crossing points closer together than the tight tolerance make the tight sets
    /// disagree and hide edges, so vertices (and facets) were lost. Issue 21: a 4-D pre-set
    /// clip came out empty this way, and five transitions were missing.
    Lost,
}

/// One Fourier–Motzkin step eliminating the last coordinate `j` (rows unit normal).
fn fm_step(r: &Rows, j: usize) -> Rows {
    let n = r.n;
    let mut out = Rows::new(n - 1);
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for i in 0..r.m() {
        let v = r.row(i)[j];
        if v > super::FM_ZERO {
            pos.push(i);
        } else if v < -super::FM_ZERO {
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

/// Volume of the face with vertex set `face` (indices) of dimension `d`.
fn face_volume(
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

/// Distance from `p` to the affine hull of some points (Gram–Schmidt on their differences).
fn dist_to_affine<'a>(p: &[f64], pts: impl Iterator<Item = &'a [f64]>) -> f64 {
    let pts: Vec<&[f64]> = pts.collect();
    let o = pts[0];
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for q in &pts[1..] {
        let mut d: Vec<f64> = q.iter().zip(o).map(|(a, b)| a - b).collect();
        for e in &basis {
            let c = dot(&d, e);
            d.iter_mut().zip(e).for_each(|(x, y)| *x -= c * y);
        }
        let l = dot(&d, &d).sqrt();
        let scale = q
            .iter()
            .zip(o)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        if l > AFFINE_RANK_TOL * scale.max(f64::MIN_POSITIVE) {
            d.iter_mut().for_each(|x| *x /= l);
            basis.push(d);
        }
    }
    let mut r: Vec<f64> = p.iter().zip(o).map(|(a, b)| a - b).collect();
    for e in &basis {
        let c = dot(&r, e);
        r.iter_mut().zip(e).for_each(|(x, y)| *x -= c * y);
    }
    dot(&r, &r).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(n: usize) -> VPoly {
        let p = Polytope::from_box(&vec![-1.0; n], &vec![1.0; n]).expect("box");
        VPoly::from_bounded_rows(&p, 1.0)
            .expect("enumerates")
            .expect("full")
    }

    #[test]
    fn cubes_have_their_vertices_facets_and_volume() {
        for n in 1..=6 {
            let c = cube(n);
            assert_eq!(c.vertices().len(), 1 << n, "n = {n}");
            assert_eq!(c.facets().len(), 2 * n);
            assert!((c.volume() - 2f64.powi(n as i32)).abs() < 1e-9, "n = {n}");
            assert!((c.diameter(true) - 2.0 * (n as f64).sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_clip_through_a_corner_and_a_sliver() {
        // x1 + x2 + x3 <= 0 halves the cube; a clip that leaves a sliver 1e-9 thick is
        // not full-dimensional; a clip through a vertex that keeps only the vertex is empty.
        let c = cube(3);
        let h = c
            .clip(&[(vec![1.0, 1.0, 1.0], 0.0)])
            .expect("clips")
            .expect("half");
        assert!((h.volume() - 4.0).abs() < 1e-9);
        assert_eq!(h.facets().len(), 7);
        let sliver = c
            .clip(&[(vec![1.0, 0.0, 0.0], -1.0 + 1e-9)])
            .expect("clips");
        assert!(sliver.is_none());
        let corner = c.clip(&[(vec![1.0, 1.0, 1.0], -3.0)]).expect("clips");
        assert!(corner.is_none());
        // the duplicate of a facet, and -0.0 right-hand sides, change nothing
        let same = c
            .clip(&[(vec![1.0, 0.0, 0.0], 1.0), (vec![-0.0, 0.0, -1.0], 1.0)])
            .expect("clips")
            .expect("full");
        assert_eq!(same.vertices().len(), 8);
    }

    #[test]
    fn projection_of_a_simplex_prism() {
        // {(x, u) : x ∈ [0, 1]^2, u ∈ [0, 1], x1 + x2 + u <= 1.5} projected to x
        let p = cube(3)
            .affine_image(
                &[0.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5],
                &[2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0],
                &[0.5, 0.5, 0.5],
            )
            .clip(&[(vec![1.0, 1.0, 1.0], 1.5)])
            .expect("clips")
            .expect("full");
        let q = p.project(2).expect("projects").expect("full");
        // x1 + x2 <= 1.5 within the unit square
        assert!((q.volume() - (1.0 - 0.125)).abs() < 1e-9, "{}", q.volume());
        assert_eq!(q.vertices().len(), 5);
    }

    #[test]
    fn support_lps_and_the_vertex_projection_agree() {
        // a slanted 4-D set projected to 1 and 2 coordinates both ways
        let p = cube(4)
            .clip(&[
                (vec![1.0, 1.0, 1.0, 1.0], 1.5),
                (vec![-0.5, 1.0, 0.0, 2.0], 1.0),
                (vec![0.3, -1.0, 0.7, -1.0], 0.8),
            ])
            .expect("clips")
            .expect("full");
        for k in 1..=2 {
            let by_verts = p.project(k).expect("projects").expect("full");
            let by_lps = VPoly::project_by_support(&p.facets(), k, 1.0).expect("projects");
            let by_lps = by_lps.expect("full");
            assert_eq!(
                by_lps.vertices().len(),
                by_verts.vertices().len(),
                "k = {k}"
            );
            assert_eq!(by_lps.facets().len(), by_verts.facets().len(), "k = {k}");
            assert!(
                (by_lps.volume() - by_verts.volume()).abs() < 1e-6,
                "k = {k}"
            );
            for v in by_lps.vertices() {
                let near = by_verts.vertices().iter().any(|w| inf_dist(v, w) < 1e-6);
                assert!(
                    near,
                    "k = {k}: {v:?} is no vertex of {:?}",
                    by_verts.vertices()
                );
            }
        }
        // a flat projection: None
        let flat = [
            (vec![1.0, 0.0, 0.0], 1.0),
            (vec![-1.0, 0.0, 0.0], 1.0),
            (vec![0.0, 1.0, 0.0], 1.0),
            (vec![0.0, -1.0, 0.0], 1.0),
            (vec![1.0, -1.0, 1.0], 0.0),
            (vec![-1.0, 1.0, 1.0], 0.0),
            (vec![0.0, 0.0, -1.0], 0.0),
        ];
        // x3 = 0 and x1 = x2: the projection onto (x1, x2) is a segment
        let r = VPoly::project_by_support(&flat, 2, 1.0).expect("projects");
        assert!(r.is_none());
    }

    /// The largest violation of `q`'s facets by a vertex of `p`: zero (up to round-off) when
    /// `p ⊆ q`.
    fn excess(p: &VPoly, q: &VPoly) -> f64 {
        p.vertices()
            .iter()
            .flat_map(|v| q.facets().into_iter().map(move |(a, b)| dot(&a, v) - b))
            .fold(0.0, f64::max)
    }

    #[test]
    fn projections_by_support_lps_agree_with_the_lifted_vertices() {
        // `project_by_support` against an independent projection: every vertex of the lifted
        // set (every d-subset of its rows solved, `from_bounded_rows`) projected, and their
        // hull. Each result's vertices must satisfy the other's facets within TOL (both
        // ways: a facet lost by one shows as its vertex outside the other). On random label
        // sets (a box of inputs times a box of states, cut by coupling rows) and on nasty
        // ones: near-duplicate support points (coupling rows with tiny state coefficients,
        // so that LPs in different directions stop at nearly the same projected point),
        // thin slanted projections, and facets nearly parallel to an axis.
        const TOL: f64 = 1e-6;
        let mut r = lcg(17);
        let (mut checked, mut nasty) = (0, 0);
        for case in 0..240 {
            let k = 1 + case % 2;
            let d = k + 1 + (case / 2) % 4;
            let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
            for j in 0..d {
                let half = 0.2 + r();
                for sgn in [1.0, -1.0] {
                    let mut a = vec![0.0; d];
                    a[j] = sgn;
                    rows.push((a, half));
                }
            }
            let kind = case % 6;
            for _ in 0..1 + (r() * 4.0) as usize {
                let mut a: Vec<f64> = (0..d).map(|_| r() * 2.0 - 1.0).collect();
                match kind {
                    // near-duplicate support points, 1e-7 to 1e-5 apart (closer ones merge
                    // in the vertex enumeration)
                    3 => {
                        let eps = 10f64.powi(-5 - (r() * 3.0) as i32);
                        a[k..].iter_mut().for_each(|v| *v *= eps);
                    }
                    // a facet nearly parallel to an axis
                    4 => {
                        a[..k].iter_mut().for_each(|v| *v = 0.0);
                        a[k - 1] = 1.0;
                        a[0] += 1e-8 * r();
                    }
                    _ => {}
                }
                rows.push((a, r() * 0.5));
            }
            if kind == 5 {
                // thin and slanted: |u_1 - 0.7 u_k - c · x| <= 1e-4
                let mut a: Vec<f64> = (0..d).map(|_| r() * 0.2 - 0.1).collect();
                a[0] = 1.0;
                if k == 2 {
                    a[1] = -0.7;
                }
                let neg: Vec<f64> = a.iter().map(|v| -v).collect();
                rows.push((a, 1e-4));
                rows.push((neg, 1e-4));
            }
            let by_lps = VPoly::project_by_support(&rows, k, 1.0).expect("projects");
            let p = Polytope::from_rows(d, &rows).expect("rows");
            let by_verts = match VPoly::from_bounded_rows(&p, 1.0).expect("enumerates") {
                Some(l) => l.project(k).expect("projects"),
                None => None,
            };
            match (&by_lps, &by_verts) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    let (out, inn) = (excess(a, b), excess(b, a));
                    assert!(
                        out <= TOL && inn <= TOL,
                        "case {case}, k = {k}, d = {d}: support {:?} vs vertices {:?} \
                         (excess {out:e} and {inn:e}), rows {rows:?}",
                        a.vertices(),
                        b.vertices()
                    );
                    checked += 1;
                    nasty += usize::from(kind >= 3);
                }
                (a, b) => panic!("case {case}: support {a:?} vs vertices {b:?}, rows {rows:?}"),
            }
        }
        assert!(
            checked > 150 && nasty > 60,
            "only {checked} ({nasty} nasty)"
        );
    }

    #[test]
    fn a_clip_in_a_product_projects_back() {
        // The same clips on a 7-D cube and on its product with a 3-D cube: projecting the
        // product back must give the same polytope.
        let rows = [
            (vec![1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0], 1.0),
            (vec![-1.0, 0.3, 0.0, 0.0, 0.2, 0.0, 1.0], 0.5),
        ];
        let small = cube(7).clip(&rows).expect("clips").expect("full");
        let lifted_rows: Vec<(Vec<f64>, f64)> = rows
            .iter()
            .map(|(a, b)| {
                let mut a = a.clone();
                a.extend([0.0; 3]);
                (a, *b)
            })
            .collect();
        let big = cube(7)
            .product(&cube(3))
            .clip(&lifted_rows)
            .expect("clips")
            .expect("full");
        assert_eq!(big.vertices().len(), small.vertices().len() * 8);
        let back = big.project(7).expect("projects").expect("full");
        assert_eq!(back.vertices().len(), small.vertices().len());
        assert!((back.volume() - small.volume()).abs() < 1e-9 * small.volume());
    }

    /// A fixed LCG in `[0, 1)`.
    fn lcg(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn hulls_of_projected_vertices_agree_with_elimination() {
        // Projections onto 1 and 2 coordinates (the hull of the projected vertices) against
        // Fourier–Motzkin elimination, on random clips of 3- to 5-D cubes.
        let mut r = lcg(5);
        let mut checked = 0;
        for n in 3..=5usize {
            for _ in 0..40 {
                let rows: Vec<(Vec<f64>, f64)> = (0..1 + (r() * 4.0) as usize)
                    .map(|_| ((0..n).map(|_| r() * 2.0 - 1.0).collect(), r() * 1.5 - 0.3))
                    .collect();
                let Some(p) = cube(n).clip(&rows).expect("clips") else {
                    continue;
                };
                for k in 1..=2 {
                    let by_hull = p.project(k).expect("projects").expect("full");
                    let by_fm = p.project_fm(k).expect("projects").expect("full");
                    assert_eq!(
                        by_hull.vertices().len(),
                        by_fm.vertices().len(),
                        "k = {k} {rows:?}: {:?} vs {:?}",
                        by_hull.vertices(),
                        by_fm.vertices()
                    );
                    for x in by_hull.vertices() {
                        let near = by_fm.vertices().iter().any(|y| inf_dist(x, y) < 1e-9);
                        assert!(near, "{x:?} is no vertex of {:?}", by_fm.vertices());
                    }
                    assert_eq!(by_hull.facets().len(), by_fm.facets().len(), "{rows:?}");
                    let (vh, vf) = (by_hull.volume(), by_fm.volume());
                    assert!((vh - vf).abs() < 1e-9, "{rows:?}: {vh} vs {vf}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 100, "only {checked} projections");
        // x' = [0.8 0; 0.2 0.2] x + [0.1 0; 0 0.2] u + [-2.5; 0] from a cell of the paper's
        // example into `x1' <= -1, x2' <= 0.7`: every input of U = [-0.25, 0.25]^2 works, but
        // the lifted vertices at u1 = 0.25 come out as 0.25 and 0.2499999999999993.
        let u = Polytope::from_box(&[-0.25, -0.25], &[0.25, 0.25]).expect("box");
        let x = Polytope::from_box(&[1.84375, 1.0], &[1.9062499999999996, 1.5]).expect("box");
        let u = VPoly::from_bounded_rows(&u, 3.0)
            .expect("enumerates")
            .expect("full");
        let x = VPoly::from_bounded_rows(&x, 3.0)
            .expect("enumerates")
            .expect("full");
        let lifted = u
            .product(&x)
            .clip(&[
                (vec![0.1, 0.0, 0.8, 0.0], 1.5),
                (vec![0.0, 0.2, 0.2, 0.2], 0.7),
                (vec![-0.1, 0.0, -0.8, 0.0], -0.5),
                (vec![0.0, -0.2, -0.2, -0.2], 0.0),
            ])
            .expect("clips")
            .expect("full");
        let label = lifted.project(2).expect("projects").expect("full");
        assert!(
            (label.volume() - 0.25).abs() < 1e-12,
            "{:?}",
            label.vertices()
        );
        assert_eq!(label.vertices().len(), 4);
    }

    #[test]
    fn clips_agree_with_enumerating_every_subset_of_rows() {
        // The edge walk of `clip` against an independent vertex enumeration: every n-subset
        // of the clipped set's rows solved (`from_bounded_rows`), on random clips of cubes in
        // 2..=5 dimensions, with rows through vertices and duplicated facets among them.
        let mut r = lcg(11);
        let mut checked = 0;
        for n in 2..=5usize {
            for _ in 0..60 {
                let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
                for _ in 0..1 + (r() * 5.0) as usize {
                    let a: Vec<f64> = (0..n).map(|_| r() * 2.0 - 1.0).collect();
                    let b = match (r() * 4.0) as usize {
                        // through a vertex of the cube
                        0 => a.iter().map(|v| v.abs()).sum::<f64>() * (2.0 * r() - 1.0).signum(),
                        _ => r() * 1.5 - 0.5,
                    };
                    rows.push((a, b));
                }
                if r() < 0.3 {
                    // a facet of the cube again
                    let mut a = vec![0.0; n];
                    a[0] = 1.0;
                    rows.push((a, 1.0));
                }
                let walked = cube(n).clip(&rows).expect("clips");
                let mut all = rows.clone();
                for k in 0..n {
                    for sgn in [1.0, -1.0] {
                        let mut a = vec![0.0; n];
                        a[k] = sgn;
                        all.push((a, 1.0));
                    }
                }
                let p = Polytope::from_rows(n, &all).expect("rows");
                let brute = VPoly::from_bounded_rows(&p, 1.0).expect("enumerates");
                match (walked, brute) {
                    (None, None) => {}
                    (Some(w), Some(e)) => {
                        assert_eq!(w.vertices().len(), e.vertices().len(), "n = {n}: {rows:?}");
                        // (matched by distance: a last-bit difference can swap the
                        // lexicographic order of two vertices)
                        for x in w.vertices() {
                            let near = e.vertices().iter().any(|y| inf_dist(x, y) < 1e-9);
                            assert!(near, "n = {n}: {x:?} is no vertex of {:?}", e.vertices());
                        }
                        assert_eq!(w.facets().len(), e.facets().len(), "n = {n}: {rows:?}");
                        let (vw, ve) = (w.volume(), e.volume());
                        assert!(
                            (vw - ve).abs() <= 1e-9 * ve.max(1.0),
                            "n = {n}: {vw} vs {ve}"
                        );
                        checked += 1;
                    }
                    (w, e) => panic!("n = {n}: {rows:?}: clip {w:?} vs enumeration {e:?}"),
                }
            }
        }
        assert!(checked > 100, "only {checked} full-dimensional clips");
    }
}
