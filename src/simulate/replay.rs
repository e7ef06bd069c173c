//! A controller as `pwac compile` writes it, read back from its document
//! ([`crate::document::ControllerDoc`]) against the model: the cells, the winning entries and
//! the DFA's edges, and the point location of the closed loop on them. The controller file
//! holds its cells; a file written before it did is read with its abstraction
//! (`*.abstraction.json`).
//!
//! A controller built in memory goes through the same document
//! ([`Replay::from_controller`]), so a simulation always reads what `compile` writes.

use crate::abstraction::Abstraction;
use crate::document::{AbstractionDoc, ControllerDoc, InputSetDoc, Num, StateRef};
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, PolytopeError};
use crate::synthesis::Controller;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

/// Slack for "x lies in this cell" on cells read from a file: the files' one rule,
/// [`crate::document::controller::CELL_TOL`].
pub const REPLAY_TOL: f64 = crate::document::controller::CELL_TOL;

/// A cell of the abstraction, as read from its JSON.
#[derive(Debug, Clone)]
pub struct ReplayCell {
    /// Its name in the abstraction (its position, in files of version 1).
    pub name: String,
    /// Its polytope.
    pub poly: Polytope,
    /// Its mode's index in the model.
    pub mode: usize,
    /// Per value of the discrete input, the mode that applies in it (empty without one).
    pub modes: Vec<usize>,
    /// The names of the regions that contain it.
    pub labels: Vec<String>,
}

/// An entry of the controller, as read from its JSON.
#[derive(Debug, Clone)]
pub struct ReplayEntry {
    /// Its rank.
    pub rank: usize,
    /// The allowed input polytopes.
    pub inputs: Vec<Polytope>,
    /// The input applied (the file's `u`; files without one apply the Chebyshev centre of
    /// the first of `inputs`, the same rule).
    pub u: Option<Vec<f64>>,
    /// The mode the entry's value of the discrete input applies in its cell (`None`: the
    /// cell's one mode).
    pub mode: Option<usize>,
}

/// One DFA edge: a disjunction of conjunctions of literals (`"p"` / `"!p"`).
#[derive(Debug, Clone)]
struct ReplayEdge {
    from: usize,
    to: usize,
    guard: Vec<Vec<(String, bool)>>,
}

/// A controller with its abstraction, as `compile` wrote them.
#[derive(Debug, Clone)]
pub struct Replay {
    /// `paper` or `game`.
    pub semantics: Semantics,
    /// The spec's name.
    pub spec: String,
    /// The order M (`None` for a refined cover, which has rounds, not an order).
    pub order: Option<usize>,
    /// Coverage as a fraction of vol X.
    pub coverage: f64,
    /// The cells, by id.
    pub cells: Vec<ReplayCell>,
    /// Entries by `(cell, q)`.
    pub entries: BTreeMap<(usize, usize), ReplayEntry>,
    /// The DFA's initial state (`game`).
    initial: Option<usize>,
    /// The DFA's edges (`game`).
    edges: Vec<ReplayEdge>,
}

/// A polytope document as a polytope of dimension `dim`.
fn polytope_of(a: &[Vec<Num>], b: &[Num], dim: usize, what: &str) -> Result<Polytope, String> {
    let a: Vec<Vec<f64>> = a.iter().map(|r| r.iter().map(|x| x.0).collect()).collect();
    rows_polytope(&a, &b.iter().map(|x| x.0).collect::<Vec<_>>(), dim, what)
}

/// A set of inputs read from a file: its box (one interval per input) or its rows.
fn input_set_of(set: &InputSetDoc, dim: usize) -> Result<Polytope, String> {
    let what = "an input set";
    if let InputSetDoc::Box(bx) = set {
        if bx.intervals.len() != dim {
            return Err(format!(
                "{what}: a box of {} intervals, the system has {dim} inputs",
                bx.intervals.len()
            ));
        }
    }
    let (a, b) = set.rows();
    rows_polytope(&a, &b, dim, what)
}

fn rows_polytope(a: &[Vec<f64>], b: &[f64], dim: usize, what: &str) -> Result<Polytope, String> {
    if a.len() != b.len() {
        return Err(format!("{what}: `A` and `b` have different lengths"));
    }
    let mut m = DMatrix::zeros(a.len(), dim);
    for (i, r) in a.iter().enumerate() {
        if r.len() != dim {
            return Err(format!(
                "{what}: a row of `A` has {} entries, the system has dimension {dim}",
                r.len()
            ));
        }
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = *x;
        }
    }
    Polytope::new(m, DVector::from_column_slice(b)).map_err(|e| format!("{what}: {e}"))
}

/// Why a controller built in memory cannot be replayed.
#[derive(Debug, Clone, PartialEq)]
pub enum FromControllerError {
    /// The abstraction's JSON could not be made.
    Emit(PolytopeError),
    /// The document does not fit the model (a bug: it was made from this very model).
    Replay(String),
}

