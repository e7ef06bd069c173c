//! Disturbances (`w ∈ W`, `E w`): soundness, monotonicity and closed loops.
//!
//! * **Sampling soundness.** Random triples `(x, u, w)`, with `w` uniform in W and at W's
//!   vertices, on every disturbed example and on disturbed variants of the 2-D geometry corpus
//!   (`corpus_support::gen_2d`, with a disturbance added here): the successor
//!   `A x + B u + E w + f` is computed here, by hand, and must be covered by a transition whose
//!   input set holds `u` (or by an exit set when it leaves X). The abstraction only supplies the
//!   cells, input sets and exits being checked.
//! * **Three implementations agree.** The planar backend handles the disturbance with
//!   Minkowski sums; the engine with `U × W` in its pre-sets and input sets towards the dilated
//!   targets `X^k ⊕ (−E W)`; `build_lifted` lifts it to an input `(u, w) ∈ U × W` and projects
//!   its input sets and exits. On the 2-D corpus variants the planar backend and the engine must
//!   give the same transitions and equal input sets (as sets); on 2-D to 4-D variants the engine
//!   and the lifted construction the same cells, transitions, input sets and exit sets.
//! * **Monotonicity.** A disturbance whose `E` is zero changes no byte of the output (also
//!   through the lifted path, up to the representation of the input sets); enlarging W never
//!   removes a transition at order 0 (where the cells do not depend on W), never shrinks a
//!   input set, and never raises the coverage there.
//! * **Closed loop.** 1,000 runs per realizable spec of every disturbed example, with `w`
//!   chosen at W's vertices and uniformly: never out of X, the DFA (tracked from the regions)
//!   accepts within the rank bound, the rank decreases at every step. Unrealizable specs say
//!   so, and `compile` prints the hint.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::closed_loop_support;
use crate::corpus_support;

use corpus_support::{gen_2d, gen_nd, GenSystem, Rng};
use pwac::abstraction::{
    build, build_lifted, build_with, Abstraction, BackendChoice, BuildOptions, OrderTarget,
    Transition,
};
use pwac::emit::polytope_json;
use pwac::model::{Disturbance, Semantics, Spec, SpecBody, System};
use pwac::polytope::Polytope;
use pwac::synthesis::classes::{classes, outgoing, ClassChoice};
use pwac::synthesis::{game, Controller, Overlap};
use std::collections::BTreeSet;
use std::path::Path;

/// Membership slack of sampled points in cells, input sets and exits, relative to the scale.
const MEMBER_TOL: f64 = 1e-9;
/// Triples per disturbed example (half with `w` uniform, half at W's vertices).
const EXAMPLE_TRIPLES: usize = 100_000;
/// Triples per corpus variant (half uniform, half at vertices).
const VARIANT_TRIPLES: usize = 10_000;
/// Corpus variants tried.
const VARIANTS: usize = 24;
/// Closed-loop runs per spec and per way of drawing `w`.
const RUNS: usize = 1000;

/// The disturbed examples (they must declare a disturbance).
const DISTURBED_EXAMPLES: &[&str] = &["tulip_pwa_robot.pwa", "river_boat.pwa"];

fn example(name: &str) -> (System, Vec<Spec>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let (prog, _) = pwac::lower::compile_file(&path).expect("the example compiles");
    let sys = prog.systems[0].clone();
    let specs = prog
        .specs
        .into_iter()
        .filter(|s| s.system == sys.name)
        .collect();
    (sys, specs)
}

fn opts_of(sys: &System, order: usize) -> BuildOptions<'static> {
    BuildOptions {
        target: OrderTarget::Order(order),
        split: sys.abstraction.split,
        ..BuildOptions::order(order)
    }
}

/// The bounding box of a bounded polytope.
fn bbox(p: &Polytope) -> (Vec<f64>, Vec<f64>) {
    let b = p.bounding_box().expect("bounded");
    (
        b.lo.iter().copied().collect(),
        b.hi.iter().copied().collect(),
    )
}

/// `a · x <= b + tol` for every row.
fn inside(p: &Polytope, x: &[f64], tol: f64) -> bool {
    (0..p.n_rows()).all(|r| {
        let s: f64 = (0..p.dim()).map(|c| p.a()[(r, c)] * x[c]).sum();
        s <= p.b()[r] + tol
    })
}

