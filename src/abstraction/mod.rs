//! The symbolic models A_M of Pola & Di Benedetto (DESIGN.md §3): the proposition-preserving
//! initial cover X_0, the Bisim and Split operators, and the states, transitions and input
//! labels of A_M.
//!
//! INTERFACE CONTRACT (set by the skeleton): the types below are what synthesis and emit read.

use crate::polytope::Polytope;

/// One cell (a state with geometry) of A_M.
#[derive(Debug, Clone)]
pub struct Cell {
    /// State id (cells are numbered 0.. in a canonical order; the remainder comes last).
    pub id: usize,
    /// Index of its mode in `System::modes`.
    pub mode: usize,
    /// Indices (into `System::regions`) of the regions that contain it, ascending.
    pub labels: Vec<usize>,
    /// Its polytope (canonical form).
    pub poly: Polytope,
    /// Its exact volume.
    pub volume: f64,
    /// `{u ∈ U : ∃x ∈ cell, A x + B u + f ∉ X}` as polytopes (exits), possibly empty.
    pub exits: Vec<Polytope>,
}

/// A transition `from → to` of A_M with its label V.
#[derive(Debug, Clone)]
pub struct Transition {
    /// Source state id.
    pub from: usize,
    /// Target state id.
    pub to: usize,
    /// `V = {u ∈ U : ∃x ∈ X^from, A x + B u + f ∈ X^to}` (U itself when B = 0).
    pub inputs: Polytope,
}

/// Figures for one order, as in the paper's Table.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderStats {
    /// The order M.
    pub order: usize,
    /// `|X_M|` (states, including the remainder if any).
    pub states: usize,
    /// `|→_M|`.
    pub transitions: usize,
    /// Gran(A_M) in the infinity norm.
    pub granularity: f64,
    /// Gran(A_M) in the Euclidean norm.
    pub granularity_euclid: f64,
    /// Wall-clock seconds for this order.
    pub seconds: f64,
    /// LPs solved for this order.
    pub lps: u64,
}

/// The symbolic model A_M of one order, with the figures of every order 0..=M.
#[derive(Debug, Clone)]
pub struct Abstraction {
    /// The order M.
    pub order: usize,
    /// The cells of X_M, by id.
    pub cells: Vec<Cell>,
    /// `Some(id)` (= `cells.len()`) when `X \ ∪X_M` has positive volume: the remainder state,
    /// without geometry.
    pub remainder: Option<usize>,
    /// Transitions, sorted by `(from, to)`.
    pub transitions: Vec<Transition>,
    /// Figures for every order `0..=order`.
    pub orders: Vec<OrderStats>,
}
