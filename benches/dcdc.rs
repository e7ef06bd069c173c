//! The DC-DC boost converter (examples/dcdc.pwa, SCOTS's benchmark): `G safe` on pwac's
//! uniform A_M against a uniform box-grid abstraction of the same state set (SCOTS-style,
//! without inputs: the two modes are the choices). The grid's cells are `n × n` boxes; a
//! box's image under a mode is the box of the images of its four corners (exact for the
//! linear sampled maps: the image is a parallelogram, and its box is what a box grid can
//! hold); a box whose image leaves X under a mode cannot use that mode. The greatest fixed
//! point keeps the boxes with a mode whose image meets only kept boxes. Printed once: per
//! resolution, the invariant set's cells and share of X, and per order of A_M the same.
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

fn bench(c: &mut Criterion) {
    let p = program();
    let sys = &p.systems[0];
    for n in [50, 100, 200, 400, 800] {
        let t = Instant::now();
        let (w, all) = grid_invariant(sys, n);
        eprintln!(
            "dcdc grid {n}x{n}: invariant set {w} of {all} boxes ({:.2} % of the safe set), {:.2} s",
            100.0 * w as f64 / all as f64,
            t.elapsed().as_secs_f64()
        );
    }
    let mut g = c.benchmark_group("dcdc");
    g.sample_size(10);
    g.bench_function("grid_200", |b| b.iter(|| grid_invariant(sys, 200)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
