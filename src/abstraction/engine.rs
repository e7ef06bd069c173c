//! The general backend, for every state dimension: cells are [`VPoly`]s — bounded polytopes
//! kept with their facets *and* vertices — that start from X and are only ever clipped, so a
//! cell is bounded by construction and is never reported unbounded, and every decision
//! (full-dimensionality, containment, boxes, diameters, volumes) is read from exact vertex
//! arithmetic with one LP only where the vertex bounds cannot decide full-dimensionality.
//!
//! Pre-sets are computed once per (mode, cell): `Pre_i(Y) = {x : A_i x + f_i ∈ Y ⊕ (-B_i U)}`,
//! where the Minkowski sum is the projection of the invertible linear image
//! `(y, u) ↦ (y - B_i u, u)` of `Y × U` (projection by Fourier–Motzkin with vertex-filtered
//! rows, see `polytope/vrep/`). Input sets `V = {u ∈ U : ∃x ∈ X^j, A x + B u + f ∈ X^k}` are the
//! projection onto `u` of `(U × X^j) ∩ {A x + B u + f ∈ X^k}`. Between two box cells from 3-D
//! on (and a box W), they are U cut by the slabs of a zonotope, with no projection
//! (`zonotope.rs`); otherwise with at most 2 inputs from 3-D on, by support LPs walked from
//! one optimum to the next ([`WALK_INPUT_SET_DIMS`]); else, or
//! when the walk cannot settle the set, from the lifted set's vertices up to
//! [`MAX_LIFTED_INPUT_SET_DIM`], by clarabel's support LPs beyond (for at most 2 inputs).
//!
//! A disturbance `E w, w ∈ W` is handled natively, as the planar backend does: pre-sets, the
//! box of the successors and `Pre_i(X)` see `(u, w) ∈ U × W` as one input with `[B E]` (the
//! same sets as the lifted system's, `System::lifted`), exits subtract the largest push of
//! `E W` towards each row of X, and an input set is the undisturbed input set towards the dilated
//! target `X^k ⊕ (−E W)`, computed once per (mode, target cell) and kept with the cell. So the
//! lifted set stays `U × X^j` whatever the number of disturbance variables, instead of
//! `U × W × X^j` followed by a projection onto u.

use super::axis::AxisForm;
use super::backend::{exits_by_rows, Backend, GResult, KEY_GRID};
use super::input::InputSet;
use super::zonotope::ZonotopeForm;
use crate::model::System;
use crate::polytope::split::Halving;
use crate::polytope::HalfSpace;
use crate::polytope::{self, AffineMap, Norm, Polytope, PolytopeError, VPoly};
use crate::polytope::{FULLDIM_TOL, VERTEX_FEAS_TOL, VERTEX_TIGHT_TOL};
use nalgebra::DMatrix;
use std::sync::OnceLock;

/// Input sets of systems whose lifted dimension `n + m` exceeds this (and with at most 2 inputs)
/// are projected by support LPs ([`VPoly::project_by_support`]) instead of from the lifted
/// set's vertices, whose number grows with the product of the cell's and U's; with 3 inputs,
/// a lifted set too complex to enumerate is projected from its H-form.
const MAX_LIFTED_INPUT_SET_DIM: usize = 7;

/// Input sets of systems of at most this state dimension are computed in state space, as
/// `{u ∈ U : B u ∈ X^k ⊕ (−(A X^j + f))}`: the Minkowski sum is the projection of the
/// `2n`-dimensional `X^k × X^j`, onto at most 2 coordinates the hull of its projected vertices,
/// and U is cut by its facets with no lifted clip at all (river_boat at order 1: 2.7 s → 0.7 s).
/// Onto 3 coordinates the projection needs Fourier–Motzkin steps, and the lifted clip of
/// `U × X^j` is cheaper (mpt_pwa3d at order 2: 2.8 s that way, 10.9 s through the sum).
/// 1-D systems keep the lifted path: it is as cheap there, and their input sets keep the
/// representation (row order) that committed outputs have.
const MINKOWSKI_INPUT_SET_DIMS: std::ops::RangeInclusive<usize> = 2..=2;

