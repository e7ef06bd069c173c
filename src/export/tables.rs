//! A controller document flattened into the tables an exported controller reads: the cells'
//! rows, the entries of each cell with the input each applies, and — for `game` — the DFA's
//! step on each cell's letter, decided here once per (letter, state) by the rule of
//! `pwac simulate`'s replay (exactly one edge whose guard holds, else no step).
//!
//! The numbering is the replay's: cells in the order of the file's `cells` (sorted by name),
//! the entries of a cell by `q`, so an exported controller picks the same cell and entry as
//! `pwac simulate --controller` on the same file.

use super::ExportError;
use crate::document::{
    CellDoc, ControllerDoc, FingerprintDoc, StateRef, SystemDoc, SEMANTICS_GAME, SEMANTICS_PAPER,
};
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

/// Slack of "x lies in this cell", `a·x <= b + LOCATE_TOL` on every row: the files' one rule,
/// [`crate::document::controller::CELL_TOL`], which `simulate`'s replay uses too.
pub const LOCATE_TOL: f64 = crate::document::controller::CELL_TOL;

/// How the controller reads its memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Semantics {
    /// The product game: the DFA state is stepped on the letter of the cell of each state.
    Game,
    /// The paper's K_M: a cell's entry of least `q`, no DFA step.
    Paper,
}

impl Semantics {
    /// Its name in the controller file (spelled in `document`, as `model::Semantics` reads
    /// it: `export` may import nothing but `document`).
    pub fn name(self) -> &'static str {
        match self {
            Semantics::Game => SEMANTICS_GAME,
            Semantics::Paper => SEMANTICS_PAPER,
        }
    }

    /// The semantics of a name, if it is one.
    pub fn from_name(s: &str) -> Option<Semantics> {
        [Semantics::Game, Semantics::Paper]
            .into_iter()
            .find(|m| m.name() == s)
    }
}

/// A cell of the controller: `{x : A x <= b}`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Its stable name (the file's).
    pub name: String,
    /// Its rows' normals.
    pub a: Vec<Vec<f64>>,
    /// Its right-hand sides.
    pub b: Vec<f64>,
    /// Its letter: an index into [`Tables::letters`].
    pub letter: usize,
    /// Its entries: a range of [`Tables::entries`], by increasing `q`.
    pub entries: Range<usize>,
}

/// A winning product state `(cell, q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The automaton state.
    pub q: usize,
    /// Steps to acceptance (0: the goal is met).
    pub rank: usize,
    /// The input applied (the file's `u`); empty at rank 0.
    pub u: Vec<f64>,
}

/// The tables of a controller (see the module's doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Tables {
    /// The system's name.
    pub system: String,
    /// The spec's name.
    pub spec: String,
    /// The spec's formula, as the file gives it.
    pub formula: Option<String>,
    /// How the memory is read.
    pub semantics: Semantics,
    /// The coordinates of x.
    pub state_variables: Vec<String>,
    /// The coordinates of u.
    pub input_variables: Vec<String>,
    /// The cells, in the file's order.
    pub cells: Vec<Cell>,
    /// The entries, by `(cell, q)`.
    pub entries: Vec<Entry>,
    /// The distinct label sets of the cells (sorted).
    pub letters: Vec<Vec<String>>,
    /// `game`: the DFA's state after `q` on letter `l`, `next[l][q]` (`None`: no unique edge).
    pub next: Vec<Vec<Option<usize>>>,
    /// The DFA's states.
    pub n_states: usize,
    /// The DFA's initial state (`None`: it has none, and nothing is ever located in `game`).
    pub initial: Option<usize>,
    /// The fingerprints the file carries.
    pub fingerprint: Option<FingerprintDoc>,
}

/// An edge's guard: conjunctions of `(proposition, polarity)`.
type Guard = Vec<Vec<(String, bool)>>;

