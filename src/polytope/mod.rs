//! H-polytopes `{x : A x <= b}` on nalgebra, and every geometric operation pwac needs.
//!
//! This is the only module that talks to clarabel. Sets are closed and convex; "non-empty"
//! means full-dimensional (docs/semantics.md): a set counts iff its Chebyshev ball has radius
//! greater than [`FULLDIM_TOL`] (relative to the problem's scale).
//!
//! The abstraction and synthesis are written against [`Polytope`] and its operations; the
//! algorithms behind them live in the private submodules.

// Index loops over rows and coordinates mirror the formulas they implement.
#![allow(clippy::needless_range_loop)]

mod enumerate;
mod halfspace;
mod linalg;
mod lp;
pub mod meet;
mod ops;
mod planar;
pub mod polygon;
mod pre_full;
mod prepared;
mod project;
mod rows;
mod scale;
pub(crate) mod shared;
mod simplex;
pub mod split;
mod volume;
mod vrep;
mod xorshift;

pub use enumerate::MAX_WALK_DIM;
pub use halfspace::{HalfPlane, HalfSpace};
pub use linalg::{det2, INVERSE_RESIDUAL_TOL, SING_TOL};
pub use lp::{lp_count, lp_count_thread, RETRY_MAX_ITER};
pub use ops::MAX_EXACT_CHEB_EDGES;
pub use planar::{CLIP_BOX, CLIP_TOL, EDGE_TOL};
pub use pre_full::pre_within_full_dim;
pub use prepared::{boxes_apart, Prepared, BOX_GAP, BOX_MARGIN};
pub use project::FM_ZERO;
pub use rows::{
    CANON_GRID, CONTAIN_TOL, DUP_TOL, EMPTY_TOL, FEAS_TOL, MAX_SUBSETS, MERGE_TOL, PARALLEL_TOL,
    RAY_TOL, REDUND_TOL, TIGHT_TOL, ZERO_ROW_REL,
};
pub use scale::{axis_ratio, system_scale, FULLDIM_TOL, MAX_AXIS_RATIO, NARROW_AXIS_CAP};
pub use shared::SharedPolytopes;
pub use split::{Norm, SplitPolicy};
pub use volume::MAX_VOLUME_DIM;
pub use vrep::vrep_step_count;
pub use vrep::{
    union_volume as union_volume_vrep, Points, VPoly, AFFINE_RANK_TOL, CONST_ROW_TOL,
    MAX_VREP_SUBSETS, VERTEX_FEAS_TOL, VERTEX_MERGE_TOL, VERTEX_TIGHT_TOL,
};

use project::Order;
pub(crate) use rows::for_each_subset;
use rows::Rows;
pub(crate) use xorshift::uniform;

use nalgebra::{DMatrix, DVector};

/// Errors of the polytope operations; values, never panics.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum PolytopeError {
    /// A coefficient is NaN or infinite.
    #[error("non-finite coefficient in a polytope")]
    #[diagnostic(code(pwac::polytope::non_finite))]
    NonFinite,
    /// Two operands (or a matrix and a polytope) have incompatible dimensions.
    #[error("dimension mismatch: expected {expected}, found {found}")]
    #[diagnostic(code(pwac::polytope::dimension))]
    DimensionMismatch {
        /// The dimension that was needed.
        expected: usize,
        /// The dimension that was given.
        found: usize,
    },
    /// The operation needs a bounded set and this one is unbounded.
    #[error("the set is unbounded")]
    #[diagnostic(code(pwac::polytope::unbounded))]
    Unbounded,
    /// The operation is only implemented up to some dimension.
    #[error("dimension {dim} is not supported by `{op}` (at most {max})")]
    #[diagnostic(code(pwac::polytope::unsupported_dimension))]
    UnsupportedDimension {
        /// The operation.
        op: &'static str,
        /// The dimension given.
        dim: usize,
        /// The largest supported dimension.
        max: usize,
    },
    /// A vertex-and-facet operation would exceed its work bound (too many rows, vertex pairs
    /// or facets for the dimension).
    #[error("`{op}` in dimension {dim} needs more than {} steps", MAX_VREP_SUBSETS)]
    #[diagnostic(
        code(pwac::polytope::too_complex),
        help("the lifted sets (state and input dimensions together) are too large for this order: ask for a lower `--order`, or fewer inputs")
    )]
    TooComplex {
        /// The operation.
        op: &'static str,
        /// The dimension of the set.
        dim: usize,
    },
    /// The operation needs a non-empty set and this one is empty.
    #[error("the set is empty")]
    #[diagnostic(code(pwac::polytope::empty))]
    Empty,
    /// An argument is out of its range (for example a split rate `lambda <= 0`).
    #[error("invalid argument: {0}")]
    #[diagnostic(code(pwac::polytope::invalid_argument))]
    InvalidArgument(String),
    /// The LP solver did not reach a trustworthy answer.
    #[error("linear program failed: {0}")]
    #[diagnostic(code(pwac::polytope::solver))]
    Solver(String),
}

