//! The geometry fuzz corpus (issue 14) and its independent checker, shared by
//! `tests/geometry_corpus_2d.rs` and `tests/geometry_corpus_nd.rs`.
//!
//! **Generators.** [`gen_2d`] and [`gen_nd`] draw, from a seeded xorshift, a random PWA system
//! and emit it as `.pwa` source text (so the front end is exercised too), keeping the data
//! they wrote ([`GenSystem`]: X, U, the domains' rows, the dynamics) for the checker. The
//! modes partition X: X is cut by one or two hyperplanes (axis-aligned or slanted, possibly
//! through a corner of X) and every sign pattern that meets X in volume becomes a mode. The
//! domains carry the degenerate rows of issue 14: rows repeating a bound of X, written both
//! ways (`x1 >= 0`, `0 <= x1`), duplicated rows, scaled copies, looser parallel rows, full
//! chains over X's range; the dynamics are identity, zero, rank-1, flat-image (`[A B]` of
//! rank 1) or contractive, with `B` zero, with a zero row, or dense; regions are boxes,
//! unbounded half-spaces cut by X, slanted half-spaces and unions of those.
//!
//! **Checker.** Everything it decides comes from its own conic programs on clarabel (built
//! here, not through `pwac::polytope`) and its own sampling; the abstraction under test only
//! supplies the cells and transitions being checked:
//!
//! * [`pair_radius`]: the largest ball `B(c, r)` in `X^j` whose points all reach `X^k` under
//!   an *affine* input policy `u(x) = u0 + K (x - c)` with values in U (a second-order cone
//!   program in `(c, u0, W = rK, r)`). Its radius `r` bounds the Chebyshev radius `R` of
//!   `X^j ∩ Pre_i(X^k)` from both sides: `r <= R <= n r` (a regular simplex inscribed in the
//!   Chebyshev ball has inradius `R / n`, and interpolating the inputs of its vertices is an
//!   affine policy). With `K = 0` this is the constant-input LP of the issue, which is only a
//!   lower bound: a flat image (`rank [A B] < n`) that meets `X^k` in one corner needs the
//!   input to vary with `x` (see [`pair_radius`]).
//! * [`input_slack`]: for one input `u`, the largest common margin of `x ∈ X^j`,
//!   `A x + B u + f ∈ X^k` (an LP): `u` is in the input set when the margin is clearly positive
//!   and outside when clearly negative.
//! * [`cheb_radius`]: the Chebyshev radius of `domain ∩ X` (no mode may be lost).
//! * [`check_sampled`]: random `(x, u) ∈ X × U` must be simulated by the abstraction.
//!
//! Decisions within a factor [`BORDER`] of the engine's threshold (`FULLDIM_TOL` × scale) are
//! neither passes nor failures: they are counted as borderline and reported.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use pwac::abstraction::Abstraction;
use std::fmt::Write as _;

/// The engine's full-dimensionality threshold, relative to the system's scale.
pub const FULLDIM_TOL: f64 = pwac::polytope::FULLDIM_TOL;
/// A radius within this factor of the threshold (either way) is borderline.
pub const BORDER: f64 = 100.0;
/// Membership tolerance of sampled points in cells, input sets and exits (relative to scale).
pub const MEMBER_TOL: f64 = 1e-9;
/// Vertices of two sets closer than this (× scale, ∞-norm) are the same vertex.
pub const VERTEX_TOL: f64 = 1e-7;
/// An input set margin beyond this (× scale) decides membership of an input.
pub const LABEL_MARGIN: f64 = 1e-6;
/// Chebyshev radius (× scale) that a generated mode piece must exceed (generated partitions
/// have no slivers, so a lost mode is never a borderline question).
pub const PIECE_MIN_RADIUS: f64 = 1e-2;

/// A small xorshift generator (deterministic, no dependency).
#[derive(Debug, Clone)]
pub struct Rng(pub u64);

