//! The closed loop of the library (`pwac::simulate`), tested on its traces against facts
//! recomputed here: every step is `x' = A x + B u + E w + f` of a mode whose domain holds `x`
//! (nalgebra, from the model), `u` lies in U and `w` in W, and a run from a winning state
//! reaches the DFA's acceptance (the DFA run on the regions of the visited points) within the
//! rank of its start. Also: the settings of the built abstraction are the file's.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::closed_loop_support;

use nalgebra::DVector;
use pwac::abstraction::{self, Abstraction};
use pwac::model::{Program, Semantics, Spec, System};
use pwac::pipeline::{self, Overrides};
use pwac::simulate::{self, End, Replay, SimOptions, Trace};
use pwac::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};
use pwac::synthesis::Controller;
use std::path::Path;

/// Slack of the membership tests (points on a shared face belong to both neighbours).
const TOL: f64 = 1e-9;
/// Slack of the recomputed dynamics.
const STEP_TOL: f64 = 1e-12;

fn program(name: &str) -> Program {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    pwac::lower::compile_file(&path)
        .unwrap_or_else(|e| panic!("{name}: {}", e.render(name)))
        .0
}

/// The abstraction of the file's settings and the controller of `spec` on it.
fn solved<'a>(p: &'a Program, spec: &str) -> (&'a System, &'a Spec, Abstraction, Controller) {
    let spec = p.specs.iter().find(|s| s.name == spec).unwrap();
    let sys = p.systems.iter().find(|s| s.name == spec.system).unwrap();
    let o = Overrides::default();
    let abs = abstraction::build(sys, &pipeline::plan(&o, sys)).unwrap();
    let choice = pipeline::choose(&o, sys, spec);
    let (c, _) = pipeline::synthesize_spec(sys, &abs, spec, choice.semantics, choice.grid).unwrap();
    (sys, spec, abs, c)
}

/// Every step of the trace follows the model: the reported mode's domain holds `x`, `u` lies
/// in U, `w` in W, and the next state is `A x + B u + E w + f` of that mode.
fn check_dynamics(sys: &System, trace: &Trace) {
    for pair in trace.steps.windows(2) {
        let (s, next) = (&pair[0], &pair[1]);
        let m = s.mode.expect("a step that moves has a mode");
        assert!(
            sys.modes[m].domain.contains_point(&s.x, TOL),
            "t = {}: {:?} is not in the domain of `{}`",
            s.t,
            s.x,
            sys.modes[m].name
        );
        let u = s.u.as_ref().expect("a step that moves has an input");
        assert!(
            u.is_empty() || sys.u.contains_point(u, TOL),
            "t = {}: u = {u:?} is not in U",
            s.t
        );
        let map = &sys.modes[m].map;
        let mut want = &map.a * DVector::from_column_slice(&s.x) + &map.f;
        if !u.is_empty() {
            want += &map.b * DVector::from_column_slice(u);
        }
        if let Some(w) = &s.w {
            let d = sys
                .disturbance
                .as_ref()
                .expect("w only for a disturbed model");
            assert!(
                d.w.contains_point(w, TOL),
                "t = {}: w = {w:?} is not in W",
                s.t
            );
            want += sys.e(m).expect("a disturbed mode") * DVector::from_column_slice(w);
        }
        let got = DVector::from_column_slice(&next.x);
        assert!(
            (&got - &want).amax() <= STEP_TOL * (1.0 + want.amax()),
            "t = {}: x' = {got:?}, the dynamics of `{}` give {want:?}",
            s.t,
            sys.modes[m].name
        );
        assert_eq!(next.t, s.t + 1);
    }
}

/// The letter of a point over the DFA's propositions, from the regions themselves.
fn letter(sys: &System, c: &Controller, x: &[f64]) -> u64 {
    closed_loop_support::letter_of(sys, &c.automaton.propositions, x, 0.0)
}