/// Result alias of the engine.
pub type Result<T> = std::result::Result<T, PolytopeError>;

/// A closed convex polyhedron `{x ∈ R^n : A x <= b}`; `A` is `rows × n`.
#[derive(Debug, Clone, PartialEq)]
pub struct Polytope {
    a: DMatrix<f64>,
    b: DVector<f64>,
}

/// A Chebyshev ball: the largest ball inside a polytope.
#[derive(Debug, Clone, PartialEq)]
pub struct Ball {
    /// Its centre.
    pub center: DVector<f64>,
    /// Its radius (`f64::INFINITY` for sets that contain arbitrarily large balls).
    pub radius: f64,
}

/// An axis-aligned box `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxBounds {
    /// Lower corner.
    pub lo: DVector<f64>,
    /// Upper corner.
    pub hi: DVector<f64>,
}

/// An affine map `x ↦ A x + B u + f` (with `B` possibly `n × 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct AffineMap {
    /// State matrix, `n × n`.
    pub a: DMatrix<f64>,
    /// Input matrix, `n × m`.
    pub b: DMatrix<f64>,
    /// Offset, `n`.
    pub f: DVector<f64>,
}

impl Polytope {
    /// `{x : A x <= b}`; errors on non-finite entries or mismatched shapes.
    pub fn new(a: DMatrix<f64>, b: DVector<f64>) -> Result<Polytope> {
        if a.nrows() != b.len() {
            return Err(PolytopeError::DimensionMismatch {
                expected: a.nrows(),
                found: b.len(),
            });
        }
        if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
            return Err(PolytopeError::NonFinite);
        }
        Ok(Polytope { a, b })
    }

    /// The box `[lo_1, hi_1] × … × [lo_n, hi_n]` (rows: `x_i <= hi_i`, `-x_i <= -lo_i`, per axis).
    pub fn from_box(lo: &[f64], hi: &[f64]) -> Result<Polytope> {
        if lo.len() != hi.len() {
            return Err(PolytopeError::DimensionMismatch {
                expected: lo.len(),
                found: hi.len(),
            });
        }
        let n = lo.len();
        let mut a = DMatrix::zeros(2 * n, n);
        let mut b = DVector::zeros(2 * n);
        for i in 0..n {
            a[(2 * i, i)] = 1.0;
            b[2 * i] = hi[i];
            a[(2 * i + 1, i)] = -1.0;
            b[2 * i + 1] = -lo[i];
        }
        Polytope::new(a, b)
    }

    /// The intervals `(lo, hi)` of a polytope that is a box, read from its rows exactly, with
    /// no LP: every row must have exactly one non-zero coefficient (a tiny off-axis one is not
    /// rounded away) and every axis a lower and an upper bound, `lo <= hi`. `None` otherwise
    /// (then the set may still be a box: this only recognises the rows of one).
    pub fn axis_box(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.dim();
        if n == 0 {
            return None;
        }
        let mut lo = vec![f64::NEG_INFINITY; n];
        let mut hi = vec![f64::INFINITY; n];
        for i in 0..self.n_rows() {
            let mut axis = None;
            for j in 0..n {
                if self.a[(i, j)] != 0.0 {
                    if axis.is_some() {
                        return None;
                    }
                    axis = Some(j);
                }
            }
            let j = axis?;
            let (c, bound) = (self.a[(i, j)], self.b[i] / self.a[(i, j)]);
            if c > 0.0 {
                hi[j] = hi[j].min(bound);
            } else {
                lo[j] = lo[j].max(bound);
            }
        }
        lo.iter()
            .zip(&hi)
            .all(|(l, h)| l.is_finite() && h.is_finite() && l <= h)
            .then_some((lo, hi))
    }

    /// From half-spaces `a_k · x <= b_k`, in that order (the rows of the matrix form).
    pub fn from_rows(dim: usize, rows: &[HalfSpace]) -> Result<Polytope> {
        let mut a = DMatrix::zeros(rows.len(), dim);
        let mut b = DVector::zeros(rows.len());
        for (k, HalfSpace { a: row, b: rhs }) in rows.iter().enumerate() {
            if row.len() != dim {
                return Err(PolytopeError::DimensionMismatch {
                    expected: dim,
                    found: row.len(),
                });
            }
            for (j, v) in row.iter().enumerate() {
                a[(k, j)] = *v;
            }
            b[k] = *rhs;
        }
        Polytope::new(a, b)
    }

    /// The empty set of `R^n` (the single row `0 · x <= -1`).
    pub fn empty(dim: usize) -> Polytope {
        let mut b = DVector::zeros(1);
        b[0] = -1.0;
        Polytope {
            a: DMatrix::zeros(1, dim),
            b,
        }
    }

    /// All of `R^n` (no rows).
    pub fn universe(dim: usize) -> Polytope {
        Polytope {
            a: DMatrix::zeros(0, dim),
            b: DVector::zeros(0),
        }
    }

    /// The constraint matrix `A`.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// The right-hand side `b`.
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }

    /// The ambient dimension `n`.
    pub fn dim(&self) -> usize {
        self.a.ncols()
    }

    /// The number of rows (constraints).
    pub fn n_rows(&self) -> usize {
        self.a.nrows()
    }
}

