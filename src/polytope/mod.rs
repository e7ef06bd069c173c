//! H-polytopes `{x : A x <= b}` on nalgebra, and every geometric operation pwac needs.
//!
//! This is the only module that talks to clarabel. Sets are closed and convex; "non-empty"
//! means full-dimensional (DESIGN.md §3): a set counts iff its Chebyshev ball has radius
//! greater than [`FULLDIM_TOL`] (relative to the problem's scale).
//!
//! INTERFACE CONTRACT (set by the skeleton; the polytope engine issue fills in the bodies and
//! may add items, but keeps these signatures so that the abstraction and synthesis engines can
//! be written against them).

pub mod split;

pub use split::{Norm, SplitPolicy};

use nalgebra::{DMatrix, DVector};

/// Radius below which a Chebyshev ball counts as "no interior" (relative to the scale of the
/// problem, see the engine's docs).
pub const FULLDIM_TOL: f64 = 1e-7;

/// Errors of the polytope engine; values, never panics.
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

    /// From rows `(a_k, b_k)` meaning `a_k · x <= b_k`, in that order.
    pub fn from_rows(dim: usize, rows: &[(Vec<f64>, f64)]) -> Result<Polytope> {
        let mut a = DMatrix::zeros(rows.len(), dim);
        let mut b = DVector::zeros(rows.len());
        for (k, (row, rhs)) in rows.iter().enumerate() {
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

// ---------------------------------------------------------------------------------------
// API to be implemented by the polytope engine issue. Signatures are the contract; the
// bodies below are placeholders that the engine replaces (and may move into submodules).
// ---------------------------------------------------------------------------------------

#[allow(unused_variables)] // placeholder bodies, replaced by the engine
impl Polytope {
    /// Rows of both (no LP): `self ∩ other`.
    pub fn intersect(&self, other: &Polytope) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// Membership of a point, with absolute slack `tol` on every row.
    pub fn contains_point(&self, x: &[f64], tol: f64) -> bool {
        todo!("polytope engine")
    }

    /// The Chebyshev ball, `None` when the set is empty.
    pub fn chebyshev(&self) -> Result<Option<Ball>> {
        todo!("polytope engine")
    }

    /// Full-dimensionality: Chebyshev radius > [`FULLDIM_TOL`] (scaled).
    pub fn is_full_dim(&self) -> Result<bool> {
        todo!("polytope engine")
    }

    /// Emptiness (no point at all, with the engine's feasibility tolerance).
    pub fn is_empty(&self) -> Result<bool> {
        todo!("polytope engine")
    }

    /// The smallest axis-aligned box containing the set; `Unbounded` if there is none.
    pub fn bounding_box(&self) -> Result<BoxBounds> {
        todo!("polytope engine")
    }

    /// Diameter in the infinity norm (longest side of the bounding box).
    pub fn diameter_inf(&self) -> Result<f64> {
        todo!("polytope engine")
    }

    /// Diameter in the Euclidean norm (exact: the largest distance between two vertices).
    pub fn diameter_euclid(&self) -> Result<f64> {
        todo!("polytope engine")
    }

    /// Diameter in the given norm.
    pub fn diameter(&self, norm: Norm) -> Result<f64> {
        todo!("polytope engine")
    }

    /// The same set without redundant rows (row order of the survivors kept).
    pub fn remove_redundancy(&self) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// Canonical form: irredundant, rows normalised and sorted, so that equal sets are equal.
    pub fn canonical(&self) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// Set equality (up to the engine's tolerance).
    pub fn set_eq(&self, other: &Polytope) -> Result<bool> {
        todo!("polytope engine")
    }

    /// `other ⊆ self`.
    pub fn contains(&self, other: &Polytope) -> Result<bool> {
        todo!("polytope engine")
    }

    /// Pre-image under an affine map without input: `{x : A x + f ∈ self}` (no LP).
    pub fn preimage(&self, a: &DMatrix<f64>, f: &DVector<f64>) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// Affine image `{A x + f : x ∈ self}` (bounded sets; any `A`).
    pub fn image(&self, a: &DMatrix<f64>, f: &DVector<f64>) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// Projection onto the first `k` coordinates (exact elimination of the others).
    pub fn project(&self, k: usize) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// `{x : ∃u ∈ U, A x + B u + f ∈ self}`, computed exactly (input dimensions up to 4).
    pub fn pre_with_input(&self, map: &AffineMap, u: &Polytope) -> Result<Polytope> {
        todo!("polytope engine")
    }

    /// The vertices, for dimensions 1–4, in a deterministic order; `Unbounded` if unbounded.
    pub fn vertices(&self) -> Result<Vec<DVector<f64>>> {
        todo!("polytope engine")
    }

    /// Exact volume (Lebesgue measure), dimensions 1–4.
    pub fn volume(&self) -> Result<f64> {
        todo!("polytope engine")
    }

    /// Exact centroid, dimensions 1–4 (`None` when the set is not full-dimensional).
    pub fn centroid(&self) -> Result<Option<DVector<f64>>> {
        todo!("polytope engine")
    }

    /// The two closed pieces `self ∩ {a·x <= c}` and `self ∩ {a·x >= c}`.
    pub fn cut(&self, a: &DVector<f64>, c: f64) -> Result<(Polytope, Polytope)> {
        todo!("polytope engine")
    }

    /// The pieces of DESIGN.md §3's split policies (full-dimensional pieces only, in a
    /// deterministic order: lower half before upper half, recursively).
    pub fn split(&self, policy: &SplitPolicy) -> Result<Vec<Polytope>> {
        todo!("polytope engine")
    }
}

/// Lifted test of a transition: is `{(x, u) : x ∈ cell, u ∈ U, A x + B u + f ∈ target}`
/// full-dimensional in `(x, u)`-space? (Sufficient for `cell ∩ Pre(target)` to be
/// full-dimensional; one LP.)
#[allow(unused_variables)] // placeholder body
pub fn lifted_transition_full_dim(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<bool> {
    todo!("polytope engine")
}

/// The label `V = {u ∈ U : ∃x ∈ cell, A x + B u + f ∈ target}` as a polytope in u-space
/// (exact projection).
#[allow(unused_variables)] // placeholder body
pub fn label_set(
    cell: &Polytope,
    map: &AffineMap,
    u: &Polytope,
    target: &Polytope,
) -> Result<Polytope> {
    todo!("polytope engine")
}

/// Exact volume of a union of (possibly overlapping) polytopes, dimensions 1–3, no sampling.
#[allow(unused_variables)] // placeholder body
pub fn union_volume(polys: &[Polytope]) -> Result<f64> {
    todo!("polytope engine")
}
