//! Property tests of the polytope library against independent computation, dimensions 1–4.
//!
//! Each case draws a seed; a small deterministic generator (splitmix64) turns it into a
//! polytope (random halfspaces around a random point inside a random box, boxes, or affine
//! images of the standard simplex). The checks use other means than the code under test:
//! sampled points against the raw H-representation, Monte Carlo volume estimates, the closed
//! forms for boxes and simplices, inclusion–exclusion, vertex sets against projected rows,
//! Chebyshev LPs on prisms against the exact 2-D radius. The proptest seed is fixed so runs
//! are reproducible.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use pwac::polytope::{
    input_set, lifted_transition_full_dim, pre_within, union_volume, AffineMap, HalfSpace, Norm,
    Polytope, Prepared, SplitPolicy, FULLDIM_TOL,
};

/// The rows of a test, as the library's half-spaces.
fn half_spaces(rows: &[(Vec<f64>, f64)]) -> Vec<HalfSpace> {
    rows.iter()
        .map(|(a, b)| HalfSpace::new(a.clone(), *b))
        .collect()
}

/// splitmix64, so that one proptest seed determines a whole case.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unif(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unif()
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.unif().max(1e-300), self.unif());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
    fn dir(&mut self, n: usize) -> Vec<f64> {
        loop {
            let d: Vec<f64> = (0..n).map(|_| self.normal()).collect();
            let l = d.iter().map(|v| v * v).sum::<f64>().sqrt();
            if l > 1e-3 {
                return d.iter().map(|v| v / l).collect();
            }
        }
    }
}

/// The case count and a fixed seed; `PROPTEST_CASES` and `PROPTEST_RNG_SEED` override them
/// for longer exploratory runs.
fn cfg(cases: u32) -> ProptestConfig {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    ProptestConfig {
        cases: env("PROPTEST_CASES").map_or(cases, |c| c as u32),
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(env("PROPTEST_RNG_SEED").unwrap_or(0x5eed_0001)),
        ..ProptestConfig::default()
    }
}

/// Random halfspaces `a · x <= a · c + r` around a centre `c`, inside a random box around `c`.
fn random_poly(rng: &mut Rng, n: usize) -> Polytope {
    let c: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for i in 0..n {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        rows.push((e.clone(), c[i] + rng.range(0.5, 2.0)));
        e[i] = -1.0;
        rows.push((e, -c[i] + rng.range(0.5, 2.0)));
    }
    for _ in 0..rng.range(1.0, 6.0) as usize {
        let d = rng.dir(n);
        let off = d.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>() + rng.range(0.1, 1.5);
        rows.push((d, off));
    }
    Polytope::from_rows(n, &half_spaces(&rows)).expect("finite")
}

/// `v0 + M Δ` for the standard simplex `Δ`: its vertices, and the polytope.
fn random_simplex(rng: &mut Rng, n: usize) -> (Vec<Vec<f64>>, Polytope, f64) {
    loop {
        let v0: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        let m = DMatrix::from_fn(n, n, |_, _| rng.range(-2.0, 2.0));
        let det = m.determinant();
        if det.abs() < 0.05 {
            continue;
        }
        let inv = m.clone().try_inverse().expect("det checked");
        // x = v0 + M y, y ∈ Δ  ⇔  -M⁻¹(x - v0) <= 0, 1ᵀ M⁻¹ (x - v0) <= 1
        let mut rows = Vec::new();
        let v0v = DVector::from_vec(v0.clone());
        let iv0 = &inv * &v0v;
        for i in 0..n {
            let a: Vec<f64> = (0..n).map(|j| -inv[(i, j)]).collect();
            rows.push((a, -iv0[i]));
        }
        let sum: Vec<f64> = (0..n).map(|j| (0..n).map(|i| inv[(i, j)]).sum()).collect();
        rows.push((sum, 1.0 + iv0.sum()));
        let mut verts = vec![v0.clone()];
        for j in 0..n {
            verts.push((0..n).map(|i| v0[i] + m[(i, j)]).collect());
        }
        let fact: f64 = (1..=n).map(|k| k as f64).product();
        return (
            verts,
            Polytope::from_rows(n, &half_spaces(&rows)).expect("finite"),
            det.abs() / fact,
        );
    }
}

