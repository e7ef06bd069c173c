//! The game of a game task between rounds, kept on the cover's slots (docs/refinement.md,
//! "Incremental rounds").
//!
//! The winning region of the product game (see `synthesis::game`) is the least fixed point
//! of "some allowed class has all its successors winning". A round changes the classes of the
//! cells it touched only: new pieces, and old cells with transitions into them. So instead of
//! solving the whole product again, [`SlotGame::update`]
//!
//! 1. re-checks the winning states of the touched cells against their own rank (a winning
//!    `(s, q)` of rank `r` stays when some class has all its successors winning with rank
//!    `< r`); a state that fails is dropped and its winning predecessors are re-checked in
//!    turn, so what stays winning has a well-founded strategy: it is a subset of the new
//!    fixed point;
//! 2. grows the region from the touched cells: a losing state wins when some class has all
//!    its successors winning (rank one more than their largest), and its predecessors are
//!    tried again.
//!
//! What results is winning (1) and closed (no losing state has a class whose successors all
//! win: every state whose classes or successors changed was tried in 2), so it *is* the least
//! fixed point, whatever the order of the work lists. The ranks are upper bounds only; the
//! controller written out comes from the full solve of `synthesis::game` on the last cover,
//! which gives the least ranks. The work is proportional to the touched cells, the states
//! that lose or gain, and their predecessors, not to the cover.

use super::{SlotClasses, REMAINDER_SLOT};
use crate::ltl::{Automaton, Letter};
use crate::synthesis::dfa_step;
use std::collections::{HashMap, VecDeque};

/// No rank: the state loses (or the slot is not live).
const LOSES: u32 = u32::MAX;

/// The winning region of one game task on the live slots.
pub(super) struct SlotGame {
    nq: usize,
    q0: usize,
    accepting: Vec<bool>,
    sink: Vec<bool>,
    /// The distinct letters of the cover's cells.
    letters: Vec<Letter>,
    /// `next[l * nq + q]`: the DFA state after reading `letters[l]` in `q`.
    next: Vec<usize>,
    /// DFA states a run can be in before reading a cell's letter (q0 and what the cover's
    /// letters reach from it).
    before: Vec<bool>,
    /// Per slot, its letter's index (`usize::MAX`: not live).
    letter: Vec<usize>,
    /// Per `slot * nq + q`, the rank of the product state (an upper bound on the least).
    rank: Vec<u32>,
}

/// Why a [`SlotGame`] cannot be set up: the automaton is not a complete DFA.
#[derive(Debug, Clone, Copy)]
pub(super) struct NotADfa;

impl SlotGame {
    /// An empty game (no live slot yet) for a complete DFA.
    pub(super) fn new(dfa: &Automaton) -> Result<SlotGame, NotADfa> {
        if dfa.initial.len() != 1 {
            return Err(NotADfa);
        }
        let nq = dfa.states.len();
        Ok(SlotGame {
            nq,
            q0: dfa.initial[0],
            accepting: dfa.states.iter().map(|s| s.accepting).collect(),
            sink: dfa.states.iter().map(|s| s.sink).collect(),
            letters: Vec::new(),
            next: Vec::new(),
            before: vec![false; nq],
            letter: Vec::new(),
            rank: Vec::new(),
        })
    }

    /// The index of a letter, adding its row of the table (and the DFA states it makes
    /// reachable) when it is new.
    fn letter_index(&mut self, dfa: &Automaton, l: Letter) -> Result<usize, NotADfa> {
        if let Some(i) = self.letters.iter().position(|&x| x == l) {
            return Ok(i);
        }
        for q in 0..self.nq {
            self.next.push(dfa_step(dfa, q, l).ok_or(NotADfa)?);
        }
        self.letters.push(l);
        // Reachability before a letter: q0 and its closure under every known letter.
        let mut before = vec![false; self.nq];
        before[self.q0] = true;
        let mut stack = vec![self.q0];
        while let Some(q) = stack.pop() {
            for li in 0..self.letters.len() {
                let p = self.next[li * self.nq + q];
                if !before[p] {
                    before[p] = true;
                    stack.push(p);
                }
            }
        }
        self.before = before;
        Ok(self.letters.len() - 1)
    }

