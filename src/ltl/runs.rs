//! Region automata written as their runs (`runs { X1 -> X3 -> X1; … }`), lowered to the
//! automaton type of the LTL specs.
//!
//! A finite word is good iff, for some run `r_0 -> … -> r_{k-1}`, its first `k` letters
//! contain `r_0, …, r_{k-1}` in turn (a letter is the set of regions the state is in, so it may
//! contain other regions too). The NFA is the trie of the runs, with the ends of runs
//! accepting and absorbing; the DFA is built from it like the LTL one (subset construction,
//! good-prefix closure, minimisation).

use super::nfa::ExplicitNfa;
use std::collections::BTreeMap;

/// The distinct region names of the runs, in order of first appearance.
pub(crate) fn propositions(runs: &[Vec<String>]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in runs.iter().flatten() {
        if !out.contains(r) {
            out.push(r.clone());
        }
    }
    out
}

/// The trie of the runs over variables `var(name)`: per node, its children by variable, and
/// whether a run ends there. Nodes below the end of a run are cut (the word is already good),
/// and nodes are numbered breadth first, children in variable order.
pub(crate) struct Trie {
    /// Children of each node, by variable.
    pub children: Vec<BTreeMap<usize, usize>>,
    /// A run ends at the node.
    pub accepting: Vec<bool>,
}

pub(crate) fn trie(runs: &[Vec<String>], var: impl Fn(&str) -> usize) -> Trie {
    let mut children: Vec<BTreeMap<usize, usize>> = vec![BTreeMap::new()];
    let mut accepting = vec![false];
    for run in runs {
        let mut node = 0;
        for r in run {
            let v = var(r);
            node = match children[node].get(&v) {
                Some(&c) => c,
                None => {
                    children.push(BTreeMap::new());
                    accepting.push(false);
                    let c = children.len() - 1;
                    children[node].insert(v, c);
                    c
                }
            };
        }
        accepting[node] = true;
    }
    // Breadth-first renumbering, not descending below accepting nodes.
    let mut order = vec![0usize];
    let mut new_id = vec![usize::MAX; children.len()];
    new_id[0] = 0;
    let mut i = 0;
    while i < order.len() {
        let q = order[i];
        if !accepting[q] {
            for &c in children[q].values() {
                new_id[c] = order.len();
                order.push(c);
            }
        }
        i += 1;
    }
    Trie {
        children: order
            .iter()
            .map(|&q| {
                if accepting[q] {
                    BTreeMap::new()
                } else {
                    children[q].iter().map(|(&v, &c)| (v, new_id[c])).collect()
                }
            })
            .collect(),
        accepting: order.iter().map(|&q| accepting[q]).collect(),
    }
}

impl Trie {
    /// The NFA with an explicit transition table over `2^k` letters.
    pub(crate) fn explicit(&self, k: usize) -> ExplicitNfa {
        let letters = 1usize << k;
        let mut delta = Vec::with_capacity(self.children.len() * letters);
        for (q, ch) in self.children.iter().enumerate() {
            for l in 0..letters {
                if self.accepting[q] {
                    delta.push(vec![q]);
                } else {
                    delta.push(
                        ch.iter()
                            .filter(|(&v, _)| l >> v & 1 == 1)
                            .map(|(_, &c)| c)
                            .collect(),
                    );
                }
            }
        }
        ExplicitNfa {
            letters,
            delta,
            accepting: self.accepting.clone(),
            initial: 0,
            mask: self
                .children
                .iter()
                .map(|ch| ch.keys().fold(0, |m, &v| m | 1u64 << v))
                .collect(),
        }
        .trim()
    }
}
