//! `<system>.abstraction.json` and `<system>.abstraction.dot` (docs/formats.md).
//!
//! Both are deterministic and laid out for review: states sorted by their stable name,
//! transitions by the names of their ends, one record per line ([`super::layout`]), floats
//! through [`super::num`]. Wall-clock seconds are the only figures that differ between runs, so the
//! JSON writes `"seconds": null` unless the caller asks for timings.
//!
//! The remainder state (when `X \ ∪X_M` has positive volume) has no geometry: its `mode`,
//! `A`, `b` and `vertices` are `null`, its labels empty, its volume that of `X \ ∪X_M`; its
//! name is [`crate::abstraction::REMAINDER_NAME`].

use super::{input_set_doc, matrix_doc, polytope_doc, to_value};
use crate::abstraction::{vertices_of, Abstraction};
use crate::document::abstraction::{ABSTRACTION_FORMAT, ABSTRACTION_VERSION};
use crate::document::{
    fingerprint_of, nums, AbstractionDoc, AbstractionFingerprintDoc, BuildDoc, ChoiceDoc,
    ContinuousDoc, DiscreteInputDoc, ModeDoc, Num, OrderRowDoc, RegionDoc, RoundRowDoc, SampleDoc,
    SplitDoc, StateDoc, StateRef, SystemDoc, TransitionDoc,
};
use crate::model::System;
use crate::polytope::{self, PolytopeError, SplitPolicy};
use serde_json::Value;

/// Options of the abstraction writers.
#[derive(Debug, Clone, Copy, Default)]
pub struct AbstractionEmitOptions<'a> {
    /// Write the measured seconds per order (makes the output differ between runs).
    pub timings: bool,
    /// How the abstraction was built: written as `settings`, with the fingerprints of the
    /// system and of the settings (`None`: neither is written).
    pub build: Option<&'a BuildDoc>,
}

/// The lowered system as its document (the `system` object of docs/formats.md).
pub fn system_doc(sys: &System) -> SystemDoc {
    let modes = sys
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| ModeDoc {
            name: m.name.clone(),
            a: matrix_doc(m.a()),
            b: matrix_doc(m.b()),
            e: sys.e(i).map(matrix_doc),
            f: nums(m.f().iter().copied()),
            domain: polytope_doc(&m.domain),
            when: m
                .when
                .and_then(|v| sys.switch.as_ref().map(|s| s.values[v].clone())),
            continuous: m.continuous.as_ref().map(|c| ContinuousDoc {
                a: matrix_doc(&c.a),
                b: matrix_doc(&c.b),
                e: sys.disturbance.as_ref().map(|_| matrix_doc(&c.e)),
                f: nums(c.f.iter().copied()),
            }),
        })
        .collect();
    let regions = sys
        .regions
        .iter()
        .map(|r| RegionDoc {
            name: r.name.clone(),
            pieces: r.pieces.iter().map(polytope_doc).collect(),
        })
        .collect();
    SystemDoc {
        name: sys.name.clone(),
        state_variables: sys.state_vars.clone(),
        input_variables: sys.input_vars.clone(),
        // Only a disturbed system has these keys: an undisturbed model's file does not change.
        disturbance_variables: sys.disturbance.as_ref().map(|d| d.vars.clone()),
        x: polytope_doc(&sys.x),
        u: polytope_doc(&sys.u),
        w: sys.disturbance.as_ref().map(|d| polytope_doc(&d.w)),
        discrete_input: sys.switch.as_ref().map(|s| DiscreteInputDoc {
            name: s.name.clone(),
            values: s.values.clone(),
        }),
        sample: sys.sample.as_ref().map(|s| SampleDoc {
            name: s.name.clone(),
            tau: Num(s.tau),
        }),
        modes,
        regions,
    }
}

/// The lowered system: the `system` object of docs/formats.md.
pub fn system_json(sys: &System) -> Value {
    to_value(&system_doc(sys))
}

/// `disturbed: w1, w2 ∈ W` for a disturbed system, `None` otherwise (for DOT and SVG).
pub fn disturbance_note(sys: &System) -> Option<String> {
    sys.disturbance
        .as_ref()
        .map(|d| format!("disturbed: {} ∈ W", d.vars.join(", ")))
}

