//! The rounds of one refinement (docs/refinement.md, "Incremental rounds"): the state kept
//! from round to round — the cover, the input classes by slot, each game task's slot game,
//! the cells' input-grid levels, the best progress so far — and the steps of a round, each a
//! method of [`Rounds`]:
//!
//! 1. [`Rounds::sync`]: bring the classes and the slot games up to date with what the last
//!    refinement changed, and list the touched cells;
//! 2. [`Rounds::update_games`]: update each game's winning region from the touched cells;
//! 3. [`Rounds::solve_full`]: solve the tasks that need the whole cover (paper semantics, and
//!    every game when [`RefineOptions::verify_game`] checks the incremental region);
//! 4. [`Rounds::measure`]: coverage and progress per task, the round's figures;
//! 5. [`Rounds::stop_reason`] and [`Rounds::pick`]: stop, or choose the cells to refine within
//!    the budgets;
//! 6. once the rounds stop, [`Rounds::join_pieces`] (pieces joined back into the cells they
//!    were cut from where no outcome changes, `reach_join`) and [`Rounds::finish`] (the
//!    controllers written out, from one full solve on the last cover); otherwise
//!    [`Rounds::refine_picks`] (finer inputs where they win a cell at once, cuts elsewhere).

use super::join::{Cuts, Joined};
use super::slot_game::{self, SlotGame};
use super::{cut, select};
use super::{
    paper_losing, refine_inputs, solve_game, solve_paper, update_classes, Cached, Delta,
    PhaseSeconds, RefineError, RefineOptions, Refined, SlotClasses, StopReason, Task, TaskGame,
    GAIN_TOL, TRACE_VAR,
};
use crate::abstraction::adaptive::{Adaptive, RefineOperator, RefineStep};
use crate::abstraction::{Abstraction, AbstractionError, Backend, RoundStats};
use crate::model::{Semantics, System};
use crate::polytope::{Norm, Polytope, PolytopeError};
use crate::synthesis::{self, Controller, SynthesisError};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::time::Instant;

mod reach_join;

/// How close the sum of X_0's cell volumes must be to their union's volume (as fractions of
/// X) for the cover to count as a partition.
const PARTITION_TOL: f64 = 1e-9;

/// What the tasks that need the whole cover found this round: the cover as an abstraction
/// with the slot of each state (when it was assembled), and each paper task's controller.
type FullSolve = (Option<(Abstraction, Vec<usize>)>, Vec<Option<Controller>>);

/// One refinement's state from round to round.
pub(super) struct Rounds<'r, B: Backend> {
    sys: &'r System,
    tasks: &'r [Task<'r>],
    opts: &'r RefineOptions<'r>,
    ad: Adaptive<'r, B>,
    /// Input classes per grid choice, by slot; kept across rounds for cells that did not
    /// change.
    cache: HashMap<Option<usize>, HashMap<usize, SlotClasses>>,
    /// Per game task, its winning region on the slots and the bits of its propositions.
    games: Vec<TaskGame>,
    /// The grid choices of the game tasks.
    grids: BTreeSet<Option<usize>>,
    any_paper: bool,
    /// How a coverage is measured on this cover.
    measure: Measure,
    /// Per grid choice, the cells whose input grid is finer than the task's (slot → level:
    /// `K · 2^level` per axis).
    levels: HashMap<Option<usize>, HashMap<usize, u32>>,
    /// Per task, the best (coverage, depth) so far, and the rounds since either grew.
    best: Vec<(f64, f64)>,
    stale: usize,
    /// Disagreements of the slot games with a full solve ([`RefineOptions::verify_game`]).
    mismatches: usize,
    /// The figures of the rounds done.
    rounds: Vec<RoundStats>,
    /// The slots the last refinement replaced, and the cells whose classes it refined.
    removed: Vec<usize>,
    refined_inputs: Vec<usize>,
    /// Seconds per transition pair tested, measured on the last round (its whole time over
    /// its pairs), to keep the next round within the time budget; `None` before one.
    pair_secs: Option<f64>,
    /// Seconds the last round spent before picking (classes and games): what the final solve
    /// costs at most, kept in reserve.
    reserve: f64,
    /// The picks were cut to nothing by the time budget.
    out_of_time: bool,
    /// The cuts of the rounds, to join pieces back once they stop (Split only).
    cuts: Cuts<B::C>,
    /// Seconds spent on input classes so far ([`PhaseSeconds::classes`]).
    class_secs: f64,
    t0: Instant,
}

