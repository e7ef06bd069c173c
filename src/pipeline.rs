//! The decisions between the phases that `pwac compile` and `pwac simulate` share: which
//! abstraction to build (the flags, then the file's `abstraction` block, then the defaults),
//! which semantics and input classes each spec gets, and the synthesis of one spec (the
//! paper's K_M or the game, with the memory checks that come before the game's product).
//!
//! The command line turns its flags into [`Overrides`] and calls these; nothing here prints.
//! Precedence everywhere: a flag, then the file, then the default.

use crate::abstraction::{Abstraction, BuildOptions, OrderTarget};
use crate::diagnostics::render_plain;
use crate::document::{BuildDoc, Num, RefineDoc, SettingsDoc};
use crate::ltl::{Automaton, LtlError};
use crate::model::{RefineOperator, Semantics, Spec, SpecBody, System};
use crate::refine::{RefineOptions, Task};
use crate::resources::{
    default_max_memory, human_bytes, BYTES_PER_CLASS_ENTRY, BYTES_PER_PRODUCT_STATE,
};
use crate::settings::{self, resolve};
use crate::synthesis::SynthesisError;
use crate::synthesis::{self, classes::ClassChoice, Controller, InputClass, Overlap};

/// What the command line sets over the file's settings (`None`: the file decides).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// `--order M`.
    pub order: Option<usize>,
    /// `--precision EPS`.
    pub precision: Option<f64>,
    /// `--max-states N`.
    pub max_states: Option<usize>,
    /// `--refine-max-states N`.
    pub refine_max_states: Option<usize>,
    /// `--max-transitions N`.
    pub max_transitions: Option<usize>,
    /// `--max-memory SIZE`, in bytes.
    pub max_memory: Option<usize>,
    /// `--semantics`.
    pub semantics: Option<Semantics>,
    /// `--inputs-grid K`.
    pub inputs_grid: Option<usize>,
    /// `--refine`.
    pub refine: bool,
    /// `--refine-with`.
    pub refine_with: Option<RefineOperator>,
    /// `--target-coverage P`, in percent.
    pub target_coverage: Option<f64>,
    /// `--max-seconds T`.
    pub max_seconds: Option<f64>,
    /// `--no-refine-inputs`.
    pub no_refine_inputs: bool,
}

/// Resolves the order (or precision), the split and the state, transition and memory bounds
/// of a system: `--order` / `--precision`, then the file's `order` / `precision`, then
/// [`settings::DEFAULT_ORDER`]; `--max-states`, then `max_states`, then
/// [`settings::DEFAULT_MAX_STATES`]; the transitions likewise; `--max-memory`, then
/// [`default_max_memory`]. The options carry no progress callbacks; the command line adds
/// its own (`BuildOptions { progress, ..plan }`).
pub fn plan(o: &Overrides, sys: &System) -> BuildOptions<'static> {
    let file = &sys.abstraction;
    let target = match (o.order, o.precision, file.order, file.precision) {
        (Some(m), _, _, _) => OrderTarget::Order(m),
        (None, Some(e), _, _) => OrderTarget::Precision(e),
        (None, None, Some(m), _) => OrderTarget::Order(m),
        (None, None, None, Some(e)) => OrderTarget::Precision(e),
        (None, None, None, None) => OrderTarget::Order(settings::DEFAULT_ORDER),
    };
    BuildOptions {
        target,
        split: file.split,
        max_states: resolve(o.max_states, file.max_states, settings::DEFAULT_MAX_STATES),
        max_transitions: resolve(
            o.max_transitions,
            file.max_transitions,
            settings::DEFAULT_MAX_TRANSITIONS,
        ),
        max_memory: o.max_memory.unwrap_or_else(default_max_memory),
        progress: None,
        order_done: None,
    }
}

/// Is spec-guided refinement asked for this system (flag or file)?
pub fn refine_wanted(o: &Overrides, sys: &System) -> bool {
    // `--order`/`--precision` on the command line override the file's `refine;`.
    o.refine || (sys.abstraction.refine && o.order.is_none() && o.precision.is_none())
}

