//! The construction defined in docs/semantics.md, written once against [`Backend`]: the canonical
//! proposition-preserving cover X_0, the pairs `Y_j ∩ Pre_i(Y_k)` of every order (which are
//! at the same time the transitions of A_M and the sets of Bisim(X_M)), Split, the set
//! semantics of X_{M+1}, the remainder, the input sets and the exits of the emitted order.
//!
//! Speed comes from never testing a pair that cannot be one: the image box of a cell under
//! its mode (vertices mapped exactly, plus the box of `B U`) is matched against the cells'
//! bounding boxes through a sweep index sorted by the lower corner; the pre-sets
//! `Pre_i(Y_k)` are computed once per (mode, cell) that some candidate needs; work is spread
//! over source cells with rayon and collected in order, so the result does not depend on the
//! thread count.

mod cover;
mod pairs;
mod remainder;

use super::backend::{Backend, GResult};
use super::names;
use super::planar::quant;
use super::{
    stored_choice, Abstraction, AbstractionError, BuildOptions, Cell, CellChoice, OrderStats,
    OrderTarget, Transition,
};
use crate::model::System;
use crate::polytope::HalfSpace;
use crate::polytope::{self, Norm, Polytope, SharedPolytopes, SplitPolicy};
use crate::resources::{human_bytes, BYTES_PER_CELL, BYTES_PER_TRANSITION};
use rayon::prelude::*;
use std::collections::HashSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

use cover::sort_items;
pub(super) use cover::{initial_cover, item, name_cells, namer, sort_key};
pub(super) use pairs::IndexEps;
use pairs::{compute_pairs, compute_transitions, Pair, PairsBySource};
use remainder::{next_remainder, remainder_edges, RemEdges, Remainder};

/// Relative volume (of vol X) below which `X \ ∪X_M` counts as empty.
pub const REMAINDER_VOLUME_TOL: f64 = 1e-9;

/// Relative slack when an order's granularity is compared with `--precision`: a granularity
/// equal to the precision up to rounding meets it.
pub const PRECISION_SLACK: f64 = 1e-9;

/// A cell of some X_M with what the construction keeps about it.
#[derive(Debug, Clone)]
pub(super) struct Item<C> {
    pub(super) c: C,
    /// Its stable name (see [`super::names`]).
    pub(super) name: String,
    pub(super) mode: usize,
    /// Per value of the discrete input, the mode that applies (empty without one; then
    /// `mode` is the only one).
    pub(super) alts: Vec<usize>,
    pub(super) labels: Vec<usize>,
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    pub(super) key: Vec<i64>,
}

impl<C> Item<C> {
    /// The `(value of the discrete input, mode)` that can apply in the cell: its one mode
    /// without a discrete input, one per value with one.
    pub(super) fn choices(&self) -> Vec<(Option<usize>, usize)> {
        if self.alts.is_empty() {
            vec![(None, self.mode)]
        } else {
            (0..self.alts.len())
                .map(|v| (Some(v), self.mode_of(Some(v))))
                .collect()
        }
    }

    /// The mode that applies in the cell under the discrete input's value `value` (`None`
    /// without a discrete input).
    pub(super) fn mode_of(&self, value: Option<usize>) -> usize {
        value.map_or(self.mode, |v| self.alts[v])
    }
}

fn wrap(system: &str) -> impl Fn(polytope::PolytopeError) -> AbstractionError + '_ {
    move |e| AbstractionError::Geometry {
        system: system.to_string(),
        source: e,
    }
}

/// LPs solved so far by `polytope` (process-wide).
fn lps() -> u64 {
    crate::polytope::lp_count()
}

/// Builds A_M with the given backend: X_0, then one order after another until the target
/// order or precision, each step a method of [`Construction`].
pub fn run<B: Backend>(
    b: &B,
    sys: &System,
    opts: &BuildOptions,
) -> Result<Abstraction, AbstractionError> {
    let mut c = Construction::start(b, sys, opts)?;
    loop {
        let (gran, gran_e) = granularity(b, &c.cur).map_err(wrap(&sys.name))?;
        if c.is_last(gran) {
            let transitions = c.transitions()?;
            c.measure(transitions.len(), gran, gran_e);
            return c.finish(transitions);
        }
        let edges = c.edges()?;
        let n = edges.pairs.iter().map(Vec::len).sum::<usize>()
            + edges.rem.iter().map(Vec::len).sum::<usize>();
        c.measure(n, gran, gran_e);
        c.advance(&edges.pairs)?;
    }
}

