//! A controller with its abstraction as `pwac compile` writes them, read back from their JSON
//! (`*.controller.json`, `*.abstraction.json`) against the model: the cells, the winning
//! entries and the DFA's edges, and the point location of the closed loop on them. Both
//! documents are read by key with serde_json, so fields added to them do not matter.
//!
//! A controller built in memory goes through the same JSON ([`Replay::from_controller`]), so
//! a simulation always reads what `compile` writes.

use crate::abstraction::Abstraction;
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, PolytopeError};
use crate::synthesis::Controller;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::collections::BTreeMap;

/// Slack for "x lies in this cell" on cells read from JSON: their coordinates carry 9
/// significant digits (the emitters' rounding), so a point on a shared face may sit up to
/// about 1e-9 relative outside both neighbours.
pub const REPLAY_TOL: f64 = 1e-7;

/// A cell of the abstraction, as read from its JSON.
#[derive(Debug, Clone)]
pub struct ReplayCell {
    /// Its name in the abstraction (its position, in files of version 1).
    pub name: String,
    /// Its polytope.
    pub poly: Polytope,
    /// Its mode's index in the model.
    pub mode: usize,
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

fn key<'a>(v: &'a Value, k: &str, what: &str) -> Result<&'a Value, String> {
    v.get(k).ok_or_else(|| format!("{what} has no `{k}` field"))
}

fn as_usize(v: &Value, what: &str) -> Result<usize, String> {
    v.as_u64()
        .map(|x| x as usize)
        .ok_or_else(|| format!("{what} is not a whole number"))
}

fn as_f64(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64().ok_or_else(|| format!("{what} is not a number"))
}

fn as_array<'a>(v: &'a Value, what: &str) -> Result<&'a Vec<Value>, String> {
    v.as_array().ok_or_else(|| format!("{what} is not a list"))
}

/// `{"A": [[…]], "b": […]}` as a polytope of dimension `dim`.
fn polytope_of(v: &Value, dim: usize, what: &str) -> Result<Polytope, String> {
    let rows = as_array(key(v, "A", what)?, what)?;
    let b = as_array(key(v, "b", what)?, what)?;
    if rows.len() != b.len() {
        return Err(format!("{what}: `A` and `b` have different lengths"));
    }
    let mut a = DMatrix::zeros(rows.len(), dim);
    for (i, r) in rows.iter().enumerate() {
        let r = as_array(r, what)?;
        if r.len() != dim {
            return Err(format!(
                "{what}: a row of `A` has {} entries, the system has dimension {dim}",
                r.len()
            ));
        }
        for (j, x) in r.iter().enumerate() {
            a[(i, j)] = as_f64(x, what)?;
        }
    }
    let b: Vec<f64> = b
        .iter()
        .map(|x| as_f64(x, what))
        .collect::<Result<_, _>>()?;
    Polytope::new(a, DVector::from_vec(b)).map_err(|e| format!("{what}: {e}"))
}

/// Why a controller built in memory cannot be replayed.
#[derive(Debug, Clone, PartialEq)]
pub enum FromControllerError {
    /// The abstraction's JSON could not be made.
    Emit(PolytopeError),
    /// The JSON does not fit the model (a bug: `compile` wrote it from this very model).
    Replay(String),
}

impl Replay {
    /// The controller built in memory, turned into the JSON `compile` writes and read back
    /// (so that a simulation of a built controller and of its files agree).
    pub fn from_controller(
        sys: &System,
        abs: &Abstraction,
        c: &Controller,
    ) -> Result<Replay, FromControllerError> {
        let cv = crate::emit::controller::controller_value(c, &sys.name, abs);
        let av = crate::emit::abstraction::abstraction_json(
            sys,
            &sys.abstraction.split,
            abs,
            crate::emit::abstraction::AbstractionEmitOptions { timings: false },
        )
        .map_err(FromControllerError::Emit)?;
        Replay::from_json(sys, &cv, &av).map_err(FromControllerError::Replay)
    }

