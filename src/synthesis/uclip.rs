//! The u-space decision of a grid class (at most [`super::grid::MAX_VERTEX_CLASS_INPUTS`]
//! inputs): whether a grid cell G meets an input set or exit set V in volume, by vertex
//! arithmetic on V's vertex-and-facet form instead of an LP: a depth certificate first, then
//! the clip of V by G's rows, then the clip by G widened, which tells "apart" from "touching"
//! (the x-space test decides the latter). With two inputs both clips are the planar kernel's
//! (a convex polygon clipped by G's four rows), not the n-D vertex-and-facet clip.

use super::Result;
use crate::polytope::polygon::{Polygon, PLANAR_EPS};
use crate::polytope::{HalfSpace, Polytope, VPoly, FULLDIM_TOL};

/// Margin, relative to the scale of U, by which a grid cell is widened to tell "apart" from
/// "touching": when even the widened cell does not meet an input set in volume, the two share no
/// point (up to this margin), and the pair is no successor without an LP.
pub(super) const UCLIP_APART_REL: f64 = 1e-6;

/// The input sets and exit sets of one cell with their vertices (`None` where a set is flat or
/// too complex to enumerate: the LP path decides it), for the u-space decision of
/// [`super::grid::grid_successor`] by vertex arithmetic: `G ∩ V` full-dimensional iff clipping V's
/// vertex-and-facet form by G's rows leaves a full-dimensional set. When the clip is flat or
/// empty, the same clip by G widened by [`UCLIP_APART_REL`] tells apart sets (no successor)
/// from sets that touch along a face, which the exact x-space test decides as before.
pub(super) struct UClip {
    inputs: Vec<Option<Clipped>>,
    exits: Vec<Option<Clipped>>,
}

/// A set of [`UClip`] in vertex-and-facet form, with what the depth certificate of
/// [`decide`] reads: its facets, its vertex centroid and how deep that lies inside it.
struct Clipped {
    v: VPoly,
    facets: Vec<HalfSpace>,
    centre: Vec<f64>,
    depth: f64,
    /// The set as a polygon of the planar kernel, in two dimensions (its clips are a few
    /// dozen flops, where the vertex-and-facet clip builds a new incidence structure).
    polygon: Option<Polygon>,
}

impl Clipped {
    fn new(p: &Polytope) -> Option<Clipped> {
        let bb = p.bounding_box().ok()?;
        let scale = bb
            .lo
            .iter()
            .chain(&bb.hi)
            .fold(1.0f64, |m, x| m.max(x.abs()));
        let v = VPoly::from_bounded_rows(p, scale).ok().flatten()?;
        let facets = v.facets();
        let n = v.dim();
        let mut centre = vec![0.0; n];
        for x in v.vertices() {
            for (c, xi) in centre.iter_mut().zip(x) {
                *c += xi;
            }
        }
        let k = v.vertices().len().max(1) as f64;
        centre.iter_mut().for_each(|c| *c /= k);
        let depth = depth_in(&facets, &centre);
        let polygon = (n == 2)
            .then(|| Polygon::of_polytope(p, PLANAR_EPS * v.scale()))
            .flatten();
        Some(Clipped {
            v,
            facets,
            centre,
            depth,
            polygon,
        })
    }
}

/// How deep `x` lies inside `{rows}`: the least slack of a row over its normal's length
/// (negative outside).
fn depth_in(rows: &[HalfSpace], x: &[f64]) -> f64 {
    rows.iter()
        .map(|h| {
            let ax: f64 = h.a.iter().zip(x).map(|(a, xi)| a * xi).sum();
            let norm = h.a.iter().map(|a| a * a).sum::<f64>().sqrt();
            (h.b - ax) / norm.max(f64::MIN_POSITIVE)
        })
        .fold(f64::INFINITY, f64::min)
}

impl UClip {
    pub(super) fn new<'p>(inputs: impl Iterator<Item = &'p Polytope>, exits: &[Polytope]) -> UClip {
        UClip {
            inputs: inputs.map(Clipped::new).collect(),
            exits: exits.iter().map(Clipped::new).collect(),
        }
    }

    /// Does grid cell `rows` (centred at `centre`) meet input set `i` in volume? `None`: they
    /// touch, or the input set has no vertex form; ask the exact test.
    pub(super) fn input_set(
        &self,
        i: usize,
        rows: &[HalfSpace],
        centre: &[f64],
    ) -> Result<Option<bool>> {
        decide(self.inputs.get(i).and_then(Option::as_ref), rows, centre)
    }

    /// [`UClip::input_set`] for exit set `i` (no x-space test: touching exits do not count).
    pub(super) fn exit(
        &self,
        i: usize,
        rows: &[HalfSpace],
        centre: &[f64],
    ) -> Result<Option<bool>> {
        decide(self.exits.get(i).and_then(Option::as_ref), rows, centre)
    }
}

