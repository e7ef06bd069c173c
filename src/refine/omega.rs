//! The rounds of refinement for specs beyond co-safe (docs/refinement.md, "Specs that hold
//! forever"): safety, Büchi and co-Büchi games, with or without a discrete input.
//!
//! Each round assembles the whole cover, computes its input classes and solves every task's
//! game in full (`synthesis::omega_game`, the solver of the uniform A_M), so the controllers
//! of the last round are those written out. The picks come from `omega_select`; the cover is
//! refined by Split (a partition), whose pieces keep their parent's mode per value.

use super::join::{join_back, pieces_transitions, Cuts, JoinGame, Outcomes};
use super::omega_select::Product;
use super::{
    PhaseSeconds, RefineError, RefineOptions, Refined, StopReason, Task, GAIN_TOL, TRACE_VAR,
};
use crate::abstraction::adaptive::{Adaptive, RefineOperator, RefineStep};
use crate::abstraction::{Abstraction, AbstractionError, Backend, RoundStats};
use crate::ltl::omega::{Acceptance, OmegaDfa};
use crate::model::{SpecBody, System};
use crate::polytope::{Norm, PolytopeError};
use crate::synthesis::classes::{classes, ClassChoice};
use crate::synthesis::{self, Controller, Overlap, SynthesisError};
use std::cell::Cell;
use std::collections::BTreeMap;
use std::time::Instant;

/// Cells are never cut below this share of X's largest side (infinity-norm diameter): a
/// sliver thinner than that cannot pay for its transitions, and the rounds must end.
pub const MIN_DIAMETER_SHARE: f64 = 1.0 / 512.0;

/// Is the task's spec beyond co-safe (its game is a safety, Büchi or co-Büchi game)?
pub(super) fn is_omega(task: &Task) -> Result<bool, RefineError> {
    match &task.spec.body {
        SpecBody::Ltl(f) => Ok(crate::ltl::fragment::fragment(f)?.is_some()),
        SpecBody::Runs(_) => Ok(false),
    }
}

/// One task solved on a cover: its controller and the cells (state ids) it asks to cut.
pub(super) struct Solved {
    pub(super) controller: Controller,
    /// `(state id, survival, axis to cut along)`.
    picks: Vec<(usize, usize, usize)>,
    /// The volume of the undecided cells weighted by their survival, over X's volume: how
    /// far plays get before they fail (progress while nothing wins yet).
    depth: f64,
}

/// The whole cover assembled and every task solved on it.
pub(super) struct Solve {
    /// The cover's abstraction.
    pub abs: Abstraction,
    /// Per state id, its slot in the cover.
    pub slots: Vec<usize>,
    /// Per task, its solve.
    pub solved: Vec<Solved>,
}

/// Assembles the cover of `ad` and solves every task on it.
fn solve_cover<B: Backend>(
    sys: &System,
    ad: &Adaptive<B>,
    tasks: &[Task],
    class_secs: &Cell<f64>,
) -> Result<Solve, RefineError> {
    let (abs, slots) = ad.abstraction();
    let boxes: Vec<CellBox> = slots
        .iter()
        .map(|&s| {
            let (lo, hi) = ad.bbox(s);
            (lo.to_vec(), hi.to_vec())
        })
        .collect();
    let images: Vec<Vec<CellBox>> = slots.iter().map(|&s| ad.image_boxes(s)).collect();
    let geometry = Geometry {
        boxes: &boxes,
        images: &images,
    };
    let solved: Vec<Solved> = tasks
        .iter()
        .map(|t| solve(sys, &abs, &geometry, t, class_secs))
        .collect::<Result<_, _>>()?;
    Ok(Solve { abs, slots, solved })
}

