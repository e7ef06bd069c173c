//! A controller as `pwac compile` writes it, read back from its document
//! ([`crate::document::ControllerDoc`]) against the model: the cells, the winning entries and
//! the DFA's edges, and the point location of the closed loop on them. The controller file
//! holds its cells; a file written before it did is read with its abstraction
//! (`*.abstraction.json`).
//!
//! A controller built in memory goes through the same document
//! ([`Replay::from_controller`]), so a simulation always reads what `compile` writes.

use super::cell_index::CellIndex;
use crate::abstraction::Abstraction;
use crate::document::{AbstractionDoc, AutomatonDoc, ControllerDoc, InputSetDoc, Num, StateRef};
use crate::document::{SEMANTICS_GAME, SEMANTICS_PAPER};
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, PolytopeError};
use crate::synthesis::Controller;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;
use std::sync::OnceLock;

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
    /// The cells, by id. Read them, do not change them: [`Replay::locate`] indexes them the
    /// first time it runs.
    pub cells: Vec<ReplayCell>,
    /// Entries by `(cell, q)`.
    pub entries: BTreeMap<(usize, usize), ReplayEntry>,
    /// The DFA's initial state (`game`).
    initial: Option<usize>,
    /// The DFA's edges (`game`).
    edges: Vec<ReplayEdge>,
    /// The cells' point-location index, built by the first [`Replay::locate`] (a replay
    /// read for its picture only needs none).
    index: OnceLock<CellIndex>,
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