/// The polytope of normalised rows, or the empty set.
fn from_opt(n: usize, r: Option<Rows>) -> Polytope {
    match r {
        Some(r) => r.to_poly(),
        None => Polytope::empty(n),
    }
}

impl Polytope {
    /// Normalised rows (`None`: a zero row proves the set empty).
    fn norm_rows(&self) -> Option<Rows> {
        Rows::normalized(self).map(|(r, _)| r)
    }

    /// Rows of both (no LP): `self ∩ other`.
    pub fn intersect(&self, other: &Polytope) -> Result<Polytope> {
        rows::same_dim(self.dim(), other.dim())?;
        let mut a = DMatrix::zeros(self.n_rows() + other.n_rows(), self.dim());
        a.rows_mut(0, self.n_rows()).copy_from(&self.a);
        a.rows_mut(self.n_rows(), other.n_rows())
            .copy_from(&other.a);
        let mut b = DVector::zeros(self.n_rows() + other.n_rows());
        b.rows_mut(0, self.n_rows()).copy_from(&self.b);
        b.rows_mut(self.n_rows(), other.n_rows())
            .copy_from(&other.b);
        Ok(Polytope { a, b })
    }

    /// Membership of a point, with absolute slack `tol` on every row.
    pub fn contains_point(&self, x: &[f64], tol: f64) -> bool {
        if x.len() != self.dim() || x.iter().any(|v| !v.is_finite()) {
            return false;
        }
        (0..self.n_rows()).all(|i| {
            let v: f64 = (0..self.dim()).map(|j| self.a[(i, j)] * x[j]).sum();
            v <= self.b[i] + tol
        })
    }