/// The figures of a round on the cover of `ad` (nothing refined or joined yet, no seconds).
fn round_stats<B: Backend>(
    round: usize,
    ad: &Adaptive<B>,
    abs: &Abstraction,
    tasks: &[Task],
    solved: &[Solved],
) -> Result<RoundStats, PolytopeError> {
    let (max_diameter, min_diameter) = ad.diameters(Norm::Inf)?;
    Ok(RoundStats {
        round,
        states: abs.cells.len() + usize::from(abs.remainder.is_some()),
        transitions: abs.transitions.len(),
        coverage: tasks
            .iter()
            .zip(solved)
            .map(|(t, s)| (t.spec.name.clone(), s.controller.coverage))
            .collect(),
        max_diameter,
        min_diameter,
        refined: 0,
        refined_inputs: 0,
        joined: 0,
        seconds: 0.0,
    })
}

/// Runs the rounds on backend `b` (see the module docs).
pub(super) fn run<B: Backend>(
    b: &B,
    sys: &System,
    tasks: &[Task],
    opts: &RefineOptions,
) -> Result<Refined, RefineError> {
    let t0 = Instant::now();
    let geo = |e: PolytopeError| AbstractionError::Geometry {
        system: sys.name.clone(),
        source: e,
    };
    let mut ad = Adaptive::new(b, sys, opts.split)
        .map_err(geo)?
        .ok_or_else(|| AbstractionError::Empty {
            system: sys.name.clone(),
        })?;
    let floor = MIN_DIAMETER_SHARE * x_side(sys);
    let mut rounds: Vec<RoundStats> = Vec::new();
    let mut best = vec![(f64::NEG_INFINITY, f64::NEG_INFINITY); tasks.len()];
    let mut stale = 0usize;
    // Seconds per transition of the last round, to keep the next one in the time budget.
    let mut rate: Option<f64> = None;
    let mut cuts = Cuts::new();
    // The seconds spent on input classes ([`PhaseSeconds::classes`]).
    let class_secs = Cell::new(0.0);
    let solve_all = |ad: &Adaptive<B>| solve_cover(sys, ad, tasks, &class_secs);
    loop {
        let t_round = Instant::now();
        let Solve { abs, slots, solved } = solve_all(&ad)?;
        let t_solve = t_round.elapsed().as_secs_f64();
        let mut stats = round_stats(rounds.len(), &ad, &abs, tasks, &solved).map_err(geo)?;
        let mut gained = false;
        for (b, s) in best.iter_mut().zip(&solved) {
            gained |= s.controller.coverage > b.0 + GAIN_TOL || s.depth > b.1 + GAIN_TOL;
            b.0 = b.0.max(s.controller.coverage);
            b.1 = b.1.max(s.depth);
        }
        stale = if gained { 0 } else { stale + 1 };
        let elapsed = t0.elapsed().as_secs_f64();
        let mut stop = stop_of(opts, &solved, &stats, elapsed, stale);
        let mut picks: Vec<(usize, usize)> = Vec::new();
        if stop.is_none() {
            picks = merge_picks(&ad, &slots, &solved, floor);
            let left = opts.max_seconds - elapsed - t_solve;
            let out_of_time = within_budgets(&ad, opts, &stats, rate, left, &mut picks);
            if picks.is_empty() {
                stop = Some(if out_of_time {
                    StopReason::Time
                } else {
                    StopReason::Nothing
                });
            }
        }
        if let Some(reason) = stop {
            stats.seconds = t_round.elapsed().as_secs_f64();
            if let Some(f) = opts.round_done {
                f(&stats);
            }
            rounds.push(stats);
            let deadline = (t0, opts.max_seconds);
            let last = Solve { abs, slots, solved };
            let geo = |e| geo(e).into();
            let pace = (rate, t_solve);
            let mut out = finish(
                &mut ad, &mut cuts, last, &solve_all, deadline, pace, &geo, tasks, opts, rounds,
                reason,
            )?;
            out.phases = PhaseSeconds::of(
                t0.elapsed().as_secs_f64(),
                ad.build_seconds(),
                class_secs.get(),
            );
            return Ok(out);
        }
        let slots: Vec<usize> = picks.iter().map(|&(s, _)| s).collect();
        let axes = picks.iter().copied().collect();
        let wholes = Cuts::wholes(&ad, &slots, &axes);
        let step = ad
            .refine_with(&slots, RefineOperator::Split, &axes)
            .map_err(geo)?;
        cuts.record(&ad, wholes, &step);
        stats.refined = step.refined;
        stats.seconds = t_round.elapsed().as_secs_f64();
        rate = Some(stats.seconds / (stats.transitions.max(1) as f64));
        if std::env::var_os(TRACE_VAR).is_some() {
            eprintln!(
                "trace: round {}: solve {t_solve:.4} refine {:.4} (cells {}, picked {})",
                stats.round,
                stats.seconds - t_solve,
                ad.len(),
                picks.len()
            );
        }
        if let Some(f) = opts.round_done {
            f(&stats);
        }
        rounds.push(stats);
    }
}

