//! The one half-space type of the crate: `a · x <= b`.
//!
//! [`HalfSpace`] is generic over the storage of its normal so that one type serves every
//! layer without costing the hot paths an allocation: `HalfSpace` (a `Vec<f64>` normal, any
//! dimension) is what the front end's rows, the engine's clips and the abstraction's input sets
//! and pre-sets pass around, and [`HalfPlane`] (a `[f64; 2]` normal, `Copy`) is the planar
//! kernel's. Many half-spaces at once are kept in matrix form instead: a [`Polytope`]'s
//! `A x <= b` (nalgebra) and the engine's row-major `rows::Rows`; [`Polytope::half_spaces`]
//! and [`Polytope::half_planes`] read them out one by one.

use super::polygon::P2;
use super::Polytope;

/// The half-space `{x : a · x <= b}`. The normal `a` need not be a unit vector; the row sets
/// of the engine normalise their copies (`rows::Rows::normalize`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace<A = Vec<f64>> {
    /// The normal (the row's coefficients).
    pub a: A,
    /// The right-hand side.
    pub b: f64,
}

/// A half-plane of the planar kernel (`polytope::polygon`): a half-space with a normal of two
/// coordinates, kept inline.
pub type HalfPlane = HalfSpace<P2>;

impl<A> HalfSpace<A> {
    /// `{x : a · x <= b}`.
    pub const fn new(a: A, b: f64) -> HalfSpace<A> {
        HalfSpace { a, b }
    }
}

impl Polytope {
    /// Its rows, one half-space each, in the stored order.
    pub fn half_spaces(&self) -> Vec<HalfSpace> {
        (0..self.n_rows())
            .map(|r| {
                HalfSpace::new(
                    (0..self.dim()).map(|c| self.a()[(r, c)]).collect(),
                    self.b()[r],
                )
            })
            .collect()
    }

    /// Its rows as half-planes of the planar kernel, in the stored order: the first two
    /// coefficients of each (a 2-D polytope's whole rows; a 1-D polytope has no second
    /// coefficient, and a row `a x <= b` reads `(a, 0) · x <= b`).
    pub fn half_planes(&self) -> Vec<HalfPlane> {
        let at = |r: usize, c: usize| {
            if c < self.dim() {
                self.a()[(r, c)]
            } else {
                0.0
            }
        };
        (0..self.n_rows())
            .map(|r| HalfSpace::new([at(r, 0), at(r, 1)], self.b()[r]))
            .collect()
    }
}
