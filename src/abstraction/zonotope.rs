//! The engine's zonotope path for the input sets between two box cells (3-D and up).
//!
//! For box cells `X^j` and `X^k` and a box W, the input set of a mode is
//! `V = {u ∈ U : B u ∈ Z}` with `Z = X^k ⊕ (−A X^j) ⊕ (−E W) − f`, and `Z` is a zonotope: its
//! generators are the half-widths of `X^k` along the axes, the columns of `A` scaled by the
//! half-widths of `X^j`, and the columns of `E` scaled by those of W; its centre is
//! `c_k − A c_j − E c_w − f`. A zonotope is the intersection of the slabs
//! `|h · (z − c)| <= Σ_g |h · g|` over the normals `h` of every `n − 1` of its generators that
//! span a hyperplane, and those normals depend only on the generators' directions: the axes
//! and the columns of `A` and `E`, the same for every pair of cells of the mode. So a mode
//! computes its normals once, and an input set costs, per normal, two dot products with the
//! cells' centres and half-widths, then the cut of U by the slabs' rows `(Bᵀh) · u` in u-space
//! (`input.rs`: exact, no LP). The general path instead projects the lifted set
//! `{(u, x) ∈ U × X^j : A x + B u + f ∈ X^k ⊕ (−E W)}` by a dozen support LPs (two boxes of a
//! 4-D system: about a third of a refinement's time).
//!
//! They are the same sets; the random n-D corpus (`tests/geometry_corpus_nd.rs`) checks every
//! input set of its box-cell systems against the independent per-pair check, and the
//! disturbed corpus against the lifted construction.

use super::axis::one_axis;
use crate::model::System;
use crate::polytope::{for_each_subset, HalfSpace};
use nalgebra::DMatrix;

/// State dimensions whose box-cell input sets take this path: 2-D keeps its Minkowski sum
/// of polygons (which its cross-checks pin, for cells of any shape), and beyond 6-D the
/// generators' `(n − 1)`-subsets are too many to enumerate.
pub(super) const ZONOTOPE_DIMS: std::ops::RangeInclusive<usize> = 3..=6;

/// Most `(n − 1)`-subsets of a mode's generator directions enumerated for its normals.
const MAX_SUBSETS: usize = 20_000;

/// Most distinct normals a mode keeps; with more, each input set would cut U by more slabs
/// than the support LPs of the general path cost.
const MAX_NORMALS: usize = 400;

/// A subset of unit generator directions spans a hyperplane when its normal (the cofactor
/// vector) is longer than this; below, the directions are dependent.
const SPAN_TOL: f64 = 1e-9;

/// Two unit normals within this (∞-norm, after fixing the sign) are one slab.
const SAME_NORMAL_TOL: f64 = 1e-12;

/// One slab direction of a mode's zonotopes: the unit normal `h` with what an input set needs
/// of it.
#[derive(Debug, Clone)]
struct Slab {
    /// `h`.
    h: Vec<f64>,
    /// `|h|` per axis: the target box's generators.
    abs_h: Vec<f64>,
    /// `Aᵀ h`: the source box's centre.
    at_h: Vec<f64>,
    /// `|Aᵀ h|` per axis: the source box's generators.
    abs_at_h: Vec<f64>,
    /// `Bᵀ h`: the row in u-space.
    bt_h: Vec<f64>,
    /// `h · (f + E c_w)`: the constant part of the centre.
    shift: f64,
    /// `Σ_l |(Eᵀ h)_l| r_w,l`: the disturbance's generators.
    w_width: f64,
    /// The least and greatest `(Bᵀ h) · u` over U's vertices: a row U satisfies whole is not
    /// written (most of them, on the refinement's small cells).
    u_range: (f64, f64),
}

/// A mode's slabs (see the module docs).
#[derive(Debug, Clone)]
pub(super) struct ZonotopeForm {
    slabs: Vec<Slab>,
}

