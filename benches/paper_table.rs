//! The paper's Table: the example of Section VII abstracted at each order 1..6 (criterion,
//! small samples), single-threaded and with two threads, plus one printed table of the
//! figures (states, transitions, Gran, LPs) per order.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

#[path = "../tests/paper_support/mod.rs"]
mod paper_support;

use criterion::{criterion_group, criterion_main, Criterion};
use pwac::abstraction::{build, BuildOptions};
use std::time::Duration;

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("a thread pool")
}

fn table(c: &mut Criterion) {
    let sys = paper_support::pola2013();
    let max_order: usize = std::env::var("PWAC_BENCH_MAX_ORDER")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6);
    // The figures, once, single-threaded.
    let one = pool(1);
    if let Ok(a) = one.install(|| build(&sys, &BuildOptions::order(max_order))) {
        eprintln!("order  states  transitions  gran_inf  gran_euclid  seconds  LPs");
        for o in &a.orders {
            eprintln!(
                "{:>5}  {:>6}  {:>11}  {:>8.4}  {:>11.4}  {:>7.3}  {}",
                o.order,
                o.states,
                o.transitions,
                o.granularity,
                o.granularity_euclid,
                o.seconds,
                o.lps
            );
        }
    }
    let mut g = c.benchmark_group("paper_table");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(3));
    g.bench_function("orders_1_to_4_together_1_thread", |b| {
        b.iter(|| {
            one.install(|| {
                for m in 1..=4 {
                    build(&sys, &BuildOptions::order(m)).expect("builds");
                }
            })
        })
    });
    for threads in [1usize, 2] {
        let p = pool(threads);
        for m in 1..=max_order {
            g.bench_function(format!("order_{m}_{threads}_threads"), |b| {
                b.iter(|| p.install(|| build(&sys, &BuildOptions::order(m)).expect("builds")))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, table);
criterion_main!(benches);