/// State dimensions whose input sets (with at most 2 inputs) are first tried as the
/// projection of the lifted set by walked support LPs (`VPoly::project_by_walk`): a dozen
/// small LPs instead of the clip of `U × X^j`, whose vertices are the product of U's and the
/// cell's (r21, 4-D with 2 inputs, at order 2: the clip was nine tenths of the build). The
/// planar dimensions keep the Minkowski path and the clip, which their cross-checks pin.
const WALK_INPUT_SET_DIMS: std::ops::RangeFrom<usize> = 3..;

/// The most coordinates (inputs and states) of a lifted set that the walk takes.
const MAX_WALK_INPUT_SET_DIM: usize = 8;

/// How many times `FULLDIM_TOL` (× scale) a point must lie inside a box cell and a pre-set
/// for [`Engine::deep_point`] to decide their meet without a clip: well above the clip's own
/// test, so the two agree whatever the rounding.
const MEET_CERTIFICATE_DEPTH: f64 = 10.0;

/// Most steps of [`Engine::deep_point`] towards a point deep in a box cell and a pre-set
/// (on carts4d each of the first four certified a share of the pairs, the fourth 3 %).
const MEET_CERTIFICATE_STEPS: usize = 4;

/// The least state dimension at which modes of the axis form take the interval path
/// (`axis.rs`); below, the planar backend or the cheap 1-D lifted path serve.
const AXIS_MIN_DIM: usize = 3;

/// The engine-backed cell: its vertex-and-facet form, the canonical polytope and its box.
#[derive(Debug, Clone)]
pub struct EngineCell {
    /// Canonical form.
    pub poly: Polytope,
    /// Bounding box.
    pub lo: Vec<f64>,
    /// Bounding box.
    pub hi: Vec<f64>,
    /// Facets and vertices.
    pub v: VPoly,
    /// The cell is the box `[lo, hi]` (its rows bound one axis each).
    is_box: bool,
    /// Per mode of a disturbed system, the dilated target `self ⊕ (−E_i W)` of the input sets
    /// towards this cell, computed on first use (empty for an undisturbed system; a slot
    /// stays empty for a mode whose `E_i` is zero).
    dilated: Vec<OnceLock<VPoly>>,
}

impl EngineCell {
    fn new(v: VPoly, modes: usize) -> EngineCell {
        let (lo, hi) = v.bbox();
        let poly = v.polytope();
        EngineCell {
            is_box: poly.axis_box().is_some(),
            poly,
            lo,
            hi,
            v,
            dilated: (0..modes).map(|_| OnceLock::new()).collect(),
        }
    }
}

/// A mode's data prepared for the engine.
#[derive(Debug, Clone)]
struct EngineMode {
    map: AffineMap,
    /// `B = 0` (or no inputs): input sets are U itself.
    b_zero: bool,
    /// The matrix of the pre-sets' input: `B`, or `[B E]` when the system is disturbed.
    pre_b: DMatrix<f64>,
    /// `pre_b = 0` (or no such input): pre-sets need no projection.
    pre_zero: bool,
    /// `E` when the system is disturbed and `E` is not zero.
    e: Option<DMatrix<f64>>,
    /// Box of `B U` (of `B U ⊕ E W` when disturbed).
    bu_lo: Vec<f64>,
    bu_hi: Vec<f64>,
    /// Rows of `Pre_i(X)` (`None`: empty).
    pre_x: Option<Vec<HalfSpace>>,
    /// The mode's axis form, for pre-sets and input sets of box cells by interval arithmetic
    /// (`axis.rs`); only in 3-D and up, where the lifted clips it replaces are costly.
    axis: Option<AxisForm>,
    /// The mode's slabs, for input sets between box cells without a projection
    /// (`zonotope.rs`); only in 3-D and up (2-D takes its Minkowski sum of polygons).
    zono: Option<ZonotopeForm>,
}