/// Signed violation of the raw rows at `x` (positive: outside).
fn violation(p: &Polytope, x: &[f64]) -> f64 {
    let (a, b) = (p.a(), p.b());
    (0..p.n_rows())
        .map(|i| {
            let nrm = a.row(i).norm();
            let v: f64 = (0..p.dim()).map(|j| a[(i, j)] * x[j]).sum();
            (v - b[i]) / nrm
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn sample_box(rng: &mut Rng, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    lo.iter().zip(hi).map(|(l, h)| rng.range(*l, *h)).collect()
}

proptest! {
    #![proptest_config(cfg(96))]

    /// The synthesis overlap test `Prepared::meets_full_dim` (normalised rows kept, a box
    /// filter in front) answers exactly as building `P ∩ Q` and testing it: on random pairs,
    /// on boxes that share a face, and on boxes that overlap by a few multiples of
    /// `FULLDIM_TOL` (where the box filter's threshold lies), shifted by a random translation.
    #[test]
    fn prepared_overlap_agrees(seed in any::<u64>(), n in 1usize..=4) {
        let mut rng = Rng(seed);
        let mut pairs = Vec::new();
        for _ in 0..4 {
            pairs.push((random_poly(&mut rng, n), random_poly(&mut rng, n)));
        }
        for &gap in &[0.0, 0.1, 0.25, 0.5, 1.0, 3.0, 30.0] {
            let lo: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + rng.range(0.5, 2.0)).collect();
            let axis = (rng.unif() * n as f64) as usize % n;
            let mut lo2: Vec<f64> = (0..n).map(|k| rng.range(lo[k] - 1.0, lo[k] + 0.2)).collect();
            let mut hi2: Vec<f64> = (0..n).map(|k| rng.range(hi[k] - 0.2, hi[k] + 1.0)).collect();
            // The second box starts `gap * FULLDIM_TOL` before the first one ends on `axis`.
            lo2[axis] = hi[axis] - gap * FULLDIM_TOL;
            hi2[axis] = lo2[axis] + rng.range(0.5, 2.0);
            pairs.push((
                Polytope::from_box(&lo, &hi).unwrap(),
                Polytope::from_box(&lo2, &hi2).unwrap(),
            ));
        }
        for (p, q) in &pairs {
            let exact = p.intersect(q).unwrap().is_full_dim().unwrap();
            let (pp, pq) = (Prepared::new(p).unwrap(), Prepared::new(q).unwrap());
            prop_assert_eq!(pp.meets_full_dim(&pq).unwrap(), exact);
        }
    }

    /// Membership of sampled points: the raw rows, the irredundant rows and the canonical form
    /// agree away from the boundary; vertices satisfy the rows and are tight on `n` of them.
    #[test]
    fn membership_agrees(seed in any::<u64>(), n in 1usize..=4) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, n);
        let red = p.remove_redundancy().unwrap();
        let can = p.canonical().unwrap();
        let bb = p.bounding_box().unwrap();
        let lo: Vec<f64> = bb.lo.iter().map(|v| v - 0.5).collect();
        let hi: Vec<f64> = bb.hi.iter().map(|v| v + 0.5).collect();
        for _ in 0..200 {
            let x = sample_box(&mut rng, &lo, &hi);
            let v = violation(&p, &x);
            if v.abs() < 1e-6 { continue; }
            prop_assert_eq!(red.contains_point(&x, 0.0), v < 0.0);
            prop_assert_eq!(can.contains_point(&x, 0.0), v < 0.0);
        }
        for v in p.vertices().unwrap() {
            prop_assert!(violation(&p, v.as_slice()) < 1e-9);
            for k in 0..n {
                prop_assert!(v[k] >= bb.lo[k] - 1e-9 && v[k] <= bb.hi[k] + 1e-9);
            }
        }
        // the bounding box is tight: every side is attained by a vertex
        let verts = p.vertices().unwrap();
        for k in 0..n {
            prop_assert!(verts.iter().any(|v| (v[k] - bb.hi[k]).abs() < 1e-9));
            prop_assert!(verts.iter().any(|v| (v[k] - bb.lo[k]).abs() < 1e-9));
        }
    }

    /// Volumes against Monte Carlo in the bounding box (within 4σ), and the centroid against
    /// the sample mean (within 5σ per coordinate).
    #[test]
    fn volume_vs_monte_carlo(seed in any::<u64>(), n in 1usize..=4) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, n);
        let vol = p.volume().unwrap();
        let bb = p.bounding_box().unwrap();
        let bvol: f64 = (0..n).map(|k| bb.hi[k] - bb.lo[k]).product();
        let samples = 4000;
        let mut hits = 0usize;
        let mut sum = vec![0.0; n];
        let mut sumsq = vec![0.0; n];
        for _ in 0..samples {
            let x = sample_box(&mut rng, bb.lo.as_slice(), bb.hi.as_slice());
            if violation(&p, &x) <= 0.0 {
                hits += 1;
                for k in 0..n { sum[k] += x[k]; sumsq[k] += x[k] * x[k]; }
            }
        }
        let ph = hits as f64 / samples as f64;
        // σ of the estimate, with p shrunk towards 1/2 (Laplace) so that p̂ = 0 or 1 still has
        // a positive spread
        let pl = (hits as f64 + 1.0) / (samples as f64 + 2.0);
        let sigma = bvol * (pl * (1.0 - pl) / samples as f64).sqrt();
        prop_assert!((vol - ph * bvol).abs() <= 4.0 * sigma + 1e-9,
            "vol {} vs MC {} ± {}", vol, ph * bvol, sigma);
        if hits > 100 {
            let c = p.centroid().unwrap().unwrap();
            for k in 0..n {
                let mean = sum[k] / hits as f64;
                let var = (sumsq[k] / hits as f64 - mean * mean).max(0.0);
                let se = (var / hits as f64).sqrt();
                // 5σ: four coordinates per case, and this check is in addition to the volume's
                prop_assert!((c[k] - mean).abs() <= 5.0 * se + 1e-9,
                    "centroid {} vs mean {} ± {}", c[k], mean, se);
            }
        }
    }

    /// Exact formulas: boxes (product of sides, centre) and simplices (|det M| / n!, vertex
    /// mean, n + 1 vertices).
    #[test]
    fn volume_closed_forms(seed in any::<u64>(), n in 1usize..=4) {
        let mut rng = Rng(seed);
        let lo: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 1.0)).collect();
        let hi: Vec<f64> = lo.iter().map(|l| l + rng.range(0.01, 3.0)).collect();
        let b = Polytope::from_box(&lo, &hi).unwrap();
        let exact: f64 = lo.iter().zip(&hi).map(|(l, h)| h - l).product();
        prop_assert!((b.volume().unwrap() - exact).abs() <= 1e-10 * exact.max(1.0));
        let c = b.centroid().unwrap().unwrap();
        for k in 0..n { prop_assert!((c[k] - 0.5 * (lo[k] + hi[k])).abs() < 1e-10); }
        prop_assert_eq!(b.vertices().unwrap().len(), 1 << n);
        let (verts, s, svol) = random_simplex(&mut rng, n);
        let v = s.volume().unwrap();
        prop_assert!((v - svol).abs() <= 1e-9 * svol.max(1.0), "{} vs {}", v, svol);
        let c = s.centroid().unwrap().unwrap();
        for k in 0..n {
            let mean = verts.iter().map(|p| p[k]).sum::<f64>() / (n as f64 + 1.0);
            prop_assert!((c[k] - mean).abs() < 1e-8);
        }
        let sv = s.vertices().unwrap();
        prop_assert_eq!(sv.len(), n + 1);
        for v in &verts {
            prop_assert!(sv.iter().any(|w| (0..n).all(|k| (w[k] - v[k]).abs() < 1e-8)));
        }
        // Euclidean diameter of a simplex: the longest edge
        let mut d: f64 = 0.0;
        for i in 0..=n { for j in 0..i {
            d = d.max((0..n).map(|k| (verts[i][k] - verts[j][k]).powi(2)).sum::<f64>().sqrt());
        }}
        prop_assert!((s.diameter(Norm::Euclid).unwrap() - d).abs() < 1e-8);
    }

    /// Projection of a 3-D or 4-D polytope: every row of the projection is valid for every
    /// projected vertex and tight at one of them, and every vertex of the projection is the
    /// projection of a vertex (so the rows describe exactly the hull of the projected vertices).
    #[test]
    fn projection_vs_vertices(seed in any::<u64>(), n in 3usize..=4, k in 1usize..=3) {
        let mut rng = Rng(seed);
        let k = k.min(n - 1);
        let p = random_poly(&mut rng, n);
        let verts = p.vertices().unwrap();
        let q = p.project(k).unwrap();
        let (a, b) = (q.a(), q.b());
        for i in 0..q.n_rows() {
            let nrm = a.row(i).norm();
            let vals: Vec<f64> = verts.iter()
                .map(|v| ((0..k).map(|j| a[(i, j)] * v[j]).sum::<f64>() - b[i]) / nrm)
                .collect();
            let mx = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(mx.abs() < 1e-7, "row {} max slack {}", i, mx);
        }
        for w in q.vertices().unwrap() {
            prop_assert!(verts.iter().any(|v| (0..k).all(|j| (v[j] - w[j]).abs() < 1e-7)));
        }
    }

    /// Pre-images with input elimination against brute force over `(x, u)`: a sampled `x`
    /// with a sampled `u ∈ U` landing in `Y` lies in Pre(Y); a sampled `x` deep inside Pre(Y)
    /// has a `u` (checked as non-emptiness of a 2-D set of inputs, a different code path).
    /// `pre_within` equals `cell ∩ Pre`, and input sets agree with sampled inputs.
    #[test]
    fn pre_image_vs_sampling(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let map = AffineMap {
            a: DMatrix::from_fn(2, 2, |_, _| rng.range(-1.0, 1.0)),
            b: DMatrix::from_fn(2, 2, |_, _| rng.range(-1.0, 1.0)),
            f: DVector::from_fn(2, |_, _| rng.range(-0.5, 0.5)),
        };
        let u = Polytope::from_box(&[-0.5, -0.5], &[0.5, 0.5]).unwrap();
        let y = random_poly(&mut rng, 2);
        let pre = y.pre_with_input(&map, &u).unwrap();
        let cell = random_poly(&mut rng, 2);
        let within = pre_within(&cell, &map, &u, &y).unwrap();
        prop_assert!(within.set_eq(&cell.intersect(&pre).unwrap()).unwrap());
        let bb = cell.bounding_box().unwrap();
        for _ in 0..60 {
            let x = sample_box(&mut rng, bb.lo.as_slice(), bb.hi.as_slice());
            let xv = DVector::from_vec(x.clone());
            // u-set {u ∈ U : B u ∈ Y - A x - f}
            let shifted = DVector::from_vec(y.b().iter().copied().collect::<Vec<_>>())
                - y.a() * (&map.a * &xv + &map.f);
            let uset = Polytope::new(y.a() * &map.b, shifted).unwrap().intersect(&u).unwrap();
            let reach = !uset.is_empty().unwrap();
            let inside = pre.contains_point(&x, 1e-9);
            // brute force: a grid of inputs
            let mut grid_hit = false;
            for i in 0..=20 { for j in 0..=20 {
                let uu = DVector::from_vec(vec![-0.5 + i as f64 / 20.0, -0.5 + j as f64 / 20.0]);
                let next = &map.a * &xv + &map.b * &uu + &map.f;
                if y.contains_point(next.as_slice(), 0.0) { grid_hit = true; }
            }}
            if grid_hit { prop_assert!(inside); }
            if violation(&pre, &x) < -1e-6 { prop_assert!(reach); }
            if violation(&pre, &x) > 1e-6 { prop_assert!(!reach); }
        }
        // input sets: a sampled input lands in Y from some x ∈ cell iff it is in V
        let v = input_set(&cell, &map, &u, &y).unwrap();
        for _ in 0..40 {
            let uu = sample_box(&mut rng, &[-0.5, -0.5], &[0.5, 0.5]);
            let uv = DVector::from_vec(uu.clone());
            let shifted = DVector::from_vec(y.b().iter().copied().collect::<Vec<_>>())
                - y.a() * (&map.b * &uv + &map.f);
            let xset = Polytope::new(y.a() * &map.a, shifted).unwrap().intersect(&cell).unwrap();
            let viol = violation(&v, &uu);
            if viol < -1e-6 { prop_assert!(!xset.is_empty().unwrap()); }
            if viol > 1e-6 { prop_assert!(xset.is_empty().unwrap()); }
        }
        // the lifted test implies a full-dimensional pre-image part
        if lifted_transition_full_dim(&cell, &map, &u, &y).unwrap() {
            prop_assert!(!within.is_empty().unwrap());
        }
    }

    /// Three-dimensional states with two inputs (Fourier–Motzkin with two eliminations and
    /// Chernikov's rule): membership of sampled states in Pre(Y) agrees with the non-emptiness
    /// of their input sets (2-D, a different code path), and `pre_within` equals `cell ∩ Pre`.
    #[test]
    fn pre_image_3d_state(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let map = AffineMap {
            a: DMatrix::from_fn(3, 3, |_, _| rng.range(-1.0, 1.0)),
            b: DMatrix::from_fn(3, 2, |_, _| rng.range(-1.0, 1.0)),
            f: DVector::from_fn(3, |_, _| rng.range(-0.5, 0.5)),
        };
        let u = Polytope::from_box(&[-0.5, -0.5], &[0.5, 0.5]).unwrap();
        let y = random_poly(&mut rng, 3);
        let pre = y.pre_with_input(&map, &u).unwrap();
        let cell = random_poly(&mut rng, 3);
        let within = pre_within(&cell, &map, &u, &y).unwrap();
        prop_assert!(within.set_eq(&cell.intersect(&pre).unwrap()).unwrap());
        let bb = cell.bounding_box().unwrap();
        for _ in 0..40 {
            let x = sample_box(&mut rng, bb.lo.as_slice(), bb.hi.as_slice());
            let xv = DVector::from_vec(x.clone());
            let shifted = DVector::from_vec(y.b().iter().copied().collect::<Vec<_>>())
                - y.a() * (&map.a * &xv + &map.f);
            let uset = Polytope::new(y.a() * &map.b, shifted).unwrap().intersect(&u).unwrap();
            let v = violation(&pre, &x);
            if v < -1e-6 { prop_assert!(!uset.is_empty().unwrap()); }
            if v > 1e-6 { prop_assert!(uset.is_empty().unwrap()); }
        }
    }

    /// Canonical forms are invariant under row permutation, positive row scaling (factors
    /// 1e-6 … 1e6), duplicated rows and added redundant rows.
    #[test]
    fn canonical_invariance(seed in any::<u64>(), n in 1usize..=4) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, n);
        let key = p.canonical_key().unwrap();
        let mut rows: Vec<(Vec<f64>, f64)> = (0..p.n_rows())
            .map(|i| ((0..n).map(|j| p.a()[(i, j)]).collect(), p.b()[i]))
            .collect();
        rows.push(rows[0].clone());
        let d = rng.dir(n);
        rows.push((d, 100.0));
        let mut rows: Vec<(Vec<f64>, f64)> = rows.into_iter().map(|(a, b)| {
            let s = 10f64.powf(rng.range(-6.0, 6.0));
            (a.iter().map(|v| v * s).collect(), b * s)
        }).collect();
        for i in (1..rows.len()).rev() {
            let j = (rng.next() % (i as u64 + 1)) as usize;
            rows.swap(i, j);
        }
        let q = Polytope::from_rows(n, &half_spaces(&rows)).unwrap();
        prop_assert_eq!(q.canonical_key().unwrap(), key);
        prop_assert!(q.set_eq(&p).unwrap());
        // and the volume does not depend on the representation either
        let (vp, vq) = (p.volume().unwrap(), q.volume().unwrap());
        prop_assert!((vp - vq).abs() <= 1e-9 * vp.max(1.0));
    }

    /// Split pieces cover the parent, overlap only on faces, lie inside it and meet the
    /// contraction bound.
    #[test]
    fn split_pieces(seed in any::<u64>(), n in 1usize..=3, euclid in any::<bool>(),
                    lambda in 0.3f64..0.95) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, n);
        let norm = if euclid { Norm::Euclid } else { Norm::Inf };
        let pol = SplitPolicy::Contract { lambda, norm };
        let pieces = p.split(&pol).unwrap();
        let d0 = p.diameter(norm).unwrap();
        let vol = p.volume().unwrap();
        let sum: f64 = pieces.iter().map(|q| q.volume().unwrap()).sum();
        prop_assert!((sum - vol).abs() <= 1e-9 * vol.max(1.0), "{} vs {}", sum, vol);
        let uni = union_volume(&pieces).unwrap();
        prop_assert!((uni - vol).abs() <= 1e-9 * vol.max(1.0));
        for q in &pieces {
            prop_assert!(p.contains(q).unwrap());
            prop_assert!(q.diameter(norm).unwrap() <= lambda * d0 * (1.0 + 1e-9));
            prop_assert!(q.is_full_dim().unwrap());
        }
        for i in 0..pieces.len() { for j in 0..i {
            prop_assert!(!pieces[i].intersect(&pieces[j]).unwrap().is_full_dim().unwrap());
        }}
        // split is deterministic
        prop_assert_eq!(p.split(&pol).unwrap(), pieces);
    }

    /// The union volume against inclusion–exclusion on two or three random polytopes.
    #[test]
    fn union_vs_inclusion_exclusion(seed in any::<u64>(), n in 1usize..=3, k in 2usize..=3) {
        let mut rng = Rng(seed);
        let ps: Vec<Polytope> = (0..k).map(|_| random_poly(&mut rng, n)).collect();
        let v = |q: &Polytope| q.volume().unwrap();
        let mut ie = 0.0;
        for mask in 1u32..(1 << k) {
            let mut acc: Option<Polytope> = None;
            for (i, pi) in ps.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    acc = Some(match acc { None => pi.clone(), Some(a) => a.intersect(pi).unwrap() });
                }
            }
            let sign = if mask.count_ones() % 2 == 1 { 1.0 } else { -1.0 };
            ie += sign * v(&acc.expect("mask is non-empty"));
        }
        let u = union_volume(&ps).unwrap();
        prop_assert!((u - ie).abs() <= 1e-9 * ie.max(1.0), "{} vs {}", u, ie);
    }

    /// The union volume of six to ten random polytopes against Monte Carlo (within 4σ).
    #[test]
    fn union_vs_monte_carlo(seed in any::<u64>(), n in 1usize..=3, k in 6usize..=10) {
        let mut rng = Rng(seed);
        let ps: Vec<Polytope> = (0..k).map(|_| random_poly(&mut rng, n)).collect();
        let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
        for p in &ps {
            let bb = p.bounding_box().unwrap();
            for j in 0..n { lo[j] = lo[j].min(bb.lo[j]); hi[j] = hi[j].max(bb.hi[j]); }
        }
        let bvol: f64 = (0..n).map(|j| hi[j] - lo[j]).product();
        let samples = 4000;
        let hits = (0..samples).filter(|_| {
            let x = sample_box(&mut rng, &lo, &hi);
            ps.iter().any(|p| violation(p, &x) <= 0.0)
        }).count();
        let pl = (hits as f64 + 1.0) / (samples as f64 + 2.0);
        let sigma = bvol * (pl * (1.0 - pl) / samples as f64).sqrt();
        let est = hits as f64 / samples as f64 * bvol;
        let u = union_volume(&ps).unwrap();
        prop_assert!((u - est).abs() <= 4.0 * sigma, "{} vs MC {} ± {}", u, est, sigma);
    }

    /// The exact 2-D Chebyshev radius against the Chebyshev LP of the prism `P × [-10, 10]`
    /// (3-D, so the LP path), and full-dimensionality of thin boxes at the threshold.
    #[test]
    fn chebyshev_2d_vs_lp(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, 2);
        let r2 = p.chebyshev().unwrap().unwrap();
        prop_assert!(violation(&p, r2.center.as_slice()) <= -r2.radius + 1e-9);
        let mut rows: Vec<(Vec<f64>, f64)> = (0..p.n_rows())
            .map(|i| (vec![p.a()[(i, 0)], p.a()[(i, 1)], 0.0], p.b()[i]))
            .collect();
        rows.push((vec![0.0, 0.0, 1.0], 10.0));
        rows.push((vec![0.0, 0.0, -1.0], 10.0));
        let prism = Polytope::from_rows(3, &half_spaces(&rows)).unwrap();
        let r3 = prism.chebyshev().unwrap().unwrap();
        prop_assert!((r2.radius - r3.radius).abs() < 1e-6 * r2.radius.max(1.0),
            "{} vs {}", r2.radius, r3.radius);
        // a box [c0-1, c0+1] × [c1-w, c1+w] has radius w and Chebyshev centres (x, c1) for
        // every |x - c0| <= 1 - w, so the scale max(1, ‖c‖∞ + r) lies between the two values
        // below: it must be full-dimensional above the larger and not below the smaller
        let c = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let w = 10f64.powf(rng.range(-9.0, -5.0));
        let thin = Polytope::from_box(&[c[0] - 1.0, c[1] - w], &[c[0] + 1.0, c[1] + w]).unwrap();
        let lo_scale = ((c[0].abs() - 1.0).max(0.0).max(c[1].abs()) + w).max(1.0);
        let hi_scale = ((c[0].abs() + 1.0).max(c[1].abs()) + w).max(1.0);
        let fd = thin.is_full_dim().unwrap();
        if w > 1.001e-7 * hi_scale { prop_assert!(fd, "w {}", w); }
        if w < 0.999e-7 * lo_scale { prop_assert!(!fd, "w {}", w); }
    }

    /// Full-dimensionality of thin 3-D boxes and slabs cut from random polytopes: the LP-free
    /// volume/surface bracket agrees with the Chebyshev LP of the same set embedded in 4-D.
    #[test]
    fn full_dim_3d_vs_lp(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let c = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let w = 10f64.powf(rng.range(-9.0, -5.0));
        let thin = Polytope::from_box(
            &[c[0] - 1.0, c[1] - 1.0, c[2] - w],
            &[c[0] + 1.0, c[1] + 1.0, c[2] + w],
        ).unwrap();
        let lo_scale = ((c[0].abs() - 1.0).max(0.0).max((c[1].abs() - 1.0).max(0.0)).max(c[2].abs()) + w).max(1.0);
        let hi_scale = ((c[0].abs() + 1.0).max(c[1].abs() + 1.0).max(c[2].abs()) + w).max(1.0);
        let fd = thin.is_full_dim().unwrap();
        if w > 1.001e-7 * hi_scale { prop_assert!(fd, "w {}", w); }
        if w < 0.999e-7 * lo_scale { prop_assert!(!fd, "w {}", w); }
        // a slab of width 2w through a random polytope, against the LP radius of its prism
        let p = random_poly(&mut rng, 3);
        let ch = p.chebyshev().unwrap().unwrap();
        let d = rng.dir(3);
        let off: f64 = d.iter().zip(ch.center.iter()).map(|(a, b)| a * b).sum();
        let neg: Vec<f64> = d.iter().map(|v| -v).collect();
        let slab = p.intersect(&Polytope::from_rows(3, &half_spaces(&[(d.clone(), off + w), (neg, -off + w)])).unwrap()).unwrap();
        let mut rows: Vec<(Vec<f64>, f64)> = (0..slab.n_rows())
            .map(|i| (vec![slab.a()[(i, 0)], slab.a()[(i, 1)], slab.a()[(i, 2)], 0.0], slab.b()[i]))
            .collect();
        rows.push((vec![0.0, 0.0, 0.0, 1.0], 10.0));
        rows.push((vec![0.0, 0.0, 0.0, -1.0], 10.0));
        let r4 = Polytope::from_rows(4, &half_spaces(&rows)).unwrap().chebyshev().unwrap().unwrap();
        let scale4 = (r4.center.iter().take(3).fold(0.0f64, |m, v| m.max(v.abs())) + r4.radius).max(1.0);
        let fd = slab.is_full_dim().unwrap();
        // away from the threshold (the centre, hence the scale, is not unique) they agree
        if r4.radius > 1.1e-7 * 6.0f64.max(scale4) { prop_assert!(fd); }
        if r4.radius < 0.9e-7 { prop_assert!(!fd); }
    }

    /// Degenerate inputs: equality-constrained (lower-dimensional) sets, nearly parallel
    /// facets and huge/tiny coefficients.
    #[test]
    fn degenerate_inputs(seed in any::<u64>(), n in 2usize..=4) {
        let mut rng = Rng(seed);
        let p = random_poly(&mut rng, n);
        let cheb = p.chebyshev().unwrap().unwrap();
        // a hyperplane through the Chebyshev centre makes a lower-dimensional set
        let d = rng.dir(n);
        let off: f64 = d.iter().zip(cheb.center.iter()).map(|(a, b)| a * b).sum();
        let neg: Vec<f64> = d.iter().map(|v| -v).collect();
        let flat = p.intersect(&Polytope::from_rows(n, &half_spaces(&[(d.clone(), off), (neg, -off)])).unwrap()).unwrap();
        prop_assert!(!flat.is_empty().unwrap());
        prop_assert!(!flat.is_full_dim().unwrap());
        prop_assert!(flat.volume().unwrap().abs() < 1e-9);
        // a facet tilted by 1e-7 next to a facet: volume vs the untilted set
        let e = rng.dir(n);
        let mut tilt = d.clone();
        for (t, x) in tilt.iter_mut().zip(&e) { *t += 1e-7 * x; }
        let cut = Polytope::from_rows(n, &half_spaces(&[(d.clone(), off + 0.3), (tilt, off + 0.3)])).unwrap();
        let q = p.intersect(&cut).unwrap();
        let q0 = p.intersect(&Polytope::from_rows(n, &half_spaces(&[(d.clone(), off + 0.3)])).unwrap()).unwrap();
        let (vq, vq0) = (q.volume().unwrap(), q0.volume().unwrap());
        prop_assert!((vq - vq0).abs() <= 1e-5 * vq0.max(1e-3), "{} vs {}", vq, vq0);
        // rows scaled by 1e-6 … 1e6 give the same volume and vertices
        let rows: Vec<(Vec<f64>, f64)> = (0..p.n_rows()).map(|i| {
            let s = 10f64.powf(rng.range(-6.0, 6.0));
            ((0..n).map(|j| p.a()[(i, j)] * s).collect(), p.b()[i] * s)
        }).collect();
        let ps = Polytope::from_rows(n, &half_spaces(&rows)).unwrap();
        let (v1, v2) = (p.volume().unwrap(), ps.volume().unwrap());
        prop_assert!((v1 - v2).abs() <= 1e-9 * v1.max(1.0));
        prop_assert_eq!(p.vertices().unwrap().len(), ps.vertices().unwrap().len());
    }
}