/// The state of the construction between two of its steps: the cover X_M of the current order
/// with its remainder, the statistics of the orders built so far, and the clock and LP count
/// at the start of the current order.
struct Construction<'a, B: Backend> {
    b: &'a B,
    sys: &'a System,
    opts: &'a BuildOptions<'a>,
    /// The namer of the system's cells (its grid comes from X).
    namer: names::Namer,
    /// The cells of X_M, in the canonical order, named.
    cur: Vec<Item<B::C>>,
    /// What is known about `X \ ∪X_M`.
    rem: Remainder<B::C>,
    /// One entry per order measured so far.
    stats: Vec<OrderStats>,
    /// M.
    order: usize,
    /// When the current order started.
    t_start: Instant,
    /// The process-wide LP count when the current order started.
    lp_start: u64,
}

/// The transitions of an order before the emitted one: the pairs per source cell, with their
/// sets, and the edges into the remainder (without input sets).
struct Edges<C> {
    pairs: PairsBySource<C>,
    rem: Vec<RemEdges>,
}

impl<'a, B: Backend> Construction<'a, B> {
    /// X_0, sorted and named, with its remainder; stops when it is empty or has more states
    /// than `max_states` (which bounds every order, X_0 included; the next orders check it as
    /// they grow).
    fn start(
        b: &'a B,
        sys: &'a System,
        opts: &'a BuildOptions<'a>,
    ) -> Result<Construction<'a, B>, AbstractionError> {
        let w = wrap(&sys.name);
        let grid = b.grid();
        let t0 = Instant::now();
        let lp0 = lps();
        let mut cur = initial_cover(b, sys).map_err(&w)?;
        if cur.is_empty() {
            return Err(AbstractionError::Empty {
                system: sys.name.clone(),
            });
        }
        sort_items(&mut cur, grid);
        let namer = namer(sys).map_err(&w)?;
        name_cells(b, &mut cur, sys, &namer).map_err(&w)?;
        let x_vol = b.x_volume().ok();
        // X_0 is a partition (domains do not overlap, the refinement cuts cells into pieces),
        // so its union's volume is the sum of the cells' volumes. An empty cover means nothing
        // finer than X is known about the part of X that no domain covers.
        let mut cover_vol = 0.0;
        for it in &cur {
            cover_vol += b.volume(&it.c).map_err(&w)?;
        }
        let gap = x_vol.is_some_and(|v| v - cover_vol > REMAINDER_VOLUME_TOL * v);
        let states0 = cur.len() + usize::from(gap);
        if states0 > opts.max_states {
            return Err(too_many_states(sys, opts, 0, states0, false, &[]));
        }
        Ok(Construction {
            b,
            sys,
            opts,
            namer,
            cur,
            rem: Remainder {
                exists: gap,
                cover: Vec::new(),
                unknown: gap,
            },
            stats: Vec::new(),
            order: 0,
            t_start: t0,
            lp_start: lp0,
        })
    }

    /// Is the current order the one to emit: the target order, or a granularity `gran`
    /// within the target precision?
    fn is_last(&self, gran: f64) -> bool {
        match self.opts.target {
            OrderTarget::Order(m) => self.order >= m,
            OrderTarget::Precision(eps) => gran <= eps * (1.0 + PRECISION_SLACK),
        }
    }

    /// The current order's transitions, which the next order is built from; stops when they
    /// pass the bounds on transitions or memory.
    fn edges(&self) -> Result<Edges<B::C>, AbstractionError> {
        let (b, sys) = (self.b, self.sys);
        let w = wrap(&sys.name);
        let pairs = compute_pairs(b, &self.cur, self.order, self.opts)
            .map_err(&w)?
            .map_err(|stop| self.stopped(stop))?;
        let rem = if self.rem.exists {
            remainder_edges(b, sys, &self.cur, &self.rem, false).map_err(&w)?
        } else {
            vec![Vec::new(); self.cur.len()]
        };
        Ok(Edges { pairs, rem })
    }

    /// The emitted order's transitions with their input sets ([`compute_transitions`]); stops
    /// when they pass the bounds on transitions or memory.
    fn transitions(&self) -> Result<Vec<Transition>, AbstractionError> {
        let (b, sys) = (self.b, self.sys);
        let w = wrap(&sys.name);
        // The remainder's edges first: they go in between the pairs.
        let rem_edges = if self.rem.exists {
            Some(remainder_edges(b, sys, &self.cur, &self.rem, true).map_err(&w)?)
        } else {
            None
        };
        let rem = self.rem_id().zip(rem_edges.as_deref());
        let pool = SharedPolytopes::new();
        compute_transitions(b, &self.cur, rem, &pool, self.order, self.opts)
            .map_err(&w)?
            .map_err(|stop| self.stopped(stop))
    }

    /// The remainder's state id, after the cells', when there is a remainder.
    fn rem_id(&self) -> Option<usize> {
        self.rem.exists.then_some(self.cur.len())
    }

    /// The error of the current order's pairs stopping at a bound.
    fn stopped(&self, stop: Stop) -> AbstractionError {
        let (sys, opts, order) = (self.sys, self.opts, self.order);
        match stop {
            Stop::Transitions => AbstractionError::TooManyTransitions {
                system: sys.name.clone(),
                order,
                limit: opts.max_transitions,
                built: super::built_summary(&self.stats),
            },
            Stop::Memory(_) => {
                // The count found when the budget tripped depends on which cells the threads
                // had finished; the number of transitions the budget leaves room for does not.
                let cells = self.cur.len();
                let room = transitions_room(opts, cells);
                too_much_memory(
                    sys,
                    opts,
                    order,
                    format!("{cells} cells, more than {room} transitions"),
                    &self.stats,
                )
            }
        }
    }

    /// Records the current order's statistics (`n_trans` its transitions).
    fn measure(&mut self, n_trans: usize, gran: f64, gran_e: f64) {
        self.stats.push(OrderStats {
            order: self.order,
            states: self.cur.len() + usize::from(self.rem.exists),
            transitions: n_trans,
            granularity: gran,
            granularity_euclid: gran_e,
            seconds: self.t_start.elapsed().as_secs_f64(),
            lps: lps().saturating_sub(self.lp_start),
        });
    }

    /// Reports the current order, then moves to the next: X_{M+1} = Split(Bisim(X_M)), as a
    /// set, with its remainder, named. Stops when it has more states than `max_states` or
    /// passes the memory budget.
    fn advance(&mut self, pairs: &[Vec<Pair<B::C>>]) -> Result<(), AbstractionError> {
        let (b, sys, opts, order) = (self.b, self.sys, self.opts, self.order);
        let w = wrap(&sys.name);
        if let (Some(f), Some(o)) = (opts.order_done, self.stats.last()) {
            f(o);
        }
        self.t_start = Instant::now();
        self.lp_start = lps();
        let next = match next_cover(b, &self.cur, pairs, &opts.split, b.grid(), opts).map_err(&w)? {
            Ok(next) if next.len() > opts.max_states => {
                return Err(too_many_states(
                    sys,
                    opts,
                    order + 1,
                    next.len(),
                    false,
                    &self.stats,
                ))
            }
            Ok(next) => next,
            Err(Stop::Transitions) => unreachable!("next_cover stops on states or memory only"),
            Err(Stop::Memory(n)) if n > opts.max_states => {
                return Err(too_many_states(sys, opts, order + 1, n, true, &self.stats))
            }
            Err(Stop::Memory(n)) => {
                return Err(too_much_memory(
                    sys,
                    opts,
                    order + 1,
                    format!("at least {n} cells"),
                    &self.stats,
                ))
            }
        };
        self.rem = next_remainder(b, &self.cur, &self.rem).map_err(&w)?;
        self.cur = next;
        name_cells(b, &mut self.cur, sys, &self.namer).map_err(&w)?;
        self.order += 1;
        Ok(())
    }

    /// A_M of the current order, the emitted one: its cells with their exits, volumes and
    /// H-representations, its transitions with their input sets; then reports the order.
    fn finish(self, transitions: Vec<Transition>) -> Result<Abstraction, AbstractionError> {
        let opts = self.opts;
        let w = wrap(&self.sys.name);
        let abs = self.assemble(transitions).map_err(&w)?;
        if let (Some(f), Some(o)) = (opts.order_done, abs.orders.last()) {
            f(o);
        }
        Ok(abs)
    }

    /// [`Construction::finish`] before the report.
    fn assemble(self, transitions: Vec<Transition>) -> GResult<Abstraction> {
        let b = self.b;
        let rem_id = self.rem_id();
        let cur = self.cur;
        // Per cell, the exits of every mode that can apply (one without a discrete input).
        let exits: Vec<Vec<Vec<Polytope>>> = cur
            .par_iter()
            .map(|it| {
                it.choices()
                    .iter()
                    .map(|&(_, m)| b.exits(m, &it.c))
                    .collect::<GResult<_>>()
            })
            .collect::<GResult<_>>()?;
        let mut cells = Vec::with_capacity(cur.len());
        for (id, (it, mut ex)) in cur.into_iter().zip(exits).enumerate() {
            let choices = if it.alts.is_empty() {
                Vec::new()
            } else {
                it.alts
                    .iter()
                    .zip(&ex)
                    .map(|(&mode, e)| CellChoice {
                        mode,
                        exits: e.clone(),
                    })
                    .collect()
            };
            cells.push(Cell {
                id,
                name: it.name,
                mode: it.mode,
                labels: it.labels,
                volume: b.volume(&it.c)?,
                poly: b.polytope(&it.c)?,
                exits: if ex.is_empty() {
                    Vec::new()
                } else {
                    ex.swap_remove(0)
                },
                choices,
            });
        }
        let mut stats = self.stats;
        if let Some(last) = stats.last_mut() {
            last.seconds = self.t_start.elapsed().as_secs_f64();
            last.lps = lps().saturating_sub(self.lp_start);
        }
        Ok(Abstraction {
            order: self.order,
            cells,
            remainder: rem_id,
            transitions,
            orders: stats,
            rounds: Vec::new(),
        })
    }
}

