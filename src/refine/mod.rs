//! Spec-guided refinement (docs/refinement.md): instead of the uniform sequence A_M, refine
//! only the cells whose refinement can enlarge a controller's winning region.
//!
//! Start from X_0 ([`Adaptive::new`]); repeat: solve every task (spec, semantics, input
//! classes) on the current cover; stop at the target coverage, the state budget, the time
//! budget, after [`RefineOptions::patience`] rounds without gain, or when no cell qualifies;
//! otherwise pick cells (`select`) and replace them ([`Adaptive::refine`]). Transitions are
//! exact for any cover, so every controller found is sound; the last round's controllers are
//! the result.
//!
//! A round costs in proportion to what it touches: the classes of touched cells are computed
//! on the part of the cover they need ([`Adaptive::sub_abstraction`]), and a game task's
//! winning region is kept on the slots and updated from the touched cells (`slot_game`).
//! Only the last round assembles the whole cover and solves every game in full, for the
//! controllers written out.
//!
//! Rounds are deterministic: the picks are sorted by a key of the cells' volumes and names,
//! and the abstraction collects its parallel work in slot order.

mod cut;
mod join;
mod lookahead;
mod omega;
mod omega_select;
mod phases;
mod rounds;
mod select;
mod slot_game;

pub use omega::MIN_DIAMETER_SHARE;
pub use phases::PhaseSeconds;

pub use select::{paper_losing, Selection};

use crate::abstraction::adaptive::{Adaptive, Changes, RefineOperator};
use crate::abstraction::scaled::{axis_factors, scaled_system, Scaled};
use crate::abstraction::{
    Abstraction, AbstractionError, Backend, BackendChoice, Engine, Planar, RoundStats,
};
use crate::ltl::Automaton;
use crate::model::{Semantics, Spec, SpecBody, System};
use crate::polytope::{PolytopeError, SplitPolicy};
use crate::settings;
use crate::synthesis::classes::{classes_of, grid_classes_on, ClassChoice, InputClass};
use crate::synthesis::{self, Controller, Overlap, SynthesisError};
use rounds::Rounds;
use slot_game::SlotGame;
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// At most this many grid classes per cell (the bound of `--inputs-grid`, and of a cell's
/// refined input grid).
pub const MAX_GRID_CLASSES: usize = crate::model::MAX_GRID_CLASSES;

/// About how many finer grid classes the input look-ahead computes at once (in batches of
/// cells): their successor lists are held until each cell's test is done.
const LOOK_AHEAD_CLASSES: usize = 1 << 15;

/// Grid cells per input axis of a game task refined with no input grid asked for (flag or
/// file), when [`DEFAULT_GRID_CLASSES`] allows it (otherwise 2 per axis).
pub const DEFAULT_GRID: usize = 4;

/// At most this many classes in the default grid of [`default_grid`].
pub const DEFAULT_GRID_CLASSES: usize = 64;

/// The input grid of a game task refined with no grid asked for: label components cannot be
/// refined (only a cut changes them, and a cut can merge them), while a grid's classes can be
/// made finer where they block a win. `None` without inputs.
pub fn default_grid(m: usize) -> Option<usize> {
    if m == 0 {
        return None;
    }
    let fits = DEFAULT_GRID
        .checked_pow(m as u32)
        .is_some_and(|c| c <= DEFAULT_GRID_CLASSES);
    Some(if fits { DEFAULT_GRID } else { 2 })
}

/// Default number of consecutive rounds without gain after which the rounds stop. A cell is
/// cut in two per round, so a gain may need two cuts (one per axis, in 2-D) before it shows.
pub const DEFAULT_PATIENCE: usize = 8;

/// Rounds without gain allowed per state axis ([`patience_for`]).
pub const PATIENCE_PER_AXIS: usize = 4;

