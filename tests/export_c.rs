//! `pwac export c` against `pwac simulate`: every controller of every example, as `compile`
//! writes it by default, exported with `--main`, compiled with `cc -std=c99 -Wall -Wextra
//! -Werror`, and driven over the states of 1,000 closed-loop runs of the library's
//! `simulate::closed_loop` on a `Replay` read from the same file (half of a disturbed model's
//! runs draw w at W's vertices). At every step the C program must report the status the
//! replay implies (goal at rank 0, input, outside), the same cell, DFA state and rank, and
//! the input `simulate` applied, to 1e-9. Points of X on a grid (many on the cells' shared
//! faces, where ties are broken) and random points of X are probed as first steps too.
//!
//! Without `cc` on the PATH the test prints a note and checks nothing.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::closed_loop_support;
use crate::fixture_support;

use closed_loop_support::{replay_starts, scratch, Rng};
use pwac::document::ControllerDoc;
use pwac::model::{Program, System};
use pwac::simulate::{self, Replay, REPLAY_TOL};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Closed-loop runs per controller.
const RUNS: usize = 1_000;
/// Largest difference allowed between the C input and `simulate`'s.
const U_TOL: f64 = 1e-9;
/// Grid points per axis of X's bounding box probed as first steps (2-D: 33² points).
const GRID: usize = 32;
/// Random points of X probed as first steps.
const PROBES: usize = 500;
/// An example whose compile takes longer than this is skipped (with a note).
const COMPILE_LIMIT_S: f64 = 60.0;

fn pwac() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pwac"))
}

fn has_cc() -> bool {
    Command::new("cc")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// What the C program printed for one state, or what the replay implies.
#[derive(Debug, Clone, PartialEq)]
enum Said {
    Reset,
    Outside,
    Goal {
        at: (usize, usize, usize),
    },
    Input {
        u: Vec<f64>,
        at: (usize, usize, usize),
    },
}

impl Said {
    fn word(&self) -> &'static str {
        match self {
            Said::Reset => "reset",
            Said::Outside => "outside",
            Said::Goal { .. } => "goal",
            Said::Input { .. } => "input",
        }
    }
}

/// A line of the `--main` program.
fn parse_line(line: &str) -> Said {
    let (head, at) = match line.split_once(" | ") {
        Some((h, t)) => {
            let w: Vec<usize> = t
                .split_whitespace()
                .filter_map(|s| s.parse().ok())
                .collect();
            assert_eq!(w.len(), 3, "bad location in `{line}`");
            (h, Some((w[0], w[1], w[2])))
        }
        None => (line, None),
    };
    let mut words = head.split_whitespace();
    match (words.next(), at) {
        (Some("reset"), None) => Said::Reset,
        (Some("outside"), None) => Said::Outside,
        (Some("goal"), Some(at)) => Said::Goal { at },
        (Some("input"), Some(at)) => Said::Input {
            u: words.map(|s| s.parse().unwrap()).collect(),
            at,
        },
        _ => panic!("the C program printed `{line}`"),
    }
}

/// What the replay does at `x` after the DFA state `prev` (`None`: a first step).
fn expected(r: &Replay, x: &[f64], prev: Option<usize>) -> Said {
    match r.locate(x, prev) {
        None => Said::Outside,
        Some((cell, q, e)) if e.rank == 0 => Said::Goal {
            at: (cell, q, e.rank),
        },
        Some((cell, q, e)) => Said::Input {
            u: e.u.clone().expect("a self-contained controller gives u"),
            at: (cell, q, e.rank),
        },
    }
}

