//! The exact 2-D backend [`Planar`]: cells are convex polygons of the planar kernel
//! (`polytope/polygon.rs`), and every operation of [`Backend`] is vertex arithmetic with no LP
//! on the hot path.
//!
//! A disturbance `E w, w ∈ W` is handled natively: every set the backend uses is a Minkowski
//! sum with `−B U`, which becomes `−(B U ⊕ E W)`, and the input set
//! `{u ∈ U : ∃x ∈ from, ∃w ∈ W, A x + B u + E w + f ∈ to}` is `{u ∈ U : B u ∈ T ⊕ (−E W)}` for
//! the same `T` as without it. The general backend ([`super::Engine`]) does the same in every
//! dimension; `super::build_lifted` (the disturbance as an extra input) is the tests'
//! cross-check of both.

use super::backend::{exits_by_rows, Backend, GResult, KEY_GRID};
use super::input::InputSet;
use crate::model::System;
use crate::polytope::polygon::{bbox_of, hull, minkowski, polygon_polytope, Polygon, P2};
use crate::polytope::split::Halving;
use crate::polytope::{HalfPlane, HalfSpace};
use crate::polytope::{Norm, Polytope, PolytopeError, FULLDIM_TOL};
use nalgebra::DMatrix;

// The kernel's key grid and on-the-line tolerance, under the path the rest of the construction
// (build/, adaptive/, engine.rs) names them by: the planar backend is where they are chosen.
pub(crate) use crate::polytope::polygon::{quant, PLANAR_EPS};

/// A mode's data prepared for the planar backend.
#[derive(Debug, Clone)]
struct PlanarMode {
    a: [[f64; 2]; 2],
    f: P2,
    b: DMatrix<f64>,
    /// Vertices of `-B U`.
    neg_bu: Vec<P2>,
    /// Bounding box of `B U`.
    bu_lo: P2,
    bu_hi: P2,
    /// `B = 0`: input sets are U itself.
    b_zero: bool,
    /// Vertices of `−E W` (empty without a disturbance).
    neg_ew: Vec<P2>,
    /// Rows of `Pre_i(X)` (`None`: empty), for the meet with a cell.
    pre_x: Option<Vec<HalfPlane>>,
    /// The same rows as [`HalfSpace`]s, for the backend's shared `Pre_i(X)` tests.
    pre_x_rows: Option<Vec<HalfSpace>>,
}

/// The points `M p` of a matrix with two rows, for each point `p` (the vertices of `B U` and
/// of `E W`).
fn mapped(m: &DMatrix<f64>, pts: &[Vec<f64>]) -> Vec<P2> {
    pts.iter()
        .map(|u| {
            let mut p = [0.0; 2];
            for (j, uj) in u.iter().enumerate() {
                p[0] += m[(0, j)] * uj;
                p[1] += m[(1, j)] * uj;
            }
            p
        })
        .collect()
}

impl PlanarMode {
    /// Prepares mode `i` of a 2-D system: its dynamics, the vertices of `−B U` (of
    /// `−(B U ⊕ E W)` when disturbed) and of `−E W`, and the rows of `Pre_i(X)`.
    fn new(
        sys: &System,
        i: usize,
        input: &InputSet,
        w_verts: &[Vec<f64>],
        x: &Polygon,
        eps: f64,
    ) -> PlanarMode {
        let m = &sys.modes[i];
        let a = [
            [m.a()[(0, 0)], m.a()[(0, 1)]],
            [m.a()[(1, 0)], m.a()[(1, 1)]],
        ];
        let f = [m.f()[0], m.f()[1]];
        let b = m.b().clone();
        let mut bu = hull(mapped(&b, &input.verts), eps);
        let mut neg_ew = Vec::new();
        if let Some(e) = sys.e(i) {
            let ew = hull(mapped(e, w_verts), eps);
            neg_ew = ew.iter().map(|p| [-p[0], -p[1]]).collect();
            // Pre, exits' boxes and image boxes see `B U ⊕ E W`.
            bu = minkowski(&bu, &ew, eps);
        }
        let neg_bu: Vec<P2> = bu.iter().map(|p| [-p[0], -p[1]]).collect();
        let (bu_lo, bu_hi) = if bu.is_empty() {
            ([0.0; 2], [0.0; 2])
        } else {
            bbox_of(&bu)
        };
        let b_zero = b.iter().all(|v| *v == 0.0);
        let mut pm = PlanarMode {
            a,
            f,
            b,
            neg_bu,
            bu_lo,
            bu_hi,
            b_zero,
            neg_ew,
            pre_x: None,
            pre_x_rows: None,
        };
        pm.pre_x = pre_rows(&pm, x, eps);
        pm.pre_x_rows = pm.pre_x.as_ref().map(|rows| {
            rows.iter()
                .map(|h| HalfSpace::new(h.a.to_vec(), h.b))
                .collect()
        });
        pm
    }
}

