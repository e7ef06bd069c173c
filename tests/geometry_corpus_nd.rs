//! The n-D geometry fuzz corpus of issue 14: [`SYSTEMS`] random systems with n = 3..6 state
//! variables, m = 0..3 inputs, 2–4 modes from axis-aligned or slanted cuts, unbounded region
//! pieces cut by X, degenerate inputs (`B` zero or with a zero row) and contractive, rank-1,
//! flat-image, zero or identity dynamics (tests/corpus_support), compiled from source text and
//! built by the general engine at orders 1 and 2 (bounded by the file's `max_states` and
//! `max_transitions`).
//!
//! Checked:
//! * every system compiles, and every order builds or stops with a coded resource limit
//!   (`pwac::abstraction::too_many_states` / `too_many_transitions`), never a geometry or
//!   any other error; the counts of each outcome are printed;
//! * order 0: every mode whose domain meets X in volume has a cell, and there is no remainder;
//! * sampled soundness: [`SAMPLES`] pairs `(x, u)` per order built, at least [`MIN_SAMPLES`]
//!   in all, 0 misses;
//! * the independent per-pair computation (corpus_support::verdict, an SOCP on clarabel) on
//!   [`PAIRS`] pairs per order built — a third from the sampled `(x, x')` pairs, a third from
//!   the abstraction's edges, a third at random — at least [`MIN_PAIRS`] in all, 0 mismatches
//!   (borderline pairs are counted apart), with each edge's label at [`LABEL_SAMPLES`] random
//!   inputs.
//!
//! Failing systems are written to `/tmp/corpus_failures/`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use crate::corpus_support;

use corpus_support::*;
use miette::Diagnostic;
use pwac::abstraction::{
    build_with, BackendChoice, BuildOptions, OrderTarget, DEFAULT_MAX_STATES,
    DEFAULT_MAX_TRANSITIONS,
};
use pwac::model::System;
use std::collections::BTreeMap;

/// Systems in the corpus (40 per dimension 3..6).
const SYSTEMS: usize = 160;
/// Sampled `(x, u)` pairs per system and order built.
const SAMPLES: usize = 500;
/// Pairs checked independently per system and order built.
const PAIRS: usize = 60;
/// Random inputs checked per edge label.
const LABEL_SAMPLES: usize = 1;
/// The issue's minimum of sampled pairs.
const MIN_SAMPLES: usize = 100_000;
/// The issue's minimum of independently checked pairs.
const MIN_PAIRS: usize = 10_000;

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

fn code(e: &dyn Diagnostic) -> String {
    e.code().map_or("(no code)".to_string(), |c| c.to_string())
}

/// Prints a system's time when dropped (see `CORPUS_TRACE`).
struct Trace(bool, std::time::Instant, String);

impl Drop for Trace {
    fn drop(&mut self) {
        if self.0 {
            eprintln!("{}: {:.2} s", self.2, self.1.elapsed().as_secs_f64());
        }
    }
}

/// The whole corpus, with the issue's minimums of sampled and independently checked pairs.
/// Lifted sets of 7 to 9 dimensions (n = 5, 6 with two or three inputs) make it take about a
/// quarter of an hour on two cores, too long for every CI run:
/// `cargo test --release --test it geometry_corpus_nd:: -- --ignored`.
#[test]
#[ignore = "the full n-D corpus takes about 15 minutes on 2 cores; run it with --ignored"]
fn corpus_nd_builds_and_matches_the_independent_check() {
    corpus_nd(|_| true, true);
}

/// `cnd_123` (n = 6, m = 2): a label by support LPs lost a facet (two nearly equal LP points
/// gave an edge an arbitrary normal) and grew far outside U; the full corpus found it. The
/// projection now returns the hull of its support points once every facet of that hull is
/// confirmed by a support LP, so no facet is re-derived from rows.
#[test]
fn corpus_nd_support_label_regression() {
    corpus_nd(|i| i == 123, false);
}

/// The systems whose lifted dimension n + m is at most 6 (100 of 160), on every run; the same
/// checks, without the minimums (which the full corpus meets).
#[test]
fn corpus_nd_up_to_lifted_dimension_6() {
    corpus_nd(|i| (3 + i % 4) + (i / 4) % 4 <= 6, false);
}

