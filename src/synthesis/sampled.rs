//! The sampled coverage beyond [`super::MAX_EXACT_COVERAGE_DIM`]: a fixed sequence of points of
//! X and the share of them that some polytope contains.
//!
//! The refinement asks for the coverage of its winning cells every round. Drawn again for
//! each call, the points were most of the cost (a rejection test in X per point), and each
//! point was tested against every cell's box. A [`CoverageSampler`] draws them once per
//! system and files them in a uniform grid of buckets over X's box, so a polytope is tested
//! only against the points in the buckets its box meets. Which points count as covered is
//! exactly what testing every point against every polytope gives.

use super::{system_scale, CoverageMethod, Result, COVERAGE_SAMPLES, COVERAGE_SEED};
use crate::model::System;
use crate::polytope::{uniform, Polytope, PolytopeError, VPoly};

/// Points per bucket the grid aims at: few enough that a small cell tests few points beyond
/// its box, many enough that the buckets of a big cell stay few.
const POINTS_PER_BUCKET: usize = 8;

/// The points drawn from X, filed by bucket.
struct Points {
    /// Dimension.
    n: usize,
    /// X's box: its lower corner, and per axis the buckets per unit of length.
    lo: Vec<f64>,
    inv: Vec<f64>,
    /// Buckets per axis.
    per_axis: usize,
    /// The points' coordinates, point after point, in bucket order.
    coords: Vec<f64>,
    /// Bucket `b`'s points are `start[b]..start[b + 1]`.
    start: Vec<usize>,
}

impl Points {
    /// `COVERAGE_SAMPLES` points of `x` from the fixed seed (uniform on its box, rejected
    /// outside it), filed by bucket.
    fn draw(x: &VPoly) -> Points {
        let (lo, hi) = x.bbox();
        let n = lo.len();
        let mut next = uniform(COVERAGE_SEED);
        let mut drawn: Vec<f64> = Vec::with_capacity(COVERAGE_SAMPLES * n);
        let mut p = vec![0.0; n];
        // X fills a positive share of its box; the bound on tries only guards against a bug.
        let mut tries = 0usize;
        while drawn.len() < COVERAGE_SAMPLES * n && tries < 1000 * COVERAGE_SAMPLES {
            tries += 1;
            for k in 0..n {
                p[k] = lo[k] + (hi[k] - lo[k]) * next();
            }
            if x.contains_point(&p) {
                drawn.extend_from_slice(&p);
            }
        }
        let target = (COVERAGE_SAMPLES / POINTS_PER_BUCKET).max(1) as f64;
        let per_axis = (target.powf(1.0 / n.max(1) as f64).floor() as usize).max(1);
        let inv = (0..n)
            .map(|k| {
                let w = hi[k] - lo[k];
                if w > 0.0 {
                    per_axis as f64 / w
                } else {
                    0.0
                }
            })
            .collect();
        let mut pts = Points {
            n,
            lo,
            inv,
            per_axis,
            coords: Vec::with_capacity(drawn.len()),
            start: Vec::new(),
        };
        let n_buckets = per_axis.pow(n as u32);
        let bucket_of = |q: &[f64]| pts.bucket(|k| pts.slot(k, q[k]));
        let mut count = vec![0usize; n_buckets + 1];
        for q in drawn.chunks(n.max(1)) {
            count[bucket_of(q) + 1] += 1;
        }
        for b in 0..n_buckets {
            count[b + 1] += count[b];
        }
        let mut fill = count.clone();
        let mut coords = vec![0.0; drawn.len()];
        for q in drawn.chunks(n.max(1)) {
            let b = bucket_of(q);
            coords[fill[b] * n..(fill[b] + 1) * n].copy_from_slice(q);
            fill[b] += 1;
        }
        pts.coords = coords;
        pts.start = count;
        pts
    }

    /// The bucket of coordinate `v` along axis `k`. Monotone in `v`, so the points of a box
    /// lie in the buckets between those of its corners.
    fn slot(&self, k: usize, v: f64) -> usize {
        let s = (v - self.lo[k]) * self.inv[k];
        // Truncation is the floor of a positive value; NaN and below 0 go to the first bucket.
        if s > 0.0 {
            (s as usize).min(self.per_axis - 1)
        } else {
            0
        }
    }

    /// The index of the bucket whose slot along axis `k` is `slot(k)`, the first axis
    /// fastest.
    fn bucket(&self, slot: impl Fn(usize) -> usize) -> usize {
        (0..self.n)
            .rev()
            .fold(0, |acc, k| acc * self.per_axis + slot(k))
    }

    /// Points drawn.
    fn len(&self) -> usize {
        self.coords.len() / self.n.max(1)
    }

    /// Calls `f(i, point)` on every point `i` in the box `[l, h]` (bounds included), and on
    /// some outside it, in the buckets the box meets.
    fn each_near(&self, l: &[f64], h: &[f64], mut f: impl FnMut(usize, &[f64])) {
        let n = self.n;
        let from: Vec<usize> = (0..n).map(|k| self.slot(k, l[k])).collect();
        let to: Vec<usize> = (0..n).map(|k| self.slot(k, h[k])).collect();
        if (0..n).any(|k| from[k] > to[k]) {
            return;
        }
        // An odometer over the buckets of the box, the first axis fastest.
        let mut at = from.clone();
        loop {
            let b = self.bucket(|k| at[k]);
            for i in self.start[b]..self.start[b + 1] {
                f(i, &self.coords[i * n..(i + 1) * n]);
            }
            let mut k = 0;
            while k < n && at[k] == to[k] {
                at[k] = from[k];
                k += 1;
            }
            if k == n {
                return;
            }
            at[k] += 1;
        }
    }
}