    /// Makes `slot` live with the letter `l`: it wins (rank 0) at the accepting DFA states
    /// only, until [`SlotGame::update`] grows it.
    pub(super) fn add(&mut self, dfa: &Automaton, slot: usize, l: Letter) -> Result<(), NotADfa> {
        let li = self.letter_index(dfa, l)?;
        if self.letter.len() <= slot {
            self.letter.resize(slot + 1, usize::MAX);
            self.rank.resize((slot + 1) * self.nq, LOSES);
        }
        self.letter[slot] = li;
        for q in 0..self.nq {
            self.rank[slot * self.nq + q] = if self.accepting[q] { 0 } else { LOSES };
        }
        Ok(())
    }

    /// Forgets a slot (its cell was replaced).
    pub(super) fn remove(&mut self, slot: usize) {
        if let Some(l) = self.letter.get_mut(slot) {
            *l = usize::MAX;
            for q in 0..self.nq {
                self.rank[slot * self.nq + q] = LOSES;
            }
        }
    }

    fn live(&self, s: usize) -> bool {
        self.letter.get(s).is_some_and(|&l| l != usize::MAX)
    }

    /// The DFA state after `q` reads the letter of live slot `k`.
    pub(super) fn step(&self, k: usize, q: usize) -> usize {
        self.next[self.letter[k] * self.nq + q]
    }

    /// Does the product state `(s, q)` win?
    pub(super) fn wins(&self, s: usize, q: usize) -> bool {
        self.live(s) && self.rank[s * self.nq + q] != LOSES
    }

    /// Its rank, when it wins.
    pub(super) fn rank(&self, s: usize, q: usize) -> Option<u32> {
        self.wins(s, q).then(|| self.rank[s * self.nq + q])
    }

    /// Number of DFA states.
    pub(super) fn nq(&self) -> usize {
        self.nq
    }

    /// Is `q` the DFA's rejecting sink?
    pub(super) fn is_sink(&self, q: usize) -> bool {
        self.sink[q]
    }

    /// Can a run be in `q` before reading a cell's letter?
    pub(super) fn before(&self, q: usize) -> bool {
        self.before[q]
    }

    /// The product state a run starting in slot `s` starts in.
    pub(super) fn initial(&self, s: usize) -> usize {
        self.step(s, self.q0)
    }

    /// Does the class have all its successors winning from DFA state `q` (the state at the
    /// class's cell)?
    pub(super) fn class_wins(&self, c: &crate::synthesis::InputClass, q: usize) -> bool {
        !c.leaves
            && !c.successors.is_empty()
            && c.successors.iter().all(|&k| self.target_wins(k, q))
    }

    /// Does a step into slot `k` (or [`REMAINDER_SLOT`]) from DFA state `q` win?
    pub(super) fn target_wins(&self, k: usize, q: usize) -> bool {
        k != REMAINDER_SLOT && self.live(k) && self.wins(k, self.step(k, q))
    }

    /// Can the whole of the live `pieces` win at `q` once they are joined, judged from their
    /// grid classes on one input grid (`classes`, one list per piece, a class per grid
    /// cell)? The whole's class of a grid cell leads where its pieces' classes of that grid
    /// cell lead (the image of a union is the union of the images), a piece standing for the
    /// whole. So it can win only through a grid cell that leaves X from no piece and whose
    /// successors all win now, a piece at a later DFA state only (a reach win needs a lower
    /// rank; the winning region does not grow by joining). A necessary condition, not a
    /// sufficient one: the whole's wins are decided by solving again.
    pub(super) fn joined_may_win(
        &self,
        pieces: &[usize],
        classes: &[&SlotClasses],
        q: usize,
    ) -> bool {
        let n = classes.first().map_or(0, |c| c.len());
        (0..n).any(|gi| {
            let mut any = false;
            classes.iter().all(|cls| {
                let c = &cls[gi];
                any |= !c.successors.is_empty();
                !c.leaves
                    && c.successors.iter().all(|&k| {
                        k != REMAINDER_SLOT && self.live(k) && {
                            let next = self.step(k, q);
                            self.wins(k, next) && (next != q || !pieces.contains(&k))
                        }
                    })
            }) && any
        })
    }