/// The patience of refinement in `n` dimensions: [`DEFAULT_PATIENCE`], or
/// [`PATIENCE_PER_AXIS`] rounds per axis when that is more. A piece wins only once it is
/// small enough along every axis that matters, and each round halves a cell along one axis:
/// in 3-D a cell may need three cuts before any piece of it shows a gain.
pub fn patience_for(n: usize) -> usize {
    DEFAULT_PATIENCE.max(PATIENCE_PER_AXIS * n)
}

/// Coverage gains below this (absolute, as a fraction of X) do not count as gain.
pub const GAIN_TOL: f64 = 1e-9;

/// Set this environment variable to print each round's phase times on stderr (a profiling
/// aid; the output files do not change).
pub const TRACE_VAR: &str = "PWAC_REFINE_TRACE";

/// Settings of [`refine`].
#[derive(Clone, Copy)]
pub struct RefineOptions<'a> {
    /// How picked cells are replaced.
    pub operator: RefineOperator,
    /// The split policy of [`RefineOperator::BisimSplit`].
    pub split: SplitPolicy,
    /// Stop when every task's coverage reaches this fraction of X.
    pub target_coverage: f64,
    /// Do not grow the cover beyond this many states: the state budget
    /// ([`crate::settings::REFINE_MAX_STATES`]), where the rounds stop, not an error.
    pub state_budget: usize,
    /// Do not grow the cover beyond about this many transitions: picks whose estimated new
    /// transitions would pass it wait (see [`estimated_transitions`]), and the rounds stop
    /// once it is reached.
    pub max_transitions: usize,
    /// Stop starting rounds after this many seconds.
    pub max_seconds: f64,
    /// Stop after this many consecutive rounds without gain.
    pub patience: usize,
    /// Which backend builds the cells.
    pub backend: BackendChoice,
    /// Called with each round's figures as it is done.
    pub round_done: Option<&'a (dyn Fn(&RoundStats) + Sync)>,
    /// Also solve every game task on the whole cover in each round (and after each level of
    /// joins) and count where the incremental winning region differs, and, on the last
    /// cover, the kept transitions that differ from those computed from scratch
    /// ([`Refined::game_mismatches`]) and the cells whose cached classes do
    /// ([`Refined::class_mismatches`]): a check for tests.
    #[doc(hidden)]
    pub verify_game: bool,
    /// With an input grid: where a finer grid of a picked cell's own inputs (twice as many
    /// cells per axis) wins it at once, refine its inputs instead of cutting the cell.
    pub refine_inputs: bool,
}

impl std::fmt::Debug for RefineOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RefineOptions")
            .field("operator", &self.operator)
            .field("target_coverage", &self.target_coverage)
            .field("state_budget", &self.state_budget)
            .field("max_seconds", &self.max_seconds)
            .field("patience", &self.patience)
            .finish()
    }
}

impl Default for RefineOptions<'_> {
    fn default() -> Self {
        RefineOptions {
            operator: RefineOperator::Split,
            split: SplitPolicy::default(),
            target_coverage: settings::DEFAULT_TARGET_COVERAGE / 100.0,
            state_budget: settings::DEFAULT_REFINE_MAX_STATES,
            max_transitions: settings::DEFAULT_MAX_TRANSITIONS,
            max_seconds: settings::DEFAULT_MAX_SECONDS,
            patience: DEFAULT_PATIENCE,
            backend: BackendChoice::Auto,
            round_done: None,
            verify_game: false,
            refine_inputs: true,
        }
    }
}

/// One spec to refine for.
#[derive(Debug, Clone)]
pub struct Task<'a> {
    /// The spec.
    pub spec: &'a Spec,
    /// Its semantics.
    pub semantics: Semantics,
    /// `inputs grid K` (game semantics), or label components.
    pub grid: Option<usize>,
    /// Its automaton (the DFA for `game`).
    pub dfa: Automaton,
}

