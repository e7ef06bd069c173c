//! The pairs `Y_j ∩ Pre_i(Y_k)` of an order (the transitions of A_M and the sets of
//! Bisim(X_M)): the sweep index over the cells' bounding boxes that finds the candidate
//! targets of a source cell, the pre-sets computed once per (mode, cell) on first use, and the
//! bounds on transitions and memory checked as source cells finish.

use super::*;
use crate::polytope::SharedPolytopes;
use std::sync::Arc;

/// One pair `Y_j ∩ Pre_i(Y_k)` that is full-dimensional (`i` the mode of `choice`).
/// 32 bytes: the emitted order's pairs are all held while its transitions are written, so
/// their size adds to a large build's peak as much as the transitions' own.
pub(super) struct Pair<C> {
    /// The discrete input's value (as [`Transition::choice`] stores it).
    pub(super) choice: Option<u32>,
    mode: u32,
    to: u32,
    /// The set itself, for Bisim; `None` at the emitted order, which no next order is built
    /// from. Kept there, the sets were most of a large build's memory (a vertex-and-facet
    /// polytope per transition). Boxed: inline, the `None` would still take the set's size.
    pub(super) set: Option<Box<C>>,
    /// Its input set, shared, at the emitted order only.
    pub(super) inputs: Option<Arc<Polytope>>,
}

impl<C> Pair<C> {
    /// The target cell's index.
    pub(super) fn to(&self) -> usize {
        self.to as usize
    }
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

/// Every full-dimensional `Y_j ∩ Pre_i(Y_k)`, grouped by `j`, sorted by `k`. At the emitted
/// order (`emitted`), with their input sets (computed after the bounds are checked, each
/// distinct one stored once in `pool`) and without the sets themselves; before it, with the
/// sets and without input sets. A [`Stop`] when there
/// are more than `opts.max_transitions` of them or their memory estimate passes `opts.max_memory`:
/// the count is kept as source cells finish, and once it is over a bound the remaining cells are
/// skipped, so memory stays near the bound (whichever cells tripped it, the answer is the same).
pub(super) fn compute_pairs<B: Backend>(
    b: &B,
    cells: &[Item<B::C>],
    emitted: Option<&SharedPolytopes>,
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
                            choice: stored_choice(choice),
                            mode: narrow(mode),
                            to: narrow(k),
                            set: emitted.is_none().then(|| Box::new(set)),
                            inputs: None,
                        });
                    }
                }
            }
            // Grown by doubling, the list held up to twice its length until the end of the order.
            out.shrink_to_fit();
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
    // The input sets once the bounds hold (an order that trips them costs none).
    let mut pairs = pairs;
    if let Some(pool) = emitted {
        pairs
            .par_iter_mut()
            .enumerate()
            .try_for_each(|(j, out)| -> GResult<()> {
                let it = &cells[j];
                for p in out.iter_mut() {
                    let to = &cells[p.to()].c;
                    p.inputs = Some(pool.share(b.input_set(p.mode as usize, &it.c, to)?));
                }
                Ok(())
            })?;
    }
    Ok(Ok(pairs))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a large build holds per transition while it writes the emitted order: a pair
    /// and a transition (the docs of both say why each is this size).
    #[test]
    fn a_pair_and_a_transition_take_32_bytes_each() {
        assert_eq!(std::mem::size_of::<Pair<Polytope>>(), 32);
        assert_eq!(std::mem::size_of::<Transition>(), 32);
    }
}
