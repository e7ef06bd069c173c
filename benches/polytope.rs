//! Criterion benchmarks of the polytope library: µs per operation on 2-D and 4-D cases like the
//! abstraction's (cells of the paper's working region, a 2-D state with a 2-D input), and the
//! number of LPs each operation solves (printed before the timings).
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a bench stops on a broken fixture by panicking"
)]

use criterion::{black_box, criterion_group, Criterion};
use nalgebra::{DMatrix, DVector};
use pwac::polytope::{
    input_set, lifted_transition_full_dim, lp_count_thread, pre_within, union_volume, AffineMap,
    HalfSpace, Polytope, SplitPolicy,
};
use std::time::{Duration, Instant};

fn poly(dim: usize, rows: &[(&[f64], f64)]) -> Polytope {
    let v: Vec<HalfSpace> = rows
        .iter()
        .map(|(a, b)| HalfSpace::new(a.to_vec(), *b))
        .collect();
    Polytope::from_rows(dim, &v).expect("finite rows")
}

struct Fixtures {
    p2: Polytope,
    q2: Polytope,
    red2: Polytope,
    p4: Polytope,
    q4: Polytope,
    red4: Polytope,
    map: AffineMap,
    u: Polytope,
    cell: Polytope,
    target: Polytope,
    cover2: Vec<Polytope>,
    cover3: Vec<Polytope>,
}

/// `k` overlapping slanted boxes in `[-3, 3] × [-2, 2] (× [-1, 1])`, from a fixed LCG.
fn cover(k: usize, dim: usize) -> Vec<Polytope> {
    let mut s: u64 = 7;
    let mut r = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..k)
        .map(|_| {
            let lo: Vec<f64> = (0..dim)
                .map(|i| [-3.0, -2.0, -1.0][i] + r() * 4.0)
                .collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + 0.3 + r() * 1.2).collect();
            let b = Polytope::from_box(&lo, &hi).expect("box");
            let mut a = vec![0.3; dim];
            a[0] = 1.0;
            let c: f64 = (0..dim).map(|i| a[i] * (0.25 * lo[i] + 0.75 * hi[i])).sum();
            b.intersect(&Polytope::from_rows(dim, &[HalfSpace::new(a, c)]).expect("row"))
                .expect("same dim")
        })
        .collect()
}

fn fixtures() -> Fixtures {
    // a cell of the paper's X = [-3,3]×[-2,2] cut by two slanted rows
    let p2 = poly(
        2,
        &[
            (&[1.0, 0.0], 1.0),
            (&[-1.0, 0.0], 3.0),
            (&[0.0, 1.0], 2.0),
            (&[0.0, -1.0], 0.0),
            (&[1.0, 1.0], 2.5),
            (&[-1.0, 2.0], 3.0),
        ],
    );
    let q2 = poly(
        2,
        &[
            (&[1.0, 0.0], 2.0),
            (&[-1.0, 0.0], 1.0),
            (&[0.0, 1.0], 1.5),
            (&[0.0, -1.0], 0.5),
            (&[1.0, -1.0], 1.0),
        ],
    );
    // the same set with redundant and duplicate rows
    let red2 = p2
        .intersect(&poly(
            2,
            &[
                (&[1.0, 0.0], 5.0),
                (&[2.0, 0.0], 2.0),
                (&[1.0, 1.0], 10.0),
                (&[-1.0, -1.0], 10.0),
                (&[0.5, -1.0], 4.0),
            ],
        ))
        .expect("same dim");
    let b4 = Polytope::from_box(&[-1.0; 4], &[1.0; 4]).expect("box");
    let p4 = b4
        .intersect(&poly(
            4,
            &[
                (&[1.0, 1.0, 1.0, 1.0], 2.0),
                (&[1.0, -1.0, 0.5, 0.0], 1.0),
                (&[0.0, 1.0, -1.0, 1.0], 1.5),
            ],
        ))
        .expect("same dim");
    let q4 = Polytope::from_box(&[-0.5; 4], &[1.5; 4]).expect("box");
    let red4 = p4
        .intersect(&poly(
            4,
            &[
                (&[1.0, 0.0, 0.0, 0.0], 3.0),
                (&[1.0, 1.0, 1.0, 1.0], 5.0),
                (&[0.0, 0.0, 1.0, 1.0], 2.5),
            ],
        ))
        .expect("same dim");
    // mode m2 of the paper: x' = [0.3 0.1; 0 0.2] x + [0.1 0; 0 0.2] u + [0; 0.4]
    let map = AffineMap {
        a: DMatrix::from_row_slice(2, 2, &[0.3, 0.1, 0.0, 0.2]),
        b: DMatrix::from_row_slice(2, 2, &[0.1, 0.0, 0.0, 0.2]),
        f: DVector::from_vec(vec![0.0, 0.4]),
    };
    let u = Polytope::from_box(&[-0.25, -0.25], &[0.25, 0.25]).expect("box");
    let cell = Polytope::from_box(&[-1.0, 0.0], &[1.0, 2.0]).expect("box");
    let target = Polytope::from_box(&[-0.25, 0.3], &[0.5, 1.0]).expect("box");
    Fixtures {
        p2,
        q2,
        red2,
        p4,
        q4,
        red4,
        map,
        u,
        cell,
        target,
        cover2: cover(50, 2),
        cover3: cover(10, 3),
    }
}

