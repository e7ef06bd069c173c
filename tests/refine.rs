//! Spec-guided refinement (docs/refinement.md): the refined abstraction is sound (the
//! paper's simulation relation, sampled), its controllers hold in closed loop, the
//! incremental classes equal a from-scratch synthesis on the final cover, coverage never
//! falls from round to round with a fixed input grid (also on the random 2-D corpus), and
//! the result does not depend on the thread count.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::closed_loop_support;
use crate::corpus_support;
use crate::sampling_support;

use closed_loop_support::{game_runs, paper_runs};
use pwac::model::{Program, RefineOperator, Semantics, SpecBody, System};
use pwac::refine::{refine, RefineOptions, Refined, Task};
use pwac::synthesis::classes::{classes, classes_of, ClassChoice};
use pwac::synthesis::paper::RegionAutomaton;
use pwac::synthesis::{game, Overlap};
use sampling_support::check_relation;

/// Closed-loop runs per refined controller.
const RUNS: usize = 1000;
/// Sampled `(x, u)` pairs per refined abstraction (three of them: over 10^5 in all).
const SAMPLES: usize = 40_000;
/// Seconds a test thread can lose to the scheduler outside the clocks it measures (a few
/// time slices of a loaded machine).
const SCHEDULER_SLACK_S: f64 = 0.05;

fn program(path: &str) -> Program {
    let src = std::fs::read_to_string(path).expect("the example exists");
    pwac::lower::compile_str(path, &src).expect("compiles")
}

/// Refines `sys` for the named specs with the file's classes and semantics.
fn run(p: &Program, specs: &[&str], max_states: usize, op: RefineOperator) -> Refined {
    let sys = &p.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let tasks: Vec<Task> = specs
        .iter()
        .map(|n| {
            let spec = p.specs.iter().find(|s| s.name == *n).expect("the spec");
            let semantics = match spec.body {
                SpecBody::Runs(_) => Semantics::Paper,
                SpecBody::Ltl(_) => Semantics::Game,
            };
            Task {
                spec,
                semantics,
                grid: (semantics == Semantics::Game)
                    .then_some(sys.controller.inputs_grid)
                    .flatten(),
                dfa: pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA"),
            }
        })
        .collect();
    let opts = RefineOptions {
        operator: op,
        split: sys.abstraction.split,
        state_budget: max_states,
        max_seconds: 60.0,
        verify_game: true,
        ..RefineOptions::default()
    };
    let start = std::time::Instant::now();
    let r = refine(sys, &tasks, &opts).expect("refinement");
    let game_task = tasks.iter().any(|t| t.semantics == Semantics::Game);
    assert_phases(
        &r,
        start.elapsed().as_secs_f64(),
        game_task,
        &format!("{specs:?}"),
    );
    // Each round, the incremental winning region equals a full solve of the game; on the
    // last cover (after any joining) every cell's cached classes equal those from scratch.
    assert_eq!(r.game_mismatches, 0, "{specs:?}: incremental game differs");
    assert_eq!(r.class_mismatches, 0, "{specs:?}: cached classes differ");
    r
}

/// The phases of a refinement that took `wall` seconds (measured around the call) add up
/// to at most that, none twice: the abstraction and the classes are clocked where their work
/// is done and the game is the rest, so a phase counted twice would pass the wall time. The
/// cover is built, so its phase is not 0; a game task (`game_task`) computes classes, and
/// without one the classes' clock only times calls that return at once.
pub(crate) fn assert_phases(r: &Refined, wall: f64, game_task: bool, what: &str) {
    let p = r.phases;
    let clocked = p.abstraction + p.classes;
    assert!(
        p.abstraction > 0.0 && p.game >= 0.0 && p.classes >= 0.0,
        "{what}: {p:?}"
    );
    if game_task {
        assert!(p.classes > 0.0, "{what}: no classes clocked {p:?}");
    } else {
        assert!(
            p.classes < 1e-3,
            "{what}: classes clocked without a game {p:?}"
        );
    }
    // The run's own clock starts inside the call: 1 ms for what precedes it.
    assert!(
        clocked <= wall && clocked + p.game <= wall + 1e-3,
        "{what}: {p:?} over the {wall} s of the run"
    );
    // The lower bound allows for the scheduler: on a loaded 2-core machine a run of a few
    // milliseconds was once preempted outside the run's own clock for longer than the run
    // (0.5 ms clocked of 4.6 ms), so the ratio only binds runs well above a time slice.
    assert!(
        clocked + p.game + SCHEDULER_SLACK_S >= 0.5 * wall,
        "{what}: {p:?} account for less than half of the {wall} s of the run"
    );
}