impl Tables {
    /// Flattens and checks a controller document.
    pub fn from_doc(doc: &ControllerDoc) -> Result<Tables, ExportError> {
        let spec = doc.spec.clone();
        let bad = |reason: String| ExportError::Malformed {
            spec: spec.clone(),
            reason,
        };
        let missing = |part: &str| ExportError::NotSelfContained {
            spec: spec.clone(),
            part: part.to_string(),
        };
        let semantics = Semantics::from_name(&doc.semantics).ok_or_else(|| {
            bad(format!(
                "`semantics` is `{}`, not `{SEMANTICS_GAME}` or `{SEMANTICS_PAPER}`",
                doc.semantics
            ))
        })?;
        if let Some(acceptance) = &doc.acceptance {
            return Err(ExportError::UnsupportedAcceptance {
                spec: spec.clone(),
                acceptance: acceptance.clone(),
            });
        }
        let model = doc.model.as_ref().ok_or_else(|| missing("model"))?;
        if let Some(d) = &model.discrete_input {
            return Err(ExportError::UnsupportedSwitch {
                spec: spec.clone(),
                input: d.name.clone(),
            });
        }
        let own = doc.cells.as_ref().ok_or_else(|| missing("cells"))?;
        let m = model.input_variables.len();
        let (mut cells, letters) = cells_of(own, model, &bad)?;
        let entries = entries_of(doc, &mut cells, m, &bad)?;
        let aut = &doc.automaton;
        let n_states = aut.states.len();
        let in_range = |q: usize| q < n_states;
        if semantics == Semantics::Game {
            if let Some(e) = entries.iter().find(|e| !in_range(e.q)) {
                return Err(bad(format!(
                    "an entry is at q = {}, the automaton has {n_states} states",
                    e.q
                )));
            }
            if aut
                .transitions
                .iter()
                .any(|t| !in_range(t.from) || !in_range(t.to))
                || aut.initial.first().is_some_and(|&q| !in_range(q))
            {
                return Err(bad(format!(
                    "an edge or the initial state of the automaton is not among its {n_states} states"
                )));
            }
        }
        let edges: Vec<(usize, usize, Guard)> = aut
            .transitions
            .iter()
            .map(|t| (t.from, t.to, guard_of(&t.guard)))
            .collect();
        let next = letters
            .iter()
            .map(|l| (0..n_states).map(|q| dfa_step(&edges, q, l)).collect())
            .collect();
        Ok(Tables {
            system: doc.system.clone(),
            spec: doc.spec.clone(),
            formula: doc.formula.clone(),
            semantics,
            state_variables: model.state_variables.clone(),
            input_variables: model.input_variables.clone(),
            cells,
            entries,
            letters,
            next,
            n_states,
            initial: aut.initial.first().copied(),
            fingerprint: doc.fingerprint.clone(),
        })
    }

    /// The rows of all cells.
    pub fn n_rows(&self) -> usize {
        self.cells.iter().map(|c| c.b.len()).sum()
    }
}

/// The cells of the document, each with its letter (an index into the sorted label sets,
/// which are returned too).
fn cells_of(
    own: &[CellDoc],
    model: &SystemDoc,
    bad: &dyn Fn(String) -> ExportError,
) -> Result<(Vec<Cell>, Vec<Vec<String>>), ExportError> {
    let n = model.state_variables.len();
    let mut cells = Vec::with_capacity(own.len());
    for c in own {
        if !model.modes.iter().any(|md| md.name == c.mode) {
            return Err(bad(format!(
                "the cell `{}` has mode `{}`, which the model does not have",
                c.name, c.mode
            )));
        }
        if c.a.len() != c.b.len() || c.a.iter().any(|r| r.len() != n) {
            return Err(bad(format!(
                "the rows of the cell `{}` are not {} by {n} with {} right-hand sides",
                c.name,
                c.b.len(),
                c.b.len()
            )));
        }
        let a: Vec<Vec<f64>> =
            c.a.iter()
                .map(|r| r.iter().map(|x| x.0).collect())
                .collect();
        let b: Vec<f64> = c.b.iter().map(|x| x.0).collect();
        if a.iter().flatten().chain(&b).any(|v| !v.is_finite()) {
            return Err(bad(format!("the cell `{}` has a non-finite row", c.name)));
        }
        cells.push(Cell {
            name: c.name.clone(),
            a,
            b,
            letter: 0,
            entries: 0..0,
        });
    }
    // A letter is a cell's set of labels; numbered in sorted order, so the tables do not
    // depend on which cell came first.
    let key = |c: &CellDoc| c.labels.iter().cloned().collect::<BTreeSet<String>>();
    let letters: Vec<BTreeSet<String>> = own
        .iter()
        .map(key)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    for (cell, c) in cells.iter_mut().zip(own) {
        // Always found: the letters are the cells' own keys.
        cell.letter = letters.binary_search(&key(c)).unwrap_or(0);
    }
    let letters = letters
        .into_iter()
        .map(|l| l.into_iter().collect())
        .collect();
    Ok((cells, letters))
}

