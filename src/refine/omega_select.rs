//! Which cells a round refines for a spec beyond co-safe (docs/refinement.md, "Specs that
//! hold forever").
//!
//! The winning region of a safety, Büchi or co-Büchi game is (or contains) a greatest fixed
//! point, and on a coarse cover it is often empty: there is no frontier of the winning region
//! to cut, as the reach games have. Two fixed points of the product decide instead:
//!
//! - the **hopeful** states `H = νZ. {x not bad : some transition of x leads into Z}`: a
//!   product state outside H has no piece that can ever win, whatever the cover (a winning
//!   piece's strategy steps into winning pieces, whose cells' states are then in H too, so
//!   the states with a winning piece form a post-fixed point of H's operator). Cells whose
//!   relevant states are all outside H, or all winning, are never cut;
//! - the **survival** of a state: the last iterate `Z_i` of `Z_{i+1} = Z_i ∩ CPre(Z_i)` (from
//!   the states that are not bad) it belongs to, `∞` for the states of the fixed point. A state
//!   that left at iterate 0 loses at once (every class leaves X or meets the bad state); one
//!   that left late survives that many steps of every play the environment picks.
//!
//! The cells picked are the undecided ones: a relevant hopeful state that loses. Winning
//! cells are not cut (a piece of a winning cell still wins), hopeless ones never need to be.
//! The round (`omega`) orders them by survival, latest first (the closest to winning), so a
//! budget cuts the cells that fail soonest, and cuts each along the axis on which it is
//! widest in units of its one-step motion under its best class ([`Product::best_class`]).

use crate::synthesis::classes::InputClass;

/// A product game as the selection reads it: per cell its classes' successors, the
/// automaton's step and bad states, and the winning states found by the solve.
pub(super) struct Product<'a> {
    /// Per cell, per class, its successor cells (the remainder dropped), and whether the class
    /// can leave X or reach the remainder (so the controller may not use it).
    pub classes: Vec<Vec<(Vec<usize>, bool)>>,
    /// Per cell, per class, the index of its value of the discrete input (0 without one).
    pub values: Vec<Vec<usize>>,
    /// Automaton states.
    pub nq: usize,
    /// `step(k, q)`.
    pub step: &'a dyn Fn(usize, usize) -> usize,
    /// Per automaton state: the bad state.
    pub bad: Vec<bool>,
    /// The initial automaton state.
    pub q0: usize,
    /// Winning product states, `s * nq + q`.
    pub win: Vec<bool>,
}