/// The state budget of refinement: `--refine-max-states`, then `--max-states` (its old
/// spelling), then the file's `refine_max_states`, then its `max_states`, then
/// [`settings::DEFAULT_REFINE_MAX_STATES`]. A flag still comes before the file.
pub fn state_budget(o: &Overrides, sys: &System) -> usize {
    let file = &sys.abstraction;
    resolve(
        o.refine_max_states.or(o.max_states),
        file.refine_max_states.or(file.max_states),
        settings::DEFAULT_REFINE_MAX_STATES,
    )
}

/// The resolved settings of refinement: flags, then the file, then the defaults.
pub fn refine_options<'a>(
    o: &Overrides,
    sys: &System,
    plan: &BuildOptions<'_>,
) -> RefineOptions<'a> {
    let file = &sys.abstraction;
    RefineOptions {
        operator: resolve(o.refine_with, file.refine_with, RefineOperator::Split),
        split: plan.split,
        target_coverage: resolve(
            o.target_coverage,
            file.target_coverage,
            settings::DEFAULT_TARGET_COVERAGE,
        ) / 100.0,
        state_budget: state_budget(o, sys),
        max_transitions: resolve(
            o.max_transitions,
            file.max_transitions,
            settings::DEFAULT_MAX_TRANSITIONS,
        ),
        max_seconds: resolve(
            o.max_seconds,
            file.max_seconds,
            settings::DEFAULT_MAX_SECONDS,
        ),
        refine_inputs: !o.no_refine_inputs,
        patience: crate::refine::patience_for(sys.x.dim()),
        ..RefineOptions::default()
    }
}

/// How a system's abstraction is built, as the output files record it (`settings`): the
/// resolved order or precision, or refinement with its budgets; the split.
pub fn build_doc(o: &Overrides, sys: &System) -> BuildDoc {
    let plan = plan(o, sys);
    let split = crate::emit::abstraction::split_doc(&plan.split);
    if refine_wanted(o, sys) {
        let r = refine_options(o, sys, &plan);
        return BuildDoc {
            method: "refine".into(),
            order: None,
            precision: None,
            split,
            refine: Some(RefineDoc {
                operator: match r.operator {
                    RefineOperator::Split => "split",
                    RefineOperator::BisimSplit => "bisim",
                }
                .into(),
                target_coverage: Num(r.target_coverage),
                state_budget: r.state_budget,
                max_transitions: r.max_transitions,
                max_seconds: Num(r.max_seconds),
                refine_inputs: r.refine_inputs,
            }),
        };
    }
    let (method, order, precision) = match plan.target {
        OrderTarget::Order(m) => ("order", Some(m), None),
        OrderTarget::Precision(e) => ("precision", None, Some(Num(e))),
    };
    BuildDoc {
        method: method.into(),
        order,
        precision,
        split,
        refine: None,
    }
}

/// What a spec's controller file records of how it was built: [`build_doc`], the semantics
/// and the input grid asked for.
pub fn settings_doc(o: &Overrides, sys: &System, spec: &Spec) -> SettingsDoc {
    let choice = choose(o, sys, spec);
    SettingsDoc {
        build: build_doc(o, sys),
        semantics: choice.semantics.name().into(),
        inputs_grid: choice.grid,
    }
}

/// The semantics of a spec (one rule for `check`, `compile` and `simulate`).
pub use crate::synthesis::semantics_of;

/// How one spec is synthesised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpecChoice {
    /// Its semantics ([`semantics_of`]).
    pub semantics: Semantics,
    /// `inputs grid K` (game only), or `None` for label components.
    pub grid: Option<usize>,
    /// A grid was asked for (flag or file) but the semantics is `paper`, which has no use
    /// for it: it is dropped, and the caller may say so.
    pub grid_ignored: bool,
}

