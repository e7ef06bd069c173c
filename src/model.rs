//! The core model: what the front end lowers a `.pwa` file to, and what every later phase
//! (abstraction, automata, synthesis, emit) reads. All geometry is in [`Polytope`]s, all
//! dynamics in nalgebra matrices; names survive only for output.

use crate::diagnostics::Span;
use crate::document;
use crate::formula::Ltl;
use crate::polytope::{AffineMap, HalfSpace, Polytope, SplitPolicy};
use nalgebra::{DMatrix, DVector};

/// A whole lowered file: its systems and its specs.
#[derive(Debug, Clone)]
pub struct Program {
    /// Systems in declaration order.
    pub systems: Vec<System>,
    /// Specs in declaration order (each names one of `systems`).
    pub specs: Vec<Spec>,
}

/// A PWA system restricted to its working region X.
#[derive(Debug, Clone)]
pub struct System {
    /// Its name.
    pub name: String,
    /// State variable names, in order (the coordinates of `x`).
    pub state_vars: Vec<String>,
    /// Input variable names, in order (the coordinates of `u`); may be empty.
    pub input_vars: Vec<String>,
    /// The working region X (bounded, full-dimensional).
    pub x: Polytope,
    /// The input set U (bounded; for a system without inputs, the 0-dimensional universe).
    pub u: Polytope,
    /// Named regions (the propositions), in declaration order.
    pub regions: Vec<Region>,
    /// Modes in declaration order; their domains cover X without overlapping in volume.
    pub modes: Vec<Mode>,
    /// Settings of the `abstraction for …` block (defaults if absent).
    pub abstraction: AbstractionSettings,
    /// Settings of the `controller for …` block (defaults if absent).
    pub controller: ControllerSettings,
    /// The bounded additive disturbance `w ∈ W`, when one enters the dynamics (`None`: the
    /// undisturbed model; a declared disturbance whose `E` is zero in every mode is dropped).
    pub disturbance: Option<Disturbance>,
    /// The discrete input the controller chooses at every step, if declared
    /// (docs/semantics.md, "Controlled switching").
    pub switch: Option<Switch>,
    /// The sampling period of the continuous-time modes, if declared.
    pub sample: Option<Sample>,
}

/// A discrete input `s ∈ {v_1, …, v_k}` chosen by the controller: at every step it picks a
/// value, and the mode that applies is the one of that value (or without `when`) whose domain
/// holds the state.
#[derive(Debug, Clone, PartialEq)]
pub struct Switch {
    /// Its name.
    pub name: String,
    /// Its values, in declaration order (a mode's `when` is an index into them).
    pub values: Vec<String>,
}

/// `sample NAME = tau;`: continuous-time modes are lowered by zero-order hold over `tau`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The period's name.
    pub name: String,
    /// The period (positive, finite).
    pub tau: f64,
}

/// The continuous-time form `dx/dt = A x + B u + E w + f` of a mode, as written; the mode's
/// `map` (and `E`) are its exact zero-order-hold discretisation over the sampling period.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuous {
    /// `A`.
    pub a: DMatrix<f64>,
    /// `B`.
    pub b: DMatrix<f64>,
    /// `f`.
    pub f: DVector<f64>,
    /// `E` (`n × q`, zero columns without a disturbance).
    pub e: DMatrix<f64>,
}

/// A bounded additive disturbance: `x+ = A_i x + B_i u + E_i w + f_i` with `w ∈ W`, chosen by
/// the environment at every step (docs/semantics.md, "Disturbances").
#[derive(Debug, Clone)]
pub struct Disturbance {
    /// Disturbance variable names, in order (the coordinates of `w`).
    pub vars: Vec<String>,
    /// The disturbance set W (bounded, full-dimensional, in w-space).
    pub w: Polytope,
    /// Per mode (indexed like `System::modes`), `E_i` (`n × q`); zero for a mode without a
    /// disturbance term.
    pub e: Vec<DMatrix<f64>>,
}

