//! The 2-D geometry fuzz corpus of issue 14: [`SYSTEMS`] random 2-D systems with degenerate
//! domains and dynamics (tests/corpus_support), compiled from source text, built at orders 1
//! and 2 by the exact planar kernel and by the general engine.
//!
//! Checked per system and order:
//! * the two backends agree cell for cell (same mode, same vertex set within
//!   [`VERTEX_TOL`] × scale: the corner points of each, by the checker's own enumeration, lie
//!   in the other), region label for region label, exit count for exit count, edge for edge,
//!   and input set for input set (the same set, likewise); both have a remainder or neither; both
//!   stop for the same resource limit or neither does;
//! * the independent per-pair computation (corpus_support::pair_radius, an SOCP on clarabel):
//!   every pair `(j, k)` for up to [`SOURCES`] random source cells `j` (all of them when
//!   there are fewer) and every target `k`; pairs whose image box misses the target's box (interval
//!   arithmetic on the checker's own vertices) are decided without the SOCP; each edge's
//!   input set at [`INPUT_SAMPLES`] random inputs;
//! * sampled soundness of both backends ([`SAMPLES`] pairs `(x, u)` per build);
//! * at order 0: every mode whose domain meets X in volume has a cell, and there is no
//!   remainder (the modes partition X).
//!
//! Failing systems are written to `/tmp/corpus_failures/`. The test `issue_14_reproduction`
//! is the issue's system: mode `top` must have cells and `F goal` must win somewhere.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::corpus_support;

use corpus_support::*;
use pwac::abstraction::{
    build_with, Abstraction, AbstractionError, BackendChoice, BuildOptions, OrderTarget,
};
use pwac::model::System;
use pwac::settings::{DEFAULT_MAX_STATES, DEFAULT_MAX_TRANSITIONS};

/// Systems in the corpus (issue 14 asks for at least 500).
const SYSTEMS: usize = 500;
/// Sampled `(x, u)` pairs per system, order and backend.
const SAMPLES: usize = 60;
/// Random inputs checked per edge input set.
const INPUT_SAMPLES: usize = 1;
/// Source cells (drawn at random) whose pairs with every cell are checked, per order.
const SOURCES: [usize; 3] = [0, 10, 4];
/// Boxes apart by more than this (× scale) cannot hold a transition.
const BOX_SEP: f64 = 1e-9;

fn options(sys: &System, order: usize) -> BuildOptions<'static> {
    BuildOptions {
        target: OrderTarget::Order(order),
        split: sys.abstraction.split,
        max_states: sys.abstraction.max_states.unwrap_or(DEFAULT_MAX_STATES),
        max_transitions: sys
            .abstraction
            .max_transitions
            .unwrap_or(DEFAULT_MAX_TRANSITIONS),
        max_memory: pwac::resources::default_max_memory(),
        progress: None,
        order_done: None,
    }
}

fn is_limit(e: &AbstractionError) -> bool {
    matches!(
        e,
        AbstractionError::TooManyStates { .. } | AbstractionError::TooManyTransitions { .. }
    )
}

/// Two input sets (polytopes in u-space, m = 1 or 2) are the same set within `tol`.
fn same_inputs(p: &pwac::polytope::Polytope, q: &pwac::polytope::Polytope, tol: f64) -> bool {
    let (rp, rq) = (rows_of(p), rows_of(q));
    match p.dim() {
        1 => {
            let ([a, b], [c, d]) = (interval_1d(&rp), interval_1d(&rq));
            (b < a - tol && d < c - tol) || ((a - c).abs() <= tol && (b - d).abs() <= tol)
        }
        _ => same_set_2d(&rp, &rq, tol),
    }
}

/// The corner points of an input set (m = 1: the interval's ends), for reports.
fn input_vertices(p: &pwac::polytope::Polytope, tol: f64) -> Vec<[f64; 2]> {
    let rows = rows_of(p);
    match p.dim() {
        1 => {
            let [lo, hi] = interval_1d(&rows);
            vec![[lo, 0.0], [hi, 0.0]]
        }
        _ => vertices_2d(&rows, tol),
    }
}