    /// The least rank `(s, q)` can get from its classes now: one more than the largest rank
    /// among the successors of its best allowed class (`None`: no class has all its
    /// successors winning).
    fn best(&self, classes: &HashMap<usize, SlotClasses>, s: usize, q: usize) -> Option<u32> {
        let cls = classes.get(&s)?;
        let mut best: Option<u32> = None;
        'class: for c in cls {
            if c.leaves || c.successors.is_empty() {
                continue;
            }
            let mut worst = 0u32;
            for &k in &c.successors {
                if k == REMAINDER_SLOT || !self.live(k) {
                    continue 'class;
                }
                match self.rank(k, self.step(k, q)) {
                    Some(r) => worst = worst.max(r),
                    None => continue 'class,
                }
            }
            let r = worst.saturating_add(1);
            best = Some(best.map_or(r, |b| b.min(r)));
        }
        best
    }

    /// Brings the winning region up to date after the classes of `touched` (live slots)
    /// changed; `preds` gives the live predecessors of a live slot. See the module docs.
    pub(super) fn update<P, I>(
        &mut self,
        classes: &HashMap<usize, SlotClasses>,
        touched: &[usize],
        preds: P,
    ) -> Work
    where
        P: Fn(usize) -> I,
        I: Iterator<Item = usize>,
    {
        let nq = self.nq;
        let mut work = Work::default();
        // 1. Re-check what wins at the touched cells; drop what fails, and re-check its
        //    winning predecessors.
        let mut queue: VecDeque<(usize, usize)> = VecDeque::new();
        for &s in touched {
            for q in 0..nq {
                if self.rank(s, q).is_some_and(|r| r > 0) {
                    queue.push_back((s, q));
                }
            }
        }
        let mut dropped: Vec<usize> = Vec::new();
        while let Some((s, q)) = queue.pop_front() {
            work.checked += 1;
            let Some(r) = self.rank(s, q).filter(|&r| r > 0) else {
                continue;
            };
            match self.best(classes, s, q) {
                Some(b) if b <= r => self.rank[s * nq + q] = b,
                _ => {
                    self.rank[s * nq + q] = LOSES;
                    work.lost += 1;
                    dropped.push(s);
                    for p in preds(s) {
                        for qp in 0..nq {
                            if self.rank(p, qp).is_some_and(|r| r > 0) && self.step(s, qp) == q {
                                queue.push_back((p, qp));
                            }
                        }
                    }
                }
            }
        }
        // 2. Grow from the touched cells and from the states just dropped.
        let mut queued = vec![false; self.rank.len()];
        let mut grow: VecDeque<(usize, usize)> = VecDeque::new();
        for &s in touched.iter().chain(&dropped) {
            for q in 0..nq {
                if self.live(s) && !self.wins(s, q) && !self.sink[q] && !queued[s * nq + q] {
                    queued[s * nq + q] = true;
                    grow.push_back((s, q));
                }
            }
        }
        while let Some((s, q)) = grow.pop_front() {
            queued[s * nq + q] = false;
            work.checked += 1;
            if self.wins(s, q) {
                continue;
            }
            let Some(b) = self.best(classes, s, q) else {
                continue;
            };
            self.rank[s * nq + q] = b;
            work.won += 1;
            for p in preds(s) {
                for qp in 0..nq {
                    let i = p * nq + qp;
                    if !self.sink[qp] && !self.wins(p, qp) && !queued[i] && self.step(s, qp) == q {
                        queued[i] = true;
                        grow.push_back((p, qp));
                    }
                }
            }
        }
        work
    }
}

/// What one [`SlotGame::update`] did (for the trace).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Work {
    /// Product states examined.
    pub checked: usize,
    /// States that stopped winning.
    pub lost: usize,
    /// States that started winning.
    pub won: usize,
}