/// The exact 2-D backend.
#[derive(Debug, Clone)]
pub struct Planar {
    modes: Vec<PlanarMode>,
    domains: Vec<Option<Polygon>>,
    /// Irredundant rows of X (unit normals).
    x_rows: Vec<HalfSpace>,
    x_area: f64,
    input: InputSet,
    eps: f64,
    tol: f64,
    grid: f64,
}

impl Planar {
    /// Prepares a 2-D system; errors when the system is not 2-D or a set is unbounded.
    pub fn new(sys: &System) -> GResult<Planar> {
        if sys.x.dim() != 2 {
            return Err(PolytopeError::UnsupportedDimension {
                op: "planar abstraction",
                dim: sys.x.dim(),
                max: 2,
            });
        }
        let x0 = Polygon::of_polytope(&sys.x, PLANAR_EPS * 1e3).ok_or(PolytopeError::Unbounded)?;
        let (lo, hi) = x0.bbox();
        let s = crate::polytope::system_scale(&lo, &hi);
        let eps = PLANAR_EPS * s;
        let tol = FULLDIM_TOL * s;
        let x = Polygon::of_polytope(&sys.x, eps).ok_or(PolytopeError::Unbounded)?;
        let input = InputSet::new(&sys.u, eps, tol)?;
        // The vertices of W, when the system is disturbed.
        let w_verts = match &sys.disturbance {
            Some(d) => InputSet::new(&d.w, eps, tol)?.verts,
            None => Vec::new(),
        };
        let mut modes = Vec::new();
        let mut domains = Vec::new();
        for (i, m) in sys.modes.iter().enumerate() {
            modes.push(PlanarMode::new(sys, i, &input, &w_verts, &x, eps));
            // The lowered domain already carries X's rows; adding them again keeps the
            // conversion bounded whatever the front end did.
            let mut rows = m.domain.half_planes();
            rows.extend(sys.x.half_planes());
            domains.push(Polygon::from_rows(&rows, eps));
        }
        Ok(Planar {
            modes,
            domains,
            x_rows: x
                .rows()
                .into_iter()
                .map(|h| HalfSpace::new(h.a.to_vec(), h.b))
                .collect(),
            x_area: x.area(),
            input,
            eps,
            tol,
            grid: KEY_GRID * s,
        })
    }

    fn full(&self, p: &Polygon) -> bool {
        p.is_full_dim(self.tol)
    }

    /// `p`, canonically rotated, when it is full-dimensional.
    fn kept(&self, p: Polygon) -> Option<Polygon> {
        self.full(&p).then(|| p.canonical(self.grid))
    }

    /// `c` clipped by each row in turn (nothing once fewer than three vertices remain), kept
    /// when full-dimensional: the clip and the meet with a `Pre` of [`Backend`].
    fn clip_rows(
        &self,
        c: &Polygon,
        rows: impl IntoIterator<Item = GResult<HalfPlane>>,
    ) -> GResult<Option<Polygon>> {
        let mut p = c.clone();
        for row in rows {
            let h = row?;
            p = p.clip(h.a, h.b, self.eps);
            if p.v.len() < 3 {
                return Ok(None);
            }
        }
        Ok(self.kept(p))
    }
}

