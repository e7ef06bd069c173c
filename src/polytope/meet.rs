//! Do two convex polygons meet in volume? Settled without the exact test when the answer holds
//! with a wide margin: a disc well inside both says yes, an edge line with the other polygon
//! well beyond it says no. Otherwise (the polygons touch along an edge or at a corner, or
//! nearly so) [`meet_by_margin`] answers `None` and the caller asks the exact test,
//! [`super::Polytope::is_full_dim`] of the two polygons' rows.
//!
//! Why: the 2-D grid classes of a controller (`synthesis/grid.rs`) ask this question for every
//! pair of an input cell and a transition, millions of times on a refined cover, and almost
//! every answer is clear; the exact test builds the intersection's rows and polygon for each.
//! The margins are chosen so that the certificate never disagrees with the exact test (the
//! constants' docs say why), so every output is the same as the exact test's.

use super::halfspace::HalfPlane;
use super::planar::{CLIP_BOX, CLIP_TOL};
use super::polygon::{bbox_of, Polygon, P2};
use super::FULLDIM_TOL;

/// A disc of this radius × the scale inside both polygons settles their meeting in volume as
/// yes. The exact test's polygon then has area / perimeter at least half the radius, over 20 ×
/// more than `2 · FULLDIM_TOL` × its bounding box, above which the exact test answers yes.
pub const MEET_DISC_REL: f64 = 1e-5;
/// Polygons this far apart (× the scale) along an edge normal of one are disjoint for the
/// exact test: its clip keeps points outside a row by at most `CLIP_TOL · CLIP_BOX` (`1e-10`) ×
/// the scale, and when every interior angle's half-sine is at least [`MEET_MIN_HALF_SINE`] such
/// points lie within `1e-8` × the scale of the polygon, 100 × less than this gap (asserted: over 50 ×).
pub const MEET_GAP_REL: f64 = 1e-6;
/// See [`MEET_GAP_REL`]: polygons with a sharper corner are not separated by the certificate.
pub const MEET_MIN_HALF_SINE: f64 = 1e-2;

// The margins' arguments, checked when the constants change.
const _: () = assert!(MEET_DISC_REL / 2.0 > 20.0 * 2.0 * FULLDIM_TOL);
const _: () = assert!(MEET_GAP_REL > 50.0 * CLIP_TOL * CLIP_BOX / MEET_MIN_HALF_SINE);

/// A convex polygon (counter-clockwise, at least three vertices for a certificate) with its
/// edge rows, its vertex average and whether its corners are blunt enough for the separation
/// certificate.
#[derive(Debug, Clone)]
pub struct MeetShape {
    v: Vec<P2>,
    rows: Vec<HalfPlane>,
    mid: P2,
    lo: P2,
    hi: P2,
    blunt: bool,
}

impl MeetShape {
    /// The shape of `p`; its rows are [`Polygon::rows`], the rows the exact test is given.
    pub fn new(p: Polygon) -> MeetShape {
        let n = p.v.len().max(1) as f64;
        let mid =
            p.v.iter()
                .fold([0.0, 0.0], |m, q| [m[0] + q[0] / n, m[1] + q[1] / n]);
        let rows = p.rows();
        // The turn φ between consecutive edge normals and the interior angle θ = π − φ at
        // their vertex: sin(θ/2) = √((1 + cos φ) / 2).
        let blunt = rows.len() >= 3
            && rows.len() == p.v.len()
            && (0..rows.len()).all(|i| {
                let (a, b) = (rows[i].a, rows[(i + 1) % rows.len()].a);
                let cos = a[0] * b[0] + a[1] * b[1];
                0.5 * (1.0 + cos) >= MEET_MIN_HALF_SINE * MEET_MIN_HALF_SINE
            });
        let (lo, hi) = bbox_of(&p.v);
        MeetShape {
            v: p.v,
            rows,
            mid,
            lo,
            hi,
            blunt,
        }
    }

    /// The edge rows ([`Polygon::rows`] of the polygon), for the exact test.
    pub fn rows(&self) -> &[HalfPlane] {
        &self.rows
    }

    /// The least slack of `x` in the edge rows: its distance inside (negative: outside).
    fn slack(&self, x: P2) -> f64 {
        self.rows
            .iter()
            .map(|h| h.b - h.a[0] * x[0] - h.a[1] * x[1])
            .fold(f64::INFINITY, f64::min)
    }

