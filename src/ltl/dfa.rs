//! Deterministic automata over explicit letters: the subset construction, the closure to good
//! prefixes, Moore's minimisation, and the conversion to [`Automaton`] with DNF guards.
//!
//! For a co-safe φ, an infinite word satisfies φ iff it has an informative prefix. So, with
//! `D` the determinised informative-prefix NFA whose accepting states are made absorbing, a
//! finite word `u` is a *good* prefix (every infinite extension satisfies φ) iff every
//! infinite path from `δ(u)` meets an accepting state: the least fixed point
//! `W = Acc ∪ {q : δ(q, l) ∈ W for every letter l}`. Making `W` accepting and absorbing is not
//! a formality: `F p | F !p` has no informative empty prefix, yet the empty word is good.
//! Minimising the result gives the canonical automaton of the good prefixes, whose states
//! are the residuals of φ's language (so the count, without the rejecting sink, is that of
//! the minimal weak DBA Spot builds with `ltl2tgba -D`).

use super::automaton::{Automaton, Edge, Kind, State};
use super::guard;
use super::nfa::ExplicitNfa;
use std::collections::{BTreeMap, HashMap, VecDeque};

/// A complete DFA with an explicit transition table.
#[derive(Debug, Clone)]
pub(crate) struct ExplicitDfa {
    /// `2^k`.
    pub letters: usize,
    /// `delta[q * letters + l]`.
    pub delta: Vec<usize>,
    /// Accepting states.
    pub accepting: Vec<bool>,
    /// The initial state.
    pub initial: usize,
}

impl ExplicitDfa {
    /// Number of states.
    pub fn len(&self) -> usize {
        self.accepting.len()
    }

    fn succ(&self, q: usize, l: usize) -> usize {
        self.delta[q * self.letters + l]
    }
}

/// The subset construction; subsets containing an accepting state are merged into one
/// absorbing accepting state (the words read so far are already informative).
pub(crate) fn determinise(nfa: &ExplicitNfa) -> ExplicitDfa {
    let letters = nfa.letters;
    let mut ids: HashMap<Vec<usize>, usize> = HashMap::new();
    let mut subsets: Vec<Vec<usize>> = Vec::new();
    let mut intern = |s: Vec<usize>, subsets: &mut Vec<Vec<usize>>| -> usize {
        let key = if s.iter().any(|&q| nfa.accepting[q]) {
            vec![usize::MAX]
        } else {
            s
        };
        *ids.entry(key.clone()).or_insert_with(|| {
            subsets.push(key);
            subsets.len() - 1
        })
    };
    let init = intern(vec![nfa.initial], &mut subsets);
    let mut delta = Vec::new();
    let mut q = 0;
    while q < subsets.len() {
        let s = subsets[q].clone();
        for l in 0..letters {
            if s == [usize::MAX] {
                delta.push(q);
                continue;
            }
            let mut t: Vec<usize> = s
                .iter()
                .flat_map(|&r| nfa.succ(r, l).iter().copied())
                .collect();
            t.sort_unstable();
            t.dedup();
            let id = intern(t, &mut subsets);
            delta.push(id);
        }
        q += 1;
    }
    let accepting = subsets.iter().map(|s| s == &[usize::MAX]).collect();
    ExplicitDfa {
        letters,
        delta,
        accepting,
        initial: init,
    }
}

/// Makes accepting every state from which acceptance cannot be avoided, and every accepting
/// state absorbing (the good prefixes are closed under extension).
pub(crate) fn close_good(d: &mut ExplicitDfa) {
    let n = d.len();
    let mut changed = true;
    while changed {
        changed = false;
        for q in 0..n {
            if !d.accepting[q] && (0..d.letters).all(|l| d.accepting[d.succ(q, l)]) {
                d.accepting[q] = true;
                changed = true;
            }
        }
    }
    for q in 0..n {
        if d.accepting[q] {
            for l in 0..d.letters {
                d.delta[q * d.letters + l] = q;
            }
        }
    }
}