    /// Reads a controller and its abstraction (JSON values) against the model's system.
    pub fn from_json(sys: &System, controller: &Value, abs: &Value) -> Result<Replay, String> {
        let what = "the controller";
        let semantics = match key(controller, "semantics", what)?.as_str() {
            Some("paper") => Semantics::Paper,
            Some("game") => Semantics::Game,
            _ => return Err("the controller's `semantics` is neither `paper` nor `game`".into()),
        };
        let spec = key(controller, "spec", what)?
            .as_str()
            .ok_or("the controller's `spec` is not a string")?
            .to_string();
        // `null` for a refined cover (docs/formats.md).
        let order = match key(controller, "order", what)? {
            Value::Null => None,
            v => Some(as_usize(v, "the controller's `order`")?),
        };
        let coverage = as_f64(
            key(controller, "coverage", what)?,
            "the controller's coverage",
        )?;
        let n = sys.state_vars.len();
        let m = sys.input_vars.len();
        // Both of one order, or both refined (`null`): else they are of different runs.
        let a_order = abs.get("order").and_then(Value::as_u64).map(|m| m as usize);
        if abs.get("order").is_some() && a_order != order {
            let say =
                |m: Option<usize>| m.map_or("refined".to_string(), |m| format!("of order {m}"));
            return Err(format!(
                "the abstraction is {}, the controller {}: they are not from the same run",
                say(a_order),
                say(order)
            ));
        }
        let mut cells = Vec::new();
        // The cell each state of the JSON became (`None` for the remainder), for files that
        // number their states.
        let mut cell_of: Vec<Option<usize>> = Vec::new();
        for (i, c) in as_array(key(abs, "states", "the abstraction")?, "`states`")?
            .iter()
            .enumerate()
        {
            let w = format!("state {i} of the abstraction");
            // The remainder (`X \ ∪X_M`, docs/formats.md) has no mode and no geometry: no
            // state lies in it as a cell, and no entry of a controller is on it.
            if key(c, "mode", &w)?.is_null() && c.get("A").is_some_and(Value::is_null) {
                cell_of.push(None);
                continue;
            }
            cell_of.push(Some(cells.len()));
            let mode_name = key(c, "mode", &w)?.as_str().unwrap_or_default();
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
            let labels = as_array(key(c, "labels", &w)?, &w)?
                .iter()
                .filter_map(|l| l.as_str().map(str::to_string))
                .collect();
            // Version 2 files name their states; version 1 files number them.
            let name = c
                .get("name")
                .and_then(Value::as_str)
                .map_or_else(|| i.to_string(), str::to_string);
            cells.push(ReplayCell {
                name,
                poly: polytope_of(c, n, &w)?,
                mode,
                labels,
            });
        }
        let mut entries = BTreeMap::new();
        for e in as_array(key(controller, "entries", what)?, "`entries`")? {
            let w = "an entry of the controller";
            let state = match key(e, "state", w)? {
                Value::String(name) => cells
                    .iter()
                    .position(|c: &ReplayCell| c.name == *name)
                    .ok_or_else(|| {
                        format!("{w} names the state `{name}`, which the abstraction does not have")
                    })?,
                v => {
                    let i = as_usize(v, w)?;
                    cell_of.get(i).copied().flatten().ok_or_else(|| {
                        format!("{w} names the state {i}, which is not a cell of the abstraction")
                    })?
                }
            };
            let q = as_usize(key(e, "q", w)?, w)?;
            let rank = as_usize(key(e, "rank", w)?, w)?;
            let inputs = as_array(key(e, "inputs", w)?, w)?
                .iter()
                .map(|p| polytope_of(p, m, "an input polytope"))
                .collect::<Result<_, _>>()?;
            entries.insert((state, q), ReplayEntry { rank, inputs });
        }
        let aut = key(controller, "automaton", what)?;
        let initial = aut
            .get("initial")
            .and_then(Value::as_array)
            .and_then(|v| v.first())
            .and_then(Value::as_u64)
            .map(|q| q as usize);
        let mut edges = Vec::new();
        for t in aut
            .get("transitions")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let w = "an automaton transition";
            let guard = as_array(key(t, "guard", w)?, w)?
                .iter()
                .map(|conj| {
                    Ok(as_array(conj, w)?
                        .iter()
                        .filter_map(Value::as_str)
                        .map(|l| match l.strip_prefix('!') {
                            Some(p) => (p.to_string(), false),
                            None => (l.to_string(), true),
                        })
                        .collect())
                })
                .collect::<Result<_, String>>()?;
            edges.push(ReplayEdge {
                from: as_usize(key(t, "from", w)?, w)?,
                to: as_usize(key(t, "to", w)?, w)?,
                guard,
            });
        }
        Ok(Replay {
            semantics,
            spec,
            order,
            coverage,
            cells,
            entries,
            initial,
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