/// Rows of `Pre(Y) = {x : A x + f ∈ Y ⊕ (-B U)}` (`None`: empty).
fn pre_rows(m: &PlanarMode, y: &Polygon, eps: f64) -> Option<Vec<HalfPlane>> {
    let s = Polygon {
        v: if m.neg_bu.is_empty() {
            y.v.clone()
        } else {
            minkowski(&y.v, &m.neg_bu, eps)
        },
    };
    let mut rows = Vec::new();
    for HalfSpace { a: h, b: g } in s.rows() {
        let a = [
            h[0] * m.a[0][0] + h[1] * m.a[1][0],
            h[0] * m.a[0][1] + h[1] * m.a[1][1],
        ];
        let b = g - (h[0] * m.f[0] + h[1] * m.f[1]);
        if a[0].abs().max(a[1].abs()) <= eps {
            if b < -eps {
                return None;
            }
            continue;
        }
        rows.push(HalfSpace::new(a, b));
    }
    Some(rows)
}

impl Backend for Planar {
    type C = Polygon;
    type Pre = Vec<HalfPlane>;

    fn dim(&self) -> usize {
        2
    }

    fn grid(&self) -> f64 {
        self.grid
    }

    fn x_volume(&self) -> GResult<f64> {
        Ok(self.x_area)
    }

    fn mode_cell(&self, mode: usize) -> GResult<Option<Polygon>> {
        Ok(self.domains[mode].clone().filter(|d| self.full(d)))
    }

    fn clip(&self, c: &Polygon, rows: &[HalfSpace]) -> GResult<Option<Polygon>> {
        // Lazily, so that a malformed row after the polygon has vanished is not looked at.
        self.clip_rows(
            c,
            rows.iter().map(|HalfSpace { a, b }| {
                if a.len() != 2 {
                    return Err(PolytopeError::DimensionMismatch {
                        expected: 2,
                        found: a.len(),
                    });
                }
                Ok(HalfSpace::new([a[0], a[1]], *b))
            }),
        )
    }

    fn inside(&self, c: &Polygon, p: &Polytope) -> GResult<bool> {
        Ok(self.within(c, &p.half_spaces()))
    }

