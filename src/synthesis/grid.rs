//! Grid classes (`inputs grid K`, docs/semantics.md "Controllers"): the cells `G` of a
//! K-per-axis grid of U's bounding box, each with its successors among a cell's transitions,
//! decided exactly. The paths, fastest first: the 2-D exact path (`PlanarPath`: a Minkowski
//! sum and a hull, no LP; a margin certificate, `polytope::meet`, before its exact test), interval arithmetic where every set is a box (`box_classes`),
//! vertex clipping in u-space for up to [`MAX_VERTEX_CLASS_INPUTS`] inputs (`UClip`), and the
//! general LP / projection test (`grid_successor`), which the others are cross-checked with.

use super::box_classes::{self, BoxCell, Meet};
use super::classes::{meets, InputClass, Overlap};
use super::uclip::UClip;
use super::Result;
use crate::abstraction::{Abstraction, Cell};
use crate::model::System;
use crate::polytope::meet::{meet_by_margin, MeetShape};
use crate::polytope::polygon::{bbox_of, hull, minkowski, Polygon, P2, PLANAR_EPS};
use crate::polytope::{
    boxes_apart, lifted_transition_full_dim, pre_within_full_dim, AffineMap, BoxBounds, HalfSpace,
    Polytope,
};
use std::sync::Arc;

/// How many input grids [`input_grid`] remembers (the oldest is forgotten first): a
/// refinement asks for the task's grid and its finer ones, `K · 2^l`, again at every round
/// and every level of its joining.
const REMEMBERED_GRIDS: usize = 16;

/// The grids [`input_grid`] built, keyed by U's rows (their bits) and K.
type GridMemo = Vec<((Vec<u64>, usize), Vec<Arc<Polytope>>)>;

static GRIDS: std::sync::Mutex<GridMemo> = std::sync::Mutex::new(Vec::new());

/// The cells of a K-per-axis grid of U's bounding box, intersected with U; only the
/// full-dimensional ones, axis 0 varying slowest. With no inputs, U itself.
///
/// A grid is built once per U and K and then remembered (its LPs cost far more than the
/// classes of the few cells a refinement round touches); the cells are the same values,
/// whoever asks first.
pub fn input_grid(u: &Polytope, k: usize) -> Result<Vec<Arc<Polytope>>> {
    let key = (
        std::iter::once(u.dim() as u64)
            .chain(u.a().iter().chain(u.b().iter()).map(|v| v.to_bits()))
            .collect::<Vec<u64>>(),
        k,
    );
    // A poisoned lock only means another thread panicked while holding it: the grids it
    // holds are complete (each is pushed whole).
    let remembered = |memo: &GridMemo| {
        memo.iter()
            .find(|(kk, _)| *kk == key)
            .map(|(_, g)| g.clone())
    };
    if let Some(g) = remembered(&GRIDS.lock().unwrap_or_else(|e| e.into_inner())) {
        return Ok(g);
    }
    let grid = build_input_grid(u, k)?;
    let mut memo = GRIDS.lock().unwrap_or_else(|e| e.into_inner());
    if remembered(&memo).is_none() {
        if memo.len() == REMEMBERED_GRIDS {
            memo.remove(0);
        }
        memo.push((key, grid.clone()));
    }
    Ok(grid)
}

/// [`input_grid`], built.
fn build_input_grid(u: &Polytope, k: usize) -> Result<Vec<Arc<Polytope>>> {
    if k == 0 {
        return Err(super::SynthesisError::EmptyGrid(k));
    }
    let m = u.dim();
    if m == 0 {
        return Ok(vec![Arc::new(u.clone())]);
    }
    let bb = u.bounding_box()?;
    let mut out = Vec::new();
    let mut idx = vec![0usize; m];
    loop {
        let mut lo = vec![0.0; m];
        let mut hi = vec![0.0; m];
        for a in 0..m {
            let w = (bb.hi[a] - bb.lo[a]) / k as f64;
            lo[a] = bb.lo[a] + w * idx[a] as f64;
            // The last cell ends exactly at the bound, so that the grid covers U.
            hi[a] = if idx[a] + 1 == k {
                bb.hi[a]
            } else {
                bb.lo[a] + w * (idx[a] + 1) as f64
            };
        }
        let g = Polytope::from_box(&lo, &hi)?.intersect(u)?;
        if g.is_full_dim()? {
            out.push(Arc::new(g.remove_redundancy()?));
        }
        // Odometer, last axis fastest.
        let mut a = m;
        loop {
            if a == 0 {
                return Ok(out);
            }
            a -= 1;
            idx[a] += 1;
            if idx[a] < k {
                break;
            }
            idx[a] = 0;
        }
    }
}