impl<'r, B: Backend> Rounds<'r, B> {
    /// X_0 on backend `b`, and an empty game per game task.
    pub(super) fn new(
        b: &'r B,
        sys: &'r System,
        tasks: &'r [Task<'r>],
        opts: &'r RefineOptions<'r>,
    ) -> Result<Self, RefineError> {
        let t0 = Instant::now();
        let ad = Adaptive::new(b, sys, opts.split)
            .map_err(|e| geo(sys, e))?
            .ok_or_else(|| AbstractionError::Empty {
                system: sys.name.clone(),
            })?;
        let mut games: Vec<TaskGame> = Vec::with_capacity(tasks.len());
        for task in tasks {
            games.push(match task.semantics {
                Semantics::Game => {
                    let g = SlotGame::new(&task.dfa).map_err(|_| not_a_dfa(task))?;
                    let bits = synthesis::region_bits(sys, &task.dfa, &task.spec.name)?;
                    Some((g, bits))
                }
                Semantics::Paper => None,
            });
        }
        let grids = tasks
            .iter()
            .filter(|t| t.semantics == Semantics::Game)
            .map(|t| t.grid)
            .collect();
        let x_volume = b.x_volume().map_err(|e| geo(sys, e))?;
        let partition = is_partition(sys, &ad, opts.operator, x_volume)?;
        // Beyond the exact dimensions an overlapping cover's union is sampled, every round:
        // the points are drawn once.
        let sampler = if !partition && sys.x.dim() > synthesis::MAX_EXACT_COVERAGE_DIM {
            Some(synthesis::CoverageSampler::new(sys)?)
        } else {
            None
        };
        Ok(Rounds {
            sys,
            tasks,
            opts,
            ad,
            cache: HashMap::new(),
            games,
            grids,
            any_paper: tasks.iter().any(|t| t.semantics == Semantics::Paper),
            measure: Measure {
                x_volume,
                partition,
                sampler,
            },
            levels: HashMap::new(),
            best: vec![(f64::NEG_INFINITY, f64::NEG_INFINITY); tasks.len()],
            stale: 0,
            mismatches: 0,
            rounds: Vec::new(),
            removed: Vec::new(),
            refined_inputs: Vec::new(),
            pair_secs: None,
            reserve: 0.0,
            out_of_time: false,
            cuts: Cuts::new(),
            class_secs: 0.0,
            t0,
        })
    }

    /// Runs rounds until one stops (see the module docs).
    pub(super) fn run(mut self) -> Result<Refined, RefineError> {
        loop {
            let t_round = Instant::now();
            let touched = self.sync()?;
            let t_classes = t_round.elapsed().as_secs_f64();
            let work = self.update_games(&touched);
            let t_game = t_round.elapsed().as_secs_f64();
            let (full, paper) = self.solve_full()?;
            let (progress, mut stats) = self.measure(&full, &paper)?;
            let stop = self.stop_reason(&progress, &stats);
            let picks = match stop {
                Some(_) => Vec::new(),
                None => self.pick(&paper, &full, &stats),
            };
            let stop = stop.or(picks.is_empty().then_some(if self.out_of_time {
                StopReason::Time
            } else {
                StopReason::Nothing
            }));
            if let Some(reason) = stop {
                let t_join = Instant::now();
                let joined = self.join_pieces()?;
                return self.finish(reason, full, paper, stats, t_round, (joined, t_join));
            }
            let t_sel = t_round.elapsed().as_secs_f64();
            let step = self.refine_picks(picks)?;
            if std::env::var_os(TRACE_VAR).is_some() {
                eprintln!(
                    "trace: round {}: classes {t_classes:.4} game {:.4} select {:.4} refine {:.4} (cells {}, touched {}, game states checked {}, won {}, lost {}, pairs {}, inputs refined {})",
                    stats.round,
                    t_game - t_classes,
                    t_sel - t_game,
                    t_round.elapsed().as_secs_f64() - t_sel,
                    self.ad.len(),
                    touched.len(),
                    work.checked,
                    work.won,
                    work.lost,
                    step.pairs_tested,
                    self.refined_inputs.len()
                );
            }
            self.removed.extend(step.removed);
            stats.refined = step.refined;
            stats.refined_inputs = self.refined_inputs.len();
            stats.seconds = t_round.elapsed().as_secs_f64();
            self.pair_secs = Some(stats.seconds / step.pairs_tested.max(1) as f64);
            self.reserve = t_game;
            if let Some(f) = self.opts.round_done {
                f(&stats);
            }
            self.rounds.push(stats);
        }
    }

    /// Drops the replaced slots from the classes and the games, adds the created ones to the
    /// games, recomputes the classes of the touched cells on the part of the cover they need
    /// ([`Adaptive::sub_abstraction`]); returns the touched cells, with those whose classes
    /// were refined in the last round, sorted.
    fn sync(&mut self) -> Result<Vec<usize>, RefineError> {
        let changes = self.ad.take_dirty();
        let removed = std::mem::take(&mut self.removed);
        for &p in &removed {
            for by_slot in self.cache.values_mut() {
                by_slot.remove(&p);
            }
            for (g, _) in self.games.iter_mut().flatten() {
                g.remove(p);
            }
        }
        for (task, g) in self.tasks.iter().zip(self.games.iter_mut()) {
            if let Some((g, bits)) = g {
                for &s in &changes.created {
                    g.add(&task.dfa, s, synthesis::letter_of(bits, self.ad.labels(s)))
                        .map_err(|_| not_a_dfa(task))?;
                }
            }
        }
        let mut touched: Vec<usize> = changes.dirty.iter().copied().collect();
        if !touched.is_empty() && !self.grids.is_empty() {
            let start = Instant::now();
            let gone: BTreeSet<usize> = removed.iter().copied().collect();
            let (sub, sub_slots) = self.ad.sub_abstraction(&touched);
            for &grid in &self.grids {
                update_classes(
                    self.sys,
                    &sub,
                    &sub_slots,
                    &Delta {
                        changes: &changes,
                        removed: &gone,
                    },
                    grid,
                    self.levels.get(&grid),
                    self.cache.entry(grid).or_default(),
                )?;
            }
            self.class_secs += start.elapsed().as_secs_f64();
        }
        // Cells whose classes were replaced by finer ones are touched too.
        touched.extend(std::mem::take(&mut self.refined_inputs));
        touched.sort_unstable();
        touched.dedup();
        Ok(touched)
    }

    /// Updates each game task's winning region from the touched cells; the work done.
    fn update_games(&mut self, touched: &[usize]) -> slot_game::Work {
        let mut work = slot_game::Work::default();
        let empty = HashMap::new();
        for (task, g) in self.tasks.iter().zip(self.games.iter_mut()) {
            if let Some((g, _)) = g {
                let classes = self.cache.get(&task.grid).unwrap_or(&empty);
                let w = g.update(classes, touched, |s| self.ad.predecessors(s));
                work.checked += w.checked;
                work.lost += w.lost;
                work.won += w.won;
            }
        }
        work
    }

    /// Paper tasks (K_M looks one step ahead) are solved on the whole cover; with
    /// [`RefineOptions::verify_game`] so is every game, to count the slot games' mismatches.
    fn solve_full(&mut self) -> Result<FullSolve, RefineError> {
        let full = (self.any_paper || self.opts.verify_game).then(|| self.ad.abstraction());
        let mut paper: Vec<Option<Controller>> = vec![None; self.tasks.len()];
        if let Some((abs, slots)) = &full {
            for (i, task) in self.tasks.iter().enumerate() {
                if task.semantics == Semantics::Paper {
                    paper[i] = Some(solve_paper(self.sys, abs, task)?);
                }
            }
            if self.opts.verify_game {
                for (task, g) in self.tasks.iter().zip(&self.games) {
                    if let Some((g, _)) = g {
                        let c =
                            solve_game(self.sys, abs, slots, task, Cached::Shared(&self.cache))?;
                        self.mismatches += game_mismatches(g, &c, slots);
                    }
                }
            }
        }
        Ok((full, paper))
    }

    /// Per task, the coverage and the volume of winning product states beyond the initial
    /// ones (progress: a spec that needs several steps wins deep states first); updates the
    /// best progress and the rounds without gain; the round's figures.
    fn measure(
        &mut self,
        full: &Option<(Abstraction, Vec<usize>)>,
        paper: &[Option<Controller>],
    ) -> Result<(Vec<(f64, f64)>, RoundStats), RefineError> {
        let ad = &self.ad;
        let cover_volume: f64 = ad
            .live_slots()
            .map(|s| ad.volume(s))
            .sum::<f64>()
            .max(f64::MIN_POSITIVE);
        let mut progress: Vec<(f64, f64)> = Vec::with_capacity(self.tasks.len());
        for (g, c) in self.games.iter().zip(paper) {
            progress.push(match (g, c) {
                (Some((g, _)), _) => (
                    game_coverage(self.sys, ad, g, &self.measure)?,
                    game_depth(ad, g) / cover_volume,
                ),
                (None, Some(c)) => (c.coverage, paper_depth(ad, c, full) / cover_volume),
                (None, None) => (0.0, 0.0),
            });
        }
        let gained = progress
            .iter()
            .zip(&self.best)
            .any(|(p, b)| p.0 > b.0 + GAIN_TOL || p.1 > b.1 + GAIN_TOL);
        for (b, p) in self.best.iter_mut().zip(&progress) {
            b.0 = b.0.max(p.0);
            b.1 = b.1.max(p.1);
        }
        self.stale = if gained { 0 } else { self.stale + 1 };
        let mut stats = self.cover_stats(self.rounds.len())?;
        stats.coverage = self
            .tasks
            .iter()
            .zip(&progress)
            .map(|(t, p)| (t.spec.name.clone(), p.0))
            .collect();
        Ok((progress, stats))
    }

    /// The figures of the cover as it is, as round `round` (no coverage, nothing refined or
    /// joined, no seconds yet).
    fn cover_stats(&self, round: usize) -> Result<RoundStats, RefineError> {
        let ad = &self.ad;
        let (max_d, min_d) = ad.diameters(Norm::Inf).map_err(|e| geo(self.sys, e))?;
        Ok(RoundStats {
            round,
            states: ad.len() + usize::from(ad.has_gap()),
            transitions: ad.n_transitions(),
            coverage: Vec::new(),
            max_diameter: max_d,
            min_diameter: min_d,
            refined: 0,
            refined_inputs: 0,
            joined: 0,
            seconds: 0.0,
        })
    }

    /// Why the rounds stop after this one, if they do: the target, a budget, or patience.
    fn stop_reason(&self, progress: &[(f64, f64)], stats: &RoundStats) -> Option<StopReason> {
        let opts = self.opts;
        if progress
            .iter()
            .all(|p| p.0 >= opts.target_coverage - GAIN_TOL)
        {
            Some(StopReason::Target)
        } else if stats.states >= opts.state_budget {
            Some(StopReason::States)
        } else if stats.transitions >= opts.max_transitions {
            Some(StopReason::Transitions)
        } else if self.t0.elapsed().as_secs_f64() >= opts.max_seconds {
            Some(StopReason::Time)
        } else if self.stale >= opts.patience.max(1) {
            Some(StopReason::NoGain)
        } else {
            None
        }
    }

    /// The cells to refine: every task's frontier (`select`), in priority order, within the
    /// state budget and the estimated transition budget (at least one).
    fn pick(
        &mut self,
        paper: &[Option<Controller>],
        full: &Option<(Abstraction, Vec<usize>)>,
        stats: &RoundStats,
    ) -> Vec<usize> {
        let (ad, opts) = (&self.ad, self.opts);
        let mut picked = BTreeSet::new();
        for ((g, c), task) in self.games.iter().zip(paper).zip(self.tasks) {
            match (g, c, full) {
                (Some((g, _)), _, _) => {
                    let sel = select::frontier(ad, g);
                    // With an input grid the game is monotone under refinement: when no
                    // losing state can step into a winning one, no piece of any cell can ever
                    // win (docs/refinement.md, "Selection"), so the task asks for nothing.
                    if sel.frontier || task.grid.is_none() {
                        picked.extend(sel.cells);
                    }
                }
                (None, Some(c), Some((abs, slots))) => {
                    picked.extend(paper_losing(abs, c).cells.into_iter().map(|id| slots[id]))
                }
                _ => {}
            }
        }
        let mut picked: Vec<usize> = picked.into_iter().collect();
        select::prioritise(ad, &mut picked);
        // A pick adds at least one state: stay within the budget.
        picked.truncate(opts.state_budget.saturating_sub(stats.states));
        // And transitions, estimated per pick: the first picks (largest first) go.
        let room = opts.max_transitions.saturating_sub(stats.transitions);
        let mut spent = 0usize;
        let keep = picked
            .iter()
            .take_while(|&&s| {
                spent =
                    spent.saturating_add(super::estimated_transitions(ad.degree(s), opts.operator));
                spent <= room
            })
            .count()
            .max(1);
        picked.truncate(keep);
        // And time: the next round costs about its new pairs at the last round's rate, and
        // the final solve about what this round's classes and games cost.
        if let Some(rate) = self.pair_secs {
            let left = opts.max_seconds - self.t0.elapsed().as_secs_f64() - 2.0 * self.reserve;
            let mut spent = 0.0;
            let fit = picked
                .iter()
                .take_while(|&&s| {
                    let pairs = super::estimated_transitions(ad.degree(s), opts.operator);
                    spent += rate * pairs as f64;
                    spent <= left
                })
                .count();
            let cut_all = fit == 0 && !picked.is_empty();
            picked.truncate(fit);
            self.out_of_time = cut_all;
        }
        picked
    }

    /// The result: the controllers written out come from the full solve on the last cover
    /// (least ranks, every entry's inputs), with the last round's figures, and a last row for
    /// the joining when it removed cells (`joined`, and when it started).
    fn finish(
        mut self,
        reason: StopReason,
        full: Option<(Abstraction, Vec<usize>)>,
        paper: Vec<Option<Controller>>,
        mut stats: RoundStats,
        t_round: Instant,
        (joined, t_join): (Joined, Instant),
    ) -> Result<Refined, RefineError> {
        // A joining that changed the cover, even one undone to the same cells, leaves them in
        // new slots: the cover assembled before it is stale (its slots have no classes).
        let (mut abs, slots) = match full.filter(|_| !joined.changed) {
            Some(f) => f,
            None => self.ad.abstraction(),
        };
        let mut class_mismatches = 0;
        if self.opts.verify_game {
            self.mismatches += self.transition_mismatches()?;
            class_mismatches = self.class_mismatches(&abs, &slots)?;
        }
        let mut controllers = Vec::with_capacity(self.tasks.len());
        for (i, (task, c)) in self.tasks.iter().zip(paper).enumerate() {
            // The last task of a grid takes its classes out of the cache.
            let last = !self.tasks[i + 1..].iter().any(|t| t.grid == task.grid);
            let cache = if last {
                Cached::Owned(&mut self.cache)
            } else {
                Cached::Shared(&self.cache)
            };
            controllers.push(match c {
                Some(c) => c,
                None => solve_game(self.sys, &abs, &slots, task, cache)?,
            });
        }
        let coverage = self
            .tasks
            .iter()
            .zip(&controllers)
            .map(|(t, c)| (t.spec.name.clone(), c.coverage))
            .collect();
        let mut rounds = std::mem::take(&mut self.rounds);
        if joined.removed > 0 {
            // The round as it stopped, then the cover the joining left.
            stats.seconds = (t_join - t_round).as_secs_f64();
            if let Some(f) = self.opts.round_done {
                f(&stats);
            }
            rounds.push(stats);
            let mut last = self.cover_stats(rounds.len())?;
            last.coverage = coverage;
            last.joined = joined.removed;
            last.seconds = t_join.elapsed().as_secs_f64();
            stats = last;
        } else {
            stats.coverage = coverage;
            stats.seconds = t_round.elapsed().as_secs_f64();
        }
        if let Some(f) = self.opts.round_done {
            f(&stats);
        }
        rounds.push(stats);
        abs.rounds = rounds;
        let input_grids = self
            .tasks
            .iter()
            .map(|t| {
                let k = t.grid.filter(|_| t.semantics == Semantics::Game)?;
                let lv = self.levels.get(&t.grid);
                Some(
                    slots
                        .iter()
                        .map(|s| k << lv.and_then(|l| l.get(s)).copied().unwrap_or(0))
                        .collect(),
                )
            })
            .collect();
        Ok(Refined {
            abstraction: abs,
            controllers,
            stop: reason,
            input_grids,
            phases: PhaseSeconds::of(
                self.t0.elapsed().as_secs_f64(),
                self.ad.build_seconds(),
                self.class_secs,
            ),
            game_mismatches: self.mismatches,
            class_mismatches,
        })
    }

    /// Refines the picks: where a finer input grid alone wins a picked cell, its inputs
    /// ([`refine_inputs`]); the others are cut ([`Adaptive::refine`]), and their pieces keep
    /// their parent's input grid.
    fn refine_picks(&mut self, picks: Vec<usize>) -> Result<RefineStep, RefineError> {
        let picks = if self.opts.refine_inputs {
            let start = Instant::now();
            let (geometric, inputs) = refine_inputs(
                self.sys,
                &self.ad,
                self.tasks,
                &self.games,
                &picks,
                &mut self.levels,
                &mut self.cache,
            )?;
            self.class_secs += start.elapsed().as_secs_f64();
            self.refined_inputs = inputs;
            geometric
        } else {
            picks
        };
        let step = match self.opts.operator {
            RefineOperator::Split => {
                let games: Vec<_> = self
                    .tasks
                    .iter()
                    .zip(&self.games)
                    .filter_map(|(t, g)| Some((&g.as_ref()?.0, self.cache.get(&t.grid)?)))
                    .collect();
                let axes: BTreeMap<usize, usize> = picks
                    .iter()
                    .copied()
                    .zip(cut::cut_axes(self.sys, &self.ad, &games, &picks))
                    .filter_map(|(s, a)| Some((s, a?)))
                    .collect();
                let wholes = Cuts::wholes(&self.ad, &picks, &axes);
                let step = self
                    .ad
                    .refine_with(&picks, RefineOperator::Split, &axes)
                    .map_err(|e| geo(self.sys, e))?;
                self.cuts.record(&self.ad, wholes, &step);
                step
            }
            op => self.ad.refine(&picks, op).map_err(|e| geo(self.sys, e))?,
        };
        self.inherit_levels(&step);
        Ok(step)
    }

    /// The pieces of a cut keep their parent's input grid.
    fn inherit_levels(&mut self, step: &RefineStep) {
        for by_slot in self.levels.values_mut() {
            for (p, cs) in &step.children {
                if let Some(l) = by_slot.remove(p) {
                    for &c in cs {
                        by_slot.insert(c, l);
                    }
                }
            }
        }
    }
}