type Op = Box<dyn Fn(&Fixtures) -> bool>;

fn op(f: impl Fn(&Fixtures) -> bool + 'static) -> Op {
    Box::new(f)
}

fn ops() -> Vec<(&'static str, Op)> {
    vec![
        (
            "2d/intersect",
            op(|f: &Fixtures| black_box(f.p2.intersect(&f.q2)).is_ok()),
        ),
        (
            "2d/intersect+reduce",
            op(|f: &Fixtures| {
                black_box(f.p2.intersect(&f.q2).and_then(|p| p.remove_redundancy())).is_ok()
            }),
        ),
        (
            "2d/remove_redundancy",
            op(|f: &Fixtures| black_box(f.red2.remove_redundancy()).is_ok()),
        ),
        (
            "2d/bounding_box",
            op(|f: &Fixtures| black_box(f.p2.bounding_box()).is_ok()),
        ),
        (
            "2d/volume",
            op(|f: &Fixtures| black_box(f.p2.volume()).is_ok()),
        ),
        (
            "2d/chebyshev",
            op(|f: &Fixtures| black_box(f.p2.chebyshev()).is_ok()),
        ),
        (
            "2d/is_full_dim",
            op(|f: &Fixtures| black_box(f.p2.is_full_dim()).is_ok()),
        ),
        (
            "2d/canonical_key",
            op(|f: &Fixtures| black_box(f.red2.canonical_key()).is_ok()),
        ),
        (
            "2d/diameter_euclid",
            op(|f: &Fixtures| black_box(f.p2.diameter_euclid()).is_ok()),
        ),
        (
            "2d/split_contract",
            op(|f: &Fixtures| black_box(f.p2.split(&SplitPolicy::default())).is_ok()),
        ),
        (
            "4d->2d/pre_with_input",
            op(|f: &Fixtures| black_box(f.target.pre_with_input(&f.map, &f.u)).is_ok()),
        ),
        (
            "4d->2d/pre_within",
            op(|f: &Fixtures| black_box(pre_within(&f.cell, &f.map, &f.u, &f.target)).is_ok()),
        ),
        (
            "4d->2d/input_set",
            op(|f: &Fixtures| black_box(input_set(&f.cell, &f.map, &f.u, &f.target)).is_ok()),
        ),
        (
            "4d/lifted_transition_full_dim",
            op(|f: &Fixtures| {
                black_box(lifted_transition_full_dim(&f.cell, &f.map, &f.u, &f.target)).is_ok()
            }),
        ),
        (
            "4d/intersect+reduce",
            op(|f: &Fixtures| {
                black_box(f.p4.intersect(&f.q4).and_then(|p| p.remove_redundancy())).is_ok()
            }),
        ),
        (
            "4d/remove_redundancy",
            op(|f: &Fixtures| black_box(f.red4.remove_redundancy()).is_ok()),
        ),
        (
            "4d/bounding_box",
            op(|f: &Fixtures| black_box(f.p4.bounding_box()).is_ok()),
        ),
        (
            "4d/volume",
            op(|f: &Fixtures| black_box(f.p4.volume()).is_ok()),
        ),
        (
            "4d/chebyshev",
            op(|f: &Fixtures| black_box(f.p4.chebyshev()).is_ok()),
        ),
        (
            "4d/is_full_dim",
            op(|f: &Fixtures| black_box(f.p4.is_full_dim()).is_ok()),
        ),
        (
            "2d/union_volume(50 cells)",
            op(|f: &Fixtures| black_box(union_volume(&f.cover2)).is_ok()),
        ),
        (
            "3d/union_volume(10 cells)",
            op(|f: &Fixtures| black_box(union_volume(&f.cover3)).is_ok()),
        ),
        (
            "4d/vertices",
            op(|f: &Fixtures| black_box(f.p4.vertices()).is_ok()),
        ),
        (
            "4d->2d/project",
            op(|f: &Fixtures| black_box(f.p4.project(2)).is_ok()),
        ),
        (
            "4d->3d/project",
            op(|f: &Fixtures| black_box(f.p4.project(3)).is_ok()),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let f = fixtures();
    let ops = ops();
    println!("LPs per operation:");
    for (name, run) in &ops {
        let before = lp_count_thread();
        assert!(run(&f), "{name} failed on its fixture");
        println!("  {name:<32} {}", lp_count_thread() - before);
    }
    // the machine is shared: the minimum over short batches is robust to other processes
    println!("minimum over 30 batches (µs per operation):");
    for (name, run) in &ops {
        let t0 = Instant::now();
        run(&f);
        let one = t0.elapsed().as_secs_f64().max(1e-7);
        let reps = ((2e-3 / one) as usize).clamp(1, 100_000);
        let mut best = f64::INFINITY;
        for _ in 0..30 {
            let t = Instant::now();
            for _ in 0..reps {
                run(&f);
            }
            best = best.min(t.elapsed().as_secs_f64() / reps as f64);
        }
        println!("  {name:<32} {:>10.2}", best * 1e6);
    }
    let mut g = c.benchmark_group("polytope");
    g.sample_size(20)
        .measurement_time(Duration::from_millis(800))
        .warm_up_time(Duration::from_millis(200));
    for (name, run) in &ops {
        g.bench_function(*name, |b| b.iter(|| run(&f)));
    }
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
