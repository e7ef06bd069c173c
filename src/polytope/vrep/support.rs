//! Projection onto one or two coordinates by support LPs ([`VPoly::project_by_support`]), for
//! lifted sets whose vertices are too many to enumerate, and the low-dimensional hulls it
//! returns (also those of the vertex projection in `mod.rs`).

use super::super::linalg::Orthonormal;
use super::super::simplex::SmallLp;
use super::*;

/// A support value beyond the current hull by more than this × scale adds a point to it
/// ([`VPoly::project_by_support`]); below it the hull's facet is the projection's.
pub const SUPPORT_TOL: f64 = 1e-7;

/// Two support directions (unit vectors) within this (∞-norm) are one: the support value of
/// one confirms a hull facet with the other normal ([`VPoly::project_by_support`]).
pub const SUPPORT_DIR_TOL: f64 = 1e-9;
/// Most LPs one [`VPoly::project_by_support`] solves before it stops with an error that names
/// it.
pub const MAX_SUPPORT_LPS: usize = 400;

impl VPoly {
    /// The projection onto the first `k` (1 or 2) coordinates of the bounded set
    /// `{z : a · z <= b}` (`rows`), from support LPs: an inner hull of points of the
    /// projection grows until the support value of every facet of the hull meets the facet
    /// (within `SUPPORT_TOL` × `scale`), and that hull is the result: its vertices are
    /// support points and each of its facets is confirmed by an LP, so it is exact by
    /// construction (within the tolerance, both ways). It costs one LP per facet and per
    /// point added, and no enumeration in the lifted space, whose vertices can be many (the
    /// product of a cell's and U's). `None` when the set is empty or its projection is not
    /// full-dimensional (the caller projects the H-form then).
    pub fn project_by_support(rows: &[HalfSpace], k: usize, scale: f64) -> Result<Option<VPoly>> {
        let Some(r) = checked_unit_rows(rows, k, scale)? else {
            return Ok(None);
        };
        let mut lps = 0usize;
        hull_by_support(k, scale, |c| support_point(&r, c, k, &mut lps))
    }

    /// [`VPoly::project_by_support`] with its support LPs solved by the small-LP walk
    /// (`polytope/simplex.rs`), each from the last one's optimum, instead of clarabel: the
    /// same hull, for a set of at most 8 coordinates (`SIMPLEX_MAX_DIM`). An error
    /// ([`PolytopeError::TooComplex`] when the walk gives up) tells the caller to take its
    /// other way.
    pub fn project_by_walk(rows: &[HalfSpace], k: usize, scale: f64) -> Result<Option<VPoly>> {
        let Some(r) = checked_unit_rows(rows, k, scale)? else {
            return Ok(None);
        };
        let d = r.n;
        let Some(mut lp) = SmallLp::new(&r, scale)? else {
            return Ok(None);
        };
        let mut lps = 0usize;
        let mut obj = vec![0.0; d];
        hull_by_support(k, scale, |c| {
            lps += 1;
            if lps > MAX_SUPPORT_LPS {
                return Err(too_complex("projection by support LPs", d));
            }
            obj[..k].copy_from_slice(c);
            Ok(Some(lp.maximize(&obj)?[..k].to_vec()))
        })
    }
}

/// The rows of a projection onto `k` (1 or 2) coordinates, checked (one dimension, `k` within
/// it) and with unit normals; `None` when there are none or a constant row is violated.
fn checked_unit_rows(rows: &[HalfSpace], k: usize, scale: f64) -> Result<Option<Rows>> {
    let Some(d) = rows.first().map(|h| h.a.len()) else {
        return Ok(None);
    };
    if !(1..=2).contains(&k) || k > d {
        return Err(PolytopeError::DimensionMismatch {
            expected: d,
            found: k,
        });
    }
    let mut raw = Rows::with_capacity(d, rows.len());
    for h in rows {
        crate::polytope::rows::same_dim(d, h.a.len())?;
        raw.push(&h.a, h.b);
    }
    Ok(unit_rows(&raw, scale).ok())
}

