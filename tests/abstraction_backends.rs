//! The exact planar fast path against the engine backend: both backends build the paper's
//! A_0..A_2 and must agree cell for cell (set equality decided by the engine), transition for
//! transition, and input set for input set.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::paper_support;

use pwac::abstraction::{build_with, Abstraction, BackendChoice, BuildOptions};

fn matching(a: &Abstraction, b: &Abstraction) -> Vec<usize> {
    assert_eq!(a.cells.len(), b.cells.len());
    a.cells
        .iter()
        .map(|c| {
            let m: Vec<usize> = b
                .cells
                .iter()
                .filter(|d| c.poly.set_eq(&d.poly).expect("set_eq"))
                .map(|d| d.id)
                .collect();
            assert_eq!(m.len(), 1, "cell {} matches {:?}", c.id, m);
            m[0]
        })
        .collect()
}

#[test]
fn planar_and_engine_agree_up_to_order_3() {
    let sys = paper_support::pola2013();
    for order in 0..=3 {
        let fast =
            build_with(&sys, &BuildOptions::order(order), BackendChoice::Auto).expect("planar");
        let slow =
            build_with(&sys, &BuildOptions::order(order), BackendChoice::Engine).expect("engine");
        assert_eq!(fast.remainder, slow.remainder);
        let map = matching(&fast, &slow);
        for (c, &d) in fast.cells.iter().zip(&map) {
            let e = &slow.cells[d];
            assert_eq!((c.mode, &c.labels), (e.mode, &e.labels));
            assert!((c.volume - e.volume).abs() < 1e-9);
            assert_eq!(c.exits.len(), e.exits.len());
        }
        let mut got: Vec<(usize, usize)> = fast
            .transitions
            .iter()
            .map(|t| (map[t.from], map[t.to]))
            .collect();
        got.sort();
        let want: Vec<(usize, usize)> = slow.transitions.iter().map(|t| (t.from, t.to)).collect();
        assert_eq!(got, want, "order {order}");
        for t in &fast.transitions {
            let s = slow
                .transitions
                .iter()
                .find(|s| (s.from, s.to) == (map[t.from], map[t.to]))
                .expect("same edge");
            assert!(
                t.inputs.set_eq(&s.inputs).expect("set_eq"),
                "order {order} input set {}→{}: {:?} vs {:?} (cell {:?} → {:?})",
                t.from,
                t.to,
                t.inputs,
                s.inputs,
                fast.cells[t.from].poly,
                fast.cells[t.to].poly
            );
        }
        for (f, s) in fast.orders.iter().zip(&slow.orders) {
            assert_eq!((f.states, f.transitions), (s.states, s.transitions));
            assert!((f.granularity - s.granularity).abs() < 1e-9);
            assert!((f.granularity_euclid - s.granularity_euclid).abs() < 1e-9);
        }
    }
}
