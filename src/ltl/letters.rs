//! The DFA of a spec over the letters that occur: what `compile` reads.
//!
//! A game on A_M only ever reads the letters of its cells (the set of regions each cell lies
//! in), a few dozen at most, while the full DFA has guards over all `2^n` letters: for
//! `F a0 & … & F a15` that is 65,536 states and 3^16 edges, refused, although each state has
//! at most 17 successors on the letters of 16 disjoint regions. So [`spec_dfa_over`] builds
//! the automaton over a given list of letters only:
//!
//! - the subset construction of the informative-prefix NFA, stepping one letter at a time
//!   (`Arena::step` for formulas, the trie's children for region automata), from the initial
//!   state over the given letters only;
//! - acceptance is *good prefix*, as in the full DFA: a subset that holds an accepting NFA
//!   state is accepting; one from which every given letter leads to acceptance is a candidate,
//!   and it is accepting iff its residual formula's full good-prefix DFA starts accepting
//!   (checked symbolically, for those few subsets only). A region automaton has no other
//!   good prefixes (a non-accepting trie node dies on the empty letter);
//! - Moore's minimisation over the given letters, states renumbered breadth first (letters
//!   in the order given), accepting states absorbing;
//! - a state is a sink when no accepting state is reachable over the given letters;
//! - the guard of an edge is an irredundant cover of the letters that take it, with every
//!   letter outside the list a don't-care: exact and deterministic on the given letters,
//!   usually one short cube.
//!
//! On the given letters the automaton is the quotient of the full minimal DFA's reachable
//! part by equivalence over those letters, so a game reading only those letters has the same
//! winning region and ranks on both.

use super::automaton::{Automaton, Edge, Kind, Letter, State};
use super::dd::{guard_of_cubes, Dd, Node, FALSE, TRUE};
use super::dfa::{minimise, ExplicitDfa};
use super::error::LtlError;
use super::nfa::{Arena, Fid};
use super::runs::Trie;
use super::symbolic::{self, too_large, Sets};
use super::{prepare, runs, LIMITS};
use std::collections::HashMap;

/// A complete DFA over a list of letters, with its successor table.
#[derive(Debug, Clone)]
pub struct LetterDfa {
    /// The automaton (kind DFA, state 0 initial), its guards exact on [`Self::letters`].
    pub automaton: Automaton,
    /// The distinct letters, over the automaton's propositions, in the order of the table.
    pub letters: Vec<Letter>,
    /// For each input label (see [`spec_dfa_over`]), the index of its letter.
    pub letter_of: Vec<usize>,
    /// `next[i * states + q]`: the successor of `q` on letter `i`.
    pub next: Vec<usize>,
}

impl LetterDfa {
    /// Number of states.
    pub fn len(&self) -> usize {
        self.automaton.states.len()
    }

    /// Whether the automaton has no state (never: state 0 is initial).
    pub fn is_empty(&self) -> bool {
        self.automaton.states.is_empty()
    }

    /// The successor of `q` on the letter of input label `label`.
    pub fn step(&self, q: usize, label: usize) -> usize {
        self.next[self.letter_of[label] * self.len() + q]
    }
}

/// The informative-prefix NFA, stepped one letter at a time.
enum Stepper {
    /// Obligation sets of a formula (the state without obligations accepts).
    Ltl {
        arena: Arena,
        root: Fid,
        states: Vec<Vec<Fid>>,
        ids: HashMap<Vec<Fid>, u32>,
    },
    /// The trie of a region automaton.
    Trie(Trie),
}

impl Stepper {
    fn initial(&mut self) -> u32 {
        match self {
            Stepper::Ltl {
                arena,
                root,
                states,
                ids,
            } => {
                let s = arena.initial(*root);
                intern(states, ids, s)
            }
            Stepper::Trie(_) => 0,
        }
    }

    /// The variables the step from NFA state `s` reads (`step(s, l) = step(s, l & mask)`).
    fn mask(&self, s: u32) -> u64 {
        match self {
            Stepper::Ltl { arena, states, .. } => arena.mask(&states[s as usize]),
            Stepper::Trie(t) => t.children[s as usize]
                .keys()
                .fold(0u64, |acc, &v| acc | 1 << v),
        }
    }

    fn accepting(&self, s: u32) -> bool {
        match self {
            Stepper::Ltl { states, .. } => states[s as usize].is_empty(),
            Stepper::Trie(t) => t.accepting[s as usize],
        }
    }