/// `A x + B u + E w + f`, computed here from the model's matrices.
fn successor(sys: &System, mode: usize, x: &[f64], u: &[f64], w: &[f64]) -> Vec<f64> {
    let md = &sys.modes[mode];
    let e = sys.e(mode);
    (0..x.len())
        .map(|r| {
            let mut v = md.map.f[r];
            for (c, xc) in x.iter().enumerate() {
                v += md.map.a[(r, c)] * xc;
            }
            for (c, uc) in u.iter().enumerate() {
                v += md.map.b[(r, c)] * uc;
            }
            if let Some(e) = e {
                for (c, wc) in w.iter().enumerate() {
                    v += e[(r, c)] * wc;
                }
            }
            v
        })
        .collect()
}

/// A uniform point of a box-shaped set given by its box, by rejection (for non-boxes).
fn uniform_in(rng: &mut Rng, p: &Polytope, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..lo.len()).map(|i| rng.range(lo[i], hi[i])).collect();
        if inside(p, &v, 0.0) {
            return v;
        }
    }
}

/// What one sampling check saw.
#[derive(Debug, Default)]
struct Sampled {
    triples: usize,
    /// Triples whose `x` lies in some cell (the others only need the remainder).
    checked: usize,
    misses: usize,
    report: Vec<String>,
}

/// Random triples `(x, u, w)`; `vertices`: `w` is a random vertex of W, else uniform in W.
fn sample(sys: &System, abs: &Abstraction, n: usize, vertices: bool, seed: u64) -> Sampled {
    let d = sys.disturbance.as_ref().expect("a disturbed system");
    let mut rng = Rng::new(seed);
    let (xl, xh) = bbox(&sys.x);
    let (ul, uh) = if sys.u.dim() > 0 {
        bbox(&sys.u)
    } else {
        (vec![], vec![])
    };
    let (wl, wh) = bbox(&d.w);
    let w_vertices: Vec<Vec<f64>> =
        d.w.vertices()
            .expect("W's vertices")
            .iter()
            .map(|v| v.iter().copied().collect())
            .collect();
    let scale = xl.iter().chain(&xh).fold(1.0f64, |m, v| m.max(v.abs()));
    let tol = MEMBER_TOL * scale;
    let boxes: Vec<(Vec<f64>, Vec<f64>)> = abs.cells.iter().map(|c| bbox(&c.poly)).collect();
    let in_cell = |k: usize, x: &[f64]| {
        let (lo, hi) = &boxes[k];
        (0..x.len()).all(|i| x[i] >= lo[i] - tol && x[i] <= hi[i] + tol)
            && inside(&abs.cells[k].poly, x, tol)
    };
    let out = outgoing(abs);
    let mut s = Sampled::default();
    for _ in 0..n {
        s.triples += 1;
        let x = uniform_in(&mut rng, &sys.x, &xl, &xh);
        let u = if sys.u.dim() > 0 {
            uniform_in(&mut rng, &sys.u, &ul, &uh)
        } else {
            vec![]
        };
        let w = if vertices {
            w_vertices[rng.below(w_vertices.len())].clone()
        } else {
            uniform_in(&mut rng, &d.w, &wl, &wh)
        };
        let mut in_some = false;
        for (j, out_j) in out.iter().enumerate().take(abs.cells.len()) {
            if !in_cell(j, &x) {
                continue;
            }
            in_some = true;
            s.checked += 1;
            let xn = successor(sys, abs.cells[j].mode, &x, &u, &w);
            let targets: Vec<usize> = (0..abs.cells.len()).filter(|&k| in_cell(k, &xn)).collect();
            let in_x = inside(&sys.x, &xn, tol);
            let covered = out_j.iter().any(|&t| {
                let tr = &abs.transitions[t];
                (tr.inputs.dim() == 0 || inside(&tr.inputs, &u, tol))
                    && if tr.to < abs.cells.len() {
                        targets.contains(&tr.to)
                    } else {
                        in_x && targets.is_empty()
                    }
            });
            let exits = !inside(&sys.x, &xn, -tol)
                && abs.cells[j]
                    .exits
                    .iter()
                    .any(|e| e.dim() == 0 || inside(e, &u, tol));
            if !covered && !exits {
                s.misses += 1;
                if s.report.len() < 3 {
                    s.report.push(format!(
                        "{} order {}: x {x:?} u {u:?} w {w:?} in cell {j} -> {xn:?} (cells \
                         {targets:?}): no transition or exit covers it",
                        sys.name, abs.order
                    ));
                }
            }
        }
        if !in_some && abs.remainder.is_none() {
            s.misses += 1;
            s.report
                .push(format!("{}: x {x:?} is in no cell, no remainder", sys.name));
        }
    }
    s
}

