//! Controllers (docs/semantics.md, "Controllers"): the paper's K_M for region automata and the
//! game controller on the product of A_M with the minimal DFA.
//!
//! Both read an [`Abstraction`] (cells with their mode, labels, exits; transitions with their
//! input sets V) and produce a [`Controller`]: per winning state the input polytopes it may
//! apply and the successor states those inputs can lead to. The maths of each semantics is
//! stated once, at [`paper::synthesize`] and [`game::synthesize`]; the input classes they share
//! (label components, input grids) are in [`classes`].
//!
//! Decisions (documented in `docs/controllers.md`):
//! - "V ∩ V' ≠ ∅" between input sets is decided by full-dimensionality ([`Overlap::FullDim`],
//!   docs/semantics.md); the closed-set reading ([`Overlap::Closed`]) is available for comparison.
//! - Inputs that can take a state out of X (the cell's `exits`) are nodes of the label graph
//!   whose target, "outside X", lies in no `Post_q` and wins no game: a component or class
//!   that meets an exit set in volume is never allowed.
//! - The remainder state (no geometry) lies in no region: it is never inside `X^q`, never in
//!   `Post_q`, and never winning.

mod box_classes;
pub mod classes;
pub mod closed_loop;
pub mod game;
mod grid;
pub mod omega_game;
pub mod paper;
mod sampled;
pub use sampled::CoverageSampler;
mod uclip;
pub mod validate;

use crate::abstraction::Abstraction;
use crate::ltl::{Automaton, Letter};
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, PolytopeError, VPoly};
use std::sync::Arc;

pub use classes::{InputClass, Overlap};
pub use validate::{semantics_of, validate, SpecError};

/// The proposition list of a spec's automaton (bit `i` of a letter is entry `i`): its system's
/// regions in declaration order, or, when the spec uses a region past the first
/// [`crate::ltl::MAX_PROPOSITIONS`] (a letter's bits), only the regions it uses, still in
/// declaration order. So any region of a system can appear in a spec, and a spec over the
/// first 64 keeps the numbering (and the outputs) it always had.
pub fn spec_propositions(system: &System, body: &crate::model::SpecBody) -> Vec<String> {
    let all: Vec<String> = system.regions.iter().map(|r| r.name.clone()).collect();
    let used = crate::ltl::body_propositions(body);
    let max = crate::ltl::MAX_PROPOSITIONS;
    if used
        .iter()
        .all(|p| all.iter().position(|q| q == p).is_some_and(|i| i < max))
    {
        return all;
    }
    all.into_iter().filter(|r| used.contains(r)).collect()
}

/// The cells' labels (indices into the system's regions) as indices into `props` (a
/// [`spec_propositions`] list): the identity for the full list, the regions outside it
/// dropped otherwise.
pub fn labels_over(system: &System, props: &[String], labels: Vec<Vec<usize>>) -> Vec<Vec<usize>> {
    if props.len() == system.regions.len() {
        return labels;
    }
    let pos: Vec<Option<usize>> = system
        .regions
        .iter()
        .map(|r| props.iter().position(|p| p == &r.name))
        .collect();
    labels
        .into_iter()
        .map(|l| {
            l.iter()
                .filter_map(|&r| pos.get(r).copied().flatten())
                .collect()
        })
        .collect()
}

/// The DFA of a spec over a given proposition list (for a system, its region names in
/// declaration order): the good-prefix DFA of the formula, or of the region automaton.
pub fn spec_dfa(
    body: &crate::model::SpecBody,
    props: &[String],
) -> std::result::Result<Automaton, crate::ltl::LtlError> {
    match body {
        crate::model::SpecBody::Ltl(f) => crate::ltl::formula_dfa(f, props),
        crate::model::SpecBody::Runs(runs) => crate::ltl::runs_dfa_with_props(runs, props),
    }
}

