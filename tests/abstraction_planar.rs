//! The planar fast path's kernel against the general polytope operations on random data: intersections of
//! random convex polygons with random half-planes (area against the engine's volume,
//! full-dimensionality against the engine's Chebyshev test), including slivers around the
//! full-dimensionality threshold, and Minkowski sums against vertex sums.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::polytope::polygon::{minkowski, polygon_polytope, Polygon, PLANAR_EPS};
use pwac::polytope::{HalfSpace, Polytope, FULLDIM_TOL};

struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn random_polygon(rng: &mut XorShift) -> Polygon {
    let pts: Vec<[f64; 2]> = (0..8).map(|_| [rng.next(), rng.next()]).collect();
    Polygon {
        v: pwac::polytope::polygon::hull(pts, PLANAR_EPS),
    }
}

#[test]
fn clip_and_full_dim_agree_with_the_engine() {
    let mut rng = XorShift(0x2545_F491_4F6C_DD1D);
    let mut fulls = 0;
    for _ in 0..500 {
        let p = random_polygon(&mut rng);
        let a = [rng.next(), rng.next()];
        let b = 0.3 * rng.next();
        let q = p.clip(a, b, PLANAR_EPS);
        let engine = polygon_polytope(&p)
            .expect("polytope")
            .intersect(&Polytope::from_rows(2, &[HalfSpace::new(a.to_vec(), b)]).expect("row"))
            .expect("meet");
        let full = engine.is_full_dim().expect("full dim");
        assert_eq!(q.is_full_dim(FULLDIM_TOL), full, "{p:?} ∩ {a:?}·x <= {b}");
        if full {
            fulls += 1;
            let v = engine.volume().expect("volume");
            assert!((q.area() - v).abs() < 1e-9, "area {} vs {v}", q.area());
        }
    }
    assert!(fulls > 100);
}

#[test]
fn slivers_around_the_threshold() {
    // Rectangles [0, 1] × [0, w]: inradius w / 2, full-dimensional iff w / 2 > FULLDIM_TOL.
    for w in [1e-3, 1e-5, 3e-7, 2.2e-7, 1.8e-7, 1e-7, 1e-9, 0.0] {
        let p = Polygon::from_box([0.0, 0.0], [1.0, w]).cleaned(PLANAR_EPS);
        let e = Polytope::from_box(&[0.0, 0.0], &[1.0, w]).expect("box");
        assert_eq!(
            p.is_full_dim(FULLDIM_TOL),
            e.is_full_dim().expect("full dim"),
            "w = {w}"
        );
        assert_eq!(p.is_full_dim(FULLDIM_TOL), w / 2.0 > FULLDIM_TOL, "w = {w}");
    }
    // Thin triangles, where the area/perimeter sandwich leaves the decision to the exact
    // inradius.
    for h in [5e-7, 3e-7, 2.5e-7, 1e-7] {
        let p = Polygon {
            v: vec![[0.0, 0.0], [1.0, 0.0], [0.5, h]],
        };
        let e = polygon_polytope(&p).expect("polytope");
        assert_eq!(
            p.is_full_dim(FULLDIM_TOL),
            e.is_full_dim().expect("full dim"),
            "h = {h}"
        );
    }
}

#[test]
fn minkowski_sums_contain_every_vertex_sum() {
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    for _ in 0..200 {
        let p = random_polygon(&mut rng);
        let q = random_polygon(&mut rng);
        let s = Polygon {
            v: minkowski(&p.v, &q.v, PLANAR_EPS),
        };
        let sp = polygon_polytope(&s).expect("polytope");
        for a in &p.v {
            for b in &q.v {
                assert!(sp.contains_point(&[a[0] + b[0], a[1] + b[1]], 1e-9));
            }
        }
        // Every vertex of the sum is a sum of vertices.
        for v in &s.v {
            assert!(p.v.iter().any(|a| {
                q.v.iter().any(|b| {
                    (a[0] + b[0] - v[0]).abs() < 1e-12 && (a[1] + b[1] - v[1]).abs() < 1e-12
                })
            }));
        }
    }
}

/// The reproduction of the silent mode loss: a mode whose domain starts with a row that
/// repeats a bound of X (`x1 >= 0` with X = [0, 10]², lowered to `-x1 <= -0`) lost all its
/// cells to a hull that sorted `-0.0` before `0.0`. Both row orders must give the same cover,
/// with cells in both modes and no remainder, in both backends.
#[test]
fn a_domain_repeating_a_bound_of_x_keeps_its_mode() {
    use pwac::abstraction::{build_with, BackendChoice, BuildOptions};
    let src = |dom: &str| {
        format!(
            "system s {{
                state x1 in [0, 10], x2 in [0, 10];
                input u1 in [-1, 1], u2 in [-1, 1];
                region goal = {{ 8 <= x1 <= 10, 8 <= x2 <= 10 }};
                mode bottom on {{ x2 <= 5 }} {{ x' = x + u; }}
                mode top on {dom} {{ x' = x + u; }}
            }}"
        )
    };
    let mut covers = Vec::new();
    for dom in [
        "{ x1 >= 0, x2 >= 5 }",
        "{ x2 >= 5, x1 >= 0 }",
        "{ 0 <= x1 <= 10, 5 <= x2 <= 10 }",
    ] {
        let prog = pwac::lower::compile_str("s.pwa", &src(dom)).expect("compiles");
        let sys = &prog.systems[0];
        for choice in [BackendChoice::Auto, BackendChoice::Engine] {
            let a = build_with(sys, &BuildOptions::order(1), choice).expect("builds");
            assert_eq!(a.remainder, None, "{dom} {choice:?}: X is covered");
            for mode in 0..2 {
                assert!(
                    a.cells.iter().any(|c| c.mode == mode),
                    "{dom} {choice:?}: mode {mode} has no cell"
                );
            }
            let total: f64 = a.orders[0].states as f64;
            assert_eq!(
                total, 4.0,
                "{dom} {choice:?}: X_0 is bottom, top ∖ goal, goal"
            );
            let mut vols: Vec<(usize, i64)> = a
                .cells
                .iter()
                .map(|c| (c.mode, (c.volume * 1e6).round() as i64))
                .collect();
            vols.sort();
            covers.push(vols);
        }
    }
    assert!(
        covers.windows(2).all(|w| w[0] == w[1]),
        "same cover for every row order"
    );
}