/// The semantics and input classes of a spec: `--inputs-grid`, then the file's `inputs grid`;
/// dropped under `paper`.
pub fn choose(o: &Overrides, sys: &System, spec: &Spec) -> SpecChoice {
    let semantics = semantics_of(o.semantics, sys, spec);
    let asked = o.inputs_grid.or(sys.controller.inputs_grid);
    match semantics {
        Semantics::Game => SpecChoice {
            semantics,
            grid: asked,
            grid_ignored: false,
        },
        Semantics::Paper => SpecChoice {
            semantics,
            grid: None,
            grid_ignored: asked.is_some(),
        },
    }
}

/// The tasks of refinement: semantics, input classes and automaton per spec.
pub fn refine_tasks<'a>(
    o: &Overrides,
    sys: &System,
    specs: &[&'a Spec],
) -> Result<Vec<Task<'a>>, SolveError> {
    specs
        .iter()
        .map(|spec| {
            let props = synthesis::spec_propositions(sys, &spec.body);
            let choice = choose(o, sys, spec);
            if let SpecBody::Ltl(f) = &spec.body {
                if let Some(frag) = crate::ltl::fragment::fragment(f).map_err(SolveError::Ltl)? {
                    // A spec beyond co-safe: its rounds solve the whole cover's game with
                    // label components, a discrete input included (refine::omega). The
                    // automaton is rebuilt over the cover's letters in every round; this one
                    // is over the letters of the propositions one at a time.
                    switch_supported(sys, "an input grid", choice.grid.is_some())?;
                    let mut labels: Vec<Vec<usize>> = vec![Vec::new()];
                    labels.extend((0..sys.regions.len()).map(|r| vec![r]));
                    let labels = synthesis::labels_over(sys, &props, labels);
                    let dfa = crate::ltl::omega::omega_dfa(f, &frag, &props, &labels)
                        .map_err(SolveError::Ltl)?
                        .table
                        .automaton;
                    return Ok(Task {
                        spec,
                        semantics: choice.semantics,
                        grid: choice.grid,
                        dfa,
                    });
                }
            }
            switch_supported(sys, "spec-guided refinement", true)?;
            let dfa = synthesis::spec_dfa(&spec.body, &props).map_err(SolveError::Ltl)?;
            // Refinement needs classes it can refine: with no grid asked for, a game task
            // gets the default grid rather than label components (docs/refinement.md).
            let grid = match choice.semantics {
                Semantics::Game => choice
                    .grid
                    .or_else(|| crate::refine::default_grid(sys.u.dim())),
                Semantics::Paper => None,
            };
            Ok(Task {
                spec,
                semantics: choice.semantics,
                grid,
                dfa,
            })
        })
        .collect()
}

/// Refuses `what` (when it is asked for) on a system with a discrete input: the classes
/// with a discrete value exist for the label components of a uniform A_M only.
fn switch_supported(sys: &System, what: &str, asked: bool) -> Result<(), SolveError> {
    if asked && sys.switch.is_some() {
        return Err(SolveError::Synthesis(SynthesisError::SwitchUnsupported {
            system: sys.name.clone(),
            what: what.to_string(),
        }));
    }
    Ok(())
}

/// A system's region names in declaration order (a spec's automaton is numbered over
/// `synthesis::spec_propositions`, which is this list unless the spec uses a region past the
/// 64th).
pub fn propositions(sys: &System) -> Vec<String> {
    sys.regions.iter().map(|r| r.name.clone()).collect()
}

/// The number of classes of a K-per-axis grid over `m` inputs, saturated.
pub fn grid_class_count(k: usize, m: usize) -> usize {
    (0..m).fold(1usize, |n, _| n.saturating_mul(k))
}