/// Why the rounds stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every controller reached the target coverage.
    Target,
    /// The next round would pass the state budget.
    States,
    /// The transition budget is reached.
    Transitions,
    /// The time budget is spent.
    Time,
    /// [`RefineOptions::patience`] rounds without gain.
    NoGain,
    /// No cell qualifies for refinement.
    Nothing,
}

impl StopReason {
    /// In words, for the summary.
    pub fn text(self) -> &'static str {
        match self {
            StopReason::Target => "every controller reached the target coverage",
            StopReason::States => "the state budget is reached",
            StopReason::Transitions => "the transition budget is reached",
            StopReason::Time => "the time budget is spent",
            StopReason::NoGain => "no gain in the last rounds",
            StopReason::Nothing => "no cell can enlarge a winning region",
        }
    }
}

/// The result of [`refine`].
#[derive(Debug, Clone)]
pub struct Refined {
    /// The final cover, with its rounds.
    pub abstraction: Abstraction,
    /// Per task, its controller on the final cover.
    pub controllers: Vec<Controller>,
    /// Why the rounds stopped.
    pub stop: StopReason,
    /// Per task with an input grid: per state id of the final cover, the grid cells per axis
    /// of its classes (the task's `K`, or `K · 2^l` where the inputs were refined).
    pub input_grids: Vec<Option<Vec<usize>>>,
    /// The run's wall-clock seconds per phase (abstraction, classes, game).
    pub phases: PhaseSeconds,
    /// With [`RefineOptions::verify_game`]: product states, summed over rounds, levels of
    /// joins and game tasks, where the incremental winning region differed from a full solve,
    /// plus the transitions of the last cover that differ from those computed from scratch
    /// (0 otherwise).
    #[doc(hidden)]
    pub game_mismatches: usize,
    /// With [`RefineOptions::verify_game`], for co-safe rounds: the cells of the last cover
    /// whose cached classes differ from those computed from scratch (0 otherwise).
    #[doc(hidden)]
    pub class_mismatches: usize,
}

/// Errors of refinement.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RefineError {
    /// Building or refining the cover failed.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Abstraction(#[from] AbstractionError),
    /// Solving a task failed.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Synthesis(#[from] SynthesisError),
    /// A spec's automaton could not be built.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Ltl(#[from] crate::ltl::LtlError),
    /// Co-safe specs and specs beyond co-safe refined together.
    #[error("spec-guided refinement of `{system}` mixes co-safe specs ({cosafe}) with specs beyond co-safe ({omega})")]
    #[diagnostic(
        code(pwac::refine::mixed_classes),
        help("refine them separately: `--spec NAME` picks one spec")
    )]
    Mixed {
        /// The system.
        system: String,
        /// The co-safe specs, as a list.
        cosafe: String,
        /// The other specs, as a list.
        omega: String,
    },
    /// `--refine-with bisim` for a spec beyond co-safe.
    #[error("the spec `{spec}` is beyond co-safe; its refinement cuts cells by `split` only")]
    #[diagnostic(
        code(pwac::refine::omega_needs_split),
        help("drop `--refine-with bisim` (or `refine_with bisim;` in the file)")
    )]
    OmegaNeedsSplit {
        /// The spec.
        spec: String,
    },
    /// A cell of the last cover has no classes in the refinement's cache: without them its
    /// controller would silently lose the cell, so the run stops instead.
    #[error("refinement lost the input classes of cell `{cell}` (spec `{spec}`)")]
    #[diagnostic(
        code(pwac::refine::classes_missing),
        help("this is a fault of pwac, not of the model: please report it with the `.pwa` file; `--refine` off builds the uniform cover")
    )]
    ClassesMissing {
        /// The cell's name.
        cell: String,
        /// The spec whose classes were looked up.
        spec: String,
    },
}

