//! Hand-derived cases for the polytope library: every expected number below is worked out in
//! the comment next to it (boxes, simplices, the paper's working region).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use nalgebra::{DMatrix, DVector};
use pwac::polytope::{
    input_set, lifted_transition_full_dim, lp_count_thread as lp_count, pre_within, union_volume,
    AffineMap, HalfSpace, Norm, Polytope, PolytopeError, SplitPolicy,
};

fn rows(dim: usize, r: &[(&[f64], f64)]) -> Polytope {
    let v: Vec<HalfSpace> = r
        .iter()
        .map(|(a, b)| HalfSpace::new(a.to_vec(), *b))
        .collect();
    Polytope::from_rows(dim, &v).expect("finite rows")
}

fn simplex(n: usize) -> Polytope {
    // x_i >= 0, Σ x_i <= 1
    let mut r: Vec<HalfSpace> = (0..n)
        .map(|i| {
            let mut a = vec![0.0; n];
            a[i] = -1.0;
            HalfSpace::new(a, 0.0)
        })
        .collect();
    r.push(HalfSpace::new(vec![1.0; n], 1.0));
    Polytope::from_rows(n, &r).expect("finite rows")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn box_2d_measures() {
    let p = Polytope::from_box(&[0.0, 0.0], &[2.0, 1.0]).unwrap();
    assert!(close(p.volume().unwrap(), 2.0, 1e-12));
    let c = p.centroid().unwrap().unwrap();
    assert!(close(c[0], 1.0, 1e-12) && close(c[1], 0.5, 1e-12));
    let bb = p.bounding_box().unwrap();
    assert_eq!(bb.lo.as_slice(), &[0.0, 0.0]);
    assert_eq!(bb.hi.as_slice(), &[2.0, 1.0]);
    assert!(close(p.diameter_inf().unwrap(), 2.0, 1e-12));
    assert!(close(p.diameter_euclid().unwrap(), 5f64.sqrt(), 1e-12));
    let ball = p.chebyshev().unwrap().unwrap();
    assert!(close(ball.radius, 0.5, 1e-12));
    assert!(p.is_full_dim().unwrap());
    assert!(!p.is_empty().unwrap());
    let v = p.vertices().unwrap();
    assert_eq!(v.len(), 4);
    // counter-clockwise from the lexicographically smallest
    assert_eq!(v[0].as_slice(), &[0.0, 0.0]);
    assert_eq!(v[1].as_slice(), &[2.0, 0.0]);
}

#[test]
fn triangle_inradius_and_centroid() {
    let t = simplex(2);
    // area 1/2; inradius of the right isosceles triangle with legs 1: (a + b - c)/2
    assert!(close(t.volume().unwrap(), 0.5, 1e-12));
    let r = t.chebyshev().unwrap().unwrap().radius;
    assert!(close(r, (2.0 - 2f64.sqrt()) / 2.0, 1e-12));
    let c = t.centroid().unwrap().unwrap();
    assert!(close(c[0], 1.0 / 3.0, 1e-12) && close(c[1], 1.0 / 3.0, 1e-12));
}

#[test]
fn simplices_and_boxes_in_3d_and_4d() {
    // vol of the standard simplex is 1/n!, centroid 1/(n+1) per coordinate
    for (n, fact) in [(3usize, 6.0), (4, 24.0)] {
        let s = simplex(n);
        let before = lp_count();
        assert!(close(s.volume().unwrap(), 1.0 / fact, 1e-12), "n = {n}");
        assert_eq!(s.vertices().unwrap().len(), n + 1);
        let bb = s.bounding_box().unwrap();
        assert!(bb.hi.iter().all(|v| close(*v, 1.0, 1e-12)));
        // volumes, vertices and boxes of small bounded sets need no LP
        assert_eq!(lp_count(), before);
        // the centroid's full-dimensionality check: LP-free in 3-D (volume/surface bracket),
        // one Chebyshev LP in 4-D
        let c = s.centroid().unwrap().unwrap();
        assert_eq!(lp_count(), before + if n == 3 { 0 } else { 1 });
        for k in 0..n {
            assert!(close(c[k], 1.0 / (n as f64 + 1.0), 1e-12));
        }
    }
    let b = Polytope::from_box(&[0.0, -1.0, 2.0], &[1.0, 2.0, 4.0]).unwrap();
    assert!(close(b.volume().unwrap(), 6.0, 1e-12));
    let b4 = Polytope::from_box(&[0.0; 4], &[1.0, 2.0, 3.0, 0.5]).unwrap();
    assert!(close(b4.volume().unwrap(), 3.0, 1e-12));
    assert!(close(
        b4.diameter_euclid().unwrap(),
        (1.0f64 + 4.0 + 9.0 + 0.25).sqrt(),
        1e-12
    ));
    let ball = b4.chebyshev().unwrap().unwrap();
    assert!(close(ball.radius, 0.25, 1e-7));
}

#[test]
fn redundancy_and_canonical_form() {
    let p = rows(
        2,
        &[
            (&[1.0, 0.0], 1.0),
            (&[1.0, 1.0], 10.0), // far away: redundant
            (&[-1.0, 0.0], 0.0),
            (&[0.0, 1.0], 1.0),
            (&[0.0, 2.0], 2.0), // duplicate of the row before, scaled
            (&[0.0, -1.0], 0.0),
        ],
    );
    let r = p.remove_redundancy().unwrap();
    assert_eq!(r.n_rows(), 4);
    assert_eq!(r.b().as_slice(), &[1.0, 0.0, 1.0, 0.0]);
    let q = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert_eq!(p.canonical().unwrap(), q.canonical().unwrap());
    assert_eq!(p.canonical_key().unwrap(), q.canonical_key().unwrap());
    assert!(p.set_eq(&q).unwrap());
    let half = Polytope::from_box(&[0.0, 0.0], &[0.5, 1.0]).unwrap();
    assert!(q.contains(&half).unwrap());
    assert!(!half.contains(&q).unwrap());
    assert_ne!(half.canonical_key().unwrap(), q.canonical_key().unwrap());
}

#[test]
fn empty_lower_dimensional_and_unbounded() {
    let e = rows(
        2,
        &[(&[1.0, 0.0], 0.0), (&[-1.0, 0.0], -1.0), (&[0.0, 1.0], 1.0)],
    );
    assert!(e.is_empty().unwrap());
    assert!(!e.is_full_dim().unwrap());
    assert!(e.chebyshev().unwrap().is_none());
    assert_eq!(e.bounding_box(), Err(PolytopeError::Empty));
    assert_eq!(e.volume().unwrap(), 0.0);
    assert!(e.vertices().unwrap().is_empty());
    // a segment: non-empty, not full-dimensional, zero area
    let seg = rows(
        2,
        &[
            (&[0.0, 1.0], 0.0),
            (&[0.0, -1.0], 0.0),
            (&[1.0, 0.0], 1.0),
            (&[-1.0, 0.0], 0.0),
        ],
    );
    assert!(!seg.is_empty().unwrap());
    assert!(!seg.is_full_dim().unwrap());
    assert_eq!(seg.volume().unwrap(), 0.0);
    assert!(seg.centroid().unwrap().is_none());
    // a sliver of width 1e-9 is not full-dimensional, one of width 1e-3 is
    let thin = Polytope::from_box(&[0.0, 0.0], &[1.0, 1e-9]).unwrap();
    assert!(!thin.is_full_dim().unwrap());
    assert!(Polytope::from_box(&[0.0, 0.0], &[1.0, 1e-3])
        .unwrap()
        .is_full_dim()
        .unwrap());
    // unbounded
    let h = rows(2, &[(&[1.0, 0.0], 0.0)]);
    assert_eq!(h.bounding_box(), Err(PolytopeError::Unbounded));
    assert_eq!(h.volume(), Err(PolytopeError::Unbounded));
    assert!(h.is_full_dim().unwrap());
    assert!(h.chebyshev().unwrap().unwrap().radius.is_infinite());
    let h3 = rows(3, &[(&[1.0, 0.0, 0.0], 0.0), (&[0.0, 1.0, 0.0], 0.0)]);
    assert_eq!(h3.volume(), Err(PolytopeError::Unbounded));
    assert_eq!(h3.vertices(), Err(PolytopeError::Unbounded));
    // a strip in 3-D is empty although its recession cone is not trivial
    let e3 = rows(3, &[(&[1.0, 0.0, 0.0], 0.0), (&[-1.0, 0.0, 0.0], -1.0)]);
    assert!(e3.is_empty().unwrap());
    assert_eq!(e3.volume().unwrap(), 0.0);
}

#[test]
fn errors_are_values() {
    let bad = Polytope::new(
        DMatrix::from_element(1, 2, f64::NAN),
        DVector::from_element(1, 1.0),
    );
    assert_eq!(bad, Err(PolytopeError::NonFinite));
    let a = Polytope::from_box(&[0.0], &[1.0]).unwrap();
    let b = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert!(matches!(
        a.intersect(&b),
        Err(PolytopeError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        b.contains(&a),
        Err(PolytopeError::DimensionMismatch { .. })
    ));
    let five = Polytope::from_box(&[0.0; 5], &[1.0; 5]).unwrap();
    assert!(matches!(
        five.volume(),
        Err(PolytopeError::UnsupportedDimension { .. })
    ));
    assert!(matches!(
        b.split(&SplitPolicy::Contract {
            lambda: 0.0,
            norm: Norm::Euclid
        }),
        Err(PolytopeError::InvalidArgument(_))
    ));
}

/// `x' = x + u` in 2-D.
fn shift_map() -> AffineMap {
    AffineMap {
        a: DMatrix::identity(2, 2),
        b: DMatrix::identity(2, 2),
        f: DVector::zeros(2),
    }
}

#[test]
fn pre_images_and_input_sets() {
    let y = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let u = Polytope::from_box(&[-0.5, -0.5], &[0.5, 0.5]).unwrap();
    // {x : ∃u ∈ [-.5,.5]², x + u ∈ [0,1]²} = [-.5, 1.5]²
    let pre = y.pre_with_input(&shift_map(), &u).unwrap();
    assert!(pre
        .set_eq(&Polytope::from_box(&[-0.5, -0.5], &[1.5, 1.5]).unwrap())
        .unwrap());
    // x' = 2 x + 1 (no input): {x : 2x + 1 ∈ [0,1]²} = [-1/2, 0]²
    let pre0 = y
        .preimage(
            &(DMatrix::identity(2, 2) * 2.0),
            &DVector::from_element(2, 1.0),
        )
        .unwrap();
    assert!(pre0
        .set_eq(&Polytope::from_box(&[-0.5, -0.5], &[0.0, 0.0]).unwrap())
        .unwrap());
    // cell [0,1]², target [1,2]², U = [-1,1]²: V = {u : ∃x ∈ [0,1]², x+u ∈ [1,2]²} = [0,1]²
    let cell = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let target = Polytope::from_box(&[1.0, 1.0], &[2.0, 2.0]).unwrap();
    let big_u = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    let v = input_set(&cell, &shift_map(), &big_u, &target).unwrap();
    assert!(v.set_eq(&cell).unwrap());
    // and the cell part that can reach: all of it
    let w = pre_within(&cell, &shift_map(), &big_u, &target).unwrap();
    assert!(w.set_eq(&cell).unwrap());
    assert!(lifted_transition_full_dim(&cell, &shift_map(), &big_u, &target).unwrap());
    // a target out of reach: [3,4]² needs u >= 2
    let far = Polytope::from_box(&[3.0, 3.0], &[4.0, 4.0]).unwrap();
    assert!(!lifted_transition_full_dim(&cell, &shift_map(), &big_u, &far).unwrap());
    assert!(input_set(&cell, &shift_map(), &big_u, &far)
        .unwrap()
        .is_empty()
        .unwrap());
    // touching only: [2,3]² is reached only at x = 1, u = 1 (a point)
    let touch = Polytope::from_box(&[2.0, 2.0], &[3.0, 3.0]).unwrap();
    assert!(!lifted_transition_full_dim(&cell, &shift_map(), &big_u, &touch).unwrap());
}

#[test]
fn projection_of_a_simplex() {
    // the 3-simplex projects onto its first two coordinates as the 2-simplex
    let p = simplex(3).project(2).unwrap();
    assert!(p.set_eq(&simplex(2)).unwrap());
    // and onto the first coordinate as [0, 1]
    let q = simplex(4).project(1).unwrap();
    assert!(q
        .set_eq(&Polytope::from_box(&[0.0], &[1.0]).unwrap())
        .unwrap());
    // 4-D to 3-D goes through Fourier–Motzkin
    let r = simplex(4).project(3).unwrap();
    assert!(r.set_eq(&simplex(3)).unwrap());
    // an unbounded set: {(x, y) : y >= x, y <= 1} projected to x is x <= 1
    let u = rows(2, &[(&[1.0, -1.0], 0.0), (&[0.0, 1.0], 1.0)]);
    let px = u.project(1).unwrap();
    assert!(px.contains_point(&[1.0], 1e-9) && !px.contains_point(&[1.01], 0.0));
    assert!(px.contains_point(&[-1e6], 0.0));
}

#[test]
fn image_maps() {
    let sq = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    // rotation by 90° and shift by (1, 0): [0,1]² ↦ [0,1]²
    let rot = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
    let img = sq.image(&rot, &DVector::from_vec(vec![1.0, 0.0])).unwrap();
    assert!(img.set_eq(&sq).unwrap());
    // singular map (x, y) ↦ (x + y, 0): the segment [0, 2] × {0}
    let sing = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 0.0]);
    let seg = sq.image(&sing, &DVector::zeros(2)).unwrap();
    assert!(seg.contains_point(&[2.0, 0.0], 1e-9) && seg.contains_point(&[0.0, 0.0], 1e-9));
    assert!(!seg.contains_point(&[1.0, 0.01], 1e-9));
    assert!(!seg.is_full_dim().unwrap());
    // to 1-D: x + y over the square is [0, 2]
    let line = sq
        .image(
            &DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            &DVector::zeros(1),
        )
        .unwrap();
    assert!(line
        .set_eq(&Polytope::from_box(&[0.0], &[2.0]).unwrap())
        .unwrap());
}

