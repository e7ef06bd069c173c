//! Spec-guided refinement of the Büchi and co-Büchi games (docs/semantics.md, "Refinement of
//! specs that hold forever"), on a 2-D integrator with a bounded disturbance and two
//! obstacles whose X_0 is only the cells of its regions (no grid cuts: refinement makes
//! every cell there is):
//!
//! - the patrol `G F a & G F b & G !(obstacle | wall)`: the refined controller's coverage
//!   against the share of sampled points of X that its cells win, and against the largest
//!   share any controller can have (X less the obstacles); closed-loop runs of 500 steps from
//!   sampled winning states, half with uniform disturbances and half with W's vertices, their
//!   safety, visits and gaps read here on the concrete states, not by the library's monitor;
//! - the reach-and-stay `F G b` on the same robot: every run ends in b and stays, having left
//!   it for at most as many steps as the controller has levels;
//! - `pwac simulate --controller` replaying the file `pwac compile --refine` writes.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::sampling_support::XorShift as Rng;
use pwac::model::{Program, Spec, System};
use pwac::simulate::{closed_loop, Replay, SimOptions, Trace};
use pwac::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};

/// The robot: `x+ = x + u + w` on [0, 4]², |u| <= 0.5, |w| <= 0.05, regions only.
const ROBOT: &str = "system robot {
    state x1 in [0, 4], x2 in [0, 4];
    input u1 in [-0.5, 0.5], u2 in [-0.5, 0.5];
    disturbance w1 in [-0.05, 0.05], w2 in [-0.05, 0.05];
    region a = { 0 <= x1 <= 1, 0 <= x2 <= 1 };
    region b = { 3 <= x1 <= 4, 3 <= x2 <= 4 };
    region obstacle = { 1.5 <= x1 <= 2.5, 1.5 <= x2 <= 2.5 };
    region wall = { 0 <= x1 <= 1.5, 2.5 <= x2 <= 3 };
    mode move on { x1 <= 4 } { x1' = x1 + u1 + w1; x2' = x2 + u2 + w2; }
}
spec patrol for robot = G F a & G F b & G !(obstacle | wall);
spec stay for robot = F G b;
controller for robot { inputs grid 8; }
";

/// The boxes of the robot's regions, as `[lo1, hi1, lo2, hi2]` (typed here, not read back).
const A: [f64; 4] = [0.0, 1.0, 0.0, 1.0];
const B: [f64; 4] = [3.0, 4.0, 3.0, 4.0];
const OBSTACLE: [f64; 4] = [1.5, 2.5, 1.5, 2.5];
const WALL: [f64; 4] = [0.0, 1.5, 2.5, 3.0];

/// The share of X no controller of the patrol can win: the obstacle and the wall, 1.75 of 16.
const BLOCKED_SHARE: f64 = 1.75 / 16.0;

/// How far inside a box a point must be to count as in it (the monitor's rule), and how far
/// outside to count as out of it.
const EDGE_TOL: f64 = 1e-9;

/// Points of X sampled for the coverage check, and the closed-loop runs per spec.
const SAMPLES: usize = 20_000;
const RUNS: usize = 200;
const STEPS: usize = 500;

fn strictly_in(bx: &[f64; 4], x: &[f64]) -> bool {
    x[0] > bx[0] + EDGE_TOL
        && x[0] < bx[1] - EDGE_TOL
        && x[1] > bx[2] + EDGE_TOL
        && x[1] < bx[3] - EDGE_TOL
}

fn in_box(bx: &[f64; 4], x: &[f64]) -> bool {
    x[0] >= bx[0] - EDGE_TOL
        && x[0] <= bx[1] + EDGE_TOL
        && x[1] >= bx[2] - EDGE_TOL
        && x[1] <= bx[3] + EDGE_TOL
}

fn robot() -> Program {
    pwac::lower::compile_str("robot.pwa", ROBOT).expect("compiles")
}

/// A refined controller of the robot: the spec, the refinement's output and the replay.
struct Refined<'a> {
    spec: &'a Spec,
    out: pwac::refine::Refined,
    replay: Replay,
}

