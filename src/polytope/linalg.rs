//! The one dense linear-algebra kernel of `polytope`: every solve, rank, null
//! vector, orthonormal basis and inverse that `polytope` (and through it the abstraction)
//! computes lives here, on row-major `f64` slices.
//!
//! There are two ranks, and they are not interchangeable: [`rank_and_null`] eliminates
//! column by column (partial pivoting, Gauss–Jordan), which also gives the null vector of a
//! rank `n - 1` matrix, and is what vertex enumeration by edges (`enumerate.rs`) and the
//! facet test of `ops.rs` decide with; [`rank_in_place`] chooses the largest entry of the
//! whole remaining block (complete pivoting), which the vertex-and-facet polytopes (`vrep/`)
//! need (its doc says why). Near a tolerance they can disagree, and each caller's outputs
//! are pinned by the snapshots, so each keeps its own. The affine ranks of point sets share
//! the unit difference vectors ([`unit_differences`]) and differ only in that rank. The
//! dense inverse and the rank by singular values of [`Polytope::image`] and the
//! full-dimensionality test of lifted sets are nalgebra's ([`checked_inverse`], [`svd_rank`]).
//!
//! The vertex-and-facet polytopes count their solves and ranks (`vrep/steps.rs`); the
//! routines here do not count.
//!
//! [`Polytope::image`]: super::Polytope::image

use super::halfspace::HalfPlane;
use super::polygon::P2;
use nalgebra::DMatrix;

/// Partial pivots smaller than this make a small dense system singular (rows have unit norm,
/// so the pivots are sines of angles between constraint normals).
pub const SING_TOL: f64 = 1e-11;

/// The largest residual `‖A A⁻¹ − I‖_max` for which the dense inverse (`checked_inverse`) is
/// trusted.
pub const INVERSE_RESIDUAL_TOL: f64 = 1e-9;

/// `Σ x_i y_i`.
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Euclidean norm.
pub(crate) fn norm(x: &[f64]) -> f64 {
    dot(x, x).sqrt()
}

/// `max_i |x_i - y_i|`.
pub(crate) fn inf_dist(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).fold(0.0, |m, (a, b)| m.max((a - b).abs()))
}

/// `max_i |x_i|`.
pub(crate) fn inf_norm(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, a| m.max(a.abs()))
}

/// The partial pivot of column `col` of a row-major matrix with `n` columns among rows
/// `first..end`: the first row of largest magnitude in that column, and the magnitude.
fn column_pivot(a: &[f64], n: usize, col: usize, first: usize, end: usize) -> (usize, f64) {
    let mut piv = first;
    let mut best = a[first * n + col].abs();
    for row in first + 1..end {
        let v = a[row * n + col].abs();
        if v > best {
            best = v;
            piv = row;
        }
    }
    (piv, best)
}

