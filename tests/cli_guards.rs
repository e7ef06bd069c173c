//! `pwac compile`: no flag may take the machine down. Every flag is bounded, what needs no
//! geometry is checked before anything is built, the memory budget stops a run with a coded
//! diagnostic (also under `ulimit -v`, without an abort), `--max-seconds` ends every run in
//! time, no failed run leaves a partial file, and the exit codes and summary options
//! (`--emit none`, `--require-realizable`, the size warning) behave as documented.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pwac_guards_{}_{name}", std::process::id()))
}

fn pola() -> String {
    root().join("examples/pola2013.pwa").display().to_string()
}

fn pwac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args(args)
        .output()
        .expect("pwac runs")
}

/// stdout as printed, and stderr with its whitespace collapsed (diagnostics wrap lines).
fn text(o: &Output) -> (String, String) {
    let err = String::from_utf8_lossy(&o.stderr);
    let err: Vec<&str> = err
        .split_whitespace()
        .filter(|w| *w != "│" && *w != "×")
        .collect();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        err.join(" "),
    )
}

/// A usage error: exit 2, quickly, nothing built (no row of the table printed).
fn refused(args: &[&str], needle: &str) {
    let t = Instant::now();
    let o = pwac(args);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {out}{err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!out.contains("    0  "), "{args:?} built something: {out}");
    assert!(t.elapsed() < Duration::from_secs(20), "{args:?} took long");
}

