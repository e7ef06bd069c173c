//! Semantic differences between two sets of pwac outputs (`pwac diff`, `pwac compile
//! --check`): what a change to a model *means* — which rows of the orders table moved, which
//! states appeared, vanished or changed (by stable name, grouped by mode and valuation),
//! which transitions appeared or vanished, how an automaton changed, how a controller's
//! coverage and winning set moved.
//!
//! The comparison reads the JSON documents of docs/formats.md (version 1 files, which
//! number their states instead of naming them, are read with the numbers as names, so that
//! an old output can be compared with a new one); DOT, SVG and unknown files are compared
//! line by line. Everything is sorted, so the report is deterministic.

pub mod abstraction;
mod automaton;
mod controller;
pub mod paths;
pub mod picture;
pub mod provenance;
pub mod reduced;
pub mod renames;
pub mod render;
pub mod stream;
pub mod summary;
pub mod winning;

pub use paths::{diff_paths, read_dir};
pub use provenance::provenance;

use automaton::automaton;
use controller::controller;
use paths::{is_abstraction, is_controller};
use serde::Serialize;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// Errors of `pwac diff`.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum DiffError {
    /// A file or directory cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(
        code(pwac::diff::read),
        help("give two files of one format, or two output directories")
    )]
    Read {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// A `.json` file is not JSON.
    #[error("`{path}` is not valid JSON: {reason}")]
    #[diagnostic(
        code(pwac::diff::json),
        help("regenerate it with `pwac compile`; hand edits must keep it valid JSON")
    )]
    Json {
        /// The path.
        path: String,
        /// The parser's message.
        reason: String,
    },
    /// The two sides are of different kinds.
    #[error("`{old}` is {old_kind} but `{new}` is {new_kind}")]
    #[diagnostic(
        code(pwac::diff::mismatch),
        help("compare two files of the same format, or two directories")
    )]
    Mismatch {
        /// The old path.
        old: String,
        /// Its kind.
        old_kind: String,
        /// The new path.
        new: String,
        /// Its kind.
        new_kind: String,
    },
    /// `--svg`: nothing the two sides hold can be drawn.
    #[error("no picture for `{path}`: {why}")]
    #[diagnostic(
        code(pwac::diff::no_picture),
        help(
            "`--svg` draws the winning area of controllers of 1-D and 2-D systems, from files \
             that hold their cells and model (as `pwac compile` writes them)"
        )
    )]
    NoPicture {
        /// The path.
        path: String,
        /// Why.
        why: String,
    },
    /// A pwac document lacks a field or has one of the wrong type.
    #[error("`{path}` is not a valid `{format}` document: {what}")]
    #[diagnostic(
        code(pwac::diff::shape),
        help("check the file against its schema in `schemas/` (docs/formats.md)")
    )]
    Shape {
        /// The path.
        path: String,
        /// Its format.
        format: String,
        /// What is wrong.
        what: String,
    },
}

/// A state's name in a list of transitions: shared, since a large abstraction lists each
/// name in many transitions (the memory of `pwac diff` is bounded by the files', see
/// `stream`).
pub type Name = std::rc::Rc<str>;

/// What changed in one file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileDiff {
    /// The file name (relative to the directories, or as given).
    pub file: String,
    /// `same`, `changed`, `added` (only in NEW), `removed` (only in OLD) or `renamed`.
    pub status: Status,
    /// For a renamed file, its name in OLD (the files of a renamed spec, [`renames`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub renamed_from: Option<String>,
    /// The semantic detail, for changed files.
    pub detail: Detail,
}

/// The status of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Byte for byte identical.
    Same,
    /// Present on both sides, different.
    Changed,
    /// Only in NEW.
    Added,
    /// Only in OLD.
    Removed,
    /// Only in OLD under one name and only in NEW under another: the files of a renamed
    /// spec (`renamed_from`), compared with each other.
    Renamed,
}

/// The semantic difference of a changed file.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Detail {
    /// Nothing to say (same, added or removed files).
    None,
    /// A `pwac-abstraction` document.
    Abstraction(AbstractionDiff),
    /// A `pwac-automaton` document.
    Automaton(AutomatonDiff),
    /// A `pwac-controller` document.
    Controller(ControllerDiff),
    /// Any other file, line by line.
    Text(TextDiff),
}

/// One row of the orders (or rounds) table on both sides.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RowDelta {
    /// The order (or round).
    pub index: u64,
    /// The old row (`states`, `transitions`, `granularity`, …), absent if the order is new.
    pub old: Option<BTreeMap<String, Value>>,
    /// The new row, absent if the order is gone.
    pub new: Option<BTreeMap<String, Value>>,
}

/// Counts of one group of states (a mode and a valuation).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct GroupDelta {
    /// States only in NEW.
    pub added: Vec<String>,
    /// States only in OLD.
    pub removed: Vec<String>,
    /// States on both sides (by name) with a different polytope.
    pub changed: Vec<String>,
    /// States on both sides with the same polytope and other exits (or another field).
    pub exits_changed: Vec<String>,
    /// `(old, new)`: a state only in OLD and one only in NEW with the same mode, labels and
    /// polytope, which is a rename, not a change.
    pub renamed: Vec<(String, String)>,
}

