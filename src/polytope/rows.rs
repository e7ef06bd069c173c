//! Row storage used inside the engine, and the engine's tolerances.
//!
//! Every algorithm works on [`Rows`]: a row-major copy of `A x <= b` in which every row has been
//! scaled to a unit-norm normal, so that `b_i` is a signed distance and every absolute
//! tolerance below can be multiplied by one length, the *scale* of the problem. The scale of a
//! row set is `max(1, max_i |b_i|)` after normalisation (the distance from the origin of the
//! farthest constraint); [`crate::polytope::FULLDIM_TOL`] uses the set-based scale
//! `max(1, ‖c‖∞ + r)` of the Chebyshev ball `(c, r)` instead (see [`crate::polytope::Polytope::chebyshev`]).

use super::linalg::{dot, inf_dist, inf_norm};
use super::{Polytope, PolytopeError, Result};
use nalgebra::{DMatrix, DVector};

/// A row whose normal is shorter than this multiple of `|b|` is treated as `0 · x <= b` (after
/// normalisation it would be a halfspace more than 1e14 away).
pub const ZERO_ROW_REL: f64 = 1e-14;
/// Two unit normals closer than this (∞-norm) are parallel; with equal right-hand sides (within
/// [`DUP_TOL`] × scale) the rows are duplicates.
pub const PARALLEL_TOL: f64 = 1e-10;
/// Right-hand sides of parallel rows that differ by less than this × scale are equal.
pub const DUP_TOL: f64 = 1e-10;
/// A point satisfies a row if `a · x <= b + FEAS_TOL × scale` (vertex enumeration, clipping).
pub const FEAS_TOL: f64 = 1e-10;
/// A row is tight at a point if `|a · x - b| <= TIGHT_TOL × scale`.
pub const TIGHT_TOL: f64 = 1e-8;
/// Two vertices closer than this × scale (∞-norm) are the same vertex.
pub const MERGE_TOL: f64 = 1e-9;
/// A direction `d` (unit) is a recession direction if `a · d <= RAY_TOL` for every row.
pub const RAY_TOL: f64 = 1e-11;
/// LP redundancy test: a row is redundant if `max a · x <= b + REDUND_TOL × scale` over the
/// others (clarabel's default accuracy is about 1e-8 relative).
pub const REDUND_TOL: f64 = 1e-8;
/// Containment `Q ⊆ P` allows `max_{x∈Q} a · x <= b + CONTAIN_TOL × scale` per row of `P`.
pub const CONTAIN_TOL: f64 = 1e-8;
/// A Chebyshev LP whose optimal signed radius is below `-EMPTY_TOL × scale` means "empty";
/// between that and zero the set is a (possibly lower-dimensional) non-empty set of radius 0.
pub const EMPTY_TOL: f64 = 1e-9;
/// Grid of the canonical form: coefficients are rounded to multiples of `2^-30` (about 9.3e-10),
/// which are exact in `f64`, so that equal sets give bit-identical canonical rows.
pub const CANON_GRID: f64 = 1.0 / (1u64 << 30) as f64;
/// Largest number of `n`-subsets of rows that vertex enumeration will try before falling back
/// to LPs (or reporting the operation as unsupported).
pub const MAX_SUBSETS: usize = 20_000;

/// Row-major constraint rows `a_i · x <= b_i` in dimension `n`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rows {
    /// Ambient dimension.
    pub n: usize,
    /// Row-major coefficients, `m × n`.
    pub a: Vec<f64>,
    /// Right-hand sides, `m`.
    pub b: Vec<f64>,
}

impl Rows {
    /// No rows in dimension `n`.
    pub fn new(n: usize) -> Rows {
        Rows::with_capacity(n, 0)
    }

    /// No rows in dimension `n`, with room for `m` (the hot paths of the engine build row
    /// sets of a known size, and growing them one row at a time was a fair share of their
    /// allocations).
    pub fn with_capacity(n: usize, m: usize) -> Rows {
        Rows {
            n,
            a: Vec::with_capacity(n * m),
            b: Vec::with_capacity(m),
        }
    }

    /// Number of rows.
    pub fn m(&self) -> usize {
        self.b.len()
    }

