//! Per-axis scaling of systems whose state axes have very different ranges (docs/semantics.md,
//! "Units"): a pressure in Pa beside a stroke in m.
//!
//! Both backends judge sets with one scale per system (`polytope::system_scale`): a set has
//! volume when its Chebyshev radius exceeds a threshold, and vertices are compared on a grid,
//! both in the units of the file. With axes 10⁷ apart one scale is too coarse for the narrow
//! axis or too fine for the wide one, so the same model in Pa and m and in kPa and mm used to
//! give different transitions (the thin intersections along the narrow axis were judged
//! differently). For such a system the backend works in coordinates `z = D⁻¹ x` in which
//! every axis has about the range of the widest one, and [`Scaled`] translates between the
//! two at the backend's boundary: cells come out, and rows and regions go in, in the file's
//! units. `D` holds powers of two, so the translation is exact in floating point.
//!
//! What the file's units mean is kept: the split policy measures diameters and cuts at
//! midpoints in the file's units ([`Halving`] below), so `split contract(norm = inf)`
//! splits the same cells as before. Systems whose axes are within [`AXIS_SCALE_RATIO`] of
//! each other are built unscaled, exactly as before.

use super::backend::{Backend, GResult};
use crate::model::{Disturbance, Mode, Region, System};
use crate::polytope::split::Halving;
use crate::polytope::HalfSpace;
use crate::polytope::{AffineMap, Norm, Polytope};
use nalgebra::{DMatrix, DVector};

/// The ratio of X's widest to its narrowest half-width from which a system is built in
/// scaled coordinates (2¹⁰). Below it one scale serves every axis (the single scale caps at a
/// thousand narrowest half-widths, `polytope::NARROW_AXIS_CAP`), and no model of the
/// repository reaches it, so their outputs are those of the unscaled build.
pub const AXIS_SCALE_RATIO: f64 = 1024.0;

/// The per-axis factors `D` (powers of two, the widest axis 1) of `sys`, `None` when its
/// axes are within [`AXIS_SCALE_RATIO`] of each other or X has no finite box.
pub fn axis_factors(sys: &System) -> Option<Vec<f64>> {
    let bb = sys.x.bounding_box().ok()?;
    let w: Vec<f64> = bb
        .lo
        .iter()
        .zip(bb.hi.iter())
        .map(|(l, h)| 0.5 * (h - l))
        .collect();
    let widest = w.iter().copied().fold(0.0f64, f64::max);
    let narrowest = w.iter().copied().fold(f64::INFINITY, f64::min);
    if !(narrowest > 0.0 && widest.is_finite()) || widest < AXIS_SCALE_RATIO * narrowest {
        return None;
    }
    // z_i = x_i / d_i has a half-width within a factor √2 of the widest one.
    Some(
        w.iter()
            .map(|&wi| (wi / widest).log2().round().exp2())
            .collect(),
    )
}

/// `sys` in the coordinates `z = D⁻¹ x`: `X`, the domains and the regions are `{z : D z ∈ ·}`,
/// and each mode `x⁺ = A x + B u + E w + f` becomes `z⁺ = D⁻¹A D z + D⁻¹B u + D⁻¹E w + D⁻¹f`.
/// Inputs and disturbances keep their units.
pub fn scaled_system(sys: &System, d: &[f64]) -> GResult<System> {
    let dm = DMatrix::from_diagonal(&DVector::from_column_slice(d));
    let inv = DMatrix::from_diagonal(&DVector::from_iterator(d.len(), d.iter().map(|v| 1.0 / v)));
    let set = |p: &Polytope| to_z(p, &dm);
    let modes = sys
        .modes
        .iter()
        .map(|m| {
            Ok(Mode {
                name: m.name.clone(),
                domain: set(&m.domain)?,
                map: AffineMap {
                    a: &inv * &m.map.a * &dm,
                    b: &inv * &m.map.b,
                    f: &inv * &m.map.f,
                },
                // The continuous-time form is only written to files, from the system in the
                // file's units; the choice of a discrete input has no unit.
                ..m.clone()
            })
        })
        .collect::<GResult<Vec<_>>>()?;
    let regions = sys
        .regions
        .iter()
        .map(|r| {
            Ok(Region {
                name: r.name.clone(),
                pieces: r.pieces.iter().map(set).collect::<GResult<Vec<_>>>()?,
            })
        })
        .collect::<GResult<Vec<_>>>()?;
    Ok(System {
        x: set(&sys.x)?,
        regions,
        modes,
        disturbance: sys.disturbance.as_ref().map(|dist| Disturbance {
            vars: dist.vars.clone(),
            w: dist.w.clone(),
            e: dist.e.iter().map(|e| &inv * e).collect(),
        }),
        ..sys.clone()
    })
}