/// After the last round: joins pieces back (`join`), records the joining as a last row of
/// the rounds when it removed cells, and returns the cover and its controllers. `pace`: the
/// last rounds' seconds per transition and the last solve's seconds, which every level
/// repeats.
#[allow(
    clippy::too_many_arguments,
    reason = "the state of `run` at its stop, handed over once"
)]
fn finish<B: Backend>(
    ad: &mut Adaptive<B>,
    cuts: &mut Cuts<B::C>,
    last: Solve,
    solve_all: &dyn Fn(&Adaptive<B>) -> Result<Solve, RefineError>,
    (t0, budget): (Instant, f64),
    (rate, solve_secs): (Option<f64>, f64),
    geo: &dyn Fn(PolytopeError) -> RefineError,
    tasks: &[Task],
    opts: &RefineOptions,
    mut rounds: Vec<RoundStats>,
    reason: StopReason,
) -> Result<Refined, RefineError> {
    let t_join = Instant::now();
    let time_left = |next: f64| t0.elapsed().as_secs_f64() + solve_secs + next < budget;
    let mut game = OmegaJoin {
        ad,
        last,
        solve_all,
        geo,
        rate,
    };
    let removed = join_back(&mut game, cuts, &time_left)?.removed;
    let OmegaJoin { ad, last, .. } = game;
    let Solve {
        mut abs, solved, ..
    } = last;
    if removed > 0 {
        let mut stats = round_stats(rounds.len(), ad, &abs, tasks, &solved).map_err(geo)?;
        stats.joined = removed;
        stats.seconds = t_join.elapsed().as_secs_f64();
        if let Some(f) = opts.round_done {
            f(&stats);
        }
        rounds.push(stats);
    }
    abs.rounds = rounds;
    Ok(Refined {
        abstraction: abs,
        controllers: solved.into_iter().map(|s| s.controller).collect(),
        stop: reason,
        input_grids: vec![None; tasks.len()],
        // Set by `run`, which holds the clocks.
        phases: PhaseSeconds::default(),
        game_mismatches: 0,
        class_mismatches: 0,
    })
}

/// The cover of a spec beyond co-safe while its pieces are joined back: each solve assembles
/// the whole cover and solves every task in full.
struct OmegaJoin<'j, 'a, B: Backend> {
    ad: &'j mut Adaptive<'a, B>,
    /// The last solve of the cover.
    last: Solve,
    solve_all: &'j dyn Fn(&Adaptive<B>) -> Result<Solve, RefineError>,
    geo: &'j dyn Fn(PolytopeError) -> RefineError,
    /// Seconds per transition of the last round (`None` before one).
    rate: Option<f64>,
}

