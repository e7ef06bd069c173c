//! The symbolic models A_M of Pola & Di Benedetto (docs/semantics.md): the proposition-preserving
//! initial cover X_0, the Bisim and Split operators, and the states, transitions and their
//! input sets of A_M.
//!
//! The types below ([`Abstraction`], [`Cell`], [`Transition`]) are what synthesis and emit read.

use crate::polytope::Polytope;
use std::sync::Arc;

/// One cell (a state with geometry) of A_M.
#[derive(Debug, Clone)]
pub struct Cell {
    /// State id (cells are numbered 0.. in a canonical order; the remainder comes last).
    pub id: usize,
    /// Its stable name, derived from its origin: the X_0 cell (mode and valuation) and the
    /// path of Bisim/Split pieces that led to it (docs/formats.md, "State names").
    pub name: String,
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
    /// Per value of the system's discrete input (empty without one): the mode that applies
    /// in the cell under that value, and its exits. `mode` and `exits` above are those of
    /// the first value.
    pub choices: Vec<CellChoice>,
}

/// What one value of the discrete input does in a cell (docs/semantics.md, "Controlled
/// switching").
#[derive(Debug, Clone)]
pub struct CellChoice {
    /// The mode that applies in the cell under this value.
    pub mode: usize,
    /// Its exits: `{u ∈ U : ∃x ∈ cell, A x + B u + f ∉ X}` under that mode.
    pub exits: Vec<Polytope>,
}

/// A transition `from → to` of A_M with its input set V (the paper's label).
#[derive(Debug, Clone)]
pub struct Transition {
    /// Source state id.
    pub from: usize,
    /// Target state id.
    pub to: usize,
    /// `V = {u ∈ U : ∃x ∈ X^from, A x + B u + f ∈ X^to}` (U itself when B = 0), under the
    /// mode of `choice`. Shared: transitions with the same input set (to the bit) point to one
    /// copy ([`crate::polytope::SharedPolytopes`]).
    pub inputs: Arc<Polytope>,
    /// The value of the discrete input the transition is taken under (`None` without one).
    /// `u32`, not `usize`, so that a transition takes 32 bytes, not 40: a large build stores
    /// millions (a discrete input's values are written out one by one in the source).
    pub choice: Option<u32>,
}

impl Transition {
    /// [`Transition::choice`] as an index into the discrete input's values.
    pub fn value(&self) -> Option<usize> {
        self.choice.map(|v| v as usize)
    }
}

/// A discrete input's value index in the width [`Transition::choice`] stores it.
#[expect(
    clippy::expect_used,
    reason = "the values are written out one by one in the source: 2^32 of them would not fit in memory"
)]
pub(crate) fn stored_choice(choice: Option<usize>) -> Option<u32> {
    choice.map(|v| u32::try_from(v).expect("fewer than 2^32 values of a discrete input"))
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
    /// Transitions, sorted by `(from, choice, to)`.
    pub transitions: Vec<Transition>,
    /// Figures for every order `0..=order` (empty for a refined cover).
    pub orders: Vec<OrderStats>,
    /// Figures for every round of spec-guided refinement (empty for the uniform A_M).
    pub rounds: Vec<RoundStats>,
}

/// Figures for one round of spec-guided refinement (docs/refinement.md).
#[derive(Debug, Clone, PartialEq)]
pub struct RoundStats {
    /// The round (0 is X_0).
    pub round: usize,
    /// States (including the remainder if any).
    pub states: usize,
    /// Transitions.
    pub transitions: usize,
    /// Per spec refined for: its name and the coverage of its controller on this cover.
    pub coverage: Vec<(String, f64)>,
    /// The largest cell diameter (infinity norm): Gran of this cover.
    pub max_diameter: f64,
    /// The smallest cell diameter (infinity norm).
    pub min_diameter: f64,
    /// Cells refined to get the next round's cover (0 in the last round).
    pub refined: usize,
    /// Cells whose input grid was refined instead (docs/refinement.md, "Input classes").
    pub refined_inputs: usize,
    /// Cells the round removed by joining pieces back into the cell they were cut from
    /// (only the last round of a spec beyond co-safe joins; docs/semantics.md, "Joining pieces
    /// back").
    pub joined: usize,
    /// Wall-clock seconds of this round: its share of the abstraction and its games.
    pub seconds: f64,
}

