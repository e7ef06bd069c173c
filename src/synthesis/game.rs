//! The game controller: a reachability game on the product of A_M with the minimal DFA.
//!
//! Product states are `(s, q)`: a cell `s` and a DFA state `q`, the state after reading the
//! labels of the run so far, `L(s)` included. The DFA reads the label of `x(0)` first, so a
//! run starting in cell `s` starts in `(s, δ(q0, L(s)))`. At `(s, q)` the controller picks an
//! input class `c` of `s` (see [`super::classes`]); the environment picks a successor cell
//! `k` of `c`, and the game moves to `(k, δ(q, L(k)))`. A class that can leave X, or reach the
//! remainder state, or has no successor, is never allowed.
//!
//! The winning region is the least fixed point `W = ∪_r W_r` with
//! `W_0 = {(s, q) : q accepting}` and `(s, q) ∈ W_r` iff some allowed class has all its
//! successors in `W_{r-1}`; the rank of `(s, q)` is the least such `r` (steps to
//! acceptance). The controller keeps `q` as memory and, at a winning `(s, q)` of rank
//! `r > 0`, allows the classes whose successors all have rank `< r`: so the rank decreases at
//! every step and the DFA accepts within `r` steps, whatever the environment does.

use super::classes::{classes, ClassChoice, InputClass};
use super::{cell_letters, coverage, dfa_step, Controller, Entry, Result, SynthesisError};
use crate::abstraction::Abstraction;
use crate::ltl::{Automaton, Kind, LetterDfa};
use crate::model::{Semantics, System};
use std::collections::BTreeSet;

/// Solves the game and returns the controller (`semantics: game`).
pub fn synthesize(
    system: &System,
    abs: &Abstraction,
    dfa: &Automaton,
    spec: &str,
    choice: ClassChoice,
) -> Result<Controller> {
    let classes = classes(system, abs, choice)?;
    synthesize_with(system, abs, dfa, spec, choice, &classes)
}

/// [`synthesize`] with the input classes already computed (they depend on the system and
/// the abstraction only, so several specs can share them).
#[allow(
    clippy::expect_used,
    reason = "`distinct` is built from the letters it is searched for"
)]
pub fn synthesize_with(
    system: &System,
    abs: &Abstraction,
    dfa: &Automaton,
    spec: &str,
    choice: ClassChoice,
    classes: &[Vec<InputClass>],
) -> Result<Controller> {
    let not_a_dfa = || SynthesisError::NotADfa {
        spec: spec.to_string(),
    };
    if dfa.kind != Kind::Dfa || dfa.initial.len() != 1 {
        return Err(not_a_dfa());
    }
    let letters = cell_letters(system, abs, dfa, spec)?;
    // The table over the distinct letters of the states (cells, then the remainder).
    let mut distinct: Vec<crate::ltl::Letter> = letters.clone();
    distinct.sort_unstable();
    distinct.dedup();
    let nq = dfa.states.len();
    let mut next = Vec::with_capacity(distinct.len() * nq);
    for &l in &distinct {
        for q in 0..nq {
            next.push(dfa_step(dfa, q, l).ok_or_else(not_a_dfa)?);
        }
    }
    let table = LetterDfa {
        automaton: dfa.clone(),
        letter_of: letters
            .iter()
            .map(|l| distinct.binary_search(l).expect("every letter is listed"))
            .collect(),
        letters: distinct,
        next,
    };
    solve(system, abs, &table, spec, choice, classes)
}

/// The number of product states `(s, q)` a game of `dfa` on `abs` holds: the estimate
/// the memory budget is checked against before [`solve`] allocates them.
pub fn product_states(abs: &Abstraction, dfa: &LetterDfa) -> usize {
    abs.cells.len().saturating_mul(dfa.len())
}