/// The hull of [`VPoly::project_by_support`] from its support function: `support(c)` is the
/// first `k` coordinates of a point of the set that maximises `c` on them (`None`: the set is
/// empty).
fn hull_by_support(
    k: usize,
    scale: f64,
    mut support: impl FnMut(&[f64]) -> Result<Option<Vec<f64>>>,
) -> Result<Option<VPoly>> {
    {
        let tol = SUPPORT_TOL * scale;
        let mut pts: Vec<Vec<f64>> = Vec::new();
        for j in 0..k {
            for sgn in [1.0, -1.0] {
                let mut c = vec![0.0; k];
                c[j] = sgn;
                match support(&c)? {
                    Some(p) => pts.push(p),
                    None => return Ok(None),
                }
            }
        }
        // Fewer than k + 1 affinely independent points: the normal of their hull, both ways.
        loop {
            let refs: Vec<&[f64]> = pts.iter().map(|p| p.as_slice()).collect();
            let dim = affine_dim(&refs, k);
            if dim == k {
                break;
            }
            let c = complement_direction(&pts, k);
            let base = dot(&c, &pts[0]);
            let mut grew = false;
            for sgn in [1.0, -1.0] {
                let cs: Vec<f64> = c.iter().map(|v| sgn * v).collect();
                if let Some(p) = support(&cs)? {
                    if sgn * (dot(&c, &p) - base) > tol {
                        pts.push(p);
                        grew = true;
                    }
                }
            }
            if !grew {
                return Ok(None);
            }
        }
        // Every support value found, by its direction: a hull row with the direction of one
        // and an offset at least that value (within the tolerance) is confirmed without an LP.
        let mut known: Vec<HalfSpace> = Vec::new();
        for j in 0..k {
            for sgn in [1.0, -1.0] {
                let mut c = vec![0.0; k];
                c[j] = sgn;
                let h = pts[2 * j + usize::from(sgn < 0.0)][j] * sgn;
                known.push(HalfSpace::new(c, h));
            }
        }
        loop {
            // The result is this hull: its vertices are support points (points of the
            // projection), and it is returned only once every one of its facets is confirmed
            // by a support LP, so it lies within the tolerance of the projection both ways.
            // Its vertices are never re-intersected from its rows: two nearly equal support
            // points give an edge with an arbitrary normal, and the rows' vertices then lose a
            // facet.
            let hull = low_dim_hull(&dedup_points(Points::from_vecs(k, &pts), scale), k, scale)?;
            let Some(hull) = hull else {
                return Ok(None);
            };
            let mut added = false;
            for i in 0..hull.rows.m() {
                let (c, b) = (hull.rows.row(i), hull.rows.b[i]);
                if known
                    .iter()
                    .any(|k| inf_dist(c, &k.a) <= SUPPORT_DIR_TOL && k.b <= b + tol)
                {
                    continue;
                }
                let Some(p) = support(c)? else {
                    return Ok(None);
                };
                let h = dot(c, &p);
                known.push(HalfSpace::new(c.to_vec(), h));
                if h - b > tol {
                    pts.push(p);
                    added = true;
                }
            }
            if !added {
                return Ok(Some(hull));
            }
        }
    }
}

/// The first `k` coordinates of a point of the set `{z : r}` that maximises `c · z` (`c` on
/// the first `k` coordinates), by one support LP counted in `lps` (at most
/// [`MAX_SUPPORT_LPS`]); `None` when the set is empty.
fn support_point(r: &Rows, c: &[f64], k: usize, lps: &mut usize) -> Result<Option<Vec<f64>>> {
    let d = r.n;
    *lps += 1;
    if *lps > MAX_SUPPORT_LPS {
        return Err(too_complex("projection by support LPs", d));
    }
    let mut obj = vec![0.0; d];
    for (o, v) in obj.iter_mut().zip(c) {
        *o = -v;
    }
    Ok(match minimize(&obj, &r.a, &r.b)? {
        Lp::Optimal { x, .. } => Some(x[..k].to_vec()),
        Lp::Infeasible => None,
        Lp::Unbounded => {
            return Err(PolytopeError::Solver(
                "a support LP of a bounded set is unbounded".into(),
            ))
        }
    })
}

/// A normal component below this (after normalisation) is rounding and is set to zero, so that
/// a hull edge along an axis has the exact axis normal that elimination would give it (the
/// edge's offset is then taken at its farther end, so the set does not shrink).
pub const HULL_SNAP_TOL: f64 = 1e-12;

