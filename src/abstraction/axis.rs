//! The engine's interval-arithmetic path, for modes that move every state axis by itself.
//!
//! A mode has the **axis form** when `A` is diagonal, every input moves at most one state
//! axis and every state axis is moved by at most one input (`B` a scaled partial
//! permutation), every disturbance moves at most one axis, and U and W are boxes. Then, for
//! box cells (a bisecting split of box domains and regions keeps every cell a box):
//! - the pre-set of a box `Y` is `{x : A x + f ∈ Y ⊕ (−(B U ⊕ E W))}`, and the sum is a box:
//!   two rows per axis, with no projection;
//! - the input set towards a box `X^k` is `{u ∈ U : B u ∈ (X^k ⊕ (−E W)) ⊕ (−(A X^j + f))}`, a box
//!   in u-space read per input, with no lifted clip and no projection.
//!
//! These are the same sets the general path computes (projections of the same lifted sets).
//! `tests/geometry_corpus_nd.rs` checks pairs of random undisturbed axis-form systems
//! against the independent per-pair check, and `tests/disturbance_corpus.rs` the disturbed
//! ones against the lifted construction (which takes the general path).

use crate::model::System;
use crate::polytope::HalfSpace;
use crate::polytope::{Polytope, VERTEX_FEAS_TOL};

/// A mode's axis form.
#[derive(Debug, Clone)]
pub(super) struct AxisForm {
    /// `A_rr`.
    diag: Vec<f64>,
    /// `f`.
    f: Vec<f64>,
    /// Per input: the axis it moves and its coefficient (`None`: a zero column).
    inputs: Vec<Option<(usize, f64)>>,
    /// U's intervals.
    u: (Vec<f64>, Vec<f64>),
    /// The box of `E W` (zero without a disturbance).
    ew: (Vec<f64>, Vec<f64>),
    /// The box of `B U ⊕ E W`.
    push: (Vec<f64>, Vec<f64>),
    /// The feasibility slack of a constant row, at the problem's scale.
    feas: f64,
}

/// Column `j` of `m` as its one non-zero row and coefficient (`Some(None)`: a zero column;
/// `None`: several non-zero rows).
pub(crate) fn one_axis(m: &nalgebra::DMatrix<f64>, j: usize) -> Option<Option<(usize, f64)>> {
    let mut hit = None;
    for r in 0..m.nrows() {
        if m[(r, j)] != 0.0 {
            if hit.is_some() {
                return None;
            }
            hit = Some((r, m[(r, j)]));
        }
    }
    Some(hit)
}

/// Adds the interval `c · [lo, hi]` to axis `r` of a box.
fn add_scaled(bx: &mut (Vec<f64>, Vec<f64>), r: usize, c: f64, lo: f64, hi: f64) {
    let (a, b) = (c * lo, c * hi);
    bx.0[r] += a.min(b);
    bx.1[r] += a.max(b);
}

impl AxisForm {
    /// The axis form of mode `mode`, or `None` when it does not have one.
    pub(super) fn new(sys: &System, mode: usize, scale: f64) -> Option<AxisForm> {
        let map = &sys.modes[mode].map;
        let n = map.a.nrows();
        if (0..n).any(|r| (0..n).any(|c| r != c && map.a[(r, c)] != 0.0)) {
            return None;
        }
        let m = map.b.ncols();
        let u = if m == 0 {
            return None;
        } else {
            sys.u.axis_box()?
        };
        let inputs = (0..m)
            .map(|j| one_axis(&map.b, j))
            .collect::<Option<Vec<_>>>()?;
        // Every state axis moved by at most one input, so that an input set is a box.
        let mut moved = vec![false; n];
        for (r, _) in inputs.iter().flatten() {
            if std::mem::replace(&mut moved[*r], true) {
                return None;
            }
        }
        let mut ew = (vec![0.0; n], vec![0.0; n]);
        if let (Some(e), Some(d)) = (sys.e(mode), sys.disturbance.as_ref()) {
            let (wlo, whi) = d.w.axis_box()?;
            for j in 0..e.ncols() {
                if let Some((r, c)) = one_axis(e, j)? {
                    add_scaled(&mut ew, r, c, wlo[j], whi[j]);
                }
            }
        }
        let mut push = ew.clone();
        for (j, ax) in inputs.iter().enumerate() {
            if let Some((r, c)) = *ax {
                add_scaled(&mut push, r, c, u.0[j], u.1[j]);
            }
        }
        Some(AxisForm {
            diag: (0..n).map(|r| map.a[(r, r)]).collect(),
            f: map.f.iter().copied().collect(),
            inputs,
            u,
            ew,
            push,
            feas: VERTEX_FEAS_TOL * scale,
        })
    }

    /// The rows of `Pre(Y)` for the box `Y = [lo, hi]` (`None`: the pre-set is empty).
    pub(super) fn pre_rows(&self, lo: &[f64], hi: &[f64]) -> Option<Vec<HalfSpace>> {
        let n = lo.len();
        let mut rows = Vec::with_capacity(2 * n);
        for r in 0..n {
            // A_rr x_r + f_r ∈ [lo_r − push_hi_r, hi_r − push_lo_r].
            let (zl, zh) = (
                lo[r] - self.push.1[r] - self.f[r],
                hi[r] - self.push.0[r] - self.f[r],
            );
            let d = self.diag[r];
            if d == 0.0 {
                // The successor's coordinate is a constant plus the push: a constant row.
                if zl > self.feas || zh < -self.feas {
                    return None;
                }
                continue;
            }
            let mut up = vec![0.0; n];
            up[r] = d;
            let mut down = vec![0.0; n];
            down[r] = -d;
            rows.push(HalfSpace::new(up, zh));
            rows.push(HalfSpace::new(down, -zl));
        }
        Some(rows)
    }

    /// The input set from the box cell `from` to the box cell `to`: a box in u-space, or `None`
    /// when it is empty (then the general path decides).
    pub(super) fn input_set(
        &self,
        from: (&[f64], &[f64]),
        to: (&[f64], &[f64]),
    ) -> Option<Polytope> {
        let n = from.0.len();
        // S = (to ⊕ (−E W)) ⊕ (−(A from + f)), per axis.
        let mut s = (vec![0.0; n], vec![0.0; n]);
        for r in 0..n {
            let (a, b) = (self.diag[r] * from.0[r], self.diag[r] * from.1[r]);
            let (ylo, yhi) = (a.min(b) + self.f[r], a.max(b) + self.f[r]);
            s.0[r] = to.0[r] - self.ew.1[r] - yhi;
            s.1[r] = to.1[r] - self.ew.0[r] - ylo;
        }
        let mut moved = vec![false; n];
        let (mut lo, mut hi) = self.u.clone();
        for (j, ax) in self.inputs.iter().enumerate() {
            let Some((r, c)) = *ax else { continue };
            moved[r] = true;
            let (a, b) = (s.0[r] / c, s.1[r] / c);
            lo[j] = lo[j].max(a.min(b));
            hi[j] = hi[j].min(a.max(b));
        }
        // An axis no input moves: the successor reaches the target's slab for every u or none.
        for r in (0..n).filter(|&r| !moved[r]) {
            if s.0[r] > self.feas || s.1[r] < -self.feas {
                return None;
            }
        }
        if lo.iter().zip(&hi).any(|(l, h)| l > h) {
            return None;
        }
        Polytope::from_box(&lo, &hi).ok()
    }
}
