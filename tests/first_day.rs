//! What a new user hit on a first day with the language: juxtaposition of a constant and
//! `(…)` is a product, the chain warning, an empty file, a byte-order mark, a file that is not
//! UTF-8. (The diagnostics themselves are in the error corpus, `tests/err/`.)
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::day_support;

use day_support::model;
use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    day_support::tmp("first_day", name)
}

fn check(path: &std::path::Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("check")
        .arg(path)
        .output()
        .expect("pwac runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `dt (1 + r)` and `A (x - xr)` are products, equal to the forms written with `*`, and to
/// the numbers computed by hand.
#[test]
fn a_constant_before_a_parenthesis_multiplies() {
    let system = |dynamics: &str| {
        format!(
            "system s {{ state x1 in [0, 4], x2 in [0, 4]; input u1 in [-1, 1], u2 in [-1, 1];
               const dt = 0.1; const r = 2; const A = [0.5 0.25; 0 0.5]; const xr = [1; 2];
               mode m on {{ x1 <= 4 }} {{ {dynamics} }} }}"
        )
    };
    let juxt = model(&system("x' = A (x - xr) + dt (1 + r) u;"));
    let star = model(&system("x' = A * (x - xr) + dt * (1 + r) * u;"));
    let (mj, ms) = (&juxt.systems[0].modes[0].map, &star.systems[0].modes[0].map);
    assert_eq!(mj.a, ms.a);
    assert_eq!(mj.b, ms.b);
    assert_eq!(mj.f, ms.f);
    // By hand: A = [0.5 0.25; 0 0.5], B = 0.3 I, f = -A xr = -[0.5 + 0.5; 1].
    assert_eq!(mj.a[(0, 1)], 0.25);
    assert!((mj.b[(0, 0)] - 0.3).abs() < 1e-15 && mj.b[(0, 1)] == 0.0);
    assert!((mj.f[0] + 1.0).abs() < 1e-15 && (mj.f[1] + 1.0).abs() < 1e-15);
    // A scalar constant, per variable.
    let p = model(
        "system t { state p in [0, 1]; input w in [0, 1]; const dt = 0.1; const r = 2;
           mode m on { p <= 1 } { p' = 0.5 p + dt (1 + r); } }",
    );
    assert!((p.systems[0].modes[0].map.f[0] - 0.3).abs() < 1e-15);
    // The built-in functions are still calls.
    let q = model(
        "system t { state p in [0, 1]; input w in [0, 1];
           mode m on { p <= 1 } { p' = 0.5 p + max(0.1, 0.2); } }",
    );
    assert_eq!(q.systems[0].modes[0].map.f[0], 0.2);
}

#[test]
fn a_chain_with_variables_at_its_ends_warns_and_still_compiles() {
    let f = tmp("chain.pwa");
    std::fs::write(
        &f,
        "system s { state x1 in [0, 5], x2 in [0, 5]; input u in [-1, 1];
           region goal = { x1 >= 3 x2 >= 0 };
           mode m on { x1 <= 5 } { x1' = 0.5 x1 + u; x2' = 0.5 x2; } }\n",
    )
    .unwrap();
    let (code, err) = check(&f);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("pwac::sema::suspicious_chain"), "{err}");
    assert!(err.contains("x1 >= 3, x2 >= 0"), "{err}");
    // The normal chain is silent.
    std::fs::write(
        &f,
        "system s { state x1 in [0, 5], x2 in [0, 5]; input u in [-1, 1];
           region goal = { 0 <= x1 + x2 <= 3 };
           mode m on { x1 <= 5 } { x1' = 0.5 x1 + u; x2' = 0.5 x2; } }\n",
    )
    .unwrap();
    let (code, err) = check(&f);
    assert_eq!((code, err.as_str()), (0, ""));
    let _ = std::fs::remove_file(&f);
}

#[test]
fn an_empty_file_is_an_error() {
    for (name, text) in [
        ("empty.pwa", ""),
        ("comments.pwa", "// only\n/* comments */\n"),
    ] {
        let f = tmp(name);
        std::fs::write(&f, text).unwrap();
        let (code, err) = check(&f);
        assert_eq!(code, 1, "{name}: {err}");
        assert!(err.contains("pwac::sema::empty_file"), "{name}: {err}");
        let _ = std::fs::remove_file(&f);
    }
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let f = tmp("bom.pwa");
    let body = "system s { state p in [0, 1]; input w in [0, 1];\n mode m on { p <= 1 } { p' = 0.5 p; } }\n";
    std::fs::write(&f, format!("\u{FEFF}{body}")).unwrap();
    let (code, err) = check(&f);
    assert_eq!((code, err.as_str()), (0, ""));
    // An error after the mark still points at the right place.
    std::fs::write(&f, "\u{FEFF}system s { state p in [0, 1] }\n").unwrap();
    let (code, err) = check(&f);
    assert_eq!(code, 1);
    assert!(err.contains("bom.pwa:1:30"), "{err}");
    let _ = std::fs::remove_file(&f);
}

#[test]
fn a_file_that_is_not_utf8_gets_its_own_diagnostic() {
    let f = tmp("latin1.pwa");
    let mut bytes = b"system s {\n  state p in [0, 1]; // r".to_vec();
    bytes.push(0xE9); // `é` in Latin-1
    bytes.extend_from_slice(b"sum\n}\n");
    std::fs::write(&f, bytes).unwrap();
    let (code, err) = check(&f);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("pwac::lower::not_utf8"), "{err}");
    assert!(err.contains("byte 0xE9 on line 2"), "{err}");
    assert!(!err.contains("check the path"), "{err}");
    let _ = std::fs::remove_file(&f);
}