/// `Some(true)`: `v ∩ {rows}` is full-dimensional; `Some(false)`: even the rows widened by
/// [`UCLIP_APART_REL`] leave it flat or empty; `None` otherwise, or without `v`.
///
/// First a certificate that needs no clip: a point (V's vertex centroid, or G's centre
/// `g_centre`) deeper than [`CERTIFICATE_DEPTH`] × `FULLDIM_TOL` inside both V and G puts a
/// ball of that radius in `V ∩ G`, whose Chebyshev radius then passes the clip's own
/// full-dimensionality test by that factor: the answer the clip would give.
fn decide(c: Option<&Clipped>, rows: &[HalfSpace], g_centre: &[f64]) -> Result<Option<bool>> {
    let Some(c) = c else { return Ok(None) };
    let v = &c.v;
    let need = CERTIFICATE_DEPTH * crate::polytope::FULLDIM_TOL * v.scale();
    if (c.depth > need && depth_in(rows, &c.centre) > need)
        || (g_centre.len() == v.dim()
            && depth_in(rows, g_centre) > need
            && depth_in(&c.facets, g_centre) > need)
    {
        return Ok(Some(true));
    }
    // V inside G (every vertex strictly inside every row): full-dimensional without a clip.
    let inside = v.vertices().iter().all(|p| {
        rows.iter()
            .all(|h| h.a.iter().zip(p).map(|(x, y)| x * y).sum::<f64>() < h.b)
    });
    let margin = UCLIP_APART_REL * v.scale();
    if let Some(pg) = &c.polygon {
        return Ok(decide_planar(pg, rows, v.scale(), margin, inside));
    }
    if inside || v.clip(rows)?.is_some() {
        return Ok(Some(true));
    }
    let wide: Vec<HalfSpace> = rows
        .iter()
        .map(|h| {
            let norm = h.a.iter().map(|x| x * x).sum::<f64>().sqrt();
            HalfSpace::new(h.a.clone(), h.b + margin * norm)
        })
        .collect();
    Ok(v.clip(&wide)?.is_none().then_some(false))
}

/// [`decide`] for a polygon (after its certificate), by the planar kernel's clip and its one
/// full-dimensionality rule at `FULLDIM_TOL × scale`: `Some(true)` when `pg ∩ {rows}` is
/// full-dimensional, `Some(false)` when even the rows widened by `margin` leave it flat or
/// empty, `None` in between (the sets touch; the x-space test decides) or when a row is not
/// planar.
fn decide_planar(
    pg: &Polygon,
    rows: &[HalfSpace],
    scale: f64,
    margin: f64,
    inside: bool,
) -> Option<bool> {
    let (tol, eps) = (FULLDIM_TOL * scale, PLANAR_EPS * scale);
    if inside {
        return Some(true);
    }
    let clip = |widen: f64| -> Option<bool> {
        let mut cur = pg.clone();
        for h in rows {
            let &[a0, a1] = h.a.as_slice() else {
                return None;
            };
            let norm = (a0 * a0 + a1 * a1).sqrt();
            cur = cur.clip([a0, a1], h.b + widen * norm, eps);
            if cur.v.len() < 3 {
                return Some(false);
            }
        }
        Some(cur.is_full_dim(tol))
    };
    match clip(0.0)? {
        true => Some(true),
        false => (!clip(margin)?).then_some(false),
    }
}

