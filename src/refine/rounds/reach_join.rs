//! Joining pieces back once the rounds of co-safe specs stop (docs/semantics.md, "Joining
//! pieces back"): the rounds as the game `refine::join` works on.
//!
//! A level of joins is a change of the cover like a round's cuts, the other way round: the
//! pieces go, their whole comes, and the cells with transitions into the pieces get
//! transitions into the whole. So the classes and the slot games are brought up to date
//! exactly as after a round ([`Rounds::sync`], [`Rounds::update_games`]): the whole gets its
//! classes from its own exact transitions, its predecessors test just their transitions into
//! it, and each game's winning region is updated from the touched cells to the least fixed
//! point a full solve finds. A whole takes the finest input grid among its pieces (each
//! coarser class is a union of finer ones, so a finer grid never loses a win); the pieces
//! of a whole cut again take the whole's.

use super::super::join::{join_back, pieces_transitions, JoinGame, Joined, Outcomes};
use super::super::{class_view, refine_inputs, Cached, RefineError};
use super::{game_coverage, geo, Rounds};
use crate::abstraction::adaptive::{RefineOperator, RefineStep};
use crate::abstraction::{Abstraction, Backend};
use crate::model::Semantics;
use crate::synthesis::classes::{classes_of, ClassChoice, InputClass};
use std::collections::{BTreeMap, BTreeSet};

impl<B: Backend> Rounds<'_, B> {
    /// Joins pieces back (`refine::join`) while the time budget allows, keeping in reserve
    /// what the final solve costs; what it did to the cover. Only reach games with Split
    /// cuts are joined (a paper task's K_M is not kept from round to round).
    pub(super) fn join_pieces(&mut self) -> Result<Joined, RefineError> {
        if self.any_paper || self.opts.operator != RefineOperator::Split {
            return Ok(Joined::default());
        }
        let mut cuts = std::mem::replace(&mut self.cuts, super::Cuts::new());
        let (t0, budget, reserve) = (self.t0, self.opts.max_seconds, self.reserve);
        let time_left = move |next: f64| t0.elapsed().as_secs_f64() + reserve + next < budget;
        let removed = join_back(self, &mut cuts, &time_left);
        self.cuts = cuts;
        removed
    }

    /// With [`crate::refine::RefineOptions::verify_game`]: the transitions kept through the
    /// rounds and the joins that differ from those computed from scratch.
    pub(super) fn transition_mismatches(&self) -> Result<usize, RefineError> {
        let kept: BTreeSet<(usize, usize)> = self.ad.transitions_kept().into_iter().collect();
        let scratch: BTreeSet<(usize, usize)> = self
            .ad
            .transitions_from_scratch()
            .map_err(|e| geo(self.sys, e))?
            .into_iter()
            .collect();
        Ok(kept.symmetric_difference(&scratch).count())
    }

    /// With [`crate::refine::RefineOptions::verify_game`]: the cells whose cached classes
    /// (brought up to date through the rounds and the joins) differ from the classes computed
    /// from scratch on the whole cover `abs` (state ids → `slots`), per game task.
    pub(super) fn class_mismatches(
        &self,
        abs: &Abstraction,
        slots: &[usize],
    ) -> Result<usize, RefineError> {
        let mut bad = 0;
        for task in self.tasks.iter().filter(|t| t.semantics == Semantics::Game) {
            let Some(cached) = class_view(abs, slots, task, Cached::Shared(&self.cache))? else {
                continue;
            };
            let levels = self.levels.get(&task.grid);
            let mut by_level: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
            for (id, s) in slots.iter().enumerate() {
                let l = levels.and_then(|l| l.get(s)).copied().unwrap_or(0);
                by_level.entry(l).or_default().push(id);
            }
            for (level, ids) in by_level {
                let choice = match task.grid {
                    Some(k) => ClassChoice::Grid(k << level),
                    None => ClassChoice::Components(crate::synthesis::Overlap::FullDim),
                };
                let fresh = classes_of(self.sys, abs, choice, &ids)?;
                for (id, f) in ids.into_iter().zip(fresh) {
                    if !same_classes(&cached[id], &f) {
                        bad += 1;
                    }
                }
            }
        }
        Ok(bad)
    }
}

/// Do two class lists of one cell say the same: per class, its successors and whether it
/// leaves X?
fn same_classes(a: &[InputClass], b: &[InputClass]) -> bool {
    let key = |c: &InputClass| {
        let mut s = c.successors.clone();
        s.sort_unstable();
        s.dedup();
        (s, c.leaves, c.choice)
    };
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| key(x) == key(y))
}

