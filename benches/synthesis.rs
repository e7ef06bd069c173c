//! Synthesis time on the paper's example, beside the abstraction time, at orders 1..=5:
//! K_M (`paper`, spec `paper_q`) and the game (`tour`, label components and a 4×4 input grid).
//! The abstraction is built once per order outside the timed closures.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pwac::abstraction::{build, BuildOptions};
use pwac::model::SpecBody;
use pwac::synthesis::{classes::ClassChoice, game, paper, Overlap};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/pola2013.pwa");
    let src = std::fs::read_to_string(path).expect("the example exists");
    let Ok(prog) = pwac::lower::compile_str("pola2013.pwa", &src) else {
        panic!("the example compiles")
    };
    let sys = &prog.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let tour = prog.specs.iter().find(|s| s.name == "tour").expect("tour");
    let dfa = pwac::ltl::spec_dfa(&tour.body, &props).expect("DFA");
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
        g.bench_with_input(BenchmarkId::new("game_grid4", m), &abs, |b, abs| {
            b.iter(|| game::synthesize(sys, abs, &dfa, "tour", ClassChoice::Grid(4)).expect("game"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