pub mod adaptive;
pub(crate) mod axis;
mod backend;
mod build;
mod engine;
mod input;
pub mod names;
mod planar;
pub mod scaled;
mod zonotope;

pub use backend::{Backend, KEY_GRID};
pub use build::REMAINDER_VOLUME_TOL;
pub use engine::{Engine, EngineCell};
pub use names::REMAINDER_NAME;
pub use planar::Planar;

use crate::model::System;
use crate::polytope::polygon::{Polygon, PLANAR_EPS};
use crate::polytope::{PolytopeError, SplitPolicy};

impl Abstraction {
    /// The stable name of a state: the cell's name, or [`REMAINDER_NAME`].
    pub fn state_name(&self, id: usize) -> &str {
        match self.cells.get(id) {
            Some(c) => &c.name,
            None => REMAINDER_NAME,
        }
    }
}

/// Which order to build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrderTarget {
    /// Exactly this order M.
    Order(usize),
    /// The smallest M with `Gran(A_M) <= eps` (infinity norm).
    Precision(f64),
}

/// Progress callback: `(order, source cells done, source cells in this order)`.
pub type Progress<'a> = &'a (dyn Fn(usize, usize, usize) + Sync);

/// Called once per order as it is finished, with its figures (for a live summary table).
pub type OrderDone<'a> = &'a (dyn Fn(&OrderStats) + Sync);

/// Options of [`build`].
#[derive(Clone, Copy)]
pub struct BuildOptions<'a> {
    /// The order to build.
    pub target: OrderTarget,
    /// The split policy.
    pub split: SplitPolicy,
    /// Stop with [`AbstractionError::TooManyStates`] beyond this many cells in one order, X_0
    /// included ([`crate::settings::MAX_STATES`]).
    pub max_states: usize,
    /// Stop with [`AbstractionError::TooManyTransitions`] beyond this many transitions in one
    /// order (checked while they are computed, so memory stays bounded).
    pub max_transitions: usize,
    /// Stop with [`AbstractionError::TooMuchMemory`] when the estimated memory of an order
    /// (cells and transitions, at the costs of [`crate::resources`]) would pass this many
    /// bytes; checked as they are computed, before the next batch is allocated.
    pub max_memory: usize,
    /// Called from the worker threads as source cells are done.
    pub progress: Option<Progress<'a>>,
    /// Called from the calling thread as each order is finished.
    pub order_done: Option<OrderDone<'a>>,
}

impl std::fmt::Debug for BuildOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuildOptions")
            .field("target", &self.target)
            .field("split", &self.split)
            .field("max_states", &self.max_states)
            .field("max_transitions", &self.max_transitions)
            .field("max_memory", &self.max_memory)
            .finish()
    }
}

impl<'a> BuildOptions<'a> {
    /// Order `m`, the default split policy, the default bounds, no progress.
    pub fn order(m: usize) -> BuildOptions<'a> {
        BuildOptions {
            target: OrderTarget::Order(m),
            split: SplitPolicy::default(),
            max_states: crate::settings::DEFAULT_MAX_STATES,
            max_transitions: crate::settings::DEFAULT_MAX_TRANSITIONS,
            max_memory: crate::resources::default_max_memory(),
            progress: None,
            order_done: None,
        }
    }
}

/// Which geometric backend builds the abstraction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// Exact polygons for 2-D systems, the engine backend (vertex-and-facet polytopes, any dimension) otherwise.
    Auto,
    /// The engine backend in every dimension (slower; used to cross-check the fast path).
    Engine,
}