/// Errors of synthesis; values, never panics.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum SynthesisError {
    /// A polytope operation failed.
    #[error("polytope operation failed during synthesis: {0}")]
    #[diagnostic(code(pwac::synthesis::polytope))]
    Polytope(#[from] PolytopeError),
    /// The automaton names a proposition that is not a region of the system.
    #[error("the spec `{spec}` uses `{name}`, which is not a region of the system")]
    #[diagnostic(
        code(pwac::synthesis::unknown_proposition),
        help("declare `region {name} = {{ … }};` in the system, or fix the spec")
    )]
    UnknownProposition {
        /// The spec.
        spec: String,
        /// The proposition.
        name: String,
    },
    /// `paper` semantics needs a region automaton.
    #[error("the spec `{spec}` is an LTL formula; `paper` semantics needs a region automaton")]
    #[diagnostic(
        code(pwac::synthesis::paper_needs_runs),
        help("write the spec as `runs {{ … }}`, or use `--semantics game`")
    )]
    PaperNeedsRuns {
        /// The spec.
        spec: String,
    },
    /// A part of synthesis that does not handle a discrete input chosen by the controller.
    #[error("system `{system}` has a discrete input; {what} does not support one yet")]
    #[diagnostic(
        code(pwac::synthesis::switch_unsupported),
        help("compile it on a uniform A_M (`--order M`) with `game` semantics and label-component input classes (no `--inputs-grid`, no `--refine`)")
    )]
    SwitchUnsupported {
        /// The system.
        system: String,
        /// What refuses it (`spec-guided refinement`, `an input grid`, `paper semantics`).
        what: String,
    },
    /// `inputs grid 0`.
    #[error("an input grid needs at least one cell per axis, found `{0}`")]
    #[diagnostic(
        code(pwac::synthesis::empty_grid),
        help("use `--inputs-grid 1` or more")
    )]
    EmptyGrid(usize),
    /// The automaton is not a complete DFA.
    #[error("the automaton of the spec `{spec}` is not a complete deterministic automaton")]
    #[diagnostic(
        code(pwac::synthesis::not_a_dfa),
        help("this is a bug in the automaton construction; please report it")
    )]
    NotADfa {
        /// The spec.
        spec: String,
    },
    /// An input grid asked for a spec under the paper's semantics, which has no use for it.
    #[error("input grids apply to `game` semantics only; `{spec}` uses K_M's label components")]
    #[diagnostic(
        code(pwac::synthesis::grid_ignored),
        severity(Warning),
        help("the grid is ignored for this spec; use `--semantics game` to synthesise over it")
    )]
    GridIgnored {
        /// The spec.
        spec: String,
    },
    /// `--require-realizable` and some spec has no controller.
    #[error("{count} spec(s) unrealizable: {specs} (`--require-realizable`)")]
    #[diagnostic(
        code(pwac::synthesis::unrealizable),
        help(
            "a finer abstraction (a higher `--order`, a smaller `--precision`) or finer inputs \
             (`--inputs-grid`) may win; without `--require-realizable` the losing controllers \
             are written"
        )
    )]
    Unrealizable {
        /// How many specs lose.
        count: usize,
        /// Their names, comma-separated.
        specs: String,
    },
}

/// Result alias of synthesis.
pub type Result<T> = std::result::Result<T, SynthesisError>;

/// One winning state of a controller and what it may do there.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The A_M state (cell id).
    pub state: usize,
    /// The automaton state (the controller's memory; for `paper`, the region-automaton state).
    pub q: usize,
    /// Steps to acceptance (`game`); `1` for `paper` (K_M guarantees the next step only).
    pub rank: usize,
    /// The allowed inputs: any point of any of these polytopes (empty when `rank == 0`:
    /// the spec is already met). Shared with the classes and transitions they come from.
    pub inputs: Vec<Arc<Polytope>>,
    /// The product states `(state, q)` those inputs can lead to, sorted.
    pub successors: Vec<(usize, usize)>,
    /// The value of the discrete input to apply with them (`None` without one): the value
    /// of the first winning class; the inputs are those of its winning classes only.
    pub choice: Option<usize>,
}

/// A synthesised controller, ready to be written out (docs/formats.md).
#[derive(Debug, Clone)]
pub struct Controller {
    /// Which semantics built it.
    pub semantics: Semantics,
    /// The acceptance of its game: `Reach` for co-safe specs (and `paper`), else the class
    /// beyond co-safe ([`omega_game`]).
    pub acceptance: crate::ltl::omega::Acceptance,
    /// The spec's name.
    pub spec: String,
    /// The order M of the abstraction.
    pub order: usize,
    /// `inputs grid K`, if the classes were a grid.
    pub inputs_grid: Option<usize>,
    /// vol(∪ cells from which the spec is enforced) / vol(X), in `[0, 1]`.
    pub coverage: f64,
    /// Exact, or estimated by sampling (state dimensions above [`MAX_EXACT_COVERAGE_DIM`]).
    pub coverage_method: CoverageMethod,
    /// Some initial cell wins.
    pub realizable: bool,
    /// The automaton the controller reads (DFA for `game`, the region automaton for `paper`).
    pub automaton: Automaton,
    /// Winning states, sorted by `(state, q)`.
    pub entries: Vec<Entry>,
    /// Per cell: the rank of its initial product state when it wins (`paper`: `Some(1)` iff
    /// K_M is non-empty there), for pictures.
    pub initial_rank: Vec<Option<usize>>,
    /// Cells that could start a run of the spec but lose (sorted).
    pub losing_initial: Vec<usize>,
    /// Cells where the controller could act but has nothing to offer (sorted; `paper`: the
    /// cells inside `X^q` with K_M = ∅; `game`: the losing initial cells), for pictures.
    pub losing: Vec<usize>,
}

