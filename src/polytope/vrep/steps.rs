//! The counted steps of the vertex-and-facet polytopes: every dense solve and rank test of
//! `vrep/` calls the kernel (`polytope::linalg`) through here, counted in [`vrep_step_count`]
//! (a figure of `benches/engine.rs`); and the unit-normal copy of rows.

use super::super::linalg;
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

/// One more step on this thread.
fn count_step() {
    STEPS_LOCAL.with(|c| c.set(c.get() + 1));
}

pub(super) fn flush_steps() {
    let k = STEPS_LOCAL.with(|c| c.replace(0));
    if k > 0 {
        STEPS.fetch_add(k, Ordering::Relaxed);
    }
}

/// The kernel's [`linalg::solve`], counted.
pub(super) fn solve(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<()> {
    count_step();
    linalg::solve(n, m, r)
}

/// The kernel's [`linalg::solve_pivot`], counted.
pub(super) fn solve_pivot(n: usize, m: &mut [f64], r: &mut [f64]) -> Option<f64> {
    count_step();
    linalg::solve_pivot(n, m, r)
}

/// The kernel's [`linalg::rank_in_place`] (complete pivoting), counted.
pub(super) fn rank_in_place(m: usize, n: usize, a: &mut [f64], tol: f64) -> usize {
    count_step();
    linalg::rank_in_place(m, n, a, tol)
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

/// The affine dimension of `count` points given by `pt`: the kernel's rank by complete
/// pivoting of their [`linalg::unit_differences`], built in `buf`; counted as one rank test
/// when there are two points or more.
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
    let rows = linalg::unit_differences(count, pt, buf);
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