/// Planar kernel against the general engine, cell for cell and edge for edge.
fn compare(g: &GenSystem, fast: &Abstraction, slow: &Abstraction) -> Vec<String> {
    let tol = VERTEX_TOL * g.scale();
    let ctx = format!("{} order {}", g.name, fast.order);
    let mut f = Vec::new();
    if fast.remainder.is_some() != slow.remainder.is_some() {
        f.push(format!(
            "{ctx}: remainder planar {:?}, engine {:?}",
            fast.remainder, slow.remainder
        ));
    }
    if fast.cells.len() != slow.cells.len() {
        f.push(format!(
            "{ctx}: {} planar cells, {} engine cells",
            fast.cells.len(),
            slow.cells.len()
        ));
        return f;
    }
    let rs: Vec<Vec<Row>> = slow.cells.iter().map(|c| rows_of(&c.poly)).collect();
    let mut map = vec![usize::MAX; fast.cells.len()];
    let mut used = vec![false; slow.cells.len()];
    for c in &fast.cells {
        let rc = rows_of(&c.poly);
        let m: Vec<usize> = (0..slow.cells.len())
            .filter(|&d| slow.cells[d].mode == c.mode && same_set_2d(&rc, &rs[d], tol))
            .collect();
        match m.as_slice() {
            [d] if !used[*d] => {
                used[*d] = true;
                map[c.id] = *d;
                let e = &slow.cells[*d];
                if c.labels != e.labels || c.exits.len() != e.exits.len() {
                    f.push(format!(
                        "{ctx}: cell {} labels {:?} exits {} vs engine {} labels {:?} exits {}",
                        c.id,
                        c.labels,
                        c.exits.len(),
                        d,
                        e.labels,
                        e.exits.len()
                    ));
                }
            }
            _ => {
                f.push(format!(
                    "{ctx}: planar cell {} (mode {}, vertices {:?}) matches engine cells {m:?}",
                    c.id,
                    c.mode,
                    vertices_2d(&rc, tol)
                ));
                return f;
            }
        }
    }
    let rem = |a: &Abstraction, k: usize| if k < a.cells.len() { None } else { Some(()) };
    let key = |k: usize| {
        if k < fast.cells.len() {
            map[k]
        } else {
            usize::MAX
        }
    };
    let mut got: Vec<(usize, usize, usize)> = fast
        .transitions
        .iter()
        .enumerate()
        .map(|(i, t)| (map[t.from], key(t.to), i))
        .collect();
    got.sort();
    let mut want: Vec<(usize, usize, usize)> = slow
        .transitions
        .iter()
        .enumerate()
        .map(|(i, t)| {
            (
                t.from,
                if rem(slow, t.to).is_some() {
                    usize::MAX
                } else {
                    t.to
                },
                i,
            )
        })
        .collect();
    want.sort();
    let ge: Vec<(usize, usize)> = got.iter().map(|x| (x.0, x.1)).collect();
    let we: Vec<(usize, usize)> = want.iter().map(|x| (x.0, x.1)).collect();
    if ge != we {
        let extra: Vec<_> = ge.iter().filter(|e| !we.contains(e)).take(5).collect();
        let missing: Vec<_> = we.iter().filter(|e| !ge.contains(e)).take(5).collect();
        // what the independent computation says about each differing edge
        let judge = |e: &(usize, usize)| {
            if e.1 == usize::MAX {
                return "remainder".to_string();
            }
            let c = &slow.cells[e.0];
            let v = verdict(
                g,
                &g.modes[c.mode],
                &rows_of(&c.poly),
                &rows_of(&slow.cells[e.1].poly),
            );
            format!("{v:?}")
        };
        let extra: Vec<String> = extra
            .iter()
            .map(|e| format!("{e:?}: {}", judge(e)))
            .collect();
        let missing: Vec<String> = missing
            .iter()
            .map(|e| format!("{e:?}: {}", judge(e)))
            .collect();
        f.push(format!(
            "{ctx}: edges differ (engine numbering; the independent verdict after each): \
             planar only {extra:?}, engine only {missing:?}"
        ));
        return f;
    }
    for (x, y) in got.iter().zip(&want) {
        let lf = input_vertices(&fast.transitions[x.2].inputs, tol);
        let ls = input_vertices(&slow.transitions[y.2].inputs, tol);
        if !same_inputs(
            &fast.transitions[x.2].inputs,
            &slow.transitions[y.2].inputs,
            tol,
        ) {
            // the input set slack at the vertices of one input set outside the other: positive
            // means the vertex reaches the target (the input set without it is too small), negative
            // that it does not (the input set with it is too large)
            let judged = if x.1 == usize::MAX {
                String::new()
            } else {
                let c = &slow.cells[x.0];
                let (from, to) = (rows_of(&c.poly), rows_of(&slow.cells[x.1].poly));
                let rf = rows_of(&fast.transitions[x.2].inputs);
                let rs = rows_of(&slow.transitions[y.2].inputs);
                let only = |p: &[[f64; 2]], q: &[Row]| -> Vec<String> {
                    p.iter()
                        .filter(|v| !contains(q, &v[..g.m], tol))
                        .map(|v| {
                            let u = &v[..g.m];
                            let s = input_slack(g, &g.modes[c.mode], &from, &to, u);
                            format!("{u:?} slack {s:.3e}")
                        })
                        .collect()
                };
                format!(
                    "; planar vertices outside the engine's label {:?}, engine vertices outside \
                     the planar label {:?}",
                    only(&lf, &rs),
                    only(&ls, &rf)
                )
            };
            f.push(format!(
                "{ctx}: input set of edge {:?} (engine numbering): planar {lf:?}, engine {ls:?}{judged}",
                (x.0, x.1)
            ));
            break;
        }
    }
    f
}