/// The `split` object.
pub fn split_doc(p: &SplitPolicy) -> SplitDoc {
    match p {
        SplitPolicy::Contract { lambda, norm } => SplitDoc {
            policy: "contract".into(),
            lambda: Some(Num(*lambda)),
            norm: Some(
                match norm {
                    polytope::Norm::Euclid => "euclid",
                    polytope::Norm::Inf => "inf",
                }
                .into(),
            ),
        },
        SplitPolicy::Bisect => SplitDoc {
            policy: "bisect".into(),
            lambda: None,
            norm: None,
        },
    }
}

/// The `split` object as JSON.
pub fn split_json(p: &SplitPolicy) -> Value {
    to_value(&split_doc(p))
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

/// The most vertices a state's `vertices` lists: a cell with more is written by its rows
/// (`A`, `b`) alone, so that one cell cannot swell the file (a 6-D box has 64; a cell cut by
/// slanted pre-sets in 6-D has a few hundred).
pub const MAX_WRITTEN_VERTICES: usize = 1024;

/// The largest dimension whose cells' vertices `Polytope::vertices` enumerates itself; above
/// it they come from X's vertex-and-facet form ([`x_vrep`]) clipped by the cell's rows.
const MAX_ENUMERATED_DIM: usize = 4;

/// X's vertex-and-facet form at the system's scale, the start of every clip of
/// [`written_vertices`] above [`MAX_ENUMERATED_DIM`].
fn x_vrep(sys: &System) -> Result<polytope::VPoly, PolytopeError> {
    let x0 = polytope::VPoly::from_bounded_rows(&sys.x, 1.0)?.ok_or(PolytopeError::Empty)?;
    let (lo, hi) = x0.bbox();
    let scale = polytope::system_scale(&lo, &hi);
    polytope::VPoly::from_bounded_rows(&sys.x, scale)?.ok_or(PolytopeError::Empty)
}

/// The vertices a state writes: in 1-D to 4-D those of [`vertices_of`]; above, X's
/// vertex-and-facet form `x` clipped by the cell's rows (every cell lies in X), sorted
/// lexicographically. `None` (the cell is written by its rows alone) when it has more than
/// [`MAX_WRITTEN_VERTICES`] vertices, or when the enumeration would pass the engine's work
/// bound (`pwac::polytope::too_complex`).
fn written_vertices(
    x: Option<&polytope::VPoly>,
    p: &polytope::Polytope,
) -> Result<Option<Vec<Vec<f64>>>, PolytopeError> {
    let vs = match x {
        None => vertices_of(p),
        Some(x) => x.clip(&p.half_spaces()).map(|v| {
            let mut vs = v.map(|v| v.vertices().to_vec()).unwrap_or_default();
            vs.sort_by(|a, b| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x + 0.0).total_cmp(&(y + 0.0)))
                    .fold(std::cmp::Ordering::Equal, std::cmp::Ordering::then)
            });
            vs
        }),
    };
    match vs {
        Ok(vs) if vs.len() <= MAX_WRITTEN_VERTICES => Ok(Some(vs)),
        Ok(_) | Err(PolytopeError::TooComplex { .. }) => Ok(None),
        Err(e) => Err(e),
    }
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
    opts: AbstractionEmitOptions<'_>,
) -> Result<AbstractionDoc, PolytopeError> {
    let seconds = |s: f64| opts.timings.then_some(Num(s));
    let build = opts.build;
    let orders = abs
        .orders
        .iter()
        .map(|o| OrderRowDoc {
            order: o.order,
            states: o.states,
            transitions: o.transitions,
            granularity: Num(o.granularity),
            granularity_euclid: Num(o.granularity_euclid),
            seconds: seconds(o.seconds),
        })
        .collect();
    let rounds = abs
        .rounds
        .iter()
        .map(|r| RoundRowDoc {
            round: r.round,
            states: r.states,
            transitions: r.transitions,
            coverage: r
                .coverage
                .iter()
                .map(|(n, c)| (n.clone(), Num(*c)))
                .collect(),
            max_diameter: Num(r.max_diameter),
            min_diameter: Num(r.min_diameter),
            refined: r.refined,
            refined_inputs: r.refined_inputs,
            joined: r.joined,
            seconds: seconds(r.seconds),
        })
        .collect();
    let mut states = Vec::with_capacity(abs.cells.len() + 1);
    // Above 4-D the cells' vertices come from X's vertex-and-facet form clipped by their rows.
    let x_vertices = (sys.x.dim() > MAX_ENUMERATED_DIM)
        .then(|| x_vrep(sys))
        .transpose()?;
    for id in states_by_name(abs) {
        let Some(c) = abs.cells.get(id) else {
            states.push(StateDoc {
                name: Some(abs.state_name(id).to_string()),
                id: None,
                mode: None,
                labels: Vec::new(),
                a: None,
                b: None,
                vertices: None,
                volume: remainder_volume(sys, abs).ok().map(Num),
                exits: Vec::new(),
                choices: None,
            });
            continue;
        };
        let p = polytope_doc(&c.poly);
        states.push(StateDoc {
            name: Some(c.name.clone()),
            id: None,
            mode: Some(sys.modes[c.mode].name.clone()),
            labels: c
                .labels
                .iter()
                .map(|l| sys.regions[*l].name.clone())
                .collect(),
            a: Some(p.a),
            b: Some(p.b),
            vertices: written_vertices(x_vertices.as_ref(), &c.poly)?
                .map(|vs| vs.into_iter().map(nums).collect()),
            volume: Some(Num(c.volume)),
            exits: c.exits.iter().map(input_set_doc).collect(),
            choices: sys.switch.as_ref().map(|sw| {
                sw.values
                    .iter()
                    .zip(&c.choices)
                    .map(|(v, ch)| ChoiceDoc {
                        value: v.clone(),
                        mode: sys.modes[ch.mode].name.clone(),
                        exits: ch.exits.iter().map(input_set_doc).collect(),
                    })
                    .collect()
            }),
        });
    }
    let refined = !abs.rounds.is_empty();
    Ok(AbstractionDoc {
        format: ABSTRACTION_FORMAT.into(),
        version: ABSTRACTION_VERSION,
        system: system_doc(sys),
        split: split_doc(split),
        order: (!refined).then_some(abs.order),
        orders: (!refined).then_some(orders),
        rounds: refined.then_some(rounds),
        states,
        transitions: Vec::new(),
        settings: build.cloned(),
        fingerprint: build.map(|b| AbstractionFingerprintDoc {
            system: fingerprint_of(&system_doc(sys)),
            settings: fingerprint_of(b),
        }),
    })
}