/// A geometry failure while refining `sys`.
fn geo(sys: &System, e: PolytopeError) -> AbstractionError {
    AbstractionError::Geometry {
        system: sys.name.clone(),
        source: e,
    }
}

/// A game task whose automaton is not a DFA.
fn not_a_dfa(task: &Task) -> SynthesisError {
    SynthesisError::NotADfa {
        spec: task.spec.name.clone(),
    }
}

/// Is the cover a partition (cells never overlap), so that a coverage is a sum of volumes?
/// Split keeps X_0's cells apart; X_0 is checked once (exactly up to 3-D; beyond, the union
/// is sampled and cannot tell, so it counts as overlapping).
fn is_partition<B: Backend>(
    sys: &System,
    ad: &Adaptive<B>,
    op: RefineOperator,
    x_volume: f64,
) -> Result<bool, RefineError> {
    if op != RefineOperator::Split || sys.x.dim() > synthesis::MAX_EXACT_COVERAGE_DIM {
        return Ok(false);
    }
    let polys: Vec<Polytope> = ad.live_slots().map(|s| ad.poly(s).clone()).collect();
    let (union, _) = synthesis::coverage(sys, &polys)?;
    let sum: f64 = ad.live_slots().map(|s| ad.volume(s)).sum::<f64>() / x_volume;
    Ok((sum - union).abs() <= PARTITION_TOL * sum.max(1.0))
}