/// The grid classes of one cell: per grid cell G, its successors among the cell's
/// transitions, decided exactly (see the module docs).
pub fn grid_classes(
    system: &System,
    abs: &Abstraction,
    cell: &Cell,
    ts: &[usize],
    grid: &[Arc<Polytope>],
) -> Result<Vec<InputClass>> {
    grid_classes_with(system, abs, cell, ts, grid, true)
}

/// [`grid_classes`], with the fast paths (`fast`: the 2-D path, and interval arithmetic where
/// every set is a box) or always the general LP / projection path (to cross-check them).
pub fn grid_classes_with(
    system: &System,
    abs: &Abstraction,
    cell: &Cell,
    ts: &[usize],
    grid: &[Arc<Polytope>],
    fast: bool,
) -> Result<Vec<InputClass>> {
    grid_classes_at(system, abs, cell, ts, &GridCells::new(grid), fast, None)
}

/// An input grid's cells with their boxes (when every cell is one), found once per
/// computation of classes rather than once per cell.
pub(super) struct GridCells<'g> {
    cells: &'g [Arc<Polytope>],
    boxes: Option<Vec<box_classes::Iv>>,
}

impl<'g> GridCells<'g> {
    /// The grid `cells`, with their boxes.
    pub(super) fn new(cells: &'g [Arc<Polytope>]) -> GridCells<'g> {
        GridCells {
            cells,
            boxes: box_classes::grid_boxes(cells),
        }
    }
}

/// The vertices of the cells of a 2-D abstraction, for the 2-D grid path: each cell is the
/// target of many transitions, so its vertices are found once, when first needed.
pub(super) struct LazyVertices {
    cells: Vec<std::sync::OnceLock<Result<Vec<P2>>>>,
}

impl LazyVertices {
    pub(super) fn new(abs: &Abstraction) -> LazyVertices {
        LazyVertices {
            cells: abs
                .cells
                .iter()
                .map(|_| std::sync::OnceLock::new())
                .collect(),
        }
    }

