//! The symbolic-letter constructions of `pwac::ltl` against the explicit ones they replaced
//! (`pwac::ltl::reference`, a transition table over all `2^n` letters) and against the
//! independent evaluators, with many propositions: random formulas over 6–10 propositions
//! must give identical automata (states, guards, numbering) and agree with the semantics on
//! random words; formulas over 16–64 propositions, out of the explicit construction's reach,
//! are checked against the evaluators and known state counts; and the size limits give
//! their diagnostic instead of exhausting the machine.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::ltl_support;

use ltl_support::{check_minimal, dfa_accepts_lasso, informative, lasso, random_formula, sx, Rng};
use pwac::ltl::{self, BinOp, Letter, Ltl, LtlError, LtlKind, Translation, UnOp};
use std::collections::HashSet;

fn names(k: usize) -> Vec<String> {
    (0..k).map(|i| format!("a{i}")).collect()
}

/// Random co-safe formulas over `k` propositions, each with at least `min_props` of them.
fn random_cosafe(rng: &mut Rng, count: usize, k: usize, depth: u32) -> Vec<String> {
    let props = names(k);
    let refs: Vec<&str> = props.iter().map(String::as_str).collect();
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    let mut tries = 0;
    while out.len() < count {
        tries += 1;
        assert!(tries < 100 * count, "too few co-safe formulas generated");
        let f = random_formula(rng, depth, &refs);
        let own = ltl::propositions(&sx(&f)).len();
        if own >= k.min(6) && seen.insert(f.clone()) && ltl::translate(&sx(&f)).is_ok() {
            out.push(f);
        }
    }
    out
}

/// A random letter over `k` propositions, biased so that each proposition holds with
/// probability 1/2.
fn letter(rng: &mut Rng, k: usize) -> Letter {
    if k == 64 {
        rng.next()
    } else {
        rng.next() & ((1u64 << k) - 1)
    }
}

fn random_word(rng: &mut Rng, k: usize, max_len: u64) -> Vec<Letter> {
    let len = rng.below(max_len + 1) as usize;
    (0..len).map(|_| letter(rng, k)).collect()
}

/// Checks a translation against the evaluators on random words: the NFA against the
/// informative semantics of the NNF, the DFA against full LTL on lassos, and the DFA's
/// determinism and completeness on every letter used. Returns the mismatches.
fn sampled_semantics(
    src: &str,
    f: &Ltl,
    t: &Translation,
    rng: &mut Rng,
    samples: usize,
) -> Vec<String> {
    let props = &t.dfa.propositions;
    let k = props.len();
    let mut bad = Vec::new();
    for _ in 0..samples {
        let w = random_word(rng, k, 6);
        if t.nfa.accepts(&w) != informative(&t.nnf, props, &w, 0) {
            bad.push(format!("NFA {src} on {w:?}"));
        }
        let u = random_word(rng, k, 3);
        let mut v = random_word(rng, k, 2);
        v.push(letter(rng, k));
        for &l in u.iter().chain(&v) {
            for q in 0..t.dfa.states.len() {
                let s = t.dfa.successors(q, l);
                if s.len() != 1 {
                    bad.push(format!(
                        "DFA {src}: state {q} has {} successors on {l}",
                        s.len()
                    ));
                }
            }
        }
        if bad.is_empty() && dfa_accepts_lasso(&t.dfa, &u, &v) != lasso(f, props, &u, &v)[0] {
            bad.push(format!("lasso {src} on {u:?} ({v:?})^ω"));
        }
    }
    bad
}

#[test]
fn same_automata_as_the_explicit_construction() {
    let mut rng = Rng(0x5EED_0F5E_ED0F_0F01);
    let (mut formulas, mut states, mut edges, mut samples) = (0, 0, 0, 0);
    let mut bad = Vec::new();
    for k in 6..=10 {
        for src in random_cosafe(&mut rng, 24, k, 5) {
            let f = sx(&src);
            let sym = ltl::translate(&f).unwrap_or_else(|e| panic!("{src}: {e}"));
            let exp = ltl::reference::translate(&f).unwrap_or_else(|e| panic!("{src}: {e}"));
            if sym.nfa != exp.nfa {
                bad.push(format!("NFA differs: {src}"));
            }
            if sym.dfa != exp.dfa {
                bad.push(format!("DFA differs: {src}"));
            }
            bad.extend(sampled_semantics(&src, &f, &sym, &mut rng, 100));
            // Minimality without either minimiser, over all 2^k letters.
            let m = check_minimal(&sym.dfa);
            if !m.is_empty() {
                bad.push(format!("minimality {src}: {m:?}"));
            }
            formulas += 1;
            states += sym.nfa.states.len() + sym.dfa.states.len();
            edges += sym.nfa.transitions.len() + sym.dfa.transitions.len();
            samples += 100;
        }
    }
    println!(
        "{formulas} formulas over 6-10 propositions: {states} states and {edges} edges equal to \
         the explicit construction's; {samples} random words and lassos; {} mismatches",
        bad.len()
    );
    assert!(bad.is_empty(), "{:#?}", &bad[..bad.len().min(20)]);
}

