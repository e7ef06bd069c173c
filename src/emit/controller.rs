//! Controller writers (DESIGN.md §5): `*.controller.json` and `*.controller.dot`.
//!
//! The JSON is `{"format": "pwac-controller", "version": 1, "semantics", "spec", "order",
//! "coverage", "realizable", "inputs_grid", "automaton": {…}, "entries": [{state, q, rank,
//! inputs: [{A, b}], successors: [[state, q], …]}]}`, entries sorted by `(state, q)`, floats
//! through [`super::num`]; the same controller always gives the same bytes.

use super::automaton::automaton_json;
use super::{num, polytope_json};
use crate::synthesis::{Controller, CoverageMethod};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// The controller as a JSON value (DESIGN.md §5).
pub fn controller_value(c: &Controller) -> Value {
    let entries: Vec<Value> = c
        .entries
        .iter()
        .map(|e| {
            json!({
                "state": e.state,
                "q": e.q,
                "rank": e.rank,
                "inputs": e.inputs.iter().map(polytope_json).collect::<Vec<_>>(),
                "successors": e.successors.iter().map(|&(s, q)| json!([s, q])).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut doc = json!({
        "format": "pwac-controller",
        "version": 1,
        "semantics": c.semantics,
        "spec": c.spec,
        "order": c.order,
        "coverage": num(c.coverage),
        "realizable": c.realizable,
        "inputs_grid": c.inputs_grid,
        "automaton": automaton_json(&c.automaton),
        "entries": entries,
    });
    // A sampled coverage (state dimension above 3) says so; exact ones add nothing, so the
    // files of 1-D to 3-D systems are as before.
    if let CoverageMethod::Sampled {
        samples,
        half_width,
    } = c.coverage_method
    {
        if let Some(m) = doc.as_object_mut() {
            m.insert("coverage_method".into(), json!("sampled"));
            m.insert("coverage_samples".into(), json!(samples));
            m.insert("coverage_half_width".into(), num(half_width));
        }
    }
    doc
}

/// `*.controller.json`: pretty JSON with a trailing newline.
pub fn controller_json(c: &Controller) -> String {
    super::to_string(&controller_value(c))
}

/// `*.controller.dot`: one node per winning product state `(state, q)` (label: cell, DFA
/// state, rank, number of input polytopes), one edge per allowed successor; sorted.
pub fn controller_dot(c: &Controller) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph \"{}\" {{", c.spec.replace('"', "\\\""));
    let _ = writeln!(s, "  rankdir=LR;");
    let _ = writeln!(s, "  node [shape=box, fontname=\"monospace\"];");
    for e in &c.entries {
        let style = if e.rank == 0 { ", peripheries=2" } else { "" };
        let _ = writeln!(
            s,
            "  \"{}_{}\" [label=\"cell {}\\nq {}  rank {}\\n{} input set(s)\"{}];",
            e.state,
            e.q,
            e.state,
            e.q,
            e.rank,
            e.inputs.len(),
            style
        );
    }
    for e in &c.entries {
        for &(t, q) in &e.successors {
            let _ = writeln!(s, "  \"{}_{}\" -> \"{}_{}\";", e.state, e.q, t, q);
        }
    }
    s.push_str("}\n");
    s
}
