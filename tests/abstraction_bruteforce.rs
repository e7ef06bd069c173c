//! The transition relation against brute force: every ordered pair of cells tested with the
//! polytope library alone — the exact `Y_j ∩ Pre_i(Y_k)` by the engine's projection, and the
//! one-LP lifted test (is `{(x, u) : x ∈ Y_j, u ∈ U, A x + B u + f ∈ Y_k}` full-dimensional?),
//! which is only sufficient — with no index, no pruning and none of the abstraction's
//! geometry, on the paper's example at orders 1..=3 and on files with exits and a remainder.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::paper_support;

use pwac::abstraction::{build, Abstraction, BuildOptions, OrderTarget};
use pwac::model::System;
use pwac::polytope::{lifted_transition_full_dim, Polytope};

/// Every pair by the engine: the exact `Y_j ∩ Pre_i(Y_k)` (`pre_with_input`, `intersect`,
/// `is_full_dim`), and the one-LP lifted test, which must imply it.
fn brute(sys: &System, a: &Abstraction) -> Vec<(usize, usize)> {
    let pres: Vec<Vec<Polytope>> = sys
        .modes
        .iter()
        .map(|m| {
            a.cells
                .iter()
                .map(|d| d.poly.pre_with_input(&m.map, &sys.u).expect("pre"))
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for c in &a.cells {
        let m = &sys.modes[c.mode];
        for d in &a.cells {
            let exact = c
                .poly
                .intersect(&pres[c.mode][d.id])
                .expect("meet")
                .is_full_dim()
                .expect("full dim");
            let lifted = lifted_transition_full_dim(&c.poly, &m.map, &sys.u, &d.poly).expect("lp");
            assert!(
                !lifted || exact,
                "{}: lifted {}→{} without the exact pair",
                sys.name,
                c.id,
                d.id
            );
            if exact {
                out.push((c.id, d.id));
            }
        }
    }
    out
}

/// Asserts equality, showing only the difference.
fn same(got: Vec<(usize, usize)>, want: Vec<(usize, usize)>, what: &str) {
    let extra: Vec<_> = got.iter().filter(|e| !want.contains(e)).collect();
    let missing: Vec<_> = want.iter().filter(|e| !got.contains(e)).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "{what}: extra {extra:?}, missing {missing:?}"
    );
}

fn ours(a: &Abstraction) -> Vec<(usize, usize)> {
    a.transitions
        .iter()
        .filter(|t| t.to < a.cells.len())
        .map(|t| (t.from, t.to))
        .collect()
}

#[test]
fn paper_example_orders_1_to_3() {
    let sys = paper_support::pola2013();
    for order in 1..=3 {
        let a = build(&sys, &BuildOptions::order(order)).expect("builds");
        same(ours(&a), brute(&sys, &a), &format!("order {order}"));
    }
}

#[test]
fn files_with_exits_and_remainders() {
    for (file, order) in [
        ("tests/ok/general_sets.pwa", 2),
        ("examples/double_integrator.pwa", 1),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let (prog, _) = pwac::lower::compile_file(&path).expect("compiles");
        let sys = &prog.systems[0];
        let opts = BuildOptions {
            target: OrderTarget::Order(order),
            split: sys.abstraction.split,
            ..BuildOptions::order(order)
        };
        let a = build(sys, &opts).expect("builds");
        same(ours(&a), brute(sys, &a), file);
    }
}