/// The entries of the document by `(cell, q)` (a repeated pair keeps its last entry, as the
/// replay's map does), each cell given its range.
fn entries_of(
    doc: &ControllerDoc,
    cells: &mut [Cell],
    m: usize,
    bad: &dyn Fn(String) -> ExportError,
) -> Result<Vec<Entry>, ExportError> {
    let by_name: BTreeMap<&str, usize> = cells
        .iter()
        .enumerate()
        .map(|(i, c)| (c.name.as_str(), i))
        .collect();
    let mut map: BTreeMap<(usize, usize), Entry> = BTreeMap::new();
    for e in &doc.entries {
        let name = match &e.state {
            StateRef::Name(name) => name.clone(),
            StateRef::Index(i) => {
                return Err(bad(format!(
                    "an entry numbers its state ({i}) instead of naming it"
                )))
            }
        };
        let cell = *by_name.get(name.as_str()).ok_or_else(|| {
            bad(format!(
                "an entry names the state `{name}`, which is not among the cells"
            ))
        })?;
        let u: Vec<f64> = match &e.u {
            Some(u) if u.len() != m => {
                return Err(bad(format!(
                "the entry of `{name}` applies an input of {} entries, the system has {m} inputs",
                u.len()
            )))
            }
            Some(u) if e.rank > 0 => u.iter().map(|x| x.0).collect(),
            // At rank 0 nothing is applied: the goal is met.
            _ if e.rank == 0 => Vec::new(),
            _ => {
                return Err(ExportError::NoInput {
                    state: name,
                    q: e.q,
                    rank: e.rank,
                })
            }
        };
        if u.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "the entry of `{name}` applies a non-finite input"
            )));
        }
        map.insert(
            (cell, e.q),
            Entry {
                q: e.q,
                rank: e.rank,
                u,
            },
        );
    }
    let mut entries = Vec::with_capacity(map.len());
    for (i, c) in cells.iter_mut().enumerate() {
        let start = entries.len();
        entries.extend(map.range((i, 0)..=(i, usize::MAX)).map(|(_, e)| e.clone()));
        c.entries = start..entries.len();
    }
    Ok(entries)
}

/// A guard's literals `"p"` / `"!p"` as `(p, polarity)`.
fn guard_of(guard: &[Vec<String>]) -> Guard {
    guard
        .iter()
        .map(|conj| {
            conj.iter()
                .map(|l| match l.strip_prefix('!') {
                    Some(p) => (p.to_string(), false),
                    None => (l.clone(), true),
                })
                .collect()
        })
        .collect()
}

/// The DFA's successor of `q` on a cell with `labels`: the target of the one edge from `q`
/// whose guard holds, `None` when no edge or several do (the replay's `dfa_step`).
fn dfa_step(edges: &[(usize, usize, Guard)], q: usize, labels: &[String]) -> Option<usize> {
    let holds = |g: &Guard| {
        g.iter()
            .any(|conj| conj.iter().all(|(p, pos)| labels.contains(p) == *pos))
    };
    let mut succ = edges
        .iter()
        .filter(|(from, _, g)| *from == q && holds(g))
        .map(|(_, to, _)| *to);
    match (succ.next(), succ.next()) {
        (Some(t), None) => Some(t),
        _ => None,
    }
}
