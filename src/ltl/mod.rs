//! scLTL to automata (docs/semantics.md, "Automata"): negation normal form, the syntactic
//! co-safety check, the NFA of informative prefixes and the minimal DFA of good prefixes, and
//! the lowering of region automata (`runs { … }`).
//!
//! The pipeline of [`translate`]: [`nnf::to_nnf`] (with the co-safety diagnostic) →
//! [`nnf::simplify`] → the informative-prefix NFA by progression → subset construction,
//! good-prefix closure and Moore minimisation → guards as small DNFs. Letters are symbolic
//! (`symbolic`, over the decision diagrams of `dd`): each state's transitions are one diagram
//! from letters to successors, so the cost follows the distinct successors and the size of
//! their guards, never the `2^n` letters. A formula may use up to [`MAX_PROPOSITIONS`]
//! distinct propositions (the bits of a [`Letter`]); the proposition list it is translated
//! over may be longer (the other propositions are don't-cares of every guard). Automata are
//! bounded by [`MAX_AUTOMATON_STATES`], [`MAX_AUTOMATON_EDGES`] and [`MAX_DIAGRAM_NODES`], each reported
//! as `pwac::ltl::automaton_too_large`.
//!
//! The explicit constructions of `nfa`, `dfa` and `guard` (a transition table over all
//! letters) are kept as the reference of the symbolic ones: [`mod@reference`] builds the same
//! automata, byte for byte, for up to [`reference::MAX_PROPOSITIONS`] propositions, and the
//! tests compare the two.
//!
//! Decisions worth knowing:
//! - The NFA is the informative-prefix automaton of the *simplified* NNF ([`Translation::nnf`]);
//!   simplification is an LTL equivalence, so the DFA does not depend on it. The empty word is
//!   informative only for `true`.
//! - The DFA accepts the good prefixes, which is more than the extension closure of the
//!   informative ones: for `F p | F !p` the empty word is good but not informative, so the
//!   closure is followed by the fixed point "acceptance cannot be avoided" before minimising.
//!   The state count without the sink is then that of Spot's `ltl2tgba -D`.
//! - Every automaton has state 0 initial, states numbered breadth first (letters in increasing
//!   order), transitions sorted by (source, target), one edge per pair with a DNF guard, and
//!   `true` self-loops on accepting states (so HOA readers see the ω-language of the formula).
//! - Region automata: a word is good iff its first `k` letters contain the regions of some run
//!   of length `k` in turn ([`from_runs`] is the trie of the runs, [`runs_dfa`] its minimal DFA).

pub mod automaton;
mod dd;
mod dfa;
pub mod error;
pub mod fragment;
/// The formula type lives at the bottom of the crate ([`crate::formula`]) so that the parser can
/// build it; re-exported here under its old path.
pub use crate::formula;
mod guard;
pub mod letters;
mod nfa;
pub mod nnf;
pub mod omega;
mod runs;
mod symbolic;

pub use crate::formula::{BinOp, Ltl, LtlKind, UnOp};
pub use automaton::{Automaton, Edge, Guard, Kind, Letter, Literal, State};
pub use error::LtlError;
pub use letters::{spec_dfa_over, LetterDfa};

use crate::diagnostics::Span;
use std::collections::HashMap;

/// The most distinct propositions a formula or region automaton may use: the bits of a
/// [`Letter`].
pub const MAX_PROPOSITIONS: usize = Letter::BITS as usize;

/// The most states an automaton of one translation may have (the NFA, the subset
/// construction and the DFA each). A bound of the automata only: the same number as the
/// abstraction's default `max_states` ([`crate::settings::DEFAULT_MAX_STATES`]), not that
/// setting.
pub const MAX_AUTOMATON_STATES: usize = 200_000;

/// The most edges an output automaton may have (the number, not the setting, of the
/// abstraction's default `max_transitions`). An edge holds a guard of up to one literal per proposition, so this bounds the
/// automaton's memory to a few hundred megabytes.
pub const MAX_AUTOMATON_EDGES: usize = 2_000_000;

/// The most decision-diagram nodes of one translation. A node takes 12 bytes plus its table
/// entry, and a terminal may carry a DNF of obligations, so this bounds the diagrams to a
/// few hundred megabytes.
pub const MAX_DIAGRAM_NODES: usize = 1 << 21;