#[cfg(test)]
#[allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "a test fails by panicking"
)]
mod tests {
    use super::*;
    use crate::synthesis::InputClass;

    /// The DFA of `F goal` over the one proposition `goal`.
    fn f_goal() -> Automaton {
        let f = crate::sema::parse_ltl("F goal").expect("parses");
        crate::ltl::formula_dfa(&f, &["goal".to_string()]).expect("DFA")
    }

    fn class(successors: Vec<usize>) -> InputClass {
        InputClass {
            inputs: Vec::new(),
            successors,
            leaves: false,
            choice: None,
        }
    }

    /// The least fixed point by plain iteration over every state (the reference).
    fn reference(g: &SlotGame, n: usize, classes: &HashMap<usize, SlotClasses>) -> Vec<Vec<bool>> {
        let nq = g.nq;
        let mut win: Vec<Vec<bool>> = (0..n).map(|_| g.accepting.clone()).collect();
        loop {
            let mut changed = false;
            for s in 0..n {
                for q in 0..nq {
                    if win[s][q] || g.sink[q] {
                        continue;
                    }
                    let ok = classes.get(&s).into_iter().flatten().any(|c| {
                        !c.leaves
                            && !c.successors.is_empty()
                            && c.successors
                                .iter()
                                .all(|&k| k != REMAINDER_SLOT && win[k][g.step(k, q)])
                    });
                    if ok {
                        win[s][q] = true;
                        changed = true;
                    }
                }
            }
            if !changed {
                return win;
            }
        }
    }

