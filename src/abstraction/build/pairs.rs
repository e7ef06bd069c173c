//! The pairs `Y_j ∩ Pre_i(Y_k)` of an order (the transitions of A_M and the sets of
//! Bisim(X_M)): the sweep index over the cells' bounding boxes that finds the candidate
//! targets of a source cell, the pre-sets computed once per (mode, cell) on first use, and the
//! bounds on transitions and memory checked as source cells finish. Before the emitted order
//! they are kept with their sets, for Bisim; at the emitted order they go straight into its
//! transitions, with their input sets.

use super::*;
use crate::polytope::SharedPolytopes;
use std::sync::Arc;

/// One pair `Y_j ∩ Pre_i(Y_k)` that is full-dimensional (`i` the mode of `choice`), of an
/// order that the next one is built from (the emitted order's pairs go straight into its
/// transitions, [`compute_transitions`]).
pub(super) struct Pair<C> {
    /// The discrete input's value (as [`Transition::choice`] stores it).
    pub(super) choice: Option<u32>,
    /// The set itself, for Bisim.
    pub(super) set: C,
}

/// A mode or cell index in the width a [`Pair`] keeps it.
#[expect(
    clippy::expect_used,
    reason = "a cell costs kilobytes (resources::BYTES_PER_CELL): 2^32 of them would not fit in memory"
)]
fn narrow(i: usize) -> u32 {
    u32::try_from(i).expect("fewer than 2^32 modes and cells")
}

/// A sweep index over the cells' bounding boxes, sorted by the lower corner's first
/// coordinate.
pub(super) struct Index {
    order: Vec<usize>,
    lo0: Vec<f64>,
    max_w0: f64,
}

