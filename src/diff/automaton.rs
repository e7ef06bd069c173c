//! The diff of two automaton documents (`pwac-automaton`, and the automaton a controller
//! embeds): the head fields, the states whose flags changed, the edges added and removed.

use super::{head_changes, provenance, AutomatonDiff, DiffError, Doc};
use serde_json::Value;
use std::collections::BTreeSet;

/// The edges of an automaton as text, `FROM -> TO [guard]`.
fn edges(doc: &Doc) -> Result<BTreeSet<String>, DiffError> {
    let mut out = BTreeSet::new();
    for t in doc.array("transitions")? {
        let end = |k: &str| {
            t.get(k)
                .and_then(Value::as_u64)
                .ok_or_else(|| doc.shape(format!("an automaton edge has no `{k}`")))
        };
        out.insert(format!(
            "{} -> {} {}",
            end("from")?,
            end("to")?,
            guard_text(t.get("guard"))
        ));
    }
    Ok(out)
}

/// A DNF guard as Spot-style text (`p & !q | r`, `true`, `false`).
fn guard_text(g: Option<&Value>) -> String {
    let Some(Value::Array(conj)) = g else {
        return "?".into();
    };
    if conj.is_empty() {
        return "[false]".into();
    }
    let parts: Vec<String> = conj
        .iter()
        .map(|c| match c {
            Value::Array(lits) if lits.is_empty() => "true".to_string(),
            Value::Array(lits) => lits
                .iter()
                .filter_map(Value::as_str)
                .collect::<Vec<_>>()
                .join(" & "),
            _ => "?".into(),
        })
        .collect();
    format!("[{}]", parts.join(" | "))
}

/// What changed between two automata (of their own files, or embedded in controllers).
pub(super) fn automaton_doc(da: &Doc, db: &Doc) -> Result<AutomatonDiff, DiffError> {
    let mut d = AutomatonDiff::default();
    head_changes(
        da.v,
        db.v,
        &[
            "states",
            "transitions",
            "spec",
            "formula",
            "formula_written",
        ],
        "",
        &mut d.head,
    );
    let (sa, sb) = (da.array("states")?, db.array("states")?);
    d.states = (sa.len(), sb.len());
    let flags = |s: &Value| (s.get("accepting").cloned(), s.get("sink").cloned());
    for i in 0..sa.len().max(sb.len()) {
        if sa.get(i).map(flags) != sb.get(i).map(flags) {
            d.states_changed.push(i as u64);
        }
    }
    let (ea, eb) = (edges(da)?, edges(db)?);
    d.transitions_added = eb.difference(&ea).cloned().collect();
    d.transitions_removed = ea.difference(&eb).cloned().collect();
    Ok(d)
}

/// What changed in an automaton file.
pub(super) fn automaton(
    old_path: &str,
    a: &Value,
    new_path: &str,
    b: &Value,
) -> Result<AutomatonDiff, DiffError> {
    let doc = |path, v| Doc {
        path,
        format: "pwac-automaton",
        v,
    };
    let mut d = automaton_doc(&doc(old_path, a), &doc(new_path, b))?;
    d.model = provenance(a, b, "model");
    Ok(d)
}
