//! The set a controller of a spec beyond co-safe is about, for its picture ([`super::svg`]):
//! the **invariant set** of a safety game (its winning cells: from each, the controller keeps
//! every run safe forever), the **recurrent set** of a Büchi game (the cells of the accepting
//! product states its closed loop can reach: every run comes back to them again and again)
//! and the **stay set** of a co-Büchi game (the cells of the good product states its closed
//! loop can reach: every run ends in them and stays). Co-safe controllers have none, so their
//! pictures are those of the reach game alone.
//!
//! "Can reach" is read on the abstraction: from every winning initial product state
//! `(s, δ(q0, L(s)))`, along the successors of the entries (the product states the allowed
//! inputs can lead to). Only product states a run can be in are kept, so an accepting state
//! that no letter leads to from the cell (an automaton state the game solves but a run never
//! has there) does not count.

use super::svg::{esc, Frame};
use crate::abstraction::Abstraction;
use crate::ltl::omega::Acceptance;
use crate::ltl::Letter;
use crate::model::System;
use crate::polytope::Result;
use crate::synthesis::Controller;
use std::collections::BTreeSet;
use std::fmt::Write as _;

/// Fill of the recurrent set (drawn over the cells, translucent).
const RECURRENT_FILL: &str = "#2166ac";
/// Fill of the stay set (drawn over the cells, translucent).
const STAY_FILL: &str = "#e66101";
/// Opacity of the recurrent and stay sets' fills, so that the ranks show through.
const SET_OPACITY: f64 = 0.45;

/// Which set a picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForeverKind {
    /// A safety game's winning cells.
    Invariant,
    /// A Büchi game's reachable accepting cells.
    Recurrent,
    /// A co-Büchi game's reachable good cells.
    Stay,
}

impl ForeverKind {
    /// The set's name, as the legend and the tooltips write it.
    pub fn name(self) -> &'static str {
        match self {
            ForeverKind::Invariant => "invariant set",
            ForeverKind::Recurrent => "recurrent set",
            ForeverKind::Stay => "stay set",
        }
    }

    /// What the set means, the legend's second line.
    fn meaning(self) -> &'static str {
        match self {
            ForeverKind::Invariant => "kept safe in it forever",
            ForeverKind::Recurrent => "every run returns to it",
            ForeverKind::Stay => "every run ends in it, stays",
        }
    }

    /// The set's fill colour (the invariant set's is the cells' own, rank 0).
    pub(super) fn fill(self) -> String {
        match self {
            ForeverKind::Invariant => {
                super::svg_legend::rank_colour(0, 0, crate::model::Semantics::Game)
            }
            ForeverKind::Recurrent => RECURRENT_FILL.to_string(),
            ForeverKind::Stay => STAY_FILL.to_string(),
        }
    }
}

/// The set of a controller's picture: its kind and its cells (indices, sorted).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Forever {
    /// Which set.
    pub kind: ForeverKind,
    /// The cells in it, by index into the abstraction's cells, sorted.
    pub cells: Vec<usize>,
}

/// The set of a controller of a spec beyond co-safe (`None` for a co-safe spec).
pub fn forever_set(sys: &System, abs: &Abstraction, c: &Controller) -> Option<Forever> {
    let kind = match c.acceptance {
        Acceptance::Reach => return None,
        Acceptance::Safety => ForeverKind::Invariant,
        Acceptance::Buchi => ForeverKind::Recurrent,
        Acceptance::CoBuchi => ForeverKind::Stay,
    };
    if kind == ForeverKind::Invariant {
        let cells = (0..abs.cells.len())
            .filter(|&i| c.initial_rank.get(i).copied().flatten().is_some())
            .collect();
        return Some(Forever { kind, cells });
    }
    let aut = &c.automaton;
    let q0 = *aut.initial.first()?;
    // The product states a run can be in, from the winning initial ones along the entries.
    let mut seen: BTreeSet<(usize, usize)> = BTreeSet::new();
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for (s, cell) in abs.cells.iter().enumerate() {
        let Some(q) = aut.try_step(q0, letter(sys, &aut.propositions, &cell.labels)) else {
            continue;
        };
        if c.entry(s, q).is_some() && seen.insert((s, q)) {
            stack.push((s, q));
        }
    }
    while let Some((s, q)) = stack.pop() {
        for &next in c.entry(s, q).map_or(&[][..], |e| &e.successors[..]) {
            if c.entry(next.0, next.1).is_some() && seen.insert(next) {
                stack.push(next);
            }
        }
    }
    let good = |q: usize| aut.states.get(q).is_some_and(|st| st.accepting && !st.sink);
    let cells: BTreeSet<usize> = seen
        .into_iter()
        .filter(|&(_, q)| good(q))
        .map(|(s, _)| s)
        .collect();
    Some(Forever {
        kind,
        cells: cells.into_iter().collect(),
    })
}

/// A cell's letter over the automaton's propositions (its labels are region indices).
fn letter(sys: &System, props: &[String], labels: &[usize]) -> Letter {
    labels
        .iter()
        .filter_map(|&r| sys.regions.get(r))
        .filter_map(|r| props.iter().position(|p| *p == r.name))
        .fold(0, |l: Letter, bit| l | (1 << bit))
}

/// The recurrent or stay set drawn over the cells, one translucent polygon per cell, in a
/// group named by the set (`data-set`); nothing for the invariant set, whose cells are
/// filled as such.
pub(super) fn draw(
    s: &mut String,
    f: &Frame,
    set: &Forever,
    cells: &[super::svg::PicCell],
    strip: (f64, f64),
) -> Result<()> {
    if set.kind == ForeverKind::Invariant {
        return Ok(());
    }
    let _ = writeln!(
        s,
        "  <g data-set=\"{}\" fill=\"{}\" fill-opacity=\"{SET_OPACITY}\" stroke=\"{}\" stroke-width=\"1.2\">",
        set.kind.name(),
        set.kind.fill(),
        set.kind.fill()
    );
    for &i in &set.cells {
        let Some(cell) = cells.get(i) else { continue };
        let _ = writeln!(
            s,
            "    <polygon points=\"{}\"><title>{}: {}</title></polygon>",
            f.points(&cell.poly, strip)?,
            esc(&cell.name),
            set.kind.name()
        );
    }
    let _ = writeln!(s, "  </g>");
    Ok(())
}

/// The set's legend entry at `(lx, ly)`: a swatch with the set's name and, under it, what it
/// means; the `ly` below it.
pub(super) fn legend_entry(s: &mut String, lx: f64, ly: f64, kind: ForeverKind) -> f64 {
    let opacity = if kind == ForeverKind::Invariant {
        1.0
    } else {
        SET_OPACITY
    };
    let _ = writeln!(
        s,
        "    <rect x=\"{lx:.0}\" y=\"{ly:.0}\" width=\"16\" height=\"16\" fill=\"{}\" fill-opacity=\"{opacity}\" stroke=\"#555555\"/>\n    <text x=\"{:.0}\" y=\"{:.0}\" font-weight=\"bold\">{}</text>\n    <text x=\"{:.0}\" y=\"{:.0}\" font-size=\"11\" fill=\"#555555\">{}</text>",
        kind.fill(),
        lx + 22.0,
        ly + 12.0,
        kind.name(),
        lx + 22.0,
        ly + 26.0,
        kind.meaning()
    );
    ly + 36.0
}