    /// The successors of NFA state `s` on letter `l` (over the formula's variables).
    fn step(&mut self, s: u32, l: u64, out: &mut Vec<u32>) {
        match self {
            Stepper::Ltl {
                arena, states, ids, ..
            } => {
                let from = states[s as usize].clone();
                for clause in arena.step_fast(&from, l) {
                    out.push(intern(states, ids, clause));
                }
            }
            Stepper::Trie(t) => {
                if t.accepting[s as usize] {
                    out.push(s);
                } else {
                    out.extend(
                        t.children[s as usize]
                            .iter()
                            .filter(|(&v, _)| l >> v & 1 == 1)
                            .map(|(_, &c)| c as u32),
                    );
                }
            }
        }
    }

    /// Is the subset `members` (no accepting member) a good prefix state: does every infinite
    /// word from it have an informative prefix? Decided on the full good-prefix DFA of the
    /// disjunction of the members' obligations.
    fn good(&mut self, members: &[u32]) -> Result<bool, LtlError> {
        match self {
            Stepper::Trie(_) => Ok(false),
            Stepper::Ltl { arena, states, .. } => {
                let clauses: Vec<Fid> = members
                    .iter()
                    .map(|&m| arena.junction(true, states[m as usize].clone()))
                    .collect();
                let root = arena.junction(false, clauses);
                let mut dd = Dd::new(LIMITS.nodes);
                let mut sets = Sets::new();
                let nfa = symbolic::ltl_nfa(&*arena, root, &mut dd, &mut sets, &LIMITS)?;
                let d = symbolic::good_prefix_dfa(&nfa, &mut dd, &mut sets, &LIMITS)?;
                Ok(d.accepting[d.initial])
            }
        }
    }
}

fn intern(states: &mut Vec<Vec<Fid>>, ids: &mut HashMap<Vec<Fid>, u32>, s: Vec<Fid>) -> u32 {
    if let Some(&id) = ids.get(&s) {
        return id;
    }
    let id = states.len() as u32;
    states.push(s.clone());
    ids.insert(s, id);
    id
}

/// The key of the merged accepting subset (no NFA state has this id).
const ACCEPT: u32 = u32::MAX;

/// The DFA of a spec over the letters of `labels` (each a list of indices into `props`, e.g.
/// the regions a cell lies in): see the module comment. `letter_of[i]` of the result is the
/// letter of `labels[i]`.
#[allow(
    clippy::expect_used,
    reason = "`own` is built from the regions of the runs it is searched for"
)]
pub fn spec_dfa_over(
    body: &crate::model::SpecBody,
    props: &[String],
    labels: &[Vec<usize>],
) -> Result<LetterDfa, LtlError> {
    let (stepper, prop_map) = match body {
        crate::model::SpecBody::Ltl(f) => {
            let (_, arena, root, prop_map) = prepare(f, props, super::MAX_PROPOSITIONS)?;
            let s = Stepper::Ltl {
                arena,
                root,
                states: Vec::new(),
                ids: HashMap::new(),
            };
            (s, prop_map)
        }
        crate::model::SpecBody::Runs(rs) => {
            let own = runs::propositions(rs);
            let prop_map = super::map_props(&own, props, super::MAX_PROPOSITIONS, |_| {
                crate::diagnostics::Span::default()
            })?;
            let trie = runs::trie(rs, |r| {
                own.iter()
                    .position(|p| p == r)
                    .expect("own lists every region of the runs")
            });
            (Stepper::Trie(trie), prop_map)
        }
    };
    build(stepper, props, &prop_map, labels)
}

/// The DFA over the letters of `labels`, from the spec's NFA stepper: the letters, the
/// subset construction, the good-prefix acceptance, minimisation, the sinks and the guards.
fn build(
    mut nfa: Stepper,
    props: &[String],
    prop_map: &[usize],
    labels: &[Vec<usize>],
) -> Result<LetterDfa, LtlError> {
    let (letters, letter_of) = own_letters(prop_map, labels);
    let nl = letters.len();
    let (subsets, mut delta) = subset_construction(&mut nfa, &letters)?;
    let accepting = good_prefix_accepting(&mut nfa, &subsets, &mut delta, nl)?;
    let m = minimise(&ExplicitDfa {
        letters: nl,
        delta,
        accepting,
        initial: 0,
    });
    let nq = m.len();
    let live = live_states(&m, nl);
    let transitions = guards(&m, &letters, prop_map)?;
    // Letters over the propositions, as the automaton reads them.
    let letters = letters.iter().map(|&l| over_props(l, prop_map)).collect();
    // The table by letter, then state.
    let mut next = vec![0usize; nl * nq];
    for q in 0..nq {
        for i in 0..nl {
            next[i * nq + q] = m.delta[q * nl + i];
        }
    }
    Ok(LetterDfa {
        automaton: Automaton {
            kind: Kind::Dfa,
            propositions: props.to_vec(),
            states: (0..nq)
                .map(|q| State {
                    accepting: m.accepting[q],
                    sink: !live[q],
                })
                .collect(),
            initial: vec![0],
            transitions,
        },
        letters,
        letter_of,
        next,
    })
}