impl Rng {
    /// A generator from a seed (zero is mapped to a fixed non-zero state).
    pub fn new(seed: u64) -> Rng {
        let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        for _ in 0..4 {
            r.next_u64();
        }
        r
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    /// Uniform in `[0, 1)`.
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.f64() < p
    }
    /// One element of a slice.
    pub fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

/// A half-space `a · x <= b`.
pub type Row = (Vec<f64>, f64);

/// One generated mode: its domain's rows (as written, without X's rows) and its dynamics.
#[derive(Debug, Clone)]
pub struct GenMode {
    /// The mode's name.
    pub name: String,
    /// The rows of the domain as written.
    pub rows: Vec<Row>,
    /// `A` (n × n), row-major.
    pub a: Vec<Vec<f64>>,
    /// `B` (n × m), row-major.
    pub b: Vec<Vec<f64>>,
    /// `f`.
    pub f: Vec<f64>,
}

impl GenMode {
    /// `A x + B u + f`.
    pub fn step(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        (0..x.len())
            .map(|r| {
                self.f[r]
                    + self.a[r].iter().zip(x).map(|(a, v)| a * v).sum::<f64>()
                    + self.b[r].iter().zip(u).map(|(b, v)| b * v).sum::<f64>()
            })
            .collect()
    }
}

/// A generated system: the source text and the data it was written from.
#[derive(Debug, Clone)]
pub struct GenSystem {
    /// The system's name.
    pub name: String,
    /// State dimension.
    pub n: usize,
    /// Input dimension.
    pub m: usize,
    /// X's box.
    pub x_lo: Vec<f64>,
    /// X's box.
    pub x_hi: Vec<f64>,
    /// U's box.
    pub u_lo: Vec<f64>,
    /// U's box.
    pub u_hi: Vec<f64>,
    /// The modes in declaration order.
    pub modes: Vec<GenMode>,
    /// The `.pwa` source.
    pub src: String,
    /// The degenerate features drawn (for reports).
    pub features: Vec<String>,
}

impl GenSystem {
    /// The rows of X.
    pub fn x_rows(&self) -> Vec<Row> {
        box_rows(&self.x_lo, &self.x_hi)
    }
    /// The rows of U.
    pub fn u_rows(&self) -> Vec<Row> {
        box_rows(&self.u_lo, &self.u_hi)
    }
    /// The scale of the engine's tolerances: the largest absolute coordinate of X (at least 1).
    pub fn scale(&self) -> f64 {
        self.x_lo
            .iter()
            .chain(&self.x_hi)
            .fold(1.0f64, |s, v| s.max(v.abs()))
    }
    /// The full-dimensionality threshold of the engine on this system.
    pub fn tol(&self) -> f64 {
        FULLDIM_TOL * self.scale()
    }
    /// A domain with X's rows (what the front end builds).
    pub fn domain_in_x(&self, mode: usize) -> Vec<Row> {
        let mut r = self.modes[mode].rows.clone();
        r.extend(self.x_rows());
        r
    }
}

impl GenSystem {
    /// The checker's data read back from a compiled system whose X and U are boxes (for
    /// checking a hand-written or hand-minimised file; the corpus itself keeps the
    /// generator's data). `None` when X or U is not a box given by its bounds.
    pub fn from_system(sys: &pwac::model::System, src: &str) -> Option<GenSystem> {
        let bounds = |p: &pwac::polytope::Polytope| -> Option<(Vec<f64>, Vec<f64>)> {
            let d = p.dim();
            let (mut lo, mut hi) = (vec![f64::NEG_INFINITY; d], vec![f64::INFINITY; d]);
            for (a, b) in rows_of(p) {
                let nz: Vec<usize> = (0..d).filter(|&i| a[i] != 0.0).collect();
                if nz.len() != 1 {
                    return None;
                }
                let i = nz[0];
                if a[i] > 0.0 {
                    hi[i] = hi[i].min(b / a[i]);
                } else {
                    lo[i] = lo[i].max(b / a[i]);
                }
            }
            lo.iter()
                .chain(&hi)
                .all(|v| v.is_finite())
                .then_some((lo, hi))
        };
        let (x_lo, x_hi) = bounds(&sys.x)?;
        let (u_lo, u_hi) = if sys.u.dim() == 0 {
            (vec![], vec![])
        } else {
            bounds(&sys.u)?
        };
        let (n, m) = (x_lo.len(), u_lo.len());
        let modes = sys
            .modes
            .iter()
            .map(|md| GenMode {
                name: md.name.clone(),
                rows: rows_of(&md.domain),
                a: (0..n)
                    .map(|i| (0..n).map(|j| md.map.a[(i, j)]).collect())
                    .collect(),
                b: (0..n)
                    .map(|i| (0..m).map(|j| md.map.b[(i, j)]).collect())
                    .collect(),
                f: (0..n).map(|i| md.map.f[i]).collect(),
            })
            .collect();
        Some(GenSystem {
            name: sys.name.clone(),
            n,
            m,
            x_lo,
            x_hi,
            u_lo,
            u_hi,
            modes,
            src: src.to_string(),
            features: vec![],
        })
    }
}

/// The rows of a box, `x_i <= hi_i`, `-x_i <= -lo_i`.
pub fn box_rows(lo: &[f64], hi: &[f64]) -> Vec<Row> {
    let n = lo.len();
    let mut out = Vec::new();
    for i in 0..n {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        out.push((e.clone(), hi[i]));
        out.push((e.iter().map(|v| -v).collect(), -lo[i]));
    }
    out
}

/// The rows of a polytope of pwac (the abstraction's output under test).
pub fn rows_of(p: &pwac::polytope::Polytope) -> Vec<Row> {
    (0..p.n_rows())
        .map(|r| ((0..p.dim()).map(|c| p.a()[(r, c)]).collect(), p.b()[r]))
        .collect()
}

/// `a · x <= b + tol` for every row.
pub fn contains(rows: &[Row], x: &[f64], tol: f64) -> bool {
    rows.iter()
        .all(|(a, b)| a.iter().zip(x).map(|(a, v)| a * v).sum::<f64>() <= b + tol)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

// ---------------------------------------------------------------------------------------
// Source text
// ---------------------------------------------------------------------------------------

/// A number as the front end reads it back exactly (Rust's shortest round-trip form).
fn num(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v}")
}

/// `a · x` written as a sum of terms (`0.5 x1 - x2`).
fn affine(a: &[f64], var: &str) -> String {
    let mut s = String::new();
    for (i, &c) in a.iter().enumerate() {
        if c == 0.0 {
            continue;
        }
        let mag = c.abs();
        let coef = if mag == 1.0 {
            String::new()
        } else {
            format!("{} ", num(mag))
        };
        if s.is_empty() {
            if c < 0.0 {
                s.push('-');
            }
        } else {
            s.push_str(if c < 0.0 { " - " } else { " + " });
        }
        let _ = write!(s, "{coef}{var}{}", i + 1);
    }
    if s.is_empty() {
        s.push('0');
    }
    s
}

/// One row in one of the equivalent ways of writing it.
fn write_row(rng: &mut Rng, (a, b): &Row) -> String {
    let neg: Vec<f64> = a.iter().map(|v| -v).collect();
    match rng.below(4) {
        0 => format!("{} <= {}", affine(a, "x"), num(*b)),
        1 => format!("{} >= {}", num(*b), affine(a, "x")),
        2 => format!("{} >= {}", affine(&neg, "x"), num(-b)),
        _ => format!("{} <= {}", num(-b), affine(&neg, "x")),
    }
}

/// A matrix in MATLAB form.
fn matrix(rows: &[Vec<f64>]) -> String {
    let r: Vec<String> = rows
        .iter()
        .map(|row| row.iter().map(|v| num(*v)).collect::<Vec<_>>().join(" "))
        .collect();
    format!("[{}]", r.join("; "))
}

fn is_zero(m: &[Vec<f64>]) -> bool {
    m.iter().all(|r| r.iter().all(|v| *v == 0.0))
}

fn is_identity(m: &[Vec<f64>]) -> bool {
    m.iter().enumerate().all(|(i, r)| {
        r.iter()
            .enumerate()
            .all(|(j, v)| *v == if i == j { 1.0 } else { 0.0 })
    })
}

/// The dynamics, in vector or per-variable form.
fn write_dynamics(rng: &mut Rng, md: &GenMode) -> String {
    let n = md.a.len();
    if rng.chance(0.25) {
        // one equation per state variable
        let mut s = String::new();
        for r in 0..n {
            let mut terms = Vec::new();
            let ax = affine(&md.a[r], "x");
            if ax != "0" {
                terms.push(ax);
            }
            let bu = affine(&md.b[r], "u");
            if bu != "0" {
                terms.push(bu);
            }
            if md.f[r] != 0.0 || terms.is_empty() {
                terms.push(num(md.f[r]));
            }
            let _ = write!(s, "x{}' = {}; ", r + 1, terms.join(" + "));
        }
        return s.replace("+ -", "- ");
    }
    let mut terms = Vec::new();
    if is_identity(&md.a) {
        terms.push("x".to_string());
    } else if !is_zero(&md.a) {
        terms.push(format!("{} x", matrix(&md.a)));
    }
    if !md.b.is_empty() && !md.b[0].is_empty() && !is_zero(&md.b) {
        terms.push(format!("{} u", matrix(&md.b)));
    }
    if md.f.iter().any(|v| *v != 0.0) || terms.is_empty() {
        let col: Vec<Vec<f64>> = md.f.iter().map(|v| vec![*v]).collect();
        terms.push(matrix(&col));
    }
    format!("x' = {};", terms.join(" + "))
}

// ---------------------------------------------------------------------------------------
// Generators
// ---------------------------------------------------------------------------------------

/// Rounds to a multiple of `q` (keeps the written numbers short).
fn round_to(v: f64, q: f64) -> f64 {
    let r = (v / q).round() * q;
    // shortest decimal form of the rounded value
    format!("{r:.6}").parse().unwrap_or(r)
}

/// Size parameters of a generated system.
#[derive(Debug, Clone, Copy)]
pub struct Sizes {
    /// State dimension.
    pub n: usize,
    /// Input dimension.
    pub m: usize,
    /// `max_states` written in the file.
    pub max_states: usize,
    /// `max_transitions` written in the file.
    pub max_transitions: usize,
}

/// A cut `a · x = c` of X.
fn random_cut(rng: &mut Rng, lo: &[f64], hi: &[f64], feats: &mut Vec<String>) -> Row {
    let n = lo.len();
    let through = |rng: &mut Rng, feats: &mut Vec<String>| -> Vec<f64> {
        if rng.chance(0.3) {
            feats.push("cut-through-corner".into());
            (0..n)
                .map(|i| if rng.chance(0.5) { lo[i] } else { hi[i] })
                .collect()
        } else {
            (0..n)
                .map(|i| lo[i] + (hi[i] - lo[i]) * rng.pick(&[0.25, 0.5, 0.75]))
                .collect()
        }
    };
    if rng.chance(0.5) {
        feats.push("axis-cut".into());
        let i = rng.below(n);
        let mut a = vec![0.0; n];
        a[i] = 1.0;
        let c = lo[i] + (hi[i] - lo[i]) * rng.pick(&[0.25, 0.5, 0.75]);
        (a, c)
    } else {
        feats.push("slanted-cut".into());
        let mut a = vec![0.0; n];
        // two or more non-zero coefficients
        let k = 2 + rng.below(n - 1);
        for _ in 0..k {
            a[rng.below(n)] = rng.pick(&[-2.0, -1.0, -0.5, 0.5, 1.0, 2.0, 3.0]);
        }
        if a.iter().filter(|v| **v != 0.0).count() < 2 {
            a[0] = 1.0;
            a[n - 1] = -1.0;
        }
        let p = through(rng, feats);
        let c = a.iter().zip(&p).map(|(a, p)| a * p).sum::<f64>();
        (a, round_to(c, 1e-6))
    }
}

fn flip((a, b): &Row) -> Row {
    (a.iter().map(|v| -v).collect(), -b)
}

/// Mode pieces from one or two cuts: every sign pattern that meets X clearly in volume.
fn partition(rng: &mut Rng, lo: &[f64], hi: &[f64], all_feats: &mut Vec<String>) -> Vec<Vec<Row>> {
    let x = box_rows(lo, hi);
    let scale = lo.iter().chain(hi).fold(1.0f64, |s, v| s.max(v.abs()));
    let ok = |rows: &[Row]| {
        let mut all = rows.to_vec();
        all.extend(x.iter().cloned());
        cheb_radius(&all).is_some_and(|r| r > PIECE_MIN_RADIUS * scale)
    };
    for _ in 0..50 {
        let mut fs = Vec::new();
        let feats = &mut fs;
        let c1 = random_cut(rng, lo, hi, feats);
        let mut pieces: Vec<Vec<Row>> = vec![vec![c1.clone()], vec![flip(&c1)]];
        if rng.chance(0.5) {
            let c2 = random_cut(rng, lo, hi, feats);
            if rng.chance(0.5) {
                // nested: the second cut splits one side only
                let side = pieces.pop().expect("two pieces");
                for s in [c2.clone(), flip(&c2)] {
                    let mut p = side.clone();
                    p.push(s);
                    pieces.push(p);
                }
            } else {
                let mut next = Vec::new();
                for p in pieces {
                    for s in [c2.clone(), flip(&c2)] {
                        let mut q = p.clone();
                        q.push(s);
                        next.push(q);
                    }
                }
                pieces = next;
            }
        }
        // Only pieces that meet X clearly in volume; the others meet it in a face at most
        // (no sliver: every cut splits X clearly or misses it).
        let mut kept = Vec::new();
        let mut sliver = false;
        for p in pieces {
            let mut all = p.clone();
            all.extend(x.iter().cloned());
            match cheb_radius(&all) {
                Some(r) if r > PIECE_MIN_RADIUS * scale => kept.push(p),
                Some(r) if r > 1e-12 * scale => sliver = true,
                _ => {}
            }
        }
        if kept.len() >= 2 && !sliver && kept.iter().all(|p| ok(p)) {
            all_feats.extend(fs);
            return kept;
        }
    }
    all_feats.push("one-mode".into());
    vec![vec![]]
}

/// The degenerate rows of issue 14 added to a domain (then the rows are shuffled).
fn degenerate(rng: &mut Rng, rows: &mut Vec<Row>, lo: &[f64], hi: &[f64], f: &mut Vec<String>) {
    let n = lo.len();
    let orig = rows.clone();
    if rng.chance(0.5) {
        // a bound of X, repeated
        f.push("x-bound-row".into());
        let i = rng.below(n);
        let mut e = vec![0.0; n];
        if rng.chance(0.5) {
            e[i] = 1.0;
            rows.push((e, hi[i]));
        } else {
            e[i] = -1.0;
            rows.push((e, -lo[i]));
        }
    }
    if rng.chance(0.15) {
        f.push("x-box-chain".into());
        rows.extend(box_rows(lo, hi));
    }
    if !orig.is_empty() && rng.chance(0.25) {
        f.push("duplicate-row".into());
        rows.push(orig[rng.below(orig.len())].clone());
    }
    if !orig.is_empty() && rng.chance(0.2) {
        f.push("scaled-row".into());
        let (a, b) = &orig[rng.below(orig.len())];
        let k = rng.pick(&[2.0, 0.5, 4.0]);
        rows.push((a.iter().map(|v| v * k).collect(), b * k));
    }
    if !orig.is_empty() && rng.chance(0.2) {
        f.push("parallel-row".into());
        let (a, b) = &orig[rng.below(orig.len())];
        rows.push((a.clone(), b + rng.pick(&[0.5, 1.0, 100.0])));
    }
    // shuffle (the bug depends on which row comes first)
    for i in (1..rows.len()).rev() {
        let j = rng.below(i + 1);
        rows.swap(i, j);
    }
}

/// The dynamics of one mode.
fn dynamics(
    rng: &mut Rng,
    n: usize,
    m: usize,
    lo: &[f64],
    hi: &[f64],
    u_hi: f64,
    f: &mut Vec<String>,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let mid: Vec<f64> = lo.iter().zip(hi).map(|(l, h)| 0.5 * (l + h)).collect();
    let width = lo
        .iter()
        .zip(hi)
        .map(|(l, h)| h - l)
        .fold(f64::INFINITY, f64::min);
    let small = |rng: &mut Rng| round_to(rng.range(-0.4, 0.4), 0.05);
    let vec_of = |rng: &mut Rng, k: usize| -> Vec<f64> {
        (0..k)
            .map(|_| rng.pick(&[-1.0, -0.5, 0.5, 1.0, 0.25]))
            .collect()
    };
    let kind = rng.below(5);
    let mut a = vec![vec![0.0; n]; n];
    let mut flat_dir: Option<Vec<f64>> = None;
    match kind {
        0 => {
            f.push("identity-A".into());
            for (i, r) in a.iter_mut().enumerate() {
                r[i] = 1.0;
            }
        }
        1 => f.push("zero-A".into()),
        2 | 3 => {
            let v = vec_of(rng, n);
            let w: Vec<f64> = vec_of(rng, n).iter().map(|x| x * 0.5 / n as f64).collect();
            for i in 0..n {
                for j in 0..n {
                    a[i][j] = round_to(v[i] * w[j], 1e-4);
                }
            }
            if kind == 3 {
                f.push("flat-image".into());
                flat_dir = Some(v);
            } else {
                f.push("rank1-A".into());
            }
        }
        _ => {
            f.push("contractive-A".into());
            for (i, r) in a.iter_mut().enumerate() {
                for (j, v) in r.iter_mut().enumerate() {
                    *v = if i == j {
                        rng.pick(&[0.5, 0.6, 0.8, -0.5])
                    } else {
                        round_to(rng.range(-0.3, 0.3) / n as f64, 0.05)
                    };
                }
            }
        }
    }
    // B: scaled so that B U moves by about a tenth of X's width
    let gain = round_to((0.05 * width / u_hi).max(0.05), 0.05);
    let mut b = vec![vec![0.0; m]; n];
    if m > 0 {
        match (&flat_dir, rng.below(4)) {
            (Some(v), _) => {
                // the image of (x, u) stays on the line through f along v
                if rng.chance(0.7) {
                    let g = vec_of(rng, m);
                    for i in 0..n {
                        for j in 0..m {
                            b[i][j] = round_to(v[i] * g[j] * gain, 1e-4);
                        }
                    }
                } else {
                    f.push("zero-B".into());
                }
            }
            (None, 0) => f.push("zero-B".into()),
            (None, 1) => {
                f.push("B-zero-row".into());
                for (i, r) in b.iter_mut().enumerate() {
                    for (j, v) in r.iter_mut().enumerate() {
                        *v = if i % m == j { gain } else { 0.0 };
                    }
                }
                let z = rng.below(n);
                b[z] = vec![0.0; m];
            }
            (None, _) => {
                for r in b.iter_mut() {
                    for v in r.iter_mut() {
                        *v = round_to(gain * rng.range(-1.0, 1.0), 0.05);
                    }
                }
            }
        }
    }
    // f: the image of X's centre near the centre of X (so images stay mostly inside X)
    let mut fv = Vec::with_capacity(n);
    for i in 0..n {
        let amid: f64 = (0..n).map(|j| a[i][j] * mid[j]).sum();
        fv.push(round_to(mid[i] - amid + small(rng) * width, 0.05));
    }
    if kind == 0 && rng.chance(0.5) {
        // identity dynamics: a small drift only
        for (i, v) in fv.iter_mut().enumerate() {
            *v = round_to(small(rng) * 0.5 * width, 0.05) + 0.0 * mid[i];
        }
    }
    (a, b, fv)
}

/// A region piece: a box inside X, an axis half-space (unbounded, cut by X) or a slanted one.
fn region_piece(rng: &mut Rng, lo: &[f64], hi: &[f64], f: &mut Vec<String>) -> Vec<Row> {
    let n = lo.len();
    let at = |rng: &mut Rng, i: usize| lo[i] + (hi[i] - lo[i]) * rng.pick(&[0.25, 0.5, 0.75]);
    match rng.below(3) {
        0 => {
            f.push("region-box".into());
            let mut rows = Vec::new();
            for i in 0..n.min(2) {
                let a = at(rng, i);
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                if rng.chance(0.5) {
                    rows.push((e.clone(), a));
                    rows.push((e.iter().map(|v| -v).collect(), -lo[i]));
                } else {
                    rows.push((e.iter().map(|v| -v).collect(), -a));
                    rows.push((e, hi[i]));
                }
            }
            rows
        }
        1 => {
            f.push("region-unbounded".into());
            let mut rows = Vec::new();
            for _ in 0..1 + rng.below(2) {
                let i = rng.below(n);
                let mut e = vec![0.0; n];
                e[i] = if rng.chance(0.5) { 1.0 } else { -1.0 };
                let c = at(rng, i) * e[i];
                rows.push((e, c));
            }
            rows
        }
        _ => {
            f.push("region-slanted".into());
            let (a, c) = random_cut(rng, lo, hi, &mut Vec::new());
            vec![(a, c)]
        }
    }
}

fn region_ok(piece: &[Row], lo: &[f64], hi: &[f64]) -> bool {
    let scale = lo.iter().chain(hi).fold(1.0f64, |s, v| s.max(v.abs()));
    let mut all = piece.to_vec();
    all.extend(box_rows(lo, hi));
    cheb_radius(&all).is_some_and(|r| r > PIECE_MIN_RADIUS * scale)
}

/// A random system of the given sizes, as source text and data.
pub fn generate(name: &str, seed: u64, sizes: Sizes) -> GenSystem {
    let mut rng = Rng::new(seed);
    let (n, m) = (sizes.n, sizes.m);
    let mut feats = Vec::new();
    let (x_lo, x_hi): (Vec<f64>, Vec<f64>) = if rng.chance(0.4) {
        (vec![-1.0; n], vec![1.0; n])
    } else {
        (0..n)
            .map(|_| {
                let l = rng.pick(&[0.0, 0.0, -1.0, -2.0, 1.0]);
                (l, l + rng.pick(&[1.0, 2.0, 4.0, 10.0]))
            })
            .unzip()
    };
    let u_hi_v = rng.pick(&[0.1, 0.25, 0.5, 1.0]);
    let u_lo: Vec<f64> = vec![-u_hi_v; m];
    let u_hi: Vec<f64> = vec![u_hi_v; m];
    let pieces = partition(&mut rng, &x_lo, &x_hi, &mut feats);
    let mut modes = Vec::new();
    for (i, p) in pieces.into_iter().enumerate() {
        let mut rows = p;
        degenerate(&mut rng, &mut rows, &x_lo, &x_hi, &mut feats);
        let (a, b, f) = dynamics(&mut rng, n, m, &x_lo, &x_hi, u_hi_v, &mut feats);
        modes.push(GenMode {
            name: format!("m{i}"),
            rows,
            a,
            b,
            f,
        });
    }
    let mut regions: Vec<(String, Vec<Vec<Row>>)> = Vec::new();
    for r in 0..usize::from(rng.chance(0.6)) + usize::from(rng.chance(0.2)) {
        let k = if rng.chance(0.3) {
            feats.push("region-union".into());
            2
        } else {
            1
        };
        let mut ps = Vec::new();
        for _ in 0..k {
            for _ in 0..20 {
                let p = region_piece(&mut rng, &x_lo, &x_hi, &mut feats);
                if region_ok(&p, &x_lo, &x_hi) {
                    ps.push(p);
                    break;
                }
            }
        }
        if !ps.is_empty() {
            regions.push((format!("r{r}"), ps));
        }
    }
    feats.sort();
    feats.dedup();
    // the source text
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// corpus system {name} (seed {seed}): {}",
        feats.join(", ")
    );
    let _ = writeln!(s, "system {name} {{");
    let st: Vec<String> = (0..n)
        .map(|i| format!("x{} in [{}, {}]", i + 1, num(x_lo[i]), num(x_hi[i])))
        .collect();
    let _ = writeln!(s, "    state {};", st.join(", "));
    if m > 0 {
        let inp: Vec<String> = (0..m)
            .map(|i| format!("u{} in [{}, {}]", i + 1, num(u_lo[i]), num(u_hi[i])))
            .collect();
        let _ = writeln!(s, "    input {};", inp.join(", "));
    }
    for (rn, ps) in &regions {
        let sets: Vec<String> = ps
            .iter()
            .map(|p| {
                let rs: Vec<String> = p.iter().map(|r| write_row(&mut rng, r)).collect();
                format!("{{ {} }}", rs.join(", "))
            })
            .collect();
        let _ = writeln!(s, "    region {rn} = {};", sets.join(" | "));
    }
    for md in &modes {
        let dom = if md.rows.is_empty() {
            // one mode on all of X: a domain that repeats X's first bound
            format!("{{ {} <= x1 }}", num(x_lo[0]))
        } else {
            let rs: Vec<String> = md.rows.iter().map(|r| write_row(&mut rng, r)).collect();
            format!("{{ {} }}", rs.join(", "))
        };
        let _ = writeln!(
            s,
            "    mode {} on {dom} {{ {} }}",
            md.name,
            write_dynamics(&mut rng, md)
        );
    }
    let _ = writeln!(s, "}}");
    let split = if rng.chance(0.3) {
        "split bisect;".to_string()
    } else {
        "split contract(lambda = 0.8, norm = euclid);".to_string()
    };
    let _ = writeln!(
        s,
        "abstraction for {name} {{ {split} max_states {}; max_transitions {}; }}",
        sizes.max_states, sizes.max_transitions
    );
    for md in modes.iter_mut() {
        if md.rows.is_empty() {
            let mut e = vec![0.0; n];
            e[0] = -1.0;
            md.rows.push((e, -x_lo[0]));
        }
    }
    GenSystem {
        name: name.to_string(),
        n,
        m,
        x_lo,
        x_hi,
        u_lo,
        u_hi,
        modes,
        src: s,
        features: feats,
    }
}

