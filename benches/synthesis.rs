//! Synthesis time on the paper's example, beside the abstraction time, at orders 1..=5:
//! K_M (`paper`, spec `paper_q`) and the game (`tour`, label components and K×K input grids,
//! K = 1, 2, 4); and TuLiP's robot at order 2 (`park_then_home`, label components). The
//! abstraction is built once per order outside the timed closures.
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
use pwac::model::SpecBody;
use pwac::synthesis::{classes::ClassChoice, game, paper, Overlap};
use std::time::Duration;

/// An example of `examples/`, lowered.
fn example(file: &str) -> pwac::model::Program {
    let path = format!("{}/examples/{file}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).expect("the example exists");
    let Ok(prog) = pwac::lower::compile_str(file, &src) else {
        panic!("{file} compiles")
    };
    prog
}

fn bench(c: &mut Criterion) {
    let prog = example("pola2013.pwa");
    let sys = &prog.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let tour = prog.specs.iter().find(|s| s.name == "tour").expect("tour");
    let dfa = pwac::synthesis::spec_dfa(&tour.body, &props).expect("DFA");
    let runs = match &prog
        .specs
        .iter()
        .find(|s| s.name == "paper_q")
        .expect("paper_q")
        .body
    {
        SpecBody::Runs(r) => r.clone(),
        SpecBody::Ltl(_) => panic!("paper_q is a runs spec"),
    };
    let mut g = c.benchmark_group("synthesis_pola2013");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    for m in 1..=5usize {
        let abs = build(sys, &BuildOptions::order(m)).expect("abstraction");
        g.bench_with_input(BenchmarkId::new("abstraction", m), &m, |b, &m| {
            b.iter(|| build(sys, &BuildOptions::order(m)).expect("abstraction"))
        });
        g.bench_with_input(BenchmarkId::new("paper", m), &abs, |b, abs| {
            b.iter(|| paper::synthesize(sys, abs, &runs, "paper_q", Overlap::FullDim).expect("K_M"))
        });
        g.bench_with_input(BenchmarkId::new("game_components", m), &abs, |b, abs| {
            b.iter(|| {
                game::synthesize(
                    sys,
                    abs,
                    &dfa,
                    "tour",
                    ClassChoice::Components(Overlap::FullDim),
                )
                .expect("game")
            })
        });
        for k in [1usize, 2, 4] {
            g.bench_with_input(
                BenchmarkId::new(format!("game_grid{k}"), m),
                &abs,
                |b, abs| {
                    b.iter(|| {
                        game::synthesize(sys, abs, &dfa, "tour", ClassChoice::Grid(k))
                            .expect("game")
                    })
                },
            );
        }
    }
    g.finish();
}

/// TuLiP's robot at order 2: 1,122 cells with about 430 transitions each, where the label
/// graphs are big (the all-pairs component search was quadratic in them).
fn tulip(c: &mut Criterion) {
    let prog = example("tulip_pwa_robot.pwa");
    // Without TuLiP's disturbance, as this bench has always measured (`benches/disturbance.rs`
    // compares the two).
    let mut undisturbed = prog.systems[0].clone();
    undisturbed.disturbance = None;
    let sys = &undisturbed;
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let spec = prog
        .specs
        .iter()
        .find(|s| s.name == "park_then_home")
        .expect("park_then_home");
    let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
    let mut g = c.benchmark_group("synthesis_tulip");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(5));
    // The default split, contract(0.8, euclid), not the file's lambda = 0.3: at 0.8, A_2 is
    // the dense case (1,122 states, 487k transitions) whose label components were slow.
    let m = 2usize;
    let abs = build(sys, &BuildOptions::order(m)).expect("abstraction");
    g.bench_with_input(BenchmarkId::new("abstraction", m), &m, |b, &m| {
        b.iter(|| build(sys, &BuildOptions::order(m)).expect("abstraction"))
    });
    g.bench_with_input(BenchmarkId::new("game_components", m), &abs, |b, abs| {
        b.iter(|| {
            game::synthesize(
                sys,
                abs,
                &dfa,
                "park_then_home",
                ClassChoice::Components(Overlap::FullDim),
            )
            .expect("game")
        })
    });
    g.finish();
}

criterion_group!(benches, bench, tulip);
criterion_main!(benches);
