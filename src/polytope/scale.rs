//! The scale of a system, at which every full-dimensionality decision about its sets is made
//! ([`FULLDIM_TOL`] times [`system_scale`]), and the ratio of its axes that the tolerances
//! can serve ([`MAX_AXIS_RATIO`]).

/// Radius below which a Chebyshev ball counts as "no interior" (relative to the scale of the
/// problem, see the engine's docs).
pub const FULLDIM_TOL: f64 = 1e-7;

/// The scale of a system (docs/semantics.md): the largest absolute coordinate of X's bounding
/// box `[lo, hi]`, at least 1, but at most [`NARROW_AXIS_CAP`] times X's narrowest half-width
/// (so a pressure in Pa beside a stroke in m is judged as finely as the stroke needs). Every full-dimensionality decision about one system's sets (X,
/// W, its mode domains and regions in the checks, its cells and pre-sets in both backends of
/// the abstraction, its input sets) is made at this one scale, with
/// [`super::Polytope::is_full_dim_at`] or the backends' equivalents, so the checks and the
/// abstraction never disagree about which sets have volume.
pub fn system_scale(lo: &[f64], hi: &[f64]) -> f64 {
    let big = lo.iter().chain(hi).fold(1.0f64, |m, v| m.max(v.abs()));
    let narrow = narrowest_half_width(lo, hi);
    if narrow > 0.0 && narrow.is_finite() {
        big.min(NARROW_AXIS_CAP * narrow)
    } else {
        big
    }
}

/// The cap of [`system_scale`] in units of X's narrowest half-width: a set needs a Chebyshev
/// radius above `FULLDIM_TOL × NARROW_AXIS_CAP` (1e-4) of that half-width at most, whatever
/// the units of the other axes. Models whose axes have comparable ranges (every model whose
/// largest coordinate is below a thousand times its narrowest half-width) never reach the cap,
/// so for them the scale is the largest coordinate as before.
pub const NARROW_AXIS_CAP: f64 = 1e3;

/// The largest ratio between X's largest coordinate (at least 1) and its narrowest half-width
/// that the tolerances can serve: beyond it the rounding of the largest coordinates
/// (`f64::EPSILON` × the largest, amplified by the clips) reaches the capped full-dimensionality
/// threshold of the narrowest axis, and the front end asks for a rescaling instead
/// ([`axis_ratio`]).
pub const MAX_AXIS_RATIO: f64 = 1e9;

/// The ratio of X's largest coordinate (at least 1) to its narrowest half-width, from X's box
/// `[lo, hi]`; compared with [`MAX_AXIS_RATIO`].
pub fn axis_ratio(lo: &[f64], hi: &[f64]) -> f64 {
    let big = lo.iter().chain(hi).fold(1.0f64, |m, v| m.max(v.abs()));
    big / narrowest_half_width(lo, hi)
}

fn narrowest_half_width(lo: &[f64], hi: &[f64]) -> f64 {
    lo.iter()
        .zip(hi)
        .map(|(l, h)| 0.5 * (h - l))
        .fold(f64::INFINITY, f64::min)
}