/// How many times `FULLDIM_TOL` (relative to the set's scale) a point must lie inside both
/// sets for [`decide`]'s certificate: a margin well above the clip's own test, so the two
/// agree whatever the rounding.
const CERTIFICATE_DEPTH: f64 = 10.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (the test needs no crate for it).
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.unit()
        }
    }

    /// `decide`, certificate included, against one LP per pair (`V ∩ G` full-dimensional by
    /// its Chebyshev ball): random input sets (U's box cut by random rows) and random grid
    /// cells in 1 to 3 dimensions. Every answer it gives must be the LP's, and the
    /// certificate must settle some pairs (else it would test nothing).
    #[test]
    fn decide_agrees_with_the_lp_and_its_certificate_settles_pairs() {
        let mut rng = Lcg(21);
        let (mut answered, mut certified) = (0usize, 0usize);
        for case in 0..600 {
            let n = 1 + case % 3;
            let lo = vec![-1.0; n];
            let hi = vec![1.0; n];
            let mut rows = Polytope::from_box(&lo, &hi).expect("box").half_spaces();
            for _ in 0..(case % 4) {
                let a: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
                rows.push(HalfSpace::new(a, rng.range(-0.3, 0.8)));
            }
            let Ok(v) = Polytope::from_rows(n, &rows) else {
                continue;
            };
            let Some(c) = Clipped::new(&v) else {
                continue; // flat or empty: `decide` is not asked
            };
            let glo: Vec<f64> = (0..n).map(|_| rng.range(-1.2, 0.9)).collect();
            let ghi: Vec<f64> = glo.iter().map(|l| l + rng.range(0.05, 0.6)).collect();
            let g = Polytope::from_box(&glo, &ghi).expect("grid cell");
            let centre: Vec<f64> = glo.iter().zip(&ghi).map(|(l, h)| 0.5 * (l + h)).collect();
            let g_rows = g.half_spaces();
            let got = decide(Some(&c), &g_rows, &centre).expect("decides");
            let want = v.intersect(&g).and_then(|p| p.is_full_dim()).expect("LP");
            if let Some(got) = got {
                assert_eq!(got, want, "case {case}: V {v:?}, G {glo:?}..{ghi:?}");
                answered += 1;
            }
            let need = CERTIFICATE_DEPTH * crate::polytope::FULLDIM_TOL * c.v.scale();
            if (c.depth > need && depth_in(&g_rows, &c.centre) > need)
                || (depth_in(&g_rows, &centre) > need && depth_in(&c.facets, &centre) > need)
            {
                certified += 1;
                assert!(want, "case {case}: certified, but the LP finds no volume");
            }
        }
        assert!(answered > 300, "only {answered} pairs answered");
        assert!(
            certified > 50,
            "the certificate settled only {certified} pairs"
        );
    }

    /// The planar path of `decide` on the pairs it exists for: two inputs, random input sets
    /// (U's box cut by random rows) against the cells of uniform grids on U's box, which share
    /// edges with U and with one another, so that many pairs touch along an edge or at a corner.
    /// (One edge of each set lies on a grid line.) Every answer must be the LP's, a pair left
    /// to the exact test (`None`) must be one the LP finds no volume in, and both kinds must
    /// be many: pairs the clip answered beyond the certificate, and touching pairs left over.
    #[test]
    fn planar_decide_agrees_with_the_lp_on_touching_grid_cells() {
        let mut rng = Lcg(2);
        let (mut planar, mut left) = (0usize, 0usize);
        for case in 0..150 {
            let mut rows = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0])
                .expect("box")
                .half_spaces();
            let k = 2 + case % 4;
            let h = 2.0 / k as f64;
            for _ in 0..(1 + case % 3) {
                let a: Vec<f64> = (0..2).map(|_| rng.range(-1.0, 1.0)).collect();
                rows.push(HalfSpace::new(a, rng.range(-0.2, 0.6)));
            }
            // An edge on a grid line, so that the cells beyond it touch the set along it.
            let axis = case % 2;
            let line = -1.0 + h * (1 + case % (k - 1).max(1)) as f64;
            let mut a = vec![0.0; 2];
            a[axis] = if case % 4 < 2 { 1.0 } else { -1.0 };
            rows.push(HalfSpace::new(a.clone(), a[axis] * line));
            let Ok(v) = Polytope::from_rows(2, &rows) else {
                continue;
            };
            let Some(c) = Clipped::new(&v) else {
                continue;
            };
            assert!(
                c.polygon.is_some(),
                "case {case}: a 2-D set has its polygon"
            );
            for (i, j) in (0..k).flat_map(|i| (0..k).map(move |j| (i, j))) {
                let glo = [-1.0 + h * i as f64, -1.0 + h * j as f64];
                let ghi = [glo[0] + h, glo[1] + h];
                let g = Polytope::from_box(&glo, &ghi).expect("grid cell");
                let centre = [0.5 * (glo[0] + ghi[0]), 0.5 * (glo[1] + ghi[1])];
                let g_rows = g.half_spaces();
                let want = v.intersect(&g).and_then(|p| p.is_full_dim()).expect("LP");
                let need = CERTIFICATE_DEPTH * crate::polytope::FULLDIM_TOL * c.v.scale();
                let certified = (c.depth > need && depth_in(&g_rows, &c.centre) > need)
                    || (depth_in(&g_rows, &centre) > need && depth_in(&c.facets, &centre) > need);
                match decide(Some(&c), &g_rows, &centre).expect("decides") {
                    Some(got) => {
                        assert_eq!(got, want, "case {case}: V {v:?}, G {glo:?}..{ghi:?}");
                        planar += usize::from(!certified);
                    }
                    None => {
                        assert!(!want, "case {case}: a full-dimensional meet left undecided");
                        left += 1;
                    }
                }
            }
        }
        assert!(planar > 500, "the planar clip answered only {planar} pairs");
        assert!(
            left > 100,
            "only {left} touching pairs: the grid lines miss the sets' edges"
        );
    }
}
