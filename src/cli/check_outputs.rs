//! `pwac compile FILE --check`: the `cargo fmt --check` of a model repository. The compiler
//! builds every file in memory ([`super::outputs::Sink::Memory`]) and this module compares
//! them with the files of the output directory, writing nothing. Exit 0 when every file is
//! identical and no stale file is left, 1 with the semantic differences otherwise.
//!
//! Stale files are outputs of a system of this program that this compile would not write:
//! the automaton or controller of a spec that no longer exists (`<system>.<gone>.*`), and
//! files named as before outputs were prefixed by their system (`<spec>.automaton.json`).
//! They count as differences, so CI fails until they are deleted.

use super::{CompileArgs, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::render_plain;
use crate::emit::files::Format;
use crate::model::Program;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// Exit code of `--check` when the outputs are stale.
pub const EXIT_STALE: i32 = 1;

/// Usage errors of `--check`: the measured seconds differ between runs, so `--timings`
/// could never pass.
pub fn usage(args: &CompileArgs) -> Option<i32> {
    if args.check && args.timings {
        super::error::RunError::CheckWithTimings.report();
        return Some(EXIT_USAGE);
    }
    None
}

/// Is `suffix` (after `<system>.<spec>.`) a per-spec output whose staleness is checked? Every
/// format's files are ([`Format::spec_suffixes`]) but the pictures: a `<system>.<gone>.svg`
/// has never been reported stale.
fn is_spec_file(suffix: &str) -> bool {
    Format::ALL
        .into_iter()
        .filter(|f| *f != Format::Svg)
        .any(|f| f.spec_suffixes().contains(&suffix))
}

/// Files of the output directory that belong to this program but that this compile does not
/// write (see the module documentation).
pub fn stale_files(
    program: &Program,
    present: &BTreeSet<String>,
    built: &BTreeSet<String>,
) -> Vec<String> {
    let mut out = Vec::new();
    for f in present.difference(built) {
        let parts: Vec<&str> = f.splitn(2, '.').collect();
        let [stem, rest] = parts[..] else { continue };
        // `<system>.<spec>.<kind>.<ext>` of a spec the system no longer has.
        if let Some(sys) = program.systems.iter().find(|s| s.name == stem) {
            if let Some((spec, kind)) = rest.split_once('.') {
                let known = program
                    .specs
                    .iter()
                    .any(|s| s.system == sys.name && s.name == spec);
                if is_spec_file(kind) && !known {
                    out.push(f.clone());
                    continue;
                }
            }
        }
        // `<spec>.<kind>.<ext>`: the naming of pwac before outputs carried their system.
        if is_spec_file(rest) && program.specs.iter().any(|s| s.name == stem) {
            out.push(f.clone());
        }
    }
    out
}

/// Compares the files built in memory with the output directory; prints the differences
/// and returns the exit code.
pub fn run(args: &CompileArgs, program: &Program, built: BTreeMap<PathBuf, Vec<u8>>) -> i32 {
    let dir = &args.out_dir;
    let name = |p: &PathBuf| {
        p.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string()
    };
    let new: BTreeMap<String, Vec<u8>> = built.iter().map(|(p, b)| (name(p), b.clone())).collect();
    let on_disk = if dir.is_dir() {
        match crate::diff::read_dir(dir) {
            Ok(m) => m,
            Err(e) => {
                eprint!("{}", render_plain(&e, &dir.display().to_string(), ""));
                return EXIT_USAGE;
            }
        }
    } else {
        BTreeMap::new()
    };
    let present: BTreeSet<String> = on_disk.keys().cloned().collect();
    let built_names: BTreeSet<String> = new.keys().cloned().collect();
    let stale = stale_files(program, &present, &built_names);
    // OLD: what the directory holds of the files this compile writes, and the stale files.
    let old: BTreeMap<String, Vec<u8>> = on_disk
        .into_iter()
        .filter(|(f, _)| built_names.contains(f) || stale.contains(f))
        .collect();
    let report = match crate::diff::diff_sets(&old, &new) {
        Ok(r) => r,
        Err(e) => {
            eprint!("{}", render_plain(&e, &dir.display().to_string(), ""));
            return EXIT_USAGE;
        }
    };
    if report.is_equal() {
        println!(
            "check: the {} file(s) in `{}` are up to date",
            report.files.len(),
            dir.display()
        );
        return EXIT_OK;
    }
    println!(
        "check: `{}` (old) differs from a fresh build (new):",
        dir.display()
    );
    super::diff::print(&report, super::DiffFormat::Text);
    let missing = report
        .files
        .iter()
        .filter(|f| f.status == crate::diff::Status::Added)
        .count();
    // The model edit first: what changed in what the files were built from, once each.
    let mut why: Vec<&String> = Vec::new();
    for f in &report.files {
        let model = match &f.detail {
            crate::diff::Detail::Abstraction(a) => &a.model,
            crate::diff::Detail::Controller(c) => &c.model,
            _ => continue,
        };
        for line in model {
            if !why.contains(&line) {
                why.push(line);
            }
        }
    }
    super::error::RunError::StaleOutputs {
        why: if why.is_empty() {
            String::new()
        } else {
            format!(
                ": since they were written, {}",
                why.iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        },
        dir: dir.display().to_string(),
        changed: report
            .files
            .iter()
            .filter(|f| f.status == crate::diff::Status::Changed)
            .count(),
        missing,
        stale: stale.len(),
        file: args.file.display().to_string(),
        delete: if stale.is_empty() {
            String::new()
        } else {
            format!(", and delete {}", stale.join(", "))
        },
    }
    .report();
    EXIT_STALE
}