/// A state as a line of stdin, exactly (Rust's shortest round-trip form; strtod reads it
/// back to the same double).
fn state_line(x: &[f64]) -> String {
    x.iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the program on `input` (through a file: a pipe written whole before reading could
/// fill up) and returns its lines.
fn run_program(bin: &Path, input: &str) -> Vec<String> {
    let path = bin.with_extension("stdin");
    std::fs::write(&path, input).unwrap();
    let out = Command::new(bin)
        .stdin(std::fs::File::open(&path).unwrap())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}: exit {:?}",
        bin.display(),
        out.status
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// The counts one controller gave.
#[derive(Debug, Default)]
struct Tally {
    steps: usize,
    by_status: BTreeMap<&'static str, usize>,
    max_du: f64,
}

impl Tally {
    /// Compares the program's lines with what the replay implies.
    fn compare(&mut self, what: &str, said: &[String], want: &[Said]) {
        assert_eq!(said.len(), want.len(), "{what}: one line per state");
        for (i, (line, w)) in said.iter().zip(want).enumerate() {
            let got = parse_line(line);
            match (&got, w) {
                (Said::Input { u, at }, Said::Input { u: wu, at: wat }) => {
                    assert_eq!(
                        at, wat,
                        "{what} line {i}: `{line}`, the replay is at {wat:?}"
                    );
                    assert_eq!(u.len(), wu.len(), "{what} line {i}: `{line}`");
                    for (a, b) in u.iter().zip(wu) {
                        self.max_du = self.max_du.max((a - b).abs());
                        assert!(
                            (a - b).abs() <= U_TOL,
                            "{what} line {i}: u {u:?}, the replay {wu:?}"
                        );
                    }
                }
                _ => assert_eq!(&got, w, "{what} line {i}: `{line}`"),
            }
            if got != Said::Reset {
                self.steps += 1;
                *self.by_status.entry(got.word()).or_default() += 1;
            }
        }
    }
}

/// The states of 1,000 closed-loop runs from random points of the winning initial cells,
/// with what the replay implies at each (checked against the trace), as stdin lines.
fn closed_loop_lines(
    sys: &System,
    spec: &pwac::model::Spec,
    r: &Replay,
    seed: u64,
) -> (String, Vec<Said>) {
    let (mut input, mut want) = (String::new(), Vec::new());
    for (x0, opts) in replay_starts(sys, r, RUNS, seed) {
        let trace = simulate::closed_loop(sys, spec, r, &x0, &opts).unwrap();
        let mut prev = None;
        for s in &trace.steps {
            let w = expected(r, &s.x, prev);
            // The replay's point location is the one the trace took; its input is the one
            // `simulate` applied.
            match (&w, s.at) {
                (Said::Input { u, at }, Some(a)) => {
                    assert_eq!(*at, (a.cell, a.q, a.rank));
                    if let Some(su) = &s.u {
                        assert_eq!(su, u, "simulate applies the entry's u");
                    }
                }
                (Said::Goal { at }, Some(a)) => assert_eq!(*at, (a.cell, a.q, a.rank)),
                (Said::Outside, None) => {}
                (w, at) => panic!("the trace is at {at:?}, the replay says {w:?}"),
            }
            prev = s.at.map(|a| a.q);
            input.push_str(&state_line(&s.x));
            input.push('\n');
            want.push(w);
        }
        input.push('\n');
        want.push(Said::Reset);
    }
    (input, want)
}

/// First steps from points of X: a grid over its bounding box (kept when in X) and random
/// points, each after a reset.
fn probe_lines(sys: &System, r: &Replay, seed: u64) -> (String, Vec<Said>, usize) {
    let bb = sys.x.bounding_box().unwrap();
    let n = sys.state_vars.len();
    let mut points = Vec::new();
    let per_axis = if n <= 2 { GRID } else { 6 };
    let total = (per_axis + 1).pow(n as u32);
    for k in 0..total {
        let mut idx = k;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = (idx % (per_axis + 1)) as f64 / per_axis as f64;
                idx /= per_axis + 1;
                bb.lo[i] + (bb.hi[i] - bb.lo[i]) * t
            })
            .collect();
        if sys.x.contains_point(&x, 0.0) {
            points.push(x);
        }
    }
    let mut rng = Rng(seed ^ 0xA5A5);
    points.extend((0..PROBES).map(|_| rng.point_in(&sys.x)));
    // Points in more than one cell, where the tie rule decides.
    let shared = points
        .iter()
        .filter(|x| {
            r.cells
                .iter()
                .filter(|c| c.poly.contains_point(x, REPLAY_TOL))
                .count()
                > 1
        })
        .count();
    let (mut input, mut want) = (String::new(), Vec::new());
    for x in &points {
        input.push_str(&state_line(x));
        input.push_str("\n\n");
        want.push(expected(r, x, None));
        want.push(Said::Reset);
    }
    (input, want, shared)
}

