//! Automata as JSON (`pwac-automaton`, docs/formats.md), Graphviz DOT and HOA v1 (state-based
//! Büchi acceptance, so that Spot's `autfilt` reads them; every accepting state of a pwac
//! automaton loops on `true`, so the ω-language is the co-safe formula's).
//!
//! States and edges are written in id order and edges sorted by (source, target), so the
//! output is byte-stable.

use crate::document::automaton::{AUTOMATON_FORMAT, AUTOMATON_VERSION};
use crate::document::{AutomatonDoc, AutomatonEdgeDoc, AutomatonStateDoc};
use crate::ltl::{Automaton, Guard, Kind};
use serde_json::Value;
use std::fmt::Write;

fn kind_name(a: &Automaton) -> &'static str {
    match a.kind {
        Kind::Nfa => "nfa",
        Kind::Dfa => "dfa",
    }
}

fn sorted_edges(a: &Automaton) -> Vec<&crate::ltl::Edge> {
    let mut es: Vec<_> = a.transitions.iter().collect();
    es.sort_by_key(|e| (e.from, e.to));
    es
}

/// The guard as its document: a list of conjunctions of literals `"p"` / `"!p"` (`[[]]` is
/// true).
pub fn guard_doc(a: &Automaton, g: &Guard) -> Vec<Vec<String>> {
    g.0.iter()
        .map(|c| {
            c.iter()
                .map(|l| {
                    let name = &a.propositions[l.prop];
                    if l.positive {
                        name.clone()
                    } else {
                        format!("!{name}")
                    }
                })
                .collect()
        })
        .collect()
}

/// The guard as JSON.
pub fn guard_json(a: &Automaton, g: &Guard) -> Value {
    super::to_value(&guard_doc(a, g))
}

/// The `pwac-automaton` document (docs/formats.md).
pub fn automaton_doc(a: &Automaton) -> AutomatonDoc {
    AutomatonDoc {
        format: AUTOMATON_FORMAT.into(),
        version: AUTOMATON_VERSION,
        spec: None,
        formula: None,
        formula_written: None,
        kind: kind_name(a).into(),
        propositions: a.propositions.clone(),
        states: a
            .states
            .iter()
            .enumerate()
            .map(|(id, s)| AutomatonStateDoc {
                id,
                accepting: s.accepting,
                sink: s.sink,
            })
            .collect(),
        initial: a.initial.clone(),
        transitions: sorted_edges(a)
            .into_iter()
            .map(|e| AutomatonEdgeDoc {
                from: e.from,
                to: e.to,
                guard: guard_doc(a, &e.guard),
            })
            .collect(),
    }
}

/// The `pwac-automaton` JSON document (docs/formats.md).
pub fn automaton_json(a: &Automaton) -> Value {
    super::to_value(&automaton_doc(a))
}

/// The guard in Spot's syntax over proposition names (`p & !q | r`, `true`, `false`).
pub fn guard_text(a: &Automaton, g: &Guard) -> String {
    join_dnf(g, "true", "false", " & ", " | ", |l| {
        let name = &a.propositions[l.prop];
        if l.positive {
            name.clone()
        } else {
            format!("!{name}")
        }
    })
}

fn join_dnf(
    g: &Guard,
    t: &str,
    f: &str,
    and: &str,
    or: &str,
    lit: impl Fn(&crate::ltl::Literal) -> String,
) -> String {
    if g.0.is_empty() {
        return f.to_string();
    }
    if g.0.iter().any(|c| c.is_empty()) {
        return t.to_string();
    }
    g.0.iter()
        .map(|c| c.iter().map(&lit).collect::<Vec<_>>().join(and))
        .collect::<Vec<_>>()
        .join(or)
}

fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        if ch == '"' || ch == '\\' {
            out.push('\\');
        }
        out.push(ch);
    }
    out.push('"');
    out
}

