//! The point location behind [`super::Replay::locate`]: a uniform grid of buckets over the
//! cells' boxes, so that locating a point tests the few cells whose box holds it instead of
//! every cell (a refined controller has thousands of cells, and a run locates at every step).
//!
//! A cell's box is read off its axis-aligned rows (one non-zero entry, `a x_j <= b`), with
//! the slack of the containment test and a margin for rounding, so it holds every point that
//! `contains_point(x, tol)` accepts: every other row only cuts the cell smaller, and an axis
//! without such a row is unbounded. A bucket lists, in id order, every cell whose box meets
//! it; [`CellIndex::candidates`] of a point is its bucket's list merged with the cells too
//! big to list (also in id order). Bucket coordinates are monotone in the point (IEEE
//! rounding is), so a point inside a box falls in a bucket of that box: the candidates hold
//! every cell that contains the point, in the order a scan of all cells meets them, and the
//! replay's rules pick the same cell from either.

use crate::polytope::Polytope;

/// Margin, relative to `1 + |bound|`, added to a bound read off a row: `fl(a x) <= b + tol`
/// holds a few ulps past `(b + tol) / a`. Generous: a wider box only adds candidates, which
/// the containment test then rejects.
const ROUNDING_MARGIN: f64 = 1e-9;

/// A cell whose box meets more buckets than this is a candidate of every point instead, so
/// the index holds at most this many entries per cell.
const MAX_BUCKETS_PER_CELL: usize = 64;

/// At most this many buckets (about one per cell below it).
const MAX_BUCKETS: usize = 1 << 20;

/// The bucket grid over the cells of one replay.
#[derive(Debug, Clone)]
pub(super) struct CellIndex {
    /// Dimension of the points.
    dim: usize,
    /// Per axis, the lower end of the grid.
    origin: Vec<f64>,
    /// Per axis, the width of a bucket.
    width: Vec<f64>,
    /// Per axis, the number of buckets.
    counts: Vec<usize>,
    /// The cell ids (ascending) whose box meets each bucket, the first axis slowest.
    buckets: Vec<Vec<usize>>,
    /// The cells (ascending) that are candidates of every point.
    everywhere: Vec<usize>,
}

/// The box `(lo, hi)` that holds every point `x` with `poly.contains_point(x, tol)`.
fn cell_box(poly: &Polytope, tol: f64) -> (Vec<f64>, Vec<f64>) {
    let n = poly.dim();
    let (a, b) = (poly.a(), poly.b());
    let mut lo = vec![f64::NEG_INFINITY; n];
    let mut hi = vec![f64::INFINITY; n];
    for i in 0..poly.n_rows() {
        let mut nonzero = (0..n).filter(|&j| a[(i, j)] != 0.0);
        let (Some(j), None) = (nonzero.next(), nonzero.next()) else {
            continue;
        };
        let bound = (b[i] + tol) / a[(i, j)];
        let margin = ROUNDING_MARGIN * (1.0 + bound.abs());
        // `min`/`max` skip a NaN bound, which then bounds nothing.
        if a[(i, j)] > 0.0 {
            hi[j] = hi[j].min(bound + margin);
        } else {
            lo[j] = lo[j].max(bound - margin);
        }
    }
    (lo, hi)
}

