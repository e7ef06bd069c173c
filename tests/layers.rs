//! The layers of the crate (ARCHITECTURE.md, "Layers"): the graph of the top-level modules of
//! `src/`, one edge per module that a file of one names with a `crate::` (or, from a file,
//! `super::` up to the crate root) path. Imports point one way, down [`LAYERS`]: a module may
//! name only modules of strictly lower layers, so there is no cycle.
//!
//! `scripts/module-graph` prints the graph (this test with `--nocapture`); `LAYERS_SRC=dir`
//! checks another source tree (for instance an older checkout's `src/`).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules, highest layer first. Data flows up the list (source text at
/// `syntax`, a controller at `synthesis`, files at `emit`); imports point down it.
const LAYERS: &[&[&str]] = &[
    &["cli"],
    &["diff", "simulate", "lsp", "export"],
    &["pipeline"],
    &["emit", "refine"],
    &["synthesis"],
    &["abstraction", "ltl"],
    &["lower"],
    &["sema"],
    &["syntax"],
    &["model"],
    &["document", "formula", "polytope", "resources", "settings"],
    &["diagnostics"],
];

/// The layer of a module (0 is the top), if it is placed.
fn layer(m: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&m))
}

/// The `.rs` files under `dir`, recursively, in a sorted order.
pub(crate) fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let end = s.find(|c| !is_ident(c)).unwrap_or(s.len());
    &s[..end]
}

/// The top-level modules a line of code names: `crate::m…`, or `super::` repeated `depth`
/// times (the file's distance from the crate root) followed by `m`.
fn named_modules(code: &str, depth: usize, out: &mut BTreeSet<String>) {
    let bytes = code.as_bytes();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && (is_ident(bytes[i - 1] as char) || bytes[i - 1] == b'$') {
            continue;
        }
        let m = ident(&code[i + "crate::".len()..]);
        if !m.is_empty() {
            out.insert(m.to_string());
        }
    }
    if depth == 0 {
        return;
    }
    let up = "super::".repeat(depth);
    for (i, _) in code.match_indices(&up) {
        if i > 0 && is_ident(bytes[i - 1] as char) {
            continue;
        }
        let rest = &code[i + up.len()..];
        let m = ident(rest);
        if !m.is_empty() && m != "super" {
            out.insert(m.to_string());
        }
    }
}

/// The module graph of a source tree: each top-level module and the modules it names.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rs_files(src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).expect("under src");
        let parts: Vec<String> = rel
            .iter()
            .map(|p| p.to_string_lossy().to_string())
            .collect();
        let top = parts[0].trim_end_matches(".rs").to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        // src/a.rs and src/a/mod.rs are at depth 1, src/a/b.rs at depth 2, …
        let depth = parts.len() - usize::from(parts.last().is_some_and(|p| p == "mod.rs"));
        let text = std::fs::read_to_string(&f).expect("readable");
        let mut named = BTreeSet::new();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            named_modules(code, depth, &mut named);
        }
        named.remove(&top);
        g.entry(top).or_default().extend(named);
    }
    g
}

/// The modules reachable from `n` (itself excluded unless on a cycle).
fn reachable(n: &str, g: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut todo: Vec<&str> = g.get(n).into_iter().flatten().map(String::as_str).collect();
    while let Some(m) = todo.pop() {
        if seen.insert(m.to_string()) {
            todo.extend(g.get(m).into_iter().flatten().map(String::as_str));
        }
    }
    seen
}

/// The cycles of the graph: its strongly connected components of more than one module.
fn cycles(g: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<BTreeSet<String>> {
    let reach: BTreeMap<&str, BTreeSet<String>> =
        g.keys().map(|n| (n.as_str(), reachable(n, g))).collect();
    g.keys()
        .filter(|n| reach[n.as_str()].contains(*n))
        .map(|n| {
            reach[n.as_str()]
                .iter()
                .filter(|m| reach.get(m.as_str()).is_some_and(|r| r.contains(n)))
                .cloned()
                .collect()
        })
        .collect()
}

#[test]
fn imports_point_down_the_layers() {
    let src = std::env::var_os("LAYERS_SRC")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let g = graph(&src);
    println!(
        "module graph of {} (module -> modules it imports):",
        src.display()
    );
    for (m, deps) in &g {
        let deps: Vec<&str> = deps.iter().map(String::as_str).collect();
        println!("  {m:<12} -> {}", deps.join(" "));
    }
    let mut problems = Vec::new();
    for c in cycles(&g) {
        let c: Vec<&str> = c.iter().map(String::as_str).collect();
        problems.push(format!("cycle between {}", c.join(", ")));
    }
    for (m, deps) in &g {
        let Some(lm) = layer(m) else {
            problems.push(format!(
                "`{m}` is in no layer: place it in LAYERS (tests/layers.rs)"
            ));
            continue;
        };
        for d in deps {
            if layer(d).is_some_and(|ld| ld <= lm) {
                problems.push(format!("edge against the layers: {m} -> {d}"));
            }
        }
    }
    for p in &problems {
        println!("  FAIL {p}");
    }
    if problems.is_empty() {
        println!("  ok: no cycle, every edge points down the layers");
    }
    assert!(
        problems.is_empty(),
        "{} layering problem(s)",
        problems.len()
    );
}
