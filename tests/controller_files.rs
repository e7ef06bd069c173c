//! The files `pwac compile` writes, used as a user uses them: every example compiled by the
//! binary with its default settings (uniform and refined, disturbed and not, 2-D to 4-D), and
//! each controller it wrote replayed from its JSON by `pwac::simulate` over 1,000 closed-loop
//! runs from winning starts. The checks are recomputed here, not taken from the replay: each
//! step follows the model's dynamics from a mode whose domain holds `x`, `u` lies in U and
//! `w` in W; a `game` run ends accepted, and the spec's own DFA (built from the model, run on
//! the regions of the visited points) accepts; a `paper` run ends in `Post_q`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::closed_loop_support;
use crate::fixture_support;

use closed_loop_support::{letter_of, Rng};
use nalgebra::DVector;
use pwac::document::{AbstractionDoc, ControllerDoc};
use pwac::model::{Program, Semantics, System};
use pwac::simulate::{self, End, Replay, SimOptions, Trace};
use pwac::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Closed-loop runs per controller.
const RUNS: usize = 1_000;
/// Slack of the membership tests (points on a shared face belong to both neighbours).
const TOL: f64 = 1e-9;
/// Slack of the recomputed dynamics.
const STEP_TOL: f64 = 1e-12;

fn pwac() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pwac"))
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// A fresh directory under the target dir (removed first).
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `pwac compile FILE --emit json --out-dir DIR FLAGS…`, which must succeed.
fn compile(file: &Path, dir: &Path, flags: &[&str]) {
    let out = pwac()
        .arg("compile")
        .arg(file)
        .args(["--emit", "json", "--out-dir"])
        .arg(dir)
        .args(flags)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "compile {} {flags:?}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every step of the trace follows the model (see the module's doc).
fn check_dynamics(sys: &System, trace: &Trace, what: &str) {
    for pair in trace.steps.windows(2) {
        let (s, next) = (&pair[0], &pair[1]);
        let Some(m) = s.mode else { continue };
        let Some(u) = s.u.as_ref() else { continue };
        assert!(
            sys.modes[m].domain.contains_point(&s.x, 1e-7),
            "{what} t = {}: {:?} is not in the domain of `{}`",
            s.t,
            s.x,
            sys.modes[m].name
        );
        assert!(
            u.is_empty() || sys.u.contains_point(u, TOL),
            "{what}: u ∉ U"
        );
        let map = &sys.modes[m].map;
        let mut want = &map.a * DVector::from_column_slice(&s.x) + &map.f;
        if !u.is_empty() {
            want += &map.b * DVector::from_column_slice(u);
        }
        if let Some(w) = &s.w {
            let d = sys.disturbance.as_ref().expect("w only when disturbed");
            assert!(d.w.contains_point(w, TOL), "{what}: w = {w:?} ∉ W");
            want += sys.e(m).expect("a disturbed mode") * DVector::from_column_slice(w);
        }
        let got = DVector::from_column_slice(&next.x);
        assert!(
            (&got - &want).amax() <= STEP_TOL * (1.0 + want.amax()),
            "{what} t = {}: x' = {got:?}, the model gives {want:?}",
            s.t
        );
    }
}

/// Does the spec's DFA, built from the model, accept the regions of the visited points?
fn dfa_accepts(sys: &System, spec: &pwac::model::Spec, trace: &Trace) -> bool {
    let props = pwac::pipeline::propositions(sys);
    let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).unwrap();
    let letter = |x: &[f64]| letter_of(sys, &dfa.propositions, x, 1e-7);
    let mut q = dfa.initial[0];
    for s in &trace.steps {
        q = pwac::synthesis::dfa_step(&dfa, q, letter(&s.x)).unwrap();
    }
    dfa.states[q].accepting
}