/// A letter over the formula's variables (variable `i` is `props[prop_map[i]]`) as a letter
/// over the propositions.
pub(super) fn over_props(l: u64, prop_map: &[usize]) -> Letter {
    prop_map
        .iter()
        .enumerate()
        .filter(|(i, _)| l >> i & 1 == 1)
        .fold(0 as Letter, |acc, (_, &p)| acc | (1 as Letter) << p)
}

/// The distinct letters of the labels over the formula's variables (variable `i` is
/// `props[prop_map[i]]`), sorted, at least one (the empty letter when there are no labels);
/// and the index of each label's letter.
#[allow(
    clippy::expect_used,
    reason = "the letters are built from the same labels they are looked up by"
)]
pub(super) fn own_letters(prop_map: &[usize], labels: &[Vec<usize>]) -> (Vec<u64>, Vec<usize>) {
    let own_letter = |label: &[usize]| -> u64 {
        prop_map
            .iter()
            .enumerate()
            .filter(|(_, p)| label.contains(p))
            .fold(0u64, |acc, (i, _)| acc | 1 << i)
    };
    let mut letters: Vec<u64> = labels.iter().map(|l| own_letter(l)).collect();
    letters.sort_unstable();
    letters.dedup();
    let letter_of: Vec<usize> = labels
        .iter()
        .map(|l| {
            letters
                .binary_search(&own_letter(l))
                .expect("every label's letter is listed")
        })
        .collect();
    if letters.is_empty() {
        letters.push(0);
    }
    (letters, letter_of)
}

/// The subset construction over the letters: the subsets (an accepting one merged into
/// `[ACCEPT]`) and the successor table `delta[q * letters + i]`.
fn subset_construction(
    nfa: &mut Stepper,
    letters: &[u64],
) -> Result<(Vec<Vec<u32>>, Vec<usize>), LtlError> {
    let init = nfa.initial();
    let canon = |nfa: &Stepper, mut s: Vec<u32>| -> Vec<u32> {
        if s.iter().any(|&m| nfa.accepting(m)) {
            return vec![ACCEPT];
        }
        s.sort_unstable();
        s.dedup();
        s
    };
    let first = canon(nfa, vec![init]);
    let mut subsets: Vec<Vec<u32>> = vec![first.clone()];
    let mut ids: HashMap<Vec<u32>, usize> = HashMap::from([(first, 0)]);
    let mut delta: Vec<usize> = Vec::new();
    let mut succ = Vec::new();
    let mut q = 0;
    // Per state, the successor of each letter restricted to the variables its members read.
    let mut by_mask: Vec<(u64, usize)> = Vec::new();
    while q < subsets.len() {
        let members = subsets[q].clone();
        let accept = members == [ACCEPT];
        let mask = if accept {
            0
        } else {
            members.iter().fold(0u64, |acc, &m| acc | nfa.mask(m))
        };
        by_mask.clear();
        for &l in letters {
            let key = l & mask;
            let t = if accept {
                q
            } else if let Some(&(_, t)) = by_mask.iter().find(|(k, _)| *k == key) {
                t
            } else {
                succ.clear();
                for &m in &members {
                    nfa.step(m, key, &mut succ);
                }
                let key_set = canon(nfa, std::mem::take(&mut succ));
                let next = subsets.len();
                let t = *ids.entry(key_set.clone()).or_insert_with(|| {
                    subsets.push(key_set);
                    next
                });
                by_mask.push((key, t));
                t
            };
            delta.push(t);
        }
        if subsets.len() > LIMITS.states {
            return Err(too_large("DFA states", LIMITS.states));
        }
        q += 1;
    }
    Ok((subsets, delta))
}

