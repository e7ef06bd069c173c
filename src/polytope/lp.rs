//! The LP layer: the only code in pwac that calls clarabel.
//!
//! Every LP is `min c · x  s.t.  A x <= b` with dense row-major `A` whose rows have unit norm.
//! The right-hand side is divided by the problem's scale `s = max(1, max |b_i|)` before the
//! solve (so clarabel's absolute tolerances act relative to the problem) and the solution is
//! multiplied back. The solver runs with `verbose(false)`; its status is always checked and a
//! status that is neither an answer nor a certificate triggers one retry (more iterations, no
//! equilibration) and then becomes [`PolytopeError::Solver`]; each attempt counts as one LP.
//! Every call to clarabel increments the process-wide counter read by [`lp_count`].

use super::{PolytopeError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::sync::atomic::{AtomicU64, Ordering};

static LP_COUNT: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static LP_COUNT_THREAD: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The number of LPs solved by the calling thread so far (use this to count the LPs of one
/// operation while other threads solve LPs too).
pub fn lp_count_thread() -> u64 {
    LP_COUNT_THREAD.with(|c| c.get())
}

/// The number of LPs solved by this process so far (all threads); take differences to count
/// the LPs of one operation.
pub fn lp_count() -> u64 {
    LP_COUNT.load(Ordering::Relaxed)
}

/// Iteration limit of the second attempt at an LP that stalled.
pub const RETRY_MAX_ITER: u32 = 1000;

/// The outcome of an LP.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Lp {
    /// An optimal point and its value `c · x`.
    Optimal { x: Vec<f64>, value: f64 },
    /// `A x <= b` has no solution.
    Infeasible,
    /// The objective is unbounded below.
    Unbounded,
}

/// `min c · x  s.t.  A x <= b` (`A` row-major with `c.len()` columns).
pub(crate) fn minimize(c: &[f64], a: &[f64], b: &[f64]) -> Result<Lp> {
    let nv = c.len();
    let m = b.len();
    debug_assert_eq!(a.len(), m * nv);
    if m == 0 {
        // no constraints: trivial, and clarabel does not need to be bothered
        return Ok(if c.iter().all(|v| *v == 0.0) {
            Lp::Optimal {
                x: vec![0.0; nv],
                value: 0.0,
            }
        } else {
            Lp::Unbounded
        });
    }
    let s = b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let bs: Vec<f64> = b.iter().map(|v| v / s).collect();
    // column-compressed copy of A (structural zeros skipped)
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..nv {
        for i in 0..m {
            let v = a[i * nv + j];
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    let acsc = CscMatrix::new(m, nv, colptr, rowval, nzval);
    let p = CscMatrix::<f64>::zeros((nv, nv));
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    // a second attempt with more iterations and no equilibration when the first one stalls
    let mut last = SolverStatus::Unsolved;
    for attempt in 0..2 {
        let mut b = DefaultSettingsBuilder::default();
        b.verbose(false);
        if attempt == 1 {
            b.max_iter(RETRY_MAX_ITER).equilibrate_enable(false);
        }
        let settings = b
            .build()
            .map_err(|e| PolytopeError::Solver(format!("settings: {e:?}")))?;
        let mut solver = DefaultSolver::new(&p, c, &acsc, &bs, &cones, settings)
            .map_err(|e| PolytopeError::Solver(format!("setup: {e:?}")))?;
        LP_COUNT.fetch_add(1, Ordering::Relaxed);
        LP_COUNT_THREAD.with(|c| c.set(c.get() + 1));
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let x: Vec<f64> = sol.x.iter().map(|v| v * s).collect();
                if x.iter().all(|v| v.is_finite()) {
                    let value = c.iter().zip(&x).map(|(a, b)| a * b).sum();
                    return Ok(Lp::Optimal { x, value });
                }
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Ok(Lp::Infeasible)
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                return Ok(Lp::Unbounded)
            }
            _ => {}
        }
        last = sol.status;
    }
    Err(PolytopeError::Solver(format!(
        "clarabel stopped with status {last:?} (twice)"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_lp_and_certificates() {
        // min -x - y over the unit box: (1, 1), value -2
        let a = [1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0];
        let b = [1.0, 0.0, 1.0, 0.0];
        match minimize(&[-1.0, -1.0], &a, &b).expect("solvable") {
            Lp::Optimal { x, value } => {
                assert!((x[0] - 1.0).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7);
                assert!((value + 2.0).abs() < 1e-7);
            }
            o => panic!("unexpected {o:?}"),
        }
        // x <= 0 and -x <= -1: infeasible
        let r = minimize(&[1.0], &[1.0, -1.0], &[0.0, -1.0]).expect("answer");
        assert_eq!(r, Lp::Infeasible);
        // min -x s.t. -x <= 0: unbounded
        let r = minimize(&[-1.0], &[-1.0], &[0.0]).expect("answer");
        assert_eq!(r, Lp::Unbounded);
    }
}
