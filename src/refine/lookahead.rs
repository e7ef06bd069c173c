//! Which picked cells the input look-ahead (`refine_inputs`) can skip: those where no input
//! class, however fine the grid, can win.
//!
//! A class G of a cell is a successor-of-t class as soon as `G ∩ V_t` is full-dimensional,
//! V_t being the input set of the transition to t, and it leaves X as soon as it meets an
//! exit in volume. At a DFA state q, let the *bad* sets be the exits and the input sets of
//! the transitions into cells that do not win after q. A class that wins at q meets no bad
//! set in volume, so it lies, up to measure zero, in `U \ ∪ bad`. Should that set's volume
//! be less than one class of the finest grid the look-ahead may try, no class of any grid
//! it tries wins at q. With a box U every class of a K-per-axis grid is a box of volume
//! `vol(U) / K^m`. On carts4d, trying those cells at every finer grid was most of the
//! look-ahead's time.

use super::slot_game::SlotGame;
use super::{select, RefineError, REMAINDER_SLOT, TRACE_VAR};
use crate::abstraction::{Abstraction, AbstractionError};
use crate::model::System;
use crate::polytope::{union_volume, Polytope, Result};
use std::collections::{BTreeSet, HashMap};

/// The sub-abstraction of the picks (`Adaptive::sub_abstraction`): its states' slots, the
/// state of each slot, and each state's outgoing transitions.
pub(super) struct Sub<'s> {
    pub(super) abs: &'s Abstraction,
    pub(super) slots: &'s [usize],
    pub(super) id_of: &'s HashMap<usize, usize>,
    pub(super) outgoing: &'s [Vec<usize>],
}

/// The picks (slots, each a state of `sub`) where no class of a `per_axis` grid of U can
/// win at a DFA state where the pick is relevant and loses in `g`; none where the test does
/// not apply ([`Inputs::new`]).
pub(super) fn hopeless_picks(
    sys: &System,
    sub: &Sub,
    g: &SlotGame,
    picks: &[usize],
    per_axis: usize,
) -> std::result::Result<BTreeSet<usize>, RefineError> {
    let mut out = BTreeSet::new();
    let Some(inputs) = Inputs::new(&sys.u, per_axis, MAX_INPUTS) else {
        return Ok(out);
    };
    let n = sub.abs.cells.len();
    let to_slot = |t: usize| if t < n { sub.slots[t] } else { REMAINDER_SLOT };
    for &s in picks {
        let Some(&id) = sub.id_of.get(&s) else {
            continue;
        };
        let qs = select::relevant_losing(g, s);
        let bad = |t: usize, q: usize| !g.target_wins(to_slot(t), q);
        let none = inputs
            .hopeless(sub.abs, &sub.outgoing[id], id, &qs, bad)
            .map_err(|source| AbstractionError::Geometry {
                system: sys.name.clone(),
                source,
            })?;
        if none {
            out.insert(s);
        }
    }
    if std::env::var_os(TRACE_VAR).is_some() {
        eprintln!(
            "trace: look-ahead: {} of {} picks cannot win on any finer grid",
            out.len(),
            picks.len()
        );
    }
    Ok(out)
}

/// The test applies with at most this many inputs, where the union is an interval set or
/// the planar kernel's (`union_area`). With three, the union's clipped pieces cost more
/// than the tries they save: plates3d (3 inputs, disturbed) spent 59 of its 60 s on input
/// classes and covered 20 % instead of the limit, 81.25 %, in 21 s.
const MAX_INPUTS: usize = 2;

/// Share of one finest class's volume that the uncovered inputs must reach before a class is
/// thought able to fit in them. Half a class is far more than the slivers the decision's
/// tolerances let a winning class overlap a bad set by, and far less than a whole class.
const UNCOVERED_SHARE: f64 = 0.5;

/// The inputs of a cell seen by the look-ahead: U (a box, of volume `u_volume`) and the
/// volume of one class of the finest grid it may try.
struct Inputs {
    u_volume: f64,
    finest_class: f64,
}

impl Inputs {
    /// For a box U with at most `max_inputs` inputs and a finest grid of `per_axis` classes
    /// per axis; `None` where the test does not apply (U not a box, too many inputs, none).
    fn new(u: &Polytope, per_axis: usize, max_inputs: usize) -> Option<Inputs> {
        let m = u.dim();
        if m == 0 || m > max_inputs {
            return None;
        }
        let (lo, hi) = u.axis_box()?;
        let u_volume: f64 = lo.iter().zip(&hi).map(|(l, h)| h - l).product();
        let classes = (per_axis as f64).powi(m as i32);
        (u_volume > 0.0).then(|| Inputs {
            u_volume,
            finest_class: u_volume / classes,
        })
    }

