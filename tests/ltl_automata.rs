//! The automata of `pwac::ltl` against independent computation: brute force over all short
//! words (NFA vs a recursive evaluator of the informative semantics; DFA vs "every extension
//! is informative" and vs full LTL on lasso words), minimality checked without the
//! minimiser, golden state counts (Spot's `ltl2tgba -D`, sink excluded), the co-safety
//! diagnostics, and region automata.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::ltl_support;

use ltl_support::{
    check_minimal, dfa_accepts_lasso, informative, lasso, random_formula, sx, words, Rng,
};
use pwac::ltl::{self, Automaton, Letter, Ltl, LtlError};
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

fn parse(src: &str) -> Ltl {
    pwac::sema::parse_ltl(src).unwrap_or_else(|e| panic!("{src}: {e:?}"))
}

/// DFA states without the rejecting sink (what Spot's `ltl2tgba -D` prints).
fn spot_count(src: &str) -> usize {
    let t = ltl::translate(&parse(src)).unwrap_or_else(|e| panic!("{src}: {e}"));
    let sinks = t.dfa.states.iter().filter(|s| s.sink).count();
    assert!(sinks <= 1, "{src}: {sinks} sinks in a minimal DFA");
    let m = check_minimal(&t.dfa);
    assert!(m.is_empty(), "{src}: {m:?}");
    t.dfa.states.len() - sinks
}

fn sequencing(n: usize) -> String {
    let mut f = format!("F p{n}");
    for i in (1..n).rev() {
        f = format!("F(p{i} & {f})");
    }
    f
}

fn coverage(n: usize) -> String {
    (1..=n)
        .map(|i| format!("F p{i}"))
        .collect::<Vec<_>>()
        .join(" & ")
}

fn until_chain(n: usize) -> String {
    let mut f = format!("p{n}");
    for i in (1..n).rev() {
        f = format!("p{i} U ({f})");
    }
    f
}

