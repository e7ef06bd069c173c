//! The back-end error corpus: every `tests/err_back/*.pwa` file starts with
//!
//! ```text
//! // code: pwac::…
//! // exit: N
//! // args: compile {file} --out-dir {out} …
//! ```
//!
//! and running `pwac` with those arguments (`{file}` the corpus file, `{out}` a fresh
//! directory `target/err_back/NAME`) must exit with `N` and report that code, with a help line; its stderr is
//! snapshotted. Every code of the back end (`pwac::abstraction`, `::synthesis`, `::polytope`,
//! `::ltl`, `::io`, `::cli`, `::simulate`) has a file here, or is listed in [`NOT_TRIGGERABLE`] with the
//! reason no input reaches it.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Codes that no file and flags can trigger, and why.
const NOT_TRIGGERABLE: &[(&str, &str)] = &[
    (
        "pwac::abstraction::empty",
        "lowering rejects a file whose mode domains do not cover X (`pwac::lower::uncovered`)",
    ),
    (
        "pwac::abstraction::setting",
        "sema checks the file's settings (`pwac::sema::bad_setting`) and the CLI `--precision`",
    ),
    (
        "pwac::abstraction::geometry",
        "a polytope failure on checked, bounded, full-dimensional input: a solver breakdown",
    ),
    (
        "pwac::synthesis::polytope",
        "a polytope failure on the cells of a built abstraction: a solver breakdown",
    ),
    (
        "pwac::synthesis::not_a_dfa",
        "the automata of `ltl` are complete DFAs by construction",
    ),
    (
        "pwac::synthesis::unknown_proposition",
        "sema checks that every proposition of a spec is a region of its system",
    ),
    (
        "pwac::synthesis::empty_grid",
        "the argument parser rejects `--inputs-grid 0` (a usage error)",
    ),
    (
        "pwac::ltl::unknown_proposition",
        "sema checks that every proposition of a spec is a region of its system",
    ),
    (
        "pwac::ltl::proposition_out_of_range",
        "a spec is translated over the regions it uses when one of them is past the 64th, and a formula over more than 64 of them is `too_many_propositions` first",
    ),
    (
        "pwac::ltl::too_many_propositions",
        "a spec over more than 64 regions is reported by `pwac check` (tests/second_day.rs); tests/ltl_automata.rs covers it on `pwac ltl`",
    ),
    (
        "pwac::ltl::automaton_too_large",
        "needs formulas whose automata pass 200,000 states; tests/ltl_symbolic.rs covers it",
    ),
    (
        "pwac::cli::threads",
        "the thread pool starts for every count the argument parser accepts",
    ),
    (
        "pwac::io::stale_controller",
        "needs the files of an earlier `pwac compile` of another version of the model; tests/controller_files.rs covers it",
    ),
    (
        "pwac::io::write",
        "needs an output directory that can be created but not written into",
    ),
    (
        "pwac::polytope::dimension",
        "the polytope library's argument checks; the front end gives it consistent shapes",
    ),
    (
        "pwac::polytope::empty",
        "the polytope library's argument checks; the front end gives it non-empty sets",
    ),
    (
        "pwac::polytope::invalid_argument",
        "the polytope library's argument checks; the front end gives it valid arguments",
    ),
    (
        "pwac::polytope::non_finite",
        "sema rejects non-finite numbers (`pwac::sema::non_finite`)",
    ),
    (
        "pwac::polytope::solver",
        "a breakdown of the LP solver",
    ),
    (
        "pwac::polytope::unbounded",
        "lowering rejects unbounded X and U (`pwac::lower::unbounded_*`)",
    ),
    (
        "pwac::polytope::too_complex",
        "a work bound of the vertex enumeration, reached only by systems of high dimension",
    ),
    (
        "pwac::polytope::unsupported_dimension",
        "a dimension bound of the vertex enumeration, reached only by systems of high dimension",
    ),
    (
        "pwac::cli::wrong_controller",
        "needs the controller of another spec, written by an earlier `pwac compile`",
    ),
    (
        "pwac::simulate::no_input",
        "lowering rejects an empty input set U (`pwac::lower::empty_input_set`)",
    ),
    (
        "pwac::simulate::no_mode",
        "lowering checks that the mode domains cover X (`pwac::lower::uncovered`)",
    ),
    (
        "pwac::simulate::no_usable_input",
        "the controllers `pwac` writes list only full-dimensional inputs",
    ),
    (
        "pwac::simulate::left_x",
        "a controller `pwac` built for this file keeps the state in X",
    ),
    (
        "pwac::simulate::not_in_post",
        "a K_M `pwac` built for this file keeps its promise",
    ),
    (
        "pwac::simulate::no_winning_cell",
        "a game controller `pwac` built for this file keeps its states winning",
    ),
];