impl ZonotopeForm {
    /// The form of mode `mode` of `sys` (`u_verts`: U's vertices), or `None` when the path does
    /// not apply: a state
    /// dimension outside [`ZONOTOPE_DIMS`], no inputs or `B = 0`, a disturbance set that is
    /// not a box, or too many generator subsets or normals.
    pub(super) fn new(sys: &System, mode: usize, u_verts: &[Vec<f64>]) -> Option<ZonotopeForm> {
        let n = sys.x.dim();
        let md = &sys.modes[mode];
        let (a, b, f) = (&md.map.a, &md.map.b, &md.map.f);
        if !ZONOTOPE_DIMS.contains(&n) || b.ncols() == 0 || b.iter().all(|v| *v == 0.0) {
            return None;
        }
        // The disturbance: its box (centre, half-widths) and `E`, when `E ≠ 0`.
        let w = match (&sys.disturbance, sys.e(mode)) {
            (Some(d), Some(e)) if e.iter().any(|v| *v != 0.0) => {
                let (lo, hi) = d.w.axis_box()?;
                if lo.iter().chain(&hi).any(|v| !v.is_finite()) {
                    return None;
                }
                Some((e.clone(), lo, hi))
            }
            _ => None,
        };
        let mut dirs: Vec<Vec<f64>> = (0..n)
            .map(|k| (0..n).map(|r| if r == k { 1.0 } else { 0.0 }).collect())
            .collect();
        let mut push_columns = |m: &DMatrix<f64>| {
            for j in 0..m.ncols() {
                // A zero column adds no generator, and one along a single axis is parallel to
                // that axis' generator: neither adds a normal.
                if one_axis(m, j).is_some() {
                    continue;
                }
                let col: Vec<f64> = (0..n).map(|r| m[(r, j)]).collect();
                let nrm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
                dirs.push(col.iter().map(|v| v / nrm).collect());
            }
        };
        push_columns(a);
        if let Some((e, _, _)) = &w {
            push_columns(e);
        }
        if binomial(dirs.len(), n - 1) > MAX_SUBSETS {
            return None;
        }
        let mut normals: Vec<Vec<f64>> = Vec::new();
        let mut too_many = false;
        for_each_subset(dirs.len(), n - 1, |sub| {
            if let Some(h) = normal_of(&dirs, sub, n) {
                if !normals.iter().any(|g| same(g, &h)) {
                    normals.push(h);
                }
            }
            too_many = normals.len() > MAX_NORMALS;
            !too_many
        });
        if too_many {
            return None;
        }
        let slabs = normals
            .into_iter()
            .map(|h| {
                let at_h: Vec<f64> = (0..n)
                    .map(|c| (0..n).map(|r| h[r] * a[(r, c)]).sum())
                    .collect();
                let bt_h: Vec<f64> = (0..b.ncols())
                    .map(|c| (0..n).map(|r| h[r] * b[(r, c)]).sum())
                    .collect();
                let mut shift: f64 = (0..n).map(|r| h[r] * f[r]).sum();
                let mut w_width = 0.0;
                if let Some((e, lo, hi)) = &w {
                    for l in 0..e.ncols() {
                        let eh: f64 = (0..n).map(|r| h[r] * e[(r, l)]).sum();
                        shift += eh * 0.5 * (lo[l] + hi[l]);
                        w_width += eh.abs() * 0.5 * (hi[l] - lo[l]);
                    }
                }
                let u_range =
                    u_verts
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), u| {
                            let v: f64 = bt_h.iter().zip(u).map(|(a, b)| a * b).sum();
                            (lo.min(v), hi.max(v))
                        });
                Slab {
                    abs_h: h.iter().map(|v| v.abs()).collect(),
                    abs_at_h: at_h.iter().map(|v| v.abs()).collect(),
                    h,
                    at_h,
                    bt_h,
                    shift,
                    w_width,
                    u_range,
                }
            })
            .collect();
        Some(ZonotopeForm { slabs })
    }

    /// The rows in u-space of `{u : B u ∈ Z}` for the source box `from` and the target box
    /// `to` (lower and upper corners): two per slab, less those U satisfies whole (which
    /// leave `U ∩ {rows}` as it is).
    pub(super) fn rows(&self, from: (&[f64], &[f64]), to: (&[f64], &[f64])) -> Vec<HalfSpace> {
        let n = from.0.len();
        let mid = |(lo, hi): (&[f64], &[f64]), k: usize| 0.5 * (lo[k] + hi[k]);
        let half = |(lo, hi): (&[f64], &[f64]), k: usize| 0.5 * (hi[k] - lo[k]);
        let mut rows = Vec::with_capacity(2 * self.slabs.len());
        for s in &self.slabs {
            let (mut centre, mut width) = (-s.shift, s.w_width);
            for k in 0..n {
                centre += s.h[k] * mid(to, k) - s.at_h[k] * mid(from, k);
                width += s.abs_h[k] * half(to, k) + s.abs_at_h[k] * half(from, k);
            }
            if s.u_range.1 > centre + width {
                rows.push(HalfSpace::new(s.bt_h.clone(), centre + width));
            }
            if s.u_range.0 < centre - width {
                rows.push(HalfSpace::new(
                    s.bt_h.iter().map(|v| -v).collect(),
                    width - centre,
                ));
            }
        }
        rows
    }
}

