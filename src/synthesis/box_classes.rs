//! Grid classes by interval arithmetic, for the common case where every set involved is a box.
//!
//! The general path of [`super::classes`] decides `G ∩ V` (grid cell against input set) by
//! clipping V's vertex form, after finding both bounding boxes by LPs, and decides a grid cell
//! that only touches an input set by an exact projection in x-space. When a cell's input sets, its
//! exits and the grid cells are boxes (every row bounds one input: [`Polytope::axis_box`]), the
//! same decisions are a few comparisons per axis, with the tolerances of the vertex path:
//! - `G ∩ V` is full-dimensional when it is wider than `2 · FULLDIM_TOL · s` along every axis
//!   (`s` the input set's scale, as in [`crate::polytope::VPoly`]: a ball of that radius fits);
//! - the two are apart when even G widened by `UCLIP_APART_REL · s` meets V that thinly;
//! - in between they touch, and the x-space test decides. That test is interval arithmetic
//!   too when the cell and the target are boxes and the mode moves each state axis by itself
//!   ([`AxisMode`]: `A` diagonal, each column of `B` and of `E` non-zero in one row, W a box):
//!   then `{x ∈ X^j : ∃u ∈ G, ∃w ∈ W, A x + B u + E w + f ∈ X^k}` is the box of the `x` whose
//!   every coordinate `r` has `A_rr x_r + f_r + [B G ⊕ E W]_r` meeting `[X^k]_r`. Otherwise
//!   the general x-space test is asked for those pairs only.

use crate::abstraction::axis::one_axis;
use crate::abstraction::{Abstraction, Cell};
use crate::model::System;
use crate::polytope::{Polytope, FULLDIM_TOL, VERTEX_FEAS_TOL};

/// A box as its corners.
pub(super) type Iv = (Vec<f64>, Vec<f64>);

/// The decision of one pair, or `Touch` when only the x-space test can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Meet {
    /// Full-dimensional.
    Yes,
    /// No point in common (up to the apart margin).
    No,
    /// They touch along a face.
    Touch,
}

/// One cell's input sets (in the order of its transitions) and exits as boxes, and its mode's
/// axis form when it has one.
pub(super) struct BoxCell {
    inputs: Vec<Iv>,
    exits: Vec<Iv>,
    axis: Option<AxisMode>,
    cell: Option<Iv>,
}

/// A mode that moves every state axis by itself: `A` diagonal, the box of `B G ⊕ E W` read
/// per axis.
struct AxisMode {
    /// `A_rr`.
    diag: Vec<f64>,
    /// `f`.
    f: Vec<f64>,
    /// Per input, its axis and coefficient (`None`: the input moves nothing).
    b: Vec<Option<(usize, f64)>>,
    /// The box of `E W` (zero without a disturbance).
    ew: Iv,
    /// The scale of the state space's tolerances.
    scale: f64,
}

impl BoxCell {
    /// `None` unless every input set and exit of the cell is a box (the grid cells are checked by
    /// the caller).
    pub(super) fn new(
        system: &System,
        abs: &Abstraction,
        cell: &Cell,
        ts: &[usize],
    ) -> Option<BoxCell> {
        let inputs = ts
            .iter()
            .map(|&t| abs.transitions[t].inputs.axis_box())
            .collect::<Option<Vec<_>>>()?;
        let exits = cell
            .exits
            .iter()
            .map(Polytope::axis_box)
            .collect::<Option<Vec<_>>>()?;
        Some(BoxCell {
            inputs,
            exits,
            axis: AxisMode::new(system, cell.mode),
            cell: cell.poly.axis_box(),
        })
    }

    /// Grid cell `g` against input set `i`.
    pub(super) fn input_set(&self, i: usize, g: &Iv) -> Meet {
        meet(&self.inputs[i], g)
    }

    /// Does grid cell `g` meet exit `i` in volume? (Touching exits do not count.)
    pub(super) fn exit(&self, i: usize, g: &Iv) -> bool {
        meet(&self.exits[i], g) == Meet::Yes
    }