    fn get(&self, abs: &Abstraction, k: usize) -> Result<&[P2]> {
        self.cells[k]
            .get_or_init(|| {
                Ok(abs.cells[k]
                    .poly
                    .vertices()?
                    .iter()
                    .map(|v| [v[0], v[1]])
                    .collect())
            })
            .as_ref()
            .map(Vec::as_slice)
            .map_err(Clone::clone)
    }
}

/// [`grid_classes_with`], with the cells' vertices already computed (or `None`: computed
/// here, per transition).
pub(super) fn grid_classes_at(
    system: &System,
    abs: &Abstraction,
    cell: &Cell,
    ts: &[usize],
    grid: &GridCells,
    fast: bool,
    vertices: Option<&LazyVertices>,
) -> Result<Vec<InputClass>> {
    let paths = CellPaths::new(system, abs, cell, ts, grid, fast, vertices)?;
    let mut classes = Vec::with_capacity(grid.cells.len());
    for (gi, g) in grid.cells.iter().enumerate() {
        classes.push(paths.class(gi, g)?);
    }
    Ok(classes)
}

/// What the grid classes of one cell share, found once per cell: the mode's map (lifted by
/// `E` with a disturbance) and the fast paths that apply (see [`grid_classes_with`]).
struct CellPaths<'a> {
    system: &'a System,
    abs: &'a Abstraction,
    cell: &'a Cell,
    ts: &'a [usize],
    vertices: Option<&'a LazyVertices>,
    /// `[A, B E, f]` with a disturbance (the mode's map is used without one).
    lifted_map: Option<AffineMap>,
    /// The 2-D exact path.
    planar: Option<PlanarPath>,
    /// On the 2-D path with a disturbance: the vertices of `−E W`.
    neg_ew: Option<Vec<P2>>,
    /// Where every input set, exit and grid cell is a box: interval arithmetic (`box_classes`),
    /// and none of the LP-found boxes and vertex forms below.
    boxy: Option<(&'a [box_classes::Iv], BoxCell)>,
    /// Off the planar path, input set and grid boxes, found once: apart boxes need no LP.
    input_boxes: Vec<Option<BoxBounds>>,
    grid_boxes: Vec<Option<BoxBounds>>,
    /// Outside the planar path, with at most `MAX_VERTEX_CLASS_INPUTS` inputs: the input sets and
    /// exits with their vertices, found once per cell, so that `G ∩ V` is decided by clipping
    /// V's vertices with G's few rows instead of two LPs per pair (see `UClip`).
    uclip: Option<UClip>,
    /// The slack within which a grid cell's and an input set's boxes count as apart.
    apart_tol: f64,
}

impl<'a> CellPaths<'a> {
    fn new(
        system: &'a System,
        abs: &'a Abstraction,
        cell: &'a Cell,
        ts: &'a [usize],
        grid: &'a GridCells,
        fast: bool,
        vertices: Option<&'a LazyVertices>,
    ) -> Result<CellPaths<'a>> {
        let lifted_map = system
            .e(cell.mode)
            .map(|e| lift_map(&system.modes[cell.mode].map, e));
        let map = lifted_map.as_ref().unwrap_or(&system.modes[cell.mode].map);
        let planar = if fast {
            PlanarPath::new(system, map, &cell.poly)?
        } else {
            None
        };
        let neg_ew: Option<Vec<P2>> =
            match (&planar, system.disturbance.as_ref(), system.e(cell.mode)) {
                (Some(_), Some(d), Some(e)) => Some(
                    d.w.vertices()?
                        .iter()
                        .map(|v| {
                            let y = -(e * v);
                            [y[0], y[1]]
                        })
                        .collect(),
                ),
                _ => None,
            };
        let boxy = match planar {
            None if fast => grid
                .boxes
                .as_deref()
                .and_then(|gb| BoxCell::new(system, abs, cell, ts).map(|bc| (gb, bc))),
            _ => None,
        };
        let no_boxes = planar.is_some() || boxy.is_some();
        let boxes = |ps: &mut dyn Iterator<Item = &Polytope>| -> Vec<Option<BoxBounds>> {
            ps.map(|p| {
                if no_boxes || p.dim() == 0 {
                    None
                } else {
                    p.bounding_box().ok()
                }
            })
            .collect()
        };
        let input_boxes = boxes(&mut ts.iter().map(|&t| &*abs.transitions[t].inputs));
        let grid_boxes = boxes(&mut grid.cells.iter().map(|g| &**g));
        let uclip = (!no_boxes && (1..=MAX_VERTEX_CLASS_INPUTS).contains(&system.u.dim()))
            .then(|| UClip::new(ts.iter().map(|&t| &*abs.transitions[t].inputs), &cell.exits));
        let apart_tol = INPUT_SET_APART_TOL
            * grid_boxes
                .iter()
                .flatten()
                .flat_map(|b| b.lo.iter().chain(b.hi.iter()))
                .fold(1.0f64, |m, v| m.max(v.abs()));
        Ok(CellPaths {
            system,
            abs,
            cell,
            ts,
            vertices,
            lifted_map,
            planar,
            neg_ew,
            boxy,
            input_boxes,
            grid_boxes,
            uclip,
            apart_tol,
        })
    }

    /// The map of the successor tests: the mode's, lifted with a disturbance.
    fn map(&self) -> &AffineMap {
        self.lifted_map
            .as_ref()
            .unwrap_or(&self.system.modes[self.cell.mode].map)
    }

    /// The class of grid cell `gi`, `g`.
    fn class(&self, gi: usize, g: &Arc<Polytope>) -> Result<InputClass> {
        let mut class = InputClass {
            inputs: vec![g.clone()],
            successors: Vec::new(),
            leaves: false,
            // Grid classes are refused on a system with a discrete input (`pipeline`).
            choice: None,
        };
        // The geometric tests see the disturbance as an input: `G × W` against `[B E]`,
        // built only when a pair needs x-space.
        let lifted = Lifted {
            g,
            w: self.system.disturbance.as_ref().map(|d| &d.w),
            slot: std::cell::OnceCell::new(),
        };
        if let Some((gb, bc)) = &self.boxy {
            self.box_class(&mut class, &gb[gi], bc, &lifted)?;
        } else {
            self.general_class(&mut class, gi, &lifted)?;
        }
        class.successors.sort_unstable();
        class.successors.dedup();
        // Grown by doubling, the list held up to twice its length: on a large build it is
        // most of what synthesis keeps per transition.
        class.successors.shrink_to_fit();
        Ok(class)
    }

    /// The general test of one pair (LPs), for an input set `inputs` and a target cell.
    fn exact(&self, lifted: &Lifted, inputs: &Polytope, target: &Polytope) -> Result<bool> {
        grid_successor(
            self.cell,
            self.map(),
            lifted.g,
            lifted.get()?,
            inputs,
            target,
        )
    }