/// Coverage per spec never falls from one round to the next.
fn assert_monotone(r: &Refined, what: &str) {
    for w in r.abstraction.rounds.windows(2) {
        for ((n, a), (_, b)) in w[0].coverage.iter().zip(&w[1].coverage) {
            assert!(
                *b >= a - 1e-12,
                "{what}: `{n}` fell from {a} to {b} in round {}",
                w[1].round
            );
        }
    }
}

/// The controllers of the last round equal a synthesis from scratch on the final cover
/// (classes recomputed for every cell), so the classes kept across rounds are right.
fn assert_same_as_scratch(sys: &System, p: &Program, r: &Refined) {
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    for (i, c) in r.controllers.iter().enumerate() {
        if c.semantics != Semantics::Game {
            continue;
        }
        let spec = p.specs.iter().find(|s| s.name == c.spec).expect("spec");
        let choice = match c.inputs_grid {
            Some(k) => ClassChoice::Grid(k),
            None => ClassChoice::Components(Overlap::FullDim),
        };
        // Each cell's classes from scratch, on the grid refinement gave it.
        let cls = match &r.input_grids[i] {
            Some(ks) => {
                let mut cls = vec![Vec::new(); r.abstraction.cells.len()];
                let mut by_k: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
                for (id, &k) in ks.iter().enumerate() {
                    by_k.entry(k).or_default().push(id);
                }
                for (k, ids) in by_k {
                    let fresh = classes_of(sys, &r.abstraction, ClassChoice::Grid(k), &ids)
                        .expect("classes");
                    for (id, c) in ids.into_iter().zip(fresh) {
                        cls[id] = c;
                    }
                }
                cls
            }
            None => classes(sys, &r.abstraction, choice).expect("classes"),
        };
        let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
        let fresh =
            game::synthesize_with(sys, &r.abstraction, &dfa, &c.spec, choice, &cls).expect("game");
        assert_eq!(fresh.entries, c.entries, "`{}`: entries differ", c.spec);
        assert_eq!(fresh.coverage, c.coverage, "`{}`: coverage differs", c.spec);
    }
}

/// Sampled soundness and 1,000 closed-loop runs per realizable controller.
fn check(sys: &System, p: &Program, r: &Refined, seed: u64) {
    let (pairs, cells, misses) = check_relation(sys, &r.abstraction, seed, SAMPLES);
    eprintln!(
        "{}: {} states, {pairs} pairs ({cells} cell checks), {misses} misses",
        sys.name,
        r.abstraction.cells.len()
    );
    assert_eq!(
        misses, 0,
        "{}: the refined abstraction misses pairs",
        sys.name
    );
    for (i, c) in r.controllers.iter().enumerate() {
        assert!(c.realizable, "`{}` should be realizable", c.spec);
        let stats = match c.semantics {
            Semantics::Paper => {
                let spec = p.specs.iter().find(|s| s.name == c.spec).expect("spec");
                let SpecBody::Runs(runs) = &spec.body else {
                    panic!("paper needs runs")
                };
                let q = RegionAutomaton::from_runs(sys, runs, &c.spec).expect("Q");
                paper_runs(sys, &r.abstraction, c, &q, seed + i as u64, RUNS)
            }
            Semantics::Game => game_runs(sys, &r.abstraction, c, seed + i as u64, RUNS),
        };
        eprintln!(
            "  `{}`: coverage {:.2} %, {} runs, {} steps, max rank {}, 0 violations",
            c.spec,
            100.0 * c.coverage,
            stats.runs,
            stats.steps,
            stats.max_rank
        );
    }
}

#[test]
fn pola2013_refined_is_sound_and_holds() {
    let p = program("examples/pola2013.pwa");
    let sys = &p.systems[0];
    let r = run(&p, &["tour", "paper_q"], 700, RefineOperator::Split);
    assert!(r.controllers.iter().all(|c| c.coverage > 0.0));
    assert_same_as_scratch(sys, &p, &r);
    check(sys, &p, &r, 0x5EED_0001);
}