/// `{z : D z ∈ p}`.
fn to_z(p: &Polytope, dm: &DMatrix<f64>) -> GResult<Polytope> {
    p.preimage(dm, &DVector::zeros(p.dim()))
}

/// A backend built on [`scaled_system`] seen in the file's units: what goes in (rows,
/// regions, split cuts) is scaled to `z`, what comes out (boxes, diameters, volumes,
/// polytopes, vertices) back to `x`. Input sets (of transitions, exits) have no state axis and pass
/// through; keys and pre-sets stay in `z`, where the inner backend compares them.
pub struct Scaled<B> {
    inner: B,
    /// `D`, per state axis.
    d: Vec<f64>,
    /// `diag(D)` as a matrix, for regions.
    dm: DMatrix<f64>,
    /// `diag(D⁻¹)`, for cells going out.
    inv: DMatrix<f64>,
    /// `det D`, the factor of volumes.
    det: f64,
}

impl<B: Backend> Scaled<B> {
    /// Wraps `inner`, a backend built on `scaled_system(sys, d)`.
    pub fn new(inner: B, d: Vec<f64>) -> Scaled<B> {
        let dm = DMatrix::from_diagonal(&DVector::from_column_slice(&d));
        let inv =
            DMatrix::from_diagonal(&DVector::from_iterator(d.len(), d.iter().map(|v| 1.0 / v)));
        let det = d.iter().product();
        Scaled {
            inner,
            d,
            dm,
            inv,
            det,
        }
    }

    fn row_to_z(&self, HalfSpace { a, b }: &HalfSpace) -> HalfSpace {
        HalfSpace::new(a.iter().zip(&self.d).map(|(ai, di)| ai * di).collect(), *b)
    }

    fn to_x(&self, v: &[f64]) -> Vec<f64> {
        v.iter().zip(&self.d).map(|(vi, di)| vi * di).collect()
    }
}