/// Refines the cover of `sys` for the tasks (see the module docs).
pub fn refine(sys: &System, tasks: &[Task], opts: &RefineOptions) -> Result<Refined, RefineError> {
    let geo = |e: PolytopeError| AbstractionError::Geometry {
        system: sys.name.clone(),
        source: e,
    };
    let omega = omega_tasks(sys, tasks, opts)?;
    // Both backends handle a disturbance themselves.
    let planar = opts.backend == BackendChoice::Auto && sys.x.dim() == 2;
    if let Some(d) = axis_factors(sys) {
        // Axes far apart: the backend works in scaled coordinates (abstraction::scaled).
        let z = scaled_system(sys, &d).map_err(geo)?;
        if planar {
            let b = Scaled::new(Planar::new(&z).map_err(geo)?, d);
            run_on(&b, sys, tasks, opts, omega)
        } else {
            let b = Scaled::new(Engine::new(&z).map_err(geo)?, d);
            run_on(&b, sys, tasks, opts, omega)
        }
    } else if planar {
        let b = Planar::new(sys).map_err(geo)?;
        run_on(&b, sys, tasks, opts, omega)
    } else {
        let b = Engine::new(sys).map_err(geo)?;
        run_on(&b, sys, tasks, opts, omega)
    }
}

/// The rounds on backend `b`: those of the specs beyond co-safe (`omega`), or the reach
/// games' incremental ones.
fn run_on<B: Backend>(
    b: &B,
    sys: &System,
    tasks: &[Task],
    opts: &RefineOptions,
    omega: bool,
) -> Result<Refined, RefineError> {
    if omega {
        omega::run(b, sys, tasks, opts)
    } else {
        Rounds::new(b, sys, tasks, opts)?.run()
    }
}

/// Are the tasks' specs beyond co-safe? They all must be, or none; their rounds cut by
/// Split only.
fn omega_tasks(sys: &System, tasks: &[Task], opts: &RefineOptions) -> Result<bool, RefineError> {
    let mut cosafe = Vec::new();
    let mut beyond = Vec::new();
    for t in tasks {
        if omega::is_omega(t)? {
            beyond.push(format!("`{}`", t.spec.name));
        } else {
            cosafe.push(format!("`{}`", t.spec.name));
        }
    }
    if beyond.is_empty() {
        return Ok(false);
    }
    if !cosafe.is_empty() {
        return Err(RefineError::Mixed {
            system: sys.name.clone(),
            cosafe: cosafe.join(", "),
            omega: beyond.join(", "),
        });
    }
    if opts.operator != RefineOperator::Split {
        return Err(RefineError::OmegaNeedsSplit {
            spec: beyond[0].trim_matches('`').to_string(),
        });
    }
    Ok(true)
}

/// The classes of a cell, with states as slots (so they survive renumbering); the
/// remainder is [`REMAINDER_SLOT`].
type SlotClasses = Vec<InputClass>;

/// A game task's incremental winning region and the bits of its propositions (`None` for a
/// paper task).
type TaskGame = Option<(SlotGame, Vec<Option<usize>>)>;

/// What changed in the cover since the classes were last brought up to date.
struct Delta<'a> {
    /// The touched and created slots.
    changes: &'a Changes,
    /// The slots that were replaced.
    removed: &'a BTreeSet<usize>,
}

/// The remainder state in [`SlotClasses`].
const REMAINDER_SLOT: usize = usize::MAX;