/// The general backend (any dimension).
#[derive(Debug, Clone)]
pub struct Engine {
    modes: Vec<EngineMode>,
    domains: Vec<Polytope>,
    x: VPoly,
    x_facets: Vec<HalfSpace>,
    /// U as a vertex-and-facet polytope (`None` when there are no inputs).
    u_v: Option<VPoly>,
    /// The input of the pre-sets: U, or `U × W` when the system is disturbed (`None` when
    /// that has no coordinates).
    pre_in: Option<VPoly>,
    /// W, when the system is disturbed.
    w_v: Option<VPoly>,
    /// The number of dilated targets a cell keeps: the modes, when a mode has `E ≠ 0`.
    dilated_slots: usize,
    input: InputSet,
    scale: f64,
    grid: f64,
}

impl Engine {
    /// Prepares a system of any dimension (X and U must be bounded, as the front end checks).
    pub fn new(sys: &System) -> GResult<Engine> {
        let n = sys.x.dim();
        // The scale of every tolerance: X's box, from X's rows alone (X is bounded).
        let x0 = VPoly::from_bounded_rows(&sys.x, 1.0)?.ok_or(PolytopeError::Empty)?;
        let (lo, hi) = x0.bbox();
        let scale = crate::polytope::system_scale(&lo, &hi);
        let x = VPoly::from_bounded_rows(&sys.x, scale)?.ok_or(PolytopeError::Empty)?;
        let bounded = |p: &Polytope| -> GResult<Option<VPoly>> {
            if p.dim() == 0 {
                return Ok(None);
            }
            Ok(Some(
                VPoly::from_bounded_rows(p, scale)?.ok_or(PolytopeError::Empty)?,
            ))
        };
        let m = sys.u.dim();
        let u_v = bounded(&sys.u)?;
        let (eps, tol) = (polytope_eps(scale), FULLDIM_TOL * scale);
        let input = InputSet::new(&sys.u, eps, tol)?;
        // Pre-sets see the disturbance as an input: the lifted system's `U × W` and `[B E]`.
        let lifted = match (&sys.disturbance, sys.lifted()) {
            (Some(_), None) => {
                return Err(PolytopeError::Solver(
                    "the lifted input set U × W could not be formed".into(),
                ))
            }
            (_, l) => l,
        };
        let pre_sys = lifted.as_ref().unwrap_or(sys);
        let pre_in = bounded(&pre_sys.u)?;
        let pre_verts = match &lifted {
            Some(l) => InputSet::new(&l.u, eps, tol)?.verts,
            None => input.verts.clone(),
        };
        let w_v = match &sys.disturbance {
            Some(d) => bounded(&d.w)?,
            None => None,
        };
        let mut modes = Vec::with_capacity(sys.modes.len());
        for (i, md) in sys.modes.iter().enumerate() {
            let map = md.map.clone();
            let b_zero = m == 0 || map.b.iter().all(|v| *v == 0.0);
            let pre_b = pre_sys.modes[i].map.b.clone();
            let pre_zero = pre_b.ncols() == 0 || pre_b.iter().all(|v| *v == 0.0);
            let e = sys.e(i).filter(|e| e.iter().any(|v| *v != 0.0)).cloned();
            let (mut bu_lo, mut bu_hi) = (vec![0.0; n], vec![0.0; n]);
            if !pre_zero {
                for r in 0..n {
                    let vals = pre_verts
                        .iter()
                        .map(|u| (0..u.len()).map(|j| pre_b[(r, j)] * u[j]).sum::<f64>());
                    bu_lo[r] = vals.clone().fold(f64::INFINITY, f64::min);
                    bu_hi[r] = vals.fold(f64::NEG_INFINITY, f64::max);
                }
            }
            modes.push(EngineMode {
                map,
                b_zero,
                pre_b,
                pre_zero,
                e,
                bu_lo,
                bu_hi,
                pre_x: None,
                axis: (n >= AXIS_MIN_DIM)
                    .then(|| AxisForm::new(sys, i, scale))
                    .flatten(),
                zono: ZonotopeForm::new(sys, i, &input.verts),
            });
        }
        let dilated_slots = if modes.iter().any(|md| md.e.is_some()) {
            modes.len()
        } else {
            0
        };
        let mut e = Engine {
            modes,
            domains: sys.modes.iter().map(|m| m.domain.clone()).collect(),
            x_facets: x.facets(),
            x,
            u_v,
            pre_in,
            w_v,
            dilated_slots,
            input,
            scale,
            grid: KEY_GRID * scale,
        };
        for i in 0..e.modes.len() {
            let x = e.x.clone();
            let pre = e.pre_rows(i, &x)?;
            e.modes[i].pre_x = pre;
        }
        Ok(e)
    }

