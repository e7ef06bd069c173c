//! The paper's controller K_M (Definition SymbContrDef) for a region automaton Q.
//!
//! Q's states are the regions named in the spec's runs; `q → q'` for consecutive regions of
//! a run. `X^q` is the union of Q's regions and, for a cell `X^j`,
//! `Post_q(X^j) = ∪ { X^q_{j'} : X^j ⊆ X^q_i, X^q_i → X^q_{j'} }`. Then
//! `K_M(X^j) = ∅` when `X^j ⊄ X^q`, and otherwise the union of the label components of
//! `X^j` (see [`super::classes`]) whose targets all lie in `Post_q(X^j)`.
//!
//! Cells are proposition-preserving, so "a cell lies inside a region" is "the cell is
//! labelled with it", and a cell lies inside a union of regions iff it lies inside one of
//! them. The remainder state lies in no region. A component that meets an exit set (inputs
//! that can leave X) has the target "outside X", which is in no `Post_q`: it is dropped, so
//! that K_M is sound. K_M looks one step ahead only: every entry has rank 1.

use super::classes::{label_components, outgoing, Overlap};
use super::{coverage, Controller, Entry, Result};
use crate::abstraction::Abstraction;
use crate::ltl::{Automaton, Edge, Guard, Kind, Literal, State};
use crate::model::{Semantics, System};
use crate::polytope::Polytope;
use std::collections::BTreeSet;

/// The region automaton Q of a `runs { … }` spec.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionAutomaton {
    /// Q's states: indices into `System::regions`, in order of first appearance in the runs.
    pub regions: Vec<usize>,
    /// Q's transitions `(q, q')` between state indices, sorted.
    pub edges: BTreeSet<(usize, usize)>,
    /// States that start a run.
    pub initial: BTreeSet<usize>,
    /// States that end a run.
    pub finals: BTreeSet<usize>,
}

impl RegionAutomaton {
    /// Q from the runs of a spec (region names); unknown names are errors.
    pub fn from_runs(system: &System, runs: &[Vec<String>], spec: &str) -> Result<Self> {
        let mut regions: Vec<usize> = Vec::new();
        let mut state_of = |name: &str| -> Result<usize> {
            let r = system
                .regions
                .iter()
                .position(|r| r.name == name)
                .ok_or_else(|| super::SynthesisError::UnknownProposition {
                    spec: spec.to_string(),
                    name: name.to_string(),
                })?;
            Ok(match regions.iter().position(|&x| x == r) {
                Some(q) => q,
                None => {
                    regions.push(r);
                    regions.len() - 1
                }
            })
        };
        let mut edges = BTreeSet::new();
        let mut initial = BTreeSet::new();
        let mut finals = BTreeSet::new();
        for run in runs {
            let qs: Vec<usize> = run
                .iter()
                .map(|n| state_of(n))
                .collect::<Result<Vec<_>>>()?;
            if let (Some(&a), Some(&z)) = (qs.first(), qs.last()) {
                initial.insert(a);
                finals.insert(z);
            }
            for w in qs.windows(2) {
                edges.insert((w[0], w[1]));
            }
        }
        Ok(RegionAutomaton {
            regions,
            edges,
            initial,
            finals,
        })
    }

    /// Q as an NFA over its regions' names, for output: state 0 reads the label of `x(0)`
    /// and moves to the Q-state `1 + q` of a region that starts a run; `1 + q → 1 + q'`
    /// reads region `q'`; the states of regions that end a run accept.
    pub fn to_automaton(&self, system: &System) -> Automaton {
        let propositions: Vec<String> = self
            .regions
            .iter()
            .map(|&r| system.regions[r].name.clone())
            .collect();
        let reads = |q: usize| {
            Guard(vec![vec![Literal {
                prop: q,
                positive: true,
            }]])
        };
        let mut states = vec![State {
            accepting: false,
            sink: false,
        }];
        states.extend((0..self.regions.len()).map(|q| State {
            accepting: self.finals.contains(&q),
            sink: false,
        }));
        let mut transitions: Vec<Edge> = self
            .initial
            .iter()
            .map(|&q| Edge {
                from: 0,
                to: 1 + q,
                guard: reads(q),
            })
            .collect();
        transitions.extend(self.edges.iter().map(|&(a, b)| Edge {
            from: 1 + a,
            to: 1 + b,
            guard: reads(b),
        }));
        Automaton {
            kind: Kind::Nfa,
            propositions,
            states,
            initial: vec![0],
            transitions,
        }
    }

    /// The Q-states whose regions contain the cell with these labels.
    fn states_of(&self, labels: &[usize]) -> Vec<usize> {
        (0..self.regions.len())
            .filter(|&q| labels.contains(&self.regions[q]))
            .collect()
    }

