//! An abstraction whose cover is refined cell by cell (spec-guided refinement, see
//! docs/refinement.md), with its transitions kept exact for whatever cover results.
//!
//! The cover starts as X_0. [`Adaptive::refine`] replaces some cells by pieces of them — by
//! [`RefineOperator::Split`] (the cover stays a partition) or by [`RefineOperator::BisimSplit`]
//! (the paper's `Split({Y ∩ Pre_i(Y_k)})` over the cell's successors, plus the part of `Y`
//! that no input keeps in X, so the cover still covers `Y`) — and recomputes only the
//! transitions that touch a new piece:
//!
//! - out of a piece `c ⊆ p`: a transition `c → t` with `t ⊆ k` implies `p → k`, so the
//!   candidates are the old successors of `p`, each replaced by its own pieces when it was
//!   refined in the same round;
//! - into a piece `c' ⊆ p'` from a cell `s` that was not refined: the candidates are the
//!   sources of `p'`'s old transitions.
//!
//! Transitions between cells that were not refined are untouched. So a round costs in
//! proportion to the picked cells and their neighbours, not to the whole cover. Everything is
//! computed in parallel and collected in slot order: the result does not depend on the
//! thread count.

use super::backend::{Backend, GResult};
use super::build::{
    initial_cover, item, name_cells, namer, sort_key, IndexEps, Item, REMAINDER_VOLUME_TOL,
};
use super::names;
use super::{stored_choice, Abstraction, Cell, CellChoice, Transition};
use crate::model::System;
use crate::polytope::{HalfSpace, Norm, Polytope, SharedPolytopes, SplitPolicy};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

mod join;

pub use crate::model::RefineOperator;

/// A live cell of the cover with its transitions.
struct Node<B: Backend> {
    item: Item<B::C>,
    poly: Polytope,
    volume: f64,
    /// Diameter in the infinity norm (the rounds report the largest and smallest).
    diam_inf: f64,
    /// Per choice of the cell ([`Item::choices`]: one without a discrete input), its exits.
    exits: Vec<Vec<Polytope>>,
    /// Successor slot → its input sets, one per choice (value of the discrete input, `None`
    /// without one) under which the transition exists, in choice order.
    succ: BTreeMap<usize, Vec<ChoiceInputs>>,
    /// Predecessor slots.
    pred: BTreeSet<usize>,
    /// `Pre_i(cell)` per mode, computed on first use.
    pres: Vec<OnceLock<GResult<Option<B::Pre>>>>,
}

/// A choice (the discrete input's value, `None` without one) and the shared input set
/// under it.
type ChoiceInputs = (Option<usize>, Arc<Polytope>);

/// The transitions found from one source: `(source, [(target, choice, inputs)], pairs
/// tested)`.
type Found = (usize, Vec<(usize, Option<usize>, Arc<Polytope>)>, usize);

/// What one call of [`Adaptive::refine`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RefineStep {
    /// Cells that were replaced.
    pub refined: usize,
    /// Cells added.
    pub added: usize,
    /// Transitions computed (candidate pairs tested exactly).
    pub pairs_tested: usize,
    /// The slots that were replaced (no longer live).
    pub removed: Vec<usize>,
    /// Per replaced slot, the slots of its new pieces (pieces that duplicated a live cell are
    /// not listed).
    pub children: BTreeMap<usize, Vec<usize>>,
}

