//! Split policies (docs/semantics.md, "Split"): `contract(lambda, norm)` and `bisect`, and the
//! one implementation of them.
//!
//! The policy — which axis to cut (the longest side of the bounding box, ties to the last
//! axis), where (its midpoint), in which order the pieces come (depth-first, lower half
//! first), when a piece is small enough and when to give up — is written once, in
//! [`split_with`], against the [`Halving`] trait: a cell type only has to say what its
//! bounding box and diameter are and how to cut it along an axis. The abstraction's planar
//! backend (polygons), its general backend (vertex-and-facet cells) and [`Polytope::split`]
//! (H-polytopes, for tests, benches and library users) all call [`split_with`].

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
/// (absorbs the round-off of recomputed diameters: a piece cut from exact vertex arithmetic
/// can come out a few ulps longer than the bound it meets in exact arithmetic).
pub const CONTRACT_SLACK: f64 = 1e-9;
/// Cuts along one branch before `contract` gives up: a piece that never shrinks indicates a
/// degenerate input, reported as an error rather than looping. Each cut halves a side of the
/// bounding box, so a full-dimensional cell never needs more than a few dozen.
pub const MAX_SPLIT_DEPTH: usize = 64;

use super::{Polytope, PolytopeError, Result};

/// What the split policy needs of a cell type; implemented by each representation of cells.
pub trait Halving {
    /// The cells being split.
    type Cell;
    /// The bounding box `(lo, hi)` of a cell.
    fn extent(&self, c: &Self::Cell) -> Result<(Vec<f64>, Vec<f64>)>;
    /// The diameter of a cell in a norm.
    fn diameter(&self, c: &Self::Cell, norm: Norm) -> Result<f64>;
    /// The parts of `c` with `x_axis <= at` and with `x_axis >= at`, in that order, each `None`
    /// when it is not full-dimensional.
    fn cut(&self, c: &Self::Cell, axis: usize, at: f64) -> Result<[Option<Self::Cell>; 2]>;
}

/// The axis of the longest side of the box `[lo, hi]`, ties (within [`TIE_REL`], relative) to
/// the last axis; `None` for a box of dimension 0.
pub fn cut_axis(lo: &[f64], hi: &[f64]) -> Option<usize> {
    let w: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| h - l).collect();
    let max = w.iter().cloned().fold(0.0f64, f64::max);
    (0..w.len()).rev().find(|&i| w[i] >= max - TIE_REL * max)
}

/// Cuts `c` at the midpoint of its longest side: the full-dimensional halves, lower first.
fn halves<H: Halving>(h: &H, c: &H::Cell) -> Result<Vec<H::Cell>> {
    let (lo, hi) = h.extent(c)?;
    let axis = cut_axis(&lo, &hi).ok_or(PolytopeError::DimensionMismatch {
        expected: 1,
        found: 0,
    })?;
    let mid = 0.5 * (lo[axis] + hi[axis]);
    Ok(h.cut(c, axis, mid)?.into_iter().flatten().collect())
}

/// The pieces of `c` under `policy` (docs/semantics.md, "Split"), in the policy's deterministic
/// order: `bisect` gives the full-dimensional halves of one cut, lower first; `contract` cuts
/// depth-first, lower half first, until every piece has `Diam <= lambda · Diam(c)` (with
/// [`CONTRACT_SLACK`]), and fails after [`MAX_SPLIT_DEPTH`] cuts along one branch.
pub fn split_with<H: Halving>(h: &H, c: &H::Cell, policy: &SplitPolicy) -> Result<Vec<H::Cell>>
where
    H::Cell: Clone,
{
    match *policy {
        SplitPolicy::Bisect => halves(h, c),
        SplitPolicy::Contract { lambda, norm } => {
            if !(lambda.is_finite() && lambda > 0.0) {
                return Err(PolytopeError::InvalidArgument(format!(
                    "the contraction rate `lambda` must be positive, found {lambda}"
                )));
            }
            let bound = lambda * h.diameter(c, norm)?;
            let mut out = Vec::new();
            // Depth-first, lower half before upper half: the stack holds the pieces still to
            // look at, the next one on top.
            let mut stack = vec![(c.clone(), 0usize)];
            while let Some((q, depth)) = stack.pop() {
                if h.diameter(&q, norm)? <= bound * (1.0 + CONTRACT_SLACK) {
                    out.push(q);
                    continue;
                }
                if depth >= MAX_SPLIT_DEPTH {
                    return Err(PolytopeError::Solver(
                        "the split policy does not converge on a degenerate cell".into(),
                    ));
                }
                for p in halves(h, &q)?.into_iter().rev() {
                    stack.push((p, depth + 1));
                }
            }
            Ok(out)
        }
    }
}