/// The families of codes this corpus covers.
const FAMILIES: &[&str] = &[
    "pwac::abstraction::",
    "pwac::synthesis::",
    "pwac::polytope::",
    "pwac::ltl::",
    "pwac::io::",
    "pwac::cli::",
    "pwac::simulate::",
];

struct Case {
    code: String,
    exit: i32,
    args: Vec<String>,
}

fn header(name: &str, src: &str) -> Case {
    let mut lines = src.lines();
    let mut field = |key: &str| {
        lines
            .next()
            .and_then(|l| l.strip_prefix(&format!("// {key}: ")))
            .unwrap_or_else(|| panic!("{name}: line `// {key}: …` missing"))
            .to_string()
    };
    let code = field("code");
    let exit = field("exit").parse().expect("exit is a number");
    let args = field("args").split_whitespace().map(String::from).collect();
    Case { code, exit, args }
}

/// A fresh output directory, relative to the crate (reports wrap long paths, so the path
/// must not depend on where the crate is).
fn out_dir(name: &str) -> String {
    let rel = format!("target/err_back/{name}");
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a fresh output directory");
    rel
}

#[test]
fn back_end_error_corpus() {
    insta::glob!("err_back", "*.pwa", |path| {
        let src = std::fs::read_to_string(path).expect("readable");
        let name = path
            .file_stem()
            .expect("a file name")
            .to_string_lossy()
            .to_string();
        let case = header(&name, &src);
        let file = format!("tests/err_back/{name}.pwa");
        let out_s = out_dir(&name);
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("{file}", &file).replace("{out}", &out_s))
            .collect();
        let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("pwac runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(case.exit), "{name}: exit\n{err}");
        assert!(
            err.contains(&case.code),
            "{name}: no `{}`\n{err}",
            case.code
        );
        assert!(err.contains("help:"), "{name}: no help\n{err}");
        insta::assert_snapshot!(format!(
            "$ pwac {}\n\n{}",
            case.args.join(" "),
            redact_elapsed(&err)
        ));
    });
}

/// The seconds a run stopped by its time budget ran (`pwac::cli::out_of_time`) depend on the
/// machine: `stopped after 1.05 s` becomes `stopped after [elapsed] s`.
fn redact_elapsed(err: &str) -> String {
    const AT: &str = "stopped after ";
    let Some(i) = err.find(AT) else {
        return err.to_string();
    };
    let start = i + AT.len();
    let len = err[start..]
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(0);
    format!("{}[elapsed]{}", &err[..start], &err[start + len..])
}

/// Every back-end code declared in `src/` has a corpus file or a reason it has none.
#[test]
fn every_back_end_code_is_covered() {
    let mut declared = BTreeSet::new();
    let mut stack = vec![PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/src"))];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("src is readable") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).expect("readable");
                for (i, _) in text.match_indices("code(pwac::") {
                    let rest = &text[i + "code(".len()..];
                    let end = rest.find(')').expect("code(…) closes");
                    let code = &rest[..end];
                    if FAMILIES.iter().any(|f| code.starts_with(f)) {
                        declared.insert(code.to_string());
                    }
                }
            }
        }
    }
    let mut covered = BTreeSet::new();
    for e in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/err_back"))
        .expect("the corpus")
    {
        let p = e.expect("an entry").path();
        if p.extension().is_some_and(|x| x == "pwa") {
            let src = std::fs::read_to_string(&p).expect("readable");
            covered.insert(header(&p.display().to_string(), &src).code);
        }
    }
    let excused: BTreeSet<String> = NOT_TRIGGERABLE.iter().map(|(c, _)| c.to_string()).collect();
    let missing: Vec<&String> = declared
        .iter()
        .filter(|c| !covered.contains(*c) && !excused.contains(*c))
        .collect();
    assert!(missing.is_empty(), "codes with no corpus file: {missing:?}");
    let stale: Vec<&String> = excused
        .iter()
        .filter(|c| !declared.contains(*c) || covered.contains(*c))
        .collect();
    assert!(
        stale.is_empty(),
        "NOT_TRIGGERABLE lists codes that are covered or gone: {stale:?}"
    );
    println!(
        "back-end corpus: {} codes covered, {} not triggerable",
        covered.len(),
        excused.len()
    );
}