#[test]
fn split_policies_on_the_paper_region() {
    let x = Polytope::from_box(&[-3.0, -2.0], &[3.0, 2.0]).unwrap();
    // bisect: the longest side is x1 (6 > 4), cut at x1 = 0
    let b = x.split(&SplitPolicy::Bisect).unwrap();
    assert_eq!(b.len(), 2);
    assert!(b[0]
        .set_eq(&Polytope::from_box(&[-3.0, -2.0], &[0.0, 2.0]).unwrap())
        .unwrap());
    assert!(b[1]
        .set_eq(&Polytope::from_box(&[0.0, -2.0], &[3.0, 2.0]).unwrap())
        .unwrap());
    // contract(0.8, euclid): Diam = √52 ≈ 7.21, bound 5.77; the halves have Diam 5: done
    let c = x.split(&SplitPolicy::default()).unwrap();
    assert_eq!(c.len(), 2);
    // a square ties: the last axis is cut
    let sq = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let s = sq.split(&SplitPolicy::Bisect).unwrap();
    assert!(s[0]
        .set_eq(&Polytope::from_box(&[0.0, 0.0], &[1.0, 0.5]).unwrap())
        .unwrap());
    // contract(0.5, inf) on the square: two rounds of cuts, four quarter squares in the order
    // (lower y: lower x, upper x), (upper y: lower x, upper x)
    let q = sq
        .split(&SplitPolicy::Contract {
            lambda: 0.5,
            norm: Norm::Inf,
        })
        .unwrap();
    assert_eq!(q.len(), 4);
    assert!(q[1]
        .set_eq(&Polytope::from_box(&[0.5, 0.0], &[1.0, 0.5]).unwrap())
        .unwrap());
    assert!(q[2]
        .set_eq(&Polytope::from_box(&[0.0, 0.5], &[0.5, 1.0]).unwrap())
        .unwrap());
}