    /// Rows of `Pre_i(Y)` (`None`: empty).
    fn pre_rows(&self, mode: usize, y: &VPoly) -> GResult<Option<Vec<HalfSpace>>> {
        let md = &self.modes[mode];
        let n = y.dim();
        // Z = Y ⊕ (−B U), or Y ⊕ (−[B E] (U × W)) when disturbed.
        let z = match (&self.pre_in, md.pre_zero) {
            (Some(s), false) => minkowski_neg(y, s, &md.pre_b)?,
            _ => y.clone(),
        };
        let feas = VERTEX_FEAS_TOL * self.scale;
        let mut rows = Vec::new();
        for HalfSpace { a: h, b: g } in z.facets() {
            let a: Vec<f64> = (0..n)
                .map(|c| (0..n).map(|r| h[r] * md.map.a[(r, c)]).sum())
                .collect();
            let b = g - (0..n).map(|r| h[r] * md.map.f[r]).sum::<f64>();
            if a.iter().all(|v| v.abs() <= polytope::CONST_ROW_TOL) {
                if b < -feas {
                    return Ok(None);
                }
                continue;
            }
            rows.push(HalfSpace::new(a, b));
        }
        Ok(Some(rows))
    }

    /// Does a ball of [`MEET_CERTIFICATE_DEPTH`] × `FULLDIM_TOL` × scale lie inside the box
    /// cell `c` and every row of `pre`? Then `c ∩ pre` is full-dimensional with that margin,
    /// which is the clip's answer (its own test is at `FULLDIM_TOL`), and no clip is needed.
    /// The ball's centre starts at the box's centre and steps past the most violated row
    /// (then back into the box) at most [`MEET_CERTIFICATE_STEPS`] times; only the last
    /// point's check decides, so a miss costs a clip, never a wrong answer. Most candidate
    /// pairs of a refinement's box cells meet (97 % on carts4d) and the clip was a third of
    /// its time; the centre alone certified 12 % of the pairs, the steps 74 %.
    fn deep_point(&self, c: &EngineCell, pre: &[HalfSpace]) -> bool {
        let need = MEET_CERTIFICATE_DEPTH * FULLDIM_TOL * self.scale;
        let (lo, hi): (Vec<f64>, Vec<f64>) =
            c.lo.iter()
                .zip(&c.hi)
                .map(|(l, h)| (l + need, h - need))
                .unzip();
        if lo.iter().zip(&hi).any(|(l, h)| l >= h) {
            return false;
        }
        let norms: Vec<f64> = pre
            .iter()
            .map(|h| h.a.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect();
        let mut x: Vec<f64> = lo.iter().zip(&hi).map(|(l, h)| 0.5 * (l + h)).collect();
        for step in 0..=MEET_CERTIFICATE_STEPS {
            // The row whose margin at x falls shortest of `need`, if any.
            let mut worst: Option<(f64, usize)> = None;
            for (i, (HalfSpace { a, b }, norm)) in pre.iter().zip(&norms).enumerate() {
                let ax: f64 = a.iter().zip(&x).map(|(p, q)| p * q).sum();
                let short = (b - ax) / norm - need;
                if short.is_nan() {
                    // A row without a normal, or a point lost to overflow: no certificate.
                    return false;
                }
                if short <= 0.0 && worst.is_none_or(|(w, _)| short < w) {
                    worst = Some((short, i));
                }
            }
            let Some((short, i)) = worst else {
                return true;
            };
            if step == MEET_CERTIFICATE_STEPS {
                break;
            }
            // Past the row by `need` more than its margin, then into the shrunk box.
            let (a, norm) = (&pre[i].a, norms[i]);
            for k in 0..x.len() {
                x[k] = (x[k] + (short - need) * a[k] / norm).clamp(lo[k], hi[k]);
            }
        }
        false
    }

    fn cell(&self, v: Option<VPoly>) -> Option<EngineCell> {
        v.map(|v| EngineCell::new(v, self.dilated_slots))
    }

    /// The dilated target `to ⊕ (−E_i W)` of the input sets of mode `mode` towards `to`
    /// (`None`: the mode is undisturbed, the target is `to` itself), computed once per cell.
    fn dilated<'c>(&self, mode: usize, to: &'c EngineCell) -> GResult<Option<&'c VPoly>> {
        let (Some(e), Some(w)) = (&self.modes[mode].e, &self.w_v) else {
            return Ok(None);
        };
        let Some(slot) = to.dilated.get(mode) else {
            return Ok(None);
        };
        if slot.get().is_none() {
            // Two threads may both compute it; the result is the same, the first one is kept.
            let _ = slot.set(minkowski_neg(&to.v, w, e)?);
        }
        Ok(slot.get())
    }
}