    /// The Chebyshev ball, `None` when the set is empty.
    pub fn chebyshev(&self) -> Result<Option<Ball>> {
        let Some(r) = self.norm_rows() else {
            return Ok(None);
        };
        Ok(ops::chebyshev(&r)?.map(|(c, radius)| Ball {
            center: DVector::from_vec(c),
            radius,
        }))
    }

    /// Full-dimensionality: Chebyshev radius > [`FULLDIM_TOL`] (scaled).
    ///
    /// The scale is `max(1, ‖c‖∞ + r)` for the Chebyshev ball `(c, r)`: a standalone set, with
    /// no system around it, is measured by itself. The sets of a system are judged at the
    /// system's scale instead ([`Polytope::is_full_dim_at`]). In 2-D the decision is LP-free
    /// (exact polygon), elsewhere it costs one LP.
    pub fn is_full_dim(&self) -> Result<bool> {
        match self.norm_rows() {
            None => Ok(false),
            Some(r) => ops::full_dim(&r),
        }
    }

    /// Full-dimensionality at a given scale (a [`system_scale`]): the Chebyshev radius is
    /// greater than [`FULLDIM_TOL`] × `scale`. Exact in 1-D and for 2-D polygons of up to
    /// [`MAX_EXACT_CHEB_EDGES`] edges, one LP otherwise. Unlike [`Polytope::is_full_dim`] the
    /// threshold does not depend on where the set lies, so a set of a system is judged as the
    /// abstraction judges it.
    pub fn is_full_dim_at(&self, scale: f64) -> Result<bool> {
        let Some(r) = self.norm_rows() else {
            return Ok(false);
        };
        Ok(match ops::chebyshev(&r)? {
            None => false,
            Some((_, rad)) => r.n == 0 || rad > FULLDIM_TOL * scale,
        })
    }

    /// Emptiness (no point at all, with the engine's feasibility tolerance).
    pub fn is_empty(&self) -> Result<bool> {
        match self.norm_rows() {
            None => Ok(true),
            Some(r) => ops::empty(&r),
        }
    }

    /// The smallest axis-aligned box containing the set; `Unbounded` if there is none.
    /// (`Empty` for the empty set.)
    pub fn bounding_box(&self) -> Result<BoxBounds> {
        let r = self.norm_rows().ok_or(PolytopeError::Empty)?;
        match ops::bbox(&r)? {
            None => Err(PolytopeError::Empty),
            Some((lo, hi)) => Ok(BoxBounds {
                lo: DVector::from_vec(lo),
                hi: DVector::from_vec(hi),
            }),
        }
    }

    /// Diameter in the infinity norm (longest side of the bounding box).
    pub fn diameter_inf(&self) -> Result<f64> {
        let bb = self.bounding_box()?;
        Ok((0..self.dim())
            .map(|k| bb.hi[k] - bb.lo[k])
            .fold(0.0, f64::max))
    }

    /// Diameter in the Euclidean norm (exact: the largest distance between two vertices).
    pub fn diameter_euclid(&self) -> Result<f64> {
        let v = self.vertices()?;
        if v.is_empty() {
            return Err(PolytopeError::Empty);
        }
        let mut d: f64 = 0.0;
        for (i, p) in v.iter().enumerate() {
            for q in &v[i + 1..] {
                d = d.max((p - q).norm());
            }
        }
        Ok(d)
    }

    /// Diameter in the given norm.
    pub fn diameter(&self, norm: Norm) -> Result<f64> {
        match norm {
            Norm::Euclid => self.diameter_euclid(),
            Norm::Inf => self.diameter_inf(),
        }
    }