/// Coefficients that stress the engine: zeros, units, ordinary values, and extremes.
fn nasty(rng: &mut Rng) -> f64 {
    match rng.next() % 8 {
        0 => 0.0,
        1 => 1.0,
        2 => -1.0,
        3 => rng.range(-1e-6, 1e-6),
        4 => rng.range(-1e6, 1e6),
        5 => {
            if rng.next().is_multiple_of(2) {
                1e-300
            } else {
                1e300
            }
        }
        _ => rng.range(-3.0, 3.0),
    }
}

proptest! {
    #![proptest_config(cfg(200))]

    /// No operation panics (or loops) on arbitrary finite rows, in dimensions 0–5: each
    /// returns a value or an error.
    #[test]
    fn never_panics(seed in any::<u64>(), n in 0usize..=5, m in 0usize..=9) {
        let mut rng = Rng(seed);
        let rows: Vec<(Vec<f64>, f64)> = (0..m)
            .map(|_| ((0..n).map(|_| nasty(&mut rng)).collect(), nasty(&mut rng)))
            .collect();
        let p = Polytope::from_rows(n, &half_spaces(&rows)).unwrap();
        let q = random_poly(&mut rng, n.max(1));
        let _ = p.chebyshev();
        let _ = p.is_full_dim();
        let _ = p.is_empty();
        let _ = p.bounding_box();
        let _ = p.diameter(Norm::Euclid);
        let _ = p.diameter(Norm::Inf);
        let _ = p.remove_redundancy();
        let _ = p.canonical_key();
        let _ = p.vertices();
        let _ = p.volume();
        let _ = p.centroid();
        let _ = p.split(&SplitPolicy::Bisect);
        let _ = p.split(&SplitPolicy::default());
        let _ = p.project(n / 2);
        let _ = p.contains(&p);
        let _ = union_volume(&[p.clone(), p.clone()]);
        if n == q.dim() {
            let _ = p.set_eq(&q);
            let _ = q.contains(&p);
            let _ = union_volume(&[p.clone(), q.clone()]);
        }
        if n >= 1 {
            let a = DMatrix::from_fn(n, n, |_, _| nasty(&mut rng));
            let f = DVector::from_fn(n, |_, _| nasty(&mut rng));
            let _ = p.image(&a, &f);
            let _ = p.preimage(&a, &f);
            let map = AffineMap { a: a.clone(), b: DMatrix::from_fn(n, 1, |_, _| nasty(&mut rng)), f };
            let u = Polytope::from_box(&[-1.0], &[1.0]).unwrap();
            let _ = p.pre_with_input(&map, &u);
            let _ = input_set(&p, &map, &u, &p);
            let _ = lifted_transition_full_dim(&p, &map, &u, &p);
            let _ = pre_within(&p, &map, &u, &p);
        }
    }
}
