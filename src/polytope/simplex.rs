//! Small dense LPs without clarabel: `max c · x  s.t.  A x <= b` over a bounded set in a few
//! dimensions (the lifted sets of input sets: at most [`SIMPLEX_MAX_DIM`] variables and some
//! tens of rows), by an active-set method that walks the set's faces (gradient projection,
//! which is the simplex method once it stands on a vertex).
//!
//! Why not clarabel: the projection of a lifted set onto one or two input coordinates by
//! support LPs (`vrep/support.rs`) asks a dozen LPs of the same set in turning directions.
//! An interior-point solve costs tens of microseconds each and starts afresh; here the walk
//! starts from the last optimum, and a new direction costs a few steps of a 6 × 6 solve.
//! Its answers are points of the set on the optimal face (within [`SIMPLEX_FEAS_TOL`] of
//! every row), which is what a support point must be.
//!
//! A solve that cannot answer cleanly — too many steps (degenerate vertices can make the
//! walk cycle), an active set too ill-conditioned to solve, a final point outside the set —
//! is [`PolytopeError::TooComplex`], and the callers then take the exact clip they took
//! before: the walk is a shortcut, never the only way.

use super::linalg::{dot, solve};
use super::rows::{Rows, EMPTY_TOL};
use super::{PolytopeError, Result};

/// Most variables of a problem the walk takes (beyond, the callers clip).
pub const SIMPLEX_MAX_DIM: usize = 8;

/// A row whose slack is within this × scale of zero at the answer is satisfied: the answer's
/// distance to the set is at most this (rows have unit normals).
pub const SIMPLEX_FEAS_TOL: f64 = 1e-9;

/// A projected step, or a multiplier, below this (relative to the objective's norm) is zero;
/// a row blocks a step when its normal's component along the unit step exceeds it.
pub const SIMPLEX_ZERO_TOL: f64 = 1e-11;

/// Most steps of one solve, per row: the walk visits each face at most a few times unless it
/// cycles, and a cycling walk gives up (the callers clip).
pub const SIMPLEX_STEPS_PER_ROW: usize = 8;

fn gave_up(dim: usize) -> PolytopeError {
    PolytopeError::TooComplex {
        op: "small LP walk",
        dim,
    }
}

/// The walk on one set: its unit rows, the current point (a point of the set) and the rows
/// active there (linearly independent). Each [`SmallLp::maximize`] starts where the last one
/// stopped.
#[derive(Debug, Clone)]
pub(crate) struct SmallLp {
    rows: Rows,
    x: Vec<f64>,
    active: Vec<usize>,
    scale: f64,
    /// The multipliers of the active rows at the current step, and the normal equations they
    /// are solved from: kept between steps, where two allocations a step were a visible
    /// share of a 4-D refinement's time.
    lam: Vec<f64>,
    gram: Vec<f64>,
}

/// How one walk ended.
enum Walk {
    /// The point is optimal.
    Optimal,
    /// The objective decreases without bound along the set.
    Unbounded,
}

impl SmallLp {
    /// The walk on `{x : rows}` (`rows` with unit normals, `scale` their length scale), placed
    /// at a point of the set by a first walk on the set widened by a slack variable; `None`
    /// when the set is empty (wider than [`SIMPLEX_FEAS_TOL`] × scale it is not).
    pub fn new(rows: &Rows, scale: f64) -> Result<Option<SmallLp>> {
        let d = rows.n;
        if d == 0 || d > SIMPLEX_MAX_DIM {
            return Err(gave_up(d));
        }
        // Phase one: min s over {(x, s) : a_i · x − s <= b_i, s >= 0}, from x = 0 and an s
        // that satisfies every row strictly. Its rows are scaled back to unit normals.
        let mut wide = Rows::with_capacity(d + 1, rows.m() + 1);
        let mut buf = vec![0.0; d + 1];
        for i in 0..rows.m() {
            let a = rows.row(i);
            let nrm = (dot(a, a) + 1.0).sqrt();
            for (o, v) in buf.iter_mut().zip(a) {
                *o = v / nrm;
            }
            buf[d] = -1.0 / nrm;
            wide.push(&buf, rows.b[i] / nrm);
        }
        buf.fill(0.0);
        buf[d] = -1.0;
        wide.push(&buf, 0.0);
        let s0 = rows.b.iter().fold(0.0f64, |s, b| s.max(-b)) + scale;
        let mut x = vec![0.0; d + 1];
        x[d] = s0;
        let mut first = SmallLp {
            rows: wide,
            x,
            active: Vec::new(),
            scale,
            lam: Vec::new(),
            gram: Vec::new(),
        };
        let mut g = vec![0.0; d + 1];
        g[d] = 1.0;
        match first.walk(&g)? {
            Walk::Optimal => {}
            Walk::Unbounded => return Err(gave_up(d)),
        }
        if first.x[d] > SIMPLEX_FEAS_TOL * scale {
            return Ok(None);
        }
        first.x.truncate(d);
        let lp = SmallLp {
            rows: rows.clone(),
            x: first.x,
            active: Vec::new(),
            scale,
            lam: first.lam,
            gram: first.gram,
        };
        lp.check_feasible()?;
        Ok(Some(lp))
    }

