//! The paper's example (Pola & Di Benedetto, Section VII), shared by the paper tests: built
//! by hand from the paper's matrices, or parsed from `examples/pola2013.pwa` once the front
//! end provides it.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use pwac::model::{AbstractionSettings, ControllerSettings, Mode, Region, System};
use pwac::polytope::{AffineMap, HalfSpace, Polytope};

fn bx(lo: [f64; 2], hi: [f64; 2]) -> Polytope {
    Polytope::from_box(&lo, &hi).expect("a box")
}

fn mode(name: &str, dom: Polytope, x: &Polytope, a: [f64; 4], b: [f64; 4], f: [f64; 2]) -> Mode {
    // Domain rows as written, then X's rows (as the lowering does).
    let mut rows = Vec::new();
    for p in [&dom, x] {
        for r in 0..p.n_rows() {
            rows.push(HalfSpace::new(vec![p.a()[(r, 0)], p.a()[(r, 1)]], p.b()[r]));
        }
    }
    Mode {
        name: name.into(),
        domain: Polytope::from_rows(2, &rows).expect("rows"),
        map: AffineMap {
            a: DMatrix::from_row_slice(2, 2, &a),
            b: DMatrix::from_row_slice(2, 2, &b),
            f: DVector::from_row_slice(&f),
        },
        when: None,
        continuous: None,
    }
}

/// The system of the paper's Section VII, as `examples/pola2013.pwa` writes it.
pub fn pola2013() -> System {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/pola2013.pwa");
    let (prog, _) =
        pwac::lower::compile_file(std::path::Path::new(path)).expect("the example compiles");
    prog.systems.into_iter().next().expect("one system")
}

/// The same system built by hand from the paper's matrices (independent of the front end).
pub fn pola2013_by_hand() -> System {
    let x = bx([-3.0, -2.0], [3.0, 2.0]);
    let r1 = bx([-3.0, 0.0], [-1.0, 2.0]);
    let r2 = bx([-1.0, 0.0], [1.0, 2.0]);
    let r3 = bx([1.0, 0.0], [3.0, 2.0]);
    let r4 = bx([-3.0, -2.0], [3.0, 0.0]);
    let modes = vec![
        mode(
            "m1",
            r1.clone(),
            &x,
            [0.5, 0.0, 0.0, -0.5],
            [0.0; 4],
            [3.0, 0.7],
        ),
        mode(
            "m2",
            r2.clone(),
            &x,
            [0.3, 0.1, 0.0, 0.2],
            [0.1, 0.0, 0.0, 0.2],
            [0.0, 0.4],
        ),
        mode(
            "m3",
            r3.clone(),
            &x,
            [0.8, 0.0, 0.2, 0.2],
            [0.1, 0.0, 0.0, 0.2],
            [-2.5, 0.0],
        ),
        mode(
            "m4",
            r4.clone(),
            &x,
            [0.2, 0.0, 0.0, 0.2],
            [0.5, 0.0, 0.0, 0.5],
            [1.7, 1.0],
        ),
    ];
    let regions = [("X1", r1), ("X2", r2), ("X3", r3), ("X4", r4)]
        .into_iter()
        .map(|(n, p)| Region {
            name: n.into(),
            pieces: vec![p],
        })
        .collect();
    System {
        name: "pola2013".into(),
        state_vars: vec!["x1".into(), "x2".into()],
        input_vars: vec!["u1".into(), "u2".into()],
        x,
        u: bx([-0.25, -0.25], [0.25, 0.25]),
        regions,
        modes,
        abstraction: AbstractionSettings {
            order: Some(4),
            ..Default::default()
        },
        controller: ControllerSettings::default(),
        disturbance: None,
        switch: None,
        sample: None,
    }
}