impl System {
    /// `E_i` of mode `i`, when the system is disturbed.
    pub fn e(&self, mode: usize) -> Option<&DMatrix<f64>> {
        self.disturbance.as_ref().and_then(|d| d.e.get(mode))
    }

    /// The *lifted* system of a disturbed one: the disturbance as an extra existential input,
    /// `(u, w) ∈ U × W` with `B' = [B E]`, and no disturbance. `Pre_i`, transitions and exits
    /// of the disturbed model are those of the lifted one, and its input sets are the projections
    /// of the lifted ones onto `u` (docs/semantics.md, "Disturbances"). `None` when the
    /// system is not disturbed.
    pub fn lifted(&self) -> Option<System> {
        let d = self.disturbance.as_ref()?;
        let (m, q) = (self.u.dim(), d.w.dim());
        let u = product(&self.u, &d.w).ok()?;
        let n = self.x.dim();
        let modes = self
            .modes
            .iter()
            .zip(&d.e)
            .map(|(md, e)| {
                let mut b = DMatrix::zeros(n, m + q);
                b.view_mut((0, 0), (n, m)).copy_from(&md.map.b);
                b.view_mut((0, m), (n, q)).copy_from(e);
                Mode {
                    name: md.name.clone(),
                    domain: md.domain.clone(),
                    map: AffineMap {
                        a: md.map.a.clone(),
                        b,
                        f: md.map.f.clone(),
                    },
                    when: md.when,
                    continuous: md.continuous.clone(),
                }
            })
            .collect();
        let mut input_vars = self.input_vars.clone();
        input_vars.extend(d.vars.iter().cloned());
        Some(System {
            name: self.name.clone(),
            state_vars: self.state_vars.clone(),
            input_vars,
            x: self.x.clone(),
            u,
            regions: self.regions.clone(),
            modes,
            abstraction: self.abstraction.clone(),
            controller: self.controller.clone(),
            disturbance: None,
            switch: self.switch.clone(),
            sample: self.sample.clone(),
        })
    }
}

/// The product `g × w` of two polytopes: the rows of `g`, then the rows of `w`, each padded
/// with zeros.
pub fn product(g: &Polytope, w: &Polytope) -> Result<Polytope, crate::polytope::PolytopeError> {
    let (m, q) = (g.dim(), w.dim());
    let mut rows: Vec<HalfSpace> = Vec::with_capacity(g.n_rows() + w.n_rows());
    for r in 0..g.n_rows() {
        let mut a: Vec<f64> = (0..m).map(|c| g.a()[(r, c)]).collect();
        a.resize(m + q, 0.0);
        rows.push(HalfSpace::new(a, g.b()[r]));
    }
    for r in 0..w.n_rows() {
        let mut a = vec![0.0; m];
        a.extend((0..q).map(|c| w.a()[(r, c)]));
        rows.push(HalfSpace::new(a, w.b()[r]));
    }
    Polytope::from_rows(m + q, &rows)
}

/// A named region: a finite union of convex pieces, each with its rows in the order written.
/// Pieces may be unbounded; they are meant intersected with X.
#[derive(Debug, Clone)]
pub struct Region {
    /// Its name (a proposition of the specs).
    pub name: String,
    /// Convex pieces, rows in the order written.
    pub pieces: Vec<Polytope>,
}

/// One affine mode `x+ = A x + B u + f` on a polyhedral domain.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Its name.
    pub name: String,
    /// Its domain, intersected with X (rows: the domain's as written, then X's).
    pub domain: Polytope,
    /// The dynamics.
    pub map: AffineMap,
    /// The value of the system's discrete input that chooses it (`None`: every value).
    pub when: Option<usize>,
    /// Its continuous-time form, for a mode written `dx/dt = …`.
    pub continuous: Option<Continuous>,
}

impl Mode {
    /// `A` (`n × n`).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.map.a
    }
    /// `B` (`n × m`).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.map.b
    }
    /// `f` (`n`).
    pub fn f(&self) -> &DVector<f64> {
        &self.map.f
    }
}