/// The box of a set of 2-D vertices.
fn bbox(v: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in v {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo, hi)
}

/// The independent per-pair check of one abstraction: all pairs from the chosen sources.
fn independent(g: &GenSystem, a: &Abstraction, sources: &[usize], rng: &mut Rng) -> Tally {
    let mut t = Tally::default();
    let out = outgoing(a);
    let tol = VERTEX_TOL * g.scale();
    let boxes: Vec<([f64; 2], [f64; 2])> = a
        .cells
        .iter()
        .map(|c| bbox(&corner_points(&rows_of(&c.poly), tol)))
        .collect();
    for &j in sources.iter().filter(|&&j| j < a.cells.len()) {
        let md = &g.modes[a.cells[j].mode];
        // the image box of cell j × U: the vertices mapped, plus the box of B U
        let verts = corner_points(&rows_of(&a.cells[j].poly), tol);
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for v in &verts {
            let y = md.step(v, &vec![0.0; g.m]);
            for i in 0..2 {
                let spread: f64 = (0..g.m)
                    .map(|l| md.b[i][l].abs() * (g.u_hi[l] - g.u_lo[l]) * 0.5)
                    .sum();
                let mid: f64 = (0..g.m)
                    .map(|l| md.b[i][l] * (g.u_hi[l] + g.u_lo[l]) * 0.5)
                    .sum();
                lo[i] = lo[i].min(y[i] + mid - spread);
                hi[i] = hi[i].max(y[i] + mid + spread);
            }
        }
        let sep = BOX_SEP * g.scale();
        for (k, &(klo, khi)) in boxes.iter().enumerate() {
            let apart = (0..2).any(|i| klo[i] > hi[i] + sep || khi[i] < lo[i] - sep);
            if apart {
                t.pairs += 1;
                if out[j].iter().any(|&e| a.transitions[e].to == k) {
                    t.failures.push(format!(
                        "{} order {}: transition {j} -> {k} although the image box {lo:?}..{hi:?} \
                         misses the target's box {klo:?}..{khi:?}",
                        g.name, a.order
                    ));
                }
                continue;
            }
            check_pair(g, a, &out, (j, k), INPUT_SAMPLES, rng, &mut t);
        }
    }
    t
}

