//! Closed-loop property tests: from random initial states inside winning cells, applying at
//! every step a random input from the controller's allowed polytopes, every run does what
//! the controller promises. `paper`: every step lands in `Post_q` of the cell it left.
//! `game`: the DFA accepts within the rank bound and the rank decreases at every step.
//!
//! The random numbers come from a fixed-seed SplitMix64, so the runs are reproducible.

use pwac::abstraction::{build, Abstraction, BuildOptions};
use pwac::model::{Program, SpecBody, System};
use pwac::polytope::Polytope;
use pwac::synthesis::closed_loop::{in_x, locate, step, POINT_TOL};
use pwac::synthesis::paper::RegionAutomaton;
use pwac::synthesis::{paper, Controller, Overlap};

/// Random initial states per (spec, order).
const RUNS: usize = 1000;
/// Steps per `paper` run (K_M is one step ahead; runs stop where K_M is empty).
const PAPER_STEPS: usize = 8;

/// SplitMix64: small, fast, good enough for sampling.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// A uniform point of a full-dimensional polytope, by rejection in its bounding box.
    fn point_in(&mut self, p: &Polytope) -> Vec<f64> {
        if p.dim() == 0 {
            return Vec::new();
        }
        let bb = p.bounding_box().expect("bounded");
        loop {
            let x: Vec<f64> = (0..p.dim())
                .map(|i| bb.lo[i] + (bb.hi[i] - bb.lo[i]) * self.unit())
                .collect();
            if p.contains_point(&x, 0.0) {
                return x;
            }
        }
    }
}

fn program() -> Program {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/pola2013.pwa");
    let src = std::fs::read_to_string(path).expect("the example exists");
    match pwac::lower::compile_str("pola2013.pwa", &src) {
        Ok(p) => p,
        Err(_) => panic!("the example compiles"),
    }
}

fn runs_of(p: &Program, name: &str) -> Vec<Vec<String>> {
    match &p.specs.iter().find(|s| s.name == name).expect("spec").body {
        SpecBody::Runs(r) => r.clone(),
        SpecBody::Ltl(_) => panic!("`{name}` is a runs spec"),
    }
}

/// Does `x` lie in one of these regions (indices into `sys.regions`)?
fn in_regions(sys: &System, regions: &[usize], x: &[f64]) -> bool {
    regions.iter().any(|&r| {
        sys.regions[r]
            .pieces
            .iter()
            .any(|p| p.contains_point(x, POINT_TOL))
    })
}

/// Runs the `paper` closed loop; returns (runs, steps checked).
fn paper_runs(
    sys: &System,
    abs: &Abstraction,
    c: &Controller,
    q: &RegionAutomaton,
    seed: u64,
) -> (usize, usize) {
    let mut rng = Rng(seed);
    let winners: Vec<usize> = c.entries.iter().map(|e| e.state).collect();
    assert!(!winners.is_empty());
    let mut steps = 0;
    for run in 0..RUNS {
        let start = winners[rng.below(winners.len())];
        let mut x = rng.point_in(&abs.cells[start].poly);
        for t in 0..PAPER_STEPS {
            let Some(at) = locate(sys, abs, c, &x, None) else {
                assert!(t > 0, "run {run}: a winning initial state has no entry");
                break;
            };
            // Post_q from the regions that contain the cell, straight from Q's edges.
            let here: Vec<usize> = (0..q.regions.len())
                .filter(|&s| abs.cells[at.cell].labels.contains(&q.regions[s]))
                .collect();
            let post: Vec<usize> = q
                .edges
                .iter()
                .filter(|(a, _)| here.contains(a))
                .map(|&(_, b)| q.regions[b])
                .collect();
            let inputs = &at.entry.inputs;
            let pick = rng.below(inputs.len());
            let u = rng.point_in(&inputs[pick]);
            let next = step(sys, abs, at.cell, &x, &u);
            assert!(in_x(sys, &next), "run {run} step {t}: left X at {next:?}");
            assert!(
                in_regions(sys, &post, &next),
                "run {run} step {t}: {x:?} --{u:?}--> {next:?} is not in Post_q"
            );
            steps += 1;
            x = next;
        }
    }
    (RUNS, steps)
}

#[test]
fn paper_closed_loop_stays_in_post_q() {
    let p = program();
    let sys = &p.systems[0];
    let runs = runs_of(&p, "paper_q");
    let q = RegionAutomaton::from_runs(sys, &runs, "paper_q").expect("Q");
    for m in 1..=2 {
        let abs = build(sys, &BuildOptions::order(m)).expect("abstraction");
        let c = paper::synthesize(sys, &abs, &runs, "paper_q", Overlap::FullDim).expect("K_M");
        let (n, steps) = paper_runs(sys, &abs, &c, &q, 0x5EED + m as u64);
        eprintln!("paper_q M={m}: {n} runs, {steps} steps, 0 violations");
        assert!(steps >= n);
    }
}