/// Runs the game controller from the centre of every winning initial cell (up to `most`) and
/// checks each trace: dynamics, acceptance within the rank, the DFA run on the points.
fn check_game_runs(file: &str, spec: &str, opts: &SimOptions, most: usize) -> usize {
    let p = program(file);
    let (sys, spec, abs, c) = solved(&p, spec);
    assert_eq!(c.semantics, Semantics::Game);
    let r = Replay::from_controller(sys, &abs, &c).unwrap();
    let mut runs = 0;
    for (cell, rank) in c.initial_rank.iter().enumerate() {
        let Some(rank) = *rank else { continue };
        if runs == most {
            break;
        }
        let Some(ball) = abs.cells[cell].poly.chebyshev().unwrap() else {
            continue;
        };
        let x0: Vec<f64> = ball.center.iter().copied().collect();
        let trace = simulate::closed_loop(sys, spec, &r, &x0, opts)
            .unwrap_or_else(|e| panic!("{file} `{}` from {x0:?}: {e}", spec.name));
        check_dynamics(sys, &trace);
        let End::Accepted { t } = trace.end else {
            panic!("{file} `{}` from {x0:?}: {:?}", spec.name, trace.end);
        };
        // The rank of x(0)'s entry bounds the steps; the cell chosen may rank lower.
        let start = trace.steps[0].at.unwrap();
        assert!(
            start.rank <= rank && t <= start.rank,
            "{file} from {x0:?}: rank"
        );
        assert_eq!(trace.steps.len(), t + 1);
        let dfa = &c.automaton;
        let mut q = dfa.initial[0];
        for s in &trace.steps {
            q = pwac::synthesis::dfa_step(dfa, q, letter(sys, &c, &s.x)).unwrap();
        }
        assert!(
            dfa.states[q].accepting,
            "{file} `{}` from {x0:?}: the DFA does not accept the visited regions",
            spec.name
        );
        runs += 1;
    }
    assert!(runs > 0, "{file}: no winning initial cell");
    runs
}

#[test]
fn game_runs_follow_the_dynamics_and_reach_acceptance() {
    let opts = SimOptions {
        steps: 50,
        disturbance: None,
    };
    let n = check_game_runs("pola2013.pwa", "tour", &opts, 40);
    eprintln!("pola2013 `tour`: {n} runs accepted");
}

/// Systems whose A_M has a remainder state (`X \ ∪X_M` of positive volume, no geometry, a
/// `null` mode in the JSON the replay reads): 3-D, 4-D and 2-D. The replay once stopped on it
/// ("state 78 of the abstraction has mode ``").
#[test]
fn runs_on_abstractions_with_a_remainder() {
    let opts = SimOptions {
        steps: 50,
        disturbance: None,
    };
    for (file, spec) in [
        ("mpt_pwa3d.pwa", "home"),
        ("mpt_pwa4d.pwa", "home"),
        ("double_integrator.pwa", "settle"),
    ] {
        let p = program(file);
        let (sys, _, abs, _) = solved(&p, spec);
        assert!(
            abs.remainder.is_some(),
            "{file}: the fixture lost its remainder ({} cells)",
            sys.modes.len()
        );
        let n = check_game_runs(file, spec, &opts, 10);
        eprintln!("{file} `{spec}`: {n} runs accepted");
    }
}

#[test]
fn disturbed_runs_add_e_w_with_w_in_w() {
    let p = program("river_boat.pwa");
    let d = p.systems[0].disturbance.as_ref().unwrap();
    for (kind, seed) in [(DisturbanceKind::Vertices, 3), (DisturbanceKind::Random, 7)] {
        let opts = SimOptions {
            steps: 50,
            disturbance: Some(DisturbanceSampler::new(&d.w, kind, seed).unwrap()),
        };
        let n = check_game_runs("river_boat.pwa", "cross", &opts, 40);
        eprintln!("river_boat `cross` ({kind:?}): {n} runs accepted");
    }
}