    /// Can no class of cell `id` of `sub` win at any of the DFA states `qs`?
    /// `bad_target(t, q)`: does the transition into state `t` of `sub` keep a class from
    /// winning at q? True as well when `qs` is empty. False, so that the cell is tried, with
    /// a discrete input (its classes go with one value each).
    fn hopeless(
        &self,
        sub: &Abstraction,
        outgoing: &[usize],
        id: usize,
        qs: &[usize],
        bad_target: impl Fn(usize, usize) -> bool,
    ) -> Result<bool> {
        let cell = &sub.cells[id];
        if cell.choices.len() > 1 {
            return Ok(false);
        }
        if outgoing
            .iter()
            .any(|&t| sub.transitions[t].choice.is_some())
        {
            return Ok(false);
        }
        for &q in qs {
            let mut bad: Vec<Polytope> = cell.exits.clone();
            for &t in outgoing {
                let tr = &sub.transitions[t];
                if bad_target(tr.to, q) {
                    bad.push((*tr.inputs).clone());
                }
            }
            let uncovered = self.u_volume - union_volume(&bad)?;
            if uncovered >= UNCOVERED_SHARE * self.finest_class {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::HalfSpace;

    fn interval(lo: f64, hi: f64) -> Polytope {
        Polytope::from_rows(
            1,
            &[
                HalfSpace::new(vec![1.0], hi),
                HalfSpace::new(vec![-1.0], -lo),
            ],
        )
        .unwrap()
    }

    /// One cell in U = [-1, 1] with an exit `[0.9, 1]` and a transition into state `t + 1`
    /// under each of `sets`.
    fn one_cell(sets: &[(f64, f64)], choice: Option<u32>) -> Abstraction {
        let cell = crate::abstraction::Cell {
            id: 0,
            name: "c".into(),
            mode: 0,
            labels: Vec::new(),
            poly: interval(0.0, 1.0),
            volume: 1.0,
            exits: vec![interval(0.9, 1.0)],
            choices: Vec::new(),
        };
        let transitions = sets
            .iter()
            .enumerate()
            .map(|(t, &(lo, hi))| crate::abstraction::Transition {
                from: 0,
                to: t + 1,
                inputs: std::sync::Arc::new(interval(lo, hi)),
                choice,
            })
            .collect();
        Abstraction {
            order: 1,
            cells: vec![cell],
            remainder: None,
            transitions,
            orders: Vec::new(),
            rounds: Vec::new(),
        }
    }

    /// Is the cell hopeless at DFA state 0 when the targets in `bad` lose? (32 classes on
    /// [-1, 1]: the finest class is 0.0625 wide.)
    fn hopeless_with(sets: &[(f64, f64)], bad: &[usize], choice: Option<u32>) -> bool {
        let abs = one_cell(sets, choice);
        let out: Vec<usize> = (0..sets.len()).collect();
        let inputs = Inputs::new(&interval(-1.0, 1.0), 32, 3).unwrap();
        inputs
            .hopeless(&abs, &out, 0, &[0], |t, _| bad.contains(&t))
            .unwrap()
    }

    #[test]
    fn a_cell_is_hopeless_only_when_the_bad_sets_leave_less_than_half_a_class() {
        let sets = [(-1.0, 0.5), (0.4, 1.0)];
        // Only the first target loses: (0.5, 0.9) is left, 0.4 wide.
        assert!(!hopeless_with(&sets, &[1], None));
        // Both lose: U is covered (with the exit).
        assert!(hopeless_with(&sets, &[1, 2], None));
        // A gap of 0.02 (under half a class, 0.03125) and of 0.04 (over it).
        assert!(hopeless_with(&[(-1.0, 0.5), (0.52, 1.0)], &[1, 2], None));
        assert!(!hopeless_with(&[(-1.0, 0.5), (0.54, 1.0)], &[1, 2], None));
        // The exit alone leaves most of U.
        assert!(!hopeless_with(&sets, &[], None));
    }

    #[test]
    fn a_discrete_input_or_no_relevant_state_decides_without_geometry() {
        // With a discrete input the cell is always tried.
        assert!(!hopeless_with(&[(-1.0, 1.0)], &[1], Some(0)));
        // With no DFA state to win at, no class can help.
        let abs = one_cell(&[(-1.0, 1.0)], None);
        let inputs = Inputs::new(&interval(-1.0, 1.0), 32, 3).unwrap();
        assert!(inputs.hopeless(&abs, &[0], 0, &[], |_, _| false).unwrap());
    }

    #[test]
    fn the_finest_class_is_the_box_over_the_classes() {
        let u = interval(-1.0, 1.0);
        let i = Inputs::new(&u, 32, 3).unwrap();
        assert!((i.u_volume - 2.0).abs() < 1e-12);
        assert!((i.finest_class - 2.0 / 32.0).abs() < 1e-12);
        assert!(Inputs::new(&u, 32, 0).is_none());
    }
}