    /// Row `i`'s normal.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.a[i * self.n..(i + 1) * self.n]
    }

    /// Appends `a · x <= b`.
    pub fn push(&mut self, a: &[f64], b: f64) {
        debug_assert_eq!(a.len(), self.n);
        self.a.extend_from_slice(a);
        self.b.push(b);
    }

    /// `a_i · x - b_i`.
    pub fn slack(&self, i: usize, x: &[f64]) -> f64 {
        dot(self.row(i), x) - self.b[i]
    }

    /// `max(1, max |b_i|)`: the length that absolute tolerances are multiplied by.
    pub fn scale(&self) -> f64 {
        self.b.iter().fold(1.0f64, |s, v| s.max(v.abs()))
    }

    /// The rows of a polytope, as stored.
    pub fn raw(p: &Polytope) -> Rows {
        let (m, n) = (p.a.nrows(), p.a.ncols());
        let mut a = Vec::with_capacity(m * n);
        for i in 0..m {
            for j in 0..n {
                a.push(p.a[(i, j)]);
            }
        }
        Rows {
            n,
            a,
            b: p.b.iter().copied().collect(),
        }
    }

    /// Unit-normal rows of `p` with the index of each row in `p`; zero rows are dropped when
    /// they hold (`0 <= b`) and make the result `None` (the set is empty) when they do not.
    pub fn normalized(p: &Polytope) -> Option<(Rows, Vec<usize>)> {
        Rows::raw(p).normalize()
    }

    /// See [`Rows::normalized`].
    pub fn normalize(&self) -> Option<(Rows, Vec<usize>)> {
        let mut out = Rows::new(self.n);
        let mut idx = Vec::with_capacity(self.m());
        let mut buf = vec![0.0; self.n];
        for i in 0..self.m() {
            let r = self.row(i);
            // scaled so that huge coefficients do not overflow the sum of squares
            let big = inf_norm(r);
            let nrm = if big > 0.0 {
                big * r.iter().map(|v| (v / big) * (v / big)).sum::<f64>().sqrt()
            } else {
                0.0
            };
            let bi = self.b[i];
            if nrm == 0.0 || nrm <= ZERO_ROW_REL * bi.abs() || !nrm.is_normal() {
                if bi < 0.0 {
                    return None;
                }
                continue;
            }
            for (o, v) in buf.iter_mut().zip(r) {
                *o = v / nrm;
            }
            out.push(&buf, bi / nrm);
            idx.push(i);
        }
        Some((out, idx))
    }

    /// Drops parallel duplicates (keeping the tighter, the first on ties), returning the kept
    /// indices. Rows must be normalised.
    pub fn dedup(&self) -> (Rows, Vec<usize>) {
        let s = self.scale();
        let m = self.m();
        let mut keep: Vec<usize> = Vec::with_capacity(m);
        for i in 0..m {
            let mut dup = false;
            for k in keep.iter_mut() {
                if inf_dist(self.row(*k), self.row(i)) <= PARALLEL_TOL {
                    if self.b[i] < self.b[*k] - DUP_TOL * s {
                        *k = i;
                    }
                    dup = true;
                    break;
                }
            }
            if !dup {
                keep.push(i);
            }
        }
        keep.sort_unstable();
        (self.select(&keep), keep)
    }

    /// The rows with the given indices, in that order.
    pub fn select(&self, idx: &[usize]) -> Rows {
        let mut out = Rows::with_capacity(self.n, idx.len());
        for &i in idx {
            out.push(self.row(i), self.b[i]);
        }
        out
    }

    /// The polytope of these rows (no checks: the rows come from finite data).
    pub fn to_poly(&self) -> Polytope {
        let m = self.m();
        Polytope {
            a: DMatrix::from_row_slice(m, self.n, &self.a),
            b: DVector::from_column_slice(&self.b),
        }
    }
}

/// Checks that two dimensions agree.
pub(crate) fn same_dim(expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(PolytopeError::DimensionMismatch { expected, found })
    }
}

/// Calls `f` on every `k`-subset of `0..m` in lexicographic order; stops early when `f`
/// returns `false`.
pub(crate) fn for_each_subset(m: usize, k: usize, mut f: impl FnMut(&[usize]) -> bool) {
    if k > m {
        return;
    }
    let mut idx: Vec<usize> = (0..k).collect();
    loop {
        if !f(&idx) {
            return;
        }
        // advance to the next combination
        let mut i = k;
        loop {
            if i == 0 {
                return;
            }
            i -= 1;
            if idx[i] < m - k + i {
                idx[i] += 1;
                for j in i + 1..k {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
        }
    }
}

/// `C(m, k)`, saturating.
pub(crate) fn binom(m: usize, k: usize) -> usize {
    if k > m {
        return 0;
    }
    let k = k.min(m - k);
    let mut r: u128 = 1;
    for i in 0..k {
        r = r * (m - i) as u128 / (i + 1) as u128;
        if r > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    r as usize
}