/// Why a step of the construction stopped before it finished.
enum Stop {
    /// More transitions than `max_transitions`.
    Transitions,
    /// The memory estimate passed `max_memory`; the count (transitions or cells) reached.
    Memory(usize),
}

/// Does an order with `cells` cells and `transitions` transitions pass the memory budget?
fn over_budget(opts: &BuildOptions, cells: usize, transitions: usize) -> bool {
    let bytes = cells
        .saturating_mul(BYTES_PER_CELL)
        .saturating_add(transitions.saturating_mul(BYTES_PER_TRANSITION));
    bytes > opts.max_memory
}

/// How many transitions fit in the memory budget beside `cells` cells at the estimate's
/// costs ([`over_budget`] passes once there are more).
fn transitions_room(opts: &BuildOptions, cells: usize) -> usize {
    opts.max_memory
        .saturating_sub(cells.saturating_mul(BYTES_PER_CELL))
        / BYTES_PER_TRANSITION
}

fn too_many_states(
    sys: &System,
    opts: &BuildOptions,
    order: usize,
    n: usize,
    stopped: bool,
    stats: &[OrderStats],
) -> AbstractionError {
    AbstractionError::TooManyStates {
        system: sys.name.clone(),
        order,
        states: if stopped {
            format!("at least {n}")
        } else {
            n.to_string()
        },
        limit: opts.max_states,
        built: super::built_summary(stats),
    }
}

