//! The reviewable outputs (docs/formats.md): every emitted JSON file validates against its
//! schema in `schemas/`; `pwac compile --check` compares without writing; `pwac diff` exit
//! codes and renderings; stable names (a cell keeps its name when unrelated cells change);
//! file names that carry the system.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::fixture_support;
use crate::schema_support;

use schema_support::validate;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pwac_outputs_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn pwac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args(args)
        .output()
        .expect("pwac runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn schema(name: &str) -> Value {
    let path = root().join("schemas").join(format!("{name}.schema.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("schema file")).expect("JSON")
}

/// Every file of a directory with its bytes and modification time.
fn snapshot(dir: &Path) -> BTreeMap<String, (Vec<u8>, SystemTime)> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).expect("dir") {
        let p = e.expect("entry").path();
        let meta = std::fs::metadata(&p).expect("metadata");
        out.insert(
            p.file_name().expect("name").to_string_lossy().into_owned(),
            (
                std::fs::read(&p).expect("read"),
                meta.modified().expect("mtime"),
            ),
        );
    }
    out
}

// ---- the validator itself ----

#[test]
fn the_validator_accepts_and_rejects_each_keyword() {
    let s = json!({
        "type": "object",
        "required": ["a"],
        "additionalProperties": false,
        "properties": {
            "a": {"type": "integer", "minimum": 0, "maximum": 9},
            "b": {"anyOf": [{"type": "null"}, {"$ref": "#/$defs/pair"}]},
            "c": {"enum": ["x", "y"]},
            "d": {"const": 2},
            "e": {"type": "string", "minLength": 2},
            "f": {"type": "array", "items": {"type": "number"}, "minItems": 1, "maxItems": 2}
        },
        "$defs": {"pair": {"type": "array", "prefixItems": [{"type": "string"}, {"type": "boolean"}], "minItems": 2, "maxItems": 2}}
    });
    assert_eq!(validate(&s, &json!({"a": 3})), Vec::<String>::new());
    let ok = json!({"a": 0, "b": ["s", true], "c": "y", "d": 2, "e": "ab", "f": [1.5]});
    assert_eq!(validate(&s, &ok), Vec::<String>::new());
    let bad = [
        json!({}),                       // required
        json!({"a": 1, "z": 0}),         // additionalProperties
        json!({"a": 1.5}),               // integer
        json!({"a": -1}),                // minimum
        json!({"a": 10}),                // maximum
        json!({"a": 1, "b": ["s", 1]}),  // anyOf / $ref / prefixItems
        json!({"a": 1, "b": ["s"]}),     // minItems through $ref
        json!({"a": 1, "c": "z"}),       // enum
        json!({"a": 1, "d": 3}),         // const
        json!({"a": 1, "e": "a"}),       // minLength
        json!({"a": 1, "f": []}),        // minItems
        json!({"a": 1, "f": [1, 2, 3]}), // maxItems
        json!({"a": 1, "f": ["x"]}),     // items
        json!([1]),                      // type
    ];
    for b in bad {
        assert!(!validate(&s, &b).is_empty(), "{b} should be rejected");
    }
    // Keywords it does not know are errors, not silently ignored.
    let unknown = json!({"type": "string", "pattern": "^a"});
    assert!(!validate(&unknown, &json!("a")).is_empty());
}

#[test]
fn the_controller_schema_embeds_the_automaton_schema() {
    let mut aut = schema("automaton");
    let ctl = schema("controller");
    if let Value::Object(m) = &mut aut {
        for k in ["$schema", "$id", "title", "description"] {
            m.remove(k);
        }
    }
    assert_eq!(ctl["$defs"]["automaton"], aut);
}

// ---- every emitted file against its schema ----

/// The `.pwa` files of `examples/` and `tests/ok/`.
fn model_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["examples", "tests/ok"] {
        for e in std::fs::read_dir(root().join(dir)).expect("dir") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "pwa") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

