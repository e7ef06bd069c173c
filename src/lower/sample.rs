//! The exact zero-order-hold discretisation of a continuous-time mode
//! `dx/dt = A x + B u + E w + f` over the sampling period τ (docs/semantics.md, "Continuous
//! time"): with the input, the disturbance and the affine term held constant over a period,
//!
//! ```text
//! x(τ) = e^{Aτ} x(0) + (∫_0^τ e^{As} ds) (B u + E w + f).
//! ```
//!
//! Both factors come from one exponential of the augmented matrix
//! `[[A, B, E, f], [0, 0, 0, 0]] τ`, whose top blocks are `e^{Aτ}` and `∫_0^τ e^{As} ds · [B E f]`.
//! It needs no inverse of `A`, so a singular `A` (an integrator) is exact too.

use crate::model::Continuous;
use nalgebra::{DMatrix, DVector};

/// The discretised `(A_d, B_d, f_d, E_d)` of a continuous-time mode over period `tau`.
pub fn zero_order_hold(
    c: &Continuous,
    tau: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>, DMatrix<f64>) {
    let n = c.a.nrows();
    let (m, q) = (c.b.ncols(), c.e.ncols());
    let size = n + m + q + 1;
    let mut aug = DMatrix::zeros(size, size);
    aug.view_mut((0, 0), (n, n)).copy_from(&c.a);
    aug.view_mut((0, n), (n, m)).copy_from(&c.b);
    aug.view_mut((0, n + m), (n, q)).copy_from(&c.e);
    aug.view_mut((0, n + m + q), (n, 1)).copy_from(&c.f);
    let ex = (aug * tau).exp();
    let a = ex.view((0, 0), (n, n)).into_owned();
    let b = ex.view((0, n), (n, m)).into_owned();
    let e = ex.view((0, n + m), (n, q)).into_owned();
    let f = ex.column(n + m + q).rows(0, n).into_owned();
    (a, b, f, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An integrator `dx/dt = u` (A = 0, singular): `x(τ) = x + τ u`.
    #[test]
    fn integrator_is_exact() {
        let c = Continuous {
            a: DMatrix::zeros(1, 1),
            b: DMatrix::from_element(1, 1, 1.0),
            f: DVector::from_element(1, 2.0),
            e: DMatrix::zeros(1, 0),
        };
        let (a, b, f, _) = zero_order_hold(&c, 0.5);
        assert_eq!(a[(0, 0)], 1.0);
        assert!((b[(0, 0)] - 0.5).abs() < 1e-15);
        assert!((f[0] - 1.0).abs() < 1e-15);
    }

    /// A scalar decay `dx/dt = -x + u`: `A_d = e^{-τ}`, `B_d = 1 - e^{-τ}`.
    #[test]
    fn scalar_decay_matches_closed_form() {
        let c = Continuous {
            a: DMatrix::from_element(1, 1, -1.0),
            b: DMatrix::from_element(1, 1, 1.0),
            f: DVector::zeros(1),
            e: DMatrix::zeros(1, 0),
        };
        let (a, b, _, _) = zero_order_hold(&c, 0.3);
        assert!((a[(0, 0)] - (-0.3f64).exp()).abs() < 1e-14);
        assert!((b[(0, 0)] - (1.0 - (-0.3f64).exp())).abs() < 1e-14);
    }
}