/// Graphviz DOT: accepting states double circles, sinks dashed, an arrow into each initial
/// state, one edge per transition labelled with its guard.
pub fn automaton_dot(a: &Automaton) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph {} {{", kind_name(a));
    let _ = writeln!(s, "  rankdir=LR;");
    let _ = writeln!(s, "  node [shape=circle];");
    for (i, q) in a.initial.iter().enumerate() {
        let _ = writeln!(s, "  init{i} [shape=point, label=\"\"];");
        let _ = writeln!(s, "  init{i} -> {q};");
    }
    for (id, st) in a.states.iter().enumerate() {
        let mut attrs = vec![format!("label=\"{id}\"")];
        if st.accepting {
            attrs.push("shape=doublecircle".to_string());
        }
        if st.sink {
            attrs.push("style=dashed".to_string());
        }
        let _ = writeln!(s, "  {id} [{}];", attrs.join(", "));
    }
    for e in sorted_edges(a) {
        let _ = writeln!(
            s,
            "  {} -> {} [label={}];",
            e.from,
            e.to,
            quote(&guard_text(a, &e.guard))
        );
    }
    s.push_str("}\n");
    s
}

/// HOA v1 with state-based Büchi acceptance (`Acceptance: 1 Inf(0)`), labels over the
/// proposition indices.
pub fn automaton_hoa(a: &Automaton) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "HOA: v1");
    let _ = writeln!(s, "States: {}", a.states.len());
    for q in &a.initial {
        let _ = writeln!(s, "Start: {q}");
    }
    let aps: Vec<String> = a.propositions.iter().map(|p| quote(p)).collect();
    if aps.is_empty() {
        let _ = writeln!(s, "AP: 0");
    } else {
        let _ = writeln!(s, "AP: {} {}", aps.len(), aps.join(" "));
    }
    let _ = writeln!(s, "acc-name: Buchi");
    let _ = writeln!(s, "Acceptance: 1 Inf(0)");
    let props = match a.kind {
        Kind::Dfa => "trans-labels explicit-labels state-acc deterministic complete",
        Kind::Nfa => "trans-labels explicit-labels state-acc",
    };
    let _ = writeln!(s, "properties: {props}");
    let _ = writeln!(s, "--BODY--");
    let edges = sorted_edges(a);
    // Edges are sorted by source: each state's are the next run (not a scan of all edges per
    // state, quadratic on automata with many states).
    let mut rest = &edges[..];
    for (id, st) in a.states.iter().enumerate() {
        if st.accepting {
            let _ = writeln!(s, "State: {id} {{0}}");
        } else {
            let _ = writeln!(s, "State: {id}");
        }
        let run = rest.partition_point(|e| e.from <= id);
        let (own, later) = rest.split_at(run);
        rest = later;
        for e in own.iter().filter(|e| e.from == id) {
            if e.guard.0.is_empty() {
                continue;
            }
            let label = join_dnf(&e.guard, "t", "f", "&", " | ", |l| {
                if l.positive {
                    l.prop.to_string()
                } else {
                    format!("!{}", l.prop)
                }
            });
            let _ = writeln!(s, "[{label}] {}", e.to);
        }
    }
    s.push_str("--END--\n");
    s
}

/// [`automaton_json`] pretty-printed straight into `w`, byte for byte what
/// `emit::to_string(&automaton_json(a))` gives, without building the value tree: a DFA of half
/// a million edges costs about 1.5 GB as a tree and a tenth of that streamed. Keys come in
/// the tree's (sorted) order.
pub fn write_automaton_json_pretty(
    w: &mut dyn std::io::Write,
    a: &Automaton,
) -> std::io::Result<()> {
    use serde::ser::{SerializeSeq, SerializeStruct, Serializer};
    use std::io::Write as _;
    struct States<'a>(&'a Automaton);
    impl serde::Serialize for States<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut seq = s.serialize_seq(Some(self.0.states.len()))?;
            for (id, st) in self.0.states.iter().enumerate() {
                seq.serialize_element(&StateRec {
                    accepting: st.accepting,
                    id,
                    sink: st.sink,
                })?;
            }
            seq.end()
        }
    }
    #[derive(serde::Serialize)]
    struct StateRec {
        accepting: bool,
        id: usize,
        sink: bool,
    }
    struct Edges<'a>(&'a Automaton);
    impl serde::Serialize for Edges<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let edges = sorted_edges(self.0);
            let mut seq = s.serialize_seq(Some(edges.len()))?;
            for e in edges {
                let mut rec = serde_json::Map::new();
                rec.insert("from".into(), e.from.into());
                rec.insert("guard".into(), guard_json(self.0, &e.guard));
                rec.insert("to".into(), e.to.into());
                seq.serialize_element(&rec)?;
            }
            seq.end()
        }
    }
    struct Doc<'a>(&'a Automaton);
    impl serde::Serialize for Doc<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let a = self.0;
            let mut st = s.serialize_struct("Automaton", 7)?;
            st.serialize_field("format", "pwac-automaton")?;
            st.serialize_field("initial", &a.initial)?;
            st.serialize_field("kind", kind_name(a))?;
            st.serialize_field("propositions", &a.propositions)?;
            st.serialize_field("states", &States(a))?;
            st.serialize_field("transitions", &Edges(a))?;
            st.serialize_field("version", &1)?;
            st.end()
        }
    }
    let mut buf = std::io::BufWriter::new(w);
    serde_json::to_writer_pretty(&mut buf, &Doc(a)).map_err(std::io::Error::other)?;
    buf.write_all(b"\n")?;
    buf.flush()
}
