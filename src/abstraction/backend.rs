//! The geometric operations the construction needs, behind one trait, [`Backend`], and the
//! helpers its implementations share. The construction in `build/` is written once against
//! the trait; it has two implementations: [`super::Planar`] (`planar.rs`: exact convex
//! polygons for 2-D state spaces, no LP on the hot path) and [`super::Engine`] (`engine.rs`:
//! the polytope engine, any dimension). Both split cells with the one split policy of
//! [`crate::polytope::split`] and handle inputs with the input-set helper of `input.rs`.

use crate::polytope::polygon::P2;
use crate::polytope::{Norm, Polytope, PolytopeError, SplitPolicy};

/// Result alias of the geometric layer.
pub type GResult<T> = std::result::Result<T, PolytopeError>;

/// One half-space `a · x <= b`.
pub type Row = (Vec<f64>, f64);

/// Relative grid on which cell coordinates are compared for equality (set semantics of X_M).
pub const KEY_GRID: f64 = 1e-9;

/// The operations on cells that the construction uses.
pub trait Backend: Sync {
    /// A cell's geometry.
    type C: Clone + Send + Sync;
    /// A precomputed pre-set `Pre_i(Y)`.
    type Pre: Send + Sync;

    /// State dimension.
    fn dim(&self) -> usize;
    /// The grid on which coordinates are compared ([`KEY_GRID`] times the problem's scale).
    fn grid(&self) -> f64;
    /// The volume of X.
    fn x_volume(&self) -> GResult<f64>;
    /// The cell `X ∩ domain` of a mode, `None` if not full-dimensional.
    fn mode_cell(&self, mode: usize) -> GResult<Option<Self::C>>;
    /// `c ∩ {rows}`, `None` if not full-dimensional.
    fn clip(&self, c: &Self::C, rows: &[Row]) -> GResult<Option<Self::C>>;
    /// `c ⊆ p`.
    fn inside(&self, c: &Self::C, p: &Polytope) -> GResult<bool>;
    /// The bounding box `(lo, hi)`.
    fn bbox(&self, c: &Self::C) -> (Vec<f64>, Vec<f64>);
    /// A box containing `{A x + B u + f : x ∈ c, u ∈ U}` of the mode.
    fn image_box(&self, mode: usize, c: &Self::C) -> (Vec<f64>, Vec<f64>);
    /// Per state axis `r`: does `(A_i x)_r` depend on `x`? (Where it does not, a successor can
    /// sit on a face of the image box for a full-dimensional set of `x`, so the index must
    /// accept boxes that merely touch.)
    fn image_dependent_axes(&self, mode: usize) -> Vec<bool>;
    /// `Pre_i(c)`, `None` when it has no point.
    fn pre(&self, mode: usize, c: &Self::C) -> GResult<Option<Self::Pre>>;
    /// `c ∩ pre`, `None` if not full-dimensional.
    fn meet(&self, c: &Self::C, pre: &Self::Pre) -> GResult<Option<Self::C>>;
    /// The label `V = {u ∈ U : ∃x ∈ from, A x + B u + f ∈ to}`.
    fn label(&self, mode: usize, from: &Self::C, to: &Self::C) -> GResult<Polytope>;
    /// `{u ∈ U : ∃x ∈ c, A x + B u + f ∉ X}` as full-dimensional polytopes (one per row of X).
    fn exits(&self, mode: usize, c: &Self::C) -> GResult<Vec<Polytope>>;
    /// `c ⊆ Pre_i(X)`: from every point of `c` some input stays in X.
    fn inside_pre_x(&self, mode: usize, c: &Self::C) -> GResult<bool>;
    /// Convex pieces covering `c \ Pre_i(X)` (full-dimensional ones).
    fn outside_pre_x(&self, mode: usize, c: &Self::C) -> GResult<Vec<Self::C>>;
    /// The pieces of the split policy, in the policy's deterministic order (each backend calls
    /// [`crate::polytope::split::split_with`]).
    fn split(&self, c: &Self::C, policy: &SplitPolicy) -> GResult<Vec<Self::C>>;
    /// A key equal for equal sets (coordinates on [`KEY_GRID`]).
    fn key(&self, c: &Self::C) -> Vec<i64>;
    /// Diameter in a norm.
    fn diam(&self, c: &Self::C, norm: Norm) -> GResult<f64>;
    /// Volume.
    fn volume(&self, c: &Self::C) -> GResult<f64>;
    /// Canonical H-representation.
    fn polytope(&self, c: &Self::C) -> GResult<Polytope>;
    /// Vertices, in a deterministic order.
    fn vertices(&self, c: &Self::C) -> GResult<Vec<Vec<f64>>>;
}

/// Rows of a polytope as `(a, b)` pairs.
pub fn rows_of(p: &Polytope) -> Vec<Row> {
    (0..p.n_rows())
        .map(|r| ((0..p.dim()).map(|c| p.a()[(r, c)]).collect(), p.b()[r]))
        .collect()
}

/// Rows of a 2-D polytope as `([a1, a2], b)` pairs.
pub(crate) fn rows2(p: &Polytope) -> Vec<(P2, f64)> {
    (0..p.n_rows())
        .map(|r| ([p.a()[(r, 0)], p.a()[(r, 1)]], p.b()[r]))
        .collect()
}