/// Errors of the abstraction phase.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum AbstractionError {
    /// A geometric operation failed.
    #[error("geometry failed while abstracting `{system}`: {source}")]
    #[diagnostic(
        code(pwac::abstraction::geometry),
        help("check that X, U and the mode domains are bounded and full-dimensional")
    )]
    Geometry {
        /// The system.
        system: String,
        /// The engine's error.
        #[source]
        source: PolytopeError,
    },
    /// No mode domain meets X in volume.
    #[error("no mode of `{system}` has a full-dimensional domain inside X")]
    #[diagnostic(
        code(pwac::abstraction::empty),
        help("give the modes domains that cover the working region X")
    )]
    Empty {
        /// The system.
        system: String,
    },
    /// The next order would exceed the state bound.
    #[error("order {order} of `{system}` has {states} states, more than the limit of {limit}")]
    #[diagnostic(
        code(pwac::abstraction::too_many_states),
        help(
            "{built}; ask for a lower `--order` or a coarser `--precision`, or raise \
             `--max-states`"
        )
    )]
    TooManyStates {
        /// The system.
        system: String,
        /// The order that grew too large.
        order: usize,
        /// Its number of cells (`at least N` when the count was stopped at the bound).
        states: String,
        /// The limit.
        limit: usize,
        /// The orders already built and the best Gran reached ([`built_summary`]).
        built: String,
    },
    /// An order would exceed the transition bound.
    #[error(
        "order {order} of `{system}` has more than {limit} transitions (cells' images meet many cells)"
    )]
    #[diagnostic(
        code(pwac::abstraction::too_many_transitions),
        help(
            "{built}; ask for a lower `--order` or a coarser `--precision`, or raise \
             `--max-transitions` (each transition costs about 1 KB of memory and 430 bytes of JSON)"
        )
    )]
    TooManyTransitions {
        /// The system.
        system: String,
        /// The order that grew too large.
        order: usize,
        /// The limit.
        limit: usize,
        /// The orders already built and the best Gran reached ([`built_summary`]).
        built: String,
    },
    /// An order would need more memory than the budget.
    #[error("order {order} of `{system}` would need more than {budget} of memory ({what} so far)")]
    #[diagnostic(
        code(pwac::abstraction::too_much_memory),
        help(
            "{built}; ask for a lower `--order` or a coarser `--precision`, or raise \
             `--max-memory` (the default is half of the memory this process may use)"
        )
    )]
    TooMuchMemory {
        /// The system.
        system: String,
        /// The order that grew too large.
        order: usize,
        /// The budget, human-readable.
        budget: String,
        /// What was counted when the estimate passed it (`N cells, M transitions`).
        what: String,
        /// The orders already built and the best Gran reached ([`built_summary`]).
        built: String,
    },
    /// An option is out of range.
    #[error("invalid abstraction setting: {what}")]
    #[diagnostic(code(pwac::abstraction::setting), help("{help}"))]
    Setting {
        /// What is wrong.
        what: String,
        /// How to fix it.
        help: String,
    },
}

/// The orders of `stats` as `orders built: 0 (14 states, 30 transitions, Gran 3), …; best
/// Gran 1.5 at order 3`, for the help of the bound errors; `no order was built` when empty.
pub fn built_summary(stats: &[OrderStats]) -> String {
    if stats.is_empty() {
        return "no order was built".into();
    }
    let rows: Vec<String> = stats
        .iter()
        .map(|o| {
            format!(
                "{} ({} states, {} transitions, Gran {})",
                o.order, o.states, o.transitions, o.granularity
            )
        })
        .collect();
    // Gran decreases with the order, but say which order reached the best one explicitly.
    let best = stats
        .iter()
        .min_by(|a, b| a.granularity.total_cmp(&b.granularity))
        .map(|o| format!("; best Gran {} at order {}", o.granularity, o.order))
        .unwrap_or_default();
    format!("orders built: {}{best}", rows.join(", "))
}

/// Builds the symbolic model A_M of a system (docs/semantics.md), with the figures of every order
/// `0..=M`. 2-D systems use the exact polygon backend, others the engine backend.
pub fn build(sys: &System, opts: &BuildOptions) -> Result<Abstraction, AbstractionError> {
    build_with(sys, opts, BackendChoice::Auto)
}

/// [`build`] with an explicit backend.
pub fn build_with(
    sys: &System,
    opts: &BuildOptions,
    choice: BackendChoice,
) -> Result<Abstraction, AbstractionError> {
    check_options(opts)?;
    // Both backends handle a disturbance themselves (`build_lifted` is the cross-check).
    let geo = |e| AbstractionError::Geometry {
        system: sys.name.clone(),
        source: e,
    };
    let planar = choice == BackendChoice::Auto && sys.x.dim() == 2;
    if let Some(d) = scaled::axis_factors(sys) {
        // Axes far apart: the backend works in scaled coordinates (`scaled.rs`).
        let z = scaled::scaled_system(sys, &d).map_err(geo)?;
        if planar {
            let b = scaled::Scaled::new(Planar::new(&z).map_err(geo)?, d);
            build::run(&b, sys, opts)
        } else {
            let b = scaled::Scaled::new(Engine::new(&z).map_err(geo)?, d);
            build::run(&b, sys, opts)
        }
    } else if planar {
        let b = Planar::new(sys).map_err(geo)?;
        build::run(&b, sys, opts)
    } else {
        let b = Engine::new(sys).map_err(geo)?;
        build::run(&b, sys, opts)
    }
}