    /// The largest ball in `{x : rows}` (unit normals): its centre and radius, by the walk
    /// on `{(x, r) : a_i · x + r <= b_i, r >= −scale}`; `None` when the set is empty (its
    /// best radius below `−EMPTY_TOL` × scale), as clarabel's Chebyshev LP decides.
    pub fn chebyshev(rows: &Rows, scale: f64) -> Result<Option<(Vec<f64>, f64)>> {
        let d = rows.n;
        if d + 1 > SIMPLEX_MAX_DIM {
            return Err(gave_up(d + 1));
        }
        let mut ball = Rows::with_capacity(d + 1, rows.m() + 1);
        let mut buf = vec![0.0; d + 1];
        let half = std::f64::consts::FRAC_1_SQRT_2;
        for i in 0..rows.m() {
            for (o, v) in buf.iter_mut().zip(rows.row(i)) {
                *o = v * half;
            }
            buf[d] = half;
            ball.push(&buf, rows.b[i] * half);
        }
        buf.fill(0.0);
        buf[d] = -1.0;
        ball.push(&buf, scale);
        let Some(mut lp) = SmallLp::new(&ball, scale)? else {
            return Ok(None);
        };
        let mut c = vec![0.0; d + 1];
        c[d] = 1.0;
        let x = lp.maximize(&c)?;
        let r = x[d];
        if r < -EMPTY_TOL * scale {
            return Ok(None);
        }
        Ok(Some((x[..d].to_vec(), r.max(0.0))))
    }

    /// A point of the set that maximises `c · x` (`c` of the set's dimension).
    pub fn maximize(&mut self, c: &[f64]) -> Result<&[f64]> {
        debug_assert_eq!(c.len(), self.rows.n);
        let g: Vec<f64> = c.iter().map(|v| -v).collect();
        match self.walk(&g)? {
            Walk::Optimal => {}
            Walk::Unbounded => {
                return Err(PolytopeError::Solver(
                    "a support LP of a bounded set is unbounded".into(),
                ))
            }
        }
        self.polish();
        self.check_feasible()?;
        Ok(&self.x)
    }

    /// At a vertex (as many active rows as coordinates), the point is re-solved from its
    /// active rows, in row order: the vertex then depends on its rows alone, not on the walk
    /// that reached it (whose steps add rounding), so equal sets give equal bits and the
    /// polytope pool shares their input sets. Kept only when it still lies in the set.
    fn polish(&mut self) {
        let d = self.rows.n;
        if self.active.len() != d {
            return;
        }
        let mut act = self.active.clone();
        act.sort_unstable();
        let mut mat = Vec::with_capacity(d * d);
        let mut rhs = Vec::with_capacity(d);
        for &i in &act {
            mat.extend_from_slice(self.rows.row(i));
            rhs.push(self.rows.b[i]);
        }
        if solve(d, &mut mat, &mut rhs).is_none() {
            return;
        }
        let tol = SIMPLEX_FEAS_TOL * self.scale;
        if (0..self.rows.m()).all(|i| self.rows.slack(i, &rhs) <= tol) {
            self.x = rhs;
        }
    }

    /// The answer must lie in the set: a walk that drifted out gives up.
    fn check_feasible(&self) -> Result<()> {
        let tol = SIMPLEX_FEAS_TOL * self.scale;
        if (0..self.rows.m()).all(|i| self.rows.slack(i, &self.x) <= tol) {
            Ok(())
        } else {
            Err(gave_up(self.rows.n))
        }
    }

