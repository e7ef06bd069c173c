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
//!   (borderline pairs are counted apart), with each edge's input set at [`INPUT_SAMPLES`] random
//!   inputs.
//!
//! Exhaustively (issue 21): every pair, present and absent, of the order-2 abstractions of
//! 27 small systems (n = 3..5, m = 1..3) and of the issue's r21 system against the same
//! independent computation, with two sufficient certificates of the test's own (the image of
//! a source's box apart from the target; a constant-input witness inside it) deciding most
//! pairs without an SOCP.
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
use pwac::abstraction::{build_with, BackendChoice, BuildOptions, OrderTarget};
use pwac::model::System;
use pwac::settings::{DEFAULT_MAX_STATES, DEFAULT_MAX_TRANSITIONS};
use std::collections::BTreeMap;

/// Systems in the corpus (40 per dimension 3..6).
const SYSTEMS: usize = 160;
/// Sampled `(x, u)` pairs per system and order built.
const SAMPLES: usize = 500;
/// Pairs checked independently per system and order built.
const PAIRS: usize = 60;
/// Random inputs checked per edge input set.
const INPUT_SAMPLES: usize = 1;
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

/// `cnd_123` (n = 6, m = 2): an input set by support LPs lost a facet (two nearly equal LP points
/// gave an edge an arbitrary normal) and grew far outside U; the full corpus found it. The
/// projection now returns the hull of its support points once every facet of that hull is
/// confirmed by a support LP, so no facet is re-derived from rows.
#[test]
fn corpus_nd_support_input_set_regression() {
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
                check_pair(&g, &a, &out, (j, k), INPUT_SAMPLES, &mut rng, &mut t);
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
         ({} borderline), {} inputs checked ({} borderline), {} conic programs ({} unanswered); \
         {} failing systems; {:.1} s",
        (0..SYSTEMS).filter(|&i| select(i)).count(),
        total.samples,
        total.pairs,
        total.borderline,
        total.inputs_checked,
        total.inputs_borderline,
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
/// edges, and the meet came out empty. On every run: every pair into that cell (now
/// `…/swkywv48q7`) and every pair from each of the first [`R21_SOURCES`] cells, present and
/// absent ([`every_pair`]).
#[test]
fn issue_21_missing_pairs_regression() {
    r21_pairs(false);
}

/// Every one of the 94,864 pairs of the issue 21 system's order-2 cells (about 150 s on two
/// cores, too long for every CI run): `cargo test --release --test it
/// geometry_corpus_nd::issue_21_every -- --ignored`.
#[test]
#[ignore = "every order-2 pair of the issue 21 system takes about 150 s; run it with --ignored"]
fn issue_21_every_order_2_pair() {
    r21_pairs(true);
}

/// Sources of [`issue_21_missing_pairs_regression`] whose every pair is checked.
const R21_SOURCES: usize = 8;

fn r21_pairs(all: bool) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/nd/r21_missing_pairs.pwa"
    );
    let src = std::fs::read_to_string(path).expect("the file exists");
    let prog = pwac::lower::compile_str("r21", &src).expect("compiles");
    let sys = &prog.systems[0];
    let g = GenSystem::from_system(sys, &src).expect("a box system");
    let t0 = std::time::Instant::now();
    let a = build_with(sys, &options(sys, 2), BackendChoice::Auto).expect("builds");
    let hit = a
        .cells
        .iter()
        .position(|c| c.name.ends_with("/swkywv48q7"))
        .expect("the target cell of the issue");
    let c = every_pair(&g, &a, &|j, k| all || k == hit || j < R21_SOURCES);
    eprintln!(
        "issue 21 system: {} cells, {} transitions; {c}; {:.1} s",
        a.cells.len(),
        a.transitions.len(),
        t0.elapsed().as_secs_f64()
    );
    c.assert_agrees();
    let n = a.cells.len();
    let want = if all {
        n * n
    } else {
        n * R21_SOURCES + n - R21_SOURCES
    };
    assert_eq!(c.pairs, want);
    // The five transitions the issue found missing are among them, present.
    let into_hit = a.transitions.iter().filter(|t| t.to == hit).count();
    assert!(
        into_hit >= 5,
        "{into_hit} transitions into the issue's target"
    );
}

