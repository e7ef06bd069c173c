//! The DC-DC boost converter (examples/dcdc.pwa, SCOTS's benchmark): `G safe` on pwac's
//! uniform A_M against a uniform box-grid abstraction of the same state set (SCOTS-style,
//! without inputs: the two modes are the choices). The grid's cells are `n × n` boxes; a
//! box's image under a mode is the box of the images of its four corners (exact for the
//! linear sampled maps: the image is a parallelogram, and its box is what a box grid can
//! hold); a box whose image leaves X under a mode cannot use that mode. The greatest fixed
//! point keeps the boxes with a mode whose image meets only kept boxes. Printed once, in one
//! run: pwac's spec-guided refinement up to the 100 × 100 grid's share (85.78 %) with its
//! states (after joining pieces back, and the most before), transitions, seconds and peak
//! resident set (measured first, so the peak is its own), then per resolution the grid's
//! invariant set and share of X, then a refinement up to each finer grid's share.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{criterion_group, criterion_main, Criterion};
use pwac::model::{Program, System};
use std::time::Instant;

fn program() -> Program {
    let path = "examples/dcdc.pwa";
    let src = std::fs::read_to_string(path).expect("the example exists");
    pwac::lower::compile_str(path, &src).expect("compiles")
}

/// Slack of the grid's box tests (the images are computed in floating point).
const GRID_TOL: f64 = 1e-12;

/// The invariant set of the `n × n` box grid of X: (winning boxes, boxes).
fn grid_invariant(sys: &System, n: usize) -> (usize, usize) {
    let bb = sys.x.bounding_box().expect("X is a box");
    let (lo, hi) = ([bb.lo[0], bb.lo[1]], [bb.hi[0], bb.hi[1]]);
    let h = [(hi[0] - lo[0]) / n as f64, (hi[1] - lo[1]) / n as f64];
    // Per mode and box, the index ranges of the boxes its image meets (None: it leaves X).
    let reach: Vec<Vec<Option<[usize; 4]>>> = sys
        .modes
        .iter()
        .map(|md| {
            (0..n * n)
                .map(|k| {
                    let (i, j) = (k % n, k / n);
                    let c0 = [lo[0] + h[0] * i as f64, lo[1] + h[1] * j as f64];
                    let mut a = [f64::INFINITY; 2];
                    let mut b = [f64::NEG_INFINITY; 2];
                    for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
                        let x = [c0[0] + dx * h[0], c0[1] + dy * h[1]];
                        for r in 0..2 {
                            let y = md.map.a[(r, 0)] * x[0] + md.map.a[(r, 1)] * x[1] + md.map.f[r];
                            a[r] = a[r].min(y);
                            b[r] = b[r].max(y);
                        }
                    }
                    if (0..2).any(|r| a[r] < lo[r] - GRID_TOL || b[r] > hi[r] + GRID_TOL) {
                        return None;
                    }
                    let first =
                        |r: usize| (((a[r] - lo[r]) / h[r] + 1e-9).floor() as usize).min(n - 1);
                    let last =
                        |r: usize| (((b[r] - lo[r]) / h[r] - 1e-9).ceil() as usize).clamp(1, n);
                    Some([first(0), last(0), first(1), last(1)])
                })
                .collect()
        })
        .collect();
    let mut win = vec![true; n * n];
    loop {
        let mut changed = false;
        for k in 0..n * n {
            if !win[k] {
                continue;
            }
            let ok = reach.iter().any(|m| match m[k] {
                Some([i0, i1, j0, j1]) => (j0..j1).all(|j| (i0..i1).all(|i| win[j * n + i])),
                None => false,
            });
            if !ok {
                win[k] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    (win.iter().filter(|w| **w).count(), n * n)
}

/// The process's peak resident set so far (`VmHWM` of /proc/self/status), in MB; `None`
/// where the file is not there.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// What one refinement of `G safe` gave.
struct Run {
    coverage: f64,
    /// States of the final cover (after the joining).
    states: usize,
    transitions: usize,
    /// The most states a round had (before the joining).
    peak_states: usize,
    rounds: usize,
}

/// pwac's spec-guided refinement of `G safe` until its invariant set reaches `target` (a
/// fraction of X).
fn refined(p: &Program, target: f64) -> Run {
    let sys = &p.systems[0];
    let specs: Vec<&pwac::model::Spec> = p.specs.iter().collect();
    let o = pwac::pipeline::Overrides::default();
    let tasks = pwac::pipeline::refine_tasks(&o, sys, &specs).expect("tasks");
    let opts = pwac::refine::RefineOptions {
        target_coverage: target,
        max_seconds: 60.0,
        ..Default::default()
    };
    let out = pwac::refine::refine(sys, &tasks, &opts).expect("refines");
    let abs = &out.abstraction;
    Run {
        coverage: out.controllers[0].coverage,
        states: abs.cells.len() + usize::from(abs.remainder.is_some()),
        transitions: abs.transitions.len(),
        peak_states: abs.rounds.iter().map(|r| r.states).max().unwrap_or(0),
        rounds: abs.rounds.len(),
    }
}

/// Prints a refinement's row; `own` says whether the peak resident set is its alone.
fn report(label: &str, r: &Run, seconds: f64, own: bool) {
    eprintln!(
        "dcdc pwac refined ({label}): invariant set {:.2} % of the safe set, {} states ({} at the most before joining), {} transitions, {} rounds, {seconds:.2} s, {} {:.1} MB",
        100.0 * r.coverage,
        r.states,
        r.peak_states,
        r.transitions,
        r.rounds,
        if own { "peak RSS" } else { "peak RSS so far" },
        peak_rss_mb().unwrap_or(f64::NAN)
    );
}

fn bench(c: &mut Criterion) {
    let p = program();
    let sys = &p.systems[0];
    // First, so that the peak resident set is the refinement's alone.
    let t = Instant::now();
    let r = refined(&p, 0.8578);
    report(
        "target 85.78 %, the 100 x 100 grid's share",
        &r,
        t.elapsed().as_secs_f64(),
        true,
    );
    let mut shares = Vec::new();
    for n in [50, 100, 200, 400, 800] {
        let t = Instant::now();
        let (w, all) = grid_invariant(sys, n);
        eprintln!(
            "dcdc grid {n}x{n}: invariant set {w} of {all} boxes ({:.2} % of the safe set), {:.2} s, peak RSS so far {:.1} MB",
            100.0 * w as f64 / all as f64,
            t.elapsed().as_secs_f64(),
            peak_rss_mb().unwrap_or(f64::NAN)
        );
        shares.push((n, w as f64 / all as f64));
    }
    // The finer grids' shares, each reached by a refinement of its own (truncated to 0.01 %,
    // so that a share the grid has is a target, not more).
    for &(n, share) in shares.iter().filter(|(n, s)| *n > 100 && *s > 0.0) {
        let target = (share * 1e4).floor() / 1e4;
        let t = Instant::now();
        let r = refined(&p, target);
        let label = format!("target {:.2} %, the {n} x {n} grid's share", 100.0 * target);
        report(&label, &r, t.elapsed().as_secs_f64(), false);
    }
    let mut g = c.benchmark_group("dcdc");
    g.sample_size(10);
    g.bench_function("grid_200", |b| b.iter(|| grid_invariant(sys, 200)));
    g.bench_function("refined_85", |b| b.iter(|| refined(&p, 0.8578)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