    /// The same set without redundant rows (row order of the survivors kept; rows as given,
    /// not normalised). The empty set becomes [`Polytope::empty`].
    pub fn remove_redundancy(&self) -> Result<Polytope> {
        let Some((r, idx)) = Rows::normalized(self) else {
            return Ok(Polytope::empty(self.dim()));
        };
        match ops::irredundant(&r)? {
            None => Ok(Polytope::empty(self.dim())),
            Some(keep) => {
                let rows: Vec<usize> = keep.iter().map(|&k| idx[k]).collect();
                Ok(Polytope {
                    a: self.a.select_rows(rows.iter()),
                    b: self.b.select_rows(rows.iter()),
                })
            }
        }
    }

    /// Canonical form: irredundant, rows normalised and sorted, so that equal sets are equal.
    ///
    /// Rows have unit normals, every coefficient is rounded to the grid [`CANON_GRID`], and
    /// rows are sorted lexicographically; empty sets become [`Polytope::empty`].
    pub fn canonical(&self) -> Result<Polytope> {
        let n = self.dim();
        let Some(r) = self.norm_rows() else {
            return Ok(Polytope::empty(n));
        };
        if ops::empty(&r)? {
            return Ok(Polytope::empty(n));
        }
        let Some(keep) = ops::irredundant(&r)? else {
            return Ok(Polytope::empty(n));
        };
        let q = |v: f64| (v / CANON_GRID).round() * CANON_GRID + 0.0;
        let mut rows: Vec<Vec<f64>> = keep
            .iter()
            .map(|&i| {
                let mut row: Vec<f64> = r.row(i).iter().map(|v| q(*v)).collect();
                row.push(q(r.b[i]));
                row
            })
            .collect();
        rows.sort_by(|x, y| enumerate::lex(x, y));
        rows.dedup();
        let mut out = Rows::new(n);
        for row in &rows {
            out.push(&row[..n], row[n]);
        }
        Ok(out.to_poly())
    }

    /// A hashable key of the canonical form: `[dim, rows, then each row's coefficients and
    /// right-hand side as integer multiples of CANON_GRID]`. Equal sets give equal keys
    /// (barring coefficients that straddle a rounding boundary of the grid).
    pub fn canonical_key(&self) -> Result<Vec<i64>> {
        let c = self.canonical()?;
        let mut key = Vec::with_capacity(2 + c.n_rows() * (c.dim() + 1));
        key.push(c.dim() as i64);
        key.push(c.n_rows() as i64);
        for i in 0..c.n_rows() {
            for j in 0..c.dim() {
                key.push((c.a[(i, j)] / CANON_GRID).round() as i64);
            }
            key.push((c.b[i] / CANON_GRID).round() as i64);
        }
        Ok(key)
    }

    /// Set equality (up to the engine's tolerance).
    pub fn set_eq(&self, other: &Polytope) -> Result<bool> {
        Ok(self.contains(other)? && other.contains(self)?)
    }

    /// `other ⊆ self`.
    pub fn contains(&self, other: &Polytope) -> Result<bool> {
        rows::same_dim(self.dim(), other.dim())?;
        let Some(inner) = other.norm_rows() else {
            return Ok(true);
        };
        let Some(outer) = self.norm_rows() else {
            return ops::empty(&inner);
        };
        ops::contains(&outer, &inner)
    }

    /// Pre-image under an affine map without input: `{x : A x + f ∈ self}` (no LP).
    pub fn preimage(&self, a: &DMatrix<f64>, f: &DVector<f64>) -> Result<Polytope> {
        rows::same_dim(self.dim(), a.nrows())?;
        rows::same_dim(self.dim(), f.len())?;
        let na = &self.a * a;
        let nb = &self.b - &self.a * f;
        Polytope::new(na, nb)
    }

