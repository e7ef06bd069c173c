//! The paper's approximate simulation relation, checked by sampling (docs/semantics.md, "How the claims are tested"), and the
//! theorem checks of Section 6, on every example and every `tests/ok` file.
//!
//! For each system and each order 0..=3 (0..=1 above 3-D; orders with more than [`MAX_CELLS`] cells or
//! [`MAX_TRANSITIONS`] transitions are skipped and reported), [`SAMPLES`] pairs `(x, u)` are drawn uniformly from `X × U` with a
//! fixed-seed xorshift. For every cell containing `x`, with `x' = A x + B u + f` of the cell's
//! mode: if `x'` is in X there must be a transition to a cell containing `x'` (or to the
//! remainder) whose input set contains `u`; if `x'` is outside X, `u` must lie in one of the
//! cell's exits. Theorem checks: every cell lies in its mode's domain, the cells cover X up to
//! the remainder (exact union volume), and `Gran(A_{M+1}) <= lambda Gran(A_M)` in the split's
//! norm under `contract`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::abstraction::{build, Abstraction, BuildOptions, OrderTarget};
use pwac::model::System;
use pwac::polytope::{union_volume, Norm, Polytope, SplitPolicy};
use std::path::PathBuf;

/// Pairs `(x, u)` sampled per system and order.
const SAMPLES: usize = 10_000;
/// Orders with more cells than this are not sampled (they are reported as skipped).
const MAX_CELLS: usize = 6_000;
/// Orders with more transitions than this are not sampled either (the build stops early).
const MAX_TRANSITIONS: usize = 1_000_000;
/// Orders with a remainder and more cells than this skip the (slow) union-volume check.
const MAX_UNION_CELLS: usize = 400;

use crate::sampling_support;
use sampling_support::check_relation;

fn files() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["examples", "tests/ok"] {
        let mut fs: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .expect("the folder exists")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "pwa"))
            .collect();
        fs.sort();
        out.extend(fs);
    }
    out
}

fn check_theorems(sys: &System, a: &Abstraction, split: &SplitPolicy) {
    for c in &a.cells {
        assert!(
            sys.modes[c.mode]
                .domain
                .contains(&c.poly)
                .expect("contains"),
            "{}: cell {} is not inside the domain of its mode",
            sys.name,
            c.id
        );
    }
    if sys.x.dim() <= 3 && (a.remainder.is_none() || a.cells.len() <= MAX_UNION_CELLS) {
        let polys: Vec<Polytope> = a.cells.iter().map(|c| c.poly.clone()).collect();
        let u = union_volume(&polys).expect("union volume");
        let v = sys.x.volume().expect("volume");
        if a.remainder.is_none() {
            assert!(
                (u - v).abs() <= 1e-6 * v,
                "{}: cells cover {u} of {v}",
                sys.name
            );
        } else {
            // The remainder state exists exactly when X \ ∪X_M has positive volume.
            assert!(
                v - u > 1e-9 * v,
                "{}: a remainder, but the cells cover {u} of {v}",
                sys.name
            );
        }
    }
    if let SplitPolicy::Contract { lambda, norm } = split {
        for w in a.orders.windows(2) {
            let (g0, g1) = match norm {
                Norm::Inf => (w[0].granularity, w[1].granularity),
                Norm::Euclid => (w[0].granularity_euclid, w[1].granularity_euclid),
            };
            assert!(
                g1 <= lambda * g0 + 1e-9,
                "{}: Gran {g1} > {lambda} * {g0}",
                sys.name
            );
        }
    }
}

#[test]
fn sampled_simulation_relation_and_theorems() {
    let (mut pairs, mut checks, mut misses) = (0usize, 0usize, 0usize);
    let mut skipped = Vec::new();
    for path in files() {
        let (prog, _) = pwac::lower::compile_file(&path).expect("the file compiles");
        for sys in &prog.systems {
            // Above 3-D, orders 0 and 1: order 2 of a 4-D example (mpt_pwa4d, 117,070
            // transitions) was half of this test's CPU time, and the n-D corpus
            // (`geometry_corpus_nd::exhaustive_order_2_pairs_agree_with_the_independent_check`)
            // checks every order-2 pair of 3-D to 5-D systems against an independent LP.
            let last = if sys.x.dim() > 3 { 1 } else { 3 };
            for order in 0..=last {
                let opts = BuildOptions {
                    target: OrderTarget::Order(order),
                    split: sys.abstraction.split,
                    max_states: MAX_CELLS,
                    max_transitions: MAX_TRANSITIONS,
                    max_memory: pwac::resources::default_max_memory(),
                    progress: None,
                    order_done: None,
                };
                let t = std::time::Instant::now();
                let a = match build(sys, &opts) {
                    Ok(a) => a,
                    Err(_) => {
                        skipped.push(format!("{}@{order}", sys.name));
                        break;
                    }
                };
                check_theorems(sys, &a, &sys.abstraction.split);
                let (p, c, m) =
                    check_relation(sys, &a, 0x9E37_79B9_7F4A_7C15 ^ order as u64, SAMPLES);
                eprintln!(
                    "{} order {order}: {} cells, {} transitions, {p} pairs, {c} cell checks, \
                     {m} misses, {:.2} s",
                    sys.name,
                    a.cells.len(),
                    a.transitions.len(),
                    t.elapsed().as_secs_f64()
                );
                pairs += p;
                checks += c;
                misses += m;
                // The next order of a system this dense is beyond the bounds (and the
                // test's time budget): report it rather than build it.
                if order < 3 && a.transitions.len() > 100_000 {
                    skipped.push(format!("{}@{}..", sys.name, order + 1));
                    break;
                }
            }
        }
    }
    eprintln!("total: {pairs} pairs, {checks} cell checks, {misses} misses; skipped {skipped:?}");
    assert_eq!(misses, 0);
}