fn too_much_memory(
    sys: &System,
    opts: &BuildOptions,
    order: usize,
    what: String,
    stats: &[OrderStats],
) -> AbstractionError {
    AbstractionError::TooMuchMemory {
        system: sys.name.clone(),
        order,
        budget: human_bytes(opts.max_memory),
        what,
        built: super::built_summary(stats),
    }
}

fn granularity<B: Backend>(b: &B, cells: &[Item<B::C>]) -> GResult<(f64, f64)> {
    let mut g = 0.0f64;
    let mut e = 0.0f64;
    for it in cells {
        g = g.max(b.diam(&it.c, Norm::Inf)?);
        e = e.max(b.diam(&it.c, Norm::Euclid)?);
    }
    Ok((g, e))
}

/// Bisim sets split per batch in [`next_cover`]: the bounds are checked between batches, so
/// at most one batch's pieces are allocated past them.
const SPLIT_BATCH: usize = 1 << 14;

/// Split(Bisim(X_M)) with exact duplicates removed, sorted canonically. Stops with
/// [`Stop::Memory`] (and the cells counted so far) once there are more cells than
/// `opts.max_states` or their memory, beside the pairs still held, passes `opts.max_memory`.
fn next_cover<B: Backend>(
    b: &B,
    cells: &[Item<B::C>],
    pairs: &[Vec<Pair<B::C>>],
    policy: &SplitPolicy,
    grid: f64,
    opts: &BuildOptions,
) -> GResult<Result<Vec<Item<B::C>>, Stop>> {
    // With a discrete input, a cell's Bisim sets are the common refinement of its values'
    // partitions (see `common_refinement`); without one, its pairs.
    let refined: Vec<Option<Vec<B::C>>> = cells
        .par_iter()
        .zip(pairs)
        .map(|(it, ps)| {
            if it.alts.is_empty() {
                Ok(None)
            } else {
                common_refinement(b, it, ps).map(Some)
            }
        })
        .collect::<GResult<_>>()?;
    // Keys, splits and the pieces' keys in parallel; the de-duplication in pair order.
    let flat: Vec<(&B::C, usize)> = pairs
        .iter()
        .zip(&refined)
        .enumerate()
        .flat_map(|(j, (ps, r))| -> Vec<(&B::C, usize)> {
            match r {
                Some(r) => r.iter().map(|c| (c, j)).collect(),
                None => ps.iter().map(|p| (&p.set, j)).collect(),
            }
        })
        .collect();
    let keys: Vec<Vec<i64>> = flat.par_iter().map(|(c, _)| b.key(c)).collect();
    let mut seen: HashSet<Vec<i64>> = HashSet::new();
    let mut bisim: Vec<(&B::C, usize)> = Vec::new();
    for (entry, key) in flat.into_iter().zip(keys) {
        if seen.insert(key) {
            bisim.push(entry);
        }
    }
    let n_pairs: usize = pairs.iter().map(Vec::len).sum();
    // The first copy of a piece is kept; names come after (`name_cells`), from the cells.
    let mut seen: HashSet<Vec<i64>> = HashSet::new();
    let mut out: Vec<Item<B::C>> = Vec::new();
    // In batches, in pair order: the result is the same as in one go, and a bound that trips
    // stops before the remaining sets are split.
    let n_batches = bisim.len().div_ceil(SPLIT_BATCH);
    for (i, batch) in bisim.chunks(SPLIT_BATCH).enumerate() {
        let pieces: Vec<Vec<Item<B::C>>> = batch
            .par_iter()
            .map(|(c, j)| {
                Ok(b.split(c, policy)?
                    .into_iter()
                    .map(|p| {
                        let mut it = item(b, p, cells[*j].mode, cells[*j].labels.clone());
                        it.alts.clone_from(&cells[*j].alts);
                        it
                    })
                    .collect())
            })
            .collect::<GResult<_>>()?;
        for it in pieces.into_iter().flatten() {
            if seen.insert(it.key.clone()) {
                out.push(it);
            }
        }
        // After the last batch the count is exact and the caller reports it as such.
        let more = i + 1 < n_batches;
        if (more && out.len() > opts.max_states)
            || over_budget(opts, cells.len() + out.len(), n_pairs)
        {
            return Ok(Err(Stop::Memory(out.len())));
        }
    }
    sort_items(&mut out, grid);
    Ok(Ok(out))
}