impl Controller {
    /// The entry of `(state, q)`, if it wins.
    pub fn entry(&self, state: usize, q: usize) -> Option<&Entry> {
        self.entries
            .binary_search_by(|e| (e.state, e.q).cmp(&(state, q)))
            .ok()
            .map(|i| &self.entries[i])
    }

    /// The largest rank of a winning entry (the bound on the steps to acceptance).
    pub fn max_rank(&self) -> usize {
        self.entries.iter().map(|e| e.rank).max().unwrap_or(0)
    }
}

/// The letter of a cell over the automaton's propositions: bit `i` set iff the cell lies in
/// the region named `propositions[i]`. The remainder state (no cell) reads the empty letter.
pub fn cell_letters(
    system: &System,
    abs: &Abstraction,
    automaton: &Automaton,
    spec: &str,
) -> Result<Vec<Letter>> {
    let bits = region_bits(system, automaton, spec)?;
    let mut letters: Vec<Letter> = abs
        .cells
        .iter()
        .map(|c| letter_of(&bits, &c.labels))
        .collect();
    if abs.remainder.is_some() {
        letters.push(0);
    }
    Ok(letters)
}

/// Per region of the system, the bit of its proposition in the automaton's letters (`None`:
/// the automaton does not read it); an error names a proposition that is no region.
pub fn region_bits(
    system: &System,
    automaton: &Automaton,
    spec: &str,
) -> Result<Vec<Option<usize>>> {
    let mut bit_of_region: Vec<Option<usize>> = vec![None; system.regions.len()];
    for (i, p) in automaton.propositions.iter().enumerate() {
        match system.regions.iter().position(|r| &r.name == p) {
            Some(r) => bit_of_region[r] = Some(i),
            None => {
                return Err(SynthesisError::UnknownProposition {
                    spec: spec.to_string(),
                    name: p.clone(),
                })
            }
        }
    }
    Ok(bit_of_region)
}

/// The letter of a cell lying in the regions `labels`, with [`region_bits`]'s `bits`.
pub fn letter_of(bits: &[Option<usize>], labels: &[usize]) -> Letter {
    labels
        .iter()
        .filter_map(|&r| bits.get(r).copied().flatten())
        .fold(0, |acc, b| acc | (1u64 << b))
}

/// Checks that a game's automaton is a DFA with one initial state.
pub(crate) fn check_dfa(dfa: &Automaton, spec: &str) -> Result<()> {
    if dfa.kind != crate::ltl::Kind::Dfa || dfa.initial.len() != 1 {
        return Err(SynthesisError::NotADfa {
            spec: spec.to_string(),
        });
    }
    Ok(())
}

/// One step of a complete DFA: the unique successor of `q` on `letter`.
pub fn dfa_step(automaton: &Automaton, q: usize, letter: Letter) -> Option<usize> {
    let succ = automaton.successors(q, letter);
    if succ.len() == 1 {
        Some(succ[0])
    } else {
        None
    }
}

/// How a controller's coverage was computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoverageMethod {
    /// The exact union volume (state dimensions up to [`MAX_EXACT_COVERAGE_DIM`]).
    Exact,
    /// A Monte Carlo estimate from `samples` uniform points of X (fixed seed), with the 95 %
    /// half-width of the estimate.
    Sampled {
        /// Points drawn.
        samples: usize,
        /// `1.96 × sqrt(p (1 - p) / samples)`.
        half_width: f64,
    },
}

/// Largest state dimension whose coverage is computed exactly (the union of overlapping cells
/// is cut into disjoint pieces, which grows quickly with the dimension).
pub const MAX_EXACT_COVERAGE_DIM: usize = 3;

