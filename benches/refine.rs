//! Spec-guided refinement against the uniform orders, same run: `tour` on pola2013 (label
//! components) against A_4 and A_5; the rover-and-dock task against A_1 and A_2 and against a
//! uniform grid abstraction of similar cell count (SCOTS-style: input points, boxes as
//! cells), whose winning share is printed beside the refined cover's. The figures of every
//! round are printed once.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{criterion_group, criterion_main, Criterion};
use pwac::abstraction::{build, BuildOptions};
use pwac::model::{Program, RefineOperator, Semantics, SpecBody};
use pwac::refine::{refine, RefineOptions, Refined, Task};
use pwac::synthesis::classes::ClassChoice;
use pwac::synthesis::{game, Overlap};

fn program(path: &str) -> Program {
    let src = std::fs::read_to_string(path).expect("the example exists");
    pwac::lower::compile_str(path, &src).expect("compiles")
}

fn tasks<'a>(p: &'a Program, spec: &str) -> Vec<Task<'a>> {
    let sys = &p.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let spec = p.specs.iter().find(|s| s.name == spec).expect("spec");
    let semantics = match spec.body {
        SpecBody::Runs(_) => Semantics::Paper,
        SpecBody::Ltl(_) => Semantics::Game,
    };
    vec![Task {
        spec,
        semantics,
        grid: sys.controller.inputs_grid,
        dfa: pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA"),
    }]
}

fn refined(p: &Program, spec: &str, max_states: usize, op: RefineOperator) -> Refined {
    refined_with(p, spec, max_states, op, true)
}

/// [`refined`], with the input-grid refinement on or off.
fn refined_with(
    p: &Program,
    spec: &str,
    max_states: usize,
    op: RefineOperator,
    refine_inputs: bool,
) -> Refined {
    let sys = &p.systems[0];
    let opts = RefineOptions {
        operator: op,
        split: sys.abstraction.split,
        state_budget: max_states,
        max_seconds: 120.0,
        refine_inputs,
        ..RefineOptions::default()
    };
    refine(sys, &tasks(p, spec), &opts).expect("refinement")
}

/// Coverage of the uniform A_M for the task.
fn uniform(p: &Program, spec: &str, order: usize) -> (usize, f64) {
    try_uniform(p, spec, order).expect("A_M")
}

/// [`uniform`], or why A_M could not be built (a resource limit).
fn try_uniform(p: &Program, spec: &str, order: usize) -> Result<(usize, f64), String> {
    let sys = &p.systems[0];
    let opts = BuildOptions {
        split: sys.abstraction.split,
        ..BuildOptions::order(order)
    };
    let abs = build(sys, &opts).map_err(|e| e.to_string())?;
    let t = &tasks(p, spec)[0];
    let choice = match t.grid {
        Some(k) => ClassChoice::Grid(k),
        None => ClassChoice::Components(Overlap::FullDim),
    };
    let c = game::synthesize(sys, &abs, &t.dfa, spec, choice).expect("game");
    Ok((abs.cells.len(), c.coverage))
}

