//! Tests of the vertex-and-facet polytopes against independent constructions.

use super::*;

fn cube(n: usize) -> VPoly {
    let p = Polytope::from_box(&vec![-1.0; n], &vec![1.0; n]).expect("box");
    VPoly::from_bounded_rows(&p, 1.0)
        .expect("enumerates")
        .expect("full")
}

#[test]
fn cubes_have_their_vertices_facets_and_volume() {
    for n in 1..=6 {
        let c = cube(n);
        assert_eq!(c.vertices().len(), 1 << n, "n = {n}");
        assert_eq!(c.facets().len(), 2 * n);
        assert!((c.volume() - 2f64.powi(n as i32)).abs() < 1e-9, "n = {n}");
        assert!((c.diameter(true) - 2.0 * (n as f64).sqrt()).abs() < 1e-12);
    }
}

#[test]
fn a_clip_through_a_corner_and_a_sliver() {
    // x1 + x2 + x3 <= 0 halves the cube; a clip that leaves a sliver 1e-9 thick is
    // not full-dimensional; a clip through a vertex that keeps only the vertex is empty.
    let c = cube(3);
    let h = c
        .clip(&[HalfSpace::new(vec![1.0, 1.0, 1.0], 0.0)])
        .expect("clips")
        .expect("half");
    assert!((h.volume() - 4.0).abs() < 1e-9);
    assert_eq!(h.facets().len(), 7);
    let sliver = c
        .clip(&[HalfSpace::new(vec![1.0, 0.0, 0.0], -1.0 + 1e-9)])
        .expect("clips");
    assert!(sliver.is_none());
    let corner = c
        .clip(&[HalfSpace::new(vec![1.0, 1.0, 1.0], -3.0)])
        .expect("clips");
    assert!(corner.is_none());
    // the duplicate of a facet, and -0.0 right-hand sides, change nothing
    let same = c
        .clip(&[
            HalfSpace::new(vec![1.0, 0.0, 0.0], 1.0),
            HalfSpace::new(vec![-0.0, 0.0, -1.0], 1.0),
        ])
        .expect("clips")
        .expect("full");
    assert_eq!(same.vertices().len(), 8);
}

#[test]
fn projection_of_a_simplex_prism() {
    // {(x, u) : x ∈ [0, 1]^2, u ∈ [0, 1], x1 + x2 + u <= 1.5} projected to x
    let p = cube(3)
        .affine_image(
            &[0.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5],
            &[2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0],
            &[0.5, 0.5, 0.5],
        )
        .clip(&[HalfSpace::new(vec![1.0, 1.0, 1.0], 1.5)])
        .expect("clips")
        .expect("full");
    let q = p.project(2).expect("projects").expect("full");
    // x1 + x2 <= 1.5 within the unit square
    assert!((q.volume() - (1.0 - 0.125)).abs() < 1e-9, "{}", q.volume());
    assert_eq!(q.vertices().len(), 5);
}

#[test]
fn support_lps_and_the_vertex_projection_agree() {
    // a slanted 4-D set projected to 1 and 2 coordinates both ways
    let p = cube(4)
        .clip(&[
            HalfSpace::new(vec![1.0, 1.0, 1.0, 1.0], 1.5),
            HalfSpace::new(vec![-0.5, 1.0, 0.0, 2.0], 1.0),
            HalfSpace::new(vec![0.3, -1.0, 0.7, -1.0], 0.8),
        ])
        .expect("clips")
        .expect("full");
    for k in 1..=2 {
        let by_verts = p.project(k).expect("projects").expect("full");
        let by_lps = VPoly::project_by_support(&p.facets(), k, 1.0).expect("projects");
        let by_lps = by_lps.expect("full");
        assert_eq!(
            by_lps.vertices().len(),
            by_verts.vertices().len(),
            "k = {k}"
        );
        assert_eq!(by_lps.facets().len(), by_verts.facets().len(), "k = {k}");
        assert!(
            (by_lps.volume() - by_verts.volume()).abs() < 1e-6,
            "k = {k}"
        );
        for v in by_lps.vertices() {
            let near = by_verts.vertices().iter().any(|w| inf_dist(v, w) < 1e-6);
            assert!(
                near,
                "k = {k}: {v:?} is no vertex of {:?}",
                by_verts.vertices()
            );
        }
    }
    // a flat projection: None
    let flat = [
        HalfSpace::new(vec![1.0, 0.0, 0.0], 1.0),
        HalfSpace::new(vec![-1.0, 0.0, 0.0], 1.0),
        HalfSpace::new(vec![0.0, 1.0, 0.0], 1.0),
        HalfSpace::new(vec![0.0, -1.0, 0.0], 1.0),
        HalfSpace::new(vec![1.0, -1.0, 1.0], 0.0),
        HalfSpace::new(vec![-1.0, 1.0, 1.0], 0.0),
        HalfSpace::new(vec![0.0, 0.0, -1.0], 0.0),
    ];
    // x3 = 0 and x1 = x2: the projection onto (x1, x2) is a segment
    let r = VPoly::project_by_support(&flat, 2, 1.0).expect("projects");
    assert!(r.is_none());
}