    /// Post_q of a cell with these labels: the regions (indices into `System::regions`) that
    /// follow, in Q, a region containing the cell; ascending.
    pub fn post_regions(&self, labels: &[usize]) -> Vec<usize> {
        let here = self.states_of(labels);
        let post: BTreeSet<usize> = self
            .edges
            .iter()
            .filter(|(a, _)| here.contains(a))
            .map(|&(_, b)| self.regions[b])
            .collect();
        post.into_iter().collect()
    }
}

/// What K_M does at one cell (for tests and reports).
#[derive(Debug, Clone, PartialEq)]
pub struct CellControl {
    /// The cell id.
    pub cell: usize,
    /// The Q-states containing the cell (empty: `X^j ⊄ X^q`, K_M = ∅).
    pub q_states: Vec<usize>,
    /// The regions (indices into `System::regions`) of `Post_q(X^j)`, sorted.
    pub post: Vec<usize>,
    /// The number of label components.
    pub components: usize,
    /// The kept components' labels: K_M(X^j) is their union (shared with the transitions).
    pub inputs: Vec<std::sync::Arc<Polytope>>,
    /// The kept components' targets (cell ids), sorted.
    pub targets: Vec<usize>,
}

/// K_M at every cell (indexed like `abs.cells`).
pub fn k_m(abs: &Abstraction, q: &RegionAutomaton, overlap: Overlap) -> Result<Vec<CellControl>> {
    use rayon::prelude::*;
    let out = outgoing(abs);
    abs.cells
        .par_iter()
        .map(|cell| {
            let q_states = q.states_of(&cell.labels);
            let post = q.post_regions(&cell.labels);
            let mut ctl = CellControl {
                cell: cell.id,
                q_states: q_states.clone(),
                post: post.clone(),
                components: 0,
                inputs: Vec::new(),
                targets: Vec::new(),
            };
            if q_states.is_empty() {
                return Ok(ctl);
            }
            let ts = out.get(cell.id).map(Vec::as_slice).unwrap_or(&[]);
            let comps = label_components(abs, cell, ts, overlap)?;
            let mut kept = super::PolyList::default();
            ctl.components = comps.len();
            for c in comps {
                let inside = |k: &usize| {
                    abs.cells
                        .get(*k)
                        .is_some_and(|t| t.labels.iter().any(|r| post.contains(r)))
                };
                if !c.leaves && !c.successors.is_empty() && c.successors.iter().all(inside) {
                    for p in &c.inputs {
                        kept.push(p);
                    }
                    ctl.targets.extend(c.successors);
                }
            }
            ctl.inputs = kept.into_shared();
            ctl.targets.sort_unstable();
            ctl.targets.dedup();
            Ok(ctl)
        })
        .collect()
}

/// K_M as a [`Controller`] (`semantics: paper`), with its coverage: the volume of the union
/// of the cells with a non-empty K_M over vol(X).
pub fn synthesize(
    system: &System,
    abs: &Abstraction,
    runs: &[Vec<String>],
    spec: &str,
    overlap: Overlap,
) -> Result<Controller> {
    let q = RegionAutomaton::from_runs(system, runs, spec)?;
    let ctl = k_m(abs, &q, overlap)?;
    let mut entries = Vec::new();
    let mut initial_rank = vec![None; abs.cells.len()];
    let mut losing_initial = Vec::new();
    let mut losing = Vec::new();
    let mut won: Vec<Polytope> = Vec::new();
    let mut realizable = false;
    for c in &ctl {
        let starts = c.q_states.iter().any(|s| q.initial.contains(s));
        if c.inputs.is_empty() {
            if !c.q_states.is_empty() {
                losing.push(c.cell);
            }
            if starts {
                losing_initial.push(c.cell);
            }
            continue;
        }
        initial_rank[c.cell] = Some(1);
        realizable |= starts;
        won.push(abs.cells[c.cell].poly.clone());
        let successors = c
            .targets
            .iter()
            .map(|&k| {
                // The Q-state of the target: the first one of Post_q containing it.
                let qk = abs.cells[k]
                    .labels
                    .iter()
                    .filter(|r| c.post.contains(r))
                    .filter_map(|r| q.regions.iter().position(|x| x == r))
                    .min()
                    .map_or(0, |s| s + 1);
                (k, qk)
            })
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        entries.push(Entry {
            state: c.cell,
            q: 1 + c.q_states[0],
            rank: 1,
            inputs: c.inputs.clone(),
            successors,
            // `paper` is refused on a system with a discrete input (`pipeline`).
            choice: None,
        });
    }
    let (coverage, coverage_method) = coverage(system, &won)?;
    Ok(Controller {
        acceptance: crate::ltl::omega::Acceptance::Reach,
        semantics: Semantics::Paper,
        spec: spec.to_string(),
        order: abs.order,
        inputs_grid: None,
        coverage,
        coverage_method,
        realizable,
        automaton: q.to_automaton(system),
        entries,
        initial_rank,
        losing_initial,
        losing,
    })
}