/// The unit normal of the hyperplane that the `n − 1` directions `sub` of `dirs` span, its
/// sign fixed (the first entry above [`SAME_NORMAL_TOL`] positive); `None` when they are
/// dependent.
fn normal_of(dirs: &[Vec<f64>], sub: &[usize], n: usize) -> Option<Vec<f64>> {
    // The cofactors of the n × n matrix whose first n − 1 rows are the directions.
    let mut h: Vec<f64> = (0..n)
        .map(|i| {
            let minor = DMatrix::from_fn(n - 1, n - 1, |r, c| {
                let col = if c < i { c } else { c + 1 };
                dirs[sub[r]][col]
            });
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            sign * minor.determinant()
        })
        .collect();
    let nrm = h.iter().map(|v| v * v).sum::<f64>().sqrt();
    if nrm <= SPAN_TOL {
        return None;
    }
    let first = h.iter().find(|v| v.abs() > SAME_NORMAL_TOL).copied()?;
    let sign = first.signum() / nrm;
    for v in &mut h {
        *v *= sign;
    }
    Some(h)
}

fn same(g: &[f64], h: &[f64]) -> bool {
    g.iter()
        .zip(h)
        .all(|(x, y)| (x - y).abs() <= SAME_NORMAL_TOL)
}

/// `C(m, k)`, saturating.
fn binomial(m: usize, k: usize) -> usize {
    if k > m {
        return 0;
    }
    (0..k).fold(1usize, |acc, i| acc.saturating_mul(m - i) / (i + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slabs' rows against the definition, by sampling: a point `z = c + Σ λ_g g` of the
    /// zonotope (|λ| <= 1) satisfies every slab, and a point just beyond a slab's face is
    /// outside it; here in 4-D with `B = I`, so that u is the zonotope's point itself.
    #[test]
    fn slabs_hold_the_zonotope_and_nothing_beyond() {
        let a = [
            [1.0, 0.1, 0.0, 0.0],
            [-0.1, 1.0, 0.1, 0.0],
            [0.0, 0.0, 1.0, 0.1],
            [0.1, 0.0, -0.1, 1.0],
        ];
        let src = "system s { state x1 in [-1, 1], x2 in [-1, 1], x3 in [-1, 1], x4 in [-1, 1]; \
            input u1 in [-9, 9], u2 in [-9, 9], u3 in [-9, 9], u4 in [-9, 9]; \
            mode m on { -1 <= x1 <= 1 } { x' = [1 0.1 0 0; -0.1 1 0.1 0; 0 0 1 0.1; 0.1 0 -0.1 1] x \
            + [1 0 0 0; 0 1 0 0; 0 0 1 0; 0 0 0 1] u + [0.2; 0; -0.1; 0]; } }";
        let p = crate::lower::compile_str("t.pwa", src).expect("compiles");
        let sys = &p.systems[0];
        let u = crate::polytope::VPoly::from_bounded_rows(&sys.u, 1.0)
            .expect("vertices")
            .expect("not empty");
        let z = ZonotopeForm::new(sys, 0, &u.vertices().to_vec()).expect("the path applies");
        let from = ([0.1, -0.3, 0.0, 0.2], [0.4, 0.1, 0.5, 0.3]);
        let to = ([-0.2, 0.0, 0.1, -0.5], [0.3, 0.2, 0.6, 0.0]);
        let rows = z.rows((&from.0, &from.1), (&to.0, &to.1));
        let f = [0.2, 0.0, -0.1, 0.0];
        let mut draw = crate::polytope::uniform(0x9e37_79b9_7f4a_7c15);
        let mut unit = || 2.0 * draw() - 1.0;
        let slack = |u: &[f64]| {
            rows.iter()
                .map(|r| r.a.iter().zip(u).map(|(x, y)| x * y).sum::<f64>() - r.b)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        for _ in 0..2000 {
            // u = y − A x − f for x in the source box and y in the target box: in V.
            let x: Vec<f64> = (0..4)
                .map(|k| from.0[k] + (from.1[k] - from.0[k]) * 0.5 * (unit() + 1.0))
                .collect();
            let y: Vec<f64> = (0..4)
                .map(|k| to.0[k] + (to.1[k] - to.0[k]) * 0.5 * (unit() + 1.0))
                .collect();
            let u: Vec<f64> = (0..4)
                .map(|r| y[r] - (0..4).map(|c| a[r][c] * x[c]).sum::<f64>() - f[r])
                .collect();
            assert!(slack(&u) <= 1e-12, "{u:?} in V violates a slab");
        }
        // A point outside: beyond the support of V in a random direction, by an LP-free
        // bound (the support of the zonotope is the sum of the generators' |d · g|).
        for _ in 0..200 {
            let d: Vec<f64> = (0..4).map(|_| unit()).collect();
            let mut support = 0.0;
            for k in 0..4 {
                let c_to = 0.5 * (to.0[k] + to.1[k]);
                let c_from = 0.5 * (from.0[k] + from.1[k]);
                support += d[k] * (c_to - f[k]);
                support -= (0..4).map(|r| d[r] * a[r][k]).sum::<f64>() * c_from;
                support += d[k].abs() * 0.5 * (to.1[k] - to.0[k]);
                support += (0..4).map(|r| d[r] * a[r][k]).sum::<f64>().abs()
                    * 0.5
                    * (from.1[k] - from.0[k]);
            }
            // The point of V's support in direction d, pushed out by 1e-6 along d, violates
            // a slab: find it as the zonotope's vertex maximising d.
            let dn = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            let mut u = vec![0.0; 4];
            for k in 0..4 {
                let c_to = 0.5 * (to.0[k] + to.1[k]);
                let c_from = 0.5 * (from.0[k] + from.1[k]);
                u[k] += c_to - f[k] + d[k].signum() * 0.5 * (to.1[k] - to.0[k]);
                let ad: f64 = (0..4).map(|r| d[r] * a[r][k]).sum();
                for r in 0..4 {
                    u[r] -= a[r][k] * (c_from - ad.signum() * 0.5 * (from.1[k] - from.0[k]));
                }
            }
            let du: f64 = d.iter().zip(&u).map(|(x, y)| x * y).sum();
            assert!(
                (du - support).abs() <= 1e-9,
                "the vertex attains the support"
            );
            let out: Vec<f64> = u.iter().zip(&d).map(|(x, y)| x + 1e-6 * y / dn).collect();
            assert!(slack(&out) > 0.0, "{out:?} beyond V satisfies every slab");
            assert!(slack(&u) <= 1e-9, "the vertex {u:?} violates a slab");
        }
    }

    #[test]
    fn binomials() {
        assert_eq!(binomial(8, 3), 56);
        assert_eq!(binomial(12, 5), 792);
        assert_eq!(binomial(3, 5), 0);
    }
}