/// The largest violation of `q`'s facets by a vertex of `p`: zero (up to round-off) when
/// `p ⊆ q`.
fn excess(p: &VPoly, q: &VPoly) -> f64 {
    p.vertices()
        .iter()
        .flat_map(|v| q.facets().into_iter().map(move |h| dot(&h.a, v) - h.b))
        .fold(0.0, f64::max)
}

#[test]
fn projections_by_support_lps_agree_with_the_lifted_vertices() {
    // `project_by_support` against an independent projection: every vertex of the lifted
    // set (every d-subset of its rows solved, `from_bounded_rows`) projected, and their
    // hull. Each result's vertices must satisfy the other's facets within TOL (both
    // ways: a facet lost by one shows as its vertex outside the other). On random lifted
    // sets of input sets (a box of inputs times a box of states, cut by coupling rows) and on nasty
    // ones: near-duplicate support points (coupling rows with tiny state coefficients,
    // so that LPs in different directions stop at nearly the same projected point),
    // thin slanted projections, and facets nearly parallel to an axis.
    const TOL: f64 = 1e-6;
    let mut r = lcg(17);
    let (mut checked, mut nasty) = (0, 0);
    for case in 0..240 {
        let k = 1 + case % 2;
        let d = k + 1 + (case / 2) % 4;
        let mut rows: Vec<HalfSpace> = Vec::new();
        for j in 0..d {
            let half = 0.2 + r();
            for sgn in [1.0, -1.0] {
                let mut a = vec![0.0; d];
                a[j] = sgn;
                rows.push(HalfSpace::new(a, half));
            }
        }
        let kind = case % 6;
        for _ in 0..1 + (r() * 4.0) as usize {
            let mut a: Vec<f64> = (0..d).map(|_| r() * 2.0 - 1.0).collect();
            match kind {
                // near-duplicate support points, 1e-7 to 1e-5 apart (closer ones merge
                // in the vertex enumeration)
                3 => {
                    let eps = 10f64.powi(-5 - (r() * 3.0) as i32);
                    a[k..].iter_mut().for_each(|v| *v *= eps);
                }
                // a facet nearly parallel to an axis
                4 => {
                    a[..k].iter_mut().for_each(|v| *v = 0.0);
                    a[k - 1] = 1.0;
                    a[0] += 1e-8 * r();
                }
                _ => {}
            }
            rows.push(HalfSpace::new(a, r() * 0.5));
        }
        if kind == 5 {
            // thin and slanted: |u_1 - 0.7 u_k - c · x| <= 1e-4
            let mut a: Vec<f64> = (0..d).map(|_| r() * 0.2 - 0.1).collect();
            a[0] = 1.0;
            if k == 2 {
                a[1] = -0.7;
            }
            let neg: Vec<f64> = a.iter().map(|v| -v).collect();
            rows.push(HalfSpace::new(a, 1e-4));
            rows.push(HalfSpace::new(neg, 1e-4));
        }
        let by_lps = VPoly::project_by_support(&rows, k, 1.0).expect("projects");
        let p = Polytope::from_rows(d, &rows).expect("rows");
        let by_verts = match VPoly::from_bounded_rows(&p, 1.0).expect("enumerates") {
            Some(l) => l.project(k).expect("projects"),
            None => None,
        };
        match (&by_lps, &by_verts) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                let (out, inn) = (excess(a, b), excess(b, a));
                assert!(
                    out <= TOL && inn <= TOL,
                    "case {case}, k = {k}, d = {d}: support {:?} vs vertices {:?} \
                     (excess {out:e} and {inn:e}), rows {rows:?}",
                    a.vertices(),
                    b.vertices()
                );
                checked += 1;
                nasty += usize::from(kind >= 3);
            }
            (a, b) => panic!("case {case}: support {a:?} vs vertices {b:?}, rows {rows:?}"),
        }
    }
    assert!(
        checked > 150 && nasty > 60,
        "only {checked} ({nasty} nasty)"
    );
}

