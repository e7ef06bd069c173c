//! The spec checks that need no abstraction (`synthesis::validate`: the spec classes, `paper`
//! semantics on a formula) run in `pwac check`, and in `pwac compile` before anything is
//! written: both commands exit 1 with the same code, and `compile` leaves its output
//! directory without a file.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::path::PathBuf;
use std::process::Command;

/// The corpus files and the code each must be rejected with.
const CASES: &[(&str, &str)] = &[
    (
        "tests/err/spec_unsupported_class.pwa",
        "pwac::ltl::unsupported_class",
    ),
    (
        "tests/err/spec_paper_needs_runs.pwa",
        "pwac::synthesis::paper_needs_runs",
    ),
];

fn pwac(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("pwac runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn check_rejects_what_compile_would_reject_late() {
    for (file, code) in CASES {
        let (exit, err) = pwac(&["check", file]);
        assert_eq!(exit, 1, "{file}: exit\n{err}");
        assert!(err.contains(code), "{file}: no `{code}`\n{err}");
    }
}

#[test]
fn compile_rejects_them_before_writing_anything() {
    for (file, code) in CASES {
        let stem = file.rsplit('/').next().unwrap().trim_end_matches(".pwa");
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("spec_checks_{stem}"));
        let _ = std::fs::remove_dir_all(&dir);
        let (exit, err) = pwac(&[
            "compile",
            file,
            "--order",
            "1",
            "--out-dir",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(exit, 1, "{file}: exit\n{err}");
        assert!(err.contains(code), "{file}: no `{code}`\n{err}");
        assert!(!err.contains("writing"), "{file}: wrote something\n{err}");
        let written: Vec<PathBuf> = match std::fs::read_dir(&dir) {
            Ok(entries) => entries.map(|e| e.unwrap().path()).collect(),
            Err(_) => Vec::new(),
        };
        assert!(written.is_empty(), "{file}: wrote {written:?}");
    }
}