/// A bound of the synthesis that would be passed, found before the work.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum ResourceError {
    /// The input classes would pass the memory budget.
    #[error("the input classes of `{system}` would need about {need} of memory, more than the budget of {budget}")]
    #[diagnostic(
        code(pwac::synthesis::too_much_memory),
        help("use a coarser `--inputs-grid`, a lower `--order`, or raise `--max-memory`")
    )]
    TooMuchMemory {
        /// The system.
        system: String,
        /// The estimate.
        need: String,
        /// The budget.
        budget: String,
    },
    /// The game's product (cells × automaton states) would pass the memory budget.
    #[error("the game of `{spec}` on `{system}` has {product} product states ({cells} cells, {automaton} automaton states) and would need about {need} of memory, more than the budget of {budget}")]
    #[diagnostic(
        code(pwac::synthesis::too_much_memory),
        help("split the spec into smaller ones, use a lower `--order`, or raise `--max-memory`")
    )]
    ProductTooLarge {
        /// The system.
        system: String,
        /// The spec.
        spec: String,
        /// Cells × automaton states.
        product: usize,
        /// Cells of A_M.
        cells: usize,
        /// States of the spec's automaton over the cells' letters.
        automaton: usize,
        /// The estimate.
        need: String,
        /// The budget.
        budget: String,
    },
}

/// A failure of the synthesis of one spec.
#[derive(Debug)]
pub enum SolveError {
    /// The spec could not be translated.
    Ltl(LtlError),
    /// Synthesis failed.
    Synthesis(SynthesisError),
    /// A bound checked before the work would be passed.
    Resources(ResourceError),
}

impl SolveError {
    /// The error as text, against the source when it has a span.
    pub fn render(&self, name: &str, source: &str) -> String {
        match self {
            SolveError::Ltl(e) => render_plain(e, name, source),
            SolveError::Synthesis(e) => render_plain(e, name, source),
            SolveError::Resources(e) => render_plain(e, name, source),
        }
    }
}

/// Input classes per grid choice (`None`: label components), shared by the specs of a system,
/// with the seconds spent computing them (`compile --timings`).
#[derive(Debug, Default)]
pub struct ClassCache {
    by_grid: std::collections::BTreeMap<Option<usize>, Vec<Vec<InputClass>>>,
    seconds: f64,
}

impl ClassCache {
    /// An empty cache.
    pub fn new() -> ClassCache {
        ClassCache::default()
    }

    /// Wall-clock seconds spent computing the classes it holds.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }
}

/// Checks, before the classes are computed, that a game over a K-per-axis input grid fits
/// the memory budget: each (cell, class) pair holds a successor set and its class polytope.
pub fn check_grid_memory(
    sys: &System,
    abs: &Abstraction,
    choice: &SpecChoice,
    max_memory: usize,
) -> Result<(), SolveError> {
    let (Semantics::Game, Some(k)) = (choice.semantics, choice.grid) else {
        return Ok(());
    };
    let need = abs
        .cells
        .len()
        .saturating_mul(grid_class_count(k, sys.input_vars.len()))
        .saturating_mul(BYTES_PER_CLASS_ENTRY);
    if need > max_memory {
        return Err(SolveError::Resources(ResourceError::TooMuchMemory {
            system: sys.name.clone(),
            need: human_bytes(need),
            budget: human_bytes(max_memory),
        }));
    }
    Ok(())
}

/// Synthesises one spec on `abs` (for `game`, the DFA over the letters of its cells), under
/// the default memory budget.
pub fn synthesize_spec(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
) -> Result<(Controller, Automaton), SolveError> {
    synthesize_spec_cached(
        sys,
        abs,
        spec,
        semantics,
        grid,
        &mut ClassCache::new(),
        default_max_memory(),
    )
}

/// The controller and automaton of one spec: `solved` when refinement already built the
/// controller on this very cover (its automaton is then the full DFA), else
/// [`synthesize_spec_cached`].
pub fn solve_spec(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    choice: &SpecChoice,
    solved: Option<&Controller>,
    cache: &mut ClassCache,
    max_memory: usize,
) -> Result<(Controller, Automaton), SolveError> {
    match solved {
        // A spec beyond co-safe: its controller carries the automaton it was solved with.
        Some(c) if c.acceptance != crate::ltl::omega::Acceptance::Reach => {
            Ok((c.clone(), c.automaton.clone()))
        }
        Some(c) => {
            let dfa =
                synthesis::spec_dfa(&spec.body, &synthesis::spec_propositions(sys, &spec.body))
                    .map_err(SolveError::Ltl)?;
            Ok((c.clone(), dfa))
        }
        None => synthesize_spec_cached(
            sys,
            abs,
            spec,
            choice.semantics,
            choice.grid,
            cache,
            max_memory,
        ),
    }
}

