//! The games of the specs beyond co-safe (docs/semantics.md, "Specs that hold forever"):
//! safety, Büchi and co-Büchi games on the product of A_M with the spec's automaton
//! ([`crate::ltl::omega`]).
//!
//! Product states, moves and input classes are those of [`super::game`]: at `(s, q)` the
//! controller picks an allowed class of `s`, the environment (the abstraction's
//! non-determinism, disturbances included) picks a successor cell `k`, and the game moves to
//! `(k, δ(q, L(k)))`. `CPre(Y)` is the set of states with a class whose successors all lie in
//! `Y`. The bad state of the automaton is never winning.
//!
//! - **Safety and Büchi** (safety is Büchi with every state accepting): the winning region is
//!   `W = νZ. μY. (B ∩ CPre(Z)) ∪ CPre(Y)`. The rank of a winning state is its step in the
//!   last attractor: 0 on `B ∩ CPre(W)`, r when some class has all successors of rank `< r`.
//!   At rank `r > 0` the controller allows the classes whose successors all have rank `< r`
//!   (it heads for B); at rank 0 the classes whose successors all win (it stays in W). So B is
//!   met within `max rank` steps, again and again, and the run never leaves W.
//! - **Co-Büchi** (stay in the good set C from some step on): `W = μY. νZ. CPre(Y) ∪
//!   (C ∩ CPre(Z))`, computed level by level: level r holds the states of the r-th iterate of Y
//!   that are not in the (r-1)-th. A state of level r in C allows the classes whose
//!   successors all have level `≤ r`; a state outside C those whose successors all have level
//!   `< r`. The level never grows, so it settles, and from then on every state is in C.
//!
//! The memory is the automaton state `q`: for a patrol `G F a & G F b` it holds the target
//! the controller is heading for next.

use super::classes::{ClassChoice, InputClass};
use super::{cell_letters, Controller, Entry, Result};
use crate::abstraction::Abstraction;
use crate::ltl::omega::{Acceptance, OmegaDfa};
use crate::model::System;
use std::collections::BTreeSet;

/// A game on a product: per cell its classes as successor lists (an empty list is a class
/// the controller may not use), the automaton's step and its bad and accepting states.
pub struct Arena<'a> {
    /// Per cell, per class, the successor cells (empty: never allowed).
    pub classes: &'a [Vec<Vec<usize>>],
    /// Automaton states.
    pub nq: usize,
    /// `step(k, q)`: the automaton state after reading cell `k`'s letter from `q`.
    pub step: &'a dyn Fn(usize, usize) -> usize,
    /// Per automaton state: the bad state (never winning).
    pub bad: &'a [bool],
    /// Per automaton state: in the Büchi set B (Büchi, safety) or the good set C (co-Büchi).
    pub good: &'a [bool],
}

impl Arena<'_> {
    fn cells(&self) -> usize {
        self.classes.len()
    }

    /// Do all successors of class `c` at `(s, q)` satisfy `ok` (and is the class usable)?
    fn all(&self, s: usize, q: usize, c: usize, ok: impl Fn(usize) -> bool) -> bool {
        let succ = &self.classes[s][c];
        !succ.is_empty() && succ.iter().all(|&k| ok(k * self.nq + (self.step)(k, q)))
    }

    /// Has `(s, q)` a class whose successors all satisfy `ok`?
    fn cpre(&self, s: usize, q: usize, ok: impl Fn(usize) -> bool) -> bool {
        (0..self.classes[s].len()).any(|c| self.all(s, q, c, &ok))
    }
}

/// The ranks (Büchi, safety) or levels (co-Büchi) of the winning product states, indexed
/// `s * nq + q`; `None` for a losing state.
pub fn solve_ranks(arena: &Arena, acceptance: Acceptance) -> Vec<Option<usize>> {
    match acceptance {
        Acceptance::CoBuchi => co_buchi(arena),
        _ => buchi(arena),
    }
}

fn buchi(g: &Arena) -> Vec<Option<usize>> {
    let (n, nq) = (g.cells(), g.nq);
    let mut z: Vec<bool> = (0..n * nq).map(|i| !g.bad[i % nq]).collect();
    loop {
        let mut rank: Vec<Option<usize>> = vec![None; n * nq];
        for i in 0..n * nq {
            let (s, q) = (i / nq, i % nq);
            if z[i] && g.good[q] && g.cpre(s, q, |j| z[j]) {
                rank[i] = Some(0);
            }
        }
        let mut r = 1;
        loop {
            let newly: Vec<usize> = (0..n * nq)
                .filter(|&i| {
                    z[i] && rank[i].is_none()
                        && g.cpre(i / nq, i % nq, |j| rank[j].is_some_and(|x| x < r))
                })
                .collect();
            if newly.is_empty() {
                break;
            }
            for i in newly {
                rank[i] = Some(r);
            }
            r += 1;
        }
        let next: Vec<bool> = rank.iter().map(Option::is_some).collect();
        if next == z {
            return rank;
        }
        z = next;
    }
}