#[test]
fn same_region_automata_as_the_explicit_construction() {
    let mut rng = Rng(0x0A11_5EED);
    let props = names(10);
    let mut checked = 0;
    for _ in 0..60 {
        let runs: Vec<Vec<String>> = (0..1 + rng.below(4))
            .map(|_| {
                (0..1 + rng.below(4))
                    .map(|_| props[rng.below(10) as usize].clone())
                    .collect()
            })
            .collect();
        let sym = ltl::runs_dfa_with_props(&runs, &props).expect("10 regions");
        let exp = ltl::reference::runs_dfa_with_props(&runs, &props).expect("10 regions");
        assert_eq!(sym, exp, "{runs:?}");
        // And against the definition on random words (each region in a letter with
        // probability 1/2).
        for _ in 0..500 {
            let w = random_word(&mut rng, 10, 5);
            let good = runs.iter().any(|r| {
                r.len() <= w.len()
                    && r.iter().zip(&w).all(|(x, l)| {
                        l >> props.iter().position(|p| p == x).expect("a region") & 1 == 1
                    })
            });
            assert_eq!(sym.accepts(&w), good, "{runs:?} on {w:?}");
            checked += 1;
        }
    }
    println!("60 region automata equal to the explicit construction's; {checked} words");
}

fn prop(i: usize) -> Ltl {
    Ltl::new(LtlKind::Prop(format!("a{i}")))
}

fn un(op: UnOp, a: Ltl) -> Ltl {
    Ltl::new(LtlKind::Unary(op, Box::new(a)))
}

fn bin(op: BinOp, a: Ltl, b: Ltl) -> Ltl {
    Ltl::new(LtlKind::Binary(op, Box::new(a), Box::new(b)))
}

// The families are built as trees: the parser bounds nesting (48 levels) below 64.

/// `F(a0 & F(a1 & … F a{n-1}))`.
fn sequencing(n: usize) -> Ltl {
    let mut f = un(UnOp::Finally, prop(n - 1));
    for i in (0..n - 1).rev() {
        f = un(UnOp::Finally, bin(BinOp::And, prop(i), f));
    }
    f
}

/// `F a0 & … & F a{n-1}`.
fn coverage(n: usize) -> Ltl {
    let mut f = un(UnOp::Finally, prop(n - 1));
    for i in (0..n - 1).rev() {
        f = bin(BinOp::And, un(UnOp::Finally, prop(i)), f);
    }
    f
}

/// `a0 U (a1 U (… U a{n-1}))`.
fn until_chain(n: usize) -> Ltl {
    let mut f = prop(n - 1);
    for i in (0..n - 1).rev() {
        f = bin(BinOp::Until, prop(i), f);
    }
    f
}

/// `F(a0 & … & a{n-1})`.
fn conjunction(n: usize) -> Ltl {
    let mut f = prop(n - 1);
    for i in (0..n - 1).rev() {
        f = bin(BinOp::And, prop(i), f);
    }
    un(UnOp::Finally, f)
}

fn non_sink(f: &Ltl) -> usize {
    let t = ltl::translate(f).unwrap_or_else(|e| panic!("{f}: {e}"));
    t.dfa.states.iter().filter(|s| !s.sink).count()
}