/// [`synthesize_spec`] with a cache of input classes and a memory budget for the game's
/// product (checked before it is allocated).
pub fn synthesize_spec_cached(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
    cache: &mut ClassCache,
    max_memory: usize,
) -> Result<(Controller, Automaton), SolveError> {
    let props = synthesis::spec_propositions(sys, &spec.body);
    switch_supported(sys, "paper semantics", semantics == Semantics::Paper)?;
    switch_supported(sys, "an input grid", grid.is_some())?;
    match (semantics, &spec.body) {
        (Semantics::Paper, SpecBody::Runs(runs)) => {
            let dfa = synthesis::spec_dfa(&spec.body, &props).map_err(SolveError::Ltl)?;
            let c = synthesis::paper::synthesize(sys, abs, runs, &spec.name, Overlap::FullDim)
                .map_err(SolveError::Synthesis)?;
            Ok((c, dfa))
        }
        (Semantics::Paper, SpecBody::Ltl(_)) => {
            Err(SolveError::Synthesis(SynthesisError::PaperNeedsRuns {
                spec: spec.name.clone(),
            }))
        }
        (Semantics::Game, _) => {
            // The automaton over the letters that occur: the cells' labels, and the
            // remainder's empty one.
            let mut labels: Vec<Vec<usize>> = abs.cells.iter().map(|c| c.labels.clone()).collect();
            if abs.remainder.is_some() {
                labels.push(Vec::new());
            }
            let labels = synthesis::labels_over(sys, &props, labels);
            // A spec beyond co-safe: its automaton carries the acceptance of its game.
            let omega = match &spec.body {
                SpecBody::Ltl(f) => {
                    match crate::ltl::fragment::fragment(f).map_err(SolveError::Ltl)? {
                        Some(frag) => Some(
                            crate::ltl::omega::omega_dfa(f, &frag, &props, &labels)
                                .map_err(SolveError::Ltl)?,
                        ),
                        None => None,
                    }
                }
                SpecBody::Runs(_) => None,
            };
            let table = match &omega {
                Some(o) => o.table.clone(),
                None => crate::ltl::spec_dfa_over(&spec.body, &props, &labels)
                    .map_err(SolveError::Ltl)?,
            };
            let states = synthesis::game::product_states(abs, &table);
            let need = states.saturating_mul(BYTES_PER_PRODUCT_STATE);
            if need > max_memory {
                return Err(SolveError::Resources(ResourceError::ProductTooLarge {
                    system: sys.name.clone(),
                    spec: spec.name.clone(),
                    product: states,
                    cells: abs.cells.len(),
                    automaton: table.len(),
                    need: human_bytes(need),
                    budget: human_bytes(max_memory),
                }));
            }
            let choice = match grid {
                Some(k) => ClassChoice::Grid(k),
                None => ClassChoice::Components(Overlap::FullDim),
            };
            let classes = match cache.by_grid.entry(grid) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(e) => {
                    let start = std::time::Instant::now();
                    let computed = synthesis::classes::classes(sys, abs, choice)
                        .map_err(SolveError::Synthesis)?;
                    cache.seconds += start.elapsed().as_secs_f64();
                    e.insert(computed)
                }
            };
            let c = match &omega {
                Some(o) => synthesis::omega_game::solve(sys, abs, o, &spec.name, choice, classes),
                None => synthesis::game::solve(sys, abs, &table, &spec.name, choice, classes),
            }
            .map_err(SolveError::Synthesis)?;
            Ok((c, table.automaton))
        }
    }
}
