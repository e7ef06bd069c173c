//! The automaton and game of `compile` for a spec with many propositions: before (the DFA
//! over all letters, `ltl::spec_dfa`, then `game::synthesize_with`) and after (the DFA over
//! the letters of the cells, `ltl::spec_dfa_over`, then `game::solve`), on
//! `benches/data/grid16.pwa` (16 cells, one per region) with `F a0 & … & F a{k-1}`.
//! At k = 12 the game on the automaton over all letters takes minutes, and at k = 16 that
//! automaton is refused (3^16 edges), so only "after" runs there.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pwac::abstraction::{build, BuildOptions};
use pwac::synthesis::{classes, classes::ClassChoice, game, Overlap};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let path = format!("{}/benches/data/grid16.pwa", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).expect("the model exists");
    let Ok(prog) = pwac::lower::compile_str("grid16.pwa", &src) else {
        panic!("grid16.pwa compiles")
    };
    let sys = &prog.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let abs = build(sys, &BuildOptions::order(0)).expect("abstraction");
    let labels: Vec<Vec<usize>> = abs.cells.iter().map(|c| c.labels.clone()).collect();
    let choice = ClassChoice::Components(Overlap::FullDim);
    let cls = classes::classes(sys, &abs, choice).expect("classes");
    let mut g = c.benchmark_group("compile_letters");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(1));
    for k in [8usize, 10, 12, 16] {
        let spec = prog
            .specs
            .iter()
            .find(|s| s.name == format!("visit{k}"))
            .expect("spec");
        // Over all letters, k = 12 takes minutes per run and k = 16 is refused.
        if k <= 10 {
            g.bench_with_input(BenchmarkId::new("all_letters", k), &k, |b, _| {
                b.iter(|| {
                    let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
                    game::synthesize_with(sys, &abs, &dfa, &spec.name, choice, &cls).expect("game")
                })
            });
        }
        g.bench_with_input(BenchmarkId::new("cell_letters", k), &k, |b, _| {
            b.iter(|| {
                let dfa = pwac::ltl::spec_dfa_over(&spec.body, &props, &labels).expect("DFA");
                game::solve(sys, &abs, &dfa, &spec.name, choice, &cls).expect("game")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