/// Every check of the corpus on one system; returns the failures and adds to the tallies.
fn check_system(g: &GenSystem, sys: &System, seed: u64, stats: &mut Stats) -> Vec<String> {
    let mut fails: Vec<String> = Vec::new();
    let mut rng = Rng::new(seed);
    // order 0: no mode lost
    for choice in [BackendChoice::Auto, BackendChoice::Engine] {
        match build_with(sys, &options(sys, 0), choice) {
            Ok(a0) => fails.extend(
                check_modes(g, &a0)
                    .into_iter()
                    .map(|s| format!("{s} ({choice:?})")),
            ),
            Err(e) => fails.push(format!("{} order 0 ({choice:?}): {e}", g.name)),
        }
    }
    for order in [1usize, 2] {
        if !fails.is_empty() {
            break;
        }
        let opts = options(sys, order);
        let tb = std::time::Instant::now();
        let fast = build_with(sys, &opts, BackendChoice::Auto);
        stats.t_planar += tb.elapsed().as_secs_f64();
        let tb = std::time::Instant::now();
        let slow = build_with(sys, &opts, BackendChoice::Engine);
        stats.t_engine += tb.elapsed().as_secs_f64();
        let (fast, slow) = match (fast, slow) {
            (Ok(f), Ok(s)) => (f, s),
            (Err(a), Err(b)) if is_limit(&a) && is_limit(&b) => {
                stats.limited += 1;
                break;
            }
            (f, s) => {
                fails.push(format!(
                    "{} order {order}: planar {:?}, engine {:?}",
                    g.name,
                    f.as_ref().map(|a| a.cells.len()).map_err(|e| e.to_string()),
                    s.as_ref().map(|a| a.cells.len()).map_err(|e| e.to_string())
                ));
                break;
            }
        };
        stats.built += 1;
        fails.extend(compare(g, &fast, &slow));
        let n = fast.cells.len();
        let sources: Vec<usize> = if n <= SOURCES[order] {
            (0..n).collect()
        } else {
            (0..SOURCES[order]).map(|_| rng.below(n)).collect()
        };
        let tb = std::time::Instant::now();
        let mut t = independent(g, &fast, &sources, &mut rng);
        if !fails.is_empty() {
            // the backends differ: check the engine too, to tell which one is wrong (failures
            // without a tag are the planar kernel's)
            let mut e = independent(g, &slow, &sources, &mut rng);
            for f in e.failures.iter_mut() {
                *f = format!("[engine] {f}");
            }
            t.add(e);
        }
        stats.t_pairs += tb.elapsed().as_secs_f64();
        let tb = std::time::Instant::now();
        for (a, which) in [(&fast, "planar"), (&slow, "engine")] {
            let out = outgoing(a);
            let mut s = Tally::default();
            check_sampled(g, a, &out, SAMPLES, &mut rng, &mut s);
            for f in s.failures.iter_mut() {
                *f = format!("[{which}] {f}");
            }
            t.add(s);
        }
        stats.t_samp += tb.elapsed().as_secs_f64();
        fails.append(&mut t.failures);
        stats.total.add(t);
    }
    fails
}

/// Counts and seconds of a corpus run.
#[derive(Default)]
struct Stats {
    total: Tally,
    built: usize,
    limited: usize,
    t_planar: f64,
    t_engine: f64,
    t_pairs: f64,
    t_samp: f64,
}

/// The corpus checks on one file (`CORPUS_FILE=path cargo test --release --test
/// geometry_corpus_2d -- --ignored one_file`): for minimising a failing system by hand.
#[test]
#[ignore]
fn one_file() {
    let path = std::env::var("CORPUS_FILE").expect("CORPUS_FILE names a .pwa file");
    let src = std::fs::read_to_string(&path).expect("readable");
    let prog = pwac::lower::compile_str(&path, &src)
        .unwrap_or_else(|d| panic!("the front end rejects it: {d:?}"));
    let sys = &prog.systems[0];
    let g = GenSystem::from_system(sys, &src).expect("X and U are boxes");
    let mut stats = Stats::default();
    let fails = check_system(&g, sys, 1, &mut stats);
    for f in &fails {
        eprintln!("FAIL {f}");
    }
    assert!(fails.is_empty(), "{} failures", fails.len());
}

#[test]
fn corpus_2d_planar_equals_engine_and_the_independent_check() {
    let t0 = std::time::Instant::now();
    let mut stats = Stats::default();
    let mut failing: Vec<(usize, String)> = Vec::new();
    for i in 0..SYSTEMS {
        let g = gen_2d(i);
        let mut fails: Vec<String> = Vec::new();
        let prog = match pwac::lower::compile_str(&g.name, &g.src) {
            Ok(p) => p,
            Err(d) => {
                fails.push(format!("{}: the front end rejects it: {d:?}", g.name));
                save_failure(&g, &fails[0]);
                failing.push((g.src.len(), fails.remove(0)));
                continue;
            }
        };
        let sys = &prog.systems[0];
        assert!(
            sys.modes
                .iter()
                .zip(&g.modes)
                .all(|(a, b)| a.name == b.name),
            "mode order"
        );
        fails.extend(check_system(&g, sys, 0xC0FFEE ^ i as u64, &mut stats));
        if !fails.is_empty() {
            save_failure(&g, &fails.join("\n"));
            failing.push((g.src.len(), fails.join("\n")));
        }
    }
    failing.sort();
    let total = &stats.total;
    eprintln!(
        "2-D corpus: {SYSTEMS} systems, {} builds compared, {} stopped by a resource limit; \
         {} pairs checked independently ({} borderline), {} inputs checked ({} borderline), {} \
         sampled pairs, {} conic programs ({} unanswered, borderline); {} failing systems; \
         {:.1} s",
        stats.built,
        stats.limited,
        total.pairs,
        total.borderline,
        total.inputs_checked,
        total.inputs_borderline,
        total.samples,
        SOLVES.load(std::sync::atomic::Ordering::Relaxed),
        SOLVER_FAILURES.load(std::sync::atomic::Ordering::Relaxed),
        failing.len(),
        t0.elapsed().as_secs_f64()
    );
    eprintln!(
        "seconds: planar builds {:.1}, engine builds {:.1}, pair checks {:.1}, sampling {:.1}",
        stats.t_planar, stats.t_engine, stats.t_pairs, stats.t_samp
    );
    for (_, f) in failing.iter().take(10) {
        eprintln!(
            "FAIL {}",
            f.lines().take(3).collect::<Vec<_>>().join("\n     ")
        );
    }
    assert!(failing.is_empty(), "{} failing systems", failing.len());
}

