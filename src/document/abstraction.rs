//! `pwac-abstraction` (docs/formats.md): the symbolic model A_M (or a refined cover) of a
//! system, with the table of its orders or rounds. The writer streams `transitions` (the bulk
//! of a large file); the head and the records are these structs either way.

use super::controller::SplitDoc;
use super::{InputSetDoc, MatrixDoc, Num, SystemDoc};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format name of an abstraction document.
pub const ABSTRACTION_FORMAT: &str = "pwac-abstraction";

/// The version of `pwac-abstraction` written (docs/formats.md, "Versions").
pub const ABSTRACTION_VERSION: u64 = 3;

/// An abstraction document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbstractionDoc {
    /// `"pwac-abstraction"`.
    pub format: String,
    /// [`ABSTRACTION_VERSION`].
    pub version: u64,
    /// The lowered system.
    pub system: SystemDoc,
    /// The split policy.
    pub split: SplitDoc,
    /// The order M of the states, or `null` for a refined cover.
    pub order: Option<usize>,
    /// The paper's table for every order `0..=order` (a uniform build).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orders: Option<Vec<OrderRowDoc>>,
    /// The rounds of refinement (a refined cover).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounds: Option<Vec<RoundRowDoc>>,
    /// The states, sorted by name.
    pub states: Vec<StateDoc>,
    /// The transitions, sorted by the names of their ends.
    pub transitions: Vec<TransitionDoc>,
    /// How it was built.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<super::BuildDoc>,
    /// The fingerprints of the system and of `settings`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingerprint: Option<AbstractionFingerprintDoc>,
}

/// A row of the orders table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrderRowDoc {
    /// M.
    pub order: usize,
    /// |X_M| (the remainder included).
    pub states: usize,
    /// The transitions of A_M.
    pub transitions: usize,
    /// Gran(A_M), infinity norm.
    pub granularity: Num,
    /// Gran(A_M), Euclidean norm.
    pub granularity_euclid: Num,
    /// Seconds (`null` unless `--timings`).
    pub seconds: Option<Num>,
}

/// A row of the rounds table of a refined cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundRowDoc {
    /// The round.
    pub round: usize,
    /// Cells.
    pub states: usize,
    /// Transitions.
    pub transitions: usize,
    /// Per spec refined for: its coverage, as a fraction of X.
    pub coverage: BTreeMap<String, Num>,
    /// The largest cell diameter (infinity norm).
    pub max_diameter: Num,
    /// The smallest cell diameter.
    pub min_diameter: Num,
    /// Cells refined to get the next round.
    pub refined: usize,
    /// Cells whose input grid was refined instead.
    pub refined_inputs: usize,
    /// Cells removed by joining pieces back (written only when not 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub joined: usize,
    /// Seconds (`null` unless `--timings`).
    pub seconds: Option<Num>,
}

/// A state of A_M: a cell, or the remainder (`mode`, `A`, `b`, `vertices` `null`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateDoc {
    /// Its stable name (absent in files of version 1, which number their states).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Its number (files of version 1 only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<usize>,
    /// Its mode's name (`null` for the remainder).
    pub mode: Option<String>,
    /// The regions that contain it.
    pub labels: Vec<String>,
    /// Its rows' normals.
    #[serde(rename = "A")]
    pub a: Option<MatrixDoc>,
    /// Its right-hand sides.
    pub b: Option<Vec<Num>>,
    /// Its vertices (2-D: counter-clockwise from the lowest-leftmost; otherwise sorted);
    /// `None` for the remainder and for a cell written by its rows alone (too many vertices).
    pub vertices: Option<Vec<Vec<Num>>>,
    /// Its volume (`null` when it cannot be computed: the remainder above 3-D).
    pub volume: Option<Num>,
    /// Inputs that can take some point of the cell out of X.
    pub exits: Vec<InputSetDoc>,
    /// Per value of the discrete input, its mode in the cell and its exits (a system with a
    /// discrete input only; `mode` and `exits` are then those of the first value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<ChoiceDoc>>,
}

/// What one value of the discrete input does in a cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChoiceDoc {
    /// The value.
    pub value: String,
    /// The mode that applies in the cell under it.
    pub mode: String,
    /// Its exits.
    pub exits: Vec<InputSetDoc>,
}

/// A transition `from → to` with its input set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionDoc {
    /// The source state's name (number, version 1).
    pub from: super::StateRef,
    /// The target state's name.
    pub to: super::StateRef,
    /// The inputs that lead there, as a set in u-space.
    pub inputs: InputSetDoc,
    /// The value of the discrete input it is taken under (a system with one only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choice: Option<String>,
}

/// Fingerprints of what an abstraction was built from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbstractionFingerprintDoc {
    /// Of `system`.
    pub system: String,
    /// Of `settings`.
    pub settings: String,
}

/// Serde's test for a count left out of a file when it is 0.
fn is_zero(n: &usize) -> bool {
    *n == 0
}
