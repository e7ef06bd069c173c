//! Split policies (docs/semantics.md, "Split"): `contract(lambda, norm)` and `bisect`.

/// The norm in which diameters are measured by the `contract` policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Norm {
    /// The Euclidean norm (the paper's text).
    Euclid,
    /// The infinity (max) norm.
    Inf,
}

/// How a polytope is cut into pieces by `Split`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SplitPolicy {
    /// Cut at the midpoint of the longest side of the bounding box (ties to the last axis)
    /// and repeat on each piece until every piece has `Diam <= lambda * Diam(P)`.
    Contract {
        /// Contraction rate in `(0, 1)`.
        lambda: f64,
        /// Norm of the diameters.
        norm: Norm,
    },
    /// Cut once at the midpoint of the longest side of the bounding box.
    Bisect,
}

impl Default for SplitPolicy {
    /// `contract(lambda = 0.8, norm = euclid)`, the paper's Section VII policy.
    fn default() -> Self {
        SplitPolicy::Contract {
            lambda: 0.8,
            norm: Norm::Euclid,
        }
    }
}

/// Relative tolerance of the tie rule: sides within this of the longest count as longest, and
/// the last such axis is cut (docs/semantics.md).
pub const TIE_REL: f64 = 1e-9;
/// A piece meets the contraction bound if `Diam <= lambda · Diam(P) · (1 + CONTRACT_SLACK)`
/// (absorbs the round-off of recomputed diameters).
pub const CONTRACT_SLACK: f64 = 1e-12;
/// Cuts along one branch before `contract` gives up (each cut halves a bounding-box side).
pub const MAX_SPLIT_DEPTH: usize = 200;

use super::{Polytope, PolytopeError, Result};

/// The axis of the longest bounding-box side (ties within [`TIE_REL`] to the last axis) and
/// its midpoint.
pub(crate) fn cut_axis(p: &Polytope) -> Result<(usize, f64)> {
    let bb = p.bounding_box()?;
    let n = bb.lo.len();
    let w: Vec<f64> = (0..n).map(|k| bb.hi[k] - bb.lo[k]).collect();
    let wmax = w.iter().copied().fold(0.0, f64::max);
    let axis = (0..n)
        .rev()
        .find(|&k| w[k] >= wmax * (1.0 - TIE_REL))
        .ok_or(PolytopeError::DimensionMismatch {
            expected: 1,
            found: 0,
        })?;
    Ok((axis, 0.5 * (bb.lo[axis] + bb.hi[axis])))
}

/// Cuts `p` at the midpoint of its longest side; the full-dimensional halves, lower first,
/// without redundant rows.
fn halves(p: &Polytope) -> Result<Vec<Polytope>> {
    let (axis, mid) = cut_axis(p)?;
    let mut e = nalgebra::DVector::zeros(p.dim());
    e[axis] = 1.0;
    let (lo, hi) = p.cut(&e, mid)?;
    let mut out = Vec::with_capacity(2);
    for h in [lo, hi] {
        if h.is_full_dim()? {
            out.push(h.remove_redundancy()?);
        }
    }
    Ok(out)
}

/// The split of `p` under `policy` (docs/semantics.md, "Split").
pub(crate) fn split(p: &Polytope, policy: &SplitPolicy) -> Result<Vec<Polytope>> {
    if !p.is_full_dim()? {
        return Ok(Vec::new());
    }
    match *policy {
        SplitPolicy::Bisect => halves(p),
        SplitPolicy::Contract { lambda, norm } => {
            if !(lambda.is_finite() && lambda > 0.0) {
                return Err(PolytopeError::InvalidArgument(format!(
                    "the contraction rate `lambda` must be positive, found {lambda}"
                )));
            }
            let bound = lambda * p.diameter(norm)? * (1.0 + CONTRACT_SLACK);
            let mut out = Vec::new();
            // depth-first, lower half before upper half
            let mut stack = vec![(p.remove_redundancy()?, 0usize)];
            while let Some((q, depth)) = stack.pop() {
                if q.diameter(norm)? <= bound {
                    out.push(q);
                    continue;
                }
                if depth >= MAX_SPLIT_DEPTH {
                    return Err(PolytopeError::InvalidArgument(format!(
                        "`contract` did not reach the bound after {MAX_SPLIT_DEPTH} cuts"
                    )));
                }
                let hs = halves(&q)?;
                for h in hs.into_iter().rev() {
                    stack.push((h, depth + 1));
                }
            }
            Ok(out)
        }
    }
}