/// An abstraction with a refinable cover (see the module docs).
pub struct Adaptive<'a, B: Backend> {
    b: &'a B,
    slots: Vec<Option<Node<B>>>,
    /// Live cells by key (the cover is a set).
    keys: HashMap<Vec<i64>, usize>,
    /// Live names, to keep them unique.
    names: HashSet<String>,
    /// Names cells after their vertices.
    namer: names::Namer,
    /// X_0 leaves a gap: a remainder state that every cell may reach, whatever the input.
    gap: bool,
    n_modes: usize,
    strict: Vec<Vec<bool>>,
    eps: IndexEps,
    /// U, the input set of every edge into the remainder.
    u: Arc<Polytope>,
    /// The live transitions' input sets, each distinct one stored once (pruned of the sets no
    /// live transition has as the rounds take the changes).
    inputs: SharedPolytopes,
    split: SplitPolicy,
    /// Slots whose cell or outgoing transitions changed since [`Adaptive::take_dirty`].
    dirty: BTreeSet<usize>,
    /// Slots created since [`Adaptive::take_dirty`].
    created: BTreeSet<usize>,
    /// Wall-clock seconds spent building the cover: X_0, the cuts and the joins, with their
    /// exact transitions ([`Adaptive::build_seconds`]).
    seconds: f64,
}

/// What changed since the last [`Adaptive::take_dirty`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Changes {
    /// Live slots whose cell or outgoing transitions changed (the created ones included).
    pub dirty: BTreeSet<usize>,
    /// Live slots created. An old cell's new transitions all lead to created cells.
    pub created: BTreeSet<usize>,
}