/// Splits the picks into cells to cut and cells whose inputs to refine: a picked cell of a
/// grid task whose classes on the twice-finer grid (at most [`MAX_GRID_CLASSES`] of them)
/// include one whose successors all win, at a DFA state where the cell is relevant and
/// loses, gets that grid: it wins next round without a new cell. The finer classes go
/// straight into the cache; returns `(cells to cut, cells whose inputs were refined)`.
fn refine_inputs<B: Backend>(
    sys: &System,
    ad: &Adaptive<B>,
    tasks: &[Task],
    games: &[TaskGame],
    picks: &[usize],
    levels: &mut HashMap<Option<usize>, HashMap<usize, u32>>,
    cache: &mut HashMap<Option<usize>, HashMap<usize, SlotClasses>>,
) -> Result<(Vec<usize>, Vec<usize>), RefineError> {
    let m = sys.u.dim();
    let mut won: BTreeSet<usize> = BTreeSet::new();
    // Only a game task with an input grid has inputs to refine.
    let gridded = tasks
        .iter()
        .zip(games)
        .any(|(t, g)| g.is_some() && t.grid.is_some());
    if m == 0 || picks.is_empty() || !gridded {
        return Ok((picks.to_vec(), Vec::new()));
    }
    let (sub, sub_slots) = ad.sub_abstraction(picks);
    let id_of: HashMap<usize, usize> = sub_slots.iter().enumerate().map(|(i, &s)| (s, i)).collect();
    let n = sub.cells.len();
    let out = crate::synthesis::classes::outgoing(&sub);
    for (task, g) in tasks.iter().zip(games) {
        let (Some((g, _)), Some(k)) = (g, task.grid) else {
            continue;
        };
        let lv = levels.entry(task.grid).or_default();
        let fits = |level: u32| {
            let per_axis = k.checked_shl(level).unwrap_or(usize::MAX);
            per_axis <= crate::settings::INPUTS_GRID.max
                && per_axis
                    .checked_pow(m as u32)
                    .is_some_and(|c| c <= MAX_GRID_CLASSES)
        };
        // Each candidate tries its next level, then the next after it, and so on within the
        // class budget (2×, 4×, 8× … finer per axis), and takes the first that wins: a
        // passage narrower than two classes needs a grid several times finer at once.
        let mut tried: HashMap<usize, u32> = HashMap::new();
        // Not the cells where no class of the finest level can win (`lookahead`).
        let finest = (0..).take_while(|&l| fits(l)).last().unwrap_or(0);
        let view = lookahead::Sub {
            abs: &sub,
            slots: &sub_slots,
            id_of: &id_of,
            outgoing: &out,
        };
        let hopeless = lookahead::hopeless_picks(sys, &view, g, picks, k << finest)?;
        loop {
            let mut by_level: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
            for &s in picks {
                if won.contains(&s) || hopeless.contains(&s) {
                    continue;
                }
                let last = tried
                    .get(&s)
                    .copied()
                    .unwrap_or_else(|| lv.get(&s).copied().unwrap_or(0));
                if fits(last + 1) {
                    by_level.entry(last + 1).or_default().push(id_of[&s]);
                }
            }
            if by_level.is_empty() {
                break;
            }
            for (level, ids) in by_level {
                for &id in &ids {
                    tried.insert(sub_slots[id], level);
                }
                // In batches: each cell's test is its own, so the answer is that of one go,
                // and only one batch's classes are held at a time (in one go, the finer
                // classes of every pick were most of a large cover's peak memory).
                let per_cell = (k << level).saturating_pow(m as u32).max(1);
                let batch = (LOOK_AHEAD_CLASSES / per_cell).max(1);
                for chunk in ids.chunks(batch) {
                    let grid = ClassChoice::Grid(k << level);
                    let fresh = classes_of(sys, &sub, grid, chunk)?;
                    won_at(
                        task,
                        g,
                        lv,
                        cache,
                        &sub_slots,
                        n,
                        level,
                        chunk.to_vec(),
                        fresh,
                        &mut won,
                    );
                }
            }
        }
    }
    let geometric = picks.iter().copied().filter(|s| !won.contains(s)).collect();
    Ok((geometric, won.into_iter().collect()))
}