/// A disturbed variant of the `i`-th 2-D corpus system: W a box of half-width 2 % of X's
/// widest side, in 1 or 2 coordinates; per mode, `E` zero, diagonal, or dense.
fn variant(i: usize) -> Option<System> {
    disturbed(&gen_2d(i), 0xD157_0000 + i as u64, 1 + i % 2)
}

/// A disturbed variant of the `i`-th n-D corpus system (n = 3..6), as [`variant`]; `q` is 1
/// to 3, so that `E W` is flat in X for `q < n`.
fn variant_nd(i: usize) -> Option<System> {
    disturbed(&gen_nd(i), 0xD157_4D00 + i as u64, 1 + i % 3)
}

/// `g` with a disturbance of `q` coordinates (see [`variant`]), drawn from `seed`.
fn disturbed(g: &GenSystem, seed: u64, q: usize) -> Option<System> {
    let prog = pwac::lower::compile_str(&g.name, &g.src).ok()?;
    let mut sys = prog.systems.into_iter().next()?;
    let mut rng = Rng::new(seed);
    let n = g.x_lo.len();
    let width = (0..n).map(|k| g.x_hi[k] - g.x_lo[k]).fold(0.0f64, f64::max);
    let h = 0.02 * width;
    let w = Polytope::from_box(&vec![-h; q], &vec![h; q]).ok()?;
    let e: Vec<nalgebra::DMatrix<f64>> = sys
        .modes
        .iter()
        .map(|_| match rng.below(4) {
            0 => nalgebra::DMatrix::zeros(n, q),
            1 => nalgebra::DMatrix::from_fn(n, q, |r, c| if r == c { 1.0 } else { 0.0 }),
            _ => nalgebra::DMatrix::from_fn(n, q, |_, _| rng.range(-1.0, 1.0)),
        })
        .collect();
    if e.iter().all(|e| e.iter().all(|v| *v == 0.0)) {
        return None;
    }
    sys.disturbance = Some(Disturbance {
        vars: (1..=q).map(|k| format!("w{k}")).collect(),
        w,
        e,
    });
    Some(sys)
}

/// Builds a corpus variant at `order` within the file's bounds (`None` when a bound stops it).
fn build_variant(sys: &System, order: usize, choice: BackendChoice) -> Option<Abstraction> {
    let mut o = opts_of(sys, order);
    o.max_states = sys.abstraction.max_states.unwrap_or(o.max_states);
    o.max_transitions = 4 * sys.abstraction.max_transitions.unwrap_or(o.max_transitions);
    build_with(sys, &o, choice).ok()
}

#[test]
fn sampling_is_sound_on_the_disturbed_examples() {
    for (n, name) in DISTURBED_EXAMPLES.iter().enumerate() {
        let (sys, _) = example(name);
        assert!(sys.disturbance.is_some(), "{name} declares no disturbance");
        let order = sys.abstraction.order.unwrap_or(2);
        let abs = build(&sys, &opts_of(&sys, order)).expect("abstraction");
        let mut total = 0;
        for vertices in [false, true] {
            let s = sample(
                &sys,
                &abs,
                EXAMPLE_TRIPLES / 2,
                vertices,
                0xE0 + n as u64 * 2 + u64::from(vertices),
            );
            assert_eq!(s.misses, 0, "{name}: {:?}", s.report);
            eprintln!(
                "{name} order {order}: {} triples (w {}), {} (x, cell) pairs checked, 0 misses",
                s.triples,
                if vertices {
                    "at W's vertices"
                } else {
                    "uniform"
                },
                s.checked
            );
            total += s.triples;
        }
        assert!(total >= EXAMPLE_TRIPLES);
    }
}

