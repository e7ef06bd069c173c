//! The automata of `pwac::ltl` against independent computation: brute force over all short
//! words (NFA vs a recursive evaluator of the informative semantics; DFA vs "every extension
//! is informative" and vs full LTL on lasso words), minimality checked without the
//! minimiser, golden state counts (Spot's `ltl2tgba -D`, sink excluded), the co-safety
//! diagnostics, and region automata.

mod ltl_support;

use ltl_support::{informative, lasso, sx, words};
use pwac::ltl::{self, Automaton, Letter, Ltl};
use std::collections::{BTreeSet, HashSet, VecDeque};

/// Hand-written co-safe formulas (some only co-safe after NNF) over at most 3 propositions.
const CORPUS: &[&str] = &[
    "p",
    "(! p)",
    "true",
    "false",
    "(X p)",
    "(X (X q))",
    "(F p)",
    "(U p q)",
    "(M p q)",
    "(F (& p (F q)))",
    "(& (F p) (F q))",
    "(| (F p) (F q))",
    "(& (F p) (F (! p)))",
    "(| (F p) (F (! p)))",
    "(| (X p) (X (! p)))",
    "(U p (& q (X (U r p))))",
    "(F (& p (X (& q (X (F r))))))",
    "(! (G (! p)))",
    "(! (R p q))",
    "(! (W p q))",
    "(! (-> (F p) (G q)))",
    "(& p (| (X (& r (X p))) (X (& (! q) (X (& r (X p)))))))",
    "(U (! q) (& p (! q)))",
    "(F (U p (X q)))",
    "(X (F (M p q)))",
    "(& (U p q) (U q r))",
    "(| (U p q) (F (& r (X r))))",
    "(F (& p (X (! p))))",
    "(U (| p q) (& r (X (! r))))",
    "(& (X (F p)) (F (& q (X r))))",
    "(M (F p) q)",
    "(U p (U q r))",
    "(F (F (F p)))",
    "(U p (F q))",
    "(& (F p) (! (X (& p q))))",
    "(X (G true))",
    "(| (G p) true)",
    "(! (G (X p)))",
    "(F (& (X p) (X (! p))))",
    "(<-> p (X q))",
];

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn random_formula(rng: &mut Rng, depth: u32, props: &[&str]) -> String {
    if depth == 0 || rng.below(5) == 0 {
        let p = props[rng.below(props.len() as u64) as usize];
        return match rng.below(6) {
            0 => format!("(! {p})"),
            1 if depth > 0 => "true".to_string(),
            _ => p.to_string(),
        };
    }
    let d = depth - 1;
    let un = ["X", "F", "!", "G"];
    let bin = ["&", "|", "U", "M", "->", "R", "W", "<->"];
    // Mostly co-safe operators; the others exercise the NNF (and are often rejected).
    let k = rng.below(20);
    if k < 7 {
        let op = un[if k < 3 {
            0
        } else if k < 6 {
            1
        } else {
            2 + rng.below(2) as usize
        }];
        format!("({op} {})", random_formula(rng, d, props))
    } else {
        let op = bin[if k < 17 {
            (k - 7) as usize % 4
        } else {
            4 + rng.below(4) as usize
        }];
        format!(
            "({op} {} {})",
            random_formula(rng, d, props),
            random_formula(rng, d, props)
        )
    }
}

/// The corpus plus random formulas that are co-safe, at least `total` in all.
fn formulas(total: usize) -> Vec<String> {
    let mut out: Vec<String> = CORPUS.iter().map(|s| s.to_string()).collect();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut seen: HashSet<String> = out.iter().cloned().collect();
    while out.len() < total {
        let f = random_formula(&mut rng, 4, &["a", "b", "c"]);
        if seen.insert(f.clone()) && ltl::translate(&sx(&f)).is_ok() {
            out.push(f);
        }
    }
    out
}

/// The number of states of the subset construction of the NFA (no merging at all).
fn subset_states(nfa: &Automaton, letters: u64) -> usize {
    let init: BTreeSet<usize> = nfa.initial.iter().copied().collect();
    let mut seen = HashSet::new();
    seen.insert(init.clone());
    let mut queue = VecDeque::from([init]);
    while let Some(s) = queue.pop_front() {
        for l in 0..letters {
            let t: BTreeSet<usize> = s.iter().flat_map(|&q| nfa.successors(q, l)).collect();
            if seen.insert(t.clone()) {
                queue.push_back(t);
            }
        }
    }
    seen.len()
}

/// Does every extension of `w` by `depth` letters have an informative prefix? (Informative
/// words are closed under extension, so testing the extended word itself suffices.)
fn all_extensions_informative(
    f: &Ltl,
    props: &[String],
    w: &mut Vec<Letter>,
    letters: u64,
    depth: usize,
) -> bool {
    if informative(f, props, w, 0) {
        return true;
    }
    if depth == 0 {
        return false;
    }
    for l in 0..letters {
        w.push(l);
        let ok = all_extensions_informative(f, props, w, letters, depth - 1);
        w.pop();
        if !ok {
            return false;
        }
    }
    true
}

/// Does the DFA accept some prefix of `u v^ω`? (Accepting states are absorbing, and after
/// `|u| + |v| (n + 1)` letters the run has cycled.)
fn dfa_accepts_lasso(dfa: &Automaton, u: &[Letter], v: &[Letter]) -> bool {
    let mut q = dfa.initial[0];
    if dfa.states[q].accepting {
        return true;
    }
    let steps = u.len() + v.len() * (dfa.states.len() + 1);
    for t in 0..steps {
        let l = if t < u.len() {
            u[t]
        } else {
            v[(t - u.len()) % v.len()]
        };
        q = dfa.dfa_step(q, l);
        if dfa.states[q].accepting {
            return true;
        }
    }
    false
}