/// The limits of the symbolic constructions.
const LIMITS: symbolic::Limits = symbolic::Limits {
    states: MAX_AUTOMATON_STATES,
    transitions: MAX_AUTOMATON_EDGES,
    nodes: MAX_DIAGRAM_NODES,
};

/// The automata of one formula.
#[derive(Debug, Clone)]
pub struct Translation {
    /// The simplified negation normal form the NFA is built from.
    pub nnf: Ltl,
    /// The NFA of the informative prefixes of `nnf` (trimmed; state 0 initial).
    pub nfa: Automaton,
    /// The complete minimal DFA of the good prefixes (state 0 initial, at most one sink).
    pub dfa: Automaton,
}

/// The propositions a spec's body uses: those of its formula in order of first appearance,
/// or the regions of its runs.
pub fn body_propositions(body: &crate::model::SpecBody) -> Vec<String> {
    match body {
        crate::model::SpecBody::Ltl(f) => propositions(f),
        crate::model::SpecBody::Runs(rs) => runs::propositions(rs),
    }
}

/// The propositions of `f`, in order of first appearance (left to right).
pub fn propositions(f: &Ltl) -> Vec<String> {
    fn walk(f: &Ltl, out: &mut Vec<String>) {
        match &f.kind {
            LtlKind::True | LtlKind::False => {}
            LtlKind::Prop(p) => {
                if !out.contains(p) {
                    out.push(p.clone());
                }
            }
            LtlKind::Unary(_, a) => walk(a, out),
            LtlKind::Binary(_, a, b) => {
                walk(a, out);
                walk(b, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(f, &mut out);
    out
}

/// Translates a formula over its own propositions ([`propositions`]).
pub fn translate(f: &Ltl) -> Result<Translation, LtlError> {
    translate_with_props(f, &propositions(f))
}

fn first_use(f: &Ltl, name: &str) -> Span {
    match &f.kind {
        LtlKind::Prop(p) if p == name => f.span,
        LtlKind::Unary(_, a) => first_use(a, name),
        LtlKind::Binary(_, a, b) => {
            let s = first_use(a, name);
            if s == Span::default() {
                first_use(b, name)
            } else {
                s
            }
        }
        _ => Span::default(),
    }
}

/// Maps the variables `0..k` (names `own`) into `props`, or reports the first missing one.
fn map_props(
    own: &[String],
    props: &[String],
    max: usize,
    span_of: impl Fn(&str) -> Span,
) -> Result<Vec<usize>, LtlError> {
    if own.len() > max {
        return Err(LtlError::TooManyPropositions {
            count: own.len(),
            max,
            span: span_of(&own[max]).into(),
        });
    }
    own.iter()
        .map(|p| {
            props
                .iter()
                .position(|q| q == p)
                .ok_or_else(|| LtlError::UnknownProposition {
                    name: p.clone(),
                    span: span_of(p).into(),
                })
                .and_then(|index| {
                    if index < Letter::BITS as usize {
                        Ok(index)
                    } else {
                        Err(LtlError::PropositionOutOfRange {
                            name: p.clone(),
                            index,
                            span: span_of(p).into(),
                        })
                    }
                })
        })
        .collect()
}

/// Translates a formula over a given proposition list (e.g. the regions of a system, in
/// declaration order): bit `i` of a letter is `props[i]`. Every proposition of `f` must be in
/// `props`; the others do not occur in the guards.
pub fn translate_with_props(f: &Ltl, props: &[String]) -> Result<Translation, LtlError> {
    let (nnf, arena, root, prop_map) = prepare(f, props, MAX_PROPOSITIONS)?;
    let mut dd = dd::Dd::new(LIMITS.nodes);
    let mut sets = symbolic::Sets::new();
    let snfa = symbolic::ltl_nfa(&arena, root, &mut dd, &mut sets, &LIMITS)?;
    let nfa = symbolic::nfa_automaton(&snfa, &mut dd, &sets, props.to_vec(), &prop_map, &LIMITS)?;
    let sdfa = symbolic::good_prefix_dfa(&snfa, &mut dd, &mut sets, &LIMITS)?;
    let dfa = symbolic::dfa_automaton(&sdfa, &mut dd, props.to_vec(), &prop_map, &LIMITS)?;
    Ok(Translation { nnf, nfa, dfa })
}

/// The checks of a formula that build no automaton, with the diagnostics [`formula_dfa`]
/// gives: syntactic co-safety, then its propositions against the list (at most
/// [`MAX_PROPOSITIONS`], each in `props`). `pwac check` runs them on every spec.
pub fn check_formula(f: &Ltl, props: &[String]) -> Result<(), LtlError> {
    nnf::to_nnf(f)?;
    map_props(&propositions(f), props, MAX_PROPOSITIONS, |p| {
        first_use(f, p)
    })?;
    Ok(())
}

/// [`check_formula`] for the spec of a game: a co-safe formula, or one of the classes beyond
/// ([`fragment::fragment`]), each part of which is checked as [`check_formula`] does.
pub fn check_spec(f: &Ltl, props: &[String]) -> Result<(), LtlError> {
    if fragment::fragment(f)?.is_none() {
        return check_formula(f, props);
    }
    map_props(&propositions(f), props, MAX_PROPOSITIONS, |p| {
        first_use(f, p)
    })?;
    Ok(())
}

/// The minimal good-prefix DFA of a formula over a given proposition list, without building
/// the NFA's [`Automaton`] (see [`translate_with_props`]).
pub fn formula_dfa(f: &Ltl, props: &[String]) -> Result<Automaton, LtlError> {
    let (_, arena, root, prop_map) = prepare(f, props, MAX_PROPOSITIONS)?;
    let mut dd = dd::Dd::new(LIMITS.nodes);
    let mut sets = symbolic::Sets::new();
    let snfa = symbolic::ltl_nfa(&arena, root, &mut dd, &mut sets, &LIMITS)?;
    let sdfa = symbolic::good_prefix_dfa(&snfa, &mut dd, &mut sets, &LIMITS)?;
    symbolic::dfa_automaton(&sdfa, &mut dd, props.to_vec(), &prop_map, &LIMITS)
}

/// The informative-prefix NFA of a formula over a given proposition list, without building
/// the DFA (see [`translate_with_props`]).
pub fn formula_nfa(f: &Ltl, props: &[String]) -> Result<Automaton, LtlError> {
    let (_, arena, root, prop_map) = prepare(f, props, MAX_PROPOSITIONS)?;
    let mut dd = dd::Dd::new(LIMITS.nodes);
    let mut sets = symbolic::Sets::new();
    let snfa = symbolic::ltl_nfa(&arena, root, &mut dd, &mut sets, &LIMITS)?;
    symbolic::nfa_automaton(&snfa, &mut dd, &sets, props.to_vec(), &prop_map, &LIMITS)
}

/// The simplified NNF of `f`, its formulas interned over variables `0..k` (its own
/// propositions), the root, and the index in `props` of each variable.
fn prepare(
    f: &Ltl,
    props: &[String],
    max: usize,
) -> Result<(Ltl, nfa::Arena, nfa::Fid, Vec<usize>), LtlError> {
    let nnf = nnf::simplify(&nnf::to_nnf(f)?);
    let own = propositions(f);
    let prop_map = map_props(&own, props, max, |p| first_use(f, p))?;
    let var: HashMap<&str, usize> = own
        .iter()
        .enumerate()
        .map(|(i, p)| (p.as_str(), i))
        .collect();
    let mut arena = nfa::Arena::default();
    let root = arena.intern_ltl(&nnf, &var);
    Ok((nnf, arena, root, prop_map))
}

/// The region automaton of `runs { … }` as an NFA over the region names in order of first
/// appearance: the trie of the runs (state 0 the root), an edge `r` per step, the ends of
/// runs accepting with a `true` self-loop. A word is accepted iff its first `k` letters
/// contain the regions of some run of length `k` in turn.
#[allow(
    clippy::expect_used,
    reason = "the propositions are read off these runs, so every region of a run is among them"
)]
pub fn from_runs(runs: &[Vec<String>]) -> Automaton {
    let props = runs::propositions(runs);
    let trie = runs::trie(runs, |r| {
        props
            .iter()
            .position(|p| p == r)
            .expect("props lists every region of the runs")
    });
    let n = trie.accepting.len();
    let mut transitions = Vec::new();
    for q in 0..n {
        if trie.accepting[q] {
            transitions.push(Edge {
                from: q,
                to: q,
                guard: Guard(vec![Vec::new()]),
            });
        }
        // Two regions may both lead to the same child only if equal, so edges are distinct.
        for (&v, &c) in &trie.children[q] {
            transitions.push(Edge {
                from: q,
                to: c,
                guard: Guard(vec![vec![Literal {
                    prop: v,
                    positive: true,
                }]]),
            });
        }
    }
    transitions.sort_by_key(|e| (e.from, e.to));
    let live = |q: usize| trie.accepting[q] || !trie.children[q].is_empty();
    Automaton {
        kind: Kind::Nfa,
        propositions: props,
        states: (0..n)
            .map(|q| State {
                accepting: trie.accepting[q],
                sink: !live(q),
            })
            .collect(),
        initial: vec![0],
        transitions,
    }
}

/// The minimal DFA of the good prefixes of a region automaton, over the region names in order
/// of first appearance.
pub fn runs_dfa(runs: &[Vec<String>]) -> Result<Automaton, LtlError> {
    runs_dfa_with_props(runs, &runs::propositions(runs))
}

/// [`runs_dfa`] over a given proposition list (see [`translate_with_props`]).
#[allow(
    clippy::expect_used,
    reason = "the propositions are read off these runs, so every region of a run is among them"
)]
pub fn runs_dfa_with_props(runs: &[Vec<String>], props: &[String]) -> Result<Automaton, LtlError> {
    let own = runs::propositions(runs);
    let prop_map = map_props(&own, props, MAX_PROPOSITIONS, |_| Span::default())?;
    let trie = runs::trie(runs, |r| {
        own.iter()
            .position(|p| p == r)
            .expect("own lists every region of the runs")
    });
    let mut dd = dd::Dd::new(LIMITS.nodes);
    let mut sets = symbolic::Sets::new();
    let snfa = symbolic::trie_nfa(&trie, &mut dd, &mut sets);
    let sdfa = symbolic::good_prefix_dfa(&snfa, &mut dd, &mut sets, &LIMITS)?;
    symbolic::dfa_automaton(&sdfa, &mut dd, props.to_vec(), &prop_map, &LIMITS)
}