#[test]
fn golden_sizes_match_spot() {
    // Spot's `ltl2tgba -D` state counts (the rejecting sink omitted), from the issue.
    let table: &[(&str, usize)] = &[
        ("F p", 2),
        ("p0 U p1", 2),
        ("F(p1 & F p0)", 3),
        ("p0 U (p1 & X(p2 U p3))", 4),
        ("F(p0 & X(p1 & X(F p2)))", 4),
        ("F p0 & F !p0", 4),
    ];
    let mut rows = Vec::new();
    for &(f, want) in table {
        rows.push((f.to_string(), spot_count(f), want));
    }
    for n in 1..=6 {
        rows.push((sequencing(n), spot_count(&sequencing(n)), n + 1));
        rows.push((coverage(n), spot_count(&coverage(n)), 1 << n));
        // `p1` alone (n = 1) needs an accepting state besides the initial one.
        rows.push((until_chain(n), spot_count(&until_chain(n)), n.max(2)));
    }
    // n = 7, 8: counts only (the pair-graph check of 256 states is too slow for a test).
    for n in 7..=8 {
        for (f, want) in [
            (sequencing(n), n + 1),
            (coverage(n), 1 << n),
            (until_chain(n), n),
        ] {
            let t = ltl::translate(&parse(&f)).expect("co-safe");
            let got = t.dfa.states.iter().filter(|s| !s.sink).count();
            rows.push((f, got, want));
        }
    }
    for (f, got, want) in &rows {
        println!("{got:>4} (Spot {want:>4})  {f}");
    }
    let bad: Vec<_> = rows.iter().filter(|(_, g, w)| g != w).collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn good_prefixes_that_are_not_informative() {
    // The empty word is good for valid formulas even when no informative prefix is empty.
    for f in ["F p | F !p", "X p | X !p", "(p U q) | F !q"] {
        let t = ltl::translate(&parse(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(t.dfa.states.len(), 1, "{f}");
        assert!(t.dfa.accepts(&[]), "{f}");
        assert!(!t.nfa.accepts(&[]), "{f}");
    }
}

fn not_cosafe(src: &str) -> (String, (usize, usize), usize) {
    match ltl::translate(&parse(src)) {
        Err(LtlError::NotCoSafe {
            what, span, others, ..
        }) => (what, (span.offset(), span.len()), others.len()),
        other => panic!("{src}: expected not_cosafe, got {other:?}"),
    }
}

#[test]
fn cosafety_check_points_at_the_operator() {
    assert_eq!(not_cosafe("G p"), ("`G`".into(), (0, 1), 0));
    assert_eq!(not_cosafe("q & G p"), ("`G`".into(), (4, 1), 0));
    assert_eq!(
        not_cosafe("!(p U q)"),
        ("`U` under `!` (it becomes `R`)".into(), (4, 1), 0)
    );
    assert_eq!(not_cosafe("p W q"), ("`W`".into(), (2, 1), 0));
    assert_eq!(not_cosafe("p R q"), ("`R`".into(), (2, 1), 0));
    assert_eq!(
        not_cosafe("F p -> F q"),
        (
            "`F` under the left side of `->` (it becomes `G`)".into(),
            (0, 1),
            0
        )
    );
    assert_eq!(not_cosafe("G p & F q & G r"), ("`G`".into(), (0, 1), 1));
    // Accepted: dual forms, and constants folded away.
    for (src, nnf) in [
        ("!G !p", "F p"),
        ("!(p R q)", "(!p U !q)"),
        ("!(p W q)", "(!p M !q)"),
        ("G true", "true"),
        ("G p | true", "true"),
        ("p W true", "true"),
        ("F F p", "F p"),
        ("F (p U q)", "F q"),
    ] {
        let t = ltl::translate(&parse(src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        assert_eq!(t.nnf.to_string(), nnf, "{src}");
    }
    use miette::Diagnostic;
    let e = ltl::translate(&parse("G p")).expect_err("G p is not co-safe");
    assert_eq!(
        e.code().map(|c| c.to_string()).as_deref(),
        Some("pwac::ltl::not_cosafe")
    );
    assert!(e.help().is_some());
}

#[test]
fn region_automaton_runs() {
    let runs: Vec<Vec<String>> = [
        &["X1", "X1", "X3", "X1"][..],
        &["X1", "X3", "X1"],
        &["X1", "X4", "X3", "X1"],
    ]
    .iter()
    .map(|r| r.iter().map(|s| s.to_string()).collect())
    .collect();
    let nfa = ltl::from_runs(&runs);
    let dfa = ltl::runs_dfa(&runs).expect("three regions");
    assert_eq!(nfa.propositions, ["X1", "X3", "X4"]);
    assert_eq!(dfa.propositions, nfa.propositions);
    let m = check_minimal(&dfa);
    assert!(m.is_empty(), "{m:?}");
    let bit = |r: &str| 1u64 << nfa.propositions.iter().position(|p| p == r).unwrap();
    let mut checked = 0;
    for len in 0..=5 {
        for w in words(8, len) {
            let good = runs
                .iter()
                .any(|r| r.len() <= w.len() && r.iter().zip(&w).all(|(x, l)| l & bit(x) != 0));
            assert_eq!(nfa.accepts(&w), good, "NFA on {w:?}");
            assert_eq!(dfa.accepts(&w), good, "DFA on {w:?}");
            checked += 1;
        }
    }
    println!("runs: {checked} words, {} DFA states", dfa.states.len());
    // Degenerate cases: no run accepts nothing; an empty run accepts everything.
    let none = ltl::runs_dfa(&[]).expect("no regions");
    assert!(!none.accepts(&[]) && none.states.len() == 1 && none.states[0].sink);
    let all = ltl::runs_dfa(&[Vec::new()]).expect("no regions");
    assert!(all.accepts(&[]) && all.states.len() == 1);
}

#[test]
fn translation_over_given_propositions() {
    let f = parse("p U (q & X p)");
    let own = ltl::translate(&f).expect("co-safe");
    let props: Vec<String> = ["z", "q", "y", "p"].iter().map(|s| s.to_string()).collect();
    let t = ltl::translate_with_props(&f, &props).expect("p and q are given");
    assert_eq!(t.dfa.propositions, props);
    assert_eq!(t.dfa.states.len(), own.dfa.states.len());
    // Own letters use bit 0 = p, bit 1 = q; the given list has p at 3 and q at 1.
    for len in 0..=4 {
        for w in words(16, len) {
            let own_w: Vec<Letter> = w.iter().map(|l| (l >> 3 & 1) | (l & 2)).collect();
            assert_eq!(t.dfa.accepts(&w), own.dfa.accepts(&own_w), "{w:?}");
            assert_eq!(t.nfa.accepts(&w), own.nfa.accepts(&own_w), "{w:?}");
            let mut q = 0;
            for &l in &w {
                q = t.dfa.dfa_step(q, l);
            }
            assert_eq!(t.dfa.states[q].accepting, t.dfa.accepts(&w));
        }
    }
    match ltl::translate_with_props(&f, &props[..2]) {
        Err(LtlError::UnknownProposition { name, span }) => {
            assert_eq!(name, "p");
            assert_eq!(span.offset(), 0);
        }
        other => panic!("expected unknown_proposition, got {other:?}"),
    }
}

#[test]
fn propositions_beyond_a_letter_are_an_error() {
    let props: Vec<String> = (0..70).map(|i| format!("r{i}")).collect();
    let ok = ltl::translate_with_props(&parse("F r63"), &props).expect("bit 63 exists");
    assert!(ok.dfa.accepts(&[1 << 63]));
    assert!(matches!(
        ltl::translate_with_props(&parse("F r64"), &props),
        Err(LtlError::PropositionOutOfRange { index: 64, .. })
    ));
}

#[test]
fn too_many_propositions_is_an_error() {
    let f = parse(&coverage(ltl::MAX_PROPOSITIONS + 1));
    assert!(matches!(
        ltl::translate(&f),
        Err(LtlError::TooManyPropositions { .. })
    ));
}