#[test]
fn rover_refined_is_sound_holds_and_is_monotone() {
    let p = program("examples/rover_dock.pwa");
    let sys = &p.systems[0];
    let r = run(&p, &["park"], 1200, RefineOperator::Split);
    let finer = r.input_grids[0]
        .as_ref()
        .expect("a grid task")
        .iter()
        .filter(|&&k| k > 4)
        .count();
    assert!(finer > 0, "no cell of the rover got a finer input grid");
    assert_monotone(&r, "rover");
    assert_same_as_scratch(sys, &p, &r);
    check(sys, &p, &r, 0x5EED_0002);
}

#[test]
fn bisim_split_is_sound_too() {
    let p = program("examples/pola2013.pwa");
    let sys = &p.systems[0];
    let r = run(&p, &["paper_q"], 400, RefineOperator::BisimSplit);
    assert!(r.controllers[0].coverage > 0.5);
    check(sys, &p, &r, 0x5EED_0003);
}

#[test]
fn coverage_never_falls_with_an_input_grid() {
    for (file, spec, states) in [
        ("examples/pola2013.pwa", "tour", 400),
        ("examples/tulip_pwa_robot.pwa", "park", 300),
        ("examples/double_integrator.pwa", "settle", 600),
    ] {
        let mut p = program(file);
        // A fixed grid for every game spec (the file's own, or 2 per axis).
        let k = p.systems[0].controller.inputs_grid.unwrap_or(2);
        p.systems[0].controller.inputs_grid = Some(k);
        let r = run(&p, &[spec], states, RefineOperator::Split);
        assert_monotone(&r, file);
    }
}

#[test]
fn coverage_never_falls_on_the_random_corpus() {
    let mut checked = 0;
    for i in 0..60 {
        let g = corpus_support::gen_2d(i);
        if g.m == 0 || !g.src.contains("region r0") {
            continue;
        }
        let src = format!(
            "{}\nspec go for {n} = F r0;\ncontroller for {n} {{ inputs grid 2; }}\n",
            g.src,
            n = g.name
        );
        let Ok(p) = pwac::lower::compile_str("corpus.pwa", &src) else {
            continue;
        };
        let sys = &p.systems[0];
        let r = run(&p, &["go"], 120, RefineOperator::Split);
        assert_monotone(&r, &g.name);
        let (_, _, misses) = check_relation(sys, &r.abstraction, 17 + i as u64, 2_000);
        assert_eq!(misses, 0, "{}: misses", g.name);
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} corpus systems had a region");
}

/// The incremental game of the rounds equals a full solve in every round (checked inside
/// `run`) where it must re-check and drop states too: label components, several specs with
/// different automata, and overlapping covers (Bisim∘Split) whose coverage is a union.
#[test]
fn incremental_game_equals_full_solve() {
    let mut checked = 0;
    for i in 0..40 {
        let g = corpus_support::gen_2d(i);
        if !g.src.contains("region r0") {
            continue;
        }
        let avoid = if g.src.contains("region r1") {
            format!("spec stay for {n} = !r1 U r0;\n", n = g.name)
        } else {
            String::new()
        };
        let src = format!("{}\nspec go for {n} = F r0;\n{avoid}", g.src, n = g.name);
        let Ok(p) = pwac::lower::compile_str("corpus.pwa", &src) else {
            continue;
        };
        let specs: Vec<&str> = p.specs.iter().map(|s| s.name.as_str()).collect();
        let op = if i % 3 == 0 {
            RefineOperator::BisimSplit
        } else {
            RefineOperator::Split
        };
        let r = run(&p, &specs, 150, op);
        assert_eq!(r.controllers.len(), specs.len());
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} corpus systems had a region");
    let p = program("examples/pola2013.pwa");
    run(&p, &["tour"], 200, RefineOperator::BisimSplit);
}