impl<B: Backend> JoinGame<B::C> for OmegaJoin<'_, '_, B> {
    fn outcomes(&self) -> Outcomes {
        let (slots, solved) = (&self.last.slots, &self.last.solved);
        let widths: Vec<usize> = solved
            .iter()
            .map(|s| s.controller.automaton.states.len())
            .collect();
        let total: usize = widths.iter().sum();
        let mut out: Outcomes = slots.iter().map(|&s| (s, vec![false; total])).collect();
        let mut base = 0;
        for (s, &nq) in solved.iter().zip(&widths) {
            for e in &s.controller.entries {
                if let Some(v) = slots.get(e.state).and_then(|slot| out.get_mut(slot)) {
                    v[base + e.q] = true;
                }
            }
            base += nq;
        }
        out
    }

    /// Safety wins only: a whole can break the progress a Büchi or co-Büchi strategy needs.
    fn joins_wins(&self) -> Vec<bool> {
        self.last
            .solved
            .iter()
            .flat_map(|s| {
                let ok = s.controller.acceptance == Acceptance::Safety;
                std::iter::repeat_n(ok, s.controller.automaton.states.len())
            })
            .collect()
    }

    fn coverage(&self) -> Result<Vec<f64>, RefineError> {
        Ok(self
            .last
            .solved
            .iter()
            .map(|s| s.controller.coverage)
            .collect())
    }

    fn cells(&self) -> usize {
        self.ad.len()
    }

    fn is_live(&self, slot: usize) -> bool {
        self.ad.is_live(slot)
    }

    fn join(&mut self, groups: Vec<(Vec<usize>, B::C)>) -> Result<Vec<Option<usize>>, RefineError> {
        Ok(self.ad.join(groups).map_err(self.geo)?.0)
    }

    fn cut(
        &mut self,
        picked: &[usize],
        axes: &BTreeMap<usize, usize>,
    ) -> Result<RefineStep, RefineError> {
        self.ad
            .refine_with(picked, RefineOperator::Split, axes)
            .map_err(self.geo)
    }

    fn solve(&mut self) -> Result<(), RefineError> {
        self.last = (self.solve_all)(self.ad)?;
        Ok(())
    }

    /// A safety win is checked whole by whole against the post-fixed point (the module
    /// docs of `join`): every joinable group at once.
    fn independent_levels(&self) -> bool {
        false
    }

    fn neighbours(&self, slot: usize) -> Vec<usize> {
        self.ad.neighbours(slot).collect()
    }

    /// The pieces' transitions, both ways, at the last round's seconds per transition.
    fn join_secs(&self, pieces: &[usize]) -> f64 {
        self.rate.unwrap_or(0.0) * pieces_transitions(self.ad, pieces) as f64
    }

    /// Nothing: the rounds of these specs never refine input classes.
    fn rescue(&mut self, _wholes: &[usize]) -> Result<Vec<usize>, RefineError> {
        Ok(Vec::new())
    }
}

/// Cuts the picks to the state budget, the estimated transition budget and the time left:
/// the next round costs about its transitions at this round's `rate` (seconds per
/// transition; the whole cover is solved again), with this round's solve kept in reserve
/// (`left` is what remains after it). True when the time cut every pick.
fn within_budgets<B: Backend>(
    ad: &Adaptive<B>,
    opts: &RefineOptions,
    stats: &RoundStats,
    rate: Option<f64>,
    left: f64,
    picks: &mut Vec<(usize, usize)>,
) -> bool {
    picks.truncate(opts.state_budget.saturating_sub(stats.states));
    let room = opts.max_transitions.saturating_sub(stats.transitions);
    let (mut spent, mut secs) = (0usize, stats.transitions as f64);
    let keep = picks
        .iter()
        .take_while(|&&(s, _)| {
            let add = super::estimated_transitions(ad.degree(s), RefineOperator::Split);
            spent = spent.saturating_add(add);
            secs += add as f64;
            spent <= room && rate.is_none_or(|r| r * secs <= left)
        })
        .count();
    let timed_out = keep == 0 && !picks.is_empty() && rate.is_some_and(|r| r * secs > left);
    picks.truncate(keep);
    timed_out
}