/// The counts of [`every_pair`].
#[derive(Debug, Default)]
struct PairCounts {
    /// Pairs of cells checked (all of them).
    pairs: usize,
    /// Checked pairs with a transition in the abstraction.
    present: usize,
    /// Checked pairs without one.
    absent: usize,
    /// Pairs the independent computation calls borderline (counted apart, in neither).
    borderline: usize,
    /// Absent pairs decided by the image of the source's box alone, without an SOCP.
    apart: usize,
    /// Present pairs decided by a constant-input witness alone, without an SOCP.
    witnessed: usize,
    /// Disagreements, one line each.
    failures: Vec<String>,
}

impl PairCounts {
    fn add(&mut self, o: PairCounts) {
        self.pairs += o.pairs;
        self.present += o.present;
        self.absent += o.absent;
        self.borderline += o.borderline;
        self.apart += o.apart;
        self.witnessed += o.witnessed;
        self.failures.extend(o.failures);
    }

    fn assert_agrees(&self) {
        assert!(
            self.failures.is_empty(),
            "{} disagreements:\n{}",
            self.failures.len(),
            self.failures[..self.failures.len().min(5)].join("\n")
        );
    }
}

impl std::fmt::Display for PairCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} pairs checked: {} present ({} by a witness alone), {} absent ({} by the image's \
             box alone), {} borderline; {} missing or spurious",
            self.pairs,
            self.present,
            self.witnessed,
            self.absent,
            self.apart,
            self.borderline,
            self.failures.len()
        )
    }
}

/// The bounding box of `{x : rows}` and a Chebyshev centre by the checker's own LPs
/// (clarabel, nothing from `pwac::polytope`).
fn checker_box(n: usize, rows: &[Row]) -> Option<CellBox> {
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        for (sgn, out) in [(1.0, &mut lo), (-1.0, &mut hi)] {
            let mut q = vec![0.0; n];
            q[i] = sgn;
            match solve_conic(n, &q, rows, &[]) {
                Conic::Optimal(v) => out[i] = v[i],
                _ => return None,
            }
        }
    }
    let (centre, _) = cheb_ball(rows)?;
    Some(CellBox { lo, hi, centre })
}

/// A cell's box and Chebyshev centre, as the checker computes them ([`checker_box`]).
struct CellBox {
    lo: Vec<f64>,
    hi: Vec<f64>,
    centre: Vec<f64>,
}

fn l2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The corners of the box `[lo, hi]`.
fn corners(lo: &[f64], hi: &[f64]) -> Vec<Vec<f64>> {
    (0..1usize << lo.len())
        .map(|bits| {
            (0..lo.len())
                .map(|i| if bits >> i & 1 == 1 { hi[i] } else { lo[i] })
                .collect()
        })
        .collect()
}

/// A certificate that the pair cannot be an edge: the image of the source's box over U's
/// box (a polytope containing the source's image, given by the images of the corners) lies
/// clearly (by `gap`) outside one row of the target. The per-pair SOCP is then infeasible.
fn apart(images: &[Vec<f64>], to: &[Row], gap: f64) -> bool {
    to.iter().any(|(h, g)| {
        let over = g + gap * l2(h);
        images
            .iter()
            .all(|p| h.iter().zip(p).map(|(a, b)| a * b).sum::<f64>() > over)
    })
}

/// A certificate that the pair must be an edge: a feasible point of the per-pair SOCP
/// (`corpus_support::pair_radius`) with a constant input (`W = 0`): a centre `c` of the
/// source and an input `u0 ∈ U` with the ball `B(c, r)` in the source and mapped into the
/// target shrunk by `shrink` (as `verdict` shrinks it), `r` returned. Candidates: the source's
/// Chebyshev centre and the midpoints towards its box corners, each with the input of least
/// squares towards the target's centre, clipped to U.
fn witness(
    g: &GenSystem,
    (md, pinv): (&GenMode, &Option<nalgebra::DMatrix<f64>>),
    from: (&CellBox, &[Row]),
    to: (&CellBox, &[Row]),
    shrink: f64,
) -> f64 {
    let (n, m) = (g.n, g.m);
    let mut xs = vec![from.0.centre.clone()];
    for p in corners(&from.0.lo, &from.0.hi) {
        xs.push(
            from.0
                .centre
                .iter()
                .zip(&p)
                .map(|(c, q)| 0.5 * (c + q))
                .collect(),
        );
    }
    let mut best = f64::NEG_INFINITY;
    for x in xs {
        let free = md.step(&x, &vec![0.0; m]);
        let u: Vec<f64> = match &pinv {
            Some(pi) if m > 0 => {
                let want = nalgebra::DVector::from_fn(n, |i, _| to.0.centre[i] - free[i]);
                let u = pi * want;
                (0..m).map(|l| u[l].clamp(g.u_lo[l], g.u_hi[l])).collect()
            }
            _ => vec![0.0; m],
        };
        let y = md.step(&x, &u);
        let mut r = f64::INFINITY;
        for (a, b) in from.1 {
            r = r.min((b - a.iter().zip(&x).map(|(p, q)| p * q).sum::<f64>()) / l2(a));
        }
        for (h, gk) in to.1 {
            let slack = gk - shrink * l2(h) - h.iter().zip(&y).map(|(p, q)| p * q).sum::<f64>();
            let ha: Vec<f64> = (0..n)
                .map(|j| (0..n).map(|i| h[i] * md.a[i][j]).sum())
                .collect();
            let w = l2(&ha);
            if slack < 0.0 {
                r = f64::NEG_INFINITY;
            } else if w > 0.0 {
                r = r.min(slack / w);
            }
        }
        best = best.max(r);
    }
    best
}