/// The accepting subsets: those that hold the accepting NFA state, and those from which every
/// letter leads to acceptance (the least fixed point over the letters) whose residual is a
/// good prefix. Accepting states are made absorbing in `delta` (their residual is `true`).
fn good_prefix_accepting(
    nfa: &mut Stepper,
    subsets: &[Vec<u32>],
    delta: &mut [usize],
    nl: usize,
) -> Result<Vec<bool>, LtlError> {
    let n = subsets.len();
    let mut accepting: Vec<bool> = subsets.iter().map(|s| s == &[ACCEPT]).collect();
    let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut missing = vec![0usize; n];
    for q in 0..n {
        let mut ts: Vec<usize> = delta[q * nl..(q + 1) * nl].to_vec();
        ts.sort_unstable();
        ts.dedup();
        missing[q] = ts.iter().filter(|&&t| !accepting[t]).count();
        for t in ts {
            pred[t].push(q);
        }
    }
    let mut in_w = accepting.clone();
    let mut stack: Vec<usize> = (0..n).filter(|&q| accepting[q]).collect();
    while let Some(t) = stack.pop() {
        for &p in &pred[t] {
            if !in_w[p] {
                missing[p] -= 1;
                if missing[p] == 0 {
                    in_w[p] = true;
                    stack.push(p);
                }
            }
        }
    }
    for q in 0..n {
        if in_w[q] && !accepting[q] && nfa.good(&subsets[q])? {
            accepting[q] = true;
        }
    }
    for q in 0..n {
        if accepting[q] {
            delta[q * nl..(q + 1) * nl].fill(q);
        }
    }
    Ok(accepting)
}

/// The states from which an accepting state is reachable over the letters (the others are
/// sinks).
fn live_states(m: &ExplicitDfa, nl: usize) -> Vec<bool> {
    let nq = m.len();
    let mut back: Vec<Vec<usize>> = vec![Vec::new(); nq];
    for q in 0..nq {
        for i in 0..nl {
            back[m.delta[q * nl + i]].push(q);
        }
    }
    let mut live = m.accepting.clone();
    let mut stack: Vec<usize> = (0..nq).filter(|&q| live[q]).collect();
    while let Some(t) = stack.pop() {
        for &p in &back[t] {
            if !live[p] {
                live[p] = true;
                stack.push(p);
            }
        }
    }
    live
}

/// The transitions of the minimal DFA `m` with their guards: per state, the letters of each
/// target, the other letters excluded, every letter outside the list a don't-care (an
/// irredundant sum of products from the decision diagrams).
pub(super) fn guards(
    m: &ExplicitDfa,
    letters: &[u64],
    prop_map: &[usize],
) -> Result<Vec<Edge>, LtlError> {
    let (nq, nl) = (m.len(), letters.len());
    let mut transitions: Vec<Edge> = Vec::new();
    let all_vars: u64 = if prop_map.len() >= 64 {
        u64::MAX
    } else {
        (1u64 << prop_map.len()) - 1
    };
    let mut dd = Dd::new(LIMITS.nodes);
    let mut letter_sets: Vec<Node> = Vec::new();
    let mut all = FALSE;
    let fresh = |dd: &mut Dd, letter_sets: &mut Vec<Node>, all: &mut Node| {
        *dd = Dd::new(LIMITS.nodes);
        letter_sets.clear();
        *all = FALSE;
        for &l in letters {
            let s = dd.cubes_set(&[(all_vars, l)]);
            letter_sets.push(s);
            *all = dd.or(*all, s);
        }
    };
    fresh(&mut dd, &mut letter_sets, &mut all);
    for q in 0..nq {
        if m.accepting[q] {
            transitions.push(Edge {
                from: q,
                to: q,
                guard: super::Guard(vec![Vec::new()]),
            });
            continue;
        }
        let mut by_target: Vec<(usize, Vec<usize>)> = Vec::new();
        for i in 0..nl {
            let t = m.delta[q * nl + i];
            match by_target.iter_mut().find(|(x, _)| *x == t) {
                Some((_, v)) => v.push(i),
                None => by_target.push((t, vec![i])),
            }
        }
        by_target.sort_by_key(|(t, _)| *t);
        if transitions.len() + by_target.len() > LIMITS.transitions {
            return Err(too_large("transitions", LIMITS.transitions));
        }
        for (t, is) in by_target {
            let guard = if is.len() == nl {
                super::Guard(vec![Vec::new()])
            } else {
                let mut on = FALSE;
                for &i in &is {
                    on = dd.or(on, letter_sets[i]);
                }
                let off = dd.diff(all, on);
                let hi = dd.diff(TRUE, off);
                let (cubes, _) = dd.isop(on, hi);
                guard_of_cubes(cubes, prop_map)
            };
            transitions.push(Edge {
                from: q,
                to: t,
                guard,
            });
        }
        if dd.memo_len() > 1 << 20 {
            dd.clear_memo();
        }
        if dd.len() > LIMITS.nodes / 2 {
            fresh(&mut dd, &mut letter_sets, &mut all);
        }
    }
    Ok(transitions)
}