/// The refined cover and controller of the spec `name`, by the library as `compile
/// --refine` runs it (the file's grid of inputs, a 100 % target, 60 s), with the share of
/// sampled points of X its cells win checked against its coverage.
fn refined<'a>(prog: &'a Program, name: &str, rng: &mut Rng) -> Refined<'a> {
    let sys = &prog.systems[0];
    let spec = prog
        .specs
        .iter()
        .find(|s| s.name == name)
        .expect("the spec");
    let o = pwac::pipeline::Overrides::default();
    let tasks = pwac::pipeline::refine_tasks(&o, sys, &[spec]).expect("tasks");
    let opts = pwac::refine::RefineOptions {
        target_coverage: 1.0,
        max_seconds: 60.0,
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let out = pwac::refine::refine(sys, &tasks, &opts).expect("refines");
    crate::refine::assert_phases(&out, start.elapsed().as_secs_f64(), true, name);
    let c = &out.controllers[0];
    assert!(c.realizable, "{name}");
    let replay = Replay::from_controller(sys, &out.abstraction, c).expect("replays");
    let share = sampled_share(&replay, rng);
    eprintln!(
        "{name} refined: {} cells, {} transitions, coverage {:.2} % (sampled {:.2} %), max \
         rank {}",
        out.abstraction.cells.len(),
        out.abstraction.transitions.len(),
        c.coverage * 100.0,
        share * 100.0,
        c.max_rank()
    );
    assert!(
        (share - c.coverage).abs() < 0.01,
        "{name}: {share} against {}",
        c.coverage
    );
    Refined { spec, out, replay }
}

/// The share of `SAMPLES` uniform points of X that some winning cell of `replay` holds.
fn sampled_share(replay: &Replay, rng: &mut Rng) -> f64 {
    let won = (0..SAMPLES)
        .filter(|_| {
            let x = [4.0 * rng.next_f64(), 4.0 * rng.next_f64()];
            replay.locate(&x, None).is_some()
        })
        .count();
    won as f64 / SAMPLES as f64
}

/// `RUNS` closed-loop runs of `STEPS` steps from uniform winning starts, half with uniform
/// disturbances and half with W's vertices, each trace handed to `check`.
fn runs(sys: &System, spec: &Spec, replay: &Replay, rng: &mut Rng, mut check: impl FnMut(&Trace)) {
    let w = &sys.disturbance.as_ref().expect("disturbed").w;
    let mut done = 0;
    while done < RUNS {
        let x0 = [4.0 * rng.next_f64(), 4.0 * rng.next_f64()];
        if replay.locate(&x0, None).is_none() {
            continue;
        }
        let kind = if done % 2 == 0 {
            DisturbanceKind::Random
        } else {
            DisturbanceKind::Vertices
        };
        // The generator's next state seeds the run's draws of w.
        rng.next_f64();
        let seed = rng.0;
        let opts = SimOptions {
            steps: STEPS,
            disturbance: Some(DisturbanceSampler::new(w, kind, seed).expect("W")),
        };
        let t = closed_loop(sys, spec, replay, &x0, &opts).expect("starts");
        assert!(t.end.succeeded(), "from {x0:?}: {:?}", t.end);
        assert_eq!(t.steps.len(), STEPS + 1, "from {x0:?}");
        check(&t);
        done += 1;
    }
}

/// The longest stretch of steps without a visit of `bx` (from t = 0, between visits, and
/// to the end), and the number of visits.
fn visits(t: &Trace, bx: &[f64; 4]) -> (usize, usize) {
    let at: Vec<usize> = (0..t.steps.len())
        .filter(|&i| strictly_in(bx, &t.steps[i].x))
        .collect();
    let mut gap = at.first().copied().unwrap_or(t.steps.len());
    for w in at.windows(2) {
        gap = gap.max(w[1] - w[0]);
    }
    gap = gap.max(t.steps.len() - 1 - at.last().copied().unwrap_or(0));
    (at.len(), gap)
}