#[test]
fn sampling_is_sound_on_disturbed_corpus_variants_and_backends_agree() {
    let (mut built, mut triples, mut compared) = (0, 0, 0);
    for i in 0..VARIANTS {
        let Some(sys) = variant(i) else { continue };
        let order = 1;
        let Some(abs) = build_variant(&sys, order, BackendChoice::Auto) else {
            eprintln!("{}: a bound stopped order {order}; skipped", sys.name);
            continue;
        };
        built += 1;
        for vertices in [false, true] {
            let s = sample(
                &sys,
                &abs,
                VARIANT_TRIPLES / 2,
                vertices,
                0xC0 + 2 * i as u64 + u64::from(vertices),
            );
            assert_eq!(s.misses, 0, "{}: {:?}", sys.name, s.report);
            triples += s.triples;
        }
        // The engine against the planar Minkowski sums: same transitions, equal
        // input sets (the two representations of an input set differ, the sets must not).
        if let Some(eng) = build_variant(&sys, order, BackendChoice::Engine) {
            // Cell names hash the representation, which differs between backends: match the
            // cells as sets.
            assert_eq!(
                abs.cells.len(),
                eng.cells.len(),
                "{}: cell counts",
                sys.name
            );
            let to_eng: Vec<usize> = abs
                .cells
                .iter()
                .map(|c| {
                    let m: Vec<usize> = eng
                        .cells
                        .iter()
                        .filter(|d| c.poly.set_eq(&d.poly).expect("set_eq"))
                        .map(|d| d.id)
                        .collect();
                    assert_eq!(m.len(), 1, "{}: cell {} matches {m:?}", sys.name, c.id);
                    m[0]
                })
                .collect();
            let map = |k: usize| to_eng.get(k).copied().unwrap_or(eng.cells.len());
            let pairs_a: BTreeSet<(usize, usize)> = abs
                .transitions
                .iter()
                .map(|t| (map(t.from), map(t.to)))
                .collect();
            let pairs_e: BTreeSet<(usize, usize)> =
                eng.transitions.iter().map(|t| (t.from, t.to)).collect();
            assert_eq!(pairs_a, pairs_e, "{}: backends differ", sys.name);
            for t in abs.transitions.iter().take(200) {
                let e = eng
                    .transitions
                    .iter()
                    .find(|e| (e.from, e.to) == (map(t.from), map(t.to)))
                    .expect("the same transition");
                same_inputs(&sys, &abs, t, e);
            }
            compared += 1;
        }
    }
    eprintln!(
        "{built} disturbed corpus variants at order 1: {triples} triples (x, u, w), 0 misses; \
         {compared} compared with the engine"
    );
    assert!(built >= VARIANTS / 2, "only {built} variants were built");
    assert!(triples >= 100_000, "{triples} triples");
    assert!(compared >= VARIANTS / 3, "only {compared} compared");
}

/// Transition `t` of `abs` and its counterpart `e` in another build have the same input set (as
/// sets; the representations may differ).
fn same_inputs(sys: &System, abs: &Abstraction, t: &Transition, e: &Transition) {
    if t.inputs.dim() > 0 {
        assert!(
            t.inputs.set_eq(&e.inputs).expect("set_eq"),
            "{}: input set of {} -> {} differs",
            sys.name,
            abs.state_name(t.from),
            abs.state_name(t.to)
        );
    }
}

/// The JSON of the states and transitions (the `system` object aside).
fn cells_and_transitions(abs: &Abstraction) -> String {
    let mut s = String::new();
    for c in &abs.cells {
        s.push_str(&format!(
            "{} {} {} {:?}\n",
            c.name,
            polytope_json(&c.poly),
            c.volume,
            c.exits.iter().map(polytope_json).collect::<Vec<_>>()
        ));
    }
    for t in &abs.transitions {
        s.push_str(&format!(
            "{} -> {} {}\n",
            abs.state_name(t.from),
            abs.state_name(t.to),
            polytope_json(&t.inputs)
        ));
    }
    s
}

