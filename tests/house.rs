//! The house rules that CI holds (ARCHITECTURE.md, "Tests"): sizes of functions and files
//! under budgets that can only shrink, `#![forbid(unsafe_code)]` in every crate root, and
//! (run by `.ci/run` after the suite) no snapshot that no test asserts.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::layers::rs_files;

/// The most lines a function of `src/` may have (from `fn` to its closing brace, as
/// `scripts/fn-sizes` counts them).
const FN_LINES: usize = 120;

/// The most lines a file of `src/` may have.
const FILE_LINES: usize = 800;

/// The functions over [`FN_LINES`] today, as `(file, function, lines)`: each may not grow, and
/// its entry goes (or its number falls) as soon as it shrinks, so the list only shrinks.
const LONG_FNS: &[(&str, &str, usize)] = &[];

/// The files over [`FILE_LINES`] today, as `(file, lines)`, under the same rule.
const LONG_FILES: &[(&str, usize)] = &[];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Compares measured sizes with a budget: every size over `limit` must be listed, no listed
/// size may grow, and a listed size that fell must have its entry lowered or removed.
fn over_budget(
    what: &str,
    limit: usize,
    measured: &BTreeMap<String, usize>,
    allowed: &BTreeMap<String, usize>,
) -> Vec<String> {
    let mut errors = Vec::new();
    for (key, &n) in measured {
        match allowed.get(key) {
            None if n > limit => {
                errors.push(format!("{key}: {n} lines, over the {limit} of a {what}"))
            }
            Some(&budget) if n > budget => {
                errors.push(format!("{key}: {n} lines, over its budget of {budget}"))
            }
            Some(&budget) if n < budget => errors.push(format!(
                "{key}: {n} lines now, {}: the list only shrinks",
                if n > limit {
                    format!("lower its budget from {budget} to {n}")
                } else {
                    format!("remove its entry (budget {budget})")
                }
            )),
            _ => {}
        }
    }
    for key in allowed.keys() {
        if !measured.contains_key(key) {
            errors.push(format!("{key}: listed but not found: remove its entry"));
        }
    }
    errors
}

/// The size of every function of `src/`, keyed `file fn` (the largest, when a file has several
/// of one name), from `scripts/fn-sizes`, the one definition of a function's size.
fn fn_sizes() -> BTreeMap<String, usize> {
    let out = Command::new("bash")
        .arg(root().join("scripts/fn-sizes"))
        .args(["-n", "1000000", "src"])
        .output()
        .expect("bash runs scripts/fn-sizes");
    assert!(
        out.status.success(),
        "scripts/fn-sizes: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("UTF-8");
    let mut sizes = BTreeMap::new();
    for line in text.lines() {
        // `LINES FILE:LINE NAME`
        let mut parts = line.split_whitespace();
        let (Some(n), Some(at), Some(name)) = (parts.next(), parts.next(), parts.next()) else {
            panic!("scripts/fn-sizes printed {line:?}");
        };
        let n: usize = n
            .parse()
            .unwrap_or_else(|_| panic!("scripts/fn-sizes printed {line:?}"));
        let file = at.rsplit_once(':').map_or(at, |(f, _)| f);
        let e = sizes.entry(format!("{file} {name}")).or_insert(0);
        *e = (*e).max(n);
    }
    assert!(
        sizes.len() > 100,
        "scripts/fn-sizes found only {} functions",
        sizes.len()
    );
    sizes
}

#[test]
fn no_function_grows_over_its_budget() {
    let allowed: BTreeMap<String, usize> = LONG_FNS
        .iter()
        .map(|&(f, name, n)| (format!("{f} {name}"), n))
        .collect();
    let errors = over_budget("function", FN_LINES, &fn_sizes(), &allowed);
    assert!(
        errors.is_empty(),
        "function sizes (tests/house.rs, LONG_FNS):\n{}",
        errors.join("\n")
    );
}

/// Lines of a file, as `wc -l` counts them.
fn lines_of(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .count()
}

#[test]
fn no_file_grows_over_its_budget() {
    let root = root();
    let mut files = Vec::new();
    rs_files(&root.join("src"), &mut files);
    let measured: BTreeMap<String, usize> = files
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).expect("under the root");
            (rel.display().to_string(), lines_of(p))
        })
        .collect();
    let allowed: BTreeMap<String, usize> = LONG_FILES
        .iter()
        .map(|&(f, n)| (f.to_string(), n))
        .collect();
    let errors = over_budget("file", FILE_LINES, &measured, &allowed);
    assert!(
        errors.is_empty(),
        "file sizes (tests/house.rs, LONG_FILES):\n{}",
        errors.join("\n")
    );
}

#[test]
fn every_crate_root_forbids_unsafe_code() {
    let root = root();
    let mut roots = vec![
        root.join("src/lib.rs"),
        root.join("src/main.rs"),
        root.join("tests/it.rs"),
    ];
    let mut benches: Vec<_> = std::fs::read_dir(root.join("benches"))
        .expect("benches/")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .collect();
    benches.sort();
    assert!(!benches.is_empty(), "no benches found");
    roots.extend(benches);
    let missing: Vec<_> = roots
        .iter()
        .filter(|p| {
            let text =
                std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            !text.lines().any(|l| l.trim() == "#![forbid(unsafe_code)]")
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "crate roots without #![forbid(unsafe_code)]: {missing:?}"
    );
}

/// The file insta appends the path of every snapshot it asserts to, when it is set.
const REFERENCES_VAR: &str = "INSTA_SNAPSHOT_REFERENCES_FILE";

/// Every `tests/snapshots/*.snap` is asserted by some test. It needs the list of the snapshots
/// a whole run asserted, so `.ci/run` runs the suite with `INSTA_SNAPSHOT_REFERENCES_FILE`
/// set and then this test with the same variable.
#[test]
#[ignore = "needs a run's references: see .ci/run"]
fn no_snapshot_is_unreferenced() {
    let refs = std::env::var(REFERENCES_VAR).unwrap_or_else(|_| {
        panic!("{REFERENCES_VAR} is not set: run this after the suite, as .ci/run does")
    });
    let refs = std::fs::read_to_string(&refs).unwrap_or_else(|e| panic!("{refs}: {e}"));
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
    let referenced: BTreeSet<String> = refs.lines().filter_map(|l| name(Path::new(l))).collect();
    let dir = root().join("tests/snapshots");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "snap"))
        .filter_map(|p| name(&p))
        .collect();
    assert!(
        referenced.len() * 2 > on_disk.len(),
        "{REFERENCES_VAR} lists {} snapshots of {}: was it written by a whole run?",
        referenced.len(),
        on_disk.len()
    );
    let stray: Vec<_> = on_disk.difference(&referenced).collect();
    assert!(
        stray.is_empty(),
        "snapshots that no test asserts (delete them): {stray:#?}"
    );
}