/// The DFA's edges of an automaton document, each guard's literals as `(proposition, sign)`.
fn edges_of(aut: &AutomatonDoc) -> Vec<ReplayEdge> {
    aut.transitions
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
        let semantics: Semantics = (controller.semantics.parse()).map_err(|_| {
            format!("the controller's `semantics` is neither `{SEMANTICS_PAPER}` nor `{SEMANTICS_GAME}`")
        })?;
        let order = controller.order;
        let m = sys.input_vars.len();
        let (cells, cell_at) = Self::cells_of(sys, controller, abs)?;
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
        Ok(Replay {
            semantics,
            spec: controller.spec.clone(),
            order,
            coverage: controller.coverage.0,
            cells,
            entries,
            initial: controller.automaton.initial.first().copied(),
            edges: edges_of(&controller.automaton),
            index: OnceLock::new(),
        })
    }

    /// The cells of a controller document: its own, or those of the abstraction `abs` of an
    /// older file, with the cell each state of the abstraction became (`None` for the
    /// remainder), for files that number their states.
    fn cells_of(
        sys: &System,
        controller: &ControllerDoc,
        abs: Option<&AbstractionDoc>,
    ) -> Result<(Vec<ReplayCell>, Vec<Option<usize>>), String> {
        let order = controller.order;
        let mut cells = Vec::new();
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
        Ok((cells, cell_at))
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
    /// rank (the first cell by id among equals); for `game` the DFA state is `δ(q0, L(cell))`
    /// at time 0 and `δ(q, L(cell))` after, and no entry when the first cell by id that
    /// contains `x` has no unique successor. Only the cells of `x`'s bucket in an index of the
    /// cells' boxes are tested (`cell_index.rs`): the same answer as testing every cell.
    pub fn locate(&self, x: &[f64], prev_q: Option<usize>) -> Option<(usize, usize, &ReplayEntry)> {
        let index = self.index.get_or_init(|| {
            let dim = self.cells.first().map_or(x.len(), |c| c.poly.dim());
            CellIndex::new(dim, self.cells.iter().map(|c| &c.poly), REPLAY_TOL)
        });
        match index.candidates(x) {
            Some(ids) => self.locate_among(ids.into_iter(), x, prev_q),
            None => self.locate_among(0..self.cells.len(), x, prev_q),
        }
    }

    /// [`Replay::locate`] among the cells `ids` (ascending), which hold every cell containing
    /// `x`.
    fn locate_among(
        &self,
        ids: impl Iterator<Item = usize>,
        x: &[f64],
        prev_q: Option<usize>,
    ) -> Option<(usize, usize, &ReplayEntry)> {
        let mut best: Option<(usize, usize, &ReplayEntry)> = None;
        for id in ids {
            let c = &self.cells[id];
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

#[cfg(test)]
mod tests {
    //! The indexed [`Replay::locate`] against the scan of every cell, on random covers with
    //! shared faces, overlaps, cut boxes and a cell too big to bucket.
    #![allow(clippy::unwrap_used, reason = "a test reports a failure by panicking")]

    use super::*;
    use crate::polytope::HalfSpace;

    /// SplitMix64, for reproducible covers and points.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            crate::abstraction::names::mix(self.0)
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The box `lo..hi`, with one more row `a·x <= b` when given.
    fn cell(lo: &[f64], hi: &[f64], cut: Option<HalfSpace>) -> Polytope {
        let n = lo.len();
        let mut rows: Vec<HalfSpace> = Vec::new();
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            rows.push(HalfSpace::new(e.clone(), hi[k]));
            e[k] = -1.0;
            rows.push(HalfSpace::new(e, -lo[k]));
        }
        rows.extend(cut);
        Polytope::from_rows(n, &rows).unwrap()
    }

    /// A grid of `k` cells per axis over `[-1, 1]^n` (coordinates rounded to 9 decimals, as
    /// the files write them), some cut by a diagonal row, plus overlapping boxes and one
    /// cell as big as the grid; random ranks (many ties) and labels.
    fn replay(rng: &mut Rng, n: usize, k: usize, semantics: Semantics) -> (Replay, Vec<f64>) {
        let round = |v: f64| (v * 1e9).round() / 1e9;
        let lines: Vec<f64> = (0..=k)
            .map(|i| round(-1.0 + 2.0 * i as f64 / k as f64))
            .collect();
        let mut polys = Vec::new();
        let mut at = vec![0; n];
        loop {
            let lo: Vec<f64> = at.iter().map(|&i| lines[i]).collect();
            let hi: Vec<f64> = at.iter().map(|&i| lines[i + 1]).collect();
            let cut = (rng.below(4) == 0).then(|| {
                let a: Vec<f64> = (0..n).map(|_| round(rng.unit() - 0.5)).collect();
                let mid: f64 = (0..n).map(|j| a[j] * 0.5 * (lo[j] + hi[j])).sum();
                HalfSpace::new(a, round(mid))
            });
            polys.push(cell(&lo, &hi, cut));
            let Some(d) = (0..n).rev().find(|&d| at[d] + 1 < k) else {
                break;
            };
            at[d] += 1;
            at[d + 1..].iter_mut().for_each(|v| *v = 0);
        }
        for _ in 0..3 {
            let lo: Vec<f64> = (0..n).map(|_| round(rng.unit() * 1.5 - 1.0)).collect();
            let hi: Vec<f64> = lo
                .iter()
                .map(|l| round(l + 0.4 * rng.unit() + 0.1))
                .collect();
            let at = rng.below(polys.len() + 1);
            polys.insert(at, cell(&lo, &hi, None));
        }
        let at = rng.below(polys.len() + 1);
        polys.insert(at, cell(&vec![-1.0; n], &vec![1.0; n], None));
        let cells: Vec<ReplayCell> = polys
            .into_iter()
            .enumerate()
            .map(|(i, poly)| ReplayCell {
                name: i.to_string(),
                poly,
                mode: 0,
                modes: Vec::new(),
                labels: if rng.below(2) == 0 {
                    vec!["p".into()]
                } else {
                    Vec::new()
                },
            })
            .collect();
        let mut entries = BTreeMap::new();
        for id in 0..cells.len() {
            for q in 0..2 {
                if rng.below(3) != 0 {
                    let entry = ReplayEntry {
                        rank: rng.below(3),
                        inputs: Vec::new(),
                        u: None,
                        mode: None,
                    };
                    entries.insert((id, q), entry);
                }
            }
        }
        let edge = |from, to, guard: Vec<Vec<(String, bool)>>| ReplayEdge { from, to, guard };
        // From state 1 on `p` two edges: no unique successor, so locate stops at that cell.
        let edges = vec![
            edge(0, 1, vec![vec![("p".into(), true)]]),
            edge(0, 0, vec![vec![("p".into(), false)]]),
            edge(1, 0, vec![vec![("p".into(), true)]]),
            edge(1, 1, vec![vec![]]),
        ];
        let r = Replay {
            semantics,
            spec: "s".into(),
            order: Some(0),
            coverage: 0.0,
            cells,
            entries,
            initial: Some(0),
            edges,
            index: OnceLock::new(),
        };
        (r, lines)
    }

    /// A point: uniform (a little beyond the grid), on a grid line (a shared face) on some
    /// axes, or just inside or outside the slack of one.
    fn point(rng: &mut Rng, n: usize, lines: &[f64]) -> Vec<f64> {
        (0..n)
            .map(|_| {
                let line = lines[rng.below(lines.len())];
                match rng.below(4) {
                    0 => rng.unit() * 2.4 - 1.2,
                    1 => line,
                    2 => line + [-1.1, -0.9, 0.9, 1.1][rng.below(4)] * REPLAY_TOL,
                    _ => line + (rng.unit() - 0.5) * 1e-12,
                }
            })
            .collect()
    }

    #[test]
    fn the_index_locates_as_the_scan_does() {
        let mut rng = Rng(0x1CE_CE11);
        let (mut found, mut tested, mut cells) = (0, 0, 0);
        for round in 0..24 {
            let n = 1 + round % 3;
            let k = [40, 20, 9][n - 1] - (round / 3) % 3;
            let semantics = [Semantics::Paper, Semantics::Game][round % 2];
            let (r, lines) = replay(&mut rng, n, k, semantics);
            for _ in 0..2_000 {
                let x = point(&mut rng, n, &lines);
                let prev = [None, Some(0), Some(1)][rng.below(3)];
                let key = |l: Option<(usize, usize, &ReplayEntry)>| {
                    l.map(|(id, q, e)| (id, q, e.rank, std::ptr::from_ref(e)))
                };
                let indexed = key(r.locate(&x, prev));
                let scanned = key(r.locate_among(0..r.cells.len(), &x, prev));
                assert_eq!(
                    indexed, scanned,
                    "at {x:?} (prev {prev:?}), {n}-D, {k} per axis"
                );
                found += usize::from(scanned.is_some());
                tested += r.index.get().and_then(|i| i.candidates(&x)).unwrap().len();
                cells += r.cells.len();
            }
        }
        // The index tests few cells per point (the big cell and its bucket's), not all.
        assert!(tested * 8 < cells, "{tested} cells tested of {cells}");
        // The points mostly land in winning cells: the comparison is not of `None`s.
        assert!(found > 24 * 2_000 / 3, "only {found} points located");
    }
}
