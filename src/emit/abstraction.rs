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
    let mut head = serde_json::Map::new();
    head.insert("format".into(), json!("pwac-abstraction"));
    head.insert("version".into(), json!(1));
    head.insert("system".into(), system_json(sys));
    head.insert("split".into(), split_json(split));
    head.insert("orders".into(), Value::Array(orders));
    head.insert("order".into(), json!(abs.order));
    head.insert("states".into(), Value::Array(states));
    Ok(head)
}

fn transition_json(t: &crate::abstraction::Transition) -> Value {
    json!({"from": t.from, "to": t.to, "inputs": polytope_json(&t.inputs)})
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
    let ts = abs.transitions.iter().map(transition_json).collect();
    m.insert("transitions".to_string(), Value::Array(ts));
    Ok(Value::Object(m))
}

/// The document as serde sees it: the head's entries in key order with `transitions`
/// slotted in where [`abstraction_json`]'s map puts it, each transition turned into JSON only when
/// it is written. Memory stays at one transition's JSON instead of the whole array's
/// (TuLiP's robot at order 2: 487k transitions, a 207 MB file).
struct Streamed<'a> {
    head: &'a serde_json::Map<String, Value>,
    transitions: &'a [crate::abstraction::Transition],
}

/// The transitions as a JSON array, built one element at a time.
struct TransitionSeq<'a>(&'a [crate::abstraction::Transition]);

impl serde::Serialize for TransitionSeq<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for t in self.0 {
            seq.serialize_element(&transition_json(t))?;
        }
        seq.end()
    }
}

impl serde::Serialize for Streamed<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        const KEY: &str = "transitions";
        // The key order [`abstraction_json`] prints, whatever serde_json's map keeps
        // (sorted keys, or insertion order with its `preserve_order` feature): the same
        // insertions into an empty map, without the values.
        let mut order = serde_json::Map::new();
        for k in self.head.keys() {
            order.insert(k.clone(), Value::Null);
        }
        order.insert(KEY.to_string(), Value::Null);
        let mut map = s.serialize_map(Some(order.len()))?;
        for k in order.keys() {
            match self.head.get(k) {
                Some(v) if k != KEY => map.serialize_entry(k, v)?,
                _ => map.serialize_entry(KEY, &TransitionSeq(self.transitions))?,
            }
        }
        map.end()
    }
}

/// Writes the whole `*.abstraction.json` document to `w`: byte for byte what
/// `to_string(&abstraction_json(..))` gives (pretty, trailing newline), but streamed.
pub fn write_abstraction_json<W: std::io::Write>(
    w: W,
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions,
) -> Result<(), String> {
    let head = abstraction_head(sys, split, abs, opts).map_err(|e| e.to_string())?;
    let doc = Streamed {
        head: &head,
        transitions: &abs.transitions,
    };
    use std::io::Write;
    let mut w = std::io::BufWriter::new(w);
    serde_json::to_writer_pretty(&mut w, &doc).map_err(|e| e.to_string())?;
    w.write_all(b"\n").map_err(|e| e.to_string())?;
    w.flush().map_err(|e| e.to_string())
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
