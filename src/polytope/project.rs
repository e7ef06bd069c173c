//! Exact projection (elimination of the trailing coordinates) and the lifted sets of the
//! abstraction: pre-images with input elimination, the lifted transition test, input sets.
//!
//! A bounded set in dimension at most `MAX_WALK_DIM` (4) projected to 1 or 2 coordinates is computed from its
//! vertices: the projection of a polytope is the convex hull of the projected vertices, and in
//! 2-D the hull's edges are the irredundant rows of the projection. Everything else goes
//! through Fourier–Motzkin elimination (pairwise positive/negative combinations with exact
//! cancellation of the eliminated coefficient, rows renormalised) with duplicate and
//! redundancy removal after every eliminated coordinate.

use super::enumerate::{enumerable, MAX_WALK_DIM};
use super::linalg::norm;
use super::ops::{irredundant, points};
use super::planar::hull;
use super::rows::Rows;
use super::{AffineMap, Polytope, PolytopeError, Result};

/// Coefficients of the eliminated variable below this (rows have unit norm) count as zero.
pub const FM_ZERO: f64 = 1e-13;

/// Projection of a normalised row set onto its first `k` coordinates; `None` when empty.
pub(crate) fn project_rows(r: &Rows, k: usize) -> Result<Option<Rows>> {
    let n = r.n;
    if k > n {
        return Err(PolytopeError::DimensionMismatch {
            expected: n,
            found: k,
        });
    }
    if k == n {
        return Ok(Some(r.clone()));
    }
    if (1..=2).contains(&k) && n <= MAX_WALK_DIM && (n <= 2 || enumerable(r)) {
        match points(r) {
            Ok(None) => return Ok(None),
            Ok(Some(v)) => return Ok(Some(hull_rows(&v, k))),
            Err(PolytopeError::Unbounded) | Err(PolytopeError::UnsupportedDimension { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let mut cur = r.clone();
    // Chernikov's rule: after `e` eliminations a row combined from more than `e + 1` original
    // rows is redundant; histories are bit sets of original rows (tracked up to 128 rows)
    let track = r.m() <= 128;
    let mut hist: Vec<u128> = (0..r.m())
        .map(|i| if track { 1u128 << i } else { 0 })
        .collect();
    let mut eliminated = 0u32;
    while cur.n > k {
        // eliminate the trailing coordinate whose elimination creates the fewest rows
        let mut best = (usize::MAX, cur.n - 1);
        for j in k..cur.n {
            let (mut p, mut q) = (0usize, 0usize);
            for i in 0..cur.m() {
                let v = cur.a[i * cur.n + j];
                if v > FM_ZERO {
                    p += 1;
                } else if v < -FM_ZERO {
                    q += 1;
                }
            }
            let cost = p * q + (cur.m() - p - q);
            if cost < best.0 {
                best = (cost, j);
            }
        }
        eliminated += 1;
        let limit = if track { eliminated + 1 } else { u32::MAX };
        (cur, hist) = match eliminate(&cur, &hist, best.1, limit) {
            None => return Ok(None),
            Some(e) => e,
        };
        match irredundant(&cur)? {
            None => return Ok(None),
            Some(keep) => {
                cur = cur.select(&keep);
                hist = keep.iter().map(|&i| hist[i]).collect();
            }
        }
    }
    Ok(Some(cur))
}

/// One Fourier–Motzkin step: eliminates coordinate `j`, dropping combinations whose history
/// has more than `limit` original rows; `None` when a combination proves the set empty.
fn eliminate(r: &Rows, hist: &[u128], j: usize, limit: u32) -> Option<(Rows, Vec<u128>)> {
    let n = r.n;
    let mut raw = Rows::new(n - 1);
    let mut raw_hist: Vec<u128> = Vec::new();
    let mut buf = vec![0.0; n - 1];
    let drop_col = |row: &[f64], buf: &mut Vec<f64>| {
        buf.clear();
        buf.extend(
            row.iter()
                .enumerate()
                .filter(|(c, _)| *c != j)
                .map(|(_, v)| *v),
        );
    };
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for i in 0..r.m() {
        let v = r.a[i * n + j];
        if v > FM_ZERO {
            pos.push(i);
        } else if v < -FM_ZERO {
            neg.push(i);
        } else {
            drop_col(r.row(i), &mut buf);
            raw.push(&buf, r.b[i]);
            raw_hist.push(hist[i]);
        }
    }
    let mut comb = vec![0.0; n];
    for &p in &pos {
        let cp = r.a[p * n + j];
        for &q in &neg {
            let h = hist[p] | hist[q];
            if h.count_ones() > limit {
                continue;
            }
            let cq = -r.a[q * n + j];
            for (c, (x, y)) in comb.iter_mut().zip(r.row(p).iter().zip(r.row(q))) {
                *c = x / cp + y / cq;
            }
            comb[j] = 0.0;
            drop_col(&comb, &mut buf);
            raw.push(&buf, r.b[p] / cp + r.b[q] / cq);
            raw_hist.push(h);
        }
    }
    let (normed, idx) = raw.normalize()?;
    let (d, keep) = normed.dedup();
    let h = keep.iter().map(|&i| raw_hist[idx[i]]).collect();
    Some((d, h))
}

/// The rows of the convex hull of the first `k` (1 or 2) coordinates of some points.
pub(crate) fn hull_rows(v: &[Vec<f64>], k: usize) -> Rows {
    let mut out = Rows::new(k);
    if k == 1 {
        let lo = v.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let hi = v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
        out.push(&[1.0], hi);
        out.push(&[-1.0], -lo);
        return out;
    }
    let h = hull(v.iter().map(|p| [p[0], p[1]]).collect());
    match h.len() {
        0 => {}
        1 => {
            let p = h[0];
            out.push(&[1.0, 0.0], p[0]);
            out.push(&[-1.0, 0.0], -p[0]);
            out.push(&[0.0, 1.0], p[1]);
            out.push(&[0.0, -1.0], -p[1]);
        }
        2 => {
            let (p, q) = (h[0], h[1]);
            let e = [q[0] - p[0], q[1] - p[1]];
            let l = e[0].hypot(e[1]);
            let e = [e[0] / l, e[1] / l];
            let nn = [e[1], -e[0]];
            let d = |a: [f64; 2], x: [f64; 2]| a[0] * x[0] + a[1] * x[1];
            out.push(&nn, d(nn, p));
            out.push(&[-nn[0], -nn[1]], -d(nn, p));
            out.push(&e, d(e, q));
            out.push(&[-e[0], -e[1]], -d(e, p));
        }
        len => {
            for i in 0..len {
                let (p, q) = (h[i], h[(i + 1) % len]);
                let nn = [q[1] - p[1], p[0] - q[0]];
                let l = norm(&nn);
                let nn = [nn[0] / l, nn[1] / l];
                // the mean of both ends balances the round-off of the two vertices
                let b = 0.5 * (nn[0] * (p[0] + q[0]) + nn[1] * (p[1] + q[1]));
                out.push(&nn, b);
            }
        }
    }
    out
}

/// Checks `map` against the dimensions `n` (state, rows of the target) and `m` (input).
fn check_map(map: &AffineMap, target_dim: usize, m: usize) -> Result<usize> {
    let n = map.a.ncols();
    super::rows::same_dim(target_dim, map.a.nrows())?;
    super::rows::same_dim(target_dim, map.b.nrows())?;
    super::rows::same_dim(target_dim, map.f.len())?;
    super::rows::same_dim(m, map.b.ncols())?;
    if map
        .a
        .iter()
        .chain(map.b.iter())
        .chain(map.f.iter())
        .any(|v| !v.is_finite())
    {
        return Err(PolytopeError::NonFinite);
    }
    Ok(n)
}

/// Which blocks of the lifted space come first.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Order {
    /// `(x, u)`.
    StateFirst,
    /// `(u, x)`.
    InputFirst,
}

/// The lifted rows `{(x, u) : x ∈ cell, u ∈ U, A x + B u + f ∈ target}` (`cell` optional),
/// normalised; `None` when a zero row proves the set empty.
pub(crate) fn lifted(
    cell: Option<&Polytope>,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
    order: Order,
) -> Result<Option<Rows>> {
    let m = u.dim();
    let n = check_map(map, target.dim(), m)?;
    if let Some(c) = cell {
        super::rows::same_dim(n, c.dim())?;
    }
    let nm = n + m;
    let (xo, uo) = match order {
        Order::StateFirst => (0, n),
        Order::InputFirst => (m, 0),
    };
    let mut raw = Rows::new(nm);
    let mut row = vec![0.0; nm];
    // target rows: H A x + H B u <= h - H f
    let (h, hb) = (target.a(), target.b());
    for i in 0..h.nrows() {
        row.iter_mut().for_each(|v| *v = 0.0);
        let mut rhs = hb[i];
        for t in 0..h.ncols() {
            let hit = h[(i, t)];
            if hit == 0.0 {
                continue;
            }
            for j in 0..n {
                row[xo + j] += hit * map.a[(t, j)];
            }
            for j in 0..m {
                row[uo + j] += hit * map.b[(t, j)];
            }
            rhs -= hit * map.f[t];
        }
        raw.push(&row, rhs);
    }
    for (p, off, d) in [(Some(u), uo, m), (cell, xo, n)] {
        if let Some(p) = p {
            for i in 0..p.n_rows() {
                row.iter_mut().for_each(|v| *v = 0.0);
                for j in 0..d {
                    row[off + j] = p.a()[(i, j)];
                }
                raw.push(&row, p.b()[i]);
            }
        }
    }
    if raw.a.iter().chain(raw.b.iter()).any(|v| !v.is_finite()) {
        return Err(PolytopeError::NonFinite);
    }
    Ok(raw.normalize().map(|(r, _)| r))
}