impl<B: Backend> Backend for Scaled<B> {
    type C = B::C;
    type Pre = B::Pre;

    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn grid(&self) -> f64 {
        self.inner.grid()
    }
    fn x_volume(&self) -> GResult<f64> {
        Ok(self.inner.x_volume()? * self.det)
    }
    fn mode_cell(&self, mode: usize) -> GResult<Option<B::C>> {
        self.inner.mode_cell(mode)
    }
    fn clip(&self, c: &B::C, rows: &[HalfSpace]) -> GResult<Option<B::C>> {
        let rows: Vec<HalfSpace> = rows.iter().map(|r| self.row_to_z(r)).collect();
        self.inner.clip(c, &rows)
    }
    fn inside(&self, c: &B::C, p: &Polytope) -> GResult<bool> {
        self.inner.inside(c, &to_z(p, &self.dm)?)
    }
    fn bbox(&self, c: &B::C) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = self.inner.bbox(c);
        (self.to_x(&lo), self.to_x(&hi))
    }
    fn image_box(&self, mode: usize, c: &B::C) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = self.inner.image_box(mode, c);
        (self.to_x(&lo), self.to_x(&hi))
    }
    fn image_dependent_axes(&self, mode: usize) -> Vec<bool> {
        self.inner.image_dependent_axes(mode)
    }
    fn pre(&self, mode: usize, c: &B::C) -> GResult<Option<B::Pre>> {
        self.inner.pre(mode, c)
    }
    fn meet(&self, c: &B::C, pre: &B::Pre) -> GResult<Option<B::C>> {
        self.inner.meet(c, pre)
    }
    fn meets(&self, c: &B::C, pre: &B::Pre) -> GResult<bool> {
        self.inner.meets(c, pre)
    }
    fn input_set(&self, mode: usize, from: &B::C, to: &B::C) -> GResult<Polytope> {
        self.inner.input_set(mode, from, to)
    }
    fn exits(&self, mode: usize, c: &B::C) -> GResult<Vec<Polytope>> {
        self.inner.exits(mode, c)
    }
    // `Pre_i(X)` in z, with the inner backend's tests on it (not the provided ones, whose
    // clips would scale the rows again).
    fn pre_x(&self, mode: usize) -> Option<&[HalfSpace]> {
        self.inner.pre_x(mode)
    }
    fn within(&self, c: &B::C, rows: &[HalfSpace]) -> bool {
        self.inner.within(c, rows)
    }
    fn inside_pre_x(&self, mode: usize, c: &B::C) -> GResult<bool> {
        self.inner.inside_pre_x(mode, c)
    }
    fn outside_pre_x(&self, mode: usize, c: &B::C) -> GResult<Vec<B::C>> {
        self.inner.outside_pre_x(mode, c)
    }
    fn key(&self, c: &B::C) -> Vec<i64> {
        self.inner.key(c)
    }
    fn diam(&self, c: &B::C, norm: Norm) -> GResult<f64> {
        Ok(match norm {
            // The sup-norm diameter of a convex set is its box's longest side.
            Norm::Inf => {
                let (lo, hi) = self.bbox(c);
                lo.iter().zip(&hi).map(|(l, h)| h - l).fold(0.0, f64::max)
            }
            // A polytope's diameter is attained at two vertices.
            Norm::Euclid => {
                let v = self.vertices(c)?;
                let mut best = 0.0f64;
                for (i, p) in v.iter().enumerate() {
                    for q in &v[i + 1..] {
                        let d2: f64 = p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
                        best = best.max(d2);
                    }
                }
                best.sqrt()
            }
        })
    }
    fn volume(&self, c: &B::C) -> GResult<f64> {
        Ok(self.inner.volume(c)? * self.det)
    }
    fn polytope(&self, c: &B::C) -> GResult<Polytope> {
        // The inner rows, in their (canonical) order, over x; each row scaled back to a
        // largest coefficient of 1 as the backends write them. A positive diagonal map keeps
        // the angular order of the normals, so the order stays canonical.
        let p = self.inner.polytope(c)?;
        let mut a = p.a() * &self.inv;
        let mut b = p.b().clone();
        for r in 0..a.nrows() {
            let s = a.row(r).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if s > 0.0 {
                a.row_mut(r).scale_mut(1.0 / s);
                b[r] /= s;
            }
        }
        Polytope::new(a, b)
    }
    fn vertices(&self, c: &B::C) -> GResult<Vec<Vec<f64>>> {
        Ok(self
            .inner
            .vertices(c)?
            .iter()
            .map(|v| self.to_x(v))
            .collect())
    }
}

/// The split policy in the file's units: boxes and diameters in `x`, cuts at `x`'s midpoints
/// (each half as the inner backend's clip keeps it, as its own cut does).
impl<B: Backend> Halving for Scaled<B> {
    type Cell = B::C;

    fn extent(&self, c: &B::C) -> GResult<(Vec<f64>, Vec<f64>)> {
        Ok(self.bbox(c))
    }
    fn diameter(&self, c: &B::C, norm: Norm) -> GResult<f64> {
        self.diam(c, norm)
    }
    fn cut(&self, c: &B::C, axis: usize, at: f64) -> GResult<[Option<B::C>; 2]> {
        let mut a = vec![0.0; self.dim()];
        a[axis] = 1.0;
        let neg: Vec<f64> = a.iter().map(|v| -v).collect();
        Ok([
            self.clip(c, &[HalfSpace::new(a, at)])?,
            self.clip(c, &[HalfSpace::new(neg, -at)])?,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factors are powers of two, 1 on the widest axis, and none for comparable axes.
    #[test]
    fn factors_are_powers_of_two_only_for_far_apart_axes() {
        let sys = |hi: &[f64]| {
            let lo = vec![0.0; hi.len()];
            System {
                name: "s".into(),
                state_vars: vec![],
                input_vars: vec![],
                x: Polytope::from_box(&lo, hi).unwrap_or_else(|_| Polytope::empty(hi.len())),
                u: Polytope::universe(0),
                regions: vec![],
                modes: vec![],
                abstraction: Default::default(),
                controller: Default::default(),
                disturbance: None,
                switch: None,
                sample: None,
            }
        };
        assert_eq!(
            axis_factors(&sys(&[2e6, 0.05])),
            Some(vec![1.0, 2f64.powi(-25)])
        );
        assert_eq!(axis_factors(&sys(&[2e3, 50.0])), None);
        assert_eq!(axis_factors(&sys(&[1.0, 1.0, 1e-3])), None);
        assert_eq!(
            axis_factors(&sys(&[1.0, 4096.0])),
            Some(vec![2f64.powi(-12), 1.0])
        );
    }
}