/// The version of `pwac-abstraction` written here (docs/formats.md, "Versions").
pub const FORMAT_VERSION: u64 = ABSTRACTION_VERSION;

fn transition_doc(
    sys: &System,
    abs: &Abstraction,
    t: &crate::abstraction::Transition,
) -> TransitionDoc {
    TransitionDoc {
        from: StateRef::Name(abs.state_name(t.from).to_string()),
        to: StateRef::Name(abs.state_name(t.to).to_string()),
        inputs: input_set_doc(&t.inputs),
        choice: t
            .value()
            .and_then(|v| sys.switch.as_ref().map(|s| s.values[v].clone())),
    }
}

/// The whole `*.abstraction.json` document, in memory (for tests and small systems; the
/// compiler streams it with [`write_abstraction_json`]).
pub fn abstraction_json(
    sys: &System,
    split: &SplitPolicy,
    abs: &Abstraction,
    opts: AbstractionEmitOptions<'_>,
) -> Result<Value, PolytopeError> {
    let mut doc = abstraction_head(sys, split, abs, opts)?;
    doc.transitions = transitions_by_name(abs)
        .into_iter()
        .map(|t| transition_doc(sys, abs, t))
        .collect();
    Ok(to_value(&doc))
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
    opts: AbstractionEmitOptions<'_>,
) -> Result<(), String> {
    use std::io::Write;
    let head = abstraction_head(sys, split, abs, opts).map_err(|e| e.to_string())?;
    let Value::Object(mut m) = to_value(&head) else {
        return Err("the abstraction's head is not a JSON object".into());
    };
    m.remove("transitions");
    let entries: Vec<(&str, &Value)> = super::layout::ordered_keys(&m)
        .into_iter()
        .map(|k| (k.as_str(), &m[k]))
        .collect();
    let mut ts = transitions_by_name(abs)
        .into_iter()
        .map(|t| super::layout::compact(&to_value(&transition_doc(sys, abs, t))));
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
        // With a discrete input, an edge says the value it is taken under.
        let label = match (t.value(), &sys.switch) {
            (Some(v), Some(sw)) => format!(" [label={}]", dot_str(&sw.values[v])),
            _ => String::new(),
        };
        s.push_str(&format!(
            "  {} -> {}{label};\n",
            dot_str(abs.state_name(t.from)),
            dot_str(abs.state_name(t.to))
        ));
    }
    s.push_str("}\n");
    s
}