/// The system of issue 14 as reported (the domain of `top` starts with a row that repeats a
/// bound of X), and with the rows swapped.
const ISSUE_14: &str = "
system s {
    state x1 in [0, 10], x2 in [0, 10];
    input u1 in [-1, 1], u2 in [-1, 1];
    region goal = { 8 <= x1 <= 10, 8 <= x2 <= 10 };
    mode bottom on { x2 <= 5 } { x' = x + u; }
    mode top on { TOP } { x' = x + u; }
    EXTRA
}
spec go for s = F goal;
controller for s { inputs grid 4; }
";

#[test]
fn issue_14_reproduction() {
    use pwac::synthesis::{classes::ClassChoice, game};
    let mut coverages = Vec::new();
    let right = "mode right on { 5 <= x1 <= 10, 5 <= x2 <= 10 } { x' = x + u; }";
    for (top, extra) in [
        ("x1 >= 0, x2 >= 5", ""),
        ("x2 >= 5, x1 >= 0", ""),
        ("0 <= x1 <= 5, 5 <= x2 <= 10", right),
    ] {
        let src = ISSUE_14.replace("TOP", top).replace("EXTRA", extra);
        let prog = pwac::lower::compile_str("issue14.pwa", &src).expect("compiles");
        let sys = &prog.systems[0];
        let top_mode = sys.modes.iter().position(|m| m.name == "top").expect("top");
        for choice in [BackendChoice::Auto, BackendChoice::Engine] {
            let a0 = build_with(sys, &BuildOptions::order(0), choice).expect("order 0");
            assert!(
                a0.cells.iter().any(|c| c.mode == top_mode),
                "`{top}` ({choice:?}): mode `top` has no cell"
            );
        }
        let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
        let dfa = pwac::synthesis::spec_dfa(&prog.specs[0].body, &props).expect("DFA");
        let mut per_order = Vec::new();
        for order in [1, 2] {
            let abs =
                build_with(sys, &BuildOptions::order(order), BackendChoice::Auto).expect("builds");
            let c = game::synthesize(sys, &abs, &dfa, "go", ClassChoice::Grid(4)).expect("game");
            assert!(
                c.coverage > 0.0,
                "`{top}` order {order}: coverage {}",
                c.coverage
            );
            per_order.push(c.coverage);
        }
        coverages.push(per_order);
    }
    // The order of the rows does not change the answer; at order 2 it is the issue's 5.50 %
    // (measured with the rows swapped, `pwac compile`'s default order).
    assert!(
        (0..2).all(|o| (coverages[0][o] - coverages[1][o]).abs() < 1e-9),
        "coverages {coverages:?}"
    );
    assert!(
        (coverages[0][1] - ISSUE_14_COVERAGE).abs() < 1e-9,
        "coverages {coverages:?}"
    );
}

/// The issue's coverage of `F goal` with the rows swapped (order 2, `inputs grid 4`).
const ISSUE_14_COVERAGE: f64 = 0.055;

/// The checker itself on cases worked out by hand.
#[test]
fn checker_on_hand_worked_cases() {
    // the unit square with a duplicated row and a redundant row touching a corner: 4 vertices
    let mut sq = box_rows(&[0.0, 0.0], &[1.0, 1.0]);
    sq.push((vec![1.0, 0.0], 1.0));
    sq.push((vec![1.0, 1.0], 2.0));
    sq.push((vec![0.0, 1.0], 1.0 + 1e-12));
    let v = vertices_2d(&sq, 1e-9);
    assert_eq!(v, vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]);
    // collinear points: only the ends are extreme
    let e = extreme_points(vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [0.5, 0.5]], 1e-9);
    assert_eq!(e, vec![[0.0, 0.0], [2.0, 2.0]]);
    assert!((cheb_radius(&sq).expect("non-empty") - 0.5).abs() < 1e-6);
    assert_eq!(cheb_radius(&[(vec![1.0], -1.0), (vec![-1.0], 0.0)]), None);

    // x' = (x1 + u, x1 + u), U = [-1, 1], X^j = [4, 5] × [0, 1], X^k = {x'1 <= 5, x'2 >= 5}
    // in [0, 10]²: every x reaches the corner (5, 5) with u = 5 - x1, so Pre(X^k) ⊇ X^j
    // (Chebyshev radius 0.5); no constant input works for a ball. A perturbation of the
    // corner destroys it: borderline.
    let g = GenSystem {
        name: "hand".into(),
        n: 2,
        m: 1,
        x_lo: vec![0.0, 0.0],
        x_hi: vec![10.0, 10.0],
        u_lo: vec![-1.0],
        u_hi: vec![1.0],
        modes: vec![GenMode {
            name: "m".into(),
            rows: vec![],
            a: vec![vec![1.0, 0.0], vec![1.0, 0.0]],
            b: vec![vec![1.0], vec![1.0]],
            f: vec![0.0, 0.0],
        }],
        src: String::new(),
        features: vec![],
    };
    let md = &g.modes[0];
    let from = box_rows(&[4.0, 0.0], &[5.0, 1.0]);
    let mut corner = box_rows(&[0.0, 5.0], &[5.0, 10.0]);
    corner.push((vec![1.0, 0.0], 5.0));
    let r = pair_radius(&g, md, &from, &corner)
        .expect("solved")
        .expect("feasible");
    assert!((r - 0.5).abs() < 1e-5, "radius {r}");
    assert_eq!(verdict(&g, md, &from, &corner), Verdict::Borderline);
    // a target the image crosses: x'1 = x'2 ∈ [3, 6] meets [4, 6]² on a segment of the
    // diagonal, inside it: an edge
    let across = box_rows(&[4.0, 4.0], &[6.0, 6.0]);
    assert_eq!(verdict(&g, md, &from, &across), Verdict::Edge);
    // a target off the diagonal: no edge
    let off = box_rows(&[6.0, 0.0], &[8.0, 2.0]);
    assert_eq!(verdict(&g, md, &from, &off), Verdict::NoEdge);
    // input sets: from x1 = 4.5 (the centre), u = 0 gives x' = (4.5, 4.5), inside `across` with
    // margin 0.5 (from X^j's rows too: 0.5 in x1, 0.5 in x2); u = -1 reaches (3..4, 3..4) only
    // with x1 = 4 on the boundary: margin 0 at best
    let s0 = input_slack(&g, md, &from, &across, &[0.0]);
    assert!((s0 - 0.5).abs() < 1e-6, "slack {s0}");
    let s1 = input_slack(&g, md, &from, &across, &[-1.0]);
    assert!(s1.abs() < 1e-6, "slack {s1}");

    // a constant map onto the common facet x'1 = 5 of two cells: an edge to both closed
    // cells (the row x'1 <= 5, resp. -x'1 <= -5, holds for every (x, u) with equality)
    let mut k = g.clone();
    k.modes[0].a = vec![vec![0.0, 0.0], vec![0.0, 0.0]];
    k.modes[0].b = vec![vec![0.0], vec![0.0]];
    k.modes[0].f = vec![5.0, 1.0];
    let mk = &k.modes[0];
    let left = box_rows(&[4.0, 0.0], &[5.0, 2.0]);
    let right = box_rows(&[5.0, 0.0], &[6.0, 2.0]);
    let far = box_rows(&[6.0, 0.0], &[7.0, 2.0]);
    assert_eq!(verdict(&k, mk, &from, &left), Verdict::FacetEdge);
    assert_eq!(verdict(&k, mk, &from, &right), Verdict::FacetEdge);
    assert_eq!(verdict(&k, mk, &from, &far), Verdict::NoEdge);
}
