//! `pwac-controller` (docs/formats.md): a spec's controller on its abstraction. The file is
//! self-contained: besides the winning entries and the automaton it holds the cells the
//! entries are on (`cells`), the input each entry applies (`u`), the model it was built for
//! (`model`), the spec's formula and the settings, and their fingerprints — so that replay and
//! export need no other file, and a stale controller is found without rebuilding anything.
//!
//! The self-contained fields are optional when read: files written before them are replayed
//! with their abstraction file, as before.

use super::{AutomatonDoc, InputSetDoc, Num, SystemDoc};
use serde::{Deserialize, Serialize};

/// The semantics `paper` as every file, flag and key spells it: K_M of the paper.
pub const SEMANTICS_PAPER: &str = "paper";

/// The semantics `game` as every file, flag and key spells it: the product game.
pub const SEMANTICS_GAME: &str = "game";

/// The format name of a controller document.
pub const CONTROLLER_FORMAT: &str = "pwac-controller";

/// The version of `pwac-controller` written (docs/formats.md, "Versions").
pub const CONTROLLER_VERSION: u64 = 3;

/// Slack of "x lies in this cell" (`a·x <= b + CELL_TOL` on every row) for the cells of a
/// controller file, for every reader (the replay, the exported C): their coordinates carry 9
/// decimals (the writers' rounding), so a point on a shared face may lie about 1e-9 outside
/// both neighbours.
pub const CELL_TOL: f64 = 1e-7;

/// A controller document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDoc {
    /// `"pwac-controller"`.
    pub format: String,
    /// [`CONTROLLER_VERSION`].
    pub version: u64,
    /// The system's name (absent in files of version 1).
    #[serde(default)]
    pub system: String,
    /// The spec's name.
    pub spec: String,
    /// The spec's formula after the expansion of patterns and bounded operators (`runs …`
    /// for a region automaton).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formula: Option<String>,
    /// The spec's formula as written in the source (comments dropped, white space collapsed),
    /// so that a review shows the edit as made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formula_written: Option<String>,
    /// [`SEMANTICS_PAPER`] or [`SEMANTICS_GAME`].
    pub semantics: String,
    /// The acceptance of the game of a spec beyond co-safe: `"safety"`, `"buchi"` or
    /// `"co-buchi"` (docs/semantics.md); absent for a co-safe spec, whose game is to reach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceptance: Option<String>,
    /// The order M, or `null` for a refined cover.
    pub order: Option<usize>,
    /// vol(winning cells) / vol(X).
    pub coverage: Num,
    /// The same in percent (absent in files of version 1).
    #[serde(default)]
    pub coverage_percent: Num,
    /// `"sampled"` above three state dimensions (absent when exact).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage_method: Option<String>,
    /// Points drawn for a sampled coverage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage_samples: Option<usize>,
    /// 95 % half-width of a sampled coverage, as a fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage_half_width: Option<Num>,
    /// Some initial cell wins.
    pub realizable: bool,
    /// K of `inputs grid K`, or `null` for label components.
    pub inputs_grid: Option<usize>,
    /// The automaton the controller reads (its memory).
    pub automaton: AutomatonDoc,
    /// The winning product states, sorted by `(state, q)`.
    pub entries: Vec<EntryDoc>,
    /// The cells the entries are on, sorted by name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<Vec<CellDoc>>,
    /// The lowered system the controller was built for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<SystemDoc>,
    /// The settings it was built with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<SettingsDoc>,
    /// The fingerprints of the model, the formula and the settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingerprint: Option<FingerprintDoc>,
}

/// A state of the abstraction: its name (version 2), or its number (version 1).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StateRef {
    /// Its stable name.
    Name(String),
    /// Its position (files of version 1).
    Index(usize),
}

/// A winning product state `(state, q)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryDoc {
    /// The cell.
    pub state: StateRef,
    /// The automaton state.
    pub q: usize,
    /// Steps to acceptance (`paper`: 1; 0: accepted).
    pub rank: usize,
    /// The allowed inputs: any point of any of them.
    pub inputs: Vec<InputSetDoc>,
    /// The input the controller applies: the Chebyshev centre of the first of `inputs`
    /// (absent when there is none: the accepted states of a co-safe spec, with nothing left
    /// to do).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<Num>>,
    /// The product states the inputs can lead to, sorted.
    pub successors: Vec<(StateRef, usize)>,
    /// The value of the discrete input the controller applies with `u` (a system with a
    /// discrete input only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choice: Option<String>,
}

/// A cell an entry is on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellDoc {
    /// Its stable name (as in the abstraction).
    pub name: String,
    /// Its mode's name (with a discrete input: the mode of its first value).
    pub mode: String,
    /// Per value of the discrete input, the mode that applies in the cell (a system with a
    /// discrete input only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<Vec<String>>,
    /// The regions that contain it.
    pub labels: Vec<String>,
    /// Its rows' normals: the cell is `{x : A x <= b}`.
    #[serde(rename = "A")]
    pub a: super::MatrixDoc,
    /// Its right-hand sides.
    pub b: Vec<Num>,
}

/// The settings that decide what `compile` builds for a spec: how the abstraction was built,
/// and how the spec was solved on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsDoc {
    /// How the abstraction was built.
    pub build: BuildDoc,
    /// [`SEMANTICS_PAPER`] or [`SEMANTICS_GAME`].
    pub semantics: String,
    /// The input grid asked for (flag or file), or `null` for label components.
    pub inputs_grid: Option<usize>,
}

/// How an abstraction is built: a uniform order (asked directly or by a precision), or
/// spec-guided refinement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildDoc {
    /// `"order"`, `"precision"` or `"refine"`.
    pub method: String,
    /// The order asked for (`method: "order"`).
    pub order: Option<usize>,
    /// The precision asked for (`method: "precision"`).
    pub precision: Option<Num>,
    /// The split policy.
    pub split: SplitDoc,
    /// Refinement's settings (`method: "refine"`).
    pub refine: Option<RefineDoc>,
}

/// A split policy: `contract` with `lambda` and `norm`, or `bisect` with both `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitDoc {
    /// `"contract"` or `"bisect"`.
    pub policy: String,
    /// The contraction factor.
    pub lambda: Option<Num>,
    /// `"euclid"` or `"inf"`.
    pub norm: Option<String>,
}

/// Spec-guided refinement's settings (docs/refinement.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineDoc {
    /// `"split"` or the operator's name.
    pub operator: String,
    /// The coverage to reach, as a fraction.
    pub target_coverage: Num,
    /// The state budget of refinement (`refine_max_states`; the JSON field keeps the name
    /// `max_states` it had before the setting had its own).
    #[serde(rename = "max_states")]
    pub state_budget: usize,
    /// The transition budget.
    pub max_transitions: usize,
    /// The time budget in seconds.
    pub max_seconds: Num,
    /// Input grids are refined too.
    pub refine_inputs: bool,
}

/// Fingerprints ([`super::fingerprint_of`]) of what a controller was built from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FingerprintDoc {
    /// Of `model`.
    pub system: String,
    /// Of the spec: its name, `formula` and semantics.
    pub spec: String,
    /// Of `settings`.
    pub settings: String,
}