fn co_buchi(g: &Arena) -> Vec<Option<usize>> {
    let (n, nq) = (g.cells(), g.nq);
    let mut level: Vec<Option<usize>> = vec![None; n * nq];
    for r in 0.. {
        let y: Vec<bool> = level.iter().map(Option::is_some).collect();
        let mut z: Vec<bool> = (0..n * nq).map(|i| !g.bad[i % nq]).collect();
        loop {
            let next: Vec<bool> = (0..n * nq)
                .map(|i| {
                    let (s, q) = (i / nq, i % nq);
                    z[i] && (g.cpre(s, q, |j| y[j]) || (g.good[q] && g.cpre(s, q, |j| z[j])))
                })
                .collect();
            if next == z {
                break;
            }
            z = next;
        }
        let mut grew = false;
        for i in 0..n * nq {
            if z[i] && level[i].is_none() {
                level[i] = Some(r);
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    level
}

/// The classes the controller allows at the winning state `(s, q)` (see the module comment).
pub fn allowed(
    arena: &Arena,
    acceptance: Acceptance,
    rank: &[Option<usize>],
    s: usize,
    q: usize,
) -> Vec<usize> {
    let Some(r) = rank[s * arena.nq + q] else {
        return Vec::new();
    };
    let ok = |j: usize| {
        rank[j].is_some_and(|x| match acceptance {
            Acceptance::CoBuchi if arena.good[q] => x <= r,
            Acceptance::CoBuchi => x < r,
            _ => r == 0 || x < r,
        })
    };
    (0..arena.classes[s].len())
        .filter(|&c| arena.all(s, q, c, ok))
        .collect()
}

/// Solves the game of a spec beyond co-safe on `abs` and returns its controller.
pub fn solve(
    system: &System,
    abs: &Abstraction,
    omega: &OmegaDfa,
    spec: &str,
    choice: ClassChoice,
    classes: &[Vec<InputClass>],
) -> Result<Controller> {
    let table = &omega.table;
    let dfa = &table.automaton;
    super::check_dfa(dfa, spec)?;
    // The letters are read off the labels; this checks that the automaton's propositions are
    // regions of the system, as the co-safe game does.
    cell_letters(system, abs, dfa, spec)?;
    let n = abs.cells.len();
    let nq = dfa.states.len();
    let succ: Vec<Vec<Vec<usize>>> = classes
        .iter()
        .take(n)
        .map(|cs| {
            cs.iter()
                .map(|c| {
                    if c.leaves || c.successors.iter().any(|&k| k >= n) {
                        Vec::new()
                    } else {
                        c.successors.clone()
                    }
                })
                .collect()
        })
        .collect();
    let step = |k: usize, q: usize| table.step(q, k);
    let bad: Vec<bool> = dfa.states.iter().map(|s| s.sink).collect();
    let good: Vec<bool> = dfa.states.iter().map(|s| s.accepting && !s.sink).collect();
    let arena = Arena {
        classes: &succ,
        nq,
        step: &step,
        bad: &bad,
        good: &good,
    };
    let rank = solve_ranks(&arena, omega.acceptance);
    let mut entries = Vec::new();
    for s in 0..n {
        for q in 0..nq {
            let Some(r) = rank[s * nq + q] else { continue };
            let mut inputs = super::PolyList::default();
            let mut successors = BTreeSet::new();
            let ok = allowed(&arena, omega.acceptance, &rank, s, q);
            // One value of the discrete input: the first allowed class's, with its classes.
            let chosen = ok.first().and_then(|&c| classes[s][c].choice);
            for c in ok.into_iter().filter(|&c| classes[s][c].choice == chosen) {
                for p in &classes[s][c].inputs {
                    inputs.push(p);
                }
                successors.extend(succ[s][c].iter().map(|&k| (k, step(k, q))));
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
    let solved = super::game::Solved {
        acceptance: omega.acceptance,
        dfa,
        rank: &rank,
        step: &step,
        entries,
    };
    super::game::controller_of(system, abs, spec, choice, solved)
}