/// Every pair `(j, k)` of cells of `a` that `select` keeps, present and absent, against the
/// independent per-pair computation. Three checks, all the test's own: a pair the image of the
/// source's box cannot bring into the target ([`apart`]) is absent; a pair with a constant-input
/// witness of a radius clearly above `verdict`'s threshold ([`witness`], twice `BORDER` × the
/// engine's threshold, in the target shrunk as `verdict` shrinks it) is present; every other pair
/// is decided by `corpus_support::check_pair` (`verdict`, an SOCP on clarabel). The first two are
/// sufficient conditions of `verdict`'s answers, so every pair gets the answer `verdict` gives.
fn every_pair(
    g: &GenSystem,
    a: &pwac::abstraction::Abstraction,
    select: &(dyn Fn(usize, usize) -> bool + Sync),
) -> PairCounts {
    use rayon::prelude::*;
    let n = a.cells.len();
    let rows: Vec<Vec<Row>> = a.cells.iter().map(|c| rows_of(&c.poly)).collect();
    let boxes: Vec<Option<CellBox>> = rows.par_iter().map(|r| checker_box(g.n, r)).collect();
    let out = outgoing(a);
    let (gap, shrink) = (BORDER * g.tol(), BORDER * g.tol());
    let u_corners = corners(&g.u_lo, &g.u_hi);
    let counts: Vec<PairCounts> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut c = PairCounts::default();
            let md = &g.modes[a.cells[j].mode];
            // B⁺, for the witnesses' inputs
            let pinv = nalgebra::DMatrix::from_fn(g.n, g.m, |i, l| md.b[i][l])
                .pseudo_inverse(1e-12)
                .ok();
            let images: Vec<Vec<f64>> = boxes[j]
                .as_ref()
                .map(|b| {
                    corners(&b.lo, &b.hi)
                        .iter()
                        .flat_map(|x| u_corners.iter().map(|u| md.step(x, u)))
                        .collect()
                })
                .unwrap_or_default();
            let hull = (!images.is_empty()).then(|| {
                let lo: Vec<f64> = (0..g.n)
                    .map(|i| images.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min))
                    .collect();
                let hi: Vec<f64> = (0..g.n)
                    .map(|i| images.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max))
                    .collect();
                (lo, hi)
            });
            let mut rng = Rng::new(j as u64);
            for k in (0..n).filter(|&k| select(j, k)) {
                c.pairs += 1;
                let edge = out[j].iter().any(|&i| a.transitions[i].to == k);
                let ctx = || format!("{} order {}: pair {j} -> {k}", g.name, a.order);
                // the image's box against the target's box, then against its rows
                let box_apart = match (&hull, &boxes[k]) {
                    (Some((lo, hi)), Some(b)) => {
                        (0..g.n).any(|i| hi[i] < b.lo[i] - gap || lo[i] > b.hi[i] + gap)
                    }
                    _ => false,
                };
                if box_apart || (!images.is_empty() && apart(&images, &rows[k], gap)) {
                    if edge {
                        c.failures.push(format!("{}: spurious transition (the image of the source's box misses the target)", ctx()));
                    }
                    c.absent += 1;
                    c.apart += 1;
                    continue;
                }
                if let (Some(bj), Some(bk)) = (&boxes[j], &boxes[k]) {
                    let r = witness(g, (md, &pinv), (bj, &rows[j]), (bk, &rows[k]), shrink);
                    if r > 2.0 * BORDER * g.tol() {
                        if !edge {
                            c.failures.push(format!("{}: missing transition (a constant-input witness of radius {r:e})", ctx()));
                        }
                        c.present += 1;
                        c.witnessed += 1;
                        continue;
                    }
                }
                let mut t = Tally::default();
                check_pair(g, a, &out, (j, k), 0, &mut rng, &mut t);
                if t.borderline > 0 {
                    c.borderline += 1;
                } else if edge {
                    c.present += 1;
                } else {
                    c.absent += 1;
                }
                c.failures.extend(t.failures);
            }
            c
        })
        .collect();
    let mut total = PairCounts::default();
    for c in counts {
        total.add(c);
    }
    total
}

