//! The deterministic automaton of a spec beyond co-safe ([`super::fragment`]), over the
//! letters that occur (as [`super::spec_dfa_over`] for co-safe specs), with the acceptance
//! its game needs (docs/semantics.md, "Specs that hold forever").
//!
//! It is the product, explored breadth first from its initial state over the given letters
//! (in increasing order), of up to four components, each read after the letter:
//! - the good-prefix DFA of the co-safe part (its accepting states are absorbing);
//! - the good-prefix DFA of the *negation* of the safety part: its accepting states are the
//!   bad prefixes of the safety part;
//! - for `G F p_1 & … & G F p_k`, a counter `c ∈ 0..=k`: from `c` (read as 0 when `c = k`)
//!   it moves past every `p_c, p_{c+1}, …` the letter satisfies, and `c = k` marks a completed
//!   round (for `k = 0` the counter is always `k`);
//! - for `p U G q` (`F G q`: p is `true`), the states `start`, `p-phase, q held`,
//!   `p-phase, q broke`, `q-phase` and `dead`: `p` keeps the p-phase; the first letter without
//!   `p` enters the q-phase if `q` holds, else `dead`; the q-phase needs `q` at every letter.
//!
//! Every product state that is a bad prefix, a rejecting sink of the co-safe part or `dead` is
//! the one absorbing **bad** state (`sink`). The other states carry the acceptance
//! ([`Acceptance`]): **safety** (no co-safe part, no recurrence, no persistence) accepts every
//! state that is not bad; **Büchi** (recurrence or a co-safe part) accepts the states where the
//! co-safe part has accepted and the counter completed a round; **co-Büchi** (persistence)
//! marks as good the states where the co-safe part has accepted and the persistence component
//! is in `p-phase, q held` or the q-phase. The automaton's `accepting` flags are those sets;
//! its states are not merged (the product is already small: a few states per component).

use super::automaton::{Automaton, Kind, Letter, State};
use super::dfa::ExplicitDfa;
use super::error::LtlError;
use super::fragment::{holds, Fragment};
use super::letters::{guards, over_props, own_letters, LetterDfa};
use super::{map_props, propositions, Ltl, LtlKind, UnOp, MAX_AUTOMATON_STATES, MAX_PROPOSITIONS};
use crate::model::SpecBody;
use std::collections::HashMap;

/// The acceptance of a spec's game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Acceptance {
    /// Co-safe: reach an accepting state (the game of `crate::synthesis::game`).
    #[default]
    Reach,
    /// Never reach the bad state.
    Safety,
    /// Never reach the bad state, and visit accepting states infinitely often.
    Buchi,
    /// Never reach the bad state, and from some step on stay in good states.
    CoBuchi,
}

impl Acceptance {
    /// The name written in the controller's files.
    pub fn name(self) -> &'static str {
        match self {
            Acceptance::Reach => "reach",
            Acceptance::Safety => "safety",
            Acceptance::Buchi => "buchi",
            Acceptance::CoBuchi => "co-buchi",
        }
    }
}

/// The automaton of a spec beyond co-safe over the letters of some labels.
#[derive(Debug, Clone)]
pub struct OmegaDfa {
    /// The product automaton (kind DFA, state 0 initial, `sink` = bad, `accepting` = the
    /// Büchi set or the co-Büchi good set), with its table over the labels' letters.
    pub table: LetterDfa,
    /// The acceptance its game needs.
    pub acceptance: Acceptance,
    /// Per state, the counter of the recurrence part (`recurrent.len()` when a round was just
    /// completed or there is no recurrence): the target the controller heads for next.
    pub target: Vec<usize>,
}

/// The state of the persistence component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Phase {
    Start,
    Held,
    Broke,
    After,
    Dead,
}

/// One product state: co-safe DFA state, bad-prefix DFA state, counter, phase.
type Tuple = (usize, usize, usize, Phase);

fn negate(f: &Ltl) -> Ltl {
    Ltl {
        span: f.span,
        op_span: f.op_span,
        kind: LtlKind::Unary(UnOp::Not, Box::new(f.clone())),
    }
}

/// The components' step on one letter.
struct Components<'a> {
    cosafe: Option<LetterDfa>,
    bad: Option<LetterDfa>,
    frag: &'a Fragment,
    props: &'a [String],
}