    /// A class by interval arithmetic, where every input set, exit and grid cell is a box.
    fn box_class(
        &self,
        class: &mut InputClass,
        gbox: &box_classes::Iv,
        bc: &BoxCell,
        lifted: &Lifted,
    ) -> Result<()> {
        let (abs, cell) = (self.abs, self.cell);
        class.leaves = (0..cell.exits.len()).any(|i| bc.exit(i, gbox));
        for (ti, &t) in self.ts.iter().enumerate() {
            let tr = &abs.transitions[t];
            let hit = match (bc.input_set(ti, gbox), abs.cells.get(tr.to)) {
                (Meet::Yes, _) => true,
                (Meet::No, _) | (Meet::Touch, None) => false,
                (Meet::Touch, Some(target)) => match bc.reaches(gbox, &target.poly) {
                    Some(h) => h,
                    None => self.exact(lifted, &tr.inputs, &target.poly)?,
                },
            };
            if hit {
                class.successors.push(tr.to);
            }
        }
        Ok(())
    }

    /// A class on the 2-D path, or by vertex clipping, boxes and LPs.
    fn general_class(&self, class: &mut InputClass, gi: usize, lifted: &Lifted) -> Result<()> {
        let (system, abs, cell, g) = (self.system, self.abs, self.cell, lifted.g);
        let g_rows = self.uclip.as_ref().map(|_| g.half_spaces());
        // G's centre, for the depth certificate of `decide` (none without its box).
        let g_centre: Vec<f64> = self.grid_boxes[gi]
            .as_ref()
            .map(|b| {
                b.lo.iter()
                    .zip(b.hi.iter())
                    .map(|(l, h)| 0.5 * (l + h))
                    .collect()
            })
            .unwrap_or_default();
        for (i, e) in cell.exits.iter().enumerate() {
            let fast = match (&self.uclip, &g_rows) {
                (Some(uc), Some(rows)) => uc.exit(i, rows, &g_centre)?,
                _ => None,
            };
            let hit = match fast {
                Some(h) => h,
                None => meets(g, e, Overlap::FullDim)?,
            };
            if hit {
                class.leaves = true;
                break;
            }
        }
        // `−(B G ⊕ E W)`: the vertices of `−B G` summed with those of `−E W` (found once per
        // cell), rather than the vertices of the lifted `G × W`.
        let shift = match (&self.planar, &self.neg_ew) {
            (Some(p), Some(ew)) => Some(minkowski(
                &p.input_shift(&system.modes[cell.mode].map, g)?,
                ew,
                p.eps,
            )),
            (Some(p), None) => Some(p.input_shift(self.map(), lifted.get()?)?),
            (None, _) => None,
        };
        let g_box = &self.grid_boxes[gi];
        for (ti, (&t, t_box)) in self.ts.iter().zip(&self.input_boxes).enumerate() {
            let tr = &abs.transitions[t];
            if let (Some(a), Some(b)) = (g_box, t_box) {
                // Closed boxes apart: G and the input set share no point.
                if (0..a.lo.len())
                    .any(|k| a.hi[k].min(b.hi[k]) - a.lo[k].max(b.lo[k]) < -self.apart_tol)
                {
                    continue;
                }
            }
            let hit = match (abs.cells.get(tr.to), &self.planar, &shift) {
                // The remainder has no geometry: its input set is all we know.
                (None, _, _) => meets(g, &tr.inputs, Overlap::FullDim)?,
                (Some(target), Some(p), Some(sh)) => match self.vertices {
                    Some(vs) => p.reaches(vs.get(abs, tr.to)?, sh)?,
                    None => {
                        let t: Vec<P2> = target
                            .poly
                            .vertices()?
                            .iter()
                            .map(|v| [v[0], v[1]])
                            .collect();
                        p.reaches(&t, sh)?
                    }
                },
                (Some(target), _, _) => {
                    let fast = match (&self.uclip, &g_rows) {
                        (Some(uc), Some(rows)) => uc.input_set(ti, rows, &g_centre)?,
                        _ => None,
                    };
                    match fast {
                        Some(h) => h,
                        None => self.exact(lifted, &tr.inputs, &target.poly)?,
                    }
                }
            };
            if hit {
                class.successors.push(tr.to);
            }
        }
        Ok(())
    }
}