    /// Is all of `other` beyond one of this polygon's edge lines by more than `gap`?
    fn separates(&self, other: &MeetShape, gap: f64) -> bool {
        self.rows.iter().any(|h| {
            other
                .v
                .iter()
                .all(|q| h.a[0] * q[0] + h.a[1] * q[1] - h.b > gap)
        })
    }
}

/// `Some(answer)` to "is `a ∩ b` full-dimensional?" when a margin settles it, `None` when the
/// exact test must. `scale` is at least 1 and at least twice every coordinate of both polygons'
/// bounding boxes (the margins are relative to it).
pub fn meet_by_margin(a: &MeetShape, b: &MeetShape, scale: f64) -> Option<bool> {
    if a.rows.len() < 3 || b.rows.len() < 3 {
        return None;
    }
    // Candidate centres: the middle of the two boxes' overlap (the disc's best centre when both
    // are boxes), the vertex averages, and their midpoint.
    let overlap = [
        0.5 * (a.lo[0].max(b.lo[0]) + a.hi[0].min(b.hi[0])),
        0.5 * (a.lo[1].max(b.lo[1]) + a.hi[1].min(b.hi[1])),
    ];
    let between = [0.5 * (a.mid[0] + b.mid[0]), 0.5 * (a.mid[1] + b.mid[1])];
    let disc = MEET_DISC_REL * scale;
    if [overlap, a.mid, b.mid, between]
        .iter()
        .any(|&c| a.slack(c).min(b.slack(c)) >= disc)
    {
        return Some(true);
    }
    let gap = MEET_GAP_REL * scale;
    if a.blunt && b.blunt && (a.separates(b, gap) || b.separates(a, gap)) {
        return Some(false);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::polygon::hull;
    use crate::polytope::{HalfSpace, Polytope};

    /// A seeded generator in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The exact test the certificate stands in for: the rows of both polygons, intersected.
    fn exact(a: &Polygon, b: &Polygon) -> bool {
        let rows = |p: &Polygon| -> Vec<HalfSpace> {
            p.rows()
                .into_iter()
                .map(|h| HalfSpace::new(h.a.to_vec(), h.b))
                .collect()
        };
        let pa = Polytope::from_rows(2, &rows(a)).unwrap();
        let pb = Polytope::from_rows(2, &rows(b)).unwrap();
        pa.intersect(&pb).unwrap().is_full_dim().unwrap()
    }

    fn scale_of(a: &Polygon, b: &Polygon) -> f64 {
        a.v.iter()
            .chain(&b.v)
            .flatten()
            .fold(1.0f64, |m, x| m.max(2.0 * x.abs()))
    }

    /// A random convex polygon around `c` of size `r`: a box, a triangle, a thin sliver or the
    /// hull of random points.
    fn polygon(g: &mut Lcg, slivers: &mut usize, c: P2, r: f64) -> Polygon {
        let kind = (g.next() * 4.0) as usize;
        *slivers += usize::from(kind == 2);
        let pts: Vec<P2> = match kind {
            0 => {
                let (w, h) = (r * (0.2 + g.next()), r * (0.2 + g.next()));
                vec![
                    [c[0] - w, c[1] - h],
                    [c[0] + w, c[1] - h],
                    [c[0] + w, c[1] + h],
                    [c[0] - w, c[1] + h],
                ]
            }
            1 => (0..3)
                .map(|_| [c[0] + r * (g.next() - 0.5), c[1] + r * (g.next() - 0.5)])
                .collect(),
            2 => {
                // a sliver: long, and as thin as 1e-9 of its length
                let t = 10f64.powf(-9.0 * g.next());
                let ang = g.next() * std::f64::consts::PI;
                let (dx, dy) = (ang.cos() * r, ang.sin() * r);
                vec![
                    [c[0] - dx, c[1] - dy],
                    [c[0] + dx, c[1] + dy],
                    [c[0] + dx - dy * t, c[1] + dy + dx * t],
                ]
            }
            _ => (0..8)
                .map(|_| [c[0] + r * (g.next() - 0.5), c[1] + r * (g.next() - 0.5)])
                .collect(),
        };
        Polygon {
            v: hull(pts, 1e-12 * r.max(c[0].abs()).max(c[1].abs())),
        }
    }

    /// Random pairs (overlapping, apart, nearly touching, slivers, at scales from 1e-3 to 1e3),
    /// and pairs that share an edge (a polygon and its half-turn about an edge's middle):
    /// every certificate agrees with the exact test, most pairs get one, and no touching pair
    /// does.
    #[test]
    fn certificates_agree_with_the_exact_test() {
        let mut g = Lcg(0x5eed_2024);
        let (mut pairs, mut certified, mut yes, mut touching_certified) = (0, 0, 0, 0);
        // pairs without a touch or a sliver, and how many of them were certified
        let (mut plain, mut plain_certified) = (0, 0);
        for _ in 0..20_000 {
            let s = 10f64.powf(6.0 * g.next() - 3.0);
            let ca = [s * (g.next() - 0.5), s * (g.next() - 0.5)];
            let mut slivers = 0;
            let a = polygon(&mut g, &mut slivers, ca, s * 0.3);
            if a.v.len() < 3 {
                continue;
            }
            let (b, touching) = if g.next() < 0.25 {
                // `a` turned half a turn about the middle of one of its edges: the edge maps
                // onto itself and the copy lies beyond its line, so the two share that edge
                let k = (g.next() * a.v.len() as f64) as usize % a.v.len();
                let (p, q) = (a.v[k], a.v[(k + 1) % a.v.len()]);
                let m = [p[0] + q[0], p[1] + q[1]];
                let v = a.v.iter().map(|x| [m[0] - x[0], m[1] - x[1]]).collect();
                (Polygon { v }, true)
            } else {
                let d = s * 0.6 * g.next();
                let ang = g.next() * std::f64::consts::TAU;
                let cb = [ca[0] + d * ang.cos(), ca[1] + d * ang.sin()];
                (polygon(&mut g, &mut slivers, cb, s * 0.3), false)
            };
            if b.v.len() < 3 {
                continue;
            }
            pairs += 1;
            let is_plain = !touching && slivers == 0;
            plain += usize::from(is_plain);
            let scale = scale_of(&a, &b);
            let cert = meet_by_margin(
                &MeetShape::new(a.clone()),
                &MeetShape::new(b.clone()),
                scale,
            );
            if let Some(answer) = cert {
                assert_eq!(answer, exact(&a, &b), "{:?} {:?}", a.v, b.v);
                certified += 1;
                touching_certified += usize::from(touching);
                yes += usize::from(answer);
                plain_certified += usize::from(is_plain);
            }
        }
        assert!(pairs > 15_000, "pairs {pairs}");
        eprintln!(
            "{certified} of {pairs} certified ({yes} meet), {plain_certified} of {plain} plain"
        );
        // Pairs with neither a touch nor a sliver are nearly all clear.
        assert!(
            plain_certified * 100 > plain * 85,
            "{plain_certified} of {plain}"
        );
        // Both certificates are exercised.
        assert!(yes > 1000 && certified - yes > 1000, "{yes} of {certified}");
        // Polygons sharing an edge are never certified.
        assert_eq!(touching_certified, 0);
    }

    /// The certificate for `a` and `b` at their scale.
    fn meet(a: &Polygon, b: &Polygon) -> Option<bool> {
        meet_by_margin(
            &MeetShape::new(a.clone()),
            &MeetShape::new(b.clone()),
            scale_of(a, b),
        )
    }

    /// Grid neighbours touch along an edge or a corner: no certificate, and the exact test says
    /// they do not meet in volume; boxes overlapping by a hair are left to the exact test too.
    #[test]
    fn touching_grid_cells_are_left_to_the_exact_test() {
        let cell = |x: f64, y: f64, w: f64| Polygon::from_box([x, y], [x + w, y + w]);
        for w in [1e-3, 0.125, 1.0, 250.0] {
            let a = cell(w, w, w);
            for (dx, dy) in [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let b = cell(w + dx * w, w + dy * w, w);
                assert_eq!(meet(&a, &b), None);
                assert!(!exact(&a, &b));
            }
            let hair = cell(w + w * (1.0 - 1e-12), w, w);
            assert_eq!(meet(&a, &hair), None);
            let half = cell(1.5 * w, 1.5 * w, w);
            assert_eq!(meet(&a, &half), Some(true));
            assert!(exact(&a, &half));
        }
    }
}