/// Points of X drawn for a sampled coverage (half-width at most 0.7 percentage points).
pub const COVERAGE_SAMPLES: usize = 20_000;

/// Seed of the sampled coverage (fixed, so that outputs are reproducible).
pub const COVERAGE_SEED: u64 = 0x9E37_79B9_7F4A_7C15;

/// Coverage: vol(∪ polys) / vol(X), exact up to [`MAX_EXACT_COVERAGE_DIM`] (the cells overlap,
/// so volumes are never summed), estimated by sampling beyond.
pub fn coverage(system: &System, polys: &[Polytope]) -> Result<(f64, CoverageMethod)> {
    let n = system.x.dim();
    if n > MAX_EXACT_COVERAGE_DIM {
        return CoverageSampler::new(system)?.share(polys);
    }
    if polys.is_empty() {
        return Ok((0.0, CoverageMethod::Exact));
    }
    if n == 3 {
        // The vertex-and-facet engine: every cell is bounded, so its vertices come from its
        // rows, and the union is cut into clipped pieces.
        let scale = system_scale(system)?;
        let x = VPoly::from_bounded_rows(&system.x, scale)?
            .ok_or(crate::polytope::PolytopeError::Empty)?;
        let mut cells: Vec<VPoly> = Vec::with_capacity(polys.len());
        for p in polys {
            if let Some(v) = VPoly::from_bounded_rows(p, scale)? {
                cells.push(v);
            }
        }
        cells.sort_by(|a, b| b.volume().total_cmp(&a.volume()));
        let covered = crate::polytope::union_volume_vrep(&cells)?;
        return Ok((
            (covered / x.volume()).clamp(0.0, 1.0),
            CoverageMethod::Exact,
        ));
    }
    let total = system.x.volume()?;
    if total <= 0.0 {
        return Ok((0.0, CoverageMethod::Exact));
    }
    // Largest first: the union subtracts earlier sets from later ones, and a small cell inside
    // a big one then vanishes at its first subtraction (the result does not depend on the
    // order; only the cost does).
    let mut keyed: Vec<(f64, &Polytope)> = polys
        .iter()
        .map(|p| Ok((p.volume()?, p)))
        .collect::<Result<Vec<_>>>()?;
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0));
    let sorted: Vec<Polytope> = keyed.into_iter().map(|(_, p)| p.clone()).collect();
    let covered = crate::polytope::union_volume(&sorted)?;
    Ok(((covered / total).clamp(0.0, 1.0), CoverageMethod::Exact))
}

/// The system's scale (largest coordinate of X's box, at least 1), as the engine uses it.
fn system_scale(system: &System) -> Result<f64> {
    let x =
        VPoly::from_bounded_rows(&system.x, 1.0)?.ok_or(crate::polytope::PolytopeError::Empty)?;
    let (lo, hi) = x.bbox();
    Ok(crate::polytope::system_scale(&lo, &hi))
}

/// An ordered list of polytopes without exact duplicates (same rows, bit for bit), with
/// constant-time membership: label lists of big cells run into the hundreds, and hashing the
/// bits in place avoids building (and allocating) a key per polytope. It holds shared
/// copies: a class's inputs are the transitions' own (a copy per class was most of the
/// synthesis memory of a large label-class build).
#[derive(Debug, Clone, Default)]
pub struct PolyList {
    /// Hash of a polytope's bits → indices into `list` with that hash.
    seen: std::collections::HashMap<u64, Vec<usize>>,
    list: Vec<Arc<Polytope>>,
}

impl PolyList {
    /// Appends `p` (shared) unless an identical polytope is already in.
    pub fn push(&mut self, p: &Arc<Polytope>) {
        use crate::polytope::shared::{bits_hash, same_bits};
        let slot = self.seen.entry(bits_hash(p)).or_default();
        if slot.iter().any(|&i| same_bits(&self.list[i], p)) {
            return;
        }
        slot.push(self.list.len());
        self.list.push(Arc::clone(p));
    }

    /// The shared polytopes, in insertion order.
    pub fn into_shared(self) -> Vec<Arc<Polytope>> {
        self.list
    }

    /// The polytopes, in insertion order, as copies of their own (or the list's, when no
    /// one else holds them).
    pub fn into_vec(self) -> Vec<Polytope> {
        self.list.into_iter().map(Arc::unwrap_or_clone).collect()
    }
}