/// Moore's partition refinement, restricted to the reachable states and renumbered breadth
/// first from the initial state (letters in increasing order).
pub(crate) fn minimise(d: &ExplicitDfa) -> ExplicitDfa {
    let n = d.len();
    let mut class: Vec<usize> = d.accepting.iter().map(|&a| a as usize).collect();
    let mut count = 0;
    loop {
        let mut sig_ids: HashMap<Vec<usize>, usize> = HashMap::new();
        let mut next = vec![0; n];
        for q in 0..n {
            let mut sig = Vec::with_capacity(d.letters + 1);
            sig.push(class[q]);
            sig.extend((0..d.letters).map(|l| class[d.succ(q, l)]));
            let len = sig_ids.len();
            next[q] = *sig_ids.entry(sig).or_insert(len);
        }
        let new_count = sig_ids.len();
        class = next;
        if new_count == count {
            break;
        }
        count = new_count;
    }
    // Breadth-first renumbering of the classes reachable from the initial state.
    let mut rep = vec![usize::MAX; count];
    for q in (0..n).rev() {
        rep[class[q]] = q;
    }
    let mut order: Vec<usize> = vec![usize::MAX; count];
    let mut queue = VecDeque::new();
    let mut classes = Vec::new();
    order[class[d.initial]] = 0;
    classes.push(class[d.initial]);
    queue.push_back(class[d.initial]);
    while let Some(c) = queue.pop_front() {
        for l in 0..d.letters {
            let t = class[d.succ(rep[c], l)];
            if order[t] == usize::MAX {
                order[t] = classes.len();
                classes.push(t);
                queue.push_back(t);
            }
        }
    }
    let mut delta = Vec::with_capacity(classes.len() * d.letters);
    for &c in &classes {
        for l in 0..d.letters {
            delta.push(order[class[d.succ(rep[c], l)]]);
        }
    }
    ExplicitDfa {
        letters: d.letters,
        delta,
        accepting: classes.iter().map(|&c| d.accepting[rep[c]]).collect(),
        initial: 0,
    }
}

/// States from which no accepting state is reachable.
fn sinks(n: usize, accepting: &[bool], succ: impl Fn(usize) -> Vec<usize>) -> Vec<bool> {
    let mut live = accepting.to_vec();
    let mut changed = true;
    while changed {
        changed = false;
        for q in 0..n {
            if !live[q] && succ(q).iter().any(|&r| live[r]) {
                live[q] = true;
                changed = true;
            }
        }
    }
    live.iter().map(|l| !l).collect()
}

/// Edges with DNF guards from per-state successor lists by letter.
fn edges(
    n: usize,
    letters: usize,
    k: usize,
    prop_map: &[usize],
    succ: impl Fn(usize, usize) -> Vec<usize>,
) -> Vec<Edge> {
    let mut out = Vec::new();
    for q in 0..n {
        let mut by_target: BTreeMap<usize, Vec<bool>> = BTreeMap::new();
        for l in 0..letters {
            for t in succ(q, l) {
                by_target.entry(t).or_insert_with(|| vec![false; letters])[l] = true;
            }
        }
        for (t, member) in by_target {
            out.push(Edge {
                from: q,
                to: t,
                guard: guard::minimise(&member, k, prop_map),
            });
        }
    }
    out
}

/// The [`Automaton`] of an explicit DFA over variables `0..k`, printed as propositions
/// `prop_map[i]` of `propositions`.
pub(crate) fn dfa_automaton(
    d: &ExplicitDfa,
    k: usize,
    propositions: Vec<String>,
    prop_map: &[usize],
) -> Automaton {
    let n = d.len();
    let sink = sinks(n, &d.accepting, |q| {
        (0..d.letters).map(|l| d.succ(q, l)).collect()
    });
    Automaton {
        kind: Kind::Dfa,
        propositions,
        states: (0..n)
            .map(|q| State {
                accepting: d.accepting[q],
                sink: sink[q],
            })
            .collect(),
        initial: vec![d.initial],
        transitions: edges(n, d.letters, k, prop_map, |q, l| vec![d.succ(q, l)]),
    }
}

/// The [`Automaton`] of an explicit NFA (see [`dfa_automaton`]).
pub(crate) fn nfa_automaton(
    a: &ExplicitNfa,
    k: usize,
    propositions: Vec<String>,
    prop_map: &[usize],
) -> Automaton {
    let n = a.len();
    let sink = sinks(n, &a.accepting, |q| {
        (0..a.letters).flat_map(|l| a.succ(q, l).to_vec()).collect()
    });
    Automaton {
        kind: Kind::Nfa,
        propositions,
        states: (0..n)
            .map(|q| State {
                accepting: a.accepting[q],
                sink: sink[q],
            })
            .collect(),
        initial: vec![a.initial],
        transitions: edges(n, a.letters, k, prop_map, |q, l| a.succ(q, l).to_vec()),
    }
}