/// The polytope `conv(pts)` in `R^k`, `k` = 1 or 2 (`pts` distinct, sorted lexicographically):
/// the interval of the extreme values, or the convex hull by Andrew's monotone chain, in which
/// a point within the tight tolerance of the line through its neighbours is not a vertex.
/// `None` when the hull is not full-dimensional.
pub(super) fn low_dim_hull(pts: &Points, k: usize, s: f64) -> Result<Option<VPoly>> {
    let tight = VERTEX_TIGHT_TOL * s;
    let mut rows = Rows::new(k);
    let verts = if k == 1 {
        let (Some(lo), Some(hi)) = (pts.first().map(|p| p[0]), pts.last().map(|p| p[0])) else {
            return Ok(None);
        };
        rows.push(&[-1.0], -lo);
        rows.push(&[1.0], hi);
        Points::from_vecs(1, &[vec![lo], vec![hi]])
    } else {
        if pts.len() < 3 {
            return Ok(None);
        }
        // Andrew's monotone chain with the exact orientation test (`b` is dropped unless
        // `a, b, c` turn counter-clockwise): a tolerance here would misjudge a point beyond
        // `c` on a nearly vertical line (the lexicographic order of points whose first
        // coordinates differ by a rounding error) and drop a vertex of the hull.
        let turn = |a: &[f64], b: &[f64], c: &[f64]| {
            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        };
        let mut hull: Vec<usize> = Vec::with_capacity(pts.len() + 1);
        for pass in 0..2 {
            let start = hull.len();
            let order: Box<dyn Iterator<Item = usize>> = if pass == 0 {
                Box::new(0..pts.len())
            } else {
                Box::new((0..pts.len()).rev())
            };
            for i in order {
                while hull.len() >= start + 2
                    && turn(
                        &pts[hull[hull.len() - 2]],
                        &pts[hull[hull.len() - 1]],
                        &pts[i],
                    ) <= 0.0
                {
                    hull.pop();
                }
                hull.push(i);
            }
            // the last point of a chain starts the other one
            hull.pop();
        }
        // Then a vertex within the tight tolerance of the line through its neighbours on the
        // hull is none (on a convex polygon it lies between them, so the set moves by less
        // than the tolerance).
        if hull.len() < 3 {
            return Ok(None);
        }
        let mut changed = true;
        while changed && hull.len() >= 3 {
            changed = false;
            for e in 0..hull.len() {
                let h = hull.len();
                let (a, b, c) = (
                    &pts[hull[(e + h - 1) % h]],
                    &pts[hull[e]],
                    &pts[hull[(e + 1) % h]],
                );
                let l = (c[0] - a[0]).hypot(c[1] - a[1]);
                if turn(a, b, c) <= tight * l {
                    hull.remove(e);
                    changed = true;
                    break;
                }
            }
        }
        for (e, &i) in hull.iter().enumerate() {
            let j = hull[(e + 1) % hull.len()];
            let (p, q) = (&pts[i], &pts[j]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let l = dx.hypot(dy);
            // outward normal of a counter-clockwise edge
            let mut c = [dy / l, -dx / l];
            if c.iter().any(|v| v.abs() <= HULL_SNAP_TOL) {
                c = c.map(|v| {
                    if v.abs() <= HULL_SNAP_TOL {
                        0.0
                    } else {
                        v.signum()
                    }
                });
            }
            rows.push(&c, dot(&c, p).max(dot(&c, q)));
        }
        hull.sort_by(|&a, &b| lex(&pts[a], &pts[b]));
        let mut verts = Points::with_capacity(2, hull.len());
        for &i in &hull {
            verts.push(&pts[i]);
        }
        verts
    };
    let p = VPoly {
        rows,
        verts,
        tight: Vec::new(),
        // the hull's vertices are among the deduplicated points (and the interval's ends
        // are two when it is full-dimensional)
        apart: if k == 1 { 0.0 } else { VERTEX_MERGE_TOL * s },
        scale: s,
    };
    Ok(if p.full_dim()? { Some(p) } else { None })
}

/// A unit vector orthogonal to the affine hull of some points of `R^k` (of dimension < k).
fn complement_direction(pts: &[Vec<f64>], k: usize) -> Vec<f64> {
    // Gram–Schmidt on the differences, then on the unit vectors
    let mut basis = Orthonormal::new(AFFINE_RANK_TOL);
    for p in &pts[1..] {
        let d: Vec<f64> = p.iter().zip(&pts[0]).map(|(a, b)| a - b).collect();
        basis.push(&d);
    }
    for j in 0..k {
        let mut e = vec![0.0; k];
        e[j] = 1.0;
        // the first unit vector independent of the hull's directions, made orthogonal
        if basis.push(&e) {
            // `push` returned true: the vector is on the stack.
            if let Some(v) = basis.pop() {
                return v;
            }
        }
    }
    let mut e = vec![0.0; k];
    e[0] = 1.0;
    e
}
