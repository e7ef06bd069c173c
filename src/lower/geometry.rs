//! The geometric checks of a system (docs/semantics.md): X bounded and full-dimensional, U
//! bounded and non-empty, every region piece full-dimensional and meeting X in volume, every
//! mode domain full-dimensional, no two domains overlapping in volume, and the domains
//! covering X. "Volume" is the engine's full-dimensionality test, so sets that touch along a
//! face neither overlap nor leave a gap. Every one of these decisions is made at the system's
//! scale (`polytope::system_scale` of X's box), the scale at which both backends of the
//! abstraction judge cells: a domain the checks accept therefore never vanishes from A_M.
//!
//! Coverage is decided exactly: starting from `[X]`, each mode domain `{d_k · x <= e_k}`
//! removes itself from every remaining piece P by the successive cuts
//! `P ∩ {d_1 >= e_1}`, `P ∩ {d_1 <= e_1, d_2 >= e_2}`, …; the pieces that stay
//! full-dimensional at the end are the uncovered part.

use super::LowerError;
use crate::diagnostics::Span;
use crate::model::{Mode, Region};
use crate::polytope::{
    axis_ratio, system_scale, HalfSpace, Polytope, PolytopeError, MAX_AXIS_RATIO,
};
use crate::sema::{HMode, HSystem};

/// Most pieces the coverage test keeps before giving up (a bound on work, never reached by
/// models with a handful of modes).
const MAX_COVER_PIECES: usize = 20_000;

fn geo(e: PolytopeError, span: Span) -> LowerError {
    LowerError::Geometry {
        reason: e.to_string(),
        span,
    }
}

/// Checks that `set` is bounded and full-dimensional, as X and W must be: `unbounded` when it
/// is not bounded, `flat` when it is empty or has no volume. Volume is judged at `scale` (the
/// system's), or, for X itself (`None`), at the scale of X's own box, which is the system's
/// scale by definition. Returns the scale used.
pub(super) fn solid(
    set: &Polytope,
    span: Span,
    scale: Option<f64>,
    unbounded: LowerError,
    flat: LowerError,
) -> Result<f64, LowerError> {
    let bb = match set.bounding_box() {
        Ok(bb) => bb,
        Err(e) => {
            return Err(match e {
                PolytopeError::Unbounded => unbounded,
                PolytopeError::Empty => flat,
                e => geo(e, span),
            })
        }
    };
    let scale = scale.unwrap_or_else(|| system_scale(bb.lo.as_slice(), bb.hi.as_slice()));
    match set.is_full_dim_at(scale) {
        Ok(true) => Ok(scale),
        Ok(false) => Err(flat),
        Err(e) => Err(geo(e, span)),
    }
}

fn point(p: &Polytope, vars: &[String]) -> String {
    match p.chebyshev() {
        Ok(Some(b)) => {
            let parts: Vec<String> = vars
                .iter()
                .zip(b.center.iter())
                .map(|(v, c)| format!("{v} = {}", (c * 1e4).round() / 1e4 + 0.0))
                .collect();
            format!("({})", parts.join(", "))
        }
        _ => "(a point of it)".to_string(),
    }
}

/// X's box from the rows on one variable alone (its `x in [lo, hi]` bounds), when every axis
/// has both: the ranges are compared before any geometry, since an X too wide for the
/// tolerances may not even be measured.
fn declared_ranges(s: &HSystem) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = s.state_vars.len();
    let (mut lo, mut hi) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
    for r in &s.x_rows {
        let mut on = r.half.a.iter().enumerate().filter(|(_, c)| **c != 0.0);
        if let (Some((k, &c)), None) = (on.next(), on.next()) {
            if c > 0.0 {
                hi[k] = hi[k].min(r.half.b / c);
            } else {
                lo[k] = lo[k].max(r.half.b / c);
            }
        }
    }
    let finite = lo.iter().chain(&hi).all(|v| v.is_finite());
    let solid = lo.iter().zip(&hi).all(|(l, h)| l < h);
    (finite && solid).then_some((lo, hi))
}