/// Solves the game on the product of `abs` with a DFA over the letters of its states
/// (`dfa.letter_of[k]` the letter of state `k`: cells, then the remainder), as
/// `crate::ltl::spec_dfa_over` builds it for the cells' labels.
pub fn solve(
    system: &System,
    abs: &Abstraction,
    table: &LetterDfa,
    spec: &str,
    choice: ClassChoice,
    classes: &[Vec<InputClass>],
) -> Result<Controller> {
    let dfa = &table.automaton;
    super::check_dfa(dfa, spec)?;
    let q0 = dfa.initial[0];
    let nq = dfa.states.len();
    let n = abs.cells.len();
    let step = |k: usize, q: usize| table.step(q, k);

    let mut rank: Vec<Option<usize>> = vec![None; n * nq];
    for s in 0..n {
        for q in 0..nq {
            if dfa.states[q].accepting {
                rank[s * nq + q] = Some(0);
            }
        }
    }
    // A class is usable at (s, q) with bound r iff all its successors have rank < r.
    let usable = |rank: &[Option<usize>], s: usize, q: usize, c: usize, r: usize| -> bool {
        let class = &classes[s][c];
        !class.leaves
            && !class.successors.is_empty()
            && class
                .successors
                .iter()
                .all(|&k| k < n && rank[k * nq + step(k, q)].is_some_and(|x| x < r))
    };
    let mut r = 1;
    loop {
        let mut newly = Vec::new();
        for s in 0..n {
            for q in 0..nq {
                if rank[s * nq + q].is_some() || dfa.states[q].sink {
                    continue;
                }
                if (0..classes[s].len()).any(|c| usable(&rank, s, q, c, r)) {
                    newly.push(s * nq + q);
                }
            }
        }
        if newly.is_empty() {
            break;
        }
        for i in newly {
            rank[i] = Some(r);
        }
        r += 1;
    }

    let mut entries = Vec::new();
    for s in 0..n {
        for q in 0..nq {
            let Some(r) = rank[s * nq + q] else { continue };
            let mut inputs = super::PolyList::default();
            let mut successors = BTreeSet::new();
            let mut chosen = None;
            if r > 0 {
                let first = (0..classes[s].len()).find(|&c| usable(&rank, s, q, c, r));
                chosen = first.and_then(|c| classes[s][c].choice);
                for (c, class) in classes[s].iter().enumerate() {
                    if class.choice == chosen && usable(&rank, s, q, c, r) {
                        for p in &class.inputs {
                            inputs.push(p);
                        }
                        successors.extend(class.successors.iter().map(|&k| (k, step(k, q))));
                    }
                }
            }
            entries.push(Entry {
                state: s,
                q,
                rank: r,
                inputs: inputs.into_shared(),
                successors: successors.into_iter().collect(),
                choice: chosen,
            });
        }
    }
    // Accepting product states need no controller; keep those a run can be in: successors
    // of an entry, or initial states.
    let mut needed: BTreeSet<(usize, usize)> = entries
        .iter()
        .flat_map(|e| e.successors.iter().copied())
        .collect();
    needed.extend((0..n).map(|s| (s, step(s, q0))));
    entries.retain(|e| e.rank > 0 || needed.contains(&(e.state, e.q)));
    let solved = Solved {
        acceptance: crate::ltl::omega::Acceptance::Reach,
        dfa,
        rank: &rank,
        step: &step,
        entries,
    };
    controller_of(system, abs, spec, choice, solved)
}

/// A solved game on the product of `abs` with `dfa`, before it becomes a [`Controller`].
pub(super) struct Solved<'a> {
    /// The game's acceptance.
    pub acceptance: crate::ltl::omega::Acceptance,
    /// The automaton (its `sink` states start no run).
    pub dfa: &'a Automaton,
    /// Per product state `s * nq + q`, its rank if it wins.
    pub rank: &'a [Option<usize>],
    /// `step(k, q)`: the automaton state after reading cell `k`'s letter from `q`.
    pub step: &'a dyn Fn(usize, usize) -> usize,
    /// The controller's entries, sorted by `(state, q)`.
    pub entries: Vec<Entry>,
}

/// The controller of a solved game: per cell the rank of its initial product state, the
/// losing initial cells (not those whose label already sends the automaton to a sink), and
/// the coverage of the winning ones.
pub(super) fn controller_of(
    system: &System,
    abs: &Abstraction,
    spec: &str,
    choice: ClassChoice,
    g: Solved,
) -> Result<Controller> {
    let (n, nq) = (abs.cells.len(), g.dfa.states.len());
    let q0 = g.dfa.initial[0];
    let initial_rank: Vec<Option<usize>> =
        (0..n).map(|s| g.rank[s * nq + (g.step)(s, q0)]).collect();
    let mut losing_initial = Vec::new();
    let mut won = Vec::new();
    for (s, r) in initial_rank.iter().enumerate() {
        if r.is_some() {
            won.push(abs.cells[s].poly.clone());
        } else if !g.dfa.states[(g.step)(s, q0)].sink {
            losing_initial.push(s);
        }
    }
    let (coverage, coverage_method) = coverage(system, &won)?;
    Ok(Controller {
        acceptance: g.acceptance,
        semantics: Semantics::Game,
        spec: spec.to_string(),
        order: abs.order,
        inputs_grid: match choice {
            ClassChoice::Grid(k) => Some(k),
            ClassChoice::Components(_) => None,
        },
        coverage,
        coverage_method,
        realizable: !won.is_empty(),
        automaton: g.dfa.clone(),
        entries: g.entries,
        initial_rank,
        losing: losing_initial.clone(),
        losing_initial,
    })
}