/// The `i`-th random axis-aligned system: X, U, W, the regions and the mode domains are
/// boxes, `A` is diagonal (a coefficient may be 0 or negative) and every input and
/// disturbance moves one state axis; so the cells of a bisecting split, the input sets and the
/// exits are boxes, and the grid classes take the interval-arithmetic path
/// (`synthesis::box_classes`) and the engine its interval path (`abstraction::axis`). `n` is
/// 3 or 4; systems `i` with `i % 4 >= 2` are disturbed, on their first one or two axes.
pub fn gen_axis(i: u64) -> String {
    let mut rng = Rng::new(0xA815_0000 + i);
    let n = 3 + (i % 2) as usize;
    let disturbed = i % 4 >= 2;
    // A disturbed system keeps `m + q <= 4`, so that its lifted construction stays cheap.
    let m = if disturbed {
        1 + rng.below(2)
    } else {
        1 + rng.below(n)
    };
    let q = 1 + (i / 4 % 2) as usize;
    let num = |x: f64| format!("{:.3}", x);
    let mut s = format!("system ax{i} {{\n    state ");
    let st: Vec<String> = (0..n)
        .map(|r| format!("x{} in [0, {}]", r + 1, num(rng.range(2.0, 4.0))))
        .collect();
    s += &st.join(", ");
    s += ";\n    input ";
    let inp: Vec<String> = (0..m)
        .map(|j| {
            format!(
                "u{} in [{}, {}]",
                j + 1,
                num(-rng.range(0.2, 0.6)),
                num(rng.range(0.2, 0.6))
            )
        })
        .collect();
    s += &inp.join(", ");
    s += ";\n";
    if disturbed {
        let w: Vec<String> = (0..q)
            .map(|r| format!("w{} in [-0.05, {}]", r + 1, num(rng.range(0.02, 0.08))))
            .collect();
        s += &format!("    disturbance {};\n", w.join(", "));
    }
    s += &format!(
        "    region goal = {{ {} <= x1 <= {}, 0 <= x2 <= 1 }};\n",
        num(rng.range(0.5, 1.0)),
        num(rng.range(1.5, 2.0))
    );
    s += &format!(
        "    region bad = {{ 0 <= x2 <= {}, 1 <= x3 }};\n",
        num(rng.range(0.3, 0.8))
    );
    let cut = num(rng.range(0.8, 1.6));
    for (k, dom) in [format!("x1 <= {cut}"), format!("x1 >= {cut}")]
        .iter()
        .enumerate()
    {
        let mut eqs = String::new();
        // Inputs and disturbances are dealt to the axes: input j moves axis `axis_of[j]`.
        let axis_of: Vec<usize> = (0..m).map(|j| (j + k) % n).collect();
        for r in 0..n {
            let a = match rng.below(6) {
                0 => 0.0,
                1 => -rng.range(0.3, 1.0),
                _ => rng.range(0.6, 1.1),
            };
            let mut terms = vec![format!("{} x{}", num(a), r + 1)];
            for (j, &ax) in axis_of.iter().enumerate() {
                if ax == r {
                    let b = rng.range(0.5, 1.5) * if rng.chance(0.3) { -1.0 } else { 1.0 };
                    terms.push(format!("{} u{}", num(b), j + 1));
                }
            }
            if disturbed && r < q {
                terms.push(format!("{} w{}", num(rng.range(0.5, 1.0)), r + 1));
            }
            terms.push(num(rng.range(-0.2, 0.4)));
            eqs += &format!("x{}' = {}; ", r + 1, terms.join(" + "));
        }
        s += &format!(
            "    mode m{k} on {{ {dom} }} {{ {} }}\n",
            eqs.replace("+ -", "- ")
        );
    }
    s += &format!("}}\nabstraction for ax{i} {{ split bisect; }}\n");
    s
}

