//! The input set U in the form the backends use: its vertices (for Minkowski sums and the
//! boxes of `B U`) and `U ∩ {rows}` with its full-dimensionality, exact without LPs for one
//! or two inputs (an interval, a polygon of the planar kernel) and by vertex arithmetic
//! beyond.

use super::backend::GResult;
use crate::polytope::polygon::{polygon_polytope, Polygon};
use crate::polytope::HalfSpace;
use crate::polytope::{Polytope, PolytopeError, VPoly, FULLDIM_TOL};

/// Input-space helper: `U ∩ {rows}` with its full-dimensionality, exact for `m <= 2`.
#[derive(Debug, Clone)]
enum UShape {
    /// No inputs (`m = 0`).
    Zero,
    /// An interval (`m = 1`).
    Interval(f64, f64),
    /// A polygon (`m = 2`).
    Poly(Polygon),
    /// Anything else (`m >= 3`), as a vertex-and-facet polytope.
    General(VPoly),
}

/// The input set in the form the backends use.
#[derive(Debug, Clone)]
pub(crate) struct InputSet {
    /// U itself.
    pub(crate) u: Polytope,
    shape: UShape,
    /// Vertices of U (for Minkowski sums), in u-space.
    pub(crate) verts: Vec<Vec<f64>>,
    /// The on-the-line tolerance (absolute, at the system's scale).
    pub(crate) eps: f64,
    /// The full-dimensionality threshold (`FULLDIM_TOL` × the system's scale).
    pub(crate) tol: f64,
}

impl InputSet {
    /// Prepares U (bounded, as the front end checks) with the tolerances of the system's scale.
    pub(crate) fn new(u: &Polytope, eps: f64, tol: f64) -> GResult<InputSet> {
        let m = u.dim();
        let (shape, verts) = match m {
            0 => (UShape::Zero, vec![vec![]]),
            1 => {
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for r in 0..u.n_rows() {
                    let a = u.a()[(r, 0)];
                    let b = u.b()[r];
                    if a > 0.0 {
                        hi = hi.min(b / a);
                    } else if a < 0.0 {
                        lo = lo.max(b / a);
                    } else if b < 0.0 {
                        hi = lo;
                    }
                }
                if !lo.is_finite() || !hi.is_finite() {
                    return Err(PolytopeError::Unbounded);
                }
                (UShape::Interval(lo, hi), vec![vec![lo], vec![hi]])
            }
            2 => {
                let poly = Polygon::of_polytope(u, eps).ok_or(PolytopeError::Unbounded)?;
                let verts = poly.v.iter().map(|p| p.to_vec()).collect();
                (UShape::Poly(poly), verts)
            }
            _ => {
                // U is bounded (checked when the model is lowered), so its vertices come from
                // its rows alone.
                let v =
                    VPoly::from_bounded_rows(u, tol / FULLDIM_TOL)?.ok_or(PolytopeError::Empty)?;
                let verts = v.vertices().to_vec();
                (UShape::General(v), verts)
            }
        };
        Ok(InputSet {
            u: u.clone(),
            shape,
            verts,
            eps,
            tol,
        })
    }

    /// `U ∩ {rows}` and whether it is full-dimensional. Rows with a zero normal are decided
    /// on the spot (kept only when violated).
    pub(crate) fn cut(&self, rows: &[HalfSpace]) -> GResult<(Polytope, bool)> {
        let m = self.u.dim();
        let mut live: Vec<HalfSpace> = Vec::new();
        for HalfSpace { a, b } in rows {
            let s = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if s <= self.eps {
                if *b < -self.eps {
                    // Violated everywhere: the empty set.
                    let empty = Polytope::from_rows(m, &[HalfSpace::new(vec![0.0; m], -1.0)])?;
                    return Ok((empty, false));
                }
                continue;
            }
            live.push(HalfSpace::new(a.clone(), *b));
        }
        if live.is_empty() {
            return Ok((self.u.clone(), m == 0 || self.full_u()));
        }
        match &self.shape {
            UShape::Zero => Ok((self.u.clone(), true)),
            UShape::Interval(lo, hi) => {
                let (mut lo, mut hi) = (*lo, *hi);
                for HalfSpace { a, b } in &live {
                    if a[0] > 0.0 {
                        hi = hi.min(b / a[0]);
                    } else {
                        lo = lo.max(b / a[0]);
                    }
                }
                let full = hi - lo > 2.0 * self.tol;
                if hi < lo {
                    hi = lo;
                }
                Ok((Polytope::from_box(&[lo], &[hi])?, full))
            }
            UShape::Poly(p) => {
                let mut q = p.clone();
                for HalfSpace { a, b } in &live {
                    q = q.clip([a[0], a[1]], *b, self.eps);
                    if q.v.len() < 3 {
                        break;
                    }
                }
                if q.is_full_dim(self.tol) {
                    Ok((polygon_polytope(&q)?, true))
                } else {
                    let mut all: Vec<HalfSpace> = self.u.half_spaces();
                    all.extend(live);
                    Ok((Polytope::from_rows(m, &all)?, false))
                }
            }
            UShape::General(v) => match v.clip(&live)? {
                Some(p) => Ok((p.polytope(), true)),
                None => {
                    let mut all: Vec<HalfSpace> = self.u.half_spaces();
                    all.extend(live);
                    Ok((Polytope::from_rows(m, &all)?, false))
                }
            },
        }
    }

    /// Whether U itself is full-dimensional.
    fn full_u(&self) -> bool {
        match &self.shape {
            UShape::Zero => true,
            UShape::Interval(lo, hi) => hi - lo > 2.0 * self.tol,
            UShape::Poly(p) => p.is_full_dim(self.tol),
            UShape::General(_) => true,
        }
    }
}