impl<B: Backend> JoinGame<B::C> for Rounds<'_, B> {
    fn outcomes(&self) -> Outcomes {
        self.ad
            .live_slots()
            .map(|s| {
                let bits = self
                    .games
                    .iter()
                    .flatten()
                    .flat_map(|(g, _)| (0..g.nq()).map(move |q| g.wins(s, q)))
                    .collect();
                (s, bits)
            })
            .collect()
    }

    /// Every win: a reach game is solved again after each level, which decides.
    fn joins_wins(&self) -> Vec<bool> {
        let width: usize = self.games.iter().flatten().map(|(g, _)| g.nq()).sum();
        vec![true; width]
    }

    fn coverage(&self) -> Result<Vec<f64>, RefineError> {
        self.games
            .iter()
            .flatten()
            .map(|(g, _)| game_coverage(self.sys, &self.ad, g, &self.measure))
            .collect()
    }

    fn cells(&self) -> usize {
        self.ad.len()
    }

    fn is_live(&self, slot: usize) -> bool {
        self.ad.is_live(slot)
    }

    fn join(&mut self, groups: Vec<(Vec<usize>, B::C)>) -> Result<Vec<Option<usize>>, RefineError> {
        let members: Vec<Vec<usize>> = groups.iter().map(|(g, _)| g.clone()).collect();
        let (slots, _) = self.ad.join(groups).map_err(|e| geo(self.sys, e))?;
        for (group, j) in members.into_iter().zip(&slots) {
            let Some(j) = *j else { continue };
            for by_slot in self.levels.values_mut() {
                if let Some(l) = group.iter().filter_map(|p| by_slot.remove(p)).max() {
                    by_slot.insert(j, l);
                }
            }
            self.removed.extend(group);
        }
        Ok(slots)
    }

    fn cut(
        &mut self,
        picked: &[usize],
        axes: &BTreeMap<usize, usize>,
    ) -> Result<RefineStep, RefineError> {
        let step = self
            .ad
            .refine_with(picked, RefineOperator::Split, axes)
            .map_err(|e| geo(self.sys, e))?;
        self.inherit_levels(&step);
        self.removed.extend(step.removed.iter().copied());
        Ok(step)
    }

    /// As for a picked cell of the rounds ([`refine_inputs`]): a whole whose classes on a
    /// finer grid of its own inputs include one whose successors all win, at a DFA state
    /// where it is relevant and loses, takes that grid. A whole is wider than its pieces, so
    /// a coarse class's image can meet the whole itself where a finer one's does not.
    fn rescue(&mut self, wholes: &[usize]) -> Result<Vec<usize>, RefineError> {
        if !self.opts.refine_inputs || wholes.is_empty() {
            return Ok(Vec::new());
        }
        let start = std::time::Instant::now();
        let (_, won) = refine_inputs(
            self.sys,
            &self.ad,
            self.tasks,
            &self.games,
            wholes,
            &mut self.levels,
            &mut self.cache,
        )?;
        self.class_secs += start.elapsed().as_secs_f64();
        self.refined_inputs.extend(won.iter().copied());
        Ok(won)
    }

    /// A reach win is a least fixed point: wholes joined side by side would each wait for
    /// the other.
    fn independent_levels(&self) -> bool {
        true
    }

    fn neighbours(&self, slot: usize) -> Vec<usize> {
        self.ad.neighbours(slot).collect()
    }

    /// The pairs of the pieces' transitions, both ways, at the last round's seconds per pair
    /// tested (which counts its classes and games as well).
    fn join_secs(&self, pieces: &[usize]) -> f64 {
        self.pair_secs.unwrap_or(0.0) * pieces_transitions(&self.ad, pieces) as f64
    }

    /// From the pieces' cached grid classes (`SlotGame::joined_may_win`), per game task
    /// with an input grid whose pieces share one grid (a whole on a finer grid than a piece
    /// can win where the piece could not) and per DFA state where they win beyond the
    /// accepting ones.
    fn may_keep(&self, pieces: &[usize], want: &[bool]) -> bool {
        let mut base = 0;
        for (task, g) in self.tasks.iter().zip(&self.games) {
            let Some((g, _)) = g else { continue };
            let bits = &want[base.min(want.len())..(base + g.nq()).min(want.len())];
            base += g.nq();
            let Some(cache) = task.grid.and_then(|_| self.cache.get(&task.grid)) else {
                continue;
            };
            let levels = self.levels.get(&task.grid);
            let level = |p: &usize| levels.and_then(|l| l.get(p)).copied().unwrap_or(0);
            let Some(first) = pieces.first() else {
                continue;
            };
            if pieces.iter().any(|p| level(p) != level(first)) {
                continue;
            }
            let Some(classes) = pieces
                .iter()
                .map(|p| cache.get(p))
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let n = classes[0].len();
            if classes.iter().any(|c| c.len() != n) {
                continue;
            }
            for (q, &w) in bits.iter().enumerate() {
                let beyond_accepting = g.rank(*first, q).is_some_and(|r| r > 0);
                if w && beyond_accepting && !g.joined_may_win(pieces, &classes, q) {
                    return false;
                }
            }
        }
        true
    }

    /// As after a round: the classes of the touched cells, then the slot games (and, when
    /// checking, the full solves they must agree with).
    fn solve(&mut self) -> Result<(), RefineError> {
        let touched = self.sync()?;
        self.update_games(&touched);
        if self.opts.verify_game {
            self.solve_full()?;
        }
        Ok(())
    }
}