/// Solves the dense `n × n` system `M x = r` (row-major) by Gaussian elimination with partial
/// pivoting; `None` when a pivot is below [`SING_TOL`] times the largest entry of its column.
pub(crate) fn solve(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<()> {
    solve_pivot(n, m, r).map(|_| ())
}

/// [`solve`], returning the smallest pivot's magnitude: with unit rows, a measure of how well
/// the system is conditioned (the solution's error grows as the pivots shrink).
pub(crate) fn solve_pivot(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<f64> {
    let mut smallest = f64::INFINITY;
    for col in 0..n {
        let (piv, best) = column_pivot(m, n, col, col, n);
        if best < SING_TOL {
            return None;
        }
        smallest = smallest.min(best);
        if piv != col {
            for j in 0..n {
                m.swap(col * n + j, piv * n + j);
            }
            r.swap(col, piv);
        }
        let d = m[col * n + col];
        for row in col + 1..n {
            let f = m[row * n + col] / d;
            if f != 0.0 {
                for j in col..n {
                    m[row * n + j] -= f * m[col * n + j];
                }
                r[row] -= f * r[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut v = r[col];
        for j in col + 1..n {
            v -= m[col * n + j] * r[j];
        }
        r[col] = v / m[col * n + col];
    }
    Some(smallest)
}

/// Numerical rank of a row-major `m × n` matrix by Gauss–Jordan elimination with partial
/// pivoting (pivots below `tol` count as zero), and for rank `n - 1` a unit vector spanning
/// its null space.
#[allow(
    clippy::expect_used,
    reason = "rank n-1 of n columns leaves exactly one free column"
)]
pub(crate) fn rank_and_null(
    m: usize,
    n: usize,
    src: &[f64],
    tol: f64,
) -> (usize, Option<Vec<f64>>) {
    let mut a = src.to_vec();
    let mut pivots: Vec<usize> = Vec::new();
    let mut row = 0;
    for col in 0..n {
        if row == m {
            break;
        }
        let (piv, best) = column_pivot(&a, n, col, row, m);
        if best < tol {
            continue;
        }
        if piv != row {
            for j in 0..n {
                a.swap(row * n + j, piv * n + j);
            }
        }
        let d = a[row * n + col];
        for j in 0..n {
            a[row * n + j] /= d;
        }
        for r in 0..m {
            if r != row {
                let f = a[r * n + col];
                if f != 0.0 {
                    for j in 0..n {
                        a[r * n + j] -= f * a[row * n + j];
                    }
                }
            }
        }
        pivots.push(col);
        row += 1;
    }
    let rank = pivots.len();
    if rank + 1 != n {
        return (rank, None);
    }
    let free = (0..n)
        .find(|c| !pivots.contains(c))
        .expect("rank n-1 leaves exactly one free column");
    let mut d = vec![0.0; n];
    d[free] = 1.0;
    for (r, &c) in pivots.iter().enumerate() {
        d[c] = -a[r * n + free];
    }
    let nd = norm(&d);
    for v in d.iter_mut() {
        *v /= nd;
    }
    (rank, Some(d))
}

/// The rank of the row-major `m × n` matrix `a`, eliminated in place by Gaussian elimination
/// with complete pivoting (the largest remaining entry of the whole remaining block is the
/// next pivot; the rank is the number of pivots of magnitude at least `tol`).
///
/// Why complete pivoting: with pivots chosen column by column, a column whose remaining
/// entries are all round-off (the in-plane directions of a facet whose normal is nearly
/// orthogonal to a coordinate, such as a row of an input set with tiny state coefficients) gives a
/// tiny pivot above `tol`, whose division amplifies the round-off of the other columns past `tol`:
/// eight vertices of one facet of a 4-D lifted set came out of rank 4, and the facet was lost.
pub(crate) fn rank_in_place(m: usize, n: usize, a: &mut [f64], tol: f64) -> usize {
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

/// The unit vectors from the first of `count` points (given by `pt`) to each other one that
/// differs from it, appended row-major to the cleared `buf`; returns their number. The rows
/// whose rank is a point set's affine dimension.
pub(crate) fn unit_differences<'a>(
    count: usize,
    pt: impl Fn(usize) -> &'a [f64],
    buf: &mut Vec<f64>,
) -> usize {
    buf.clear();
    if count == 0 {
        return 0;
    }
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
    rows
}

/// The dimension of the affine hull of some points of `R^n` by partial pivoting
/// ([`rank_and_null`], pivots below `tol`) of their [`unit_differences`]: the facet test of
/// the H-polytopes (`ops.rs`).
pub(crate) fn affine_rank_partial(v: &[Vec<f64>], n: usize, tol: f64) -> usize {
    if v.len() <= 1 {
        return 0;
    }
    let mut m = Vec::with_capacity(v.len().saturating_sub(1) * n);
    let rows = unit_differences(v.len(), |i| &v[i], &mut m);
    rank_and_null(rows, n, &m, tol).0
}

/// A unit vector orthogonal to the `n - 1` rows `row(0..n-1)` of length `n` (the generalised
/// cross product for `n <= 4`, the null vector of [`rank_and_null`] beyond), in `d`; `false`
/// when the rows are dependent.
pub(crate) fn null_dir<'a>(n: usize, row: impl Fn(usize) -> &'a [f64], d: &mut [f64]) -> bool {
    match n {
        1 => d[0] = 1.0,
        2 => {
            let a = row(0);
            d[0] = -a[1];
            d[1] = a[0];
        }
        3 => {
            let (a, b) = (row(0), row(1));
            d[0] = a[1] * b[2] - a[2] * b[1];
            d[1] = a[2] * b[0] - a[0] * b[2];
            d[2] = a[0] * b[1] - a[1] * b[0];
        }
        4 => {
            let (a, b, c) = (row(0), row(1), row(2));
            let det3 = |i: usize, j: usize, k: usize| {
                a[i] * (b[j] * c[k] - b[k] * c[j]) - a[j] * (b[i] * c[k] - b[k] * c[i])
                    + a[k] * (b[i] * c[j] - b[j] * c[i])
            };
            d[0] = det3(1, 2, 3);
            d[1] = -det3(0, 2, 3);
            d[2] = det3(0, 1, 3);
            d[3] = -det3(0, 1, 2);
        }
        _ => {
            let mut sub = Vec::with_capacity((n - 1) * n);
            for i in 0..n - 1 {
                sub.extend_from_slice(row(i));
            }
            match rank_and_null(n - 1, n, &sub, SING_TOL) {
                (_, Some(v)) => d.copy_from_slice(&v),
                _ => return false,
            }
        }
    }
    let l = norm(d);
    if l < SING_TOL {
        return false;
    }
    d.iter_mut().for_each(|v| *v /= l);
    true
}

/// An orthonormal basis built by Gram–Schmidt: the distance from a point to the affine hull
/// of a vertex set (the volume's cone heights) and a direction orthogonal to a flat hull (the
/// support projection) both come from here.
pub(crate) struct Orthonormal {
    /// The unit vectors so far, mutually orthogonal.
    basis: Vec<Vec<f64>>,
    /// A vector whose residual is at most `tol` times its own ∞-norm adds nothing.
    tol: f64,
}

impl Orthonormal {
    /// The empty basis, with the relative tolerance of [`Orthonormal::push`].
    pub fn new(tol: f64) -> Orthonormal {
        Orthonormal {
            basis: Vec::new(),
            tol,
        }
    }

    /// `v` minus its projections on the basis, one vector after the other.
    pub fn residual(&self, v: &mut [f64]) {
        for e in &self.basis {
            let c = dot(v, e);
            v.iter_mut().zip(e).for_each(|(x, y)| *x -= c * y);
        }
    }

    /// Adds the normalised residual of `v` when it is longer than `tol × ‖v‖∞`; whether it did.
    pub fn push(&mut self, v: &[f64]) -> bool {
        let mut d = v.to_vec();
        self.residual(&mut d);
        let l = dot(&d, &d).sqrt();
        if l > self.tol * inf_norm(v).max(f64::MIN_POSITIVE) {
            d.iter_mut().for_each(|x| *x /= l);
            self.basis.push(d);
            true
        } else {
            false
        }
    }

    /// Removes and returns the last vector added.
    pub fn pop(&mut self) -> Option<Vec<f64>> {
        self.basis.pop()
    }
}

/// The determinant of the 2×2 matrix with rows `r0`, `r1`: the one 2×2 determinant of the
/// crate (line meets here, the synthesis' test that a 2-D mode's `A` is invertible).
pub fn det2(r0: [f64; 2], r1: [f64; 2]) -> f64 {
    r0[0] * r1[1] - r0[1] * r1[0]
}

/// The intersection of the lines `a · x = e` and `c · x = f` of two half-planes `(a, e)`,
/// `(c, f)` (Cramer's rule); `None` when `|det [a; c]| <= parallel` (the caller's parallelism
/// threshold). The vertices of the planar kernel's `Polygon::from_rows` and the engine's
/// refined vertices (`planar::meet`) both come from here.
pub fn line_meet(p: HalfPlane, q: HalfPlane, parallel: f64) -> Option<P2> {
    let (a, e, c, f) = (p.a, p.b, q.a, q.b);
    let det = det2(a, c);
    if det.abs() <= parallel {
        return None;
    }
    Some([(e * c[1] - a[1] * f) / det, (a[0] * f - e * c[0]) / det])
}

/// The inverse of a square matrix (nalgebra's `try_inverse`), when it exists, is finite and
/// satisfies `‖A A⁻¹ − I‖_max < INVERSE_RESIDUAL_TOL`.
pub(crate) fn checked_inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let inv = a.clone().try_inverse()?;
    let ok = inv.iter().all(|v| v.is_finite())
        && (a * &inv - DMatrix::identity(n, n)).amax() < INVERSE_RESIDUAL_TOL;
    ok.then_some(inv)
}

/// The rank of a matrix by its singular values (nalgebra's `rank`: those above `tol`).
pub(crate) fn svd_rank(a: &DMatrix<f64>, tol: f64) -> usize {
    a.rank(tol)
}