fn read(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// What the runs of one controller gave.
#[derive(Debug, Default)]
struct Tally {
    runs: usize,
    accepted: usize,
    vertex_runs: usize,
}

/// 1,000 runs of the controller file `cpath` of `program`, from random points of its winning
/// initial cells; half of a disturbed model's runs draw w at W's vertices.
fn replay_runs(program: &Program, cpath: &Path) -> Tally {
    let c = read(cpath);
    let spec_name = c["spec"].as_str().unwrap();
    let spec = program.specs.iter().find(|s| s.name == spec_name).unwrap();
    let sys = program
        .systems
        .iter()
        .find(|s| s.name == spec.system)
        .unwrap();
    let doc: ControllerDoc = serde_json::from_value(c.clone()).unwrap();
    // The controller file alone is replayed (it holds its cells) ...
    let r =
        Replay::from_doc(sys, &doc, None).unwrap_or_else(|e| panic!("{}: {e}", cpath.display()));
    // ... and its cells are the abstraction's states of the same names, row for row.
    let apath = cpath.with_file_name(format!("{}.abstraction.json", sys.name));
    let abs: AbstractionDoc = serde_json::from_value(read(&apath)).unwrap();
    for cell in doc.cells.as_deref().unwrap() {
        let st = abs
            .states
            .iter()
            .find(|s| s.name.as_deref() == Some(cell.name.as_str()))
            .unwrap_or_else(|| panic!("{}: no state `{}`", apath.display(), cell.name));
        assert_eq!(st.a.as_ref(), Some(&cell.a), "{}", cell.name);
        assert_eq!(st.b.as_ref(), Some(&cell.b), "{}", cell.name);
        assert_eq!(st.mode.as_deref(), Some(cell.mode.as_str()));
        assert_eq!(st.labels, cell.labels);
    }
    let what = cpath.file_name().unwrap().to_string_lossy().to_string();
    let winning: Vec<usize> = r
        .initial_ranks()
        .iter()
        .enumerate()
        .filter_map(|(i, k)| k.map(|_| i))
        .collect();
    let mut tally = Tally::default();
    if winning.is_empty() {
        return tally;
    }
    let max_rank = r.entries.values().map(|e| e.rank).max().unwrap_or(0);
    let mut rng = Rng(0x5EED ^ what.len() as u64);
    for run in 0..RUNS {
        let cell = winning[run % winning.len()];
        let x0 = rng.point_in(&r.cells[cell].poly);
        let disturbance = sys.disturbance.as_ref().map(|d| {
            let kind = if run % 2 == 0 {
                DisturbanceKind::Vertices
            } else {
                DisturbanceKind::Random
            };
            tally.vertex_runs += usize::from(kind == DisturbanceKind::Vertices);
            DisturbanceSampler::new(&d.w, kind, run as u64).unwrap()
        });
        let opts = SimOptions {
            steps: max_rank + 2,
            disturbance,
        };
        let trace = simulate::closed_loop(sys, spec, &r, &x0, &opts)
            .unwrap_or_else(|e| panic!("{what} from {x0:?}: {e}"));
        check_dynamics(sys, &trace, &what);
        match (r.semantics, &trace.end) {
            (Semantics::Game, End::Accepted { .. }) => {
                assert!(
                    dfa_accepts(sys, spec, &trace),
                    "{what} from {x0:?}: the spec's DFA rejects the visited regions"
                );
                tally.accepted += 1;
            }
            (Semantics::Paper, End::InPost | End::Stopped { .. }) => {}
            (_, end) => panic!("{what} from {x0:?}: {end:?}"),
        }
        tally.runs += 1;
    }
    tally
}

/// Every controller of every example, as `compile` writes it by default, and refined ones of
/// a disturbed model, replay from the files with no violation.
#[test]
fn every_written_controller_replays_from_winning_starts() {
    let dir = scratch("controller_files_replay");
    let mut files: Vec<(Program, PathBuf)> = Vec::new();
    let mut compiled = |file: &str, sub: &str, flags: &[&str]| {
        // The examples as compile writes them by default: the run's shared fixtures.
        let out = if flags.is_empty() {
            fixture_support::example_json(file).dir
        } else {
            let out = dir.join(sub);
            compile(&example(file), &out, flags);
            out
        };
        let program = pwac::lower::compile_file(&example(file)).unwrap().0;
        let cs = fixture_support::files_ending(&out, ".controller.json");
        assert!(!cs.is_empty(), "{file}: no controller written");
        for c in cs {
            files.push((program.clone(), c));
        }
    };
    let mut examples: Vec<String> = std::fs::read_dir(example(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".pwa"))
        .collect();
    examples.sort();
    for e in &examples {
        compiled(e, e.trim_end_matches(".pwa"), &[]);
    }
    // Refined and disturbed (rover_dock above is refined by its file, undisturbed).
    compiled(
        "river_boat.pwa",
        "river_refined",
        &["--refine", "--max-states", "250"],
    );
    let mut refined = 0;
    for (program, cpath) in &files {
        let c = read(cpath);
        refined += usize::from(c["order"].is_null());
        let t = replay_runs(program, cpath);
        eprintln!(
            "{}: {} runs, {} accepted, {} with w at W's vertices",
            cpath.display(),
            t.runs,
            t.accepted,
            t.vertex_runs
        );
        let coverage = c["coverage"].as_f64().unwrap();
        if coverage > 0.0 {
            assert_eq!(t.runs, RUNS, "{}", cpath.display());
        }
    }
    assert!(refined >= 3, "refined controllers replayed: {refined}");
}

/// The reproduction: the refined controller `compile` writes for `rover_dock` (its
/// file asks for `refine;`) is replayed by `pwac simulate --controller` from (0.5, 7.5).
/// It once stopped with "the controller's `order` is not a whole number".
#[test]
fn simulate_replays_the_rovers_refined_controller() {
    let dir = fixture_support::example_json("rover_dock.pwa").dir;
    let cpath = dir.join("rover.park.controller.json");
    assert!(read(&cpath)["order"].is_null(), "the cover is refined");
    let out = pwac()
        .arg("simulate")
        .arg(example("rover_dock.pwa"))
        .arg("--controller")
        .arg(&cpath)
        .args(["--from", "0.5, 7.5"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("(game, refined, coverage"), "{stdout}");
    assert!(stdout.contains("spec `park` met at step"), "{stdout}");
}

/// The files of a directory by name (none of them a directory).
fn files_of(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// SIGINT at every `writing` line of `compile` (and a little after): each file left is the
/// old run's or the complete new one, none is partial, no temporary file is left, and an
/// interrupted run says "interrupted" and exits with 130.
#[test]
fn sigint_while_writing_leaves_old_or_complete_files() {
    use std::io::{BufRead, BufReader};
    let root = scratch("controller_files_sigint");
    let file = example("pola2013.pwa");
    // The old outputs (order 3) and the new ones (the file's order 4) differ in every file.
    let old_dir = root.join("old");
    compile(&file, &old_dir, &["--emit", "json,dot,svg", "--order", "3"]);
    let new_dir = root.join("new");
    compile(&file, &new_dir, &["--emit", "json,dot,svg"]);
    let (old, new) = (files_of(&old_dir), files_of(&new_dir));
    let lines = new.len();
    let (mut interrupted, mut mixed) = (0, 0);
    for k in 1..=lines {
        for delay_us in [0u64, 300, 2_000] {
            let dir = root.join(format!("run_{k}_{delay_us}"));
            std::fs::create_dir_all(&dir).unwrap();
            for (n, b) in &old {
                std::fs::write(dir.join(n), b).unwrap();
            }
            let mut child = pwac()
                .arg("compile")
                .arg(&file)
                .args(["--emit", "json,dot,svg", "--out-dir"])
                .arg(&dir)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            let mut err = String::new();
            let mut seen = 0;
            for line in BufReader::new(child.stderr.take().unwrap()).lines() {
                let line = line.unwrap();
                if line.contains("writing `") {
                    seen += 1;
                    if seen == k {
                        std::thread::sleep(std::time::Duration::from_micros(delay_us));
                        let pid = child.id().to_string();
                        let killed = Command::new("kill").args(["-INT", &pid]).status();
                        assert!(killed.unwrap().success());
                    }
                }
                err.push_str(&line);
                err.push('\n');
            }
            let status = child.wait().unwrap();
            let got = files_of(&dir);
            let mut from_new = 0;
            for (n, b) in &got {
                assert!(!n.contains("pwac-tmp"), "k {k}: temporary file `{n}` left");
                let is_old = old.get(n) == Some(b);
                let is_new = new.get(n) == Some(b);
                assert!(
                    is_old || is_new,
                    "k {k} +{delay_us} µs: `{n}` is partial or foreign"
                );
                from_new += usize::from(is_new && !is_old);
            }
            match status.code() {
                Some(130) => {
                    assert!(err.contains("interrupted"), "{err}");
                    interrupted += 1;
                    mixed += usize::from(from_new > 0 && from_new < new.len());
                }
                Some(0) => assert_eq!(got, new, "a finished run wrote everything"),
                c => panic!("k {k}: exit {c:?}: {err}"),
            }
        }
    }
    eprintln!(
        "{} runs: {interrupted} interrupted, {mixed} of them between old and new files",
        lines * 3
    );
    assert!(
        interrupted >= lines,
        "only {interrupted} runs were interrupted"
    );
    assert!(mixed > 0, "no run was interrupted between two files");
}

/// `simulate --svg` writes no picture of a failed run; `compile --check` writes nothing and
/// does not say "writing"; a directory that takes no file is refused before the build; a
/// failed run leaves no directory it made.
#[test]
fn outputs_only_of_runs_that_succeed() {
    let root = scratch("controller_files_outputs");
    let file = example("pola2013.pwa");
    // (2.9, -1.9) is in no winning cell of `tour` (README).
    let svg = root.join("fail.svg");
    let o = pwac()
        .arg("simulate")
        .arg(&file)
        .args(["--from", "2.9, -1.9", "--svg"])
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!svg.exists(), "a picture of a failed run");
    assert!(String::from_utf8_lossy(&o.stderr).contains("no picture written"));

    let out = root.join("out");
    compile(&file, &out, &["--emit", "json"]);
    let o = pwac()
        .arg("compile")
        .arg(&file)
        .args(["--emit", "json", "--check", "--out-dir"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("writing"), "{err}");

    // A failed build (the state bound passed) leaves no `made/deeper`.
    let made = root.join("made");
    let o = pwac()
        .arg("compile")
        .arg(&file)
        .args(["--max-states", "20", "--out-dir"])
        .arg(made.join("deeper"))
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!made.exists(), "a failed run left its directory");

    // sysfs takes no new file, even from root: refused before any geometry.
    if Path::new("/sys/kernel").is_dir() {
        let o = pwac()
            .arg("compile")
            .arg(&file)
            .args(["--out-dir", "/sys/kernel"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("pwac::cli::out_dir"), "{err}");
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

/// `simulate` without `--controller` builds what `compile` builds: for `rover_dock` (whose
/// file says `refine;`) the refined cover, with the coverage `compile` wrote, and it wins
/// from (0.5, 7.5), where the uniform A_2 it built before refused the start. `--from auto`
/// starts in a winning cell of that cover (shown on the file `compile` wrote: a built
/// controller is replayed through the same JSON, `Replay::from_controller`, so the cover and
/// the start are the same, without refining the rover a second time).
#[test]
fn simulate_builds_what_compile_builds() {
    let dir = fixture_support::example_json("rover_dock.pwa").dir;
    let cpath = dir.join("rover.park.controller.json");
    let c = read(&cpath);
    let want = format!("coverage {:.2} %", c["coverage_percent"].as_f64().unwrap());
    let built = ["--from", "0.5, 7.5", "--steps", "100"];
    let auto = [
        "--controller",
        cpath.to_str().unwrap(),
        "--from",
        "auto",
        "--steps",
        "100",
    ];
    for args in [&built[..], &auto[..]] {
        let o = pwac()
            .arg("simulate")
            .arg(example("rover_dock.pwa"))
            .args(args)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{args:?}: {stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            stdout.contains(&format!("(game, refined, {want}")),
            "{stdout}"
        );
        assert!(stdout.contains("spec `park` met at step"), "{stdout}");
    }
    let o = pwac()
        .arg("simulate")
        .arg(example("pola2013.pwa"))
        .args(["--from", "auto", "--spec", "tour"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("spec `tour` met at step"), "{stdout}");
}

/// After one gain of the model changed, `simulate --controller` refuses the old files with a
/// code that names the mode and what changed; `--allow-stale` replays them with a warning.
/// The files of the model itself replay without a word.
#[test]
fn a_stale_controller_is_refused() {
    let dir = scratch("controller_files_stale");
    let file = example("pola2013.pwa");
    compile(&file, &dir, &["--emit", "json"]);
    let text = std::fs::read_to_string(&file).unwrap();
    let changed = text.replace("x1' = 0.5 x1 + 3;", "x1' = 0.6 x1 + 3;");
    assert_ne!(changed, text);
    let edited = dir.join("edited.pwa");
    std::fs::write(&edited, changed).unwrap();
    let run = |model: &Path, extra: &[&str]| {
        pwac()
            .arg("simulate")
            .arg(model)
            .arg("--controller")
            .arg(dir.join("pola2013.tour.controller.json"))
            .args(["--from", "-2.9, 0.2"])
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&file, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("stale"), "{err}");
    let o = run(&edited, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("pwac::io::stale_controller"), "{err}");
    assert!(err.contains("mode `m1`: A[1,1] 0.5 → 0.6"), "{err}");
    assert!(
        o.stdout.is_empty(),
        "no run: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let o = run(&edited, &["--allow-stale"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning (--allow-stale)"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("simulate `tour`"));
}

/// `compile --check --require-realizable` on stale outputs says they are stale and exits 1,
/// before (and instead of) the unrealizable spec's 3; on fresh outputs it exits 3.
#[test]
fn check_reports_stale_outputs_before_unrealizable_specs() {
    let dir = scratch("controller_files_check");
    let file = example("dionysos_pwa3.pwa");
    compile(&file, &dir, &["--emit", "json"]);
    let check = || {
        pwac()
            .arg("compile")
            .arg(&file)
            .args([
                "--emit",
                "json",
                "--check",
                "--require-realizable",
                "--out-dir",
            ])
            .arg(&dir)
            .output()
            .unwrap()
    };
    // `reach_goal` wins from no initial cell (coverage 0 %).
    let o = check();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    let path = dir.join("dionysos_pwa.reach_p1.controller.json");
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push('\n');
    std::fs::write(&path, text).unwrap();
    let o = check();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("pwac::io::stale_outputs"), "{err}");
}

/// The controller file alone says what it was built for: after the spec's formula changed
/// (and with no abstraction beside it), `simulate --controller` names the spec and both
/// formulas; `compile --check` and `pwac diff` open with the model edit (the mode's matrix,
/// the formula, a changed setting), and the stale-outputs diagnostic repeats it.
#[test]
fn the_files_name_the_model_edit() {
    let dir = scratch("controller_files_edit");
    let file = example("pola2013.pwa");
    compile(&file, &dir, &["--emit", "json"]);
    std::fs::remove_file(dir.join("pola2013.abstraction.json")).unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let changed = text
        .replace(
            "spec tour for pola2013 = X1 &",
            "spec tour for pola2013 = (X1 | X2) &",
        )
        .replace("x1' = 0.5 x1 + 3;", "x1' = 0.6 x1 + 3;");
    assert_ne!(changed, text);
    let edited = dir.join("edited.pwa");
    std::fs::write(&edited, &changed).unwrap();
    let o = pwac()
        .arg("simulate")
        .arg(&edited)
        .arg("--controller")
        .arg(dir.join("pola2013.tour.controller.json"))
        .args(["--from", "-2.9, 0.2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).replace("\n  │ ", " ");
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("pwac::io::stale_controller"), "{err}");
    assert!(err.contains("mode `m1`: A[1,1] 0.5 → 0.6"), "{err}");
    assert!(err.contains("the spec `tour` changed: `(X1 & "), "{err}");
    assert!(err.contains("→ `((X1 | X2) & "), "{err}");
    // Without `--spec`, the spec is the controller's (here the file's second), not the first.
    let o = pwac()
        .arg("simulate")
        .arg(&file)
        .arg("--controller")
        .arg(dir.join("pola2013.paper_q.controller.json"))
        .args(["--from", "auto"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("simulate `paper_q`"), "{out}");
    // `compile --check` with the edited model and another order: the edit, then the files.
    compile(&file, &dir, &["--emit", "json"]);
    let o = pwac()
        .arg("compile")
        .arg(&edited)
        .args(["--emit", "json", "--check", "--order", "3", "--out-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr).replace("\n  │ ", " ");
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    assert!(
        out.contains("  model: mode `m1`: A[1,1] 0.5 → 0.6"),
        "{out}"
    );
    assert!(
        out.contains("  model: settings build.order: 4 → 3"),
        "{out}"
    );
    // The spec's edit as written: the token that changed.
    assert!(
        out.contains("  model: spec `tour`: X1 → (X1 | X2)"),
        "{out}"
    );
    assert!(err.contains("pwac::io::stale_outputs"), "{err}");
    assert!(
        err.contains("since they were written, mode `m1`: A[1,1] 0.5 → 0.6"),
        "{err}"
    );
    // `pwac diff` of two output directories says the same.
    let new_dir = scratch("controller_files_edit_new");
    compile(&edited, &new_dir, &["--emit", "json", "--order", "3"]);
    let o = pwac().arg("diff").arg(&dir).arg(&new_dir).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(
        out.contains("  model: mode `m1`: A[1,1] 0.5 → 0.6"),
        "{out}"
    );
    assert!(
        out.contains("  model: settings build.order: 4 → 3"),
        "{out}"
    );
    // The fingerprints of the three parts tell the same story.
    let fp = |d: &Path| -> serde_json::Value {
        read(&d.join("pola2013.tour.controller.json"))["fingerprint"].clone()
    };
    let (a, b) = (fp(&dir), fp(&new_dir));
    for part in ["system", "spec", "settings"] {
        assert_ne!(a[part], b[part], "{part}: {a} {b}");
    }
    let paper = |d: &Path| read(&d.join("pola2013.paper_q.controller.json"))["fingerprint"].clone();
    assert_eq!(
        paper(&dir)["spec"],
        paper(&new_dir)["spec"],
        "paper_q's spec is unchanged"
    );
}
