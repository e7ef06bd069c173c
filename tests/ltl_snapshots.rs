//! Snapshots of the automaton writers (JSON, DOT, HOA) for a handful of formulas and for the
//! specs of `examples/pola2013.pwa`, and of `pwac ltl` itself (output, diagnostics, exit
//! codes).

use pwac::emit::automaton::{automaton_dot, automaton_hoa, automaton_json};
use pwac::emit::to_string;
use pwac::ltl::{self, Automaton};
use std::path::Path;
use std::process::Command;

fn all_formats(a: &Automaton) -> String {
    format!(
        "{}\n{}\n{}",
        to_string(&automaton_json(a)),
        automaton_dot(a),
        automaton_hoa(a)
    )
}

#[test]
fn formula_automata() {
    for (name, src) in [
        ("eventually", "F p"),
        ("until_next", "p0 U (p1 & X(p2 U p3))"),
        ("both_values", "F p0 & F !p0"),
        ("sequence", "F(a & F(b & F c))"),
        ("strong_release", "a M (b | X c)"),
    ] {
        let f = pwac::syntax::parse_ltl(src).expect("valid formula");
        let t = ltl::translate(&f).expect("co-safe");
        let text = format!(
            "formula: {src}\nnnf: {}\n\n== nfa ==\n{}\n== dfa ==\n{}",
            t.nnf,
            all_formats(&t.nfa),
            all_formats(&t.dfa)
        );
        insta::assert_snapshot!(format!("ltl_formula_{name}"), text);
    }
}

#[test]
fn pola2013_specs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pola2013.pwa");
    let (program, _) =
        pwac::lower::compile_file(&path).unwrap_or_else(|e| panic!("{}", e.render("pola2013.pwa")));
    let system = &program.systems[0];
    let props: Vec<String> = system.regions.iter().map(|r| r.name.clone()).collect();
    for spec in &program.specs {
        let dfa = ltl::spec_dfa(&spec.body, &props).expect("the example's specs translate");
        let extra = match &spec.body {
            pwac::model::SpecBody::Runs(runs) => {
                format!(
                    "\n== region automaton ==\n{}",
                    all_formats(&ltl::from_runs(runs))
                )
            }
            pwac::model::SpecBody::Ltl(f) => {
                let t = ltl::translate(f).expect("co-safe");
                format!("\nnnf: {}\n\n== nfa ==\n{}", t.nnf, all_formats(&t.nfa))
            }
        };
        let text = format!(
            "spec: {}\n{extra}\n== dfa ==\n{}",
            spec.name,
            all_formats(&dfa)
        );
        insta::assert_snapshot!(format!("ltl_pola2013_{}", spec.name), text);
    }
}

fn pwac_ltl(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("ltl")
        .args(args)
        .output()
        .expect("the pwac binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli() {
    let (code, out, err) = pwac_ltl(&["F(p & X q)", "--emit", "hoa"]);
    assert_eq!((code, err.as_str()), (0, ""));
    insta::assert_snapshot!("ltl_cli_hoa", out);
    let (code, out, _) = pwac_ltl(&["p U q", "--automaton", "nfa", "--emit", "dot"]);
    assert_eq!(code, 0);
    insta::assert_snapshot!("ltl_cli_nfa_dot", out);
    let (code, out, err) = pwac_ltl(&["p & G (q -> F r)"]);
    assert_eq!((code, out.as_str()), (1, ""));
    insta::assert_snapshot!("ltl_cli_not_cosafe", err);
    let (code, out, err) = pwac_ltl(&["!(p U q) | (r W s)"]);
    assert_eq!((code, out.as_str()), (1, ""));
    insta::assert_snapshot!("ltl_cli_not_cosafe_twice", err);
    let (code, out, err) = pwac_ltl(&["p U"]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("pwac::syntax"), "{err}");
    let (code, _, _) = pwac_ltl(&["p", "--emit", "svg"]);
    assert_eq!(code, 2);
}