/// Appends the rows of `U × X^j` in `(u, x)` order to the target's rows of a lifted input set.
fn lifted_rows(rows: &mut Vec<HalfSpace>, u: &VPoly, from: &VPoly, m: usize, n: usize) {
    for HalfSpace { a: h, b: g } in u.facets() {
        let mut a = h;
        a.resize(m + n, 0.0);
        rows.push(HalfSpace::new(a, g));
    }
    for HalfSpace { a: h, b: g } in from.facets() {
        let mut a = vec![0.0; m];
        a.extend(h);
        rows.push(HalfSpace::new(a, g));
    }
}

/// `Y ⊕ (−M S)`: the projection onto y of the invertible linear image `(y, s) ↦ (y − M s, s)`
/// of `Y × S`.
fn minkowski_neg(y: &VPoly, s: &VPoly, mat: &DMatrix<f64>) -> GResult<VPoly> {
    let (n, m) = (y.dim(), s.dim());
    let d = n + m;
    let (mut fwd, mut inv) = (vec![0.0; d * d], vec![0.0; d * d]);
    for k in 0..d {
        fwd[k * d + k] = 1.0;
        inv[k * d + k] = 1.0;
    }
    for r in 0..n {
        for j in 0..m {
            fwd[r * d + n + j] = -mat[(r, j)];
            inv[r * d + n + j] = mat[(r, j)];
        }
    }
    let lifted = y.product(s).affine_image(&fwd, &inv, &vec![0.0; d]);
    lifted.project(n)?.ok_or(PolytopeError::Empty)
}

/// The on-the-line tolerance of the input-set helper at this scale.
fn polytope_eps(scale: f64) -> f64 {
    super::planar::PLANAR_EPS * scale
}

impl Backend for Engine {
    type C = EngineCell;
    type Pre = Vec<HalfSpace>;

    fn dim(&self) -> usize {
        self.x.dim()
    }

    fn grid(&self) -> f64 {
        self.grid
    }

    fn x_volume(&self) -> GResult<f64> {
        Ok(self.x.volume())
    }

    fn mode_cell(&self, mode: usize) -> GResult<Option<EngineCell>> {
        Ok(self.cell(self.x.clip(&self.domains[mode].half_spaces())?))
    }

    fn clip(&self, c: &EngineCell, rows: &[HalfSpace]) -> GResult<Option<EngineCell>> {
        Ok(self.cell(c.v.clip(rows)?))
    }

    fn inside(&self, c: &EngineCell, p: &Polytope) -> GResult<bool> {
        Ok(c.v.inside(p))
    }

    fn bbox(&self, c: &EngineCell) -> (Vec<f64>, Vec<f64>) {
        (c.lo.clone(), c.hi.clone())
    }

    fn image_box(&self, mode: usize, c: &EngineCell) -> (Vec<f64>, Vec<f64>) {
        // Exact: the box of the mapped vertices, plus the box of B U.
        let md = &self.modes[mode];
        let n = c.lo.len();
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        for v in c.v.vertices() {
            for r in 0..n {
                let y = (0..n).map(|k| md.map.a[(r, k)] * v[k]).sum::<f64>() + md.map.f[r];
                lo[r] = lo[r].min(y);
                hi[r] = hi[r].max(y);
            }
        }
        for r in 0..n {
            lo[r] += md.bu_lo[r];
            hi[r] += md.bu_hi[r];
        }
        (lo, hi)
    }