/// The `i`-th 2-D corpus system (1 or 2 inputs).
pub fn gen_2d(i: usize) -> GenSystem {
    let m = 1 + i % 2;
    generate(
        &format!("c2d_{i}"),
        0x2D00_0000 + i as u64,
        Sizes {
            n: 2,
            m,
            max_states: 300,
            max_transitions: 1_000,
        },
    )
}

/// The `i`-th n-D corpus system (n = 3..6, m = 0..3).
pub fn gen_nd(i: usize) -> GenSystem {
    let n = 3 + i % 4;
    let m = (i / 4) % 4;
    generate(
        &format!("cnd_{i}"),
        0x4D00_0000 + i as u64,
        Sizes {
            n,
            m,
            max_states: 200,
            max_transitions: 2_000,
        },
    )
}

// ---------------------------------------------------------------------------------------
// Conic programs on clarabel (the checker's own; nothing from pwac::polytope)
// ---------------------------------------------------------------------------------------

/// The outcome of a conic program.
#[derive(Debug, Clone, PartialEq)]
pub enum Conic {
    /// Optimal point.
    Optimal(Vec<f64>),
    /// No feasible point.
    Infeasible,
    /// The solver gave no answer (reported by the tests as a checker failure).
    Failed(String),
}

/// `min q · v` s.t. `a · v <= b` for the linear rows, and for each cone block
/// `[(a0, b0), (a1, b1), …]`: `b0 - a0 · v >= ‖(b_i - a_i · v)_i‖₂`.
pub fn solve_conic(nv: usize, q: &[f64], lin: &[Row], socs: &[Vec<Row>]) -> Conic {
    SOLVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut all: Vec<&Row> = lin.iter().collect();
    let mut cones = vec![SupportedConeT::NonnegativeConeT(lin.len())];
    for s in socs {
        all.extend(s.iter());
        cones.push(SupportedConeT::SecondOrderConeT(s.len()));
    }
    let nrows = all.len();
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..nv {
        for (i, (a, _)) in all.iter().enumerate() {
            if a[j] != 0.0 {
                rowval.push(i);
                nzval.push(a[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let amat = CscMatrix::new(nrows, nv, colptr, rowval, nzval);
    let b: Vec<f64> = all.iter().map(|(_, b)| *b).collect();
    let p = CscMatrix::<f64>::zeros((nv, nv));
    let mut last = String::new();
    for attempt in 0..2 {
        let mut sb = DefaultSettingsBuilder::default();
        sb.verbose(false);
        if attempt == 1 {
            sb.max_iter(1000).equilibrate_enable(false);
        }
        let settings = sb.build().expect("settings");
        let mut solver = match DefaultSolver::new(&p, q, &amat, &b, &cones, settings) {
            Ok(s) => s,
            Err(e) => return Conic::Failed(format!("setup: {e:?}")),
        };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                return Conic::Optimal(solver.solution.x.clone())
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Conic::Infeasible
            }
            s => last = format!("{s:?}"),
        }
    }
    Conic::Failed(last)
}

/// Conic programs solved by the checker so far (reported by the tests).
pub static SOLVES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Checker programs the solver could not answer (counted as borderline, reported).
pub static SOLVER_FAILURES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// The Chebyshev radius of `{a · x <= b}` (`None` when empty), by one LP.
pub fn cheb_radius(rows: &[Row]) -> Option<f64> {
    cheb_ball(rows).map(|(_, r)| r)
}

/// The Chebyshev ball `(c, r)` of `{x : rows}` (the checker's own LP); `None` when empty.
pub fn cheb_ball(rows: &[Row]) -> Option<(Vec<f64>, f64)> {
    let n = rows.first().map_or(0, |r| r.0.len());
    // variables (c, r): a·c + r‖a‖ <= b, 0 <= r <= big
    let big = 1e6;
    let mut lin: Vec<Row> = rows
        .iter()
        .map(|(a, b)| {
            let mut v = a.clone();
            v.push(norm(a));
            (v, *b)
        })
        .collect();
    let mut e = vec![0.0; n + 1];
    e[n] = -1.0;
    lin.push((e.clone(), 0.0));
    e[n] = 1.0;
    lin.push((e, big));
    let mut q = vec![0.0; n + 1];
    q[n] = -1.0;
    match solve_conic(n + 1, &q, &lin, &[]) {
        Conic::Optimal(v) => Some((v[..n].to_vec(), v[n])),
        Conic::Infeasible => None,
        Conic::Failed(s) => panic!("checker LP failed: {s}"),
    }
}

/// The radius of the largest ball `B(c, r) ⊆ X^j` all of whose points reach `X^k` under
/// mode `md` with an affine input policy `u(x) = u0 + K (x - c) ∈ U` (module docs: the
/// Chebyshev radius `R` of `X^j ∩ Pre(X^k)` satisfies `r <= R <= n r`). `None` when no
/// point of `X^j` reaches `X^k` at all.
///
/// Why not a constant input: with `x' = (x1 + u, x1 + u)` (`[A B]` of rank 1) and
/// `X^k = {x'_1 <= 5, x'_2 >= 5}`, every `x` with `5 - x1 ∈ U` reaches the corner `(5, 5)`
/// of `X^k` with its own input `u = 5 - x1`: `Pre(X^k)` is full-dimensional, yet for each
/// fixed `u` only a line of `x` does.
pub fn pair_radius(
    g: &GenSystem,
    md: &GenMode,
    from: &[Row],
    to: &[Row],
) -> Result<Option<f64>, String> {
    let (n, m) = (g.n, g.m);
    // variables: c (n), u0 (m), W (m × n, W[l][i] at n + m + l n + i), r
    let nv = n + m + m * n + 1;
    let ir = nv - 1;
    let iw = |l: usize, i: usize| n + m + l * n + i;
    let mut lin: Vec<Row> = Vec::new();
    for (a, b) in from {
        let mut v = vec![0.0; nv];
        v[..n].copy_from_slice(a);
        v[ir] = norm(a);
        lin.push((v, *b));
    }
    let mut v = vec![0.0; nv];
    v[ir] = -1.0;
    lin.push((v, 0.0));
    let mut socs = Vec::new();
    // X^k rows: h·(A c + B u0 + f) + ‖r Aᵀh + Wᵀ Bᵀ h‖ <= g
    for (h, gk) in to {
        let ha: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| h[i] * md.a[i][j]).sum())
            .collect();
        let hb: Vec<f64> = (0..m)
            .map(|l| (0..n).map(|i| h[i] * md.b[i][l]).sum())
            .collect();
        let hf: f64 = (0..n).map(|i| h[i] * md.f[i]).sum();
        let mut head = vec![0.0; nv];
        head[..n].copy_from_slice(&ha);
        head[n..n + m].copy_from_slice(&hb);
        let mut block = vec![(head, gk - hf)];
        for i in 0..n {
            let mut v = vec![0.0; nv];
            v[ir] = -ha[i];
            for l in 0..m {
                v[iw(l, i)] = -hb[l];
            }
            block.push((v, 0.0));
        }
        socs.push(block);
    }
    // U (a box): ±u0_l + ‖W[l]‖ <= bound
    for l in 0..m {
        for (sgn, bound) in [(1.0, g.u_hi[l]), (-1.0, -g.u_lo[l])] {
            let mut head = vec![0.0; nv];
            head[n + l] = sgn;
            let mut block = vec![(head, bound)];
            for i in 0..n {
                let mut v = vec![0.0; nv];
                v[iw(l, i)] = -1.0;
                block.push((v, 0.0));
            }
            socs.push(block);
        }
    }
    let mut q = vec![0.0; nv];
    q[ir] = -1.0;
    match solve_conic(nv, &q, &lin, &socs) {
        Conic::Optimal(v) => Ok(Some(v[ir].max(0.0))),
        Conic::Infeasible => Ok(None),
        Conic::Failed(s) => Err(format!("checker SOCP failed on {}: {s}", g.name)),
    }
}

/// What the independent computation says about a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// `X^j ∩ Pre(X^k)` is clearly full-dimensional: the transition must exist.
    Edge,
    /// Clearly not full-dimensional: the transition must not exist.
    NoEdge,
    /// An edge whose image lies in a facet of `X^k` (see [`verdict`]): it must exist.
    FacetEdge,
    /// Within [`BORDER`] of the engine's threshold, or decided by a perturbation of the size
    /// of the engine's tolerance.
    Borderline,
}