#[test]
fn a_zero_disturbance_changes_nothing() {
    let pola = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pola2013.pwa"),
    )
    .unwrap();
    let input_line = "    input u1 in [-0.25, 0.25], u2 in [-0.25, 0.25];\n";
    assert!(pola.contains(input_line));
    let declared = pola.replace(
        input_line,
        &format!("{input_line}    disturbance w1 in [-0.1, 0.1], w2 in [-1, 1];\n"),
    );
    // Declared and unused: a warning per variable, and the same file.
    let warnings = pwac::sema::lint::render_warnings("p.pwa", &declared);
    assert_eq!(
        warnings.matches("pwac::sema::unused_disturbance").count(),
        2,
        "{warnings}"
    );
    // Used with a zero coefficient (`0 w1`, `[0 0; 0 0] w`): no warning, the same file.
    let zero = declared
        .replace("x2' = -0.5 x2 + 0.7;", "x2' = -0.5 x2 + 0.7 + 0 w1;")
        .replace(
            "x' = 0.2 x + 0.5 u + [1.7; 1];",
            "x' = 0.2 x + 0.5 u + [0 0; 0 0] w + [1.7; 1];",
        );
    assert_ne!(zero, declared);
    assert!(!pwac::sema::lint::render_warnings("p.pwa", &zero).contains("unused_disturbance"));
    let json = |src: &str| {
        let prog = pwac::lower::compile_str("p.pwa", src).expect("compiles");
        let sys = &prog.systems[0];
        let abs = build(sys, &opts_of(sys, 2)).expect("abstraction");
        pwac::emit::layout::to_string(
            &pwac::emit::abstraction::abstraction_json(
                sys,
                &sys.abstraction.split,
                &abs,
                Default::default(),
            )
            .unwrap(),
        )
    };
    let base = json(&pola);
    assert_eq!(json(&declared), base, "a declared, unused disturbance");
    assert_eq!(json(&zero), base, "a disturbance with E = 0");

    // A disturbance with E = 0 kept in the model: the planar backend's path gives the same
    // cells, exits and input sets byte for byte; the lifted path the same cells and equal input
    // sets.
    let prog = pwac::lower::compile_str("p.pwa", &pola).unwrap();
    let plain = prog.systems[0].clone();
    let mut kept = plain.clone();
    kept.disturbance = Some(Disturbance {
        vars: vec!["w1".into(), "w2".into()],
        w: Polytope::from_box(&[-0.1, -1.0], &[0.1, 1.0]).unwrap(),
        e: plain
            .modes
            .iter()
            .map(|_| nalgebra::DMatrix::zeros(2, 2))
            .collect(),
    });
    for order in [0, 1, 2] {
        let a = build(&plain, &opts_of(&plain, order)).unwrap();
        let b = build(&kept, &opts_of(&kept, order)).unwrap();
        assert_eq!(cells_and_transitions(&a), cells_and_transitions(&b));
        let c = build_lifted(&kept, &opts_of(&kept, order), BackendChoice::Auto).unwrap();
        let cells = |x: &Abstraction| -> Vec<String> {
            x.cells
                .iter()
                .map(|c| format!("{} {}", c.name, polytope_json(&c.poly)))
                .collect()
        };
        assert_eq!(cells(&a), cells(&c), "order {order}: lifted cells");
        assert_eq!(a.transitions.len(), c.transitions.len());
        for (s, t) in a.transitions.iter().zip(&c.transitions) {
            assert_eq!((s.from, s.to), (t.from, t.to));
            assert!(
                s.inputs.set_eq(&t.inputs).unwrap(),
                "order {order}: input set"
            );
        }
    }
}

/// `sys` with W scaled by `k` (a box around the origin scaled about its centre: `k W`).
fn scaled(sys: &System, k: f64) -> System {
    let mut s = sys.clone();
    let d = s.disturbance.as_mut().expect("disturbed");
    d.w = Polytope::new(d.w.a().clone(), d.w.b() * k).unwrap();
    s
}

