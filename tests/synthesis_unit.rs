//! Synthesis on small hand-built systems whose controllers are derived by hand: 1-D
//! systems partitioned into intervals, with the abstraction built here directly from the
//! definitions (docs/semantics.md, "A_M") rather than by the abstraction engine.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use nalgebra::{DMatrix, DVector};
use pwac::abstraction::{Abstraction, Cell, Transition};
use pwac::ltl::{Automaton, Edge, Guard, Kind, Literal, State};
use pwac::model::{AbstractionSettings, ControllerSettings, Mode, Region, System};
use pwac::polytope::{input_set, pre_within, AffineMap, HalfSpace, Polytope};
use pwac::synthesis::classes::ClassChoice;
use pwac::synthesis::{game, paper, Overlap};
use std::sync::Arc;

/// Absolute tolerance on hand-derived coverages.
const EPS: f64 = 1e-9;

fn interval(lo: f64, hi: f64) -> Polytope {
    Polytope::from_box(&[lo], &[hi]).expect("a box")
}

/// `x' = a x + b u + f` on `X = [x_lo, x_hi]`, `U = [u_lo, u_hi]`, with named intervals.
fn system(
    x: (f64, f64),
    u: (f64, f64),
    (a, b, f): (f64, f64, f64),
    regions: &[(&str, f64, f64)],
) -> System {
    let map = AffineMap {
        a: DMatrix::from_element(1, 1, a),
        b: DMatrix::from_element(1, 1, b),
        f: DVector::from_element(1, f),
    };
    System {
        name: "line".into(),
        state_vars: vec!["x".into()],
        input_vars: vec!["u".into()],
        x: interval(x.0, x.1),
        u: interval(u.0, u.1),
        regions: regions
            .iter()
            .map(|(n, lo, hi)| Region {
                name: n.to_string(),
                pieces: vec![interval(*lo, *hi)],
            })
            .collect(),
        modes: vec![Mode {
            name: "m".into(),
            domain: interval(x.0, x.1),
            map,
            when: None,
            continuous: None,
        }],
        abstraction: AbstractionSettings::default(),
        controller: ControllerSettings::default(),
        disturbance: None,
        switch: None,
        sample: None,
    }
}

/// A_M on the given cells straight from the definitions: `j → k` iff `X^j ∩ Pre(X^k)` is
/// full-dimensional, input set by exact projection, exits per facet of X.
fn abstraction(sys: &System, cells: &[Polytope]) -> Abstraction {
    let map = &sys.modes[0].map;
    let mut out = Vec::new();
    for (id, c) in cells.iter().enumerate() {
        let labels = sys
            .regions
            .iter()
            .enumerate()
            .filter(|(_, r)| r.pieces[0].contains(c).expect("contains"))
            .map(|(i, _)| i)
            .collect();
        let mut exits = Vec::new();
        for r in 0..sys.x.n_rows() {
            let a: Vec<f64> = (0..sys.x.dim()).map(|j| -sys.x.a()[(r, j)]).collect();
            let outside =
                Polytope::from_rows(1, &[HalfSpace::new(a, -sys.x.b()[r])]).expect("halfspace");
            let e = input_set(c, map, &sys.u, &outside).expect("input set");
            if !e.is_empty().expect("empty") {
                exits.push(e);
            }
        }
        out.push(Cell {
            id,
            name: format!("c{id}"),
            mode: 0,
            labels,
            poly: c.clone(),
            volume: c.volume().expect("volume"),
            exits,
            choices: Vec::new(),
        });
    }
    let mut transitions = Vec::new();
    for (j, cj) in cells.iter().enumerate() {
        for (k, ck) in cells.iter().enumerate() {
            let pre = pre_within(cj, map, &sys.u, ck).expect("pre");
            if pre.is_full_dim().expect("full dim") {
                transitions.push(Transition {
                    from: j,
                    to: k,
                    inputs: Arc::new(input_set(cj, map, &sys.u, ck).expect("input set")),
                    choice: None,
                });
            }
        }
    }
    Abstraction {
        order: 0,
        cells: out,
        remainder: None,
        transitions,
        orders: Vec::new(),
        rounds: Vec::new(),
    }
}

fn cells(lo: f64, hi: f64, n: usize) -> Vec<Polytope> {
    let w = (hi - lo) / n as f64;
    (0..n)
        .map(|i| interval(lo + w * i as f64, lo + w * (i + 1) as f64))
        .collect()
}