/// A cell as the replay reads it, from the controller's `cells` or the abstraction's
/// `states` (`None`: the remainder, which is no cell).
fn cell_of(
    sys: &System,
    name: String,
    mode: Option<&str>,
    labels: &[String],
    rows: Option<(&[Vec<Num>], &[Num])>,
) -> Result<Option<ReplayCell>, String> {
    let (Some(mode_name), Some((a, b))) = (mode, rows) else {
        return Ok(None);
    };
    let w = format!("the cell `{name}`");
    let mode = sys
        .modes
        .iter()
        .position(|md| md.name == mode_name)
        .ok_or_else(|| {
            format!(
                "{w} has mode `{mode_name}`, which `{}` does not have",
                sys.name
            )
        })?;
    Ok(Some(ReplayCell {
        poly: polytope_of(a, b, sys.state_vars.len(), &w)?,
        name,
        mode,
        modes: Vec::new(),
        labels: labels.to_vec(),
    }))
}

/// The indices of the modes a controller's cell names per value of the discrete input.
fn modes_of(sys: &System, cell: &str, names: &[String]) -> Result<Vec<usize>, String> {
    let values = sys.switch.as_ref().map_or(0, |s| s.values.len());
    if names.len() != values {
        return Err(format!(
            "the cell `{cell}` names {} modes, one per value of the discrete input, and `{}` has {values} values",
            names.len(),
            sys.name
        ));
    }
    names
        .iter()
        .map(|n| {
            sys.modes
                .iter()
                .position(|md| md.name == *n)
                .ok_or_else(|| {
                    format!(
                        "the cell `{cell}` has mode `{n}`, which `{}` does not have",
                        sys.name
                    )
                })
        })
        .collect()
}

impl Replay {
    /// The controller built in memory, turned into the document `compile` writes and read
    /// back (so that a simulation of a built controller and of its file agree).
    pub fn from_controller(
        sys: &System,
        abs: &Abstraction,
        c: &Controller,
    ) -> Result<Replay, FromControllerError> {
        let doc = crate::emit::controller::controller_doc(c, sys, abs, None);
        Replay::from_doc(sys, &doc, None).map_err(FromControllerError::Replay)
    }

