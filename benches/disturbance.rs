//! The price of a disturbance: TuLiP's robot (`examples/tulip_pwa_robot.pwa`) at the file's
//! settings (order 1, contract(lambda = 0.3), a 4-per-axis input grid, spec `park`), with its
//! disturbance (`E = I`, `W = 0.05 [-1, 1]^2`) and without it, in the same run: the
//! abstraction, and the synthesis (grid classes and the game). Not run by the tests:
//! `cargo bench --bench disturbance`.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pwac::abstraction::{build, BuildOptions, OrderTarget};
use pwac::model::System;
use pwac::synthesis::{classes::ClassChoice, game};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let path = format!(
        "{}/examples/tulip_pwa_robot.pwa",
        env!("CARGO_MANIFEST_DIR")
    );
    let src = std::fs::read_to_string(&path).expect("the example exists");
    let Ok(prog) = pwac::lower::compile_str("tulip_pwa_robot.pwa", &src) else {
        panic!("the example compiles")
    };
    let disturbed = prog.systems[0].clone();
    assert!(disturbed.disturbance.is_some(), "the example is disturbed");
    let mut undisturbed = disturbed.clone();
    undisturbed.disturbance = None;
    let spec = prog.specs.iter().find(|s| s.name == "park").expect("park");
    let order = disturbed.abstraction.order.expect("the file's order");
    let k = disturbed.controller.inputs_grid.expect("the file's grid");
    let opts = BuildOptions {
        target: OrderTarget::Order(order),
        split: disturbed.abstraction.split,
        ..BuildOptions::order(order)
    };
    let mut g = c.benchmark_group("disturbance_tulip");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(5));
    let cases: [(&str, &System); 2] = [("undisturbed", &undisturbed), ("disturbed", &disturbed)];
    for (name, sys) in cases {
        let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
        let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
        let abs = build(sys, &opts).expect("abstraction");
        g.bench_with_input(BenchmarkId::new("abstraction", name), sys, |b, sys| {
            b.iter(|| build(sys, &opts).expect("abstraction"))
        });
        g.bench_with_input(BenchmarkId::new("synthesis_grid", name), &abs, |b, abs| {
            b.iter(|| game::synthesize(sys, abs, &dfa, "park", ClassChoice::Grid(k)).expect("game"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