impl CellIndex {
    /// The index of `cells` (ids are positions) of dimension `dim`, for containment with
    /// slack `tol`.
    pub(super) fn new<'a>(
        dim: usize,
        cells: impl ExactSizeIterator<Item = &'a Polytope>,
        tol: f64,
    ) -> CellIndex {
        let n_cells = cells.len();
        let boxes: Vec<(Vec<f64>, Vec<f64>)> = cells
            .map(|p| {
                if p.dim() == dim {
                    cell_box(p, tol)
                } else {
                    // Contains no point of dimension `dim`; unbounded keeps the rule simple.
                    (vec![f64::NEG_INFINITY; dim], vec![f64::INFINITY; dim])
                }
            })
            .collect();
        // About one bucket per cell, the same count on every axis.
        let target = n_cells.clamp(1, MAX_BUCKETS);
        let per_axis = if dim == 0 {
            1
        } else {
            ((target as f64).powf(1.0 / dim as f64).floor() as usize).max(1)
        };
        let (mut origin, mut width, mut counts) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..dim {
            let finite = boxes
                .iter()
                .flat_map(|(l, h)| [l[k], h[k]])
                .filter(|v| v.is_finite());
            let (min, max) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let w = (max - min) / per_axis as f64;
            if w.is_finite() && w > 0.0 {
                origin.push(min);
                width.push(w);
                counts.push(per_axis);
            } else {
                origin.push(0.0);
                width.push(1.0);
                counts.push(1);
            }
        }
        let total: usize = counts.iter().product();
        let mut index = CellIndex {
            dim,
            origin,
            width,
            counts,
            buckets: vec![Vec::new(); total],
            everywhere: Vec::new(),
        };
        for (id, (lo, hi)) in boxes.iter().enumerate() {
            index.insert(id, lo, hi);
        }
        index
    }

    /// The bucket coordinate of `v` on axis `k`: monotone in `v`, clamped to the grid.
    fn coordinate(&self, k: usize, v: f64) -> usize {
        let t = (v - self.origin[k]) / self.width[k];
        let last = self.counts[k] - 1;
        if t.is_nan() || t < 0.0 {
            0
        } else if t >= last as f64 {
            last
        } else {
            // In [0, last): the cast cannot saturate.
            (t.floor() as usize).min(last)
        }
    }

    /// Lists cell `id` with box `lo..hi` in every bucket the box meets, or everywhere.
    fn insert(&mut self, id: usize, lo: &[f64], hi: &[f64]) {
        let from: Vec<usize> = (0..self.dim).map(|k| self.coordinate(k, lo[k])).collect();
        let to: Vec<usize> = (0..self.dim).map(|k| self.coordinate(k, hi[k])).collect();
        // `lo > hi` on an axis: the rows exclude every point, so the cell is in no bucket.
        if (0..self.dim).any(|k| lo[k] > hi[k] || from[k] > to[k]) {
            return;
        }
        let span = (0..self.dim).fold(1usize, |s, k| s.saturating_mul(to[k] - from[k] + 1));
        if span > MAX_BUCKETS_PER_CELL {
            self.everywhere.push(id);
            return;
        }
        // An odometer over the bucket coordinates from `from` to `to`, the last axis fastest.
        let mut at = from.clone();
        loop {
            let flat = self.flat(&at);
            self.buckets[flat].push(id);
            let mut k = self.dim;
            loop {
                if k == 0 {
                    return;
                }
                k -= 1;
                if at[k] < to[k] {
                    at[k] += 1;
                    break;
                }
                at[k] = from[k];
            }
        }
    }

    /// The position in `buckets` of the bucket at coordinates `at`.
    fn flat(&self, at: &[usize]) -> usize {
        at.iter()
            .zip(&self.counts)
            .fold(0, |flat, (&c, &count)| flat * count + c)
    }

    /// The ids, ascending, of the cells that may contain `x`: a superset of those that do.
    /// `None` for a point that is not of the index's dimension or not finite (which no cell
    /// contains; the caller scans).
    pub(super) fn candidates(&self, x: &[f64]) -> Option<Vec<usize>> {
        if x.len() != self.dim || x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let at: Vec<usize> = (0..self.dim).map(|k| self.coordinate(k, x[k])).collect();
        let listed = &self.buckets[self.flat(&at)];
        // Both lists ascend: merge them.
        let (mut i, mut j) = (0, 0);
        let mut out = Vec::with_capacity(listed.len() + self.everywhere.len());
        while i < listed.len() || j < self.everywhere.len() {
            let take_listed =
                j == self.everywhere.len() || (i < listed.len() && listed[i] < self.everywhere[j]);
            if take_listed {
                out.push(listed[i]);
                i += 1;
            } else {
                out.push(self.everywhere[j]);
                j += 1;
            }
        }
        Some(out)
    }
}