impl Product<'_> {
    fn cells(&self) -> usize {
        self.classes.len()
    }

    /// The values of the classes' discrete input, as [`Product::values`] wants them.
    pub(super) fn values_of(classes: &[Vec<InputClass>], n: usize) -> Vec<Vec<usize>> {
        classes
            .iter()
            .take(n)
            .map(|cs| cs.iter().map(|c| c.choice.unwrap_or(0)).collect())
            .collect()
    }

    /// The classes of `InputClass`es, as [`Product::classes`] wants them: `n` cells (state ids
    /// at or above `n` are the remainder).
    pub(super) fn classes_of(
        classes: &[Vec<InputClass>],
        n: usize,
    ) -> Vec<Vec<(Vec<usize>, bool)>> {
        classes
            .iter()
            .take(n)
            .map(|cs| {
                cs.iter()
                    .map(|c| {
                        let succ: Vec<usize> =
                            c.successors.iter().copied().filter(|&k| k < n).collect();
                        let blocked = c.leaves || succ.len() < c.successors.len();
                        (succ, blocked)
                    })
                    .collect()
            })
            .collect()
    }

    /// Per cell, its successor cells over every class, ascending.
    fn reach(&self) -> Vec<Vec<usize>> {
        self.classes
            .iter()
            .map(|cs| {
                let mut all: Vec<usize> = cs.iter().flat_map(|(s, _)| s.iter().copied()).collect();
                all.sort_unstable();
                all.dedup();
                all
            })
            .collect()
    }

    /// Per cell, the cells with a transition into it, ascending.
    fn preds(reach: &[Vec<usize>]) -> Vec<Vec<usize>> {
        let mut p = vec![Vec::new(); reach.len()];
        for (s, ks) in reach.iter().enumerate() {
            for &k in ks {
                p[k].push(s);
            }
        }
        p
    }

    /// The product states a run can be in: `(s, δ(q, L(s)))` for `q` an automaton state a
    /// run can be in before reading `s`'s letter.
    pub(super) fn relevant(&self) -> Vec<bool> {
        let (n, nq) = (self.cells(), self.nq);
        let mut before = vec![false; nq];
        before[self.q0] = true;
        let mut stack = vec![self.q0];
        while let Some(q) = stack.pop() {
            for k in 0..n {
                let r = (self.step)(k, q);
                if !before[r] && !self.bad[r] {
                    before[r] = true;
                    stack.push(r);
                }
            }
        }
        let mut out = vec![false; n * nq];
        for s in 0..n {
            for q in (0..nq).filter(|&q| before[q]) {
                out[s * nq + (self.step)(s, q)] = true;
            }
        }
        out
    }

    /// The hopeful states H (see the module docs), `s * nq + q`.
    pub(super) fn hopeful(&self) -> Vec<bool> {
        let (n, nq) = (self.cells(), self.nq);
        let reach = self.reach();
        let preds = Self::preds(&reach);
        let mut alive: Vec<bool> = (0..n * nq).map(|x| !self.bad[x % nq]).collect();
        // Per state, its successor states still alive (distinct cells).
        let mut count: Vec<usize> = (0..n * nq)
            .map(|x| {
                let (s, q) = (x / nq, x % nq);
                reach[s]
                    .iter()
                    .filter(|&&k| alive[k * nq + (self.step)(k, q)])
                    .count()
            })
            .collect();
        let mut stack: Vec<usize> = (0..n * nq).filter(|&x| alive[x] && count[x] == 0).collect();
        for &x in &stack {
            alive[x] = false;
        }
        while let Some(x) = stack.pop() {
            let (k, qk) = (x / nq, x % nq);
            for &s in &preds[k] {
                for q in 0..nq {
                    let y = s * nq + q;
                    if alive[y] && (self.step)(k, q) == qk {
                        count[y] -= 1;
                        if count[y] == 0 {
                            alive[y] = false;
                            stack.push(y);
                        }
                    }
                }
            }
        }
        alive
    }

    /// Can the controller keep `(s, q)` in `z` for one step with class `c`?
    fn class_in(&self, s: usize, q: usize, c: usize, z: &[bool]) -> bool {
        let (succ, blocked) = &self.classes[s][c];
        !blocked && !succ.is_empty() && succ.iter().all(|&k| z[k * self.nq + (self.step)(k, q)])
    }

    /// The survival of every product state (see the module docs), `usize::MAX` for the states
    /// of the fixed point.
    pub(super) fn survival(&self) -> Vec<usize> {
        let (n, nq) = (self.cells(), self.nq);
        let preds = Self::preds(&self.reach());
        let mut z: Vec<bool> = (0..n * nq).map(|x| !self.bad[x % nq]).collect();
        let mut out = vec![usize::MAX; n * nq];
        for x in 0..n * nq {
            if !z[x] {
                out[x] = 0;
            }
        }
        let mut cand: Vec<usize> = (0..n * nq).filter(|&x| z[x]).collect();
        for i in 0.. {
            let gone: Vec<usize> = cand
                .iter()
                .copied()
                .filter(|&x| {
                    let (s, q) = (x / nq, x % nq);
                    !(0..self.classes[s].len()).any(|c| self.class_in(s, q, c, &z))
                })
                .collect();
            if gone.is_empty() {
                break;
            }
            let mut next = Vec::new();
            for &x in &gone {
                z[x] = false;
                out[x] = i;
            }
            for &x in &gone {
                let k = x / nq;
                for &s in &preds[k] {
                    next.extend((0..nq).map(|q| s * nq + q).filter(|&y| z[y]));
                }
            }
            next.sort_unstable();
            next.dedup();
            cand = next;
        }
        out
    }

    /// The best class of `(s, q)` by the survival of its successors: the one whose worst
    /// successor survives longest (a blocked class counts as surviving nothing).
    pub(super) fn best_class(&self, s: usize, q: usize, survival: &[usize]) -> Option<usize> {
        (0..self.classes[s].len())
            .map(|c| {
                let (succ, blocked) = &self.classes[s][c];
                let worst = if *blocked || succ.is_empty() {
                    0
                } else {
                    succ.iter()
                        .map(|&k| survival[k * self.nq + (self.step)(k, q)])
                        .min()
                        .unwrap_or(0)
                };
                (worst, c)
            })
            .max_by_key(|&(w, c)| (w, std::cmp::Reverse(c)))
            .map(|(_, c)| c)
    }
}