impl Components<'_> {
    fn step(&self, t: Tuple, label: usize, letter: Letter) -> Tuple {
        let (qc, qb, c, p) = t;
        let qc = self.cosafe.as_ref().map_or(0, |d| d.step(qc, label));
        let qb = self.bad.as_ref().map_or(0, |d| d.step(qb, label));
        let rec = &self.frag.recurrent;
        let mut j = if c == rec.len() { 0 } else { c };
        while j < rec.len() && holds(&rec[j], letter, self.props) {
            j += 1;
        }
        let p = match &self.frag.persistence {
            None => Phase::Start,
            Some(pers) => {
                let after = holds(&pers.after, letter, self.props);
                let before = pers
                    .before
                    .as_ref()
                    .is_none_or(|b| holds(b, letter, self.props));
                match (p, before, after) {
                    (Phase::Dead, _, _) => Phase::Dead,
                    (Phase::After, _, true) => Phase::After,
                    (Phase::After, _, false) => Phase::Dead,
                    (_, true, true) => Phase::Held,
                    (_, true, false) => Phase::Broke,
                    (_, false, true) => Phase::After,
                    (_, false, false) => Phase::Dead,
                }
            }
        };
        (qc, qb, j, p)
    }

    fn bad(&self, t: Tuple) -> bool {
        let (qc, qb, _, p) = t;
        self.bad
            .as_ref()
            .is_some_and(|d| d.automaton.states[qb].accepting)
            || self
                .cosafe
                .as_ref()
                .is_some_and(|d| d.automaton.states[qc].sink)
            || p == Phase::Dead
    }

    fn good(&self, t: Tuple, acceptance: Acceptance) -> bool {
        let (qc, _, c, p) = t;
        let met = self
            .cosafe
            .as_ref()
            .is_none_or(|d| d.automaton.states[qc].accepting);
        match acceptance {
            Acceptance::Safety => true,
            Acceptance::CoBuchi => met && matches!(p, Phase::Held | Phase::After),
            _ => met && c == self.frag.recurrent.len(),
        }
    }
}

/// The acceptance of a fragment's game: co-Büchi with a persistence part, else Büchi with a
/// recurrence or co-safe part, else safety.
pub fn acceptance_of(frag: &Fragment) -> Acceptance {
    if frag.persistence.is_some() {
        Acceptance::CoBuchi
    } else if frag.cosafe.is_some() || !frag.recurrent.is_empty() {
        Acceptance::Buchi
    } else {
        Acceptance::Safety
    }
}

/// The automaton of `f` (whose parts are `frag`) over the letters of `labels` (each a list of
/// indices into `props`), as [`super::spec_dfa_over`] reads them: `letter_of[i]` of its table
/// is the letter of `labels[i]`.
pub fn omega_dfa(
    f: &Ltl,
    frag: &Fragment,
    props: &[String],
    labels: &[Vec<usize>],
) -> Result<OmegaDfa, LtlError> {
    let prop_map = map_props(&propositions(f), props, MAX_PROPOSITIONS, |_| {
        crate::diagnostics::Span::default()
    })?;
    let over = |g: Ltl| super::spec_dfa_over(&SpecBody::Ltl(g), props, labels);
    let comps = Components {
        cosafe: frag.cosafe.clone().map(over).transpose()?,
        bad: frag.safety.as_ref().map(|s| over(negate(s))).transpose()?,
        frag,
        props,
    };
    let acceptance = acceptance_of(frag);
    let (own, letter_of) = own_letters(&prop_map, labels);
    // Each letter's representative label (the components step on labels) and its letter over
    // `props` (the propositional parts read that).
    let rep: Vec<Option<usize>> = (0..own.len())
        .map(|i| letter_of.iter().position(|&l| l == i))
        .collect();
    let full: Vec<Letter> = own.iter().map(|&l| over_props(l, &prop_map)).collect();
    let nl = own.len();
    let start: Tuple = (0, 0, 0, Phase::Start);
    let mut tuples: Vec<Option<Tuple>> = vec![Some(start)];
    let mut ids: HashMap<Option<Tuple>, usize> = HashMap::from([(Some(start), 0)]);
    let mut delta: Vec<usize> = Vec::new();
    let mut q = 0;
    while q < tuples.len() {
        for i in 0..nl {
            let to = match (tuples[q], rep[i]) {
                (None, _) => None,
                (Some(t), Some(label)) => {
                    let n = comps.step(t, label, full[i]);
                    (!comps.bad(n)).then_some(n)
                }
                (Some(t), None) => Some(t),
            };
            let id = *ids.entry(to).or_insert_with(|| {
                tuples.push(to);
                tuples.len() - 1
            });
            delta.push(id);
        }
        if tuples.len() > MAX_AUTOMATON_STATES {
            return Err(super::symbolic::too_large(
                "DFA states",
                MAX_AUTOMATON_STATES,
            ));
        }
        q += 1;
    }
    let nq = tuples.len();
    let m = ExplicitDfa {
        letters: nl,
        delta,
        // Acceptance here is not absorbing: no state gets the `true` self-loop of a good prefix.
        accepting: vec![false; nq],
        initial: 0,
    };
    let transitions = guards(&m, &own, &prop_map)?;
    let states: Vec<State> = tuples
        .iter()
        .map(|t| State {
            accepting: t.is_some_and(|t| comps.good(t, acceptance)),
            sink: t.is_none(),
        })
        .collect();
    let mut next = vec![0usize; nl * nq];
    for q in 0..nq {
        for i in 0..nl {
            next[i * nq + q] = m.delta[q * nl + i];
        }
    }
    let target = tuples
        .iter()
        .map(|t| t.map_or(frag.recurrent.len(), |t| t.2))
        .collect();
    Ok(OmegaDfa {
        table: LetterDfa {
            automaton: Automaton {
                kind: Kind::Dfa,
                propositions: props.to_vec(),
                states,
                initial: vec![0],
                transitions,
            },
            letters: full,
            letter_of,
            next,
        },
        acceptance,
        target,
    })
}