/// `pwac export c CPATH --out-dir DIR FLAGS…`.
fn export_c(cpath: &Path, dir: &Path, flags: &[&str]) -> std::process::Output {
    pwac()
        .args(["export", "c"])
        .arg(cpath)
        .arg("--out-dir")
        .arg(dir)
        .args(flags)
        .output()
        .unwrap()
}

/// `pwac export c` of `cpath` into `dir` with `--main`, then compiled: the program's path and
/// the table bytes `export` printed.
fn export_and_build(cpath: &Path, dir: &Path) -> (PathBuf, usize) {
    let out = export_c(cpath, dir, &["--main"]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "export {}: {}",
        cpath.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes: usize = stdout
        .split("tables ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|b| b.parse().ok())
        .unwrap_or_else(|| panic!("no table size in `{stdout}`"));
    let main = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_main.c"))
        .expect("--main writes the program");
    let stem = main
        .to_string_lossy()
        .trim_end_matches("_main.c")
        .to_string();
    let bin = PathBuf::from(format!("{stem}.bin"));
    let cc = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"])
        .arg(format!("{stem}.c"))
        .arg(&main)
        .arg("-lm")
        .arg("-o")
        .arg(&bin)
        .output()
        .unwrap();
    assert!(
        cc.status.success(),
        "cc {stem}: {}",
        String::from_utf8_lossy(&cc.stderr)
    );
    (bin, bytes)
}

/// One controller file: exported, compiled, and compared with the replay.
fn check_controller(program: &Program, cpath: &Path, dir: &Path, seed: u64) {
    let doc: ControllerDoc =
        serde_json::from_str(&std::fs::read_to_string(cpath).unwrap()).unwrap();
    let spec = program.specs.iter().find(|s| s.name == doc.spec).unwrap();
    let sys = program
        .systems
        .iter()
        .find(|s| s.name == spec.system)
        .unwrap();
    let r = Replay::from_doc(sys, &doc, None).unwrap();
    let what = cpath.file_name().unwrap().to_string_lossy().to_string();
    let (bin, bytes) = export_and_build(cpath, dir);
    // The same file exports to the same bytes.
    let again = dir.with_extension("again");
    let _ = export_and_build(cpath, &again);
    for f in std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()) {
        if f.extension().is_some_and(|e| e == "c" || e == "h") {
            let g = again.join(f.file_name().unwrap());
            assert_eq!(
                std::fs::read(&f).unwrap(),
                std::fs::read(&g).unwrap(),
                "{}",
                f.display()
            );
        }
    }
    let info = run_program_args(&bin, &["--info"]);
    assert_eq!(
        info.trim(),
        format!("cells {} table_bytes {bytes}", r.cells.len()),
        "{what}"
    );
    let mut tally = Tally::default();
    let (input, want) = closed_loop_lines(sys, spec, &r, seed);
    let runs = want.iter().filter(|w| **w == Said::Reset).count();
    tally.compare(&format!("{what} (runs)"), &run_program(&bin, &input), &want);
    let (input, want, shared) = probe_lines(sys, &r, seed);
    let probes = want.len() / 2;
    tally.compare(
        &format!("{what} (probes)"),
        &run_program(&bin, &input),
        &want,
    );
    println!(
        "{what}: {runs} runs + {probes} probes ({shared} in several cells), {} steps agree {:?}, max |du| {:e}; {} cells, tables {bytes} B ({} B per cell)",
        tally.steps,
        tally.by_status,
        tally.max_du,
        r.cells.len(),
        bytes.checked_div(r.cells.len()).unwrap_or(0)
    );
}

fn run_program_args(bin: &Path, args: &[&str]) -> String {
    let out = Command::new(bin).args(args).output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn exported_c_chooses_the_inputs_of_simulate() {
    assert_eq!(pwac::export::LOCATE_TOL, REPLAY_TOL, "one location rule");
    if !has_cc() {
        println!("note: no `cc` on the PATH; the exported C is neither compiled nor run");
        return;
    }
    let root = scratch("export_c");
    let examples_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut examples: Vec<PathBuf> = std::fs::read_dir(&examples_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "pwa"))
        .collect();
    examples.sort();
    let mut controllers = 0;
    // A controller that chooses a discrete input is refused (`unexportable_files_…` below).
    let switched: Vec<&PathBuf> = examples
        .iter()
        .filter(|f| {
            let p = pwac::lower::compile_file(f).unwrap().0;
            p.systems.iter().any(|s| s.switch.is_some())
        })
        .collect();
    for file in &examples {
        if switched.contains(&file) {
            continue;
        }
        let name = file.file_stem().unwrap().to_string_lossy().to_string();
        // As compile writes it by default: the run's shared fixture.
        let fixture_support::Compiled {
            dir: out,
            seconds: secs,
        } = fixture_support::example_json(&format!("{name}.pwa"));
        if secs > COMPILE_LIMIT_S {
            println!("note: {name} skipped, its compile took {secs:.0} s");
            continue;
        }
        let program = pwac::lower::compile_file(file).unwrap().0;
        let cs = fixture_support::files_ending(&out, ".controller.json");
        for (i, c) in cs.iter().enumerate() {
            let stem = c
                .file_name()
                .unwrap()
                .to_string_lossy()
                .replace(".controller.json", "");
            check_controller(
                &program,
                c,
                &root.join(format!("{stem}.c-out")),
                0x5EED + i as u64,
            );
            controllers += 1;
        }
    }
    assert!(
        controllers >= examples.len() - switched.len(),
        "every example has a controller"
    );
}

/// A change made to a controller file.
type Change = dyn Fn(&mut serde_json::Value);

/// A file that is no controller, one written before controllers held their cells, one with
/// an entry that applies no input and one with an unknown semantics are refused with their
/// codes, and nothing is written.
#[test]
fn unexportable_files_are_refused_with_a_code() {
    let root = scratch("export_c_refused");
    let out = root.join("out");
    let not_json = root.join("model.pwa");
    std::fs::write(&not_json, "system s {}\n").unwrap();
    let o = export_c(&not_json, &out, &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pwac::export::not_a_controller"));
    // A self-contained controller with its cells removed.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/mpt_pwa3d.pwa");
    let built = root.join("built");
    let o = pwac()
        .arg("compile")
        .arg(&src)
        .args(["--emit", "json", "--out-dir"])
        .arg(&built)
        .output()
        .unwrap();
    assert!(o.status.success());
    let cpath = built.join("mpt_pwa3d.home.controller.json");
    let good: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cpath).unwrap()).unwrap();
    // Each change of the file and the code it must meet.
    let no_cells = |v: &mut serde_json::Value| {
        v.as_object_mut().unwrap().remove("cells");
    };
    let no_u = |v: &mut serde_json::Value| {
        let e = v["entries"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|e| e["rank"].as_u64() > Some(0))
            .unwrap();
        e.as_object_mut().unwrap().remove("u");
    };
    let bad_semantics = |v: &mut serde_json::Value| v["semantics"] = "fast".into();
    // A Büchi game's rank 0 is no goal: its controller is refused, not exported as a reach.
    let buchi = |v: &mut serde_json::Value| v["acceptance"] = "buchi".into();
    // A discrete input chosen by the controller has no column in the C tables.
    let switched = |v: &mut serde_json::Value| {
        v["model"]["discrete_input"] = serde_json::json!({"name": "s", "values": ["on", "off"]});
    };
    let cases: [(&str, &Change); 5] = [
        ("pwac::export::not_self_contained", &no_cells),
        ("pwac::export::no_input", &no_u),
        ("pwac::export::malformed", &bad_semantics),
        ("pwac::export::unsupported_acceptance", &buchi),
        ("pwac::export::unsupported_switch", &switched),
    ];
    for (code, change) in cases {
        let mut v = good.clone();
        change(&mut v);
        let path = root.join("changed.controller.json");
        std::fs::write(&path, v.to_string()).unwrap();
        let o = export_c(&path, &out, &[]);
        assert_eq!(o.status.code(), Some(1), "{code}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(code) && err.contains("help"), "{code}: {err}");
    }
    assert!(!out.exists(), "a refused export writes nothing");
}
