//! `pwac-automaton` (docs/formats.md): a spec's minimal DFA (or region automaton), also
//! embedded in its controller as the controller's memory.

use serde::{Deserialize, Serialize};

/// The format name of an automaton document.
pub const AUTOMATON_FORMAT: &str = "pwac-automaton";

/// The version of `pwac-automaton` written (docs/formats.md, "Versions").
pub const AUTOMATON_VERSION: u64 = 1;

/// An automaton over the letters of region names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonDoc {
    /// `"pwac-automaton"`.
    pub format: String,
    /// [`AUTOMATON_VERSION`].
    pub version: u64,
    /// The spec's name (absent in the output of `pwac ltl`, which has no spec).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spec: Option<String>,
    /// The spec's formula after expansion, as the controller stores it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formula: Option<String>,
    /// The spec's formula as written in the source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub formula_written: Option<String>,
    /// `"dfa"` or `"nfa"`.
    pub kind: String,
    /// The region names the guards use.
    pub propositions: Vec<String>,
    /// The states, numbered `0..` canonically.
    pub states: Vec<AutomatonStateDoc>,
    /// The initial states.
    pub initial: Vec<usize>,
    /// The edges, sorted by `(from, to)`.
    pub transitions: Vec<AutomatonEdgeDoc>,
}

/// A state of an automaton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonStateDoc {
    /// Its number.
    pub id: usize,
    /// Accepting (co-safe: the spec is met once it is reached).
    pub accepting: bool,
    /// The rejecting sink.
    pub sink: bool,
}

/// An edge of an automaton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonEdgeDoc {
    /// Its source.
    pub from: usize,
    /// Its target.
    pub to: usize,
    /// Its guard in DNF: conjunctions of literals `"p"` / `"!p"`; `[[]]` is true.
    pub guard: Vec<Vec<String>>,
}
