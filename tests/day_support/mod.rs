//! Helpers of the tests of what new users hit (`tests/first_day.rs`, `tests/second_day.rs`):
//! a model compiled from source text, and a path in the temporary directory.
#![allow(
    clippy::panic,
    dead_code,
    reason = "a test reports a failure by panicking; each test uses some of the helpers"
)]

use pwac::lower::{compile_str, render_diagnostics};
use std::path::PathBuf;

/// The program of `src`, or a panic that shows its diagnostics.
pub fn model(src: &str) -> pwac::model::Program {
    match compile_str("t.pwa", src) {
        Ok(p) => p,
        Err(d) => panic!("{}", render_diagnostics(&d, "t.pwa", src)),
    }
}

/// A path in the temporary directory, unique to the test binary `test` and this process.
pub fn tmp(test: &str, name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pwac_{test}_{}_{name}", std::process::id()))
}