    /// Affine image `{A x + f : x ∈ self}` (bounded sets; any `A`).
    ///
    /// Invertible square maps transform the rows directly; otherwise the image is the
    /// projection of the lifted set `{(y, x) : y = A x + f, x ∈ self}`.
    pub fn image(&self, a: &DMatrix<f64>, f: &DVector<f64>) -> Result<Polytope> {
        rows::same_dim(self.dim(), a.ncols())?;
        rows::same_dim(a.nrows(), f.len())?;
        if a.iter().chain(f.iter()).any(|v| !v.is_finite()) {
            return Err(PolytopeError::NonFinite);
        }
        let k = a.nrows();
        let n = self.dim();
        let Some(r) = self.norm_rows() else {
            return Ok(Polytope::empty(k));
        };
        if ops::empty(&r)? {
            return Ok(Polytope::empty(k));
        }
        // boundedness is part of the contract
        let bounded_check = ops::bbox(&r);
        match bounded_check {
            Err(PolytopeError::Unbounded) => return Err(PolytopeError::Unbounded),
            Err(e) => return Err(e),
            Ok(_) => {}
        }
        if k == n {
            if let Some(inv) = linalg::checked_inverse(a) {
                let na = &self.a * &inv;
                let nb = &self.b + &na * f;
                return Polytope::new(na, nb);
            }
        }
        let mut lift = Rows::new(k + n);
        let mut row = vec![0.0; k + n];
        for i in 0..k {
            row.iter_mut().for_each(|v| *v = 0.0);
            row[i] = 1.0;
            for j in 0..n {
                row[k + j] = -a[(i, j)];
            }
            lift.push(&row, f[i]);
            let neg: Vec<f64> = row.iter().map(|v| -v).collect();
            lift.push(&neg, -f[i]);
        }
        for i in 0..r.m() {
            row.iter_mut().for_each(|v| *v = 0.0);
            row[k..].copy_from_slice(r.row(i));
            lift.push(&row, r.b[i]);
        }
        let Some((lift, _)) = lift.normalize() else {
            return Ok(Polytope::empty(k));
        };
        Ok(from_opt(k, project::project_rows(&lift, k)?))
    }

    /// Projection onto the first `k` coordinates (exact elimination of the others).
    pub fn project(&self, k: usize) -> Result<Polytope> {
        if k > self.dim() {
            return Err(PolytopeError::DimensionMismatch {
                expected: self.dim(),
                found: k,
            });
        }
        let Some(r) = self.norm_rows() else {
            return Ok(Polytope::empty(k));
        };
        Ok(from_opt(k, project::project_rows(&r, k)?))
    }

    /// `{x : ∃u ∈ U, A x + B u + f ∈ self}`, computed exactly (input dimensions up to 4).
    pub fn pre_with_input(&self, map: &AffineMap, u: &Polytope) -> Result<Polytope> {
        let n = map.a.ncols();
        if u.dim() == 0 || map.b.ncols() == 0 {
            rows::same_dim(u.dim(), map.b.ncols())?;
            if u.is_empty()? {
                return Ok(Polytope::empty(n));
            }
            return self.preimage(&map.a, &map.f);
        }
        let lift = project::lifted(None, map, u, self, Order::StateFirst)?;
        match lift {
            None => Ok(Polytope::empty(n)),
            Some(l) => Ok(from_opt(n, project::project_rows(&l, n)?)),
        }
    }

    /// The vertices, for dimensions 1–4, in a deterministic order; `Unbounded` if unbounded.
    ///
    /// 2-D vertices are counter-clockwise from the lexicographically smallest one; other
    /// dimensions are sorted lexicographically. The empty set has no vertices.
    pub fn vertices(&self) -> Result<Vec<DVector<f64>>> {
        if self.dim() > 4 {
            return Err(PolytopeError::UnsupportedDimension {
                op: "vertices",
                dim: self.dim(),
                max: 4,
            });
        }
        let Some(r) = self.norm_rows() else {
            return Ok(Vec::new());
        };
        Ok(ops::points(&r)?
            .unwrap_or_default()
            .into_iter()
            .map(DVector::from_vec)
            .collect())
    }