    /// Walks from the current point to a minimiser of `g · x`: steepest descent projected on
    /// the active rows' null space, to the first row it meets (which becomes active); when no
    /// step is left, the multipliers of the active rows decide: all of the right sign is the
    /// optimum, else the first row of the wrong sign is let go (Bland's rule, both ways).
    fn walk(&mut self, g: &[f64]) -> Result<Walk> {
        let (d, m) = (self.rows.n, self.rows.m());
        let gn = dot(g, g).sqrt();
        if gn == 0.0 {
            return Ok(Walk::Optimal);
        }
        let zero = SIMPLEX_ZERO_TOL * gn;
        let mut p = vec![0.0; d];
        for _ in 0..SIMPLEX_STEPS_PER_ROW * (m + d) {
            self.multipliers(g)?;
            // p = −(g − Σ λ_j r_j): the part of −g orthogonal to the active rows.
            for (k, pk) in p.iter_mut().enumerate() {
                *pk = -g[k];
            }
            for (&i, l) in self.active.iter().zip(&self.lam) {
                for (pk, rk) in p.iter_mut().zip(self.rows.row(i)) {
                    *pk += l * rk;
                }
            }
            let pn = dot(&p, &p).sqrt();
            if pn > zero && self.active.len() < d {
                // The ratio test, ties to the lowest row.
                let mut best: Option<(f64, usize)> = None;
                for i in 0..m {
                    if self.active.contains(&i) {
                        continue;
                    }
                    let rp = dot(self.rows.row(i), &p);
                    if rp <= SIMPLEX_ZERO_TOL * pn {
                        continue;
                    }
                    let t = (-self.rows.slack(i, &self.x)).max(0.0) / rp;
                    if best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, i));
                    }
                }
                let Some((t, i)) = best else {
                    return Ok(Walk::Unbounded);
                };
                for (xk, pk) in self.x.iter_mut().zip(&p) {
                    *xk += t * pk;
                }
                self.active.push(i);
                continue;
            }
            // No step: optimal when every active row pushes back (λ_j <= 0 for min g · x).
            let leave = self
                .active
                .iter()
                .zip(&self.lam)
                .filter(|(_, l)| **l > zero)
                .map(|(i, _)| *i)
                .min();
            match leave {
                None => return Ok(Walk::Optimal),
                Some(i) => self.active.retain(|&j| j != i),
            }
        }
        Err(gave_up(d))
    }

    /// The least-squares multipliers `λ` of `g ≈ Σ λ_j r_j` over the active rows, by the
    /// normal equations (the active rows are independent: each entered with a component
    /// off the others' span), into `self.lam`.
    fn multipliers(&mut self, g: &[f64]) -> Result<()> {
        let k = self.active.len();
        self.lam.clear();
        if k == 0 {
            return Ok(());
        }
        self.lam.resize(k, 0.0);
        self.gram.clear();
        self.gram.resize(k * k, 0.0);
        for (a, &i) in self.active.iter().enumerate() {
            let ri = self.rows.row(i);
            self.lam[a] = dot(ri, g);
            for (b, &j) in self.active.iter().enumerate() {
                self.gram[a * k + b] = dot(ri, self.rows.row(j));
            }
        }
        solve(k, &mut self.gram, &mut self.lam).ok_or_else(|| gave_up(self.rows.n))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::lp::{minimize, Lp};
    use super::*;

    /// xorshift: deterministic random numbers for the tests.
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            2.0 * super::super::xorshift::next_unit(&mut self.0) - 1.0
        }
    }

    /// A random box around the origin (half-widths `base` + up to 1 per side) and `cuts`
    /// random rows with offsets up to `reach`.
    fn box_and_cuts(
        rng: &mut Rng,
        d: usize,
        base: f64,
        cuts: usize,
        reach: f64,
    ) -> Vec<(Vec<f64>, f64)> {
        let mut raw = Vec::new();
        for k in 0..d {
            for sign in [1.0, -1.0] {
                let mut e = vec![0.0; d];
                e[k] = sign;
                raw.push((e, base + rng.unit().abs()));
            }
        }
        for _ in 0..cuts {
            let a: Vec<f64> = (0..d).map(|_| rng.unit()).collect();
            raw.push((a, rng.unit() * reach));
        }
        raw
    }

    fn unit_rows(d: usize, raw: &[(Vec<f64>, f64)]) -> Rows {
        let mut r = Rows::new(d);
        for (a, b) in raw {
            let n = dot(a, a).sqrt();
            let a: Vec<f64> = a.iter().map(|v| v / n).collect();
            r.push(&a, b / n);
        }
        r
    }

    #[test]
    fn the_walk_agrees_with_clarabel_on_random_bounded_sets() {
        let mut rng = Rng(0x5eed_1234_abcd_0001);
        let (mut solved, mut empty) = (0, 0);
        for case in 0..300 {
            let d = 1 + case % 7;
            // A box (bounded) and random cuts, some through the box, some beside it.
            let reach = if case % 5 == 0 { 2.0 } else { 0.6 };
            let mut raw = box_and_cuts(&mut rng, d, 1.0, 3 + case % 11, reach);
            // A degenerate case: the same cut twice, and a cut through a box vertex.
            if case % 3 == 0 {
                let dup = raw[2 * d].clone();
                raw.push(dup);
                raw.push((vec![1.0; d], raw[0].1 * d as f64));
            }
            let r = unit_rows(d, &raw);
            let scale = r.scale();
            let truth_empty = matches!(
                minimize(&vec![0.0; d], &r.a, &r.b).expect("clarabel answers"),
                Lp::Infeasible
            );
            let lp = SmallLp::new(&r, scale).expect("the walk answers");
            let Some(mut lp) = lp else {
                assert!(
                    truth_empty,
                    "case {case}: the walk calls a non-empty set empty"
                );
                empty += 1;
                continue;
            };
            assert!(
                !truth_empty,
                "case {case}: the walk finds a point of an empty set"
            );
            for _ in 0..6 {
                let c: Vec<f64> = (0..d).map(|_| rng.unit()).collect();
                let x = lp.maximize(&c).expect("the walk answers").to_vec();
                let neg: Vec<f64> = c.iter().map(|v| -v).collect();
                let Lp::Optimal { value, .. } = minimize(&neg, &r.a, &r.b).expect("clarabel")
                else {
                    panic!("case {case}: clarabel finds no optimum of a non-empty box");
                };
                for i in 0..r.m() {
                    assert!(
                        r.slack(i, &x) <= SIMPLEX_FEAS_TOL * scale,
                        "case {case}: row {i}"
                    );
                }
                assert!(
                    (dot(&c, &x) + value).abs() <= 1e-6 * scale,
                    "case {case}: walk {} clarabel {}",
                    dot(&c, &x),
                    -value
                );
                solved += 1;
            }
        }
        assert!(
            solved >= 900 && empty >= 10,
            "{solved} solved, {empty} empty"
        );
    }

    #[test]
    fn the_walked_ball_is_clarabels() {
        let mut rng = Rng(0x0bad_cafe_0000_0021);
        for case in 0..120 {
            let d = 1 + case % 6;
            let mut raw = box_and_cuts(&mut rng, d, 0.5, 2 + case % 7, 0.8);
            // A flat case: a row and its opposite with the same offset (radius 0).
            if case % 4 == 0 {
                let mut e = vec![0.0; d];
                e[0] = 1.0;
                raw.push((e.clone(), 0.1));
                e[0] = -1.0;
                raw.push((e, -0.1));
            }
            let r = unit_rows(d, &raw);
            let s = r.scale();
            let walked = SmallLp::chebyshev(&r, s).expect("the walk answers");
            let truth = super::super::ops::chebyshev_lp(&r).expect("clarabel answers");
            match (walked, truth) {
                (None, None) => {}
                (Some((c, w)), Some((_, t))) => {
                    assert!((w - t).abs() <= 1e-6 * s, "case {case}: radius {w} vs {t}");
                    for i in 0..r.m() {
                        assert!(r.slack(i, &c) + w <= 1e-8 * s, "case {case}: row {i}");
                    }
                }
                (w, t) => panic!("case {case}: walk {w:?}, clarabel {t:?}"),
            }
        }
    }

    #[test]
    fn a_hand_solved_triangle() {
        // x, y >= 0, x + y <= 1: max x + 2y at (0, 1); max x at (1, 0); max −x − y at a
        // point of the face x + y = 0, which is (0, 0).
        let r = unit_rows(
            2,
            &[
                (vec![-1.0, 0.0], 0.0),
                (vec![0.0, -1.0], 0.0),
                (vec![1.0, 1.0], 1.0),
            ],
        );
        let mut lp = SmallLp::new(&r, 1.0).expect("answers").expect("not empty");
        let near =
            |x: &[f64], y: [f64; 2]| (x[0] - y[0]).abs() < 1e-12 && (x[1] - y[1]).abs() < 1e-12;
        assert!(near(lp.maximize(&[1.0, 2.0]).expect("answers"), [0.0, 1.0]));
        assert!(near(lp.maximize(&[1.0, 0.0]).expect("answers"), [1.0, 0.0]));
        assert!(near(
            lp.maximize(&[-1.0, -1.0]).expect("answers"),
            [0.0, 0.0]
        ));
        // x + y <= −1 with x, y >= 0 is empty.
        let e = unit_rows(
            2,
            &[
                (vec![-1.0, 0.0], 0.0),
                (vec![0.0, -1.0], 0.0),
                (vec![1.0, 1.0], -1.0),
            ],
        );
        assert!(SmallLp::new(&e, 1.0).expect("answers").is_none());
    }
}