    /// A seeded linear congruential generator: `below(seed)(m)` is a number in `0..m`.
    fn below(mut seed: u64) -> impl FnMut(usize) -> usize {
        move |m| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((seed >> 33) as usize) % m
        }
    }

    /// Random class graphs, changed at random cells between updates (successors added and
    /// removed, so states must be dropped as well as won): the incremental region equals
    /// the reference after every update.
    #[test]
    fn updates_equal_the_least_fixed_point() {
        let dfa = f_goal();
        let mut rnd = below(0x5107_6A3E);
        let mut drops = 0;
        for _case in 0..200 {
            let n = 3 + rnd(10);
            let mut g = SlotGame::new(&dfa).unwrap();
            for s in 0..n {
                g.add(&dfa, s, u64::from(rnd(4) == 0)).unwrap();
            }
            let random_classes = |rnd: &mut dyn FnMut(usize) -> usize| -> SlotClasses {
                (0..1 + rnd(3))
                    .map(|_| {
                        let mut succ: Vec<usize> = (0..1 + rnd(3)).map(|_| rnd(n)).collect();
                        if rnd(8) == 0 {
                            succ.push(REMAINDER_SLOT);
                        }
                        succ.sort_unstable();
                        succ.dedup();
                        class(succ)
                    })
                    .collect()
            };
            let mut classes: HashMap<usize, SlotClasses> = HashMap::new();
            for s in 0..n {
                classes.insert(s, random_classes(&mut rnd));
            }
            let preds_of = |classes: &HashMap<usize, SlotClasses>| {
                let mut p: Vec<Vec<usize>> = vec![Vec::new(); n];
                for (&s, cls) in classes {
                    for c in cls {
                        for &k in &c.successors {
                            if k < n && !p[k].contains(&s) {
                                p[k].push(s);
                            }
                        }
                    }
                }
                p
            };
            let all: Vec<usize> = (0..n).collect();
            let p = preds_of(&classes);
            g.update(&classes, &all, |s| p[s].clone().into_iter());
            for _step in 0..5 {
                // A predecessor set must cover the old and the new classes' edges.
                let old = preds_of(&classes);
                let touched: Vec<usize> = (0..1 + rnd(3)).map(|_| rnd(n)).collect();
                for &s in &touched {
                    classes.insert(s, random_classes(&mut rnd));
                }
                let new = preds_of(&classes);
                let w = g.update(&classes, &touched, |s| {
                    let mut v = old[s].clone();
                    v.extend(&new[s]);
                    v.sort_unstable();
                    v.dedup();
                    v.into_iter()
                });
                drops += w.lost;
                let want = reference(&g, n, &classes);
                for (s, want) in want.iter().enumerate() {
                    for (q, &w) in want.iter().enumerate() {
                        assert_eq!(g.wins(s, q), w, "state ({s}, {q})");
                    }
                }
            }
        }
        assert!(drops > 0, "the corpus never dropped a state");
    }

    /// Random grid-class graphs (a class per grid cell): two pieces of one letter are joined
    /// into a whole whose class of a grid cell is the union of theirs, and the joined game is
    /// solved by the reference. Wherever the whole wins beyond the accepting states,
    /// `joined_may_win` said it might (a necessary condition), and it does rule groups out.
    #[test]
    fn joined_may_win_is_necessary() {
        let dfa = f_goal();
        let mut rnd = below(0x10_1ED);
        let (mut wins, mut ruled_out) = (0, 0);
        for _case in 0..400 {
            let (n, cells) = (4 + rnd(8), 1 + rnd(3));
            let letters: Vec<u64> = (0..n).map(|s| u64::from(s > 1 && rnd(3) == 0)).collect();
            let random_classes = |rnd: &mut dyn FnMut(usize) -> usize| -> SlotClasses {
                (0..cells)
                    .map(|_| {
                        let mut succ: Vec<usize> = (0..1 + rnd(3)).map(|_| rnd(n)).collect();
                        succ.sort_unstable();
                        succ.dedup();
                        let mut c = class(succ);
                        c.leaves = rnd(10) == 0;
                        c
                    })
                    .collect()
            };
            let classes: HashMap<usize, SlotClasses> =
                (0..n).map(|s| (s, random_classes(&mut rnd))).collect();
            let mut g = SlotGame::new(&dfa).unwrap();
            for (s, &l) in letters.iter().enumerate() {
                g.add(&dfa, s, l).unwrap();
            }
            let all: Vec<usize> = (0..n).collect();
            g.update(&classes, &all, |_| all.clone().into_iter());
            // The joined game: pieces 0 and 1 become slot n.
            let whole = |k: usize| if k < 2 { n } else { k };
            let mut joined: HashMap<usize, SlotClasses> = HashMap::new();
            for (&s, cls) in &classes {
                let mapped = cls.iter().map(|c| {
                    let mut succ: Vec<usize> = c.successors.iter().map(|&k| whole(k)).collect();
                    succ.sort_unstable();
                    succ.dedup();
                    let mut m = class(succ);
                    m.leaves = c.leaves;
                    m
                });
                match joined.get_mut(&whole(s)) {
                    Some(have) => {
                        for (h, m) in have.iter_mut().zip(mapped) {
                            h.successors.extend(m.successors);
                            h.successors.sort_unstable();
                            h.successors.dedup();
                            h.leaves |= m.leaves;
                        }
                    }
                    None => {
                        joined.insert(whole(s), mapped.collect());
                    }
                }
            }
            let mut g2 = SlotGame::new(&dfa).unwrap();
            for (s, &l) in letters.iter().enumerate().skip(2) {
                g2.add(&dfa, s, l).unwrap();
            }
            g2.add(&dfa, n, letters[0]).unwrap();
            let after = reference(&g2, n + 1, &joined);
            let pieces = [0, 1];
            let piece_classes = [&classes[&0], &classes[&1]];
            for (q, &whole_wins) in after[n].iter().enumerate() {
                if g.accepting[q] {
                    continue;
                }
                let may = g.joined_may_win(&pieces, &piece_classes, q);
                if whole_wins {
                    wins += 1;
                    assert!(may, "the whole wins at {q}, but was ruled out");
                } else if g.wins(0, q) && g.wins(1, q) && !may {
                    ruled_out += 1;
                }
            }
        }
        assert!(
            wins > 0 && ruled_out > 0,
            "{wins} wins, {ruled_out} ruled out"
        );
    }
}