/// Why the rounds stop after this one, if they do: the target, a budget, or patience.
fn stop_of(
    opts: &RefineOptions,
    solved: &[Solved],
    stats: &RoundStats,
    elapsed: f64,
    stale: usize,
) -> Option<StopReason> {
    if solved
        .iter()
        .all(|s| s.controller.coverage >= opts.target_coverage - GAIN_TOL)
    {
        Some(StopReason::Target)
    } else if stats.states >= opts.state_budget {
        Some(StopReason::States)
    } else if stats.transitions >= opts.max_transitions {
        Some(StopReason::Transitions)
    } else if elapsed >= opts.max_seconds {
        Some(StopReason::Time)
    } else if stale >= opts.patience.max(1) {
        Some(StopReason::NoGain)
    } else {
        None
    }
}

/// The largest side of X's bounding box.
fn x_side(sys: &System) -> f64 {
    sys.x
        .bounding_box()
        .map(|bb| {
            bb.lo
                .iter()
                .zip(&bb.hi)
                .map(|(l, h)| h - l)
                .fold(0.0f64, f64::max)
        })
        .unwrap_or(0.0)
}

/// Every task's picks as slots, deduplicated, latest survival first, then largest, then by
/// name; cells at or below `floor` (infinity-norm diameter) are left out.
fn merge_picks<B: Backend>(
    ad: &Adaptive<B>,
    slots: &[usize],
    solved: &[Solved],
    floor: f64,
) -> Vec<(usize, usize)> {
    let mut by_slot: std::collections::BTreeMap<usize, (usize, usize)> = Default::default();
    for s in solved {
        for &(id, survival, axis) in &s.picks {
            let e = by_slot.entry(slots[id]).or_insert((survival, axis));
            e.0 = e.0.max(survival);
        }
    }
    let mut picks: Vec<(usize, (usize, usize))> = by_slot
        .into_iter()
        .filter(|&(s, _)| {
            let (lo, hi) = ad.bbox(s);
            lo.iter().zip(hi).map(|(l, h)| h - l).fold(0.0f64, f64::max) > floor
        })
        .collect();
    picks.sort_by(|&(a, (sa, _)), &(b, (sb, _))| {
        sb.cmp(&sa)
            .then_with(|| ad.volume(b).total_cmp(&ad.volume(a)))
            .then_with(|| ad.name(a).cmp(ad.name(b)))
    });
    picks.into_iter().map(|(s, (_, axis))| (s, axis)).collect()
}

/// The automaton of a spec beyond co-safe over the letters of the cover's cells.
fn omega_of(sys: &System, abs: &Abstraction, task: &Task) -> Result<OmegaDfa, RefineError> {
    let SpecBody::Ltl(f) = &task.spec.body else {
        return Err(SynthesisError::PaperNeedsRuns {
            spec: task.spec.name.clone(),
        }
        .into());
    };
    let frag = crate::ltl::fragment::fragment(f)?.ok_or_else(|| SynthesisError::NotADfa {
        spec: task.spec.name.clone(),
    })?;
    let props = synthesis::spec_propositions(sys, &task.spec.body);
    let mut labels: Vec<Vec<usize>> = abs.cells.iter().map(|c| c.labels.clone()).collect();
    if abs.remainder.is_some() {
        labels.push(Vec::new());
    }
    let labels = synthesis::labels_over(sys, &props, labels);
    Ok(crate::ltl::omega::omega_dfa(f, &frag, &props, &labels)?)
}