/// How the rounds measure a coverage.
struct Measure {
    x_volume: f64,
    /// The cover is a partition: a coverage is a sum of volumes.
    partition: bool,
    /// The points of a sampled union, drawn once (an overlapping cover beyond
    /// [`synthesis::MAX_EXACT_COVERAGE_DIM`]).
    sampler: Option<synthesis::CoverageSampler>,
}

/// The coverage of a game task from its slot game: the winning initial cells' share of X
/// (a sum of volumes on a partition, the exact or sampled union otherwise).
fn game_coverage<B: Backend>(
    sys: &System,
    ad: &Adaptive<B>,
    g: &SlotGame,
    measure: &Measure,
) -> Result<f64, RefineError> {
    let won = ad.live_slots().filter(|&s| g.wins(s, g.initial(s)));
    if measure.partition {
        // `0.0 +`: an empty sum of floats is -0.0, which would print as "-0.00 %".
        let v: f64 = 0.0 + won.map(|s| ad.volume(s)).sum::<f64>();
        return Ok((v / measure.x_volume.max(f64::MIN_POSITIVE)).clamp(0.0, 1.0));
    }
    let polys: Vec<Polytope> = won.map(|s| ad.poly(s).clone()).collect();
    Ok(match &measure.sampler {
        Some(sampler) => sampler.share(&polys)?.0,
        None => synthesis::coverage(sys, &polys)?.0,
    })
}

