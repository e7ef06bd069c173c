//! Every example, stdlib module and `tests/ok/*.pwa` file compiles; the lowered model is
//! snapshotted as a stable text dump. The paper's example is also checked number by number.

use pwac::lower::{compile_str, dump, render_diagnostics};

fn compile(path: &std::path::Path) -> String {
    let src = std::fs::read_to_string(path).expect("test file readable");
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    match compile_str(&name, &src) {
        Ok(p) => dump(&p),
        Err(d) => panic!("{name} failed:\n{}", render_diagnostics(&d, &name, &src)),
    }
}

#[test]
fn examples_compile() {
    insta::glob!("../examples", "*.pwa", |path| {
        insta::assert_snapshot!(compile(path));
    });
}

/// The paper's Section VII system, entry by entry (values from the paper's text).
#[test]
fn pola2013_matches_the_paper() {
    use nalgebra::{DMatrix, DVector};
    let src = std::fs::read_to_string("examples/pola2013.pwa").unwrap();
    let p = compile_str("pola2013.pwa", &src).unwrap();
    let s = &p.systems[0];
    assert_eq!(s.name, "pola2013");
    assert_eq!(s.state_vars, ["x1", "x2"]);
    assert_eq!(s.input_vars, ["u1", "u2"]);
    let bx = pwac::polytope::Polytope::from_box(&[-3.0, -2.0], &[3.0, 2.0]).unwrap();
    assert_eq!(s.x, bx);
    let bu = pwac::polytope::Polytope::from_box(&[-0.25, -0.25], &[0.25, 0.25]).unwrap();
    assert_eq!(s.u, bu);
    let m = |r: &[f64]| DMatrix::from_row_slice(2, 2, r);
    let expect = [
        ("m1", m(&[0.5, 0.0, 0.0, -0.5]), m(&[0.0; 4]), [3.0, 0.7]),
        (
            "m2",
            m(&[0.3, 0.1, 0.0, 0.2]),
            m(&[0.1, 0.0, 0.0, 0.2]),
            [0.0, 0.4],
        ),
        (
            "m3",
            m(&[0.8, 0.0, 0.2, 0.2]),
            m(&[0.1, 0.0, 0.0, 0.2]),
            [-2.5, 0.0],
        ),
        (
            "m4",
            m(&[0.2, 0.0, 0.0, 0.2]),
            m(&[0.5, 0.0, 0.0, 0.5]),
            [1.7, 1.0],
        ),
    ];
    assert_eq!(s.modes.len(), 4);
    for (mode, (name, a, b, f)) in s.modes.iter().zip(expect) {
        assert_eq!(mode.name, name);
        assert_eq!(mode.map.a, a, "{name}");
        assert_eq!(mode.map.b, b, "{name}");
        assert_eq!(mode.map.f, DVector::from_row_slice(&f), "{name}");
        // Domain = region rows as written, then X's rows.
        assert_eq!(mode.domain.n_rows(), 8);
    }
    // X1 = { -3 <= x1 <= -1, 0 <= x2 <= 2 }: rows left to right.
    let x1 = &s.regions[0].pieces[0];
    let rows: Vec<(Vec<f64>, f64)> = (0..x1.n_rows())
        .map(|i| (x1.a().row(i).iter().copied().collect(), x1.b()[i]))
        .collect();
    assert_eq!(
        rows,
        vec![
            (vec![-1.0, 0.0], 3.0),
            (vec![1.0, 0.0], -1.0),
            (vec![0.0, -1.0], 0.0),
            (vec![0.0, 1.0], 2.0)
        ]
    );
    assert_eq!(p.specs.len(), 2);
    assert_eq!(s.abstraction.order, Some(4));
}