impl Index {
    pub(super) fn new<C>(cells: &[Item<C>]) -> Index {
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
    pub(super) fn query<C>(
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
pub(in crate::abstraction) struct IndexEps {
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
    pub(in crate::abstraction) fn of<C>(cells: &[Item<C>]) -> IndexEps {
        let n = cells.first().map_or(0, |c| c.lo.len());
        let mut big = vec![1.0f64; n];
        for c in cells {
            for (r, b) in big.iter_mut().enumerate() {
                *b = b.max(c.lo[r].abs()).max(c.hi[r].abs());
            }
        }
        let eps = super::super::planar::PLANAR_EPS;
        IndexEps {
            touch: big.iter().copied().fold(1.0f64, f64::max) * eps,
            overlap: big.iter().map(|b| b * eps).collect(),
        }
    }

    /// Whether a cell's box `[lo, hi]` meets the image box `[qlo, qhi]`: with positive
    /// overlap on the `strict` axes, touching allowed on the others.
    pub(in crate::abstraction) fn admits(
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
pub(super) type PairsBySource<C> = Vec<Vec<Pair<C>>>;

/// What finds the pairs of a source cell: the sweep index over the cells' boxes, and the
/// pre-sets `Pre_i(Y_k)`, once per (mode, target), computed on first use: only pairs that
/// some candidate needs cost a pre-image, and a transition bound that trips early stops
/// before the rest are computed. `pre` is a pure function, so which thread computes a pre-set
/// does not change the result.
struct Finder<'a, B: Backend> {
    b: &'a B,
    cells: &'a [Item<B::C>],
    index: Index,
    eps: IndexEps,
    /// Per mode, the axes its image boxes must overlap with positive width.
    strict: Vec<Vec<bool>>,
    pres: Vec<OnceLock<GResult<Option<B::Pre>>>>,
}

impl<'a, B: Backend> Finder<'a, B> {
    fn new(b: &'a B, cells: &'a [Item<B::C>]) -> Self {
        let n_modes = cells
            .iter()
            .flat_map(|c| c.choices())
            .map(|(_, m)| m + 1)
            .max()
            .unwrap_or(0);
        Finder {
            b,
            cells,
            index: Index::new(cells),
            eps: IndexEps::of(cells),
            strict: (0..n_modes).map(|m| b.image_dependent_axes(m)).collect(),
            pres: (0..n_modes * cells.len())
                .map(|_| OnceLock::new())
                .collect(),
        }
    }

    /// Calls `found(choice, target, set)` on every full-dimensional pair of the source `it`,
    /// per value of the discrete input in target order. The candidate targets are the cells
    /// its image box meets; they are not stored: on systems whose cells overlap a lot the
    /// lists run to billions of entries.
    fn each_pair(
        &self,
        it: &Item<B::C>,
        mut found: impl FnMut(Option<u32>, usize, B::C),
    ) -> GResult<()> {
        let (b, cells) = (self.b, self.cells);
        for (choice, mode) in it.choices() {
            let (qlo, qhi) = b.image_box(mode, &it.c);
            for k in self
                .index
                .query(cells, &qlo, &qhi, &self.strict[mode], &self.eps)
            {
                let pre = self.pres[mode * cells.len() + k]
                    .get_or_init(|| b.pre(mode, &cells[k].c))
                    .as_ref()
                    .map_err(Clone::clone)?;
                let Some(pre) = pre else {
                    continue;
                };
                if let Some(set) = b.meet(&it.c, pre)? {
                    found(stored_choice(choice), k, set);
                }
            }
        }
        Ok(())
    }
}

/// The count of an order's pairs as source cells finish, against the bounds on transitions
/// and memory: once it is over one, the remaining cells are skipped, so memory stays near the
/// bound (whichever cells tripped it, the answer is the same).
struct Tally<'a> {
    opts: &'a BuildOptions<'a>,
    order: usize,
    cells: usize,
    done: AtomicUsize,
    found: AtomicUsize,
}

impl<'a> Tally<'a> {
    fn new(opts: &'a BuildOptions<'a>, order: usize, cells: usize) -> Self {
        Tally {
            opts,
            order,
            cells,
            done: AtomicUsize::new(0),
            found: AtomicUsize::new(0),
        }
    }

    /// Is the count over a bound: [`Stop::Transitions`] or [`Stop::Memory`].
    fn stop(&self) -> Option<Stop> {
        let found = self.found.load(Ordering::Relaxed);
        if found > self.opts.max_transitions {
            Some(Stop::Transitions)
        } else if over_budget(self.opts, self.cells, found) {
            Some(Stop::Memory(found))
        } else {
            None
        }
    }

    /// Counts a finished source cell's `n` pairs and reports progress.
    fn finished(&self, n: usize) {
        self.found.fetch_add(n, Ordering::Relaxed);
        if let Some(p) = self.opts.progress {
            let d = self.done.fetch_add(1, Ordering::Relaxed) + 1;
            p(self.order, d, self.cells);
        }
    }
}

/// Every full-dimensional `Y_j ∩ Pre_i(Y_k)` with its set, grouped by `j`, sorted by `k` (per
/// value of the discrete input), for an order the next one is built from. A [`Stop`] when
/// there are more than `opts.max_transitions` of them or their memory estimate passes
/// `opts.max_memory` (remainder edges come on top; the bound is on the cell-to-cell
/// transitions).
pub(super) fn compute_pairs<B: Backend>(
    b: &B,
    cells: &[Item<B::C>],
    order: usize,
    opts: &BuildOptions,
) -> GResult<Result<PairsBySource<B::C>, Stop>> {
    let finder = Finder::new(b, cells);
    let tally = Tally::new(opts, order, cells.len());
    let pairs: PairsBySource<B::C> = cells
        .par_iter()
        .map(|it| {
            let mut out = Vec::new();
            if tally.stop().is_some() {
                return Ok(out);
            }
            finder.each_pair(it, |choice, _, set| out.push(Pair { choice, set }))?;
            // Grown by doubling, the list held up to twice its length until the end of the order.
            out.shrink_to_fit();
            tally.finished(out.len());
            Ok(out)
        })
        .collect::<GResult<_>>()?;
    Ok(match tally.stop() {
        Some(stop) => Err(stop),
        None => Ok(pairs),
    })
}

/// Source cells whose pairs are found together in [`compute_transitions`]: enough to keep
/// both threads busy, few enough that their pair lists are small beside the transitions.
const SOURCE_BLOCK: usize = 512;

/// The transitions of the emitted order, sorted by `(from, choice, to)`: per source cell and
/// value of the discrete input, its pairs (in target order) and then its edge to the
/// remainder, when `rem` gives the remainder's id and each cell's edges to it. A [`Stop`] as
/// for [`compute_pairs`].
///
/// One vector, filled block of source cells after block: the pairs are not held beside it.
/// (Kept as pairs until every transition was written, they were half of a large build's peak
/// memory.) The input sets are computed once the bounds hold, so an order that trips them
/// costs none, each distinct one stored once in `pool`; until then a transition points to a
/// placeholder.
pub(super) fn compute_transitions<B: Backend>(
    b: &B,
    cells: &[Item<B::C>],
    rem: Option<(usize, &[RemEdges])>,
    pool: &SharedPolytopes,
    order: usize,
    opts: &BuildOptions,
) -> GResult<Result<Vec<Transition>, Stop>> {
    let finder = Finder::new(b, cells);
    let tally = Tally::new(opts, order, cells.len());
    let placeholder = Arc::new(Polytope::empty(0));
    let mut transitions: Vec<Transition> = Vec::new();
    for (block, sources) in cells.chunks(SOURCE_BLOCK).enumerate() {
        let found: Vec<Vec<(Option<u32>, u32)>> = sources
            .par_iter()
            .map(|it| {
                let mut out = Vec::new();
                if tally.stop().is_some() {
                    return Ok(out);
                }
                finder.each_pair(it, |choice, k, _| out.push((choice, narrow(k))))?;
                tally.finished(out.len());
                Ok(out)
            })
            .collect::<GResult<_>>()?;
        if let Some(stop) = tally.stop() {
            return Ok(Err(stop));
        }
        for (i, (it, out)) in sources.iter().zip(found).enumerate() {
            let from = block * SOURCE_BLOCK + i;
            let mut out = out.into_iter().peekable();
            for (choice, _) in it.choices() {
                let stored = stored_choice(choice);
                while let Some((_, to)) = out.next_if(|(c, _)| *c == stored) {
                    transitions.push(Transition {
                        from,
                        to: to as usize,
                        inputs: Arc::clone(&placeholder),
                        choice: stored,
                    });
                }
                let Some((r, edges)) = rem else {
                    continue;
                };
                if let Some((_, Some(l))) = edges[from].iter().find(|(c, _)| *c == choice) {
                    transitions.push(Transition {
                        from,
                        to: r,
                        inputs: pool.share(l.clone()),
                        choice: stored,
                    });
                }
            }
        }
    }
    // Grown by doubling (the kernel moves a large vector's pages, it does not copy them).
    transitions.shrink_to_fit();
    // The pre-sets are not needed for the input sets: freed, their memory holds them.
    drop(finder);
    let rem_id = rem.map(|(r, _)| r);
    transitions
        .par_iter_mut()
        .filter(|t| Some(t.to) != rem_id)
        .try_for_each(|t| -> GResult<()> {
            let it = &cells[t.from];
            let mode = it.mode_of(t.value());
            t.inputs = pool.share(b.input_set(mode, &it.c, &cells[t.to].c)?);
            Ok(())
        })?;
    Ok(Ok(transitions))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a large build holds per transition of the emitted order (its docs say why).
    #[test]
    fn a_transition_takes_32_bytes() {
        assert_eq!(std::mem::size_of::<Transition>(), 32);
    }
}
