//! The diff of two controller documents (`pwac-controller`): the head fields, coverage and
//! realizability, the entries by `(state, q)` compared by hash, the winning cells (and, from
//! the typed documents, the area gained and lost), and the automaton.

use super::automaton::automaton_doc;
use super::{
    head_changes, provenance, reduced, state_ref, winning, ControllerDiff, DiffError, Doc,
};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// What changed in a controller, from both documents with their entries reduced
/// ([`reduced`]): entries compare by the hashes of their records.
pub(super) fn controller(
    old_path: &str,
    ra: &reduced::Reduced,
    new_path: &str,
    rb: &reduced::Reduced,
) -> Result<ControllerDiff, DiffError> {
    let (a, b) = (&ra.doc, &rb.doc);
    let doc = |path, v| Doc {
        path,
        format: "pwac-controller",
        v,
    };
    let (da, db) = (doc(old_path, a), doc(new_path, b));
    let mut d = ControllerDiff {
        model: provenance(a, b, "model"),
        ..ControllerDiff::default()
    };
    head_changes(
        a,
        b,
        &[
            "entries",
            "automaton",
            "coverage",
            "coverage_percent",
            "cells",
            "model",
            "spec",
            "formula",
            "formula_written",
            "settings",
            "fingerprint",
        ],
        "",
        &mut d.head,
    );
    let cov = |v: &Value| v.get("coverage").and_then(Value::as_f64).map(|c| c * 100.0);
    d.coverage_percent = (cov(a), cov(b));
    let real = |v: &Value| v.get("realizable").and_then(Value::as_bool);
    d.realizable = (real(a), real(b));
    type Entries = BTreeMap<(String, u64), u64>;
    fn entries(doc: &Doc, hashes: &[u64]) -> Result<Entries, DiffError> {
        let mut m = BTreeMap::new();
        for (e, h) in doc.array("entries")?.iter().zip(hashes) {
            let state = e
                .get("state")
                .and_then(state_ref)
                .ok_or_else(|| doc.shape("an entry has no `state`".into()))?;
            let q = e
                .get("q")
                .and_then(Value::as_u64)
                .ok_or_else(|| doc.shape("an entry has no `q`".into()))?;
            m.insert((state, q), *h);
        }
        Ok(m)
    }
    let (ea, eb) = (entries(&da, &ra.hashes)?, entries(&db, &rb.hashes)?);
    d.counts.old_transitions = ea.len();
    d.counts.new_transitions = eb.len();
    let keys: BTreeSet<&(String, u64)> = ea.keys().chain(eb.keys()).collect();
    for k in keys {
        match (ea.get(k), eb.get(k)) {
            (Some(x), Some(y)) if x != y => d.entries_changed.push(k.clone()),
            (None, Some(_)) => d.entries_added.push(k.clone()),
            (Some(_), None) => d.entries_removed.push(k.clone()),
            _ => {}
        }
    }
    let cells = |m: &Entries| -> BTreeSet<String> { m.keys().map(|(s, _)| s.clone()).collect() };
    let (ca, cb) = (cells(&ea), cells(&eb));
    d.counts.old_states = ca.len();
    d.counts.new_states = cb.len();
    d.winning_added = cb.difference(&ca).cloned().collect();
    d.winning_removed = ca.difference(&cb).cloned().collect();
    let typed =
        |v: &Value| serde_json::from_value::<crate::document::ControllerDoc>(v.clone()).ok();
    if let (Some(x), Some(y)) = (typed(a), typed(b)) {
        d.winning = winning::winning_delta(&x, &y).map(Box::new);
    }
    match (a.get("automaton"), b.get("automaton")) {
        (Some(x), Some(y)) if x != y => {
            let aut = |path, v| Doc {
                path,
                format: "pwac-controller",
                v,
            };
            d.automaton = Some(automaton_doc(&aut(old_path, x), &aut(new_path, y))?);
        }
        _ => {}
    }
    Ok(d)
}
