//! Translation + minimisation times of `pwac::ltl::translate` (NNF, informative-prefix NFA,
//! subset construction, good-prefix closure, Moore minimisation, DNF guards) on the
//! sequencing `F(p1 & F(p2 & … F pn))`, coverage `F p1 & … & F pn` and until
//! `p1 U (p2 U (… U pn))` families, n = 1..8; and, in `ltl/large`, the formulas with many
//! propositions: `F p1 & … & F p12` (4,096 states, 531,441 edges; the whole translation and
//! the DFA alone, which is what `pwac ltl` builds), and the sequencing and until families
//! over 16, 32 and 64 propositions. (Coverage over 16 propositions has 3^16 ≈ 43 million
//! edges, beyond `ltl::MAX_AUTOMATON_EDGES`.) Formulas are built in code so that parsing is not
//! measured.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pwac::ltl::{self, BinOp, Ltl, LtlKind, UnOp};
use std::time::Duration;

fn prop(i: usize) -> Ltl {
    Ltl::new(LtlKind::Prop(format!("p{i}")))
}

fn un(op: UnOp, a: Ltl) -> Ltl {
    Ltl::new(LtlKind::Unary(op, Box::new(a)))
}

fn bin(op: BinOp, a: Ltl, b: Ltl) -> Ltl {
    Ltl::new(LtlKind::Binary(op, Box::new(a), Box::new(b)))
}

fn sequencing(n: usize) -> Ltl {
    let mut f = un(UnOp::Finally, prop(n));
    for i in (1..n).rev() {
        f = un(UnOp::Finally, bin(BinOp::And, prop(i), f));
    }
    f
}

fn coverage(n: usize) -> Ltl {
    let mut f = un(UnOp::Finally, prop(n));
    for i in (1..n).rev() {
        f = bin(BinOp::And, un(UnOp::Finally, prop(i)), f);
    }
    f
}

fn until(n: usize) -> Ltl {
    let mut f = prop(n);
    for i in (1..n).rev() {
        f = bin(BinOp::Until, prop(i), f);
    }
    f
}

/// A family of formulas indexed by n.
type Family = fn(usize) -> Ltl;

fn families(c: &mut Criterion) {
    let fams: [(&str, Family); 3] = [
        ("sequencing", sequencing),
        ("coverage", coverage),
        ("until", until),
    ];
    for (name, make) in fams {
        let mut g = c.benchmark_group(format!("ltl/{name}"));
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_secs(1));
        for n in 1..=8 {
            let f = make(n);
            let states = ltl::translate(&f).map(|t| t.dfa.states.len()).unwrap_or(0);
            g.bench_with_input(
                BenchmarkId::new(format!("{states}states"), n),
                &f,
                |b, f| b.iter(|| ltl::translate(f).expect("co-safe")),
            );
        }
        g.finish();
    }
}

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("ltl/large");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    let f = coverage(12);
    let props = ltl::propositions(&f);
    g.bench_function("coverage12/translate", |b| {
        b.iter(|| ltl::translate(&f).expect("co-safe"))
    });
    g.bench_function("coverage12/dfa", |b| {
        b.iter(|| ltl::formula_dfa(&f, &props).expect("co-safe"))
    });
    let fams: [(&str, Family); 2] = [("sequencing", sequencing), ("until", until)];
    for (name, make) in fams {
        for n in [16, 32, 64] {
            let f = make(n);
            g.bench_with_input(
                BenchmarkId::new(format!("{name}/translate"), n),
                &f,
                |b, f| b.iter(|| ltl::translate(f).expect("co-safe")),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, families, large);
criterion_main!(benches);