/// Solves one task on the whole cover and picks its cells (`omega_select`).
fn solve(
    sys: &System,
    abs: &Abstraction,
    geometry: &Geometry,
    task: &Task,
    class_secs: &Cell<f64>,
) -> Result<Solved, RefineError> {
    let omega = omega_of(sys, abs, task)?;
    let choice = match task.grid {
        Some(k) => ClassChoice::Grid(k),
        None => ClassChoice::Components(Overlap::FullDim),
    };
    let start = Instant::now();
    let cls = classes(sys, abs, choice)?;
    class_secs.set(class_secs.get() + start.elapsed().as_secs_f64());
    let controller = synthesis::omega_game::solve(sys, abs, &omega, &task.spec.name, choice, &cls)?;
    let n = abs.cells.len();
    let table = &omega.table;
    let nq = table.automaton.states.len();
    let step = |k: usize, q: usize| table.step(q, k);
    let mut win = vec![false; n * nq];
    for e in &controller.entries {
        win[e.state * nq + e.q] = true;
    }
    let product = Product {
        classes: Product::classes_of(&cls, n),
        values: Product::values_of(&cls, n),
        nq,
        step: &step,
        bad: table.automaton.states.iter().map(|s| s.sink).collect(),
        q0: table.automaton.initial.first().copied().unwrap_or(0),
        win,
    };
    let (picks, depth) = pick(abs, &product, geometry);
    Ok(Solved {
        controller,
        picks,
        depth,
    })
}

/// The cells to cut (see `omega_select`'s module docs), as `(state id, survival, axis)`,
/// and the progress measure of [`Solved::depth`].
fn pick(abs: &Abstraction, g: &Product, geo: &Geometry) -> (Vec<(usize, usize, usize)>, f64) {
    let (n, nq) = (abs.cells.len(), g.nq);
    let relevant = g.relevant();
    let hopeful = g.hopeful();
    let survival = g.survival();
    let mut out = Vec::new();
    for s in 0..n {
        // The cell's undecided state of latest survival, if it has one.
        let undecided = (0..nq)
            .filter(|&q| {
                let x = s * nq + q;
                relevant[x] && hopeful[x] && !g.win[x]
            })
            .max_by_key(|&q| (survival[s * nq + q], std::cmp::Reverse(q)));
        let Some(q) = undecided else { continue };
        let best = g.best_class(s, q, &survival);
        let image = best.and_then(|c| geo.images[s].get(g.values[s][c]));
        out.push((s, survival[s * nq + q], cut_axis(&geo.boxes[s], image)));
    }
    let volume: f64 = abs
        .cells
        .iter()
        .map(|c| c.volume)
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    let depth = out
        .iter()
        .map(|&(s, surv, _)| abs.cells[s].volume * surv.min(n) as f64)
        .sum::<f64>()
        / volume;
    (out, depth)
}

/// A cell's bounding box, `(lo, hi)`.
type CellBox = (Vec<f64>, Vec<f64>);

/// The cells' boxes and, per choice, their images' boxes, by state id.
struct Geometry<'a> {
    boxes: &'a [CellBox],
    images: &'a [Vec<CellBox>],
}

/// Axes along which a cell moves less than this share of its largest side per step count
/// as moving that much (so a still axis is not cut forever).
pub const MIN_MOTION_SHARE: f64 = 1.0 / 16.0;

/// The axis to cut a cell along: the one along which its side is largest in units of its
/// one-step motion (the shift of its image box's centre under its best class's value), so
/// that a piece's uncertainty is about the same number of steps along every axis. Without an
/// image, the longest side.
fn cut_axis(cell: &CellBox, image: Option<&CellBox>) -> usize {
    let (lo, hi) = cell;
    let longest = side(cell);
    let score = |i: usize| {
        let w = hi[i] - lo[i];
        match image {
            Some((ilo, ihi)) => {
                let shift = (0.5 * (ilo[i] + ihi[i]) - 0.5 * (lo[i] + hi[i])).abs();
                w / shift.max(MIN_MOTION_SHARE * longest).max(f64::MIN_POSITIVE)
            }
            None => w,
        }
    };
    (0..lo.len())
        .max_by(|&a, &b| score(a).total_cmp(&score(b)).then(b.cmp(&a)))
        .unwrap_or(0)
}

/// The largest side of a box.
fn side((lo, hi): &CellBox) -> f64 {
    lo.iter().zip(hi).map(|(l, h)| h - l).fold(0.0f64, f64::max)
}