/// The coverage of every spec (game, the file's input classes) on `abs`.
fn coverages(sys: &System, specs: &[Spec], abs: &Abstraction) -> Vec<f64> {
    let choice = match sys.controller.inputs_grid {
        Some(k) => ClassChoice::Grid(k),
        None => ClassChoice::Components(Overlap::FullDim),
    };
    let cls = classes(sys, abs, choice).expect("classes");
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    specs
        .iter()
        .map(|spec| {
            let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).expect("DFA");
            game::synthesize_with(sys, abs, &dfa, &spec.name, choice, &cls)
                .expect("game")
                .coverage
        })
        .collect()
}

#[test]
fn enlarging_w_keeps_transitions_and_never_raises_coverage_at_order_0() {
    let mut cases: Vec<(System, Vec<Spec>)> =
        DISTURBED_EXAMPLES.iter().map(|n| example(n)).collect();
    cases.extend((0..8).filter_map(variant).map(|s| (s, Vec::new())));
    let mut positive = 0;
    for (sys, specs) in &cases {
        let mut prev: Option<(Abstraction, Vec<f64>)> = None;
        for k in [0.5, 1.0, 2.0, 4.0] {
            let s = scaled(sys, k);
            let abs = build(&s, &opts_of(&s, 0)).expect("order 0");
            let cov = coverages(&s, specs, &abs);
            if let Some((p, pcov)) = &prev {
                let names = |a: &Abstraction| -> Vec<String> {
                    a.cells.iter().map(|c| c.name.clone()).collect()
                };
                assert_eq!(names(p), names(&abs), "{}: X_0 depends on W", sys.name);
                for t in &p.transitions {
                    let bigger = abs
                        .transitions
                        .iter()
                        .find(|u| u.from == t.from && u.to == t.to)
                        .unwrap_or_else(|| panic!("{}: W x{k} removed a transition", sys.name));
                    if t.inputs.dim() > 0 {
                        assert!(
                            bigger.inputs.contains(&t.inputs).unwrap(),
                            "{}: W x{k} shrank an input set",
                            sys.name
                        );
                    }
                }
                for (a, b) in pcov.iter().zip(&cov) {
                    assert!(b <= &(a + 1e-12), "{}: coverage rose {a} -> {b}", sys.name);
                }
            }
            positive += cov.iter().filter(|c| **c > 0.0).count();
            eprintln!("{} W x{k}: order 0, coverage {cov:?}", sys.name);
            prev = Some((abs, cov));
        }
    }
    assert!(
        positive > 0,
        "no positive coverage: the coverage check says nothing"
    );
}

/// Closed-loop runs of a game controller under disturbances drawn from W (uniformly, or
/// among W's vertices): the runs of `closed_loop_support`, with `E w` added at every step.
fn game_runs(
    sys: &System,
    abs: &Abstraction,
    c: &Controller,
    vertices: bool,
    seed: u64,
) -> (usize, usize, usize) {
    use pwac::synthesis::closed_loop::in_x;
    let d = sys.disturbance.as_ref().unwrap();
    let w_vertices: Vec<Vec<f64>> =
        d.w.vertices()
            .unwrap()
            .iter()
            .map(|v| v.iter().copied().collect())
            .collect();
    let stats = closed_loop_support::game_runs_with(sys, abs, c, seed, RUNS, |rng, cell, x, u| {
        let w = if vertices {
            w_vertices[rng.below(w_vertices.len())].clone()
        } else {
            rng.point_in(&d.w)
        };
        let next = successor(sys, abs.cells[cell].mode, x, u, &w);
        assert!(in_x(sys, &next), "left X at {next:?} (w {w:?})");
        next
    });
    (stats.steps, stats.max_rank, stats.positive)
}

