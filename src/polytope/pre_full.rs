//! Whether `cell ∩ Pre(target)` is full-dimensional, decided on the lifted set without its
//! projection ([`pre_within_full_dim`]): one Chebyshev LP, one LP per row tight at the centre,
//! then a rank test. Its LPs are walked by `simplex.rs` when the lifted set is small, and
//! clarabel's otherwise (or when the walk gives up).

use super::project::{self, Order};
use super::rows::Rows;
use super::{linalg, lp, ops, pre_within, simplex, AffineMap, Polytope, Result};
use super::{AFFINE_RANK_TOL, FULLDIM_TOL};
use nalgebra::DMatrix;

/// Is `cell ∩ Pre(target)` full-dimensional? The same answer as
/// `pre_within(..)?.is_full_dim()`, without the projection: the projection of the lifted set
/// L onto x is full-dimensional exactly when the affine hull of L projects onto all of
/// x-space. That hull is cut out by L's implicit equalities, found by one Chebyshev LP (a
/// full-dimensional L settles it at once) and one LP per row tight at its centre; then
/// `proj_x aff(L) = R^n` iff the equalities' x-columns add no rank to their u-columns.
pub fn pre_within_full_dim(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<bool> {
    let n = cell.dim();
    if u.dim() == 0 || map.b.ncols() == 0 {
        return pre_within(cell, map, u, target)?.is_full_dim();
    }
    let Some(l) = project::lifted(Some(cell), map, u, target, Order::StateFirst)? else {
        return Ok(false);
    };
    if l.n < simplex::SIMPLEX_MAX_DIM {
        // The same LPs by the small walk; should it give up, clarabel's below decide.
        if let Ok(full) = walked_full_dim(&l, n) {
            return Ok(full);
        }
    }
    let mut flat: Vec<f64> = Vec::new();
    full_dim_by(&l, n, ops::chebyshev_lp(&l)?, |i, tol| {
        if flat.is_empty() {
            flat.reserve(l.m() * l.n);
            for k in 0..l.m() {
                flat.extend_from_slice(l.row(k));
            }
        }
        Ok(match lp::minimize(l.row(i), &flat, &l.b)? {
            lp::Lp::Optimal { x, .. } => Some(-l.slack(i, &x) <= tol),
            lp::Lp::Infeasible => None,
            lp::Lp::Unbounded => Some(false),
        })
    })
}

/// [`pre_within_full_dim`]'s LPs on the lifted set `l` (unit rows, state coordinates first,
/// `n` of them) by the small walk of `simplex.rs`: the Chebyshev ball, then from one point of
/// `l` the walk to each row tight at its centre. (Grid classes ask this of every grid cell
/// that touches an input set along a face: carts4d's clarabel LPs were three quarters of
/// its refinement.) An error when the walk gives up.
fn walked_full_dim(l: &Rows, n: usize) -> Result<bool> {
    let s = l.scale();
    let mut lp: Option<simplex::SmallLp> = None;
    let mut neg = vec![0.0; l.n];
    full_dim_by(l, n, simplex::SmallLp::chebyshev(l, s)?, |i, tol| {
        let walk = match &mut lp {
            Some(w) => w,
            None => match simplex::SmallLp::new(l, s)? {
                Some(w) => lp.insert(w),
                None => return Ok(None),
            },
        };
        for (o, v) in neg.iter_mut().zip(l.row(i)) {
            *o = -v;
        }
        let x = walk.maximize(&neg)?;
        Ok(Some(-l.slack(i, x) <= tol))
    })
}

/// The decision of [`pre_within_full_dim`] from the Chebyshev ball of `l` (`None`: empty) and
/// `equality(i, tol)`, which says whether row `i` is an implicit equality of `l` (no point of
/// `l` lies farther than `tol` inside it; `None`: `l` is empty), asked only of the rows tight
/// at the ball's centre of a ball no wider than the tolerance.
fn full_dim_by(
    l: &Rows,
    n: usize,
    ball: Option<(Vec<f64>, f64)>,
    mut equality: impl FnMut(usize, f64) -> Result<Option<bool>>,
) -> Result<bool> {
    let Some((centre, rad)) = ball else {
        return Ok(false);
    };
    let tol = FULLDIM_TOL * (centre.iter().fold(0.0f64, |m, v| m.max(v.abs())) + rad).max(1.0);
    if rad > tol {
        return Ok(true);
    }
    let mut eq: Vec<usize> = Vec::new();
    for i in 0..l.m() {
        if -l.slack(i, &centre) > tol {
            continue;
        }
        match equality(i, tol)? {
            Some(true) => eq.push(i),
            Some(false) => {}
            None => return Ok(false),
        }
    }
    Ok(projects_onto_x(l, &eq, n))
}

/// Does the affine hull cut out by the implicit equalities `eq` of `l` project onto all of
/// x-space (the first `n` coordinates)? Iff their x-columns add no rank to their u-columns.
fn projects_onto_x(l: &Rows, eq: &[usize], n: usize) -> bool {
    if eq.is_empty() {
        return true;
    }
    let nv = l.n;
    let all = DMatrix::from_fn(eq.len(), nv, |r, c| l.row(eq[r])[c]);
    let inputs = all.columns(n, nv - n).into_owned();
    let rank_tol = AFFINE_RANK_TOL * all.amax().max(1.0);
    linalg::svd_rank(&all, rank_tol) == linalg::svd_rank(&inputs, rank_tol)
}