/// The files of `tests/ok/` that `pwac compile` cannot finish by design (front-end corpus
/// files: a spec that is not co-safe, an LTL spec under `semantics paper`).
const NOT_COMPILABLE: &[&str] = &["ltl_operators.pwa", "one_dim.pwa"];

/// Every example and every compilable `tests/ok` file.
fn compilable_files() -> Vec<PathBuf> {
    model_files()
        .into_iter()
        .filter(|f| {
            let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            !NOT_COMPILABLE.contains(&name)
        })
        .collect()
}

#[test]
fn every_emitted_json_file_validates_against_its_schema() {
    let schemas: BTreeMap<&str, Value> = [
        ("pwac-abstraction", schema("abstraction")),
        ("pwac-automaton", schema("automaton")),
        ("pwac-controller", schema("controller")),
    ]
    .into_iter()
    .collect();
    let mut validated: BTreeMap<String, usize> = BTreeMap::new();
    let mut expected = 0;
    // Order 1 everywhere (the files' own orders reach 200 MB on TuLiP's robot), and the
    // paper's example also at its own order 4.
    let mut runs: Vec<(PathBuf, Vec<&str>)> = compilable_files()
        .into_iter()
        .map(|f| (f, vec!["--order", "1"]))
        .collect();
    runs.push((root().join("examples/pola2013.pwa"), vec![]));
    // A refined cover (the rover's file asks for refinement) and a build to a precision, so
    // that every field of the schemas is written by some run.
    runs.push((root().join("examples/rover_dock.pwa"), vec![]));
    // Specs beyond co-safe (safety, Büchi, co-Büchi games), for `acceptance`.
    runs.push((root().join("tests/omega/patrol.pwa"), vec![]));
    // A refined safety spec, whose last round joins pieces back (`joined`).
    runs.push((
        root().join("examples/dcdc.pwa"),
        vec!["--refine", "--target-coverage", "85.78"],
    ));
    runs.push((
        root().join("examples/pola2013.pwa"),
        vec!["--precision", "3", "--semantics", "game"],
    ));
    let mut seen: BTreeMap<String, std::collections::BTreeSet<String>> = BTreeMap::new();
    for (i, (file, extra)) in runs.iter().enumerate() {
        let f = file.to_str().expect("path");
        // An example as compile writes it by default is the run's shared fixture.
        let shared = (extra.is_empty() && file.parent() == Some(&root().join("examples")))
            .then(|| fixture_support::example_json(&file.file_name().unwrap().to_string_lossy()));
        let out = match &shared {
            Some(c) => c.dir.clone(),
            None => {
                let out = tmp(&format!("schema{i}"));
                let d = out.to_str().expect("path");
                let mut args = vec!["compile", f, "--emit", "json", "--out-dir", d];
                args.extend(extra.iter());
                let o = pwac(&args);
                assert_eq!(
                    o.status.code(),
                    Some(0),
                    "{f}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                out
            }
        };
        let prog = pwac::lower::compile_file(file).expect("compiles").0;
        expected += prog.systems.len() + 2 * prog.specs.len();
        for (name, (bytes, _)) in snapshot(&out) {
            let v: Value = serde_json::from_slice(&bytes).expect("JSON");
            let format = v["format"].as_str().expect("a format field").to_string();
            let errors = validate(&schemas[format.as_str()], &v);
            assert!(errors.is_empty(), "{f}: {name}: {errors:#?}");
            // The file is its typed document: read into the struct (no unknown field) and
            // written again, it is the same bytes.
            let again = match format.as_str() {
                "pwac-abstraction" => retyped::<pwac::document::AbstractionDoc>(&v),
                "pwac-automaton" => retyped::<pwac::document::AutomatonDoc>(&v),
                _ => retyped::<pwac::document::ControllerDoc>(&v),
            };
            assert!(
                again == bytes,
                "{f}: {name}: the typed document writes other bytes"
            );
            schema_support::seen_properties(
                &schemas[format.as_str()],
                &v,
                seen.entry(format.clone()).or_default(),
            );
            *validated.entry(format).or_default() += 1;
        }
        if shared.is_none() {
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    // Every example is among them.
    let examples = runs
        .iter()
        .filter(|(f, _)| f.starts_with(root().join("examples")))
        .count();
    assert!(examples >= 5, "{examples} runs of examples");
    let total: usize = validated.values().sum();
    println!("validated {total} files against their schemas: {validated:?}");
    assert_eq!(total, expected, "{validated:?}");
    assert!(
        validated.len() == 3,
        "all three formats seen: {validated:?}"
    );
    // And the other way round: every property of every schema is written by some run, so
    // the schemas hold no field that the typed documents lack.
    for (format, schema) in &schemas {
        let missing: Vec<String> = schema_support::all_properties(schema)
            .difference(&seen[*format])
            .cloned()
            .collect();
        assert!(missing.is_empty(), "{format}: never written: {missing:#?}");
    }
}

/// `v` read as the typed document `T` and written again with the files' layout.
fn retyped<T: serde::de::DeserializeOwned + serde::Serialize>(v: &Value) -> Vec<u8> {
    let doc: T = serde_json::from_value(v.clone()).expect("the typed document reads the file");
    pwac::emit::layout::to_string(&serde_json::to_value(&doc).expect("serialises")).into_bytes()
}

// ---- compile --check ----

#[test]
fn check_passes_on_fresh_outputs_and_writes_nothing() {
    let out = tmp("check_fresh");
    let f = root().join("examples/pola2013.pwa");
    let (f, d) = (f.to_str().expect("path"), out.to_str().expect("path"));
    assert_eq!(
        pwac(&["compile", f, "--order", "2", "--out-dir", d])
            .status
            .code(),
        Some(0)
    );
    let before = snapshot(&out);
    assert_eq!(before.len(), 12, "{:?}", before.keys().collect::<Vec<_>>());
    let o = pwac(&["compile", f, "--order", "2", "--out-dir", d, "--check"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert!(stdout(&o).contains("are up to date"), "{}", stdout(&o));
    assert_eq!(snapshot(&out), before, "--check changed the directory");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn check_fails_on_stale_outputs_and_writes_nothing() {
    let out = tmp("check_stale");
    let f = root().join("examples/pola2013.pwa");
    let (f, d) = (f.to_str().expect("path"), out.to_str().expect("path"));
    assert_eq!(
        pwac(&["compile", f, "--order", "1", "--out-dir", d])
            .status
            .code(),
        Some(0)
    );
    // A leftover of a spec that no longer exists, and one of the old naming.
    std::fs::write(out.join("pola2013.gone.controller.json"), "{}").expect("write");
    std::fs::write(out.join("tour.automaton.json"), "{}").expect("write");
    let before = snapshot(&out);
    // Order 2 against outputs of order 1.
    let o = pwac(&["compile", f, "--order", "2", "--out-dir", d, "--check"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let text = stdout(&o);
    assert!(
        text.contains("pola2013.abstraction.json: changed"),
        "{text}"
    );
    assert!(text.contains("order 2: states – → 48"), "{text}");
    assert!(
        text.contains("pola2013.gone.controller.json: removed"),
        "{text}"
    );
    assert!(text.contains("tour.automaton.json: removed"), "{text}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("delete pola2013.gone.controller.json, tour.automaton.json"),
        "{err}"
    );
    assert_eq!(snapshot(&out), before, "--check changed the directory");
    // A directory that does not exist stays so.
    let none = tmp("check_none");
    let o = pwac(&[
        "compile",
        f,
        "--order",
        "1",
        "--out-dir",
        none.to_str().expect("p"),
        "--check",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!none.exists(), "--check created the output directory");
    // With --timings it could never pass.
    let o = pwac(&["compile", f, "--out-dir", d, "--check", "--timings"]);
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&out);
}

/// `compile --timings` prints one line per system with its seconds per phase; the four add
/// up to at most the run's wall time (measured around the process), and without the flag
/// there is no such line.
#[test]
fn timings_print_the_phases_of_each_run() {
    let f = root().join("examples/pola2013.pwa");
    let f = f.to_str().expect("path");
    let out = tmp("timings");
    let d = out.to_str().expect("p");
    for refined in [false, true] {
        let mut args = vec!["compile", f, "--out-dir", d, "--timings"];
        if refined {
            args.extend(["--refine", "--refine-max-states", "120"]);
        }
        let start = std::time::Instant::now();
        let o = pwac(&args);
        let wall = start.elapsed().as_secs_f64();
        assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
        let text = stdout(&o);
        let line = text
            .lines()
            .find(|l| l.starts_with("timings of `pola2013`: "))
            .unwrap_or_else(|| panic!("no timings line in\n{text}"));
        let mut seconds = Vec::new();
        for (phase, part) in ["abstraction", "classes", "game", "writing"]
            .iter()
            .zip(line["timings of `pola2013`: ".len()..].split(", "))
        {
            let n = part
                .strip_prefix(&format!("{phase} "))
                .and_then(|p| p.strip_suffix(" s"))
                .and_then(|p| p.parse::<f64>().ok())
                .unwrap_or_else(|| panic!("`{part}` is not the {phase}'s seconds: {line}"));
            seconds.push(n);
        }
        assert_eq!(seconds.len(), 4, "{line}");
        // Printed to 2 decimals: 0.005 s of rounding per phase.
        assert!(
            seconds.iter().sum::<f64>() <= wall + 0.02,
            "refined {refined}: {line} over the {wall} s of the run"
        );
    }
    let o = pwac(&["compile", f, "--out-dir", d]);
    assert!(!stdout(&o).contains("timings of"), "{}", stdout(&o));
    let _ = std::fs::remove_dir_all(&out);
}

// ---- pwac diff ----

#[test]
fn diff_exit_codes_and_renderings() {
    let (a, b) = (tmp("diff_a"), tmp("diff_b"));
    let f = root().join("examples/pola2013.pwa");
    let f = f.to_str().expect("path");
    for (d, order) in [(&a, "1"), (&b, "2")] {
        let o = pwac(&[
            "compile",
            f,
            "--order",
            order,
            "--out-dir",
            d.to_str().expect("p"),
        ]);
        assert_eq!(o.status.code(), Some(0));
    }
    let (sa, sb) = (a.to_str().expect("p"), b.to_str().expect("p"));
    let same = pwac(&["diff", sa, sa]);
    assert_eq!(same.status.code(), Some(0));
    assert!(
        stdout(&same).contains("no differences (12 file(s) compared)"),
        "{}",
        stdout(&same)
    );
    let text = pwac(&["diff", sa, sb]);
    assert_eq!(text.status.code(), Some(1));
    assert!(
        stdout(&text).contains("states: 14 → 48"),
        "{}",
        stdout(&text)
    );
    let md = pwac(&["diff", sa, sb, "--format", "markdown"]);
    assert_eq!(md.status.code(), Some(1));
    assert!(stdout(&md).starts_with("## pwac diff: "), "{}", stdout(&md));
    assert!(stdout(&md).contains("| `m4{X4}` |"), "{}", stdout(&md));
    // JSON lists everything: the added states of order 2 are the 48 minus the kept ones.
    let js = pwac(&["diff", sa, sb, "--format", "json"]);
    assert_eq!(js.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&js.stdout).expect("JSON report");
    let abs = v["files"]
        .as_array()
        .expect("files")
        .iter()
        .find(|f| f["file"] == "pola2013.abstraction.json")
        .expect("the abstraction");
    let (mut added, mut removed) = (0, 0);
    for g in abs["detail"]["groups"]
        .as_object()
        .expect("groups")
        .values()
    {
        added += g["added"].as_array().expect("added").len();
        removed += g["removed"].as_array().expect("removed").len();
    }
    assert_eq!(14 - removed + added, 48);
    // One file against itself, and errors.
    let one = a.join("pola2013.tour.controller.json");
    let one = one.to_str().expect("p");
    assert_eq!(pwac(&["diff", one, one]).status.code(), Some(0));
    assert_eq!(pwac(&["diff", one, sa]).status.code(), Some(2));
    assert_eq!(
        pwac(&["diff", "/nonexistent/a.json", one]).status.code(),
        Some(2)
    );
    let ctl_vs_abs = b.join("pola2013.abstraction.json");
    let o = pwac(&["diff", one, ctl_vs_abs.to_str().expect("p")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pwac::diff::mismatch"));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

// ---- stable names ----

/// `(name, vertices)` of every state of the paper's example at `order`, with `extra`
/// inserted after the regions.
fn named_cells(extra: &str, order: usize) -> BTreeMap<String, String> {
    let src = std::fs::read_to_string(root().join("examples/pola2013.pwa")).expect("example");
    let anchor = "    region X4 = { -3 <= x1 <= 3, -2 <= x2 <= 0 };\n";
    assert!(
        src.contains(anchor),
        "the example changed; update the anchor"
    );
    let src = src.replace(anchor, &format!("{anchor}{extra}"));
    let path = tmp(&format!("names_{}.pwa", extra.len()));
    std::fs::write(&path, src).expect("write");
    let prog = pwac::lower::compile_file(&path).expect("compiles").0;
    let _ = std::fs::remove_file(&path);
    let sys = &prog.systems[0];
    let a = pwac::abstraction::build(sys, &pwac::abstraction::BuildOptions::order(order))
        .expect("builds");
    a.cells
        .iter()
        .map(|c| {
            // To 9 decimals: a cell cut along another path differs in the last bits (a name
            // is blind to that, docs/formats.md "State names").
            let v: Vec<Vec<String>> = pwac::abstraction::vertices_of(&c.poly)
                .expect("vertices")
                .iter()
                .map(|p| p.iter().map(|x| format!("{x:.9}")).collect())
                .collect();
            (c.name.clone(), format!("{v:?}"))
        })
        .collect()
}

#[test]
fn a_cell_keeps_its_name_when_unrelated_cells_change() {
    let base = named_cells("", 3);
    // A region inside X4: it cuts m4's cells only. m2 and m3 never reach m4 (their images
    // lie in x2 >= 0), so their cells are the same sets, and must keep their names.
    let cut = named_cells(
        "    region Dock = { 1.5 <= x1 <= 2.5, -1.5 <= x2 <= -0.5 };\n",
        3,
    );
    let of = |m: &BTreeMap<String, String>, mode: &str| -> BTreeMap<String, String> {
        m.iter()
            .filter(|(n, _)| n.starts_with(mode))
            .map(|(n, v)| (n.clone(), v.clone()))
            .collect()
    };
    for mode in ["m2{", "m3{"] {
        let (x, y) = (of(&base, mode), of(&cut, mode));
        assert!(!x.is_empty());
        assert_eq!(x, y, "the cells of {mode} were renamed or changed");
    }
    // m4 changed, and its new cells carry the new valuation.
    assert!(cut.keys().any(|n| n.starts_with("m4{X4,Dock}")));
    assert_ne!(of(&base, "m4{"), of(&cut, "m4{"));
    // Across the two builds, one name never means two different cells.
    for (n, v) in &cut {
        if let Some(w) = base.get(n) {
            assert_eq!(v, w, "{n} names two different cells");
        }
    }
}

#[test]
fn names_are_unique_in_every_example() {
    for file in model_files() {
        let prog = pwac::lower::compile_file(&file).expect("compiles").0;
        for sys in &prog.systems {
            let a = pwac::abstraction::build(sys, &pwac::abstraction::BuildOptions::order(1))
                .expect("builds");
            let mut names: Vec<&str> = (0..a.cells.len() + usize::from(a.remainder.is_some()))
                .map(|i| a.state_name(i))
                .collect();
            let n = names.len();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), n, "{}: duplicate names", file.display());
        }
    }
}

// ---- file names ----

#[test]
fn two_systems_with_one_spec_name_do_not_overwrite_each_other() {
    let out = tmp("two_specs");
    let d = out.to_str().expect("p");
    for sys in ["one", "two"] {
        let src = format!(
            "system {sys} {{\n  state x in [0, 1];\n  region a = {{ x <= 0.5 }};\n  mode m on {{ x <= 1 }} {{ x' = 0.5 x; }}\n}}\nspec reach for {sys} = F a;\n"
        );
        let path = tmp(&format!("{sys}.pwa"));
        std::fs::write(&path, src).expect("write");
        let o = pwac(&["compile", path.to_str().expect("p"), "--out-dir", d]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let _ = std::fs::remove_file(&path);
    }
    for sys in ["one", "two"] {
        let p = out.join(format!("{sys}.reach.controller.json"));
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&p).expect("written")).expect("JSON");
        assert_eq!(v["system"], sys);
        let c = v["coverage"].as_f64().expect("coverage");
        let pc = v["coverage_percent"].as_f64().expect("coverage_percent");
        assert!((pc - 100.0 * c).abs() < 1e-6, "{c} vs {pc}");
        assert!(out.join(format!("{sys}.reach.automaton.json")).exists());
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Above three state dimensions the coverage is sampled, and the controller says so in
/// fields the schema knows (`tests/nd/four_dim.pwa` is a 4-D system; it is not among the
/// `tests/ok` files because its orders 2 and 3 are too slow for the sampling test).
#[test]
fn a_sampled_coverage_is_said_and_validates() {
    let out = tmp("sampled_coverage");
    let f = root().join("tests/nd/four_dim.pwa");
    let o = pwac(&[
        "compile",
        f.to_str().expect("path"),
        "--order",
        "1",
        "--out-dir",
        out.to_str().expect("path"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let text = std::fs::read_to_string(out.join("chain4.reach.controller.json")).expect("written");
    let c: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(c["coverage_method"], "sampled");
    assert_eq!(c["coverage_samples"], 20_000);
    let (share, half) = (
        c["coverage"].as_f64().expect("number"),
        c["coverage_half_width"].as_f64().expect("number"),
    );
    // the goal box is 4 % of X and wins: the estimate is at least that, within its width
    assert!(share + half >= 0.04, "{share} ± {half}");
    assert!(half > 0.0 && half < 0.01, "{half}");
    let errors = validate(&schema("controller"), &c);
    assert!(
        errors.is_empty(),
        "the controller does not validate: {errors:?}"
    );
}

/// A box integrator in `n` dimensions, `x+ = x + u (+ w)`, with a goal in one corner.
fn integrator(n: usize, disturbed: bool, refine: bool) -> String {
    let vars: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let ins: Vec<String> = (1..=n).map(|i| format!("u{i}")).collect();
    let state: Vec<String> = vars.iter().map(|v| format!("{v} in [0, 4]")).collect();
    let input: Vec<String> = ins.iter().map(|u| format!("{u} in [-1, 1]")).collect();
    let goal: Vec<String> = vars.iter().map(|v| format!("{v} <= 1")).collect();
    let (dist, w) = if disturbed {
        let ws: Vec<String> = (1..=n).map(|i| format!("w{i} in [-0.05, 0.05]")).collect();
        (format!("    disturbance {};\n", ws.join(", ")), " + w")
    } else {
        (String::new(), "")
    };
    // Order 1 costs seconds in 4-D and minutes above (the images of 3^n cells); order 0 has the
    // same documents. Refinement stops at a state budget, not a time budget: the same rounds
    // on any machine, a few of them (a refined cover and its rounds are what the documents
    // add), in a tenth of a second where two seconds of rounds wrote the same kinds of files.
    let settings = match (refine, n) {
        (true, _) => "abstraction for s { refine; refine_max_states 30; }\n",
        (false, 1..=3) => "abstraction for s { order 1; }\n",
        (false, _) => "abstraction for s { order 0; }\n",
    };
    format!(
        "system s {{\n    state {};\n    input {};\n{dist}    region goal = {{ {} }};\n    mode m on {{ x1 <= 4 }} {{ x' = x + u{w}; }}\n}}\nspec reach for s = F goal;\n{settings}",
        state.join(", "),
        input.join(", "),
        goal.join(", ")
    )
}

/// Every JSON file of 1-D to 6-D systems, uniform and refined, disturbed and not, is written,
/// read back into its typed document and written again byte for byte, and its controller
/// is replayed from the file alone.
#[test]
fn outputs_read_back_from_one_to_six_dimensions() {
    let mut done = Vec::new();
    for n in 1..=6 {
        for (disturbed, refine) in [(false, false), (true, false), (false, true), (true, true)] {
            // Above 4-D only the undisturbed uniform build: refinement there is too slow for
            // a test, a disturbed 5-D A_0 takes 45 s and a 6-D one fails in the lifted engine
            // (its vertex enumeration in 12-D; issue 21). Their files are the same documents.
            if (refine || disturbed) && n > 4 {
                continue;
            }
            let out = tmp(&format!("readback{n}{disturbed}{refine}"));
            std::fs::create_dir_all(&out).unwrap();
            let model = out.join("m.pwa");
            std::fs::write(&model, integrator(n, disturbed, refine)).unwrap();
            let d = out.join("out");
            let o = pwac(&[
                "compile",
                model.to_str().unwrap(),
                "--emit",
                "json",
                "--out-dir",
                d.to_str().unwrap(),
            ]);
            assert_eq!(
                o.status.code(),
                Some(0),
                "{n}-D: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let prog = pwac::lower::compile_file(&model).expect("compiles").0;
            let sys = &prog.systems[0];
            for (name, (bytes, _)) in snapshot(&d) {
                let v: Value = serde_json::from_slice(&bytes).unwrap();
                let again = match v["format"].as_str().unwrap() {
                    "pwac-abstraction" => retyped::<pwac::document::AbstractionDoc>(&v),
                    "pwac-automaton" => retyped::<pwac::document::AutomatonDoc>(&v),
                    _ => {
                        let c: pwac::document::ControllerDoc =
                            serde_json::from_value(v.clone()).unwrap();
                        let r = pwac::simulate::Replay::from_doc(sys, &c, None)
                            .unwrap_or_else(|e| panic!("{n}-D {name}: {e}"));
                        assert_eq!(r.cells.len(), c.cells.as_ref().unwrap().len());
                        assert!(r.coverage > 0.0, "{n}-D {name}: the goal itself wins");
                        retyped::<pwac::document::ControllerDoc>(&v)
                    }
                };
                assert!(
                    again == bytes,
                    "{n}-D {name}: the typed document writes other bytes"
                );
            }
            done.push((n, disturbed, refine));
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    assert_eq!(done.len(), 4 * 4 + 2, "{done:?}");
}

/// The vertices of `{x : A x <= b}` by brute force, independently of the engine: every
/// `n`-subset of rows solved (LU), kept when it satisfies every row within `tol`, duplicates
/// merged.
fn brute_vertices(a: &[Vec<f64>], b: &[f64], tol: f64) -> Vec<Vec<f64>> {
    let (m, n) = (a.len(), a[0].len());
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut idx: Vec<usize> = (0..n).collect();
    loop {
        let mat = nalgebra::DMatrix::from_fn(n, n, |r, c| a[idx[r]][c]);
        let rhs = nalgebra::DVector::from_fn(n, |r, _| b[idx[r]]);
        if let Some(x) = mat.lu().solve(&rhs) {
            let x: Vec<f64> = x.iter().copied().collect();
            let inside =
                (0..m).all(|r| a[r].iter().zip(&x).map(|(p, q)| p * q).sum::<f64>() <= b[r] + tol);
            let fresh = !out
                .iter()
                .any(|v| v.iter().zip(&x).all(|(p, q)| (p - q).abs() <= 1e3 * tol));
            if inside && fresh && x.iter().all(|v| v.is_finite()) {
                out.push(x);
            }
        }
        // the next n-subset in lexicographic order
        let Some(i) = (0..n).rev().find(|&i| idx[i] < m - n + i) else {
            return out;
        };
        idx[i] += 1;
        for j in i + 1..n {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

/// Issue 21: 5-D and 6-D systems compile at order 1 with `--emit json`; every file validates
/// against its schema, and every cell's `vertices` (written in every dimension, at most
/// `MAX_WRITTEN_VERTICES`) are exactly those of its rows `A`, `b` found by brute force.
#[test]
fn five_and_six_dimensional_systems_write_their_vertices() {
    for (file, sys, n) in [("five_dim", "five", 5), ("six_dim", "six", 6)] {
        let out = tmp(&format!("vertices_{n}"));
        let f = root().join(format!("tests/nd/{file}.pwa"));
        let o = pwac(&[
            "compile",
            f.to_str().unwrap(),
            "--order",
            "1",
            "--emit",
            "json",
            "--out-dir",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{n}-D: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let files = snapshot(&out);
        assert_eq!(files.len(), 3, "{n}-D: {:?}", files.keys());
        for (name, (bytes, _)) in &files {
            let v: Value = serde_json::from_slice(bytes).unwrap();
            let kind = v["format"].as_str().unwrap().trim_start_matches("pwac-");
            let errors = validate(&schema(kind), &v);
            assert!(errors.is_empty(), "{n}-D {name}: {errors:?}");
        }
        let abs: Value =
            serde_json::from_slice(&files[&format!("{sys}.abstraction.json")].0).unwrap();
        let (mut cells, mut vertices) = (0, 0);
        for s in abs["states"].as_array().unwrap() {
            if s["mode"].is_null() {
                continue; // the remainder has no geometry
            }
            let num = |v: &Value| v.as_f64().unwrap();
            let a: Vec<Vec<f64>> = s["A"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_array().unwrap().iter().map(num).collect())
                .collect();
            let b: Vec<f64> = s["b"].as_array().unwrap().iter().map(num).collect();
            let written: Vec<Vec<f64>> = s["vertices"]
                .as_array()
                .unwrap_or_else(|| panic!("{n}-D {}: no vertices", s["name"]))
                .iter()
                .map(|r| r.as_array().unwrap().iter().map(num).collect())
                .collect();
            // The files round to 9 decimals.
            let brute = brute_vertices(&a, &b, 1e-7);
            assert_eq!(written.len(), brute.len(), "{n}-D {}", s["name"]);
            for w in &written {
                assert!(
                    brute
                        .iter()
                        .any(|v| v.iter().zip(w).all(|(p, q)| (p - q).abs() <= 1e-6)),
                    "{n}-D {}: {w:?} is no vertex",
                    s["name"]
                );
            }
            cells += 1;
            vertices += written.len();
        }
        eprintln!("{n}-D: {cells} cells, {vertices} vertices, each checked by brute force");
        assert!(cells > 100, "{n}-D: {cells} cells");
        let _ = std::fs::remove_dir_all(&out);
    }
}