/// Checks, without the minimiser, that a DFA is deterministic, complete, has every state
/// reachable, and every pair of states distinguished by some word; and that `sink` marks
/// exactly the states that cannot reach acceptance. Returns the problems found.
fn check_minimal(dfa: &Automaton) -> Vec<String> {
    let mut errs = Vec::new();
    let n = dfa.states.len();
    let letters: u64 = 1 << dfa.propositions.len();
    let mut delta = vec![vec![0usize; letters as usize]; n];
    for (q, row) in delta.iter_mut().enumerate() {
        for l in 0..letters {
            let s = dfa.successors(q, l);
            if s.len() != 1 {
                errs.push(format!("state {q} letter {l}: {} successors", s.len()));
                return errs;
            }
            row[l as usize] = s[0];
        }
    }
    let mut reach = vec![false; n];
    reach[dfa.initial[0]] = true;
    let mut queue = VecDeque::from([dfa.initial[0]]);
    while let Some(q) = queue.pop_front() {
        for &t in &delta[q] {
            if !reach[t] {
                reach[t] = true;
                queue.push_back(t);
            }
        }
    }
    if let Some(q) = reach.iter().position(|r| !r) {
        errs.push(format!("state {q} unreachable"));
    }
    // Distinguishable pairs: backward BFS on the pair graph from pairs that differ in
    // acceptance.
    let mut pred: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n * n];
    for p in 0..n {
        for q in 0..n {
            for l in 0..letters as usize {
                pred[delta[p][l] * n + delta[q][l]].push((p, q));
            }
        }
    }
    let mut dist = vec![false; n * n];
    let mut queue = VecDeque::new();
    for p in 0..n {
        for q in 0..n {
            if dfa.states[p].accepting != dfa.states[q].accepting {
                dist[p * n + q] = true;
                queue.push_back((p, q));
            }
        }
    }
    while let Some((p, q)) = queue.pop_front() {
        for &(a, b) in &pred[p * n + q] {
            if !dist[a * n + b] {
                dist[a * n + b] = true;
                queue.push_back((a, b));
            }
        }
    }
    for p in 0..n {
        for q in p + 1..n {
            if !dist[p * n + q] {
                errs.push(format!("states {p} and {q} are equivalent"));
            }
        }
    }
    // Sinks: no accepting state reachable.
    for q in 0..n {
        let mut seen = vec![false; n];
        seen[q] = true;
        let mut st = vec![q];
        let mut found = false;
        while let Some(r) = st.pop() {
            found |= dfa.states[r].accepting;
            for &t in &delta[r] {
                if !seen[t] {
                    seen[t] = true;
                    st.push(t);
                }
            }
        }
        if dfa.states[q].sink == found {
            errs.push(format!("state {q}: sink flag {} wrong", dfa.states[q].sink));
        }
    }
    errs
}

#[test]
fn brute_force_against_the_semantics() {
    let fs = formulas(120);
    let (mut nfa_words, mut dfa_words, mut lasso_words) = (0usize, 0usize, 0usize);
    let mut mismatches = Vec::new();
    for src in &fs {
        let f = sx(src);
        let t = ltl::translate(&f).unwrap_or_else(|e| panic!("{src}: {e}"));
        let props = &t.dfa.propositions;
        assert!(props.len() <= 3, "{src}");
        let letters: u64 = 1 << props.len();
        // NFA = informative prefixes of the (simplified) NNF, every word up to length 5.
        for len in 0..=5 {
            for w in words(letters, len) {
                nfa_words += 1;
                if t.nfa.accepts(&w) != informative(&t.nnf, props, &w, 0) {
                    mismatches.push(format!("NFA {src} on {w:?}"));
                }
            }
        }
        // DFA = good prefixes = every extension by N letters is informative.
        let n = subset_states(&t.nfa, letters);
        for len in 0..=3 {
            for mut w in words(letters, len) {
                dfa_words += 1;
                let good = all_extensions_informative(&t.nnf, props, &mut w, letters, n);
                if t.dfa.accepts(&w) != good {
                    mismatches.push(format!("DFA {src} on {w:?} (N = {n})"));
                }
            }
        }
        // The DFA against full LTL of the formula as written, on lassos u v^ω.
        for ul in 0..=2 {
            for vl in 1..=2 {
                for u in words(letters, ul) {
                    for v in words(letters, vl) {
                        lasso_words += 1;
                        if dfa_accepts_lasso(&t.dfa, &u, &v) != lasso(&f, props, &u, &v)[0] {
                            mismatches.push(format!("lasso {src} on {u:?} ({v:?})^ω"));
                        }
                    }
                }
            }
        }
        let m = check_minimal(&t.dfa);
        if !m.is_empty() {
            mismatches.push(format!("minimality {src}: {m:?}"));
        }
    }
    println!(
        "{} formulas: {nfa_words} NFA words (length <= 5), {dfa_words} DFA words (length <= 3, \
         all extensions), {lasso_words} lasso words; {} mismatches",
        fs.len(),
        mismatches.len()
    );
    assert!(
        mismatches.is_empty(),
        "{:#?}",
        &mismatches[..mismatches.len().min(20)]
    );
}
