//! The checks and the abstraction judge volume at one scale, the system's (the largest
//! coordinate of X's box, at least 1): a mode domain that `pwac check` accepts always has
//! cells in A_0, with either backend, and one it rejects never does.
//!
//! The fixture is a thin corner triangle `{x1 >= o, x2 >= o, x1 + x2 <= 2 o + eps}` whose
//! inradius is known in closed form, `eps / (2 + √2)`, so the expected verdict
//! (`inradius > FULLDIM_TOL × scale`) is computed independently of the engine. Before the
//! checks used the system's scale they judged such a domain by its own size, accepted it, and
//! the abstraction then dropped the mode silently.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "a test stops on a broken fixture by panicking"
)]

use pwac::abstraction::{build_with, BackendChoice, BuildOptions};
use pwac::polytope::FULLDIM_TOL;

/// A system over `X = [-h, h]^2` cut into four modes around the corner `(o, o)`; `tiny` is
/// the triangle of side `eps`.
fn source(h: f64, o: f64, eps: f64) -> String {
    let c = 2.0 * o + eps;
    format!(
        "system s {{
    state x1 in [-{h}, {h}], x2 in [-{h}, {h}];
    input u1 in [-1, 1], u2 in [-1, 1];
    mode a on {{ x1 <= {o} }} {{ x' = 0.5 x + u; }}
    mode b on {{ x1 >= {o}, x2 <= {o} }} {{ x' = 0.5 x + u; }}
    mode tiny on {{ x1 >= {o}, x2 >= {o}, x1 + x2 <= {c} }} {{ x' = 0.5 x + u; }}
    mode c on {{ x1 >= {o}, x2 >= {o}, x1 + x2 >= {c} }} {{ x' = 0.5 x + u; }}
}}"
    )
}

/// Does the checked system have cells of mode `tiny` in A_0 with this backend?
fn tiny_has_cells(src: &str, choice: BackendChoice) -> Option<bool> {
    let prog = pwac::lower::compile_str("s.pwa", src).ok()?;
    let sys = prog.systems.into_iter().next().expect("a system");
    let tiny = sys
        .modes
        .iter()
        .position(|m| m.name == "tiny")
        .expect("mode");
    let abs = build_with(&sys, &BuildOptions::order(0), choice).expect("builds");
    Some(abs.cells.iter().any(|c| c.mode == tiny))
}

#[test]
fn a_domain_the_checks_accept_has_cells_and_one_they_reject_is_an_error() {
    let mut accepted = 0;
    let mut rejected = 0;
    // X's half-side (the scale), the corner's offset from the origin (far from it the
    // domain's own extent is large, near it small), and the triangle's side against the
    // threshold side `(2 + √2) × FULLDIM_TOL × scale`.
    for h in [1.0, 10.0, 1000.0] {
        for o in [0.0, 0.25 * h] {
            for factor in [0.1, 0.5, 0.8, 1.25, 2.0, 10.0] {
                let threshold = (2.0 + 2f64.sqrt()) * FULLDIM_TOL * h;
                let eps = factor * threshold;
                let src = source(h, o, eps);
                let expect = eps / (2.0 + 2f64.sqrt()) > FULLDIM_TOL * h;
                let checked = pwac::lower::compile_str("s.pwa", &src);
                match &checked {
                    Ok(_) => accepted += 1,
                    Err(_) => rejected += 1,
                }
                assert_eq!(
                    checked.is_ok(),
                    expect,
                    "h = {h}, o = {o}, eps = {eps:e}: the checks {} the domain",
                    if checked.is_ok() {
                        "accepted"
                    } else {
                        "rejected"
                    }
                );
                if let Err(errors) = &checked {
                    assert!(
                        errors.iter().all(|e| e
                            .code()
                            .is_some_and(|c| c.to_string() == "pwac::lower::empty_mode_domain")),
                        "h = {h}, o = {o}, eps = {eps:e}: rejected for another reason"
                    );
                    continue;
                }
                for choice in [BackendChoice::Auto, BackendChoice::Engine] {
                    assert_eq!(
                        tiny_has_cells(&src, choice),
                        Some(true),
                        "h = {h}, o = {o}, eps = {eps:e}, {choice:?}: an accepted mode lost"
                    );
                }
            }
        }
    }
    // Both verdicts occur, so the threshold was crossed.
    assert!(accepted > 0 && rejected > 0, "{accepted} / {rejected}");
}
