//! Split policies (DESIGN.md §3 "Split"): `contract(lambda, norm)` and `bisect`.

/// The norm in which diameters are measured by the `contract` policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Norm {
    /// The Euclidean norm (the paper's text).
    Euclid,
    /// The infinity (max) norm.
    Inf,
}

/// How a polytope is cut into pieces by `Split`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SplitPolicy {
    /// Cut at the midpoint of the longest side of the bounding box (ties to the last axis)
    /// and repeat on each piece until every piece has `Diam <= lambda * Diam(P)`.
    Contract {
        /// Contraction rate in `(0, 1)`.
        lambda: f64,
        /// Norm of the diameters.
        norm: Norm,
    },
    /// Cut once at the midpoint of the longest side of the bounding box.
    Bisect,
}

impl Default for SplitPolicy {
    /// `contract(lambda = 0.8, norm = euclid)`, the paper's Section VII policy.
    fn default() -> Self {
        SplitPolicy::Contract {
            lambda: 0.8,
            norm: Norm::Euclid,
        }
    }
}