#[test]
fn union_volumes_by_hand() {
    let a = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let b = Polytope::from_box(&[0.5, 0.5], &[1.5, 1.5]).unwrap();
    let c = Polytope::from_box(&[0.25, 0.0], &[0.75, 2.0]).unwrap();
    // |A ∪ B| = 1 + 1 - 1/4
    assert!(close(
        union_volume(&[a.clone(), b.clone()]).unwrap(),
        1.75,
        1e-12
    ));
    // inclusion–exclusion: |A|=1, |B|=1, |C|=1; A∩B=.25, A∩C=.5, B∩C=.25·1=.25, A∩B∩C=.25·.5
    let expect = 3.0 - 0.25 - 0.5 - 0.25 + 0.125;
    assert!(close(
        union_volume(&[a.clone(), b.clone(), c]).unwrap(),
        expect,
        1e-12
    ));
    // the same set twice counts once
    assert!(close(
        union_volume(&[a.clone(), a.clone()]).unwrap(),
        1.0,
        1e-12
    ));
    // 3-D: two unit cubes overlapping in half
    let c1 = Polytope::from_box(&[0.0; 3], &[1.0; 3]).unwrap();
    let c2 = Polytope::from_box(&[0.5, 0.0, 0.0], &[1.5, 1.0, 1.0]).unwrap();
    assert!(close(union_volume(&[c1, c2]).unwrap(), 1.5, 1e-12));
    // 1-D
    let i1 = Polytope::from_box(&[0.0], &[2.0]).unwrap();
    let i2 = Polytope::from_box(&[1.0], &[3.0]).unwrap();
    assert!(close(union_volume(&[i1, i2]).unwrap(), 3.0, 1e-12));
}