/// [`Halving`] for H-polytopes: halves without redundant rows.
struct Polytopes;

impl Halving for Polytopes {
    type Cell = Polytope;

    fn extent(&self, c: &Polytope) -> Result<(Vec<f64>, Vec<f64>)> {
        let bb = c.bounding_box()?;
        Ok((
            bb.lo.iter().copied().collect(),
            bb.hi.iter().copied().collect(),
        ))
    }

    fn diameter(&self, c: &Polytope, norm: Norm) -> Result<f64> {
        c.diameter(norm)
    }

    fn cut(&self, c: &Polytope, axis: usize, at: f64) -> Result<[Option<Polytope>; 2]> {
        let mut e = nalgebra::DVector::zeros(c.dim());
        e[axis] = 1.0;
        let (lo, hi) = c.cut(&e, at)?;
        let keep = |h: Polytope| -> Result<Option<Polytope>> {
            Ok(if h.is_full_dim()? {
                Some(h.remove_redundancy()?)
            } else {
                None
            })
        };
        Ok([keep(lo)?, keep(hi)?])
    }
}

/// The split of `p` under `policy` (docs/semantics.md, "Split"); a set that is not
/// full-dimensional has no pieces.
pub(crate) fn split(p: &Polytope, policy: &SplitPolicy) -> Result<Vec<Polytope>> {
    if !p.is_full_dim()? {
        return Ok(Vec::new());
    }
    match policy {
        SplitPolicy::Bisect => split_with(&Polytopes, p, policy),
        SplitPolicy::Contract { .. } => split_with(&Polytopes, &p.remove_redundancy()?, policy),
    }
}

/// The names of a norm in the language: the first is the one written out.
const NORM_NAMES: [(Norm, &[&str]); 2] = [
    (Norm::Euclid, &["euclid", "euclidean", "l2"]),
    (Norm::Inf, &["inf", "infinity", "max"]),
];

impl std::fmt::Display for Norm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let i = match self {
            Norm::Euclid => 0,
            Norm::Inf => 1,
        };
        f.write_str(NORM_NAMES[i].1[0])
    }
}

/// A word that names no norm, or text that is no split policy.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a {1}")]
pub struct ParseSplitError(pub String, pub &'static str);

impl std::str::FromStr for Norm {
    type Err = ParseSplitError;

    /// `euclid` (or `euclidean`, `l2`), `inf` (or `infinity`, `max`).
    fn from_str(s: &str) -> std::result::Result<Self, ParseSplitError> {
        NORM_NAMES
            .iter()
            .find(|(_, w)| w.contains(&s))
            .map(|(n, _)| *n)
            .ok_or_else(|| ParseSplitError(s.to_string(), "norm"))
    }
}

impl std::fmt::Display for SplitPolicy {
    /// As written in the language: `bisect`, `contract(lambda = 0.8, norm = euclid)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SplitPolicy::Contract { lambda, norm } => {
                write!(f, "contract(lambda = {lambda}, norm = {norm})")
            }
            SplitPolicy::Bisect => f.write_str("bisect"),
        }
    }
}

impl std::str::FromStr for SplitPolicy {
    type Err = ParseSplitError;

    /// The inverse of `Display`: `bisect`, `contract` (the default parameters) or
    /// `contract(lambda = L, norm = N)` with either parameter optional, spaces anywhere.
    fn from_str(s: &str) -> std::result::Result<Self, ParseSplitError> {
        let bad = || ParseSplitError(s.to_string(), "split policy");
        let text: String = s.chars().filter(|c| !c.is_whitespace()).collect();
        if text == "bisect" {
            return Ok(SplitPolicy::Bisect);
        }
        let args = match text.strip_prefix("contract") {
            Some("") => return Ok(SplitPolicy::default()),
            Some(rest) => rest
                .strip_prefix('(')
                .and_then(|r| r.strip_suffix(')'))
                .ok_or_else(bad)?,
            None => return Err(bad()),
        };
        let (mut lambda, mut norm) = (0.8, Norm::Euclid);
        for kv in args.split(',').filter(|kv| !kv.is_empty()) {
            match kv.split_once('=') {
                Some(("lambda", v)) => {
                    lambda = v.parse().map_err(|_| bad())?;
                    if !(lambda > 0.0 && lambda < 1.0) {
                        return Err(bad());
                    }
                }
                Some(("norm", v)) => norm = v.parse()?,
                _ => return Err(bad()),
            }
        }
        Ok(SplitPolicy::Contract { lambda, norm })
    }
}