    /// Exact volume (Lebesgue measure), dimensions 1–4.
    pub fn volume(&self) -> Result<f64> {
        let Some(r) = self.norm_rows() else {
            return Ok(0.0);
        };
        Ok(volume::volume_checked(&r)?.0)
    }

    /// Exact centroid, dimensions 1–4 (`None` when the set is not full-dimensional).
    pub fn centroid(&self) -> Result<Option<DVector<f64>>> {
        let Some(r) = self.norm_rows() else {
            return Ok(None);
        };
        let (_, c) = volume::volume_checked(&r)?;
        if c.is_none() || !ops::full_dim(&r)? {
            return Ok(None);
        }
        Ok(c.map(DVector::from_vec))
    }

    /// The two closed pieces `self ∩ {a·x <= c}` and `self ∩ {a·x >= c}`.
    pub fn cut(&self, a: &DVector<f64>, c: f64) -> Result<(Polytope, Polytope)> {
        rows::same_dim(self.dim(), a.len())?;
        if a.iter().any(|v| !v.is_finite()) || !c.is_finite() {
            return Err(PolytopeError::NonFinite);
        }
        let row = DMatrix::from_row_slice(1, a.len(), a.as_slice());
        let lo = Polytope::new(row.clone(), DVector::from_element(1, c))?;
        let hi = Polytope::new(-row, DVector::from_element(1, -c))?;
        Ok((self.intersect(&lo)?, self.intersect(&hi)?))
    }

    /// The pieces of the split policies of docs/semantics.md (full-dimensional pieces only, in a
    /// deterministic order: lower half before upper half, recursively). Pieces come without
    /// redundant rows; a set that is not full-dimensional has no pieces.
    pub fn split(&self, policy: &SplitPolicy) -> Result<Vec<Polytope>> {
        split::split(self, policy)
    }
}

/// Lifted test of a transition: is `{(x, u) : x ∈ cell, u ∈ U, A x + B u + f ∈ target}`
/// full-dimensional in `(x, u)`-space? (Sufficient for `cell ∩ Pre(target)` to be
/// full-dimensional; one LP.)
pub fn lifted_transition_full_dim(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<bool> {
    match project::lifted(Some(cell), map, u, target, Order::StateFirst)? {
        None => Ok(false),
        Some(l) => ops::full_dim(&l),
    }
}

/// `cell ∩ Pre(target) = {x ∈ cell : ∃u ∈ U, A x + B u + f ∈ target}`, computed exactly as the
/// projection of the (bounded, when `cell` and `U` are) lifted set; faster than
/// `cell.intersect(&target.pre_with_input(map, u)?)` because the lifted set is bounded.
pub fn pre_within(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<Polytope> {
    let n = cell.dim();
    if u.dim() == 0 || map.b.ncols() == 0 {
        return cell.intersect(&target.pre_with_input(map, u)?);
    }
    match project::lifted(Some(cell), map, u, target, Order::StateFirst)? {
        None => Ok(Polytope::empty(n)),
        Some(l) => Ok(from_opt(n, project::project_rows(&l, n)?)),
    }
}

/// The input set `V = {u ∈ U : ∃x ∈ cell, A x + B u + f ∈ target}` (the paper's label of a
/// transition) as a polytope in u-space (exact projection).
pub fn input_set(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<Polytope> {
    let m = u.dim();
    match project::lifted(Some(cell), map, u, target, Order::InputFirst)? {
        None => Ok(Polytope::empty(m)),
        Some(l) => Ok(from_opt(m, project::project_rows(&l, m)?)),
    }
}

/// Exact volume of a union of (possibly overlapping) polytopes, dimensions 1–3 (4 works
/// too, more slowly), no sampling.
pub fn union_volume(polys: &[Polytope]) -> Result<f64> {
    volume::union_volume(polys)
}
