//! The error corpus: every `tests/err/*.pwa` file starts with `// code: pwac::…`; the checks
//! of `pwac check` (the front end, then the spec checks of `synthesis::validate`, which need
//! no abstraction) must fail on it with diagnostics that all carry exactly that code, whose
//! labels lie inside the file, and whose rendered report (plain text, width 100) is
//! snapshotted. A file that shows that errors of several items are collected lists its codes
//! separated by commas: the set of codes reported must be exactly that set.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::lower::{compile_str, render_diagnostics, Diagnostics};

/// What `pwac check` reports on a source: the front end's diagnostics, or, when it compiles,
/// those of the spec checks; `None` when the file passes both.
fn check(name: &str, src: &str) -> Option<Diagnostics> {
    match compile_str(name, src) {
        Err(d) => Some(d),
        Ok(program) => {
            let errors = pwac::synthesis::validate(&program, None, None);
            (!errors.is_empty()).then(|| {
                errors
                    .into_iter()
                    .map(|e| Box::new(e) as Box<dyn miette::Diagnostic + Send + Sync>)
                    .collect()
            })
        }
    }
}

#[test]
fn error_corpus() {
    insta::glob!("err", "*.pwa", |path| {
        let src = std::fs::read_to_string(path).expect("readable");
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let want: std::collections::BTreeSet<String> = src
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// code: "))
            .unwrap_or_else(|| panic!("{name}: first line must be `// code: …`"))
            .split(',')
            .map(|c| c.trim().to_string())
            .collect();
        let Some(diags) = check(&name, &src) else {
            panic!("{name}: passed the checks, expected {want:?}");
        };
        assert!(!diags.is_empty(), "{name}: no diagnostic");
        let got: std::collections::BTreeSet<String> = diags
            .iter()
            .map(|d| d.code().map(|c| c.to_string()).unwrap_or_default())
            .collect();
        assert_eq!(got, want, "{name}: wrong codes");
        for d in &diags {
            let code = d.code().map(|c| c.to_string()).unwrap_or_default();
            assert!(d.help().is_some(), "{name}: `{code}` has no help");
            if let Some(labels) = d.labels() {
                for l in labels {
                    assert!(
                        l.offset() + l.len() <= src.len(),
                        "{name}: label outside the file"
                    );
                }
            }
        }
        insta::assert_snapshot!(render_diagnostics(&diags, &name, &src));
    });
}

/// The corpus covers many distinct diagnostics (one file per diagnostic, a few twice).
#[test]
fn corpus_size() {
    let mut codes = std::collections::BTreeSet::new();
    let mut files = 0;
    for e in std::fs::read_dir("tests/err").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "pwa") {
            files += 1;
            let src = std::fs::read_to_string(&p).unwrap();
            let first = src.lines().next().unwrap();
            for c in first.trim_start_matches("// code: ").split(',') {
                codes.insert(c.trim().to_string());
            }
        }
    }
    println!(
        "error corpus: {files} files, {} distinct codes",
        codes.len()
    );
    assert!(files >= 40 && codes.len() >= 40);
}