#[test]
fn every_flag_is_bounded() {
    let f = pola();
    let d = tmp("bounded");
    let d = d.to_str().unwrap();
    refused(
        &["compile", &f, "--threads", "100000", "--out-dir", d],
        "1..=256",
    );
    refused(
        &["compile", &f, "--order", "1001", "--out-dir", d],
        "0..=1000",
    );
    refused(
        &["compile", &f, "--inputs-grid", "0", "--out-dir", d],
        "1..=1000",
    );
    // 1000 per axis over two inputs is 10^6 classes: refused before the abstraction.
    refused(
        &["compile", &f, "--inputs-grid", "1000", "--out-dir", d],
        "pwac::cli::grid_too_fine",
    );
    refused(
        &["compile", &f, "--inputs-grid", "1000", "--out-dir", d],
        "at most `--inputs-grid 32`",
    );
    refused(
        &["compile", &f, "--max-memory", "1K", "--out-dir", d],
        "at least 16M",
    );
    refused(
        &["compile", &f, "--max-memory", "lots", "--out-dir", d],
        "is not a size",
    );
    refused(
        &["compile", &f, "--max-states", "0", "--out-dir", d],
        "--max-states",
    );
    refused(
        &["simulate", &f, "--from", "-2,1", "--steps", "2000000"],
        "0..=1000000",
    );
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn checks_that_need_no_geometry_come_first() {
    let f = pola();
    let d = tmp("early");
    let d = d.to_str().unwrap();
    // `tour` is an LTL formula: `paper` needs a region automaton.
    refused(
        &["compile", &f, "--semantics", "paper", "--out-dir", d],
        "pwac::synthesis::paper_needs_runs",
    );
    // A directory below a regular file cannot be created.
    let file = tmp("a_file");
    std::fs::write(&file, "x").unwrap();
    let below = file.join("out");
    refused(
        &["compile", &f, "--out-dir", below.to_str().unwrap()],
        "pwac::cli::out_dir",
    );
    refused(
        &["compile", &f, "--emit", "none,json", "--out-dir", d],
        "pwac::cli::emit_none",
    );
    let _ = std::fs::remove_file(&file);
}

#[test]
fn emit_none_writes_nothing_and_prints_the_summary() {
    let f = pola();
    let d = tmp("none");
    let o = pwac(&[
        "compile",
        &f,
        "--order",
        "2",
        "--emit",
        "none",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!d.exists(), "--emit none created {}", d.display());
    // The order-2 row of the paper's Table and a line per spec.
    assert!(out.contains("    2        48          168"), "{out}");
    assert!(out.contains("spec `tour`"), "{out}");
    assert!(out.contains("spec `paper_q`"), "{out}");
    assert!(out.contains("product entries"), "{out}");
    assert!(!out.contains("controller entries"), "{out}");
}

#[test]
fn require_realizable_exits_3_on_an_unrealizable_spec() {
    let f = pola();
    let run = |spec: &str| {
        pwac(&[
            "compile",
            &f,
            "--order",
            "3",
            "--spec",
            spec,
            "--emit",
            "none",
            "--require-realizable",
        ])
    };
    // `tour` has no winning initial cell at order 3 (README, Controllers), `paper_q` has 93.
    let o = run("tour");
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{out}{err}");
    assert!(err.contains("unrealizable: tour"), "{err}");
    let o = run("paper_q");
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    // Without the flag an unrealizable spec is reported, not an error.
    let o = pwac(&[
        "compile", &f, "--order", "3", "--spec", "tour", "--emit", "none",
    ]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn large_outputs_are_warned_about() {
    let f = pola();
    let d = tmp("size");
    let o = pwac(&[
        "compile",
        &f,
        "--order",
        "2",
        "--warn-size",
        "0",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("pwac::io::large_output"), "{err}");
    assert!(err.contains("wrote"), "{err}");
    assert!(err.contains("more than 0 MB"), "{err}");
    // Off a terminal, progress is plain lines for synthesis and writing.
    assert!(err.contains("progress: synthesising `tour`"), "{err}");
    assert!(err.contains("progress: writing"), "{err}");
    // At the default threshold (100 MB) the same run is silent about sizes.
    let o = pwac(&[
        "compile",
        &f,
        "--order",
        "2",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert!(!err.contains("pwac::io::large_output"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn one_picture_per_controller() {
    let f = pola();
    let d = tmp("svg");
    let o = pwac(&[
        "compile",
        &f,
        "--order",
        "2",
        "--emit",
        "svg",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    for spec in ["tour", "paper_q"] {
        let svg = std::fs::read_to_string(d.join(format!("pola2013.{spec}.svg")))
            .unwrap_or_else(|e| panic!("{spec}: {e}"));
        assert!(svg.contains(&format!("spec {spec} (")), "{spec}");
        // X is hatched under the cells (the remainder is not white), mode domains have their
        // own legend entry, and the x axis of [-3, 3] has a tick at every unit.
        assert!(svg.contains("fill=\"url(#remainder)\""), "{spec}");
        assert!(svg.contains(">mode domain</text>"), "{spec}");
        for t in ["-3", "-2", "-1", "0", "1", "2", "3"] {
            assert!(svg.contains(&format!(">{t}</text>")), "{spec}: tick {t}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_memory_budget_stops_with_the_orders_built() {
    // 32 MiB: order 4 (574 cells, 4,916 transitions) fits, order 5 (2,402 cells, 54,304
    // transitions, about 38 MB at the estimate's costs) does not.
    let o = pwac(&[
        "compile",
        &pola(),
        "--order",
        "6",
        "--max-memory",
        "32M",
        "--emit",
        "none",
    ]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(err.contains("pwac::abstraction::too_much_memory"), "{err}");
    assert!(err.contains("order 5 of `pola2013`"), "{err}");
    assert!(err.contains("more than 32 MiB"), "{err}");
    assert!(
        err.contains("4 (574 states, 4916 transitions, Gran 1)"),
        "{err}"
    );
    assert!(err.contains("best Gran 1 at order 4"), "{err}");
    // The rows of the orders built were printed as they finished.
    assert!(out.contains("    4       574         4916"), "{out}");
}

/// The case of the first day: order 50 with the transition bound lifted aborted with
/// `memory allocation … failed` (SIGABRT, exit 134). Under an address-space limit of 1.5 GB
/// the default budget (half of it) must stop the run with the diagnostic, exit 1.
#[test]
fn no_abort_under_an_address_space_limit() {
    let bin = env!("CARGO_BIN_EXE_pwac");
    let script = format!(
        "ulimit -v 1500000 && exec '{bin}' compile '{}' --order 50 --max-transitions 1000000000 --emit none",
        pola()
    );
    let o = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .output()
        .expect("sh runs");
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(err.contains("pwac::abstraction::too_much_memory"), "{err}");
    assert!(!err.contains("memory allocation"), "{err}");
    assert!(err.contains("best Gran"), "{err}");
}

fn grid16() -> String {
    root().join("benches/data/grid16.pwa").display().to_string()
}

/// `visit12` of `benches/data/grid16.pwa` within a memory budget of 64 MiB, with `extra` flags.
fn visit12_in_64m(extra: &[&str]) -> Output {
    let f = grid16();
    let mut args = vec!["compile", &f, "--spec", "visit12", "--max-memory", "64M"];
    args.extend_from_slice(extra);
    pwac(&args)
}

/// The game's product (cells × automaton states) is estimated before it is allocated:
/// `F a0 & … & F a11` on the 16 cells of `benches/data/grid16.pwa` has 16 × 4,096 product
/// states, about 128 MiB at the estimate's cost, more than a budget of 64 MiB.
#[test]
fn the_memory_budget_covers_the_game_product() {
    let o = visit12_in_64m(&["--emit", "none"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(err.contains("pwac::synthesis::too_much_memory"), "{err}");
    assert!(
        err.contains("65536 product states (16 cells, 4096 automaton states)"),
        "{err}"
    );
    assert!(err.contains("more than the budget of 64 MiB"), "{err}");
    // Within the default budget it compiles, and wins everywhere.
    let f = grid16();
    let o = pwac(&["compile", &f, "--spec", "visit12", "--emit", "none"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}{err}");
    assert!(out.contains("coverage 100.00 %"), "{out}");
}

/// Under an address-space limit the default budget (half of it) stops the 16-proposition
/// game before its product is allocated: no abort.
#[test]
fn no_abort_in_the_game_under_an_address_space_limit() {
    let bin = env!("CARGO_BIN_EXE_pwac");
    let f = root().join("benches/data/grid16.pwa");
    let script = format!(
        "ulimit -v 1000000 && exec '{bin}' compile '{}' --spec visit16 --emit none",
        f.display()
    );
    let o = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .output()
        .expect("sh runs");
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(err.contains("pwac::synthesis::too_much_memory"), "{err}");
    assert!(!err.contains("memory allocation"), "{err}");
}

/// A 3-D integrator `x+ = x + u + w` among two plates (issue 21's kind): its order 3 works
/// 34 s before it stops at the default transition bound (measured alone on 2 loaded cores),
/// and its refinement goes on far past a budget of seconds.
const PLATES_3D: &str = "system plates {
    state x1 in [0, 4], x2 in [0, 4], x3 in [0, 4];
    input u1 in [-0.4, 0.4], u2 in [-0.4, 0.4], u3 in [-0.4, 0.4];
    disturbance w1 in [-0.05, 0.05], w2 in [-0.05, 0.05], w3 in [-0.05, 0.05];
    region goal = { x1 >= 3.2, x2 >= 3.2, x3 >= 3.2 };
    region plate1 = { 1.8 <= x1 <= 2.2, x2 <= 3 };
    region plate2 = { 1.8 <= x2 <= 2.2, x3 >= 1 };
    mode m on { x1 <= 4 } { x' = x + u + w; }
}
spec reach for plates = !(plate1 | plate2) U goal;
controller for plates { inputs grid 4; }
";

/// The seconds a run may take beyond `1.1 T`: starting the process, reading the file and
/// ending it (measured at a few milliseconds alone; the allowance is for a loaded 2-core CI
/// machine).
const START_ALLOWANCE: f64 = 0.5;

/// What a stopped or failed run may leave in `dir`: no temporary file, no empty file, and
/// every JSON file whole (it parses). Returns the names of the files.
fn only_whole_files(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut names = Vec::new();
    for e in entries {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            !name.contains("pwac-tmp"),
            "a temporary file is left: {name}"
        );
        if p.is_dir() {
            continue;
        }
        let bytes = std::fs::read(&p).unwrap();
        assert!(!bytes.is_empty(), "an empty file is left: {name}");
        if name.ends_with(".json") {
            serde_json::from_slice::<serde_json::Value>(&bytes)
                .unwrap_or_else(|e| panic!("{name} is not whole: {e}"));
        }
        names.push(name);
    }
    names.sort();
    names
}

/// Issue 21: `--max-seconds T` ends every run within `1.1 T` (+ [`START_ALLOWANCE`]):
/// a uniform order 3 that works 34 s without the budget is stopped with `pwac::cli::out_of_time` and leaves
/// nothing; refinements whose single round outlasts the budget (`tests/nd/four_dim.pwa`
/// took 1.75 s for T = 1 before the watchdog) end either with a cover reported as stopped by
/// the budget, its files whole, or with the coded error.
#[test]
fn the_time_budget_ends_every_run() {
    let dir = tmp("budget");
    std::fs::create_dir_all(&dir).unwrap();
    let plates = dir.join("plates.pwa");
    std::fs::write(&plates, PLATES_3D).unwrap();
    let plates = plates.display().to_string();
    let four = root().join("tests/nd/four_dim.pwa").display().to_string();
    let runs: [(&str, &[&str], f64); 4] = [
        ("uniform", &[&plates, "--order", "3"], 2.0),
        ("refine", &[&plates, "--refine"], 2.0),
        (
            "refine_grid",
            &[&plates, "--refine", "--inputs-grid", "8"],
            1.0,
        ),
        ("refine_4d", &[&four, "--refine"], 1.0),
    ];
    for (what, args, budget) in runs {
        let out = dir.join(what);
        let t = budget.to_string();
        let out_s = out.display().to_string();
        let mut all = vec!["compile"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--max-seconds", &t, "--emit", "json", "--out-dir", &out_s]);
        let t0 = Instant::now();
        let o = pwac(&all);
        let secs = t0.elapsed().as_secs_f64();
        let (stdout, err) = text(&o);
        eprintln!(
            "{what}: T = {budget} s, {secs:.2} s, exit {:?}",
            o.status.code()
        );
        assert!(
            secs <= 1.1 * budget + START_ALLOWANCE,
            "{what}: {secs:.2} s for a budget of {budget} s\n{stdout}{err}"
        );
        let files = only_whole_files(&out);
        match o.status.code() {
            Some(0) => {
                assert_ne!(what, "uniform", "order 3 cannot finish in {budget} s");
                assert!(
                    stdout.contains("refinement stopped: the time budget is spent"),
                    "{what}: {stdout}"
                );
                assert_eq!(files.len(), 3, "{what}: {files:?}");
            }
            Some(1) => {
                assert!(err.contains("pwac::cli::out_of_time"), "{what}: {err}");
                assert!(
                    err.contains(&format!("its budget of `--max-seconds {t}`")),
                    "{what}: {err}"
                );
                if what == "uniform" {
                    assert!(files.is_empty(), "{what}: {files:?}");
                    assert!(!out.exists(), "{what}: the directory it made is left");
                    assert!(!stdout.contains("\n    3  "), "order 3 was built: {stdout}");
                }
            }
            c => panic!("{what}: exit {c:?}\n{stdout}{err}"),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// No failed run leaves an empty or partial file: a run that stops on a resource limit after
/// its abstraction is written keeps that file whole and writes nothing of the failing spec,
/// and a write that fails (its name is taken by a directory) leaves no temporary file.
#[test]
fn failed_runs_leave_only_whole_files() {
    let out = tmp("partial_memory");
    let out_s = out.display().to_string();
    let o = visit12_in_64m(&["--emit", "json", "--out-dir", &out_s]);
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{stdout}{err}");
    assert!(err.contains("pwac::synthesis::too_much_memory"), "{err}");
    let files = only_whole_files(&out);
    assert!(
        files.iter().all(|n| !n.contains("visit12")),
        "the failing spec wrote {files:?}"
    );
    let _ = std::fs::remove_dir_all(&out);

    let out = tmp("partial_write");
    let taken = out.join("pola2013.tour.controller.json");
    std::fs::create_dir_all(taken.join("inside")).unwrap();
    let out_s = out.display().to_string();
    let o = pwac(&["compile", &pola(), "--emit", "json", "--out-dir", &out_s]);
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{stdout}{err}");
    assert!(err.contains("pwac::io::write"), "{err}");
    let files = only_whole_files(&out);
    assert!(
        files.contains(&"pola2013.abstraction.json".to_string()),
        "{files:?}"
    );
    assert!(
        taken.join("inside").is_dir(),
        "the directory in the way is untouched"
    );
    let _ = std::fs::remove_dir_all(&out);
}
