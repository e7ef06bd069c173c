//! The lowered system as the abstraction (`system`) and the controller (`model`) embed it:
//! variables, X, U, W, the modes' affine dynamics on their domains, the regions. What changed
//! between two of them is [`super::changes::system_changes`].

use super::{MatrixDoc, Num, PolytopeDoc};
use serde::{Deserialize, Serialize};

/// The lowered system (docs/formats.md, `system`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemDoc {
    /// The system's name.
    pub name: String,
    /// The state variables, in declaration order: the coordinates of x.
    pub state_variables: Vec<String>,
    /// The input variables: the coordinates of u.
    pub input_variables: Vec<String>,
    /// The disturbance variables (a disturbed system only; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance_variables: Option<Vec<String>>,
    /// The working region X.
    #[serde(rename = "X")]
    pub x: PolytopeDoc,
    /// The input set U.
    #[serde(rename = "U")]
    pub u: PolytopeDoc,
    /// The disturbance set W (a disturbed system only).
    #[serde(rename = "W", default, skip_serializing_if = "Option::is_none")]
    pub w: Option<PolytopeDoc>,
    /// The discrete input the controller chooses (a switched system only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discrete_input: Option<DiscreteInputDoc>,
    /// The sampling period of the continuous-time modes (a sampled system only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample: Option<SampleDoc>,
    /// The modes, in declaration order.
    pub modes: Vec<ModeDoc>,
    /// The regions, in declaration order.
    pub regions: Vec<RegionDoc>,
}

/// `input s in { v1, v2 };`: a discrete input chosen by the controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscreteInputDoc {
    /// Its name.
    pub name: String,
    /// Its values, in declaration order.
    pub values: Vec<String>,
}

/// `sample tau = 0.5;`: the period of the zero-order hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleDoc {
    /// The period's name.
    pub name: String,
    /// The period.
    pub tau: Num,
}

/// A mode's continuous-time form `dx/dt = A x + B u + E w + f`, as written (its `A`, `B`,
/// `E`, `f` in the mode are the sampled ones).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuousDoc {
    /// `A`, n×n.
    #[serde(rename = "A")]
    pub a: MatrixDoc,
    /// `B`, n×m.
    #[serde(rename = "B")]
    pub b: MatrixDoc,
    /// `E`, n×q (a disturbed system only).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub e: Option<MatrixDoc>,
    /// The affine term.
    pub f: Vec<Num>,
}

/// A mode: `x+ = A x + B u + E w + f` on `domain` (already cut by X).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeDoc {
    /// Its name.
    pub name: String,
    /// `A`, n×n.
    #[serde(rename = "A")]
    pub a: MatrixDoc,
    /// `B`, n×m.
    #[serde(rename = "B")]
    pub b: MatrixDoc,
    /// `E`, n×q (a disturbed system only; zero for a mode without a disturbance term).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub e: Option<MatrixDoc>,
    /// The affine term.
    pub f: Vec<Num>,
    /// Where the mode applies.
    pub domain: PolytopeDoc,
    /// The value of the discrete input that chooses the mode (absent: every value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub when: Option<String>,
    /// The continuous-time form it was sampled from (a mode written `dx/dt = …` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuous: Option<ContinuousDoc>,
}

/// A region: the union of its convex pieces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionDoc {
    /// Its name.
    pub name: String,
    /// Its pieces.
    pub pieces: Vec<PolytopeDoc>,
}
