//! Issue 21's compact transitions: peak RSS per transition of large uniform builds, each in
//! a child process of this bench so that its peak (VmHWM) is its own. Per system, the build
//! at a small and a large order: states, transitions, seconds, peak MB, peak bytes per
//! transition, and the marginal bytes per transition between the two orders (what each
//! further transition costs, the fixed cost of the process and its cells set aside).
//!
//! `cargo bench --bench memory` runs every case; `-- NAME` one of them.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use std::time::Instant;

mod support;
use support::peak_bytes;

/// A system file and the two orders built.
struct Case {
    name: &'static str,
    file: &'static str,
    orders: [usize; 2],
}

const CASES: &[Case] = &[
    // 2-D, the polygon kernel: most input sets differ.
    Case {
        name: "pola2013",
        file: "examples/pola2013.pwa",
        orders: [4, 6],
    },
    // 3-D, the engine, a disturbance: translation-invariant dynamics repeat input sets.
    Case {
        name: "mpt_pwa3d_w",
        file: "benches/data/nd/mpt_pwa3d_w.pwa",
        orders: [1, 2],
    },
    // 4-D, two inputs, random dynamics: nearly every input set is its own.
    Case {
        name: "r21",
        file: "tests/nd/r21_missing_pairs.pwa",
        orders: [1, 2],
    },
];

/// A child: builds `file` at `order` on one thread and prints
/// `states transitions seconds peak_bytes labels` (labels: the distinct input sets stored,
/// counted after the peak is read).
fn child(file: &str, order: usize) {
    let src = std::fs::read_to_string(file).expect("the fixture exists");
    let p = pwac::lower::compile_str(file, &src).expect("compiles");
    let sys = &p.systems[0];
    let o = pwac::pipeline::Overrides {
        order: Some(order),
        ..Default::default()
    };
    let opts = pwac::pipeline::plan(&o, sys);
    let t = Instant::now();
    let abs = pwac::abstraction::build(sys, &opts).expect("builds");
    let secs = t.elapsed().as_secs_f64();
    let states = abs.cells.len() + usize::from(abs.remainder.is_some());
    let peak = peak_bytes();
    let labels: std::collections::HashSet<*const pwac::polytope::Polytope> = abs
        .transitions
        .iter()
        .map(|t| std::sync::Arc::as_ptr(&t.inputs))
        .collect();
    println!(
        "{} {} {secs} {peak} {}",
        states,
        abs.transitions.len(),
        labels.len()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(i) = args.iter().position(|a| a == "--child") {
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build_global()
            .expect("one thread");
        child(&args[i + 1], args[i + 2].parse().expect("an order"));
        return;
    }
    let only: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    println!(
        "{:<12} {:>5} {:>7} {:>11} {:>8} {:>8} {:>9} {:>9} {:>8}",
        "system",
        "order",
        "states",
        "transitions",
        "seconds",
        "peak MB",
        "B/trans",
        "marginal",
        "labels"
    );
    let me = std::env::current_exe().expect("the bench binary");
    for c in CASES {
        if !only.is_empty() && !only.iter().any(|o| *o == c.name) {
            continue;
        }
        let mut prev: Option<(f64, f64)> = None;
        for order in c.orders {
            let out = std::process::Command::new(&me)
                .args(["--child", c.file, &order.to_string()])
                .output()
                .expect("the child runs");
            let text = String::from_utf8_lossy(&out.stdout);
            let f: Vec<f64> = text
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            let [states, trans, secs, peak, labels] = f[..] else {
                println!(
                    "{:<12} {order:>5} failed: {}",
                    c.name,
                    String::from_utf8_lossy(&out.stderr)
                        .lines()
                        .last()
                        .unwrap_or("")
                );
                continue;
            };
            let marginal = prev.map_or("-".to_string(), |(t0, p0)| {
                format!("{:.0}", (peak - p0) / (trans - t0))
            });
            println!(
                "{:<12} {order:>5} {states:>7} {trans:>11} {secs:>8.2} {:>8.1} {:>9.0} {marginal:>9} {labels:>8}",
                c.name,
                peak / 1e6,
                peak / trans
            );
            prev = Some((trans, peak));
        }
    }
}