#[test]
fn lp_counts_of_general_operations() {
    // 4-D lifted test: one LP
    let cell = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let u = Polytope::from_box(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    let t = Polytope::from_box(&[1.0, 1.0], &[2.0, 2.0]).unwrap();
    let before = lp_count();
    assert!(lifted_transition_full_dim(&cell, &shift_map(), &u, &t).unwrap());
    assert_eq!(lp_count() - before, 1);
    // 2-D operations need none
    let before = lp_count();
    let p = cell.intersect(&t).unwrap();
    let _ = p.is_full_dim().unwrap();
    let _ = cell.remove_redundancy().unwrap();
    let _ = cell.bounding_box().unwrap();
    let _ = cell.chebyshev().unwrap();
    let _ = cell.volume().unwrap();
    let _ = input_set(&cell, &shift_map(), &u, &t).unwrap();
    let _ = t.pre_with_input(&shift_map(), &u).unwrap();
    assert_eq!(lp_count(), before);
}

#[test]
fn singular_maps_and_huge_coefficients() {
    let y = Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    let u = Polytope::from_box(&[-0.5, -0.5], &[0.5, 0.5]).unwrap();
    // x' = u + (0.75, 0.75): reachable from every x (u = (0, 0) lands inside), Pre = R²
    let reach_all = AffineMap {
        a: DMatrix::zeros(2, 2),
        b: DMatrix::identity(2, 2),
        f: DVector::from_element(2, 0.75),
    };
    let pre = y.pre_with_input(&reach_all, &u).unwrap();
    assert!(pre.contains_point(&[1e6, -1e6], 0.0));
    // x' = u + (3, 3): never in Y
    let never = AffineMap {
        f: DVector::from_element(2, 3.0),
        ..reach_all.clone()
    };
    assert!(y.pre_with_input(&never, &u).unwrap().is_empty().unwrap());
    // rank one: x' = (x1 + u1, u2): Pre = {x : x1 ∈ [-0.5, 1.5]}, x2 free
    let rank1 = AffineMap {
        a: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
        b: DMatrix::identity(2, 2),
        f: DVector::zeros(2),
    };
    let pre = y.pre_with_input(&rank1, &u).unwrap();
    assert!(pre.contains_point(&[1.5, 1e5], 1e-9) && pre.contains_point(&[-0.5, -1e5], 1e-9));
    assert!(!pre.contains_point(&[1.51, 0.0], 0.0) && !pre.contains_point(&[-0.51, 0.0], 0.0));
    // coefficients near the overflow limit of a sum of squares: the unit box scaled by 1e200
    let huge = Polytope::new(
        Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap().a() * 1e200,
        Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap().b() * 1e200,
    )
    .unwrap();
    assert!(close(huge.volume().unwrap(), 1.0, 1e-12));
    let tiny = Polytope::new(
        Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap().a() * 1e-200,
        Polytope::from_box(&[0.0, 0.0], &[1.0, 1.0]).unwrap().b() * 1e-200,
    )
    .unwrap();
    assert!(close(tiny.volume().unwrap(), 1.0, 1e-12));
}