/// `rows` with every right-hand side moved by `delta ‖a‖` (outwards for `delta > 0`).
pub fn moved(rows: &[Row], delta: f64) -> Vec<Row> {
    rows.iter()
        .map(|(a, b)| (a.clone(), b + delta * norm(a)))
        .collect()
}

/// The verdict on a pair from [`pair_radius`], robust to perturbations: an edge when the
/// radius stays clearly above the engine's threshold (× [`BORDER`]) with `X^k` shrunk by
/// [`BORDER`] × the threshold; no edge when the radius is clearly below it (÷ [`BORDER`],
/// and `R <= n r`) or no point of `X^j` reaches `X^k`; borderline otherwise. A flat image
/// lying in a facet of `X^k` (`h A = 0`, `h B = 0` and `h·f = g` for a row of `X^k`) has a large
/// radius that the smallest perturbation of the facet destroys; the row holds for every
/// `(x, u)` (to rounding), so it is dropped and the rest decides ([`constant_and_tight`]).
/// What remains undecided is borderline.
pub fn verdict(g: &GenSystem, md: &GenMode, from: &[Row], to: &[Row]) -> Verdict {
    let tol = g.tol();
    let failed = || {
        SOLVER_FAILURES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Verdict::Borderline
    };
    match pair_radius(g, md, from, to) {
        Err(_) => return failed(),
        Ok(None) => return Verdict::NoEdge,
        Ok(Some(r)) if (g.n as f64) * r < tol / BORDER => return Verdict::NoEdge,
        Ok(Some(r)) if r <= BORDER * tol => return Verdict::Borderline,
        Ok(Some(_)) => {}
    }
    match pair_radius(g, md, from, &moved(to, -BORDER * tol)) {
        Err(_) => return failed(),
        Ok(Some(r)) if r > BORDER * tol => return Verdict::Edge,
        Ok(_) => {}
    }
    // The image may lie in a facet of X^k: rows constant on the image and met with equality
    // (to rounding) hold for every (x, u) and do not restrict Pre(X^k); without them, shrink
    // the rest.
    let rest: Vec<Row> = to
        .iter()
        .filter(|r| !constant_and_tight(g, md, r))
        .cloned()
        .collect();
    if rest.len() == to.len() {
        return Verdict::Borderline;
    }
    match pair_radius(g, md, from, &moved(&rest, -BORDER * tol)) {
        Err(_) => failed(),
        Ok(Some(r)) if r > BORDER * tol => Verdict::FacetEdge,
        Ok(_) => Verdict::Borderline,
    }
}

