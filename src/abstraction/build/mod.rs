//! The construction defined in docs/semantics.md, written once against [`Backend`]: the canonical
//! proposition-preserving cover X_0, the pairs `Y_j ∩ Pre_i(Y_k)` of every order (which are
//! at the same time the transitions of A_M and the sets of Bisim(X_M)), Split, the set
//! semantics of X_{M+1}, the remainder, the labels and the exits of the emitted order.
//!
//! Speed comes from never testing a pair that cannot be one: the image box of a cell under
//! its mode (vertices mapped exactly, plus the box of `B U`) is matched against the cells'
//! bounding boxes through a sweep index sorted by the lower corner; the pre-sets
//! `Pre_i(Y_k)` are computed once per (mode, cell) that some candidate needs; work is spread
//! over source cells with rayon and collected in order, so the result does not depend on the
//! thread count.

use super::backend::{rows_of, Backend, GResult, Row};
use super::names;
use super::planar::quant;
use super::{
    Abstraction, AbstractionError, BuildOptions, Cell, CellChoice, OrderStats, OrderTarget,
    Transition,
};
use crate::model::System;
use crate::polytope::{self, Norm, Polytope, SplitPolicy};
use crate::resources::{human_bytes, BYTES_PER_CELL, BYTES_PER_TRANSITION};
use rayon::prelude::*;
use std::collections::HashSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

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
            self.alts
                .iter()
                .copied()
                .enumerate()
                .map(|(v, m)| (Some(v), m))
                .collect()
        }
    }
}

/// One pair `Y_j ∩ Pre_i(Y_k)` that is full-dimensional (`i` the mode of `choice`).
struct Pair<C> {
    choice: Option<usize>,
    mode: usize,
    to: usize,
    set: C,
    label: Option<Polytope>,
}

/// What the construction knows about `X \ ∪X_M`.
#[derive(Debug, Clone)]
struct Remainder<C> {
    /// Positive volume.
    exists: bool,
    /// Convex pieces whose union contains it (an over-approximation, used for the transitions
    /// into the remainder).
    cover: Vec<C>,
    /// The cover is unknown (X_0 leaves a gap): every cell may reach the remainder.
    unknown: bool,
}

fn wrap(system: &str) -> impl Fn(polytope::PolytopeError) -> AbstractionError + '_ {
    move |e| AbstractionError::Geometry {
        system: system.to_string(),
        source: e,
    }
}

/// LPs solved so far by the polytope engine (process-wide).
fn lps() -> u64 {
    crate::polytope::lp_count()
}