#[test]
fn closed_loops_hold_for_every_disturbance() {
    let mut realizable = 0;
    for (n, name) in DISTURBED_EXAMPLES.iter().enumerate() {
        let (sys, specs) = example(name);
        let order = sys.abstraction.order.unwrap_or(2);
        let abs = build(&sys, &opts_of(&sys, order)).expect("abstraction");
        let choice = ClassChoice::Grid(sys.controller.inputs_grid.expect("a grid in the file"));
        let cls = classes(&sys, &abs, choice).expect("classes");
        let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
        for (i, spec) in specs.iter().enumerate() {
            assert!(matches!(spec.body, SpecBody::Ltl(_)));
            assert_eq!(sys.controller.semantics, Some(Semantics::Game));
            let dfa = pwac::synthesis::spec_dfa(&spec.body, &props).unwrap();
            let c = game::synthesize_with(&sys, &abs, &dfa, &spec.name, choice, &cls).unwrap();
            if !c.realizable {
                assert!(c.initial_rank.iter().all(Option::is_none));
                assert_eq!(c.coverage, 0.0);
                // `compile` says so, with the hint.
                let out = std::process::Command::new(env!("CARGO_BIN_EXE_pwac"))
                    .args(["compile", "--emit", "none", "--spec", &spec.name])
                    .arg(
                        Path::new(env!("CARGO_MANIFEST_DIR"))
                            .join("examples")
                            .join(name),
                    )
                    .output()
                    .unwrap();
                let text = String::from_utf8_lossy(&out.stdout);
                assert!(
                    text.contains("unrealizable") && text.contains("hint:"),
                    "{name} `{}`: {text}",
                    spec.name
                );
                eprintln!(
                    "{name} `{}`: unrealizable, says so with the hint",
                    spec.name
                );
                continue;
            }
            realizable += 1;
            for vertices in [true, false] {
                let seed = 0xC1_0000 + ((n as u64) << 8) + ((i as u64) << 1) + u64::from(vertices);
                let (steps, max_rank, positive) = game_runs(&sys, &abs, &c, vertices, seed);
                eprintln!(
                    "{name} `{}` M={order}: coverage {:.2} %, {RUNS} runs (w {}), {steps} steps, \
                     max rank {max_rank}, {positive} of positive rank, 0 violations",
                    spec.name,
                    100.0 * c.coverage,
                    if vertices {
                        "at W's vertices"
                    } else {
                        "uniform"
                    },
                );
                assert!(positive > 0, "{name} `{}`: only rank-0 runs", spec.name);
            }
        }
    }
    assert!(realizable >= 2, "{realizable} realizable disturbed specs");
}

/// The engine's path (every dimension but 2): a 1-D and a 3-D disturbed system.
#[test]
fn sampling_is_sound_on_the_engine_path() {
    let line = "system line { state x in [0, 4]; input u in [-0.5, 0.5]; \
        disturbance w in [-0.1, 0.1]; region low = { 0 <= x <= 2 }; region high = { 2 <= x <= 4 }; \
        mode a on low { x' = x + u + w; } mode b on high { x' = 0.9 x + u + 0.3; } }";
    let cube = "system cube { state x1 in [0, 2], x2 in [0, 2], x3 in [0, 2]; \
        input u1 in [-0.3, 0.3]; disturbance w1 in [-0.05, 0.05], w2 in [-0.05, 0.05]; \
        region left = { 0 <= x1 <= 1 }; region right = { 1 <= x1 <= 2 }; \
        mode a on left { x' = x + [1; 0; 0] u + [1 0; 0 1; 0 0] w + [0.2; 0; 0]; } \
        mode b on right { x' = 0.9 x + [1; 0; 0] u + [0.1; 0.1; 0.1]; } }";
    for (src, order) in [(line, 2), (cube, 1)] {
        let prog = pwac::lower::compile_str("s.pwa", src).expect("compiles");
        let sys = &prog.systems[0];
        assert!(sys.disturbance.is_some());
        let abs = build(sys, &opts_of(sys, order)).expect("abstraction");
        for vertices in [false, true] {
            let s = sample(sys, &abs, 10_000, vertices, 0xAB + u64::from(vertices));
            assert_eq!(s.misses, 0, "{}: {:?}", sys.name, s.report);
            eprintln!(
                "{} order {order}: {} triples (w {}), 0 misses",
                sys.name,
                s.triples,
                if vertices { "at vertices" } else { "uniform" }
            );
        }
    }
}