/// The points of the sampled coverage of one system, drawn once: its
/// [`CoverageSampler::share`] of a list of polytopes is what [`super::coverage`] gives.
pub struct CoverageSampler {
    pts: Points,
    /// The engine's scale for the system (as the polytopes are converted with).
    scale: f64,
}

impl CoverageSampler {
    /// Draws the points of `system`'s X.
    pub fn new(system: &System) -> Result<CoverageSampler> {
        let scale = system_scale(system)?;
        let x = VPoly::from_bounded_rows(&system.x, scale)?.ok_or(PolytopeError::Empty)?;
        Ok(CoverageSampler {
            pts: Points::draw(&x),
            scale,
        })
    }

    /// The share of the points that some polytope of `polys` contains, with its 95 %
    /// half-width.
    pub fn share(&self, polys: &[Polytope]) -> Result<(f64, CoverageMethod)> {
        let pts = &self.pts;
        let mut hit = vec![false; pts.len()];
        for p in polys {
            let Some(v) = VPoly::from_bounded_rows(p, self.scale)? else {
                continue;
            };
            let (l, h) = v.bbox();
            pts.each_near(&l, &h, |i, q| {
                if !hit[i]
                    && (0..q.len()).all(|k| l[k] <= q[k] && q[k] <= h[k])
                    && v.contains_point(q)
                {
                    hit[i] = true;
                }
            });
        }
        let drawn = pts.len();
        let hits = hit.iter().filter(|&&h| h).count();
        let share = if drawn == 0 {
            0.0
        } else {
            hits as f64 / drawn as f64
        };
        let half_width = 1.96 * (share * (1.0 - share) / drawn.max(1) as f64).sqrt();
        Ok((
            share,
            CoverageMethod::Sampled {
                samples: drawn,
                half_width,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of a box is visited, whatever the box: checked against a scan of all
    /// points on random boxes of a 4-D X (the bucketed walk may visit more, never fewer).
    #[test]
    fn each_near_visits_every_point_of_the_box() {
        let x = Polytope::from_box(&[-1.0, 0.0, -3.0, 2.0], &[1.0, 0.5, 3.0, 7.0]).expect("box");
        let xv = VPoly::from_bounded_rows(&x, 7.0)
            .expect("rows")
            .expect("bounded");
        let pts = Points::draw(&xv);
        assert_eq!(pts.len(), COVERAGE_SAMPLES);
        let (lo, hi) = xv.bbox();
        let mut next = uniform(0x1234_5678_9ABC_DEF1u64);
        for _ in 0..200 {
            let mut l = vec![0.0; 4];
            let mut h = vec![0.0; 4];
            for k in 0..4 {
                let (a, b) = (next(), next());
                // Boxes partly outside X too.
                let w = hi[k] - lo[k];
                l[k] = lo[k] - 0.2 * w + 1.4 * w * a.min(b);
                h[k] = lo[k] - 0.2 * w + 1.4 * w * a.max(b);
            }
            let inside = |q: &[f64]| (0..4).all(|k| l[k] <= q[k] && q[k] <= h[k]);
            let mut visited = vec![false; pts.len()];
            pts.each_near(&l, &h, |i, _| visited[i] = true);
            for (i, (q, seen)) in pts.coords.chunks(4).zip(&visited).enumerate() {
                assert!(!inside(q) || *seen, "point {i} of box {l:?}..{h:?} missed");
            }
        }
    }

    /// The share equals the brute force over the same points (every point against every
    /// polytope), on overlapping random boxes of a 4-D X, some of them reaching outside it.
    #[test]
    fn share_equals_testing_every_point_against_every_polytope() {
        let x = Polytope::from_box(&[-1.0; 4], &[1.0; 4]).expect("box");
        let xv = VPoly::from_bounded_rows(&x, 1.0)
            .expect("rows")
            .expect("bounded");
        let sampler = CoverageSampler {
            pts: Points::draw(&xv),
            scale: 1.0,
        };
        let mut next = uniform(0x0BAD_5EED_1234_5678u64);
        let polys: Vec<Polytope> = (0..40)
            .map(|_| {
                let lo: Vec<f64> = (0..4).map(|_| -1.2 + 2.0 * next()).collect();
                let hi: Vec<f64> = lo.iter().map(|l| l + 0.05 + 0.6 * next()).collect();
                Polytope::from_box(&lo, &hi).expect("box")
            })
            .collect();
        let (share, _) = sampler.share(&polys).expect("share");
        let pts = &sampler.pts;
        let hits = (0..pts.len())
            .filter(|&i| {
                let q = &pts.coords[i * 4..(i + 1) * 4];
                polys.iter().any(|p| p.contains_point(q, 0.0))
            })
            .count();
        assert!(
            hits > 0 && hits < pts.len(),
            "{hits} of {} points",
            pts.len()
        );
        assert_eq!(share, hits as f64 / pts.len() as f64);
    }
}
