//! Which cells a round refines (docs/refinement.md, "Selection").
//!
//! **Game semantics.** A product state `(s, q)` is *relevant* when a run can be in it: `q`
//! is the DFA state after reading `L(s)` from a DFA state reachable on the cover's letters.
//! A cell is picked when it has a relevant, losing, non-sink `(s, q)` with a transition
//! into a winning `(k, δ(q, L(k)))`: the *frontier* of the winning region. Only there can a
//! piece of the cell gain a class whose successors all win; a cell deep inside the losing
//! region cannot win before its neighbours towards the goal do, and a cell that already wins
//! keeps winning in every piece (with a fixed input grid; label components may merge). When
//! no cell is on the frontier (no winning state is reachable in one step from a losing one),
//! every relevant losing cell is picked: the cover is too coarse everywhere.
//!
//! **Paper semantics.** K_M looks one step ahead only, so the cells to refine are those where
//! it is empty although the spec constrains them (`Controller::losing`): a smaller piece has
//! fewer successors, and may have all of them in `Post_q`.
//!
//! Picks are ordered largest first (volume, then name), so a budget cuts the small ones.

use super::slot_game::SlotGame;
use crate::abstraction::adaptive::Adaptive;
use crate::abstraction::{Abstraction, Backend};
use crate::synthesis::Controller;

/// Cells below this share of the largest cell's volume are never picked: a sliver cannot
/// gain enough to pay for its transitions.
pub const MIN_PICK_SHARE: f64 = 1e-6;

/// The cells picked for one task.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Selection {
    /// State ids, ascending.
    pub cells: Vec<usize>,
    /// They are the frontier (`false`: the fallback, every relevant losing cell).
    pub frontier: bool,
}

/// The paper selection (see the module docs): the cells where K_M is empty although the
/// spec constrains them, as state ids of `abs`.
pub fn paper_losing(abs: &Abstraction, c: &Controller) -> Selection {
    let floor = MIN_PICK_SHARE * abs.cells.iter().map(|c| c.volume).fold(0.0f64, f64::max);
    Selection {
        cells: c
            .losing
            .iter()
            .copied()
            .filter(|&s| abs.cells[s].volume > floor)
            .collect(),
        frontier: false,
    }
}

/// The game selection (see the module docs) on the slots of a refinable cover, read from the
/// task's incremental winning region.
pub(super) fn frontier<B: Backend>(ad: &Adaptive<B>, g: &SlotGame) -> Selection {
    let floor = MIN_PICK_SHARE * ad.live_slots().map(|s| ad.volume(s)).fold(0.0f64, f64::max);
    let mut frontier = Vec::new();
    let mut losing = Vec::new();
    for s in ad.live_slots() {
        if ad.volume(s) <= floor {
            continue;
        }
        let qs = relevant_losing(g, s);
        if qs.is_empty() {
            continue;
        }
        losing.push(s);
        let on_frontier = qs
            .iter()
            .any(|&q| ad.successors(s).any(|k| g.wins(k, g.step(k, q))));
        if on_frontier {
            frontier.push(s);
        }
    }
    if frontier.is_empty() {
        Selection {
            cells: losing,
            frontier: false,
        }
    } else {
        Selection {
            cells: frontier,
            frontier: true,
        }
    }
}

/// The DFA states at which slot `s` is relevant and loses: `δ(q', L(s))` for `q'` a run can
/// be in before reading it, neither the sink nor winning (ascending).
pub(super) fn relevant_losing(g: &SlotGame, s: usize) -> Vec<usize> {
    let mut qs: Vec<usize> = (0..g.nq())
        .filter(|&q| g.before(q))
        .map(|q| g.step(s, q))
        .filter(|&q| !g.is_sink(q) && !g.wins(s, q))
        .collect();
    qs.sort_unstable();
    qs.dedup();
    qs
}

/// Orders picks (slots) largest first (volume, then name: deterministic).
pub(super) fn prioritise<B: Backend>(ad: &Adaptive<B>, picks: &mut [usize]) {
    picks.sort_by(|&a, &b| {
        ad.volume(b)
            .total_cmp(&ad.volume(a))
            .then_with(|| ad.name(a).cmp(ad.name(b)))
    });
}