/// Systems of [`exhaustive_order_2_pairs_agree_with_the_independent_check`].
const EXHAUSTIVE_SYSTEMS: usize = 27;
/// `max_states` of those systems: small enough that every pair of order 2 fits in CI's time.
const EXHAUSTIVE_MAX_STATES: usize = 90;

/// Issue 21: **every** pair (present and absent) of the order-2 abstractions of
/// [`EXHAUSTIVE_SYSTEMS`] random systems, 3 per (n, m) with n = 3..5 and m = 1..3 (the
/// corpus generator with `max_states` [`EXHAUSTIVE_MAX_STATES`]; the first seeds whose order 2
/// fits), against the independent per-pair SOCP: 0 missing, 0 spurious, borderline pairs
/// counted apart.
#[test]
fn exhaustive_order_2_pairs_agree_with_the_independent_check() {
    let t0 = std::time::Instant::now();
    let mut total = PairCounts::default();
    let (mut systems, mut skipped, mut transitions) = (0, 0, 0);
    let mut per_nm: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for seed in 0u64.. {
        if systems == EXHAUSTIVE_SYSTEMS || seed > 40 * EXHAUSTIVE_SYSTEMS as u64 {
            break;
        }
        let (n, m) = (3 + (seed % 3) as usize, 1 + (seed / 3 % 3) as usize);
        if per_nm.get(&(n, m)).copied().unwrap_or(0) == EXHAUSTIVE_SYSTEMS / 9 {
            continue;
        }
        let g = generate(
            &format!("cex_{seed}"),
            0x21E0_0000 + seed,
            Sizes {
                n,
                m,
                max_states: EXHAUSTIVE_MAX_STATES,
                max_transitions: 2_000,
            },
        );
        let prog = pwac::lower::compile_str(&g.name, &g.src)
            .unwrap_or_else(|_| panic!("{} compiles", g.name));
        let sys = &prog.systems[0];
        let a = match build_with(sys, &options(sys, 2), BackendChoice::Auto) {
            Ok(a) => a,
            Err(e)
                if code(&e).ends_with("too_many_states")
                    || code(&e).ends_with("too_many_transitions") =>
            {
                skipped += 1;
                continue;
            }
            Err(e) => panic!("{} order 2: {e} [{}]", g.name, code(&e)),
        };
        let c = every_pair(&g, &a, &|_, _| true);
        if !c.failures.is_empty() {
            save_failure(&g, &c.failures.join("\n"));
        }
        transitions += a.transitions.len();
        total.add(c);
        systems += 1;
        *per_nm.entry((n, m)).or_default() += 1;
    }
    eprintln!(
        "exhaustive order-2 corpus: {systems} systems ({per_nm:?} by (n, m); {skipped} seeds \
         past max_states {EXHAUSTIVE_MAX_STATES}), {transitions} transitions; {total}; {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    total.assert_agrees();
    assert_eq!(systems, EXHAUSTIVE_SYSTEMS, "{per_nm:?}");
    assert!(total.present > 0 && total.absent > total.apart);
}

/// Undisturbed systems of the axis form (`corpus_support::gen_axis`), whose box cells take
/// the engine's interval path (`abstraction::axis`) for pre-sets and input sets: every pair of
/// cells at order 1 (one in [`AXIS_PAIR_STRIDE`]) against the independent per-pair SOCP,
/// input sets by sampled inputs.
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
        "{systems} axis-form systems: {} pairs decided ({} borderline), {} inputs checked",
        t.pairs, t.borderline, t.inputs_checked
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