/// Builds A_M with the given backend.
pub fn run<B: Backend>(
    b: &B,
    sys: &System,
    opts: &BuildOptions,
) -> Result<Abstraction, AbstractionError> {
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
    // X_0 is a partition (domains do not overlap, the refinement cuts cells into pieces), so
    // its union's volume is the sum of the cells' volumes. An empty cover means nothing finer
    // than X is known about the part of X that no domain covers.
    let mut cover_vol = 0.0;
    for it in &cur {
        cover_vol += b.volume(&it.c).map_err(&w)?;
    }
    let gap = x_vol.is_some_and(|v| v - cover_vol > REMAINDER_VOLUME_TOL * v);
    // `max_states` bounds every order, X_0 included (the next orders check it as they grow).
    let states0 = cur.len() + usize::from(gap);
    if states0 > opts.max_states {
        return Err(too_many_states(sys, opts, 0, states0, false, &[]));
    }
    let mut rem = Remainder {
        exists: gap,
        cover: Vec::new(),
        unknown: gap,
    };
    let mut stats: Vec<OrderStats> = Vec::new();
    let mut order = 0usize;
    let mut t_start = t0;
    let mut lp_start = lp0;
    loop {
        let (gran, gran_e) = granularity(b, &cur).map_err(&w)?;
        let last = match opts.target {
            OrderTarget::Order(m) => order >= m,
            OrderTarget::Precision(eps) => gran <= eps * (1.0 + PRECISION_SLACK),
        };
        let pairs = match compute_pairs(b, &cur, last, order, opts).map_err(&w)? {
            Ok(p) => p,
            Err(Stop::Transitions) => {
                return Err(AbstractionError::TooManyTransitions {
                    system: sys.name.clone(),
                    order,
                    limit: opts.max_transitions,
                    built: super::built_summary(&stats),
                })
            }
            Err(Stop::Memory(found)) => {
                return Err(too_much_memory(
                    sys,
                    opts,
                    order,
                    format!("{} cells, at least {found} transitions", cur.len()),
                    &stats,
                ))
            }
        };
        let rem_edges = if rem.exists {
            remainder_edges(b, sys, &cur, &rem, last).map_err(&w)?
        } else {
            vec![Vec::new(); cur.len()]
        };
        let n_trans = pairs.iter().map(Vec::len).sum::<usize>()
            + rem_edges.iter().map(Vec::len).sum::<usize>();
        stats.push(OrderStats {
            order,
            states: cur.len() + usize::from(rem.exists),
            transitions: n_trans,
            granularity: gran,
            granularity_euclid: gran_e,
            seconds: t_start.elapsed().as_secs_f64(),
            lps: lps().saturating_sub(lp_start),
        });
        if last {
            let abs = finish(
                b, sys, cur, pairs, rem, rem_edges, stats, order, t_start, lp_start,
            )
            .map_err(&w)?;
            if let (Some(f), Some(o)) = (opts.order_done, abs.orders.last()) {
                f(o);
            }
            return Ok(abs);
        }
        if let (Some(f), Some(o)) = (opts.order_done, stats.last()) {
            f(o);
        }
        t_start = Instant::now();
        lp_start = lps();
        // X_{M+1} = Split(Bisim(X_M)), as a set.
        let next = match next_cover(b, &cur, &pairs, &opts.split, grid, opts).map_err(&w)? {
            Ok(next) if next.len() > opts.max_states => {
                return Err(too_many_states(
                    sys,
                    opts,
                    order + 1,
                    next.len(),
                    false,
                    &stats,
                ))
            }
            Ok(next) => next,
            Err(Stop::Transitions) => unreachable!("next_cover stops on states or memory only"),
            Err(Stop::Memory(n)) if n > opts.max_states => {
                return Err(too_many_states(sys, opts, order + 1, n, true, &stats))
            }
            Err(Stop::Memory(n)) => {
                return Err(too_much_memory(
                    sys,
                    opts,
                    order + 1,
                    format!("at least {n} cells"),
                    &stats,
                ))
            }
        };
        let rem_next = next_remainder(b, &cur, &rem).map_err(&w)?;
        rem = rem_next;
        cur = next;
        name_cells(b, &mut cur, sys, &namer).map_err(&w)?;
        order += 1;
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

pub(super) fn item<B: Backend>(b: &B, c: B::C, mode: usize, labels: Vec<usize>) -> Item<B::C> {
    let (lo, hi) = b.bbox(&c);
    let key = b.key(&c);
    Item {
        c,
        name: String::new(),
        mode,
        alts: Vec::new(),
        labels,
        lo,
        hi,
        key,
    }
}

/// The pieces of X on which one mode per value of the discrete input applies: each a
/// nonempty intersection of one domain per value, with those modes (without a discrete
/// input, each mode's domain with that mode alone).
fn panes<B: Backend>(b: &B, sys: &System) -> GResult<Vec<(B::C, Vec<usize>)>> {
    let Some(sw) = &sys.switch else {
        let mut out = Vec::new();
        for i in 0..sys.modes.len() {
            if let Some(c) = b.mode_cell(i)? {
                out.push((c, vec![i]));
            }
        }
        return Ok(out);
    };
    let of =
        |v: usize| (0..sys.modes.len()).filter(move |&i| sys.modes[i].when.is_none_or(|w| w == v));
    let mut out: Vec<(B::C, Vec<usize>)> = Vec::new();
    for i in of(0) {
        if let Some(c) = b.mode_cell(i)? {
            out.push((c, vec![i]));
        }
    }
    for v in 1..sw.values.len() {
        let mut next = Vec::new();
        for (c, alts) in &out {
            for i in of(v) {
                if let Some(p) = b.clip(c, &rows_of(&sys.modes[i].domain))? {
                    let mut a = alts.clone();
                    a.push(i);
                    next.push((p, a));
                }
            }
        }
        out = next;
    }
    Ok(out)
}

/// X_0: the mode domains in X (with a discrete input, the pieces where one mode per value
/// applies), cut canonically by every convex piece of every region.
pub(super) fn initial_cover<B: Backend>(b: &B, sys: &System) -> GResult<Vec<Item<B::C>>> {
    let switched = sys.switch.is_some();
    // Each piece with its first mode and, with a discrete input, its mode per value.
    type Modes = (usize, Vec<usize>);
    let mut cells: Vec<(B::C, Modes)> = Vec::new();
    for (c, alts) in panes(b, sys)? {
        let mode = alts.first().copied().unwrap_or_default();
        cells.push((c, (mode, alts)));
    }
    for region in &sys.regions {
        for piece in &region.pieces {
            let rows = rows_of(piece);
            let mut next = Vec::with_capacity(cells.len());
            for (p, mode) in cells {
                match b.clip(&p, &rows)? {
                    None => next.push((p, mode)),
                    Some(_) if b.inside(&p, piece)? => next.push((p, mode)),
                    Some(inside) => {
                        next.push((inside, mode.clone()));
                        for k in 0..rows.len() {
                            let mut cut: Vec<Row> = rows[..k].to_vec();
                            let (a, c) = &rows[k];
                            cut.push((a.iter().map(|v| -v).collect(), -c));
                            if let Some(q) = b.clip(&p, &cut)? {
                                next.push((q, mode.clone()));
                            }
                        }
                    }
                }
            }
            cells = next;
        }
    }
    let mut out = Vec::with_capacity(cells.len());
    for (c, (mode, alts)) in cells {
        let mut labels = Vec::new();
        for (ri, region) in sys.regions.iter().enumerate() {
            let mut inside = false;
            for piece in &region.pieces {
                if b.inside(&c, piece)? {
                    inside = true;
                    break;
                }
            }
            if inside {
                labels.push(ri);
            }
        }
        let mut it = item(b, c, mode, labels);
        if switched {
            it.alts = alts;
        }
        out.push(it);
    }
    Ok(out)
}

/// The namer of a system's cells ([`names::Namer`]): its grid comes from X's bounding box.
pub(super) fn namer(sys: &System) -> GResult<names::Namer> {
    let bb = sys.x.bounding_box()?;
    Ok(names::Namer::new(bb.lo.as_slice(), bb.hi.as_slice()))
}

/// Names cells after themselves (docs/formats.md, "State names"): `MODE{R1,…}/hash` of
/// their mode, labels and vertices, made unique among the given cells.
pub(super) fn name_cells<B: Backend>(
    b: &B,
    cells: &mut [Item<B::C>],
    sys: &System,
    namer: &names::Namer,
) -> GResult<()> {
    let named: Vec<String> = cells
        .par_iter()
        .map(|it| Ok(namer.name(&group(it, sys), &b.vertices(&it.c)?)))
        .collect::<GResult<_>>()?;
    let unique = {
        let pairs: Vec<(String, &[i64])> = named
            .into_iter()
            .zip(cells.iter())
            .map(|(n, it)| (n, it.key.as_slice()))
            .collect();
        names::make_unique(&pairs)
    };
    for (it, name) in cells.iter_mut().zip(unique) {
        it.name = name;
    }
    Ok(())
}

/// A cell's group: `MODE{R1,R2}` (the modes of a discrete input joined by `+`).
pub(super) fn group<C>(it: &Item<C>, sys: &System) -> String {
    let regions: Vec<&str> = it
        .labels
        .iter()
        .map(|&r| sys.regions[r].name.as_str())
        .collect();
    let modes: Vec<&str> = it
        .choices()
        .iter()
        .map(|&(_, m)| sys.modes[m].name.as_str())
        .collect();
    names::group_name(&modes.join("+"), &regions)
}

/// The canonical numbering: by mode, then the lower corner, the upper corner and the vertex
/// key of the cell, all on the comparison grid.
fn sort_items<C: Send>(items: &mut [Item<C>], grid: f64) {
    items.par_sort_by_cached_key(|it| sort_key(it, grid));
}

/// The key of the canonical numbering ([`sort_items`]).
pub(super) fn sort_key<C>(it: &Item<C>, grid: f64) -> Vec<i64> {
    let mut k: Vec<i64> = Vec::with_capacity(1 + 2 * it.lo.len() + it.key.len());
    k.push(it.mode as i64);
    k.extend(it.lo.iter().map(|v| quant(*v, grid)));
    k.extend(it.hi.iter().map(|v| quant(*v, grid)));
    k.extend(it.key.iter().cloned());
    k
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

/// A sweep index over the cells' bounding boxes, sorted by the lower corner's first
/// coordinate.
struct Index {
    order: Vec<usize>,
    lo0: Vec<f64>,
    max_w0: f64,
}

impl Index {
    fn new<C>(cells: &[Item<C>]) -> Index {
        let mut order: Vec<usize> = (0..cells.len()).collect();
        order.sort_by(|&a, &b| cells[a].lo[0].total_cmp(&cells[b].lo[0]).then(a.cmp(&b)));
        let lo0 = order.iter().map(|&i| cells[i].lo[0]).collect();
        let max_w0 = cells
            .iter()
            .map(|c| c.hi[0] - c.lo[0])
            .fold(0.0f64, f64::max);
        Index { order, lo0, max_w0 }
    }

    /// Cells whose box meets `[qlo, qhi]`: with positive overlap on the `strict` axes, and
    /// touching allowed on the others. Sorted by cell index.
    fn query<C>(
        &self,
        cells: &[Item<C>],
        qlo: &[f64],
        qhi: &[f64],
        strict: &[bool],
        eps: &IndexEps,
    ) -> Vec<usize> {
        let from = self
            .lo0
            .partition_point(|&l| l < qlo[0] - self.max_w0 - eps.touch);
        let to = self.lo0.partition_point(|&l| l <= qhi[0] + eps.touch);
        let mut out = Vec::new();
        for &k in &self.order[from..to] {
            let c = &cells[k];
            if eps.admits(&c.lo, &c.hi, qlo, qhi, strict) {
                out.push(k);
            }
        }
        out.sort_unstable();
        out
    }
}

/// The slack of [`Index::query`], at the rounding level of the cells' coordinates.
pub(super) struct IndexEps {
    /// Boxes may miss each other by this much and still count as touching: the largest
    /// coordinate of any axis (at least 1) times `PLANAR_EPS`.
    touch: f64,
    /// Per axis, the overlap a strict axis needs: the same, with that axis's own largest
    /// coordinate. An axis whose range is far narrower than another's is not judged at the
    /// wide one's rounding, which would drop thin but real intersections (a stroke in m
    /// beside a pressure in Pa; docs/semantics.md, "Units").
    overlap: Vec<f64>,
}

impl IndexEps {
    /// The slack for a cover whose cells are `cells`.
    pub(super) fn of<C>(cells: &[Item<C>]) -> IndexEps {
        let n = cells.first().map_or(0, |c| c.lo.len());
        let mut big = vec![1.0f64; n];
        for c in cells {
            for (r, b) in big.iter_mut().enumerate() {
                *b = b.max(c.lo[r].abs()).max(c.hi[r].abs());
            }
        }
        let eps = super::planar::PLANAR_EPS;
        IndexEps {
            touch: big.iter().copied().fold(1.0f64, f64::max) * eps,
            overlap: big.iter().map(|b| b * eps).collect(),
        }
    }

    /// Whether a cell's box `[lo, hi]` meets the image box `[qlo, qhi]`: with positive
    /// overlap on the `strict` axes, touching allowed on the others.
    pub(super) fn admits(
        &self,
        lo: &[f64],
        hi: &[f64],
        qlo: &[f64],
        qhi: &[f64],
        strict: &[bool],
    ) -> bool {
        (0..qlo.len()).all(|r| {
            let ov = hi[r].min(qhi[r]) - lo[r].max(qlo[r]);
            if strict[r] {
                ov > self.overlap[r]
            } else {
                ov >= -self.touch
            }
        })
    }
}

/// The pairs of an order, grouped by source cell.
type PairsBySource<C> = Vec<Vec<Pair<C>>>;

/// Every full-dimensional `Y_j ∩ Pre_i(Y_k)`, grouped by `j`, sorted by `k`; with the labels
/// when `labels` is set (computed after the bounds are checked). A [`Stop`] when there are more than `opts.max_transitions` of them
/// or their memory estimate passes `opts.max_memory`: the count is kept as source cells
/// finish, and once it is over a bound the remaining cells are skipped, so memory stays near
/// the bound (whichever cells tripped it, the answer is the same).
fn compute_pairs<B: Backend>(
    b: &B,
    cells: &[Item<B::C>],
    labels: bool,
    order: usize,
    opts: &BuildOptions,
) -> GResult<Result<PairsBySource<B::C>, Stop>> {
    let n_modes = cells
        .iter()
        .flat_map(|c| c.choices())
        .map(|(_, m)| m + 1)
        .max()
        .unwrap_or(0);
    let index = Index::new(cells);
    let eps = IndexEps::of(cells);
    let strict: Vec<Vec<bool>> = (0..n_modes).map(|m| b.image_dependent_axes(m)).collect();
    // Candidate targets of a source cell: the cells its image box meets. They are not
    // stored: on systems whose cells overlap a lot the lists run to billions of entries.
    let cands = |it: &Item<B::C>, mode: usize| {
        let (qlo, qhi) = b.image_box(mode, &it.c);
        index.query(cells, &qlo, &qhi, &strict[mode], &eps)
    };
    // The pre-sets, once per (mode, target), computed on first use: only pairs that some
    // candidate needs cost a pre-image, and a transition bound that trips early stops
    // before the rest are computed. `pre` is a pure function, so which thread computes a
    // pre-set does not change the result.
    let pres: Vec<OnceLock<GResult<Option<B::Pre>>>> = (0..n_modes * cells.len())
        .map(|_| OnceLock::new())
        .collect();
    let pre_of = |m: usize, k: usize| {
        pres[m * cells.len() + k]
            .get_or_init(|| b.pre(m, &cells[k].c))
            .as_ref()
            .map_err(Clone::clone)
    };
    let done = AtomicUsize::new(0);
    let found = AtomicUsize::new(0);
    let total = cells.len();
    let pairs: PairsBySource<B::C> = cells
        .par_iter()
        .map(|it| {
            let mut out = Vec::new();
            let so_far = found.load(Ordering::Relaxed);
            if so_far > opts.max_transitions || over_budget(opts, total, so_far) {
                return Ok(out);
            }
            for (choice, mode) in it.choices() {
                for k in cands(it, mode) {
                    let Some(pre) = pre_of(mode, k)? else {
                        continue;
                    };
                    if let Some(set) = b.meet(&it.c, pre)? {
                        out.push(Pair {
                            choice,
                            mode,
                            to: k,
                            set,
                            label: None,
                        });
                    }
                }
            }
            found.fetch_add(out.len(), Ordering::Relaxed);
            if let Some(p) = opts.progress {
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                p(order, d, total);
            }
            Ok(out)
        })
        .collect::<GResult<_>>()?;
    // Remainder edges come on top; the bound is on the cell-to-cell transitions.
    let found = found.into_inner();
    if found > opts.max_transitions {
        return Ok(Err(Stop::Transitions));
    }
    if over_budget(opts, total, found) {
        return Ok(Err(Stop::Memory(found)));
    }
    // The labels once the bounds hold (an order that trips them costs no label).
    let mut pairs = pairs;
    if labels {
        pairs
            .par_iter_mut()
            .enumerate()
            .try_for_each(|(j, out)| -> GResult<()> {
                let it = &cells[j];
                for p in out.iter_mut() {
                    p.label = Some(b.label(p.mode, &it.c, &cells[p.to].c)?);
                }
                Ok(())
            })?;
    }
    Ok(Ok(pairs))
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
        let mut parts: Vec<(Vec<Row>, bool)> = Vec::new();
        for p in ps.iter().filter(|p| p.choice == choice) {
            parts.push((rows_of(&b.polytope(&p.set)?), true));
        }
        if !b.inside_pre_x(mode, &it.c)? {
            for o in b.outside_pre_x(mode, &it.c)? {
                parts.push((rows_of(&b.polytope(&o)?), false));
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

/// The remainder of X_{M+1}, exactly and without volumes. `∪X_{M+1} ⊆ ∪X_M`, so a remainder
/// never disappears. When X_M covers X, its union is all of X (a closed set covering X up to
/// a null set is X), so `∪X_{M+1}` is `∪_j Y_j ∩ Pre_i(X)` up to the lower-dimensional sets
/// Bisim drops, and a remainder appears iff some `Y_j \ Pre_i(X)` is full-dimensional. The
/// cover grows by those parts and by the parts of cells that can reach the old cover (every
/// point of the new remainder is in one of them, up to a null set).
fn next_remainder<B: Backend>(
    b: &B,
    cur: &[Item<B::C>],
    rem: &Remainder<B::C>,
) -> GResult<Remainder<B::C>> {
    let mut outside = Vec::new();
    for it in cur {
        // `Y \ ∪_i Pre_i(X)` over the modes that can apply in Y (one without a discrete
        // input), as pieces: what no choice keeps in X.
        let mut pieces = vec![it.c.clone()];
        for (_, m) in it.choices() {
            let mut next = Vec::new();
            for p in &pieces {
                if !b.inside_pre_x(m, p)? {
                    next.extend(b.outside_pre_x(m, p)?);
                }
            }
            pieces = next;
            if pieces.is_empty() {
                break;
            }
        }
        outside.extend(pieces);
    }
    if !rem.exists && outside.is_empty() {
        return Ok(Remainder {
            exists: false,
            cover: Vec::new(),
            unknown: false,
        });
    }
    let mut cover = rem.cover.clone();
    cover.extend(outside);
    for it in cur {
        for p in &rem.cover {
            for (_, m) in it.choices() {
                if let Some(pre) = b.pre(m, p)? {
                    if let Some(q) = b.meet(&it.c, &pre)? {
                        cover.push(q);
                    }
                }
            }
        }
    }
    let mut seen = HashSet::new();
    cover.retain(|c| seen.insert(b.key(c)));
    Ok(Remainder {
        exists: true,
        cover,
        unknown: rem.unknown,
    })
}

/// Transitions into the remainder: `j → remainder` when `Y_j ∩ Pre_i(P)` is full-dimensional
/// for a piece P of the remainder's cover (from every cell, labelled U, when no cover is
/// known); the label is the smallest box containing the labels towards those pieces,
/// intersected with U (a superset of the exact label: sound for the simulation relation).
fn remainder_edges<B: Backend>(
    b: &B,
    sys: &System,
    cur: &[Item<B::C>],
    rem: &Remainder<B::C>,
    labels: bool,
) -> GResult<Vec<RemEdges>> {
    let targets = &rem.cover;
    // Each remainder piece's pre-set, once per mode in use (not once per cell).
    let modes: std::collections::BTreeSet<usize> = cur
        .iter()
        .flat_map(|it| it.choices())
        .map(|(_, m)| m)
        .collect();
    let jobs: Vec<(usize, usize)> = modes
        .iter()
        .flat_map(|&m| (0..targets.len()).map(move |p| (m, p)))
        .collect();
    let found: Vec<Option<B::Pre>> = jobs
        .par_iter()
        .map(|&(m, p)| b.pre(m, &targets[p]))
        .collect::<GResult<_>>()?;
    let pres: std::collections::HashMap<(usize, usize), Option<B::Pre>> =
        jobs.into_iter().zip(found).collect();
    let pre_of = |m: usize, p: usize| pres.get(&(m, p)).and_then(Option::as_ref);
    let edge = |it: &Item<B::C>, mode: usize| -> GResult<Option<Option<Polytope>>> {
        let mut hit: Vec<Polytope> = Vec::new();
        let mut any = false;
        if rem.unknown {
            any = true;
            if labels {
                hit.push(sys.u.clone());
            }
        }
        for (pi, p) in targets.iter().enumerate() {
            if let Some(pre) = pre_of(mode, pi) {
                if b.meet(&it.c, pre)?.is_some() {
                    any = true;
                    if labels {
                        hit.push(b.label(mode, &it.c, p)?);
                    }
                }
            }
        }
        if !any {
            return Ok(None);
        }
        if !labels {
            return Ok(Some(None));
        }
        Ok(Some(Some(box_hull(&hit, &sys.u)?)))
    };
    cur.par_iter()
        .map(|it| {
            let mut out = Vec::new();
            for (choice, mode) in it.choices() {
                if let Some(label) = edge(it, mode)? {
                    out.push((choice, label));
                }
            }
            Ok(out)
        })
        .collect()
}

/// A cell's transitions into the remainder: per value of the discrete input that has one
/// (one at most without a discrete input), its label (`None` below the emitted order).
type RemEdges = Vec<(Option<usize>, Option<Polytope>)>;

/// The smallest box containing the polytopes, intersected with U (U itself when a polytope's
/// box cannot be computed).
fn box_hull(ps: &[Polytope], u: &Polytope) -> GResult<Polytope> {
    if ps.len() == 1 {
        return Ok(ps[0].clone());
    }
    let m = u.dim();
    let mut lo = vec![f64::INFINITY; m];
    let mut hi = vec![f64::NEG_INFINITY; m];
    for p in ps {
        // In 1-D and 2-D the box comes from the vertices (no LP).
        let verts = if m <= 2 && m > 0 {
            super::vertices_of(p).ok()
        } else {
            None
        };
        match verts {
            Some(vs) if !vs.is_empty() => {
                for v in vs {
                    for i in 0..m {
                        lo[i] = lo[i].min(v[i]);
                        hi[i] = hi[i].max(v[i]);
                    }
                }
            }
            _ => match p.bounding_box() {
                Ok(bb) => {
                    for i in 0..m {
                        lo[i] = lo[i].min(bb.lo[i]);
                        hi[i] = hi[i].max(bb.hi[i]);
                    }
                }
                Err(_) => return Ok(u.clone()),
            },
        }
    }
    u.intersect(&Polytope::from_box(&lo, &hi)?)
}

#[allow(clippy::too_many_arguments)]
#[allow(
    clippy::expect_used,
    reason = "labels are computed for every transition of the emitted order"
)]
fn finish<B: Backend>(
    b: &B,
    _sys: &System,
    cur: Vec<Item<B::C>>,
    pairs: Vec<Vec<Pair<B::C>>>,
    rem: Remainder<B::C>,
    rem_edges: Vec<RemEdges>,
    mut stats: Vec<OrderStats>,
    order: usize,
    t_start: Instant,
    lp_start: u64,
) -> GResult<Abstraction> {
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
    let rem_id = if rem.exists { Some(cur.len()) } else { None };
    let mut transitions = Vec::new();
    for (j, ps) in pairs.into_iter().enumerate() {
        // Per value of the discrete input, its pairs (in target order) and then its edge to
        // the remainder: sorted by `(from, choice, to)`.
        let mut ps = ps.into_iter().peekable();
        for (choice, _) in cur[j].choices() {
            while let Some(p) = ps.next_if(|p| p.choice == choice) {
                transitions.push(Transition {
                    from: j,
                    to: p.to,
                    inputs: p.label.expect("labels are computed for the emitted order"),
                    choice,
                });
            }
            let edge = rem_edges[j].iter().find(|(c, _)| *c == choice);
            if let (Some(r), Some((_, Some(l)))) = (rem_id, edge) {
                transitions.push(Transition {
                    from: j,
                    to: r,
                    inputs: l.clone(),
                    choice,
                });
            }
        }
    }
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
    if let Some(last) = stats.last_mut() {
        last.seconds = t_start.elapsed().as_secs_f64();
        last.lps = lps().saturating_sub(lp_start);
    }
    Ok(Abstraction {
        order,
        cells,
        remainder: rem_id,
        transitions,
        orders: stats,
        rounds: Vec::new(),
    })
}