    /// Reads a controller against the model's system: its cells from its own `cells`, or,
    /// for a file written before controllers held their cells, from its abstraction `abs`.
    pub fn from_doc(
        sys: &System,
        controller: &ControllerDoc,
        abs: Option<&AbstractionDoc>,
    ) -> Result<Replay, String> {
        let semantics = match controller.semantics.as_str() {
            "paper" => Semantics::Paper,
            "game" => Semantics::Game,
            _ => return Err("the controller's `semantics` is neither `paper` nor `game`".into()),
        };
        let order = controller.order;
        let m = sys.input_vars.len();
        let mut cells = Vec::new();
        // The cell each state of a version-1 abstraction became (`None` for the remainder),
        // for files that number their states.
        let mut cell_at: Vec<Option<usize>> = Vec::new();
        match (&controller.cells, abs) {
            (Some(own), _) => {
                for c in own {
                    let rows = Some((c.a.as_slice(), c.b.as_slice()));
                    if let Some(mut cell) =
                        cell_of(sys, c.name.clone(), Some(&c.mode), &c.labels, rows)?
                    {
                        if let Some(names) = &c.modes {
                            cell.modes = modes_of(sys, &c.name, names)?;
                        }
                        cells.push(cell);
                    }
                }
            }
            (None, Some(abs)) => {
                // Both of one order, or both refined (`null`): else they are of different runs.
                if abs.order != order {
                    let say = |m: Option<usize>| {
                        m.map_or("refined".to_string(), |m| format!("of order {m}"))
                    };
                    return Err(format!(
                        "the abstraction is {}, the controller {}: they are not from the same run",
                        say(abs.order),
                        say(order)
                    ));
                }
                for (i, st) in abs.states.iter().enumerate() {
                    // Version 2 files name their states; version 1 files number them.
                    let name = st.name.clone().unwrap_or_else(|| i.to_string());
                    let rows = st.a.as_deref().zip(st.b.as_deref());
                    let cell = cell_of(sys, name, st.mode.as_deref(), &st.labels, rows)?;
                    cell_at.push(cell.as_ref().map(|_| cells.len()));
                    cells.extend(cell);
                }
            }
            (None, None) => {
                return Err(
                    "the controller holds no cells, and no abstraction file was given".into(),
                )
            }
        }
        let by_name: BTreeMap<&str, usize> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.as_str(), i))
            .collect();
        let mut entries = BTreeMap::new();
        for e in &controller.entries {
            let w = "an entry of the controller";
            let state = match &e.state {
                StateRef::Name(name) => by_name.get(name.as_str()).copied().ok_or_else(|| {
                    format!("{w} names the state `{name}`, which is not among the cells")
                })?,
                StateRef::Index(i) => cell_at.get(*i).copied().flatten().ok_or_else(|| {
                    format!("{w} names the state {i}, which is not a cell of the abstraction")
                })?,
            };
            let inputs = e
                .inputs
                .iter()
                .map(|p| input_set_of(p, m))
                .collect::<Result<_, _>>()?;
            let u = match &e.u {
                Some(u) if u.len() != m => {
                    return Err(format!(
                        "{w} applies an input of {} entries, the system has {m} inputs",
                        u.len()
                    ))
                }
                u => u.as_ref().map(|u| u.iter().map(|x| x.0).collect()),
            };
            let mode = match (&e.choice, &sys.switch) {
                (None, _) => None,
                (Some(v), Some(sw)) => {
                    let at = sw.values.iter().position(|x| x == v);
                    let mode = at.and_then(|i| cells[state].modes.get(i).copied());
                    Some(mode.ok_or_else(|| {
                        format!(
                            "{w} chooses `{}` = `{v}`, which its cell has no mode for",
                            sw.name
                        )
                    })?)
                }
                (Some(v), None) => {
                    return Err(format!(
                        "{w} chooses the value `{v}`, and `{}` has no discrete input",
                        sys.name
                    ))
                }
            };
            entries.insert(
                (state, e.q),
                ReplayEntry {
                    rank: e.rank,
                    inputs,
                    u,
                    mode,
                },
            );
        }
        let aut = &controller.automaton;
        let edges = aut
            .transitions
            .iter()
            .map(|t| ReplayEdge {
                from: t.from,
                to: t.to,
                guard: t
                    .guard
                    .iter()
                    .map(|conj| {
                        conj.iter()
                            .map(|l| match l.strip_prefix('!') {
                                Some(p) => (p.to_string(), false),
                                None => (l.to_string(), true),
                            })
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        Ok(Replay {
            semantics,
            spec: controller.spec.clone(),
            order,
            coverage: controller.coverage.0,
            cells,
            entries,
            initial: aut.initial.first().copied(),
            edges,
        })
    }

    /// The DFA's successor of `q` on the letter of `cell` (its labels), if unique.
    fn dfa_step(&self, q: usize, cell: usize) -> Option<usize> {
        let labels = &self.cells[cell].labels;
        let holds = |g: &Vec<Vec<(String, bool)>>| {
            g.iter()
                .any(|conj| conj.iter().all(|(p, pos)| labels.contains(p) == *pos))
        };
        let succ: Vec<usize> = self
            .edges
            .iter()
            .filter(|e| e.from == q && holds(&e.guard))
            .map(|e| e.to)
            .collect();
        match succ.as_slice() {
            [t] => Some(*t),
            _ => None,
        }
    }

    /// The cell and entry for `x`: among the cells that contain it, the winning entry of least
    /// rank; for `game` the DFA state is `δ(q0, L(cell))` at time 0 and `δ(q, L(cell))` after.
    pub fn locate(&self, x: &[f64], prev_q: Option<usize>) -> Option<(usize, usize, &ReplayEntry)> {
        let mut best: Option<(usize, usize, &ReplayEntry)> = None;
        for (id, c) in self.cells.iter().enumerate() {
            if !c.poly.contains_point(x, REPLAY_TOL) {
                continue;
            }
            let found = match self.semantics {
                Semantics::Paper => self
                    .entries
                    .range((id, 0)..=(id, usize::MAX))
                    .next()
                    .map(|(&(_, q), e)| (q, e)),
                Semantics::Game => {
                    let q = self.dfa_step(prev_q.or(self.initial)?, id)?;
                    self.entries.get(&(id, q)).map(|e| (q, e))
                }
            };
            if let Some((q, e)) = found {
                if best.is_none_or(|b| e.rank < b.2.rank) {
                    best = Some((id, q, e));
                }
            }
        }
        best
    }

    /// The controller's picture. The JSON holds winning entries only, so a cell without one
    /// is drawn as losing.
    pub fn picture(&self) -> crate::emit::svg::Picture {
        use crate::emit::svg::{title, PicCell, Picture};
        Picture {
            title: match self.order {
                Some(m) => title(&self.spec, self.semantics, m, self.coverage),
                None => title(&self.spec, self.semantics, 0, self.coverage)
                    .replace("M = 0", &format!("refined, {} cells", self.cells.len())),
            },
            semantics: Some(self.semantics),
            cells: self
                .cells
                .iter()
                .zip(self.initial_ranks())
                .map(|(c, rank)| PicCell {
                    name: c.name.clone(),
                    poly: c.poly.clone(),
                    rank,
                    losing: rank.is_none(),
                })
                .collect(),
            layers: Vec::new(),
            forever: None,
        }
    }

    /// The rank of each cell's initial product state, for the picture (`None`: loses).
    pub fn initial_ranks(&self) -> Vec<Option<usize>> {
        (0..self.cells.len())
            .map(|id| match self.semantics {
                Semantics::Paper => self
                    .entries
                    .range((id, 0)..=(id, usize::MAX))
                    .map(|(_, e)| e.rank)
                    .min(),
                Semantics::Game => self
                    .initial
                    .and_then(|q0| self.dfa_step(q0, id))
                    .and_then(|q| self.entries.get(&(id, q)))
                    .map(|e| e.rank),
            })
            .collect()
    }
}