/// State counts of Spot's `ltl2tgba -D` (rejecting sink omitted) beyond the explicit
/// construction's 12 propositions: `F(a0 & F(a1 & …))` has n + 1 states, `a0 U (a1 U …)` n,
/// `F(a0 & … & an)` 2, and `F a0 & … & F an` 2^n (up to 12, where it has 3^12 = 531,441
/// edges).
#[test]
fn sizes_with_many_propositions() {
    let mut rows: Vec<(String, usize, usize)> = Vec::new();
    for n in [13, 16, 32, 64] {
        rows.push((format!("sequencing({n})"), non_sink(&sequencing(n)), n + 1));
        rows.push((format!("until({n})"), non_sink(&until_chain(n)), n));
        rows.push((format!("conjunction({n})"), non_sink(&conjunction(n)), 2));
    }
    for n in 9..=12 {
        let t = ltl::translate(&coverage(n)).expect("co-safe");
        let edges = t.dfa.transitions.len();
        rows.push((format!("coverage({n})"), t.dfa.states.len(), 1 << n));
        rows.push((format!("coverage({n}) edges"), edges, 3usize.pow(n as u32)));
    }
    for (f, got, want) in &rows {
        println!("{got:>7} (want {want:>7})  {f}");
    }
    let bad: Vec<_> = rows.iter().filter(|(_, g, w)| g != w).collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

/// Random formulas over 16, 32 and 64 propositions (too many for the explicit tables)
/// against the evaluators on random words and lassos.
#[test]
fn many_propositions_against_the_semantics() {
    let mut rng = Rng(0x0B16_5EED);
    let mut bad = Vec::new();
    let mut total = 0;
    for k in [16, 32, 64] {
        for src in random_cosafe(&mut rng, 15, k, 6) {
            let f = sx(&src);
            let t = ltl::translate(&f).unwrap_or_else(|e| panic!("{src}: {e}"));
            bad.extend(sampled_semantics(&src, &f, &t, &mut rng, 200));
            total += 1;
        }
    }
    // Structured ones, on words built to satisfy them (random words rarely do).
    for n in [16, 32, 64] {
        let src = sequencing(n);
        let t = ltl::translate(&src).expect("co-safe");
        let k = t.dfa.propositions.len();
        let bit = |i: usize| {
            1u64 << t
                .dfa
                .propositions
                .iter()
                .position(|p| *p == format!("a{i}"))
                .expect("a prop")
        };
        let mut w: Vec<Letter> = (0..n)
            .map(|i| bit(i) | (letter(&mut rng, k) & !bit(n - 1)))
            .collect();
        assert!(t.dfa.accepts(&w), "{src}: the visit in order");
        w.pop();
        assert!(!t.dfa.accepts(&w), "{src}: the last visit missing");
        total += 1;
    }
    println!(
        "{total} formulas over 16-64 propositions; {} mismatches",
        bad.len()
    );
    assert!(bad.is_empty(), "{:#?}", &bad[..bad.len().min(20)]);
}

#[test]
fn size_limits_are_diagnosed() {
    use miette::Diagnostic;
    // 2^20 states: stopped by a limit, quickly and within memory.
    let e = ltl::translate(&coverage(20)).expect_err("too large");
    assert!(matches!(e, LtlError::AutomatonTooLarge { .. }), "{e:?}");
    assert_eq!(
        e.code().map(|c| c.to_string()).as_deref(),
        Some("pwac::ltl::automaton_too_large")
    );
    assert!(e.help().is_some());
    // 65 propositions: beyond a letter.
    let e = ltl::translate(&sequencing(ltl::MAX_PROPOSITIONS + 1)).expect_err("65");
    assert!(
        matches!(
            e,
            LtlError::TooManyPropositions {
                count: 65,
                max: 64,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.code().map(|c| c.to_string()).as_deref(),
        Some("pwac::ltl::too_many_propositions")
    );
    // The same through a region automaton.
    let runs = vec![(0..65).map(|i| format!("r{i}")).collect::<Vec<_>>()];
    assert!(matches!(
        ltl::runs_dfa(&runs),
        Err(LtlError::TooManyPropositions { count: 65, .. })
    ));
}

fn pwac_ltl(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("ltl")
        .args(args)
        .output()
        .expect("the pwac binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `pwac ltl` with 40 propositions prints the automaton; past the limits it exits 1 with the
/// coded diagnostic.
#[test]
fn cli_with_many_propositions() {
    let (code, out, err) = pwac_ltl(&[&sequencing(40).to_string(), "--emit", "hoa"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert!(out.contains("States: 41\n"), "{out}");
    assert!(out.contains("AP: 40 "), "{out}");
    let flat = |n: usize| {
        (0..n)
            .map(|i| format!("F a{i}"))
            .collect::<Vec<_>>()
            .join(" & ")
    };
    let (code, out, err) = pwac_ltl(&[&flat(20)]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("pwac::ltl::automaton_too_large"), "{err}");
    let (code, out, err) = pwac_ltl(&[&flat(70)]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("pwac::ltl::too_many_propositions"), "{err}");
    assert!(err.contains("more than the 64 supported"), "{err}");
}