#[test]
fn a_clip_in_a_product_projects_back() {
    // The same clips on a 7-D cube and on its product with a 3-D cube: projecting the
    // product back must give the same polytope.
    let rows = [
        HalfSpace::new(vec![1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0], 1.0),
        HalfSpace::new(vec![-1.0, 0.3, 0.0, 0.0, 0.2, 0.0, 1.0], 0.5),
    ];
    let small = cube(7).clip(&rows).expect("clips").expect("full");
    let lifted_rows: Vec<HalfSpace> = rows
        .iter()
        .map(|h| {
            let mut a = h.a.clone();
            a.extend([0.0; 3]);
            HalfSpace::new(a, h.b)
        })
        .collect();
    let big = cube(7)
        .product(&cube(3))
        .clip(&lifted_rows)
        .expect("clips")
        .expect("full");
    assert_eq!(big.vertices().len(), small.vertices().len() * 8);
    let back = big.project(7).expect("projects").expect("full");
    assert_eq!(back.vertices().len(), small.vertices().len());
    assert!((back.volume() - small.volume()).abs() < 1e-9 * small.volume());
}

/// A fixed LCG in `[0, 1)`.
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn hulls_of_projected_vertices_agree_with_elimination() {
    // Projections onto 1 and 2 coordinates (the hull of the projected vertices) against
    // Fourier–Motzkin elimination, on random clips of 3- to 5-D cubes.
    let mut r = lcg(5);
    let mut checked = 0;
    for n in 3..=5usize {
        for _ in 0..40 {
            let rows: Vec<HalfSpace> = (0..1 + (r() * 4.0) as usize)
                .map(|_| HalfSpace::new((0..n).map(|_| r() * 2.0 - 1.0).collect(), r() * 1.5 - 0.3))
                .collect();
            let Some(p) = cube(n).clip(&rows).expect("clips") else {
                continue;
            };
            for k in 1..=2 {
                let by_hull = p.project(k).expect("projects").expect("full");
                let by_fm = p.project_fm(k).expect("projects").expect("full");
                assert_eq!(
                    by_hull.vertices().len(),
                    by_fm.vertices().len(),
                    "k = {k} {rows:?}: {:?} vs {:?}",
                    by_hull.vertices(),
                    by_fm.vertices()
                );
                for x in by_hull.vertices() {
                    let near = by_fm.vertices().iter().any(|y| inf_dist(x, y) < 1e-9);
                    assert!(near, "{x:?} is no vertex of {:?}", by_fm.vertices());
                }
                assert_eq!(by_hull.facets().len(), by_fm.facets().len(), "{rows:?}");
                let (vh, vf) = (by_hull.volume(), by_fm.volume());
                assert!((vh - vf).abs() < 1e-9, "{rows:?}: {vh} vs {vf}");
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "only {checked} projections");
    // x' = [0.8 0; 0.2 0.2] x + [0.1 0; 0 0.2] u + [-2.5; 0] from a cell of the paper's
    // example into `x1' <= -1, x2' <= 0.7`: every input of U = [-0.25, 0.25]^2 works, but
    // the lifted vertices at u1 = 0.25 come out as 0.25 and 0.2499999999999993.
    let u = Polytope::from_box(&[-0.25, -0.25], &[0.25, 0.25]).expect("box");
    let x = Polytope::from_box(&[1.84375, 1.0], &[1.9062499999999996, 1.5]).expect("box");
    let u = VPoly::from_bounded_rows(&u, 3.0)
        .expect("enumerates")
        .expect("full");
    let x = VPoly::from_bounded_rows(&x, 3.0)
        .expect("enumerates")
        .expect("full");
    let lifted = u
        .product(&x)
        .clip(&[
            HalfSpace::new(vec![0.1, 0.0, 0.8, 0.0], 1.5),
            HalfSpace::new(vec![0.0, 0.2, 0.2, 0.2], 0.7),
            HalfSpace::new(vec![-0.1, 0.0, -0.8, 0.0], -0.5),
            HalfSpace::new(vec![0.0, -0.2, -0.2, -0.2], 0.0),
        ])
        .expect("clips")
        .expect("full");
    let inputs = lifted.project(2).expect("projects").expect("full");
    assert!(
        (inputs.volume() - 0.25).abs() < 1e-12,
        "{:?}",
        inputs.vertices()
    );
    assert_eq!(inputs.vertices().len(), 4);
}

#[test]
fn clips_agree_with_enumerating_every_subset_of_rows() {
    // The edge walk of `clip` against an independent vertex enumeration: every n-subset
    // of the clipped set's rows solved (`from_bounded_rows`), on random clips of cubes in
    // 2..=5 dimensions, with rows through vertices and duplicated facets among them.
    let mut r = lcg(11);
    let mut checked = 0;
    for n in 2..=5usize {
        for _ in 0..60 {
            let mut rows: Vec<HalfSpace> = Vec::new();
            for _ in 0..1 + (r() * 5.0) as usize {
                let a: Vec<f64> = (0..n).map(|_| r() * 2.0 - 1.0).collect();
                let b = match (r() * 4.0) as usize {
                    // through a vertex of the cube
                    0 => a.iter().map(|v| v.abs()).sum::<f64>() * (2.0 * r() - 1.0).signum(),
                    _ => r() * 1.5 - 0.5,
                };
                rows.push(HalfSpace::new(a, b));
            }
            if r() < 0.3 {
                // a facet of the cube again
                let mut a = vec![0.0; n];
                a[0] = 1.0;
                rows.push(HalfSpace::new(a, 1.0));
            }
            let walked = cube(n).clip(&rows).expect("clips");
            let mut all = rows.clone();
            for k in 0..n {
                for sgn in [1.0, -1.0] {
                    let mut a = vec![0.0; n];
                    a[k] = sgn;
                    all.push(HalfSpace::new(a, 1.0));
                }
            }
            let p = Polytope::from_rows(n, &all).expect("rows");
            let brute = VPoly::from_bounded_rows(&p, 1.0).expect("enumerates");
            match (walked, brute) {
                (None, None) => {}
                (Some(w), Some(e)) => {
                    assert_eq!(w.vertices().len(), e.vertices().len(), "n = {n}: {rows:?}");
                    // (matched by distance: a last-bit difference can swap the
                    // lexicographic order of two vertices)
                    for x in w.vertices() {
                        let near = e.vertices().iter().any(|y| inf_dist(x, y) < 1e-9);
                        assert!(near, "n = {n}: {x:?} is no vertex of {:?}", e.vertices());
                    }
                    assert_eq!(w.facets().len(), e.facets().len(), "n = {n}: {rows:?}");
                    let (vw, ve) = (w.volume(), e.volume());
                    assert!(
                        (vw - ve).abs() <= 1e-9 * ve.max(1.0),
                        "n = {n}: {vw} vs {ve}"
                    );
                    checked += 1;
                }
                (w, e) => panic!("n = {n}: {rows:?}: clip {w:?} vs enumeration {e:?}"),
            }
        }
    }
    assert!(checked > 100, "only {checked} full-dimensional clips");
}