/// Records the cells whose finer classes at `level` (`fresh`, per id of the sub-abstraction)
/// include one that wins at a DFA state where the cell is relevant and loses: they take
/// that grid, and their classes go into the cache.
#[allow(clippy::too_many_arguments)]
fn won_at(
    task: &Task,
    g: &SlotGame,
    lv: &mut HashMap<usize, u32>,
    cache: &mut HashMap<Option<usize>, HashMap<usize, SlotClasses>>,
    sub_slots: &[usize],
    n: usize,
    level: u32,
    ids: Vec<usize>,
    fresh: Vec<Vec<InputClass>>,
    won: &mut BTreeSet<usize>,
) {
    let to_slot = |k: usize| if k < n { sub_slots[k] } else { REMAINDER_SLOT };
    for (id, mut cls) in ids.into_iter().zip(fresh) {
        let s = sub_slots[id];
        for c in &mut cls {
            to_slot_form(c, to_slot);
        }
        let qs = select::relevant_losing(g, s);
        if qs.iter().any(|&q| cls.iter().any(|c| g.class_wins(c, q))) {
            lv.insert(s, level);
            cache.entry(task.grid).or_default().insert(s, cls);
            won.insert(s);
        }
    }
}

/// An estimate of the transitions that refining a cell with `(outgoing, incoming)`
/// transitions adds: with Split, each of its two pieces inherits about all of them; with
/// Bisim∘Split, each of about `outgoing + 1` pieces (split in two) does.
pub fn estimated_transitions((out, inc): (usize, usize), op: RefineOperator) -> usize {
    let pieces = match op {
        RefineOperator::Split => 2,
        RefineOperator::BisimSplit => 2 * (out + 1),
    };
    pieces.saturating_mul(out + inc)
}

/// Solves a paper task on the whole cover.
fn solve_paper(sys: &System, abs: &Abstraction, task: &Task) -> Result<Controller, RefineError> {
    match &task.spec.body {
        SpecBody::Runs(runs) => Ok(synthesis::paper::synthesize(
            sys,
            abs,
            runs,
            &task.spec.name,
            Overlap::FullDim,
        )?),
        SpecBody::Ltl(_) => Err(SynthesisError::PaperNeedsRuns {
            spec: task.spec.name.clone(),
        }
        .into()),
    }
}

