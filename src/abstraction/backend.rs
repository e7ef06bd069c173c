//! The geometric operations the construction needs, behind one trait, [`Backend`], and the
//! helpers its implementations share. The construction in `build/` is written once against
//! the trait; it has two implementations: [`super::Planar`] (`planar.rs`: exact convex
//! polygons for 2-D state spaces, no LP on the hot path) and [`super::Engine`] (`engine.rs`:
//! vertex-and-facet polytopes, any dimension). Both split cells with the one split policy of
//! [`crate::polytope::split`] and handle inputs with the input-set helper of `input.rs`.

use super::input::InputSet;
use crate::polytope::split::{split_with, Halving};
use crate::polytope::{HalfSpace, Norm, Polytope, PolytopeError, SplitPolicy};

/// Result alias of the geometric layer.
pub type GResult<T> = std::result::Result<T, PolytopeError>;

/// Relative grid on which cell coordinates are compared for equality (set semantics of X_M).
pub const KEY_GRID: f64 = 1e-9;

/// The operations on cells that the construction uses. The geometry is the backend's own (its
/// clip, image, pre-set, containment, volume, ...): the 2-D cross-check compares two kernels.
/// What is only combinatorics on top of them is written once: [`Backend::inside_pre_x`] and
/// [`Backend::outside_pre_x`] from [`Backend::pre_x`], [`Backend::within`] and
/// [`Backend::clip`]; [`Backend::split`] from the backend's [`Halving`]; and the exits by
/// `exits_by_rows` from each backend's slack of a row of X.
pub trait Backend: Sync + Halving<Cell = Self::C> {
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
    fn clip(&self, c: &Self::C, rows: &[HalfSpace]) -> GResult<Option<Self::C>>;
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
    /// Is `c ∩ pre` full-dimensional? [`Backend::meet`]'s answer, for callers that need no
    /// piece (a backend may decide it without computing one).
    fn meets(&self, c: &Self::C, pre: &Self::Pre) -> GResult<bool> {
        Ok(self.meet(c, pre)?.is_some())
    }
    /// The input set `V = {u ∈ U : ∃x ∈ from, A x + B u + f ∈ to}`.
    fn input_set(&self, mode: usize, from: &Self::C, to: &Self::C) -> GResult<Polytope>;
    /// `{u ∈ U : ∃x ∈ c, A x + B u + f ∉ X}` as full-dimensional polytopes (one per row of X).
    fn exits(&self, mode: usize, c: &Self::C) -> GResult<Vec<Polytope>>;
    /// The rows of `Pre_i(X)`, `None` when it is empty. Like [`Backend::within`], in the
    /// coordinates of the cells' geometry: a wrapper that changes coordinates
    /// (`super::scaled::Scaled`) passes its inner backend's through and overrides the tests
    /// provided on them.
    fn pre_x(&self, mode: usize) -> Option<&[HalfSpace]>;
    /// Every point of `c` satisfies every row, within the backend's containment tolerance.
    fn within(&self, c: &Self::C, rows: &[HalfSpace]) -> bool;
    /// `c ⊆ Pre_i(X)`: from every point of `c` some input stays in X.
    fn inside_pre_x(&self, mode: usize, c: &Self::C) -> GResult<bool> {
        Ok(match self.pre_x(mode) {
            None => false,
            Some(rows) => self.within(c, rows),
        })
    }
    /// Convex pieces covering `c \ Pre_i(X)` (full-dimensional ones): `c` beyond each row of
    /// `Pre_i(X)` in turn.
    fn outside_pre_x(&self, mode: usize, c: &Self::C) -> GResult<Vec<Self::C>> {
        let Some(rows) = self.pre_x(mode) else {
            return Ok(vec![c.clone()]);
        };
        let mut out = Vec::new();
        for HalfSpace { a, b } in rows {
            let neg: Vec<f64> = a.iter().map(|v| -v).collect();
            out.extend(self.clip(c, &[HalfSpace::new(neg, -b)])?);
        }
        Ok(out)
    }
    /// The pieces of the split policy, in the policy's deterministic order: the one
    /// implementation [`split_with`] on the backend's [`Halving`].
    fn split(&self, c: &Self::C, policy: &SplitPolicy) -> GResult<Vec<Self::C>>
    where
        Self: Sized,
    {
        split_with(self, c, policy)
    }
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

/// The exits of a cell under a mode, `{u ∈ U : ∃x ∈ c, A x + B u + f ∉ X}`, one polytope per
/// row `g · x <= h` of X (`x_rows`) that some input crosses: `slack(g, h)` is the backend's
/// half-space of the inputs `g B · u <= h − g f − max_{x ∈ c} g A x − max_w g E w`, and the
/// inputs outside it exit.
/// Where `g B` is zero (within the input set's on-the-line tolerance) the successor does not
/// depend on u along the row: all of U exits when an open set of the cell's points crosses it.
pub(crate) fn exits_by_rows(
    x_rows: &[HalfSpace],
    input: &InputSet,
    slack: impl Fn(&[f64], f64) -> HalfSpace,
) -> GResult<Vec<Polytope>> {
    let mut out = Vec::new();
    for HalfSpace { a: g, b: h } in x_rows {
        let HalfSpace { a: gb, b: cr } = slack(g, *h);
        if gb.iter().all(|v| v.abs() <= input.eps) {
            if cr < -input.tol {
                out.push(input.u.clone());
            }
            continue;
        }
        let row = HalfSpace::new(gb.iter().map(|v| -v).collect(), -cr);
        let (p, full) = input.cut(&[row])?;
        if full {
            out.push(p);
        }
    }
    Ok(out)
}