/// Bisim of a cell Y of a system with a discrete input: per value `v`, the sets
/// `Y ∩ Pre_v(Y_k)` and the parts of Y that `v`'s mode takes out of X partition Y; their
/// common refinement, less the pieces that every value takes out of X (the remainder's), is a
/// partition of `Y ∩ ∪_v Pre_v(X)` on which every value's successor is one cell. Overlaying
/// the values' sets instead would give overlapping cells that each value sees straddle.
fn common_refinement<B: Backend>(b: &B, it: &Item<B::C>, ps: &[Pair<B::C>]) -> GResult<Vec<B::C>> {
    // Each piece with whether some value so far keeps it in X.
    let mut cur: Vec<(B::C, bool)> = vec![(it.c.clone(), false)];
    for (choice, mode) in it.choices() {
        let mut parts: Vec<(Vec<HalfSpace>, bool)> = Vec::new();
        let stored = stored_choice(choice);
        for p in ps.iter().filter(|p| p.choice == stored) {
            parts.push((b.polytope(&p.set)?.half_spaces(), true));
        }
        if !b.inside_pre_x(mode, &it.c)? {
            for o in b.outside_pre_x(mode, &it.c)? {
                parts.push((b.polytope(&o)?.half_spaces(), false));
            }
        }
        let mut next = Vec::new();
        for (a, kept) in &cur {
            for (rows, inside) in &parts {
                if let Some(x) = b.clip(a, rows)? {
                    next.push((x, *kept || *inside));
                }
            }
        }
        cur = next;
    }
    Ok(cur
        .into_iter()
        .filter(|(_, k)| *k)
        .map(|(c, _)| c)
        .collect())
}
