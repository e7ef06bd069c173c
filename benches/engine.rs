//! The general engine against the planar kernel, and the engine on n-D systems (issue 14,
//! "speed").
//!
//! Printed first, once, before criterion's timings (load-independent figures first):
//!
//! - per order of every build: states, transitions, seconds, LPs and vertex-enumeration steps
//!   (dense solves and rank tests of `polytope/vrep/`), for the paper's example with both
//!   backends to order 4, the two MPT examples (`examples/mpt_pwa3d.pwa` to order 2,
//!   `examples/mpt_pwa4d.pwa` to order 1) and two small synthetic systems;
//! - the paper's example at M = 1..4, planar kernel against general engine: the minimum over
//!   a few alternating builds of each (the minimum is robust to the other processes of a
//!   shared machine), and their ratio;
//! - the same for the other 2-D examples ([`EXAMPLES_2D`], each with its file's split policy)
//!   at one order each, the order at which the planar kernel takes 0.05–1 s.
//!
//! `BENCH_ENGINE_FIGURES_ONLY=1` stops after the figures; `BENCH_ENGINE_ONLY=NAME` prints the
//! figures of the builds whose name contains NAME and stops (for a profiler);
//! `BENCH_ENGINE_CALIBRATE=1` prints the planar kernel's seconds per order of the 2-D examples
//! (up to the first order beyond 1 s) and stops.
//!
//! `BENCH_ENGINE_BUILD=NAME,BACKEND,ORDER` does one build and stops, for an instruction count
//! (`scripts/callgrind-builds`): NAME is `pola2013` (the paper's system), `cube`, `chain4` or
//! the stem of a file of `examples/`; BACKEND is `planar` (the automatic choice) or `engine`.
//! The build runs on the main thread, which is the one worker of rayon's pool, so that
//! callgrind's `--toggle-collect` of `build_with` sees all of it.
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
use pwac::abstraction::{build_with, BackendChoice, BuildOptions, OrderStats};
use pwac::model::System;
use pwac::polytope::{lp_count, vrep_step_count};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The 3-D system of the geometry issue: two modes cut at `x3 = 0`, `B` with a zero row in
/// the lower mode.
const CUBE: &str = "
system cube {
    state x1 in [-2, 2], x2 in [-2, 2], x3 in [-1, 1];
    input u1 in [-0.2, 0.2], u2 in [-0.2, 0.2];
    mode lo on { -1 <= x3 <= 0 } { x' = 0.5 x + [1 0; 0 1; 0 0] u; }
    mode hi on { 0 <= x3 <= 1 } { x' = 0.5 x + [1 0; 0 1; 0.5 0.5] u; }
}";

/// A 4-D chain of two integrators per axis with a slanted mode boundary.
const CHAIN4: &str = "
system chain4 {
    state p1 in [-1, 1], v1 in [-1, 1], p2 in [-1, 1], v2 in [-1, 1];
    input a1 in [-0.2, 0.2], a2 in [-0.2, 0.2];
    region goal = { -0.2 <= p1 <= 0.2, -0.2 <= p2 <= 0.2 };
    mode left on { p1 + p2 <= 0 } {
        x' = [0.9 0.1 0 0; 0 0.9 0 0; 0 0 0.9 0.1; 0 0 0 0.9] x + [0 0; 0.2 0; 0 0; 0 0.2] u;
    }
    mode right on { p1 + p2 >= 0 } {
        x' = [0.8 0.1 0 0; 0 0.8 0 0; 0 0 0.8 0.1; 0 0 0 0.8] x + [0 0; 0.2 0; 0 0; 0 0.2] u;
    }
}";

/// The 2-D examples besides the paper's, each at the order where the planar kernel takes
/// 0.05–1 s (`BENCH_ENGINE_CALIBRATE=1`; on the development machine order 1 for all five:
/// 0.06, 0.5–0.7, 0.13, 0.5 and 0.4 s; order 2 takes seconds or exceeds the transition bound).
const EXAMPLES_2D: [(&str, usize); 5] = [
    ("double_integrator.pwa", 1),
    ("river_boat.pwa", 1),
    ("rover_dock.pwa", 1),
    ("tulip_pwa_robot.pwa", 1),
    ("dionysos_pwa3.pwa", 1),
];

fn system(src: &str) -> System {
    let p = pwac::lower::compile_str("bench.pwa", src).expect("compiles");
    p.systems.into_iter().next().expect("a system")
}

fn example(name: &str) -> System {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let (p, _) = pwac::lower::compile_file(&path).expect("compiles");
    p.systems.into_iter().next().expect("a system")
}

/// The vertex-enumeration steps counted when each order finished.
static STEPS_AT: Mutex<Vec<u64>> = Mutex::new(Vec::new());

fn mark(_: &OrderStats) {
    STEPS_AT.lock().unwrap().push(vrep_step_count());
}

/// Build options to order `m` with the system's split policy.
fn options(sys: &System, m: usize) -> BuildOptions<'static> {
    let mut opts = BuildOptions::order(m);
    opts.split = sys.abstraction.split;
    opts
}

/// One build with its per-order figures printed.
fn figures(name: &str, sys: &System, m: usize, choice: BackendChoice) {
    STEPS_AT.lock().unwrap().clear();
    let steps0 = vrep_step_count();
    let lps0 = lp_count();
    let mut opts = options(sys, m);
    opts.order_done = Some(&mark);
    let t = Instant::now();
    match build_with(sys, &opts, choice) {
        Ok(a) => {
            let secs = t.elapsed().as_secs_f64();
            let at = STEPS_AT.lock().unwrap().clone();
            let mut prev = steps0;
            for (o, s) in a.orders.iter().zip(at) {
                eprintln!(
                    "{name}: order {} states {} transitions {} seconds {:.4} LPs {} steps {}",
                    o.order,
                    o.states,
                    o.transitions,
                    o.seconds,
                    o.lps,
                    s - prev
                );
                prev = s;
            }
            eprintln!(
                "{name}: total to order {m}: seconds {secs:.4} LPs {} steps {}",
                lp_count() - lps0,
                vrep_step_count() - steps0
            );
        }
        Err(e) => eprintln!("{name}: {e}"),
    }
}

/// The wall time of one build.
fn secs(sys: &System, m: usize, choice: BackendChoice) -> f64 {
    let t = Instant::now();
    build_with(sys, &options(sys, m), choice).expect("builds");
    t.elapsed().as_secs_f64()
}

/// Planar kernel against general engine on one system at order `m`: the minimum of `runs`
/// alternating builds of each (so that both see the same load), and their ratio.
fn versus(name: &str, sys: &System, m: usize, runs: usize) {
    let (mut p, mut e) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..runs {
        p = p.min(secs(sys, m, BackendChoice::Auto));
        e = e.min(secs(sys, m, BackendChoice::Engine));
    }
    eprintln!(
        "{name} M = {m}: planar {:.2} ms, engine {:.2} ms, engine / planar {:.1}",
        p * 1e3,
        e * 1e3,
        e / p
    );
}

/// `BENCH_ENGINE_BUILD`: one build on the main thread (see the module docs).
fn one_build(spec: &str) {
    let parts: Vec<&str> = spec.split(',').collect();
    let [name, backend, order] = parts[..] else {
        panic!("BENCH_ENGINE_BUILD={spec}: expected NAME,BACKEND,ORDER");
    };
    let sys = match name {
        "pola2013" => paper_support::pola2013(),
        "cube" => system(CUBE),
        "chain4" => system(CHAIN4),
        file => example(&format!("{file}.pwa")),
    };
    let choice = match backend {
        "planar" => BackendChoice::Auto,
        "engine" => BackendChoice::Engine,
        other => panic!("BENCH_ENGINE_BUILD: backend {other}: expected planar or engine"),
    };
    let m: usize = order.parse().expect("an order");
    // One worker, the main thread itself: parallel loops run inline, under `build_with`.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .use_current_thread()
        .build_global()
        .expect("the global pool is not built yet");
    let a = build_with(&sys, &options(&sys, m), choice).expect("builds");
    let last = a.orders.last().expect("an order");
    eprintln!(
        "{name} {backend} order {m}: states {} transitions {}",
        last.states, last.transitions
    );
}

fn engine(c: &mut Criterion) {
    if let Ok(spec) = std::env::var("BENCH_ENGINE_BUILD") {
        one_build(&spec);
        return;
    }
    let pola = paper_support::pola2013();
    let cube = system(CUBE);
    let chain = system(CHAIN4);
    let mpt3 = example("mpt_pwa3d.pwa");
    let mpt4 = example("mpt_pwa4d.pwa");
    let others: Vec<(&str, System, usize)> = EXAMPLES_2D
        .iter()
        .map(|&(file, m)| (file.trim_end_matches(".pwa"), example(file), m))
        .collect();
    if std::env::var_os("BENCH_ENGINE_CALIBRATE").is_some() {
        // the planar kernel's seconds per order, to pick the orders of EXAMPLES_2D
        for (name, sys, _) in &others {
            for m in 1..=12 {
                let t = Instant::now();
                let built = build_with(sys, &options(sys, m), BackendChoice::Auto);
                let t = t.elapsed().as_secs_f64();
                match built {
                    Ok(_) => eprintln!("{name}: planar order {m}: {t:.4} s"),
                    Err(e) => eprintln!("{name}: planar order {m}: {e}"),
                }
                if t > 1.0 {
                    break;
                }
            }
        }
        return;
    }
    for (name, sys, m) in &others {
        if let Ok(only) = std::env::var("BENCH_ENGINE_ONLY") {
            if !name.contains(only.as_str()) {
                continue;
            }
        }
        figures(&format!("{name} planar"), sys, *m, BackendChoice::Auto);
        figures(&format!("{name} engine"), sys, *m, BackendChoice::Engine);
    }
    for (name, sys, m, choice) in [
        ("pola2013 planar", &pola, 4, BackendChoice::Auto),
        ("pola2013 engine", &pola, 4, BackendChoice::Engine),
        ("mpt_pwa3d", &mpt3, 2, BackendChoice::Auto),
        ("mpt_pwa4d", &mpt4, 1, BackendChoice::Auto),
        ("cube (3-D)", &cube, 2, BackendChoice::Auto),
        ("chain4 (4-D)", &chain, 1, BackendChoice::Auto),
    ] {
        // `BENCH_ENGINE_ONLY=NAME`: the figures of the builds whose name contains NAME (for a
        // profiler).
        if let Ok(only) = std::env::var("BENCH_ENGINE_ONLY") {
            if !name.contains(only.as_str()) {
                continue;
            }
        }
        figures(name, sys, m, choice);
    }
    if std::env::var_os("BENCH_ENGINE_ONLY").is_some() {
        return;
    }
    for m in 1..=4 {
        versus("pola2013", &pola, m, 5);
    }
    for (name, sys, m) in &others {
        versus(name, sys, *m, 3);
    }
    if std::env::var_os("BENCH_ENGINE_FIGURES_ONLY").is_some() {
        return;
    }
    let mut g = c.benchmark_group("engine");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(3));
    for m in 1..=4 {
        for (label, choice) in [
            ("planar", BackendChoice::Auto),
            ("engine", BackendChoice::Engine),
        ] {
            g.bench_function(format!("pola2013_order_{m}_{label}"), |b| {
                b.iter(|| build_with(&pola, &BuildOptions::order(m), choice).expect("builds"))
            });
        }
    }
    for m in 1..=2 {
        g.bench_function(format!("mpt_pwa3d_order_{m}"), |b| {
            b.iter(|| {
                build_with(&mpt3, &BuildOptions::order(m), BackendChoice::Auto).expect("builds")
            })
        });
    }
    g.bench_function("mpt_pwa4d_order_1", |b| {
        b.iter(|| build_with(&mpt4, &BuildOptions::order(1), BackendChoice::Auto).expect("builds"))
    });
    for m in 1..=2 {
        g.bench_function(format!("cube_3d_order_{m}"), |b| {
            b.iter(|| {
                build_with(&cube, &BuildOptions::order(m), BackendChoice::Auto).expect("builds")
            })
        });
    }
    g.bench_function("chain4_4d_order_1", |b| {
        b.iter(|| build_with(&chain, &BuildOptions::order(1), BackendChoice::Auto).expect("builds"))
    });
    g.finish();
}

criterion_group!(benches, engine);
criterion_main!(benches);