/// Relative size below which a row's coefficients on the image vanish, and its slack counts
/// as zero (rounding of the data and of the cells' rows).
pub const FACET_TOL: f64 = 1e-9;

/// Is the row `h · x' <= g` of a target constant on the mode's image (`Aᵀh = 0`, `Bᵀh = 0`)
/// and met with equality by `h · f = g`, both to rounding?
pub fn constant_and_tight(g: &GenSystem, md: &GenMode, (h, gk): &Row) -> bool {
    let hn = norm(h);
    let amax =
        md.a.iter()
            .chain(&md.b)
            .flatten()
            .fold(1.0f64, |m, v| m.max(v.abs()));
    let ha = (0..g.n).map(|j| (0..g.n).map(|i| h[i] * md.a[i][j]).sum::<f64>().abs());
    let hb = (0..g.m).map(|l| (0..g.n).map(|i| h[i] * md.b[i][l]).sum::<f64>().abs());
    let flat = ha.chain(hb).all(|v| v <= FACET_TOL * hn * amax);
    let hf: f64 = (0..g.n).map(|i| h[i] * md.f[i]).sum();
    flat && (hf - gk).abs() <= FACET_TOL * hn * g.scale().max(gk.abs())
}

/// For one input `u`: the largest `t` with `x ∈ X^j` and `A x + B u + f ∈ X^k`, every row
/// satisfied with margin `t` (rows normalised). `u` is in the input set when `t` is clearly
/// positive, outside when clearly negative.
pub fn input_slack(g: &GenSystem, md: &GenMode, from: &[Row], to: &[Row], u: &[f64]) -> f64 {
    let n = g.n;
    let nv = n + 1;
    let mut lin: Vec<Row> = Vec::new();
    for (a, b) in from {
        let s = norm(a);
        if s == 0.0 {
            continue;
        }
        let mut v: Vec<f64> = a.iter().map(|x| x / s).collect();
        v.push(1.0);
        lin.push((v, b / s));
    }
    for (h, gk) in to {
        let s = norm(h);
        if s == 0.0 {
            continue;
        }
        let ha: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| h[i] * md.a[i][j]).sum::<f64>() / s)
            .collect();
        let rest: f64 = (0..n)
            .map(|i| h[i] * (md.f[i] + (0..g.m).map(|l| md.b[i][l] * u[l]).sum::<f64>()))
            .sum::<f64>()
            / s;
        let mut v = ha;
        v.push(1.0);
        lin.push((v, gk / s - rest));
    }
    // t <= 1 keeps the LP bounded when the rows do not bound t (they do: X^j is bounded)
    let mut e = vec![0.0; nv];
    e[n] = 1.0;
    lin.push((e, g.scale()));
    let mut q = vec![0.0; nv];
    q[n] = -1.0;
    match solve_conic(nv, &q, &lin, &[]) {
        Conic::Optimal(v) => v[n],
        Conic::Infeasible => f64::NEG_INFINITY,
        Conic::Failed(s) => panic!("checker input set LP failed on {}: {s}", g.name),
    }
}

