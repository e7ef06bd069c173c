//! Closed-loop property tests over every example and every spec in it: from random initial
//! states inside winning cells, applying at every step a random input from the controller's
//! allowed polytopes, every run does what the controller promises. `paper`: every step lands
//! in `Post_q` of the cell it left. `game`: the DFA (tracked from the regions, independently
//! of the controller's memory) accepts within the rank bound and the rank decreases at every
//! step. A spec that is unrealizable at its configuration must say so (`realizable == false`,
//! no winning initial cell); and every example must have runs of positive rank, so that none
//! is covered only by runs that are accepted at time 0.
//!
//! The configurations (order, input classes) per example are in [`TABLE`], each with why.
//! The random numbers come from a fixed-seed SplitMix64, so the runs are reproducible.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::abstraction::{build, Abstraction, BuildOptions, OrderTarget};
use pwac::model::{Semantics, Spec, SpecBody, System};
use pwac::synthesis::classes::{classes, ClassChoice, InputClass};
use pwac::synthesis::paper::RegionAutomaton;
use pwac::synthesis::{game, paper, Overlap};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Random initial states per (example, spec, order, inputs).
const RUNS: usize = 1000;

use crate::closed_loop_support;
use closed_loop_support::{game_runs, paper_runs};

/// Input classes of a configuration: `None` for the label components, `Some(k)` for a
/// k-per-axis grid of U (`paper` specs always use the label components: that is K_M).
type Inputs = Option<usize>;

/// Per example file: the configurations `(order, inputs)` at which all its specs are checked.
/// The split policy is the file's own. Why each choice:
/// - `pola2013`: `paper_q` at M = 1, 2 reproduces the paper's K_M (41.67 %, 54.17 %); `tour`
///   is unrealizable below M = 4 (X1's cells are too big) and wins from M = 4 on, with label
///   components and with a 2-per-axis grid (the file's order; M = 5 costs seconds more).
/// - `double_integrator`: M = 1 with the file's 8-per-axis grid steers both specs in up to two
///   steps; label components win only at rank 0 (kept: cheap, and a second class choice).
///   M = 2 gains nothing with components and M = 3 is over 100k states.
/// - `tulip_pwa_robot`: the file's settings, M = 1 with lambda = 0.3 and a 4-per-axis grid
///   (`park` reaches rank 3 under TuLiP's disturbance; about 2 s for the grid classes). The
///   runs here apply `w = 0`; `tests/disturbance_corpus.rs` draws w from W.
/// - `river_boat`: the file's settings, M = 1 with lambda = 0.3 and a 4-per-axis grid (`cross`
///   reaches rank 3); w = 0 here as well.
/// - `rover_dock`: the uniform A_2 with the file's 4-per-axis grid wins at rank 1 next to
///   the dock (A_1 wins only the dock itself; the file refines instead, see tests/refine.rs).
/// - `dionysos_pwa3`: the file's M = 1 and 4-per-axis grid (`reach_p1` wins at rank 1,
///   `reach_goal` is unrealizable); A_2 has over 2 million transitions (the build stops).
/// - `mpt_pwa3d`, `mpt_pwa4d` (3-D and 4-D, general engine): the files' M = 1 and 4-per-axis
///   grid (`home` wins at rank 1; the dynamics are not contractive, so A_1's cells are coarse).
const TABLE: &[(&str, &[(usize, Inputs)])] = &[
    (
        "pola2013.pwa",
        &[(1, None), (2, None), (4, None), (4, Some(2))],
    ),
    ("double_integrator.pwa", &[(1, None), (1, Some(8))]),
    ("tulip_pwa_robot.pwa", &[(1, Some(4))]),
    ("river_boat.pwa", &[(1, Some(4))]),
    ("dionysos_pwa3.pwa", &[(1, Some(4))]),
    ("rover_dock.pwa", &[(2, Some(4))]),
    ("mpt_pwa3d.pwa", &[(1, Some(4))]),
    ("mpt_pwa4d.pwa", &[(1, Some(4))]),
];

/// Examples whose closed loop is checked elsewhere, and why: this file's step function and
/// co-safe games know neither a controller-chosen mode nor a spec that holds forever.
const ELSEWHERE: &[(&str, &str)] = &[(
    "dcdc.pwa",
    "tests/dcdc.rs: a switched system whose `G safe` has no winner on the uniform A_M; its \
     closed loop runs on a grid-cut cover there",
)];

/// The semantics `pwac compile` uses for a spec without `--semantics`: the file's
/// `controller` block, then `paper` for region automata and `game` for formulas.
fn semantics_of(sys: &System, spec: &Spec) -> Semantics {
    sys.controller.semantics.unwrap_or(match spec.body {
        SpecBody::Runs(_) => Semantics::Paper,
        SpecBody::Ltl(_) => Semantics::Game,
    })
}

/// The example files, sorted.
fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "pwa"))
        .collect();
    files.sort();
    files
}