/// The volume of a game task's winning product states of positive rank.
fn game_depth<B: Backend>(ad: &Adaptive<B>, g: &SlotGame) -> f64 {
    ad.live_slots()
        .map(|s| {
            let n = (0..g.nq())
                .filter(|&q| g.rank(s, q).is_some_and(|r| r > 0))
                .count();
            n as f64 * ad.volume(s)
        })
        .sum()
}

/// The volume of a paper controller's entries of positive rank.
fn paper_depth<B: Backend>(
    ad: &Adaptive<B>,
    c: &Controller,
    full: &Option<(Abstraction, Vec<usize>)>,
) -> f64 {
    let Some((_, slots)) = full else { return 0.0 };
    c.entries
        .iter()
        .filter(|e| e.rank > 0)
        .map(|e| ad.volume(slots[e.state]))
        .sum()
}

/// Product states (non-accepting) on which the slot game and a full solve disagree.
fn game_mismatches(g: &SlotGame, c: &Controller, slots: &[usize]) -> usize {
    let dfa = &c.automaton;
    let mut bad = 0;
    for (id, &s) in slots.iter().enumerate() {
        for q in 0..g.nq() {
            if dfa.states[q].accepting {
                continue;
            }
            if g.wins(s, q) != c.entry(id, q).is_some() {
                bad += 1;
            }
        }
    }
    bad
}