/// The README's run: `tour` at order 4 from (-2.9, 0.2), accepted at step 2.
#[test]
fn the_readme_run() {
    let p = program("pola2013.pwa");
    let (sys, spec, abs, c) = solved(&p, "tour");
    let r = Replay::from_controller(sys, &abs, &c).unwrap();
    assert_eq!(r.order, Some(4));
    let opts = SimOptions {
        steps: 20,
        disturbance: None,
    };
    let trace = simulate::closed_loop(sys, spec, &r, &[-2.9, 0.2], &opts).unwrap();
    check_dynamics(sys, &trace);
    assert_eq!(trace.end, End::Accepted { t: 2 });
    let modes: Vec<&str> = trace
        .steps
        .iter()
        .map(|s| sys.modes[s.mode.unwrap()].name.as_str())
        .collect();
    assert_eq!(modes, ["m1", "m3", "m1"]);
    // A start outside X, and one in no winning cell, are errors of the start.
    assert!(matches!(
        simulate::closed_loop(sys, spec, &r, &[9.0, 9.0], &opts),
        Err(simulate::SimError::OutsideX { .. })
    ));
    assert!(matches!(
        simulate::closed_loop(sys, spec, &r, &[2.9, -1.9], &opts),
        Err(simulate::SimError::LosingStart { .. })
    ));
}

/// `paper`: every step follows the dynamics, and the run ends in `Post_q` (steps out, or
/// K_M empty).
#[test]
fn paper_runs_follow_the_dynamics() {
    let p = program("pola2013.pwa");
    let (sys, spec, abs, c) = solved(&p, "paper_q");
    assert_eq!(c.semantics, Semantics::Paper);
    let r = Replay::from_controller(sys, &abs, &c).unwrap();
    let mut runs = 0;
    for e in c.entries.iter().take(30) {
        let Some(ball) = abs.cells[e.state].poly.chebyshev().unwrap() else {
            continue;
        };
        let x0: Vec<f64> = ball.center.iter().copied().collect();
        let opts = SimOptions {
            steps: 6,
            disturbance: None,
        };
        let trace = simulate::closed_loop(sys, spec, &r, &x0, &opts).unwrap();
        // The last row of a stopped run has no mode: the dynamics are checked up to it.
        let moved = match trace.end {
            End::Stopped { t } => t,
            End::InPost => 6,
            ref e => panic!("from {x0:?}: {e:?}"),
        };
        let mut upto = trace.clone();
        upto.steps.truncate(moved);
        check_dynamics(sys, &upto);
        runs += 1;
    }
    assert!(runs > 0);
}

/// The open loop applies the centre of U at every step.
#[test]
fn the_open_loop_applies_the_centre_of_u() {
    let p = program("pola2013.pwa");
    let sys = &p.systems[0];
    let opts = SimOptions {
        steps: 30,
        disturbance: None,
    };
    let trace = simulate::open_loop(sys, &[2.5, -1.5], &opts).unwrap();
    assert_eq!(trace.end, End::StayedInX);
    assert_eq!(trace.steps.len(), 31);
    check_dynamics(sys, &trace);
    let centre: Vec<f64> = sys
        .u
        .chebyshev()
        .unwrap()
        .unwrap()
        .center
        .iter()
        .copied()
        .collect();
    assert_eq!(trace.input.as_deref(), Some(centre.as_slice()));
}

/// The abstraction `simulate` builds takes the file's bounds, as `compile`'s does.
#[test]
fn the_plan_reads_the_files_bounds() {
    let p = program("double_integrator.pwa");
    let sys = &p.systems[0];
    assert_eq!(sys.abstraction.max_states, Some(100_000));
    let plan = pipeline::plan(&Overrides::default(), sys);
    assert_eq!(plan.max_states, 100_000);
    let flagged = Overrides {
        max_states: Some(7),
        ..Overrides::default()
    };
    assert_eq!(pipeline::plan(&flagged, sys).max_states, 7);
}