/// What changed in an abstraction.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AbstractionDiff {
    /// What changed in what it was built from, one phrase each ([`provenance()`]): the model's
    /// modes, regions and sets, and the settings.
    pub model: Vec<String>,
    /// The other fields of the head that differ (`split`, `order`, …).
    pub head: Vec<String>,
    /// `orders` or `rounds`: which table the file has.
    pub table: String,
    /// The rows of the table that differ.
    pub rows: Vec<RowDelta>,
    /// States by group `MODE{R1,…}` (the remainder is its own group).
    pub groups: BTreeMap<String, GroupDelta>,
    /// Transitions `(from, to)` only in NEW.
    pub transitions_added: Vec<(Name, Name)>,
    /// Transitions only in OLD.
    pub transitions_removed: Vec<(Name, Name)>,
    /// Transitions on both sides whose input set differs (printed as "relabelled").
    pub transitions_relabelled: Vec<(Name, Name)>,
    /// State and transition counts, old and new.
    pub counts: Counts,
}

/// Old and new sizes.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Counts {
    /// States in OLD.
    pub old_states: usize,
    /// States in NEW.
    pub new_states: usize,
    /// Transitions (or entries) in OLD.
    pub old_transitions: usize,
    /// Transitions (or entries) in NEW.
    pub new_transitions: usize,
}

/// What changed in an automaton (states are numbered canonically, so they compare by
/// number).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AutomatonDiff {
    /// The spec's rename and formula change ([`provenance()`]; automaton files only).
    pub model: Vec<String>,
    /// Head fields that differ (`kind`, `propositions`, `initial`).
    pub head: Vec<String>,
    /// State counts, old and new.
    pub states: (usize, usize),
    /// States whose `accepting` or `sink` flag differs, or that exist on one side only.
    pub states_changed: Vec<u64>,
    /// Edges `FROM -> TO [guard]` only in NEW.
    pub transitions_added: Vec<String>,
    /// Edges only in OLD.
    pub transitions_removed: Vec<String>,
}

/// What changed in a controller.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ControllerDiff {
    /// What changed in what it was built from, one phrase each ([`provenance()`]): the model,
    /// the spec's formula, the settings.
    pub model: Vec<String>,
    /// Other head fields that differ (`semantics`, `order`, `realizable`, `inputs_grid`, …).
    pub head: Vec<String>,
    /// Coverage in percent of vol X, old and new.
    pub coverage_percent: (Option<f64>, Option<f64>),
    /// Realizable, old and new.
    pub realizable: (Option<bool>, Option<bool>),
    /// The winning set's change by geometry (cells matched by polytope; volumes gained and
    /// lost per mode and region), when both sides hold their cells and model.
    pub winning: Option<Box<winning::WinningDelta>>,
    /// Cells that win in NEW only (some entry names them).
    pub winning_added: Vec<String>,
    /// Cells that win in OLD only.
    pub winning_removed: Vec<String>,
    /// Entries `(state, q)` only in NEW.
    pub entries_added: Vec<(String, u64)>,
    /// Entries only in OLD.
    pub entries_removed: Vec<(String, u64)>,
    /// Entries on both sides whose rank, inputs or successors differ.
    pub entries_changed: Vec<(String, u64)>,
    /// The embedded automaton, when it changed.
    pub automaton: Option<AutomatonDiff>,
    /// Entry counts, old and new.
    pub counts: Counts,
}

/// A line-by-line comparison (as multisets of lines: DOT and SVG are sorted, so a moved
/// line is a changed record anyway).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TextDiff {
    /// Lines only in NEW (with multiplicity).
    pub lines_added: usize,
    /// Lines only in OLD.
    pub lines_removed: usize,
}

/// The whole comparison.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Report {
    /// The model edit over all files, each phrase once ([`summary::model_edit`]).
    pub model: Vec<String>,
    /// One entry per file, sorted by name.
    pub files: Vec<FileDiff>,
}

impl Report {
    /// The report of these files, with its model edit.
    pub fn of(files: Vec<FileDiff>) -> Report {
        Report {
            model: summary::model_edit(&files),
            files,
        }
    }

    /// No file differs.
    pub fn is_equal(&self) -> bool {
        self.files.iter().all(|f| f.status == Status::Same)
    }
}

/// Compares two sets of files given by name and bytes (`path` names them in errors).
pub fn diff_sets(
    old: &BTreeMap<String, Vec<u8>>,
    new: &BTreeMap<String, Vec<u8>>,
) -> Result<Report, DiffError> {
    let names: BTreeSet<&String> = old.keys().chain(new.keys()).collect();
    let mut files = Vec::new();
    for name in names {
        let f = match (old.get(name), new.get(name)) {
            (Some(a), Some(b)) => diff_bytes(name, a, name, b)?,
            (None, Some(_)) => FileDiff {
                file: name.clone(),
                status: Status::Added,
                renamed_from: None,
                detail: Detail::None,
            },
            (Some(_), None) => FileDiff {
                file: name.clone(),
                status: Status::Removed,
                renamed_from: None,
                detail: Detail::None,
            },
            (None, None) => continue,
        };
        files.push(f);
    }
    renames::pair(&mut files, old, new)?;
    Ok(Report::of(files))
}