/// The class cache as the final solve reads it: borrowed while the rounds go on, or owned
/// by the last task of its grid, which then takes each cell's classes instead of copying
/// them (the copy doubled the peak memory of a large cover).
pub(super) enum Cached<'c> {
    /// Read and copied: the rounds or another task still need the cache.
    Shared(&'c HashMap<Option<usize>, HashMap<usize, SlotClasses>>),
    /// Taken: nothing reads this task's grid after it.
    Owned(&'c mut HashMap<Option<usize>, HashMap<usize, SlotClasses>>),
}

/// One grid's classes per slot, borrowed or owned (see [`Cached`]).
enum Slots<'c> {
    Shared(&'c HashMap<usize, SlotClasses>),
    Owned(HashMap<usize, SlotClasses>),
}

/// A fresh class as the cache keeps it: successors as slots (they survive renumbering),
/// sorted and without spare capacity. A cover of thousands of cells keeps millions of these.
fn to_slot_form(c: &mut InputClass, to_slot: impl Fn(usize) -> usize) {
    for k in &mut c.successors {
        *k = to_slot(*k);
    }
    c.successors.sort_unstable();
    c.successors.dedup();
    c.successors.shrink_to_fit();
}

/// Solves a game task on the whole cover with the cached classes: the controller written out.
fn solve_game(
    sys: &System,
    abs: &Abstraction,
    slots: &[usize],
    task: &Task,
    cache: Cached,
) -> Result<Controller, RefineError> {
    let choice = match task.grid {
        Some(k) => ClassChoice::Grid(k),
        None => ClassChoice::Components(Overlap::FullDim),
    };
    let classes = class_view(abs, slots, task, cache)?.unwrap_or_default();
    Ok(synthesis::game::synthesize_with(
        sys,
        abs,
        &task.dfa,
        &task.spec.name,
        choice,
        &classes,
    )?)
}

/// Brings the cached classes up to date. Label components depend on all of a cell's input sets,
/// so a changed cell is recomputed; a grid class is a union over the cell's transitions, so
/// an old cell whose only change is new targets (pieces of refined neighbours) tests just
/// those and keeps its other successors.
fn update_classes(
    sys: &System,
    abs: &Abstraction,
    slots: &[usize],
    delta: &Delta,
    grid: Option<usize>,
    levels: Option<&HashMap<usize, u32>>,
    by_slot: &mut HashMap<usize, SlotClasses>,
) -> Result<(), RefineError> {
    let n = abs.cells.len();
    let to_slot = |k: usize| if k < n { slots[k] } else { REMAINDER_SLOT };
    let mut full = Vec::new();
    let mut partial: Vec<(usize, Vec<usize>)> = Vec::new();
    let outgoing = synthesis::classes::outgoing(abs);
    for (id, s) in slots.iter().enumerate() {
        let cached = by_slot.contains_key(s);
        let changed = delta.changes.dirty.contains(s);
        if !changed {
            // A neighbour, there for its geometry only.
            continue;
        }
        match (cached, changed, grid) {
            (true, false, _) => {}
            (true, true, Some(_)) if !delta.changes.created.contains(s) => {
                let ts: Vec<usize> = outgoing[id]
                    .iter()
                    .copied()
                    .filter(|&t| {
                        let to = abs.transitions[t].to;
                        to < n && delta.changes.created.contains(&slots[to])
                    })
                    .collect();
                partial.push((id, ts));
            }
            _ => full.push(id),
        }
    }
    let level_of = |id: usize| levels.and_then(|l| l.get(&slots[id])).copied().unwrap_or(0);
    let mut fresh_full: Vec<(usize, Vec<InputClass>)> = Vec::with_capacity(full.len());
    let mut by_level: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for id in full {
        by_level.entry(level_of(id)).or_default().push(id);
    }
    for (level, ids) in by_level {
        let choice = match grid {
            Some(k) => ClassChoice::Grid(k << level),
            None => ClassChoice::Components(Overlap::FullDim),
        };
        let fresh = classes_of(sys, abs, choice, &ids)?;
        fresh_full.extend(ids.into_iter().zip(fresh));
    }
    for (id, mut cls) in fresh_full {
        for c in &mut cls {
            to_slot_form(c, to_slot);
        }
        by_slot.insert(slots[id], cls);
    }
    if let Some(k) = grid {
        let mut by_level: BTreeMap<u32, Vec<(usize, Vec<usize>)>> = BTreeMap::new();
        for job in partial {
            by_level.entry(level_of(job.0)).or_default().push(job);
        }
        let mut fresh_partial = Vec::new();
        for (level, jobs) in by_level {
            let fresh = grid_classes_on(sys, abs, k << level, &jobs)?;
            fresh_partial.extend(jobs.into_iter().zip(fresh));
        }
        // The replaced slots as a mask (the remainder is never replaced): every successor of
        // every class of every partial cell is looked up.
        let replaced = delta.removed.range(..REMAINDER_SLOT);
        let mut gone = vec![false; replaced.clone().next_back().map_or(0, |&s| s + 1)];
        for &s in replaced {
            gone[s] = true;
        }
        for ((id, _), cls) in fresh_partial {
            let Some(old) = by_slot.get_mut(&slots[id]) else {
                continue;
            };
            for (o, c) in old.iter_mut().zip(cls) {
                o.successors
                    .retain(|&k| !gone.get(k).copied().unwrap_or(false));
                o.successors
                    .extend(c.successors.iter().map(|&k| to_slot(k)));
                o.successors.sort_unstable();
                o.successors.dedup();
                o.successors.shrink_to_fit();
            }
        }
    }
    Ok(())
}

/// The cached classes of a game task in this round's state ids (`None` for other tasks, and
/// for a grid nothing was cached for: the game then computes the classes itself). A cell
/// missing from a grid's cache is [`RefineError::ClassesMissing`].
fn class_view(
    abs: &Abstraction,
    slots: &[usize],
    task: &Task,
    cache: Cached,
) -> Result<Option<Vec<Vec<InputClass>>>, RefineError> {
    if task.semantics != Semantics::Game {
        return Ok(None);
    }
    let cached = match cache {
        Cached::Shared(c) => c.get(&task.grid).map(Slots::Shared),
        Cached::Owned(c) => c.remove(&task.grid).map(Slots::Owned),
    };
    let Some(mut by_slot) = cached else {
        return Ok(None);
    };
    let n = abs.cells.len();
    let id_of: HashMap<usize, usize> = slots.iter().enumerate().map(|(i, &s)| (s, i)).collect();
    let mut out = Vec::with_capacity(n);
    for (id, s) in slots.iter().enumerate() {
        let mut cls = match &mut by_slot {
            Slots::Shared(m) => m.get(s).cloned(),
            Slots::Owned(m) => m.remove(s),
        }
        .ok_or_else(|| RefineError::ClassesMissing {
            cell: abs.cells[id].name.clone(),
            spec: task.spec.name.clone(),
        })?;
        for c in &mut cls {
            for k in &mut c.successors {
                *k = if *k == REMAINDER_SLOT {
                    abs.remainder.unwrap_or(n)
                } else {
                    id_of.get(k).copied().unwrap_or(n)
                };
            }
            c.successors.sort_unstable();
        }
        out.push(cls);
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cache as `class_view` reads it, for the grid `k`: every cell of `abs` but those in
    /// `without`, each with no class.
    fn cache(
        k: Option<usize>,
        n: usize,
        without: &[usize],
    ) -> HashMap<Option<usize>, HashMap<usize, SlotClasses>> {
        let cells = (0..n)
            .filter(|s| !without.contains(s))
            .map(|s| (s, Vec::new()))
            .collect();
        HashMap::from([(k, cells)])
    }

    /// A cell missing from a grid's cache stops the run with its code (it once got no class,
    /// and so lost silently); a full cache is read, and a grid with no cache is left to the game.
    #[test]
    fn a_cell_missing_from_the_cache_is_an_error() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rover_dock.pwa");
        let src = std::fs::read_to_string(path).expect("the example exists");
        let p = crate::lower::compile_str(path, &src).expect("it compiles");
        let sys = &p.systems[0];
        let opts = crate::abstraction::BuildOptions::order(0);
        let abs = crate::abstraction::build(sys, &opts).expect("A_0 builds");
        let spec = &p.specs[0];
        let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
        let task = Task {
            spec,
            semantics: Semantics::Game,
            grid: Some(4),
            dfa: synthesis::spec_dfa(&spec.body, &props).expect("its DFA"),
        };
        let n = abs.cells.len();
        let slots: Vec<usize> = (0..n).collect();
        let full = cache(Some(4), n, &[]);
        let read = class_view(&abs, &slots, &task, Cached::Shared(&full)).expect("all cached");
        assert_eq!(read.map(|c| c.len()), Some(n));
        let other = cache(Some(2), n, &[]);
        let none = class_view(&abs, &slots, &task, Cached::Shared(&other)).expect("no cache");
        assert!(none.is_none());
        let mut short = cache(Some(4), n, &[n - 1]);
        let err = class_view(&abs, &slots, &task, Cached::Owned(&mut short))
            .expect_err("the last cell is missing");
        assert!(
            matches!(&err, RefineError::ClassesMissing { cell, .. } if *cell == abs.cells[n - 1].name),
            "{err}"
        );
        let code = miette::Diagnostic::code(&err).map(|c| c.to_string());
        assert_eq!(code.as_deref(), Some("pwac::refine::classes_missing"));
    }
}