fn corpus_nd(select: fn(usize) -> bool, minimums: bool) {
    let t0 = std::time::Instant::now();
    let mut outcomes: BTreeMap<String, usize> = BTreeMap::new();
    let mut total = Tally::default();
    let mut failing: Vec<(usize, String)> = Vec::new();
    let trace = std::env::var_os("CORPUS_TRACE").is_some();
    for i in (0..SYSTEMS).filter(|&i| select(i)) {
        let g = gen_nd(i);
        let ts = std::time::Instant::now();
        // Per-system timing on stderr when CORPUS_TRACE is set (to find slow systems).
        let _guard = Trace(trace, ts, g.name.clone());
        let mut fails: Vec<String> = Vec::new();
        let prog = match pwac::lower::compile_str(&g.name, &g.src) {
            Ok(p) => p,
            Err(d) => {
                let msg: Vec<String> = d.iter().map(|e| format!("{e} [{}]", code(&**e))).collect();
                let msg = msg.join(" / ");
                *outcomes
                    .entry(format!("n={} front end error", g.n))
                    .or_default() += 1;
                let f = format!("{} (n = {}): the front end rejects it: {msg}", g.name, g.n);
                save_failure(&g, &f);
                failing.push((g.src.len(), f));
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
        let mut rng = Rng::new(0x5EED ^ i as u64);
        match build_with(sys, &options(sys, 0), BackendChoice::Auto) {
            Ok(a0) => fails.extend(check_modes(&g, &a0)),
            Err(e) => fails.push(format!("{} order 0: {} [{}]", g.name, e, code(&e))),
        }
        for order in [1usize, 2] {
            let key = |what: &str| format!("n={} order {order}: {what}", g.n);
            let a = match build_with(sys, &options(sys, order), BackendChoice::Auto) {
                Ok(a) => a,
                Err(e) => {
                    let c = code(&e);
                    if c.ends_with("too_many_states") || c.ends_with("too_many_transitions") {
                        *outcomes.entry(key(&c)).or_default() += 1;
                        if order == 1 {
                            // order 2 refines order 1: beyond the bound as well
                            *outcomes
                                .entry(format!("n={} order 2: {c} (at order 1)", g.n))
                                .or_default() += 1;
                        }
                    } else {
                        *outcomes.entry(key(&c)).or_default() += 1;
                        fails.push(format!("{} order {order}: {e} [{c}]", g.name));
                    }
                    break;
                }
            };
            *outcomes.entry(key("built")).or_default() += 1;
            let out = outgoing(&a);
            let mut t = Tally::default();
            let seen = check_sampled(&g, &a, &out, SAMPLES, &mut rng, &mut t);
            let n = a.cells.len();
            let edges: Vec<(usize, usize)> = a
                .transitions
                .iter()
                .filter(|t| t.to < n)
                .map(|t| (t.from, t.to))
                .collect();
            for p in 0..PAIRS {
                let (j, k) = match p % 3 {
                    0 if !seen.is_empty() => seen[rng.below(seen.len())],
                    1 if !edges.is_empty() => edges[rng.below(edges.len())],
                    _ => (rng.below(n), rng.below(n)),
                };
                check_pair(&g, &a, &out, (j, k), LABEL_SAMPLES, &mut rng, &mut t);
            }
            fails.append(&mut t.failures);
            total.add(t);
        }
        if !fails.is_empty() {
            save_failure(&g, &fails.join("\n"));
            failing.push((g.src.len(), fails.join("\n")));
        }
    }
    eprintln!("n-D corpus outcomes:");
    for (k, v) in &outcomes {
        eprintln!("  {k}: {v}");
    }
    eprintln!(
        "n-D corpus: {} systems; {} sampled pairs; {} pairs checked independently \
         ({} borderline), {} label inputs ({} borderline), {} conic programs ({} unanswered); \
         {} failing systems; {:.1} s",
        (0..SYSTEMS).filter(|&i| select(i)).count(),
        total.samples,
        total.pairs,
        total.borderline,
        total.label_inputs,
        total.label_borderline,
        SOLVES.load(std::sync::atomic::Ordering::Relaxed),
        SOLVER_FAILURES.load(std::sync::atomic::Ordering::Relaxed),
        failing.len(),
        t0.elapsed().as_secs_f64()
    );
    failing.sort();
    for (_, f) in failing.iter().take(10) {
        eprintln!(
            "FAIL {}",
            f.lines().take(3).collect::<Vec<_>>().join("\n     ")
        );
    }
    assert!(failing.is_empty(), "{} failing systems", failing.len());
    if !minimums {
        return;
    }
    assert!(
        total.samples >= MIN_SAMPLES,
        "only {} sampled pairs",
        total.samples
    );
    assert!(
        total.pairs >= MIN_PAIRS,
        "only {} independently checked pairs",
        total.pairs
    );
}

/// Issue 21's 4-D, 2-input system (`tests/nd/r21_missing_pairs.pwa`): at order 2 its
/// abstraction lacked the five transitions into the cell named `…/a69kx`, from five
/// overlapping cells (lifted radius 0.0143, far above any tolerance): a chain of clips of a
/// pre-set met a degenerate vertex, crossing points closer than the tight tolerance hid
/// edges, and the meet came out empty. Every pair into that cell and into the first
/// [`R21_TARGETS`] cells is checked against the independent per-pair SOCP.
#[test]
fn issue_21_missing_pairs_regression() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/nd/r21_missing_pairs.pwa"
    );
    let src = std::fs::read_to_string(path).expect("the file exists");
    let prog = pwac::lower::compile_str("r21", &src).expect("compiles");
    let sys = &prog.systems[0];
    let g = GenSystem::from_system(sys, &src).expect("a box system");
    let a = build_with(sys, &options(sys, 2), BackendChoice::Auto).expect("builds");
    let out = outgoing(&a);
    let n = a.cells.len();
    let hit = a
        .cells
        .iter()
        .position(|c| c.name.ends_with("/swkywv48q7"))
        .expect("the target cell of the issue");
    let mut t = Tally::default();
    let mut rng = Rng::new(21);
    for k in (0..R21_TARGETS).chain([hit]) {
        for j in 0..n {
            check_pair(&g, &a, &out, (j, k), 0, &mut rng, &mut t);
        }
    }
    eprintln!(
        "issue 21 system: {n} cells, {} transitions; {} pairs checked ({} borderline)",
        a.transitions.len(),
        t.pairs,
        t.borderline
    );
    assert!(t.failures.is_empty(), "{}", t.failures.join("\n"));
    assert!(t.pairs > n * R21_TARGETS / 2, "too few decided pairs");
}

