//! Rewiring the cover after cells are replaced, and joining pieces back into the cell they
//! were cut from (docs/semantics.md, "Joining pieces back").
//!
//! Both [`Adaptive::refine_with`] and [`Adaptive::join`] replace live cells by new ones whose
//! union is the same set: a refined cell by its pieces, a group of pieces by their whole. So
//! the candidates of the new cells' transitions are the old cells' neighbours, and only the
//! pairs that touch a new cell are tested again.

use super::{Adaptive, Backend, GResult, Item};
use crate::abstraction::build::item;
use crate::abstraction::names;
use std::collections::{BTreeMap, BTreeSet};

impl<B: Backend> Adaptive<'_, B> {
    /// Gives every new item a name no live cell has: a hash collision with a live cell or a
    /// sibling gets a suffix.
    pub(super) fn unique_names<'i>(&mut self, items: impl Iterator<Item = &'i mut Item<B::C>>)
    where
        B::C: 'i,
    {
        for it in items {
            if self.names.contains(&it.name) {
                let base = it.name.clone();
                let mut k = 1;
                while self.names.contains(&format!("{base}'{k}")) {
                    k += 1;
                }
                it.name = format!("{base}'{k}");
            }
            self.names.insert(it.name.clone());
        }
    }

    /// Detaches the `refined` slots, whose cells `children` (live slots, already inserted)
    /// now cover, and tests the pairs that touch a new cell: out of a new cell, its old cells'
    /// successors (each replaced by its new cells when it was replaced too); into a new cell,
    /// the old cells' predecessors that were not replaced. Returns the pairs tested.
    pub(super) fn rewire(
        &mut self,
        refined: &[usize],
        children: &BTreeMap<usize, Vec<usize>>,
    ) -> GResult<usize> {
        // Detach the refined cells, remembering their neighbours.
        let removed: BTreeSet<usize> = refined.iter().copied().collect();
        // Their neighbours first: detaching one refined cell edits the lists of the others.
        let mut old_succ: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        let mut old_pred: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for &p in refined {
            let node = self.node(p);
            old_succ.insert(p, node.succ.keys().copied().collect());
            old_pred.insert(p, node.pred.iter().copied().collect());
        }
        for &p in refined {
            let Some(node) = self.slots[p].take() else {
                continue;
            };
            self.keys.remove(&node.item.key);
            self.names.remove(&node.item.name);
            for &k in node.succ.keys() {
                if let Some(t) = self.slots[k].as_mut() {
                    t.pred.remove(&p);
                }
            }
            for &s in &node.pred {
                if let Some(src) = self.slots[s].as_mut() {
                    src.succ.remove(&p);
                    self.dirty.insert(s);
                }
            }
        }
        let expand = |k: usize, out: &mut BTreeSet<usize>| {
            if removed.contains(&k) {
                out.extend(children.get(&k).into_iter().flatten().copied());
            } else {
                out.insert(k);
            }
        };
        // Out of every new piece: its parent's successors, expanded.
        let mut jobs: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
        for (p, cs) in children {
            let mut cands = BTreeSet::new();
            for &k in old_succ.get(p).into_iter().flatten() {
                expand(k, &mut cands);
            }
            for &c in cs {
                jobs.entry(c).or_default().extend(cands.iter().copied());
            }
        }
        // Into every new piece from a cell that was not refined.
        for (p, srcs) in &old_pred {
            for &s in srcs {
                if removed.contains(&s) || self.slots[s].is_none() {
                    continue;
                }
                let e = jobs.entry(s).or_default();
                e.extend(children.get(p).into_iter().flatten().copied());
            }
        }
        let jobs: Vec<(usize, Vec<usize>)> = jobs
            .into_iter()
            .map(|(s, ts)| {
                (
                    s,
                    ts.into_iter()
                        .filter(|t| self.slots[*t].is_some())
                        .collect(),
                )
            })
            .collect();
        self.connect(jobs)
    }

    /// The geometry of the cell in a live slot (what [`Adaptive::join`] takes back).
    pub fn cell(&self, slot: usize) -> &B::C {
        &self.node(slot).item.c
    }

    /// Replaces each group of live slots by one cell, `whole`, and recomputes the transitions
    /// that touch it. The caller guarantees that the group's cells are exactly the pieces
    /// [`Adaptive::refine_with`] cut from `whole` (so the cover stays a cover, and the
    /// group's mode per value and labels are the whole's). Returns the new slot per group
    /// (`None` for an empty group), and the pairs tested.
    pub fn join(
        &mut self,
        groups: Vec<(Vec<usize>, B::C)>,
    ) -> GResult<(Vec<Option<usize>>, usize)> {
        let start = std::time::Instant::now();
        let b = self.b;
        let mut items = Vec::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut which = Vec::with_capacity(groups.len());
        for (group, whole) in groups {
            let Some(&first) = group.first() else {
                which.push(None);
                continue;
            };
            let piece = &self.node(first).item;
            let mut it = item(b, whole, piece.mode, piece.labels.clone());
            it.alts = piece.alts.clone();
            it.name = self
                .namer
                .name(names::group_of(&piece.name), &b.vertices(&it.c)?);
            which.push(Some(items.len()));
            items.push(it);
            members.push(group);
        }
        self.unique_names(items.iter_mut());
        let slots = self.insert_cells(items)?;
        let mut children: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        let mut refined = Vec::new();
        for (group, &j) in members.iter().zip(&slots) {
            for &m in group {
                children.insert(m, vec![j]);
                refined.push(m);
            }
        }
        let tested = self.rewire(&refined, &children)?;
        let out = which.into_iter().map(|w| w.map(|i| slots[i])).collect();
        self.seconds += start.elapsed().as_secs_f64();
        Ok((out, tested))
    }
}