/// `axis_ranges` when X's box `[lo, hi]` is beyond [`MAX_AXIS_RATIO`].
fn too_wide(s: &HSystem, lo: &[f64], hi: &[f64]) -> Option<LowerError> {
    if axis_ratio(lo, hi) <= MAX_AXIS_RATIO {
        return None;
    }
    let big = |k: usize| lo[k].abs().max(hi[k].abs());
    let wide = (0..lo.len()).max_by(|&a, &b| big(a).total_cmp(&big(b)))?;
    let narrow = (0..lo.len()).min_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))?;
    let name = |k: usize| s.state_vars.get(k).cloned().unwrap_or_default();
    Some(LowerError::AxisRanges {
        span: s.x_span,
        wide: name(wide),
        big: big(wide),
        narrow: name(narrow),
        width: hi[narrow] - lo[narrow],
        help: format!(
            "volume is judged to about 1e-7 of the largest coordinate, but never coarser than \
             1e-4 of the narrowest half-width; that works while the largest coordinate is at \
             most {MAX_AXIS_RATIO:e} times the narrowest half-width: rescale `{}` or `{}` \
             (kPa instead of Pa, mm instead of m) so that their ranges come closer",
            name(wide),
            name(narrow)
        ),
    })
}

/// Runs every check, pushing the failures onto `errors`; the system's scale when X is sound.
pub fn check(
    s: &HSystem,
    x: &Polytope,
    u: &Polytope,
    regions: &[Region],
    modes: &[Mode],
    errors: &mut Vec<LowerError>,
) -> Option<f64> {
    let (unbounded, empty) = (
        LowerError::UnboundedStateSpace { span: s.x_span },
        LowerError::EmptyStateSpace { span: s.x_span },
    );
    if let Some(e) = declared_ranges(s).and_then(|(lo, hi)| too_wide(s, &lo, &hi)) {
        errors.push(e);
        return None;
    }
    let scale = match solid(x, s.x_span, None, unbounded, empty) {
        Ok(scale) => scale,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    // X bounded by `where` constraints: its box, now that it is known to exist.
    if let Some(e) = x
        .bounding_box()
        .ok()
        .and_then(|bb| too_wide(s, bb.lo.as_slice(), bb.hi.as_slice()))
    {
        errors.push(e);
        return None;
    }
    if u.dim() > 0 {
        match u.bounding_box() {
            Err(PolytopeError::Unbounded) => {
                errors.push(LowerError::UnboundedInputSet { span: s.u_span })
            }
            Err(PolytopeError::Empty) => errors.push(LowerError::EmptyInputSet { span: s.u_span }),
            Err(e) => errors.push(geo(e, s.u_span)),
            Ok(_) => {}
        }
    }
    check_regions(s, x, regions, scale, errors);
    let live = live_modes(s, modes, scale, errors);
    if !errors.is_empty() || live.is_empty() {
        return Some(scale);
    }
    check_cover(s, x, &live, scale, errors);
    Some(scale)
}

/// Each region piece full-dimensional and meeting X.
fn check_regions(
    s: &HSystem,
    x: &Polytope,
    regions: &[Region],
    scale: f64,
    errors: &mut Vec<LowerError>,
) {
    for (r, hr) in regions.iter().zip(&s.regions) {
        for (piece, hp) in r.pieces.iter().zip(&hr.pieces) {
            let span = hp.span;
            match piece.is_full_dim_at(scale) {
                Ok(false) => {
                    errors.push(LowerError::EmptyRegion {
                        name: r.name.clone(),
                        span,
                    });
                    continue;
                }
                Err(e) => {
                    errors.push(geo(e, span));
                    continue;
                }
                Ok(true) => {}
            }
            match piece.intersect(x).and_then(|p| p.is_full_dim_at(scale)) {
                Ok(true) => {}
                Ok(false) => errors.push(LowerError::RegionOutside {
                    name: r.name.clone(),
                    span,
                    x_span: s.x_span,
                }),
                Err(e) => errors.push(geo(e, span)),
            }
        }
    }
}

/// The modes with a full-dimensional domain, with their HIR; the empty ones and every
/// overlap of two (that can apply together) are errors.
fn live_modes<'m>(
    s: &'m HSystem,
    modes: &'m [Mode],
    scale: f64,
    errors: &mut Vec<LowerError>,
) -> Vec<(&'m Mode, &'m HMode)> {
    let mut live = Vec::new();
    for (m, hm) in modes.iter().zip(&s.modes) {
        match m.domain.is_full_dim_at(scale) {
            Ok(true) => live.push((m, hm)),
            Ok(false) => errors.push(LowerError::EmptyModeDomain {
                name: m.name.clone(),
                span: hm.domain.span,
            }),
            Err(e) => errors.push(geo(e, hm.domain.span)),
        }
    }
    for (j, (mj, hj)) in live.iter().enumerate() {
        for (mi, hi) in &live[..j] {
            // Modes chosen by different values of the discrete input never apply together.
            if let (Some(a), Some(b)) = (hi.when, hj.when) {
                if a != b {
                    continue;
                }
            }
            match mi.domain.intersect(&mj.domain) {
                Ok(both) => match both.is_full_dim_at(scale) {
                    Ok(true) => errors.push(LowerError::ModeOverlap {
                        first: mi.name.clone(),
                        second: mj.name.clone(),
                        span: hj.domain.span,
                        other: hi.domain.span,
                        help: format!(
                            "both apply around {}; every state must have exactly one mode: tighten one of the domains",
                            point(&both, &s.state_vars)
                        ),
                    }),
                    Ok(false) => {}
                    Err(e) => errors.push(geo(e, hj.domain.span)),
                },
                Err(e) => errors.push(geo(e, hj.domain.span)),
            }
        }
    }
    live
}

