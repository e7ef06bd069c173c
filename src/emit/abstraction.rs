//! `<system>.abstraction.json` and `<system>.abstraction.dot` (docs/formats.md).
//!
//! Both are deterministic and laid out for review: states sorted by their stable name,
//! transitions by the names of their ends, one record per line ([`super::layout`]), floats
//! through [`num`]. Wall-clock seconds are the only figures that differ between runs, so the
//! JSON writes `"seconds": null` unless the caller asks for timings.
//!
//! The remainder state (when `X \ ∪X_M` has positive volume) has no geometry: its `mode`,
//! `A`, `b` and `vertices` are `null`, its labels empty, its volume that of `X \ ∪X_M`; its
//! name is [`crate::abstraction::REMAINDER_NAME`].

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

/// The lowered system: the `system` object of docs/formats.md.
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
        .enumerate()
        .map(|(i, m)| {
            let mut v = json!({
                "name": m.name,
                "A": mat(m.a()),
                "B": mat(m.b()),
                "f": Value::Array(m.f().iter().map(|v| num(*v)).collect()),
                "domain": polytope_json(&m.domain),
            });
            if let Some(e) = sys.e(i) {
                v["E"] = mat(e);
            }
            v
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
    let mut out = json!({
        "name": sys.name,
        "state_variables": sys.state_vars,
        "input_variables": sys.input_vars,
        "X": polytope_json(&sys.x),
        "U": polytope_json(&sys.u),
        "modes": modes,
        "regions": regions,
    });
    // Only a disturbed system has these keys: an undisturbed model's file does not change.
    if let Some(d) = &sys.disturbance {
        out["disturbance_variables"] = json!(d.vars);
        out["W"] = polytope_json(&d.w);
    }
    out
}

/// `disturbed: w1, w2 ∈ W` for a disturbed system, `None` otherwise (for DOT and SVG).
pub fn disturbance_note(sys: &System) -> Option<String> {
    sys.disturbance
        .as_ref()
        .map(|d| format!("disturbed: {} ∈ W", d.vars.join(", ")))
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
    if sys.x.dim() >= 3 {
        // the vertex-and-facet engine's exact union (3-D); beyond, it is not computed
        let (share, method) = crate::synthesis::coverage(sys, &polys).map_err(|e| match e {
            crate::synthesis::SynthesisError::Polytope(p) => p,
            other => PolytopeError::Solver(other.to_string()),
        })?;
        if method != crate::synthesis::CoverageMethod::Exact {
            return Err(PolytopeError::UnsupportedDimension {
                op: "remainder volume",
                dim: sys.x.dim(),
                max: crate::synthesis::MAX_EXACT_COVERAGE_DIM,
            });
        }
        let x = polytope::VPoly::from_bounded_rows(&sys.x, 1.0)?.ok_or(PolytopeError::Empty)?;
        return Ok(((1.0 - share) * x.volume()).max(0.0));
    }
    Ok((sys.x.volume()? - polytope::union_volume(&polys)?).max(0.0))
}

/// The states in file order: sorted by name, each with its id in the [`Abstraction`].
pub fn states_by_name(abs: &Abstraction) -> Vec<usize> {
    let n = abs.cells.len() + usize::from(abs.remainder.is_some());
    let mut ids: Vec<usize> = (0..n).collect();
    ids.sort_by(|&a, &b| abs.state_name(a).cmp(abs.state_name(b)));
    ids
}

/// The transitions in file order: sorted by the names of their ends.
pub fn transitions_by_name(abs: &Abstraction) -> Vec<&crate::abstraction::Transition> {
    let mut ts: Vec<_> = abs.transitions.iter().collect();
    ts.sort_by(|a, b| {
        (abs.state_name(a.from), abs.state_name(a.to))
            .cmp(&(abs.state_name(b.from), abs.state_name(b.to)))
    });
    ts
}

/// The `*.abstraction.json` document without its `transitions` (the bulk of the file).
fn abstraction_head(
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions,
) -> Result<serde_json::Map<String, Value>, PolytopeError> {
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
    for id in states_by_name(abs) {
        let Some(c) = abs.cells.get(id) else {
            let vol = remainder_volume(sys, abs).map(num).unwrap_or(Value::Null);
            states.push(json!({
                "name": abs.state_name(id),
                "mode": null,
                "labels": [],
                "A": null,
                "b": null,
                "vertices": null,
                "volume": vol,
                "exits": [],
            }));
            continue;
        };
        let verts = vertices_of(&c.poly)?;
        let p = polytope_json(&c.poly);
        states.push(json!({
            "name": c.name,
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
    let mut head = serde_json::Map::new();
    head.insert("format".into(), json!("pwac-abstraction"));
    head.insert("version".into(), json!(FORMAT_VERSION));
    head.insert("system".into(), system_json(sys));
    head.insert("split".into(), split_json(split));
    if abs.rounds.is_empty() {
        head.insert("orders".into(), Value::Array(orders));
        head.insert("order".into(), json!(abs.order));
    } else {
        head.insert("rounds".into(), rounds_json(abs, opts));
        head.insert("order".into(), Value::Null);
    }
    head.insert("states".into(), Value::Array(states));
    Ok(head)
}

/// The `rounds` table of a refined cover (docs/formats.md).
fn rounds_json(abs: &Abstraction, opts: AbstractionEmitOptions) -> Value {
    Value::Array(
        abs.rounds
            .iter()
            .map(|r| {
                let cov: serde_json::Map<String, Value> = r
                    .coverage
                    .iter()
                    .map(|(n, c)| (n.clone(), num(*c)))
                    .collect();
                json!({
                    "round": r.round,
                    "states": r.states,
                    "transitions": r.transitions,
                    "coverage": cov,
                    "max_diameter": num(r.max_diameter),
                    "min_diameter": num(r.min_diameter),
                    "refined": r.refined,
                    "refined_inputs": r.refined_inputs,
                    "seconds": if opts.timings { num(r.seconds) } else { Value::Null },
                })
            })
            .collect(),
    )
}

/// The version of `pwac-abstraction` written here (docs/formats.md, "Versions").
pub const FORMAT_VERSION: u64 = 2;

fn transition_json(abs: &Abstraction, t: &crate::abstraction::Transition) -> Value {
    json!({
        "from": abs.state_name(t.from),
        "to": abs.state_name(t.to),
        "inputs": polytope_json(&t.inputs),
    })
}

/// The whole `*.abstraction.json` document, in memory (for tests and small systems; the
/// compiler streams it with [`write_abstraction_json`]).
pub fn abstraction_json(
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions,
) -> Result<Value, PolytopeError> {
    let mut m = abstraction_head(sys, split, abs, opts)?;
    let ts = transitions_by_name(abs)
        .into_iter()
        .map(|t| transition_json(abs, t))
        .collect();
    m.insert("transitions".to_string(), Value::Array(ts));
    Ok(Value::Object(m))
}

/// Writes the whole `*.abstraction.json` document to `w`: byte for byte what
/// `layout::to_string(&abstraction_json(..))` gives, but with each transition turned into
/// JSON only when it is written. Memory stays at one transition's JSON instead of the whole
/// array's (TuLiP's robot at order 2: 487k transitions). `transitions` sorts after every
/// other key of the head, so writing it last is the layout's own order.
pub fn write_abstraction_json<W: std::io::Write>(
    w: W,
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions,
) -> Result<(), String> {
    use std::io::Write;
    let m = abstraction_head(sys, split, abs, opts).map_err(|e| e.to_string())?;
    let entries: Vec<(&str, &Value)> = super::layout::ordered_keys(&m)
        .into_iter()
        .map(|k| (k.as_str(), &m[k]))
        .collect();
    let mut ts = transitions_by_name(abs)
        .into_iter()
        .map(|t| super::layout::compact(&transition_json(abs, t)));
    let mut w = std::io::BufWriter::new(w);
    super::layout::write_object(&mut w, &entries, 0, Some(("transitions", &mut ts)))
        .and_then(|_| w.write_all(b"\n"))
        .and_then(|_| w.flush())
        .map_err(|e| e.to_string())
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

/// The transition graph in Graphviz DOT: one node per state, named by its stable name (the
/// remainder dashed), one edge per transition; nodes and edges sorted by name, so that a
/// change to a few cells changes a few lines.
pub fn abstraction_dot(sys: &System, abs: &Abstraction) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "digraph {} {{\n",
        dot_str(&if abs.rounds.is_empty() {
            format!("{}_A{}", sys.name, abs.order)
        } else {
            format!("{}_refined", sys.name)
        })
    ));
    if let Some(note) = disturbance_note(sys) {
        s.push_str(&format!("  label={};\n", dot_str(&note)));
    }
    s.push_str("  node [shape=box, fontname=\"monospace\"];\n");
    for id in states_by_name(abs) {
        let name = abs.state_name(id);
        let style = if abs.cells.get(id).is_none() {
            " [style=dashed]"
        } else {
            ""
        };
        // Graphviz shows a node's id when it has no label: the name, once per line.
        s.push_str(&format!("  {}{style};\n", dot_str(name)));
    }
    for t in transitions_by_name(abs) {
        s.push_str(&format!(
            "  {} -> {};\n",
            dot_str(abs.state_name(t.from)),
            dot_str(abs.state_name(t.to))
        ));
    }
    s.push_str("}\n");
    s
}
