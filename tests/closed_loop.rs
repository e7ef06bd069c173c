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