/// A uniform `n × n` grid abstraction of the rover (`x' = x + u` on [0, 8]², walls and dock
/// as in examples/rover_dock.pwa), SCOTS-style: inputs are the points of a 9 × 9 grid of
/// U = [-0.8, 0.8]², a cell's successors under `u` are the cells its translate meets, a cell
/// that meets a wall (with positive area) is lost, and so is one whose translate leaves the
/// floor. Returns the winning share of X (cells inside the dock win at once).
fn scots_like(n: usize) -> f64 {
    let h = 8.0 / n as f64;
    let walls = [([2.0, 0.0], [3.0, 6.0]), ([5.0, 2.0], [6.0, 8.0])];
    let meets = |lo: [f64; 2], hi: [f64; 2], (a, b): ([f64; 2], [f64; 2])| {
        (0..2).all(|i| hi[i].min(b[i]) - lo[i].max(a[i]) > 1e-12)
    };
    let cell = |i: usize, j: usize| {
        (
            [i as f64 * h, j as f64 * h],
            [(i + 1) as f64 * h, (j + 1) as f64 * h],
        )
    };
    let bad: Vec<bool> = (0..n * n)
        .map(|k| {
            let (lo, hi) = cell(k % n, k / n);
            walls.iter().any(|w| meets(lo, hi, *w))
        })
        .collect();
    let mut win: Vec<bool> = (0..n * n)
        .map(|k| {
            let (lo, hi) = cell(k % n, k / n);
            lo[0] >= 7.0 - 1e-12 && hi[1] <= 1.0 + 1e-12
        })
        .collect();
    let inputs: Vec<[f64; 2]> = (0..81)
        .map(|k| [-0.8 + 0.2 * (k % 9) as f64, -0.8 + 0.2 * (k / 9) as f64])
        .collect();
    loop {
        let mut changed = false;
        for k in 0..n * n {
            if win[k] || bad[k] {
                continue;
            }
            let (lo, hi) = cell(k % n, k / n);
            let ok = inputs.iter().any(|u| {
                let (a, b) = ([lo[0] + u[0], lo[1] + u[1]], [hi[0] + u[0], hi[1] + u[1]]);
                if a[0] < -1e-12 || a[1] < -1e-12 || b[0] > 8.0 + 1e-12 || b[1] > 8.0 + 1e-12 {
                    return false;
                }
                let (i0, i1) = (
                    (a[0] / h + 1e-9).floor() as usize,
                    ((b[0] / h - 1e-9).ceil() as usize).min(n),
                );
                let (j0, j1) = (
                    (a[1] / h + 1e-9).floor() as usize,
                    ((b[1] / h - 1e-9).ceil() as usize).min(n),
                );
                (i0..i1).all(|i| (j0..j1).all(|j| win[j * n + i]))
            });
            if ok {
                win[k] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    win.iter().filter(|w| **w).count() as f64 / (n * n) as f64
}

fn print_rounds(what: &str, r: &Refined) {
    let total: f64 = r.abstraction.rounds.iter().map(|x| x.seconds).sum();
    eprintln!(
        "{what}: stopped because {}; {total:.3} s in all",
        r.stop.text()
    );
    for round in &r.abstraction.rounds {
        let cov: Vec<String> = round
            .coverage
            .iter()
            .map(|(n, c)| format!("{n} {:.2} %", 100.0 * c))
            .collect();
        eprintln!(
            "  round {:>3}: {:>6} states {:>8} transitions, {:>4} cut {:>3} inputs, {:.4} s, {}",
            round.round,
            round.states,
            round.transitions,
            round.refined,
            round.refined_inputs,
            round.seconds,
            cov.join(", ")
        );
    }
}

fn bench(c: &mut Criterion) {
    let pola = program("examples/pola2013.pwa");
    let rover = program("examples/rover_dock.pwa");
    // The figures, once.
    for (op, name) in [
        (RefineOperator::Split, "split"),
        (RefineOperator::BisimSplit, "bisim"),
    ] {
        print_rounds(
            &format!("pola2013 tour, {name}, 3000 states"),
            &refined(&pola, "tour", 3000, op),
        );
        print_rounds(
            &format!("pola2013 paper_q, {name}, 2402 states"),
            &refined(&pola, "paper_q", 2402, op),
        );
        print_rounds(
            &format!("rover park, {name}, 6400 states"),
            &refined(&rover, "park", 6400, op),
        );
    }
    print_rounds(
        "rover park, split, cells only (no input refinement), 6400 states",
        &refined_with(&rover, "park", 6400, RefineOperator::Split, false),
    );
    for m in [4, 5, 6] {
        let t = std::time::Instant::now();
        let (n, cov) = uniform(&pola, "tour", m);
        eprintln!(
            "pola2013 tour uniform A_{m}: {n} cells, {:.2} %, {:.2} s",
            100.0 * cov,
            t.elapsed().as_secs_f64()
        );
    }
    for m in [1, 2, 3] {
        let t = std::time::Instant::now();
        match try_uniform(&rover, "park", m) {
            Ok((n, cov)) => eprintln!(
                "rover park uniform A_{m}: {n} cells, {:.2} %, {:.2} s",
                100.0 * cov,
                t.elapsed().as_secs_f64()
            ),
            Err(e) => eprintln!("rover park uniform A_{m}: stopped: {e}"),
        }
    }
    for n in [40, 80, 160] {
        let w = scots_like(n);
        eprintln!(
            "rover uniform grid {n}x{n} ({} cells): {:.2} % of X, {:.1} % of the limit 81.25 %",
            n * n,
            100.0 * w,
            100.0 * w / 0.8125
        );
    }
    let mut g = c.benchmark_group("refine");
    g.sample_size(10);
    g.bench_function("pola2013_tour_refined_1000", |b| {
        b.iter(|| refined(&pola, "tour", 1000, RefineOperator::Split))
    });
    g.bench_function("pola2013_tour_uniform_A4", |b| {
        b.iter(|| uniform(&pola, "tour", 4))
    });
    g.bench_function("pola2013_tour_uniform_A5", |b| {
        b.iter(|| uniform(&pola, "tour", 5))
    });
    g.bench_function("rover_park_refined", |b| {
        b.iter(|| refined(&rover, "park", 6400, RefineOperator::Split))
    });
    g.bench_function("rover_park_refined_cells_only", |b| {
        b.iter(|| refined_with(&rover, "park", 6400, RefineOperator::Split, false))
    });
    g.bench_function("rover_park_uniform_A2", |b| {
        b.iter(|| uniform(&rover, "park", 2))
    });
    g.bench_function("rover_park_grid_80x80", |b| b.iter(|| scots_like(80)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