/// A grid cell `G` as the successor tests see it: `G × W` with a disturbance, built once and
/// only when a pair needs x-space.
struct Lifted<'g> {
    g: &'g Polytope,
    w: Option<&'g Polytope>,
    slot: std::cell::OnceCell<Polytope>,
}

impl Lifted<'_> {
    fn get(&self) -> Result<&Polytope> {
        match self.w {
            None => Ok(self.g),
            Some(w) => {
                if self.slot.get().is_none() {
                    let _ = self.slot.set(crate::model::product(self.g, w)?);
                }
                Ok(self.slot.get().unwrap_or(self.g))
            }
        }
    }
}

/// The 2-D exact path of the grid successor test, for an invertible `A`: the set
/// `S = X^j ∩ {x : ∃u ∈ G, A x + B u + f ∈ X^k}` satisfies
/// `A S + f = (A X^j + f) ∩ (X^k ⊕ (−B G))`, and an invertible affine map preserves
/// full-dimensionality, so the test is a Minkowski sum, a hull and one exact 2-D
/// full-dimensionality check (no LP).
struct PlanarPath {
    /// `A X^j + f` as rows.
    image: Polytope,
    /// `A X^j + f` with its edge rows, for [`meet_by_margin`].
    image_shape: MeetShape,
    /// The box of `A X^j + f`: lower corner.
    lo: P2,
    /// Upper corner.
    hi: P2,
    /// The absolute tolerance of the hull computations.
    eps: f64,
}

impl PlanarPath {
    /// `None` outside 2-D, without inputs, or when `A` is (nearly) singular.
    fn new(system: &System, map: &AffineMap, cell: &Polytope) -> Result<Option<PlanarPath>> {
        if cell.dim() != 2 || map.b.ncols() == 0 || map.b.ncols() > 4 || system.u.dim() == 0 {
            return Ok(None);
        }
        let a = &map.a;
        let det = crate::polytope::det2([a[(0, 0)], a[(0, 1)]], [a[(1, 0)], a[(1, 1)]]);
        if det.abs() <= SINGULAR_TOL * a.amax().powi(2) {
            return Ok(None);
        }
        let scale = cell
            .vertices()?
            .iter()
            .map(|v| v.amax())
            .fold(1.0, f64::max);
        let eps = PLANAR_EPS * scale;
        let pts: Vec<P2> = cell
            .vertices()?
            .iter()
            .map(|v| {
                let y = a * v + &map.f;
                [y[0], y[1]]
            })
            .collect();
        let img = Polygon { v: hull(pts, eps) };
        let (lo, hi) = bbox_of(&img.v);
        let image_shape = MeetShape::new(img);
        Ok(Some(PlanarPath {
            image: rows_polytope(image_shape.rows())?,
            image_shape,
            lo,
            hi,
            eps,
        }))
    }

    /// The vertices of `−B G`.
    fn input_shift(&self, map: &AffineMap, g: &Polytope) -> Result<Vec<P2>> {
        Ok(g.vertices()?
            .iter()
            .map(|u| {
                let y = -(&map.b * u);
                [y[0], y[1]]
            })
            .collect())
    }

    /// Is `(A X^j + f) ∩ (target ⊕ (−B G))` full-dimensional?
    fn reaches(&self, t: &[P2], shift: &[P2]) -> Result<bool> {
        // The sum lies in the box of the target's box plus the shift's (the hull keeps a
        // subset of the pairwise sums): a box that misses the image's settles the test, as in
        // `Prepared::meets_full_dim`. The rows' scale is at most √2 × the largest coordinate.
        let (tl, th) = bbox_of(t);
        let (sl, sh) = bbox_of(shift);
        let (lo, hi) = (
            [tl[0] + sl[0], tl[1] + sl[1]],
            [th[0] + sh[0], th[1] + sh[1]],
        );
        let scale = [lo, hi, self.lo, self.hi]
            .iter()
            .flatten()
            .fold(1.0f64, |m, v| m.max(2.0 * v.abs()));
        if boxes_apart(&self.lo, &self.hi, &lo, &hi, scale) {
            return Ok(false);
        }
        let sum = Polygon {
            v: minkowski(t, shift, self.eps),
        };
        if sum.v.len() < 3 {
            return Ok(false);
        }
        // Nearly every pair is clearly apart or clearly overlapping: the certificate answers
        // as the exact test would, without building the intersection's rows.
        let sum = MeetShape::new(sum);
        if let Some(answer) = meet_by_margin(&self.image_shape, &sum, scale) {
            return Ok(answer);
        }
        Ok(self
            .image
            .intersect(&rows_polytope(sum.rows())?)?
            .is_full_dim()?)
    }
}