#[test]
fn the_refined_patrol_wins_all_but_the_obstacles_and_its_runs_visit_a_and_b_forever() {
    let started = std::time::Instant::now();
    let prog = robot();
    let sys = &prog.systems[0];
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let Refined { spec, out, replay } = refined(&prog, "patrol", &mut rng);
    let c = &out.controllers[0];
    // Nothing in the obstacle or the wall can win, and refinement gets the rest.
    assert!(c.coverage <= 1.0 - BLOCKED_SHARE + 1e-9, "{}", c.coverage);
    assert!(c.coverage >= 1.0 - BLOCKED_SHARE - 0.03, "{}", c.coverage);
    let max_rank = c.max_rank();
    let (mut violations, mut fewest, mut longest) = (0, usize::MAX, 0);
    runs(sys, spec, &replay, &mut rng, |t| {
        for s in &t.steps {
            let x = &s.x;
            let inside = (0..2).all(|i| (-EDGE_TOL..=4.0 + EDGE_TOL).contains(&x[i]));
            violations +=
                usize::from(!inside || strictly_in(&OBSTACLE, x) || strictly_in(&WALL, x));
        }
        for bx in [&A, &B] {
            let (n, gap) = visits(t, bx);
            fewest = fewest.min(n);
            longest = longest.max(gap);
        }
        let watch = t.watch.as_ref().expect("watched");
        assert!(
            watch.violation.is_none(),
            "the monitor agrees: {:?}",
            t.steps[0].x
        );
    });
    eprintln!(
        "patrol: {RUNS} runs of {STEPS} steps: {violations} safety violations, fewest visits \
         of a or b {fewest}, longest gap {longest} steps; {:.1} s in all",
        started.elapsed().as_secs_f64()
    );
    assert_eq!(violations, 0);
    // A round (a, then b) is complete within `max rank` steps of any winning state, so b
    // comes back within max rank + 1 steps and a within two rounds.
    assert!(
        longest <= 2 * (max_rank + 1),
        "gap {longest}, max rank {max_rank}"
    );
    assert!(fewest >= STEPS / (2 * (max_rank + 1)), "{fewest} visits");
}

#[test]
fn the_refined_reach_and_stay_ends_every_run_in_b() {
    let started = std::time::Instant::now();
    let prog = robot();
    let sys = &prog.systems[0];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let Refined { spec, out, replay } = refined(&prog, "stay", &mut rng);
    let c = &out.controllers[0];
    let levels = c.max_rank();
    let (mut latest, mut most_outside) = (0, 0);
    runs(sys, spec, &replay, &mut rng, |t| {
        let outside: Vec<usize> = (0..t.steps.len())
            .filter(|&i| !in_box(&B, &t.steps[i].x))
            .collect();
        // In b at the end, and from the step after the last one outside to the end.
        let settle = outside.last().map_or(0, |&i| i + 1);
        assert!(
            settle < t.steps.len(),
            "from {:?}: never settles",
            t.steps[0].x
        );
        latest = latest.max(settle);
        most_outside = most_outside.max(outside.len());
    });
    eprintln!(
        "stay: {RUNS} runs of {STEPS} steps: latest settling step {latest}, most steps \
         outside b {most_outside}; {:.1} s in all",
        started.elapsed().as_secs_f64()
    );
    // A step outside the good states lowers the level, which never rises: a run is outside b
    // for at most `max rank` steps in all.
    assert!(
        most_outside <= levels,
        "{most_outside} steps outside b, {levels} levels"
    );
}

#[test]
fn pwac_simulate_replays_the_refined_patrol_file() {
    use std::process::Command;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("omega_refine");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("robot.pwa");
    std::fs::write(&model, ROBOT).unwrap();
    let out = dir.join("out");
    let compile = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("compile")
        .arg(&model)
        .args([
            "--refine",
            "--spec",
            "patrol",
            "--emit",
            "json",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&compile.stdout);
    assert!(compile.status.success(), "{text}");
    let sim = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("simulate")
        .arg(&model)
        .args([
            "--from",
            "3.6,0.4",
            "--steps",
            "500",
            "--seed",
            "7",
            "--controller",
        ])
        .arg(out.join("robot.patrol.controller.json"))
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&sim.stdout);
    assert!(
        sim.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    assert!(text.contains("refined,"), "the refined cover: {text}");
    assert!(
        text.contains("500 step(s), each in the game's winning region"),
        "{text}"
    );
    assert!(text.contains("safety part: no violation"), "{text}");
    for p in ["a", "b"] {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("recurrent `{p}`: ")))
            .unwrap_or_else(|| panic!("no visits of {p}: {text}"));
        let n: usize = line
            .split(": ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|n| n.parse().ok())
            .expect("a count");
        assert!(n >= 5, "{line}");
    }
}