impl<'a, B: Backend> Adaptive<'a, B> {
    /// The cover X_0 with all its transitions. `split` is the policy of
    /// [`RefineOperator::BisimSplit`].
    pub fn new(b: &'a B, sys: &System, split: SplitPolicy) -> GResult<Option<Adaptive<'a, B>>> {
        let start = Instant::now();
        let mut cells = initial_cover(b, sys)?;
        if cells.is_empty() {
            return Ok(None);
        }
        let grid = b.grid();
        cells.sort_by_cached_key(|it| sort_key(it, grid));
        let namer = namer(sys)?;
        name_cells(b, &mut cells, sys, &namer)?;
        let mut cover_vol = 0.0;
        for it in &cells {
            cover_vol += b.volume(&it.c)?;
        }
        let gap = b
            .x_volume()
            .ok()
            .is_some_and(|v| v - cover_vol > REMAINDER_VOLUME_TOL * v);
        let n_modes = sys.modes.len();
        let strict = (0..n_modes).map(|m| b.image_dependent_axes(m)).collect();
        let eps = IndexEps::of(&cells);
        let mut ad = Adaptive {
            b,
            slots: Vec::new(),
            keys: HashMap::new(),
            names: HashSet::new(),
            namer,
            gap,
            n_modes,
            strict,
            eps,
            u: Arc::new(sys.u.clone()),
            inputs: SharedPolytopes::new(),
            split,
            dirty: BTreeSet::new(),
            created: BTreeSet::new(),
            seconds: 0.0,
        };
        let n = cells.len();
        ad.insert_cells(cells)?;
        // Every cell against every cell whose box its image meets.
        let all: Vec<usize> = (0..n).collect();
        let jobs: Vec<(usize, Vec<usize>)> = all.iter().map(|&s| (s, all.clone())).collect();
        ad.connect(jobs)?;
        ad.seconds = start.elapsed().as_secs_f64();
        Ok(Some(ad))
    }

    /// Adds cells (already named) as live slots, with their output geometry; returns the slots.
    fn insert_cells(&mut self, items: Vec<Item<B::C>>) -> GResult<Vec<usize>> {
        let b = self.b;
        let geo: Vec<(Polytope, f64, f64, Vec<Vec<Polytope>>)> = items
            .par_iter()
            .map(|it| {
                let exits = it
                    .choices()
                    .iter()
                    .map(|&(_, m)| b.exits(m, &it.c))
                    .collect::<GResult<_>>()?;
                Ok((
                    b.polytope(&it.c)?,
                    b.volume(&it.c)?,
                    b.diam(&it.c, Norm::Inf)?,
                    exits,
                ))
            })
            .collect::<GResult<_>>()?;
        let mut out = Vec::with_capacity(items.len());
        for (it, (poly, volume, diam_inf, exits)) in items.into_iter().zip(geo) {
            let slot = self.slots.len();
            self.keys.insert(it.key.clone(), slot);
            self.names.insert(it.name.clone());
            self.slots.push(Some(Node {
                item: it,
                poly,
                volume,
                diam_inf,
                exits,
                succ: BTreeMap::new(),
                pred: BTreeSet::new(),
                pres: (0..self.n_modes).map(|_| OnceLock::new()).collect(),
            }));
            self.dirty.insert(slot);
            self.created.insert(slot);
            out.push(slot);
        }
        Ok(out)
    }

    #[allow(
        clippy::expect_used,
        reason = "callers pass the slots of the live cover; a slot is emptied only when its cell is replaced"
    )]
    fn node(&self, slot: usize) -> &Node<B> {
        self.slots[slot].as_ref().expect("a live slot")
    }

    fn pre_of(&self, mode: usize, slot: usize) -> GResult<Option<&B::Pre>> {
        let n = self.node(slot);
        n.pres[mode]
            .get_or_init(|| self.b.pre(mode, &n.item.c))
            .as_ref()
            .map(Option::as_ref)
            .map_err(Clone::clone)
    }

    /// Does the image box of `s` meet the box of `t` (as the uniform construction's index
    /// decides it)?
    fn may_reach(&self, qlo: &[f64], qhi: &[f64], mode: usize, t: usize) -> bool {
        let c = &self.node(t).item;
        self.eps.admits(&c.lo, &c.hi, qlo, qhi, &self.strict[mode])
    }

    /// Tests each `(source, candidate targets)` exactly and records the transitions found;
    /// returns the number of pairs tested.
    fn connect(&mut self, jobs: Vec<(usize, Vec<usize>)>) -> GResult<usize> {
        let found: Vec<Found> = jobs
            .par_iter()
            .map(|(s, cands)| {
                let src = &self.node(*s).item;
                let mut out = Vec::new();
                let mut tested = 0;
                // Per value of the discrete input (one pass without one), under its mode.
                for (choice, mode) in src.choices() {
                    let (qlo, qhi) = self.b.image_box(mode, &src.c);
                    for &t in cands {
                        if !self.may_reach(&qlo, &qhi, mode, t) {
                            continue;
                        }
                        tested += 1;
                        let Some(pre) = self.pre_of(mode, t)? else {
                            continue;
                        };
                        if self.b.meets(&src.c, pre)? {
                            let inputs = self.b.input_set(mode, &src.c, &self.node(t).item.c)?;
                            out.push((t, choice, self.inputs.share(inputs)));
                        }
                    }
                }
                Ok((*s, out, tested))
            })
            .collect::<GResult<_>>()?;
        let mut tested = 0;
        for (s, ts, n) in found {
            tested += n;
            if !ts.is_empty() {
                self.dirty.insert(s);
            }
            for (t, choice, inputs) in ts {
                if let Some(node) = self.slots[t].as_mut() {
                    node.pred.insert(s);
                }
                if let Some(node) = self.slots[s].as_mut() {
                    let sets = node.succ.entry(t).or_default();
                    // A recomputed pair replaces what was known under that choice.
                    sets.retain(|(c, _)| *c != choice);
                    sets.push((choice, inputs));
                    sets.sort_by_key(|(c, _)| *c);
                }
            }
        }
        Ok(tested)
    }

    /// The pieces that replace the cell in `slot`; with `axis`, Split cuts at the midpoint
    /// of the cell's box along it instead of along its longest side.
    fn pieces(&self, slot: usize, op: RefineOperator, axis: Option<usize>) -> GResult<Vec<B::C>> {
        let n = self.node(slot);
        let b = self.b;
        match (op, axis) {
            (RefineOperator::Split, Some(i)) => {
                let (lo, hi) = b.bbox(&n.item.c);
                let mid = 0.5 * (lo[i] + hi[i]);
                let mut e = vec![0.0; lo.len()];
                e[i] = 1.0;
                let below = b.clip(&n.item.c, &[HalfSpace::new(e.clone(), mid)])?;
                let above = b.clip(
                    &n.item.c,
                    &[HalfSpace::new(e.iter().map(|v| -v).collect(), -mid)],
                )?;
                Ok(below.into_iter().chain(above).collect())
            }
            (RefineOperator::Split, None) => b.split(&n.item.c, &SplitPolicy::Bisect),
            (RefineOperator::BisimSplit, _) => {
                let mode = n.item.mode;
                let mut sets = Vec::new();
                for &k in n.succ.keys() {
                    if let Some(pre) = self.pre_of(mode, k)? {
                        if let Some(q) = b.meet(&n.item.c, pre)? {
                            sets.push(q);
                        }
                    }
                }
                // Keep the part that every input takes out of X: the cover must still cover
                // the cell (it loses, but a run may start there).
                if !b.inside_pre_x(mode, &n.item.c)? {
                    sets.extend(b.outside_pre_x(mode, &n.item.c)?);
                }
                let mut seen = HashSet::new();
                let mut out = Vec::new();
                for s in sets {
                    if !seen.insert(b.key(&s)) {
                        continue;
                    }
                    for p in b.split(&s, &self.split)? {
                        if seen.insert(b.key(&p)) {
                            out.push(p);
                        }
                    }
                }
                Ok(out)
            }
        }
    }

    /// Replaces the cells in `picked` (live slots) by their pieces and recomputes the
    /// transitions that touch a piece. Cells whose pieces are just the cell are left alone.
    pub fn refine(&mut self, picked: &[usize], op: RefineOperator) -> GResult<RefineStep> {
        self.refine_with(picked, op, &BTreeMap::new())
    }

    /// [`Adaptive::refine`], with the Split pieces of the cells of `axes` cut at the midpoint
    /// of their box along the axis given there (the other picks by the split policy).
    pub fn refine_with(
        &mut self,
        picked: &[usize],
        op: RefineOperator,
        axes: &BTreeMap<usize, usize>,
    ) -> GResult<RefineStep> {
        let start = Instant::now();
        let mut picked: Vec<usize> = picked.to_vec();
        picked.sort_unstable();
        picked.dedup();
        let pieces: Vec<Vec<B::C>> = picked
            .par_iter()
            .map(|&s| self.pieces(s, op, axes.get(&s).copied()))
            .collect::<GResult<_>>()?;
        let b = self.b;
        // New items, in picked order (deterministic); duplicates of live cells are dropped.
        let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        let mut refined = Vec::new();
        let mut new_items: Vec<(usize, Item<B::C>)> = Vec::new();
        let mut new_keys: HashSet<Vec<i64>> = HashSet::new();
        for (&p, ps) in picked.iter().zip(pieces) {
            let parent = &self.node(p).item;
            let mut its = Vec::new();
            for c in ps {
                let mut it = item(b, c, parent.mode, parent.labels.clone());
                // A piece lies in the panes of its parent: the same mode per value.
                it.alts = parent.alts.clone();
                if it.key == parent.key {
                    its.clear();
                    break;
                }
                // The piece's own name: its parent's group, its own vertices.
                it.name = self
                    .namer
                    .name(names::group_of(&parent.name), &b.vertices(&it.c)?);
                its.push(it);
            }
            if its.is_empty() {
                continue;
            }
            refined.push(p);
            for it in its {
                if self.keys.contains_key(&it.key) || !new_keys.insert(it.key.clone()) {
                    continue;
                }
                new_items.push((p, it));
            }
        }
        self.unique_names(new_items.iter_mut().map(|(_, it)| it));
        let parents: Vec<usize> = new_items.iter().map(|(p, _)| *p).collect();
        let slots = self.insert_cells(new_items.into_iter().map(|(_, it)| it).collect())?;
        for (p, s) in parents.into_iter().zip(&slots) {
            children.entry(p).or_default().push(*s);
        }
        let pairs_tested = self.rewire(&refined, &children)?;
        self.seconds += start.elapsed().as_secs_f64();
        Ok(RefineStep {
            refined: refined.len(),
            added: slots.len(),
            pairs_tested,
            removed: refined,
            children,
        })
    }

    /// Wall-clock seconds spent building the cover so far: X_0, then every
    /// [`Adaptive::refine_with`] and [`Adaptive::join`], their exact transitions included.
    pub fn build_seconds(&self) -> f64 {
        self.seconds
    }

    /// Every transition between live cells, computed from scratch (every pair whose boxes
    /// allow it), as `(from slot, to slot)`: what the incremental rounds must have kept.
    #[doc(hidden)]
    pub fn transitions_from_scratch(&self) -> GResult<Vec<(usize, usize)>> {
        let live: Vec<usize> = (0..self.slots.len())
            .filter(|s| self.slots[*s].is_some())
            .collect();
        let per: Vec<Vec<(usize, usize)>> = live
            .par_iter()
            .map(|&s| {
                let src = &self.node(s).item;
                let mut out = Vec::new();
                for (_, mode) in src.choices() {
                    let (qlo, qhi) = self.b.image_box(mode, &src.c);
                    for &t in &live {
                        if !self.may_reach(&qlo, &qhi, mode, t) {
                            continue;
                        }
                        if let Some(pre) = self.b.pre(mode, &self.node(t).item.c)? {
                            if self.b.meets(&src.c, &pre)? {
                                out.push((s, t));
                            }
                        }
                    }
                }
                out.sort_unstable();
                out.dedup();
                Ok(out)
            })
            .collect::<GResult<_>>()?;
        Ok(per.into_iter().flatten().collect())
    }

    /// Every transition kept, as `(from slot, to slot)`, sorted.
    #[doc(hidden)]
    pub fn transitions_kept(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (s, n) in self.slots.iter().enumerate() {
            if let Some(n) = n {
                out.extend(n.succ.keys().map(|&t| (s, t)));
            }
        }
        out
    }

    /// The live slots in canonical order (the state ids of [`Adaptive::abstraction`]).
    pub fn live(&self) -> Vec<usize> {
        let grid = self.b.grid();
        let mut live: Vec<(Vec<i64>, usize)> = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(s, n)| n.as_ref().map(|n| (sort_key(&n.item, grid), s)))
            .collect();
        live.sort();
        live.into_iter().map(|(_, s)| s).collect()
    }

    /// `(outgoing, incoming)` transitions of a live cell: what refining it touches.
    pub fn degree(&self, slot: usize) -> (usize, usize) {
        let n = self.node(slot);
        (n.succ.len(), n.pred.len())
    }

    /// Number of live cells.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// No live cell (never true after [`Adaptive::new`] returned one).
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// Number of cell-to-cell transitions.
    pub fn n_transitions(&self) -> usize {
        self.slots
            .iter()
            .flatten()
            .map(|n| {
                // One transition per choice under which the pair exists; with a gap, one
                // edge to the remainder per choice.
                n.succ.values().map(Vec::len).sum::<usize>()
                    + if self.gap { n.exits.len() } else { 0 }
            })
            .sum::<usize>()
    }

    /// What changed (new cells, and cells whose outgoing transitions changed) since the last
    /// call, and forgets it.
    pub fn take_dirty(&mut self) -> Changes {
        // Once per round: the input sets of replaced cells' transitions are let go.
        self.inputs.prune();
        let live = |s: &usize| self.slots[*s].is_some();
        let dirty = std::mem::take(&mut self.dirty);
        let created = std::mem::take(&mut self.created);
        Changes {
            dirty: dirty.into_iter().filter(live).collect(),
            created: created.into_iter().filter(live).collect(),
        }
    }

    /// The largest and smallest cell diameter in a norm.
    pub fn diameters(&self, norm: Norm) -> GResult<(f64, f64)> {
        let ds: Vec<f64> = if norm == Norm::Inf {
            self.slots.iter().flatten().map(|n| n.diam_inf).collect()
        } else {
            self.slots
                .par_iter()
                .flatten()
                .map(|n| self.b.diam(&n.item.c, norm))
                .collect::<GResult<_>>()?
        };
        let max = ds.iter().cloned().fold(0.0f64, f64::max);
        let min = ds.iter().cloned().fold(f64::INFINITY, f64::min);
        Ok((max, if min.is_finite() { min } else { 0.0 }))
    }

    /// Is `slot` a live cell?
    pub fn is_live(&self, slot: usize) -> bool {
        self.slots.get(slot).is_some_and(Option::is_some)
    }

    /// One more than the largest slot ever used (slots are never reused).
    pub fn slot_bound(&self) -> usize {
        self.slots.len()
    }

    /// The live slots in slot order (cheaper than [`Adaptive::live`] when the order does not
    /// matter).
    pub fn live_slots(&self) -> impl Iterator<Item = usize> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter_map(|(s, n)| n.as_ref().map(|_| s))
    }

    /// The volume of a live cell.
    pub fn volume(&self, slot: usize) -> f64 {
        self.node(slot).volume
    }

    /// The polytope of a live cell.
    pub fn poly(&self, slot: usize) -> &Polytope {
        &self.node(slot).poly
    }

    /// The name of a live cell.
    pub fn name(&self, slot: usize) -> &str {
        &self.node(slot).item.name
    }

    /// The regions (indices into `System::regions`) a live cell lies in.
    pub fn labels(&self, slot: usize) -> &[usize] {
        &self.node(slot).item.labels
    }

    /// The successor cells of a live cell (not the remainder), ascending.
    pub fn successors(&self, slot: usize) -> impl Iterator<Item = usize> + '_ {
        self.node(slot).succ.keys().copied()
    }

    /// The cells a live cell has transitions to or from (a cell can be listed twice).
    pub fn neighbours(&self, slot: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.node(slot);
        n.succ.keys().chain(&n.pred).copied()
    }

    /// The successor cells of a live cell under one value of the discrete input (`None`
    /// without one), ascending.
    pub fn successors_under(
        &self,
        slot: usize,
        choice: Option<usize>,
    ) -> impl Iterator<Item = usize> + '_ {
        self.node(slot)
            .succ
            .iter()
            .filter(move |(_, ls)| ls.iter().any(|(c, _)| *c == choice))
            .map(|(t, _)| *t)
    }

    /// The values of the discrete input a live cell can take (`[None]` without one), each
    /// with whether some state leaves X under it.
    pub fn choices(&self, slot: usize) -> Vec<(Option<usize>, bool)> {
        let n = self.node(slot);
        n.item
            .choices()
            .into_iter()
            .zip(&n.exits)
            .map(|((c, _), e)| (c, !e.is_empty()))
            .collect()
    }

    /// Per choice of a live cell ([`Adaptive::choices`]), the box of its image.
    pub fn image_boxes(&self, slot: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
        let it = &self.node(slot).item;
        it.choices()
            .into_iter()
            .map(|(_, m)| self.b.image_box(m, &it.c))
            .collect()
    }

    /// The mode of a live cell (under the first value of the discrete input, if any).
    pub fn mode(&self, slot: usize) -> usize {
        self.node(slot).item.mode
    }

    /// The bounding box of a live cell, `(lo, hi)`.
    pub fn bbox(&self, slot: usize) -> (&[f64], &[f64]) {
        let it = &self.node(slot).item;
        (&it.lo, &it.hi)
    }

    /// The cells with a transition into a live cell, ascending.
    pub fn predecessors(&self, slot: usize) -> impl Iterator<Item = usize> + '_ {
        self.node(slot).pred.iter().copied()
    }

    /// X_0 leaves a gap: every cell has a transition to the remainder state.
    pub fn has_gap(&self) -> bool {
        self.gap
    }

    /// The part of the cover that the input classes of `sources` (live slots) need: those
    /// cells with their transitions, and their successors without theirs, as an
    /// [`Abstraction`] whose state ids keep the canonical order of [`Adaptive::abstraction`]
    /// (so classes computed on it equal those computed on the whole cover), with the slot of
    /// every state id. Its cost is proportional to the sources and their neighbours.
    pub fn sub_abstraction(&self, sources: &[usize]) -> (Abstraction, Vec<usize>) {
        let grid = self.b.grid();
        let mut set: BTreeSet<usize> = sources.iter().copied().collect();
        for &s in sources {
            set.extend(self.node(s).succ.keys().copied());
        }
        let mut keyed: Vec<(Vec<i64>, usize)> = set
            .into_iter()
            .map(|s| (sort_key(&self.node(s).item, grid), s))
            .collect();
        keyed.sort();
        let slots: Vec<usize> = keyed.into_iter().map(|(_, s)| s).collect();
        let id_of: HashMap<usize, usize> =
            slots.iter().enumerate().map(|(id, &s)| (s, id)).collect();
        let is_source: HashSet<usize> = sources.iter().copied().collect();
        self.assemble(
            &slots,
            |s| is_source.contains(&s),
            |s| id_of.get(&s).copied(),
        )
    }

    /// The cells of `slots` (in that order, as state ids) with the transitions of those for
    /// which `with_transitions` holds; `id_of` maps a slot to its state id.
    fn assemble(
        &self,
        slots: &[usize],
        with_transitions: impl Fn(usize) -> bool,
        id_of: impl Fn(usize) -> Option<usize>,
    ) -> (Abstraction, Vec<usize>) {
        let n = slots.len();
        let rem = self.gap.then_some(n);
        let mut cells = Vec::with_capacity(n);
        let mut transitions = Vec::new();
        for (id, &s) in slots.iter().enumerate() {
            let node = self.node(s);
            let choices = node
                .item
                .alts
                .iter()
                .zip(&node.exits)
                .map(|(&mode, exits)| CellChoice {
                    mode,
                    exits: exits.clone(),
                })
                .collect();
            cells.push(Cell {
                id,
                name: node.item.name.clone(),
                mode: node.item.mode,
                labels: node.item.labels.clone(),
                poly: node.poly.clone(),
                volume: node.volume,
                exits: node.exits.first().cloned().unwrap_or_default(),
                choices,
            });
            if !with_transitions(s) {
                continue;
            }
            // Sorted by `(from, choice, to)`, as the uniform construction's, with the edge
            // to the remainder last per choice.
            let mut out: Vec<(Option<usize>, usize, &Arc<Polytope>)> = node
                .succ
                .iter()
                .filter_map(|(t, ls)| id_of(*t).map(|t| (t, ls)))
                .flat_map(|(t, ls)| ls.iter().map(move |(c, l)| (*c, t, l)))
                .collect();
            out.sort_by_key(|(c, t, _)| (*c, *t));
            let mut out = out.into_iter().peekable();
            for (choice, _) in node.item.choices() {
                while let Some((_, t, l)) = out.next_if(|(c, _, _)| *c == choice) {
                    transitions.push(Transition {
                        from: id,
                        to: t,
                        inputs: Arc::clone(l),
                        choice: stored_choice(choice),
                    });
                }
                if let Some(r) = rem {
                    transitions.push(Transition {
                        from: id,
                        to: r,
                        inputs: Arc::clone(&self.u),
                        choice: stored_choice(choice),
                    });
                }
            }
        }
        (
            Abstraction {
                order: 0,
                cells,
                remainder: rem,
                transitions,
                orders: Vec::new(),
                rounds: Vec::new(),
            },
            slots.to_vec(),
        )
    }

    /// The current cover as an [`Abstraction`] (order 0, no figures: the caller adds its
    /// rounds), with the slot of every state id.
    pub fn abstraction(&self) -> (Abstraction, Vec<usize>) {
        let live = self.live();
        let mut id_of = vec![usize::MAX; self.slots.len()];
        for (id, &s) in live.iter().enumerate() {
            id_of[s] = id;
        }
        self.assemble(&live, |_| true, |s| Some(id_of[s]))
    }
}