// ---------------------------------------------------------------------------------------
// Checks against an abstraction
// ---------------------------------------------------------------------------------------

/// Tallies of the independent checks.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    /// Pairs decided by the independent computation.
    pub pairs: usize,
    /// Pairs within the borderline band (not counted as passes or failures).
    pub borderline: usize,
    /// Sampled inputs checked against input sets.
    pub inputs_checked: usize,
    /// Label inputs within the margin band.
    pub inputs_borderline: usize,
    /// Sampled `(x, u)` pairs.
    pub samples: usize,
    /// Failures, each one line.
    pub failures: Vec<String>,
}

impl Tally {
    /// Adds another tally.
    pub fn add(&mut self, o: Tally) {
        self.pairs += o.pairs;
        self.borderline += o.borderline;
        self.inputs_checked += o.inputs_checked;
        self.inputs_borderline += o.inputs_borderline;
        self.samples += o.samples;
        self.failures.extend(o.failures);
    }
}

/// Transitions by source: `out[j]` = indices into `a.transitions` with `from == j`.
pub fn outgoing(a: &Abstraction) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); a.cells.len() + 1];
    for (i, t) in a.transitions.iter().enumerate() {
        out[t.from].push(i);
    }
    out
}

/// Checks one pair `(j, k)` of cells independently against the abstraction's edge set, and
/// (when the edge exists) its input set at `input_samples` random inputs.
pub fn check_pair(
    g: &GenSystem,
    a: &Abstraction,
    out: &[Vec<usize>],
    (j, k): (usize, usize),
    input_samples: usize,
    rng: &mut Rng,
    t: &mut Tally,
) {
    let cj = &a.cells[j];
    let md = &g.modes[cj.mode];
    let from = rows_of(&cj.poly);
    let to = rows_of(&a.cells[k].poly);
    let edge = out[j].iter().find(|&&i| a.transitions[i].to == k);
    let v = verdict(g, md, &from, &to);
    let ctx = || format!("{} order {}: pair {j} -> {k}", g.name, a.order);
    match (v, edge) {
        (Verdict::Borderline, _) => {
            t.borderline += 1;
            return;
        }
        (Verdict::Edge | Verdict::FacetEdge, None) => {
            t.failures.push(format!(
                "{}: missing transition{} (independent radius {:?}); from {:?} to {:?}",
                ctx(),
                if v == Verdict::FacetEdge {
                    ", the image lies in a facet of the target"
                } else {
                    ""
                },
                pair_radius(g, md, &from, &to),
                from,
                to
            ));
        }
        (Verdict::NoEdge, Some(_)) => {
            t.failures.push(format!(
                "{}: spurious transition (independent radius {:?})",
                ctx(),
                pair_radius(g, md, &from, &to)
            ));
        }
        _ => {}
    }
    t.pairs += 1;
    let Some(&ei) = edge else { return };
    if g.m == 0 {
        return;
    }
    let label = &a.transitions[ei].inputs;
    let lrows = rows_of(label);
    let margin = LABEL_MARGIN * g.scale();
    for _ in 0..input_samples {
        let u: Vec<f64> = (0..g.m).map(|l| rng.range(g.u_lo[l], g.u_hi[l])).collect();
        let s = input_slack(g, md, &from, &to, &u);
        let inside = contains(&lrows, &u, MEMBER_TOL * g.scale());
        if s > margin && !inside {
            t.failures.push(format!(
                "{}: u {u:?} reaches X^k with margin {s:e} but is not in the input set {lrows:?}",
                ctx()
            ));
        } else if s < -margin && inside {
            t.failures.push(format!(
                "{}: u {u:?} is in the input set but misses X^k by {:e}",
                ctx(),
                -s
            ));
        } else if s.abs() <= margin {
            t.inputs_borderline += 1;
            continue;
        }
        t.inputs_checked += 1;
    }
}

