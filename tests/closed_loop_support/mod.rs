//! The closed-loop checks shared by the tests: runs from random winning initial states,
//! with random inputs from the controller's allowed polytopes, that must do what the
//! controller promises (see `tests/closed_loop.rs`).
#![allow(dead_code)]

use pwac::abstraction::Abstraction;
use pwac::model::System;
use pwac::polytope::Polytope;
use pwac::synthesis::closed_loop::{in_x, locate, step, POINT_TOL};
use pwac::synthesis::paper::RegionAutomaton;
use pwac::synthesis::Controller;

/// Steps per `paper` run (K_M is one step ahead; runs stop where K_M is empty).
pub const PAPER_STEPS: usize = 8;

/// SplitMix64: small, fast, good enough for sampling.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// A uniform point of a full-dimensional polytope, by rejection in its bounding box.
    pub fn point_in(&mut self, p: &Polytope) -> Vec<f64> {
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

/// The letter of a point over the propositions `props`: the label of the point itself, from
/// the regions (not from the cells), each piece with slack `tol`.
pub fn letter_of(sys: &System, props: &[String], x: &[f64], tol: f64) -> u64 {
    props
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            sys.regions
                .iter()
                .find(|r| &r.name == *p)
                .is_some_and(|r| r.pieces.iter().any(|q| q.contains_point(x, tol)))
        })
        .fold(0, |acc, (i, _)| acc | (1 << i))
}

/// What the runs of one (spec, configuration) did.
#[derive(Debug, Default, Clone, Copy)]
pub struct Stats {
    /// Runs made.
    pub runs: usize,
    /// Steps taken in all.
    pub steps: usize,
    /// The largest rank bound of a run (`paper`: 1 for every run that takes a step).
    pub max_rank: usize,
    /// Runs whose rank bound is positive (they had to be steered at least one step).
    pub positive: usize,
}

/// Does `x` lie in one of these regions (indices into `sys.regions`)?
pub fn in_regions(sys: &System, regions: &[usize], x: &[f64]) -> bool {
    regions.iter().any(|&r| {
        sys.regions[r]
            .pieces
            .iter()
            .any(|p| p.contains_point(x, POINT_TOL))
    })
}

/// Runs the `paper` closed loop: every step must land in `Post_q` of the cell it left.
pub fn paper_runs(
    sys: &System,
    abs: &Abstraction,
    c: &Controller,
    q: &RegionAutomaton,
    seed: u64,
    runs: usize,
) -> Stats {
    let mut rng = Rng(seed);
    let winners: Vec<usize> = c.entries.iter().map(|e| e.state).collect();
    assert!(!winners.is_empty());
    let mut stats = Stats {
        runs,
        ..Stats::default()
    };
    for run in 0..runs {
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
            if t == 0 {
                stats.positive += 1;
                stats.max_rank = stats.max_rank.max(at.entry.rank);
            }
            stats.steps += 1;
            x = next;
        }
    }
    stats
}

/// Runs the `game` closed loop: every run must reach acceptance within the rank of its
/// initial state, the rank decreasing at every step.
pub fn game_runs(sys: &System, abs: &Abstraction, c: &Controller, seed: u64, runs: usize) -> Stats {
    game_runs_with(sys, abs, c, seed, runs, |_, cell, x, u| {
        step(sys, abs, cell, x, u)
    })
}

/// [`game_runs`] with the step given: `next(rng, cell, x, u)` is the successor of `x` under
/// `u` in `cell`'s mode (a disturbed model adds its `E w`, drawn with `rng`).
pub fn game_runs_with(
    sys: &System,
    abs: &Abstraction,
    c: &Controller,
    seed: u64,
    runs: usize,
    mut next: impl FnMut(&mut Rng, usize, &[f64], &[f64]) -> Vec<f64>,
) -> Stats {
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
    let letter = |x: &[f64]| -> u64 { letter_of(sys, &dfa.propositions, x, 0.0) };
    let mut stats = Stats {
        runs,
        ..Stats::default()
    };
    for run in 0..runs {
        let start = winners[rng.below(winners.len())];
        let mut x = rng.point_in(&abs.cells[start].poly);
        let mut q = pwac::synthesis::dfa_step(dfa, dfa.initial[0], letter(&x)).expect("DFA");
        let at = locate(sys, abs, c, &x, None).expect("a winning initial state has an entry");
        let bound = at.entry.rank;
        assert!(bound <= c.max_rank(), "run {run}: rank above the maximum");
        stats.max_rank = stats.max_rank.max(bound);
        stats.positive += usize::from(bound > 0);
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
            let next = next(&mut rng, at.cell, &x, &u);
            assert!(in_x(sys, &next), "run {run} step {t}: left X at {next:?}");
            q = pwac::synthesis::dfa_step(dfa, q, letter(&next)).expect("DFA");
            prev_rank = at.entry.rank;
            prev_q = at.entry.q;
            x = next;
            t += 1;
            stats.steps += 1;
        }
    }
    stats
}

/// A fresh directory under the target dir (removed first).
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("the target dir is writable");
    d
}

/// The starts of `runs` closed-loop runs of a replayed controller: random points of its
/// winning initial cells, taken in turn, each with its options — `max rank + 2` steps and,
/// for a disturbed model, w drawn at W's vertices on even runs and uniformly in W on odd
/// ones (the run's number seeds the draws). None when no initial cell wins.
pub fn replay_starts(
    sys: &System,
    r: &pwac::simulate::Replay,
    runs: usize,
    seed: u64,
) -> Vec<(Vec<f64>, pwac::simulate::SimOptions)> {
    use pwac::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};
    let winning: Vec<usize> = r
        .initial_ranks()
        .iter()
        .enumerate()
        .filter_map(|(i, k)| k.map(|_| i))
        .collect();
    if winning.is_empty() {
        return Vec::new();
    }
    let max_rank = r.entries.values().map(|e| e.rank).max().unwrap_or(0);
    let mut rng = Rng(seed);
    (0..runs)
        .map(|run| {
            let x0 = rng.point_in(&r.cells[winning[run % winning.len()]].poly);
            let disturbance = sys.disturbance.as_ref().map(|d| {
                let kind = [DisturbanceKind::Vertices, DisturbanceKind::Random][run % 2];
                DisturbanceSampler::new(&d.w, kind, run as u64).expect("W is bounded")
            });
            let opts = pwac::simulate::SimOptions {
                steps: max_rank + 2,
                disturbance,
            };
            (x0, opts)
        })
        .collect()
}