/// Checks every spec of one system at one configuration; returns the runs with positive rank.
fn check_config(
    file: &str,
    sys: &System,
    specs: &[&Spec],
    (abs, order, inputs): (&Abstraction, usize, Inputs),
    seed: u64,
) -> usize {
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    // The input classes depend on the system and the abstraction only: shared by the specs.
    let mut cache: BTreeMap<Inputs, Vec<Vec<InputClass>>> = BTreeMap::new();
    let mut positive = 0;
    for (i, spec) in specs.iter().enumerate() {
        let semantics = semantics_of(sys, spec);
        if semantics == Semantics::Paper && inputs.is_some() {
            // K_M is defined on the label components: a grid would repeat the same check.
            continue;
        }
        let (c, what) = match (semantics, &spec.body) {
            (Semantics::Paper, SpecBody::Runs(runs)) => (
                paper::synthesize(sys, abs, runs, &spec.name, Overlap::FullDim).expect("K_M"),
                "paper, label components".to_string(),
            ),
            (Semantics::Paper, SpecBody::Ltl(_)) => panic!("{file}: `paper` needs runs"),
            (Semantics::Game, _) => {
                let choice = match inputs {
                    Some(k) => ClassChoice::Grid(k),
                    None => ClassChoice::Components(Overlap::FullDim),
                };
                let classes = cache
                    .entry(inputs)
                    .or_insert_with(|| classes(sys, abs, choice).expect("classes"));
                let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
                let c = game::synthesize_with(sys, abs, &dfa, &spec.name, choice, classes)
                    .expect("game");
                let what = match inputs {
                    Some(k) => format!("game, grid {k}"),
                    None => "game, label components".to_string(),
                };
                (c, what)
            }
        };
        let case = format!("{file} `{}` M={order} ({what})", spec.name);
        assert!(
            !c.realizable || c.coverage > 0.0,
            "{case}: realizable, but wins from no positive share of X"
        );
        if !c.realizable {
            assert!(
                c.initial_rank.iter().all(Option::is_none),
                "{case}: unrealizable, but an initial cell wins"
            );
            assert_eq!(c.coverage, 0.0, "{case}: unrealizable with coverage");
            eprintln!("{case}: unrealizable (realizable == false), no runs");
            continue;
        }
        let seed = seed.wrapping_add(i as u64);
        let stats = match &spec.body {
            SpecBody::Runs(runs) if semantics == Semantics::Paper => {
                let q = RegionAutomaton::from_runs(sys, runs, &spec.name).expect("Q");
                paper_runs(sys, abs, &c, &q, seed, RUNS)
            }
            _ => game_runs(sys, abs, &c, seed, RUNS),
        };
        assert!(stats.runs >= RUNS);
        eprintln!(
            "{case}: coverage {:.2} %, {} runs, {} steps, max rank {}, {} runs of positive rank, 0 violations",
            100.0 * c.coverage,
            stats.runs,
            stats.steps,
            stats.max_rank,
            stats.positive
        );
        positive += stats.positive;
    }
    positive
}

#[test]
fn every_example_every_spec() {
    let files = examples();
    for (name, _) in TABLE {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "the table names `{name}`, which is not in examples/"
        );
    }
    for (n, path) in files.iter().enumerate() {
        let file = path.file_name().and_then(|f| f.to_str()).expect("a name");
        if ELSEWHERE.iter().any(|(name, _)| *name == file) {
            continue;
        }
        let (_, configs) = TABLE
            .iter()
            .find(|(name, _)| *name == file)
            .unwrap_or_else(|| panic!("examples/{file} has no row in the closed-loop table"));
        let (prog, _) = pwac::lower::compile_file(path).expect("the example compiles");
        let mut positive = 0;
        let mut specs_seen = 0;
        for sys in &prog.systems {
            let specs: Vec<&Spec> = prog.specs.iter().filter(|s| s.system == sys.name).collect();
            specs_seen += specs.len();
            // A_M depends on the system and the order only: built once per order (pola2013's
            // A_4 serves two input-class configurations).
            let mut built: BTreeMap<usize, Abstraction> = BTreeMap::new();
            for (k, &(order, inputs)) in configs.iter().enumerate() {
                let abs = built.entry(order).or_insert_with(|| {
                    let opts = BuildOptions {
                        target: OrderTarget::Order(order),
                        split: sys.abstraction.split,
                        ..BuildOptions::order(order)
                    };
                    build(sys, &opts).expect("abstraction")
                });
                let seed = 0x5EED_0000 + ((n as u64) << 16) + ((k as u64) << 8);
                positive += check_config(file, sys, &specs, (abs, order, inputs), seed);
            }
        }
        assert!(specs_seen > 0, "examples/{file} has no spec");
        assert!(
            positive > 0,
            "examples/{file}: no run of positive rank (covered only trivially)"
        );
    }
}
