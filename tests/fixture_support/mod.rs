//! Test-only: the examples compiled once per test run, as a user compiles them
//! (`pwac compile examples/NAME --emit json --out-dir DIR`, no other flag), shared by every
//! test that reads those files (`controller_files`, `export_c`, `outputs`).
//!
//! Why: these tests each compiled every example (and `rover_dock`, refined, four times) into
//! their own directories, the same bytes each time (outputs do not depend on the thread count
//! or on timing, `abstraction_threads`), and it was a large share of CI's test time. A fixture
//! directory is made by the first test that asks for it, while the others that ask wait; the
//! tests only read it (one that writes copies it first, [`copy_of`]).
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// One compiled example: its directory of JSON files and how long its compile took.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The output directory (read only: shared by every test of the run).
    pub dir: PathBuf,
    /// Wall-clock seconds of the compile that made it.
    pub seconds: f64,
}

/// The fixtures made so far, one cell per example, filled once.
fn cells() -> &'static Mutex<HashMap<String, Arc<OnceLock<Compiled>>>> {
    static CELLS: OnceLock<Mutex<HashMap<String, Arc<OnceLock<Compiled>>>>> = OnceLock::new();
    CELLS.get_or_init(Default::default)
}

/// `examples/NAME` (e.g. `"rover_dock.pwa"`).
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// `pwac compile examples/NAME --emit json --out-dir DIR`, run once per test run; panics when
/// the compile fails. The directory must not be written to.
pub fn example_json(name: &str) -> Compiled {
    let cell = cells()
        .lock()
        .expect("no test panicked while holding the lock")
        .entry(name.to_string())
        .or_default()
        .clone();
    cell.get_or_init(|| {
        let stem = name.trim_end_matches(".pwa");
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("fixtures")
            .join(stem);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let start = Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_pwac"))
            .arg("compile")
            .arg(example(name))
            .args(["--emit", "json", "--out-dir"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "compile {name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        Compiled {
            dir,
            seconds: start.elapsed().as_secs_f64(),
        }
    })
    .clone()
}

/// The files of `dir` whose names end in `suffix`, sorted.
pub fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut fs: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    fs.sort();
    fs
}

/// A fresh copy of a fixture directory at `to` (removed first), for a test that writes.
pub fn copy_of(c: &Compiled, to: &Path) -> PathBuf {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(&c.dir).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
    to.to_path_buf()
}