/// Targets (besides the issue's) whose every incoming pair the regression test checks.
const R21_TARGETS: usize = 6;

/// Undisturbed systems of the axis form (`corpus_support::gen_axis`), whose box cells take
/// the engine's interval path (`abstraction::axis`) for pre-sets and labels: every pair of
/// cells at order 1 (one in [`AXIS_PAIR_STRIDE`]) against the independent per-pair SOCP,
/// labels by sampled inputs.
#[test]
fn axis_form_systems_agree_with_the_independent_check_on_every_pair() {
    let mut t = Tally::default();
    let mut rng = Rng::new(0xA815);
    let mut systems = 0;
    for i in (0..12u64).filter(|i| i % 4 < 2) {
        let src = gen_axis(i);
        let prog = pwac::lower::compile_str(&format!("ax{i}"), &src).expect("compiles");
        let sys = &prog.systems[0];
        let g = GenSystem::from_system(sys, &src).expect("a box system");
        let a = build_with(sys, &options(sys, 1), BackendChoice::Auto).expect("builds");
        assert!(
            a.cells.iter().all(|c| c.poly.axis_box().is_some()),
            "ax{i}: every cell is a box, so the interval path runs"
        );
        let out = outgoing(&a);
        // One pair in AXIS_PAIR_STRIDE, spread over sources and targets (every pair takes
        // too long for CI: an SOCP each).
        for j in 0..a.cells.len() {
            for k in (0..a.cells.len()).filter(|k| (j + 3 * k) % AXIS_PAIR_STRIDE == 0) {
                check_pair(&g, &a, &out, (j, k), 4, &mut rng, &mut t);
            }
        }
        systems += 1;
    }
    eprintln!(
        "{systems} axis-form systems: {} pairs decided ({} borderline), {} label inputs",
        t.pairs, t.borderline, t.label_inputs
    );
    assert!(
        t.failures.is_empty(),
        "{}",
        t.failures[..t.failures.len().min(5)].join("\n")
    );
    assert!(
        systems >= 6 && t.pairs >= 400,
        "{systems} systems, {} pairs",
        t.pairs
    );
}

/// Pairs of the axis-form check: one in this many.
const AXIS_PAIR_STRIDE: usize = 5;