    fn image_dependent_axes(&self, mode: usize) -> Vec<bool> {
        let a = &self.modes[mode].map.a;
        (0..a.nrows())
            .map(|r| (0..a.ncols()).any(|c| a[(r, c)] != 0.0))
            .collect()
    }

    fn pre(&self, mode: usize, c: &EngineCell) -> GResult<Option<Vec<HalfSpace>>> {
        match &self.modes[mode].axis {
            Some(ax) if c.is_box => Ok(ax.pre_rows(&c.lo, &c.hi)),
            _ => self.pre_rows(mode, &c.v),
        }
    }

    fn meet(&self, c: &EngineCell, pre: &Vec<HalfSpace>) -> GResult<Option<EngineCell>> {
        Ok(self.cell(c.v.clip(pre)?))
    }

    fn meets(&self, c: &EngineCell, pre: &Vec<HalfSpace>) -> GResult<bool> {
        if c.is_box && self.deep_point(c, pre) {
            return Ok(true);
        }
        Ok(c.v.clip(pre)?.is_some())
    }

    fn input_set(&self, mode: usize, from: &EngineCell, to: &EngineCell) -> GResult<Polytope> {
        let md = &self.modes[mode];
        let Some(u) = &self.u_v else {
            return Ok(self.input.u.clone());
        };
        if md.b_zero {
            return Ok(self.input.u.clone());
        }
        if let (Some(ax), true) = (&md.axis, from.is_box && to.is_box) {
            if let Some(v) = ax.input_set((&from.lo, &from.hi), (&to.lo, &to.hi)) {
                return Ok(v);
            }
        }
        if let (Some(z), true) = (&md.zono, from.is_box && to.is_box) {
            // When the cut is not full-dimensional, the paths below decide.
            let (p, full) = self
                .input
                .cut(&z.rows((&from.lo, &from.hi), (&to.lo, &to.hi)))?;
            if full {
                return Ok(p);
            }
        }
        let (n, m) = (from.v.dim(), u.dim());
        // A disturbed mode reaches X^k for some w exactly when its undisturbed successor
        // reaches X^k ⊕ (−E W).
        let dilated = self.dilated(mode, to)?;
        let target = dilated.unwrap_or(&to.v);
        if MINKOWSKI_INPUT_SET_DIMS.contains(&n) {
            // V = {u ∈ U : B u ∈ S} with S = T ⊕ (−(A X^j + f)) in state space.
            let s = minkowski_neg(target, &from.v, &md.map.a)?;
            let rows: Vec<HalfSpace> = s
                .facets()
                .into_iter()
                .map(|HalfSpace { a: h, b: g }| {
                    let a = (0..m)
                        .map(|j| (0..n).map(|r| h[r] * md.map.b[(r, j)]).sum::<f64>())
                        .collect();
                    let b = g - (0..n).map(|r| h[r] * md.map.f[r]).sum::<f64>();
                    HalfSpace::new(a, b)
                })
                .collect();
            let (p, full) = self.input.cut(&rows)?;
            if full {
                return Ok(p);
            }
        }
        // (U × X^j) ∩ {h · (A x + B u + f) <= g for the facets (h, g) of X^k}, in (u, x) order.
        let mut rows = Vec::new();
        for HalfSpace { a: h, b: g } in target.facets() {
            let mut a = Vec::with_capacity(m + n);
            a.extend((0..m).map(|j| (0..n).map(|r| h[r] * md.map.b[(r, j)]).sum::<f64>()));
            a.extend((0..n).map(|c| (0..n).map(|r| h[r] * md.map.a[(r, c)]).sum::<f64>()));
            let b = g - (0..n).map(|r| h[r] * md.map.f[r]).sum::<f64>();
            rows.push(HalfSpace::new(a, b));
        }
        if m <= 2 && WALK_INPUT_SET_DIMS.contains(&n) && n + m <= MAX_WALK_INPUT_SET_DIM {
            // The projection of the lifted set by support LPs, walked from one optimum to the
            // next; when the walk gives up, or the set has no interior, the clip below decides.
            let mut all = rows.clone();
            lifted_rows(&mut all, u, &from.v, m, n);
            match VPoly::project_by_walk(&all, m, self.scale) {
                Ok(Some(v)) => return Ok(v.polytope()),
                Ok(None) | Err(PolytopeError::TooComplex { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        let lifted = if n + m <= MAX_LIFTED_INPUT_SET_DIM || m > 2 {
            match u.product(&from.v).clip(&rows) {
                Ok(Some(l)) => match l.project(m) {
                    Ok(Some(v)) => return Ok(v.polytope()),
                    Ok(None) => Ok(()),
                    Err(e) => Err(e),
                },
                Ok(None) => Ok(()),
                Err(e) => Err(e),
            }
        } else {
            Err(PolytopeError::TooComplex {
                op: "input set",
                dim: n + m,
            })
        };
        match lifted {
            Ok(()) => {}
            Err(PolytopeError::TooComplex { .. }) if m <= 2 => {
                lifted_rows(&mut rows, u, &from.v, m, n);
                if let Some(v) = VPoly::project_by_support(&rows, m, self.scale)? {
                    return Ok(v.polytope());
                }
            }
            // three inputs: the H-form below
            Err(PolytopeError::TooComplex { .. }) => {}
            Err(e) => return Err(e),
        }
        // A lower-dimensional input set (the lifted set has no interior, e.g. an input pinned by
        // a row of B that the target's face fixes): the exact projection of the H-form.
        match dilated {
            Some(t) => polytope::input_set(&from.poly, &md.map, &self.input.u, &t.polytope()),
            None => polytope::input_set(&from.poly, &md.map, &self.input.u, &to.poly),
        }
    }

    fn exits(&self, mode: usize, c: &EngineCell) -> GResult<Vec<Polytope>> {
        let md = &self.modes[mode];
        let n = c.lo.len();
        exits_by_rows(&self.x_facets, &self.input, |g, h| {
            let ga: Vec<f64> = (0..n)
                .map(|k| (0..n).map(|r| g[r] * md.map.a[(r, k)]).sum())
                .collect();
            let max =
                c.v.vertices()
                    .iter()
                    .map(|v| ga.iter().zip(v).map(|(a, b)| a * b).sum::<f64>())
                    .fold(f64::NEG_INFINITY, f64::max);
            let mut cr = h - (0..n).map(|r| g[r] * md.map.f[r]).sum::<f64>() - max;
            if let (Some(e), Some(w)) = (&md.e, &self.w_v) {
                // Some w pushes the successor towards the row by `max_w g · E w`.
                let ge: Vec<f64> = (0..e.ncols())
                    .map(|j| (0..n).map(|r| g[r] * e[(r, j)]).sum())
                    .collect();
                cr -= w
                    .vertices()
                    .iter()
                    .map(|v| ge.iter().zip(v).map(|(a, b)| a * b).sum::<f64>())
                    .fold(f64::NEG_INFINITY, f64::max);
            }
            let gb: Vec<f64> = (0..md.map.b.ncols())
                .map(|j| (0..n).map(|r| g[r] * md.map.b[(r, j)]).sum())
                .collect();
            HalfSpace::new(gb, cr)
        })
    }

    fn pre_x(&self, mode: usize) -> Option<&[HalfSpace]> {
        self.modes[mode].pre_x.as_deref()
    }

    fn within(&self, c: &EngineCell, rows: &[HalfSpace]) -> bool {
        let tol = VERTEX_TIGHT_TOL * self.scale;
        rows.iter().all(|HalfSpace { a, b }| {
            let nrm = a.iter().map(|v| v * v).sum::<f64>().sqrt();
            c.v.vertices()
                .iter()
                .all(|v| (a.iter().zip(v).map(|(x, y)| x * y).sum::<f64>() - b) / nrm <= tol)
        })
    }

    fn key(&self, c: &EngineCell) -> Vec<i64> {
        let q = self.grid;
        let mut k = Vec::with_capacity(c.poly.n_rows() * (c.poly.dim() + 1));
        for HalfSpace { a, b } in c.poly.half_spaces() {
            k.extend(a.iter().map(|v| super::planar::quant(*v, q)));
            k.push(super::planar::quant(b, q));
        }
        k
    }

    fn diam(&self, c: &EngineCell, norm: Norm) -> GResult<f64> {
        Ok(c.v.diameter(norm == Norm::Euclid))
    }

    fn volume(&self, c: &EngineCell) -> GResult<f64> {
        Ok(c.v.volume())
    }

    fn polytope(&self, c: &EngineCell) -> GResult<Polytope> {
        Ok(c.poly.clone())
    }

    fn vertices(&self, c: &EngineCell) -> GResult<Vec<Vec<f64>>> {
        Ok(c.v.vertices().to_vec())
    }
}

/// The split policy's view of engine cells: a cut clips the vertex-and-facet form.
impl Halving for Engine {
    type Cell = EngineCell;

    fn extent(&self, c: &EngineCell) -> GResult<(Vec<f64>, Vec<f64>)> {
        Ok((c.lo.clone(), c.hi.clone()))
    }

    fn diameter(&self, c: &EngineCell, norm: Norm) -> GResult<f64> {
        self.diam(c, norm)
    }

    fn cut(&self, c: &EngineCell, axis: usize, at: f64) -> GResult<[Option<EngineCell>; 2]> {
        let n = c.lo.len();
        let mut a = vec![0.0; n];
        a[axis] = 1.0;
        let neg: Vec<f64> = a.iter().map(|v| -v).collect();
        Ok([
            self.cell(c.v.clip(&[HalfSpace::new(a, at)])?),
            self.cell(c.v.clip(&[HalfSpace::new(neg, -at)])?),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The meet's certificate against the clip, on random box cells of a 4-D system and the
    /// pre-sets of random box targets: whenever it certifies a meet, the clip finds the
    /// intersection full-dimensional, and it certifies most of the meets the clip finds.
    #[test]
    fn the_meet_certificate_agrees_with_the_clip() {
        let src = "system s { state p1 in [-1, 1], v1 in [-1, 1], p2 in [-1, 1], v2 in [-1, 1]; \
            input u1 in [-1, 1], u2 in [-1, 1]; mode m on { -1 <= p1 <= 1 } { \
            x' = [1 0.1 0 0; -0.1 1 0.1 0; 0 0 1 0.1; 0.1 0 -0.1 1] x \
            + [0 0; 0.1 0; 0 0; 0 0.1] u; } }";
        let p = crate::lower::compile_str("t.pwa", src).expect("compiles");
        let e = Engine::new(&p.systems[0]).expect("an engine");
        let mut unit = crate::polytope::uniform(0x2545_f491_4f6c_dd1d);
        let a = &p.systems[0].modes[0].map.a;
        let cell = |lo: &[f64], w: f64| {
            let lo: Vec<f64> = lo.iter().map(|l| l.clamp(-1.0, 1.0 - w)).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + w).collect();
            let v = VPoly::from_bounded_rows(&Polytope::from_box(&lo, &hi).expect("a box"), 1.0)
                .expect("vertices")
                .expect("not empty");
            e.cell(Some(v)).expect("a cell")
        };
        let (mut meets, mut certified) = (0, 0);
        for _ in 0..400 {
            // A source box and a target box near the image of its centre, so that many meet.
            let lo: Vec<f64> = (0..4).map(|_| -1.0 + 1.75 * unit()).collect();
            let c = cell(&lo, 0.25);
            let mid: Vec<f64> = lo.iter().map(|l| l + 0.125).collect();
            let near: Vec<f64> = (0..4)
                .map(|r| (0..4).map(|k| a[(r, k)] * mid[k]).sum::<f64>() - 0.125)
                .map(|v| v + 1.2 * (unit() - 0.5))
                .collect();
            let t = cell(&near, 0.25);
            let Some(pre) = e.pre(0, &t).expect("a pre-set") else {
                continue;
            };
            let clip = c.v.clip(&pre).expect("a clip").is_some();
            let deep = e.deep_point(&c, &pre);
            assert!(!deep || clip, "certified a meet the clip does not find");
            meets += usize::from(clip);
            certified += usize::from(deep);
        }
        assert!(
            (30..=370).contains(&meets),
            "{meets} of 400 pairs meet: the test needs both kinds"
        );
        assert!(
            2 * certified >= meets,
            "{certified} of {meets} meets certified"
        );
    }
}
