//! Joining pieces back after the rounds of a spec beyond co-safe (docs/semantics.md,
//! "Joining pieces back").
//!
//! The rounds cut every undecided cell until the winning region appears, so the cover ends
//! up about as fine everywhere as it must be at the region's border. Once they stop, the
//! pieces Split cut from one cell are joined back into it, level by level, where that
//! changes no outcome:
//!
//! - pieces that lose for every task and automaton state: the whole loses too (under any
//!   class its successors include a losing piece's, so the environment can play on as
//!   there), and no winning state's strategy ever stepped into them, so the winning region
//!   is the same set;
//! - pieces that win for the same automaton states of safety tasks only, when the whole,
//!   with its own exact transitions, wins for them too (checked by solving the game again).
//!   A whole that does not is cut again into the same pieces. That restores the winning
//!   region: every cell inside the old winning set then has a class whose successors stay
//!   inside it, a post-fixed point of the safety operator. Büchi and co-Büchi wins are not
//!   joined (a whole can break the progress their strategies need).
//!
//! So the coverage of every task is what the rounds reached, with fewer cells to store, to
//! replay and to export.

use super::omega::Solved;
use crate::abstraction::adaptive::{Adaptive, RefineOperator, RefineStep};
use crate::abstraction::Backend;
use crate::ltl::omega::Acceptance;
use crate::polytope::PolytopeError;
use std::collections::{BTreeMap, HashMap};

/// Relative slack of the check that a cell's pieces fill it (their volumes against its own):
/// a cut that left a piece out (a flat piece dropped) is never joined.
pub const PIECES_VOLUME_TOL: f64 = 1e-9;

/// One cut of the rounds: the cell that was cut and its pieces.
struct Cut<C> {
    whole: C,
    /// The axis it was cut along (to cut it again the same way).
    axis: usize,
    /// The slot the whole had (or has again once joined).
    slot: usize,
    /// The slots of its pieces.
    pieces: Vec<usize>,
    /// Never joined: its pieces do not fill it, or its whole was cut again after a join.
    frozen: bool,
}

/// The cuts of the rounds, as a forest over the slots.
pub(super) struct Cuts<C> {
    cuts: Vec<Cut<C>>,
    /// A piece's slot → the cut that made it.
    owner: HashMap<usize, usize>,
}

/// The cells a round is about to cut: `(slot, its cell, its volume, the axis)`.
pub(super) type Wholes<C> = Vec<(usize, C, f64, usize)>;

impl<C: Clone> Cuts<C> {
    pub(super) fn new() -> Self {
        Cuts {
            cuts: Vec::new(),
            owner: HashMap::new(),
        }
    }

    /// What [`Cuts::record`] needs of the cells about to be cut, taken before the cut.
    pub(super) fn wholes<B: Backend<C = C>>(
        ad: &Adaptive<B>,
        picks: &[(usize, usize)],
    ) -> Wholes<C> {
        picks
            .iter()
            .map(|&(s, axis)| (s, ad.cell(s).clone(), ad.volume(s), axis))
            .collect()
    }

    /// Records the cuts `step` made of `wholes`.
    pub(super) fn record<B: Backend<C = C>>(
        &mut self,
        ad: &Adaptive<B>,
        wholes: Wholes<C>,
        step: &RefineStep,
    ) {
        for (slot, whole, volume, axis) in wholes {
            let Some(pieces) = step.children.get(&slot) else {
                continue;
            };
            let filled: f64 = pieces.iter().map(|&p| ad.volume(p)).sum();
            let k = self.cuts.len();
            for &p in pieces {
                self.owner.insert(p, k);
            }
            self.cuts.push(Cut {
                whole,
                axis,
                slot,
                pieces: pieces.clone(),
                frozen: (filled - volume).abs() > PIECES_VOLUME_TOL * volume.max(f64::MIN_POSITIVE),
            });
        }
    }
}

/// Per live slot, its outcome: per task and automaton state, whether it wins.
type Outcomes = HashMap<usize, Vec<bool>>;

