//! `<system>.abstraction.json` (DESIGN.md §5) and `<system>.abstraction.dot`.
//!
//! Both are deterministic: states in id order, transitions sorted by `(from, to)`, floats
//! through [`num`]. Wall-clock seconds are the only figures that differ between runs, so the
//! JSON writes `"seconds": null` unless the caller asks for timings.
//!
//! The remainder state (when `X \ ∪X_M` has positive volume) has no geometry: its `mode`,
//! `A`, `b` and `vertices` are `null`, its labels empty, its volume that of `X \ ∪X_M`.

use super::{num, polytope_json};
use crate::abstraction::{vertices_of, Abstraction};
use crate::model::System;
use crate::polytope::{self, PolytopeError, SplitPolicy};
use serde_json::{json, Value};

/// Options of the abstraction writers.
#[derive(Debug, Clone, Copy, Default)]
pub struct AbstractionEmitOptions {
    /// Write the measured seconds per order (makes the output differ between runs).
    pub timings: bool,
}

/// The lowered system, as in the `system` object of DESIGN.md §5.
pub fn system_json(sys: &System) -> Value {
    let mat = |m: &nalgebra::DMatrix<f64>| -> Value {
        Value::Array(
            (0..m.nrows())
                .map(|i| Value::Array((0..m.ncols()).map(|j| num(m[(i, j)])).collect()))
                .collect(),
        )
    };
    let modes: Vec<Value> = sys
        .modes
        .iter()
        .map(|m| {
            json!({
                "name": m.name,
                "A": mat(m.a()),
                "B": mat(m.b()),
                "f": Value::Array(m.f().iter().map(|v| num(*v)).collect()),
                "domain": polytope_json(&m.domain),
            })
        })
        .collect();
    let regions: Vec<Value> = sys
        .regions
        .iter()
        .map(|r| {
            json!({
                "name": r.name,
                "pieces": r.pieces.iter().map(polytope_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "name": sys.name,
        "state_variables": sys.state_vars,
        "input_variables": sys.input_vars,
        "X": polytope_json(&sys.x),
        "U": polytope_json(&sys.u),
        "modes": modes,
        "regions": regions,
    })
}

/// The `split` object.
pub fn split_json(p: &SplitPolicy) -> Value {
    match p {
        SplitPolicy::Contract { lambda, norm } => {
            json!({"policy": "contract", "lambda": num(*lambda), "norm": norm})
        }
        SplitPolicy::Bisect => json!({"policy": "bisect", "lambda": null, "norm": null}),
    }
}

/// `vol(X \ ∪ cells)`, exactly (the engine's union volume).
pub fn remainder_volume(sys: &System, abs: &Abstraction) -> Result<f64, PolytopeError> {
    let polys: Vec<_> = abs.cells.iter().map(|c| c.poly.clone()).collect();
    Ok((sys.x.volume()? - polytope::union_volume(&polys)?).max(0.0))
}

/// The whole `*.abstraction.json` document.
pub fn abstraction_json(
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions,
) -> Result<Value, PolytopeError> {
    let orders: Vec<Value> = abs
        .orders
        .iter()
        .map(|o| {
            json!({
                "order": o.order,
                "states": o.states,
                "transitions": o.transitions,
                "granularity": num(o.granularity),
                "granularity_euclid": num(o.granularity_euclid),
                "seconds": if opts.timings { num(o.seconds) } else { Value::Null },
            })
        })
        .collect();
    let mut states = Vec::with_capacity(abs.cells.len() + 1);
    for c in &abs.cells {
        let verts = vertices_of(&c.poly)?;
        let p = polytope_json(&c.poly);
        states.push(json!({
            "id": c.id,
            "mode": sys.modes[c.mode].name,
            "labels": c.labels.iter().map(|l| &sys.regions[*l].name).collect::<Vec<_>>(),
            "A": p["A"],
            "b": p["b"],
            "vertices": verts
                .iter()
                .map(|v| Value::Array(v.iter().map(|x| num(*x)).collect()))
                .collect::<Vec<_>>(),
            "volume": num(c.volume),
            "exits": c.exits.iter().map(polytope_json).collect::<Vec<_>>(),
        }));
    }
    if let Some(r) = abs.remainder {
        let vol = remainder_volume(sys, abs).map(num).unwrap_or(Value::Null);
        states.push(json!({
            "id": r,
            "mode": null,
            "labels": [],
            "A": null,
            "b": null,
            "vertices": null,
            "volume": vol,
            "exits": [],
        }));
    }
    let transitions: Vec<Value> = abs
        .transitions
        .iter()
        .map(|t| json!({"from": t.from, "to": t.to, "inputs": polytope_json(&t.inputs)}))
        .collect();
    Ok(json!({
        "format": "pwac-abstraction",
        "version": 1,
        "system": system_json(sys),
        "split": split_json(split),
        "orders": orders,
        "order": abs.order,
        "states": states,
        "transitions": transitions,
    }))
}

/// Quotes a string for DOT.
fn dot_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The transition graph in Graphviz DOT: one node per state (id, mode, labels), one edge per
/// transition, in id and `(from, to)` order.
pub fn abstraction_dot(sys: &System, abs: &Abstraction) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "digraph {} {{\n",
        dot_str(&format!("{}_A{}", sys.name, abs.order))
    ));
    s.push_str("  node [shape=box, fontname=\"monospace\"];\n");
    for c in &abs.cells {
        let labels: Vec<&str> = c
            .labels
            .iter()
            .map(|l| sys.regions[*l].name.as_str())
            .collect();
        let label = format!(
            "{}\n{}\n{}",
            c.id,
            sys.modes[c.mode].name,
            if labels.is_empty() {
                "-".to_string()
            } else {
                labels.join(",")
            }
        );
        s.push_str(&format!("  s{} [label={}];\n", c.id, dot_str(&label)));
    }
    if let Some(r) = abs.remainder {
        s.push_str(&format!(
            "  s{} [label={}, style=dashed];\n",
            r,
            dot_str(&format!("{r}\nremainder"))
        ));
    }
    for t in &abs.transitions {
        s.push_str(&format!("  s{} -> s{};\n", t.from, t.to));
    }
    s.push_str("}\n");
    s
}