    /// The x-space test of a grid cell that touches the input set towards `target`: `None` when
    /// the cell, the target or the mode is not of the axis form.
    pub(super) fn reaches(&self, g: &Iv, target: &Polytope) -> Option<bool> {
        let (axis, cell) = (self.axis.as_ref()?, self.cell.as_ref()?);
        let (tlo, thi) = target.axis_box()?;
        let n = cell.0.len();
        // The box of B G ⊕ E W, per state axis.
        let (mut slo, mut shi) = axis.ew.clone();
        for (j, bj) in axis.b.iter().enumerate() {
            if let Some((r, c)) = *bj {
                let (a, b) = (c * g.0[j], c * g.1[j]);
                slo[r] += a.min(b);
                shi[r] += a.max(b);
            }
        }
        let tol = 2.0 * FULLDIM_TOL * axis.scale;
        let feas = VERTEX_FEAS_TOL * axis.scale;
        for r in 0..n {
            // A_rr x_r must lie in [lo, hi] for the successor's axis r to meet the target's.
            let (lo, hi) = (tlo[r] - shi[r] - axis.f[r], thi[r] - slo[r] - axis.f[r]);
            let d = axis.diag[r];
            if d == 0.0 {
                // The successor's coordinate does not depend on x: a constant test.
                if lo > feas || hi < -feas {
                    return Some(false);
                }
                continue;
            }
            let (xl, xh) = if d > 0.0 {
                (lo / d, hi / d)
            } else {
                (hi / d, lo / d)
            };
            if cell.1[r].min(xh) - cell.0[r].max(xl) <= tol {
                return Some(false);
            }
        }
        Some(true)
    }
}

impl AxisMode {
    fn new(system: &System, mode: usize) -> Option<AxisMode> {
        let map = &system.modes[mode].map;
        let n = map.a.nrows();
        let off_diagonal = (0..n).any(|r| (0..n).any(|c| r != c && map.a[(r, c)] != 0.0));
        if off_diagonal {
            return None;
        }
        let b = (0..map.b.ncols())
            .map(|j| one_axis(&map.b, j))
            .collect::<Option<Vec<_>>>()?;
        let mut ew = (vec![0.0; n], vec![0.0; n]);
        if let (Some(e), Some(d)) = (system.e(mode), system.disturbance.as_ref()) {
            let (wlo, whi) = d.w.axis_box()?;
            for j in 0..e.ncols() {
                if let Some((r, c)) = one_axis(e, j)? {
                    let (a, b) = (c * wlo[j], c * whi[j]);
                    ew.0[r] += a.min(b);
                    ew.1[r] += a.max(b);
                }
            }
        }
        let (xlo, xhi) = system.x.axis_box()?;
        Some(AxisMode {
            diag: (0..n).map(|r| map.a[(r, r)]).collect(),
            f: map.f.iter().copied().collect(),
            b,
            ew,
            scale: crate::polytope::system_scale(&xlo, &xhi),
        })
    }
}

/// Box `v` (an input set or an exit) against grid cell `g`, with the vertex path's tolerances at
/// `v`'s scale.
fn meet(v: &Iv, g: &Iv) -> Meet {
    let scale = v.0.iter().chain(&v.1).fold(1.0f64, |m, x| m.max(x.abs()));
    let tol = 2.0 * FULLDIM_TOL * scale;
    let margin = super::uclip::UCLIP_APART_REL * scale;
    let mut thinnest = f64::INFINITY;
    let mut thinnest_wide = f64::INFINITY;
    let mut flat = false;
    for r in 0..v.0.len() {
        let (lo, hi) = (v.0[r].max(g.0[r]), v.1[r].min(g.1[r]));
        thinnest = thinnest.min(hi - lo);
        let (wlo, whi) = (v.0[r].max(g.0[r] - margin), v.1[r].min(g.1[r] + margin));
        thinnest_wide = thinnest_wide.min(whi - wlo);
        flat |= v.1[r] - v.0[r] <= tol;
    }
    if thinnest > tol {
        Meet::Yes
    } else if flat {
        // A flat input set (an input pinned by the target's face) never meets G in volume, yet
        // its pair may still be a successor: only the x-space test can tell, unless the two
        // are apart by the margin (as the vertex path, which has no vertex form for it).
        if thinnest_wide < 0.0 {
            Meet::No
        } else {
            Meet::Touch
        }
    } else if thinnest_wide <= tol {
        Meet::No
    } else {
        Meet::Touch
    }
}

/// The grid cells as boxes, when all are.
pub(super) fn grid_boxes(grid: &[std::sync::Arc<Polytope>]) -> Option<Vec<Iv>> {
    grid.iter().map(|g| g.axis_box()).collect()
}