/// The `format` field of a pwac JSON document, if it is one.
fn format_of(v: &Value) -> Option<&str> {
    v.get("format").and_then(Value::as_str)
}

/// Compares one file's two versions.
pub fn diff_bytes(
    old_path: &str,
    old: &[u8],
    new_path: &str,
    new: &[u8],
) -> Result<FileDiff, DiffError> {
    let file = new_path.to_string();
    if old == new {
        return Ok(FileDiff {
            file,
            status: Status::Same,
            renamed_from: None,
            detail: Detail::None,
        });
    }
    let is_json = |p: &str| p.ends_with(".json");
    let detail = if is_abstraction(old) && is_abstraction(new) {
        // Read as a stream: never parsed whole (see `stream`).
        Detail::Abstraction(abstraction::abstraction(old_path, old, new_path, new)?)
    } else if is_controller(old) && is_controller(new) {
        // Entries reduced as they are read (see `reduced`).
        let (a, b) = (
            reduced::reduce_slice(old_path, old)?,
            reduced::reduce_slice(new_path, new)?,
        );
        Detail::Controller(controller(old_path, &a, new_path, &b)?)
    } else if is_json(old_path) && is_json(new_path) {
        let parse = |path: &str, b: &[u8]| {
            serde_json::from_slice::<Value>(b).map_err(|e| DiffError::Json {
                path: path.to_string(),
                reason: e.to_string(),
            })
        };
        let (a, b) = (parse(old_path, old)?, parse(new_path, new)?);
        match (format_of(&a), format_of(&b)) {
            (Some(fa), Some(fb)) if fa != fb => {
                return Err(DiffError::Mismatch {
                    old: old_path.to_string(),
                    old_kind: format!("a `{fa}` document"),
                    new: new_path.to_string(),
                    new_kind: format!("a `{fb}` document"),
                })
            }
            (Some("pwac-abstraction"), _) => {
                Detail::Abstraction(abstraction::abstraction(old_path, old, new_path, new)?)
            }
            (Some("pwac-automaton"), _) => {
                Detail::Automaton(automaton(old_path, &a, new_path, &b)?)
            }
            (Some("pwac-controller"), _) => {
                let reduce = |path, bytes| reduced::reduce_slice(path, bytes);
                let (a, b) = (reduce(old_path, old)?, reduce(new_path, new)?);
                Detail::Controller(controller(old_path, &a, new_path, &b)?)
            }
            _ => Detail::Text(text(old, new)),
        }
    } else {
        Detail::Text(text(old, new))
    };
    Ok(FileDiff {
        file,
        status: Status::Changed,
        renamed_from: None,
        detail,
    })
}

fn text(old: &[u8], new: &[u8]) -> TextDiff {
    let count = |b: &[u8]| {
        let mut m: BTreeMap<Vec<u8>, usize> = BTreeMap::new();
        for l in b.split(|c| *c == b'\n') {
            *m.entry(l.to_vec()).or_default() += 1;
        }
        m
    };
    let (a, b) = (count(old), count(new));
    let only = |x: &BTreeMap<Vec<u8>, usize>, y: &BTreeMap<Vec<u8>, usize>| {
        x.iter()
            .map(|(l, n)| n.saturating_sub(*y.get(l).unwrap_or(&0)))
            .sum()
    };
    TextDiff {
        lines_added: only(&b, &a),
        lines_removed: only(&a, &b),
    }
}

/// Reads fields of one document, with errors naming the file.
pub(crate) struct Doc<'a> {
    path: &'a str,
    format: &'a str,
    v: &'a Value,
}

impl<'a> Doc<'a> {
    fn shape(&self, what: String) -> DiffError {
        DiffError::Shape {
            path: self.path.to_string(),
            format: self.format.to_string(),
            what,
        }
    }

    /// A top-level array (missing counts as empty only where `optional`).
    fn array(&self, key: &str) -> Result<&'a [Value], DiffError> {
        match self.v.get(key) {
            Some(Value::Array(a)) => Ok(a),
            _ => Err(self.shape(format!("`{key}` is not an array"))),
        }
    }
}

/// A state reference: a name (version 2) or a number (version 1).
pub(crate) fn state_ref(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        _ => None,
    }
}

pub(crate) fn head_changes(
    a: &Value,
    b: &Value,
    skip: &[&str],
    prefix: &str,
    out: &mut Vec<String>,
) {
    let (Some(ma), Some(mb)) = (a.as_object(), b.as_object()) else {
        if a != b {
            out.push(prefix.trim_end_matches('.').to_string());
        }
        return;
    };
    let keys: BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
    for k in keys {
        if skip.contains(&k.as_str()) {
            continue;
        }
        if ma.get(k) != mb.get(k) {
            out.push(format!("{prefix}{k}"));
        }
    }
}

#[cfg(test)]
mod tests;