/// The minimal DFA of `F Goal` over the single proposition `Goal`.
fn eventually_goal() -> Automaton {
    let goal = |positive| Guard(vec![vec![Literal { prop: 0, positive }]]);
    Automaton {
        kind: Kind::Dfa,
        propositions: vec!["Goal".into()],
        states: vec![
            State {
                accepting: false,
                sink: false,
            },
            State {
                accepting: true,
                sink: false,
            },
        ],
        initial: vec![0],
        transitions: vec![
            Edge {
                from: 0,
                to: 0,
                guard: goal(false),
            },
            Edge {
                from: 0,
                to: 1,
                guard: goal(true),
            },
            Edge {
                from: 1,
                to: 1,
                guard: Guard(vec![vec![]]),
            },
        ],
    }
}

/// `x' = x + u`, `U = [-1, 1]`, eight cells of width 1/2 on `[0, 4]`, `F Goal` with
/// `Goal = [3, 4]`. With the grid class `[1/2, 1]` every cell moves up by one or two cells
/// (never out of X below 3), so cell `i < 6` has rank `6 - i`; no coarser class avoids a
/// self-loop, so with K = 1, 2 (and the label components) only the goal cells win.
#[test]
fn game_ranks_on_a_line_match_hand_derivation() {
    let sys = system(
        (0.0, 4.0),
        (-1.0, 1.0),
        (1.0, 1.0, 0.0),
        &[("Goal", 3.0, 4.0)],
    );
    let abs = abstraction(&sys, &cells(0.0, 4.0, 8));
    let dfa = eventually_goal();
    let c4 = game::synthesize(&sys, &abs, &dfa, "reach", ClassChoice::Grid(4)).expect("game");
    let ranks: Vec<Option<usize>> = c4.initial_rank.clone();
    assert_eq!(
        ranks,
        vec![
            Some(6),
            Some(5),
            Some(4),
            Some(3),
            Some(2),
            Some(1),
            Some(0),
            Some(0)
        ]
    );
    assert!((c4.coverage - 1.0).abs() < EPS);
    assert!(c4.realizable);
    // At (0, q0) the only rank-decreasing class is [1/2, 1], leading to cells 1 and 2.
    let e = c4.entry(0, 0).expect("cell 0 wins");
    assert_eq!(e.inputs, vec![Arc::new(interval(0.5, 1.0))]);
    assert_eq!(e.successors, vec![(1, 0), (2, 0)]);
    for k in [1, 2] {
        let c = game::synthesize(&sys, &abs, &dfa, "reach", ClassChoice::Grid(k)).expect("game");
        assert!((c.coverage - 0.25).abs() < EPS, "K = {k}: {}", c.coverage);
        assert_eq!(c.losing_initial, vec![0, 1, 2, 3, 4, 5]);
        assert!(c.realizable);
    }
    let comp = game::synthesize(
        &sys,
        &abs,
        &dfa,
        "reach",
        ClassChoice::Components(Overlap::FullDim),
    )
    .expect("game");
    assert!((comp.coverage - 0.25).abs() < EPS);
}

/// `x' = u`, `U = [0, 4]`: the input set of `j → k` is cell `k` itself, so neighbouring input sets
/// touch in a point only. Full-dimensional overlap: every input set is its own component, and K_M
/// of a cell in `A = [0, 3]` is the two goal input sets (coverage 3/4: goal cells have no Q
/// successor). Closed overlap: one component per cell, never inside `Post_q`: coverage 0.
#[test]
fn paper_components_depend_on_the_overlap_reading() {
    let sys = system(
        (0.0, 4.0),
        (0.0, 4.0),
        (0.0, 1.0, 0.0),
        &[("A", 0.0, 3.0), ("Goal", 3.0, 4.0)],
    );
    let abs = abstraction(&sys, &cells(0.0, 4.0, 8));
    let runs = vec![vec!["A".to_string(), "Goal".to_string()]];
    let full = paper::synthesize(&sys, &abs, &runs, "q", Overlap::FullDim).expect("paper");
    assert!((full.coverage - 0.75).abs() < EPS, "{}", full.coverage);
    let e = full.entry(0, 1).expect("cell 0 is in A, Q-state 1");
    assert_eq!(
        e.inputs,
        vec![Arc::new(interval(3.0, 3.5)), Arc::new(interval(3.5, 4.0))]
    );
    assert_eq!(e.successors, vec![(6, 2), (7, 2)]);
    assert_eq!(full.entries.len(), 6);
    assert!(full.realizable);
    let closed = paper::synthesize(&sys, &abs, &runs, "q", Overlap::Closed).expect("paper");
    assert_eq!(closed.coverage, 0.0);
    assert!(!closed.realizable);
    assert_eq!(closed.losing_initial, vec![0, 1, 2, 3, 4, 5]);
    // The game sees the same components: `F Goal` is won everywhere in one step.
    let g = game::synthesize(
        &sys,
        &abs,
        &eventually_goal(),
        "reach",
        ClassChoice::Components(Overlap::FullDim),
    )
    .expect("game");
    assert!((g.coverage - 1.0).abs() < EPS);
    assert_eq!(g.max_rank(), 1);
}

