//! Polytopes prepared for many pairwise overlap tests (the label graphs of synthesis test
//! every pair of a cell's input sets, hundreds of them).
//!
//! A [`Prepared`] keeps a polytope's normalised rows and, in dimensions 1 and 2, its exact
//! bounding box. Normalisation is row by row, so the rows of `P ∩ Q` are those of `P` followed
//! by those of `Q`: [`Prepared::meets_full_dim`] gives the same answer, bit for bit, as
//! `P.intersect(&Q)?.is_full_dim()?`, without building the intersection. Before that exact
//! test, two boxes that overlap by less than [`BOX_GAP`] on some axis settle the answer
//! ("no"): a convex set inside a strip of width `w` has `2·area/perimeter <= w` and a Chebyshev
//! radius `<= w / 2`, both far below what full-dimensionality needs (`FULLDIM_TOL`), and the
//! margin [`BOX_MARGIN`] covers the clipping tolerance of the exact polygons.

use super::ops;
use super::rows::Rows;
use super::{Polytope, PolytopeError, Result, FULLDIM_TOL};

/// Boxes that overlap by less than this on some axis (minus [`BOX_MARGIN`] × scale) cannot hold
/// a full-dimensional intersection: a quarter of [`FULLDIM_TOL`], a safe factor below the
/// `2·area/perimeter <= FULLDIM_TOL / 2` and radius `<= FULLDIM_TOL` thresholds.
pub const BOX_GAP: f64 = 0.25 * FULLDIM_TOL;
/// Allowance, × the rows' scale, for the error of the exact polygons' vertices (the clipping
/// tolerance is `1e-10` × scale) in the box filter.
pub const BOX_MARGIN: f64 = 1e-9;

/// A polytope with its normalised rows and (dimensions 1–2) bounding box, for repeated
/// intersection tests.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Normalised rows; `None` when a zero row proves the set empty.
    rows: Option<Rows>,
    /// The exact bounding box `(lo, hi)`, when it is cheap and the set is bounded, non-empty.
    bbox: Option<(Vec<f64>, Vec<f64>)>,
}

impl Prepared {
    /// Normalises `p`'s rows and, in dimensions 1 and 2 (exact, LP-free), takes its box.
    pub fn new(p: &Polytope) -> Result<Prepared> {
        let rows = p.norm_rows();
        let bbox = match &rows {
            Some(r) if (1..=2).contains(&r.n) => match ops::bbox(r) {
                Ok(b) => b,
                Err(PolytopeError::Unbounded) => None,
                Err(e) => return Err(e),
            },
            _ => None,
        };
        Ok(Prepared { rows, bbox })
    }

    /// The bounding box, when it was computed.
    pub fn bbox(&self) -> Option<(&[f64], &[f64])> {
        self.bbox
            .as_ref()
            .map(|(l, h)| (l.as_slice(), h.as_slice()))
    }

    /// The length that the box filter's margin is multiplied by (see the module docs).
    pub fn scale(&self) -> f64 {
        self.rows.as_ref().map_or(1.0, Rows::scale)
    }

    /// Is `self ∩ other` full-dimensional? Exactly `self.intersect(other)?.is_full_dim()?`
    /// (rows of `self` first), with the box filter in front.
    pub fn meets_full_dim(&self, other: &Prepared) -> Result<bool> {
        let (Some(a), Some(b)) = (&self.rows, &other.rows) else {
            return Ok(false);
        };
        super::rows::same_dim(a.n, b.n)?;
        if let (Some((la, ha)), Some((lb, hb))) = (self.bbox(), other.bbox()) {
            if boxes_apart(la, ha, lb, hb, a.scale().max(b.scale())) {
                return Ok(false);
            }
        }
        let mut both = Rows::new(a.n);
        both.a.reserve(a.a.len() + b.a.len());
        both.a.extend_from_slice(&a.a);
        both.a.extend_from_slice(&b.a);
        both.b.extend_from_slice(&a.b);
        both.b.extend_from_slice(&b.b);
        ops::full_dim(&both)
    }
}

/// Do the boxes `[la, ha]` and `[lb, hb]` overlap by less than [`BOX_GAP`] (less the margin
/// for rows of this scale) on some axis? Then no full-dimensional set lies in both.
pub fn boxes_apart(la: &[f64], ha: &[f64], lb: &[f64], hb: &[f64], scale: f64) -> bool {
    let gap = BOX_GAP - BOX_MARGIN * scale;
    (0..la.len()).any(|k| ha[k].min(hb[k]) - la[k].max(lb[k]) < gap)
}