/// The explicit-letter constructions (a transition table over all `2^n` letters), kept as the
/// independent reference of the symbolic ones: same automata, byte for byte, for formulas of
/// up to [`reference::MAX_PROPOSITIONS`] propositions. Not meant for use beyond tests.
#[doc(hidden)]
pub mod reference {
    use super::*;

    /// The explicit tables have `2^n` entries per state, so `n` stays small.
    pub const MAX_PROPOSITIONS: usize = 12;

    /// [`super::translate_with_props`] over explicit letters.
    pub fn translate_with_props(f: &Ltl, props: &[String]) -> Result<Translation, LtlError> {
        let (nnf, mut arena, root, prop_map) = prepare(f, props, MAX_PROPOSITIONS)?;
        let k = propositions(f).len();
        let enfa = nfa::build(&mut arena, root, k);
        let nfa = dfa::nfa_automaton(&enfa, k, props.to_vec(), &prop_map);
        let dfa = good_prefix_dfa(&enfa, k, props.to_vec(), &prop_map);
        Ok(Translation { nnf, nfa, dfa })
    }

    /// [`super::translate`] over explicit letters.
    pub fn translate(f: &Ltl) -> Result<Translation, LtlError> {
        translate_with_props(f, &propositions(f))
    }

    /// [`super::runs_dfa_with_props`] over explicit letters.
    #[allow(
        clippy::expect_used,
        reason = "the propositions are read off these runs, so every region of a run is among them"
    )]
    pub fn runs_dfa_with_props(
        runs: &[Vec<String>],
        props: &[String],
    ) -> Result<Automaton, LtlError> {
        let own = runs::propositions(runs);
        let prop_map = map_props(&own, props, MAX_PROPOSITIONS, |_| Span::default())?;
        let trie = runs::trie(runs, |r| {
            own.iter()
                .position(|p| p == r)
                .expect("own lists every region of the runs")
        });
        let enfa = trie.explicit(own.len());
        Ok(good_prefix_dfa(&enfa, own.len(), props.to_vec(), &prop_map))
    }

    fn good_prefix_dfa(
        enfa: &nfa::ExplicitNfa,
        k: usize,
        props: Vec<String>,
        prop_map: &[usize],
    ) -> Automaton {
        let mut d = dfa::determinise(enfa);
        dfa::close_good(&mut d);
        let m = dfa::minimise(&d);
        dfa::dfa_automaton(&m, k, props, prop_map)
    }
}