/// The engine's own handling of a disturbance (pre-sets with `U × W` and `[B E]`, input sets
/// towards the dilated targets `X^k ⊕ (−E W)`, exit rows shifted by `max_w g · E w`) against
/// the lifted construction (`build_lifted`: `(u, w)` as one input, its input sets and exit sets
/// projected onto u): the same cells and transitions, equal input sets and exit sets, on disturbed
/// variants of the 2-D and n-D corpora (`E W` flat in X when `q < n`); and the engine's build
/// is sound by sampling.
#[test]
fn the_engine_disturbance_equals_the_lifted_construction() {
    let mut systems: Vec<System> = (0..8).filter_map(variant).collect();
    systems.extend(
        (0..24)
            .filter_map(variant_nd)
            .filter(|s| s.x.dim() <= 4 && s.u.dim() + s.disturbance.as_ref().unwrap().w.dim() <= 4),
    );
    // Disturbed systems of the axis form: the native build takes the engine's interval path
    // (`abstraction::axis`), the lifted one (an axis moved by both u and w) the general path.
    let axis: Vec<System> = (0..12u64)
        .filter(|i| i % 4 >= 2)
        .map(|i| {
            let src = corpus_support::gen_axis(i);
            pwac::lower::compile_str(&format!("ax{i}"), &src)
                .expect("compiles")
                .systems
                .remove(0)
        })
        .collect();
    let n_axis = axis.len();
    systems.extend(axis);
    let (mut compared, mut stopped, mut labels, mut exits, mut triples) = (0, 0, 0, 0, 0);
    for (i, sys) in systems.iter().enumerate() {
        let order = 1;
        let mut o = opts_of(sys, order);
        o.max_states = sys.abstraction.max_states.unwrap_or(o.max_states);
        o.max_transitions = 4 * sys.abstraction.max_transitions.unwrap_or(o.max_transitions);
        let native = build_with(sys, &o, BackendChoice::Engine);
        let lifted = build_lifted(sys, &o, BackendChoice::Engine);
        let (native, lifted) = match (native, lifted) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(a), Err(b)) => {
                // a resource bound stops both (the cells and pre-sets are the same)
                assert_eq!(a.to_string(), b.to_string(), "{}", sys.name);
                stopped += 1;
                continue;
            }
            (a, b) => panic!(
                "{}: native {:?}, lifted {:?}",
                sys.name,
                a.err().map(|e| e.to_string()),
                b.err().map(|e| e.to_string())
            ),
        };
        assert_eq!(native.cells.len(), lifted.cells.len(), "{}", sys.name);
        for (c, d) in native.cells.iter().zip(&lifted.cells) {
            assert_eq!(c.name, d.name, "{}", sys.name);
            assert!(
                c.poly.set_eq(&d.poly).expect("set_eq"),
                "{}: {}",
                sys.name,
                c.name
            );
            assert_eq!(
                c.exits.len(),
                d.exits.len(),
                "{}: exits of {}",
                sys.name,
                c.name
            );
            for (e, f) in c.exits.iter().zip(&d.exits) {
                if e.dim() > 0 {
                    assert!(
                        e.set_eq(f).expect("set_eq"),
                        "{}: exit of {}",
                        sys.name,
                        c.name
                    );
                }
                exits += 1;
            }
        }
        let pairs = |a: &Abstraction| -> BTreeSet<(usize, usize)> {
            a.transitions.iter().map(|t| (t.from, t.to)).collect()
        };
        assert_eq!(pairs(&native), pairs(&lifted), "{}: transitions", sys.name);
        for (t, s) in native.transitions.iter().zip(&lifted.transitions) {
            assert_eq!((t.from, t.to), (s.from, s.to), "{}", sys.name);
            same_inputs(sys, &native, t, s);
            labels += 1;
        }
        for vertices in [false, true] {
            let s = sample(
                sys,
                &native,
                2_000,
                vertices,
                0x1F7 + 2 * i as u64 + u64::from(vertices),
            );
            assert_eq!(s.misses, 0, "{}: {:?}", sys.name, s.report);
            triples += s.triples;
        }
        compared += 1;
    }
    eprintln!(
        "{compared} disturbed systems (2-D to 4-D) at order 1: native engine = lifted \
         construction on {labels} labels and {exits} exit sets; {triples} triples, 0 misses; \
         {stopped} stopped by a bound in both"
    );
    assert!(compared >= 12 + n_axis, "only {compared} compared");
}