/// The outcomes of the cover's cells (`slots[id]` is the slot of state id `id`).
fn outcomes(slots: &[usize], solved: &[Solved]) -> Outcomes {
    let mut out: Outcomes = HashMap::new();
    let widths: Vec<usize> = solved
        .iter()
        .map(|s| s.controller.automaton.states.len())
        .collect();
    let total: usize = widths.iter().sum();
    for &s in slots {
        out.insert(s, vec![false; total]);
    }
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

/// The cuts whose pieces are all live with one outcome that joining keeps (see the module
/// docs), with that outcome.
fn joinable<C>(cuts: &Cuts<C>, now: &Outcomes, solved: &[Solved]) -> Vec<(usize, Vec<bool>)> {
    // Which outcome bits belong to a safety task (the only wins that are joined).
    let safety: Vec<bool> = solved
        .iter()
        .flat_map(|s| {
            let ok = s.controller.acceptance == Acceptance::Safety;
            std::iter::repeat_n(ok, s.controller.automaton.states.len())
        })
        .collect();
    let mut out = Vec::new();
    for (k, cut) in cuts.cuts.iter().enumerate() {
        if cut.frozen || cut.pieces.is_empty() {
            continue;
        }
        let Some(first) = now.get(&cut.pieces[0]) else {
            continue;
        };
        let same = cut.pieces.iter().all(|p| now.get(p) == Some(first));
        let keeps = first.iter().zip(&safety).all(|(&w, &s)| !w || s);
        if same && keeps {
            out.push((k, first.clone()));
        }
    }
    out
}

/// What the joining did: the cells it removed from the cover, and the solve of the cover it
/// leaves.
pub(super) struct Joined {
    /// Cells before minus cells after.
    pub removed: usize,
    /// The cover's abstraction, its slots and its tasks solved.
    pub last: super::omega::Solve,
}

/// Joins pieces back, level by level, while `time_left` allows (see the module docs).
/// `solve` assembles and solves the current cover; `last` is its solve before any join.
pub(super) fn join_back<B: Backend>(
    ad: &mut Adaptive<B>,
    cuts: &mut Cuts<B::C>,
    mut last: super::omega::Solve,
    solve: &dyn Fn(&Adaptive<B>) -> Result<super::omega::Solve, super::RefineError>,
    time_left: &dyn Fn() -> bool,
    geo: &dyn Fn(PolytopeError) -> super::RefineError,
) -> Result<Joined, super::RefineError> {
    let before = ad.len();
    while time_left() {
        let now = outcomes(&last.slots, &last.solved);
        let groups = joinable(cuts, &now, &last.solved);
        if groups.is_empty() {
            break;
        }
        let coverage: Vec<f64> = last.solved.iter().map(|s| s.controller.coverage).collect();
        let asked: Vec<(Vec<usize>, B::C)> = groups
            .iter()
            .map(|&(k, _)| (cuts.cuts[k].pieces.clone(), cuts.cuts[k].whole.clone()))
            .collect();
        let (slots, _) = ad.join(asked).map_err(geo)?;
        for (&(k, _), j) in groups.iter().zip(&slots) {
            let Some(j) = *j else { continue };
            cuts.rejoined(k, j);
        }
        last = solve(ad)?;
        // A whole whose outcome differs from its pieces' is cut again the same way.
        let after = outcomes(&last.slots, &last.solved);
        let mut again: BTreeMap<usize, usize> = BTreeMap::new();
        for (&(k, ref want), j) in groups.iter().zip(&slots) {
            if let Some(j) = *j {
                if after.get(&j) != Some(want) {
                    again.insert(j, k);
                }
            }
        }
        if !again.is_empty() {
            cut_wholes_again(ad, cuts, &again, geo)?;
            last = solve(ad)?;
        }
        if std::env::var_os(super::TRACE_VAR).is_some() {
            eprintln!(
                "trace: join level: {} groups joined, {} cut again, {} cells",
                groups.len(),
                again.len(),
                ad.len()
            );
        }
        // The module docs' argument says no coverage drops. Should one drop all the same,
        // every whole of this level is cut again, which gives back the cover (the same cells)
        // and so the outcomes from before the level, and the joining stops.
        let dropped = last
            .solved
            .iter()
            .zip(&coverage)
            .any(|(s, &c)| s.controller.coverage < c - super::GAIN_TOL);
        if dropped {
            let level: BTreeMap<usize, usize> = groups
                .iter()
                .zip(&slots)
                .filter_map(|(&(k, _), j)| j.filter(|&j| ad.is_live(j)).map(|j| (j, k)))
                .collect();
            cut_wholes_again(ad, cuts, &level, geo)?;
            last = solve(ad)?;
            break;
        }
    }
    Ok(Joined {
        removed: before.saturating_sub(ad.len()),
        last,
    })
}

/// Cuts the joined wholes of `which` (joined slot → its cut) again, each along its cut's
/// axis, which gives back the pieces they were joined from.
fn cut_wholes_again<B: Backend>(
    ad: &mut Adaptive<B>,
    cuts: &mut Cuts<B::C>,
    which: &BTreeMap<usize, usize>,
    geo: &dyn Fn(PolytopeError) -> super::RefineError,
) -> Result<(), super::RefineError> {
    let picked: Vec<usize> = which.keys().copied().collect();
    let axes = which
        .iter()
        .map(|(&j, &k)| (j, cuts.cuts[k].axis))
        .collect();
    let step = ad
        .refine_with(&picked, RefineOperator::Split, &axes)
        .map_err(geo)?;
    for (&j, &k) in which {
        cuts.cut_again(k, step.children.get(&j));
    }
    Ok(())
}

impl<C> Cuts<C> {
    /// Cut `k`'s pieces are now one cell again, in slot `j`.
    fn rejoined(&mut self, k: usize, j: usize) {
        let old = self.cuts[k].slot;
        for p in std::mem::take(&mut self.cuts[k].pieces) {
            self.owner.remove(&p);
        }
        self.cuts[k].slot = j;
        if let Some(up) = self.owner.remove(&old) {
            for p in self.cuts[up].pieces.iter_mut() {
                if *p == old {
                    *p = j;
                }
            }
            self.owner.insert(j, up);
        }
    }

    /// Cut `k`'s whole, once joined, was cut again into `pieces`; it stays cut. The cut
    /// above keeps the joined slot among its pieces: no longer live, so never joinable.
    fn cut_again(&mut self, k: usize, pieces: Option<&Vec<usize>>) {
        let cut = &mut self.cuts[k];
        cut.frozen = true;
        cut.pieces = pieces.cloned().unwrap_or_default();
        for &p in &cut.pieces {
            self.owner.insert(p, k);
        }
    }
}
