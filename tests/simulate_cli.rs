//! `pwac simulate`: replaying the controller `compile` wrote, building one, open loop, CSV,
//! the trajectory on the SVG; and the pictures of 1-D and 3-D systems.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pwac_simulate_{}_{name}", std::process::id()))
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

fn out(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The step rows of a table (lines that start with a step number).
fn rows(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .map(str::to_string)
        .collect()
}

/// `tour` at order 4 (the file's order) wins from (-2.9, 0.2) (README). Replaying the files
/// `compile` wrote gives the same run as building the controller in `simulate`, and the first
/// step is the paper's mode m1 computed by hand.
#[test]
fn replaying_the_compiled_controller_matches_building_it() {
    let d = tmp("replay");
    let ds = d.to_str().unwrap();
    let o = pwac(&[
        "compile",
        &pola(),
        "--spec",
        "tour",
        "--emit",
        "json",
        "--out-dir",
        ds,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let ctl = d.join("pola2013.tour.controller.json");
    let replay = pwac(&[
        "simulate",
        &pola(),
        "--controller",
        ctl.to_str().unwrap(),
        "--from",
        "-2.9, 0.2",
    ]);
    assert_eq!(
        replay.status.code(),
        Some(0),
        "{}{}",
        out(&replay),
        err(&replay)
    );
    assert!(out(&replay).contains("replaying"), "{}", out(&replay));
    assert!(
        out(&replay).contains("spec `tour` met at step 2"),
        "{}",
        out(&replay)
    );
    let built = pwac(&["simulate", &pola(), "--from", "-2.9,0.2"]);
    assert_eq!(built.status.code(), Some(0), "{}", err(&built));
    assert_eq!(rows(&out(&replay)), rows(&out(&built)));
    // x1' = 0.5 x1 + 3, x2' = -0.5 x2 + 0.7 (mode m1, B = 0): (1.55, 0.6).
    let csv = pwac(&["simulate", &pola(), "--from", "-2.9,0.2", "--format", "csv"]);
    let text = out(&csv);
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines[0], "t,x1,x2,mode,cell,q,rank,u1,u2");
    let one: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(one[0], "1");
    assert!(
        (one[1].parse::<f64>().unwrap() - 1.55).abs() < 1e-12,
        "{}",
        lines[2]
    );
    assert!(
        (one[2].parse::<f64>().unwrap() - 0.6).abs() < 1e-12,
        "{}",
        lines[2]
    );
    assert_eq!(one[3], "m3");
    // The controller file holds its cells: without the abstraction beside it, the replay
    // is the same.
    std::fs::remove_file(d.join("pola2013.abstraction.json")).unwrap();
    let alone = pwac(&[
        "simulate",
        &pola(),
        "--controller",
        ctl.to_str().unwrap(),
        "--from",
        "-2.9,0.2",
    ]);
    assert_eq!(alone.status.code(), Some(0), "{}", err(&alone));
    assert_eq!(rows(&out(&alone)), rows(&out(&built)));
    // A file written before controllers held their cells needs its abstraction, and the
    // replay says what is missing.
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ctl).unwrap()).unwrap();
    old.as_object_mut().unwrap().remove("cells");
    let old_ctl = d.join("old.controller.json");
    std::fs::write(&old_ctl, old.to_string()).unwrap();
    let o = pwac(&[
        "simulate",
        &pola(),
        "--controller",
        old_ctl.to_str().unwrap(),
        "--from",
        "-2.9,0.2",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("--abstraction FILE"), "{}", err(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_losing_start_points_to_the_open_loop() {
    let o = pwac(&["simulate", &pola(), "--from", "-2.5, 0.5"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("no winning cell"), "{}", err(&o));
    assert!(err(&o).contains("--open-loop"), "{}", err(&o));
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.5, 0.5",
        "--open-loop",
        "--steps",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = out(&o);
    assert!(text.starts_with("open loop:"), "{text}");
    assert!(text.contains("no controller, no guarantee"), "{text}");
    assert_eq!(rows(&text).len(), 4, "{text}");
}

#[test]
fn flags_of_the_built_controller() {
    // `paper` on an LTL spec is refused; `--inputs-grid` and `--order` are taken.
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.9,0.2",
        "--semantics",
        "paper",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("paper_needs_runs"), "{}", err(&o));
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.9,0.2",
        "--order",
        "4",
        "--inputs-grid",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.9,0.2",
        "--precision",
        "1",
    ]);
    assert!(out(&o).contains("order 4"), "{}", out(&o));
    let o = pwac(&["simulate", &pola(), "--from", "1, 2, 3"]);
    assert_eq!(o.status.code(), Some(2));
    let o = pwac(&["simulate", &pola(), "--from", "a,b"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_trajectory_is_drawn_on_the_picture() {
    let svg = tmp("traj.svg");
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.9,0.2",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<polyline"), "no trajectory");
    assert_eq!(text.matches("<title>x(").count(), 3, "x(0), x(1), x(2)");
    assert!(text.contains("spec tour (game), M = 4"));
    let _ = std::fs::remove_file(&svg);
}

#[test]
fn one_dimensional_systems_get_a_strip_and_three_dimensional_ones_a_note() {
    let d = tmp("dims");
    std::fs::create_dir_all(&d).unwrap();
    let one = d.join("one.pwa");
    std::fs::write(
        &one,
        "system line { state p in [0, 4]; input u in [-1, 1];
           region goal = { 3 <= p <= 4 };
           mode m on { p <= 4 } { p' = p + 0.5 u; } }
         spec reach for line = F goal;\n",
    )
    .unwrap();
    let o = pwac(&[
        "compile",
        one.to_str().unwrap(),
        "--emit",
        "svg",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let svg = std::fs::read_to_string(d.join("line.reach.svg")).expect("a 1-D picture");
    assert!(svg.contains("mode domain (lower band)"));
    let three = d.join("three.pwa");
    std::fs::write(
        &three,
        "system cube { state a in [0, 1], b in [0, 1], c in [0, 1]; input u in [-1, 1];
           region goal = { a >= 0.5 };
           mode m on { a <= 1 } { a' = 0.5 a + 0.1 u; b' = 0.5 b; c' = 0.5 c; } }
         spec reach for cube = F goal;
         abstraction for cube { order 0; }\n",
    )
    .unwrap();
    let o = pwac(&[
        "compile",
        three.to_str().unwrap(),
        "--emit",
        "svg",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("note: no SVG for `cube`"), "{}", err(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// Without `--controller`, `simulate` builds the abstraction with the file's settings, its
/// bounds included, as `compile` does: a `max_states` the order passes stops it.
#[test]
fn the_built_abstraction_honours_the_files_max_states() {
    let d = tmp("max_states");
    std::fs::create_dir_all(&d).unwrap();
    let text = std::fs::read_to_string(pola()).unwrap().replace(
        "abstraction for pola2013 { order 4;",
        "abstraction for pola2013 { order 4; max_states 20;",
    );
    assert!(
        text.contains("max_states 20;"),
        "the example's settings moved"
    );
    let file = d.join("bounded.pwa");
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    for args in [
        vec!["simulate", f, "--from", "-2.9, 0.2"],
        vec!["compile", f, "--emit", "none"],
    ] {
        let o = pwac(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", err(&o));
        assert!(
            err(&o).contains("pwac::abstraction::too_many_states"),
            "{args:?}: {}",
            err(&o)
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The coverage a run prints: `coverage 81.25 %` in compile's spec line or simulate's head.
fn coverage_said(text: &str, spec: &str) -> String {
    text.lines()
        .find(|l| l.contains(&format!("`{spec}`")) && l.contains("coverage "))
        .and_then(|l| l.split("coverage ").nth(1))
        .and_then(|r| r.split(" %").next())
        .unwrap_or_else(|| panic!("no coverage of `{spec}` in:\n{text}"))
        .to_string()
}

/// `compile` and `simulate` share the flags that decide what is built: with the same
/// refinement budget (a target of 40 % of X, met before the file's 81.25 %), both build the
/// same refined cover and print the same coverage; the budget flags conflict with
/// `--controller`, and without refinement they are said to be unread.
#[test]
fn simulate_takes_the_build_flags_of_compile() {
    let rover = root().join("examples/rover_dock.pwa");
    let rover = rover.to_str().unwrap();
    let d = tmp("build_flags");
    let budget = ["--target-coverage", "40", "--max-seconds", "20"];
    let mut args = vec![
        "compile",
        rover,
        "--emit",
        "none",
        "--out-dir",
        d.to_str().unwrap(),
    ];
    args.extend(budget);
    let compiled = pwac(&args);
    assert_eq!(compiled.status.code(), Some(0), "{}", err(&compiled));
    let mut args = vec!["simulate", rover, "--from", "auto"];
    args.extend(budget);
    let simulated = pwac(&args);
    assert_eq!(simulated.status.code(), Some(0), "{}", err(&simulated));
    let (c, s) = (
        coverage_said(&format!("{}{}", out(&compiled), err(&compiled)), "park"),
        coverage_said(&out(&simulated), "park"),
    );
    assert_eq!(c, s);
    assert_ne!(c, "81.25", "the target of 40 % stopped refinement early");
    let o = pwac(&[
        "simulate",
        rover,
        "--from",
        "auto",
        "--controller",
        "x.json",
        "--max-seconds",
        "5",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let o = pwac(&[
        "simulate",
        &pola(),
        "--from",
        "-2.9,0.2",
        "--max-seconds",
        "5",
    ]);
    assert!(
        err(&o).contains("`--max-seconds` is read only by spec-guided refinement"),
        "{}",
        err(&o)
    );
}
