//! The dense linear algebra of the vertex-and-facet polytopes: the counted solves of
//! `polytope::rows` and the rank by complete pivoting, the affine dimension of point
//! sets, and the unit-normal copy of rows. Every dense solve and rank test of `vrep/` goes
//! through here, counted in [`vrep_step_count`].

use super::*;

/// Dense solves and rank tests of this module, all threads (flushed from [`STEPS_LOCAL`] at
/// the end of every public operation, so that the hot loops do not share a counter).
static STEPS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static STEPS_LOCAL: Cell<u64> = const { Cell::new(0) };
}

/// The number of vertex-enumeration steps (dense `n × n` solves and rank tests) this module
/// has done so far, all threads; take differences to count the steps of one operation. Like
/// [`super::super::lp_count`], a measure of work that does not depend on the machine's load.
pub fn vrep_step_count() -> u64 {
    flush_steps();
    STEPS.load(Ordering::Relaxed)
}

pub(super) fn flush_steps() {
    let k = STEPS_LOCAL.with(|c| c.replace(0));
    if k > 0 {
        STEPS.fetch_add(k, Ordering::Relaxed);
    }
}

/// [`super::super::rows::solve`], counted.
pub(super) fn solve(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<()> {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
    super::super::rows::solve(n, m, r)
}

/// [`super::super::rows::solve_pivot`], counted.
pub(super) fn solve_pivot(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<f64> {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
    super::super::rows::solve_pivot(n, m, r)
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
pub(super) fn rank_in_place(m: usize, n: usize, a: &mut [f64], tol: f64) -> usize {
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

/// The dimension of the affine hull of some points of `R^n`.
pub(crate) fn affine_dim(pts: &[&[f64]], n: usize) -> usize {
    affine_dim_tol(pts, n, AFFINE_RANK_TOL)
}

/// [`affine_dim`] with a rank tolerance.
pub(super) fn affine_dim_tol(pts: &[&[f64]], n: usize, tol: f64) -> usize {
    let mut buf = Vec::new();
    affine_dim_buf(pts.len(), |i| pts[i], n, tol, &mut buf)
}

/// [`affine_dim_tol`] of `count` points given by `pt`, with the difference vectors in `buf`.
pub(super) fn affine_dim_buf<'a>(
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
pub(super) fn unit_rows(r: &Rows, s: f64) -> std::result::Result<Rows, ()> {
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