/// A named specification for one system.
#[derive(Debug, Clone)]
pub struct Spec {
    /// Its name (the stem of its output files).
    pub name: String,
    /// The name of the system it is for.
    pub system: String,
    /// The formula or the region automaton.
    pub body: SpecBody,
    /// Where it was declared.
    pub span: Span,
}

/// What a spec says.
#[derive(Debug, Clone)]
pub enum SpecBody {
    /// An LTL formula over region names (spanned; co-safety is checked by `ltl`).
    Ltl(Ltl),
    /// A region automaton written as its runs: each run a sequence of region names.
    Runs(Vec<Vec<String>>),
}

/// Settings of the abstraction (`abstraction for S { … }`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AbstractionSettings {
    /// The order M to build (`order 4;`), if given.
    pub order: Option<usize>,
    /// The precision EPS (`precision 0.5;`): smallest M with Gran(A_M) <= EPS.
    pub precision: Option<f64>,
    /// The split policy (default: contract(lambda = 0.8, norm = euclid)).
    pub split: SplitPolicy,
    /// `max_states N;`: stop with an error rather than build more states than this
    /// ([`crate::settings::MAX_STATES`]).
    pub max_states: Option<usize>,
    /// Stop with an error rather than build more transitions than this in one order.
    pub max_transitions: Option<usize>,
    /// `refine;`: spec-guided refinement instead of the uniform A_M.
    pub refine: bool,
    /// `target_coverage P;` (percent of X) for refinement.
    pub target_coverage: Option<f64>,
    /// `max_seconds T;` for refinement.
    pub max_seconds: Option<f64>,
    /// `refine_max_states N;`: refinement's state budget
    /// ([`crate::settings::REFINE_MAX_STATES`]).
    pub refine_max_states: Option<usize>,
    /// `refine_with split;` or `refine_with bisim;`.
    pub refine_with: Option<RefineOperator>,
}

/// How spec-guided refinement replaces a picked cell (docs/refinement.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefineOperator {
    /// Cut once at the midpoint of the longest side of the bounding box (the policy `bisect`):
    /// the cover stays a partition, so an image meets few cells.
    Split,
    /// The paper's `Split(Bisim)` on the cell: `Split({Y ∩ Pre_i(Y_k)})` over its successors
    /// `Y_k`, with the system's split policy; the pieces overlap.
    BisimSplit,
}

/// Which controller to synthesise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Semantics {
    /// K_M of the paper's Definition SymbContrDef (one step ahead, region automata).
    Paper,
    /// The product of A_M with the minimal DFA, solved as a reachability game.
    Game,
}

impl Semantics {
    /// Its name in files, flags and keys: [`document::SEMANTICS_PAPER`] or
    /// [`document::SEMANTICS_GAME`], the one place they are spelled.
    pub fn name(self) -> &'static str {
        match self {
            Semantics::Paper => document::SEMANTICS_PAPER,
            Semantics::Game => document::SEMANTICS_GAME,
        }
    }
}

impl std::fmt::Display for Semantics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not a semantics.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected `{game}` or `{paper}`", game = document::SEMANTICS_GAME, paper = document::SEMANTICS_PAPER)]
pub struct UnknownSemantics;

impl std::str::FromStr for Semantics {
    type Err = UnknownSemantics;

    fn from_str(s: &str) -> Result<Self, UnknownSemantics> {
        [Semantics::Paper, Semantics::Game]
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or(UnknownSemantics)
    }
}

impl serde::Serialize for Semantics {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// Settings of the controller (`controller for S { … }`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControllerSettings {
    /// Semantics, if given (default: `game` for LTL specs, `paper` for `runs`).
    pub semantics: Option<Semantics>,
    /// `inputs grid K;`: input classes are the cells of a K-per-axis grid of U.
    pub inputs_grid: Option<usize>,
}

/// The most classes an input grid may have in all (`K^m` for m inputs): each class gets its
/// successor set computed exactly in every cell. `inputs grid K;`, `--inputs-grid K` and
/// refinement's input grids are all bounded by it.
pub const MAX_GRID_CLASSES: usize = 1024;