/// Sampled soundness (tests/abstraction_soundness.rs): for random `(x, u) ∈ X × U`, every
/// cell containing `x` has a transition to a cell containing `x' = A x + B u + f` (or to the
/// remainder, when no cell contains `x'`) whose input set contains `u`, or `x'` leaves X and `u`
/// is in one of the cell's exits; a point in no cell needs the remainder. Returns the
/// pairs `(j, k)` seen (source cell, a target cell containing `x'`), for the per-pair check.
pub fn check_sampled(
    g: &GenSystem,
    a: &Abstraction,
    out: &[Vec<usize>],
    samples: usize,
    rng: &mut Rng,
    t: &mut Tally,
) -> Vec<(usize, usize)> {
    let tol = MEMBER_TOL * g.scale();
    let cells: Vec<Vec<Row>> = a.cells.iter().map(|c| rows_of(&c.poly)).collect();
    let x_rows = g.x_rows();
    let mut seen = Vec::new();
    let mut misses = 0usize;
    for _ in 0..samples {
        t.samples += 1;
        let x: Vec<f64> = (0..g.n).map(|i| rng.range(g.x_lo[i], g.x_hi[i])).collect();
        let u: Vec<f64> = (0..g.m).map(|l| rng.range(g.u_lo[l], g.u_hi[l])).collect();
        let mut in_some = false;
        for (j, cj) in cells.iter().enumerate() {
            if !contains(cj, &x, tol) {
                continue;
            }
            in_some = true;
            let md = &g.modes[a.cells[j].mode];
            let xn = md.step(&x, &u);
            let targets: Vec<usize> = (0..cells.len())
                .filter(|&k| contains(&cells[k], &xn, tol))
                .collect();
            if let Some(&k) = targets.first() {
                seen.push((j, k));
            }
            let found = out[j].iter().any(|&i| {
                let tr = &a.transitions[i];
                contains(&rows_of(&tr.inputs), &u, tol)
                    && if tr.to < a.cells.len() {
                        targets.contains(&tr.to)
                    } else {
                        contains(&x_rows, &xn, tol) && targets.is_empty()
                    }
            });
            let exits = !contains(&x_rows, &xn, -tol)
                && a.cells[j]
                    .exits
                    .iter()
                    .any(|e| contains(&rows_of(e), &u, tol));
            if !found && !exits {
                misses += 1;
                if misses <= 3 {
                    t.failures.push(format!(
                        "{} order {}: sampled x {x:?} u {u:?} in cell {j} (mode {}) -> x' {xn:?} \
                         (in cells {targets:?}): no transition or exit covers it",
                        g.name, a.order, md.name
                    ));
                }
            }
        }
        if !in_some && a.remainder.is_none() {
            misses += 1;
            if misses <= 3 {
                t.failures.push(format!(
                    "{} order {}: x {x:?} is in no cell and there is no remainder",
                    g.name, a.order
                ));
            }
        }
    }
    if misses > 3 {
        t.failures.push(format!(
            "{} order {}: {misses} sampled misses in all",
            g.name, a.order
        ));
    }
    seen
}

/// No mode is lost: every mode whose domain meets X clearly in volume has a cell in X_0
/// (`a0` is the order-0 abstraction); X_0 covers X (the modes partition it), so there is no
/// remainder. Returns the failures.
pub fn check_modes(g: &GenSystem, a0: &Abstraction) -> Vec<String> {
    let mut f = Vec::new();
    for (i, md) in g.modes.iter().enumerate() {
        let r = cheb_radius(&g.domain_in_x(i));
        let has = a0.cells.iter().any(|c| c.mode == i);
        if r.is_some_and(|r| r > BORDER * g.tol()) && !has {
            f.push(format!(
                "{}: mode {} (Chebyshev radius {:?} in X) has no cell in X_0",
                g.name, md.name, r
            ));
        }
    }
    if a0.remainder.is_some() {
        f.push(format!(
            "{}: X_0 has a remainder although the modes partition X",
            g.name
        ));
    }
    f
}

/// The feasible intersection points of every pair of rows of a bounded 2-D polygon
/// `{a · x <= b}` (the checker's own enumeration; they include every vertex, and possibly
/// points on edges where a redundant row touches), deduplicated within `tol`.
pub fn corner_points(rows: &[Row], tol: f64) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for i in 0..rows.len() {
        for j in i + 1..rows.len() {
            let (a, b) = (&rows[i].0, &rows[j].0);
            let det = a[0] * b[1] - a[1] * b[0];
            if det.abs() <= 1e-14 * norm(a) * norm(b) {
                continue;
            }
            let p = [
                (rows[i].1 * b[1] - rows[j].1 * a[1]) / det + 0.0,
                (a[0] * rows[j].1 - b[0] * rows[i].1) / det + 0.0,
            ];
            if contains(rows, &p, tol) && !pts.iter().any(|q| close(q, &p, tol)) {
                pts.push(p);
            }
        }
    }
    pts
}

/// The vertices of a bounded 2-D polygon: the extreme [`corner_points`], sorted.
pub fn vertices_2d(rows: &[Row], tol: f64) -> Vec<[f64; 2]> {
    extreme_points(corner_points(rows, tol), tol)
}

/// Two bounded 2-D polygons are the same set within `tol`: each one's corner points lie in
/// the other (a containment test, so redundant rows and near-collinear vertices do not
/// matter); two empty sets are equal.
pub fn same_set_2d(p: &[Row], q: &[Row], tol: f64) -> bool {
    let (cp, cq) = (corner_points(p, tol), corner_points(q, tol));
    cp.is_empty() == cq.is_empty()
        && cp.iter().all(|v| contains(q, v, tol))
        && cq.iter().all(|v| contains(p, v, tol))
}

/// The extreme points of a finite planar set (Andrew's monotone chain; a point within `tol`
/// of the chord of its neighbours is not extreme), sorted.
pub fn extreme_points(mut pts: Vec<[f64; 2]>, tol: f64) -> Vec<[f64; 2]> {
    // `-0.0 + 0.0` is `0.0`: `total_cmp` would order `-0.0` before `0.0` (issue 14's bug)
    for p in pts.iter_mut() {
        *p = [p[0] + 0.0, p[1] + 0.0];
    }
    pts.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    if pts.len() <= 2 {
        return pts;
    }
    // `b` is kept when it lies clearly left of the chord `a → c`
    let left = |a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]| {
        let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        let len = (c[0] - a[0]).hypot(c[1] - a[1]);
        cross > tol * len
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let seq: Vec<[f64; 2]> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().cloned().collect()
        };
        for p in seq {
            while hull.len() >= start + 2 && !left(&hull[hull.len() - 2], &hull[hull.len() - 1], &p)
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    hull
}

/// The end points of an interval `{a x <= b}` in 1-D.
pub fn interval_1d(rows: &[Row]) -> [f64; 2] {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (a, b) in rows {
        if a[0] > 0.0 {
            hi = hi.min(b / a[0]);
        } else if a[0] < 0.0 {
            lo = lo.max(b / a[0]);
        }
    }
    [lo, hi]
}

fn close(p: &[f64; 2], q: &[f64; 2], tol: f64) -> bool {
    (p[0] - q[0]).abs() <= tol && (p[1] - q[1]).abs() <= tol
}

/// Writes a failing system's source to `/tmp/corpus_failures/NAME.pwa`, with the failure on
/// top as a comment.
pub fn save_failure(g: &GenSystem, what: &str) {
    let dir = std::path::Path::new("/tmp/corpus_failures");
    let _ = std::fs::create_dir_all(dir);
    let head: String = what
        .lines()
        .take(6)
        .map(|l| format!("// {}\n", l.chars().take(400).collect::<String>()))
        .collect();
    let _ = std::fs::write(
        dir.join(format!("{}.pwa", g.name)),
        format!("{head}{}", g.src),
    );
}