/// `x' = x + u`, `U = [0, 1]`, cells `[0,1] … [3,4]`, `runs { Goal -> Goal }` with
/// `Goal = [2, 4]`: from `[3, 4]` every input can leave X (the exit set is `[0, 1]`), so
/// K_M = ∅ there although all its transitions stay in Goal; from `[2, 3]` only `u = 1`
/// from `x = 3` reaches the boundary of X, a lower-dimensional exit that does not count.
#[test]
fn paper_drops_components_that_can_leave_x() {
    let sys = system(
        (0.0, 4.0),
        (0.0, 1.0),
        (1.0, 1.0, 0.0),
        &[("Goal", 2.0, 4.0)],
    );
    let abs = abstraction(&sys, &cells(0.0, 4.0, 4));
    assert!(abs.cells[3]
        .exits
        .iter()
        .any(|e| e.is_full_dim().expect("fd")));
    let runs = vec![vec!["Goal".to_string(), "Goal".to_string()]];
    let c = paper::synthesize(&sys, &abs, &runs, "q", Overlap::FullDim).expect("paper");
    let winners: Vec<usize> = c.entries.iter().map(|e| e.state).collect();
    assert_eq!(winners, vec![2]);
    assert!((c.coverage - 0.25).abs() < EPS);
}

/// A system without inputs: `x' = x/2 + 1` on `[0, 4]`, `F Goal` with `Goal = [2, 3]`. Cell
/// `[3, 4]` maps into `[2.5, 3]` (rank 1), `[2, 3]` is in Goal (rank 0), and `[0, 2]` maps into
/// `[1, 2]`, converging to the fixed point 2 from below without ever entering Goal: coverage
/// 1/2, with one input class per cell whatever the grid.
#[test]
fn systems_without_inputs_have_one_class() {
    let mut sys = system(
        (0.0, 4.0),
        (0.0, 1.0),
        (0.5, 0.0, 1.0),
        &[("Goal", 2.0, 3.0)],
    );
    sys.input_vars.clear();
    sys.u = Polytope::universe(0);
    sys.modes[0].map.b = DMatrix::zeros(1, 0);
    let cs = cells(0.0, 4.0, 4);
    let map = sys.modes[0].map.clone();
    let mut abs = abstraction_without_inputs(&sys, &cs, &map);
    abs.order = 1;
    let dfa = eventually_goal();
    for choice in [
        ClassChoice::Components(Overlap::FullDim),
        ClassChoice::Grid(3),
    ] {
        let c = game::synthesize(&sys, &abs, &dfa, "reach", choice).expect("game");
        assert_eq!(
            c.initial_rank,
            vec![None, None, Some(0), Some(1)],
            "{choice:?}"
        );
        assert!((c.coverage - 0.5).abs() < EPS);
        let e = c.entry(3, 0).expect("cell 3 wins");
        assert_eq!(e.inputs.len(), 1);
        assert_eq!(e.inputs[0].dim(), 0);
    }
}

/// A_M of a system without inputs: `j → k` iff `X^j ∩ Pre(X^k)` is full-dimensional, input sets
/// the 0-dimensional universe (the single input).
fn abstraction_without_inputs(sys: &System, cells: &[Polytope], map: &AffineMap) -> Abstraction {
    let mut out = Vec::new();
    let mut transitions = Vec::new();
    for (j, cj) in cells.iter().enumerate() {
        let labels = sys
            .regions
            .iter()
            .enumerate()
            .filter(|(_, r)| r.pieces[0].contains(cj).expect("contains"))
            .map(|(i, _)| i)
            .collect();
        out.push(Cell {
            id: j,
            name: format!("c{j}"),
            mode: 0,
            labels,
            poly: cj.clone(),
            volume: cj.volume().expect("volume"),
            exits: Vec::new(),
            choices: Vec::new(),
        });
        for (k, ck) in cells.iter().enumerate() {
            let pre = cj
                .intersect(&ck.preimage(&map.a, &map.f).expect("pre"))
                .expect("cap");
            if pre.is_full_dim().expect("full dim") {
                transitions.push(Transition {
                    from: j,
                    to: k,
                    inputs: Arc::new(Polytope::universe(0)),
                    choice: None,
                });
            }
        }
    }
    Abstraction {
        order: 0,
        cells: out,
        remainder: None,
        transitions,
        orders: Vec::new(),
        rounds: Vec::new(),
    }
}