/// X covered by the live modes' domains, once per value of the discrete input.
fn check_cover(
    s: &HSystem,
    x: &Polytope,
    live: &[(&Mode, &HMode)],
    scale: f64,
    errors: &mut Vec<LowerError>,
) {
    // Without a discrete input one cover; with one, a cover per value (the modes chosen by
    // it and those without `when`).
    let values: Vec<Option<usize>> = match &s.switch {
        Some(sw) => (0..sw.values.len()).map(Some).collect(),
        None => vec![None],
    };
    for v in values {
        let of_v: Vec<_> = live
            .iter()
            .filter(|(_, h)| h.when.is_none() || h.when == v)
            .map(|(_, h)| h)
            .collect();
        let under = match (v, &s.switch) {
            (Some(v), Some(sw)) => format!(" when `{} == {}`", sw.name, sw.values[v]),
            _ => String::new(),
        };
        match uncovered(x, &of_v, s.state_vars.len(), scale) {
            Ok(None) => {}
            Ok(Some(p)) => errors.push(LowerError::Uncovered {
                span: s.x_span,
                help: format!(
                    "no mode applies{under} around {}: add a mode there or widen a domain",
                    point(&p, &s.state_vars)
                ),
            }),
            Err(e) => errors.push(geo(e, s.x_span)),
        }
    }
}

/// A full-dimensional piece of X (at the system's `scale`) outside every domain, if there is
/// one.
fn uncovered(
    x: &Polytope,
    modes: &[&&crate::sema::HMode],
    n: usize,
    scale: f64,
) -> Result<Option<Polytope>, PolytopeError> {
    let mut pieces = vec![x.clone()];
    for m in modes {
        let rows = &m.domain.rows;
        let mut next = Vec::new();
        for p in &pieces {
            // p \ D = ∪_k p ∩ {d_1 <= e_1, …, d_{k-1} <= e_{k-1}, d_k >= e_k}
            let mut prefix = p.clone();
            for r in rows {
                let neg: Vec<f64> = r.half.a.iter().map(|v| -v).collect();
                let outside = prefix
                    .intersect(&Polytope::from_rows(n, &[HalfSpace::new(neg, -r.half.b)])?)?;
                if outside.is_full_dim_at(scale)? {
                    next.push(outside);
                }
                prefix =
                    prefix.intersect(&Polytope::from_rows(n, std::slice::from_ref(&r.half))?)?;
                if !prefix.is_full_dim_at(scale)? {
                    break;
                }
            }
            if next.len() > MAX_COVER_PIECES {
                return Err(PolytopeError::Solver(
                    "the coverage test needs too many pieces".into(),
                ));
            }
        }
        pieces = next;
        if pieces.is_empty() {
            return Ok(None);
        }
    }
    Ok(pieces.into_iter().next())
}