/// Grid classes with at most this many inputs decide `G ∩ V` from V's vertices (`UClip`);
/// beyond, an input set's vertices may be many, and the LP path is kept.
pub const MAX_VERTEX_CLASS_INPUTS: usize = 3;

/// Gap, relative to the input grid's scale, by which the boxes of a grid cell and of an input set
/// must be apart for the two to be taken as disjoint without an LP.
const INPUT_SET_APART_TOL: f64 = 1e-9;

/// Relative size of `det A` (against `max |a_ij|^2`) under which the 2-D path is not used.
const SINGULAR_TOL: f64 = 1e-9;

/// A convex polygon's edge rows ([`Polygon::rows`]) as an H-polytope.
fn rows_polytope(rows: &[crate::polytope::HalfPlane]) -> Result<Polytope> {
    let rows: Vec<HalfSpace> = rows
        .iter()
        .map(|h| HalfSpace::new(h.a.to_vec(), h.b))
        .collect();
    Ok(Polytope::from_rows(2, &rows)?)
}

/// Is `cell ∩ {x : ∃u ∈ g, A x + B u + f ∈ target}` full-dimensional? Decided in u-space,
/// on `g ∩ V` with V the transition's input set, in the usual cases: empty means no, and
/// full-dimensional means yes. (The input set is the projection onto u of the lifted set
/// `L = {(x, u) : x ∈ cell, u ∈ U, A x + B u + f ∈ target}`, whose projection onto x is
/// full-dimensional since the transition exists. A point `u0` inside both `g` and V is the
/// image of a point of L's relative interior; a small neighbourhood of it in L keeps u in
/// `g`, and it projects onto an open set of x, because the projection onto x maps L's
/// affine hull onto all of x-space.) The exact projection (LPs in x-space) only when `g`
/// touches the input set along a face. `g` is in u-space (against the input set), `gl` the input
/// set of `map` (`g × W` for a disturbed system, `g` otherwise).
fn grid_successor(
    cell: &Cell,
    map: &AffineMap,
    g: &Polytope,
    gl: &Polytope,
    inputs: &Polytope,
    target: &Polytope,
) -> Result<bool> {
    if g.dim() > 0 {
        let both = g.intersect(inputs)?;
        if both.is_empty()? {
            return Ok(false);
        }
        if both.is_full_dim()? {
            return Ok(true);
        }
        if gl.dim() == 1 {
            // One input and no disturbance: `g` touches V at one input u0, and the cell's
            // points that reach the target are those that reach it under u0, an H-polytope.
            if let Some(u0) = interval_mid(&both) {
                let fixed = AffineMap {
                    a: map.a.clone(),
                    b: nalgebra::DMatrix::zeros(map.a.nrows(), 0),
                    f: &map.f + &map.b * nalgebra::DVector::from_element(1, u0),
                };
                let pre = target.pre_with_input(&fixed, &Polytope::universe(0))?;
                return Ok(cell.poly.intersect(&pre)?.is_full_dim()?);
            }
        }
    } else if lifted_transition_full_dim(&cell.poly, map, gl, target)? {
        return Ok(true);
    }
    Ok(pre_within_full_dim(&cell.poly, map, gl, target)?)
}

/// The midpoint of a bounded nonempty 1-D polytope (`None` when it is not one).
fn interval_mid(p: &Polytope) -> Option<f64> {
    if p.dim() != 1 {
        return None;
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for r in 0..p.n_rows() {
        let (a, b) = (p.a()[(r, 0)], p.b()[r]);
        if a > 0.0 {
            hi = hi.min(b / a);
        } else if a < 0.0 {
            lo = lo.max(b / a);
        }
    }
    (lo.is_finite() && hi.is_finite()).then_some(0.5 * (lo + hi))
}

/// The map `x, (u, w) ↦ A x + [B E] (u, w) + f` of a disturbed mode.
pub fn lift_map(map: &AffineMap, e: &nalgebra::DMatrix<f64>) -> AffineMap {
    let (n, m, q) = (map.a.nrows(), map.b.ncols(), e.ncols());
    let mut b = nalgebra::DMatrix::zeros(n, m + q);
    b.view_mut((0, 0), (n, m)).copy_from(&map.b);
    b.view_mut((0, m), (n, q)).copy_from(e);
    AffineMap {
        a: map.a.clone(),
        b,
        f: map.f.clone(),
    }
}