/// Runs the `game` closed loop; returns (runs, steps). Every run must reach acceptance within
/// the rank of its initial state, the rank decreasing at every step.
fn game_runs(sys: &System, abs: &Abstraction, c: &Controller, seed: u64) -> (usize, usize) {
    let mut rng = Rng(seed);
    let winners: Vec<usize> = (0..abs.cells.len())
        .filter(|&s| c.initial_rank[s].is_some())
        .collect();
    assert!(
        !winners.is_empty(),
        "`{}` has no winning initial cell",
        c.spec
    );
    let dfa = &c.automaton;
    let letter = |x: &[f64]| -> u64 {
        // The label of the point itself, from the regions (not from the cells).
        dfa.propositions
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                sys.regions
                    .iter()
                    .find(|r| &r.name == *p)
                    .is_some_and(|r| r.pieces.iter().any(|q| q.contains_point(x, 0.0)))
            })
            .fold(0, |acc, (i, _)| acc | (1 << i))
    };
    let mut steps = 0;
    for run in 0..RUNS {
        let start = winners[rng.below(winners.len())];
        let mut x = rng.point_in(&abs.cells[start].poly);
        // The DFA run, tracked independently of the controller's memory.
        let mut q = pwac::synthesis::dfa_step(dfa, dfa.initial[0], letter(&x)).expect("DFA");
        let at = locate(sys, abs, c, &x, None).expect("a winning initial state has an entry");
        let bound = at.entry.rank;
        let mut prev_rank = bound;
        let mut prev_q = at.entry.q;
        let mut t = 0;
        while !dfa.states[q].accepting {
            assert!(
                t < bound,
                "run {run}: not accepted within the rank bound {bound}"
            );
            let at = locate(sys, abs, c, &x, if t == 0 { None } else { Some(prev_q) })
                .unwrap_or_else(|| panic!("run {run} step {t}: {x:?} is in no winning cell"));
            assert_eq!(at.entry.q, q, "run {run} step {t}: memory and DFA disagree");
            assert!(
                t == 0 || at.entry.rank < prev_rank,
                "run {run}: rank did not decrease"
            );
            let inputs = &at.entry.inputs;
            let pick = rng.below(inputs.len());
            let u = rng.point_in(&inputs[pick]);
            let next = step(sys, abs, at.cell, &x, &u);
            assert!(in_x(sys, &next), "run {run} step {t}: left X at {next:?}");
            q = pwac::synthesis::dfa_step(dfa, q, letter(&next)).expect("DFA");
            prev_rank = at.entry.rank;
            prev_q = at.entry.q;
            x = next;
            t += 1;
            steps += 1;
        }
    }
    (RUNS, steps)
}

/// `tour` on the paper's example: winning only from A_4 on (coarser cells of X1 are too big).
#[test]
fn game_closed_loop_reaches_acceptance_pola2013() {
    use pwac::synthesis::{classes::ClassChoice, game};
    let p = program();
    let sys = &p.systems[0];
    let spec = p.specs.iter().find(|s| s.name == "tour").expect("tour");
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let dfa = pwac::ltl::spec_dfa(&spec.body, &props).expect("DFA");
    let abs = build(sys, &BuildOptions::order(4)).expect("abstraction");
    for (i, choice) in [
        ClassChoice::Components(Overlap::FullDim),
        ClassChoice::Grid(2),
    ]
    .into_iter()
    .enumerate()
    {
        let c = game::synthesize(sys, &abs, &dfa, "tour", choice).expect("game");
        let (n, steps) = game_runs(sys, &abs, &c, 0xC0FFEE + i as u64);
        eprintln!("tour M=4 {choice:?}: {n} runs, {steps} steps, 0 violations");
    }
}

/// The double integrator at order 1: both specs win only where they already hold at time 0
/// (rank 0), so the runs are accepted at once; checked all the same (the DFA run is tracked
/// from the regions, independently of the controller).
#[test]
fn game_closed_loop_double_integrator() {
    use pwac::synthesis::{classes::ClassChoice, game};
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/double_integrator.pwa"
    );
    let src = std::fs::read_to_string(path).expect("the example exists");
    let Ok(p) = pwac::lower::compile_str("double_integrator.pwa", &src) else {
        panic!("the example compiles")
    };
    let sys = &p.systems[0];
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let abs = build(sys, &BuildOptions::order(1)).expect("abstraction");
    let classes =
        pwac::synthesis::classes::classes(sys, &abs, ClassChoice::Components(Overlap::FullDim))
            .expect("classes");
    for (i, spec) in p.specs.iter().enumerate() {
        let dfa = pwac::ltl::spec_dfa(&spec.body, &props).expect("DFA");
        let c = game::synthesize_with(
            sys,
            &abs,
            &dfa,
            &spec.name,
            ClassChoice::Components(Overlap::FullDim),
            &classes,
        )
        .expect("game");
        let (n, steps) = game_runs(sys, &abs, &c, 0xD1 + i as u64);
        eprintln!("{} M=1: {n} runs, {steps} steps, 0 violations", spec.name);
    }
}