/// The abstraction of a disturbed system (docs/semantics.md, "Disturbances") by lifting: the
/// disturbance is an extra existential input, so A_M is built for the lifted system
/// ([`System::lifted`]: input `(u, w) ∈ U × W`, `B' = [B E]`) and its input sets and exit sets are
/// projected onto `u`. [`build_with`] does not lift: both backends handle the disturbance
/// natively (Minkowski sums with `−E W`, dilated input-set targets), and this independent
/// construction lets the tests cross-check them. A system without a disturbance is built as
/// it is (the same code path as [`build_with`], so its output does not change).
pub fn build_lifted(
    sys: &System,
    opts: &BuildOptions,
    choice: BackendChoice,
) -> Result<Abstraction, AbstractionError> {
    let geo = |e| AbstractionError::Geometry {
        system: sys.name.clone(),
        source: e,
    };
    let Some(lifted) = sys.lifted() else {
        if sys.disturbance.is_some() {
            // `U × W` could not be formed (never for a lowered model): say so, do not recurse.
            return Err(geo(PolytopeError::Solver(
                "the lifted input set U × W could not be formed".into(),
            )));
        }
        return build_with(sys, opts, choice);
    };
    let lifted_choice = if sys.x.dim() == 2 {
        choice
    } else {
        BackendChoice::Engine
    };
    let mut abs = build_with(&lifted, opts, lifted_choice)?;
    let m = sys.u.dim();
    let project = |p: &Polytope| -> Result<Polytope, PolytopeError> {
        if m == 0 {
            Ok(sys.u.clone())
        } else {
            p.project(m)
        }
    };
    use rayon::prelude::*;
    let pool = crate::polytope::SharedPolytopes::new();
    abs.transitions
        .par_iter_mut()
        .try_for_each(|t| -> Result<(), PolytopeError> {
            t.inputs = pool.share(project(&t.inputs)?);
            Ok(())
        })
        .map_err(geo)?;
    for c in &mut abs.cells {
        c.exits = c
            .exits
            .iter()
            .map(project)
            .collect::<Result<_, _>>()
            .map_err(geo)?;
        for ch in &mut c.choices {
            ch.exits = ch
                .exits
                .iter()
                .map(project)
                .collect::<Result<_, _>>()
                .map_err(geo)?;
        }
    }
    Ok(abs)
}

fn check_options(opts: &BuildOptions) -> Result<(), AbstractionError> {
    if let SplitPolicy::Contract { lambda, .. } = opts.split {
        if !(lambda > 0.0 && lambda < 1.0) {
            return Err(AbstractionError::Setting {
                what: format!("the contraction rate `lambda = {lambda}` is not in (0, 1)"),
                help: "use a value such as `lambda = 0.8`".into(),
            });
        }
    }
    if let OrderTarget::Precision(eps) = opts.target {
        if !(eps > 0.0 && eps.is_finite()) {
            return Err(AbstractionError::Setting {
                what: format!("the precision `{eps}` is not a positive number"),
                help: "use a positive precision such as `--precision 0.5`".into(),
            });
        }
    }
    Ok(())
}

/// The vertices of a cell, in a deterministic order: counter-clockwise from the smallest
/// vertex in 2-D (exact, no LP), the engine's order otherwise.
pub fn vertices_of(p: &Polytope) -> Result<Vec<Vec<f64>>, PolytopeError> {
    if p.dim() == 2 {
        let scale = p.b().iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let poly = Polygon::of_polytope(p, PLANAR_EPS * scale).ok_or(PolytopeError::Unbounded)?;
        return Ok(poly
            .canonical(KEY_GRID * scale)
            .v
            .iter()
            .map(|v| v.to_vec())
            .collect());
    }
    Ok(p.vertices()?
        .iter()
        .map(|v| v.iter().cloned().collect())
        .collect())
}