#[test]
fn rounds_do_not_depend_on_the_thread_count() {
    let p = program("examples/pola2013.pwa");
    let json = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let r = run(&p, &["tour"], 300, RefineOperator::Split);
            let sys = &p.systems[0];
            let mut out = Vec::new();
            pwac::emit::abstraction::write_abstraction_json(
                &mut out,
                sys,
                &sys.abstraction.split,
                &r.abstraction,
                Default::default(),
            )
            .expect("json");
            out
        })
    };
    assert_eq!(json(1), json(2));
}

/// The tasks of `compile --refine` on a file: its specs with the classes the command line
/// would choose (the default grid when the file has none).
fn cli_tasks(p: &Program) -> Vec<Task<'_>> {
    let sys = &p.systems[0];
    let specs: Vec<&pwac::model::Spec> = p.specs.iter().collect();
    pwac::pipeline::refine_tasks(&pwac::pipeline::Overrides::default(), sys, &specs).expect("tasks")
}

/// Issue 23: a 1-D lift whose two specs reach their exact limits (55 % and 40 % of X) stops
/// within 2 rounds of reaching them, in under 10 s, instead of cutting every cell for the
/// spec that is done.
#[test]
fn lift_stops_at_its_limits() {
    let src = "system lift {
        state x in [0, 10];
        input u in [-1, 1];
        region broken = { 4 <= x <= 4.5 };
        region top = { 9 <= x <= 10 };
        region ground = { 0 <= x <= 1 };
        mode move on { 0 <= x <= 10 } { x' = x + 0.5 u; }
    }
    spec up for lift = !broken U top;
    spec down for lift = !broken U ground;
    controller for lift { inputs grid 4; }";
    let p = pwac::lower::compile_str("lift.pwa", src).expect("compiles");
    let t = std::time::Instant::now();
    let r = refine(&p.systems[0], &cli_tasks(&p), &RefineOptions::default()).expect("refine");
    let secs = t.elapsed().as_secs_f64();
    let cov: Vec<f64> = r.controllers.iter().map(|c| c.coverage).collect();
    assert!(
        (cov[0] - 0.55).abs() < 1e-9 && (cov[1] - 0.40).abs() < 1e-9,
        "{cov:?}"
    );
    let rounds = &r.abstraction.rounds;
    let reached = rounds
        .iter()
        .position(|s| {
            (s.coverage[0].1 - 0.55).abs() < 1e-9 && (s.coverage[1].1 - 0.40).abs() < 1e-9
        })
        .expect("the limits are reached in some round");
    assert!(
        rounds.len() <= reached + 3,
        "{} rounds after round {reached}",
        rounds.len()
    );
    assert!(secs < 10.0, "{secs} s");
}

/// Issue 21: the door of benches/data/nd/door2d.pwa (0.15 wide, half a class of the file's
/// grid) reaches its exact limit with the file's settings, and a plain integrator with no
/// grid in the file (benches/data/nd/wall2d.pwa) reaches its limit under the default grid.
#[test]
fn narrow_door_and_default_grid_reach_the_limits() {
    for (file, limit) in [
        ("benches/data/nd/door2d.pwa", 0.759375),
        ("benches/data/nd/wall2d.pwa", 32.0 / 36.0),
    ] {
        let p = program(file);
        let sys = &p.systems[0];
        let opts = RefineOptions {
            target_coverage: limit,
            max_seconds: 120.0,
            ..RefineOptions::default()
        };
        let r = refine(sys, &cli_tasks(&p), &opts).expect("refine");
        let cov = r.controllers[0].coverage;
        assert!(cov >= limit - 1e-6, "{file}: {cov} < {limit}");
        assert!(
            cov <= limit + 1e-6,
            "{file}: {cov} passes the exact limit {limit}"
        );
    }
}

/// `--max-seconds T` bounds the whole run, final solve included: within T + 10 %.
#[test]
fn time_budget_bounds_the_whole_run() {
    let p = program("benches/data/nd/door2d.pwa");
    let budget = 2.0;
    let opts = RefineOptions {
        max_seconds: budget,
        ..RefineOptions::default()
    };
    let t = std::time::Instant::now();
    let r = refine(&p.systems[0], &cli_tasks(&p), &opts).expect("refine");
    let secs = t.elapsed().as_secs_f64();
    assert!(
        secs <= 1.1 * budget,
        "{secs} s for a budget of {budget} s ({:?})",
        r.stop
    );
}