    fn bbox(&self, c: &Polygon) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = c.bbox();
        (lo.to_vec(), hi.to_vec())
    }

    fn image_box(&self, mode: usize, c: &Polygon) -> (Vec<f64>, Vec<f64>) {
        let m = &self.modes[mode];
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &c.v {
            for r in 0..2 {
                let y = m.a[r][0] * p[0] + m.a[r][1] * p[1] + m.f[r];
                lo[r] = lo[r].min(y);
                hi[r] = hi[r].max(y);
            }
        }
        for r in 0..2 {
            lo[r] += m.bu_lo[r];
            hi[r] += m.bu_hi[r];
        }
        (lo.to_vec(), hi.to_vec())
    }

    fn image_dependent_axes(&self, mode: usize) -> Vec<bool> {
        let a = &self.modes[mode].a;
        (0..2).map(|r| a[r][0] != 0.0 || a[r][1] != 0.0).collect()
    }

    fn pre(&self, mode: usize, c: &Polygon) -> GResult<Option<Self::Pre>> {
        Ok(pre_rows(&self.modes[mode], c, self.eps))
    }

    fn meet(&self, c: &Polygon, pre: &Self::Pre) -> GResult<Option<Polygon>> {
        self.clip_rows(c, pre.iter().map(|r| Ok(*r)))
    }

    fn input_set(&self, mode: usize, from: &Polygon, to: &Polygon) -> GResult<Polytope> {
        let m = &self.modes[mode];
        if m.b_zero {
            return Ok(self.input.u.clone());
        }
        // V = {u ∈ U : B u ∈ T}, T = to ⊕ (-(A from + f)), exactly.
        let img: Vec<P2> = from
            .image(m.a, m.f, self.eps)
            .into_iter()
            .map(|p| [-p[0], -p[1]])
            .collect();
        let mut t = Polygon {
            v: minkowski(&to.v, &img, self.eps),
        };
        if !m.neg_ew.is_empty() {
            t.v = minkowski(&t.v, &m.neg_ew, self.eps);
        }
        let rows: Vec<HalfSpace> = t
            .rows()
            .into_iter()
            .map(|HalfSpace { a: h, b: g }| {
                let a = (0..m.b.ncols())
                    .map(|j| h[0] * m.b[(0, j)] + h[1] * m.b[(1, j)])
                    .collect();
                HalfSpace::new(a, g)
            })
            .collect();
        Ok(self.input.cut(&rows)?.0)
    }

    fn exits(&self, mode: usize, c: &Polygon) -> GResult<Vec<Polytope>> {
        let m = &self.modes[mode];
        exits_by_rows(&self.x_rows, &self.input, |g, h| {
            let ga = [
                g[0] * m.a[0][0] + g[1] * m.a[1][0],
                g[0] * m.a[0][1] + g[1] * m.a[1][1],
            ];
            let max =
                c.v.iter()
                    .map(|v| ga[0] * v[0] + ga[1] * v[1])
                    .fold(f64::NEG_INFINITY, f64::max);
            // The disturbance pushes towards the row by at most `max_w g · E w`.
            let push = m
                .neg_ew
                .iter()
                .map(|p| -(g[0] * p[0] + g[1] * p[1]))
                .fold(0.0f64, f64::max);
            let cr = h - (g[0] * m.f[0] + g[1] * m.f[1]) - max - push;
            let gb: Vec<f64> = (0..m.b.ncols())
                .map(|j| g[0] * m.b[(0, j)] + g[1] * m.b[(1, j)])
                .collect();
            HalfSpace::new(gb, cr)
        })
    }

    fn pre_x(&self, mode: usize) -> Option<&[HalfSpace]> {
        self.modes[mode].pre_x_rows.as_deref()
    }

    /// Every vertex of `c` satisfies every row, within `1e3 × eps` of its line (containment
    /// tests compare sets computed along different routes, so they allow more than a clip).
    fn within(&self, c: &Polygon, rows: &[HalfSpace]) -> bool {
        rows.iter().all(|HalfSpace { a, b }| {
            let s = a[0].hypot(a[1]).max(f64::MIN_POSITIVE);
            c.v.iter()
                .all(|v| (a[0] * v[0] + a[1] * v[1] - b) / s <= self.eps * 1e3)
        })
    }

    fn key(&self, c: &Polygon) -> Vec<i64> {
        c.key(self.grid)
    }

    fn diam(&self, c: &Polygon, norm: Norm) -> GResult<f64> {
        Ok(match norm {
            Norm::Inf => c.diam_inf(),
            Norm::Euclid => c.diam_euclid(),
        })
    }

    fn volume(&self, c: &Polygon) -> GResult<f64> {
        Ok(c.area().abs())
    }

    fn polytope(&self, c: &Polygon) -> GResult<Polytope> {
        polygon_polytope(c)
    }

    fn vertices(&self, c: &Polygon) -> GResult<Vec<Vec<f64>>> {
        Ok(c.canonical(self.grid)
            .v
            .iter()
            .map(|p| p.to_vec())
            .collect())
    }
}

/// The split policy's view of polygons: cuts clip with the backend's tolerance and keep the
/// full-dimensional halves, canonically rotated.
impl Halving for Planar {
    type Cell = Polygon;

    fn extent(&self, c: &Polygon) -> GResult<(Vec<f64>, Vec<f64>)> {
        Ok(Backend::bbox(self, c))
    }

    fn diameter(&self, c: &Polygon, norm: Norm) -> GResult<f64> {
        self.diam(c, norm)
    }

    fn cut(&self, c: &Polygon, axis: usize, at: f64) -> GResult<[Option<Polygon>; 2]> {
        let mut a = [0.0; 2];
        a[axis] = 1.0;
        let l = c.clip(a, at, self.eps);
        let u = c.clip([-a[0], -a[1]], -at, self.eps);
        Ok([self.kept(l), self.kept(u)])
    }
}
