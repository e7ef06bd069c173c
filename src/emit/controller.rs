//! Controller writers (docs/formats.md): `<system>.<spec>.controller.json` and `.dot`.
//!
//! The JSON is the [`ControllerDoc`] of `crate::document`: the head (`system`, `spec`,
//! `formula`, `semantics`, `order`, coverage, `realizable`, `inputs_grid`), the automaton, the
//! winning `entries` (each with its allowed inputs, the input `u` it applies and its
//! successors), the `cells` they are on, the `model` and `settings` it was built for and their
//! `fingerprint`. States are named by their stable names, entries sorted by `(state, q)` and
//! successors likewise, one record per line; the same controller always gives the same bytes.

use super::abstraction::system_doc;
use super::automaton::automaton_doc;
use super::{input_set_doc, polytope_doc, to_value};
use crate::abstraction::Abstraction;
use crate::document::controller::{CONTROLLER_FORMAT, CONTROLLER_VERSION};
use crate::document::{
    fingerprint_of, nums, CellDoc, ControllerDoc, EntryDoc, FingerprintDoc, Num, SettingsDoc,
    StateRef,
};
use crate::model::{Semantics, SpecBody, System};
use crate::synthesis::{Controller, CoverageMethod, Entry};
use serde_json::Value;
use std::fmt::Write as _;

/// The version of `pwac-controller` written here (docs/formats.md, "Versions").
pub const FORMAT_VERSION: u64 = CONTROLLER_VERSION;

/// The entries of `c` in file order: by the name of their state, then by `q`.
fn entries_by_name<'a>(c: &'a Controller, abs: &Abstraction) -> Vec<&'a Entry> {
    let mut es: Vec<_> = c.entries.iter().collect();
    es.sort_by(|a, b| (abs.state_name(a.state), a.q).cmp(&(abs.state_name(b.state), b.q)));
    es
}

/// What a controller was built from, beyond the controller itself: the spec's formula and
/// the settings. `compile` knows them; a controller built in memory for a simulation need not.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The spec's formula after expansion ([`spec_formula`]).
    pub formula: String,
    /// The spec's formula as written in the source ([`written_formula`]), when known.
    pub written: Option<String>,
    /// The settings it was built with.
    pub settings: SettingsDoc,
}

/// The formula of a spec as the controller file stores it: the LTL formula after the
/// expansion of patterns and bounded operators, or `runs r1 r2; r3` for a region automaton.
pub fn spec_formula(body: &SpecBody) -> String {
    match body {
        SpecBody::Ltl(f) => f.to_string(),
        SpecBody::Runs(runs) => format!(
            "runs {}",
            runs.iter()
                .map(|r| r.join(" "))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    }
}

/// The body of a spec declaration as written (`spec NAME for S = BODY;` → `BODY`), its
/// comments dropped and its white space collapsed to single spaces, so that a review reads
/// the edit a user made (`within(warm, 12)` → `within(warm, 6)`). `None` when `span` is not
/// a declaration of `source`.
pub fn written_formula(source: &str, span: crate::diagnostics::Span) -> Option<String> {
    let decl = source.get(span.start..span.end)?;
    let body = &decl[decl.find('=')? + 1..];
    let mut text = String::new();
    let mut rest = body;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |i| &r[i..]);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |i| &r[i + 2..]);
            text.push(' ');
        } else {
            let c = rest.chars().next()?;
            text.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    let words: Vec<&str> = text.split_whitespace().collect();
    let joined = words.join(" ");
    let trimmed = joined.trim_end_matches(';').trim_end();
    (!trimmed.is_empty()).then(|| trimmed.to_string())
}

/// The fingerprint of a spec: of its formula and semantics, not of its name, so that a
/// renamed spec is recognised as the same one.
pub fn spec_fingerprint(formula: &str, semantics: Semantics) -> String {
    fingerprint_of(&(formula, semantics.name()))
}

/// The input an entry applies: the Chebyshev centre of its first input polytope (`None`
/// without one, at rank 0). `simulate` and the exported C code apply exactly this point.
fn chosen_input(e: &Entry) -> Option<Vec<Num>> {
    let first = e.inputs.first()?;
    let centre = crate::synthesis::closed_loop::centre(first)
        .ok()
        .flatten()?;
    Some(nums(centre))
}

/// The controller as its document; `sys` is the system and `abs` the abstraction the
/// controller was synthesised on (for the cells and their names); with `prov`, the file
/// also carries the formula, the settings and the fingerprints.
pub fn controller_doc(
    c: &Controller,
    sys: &System,
    abs: &Abstraction,
    prov: Option<&Provenance>,
) -> ControllerDoc {
    let entries: Vec<EntryDoc> = entries_by_name(c, abs)
        .into_iter()
        .map(|e| {
            let mut succ: Vec<(&str, usize)> = e
                .successors
                .iter()
                .map(|&(s, q)| (abs.state_name(s), q))
                .collect();
            succ.sort();
            EntryDoc {
                state: StateRef::Name(abs.state_name(e.state).to_string()),
                q: e.q,
                rank: e.rank,
                inputs: e.inputs.iter().map(|p| input_set_doc(p)).collect(),
                u: chosen_input(e),
                successors: succ
                    .into_iter()
                    .map(|(s, q)| (StateRef::Name(s.to_string()), q))
                    .collect(),
                choice: e
                    .choice
                    .and_then(|v| sys.switch.as_ref().map(|s| s.values[v].clone())),
            }
        })
        .collect();
    let mut on: Vec<usize> = c.entries.iter().map(|e| e.state).collect();
    on.sort_by(|&a, &b| abs.state_name(a).cmp(abs.state_name(b)));
    on.dedup();
    let cells = on
        .into_iter()
        .filter_map(|id| abs.cells.get(id))
        .map(|cell| {
            let p = polytope_doc(&cell.poly);
            CellDoc {
                name: cell.name.clone(),
                mode: sys.modes[cell.mode].name.clone(),
                modes: (!cell.choices.is_empty()).then(|| {
                    cell.choices
                        .iter()
                        .map(|ch| sys.modes[ch.mode].name.clone())
                        .collect()
                }),
                labels: cell
                    .labels
                    .iter()
                    .map(|l| sys.regions[*l].name.clone())
                    .collect(),
                a: p.a,
                b: p.b,
            }
        })
        .collect();
    let (coverage_method, coverage_samples, coverage_half_width) = match c.coverage_method {
        // A sampled coverage (state dimension above 3) says so; exact ones add nothing.
        CoverageMethod::Sampled {
            samples,
            half_width,
        } => (Some("sampled".into()), Some(samples), Some(Num(half_width))),
        CoverageMethod::Exact => (None, None, None),
    };
    let model = system_doc(sys);
    ControllerDoc {
        format: CONTROLLER_FORMAT.into(),
        version: CONTROLLER_VERSION,
        system: sys.name.clone(),
        spec: c.spec.clone(),
        formula: prov.map(|p| p.formula.clone()),
        formula_written: prov.and_then(|p| p.written.clone()),
        semantics: c.semantics.name().into(),
        // Co-safe files stay as they were: only a game beyond co-safe says its acceptance.
        acceptance: (c.acceptance != crate::ltl::omega::Acceptance::Reach)
            .then(|| c.acceptance.name().to_string()),
        // A refined cover has rounds, not an order.
        order: abs.rounds.is_empty().then_some(c.order),
        coverage: Num(c.coverage),
        coverage_percent: Num(c.coverage * 100.0),
        coverage_method,
        coverage_samples,
        coverage_half_width,
        realizable: c.realizable,
        inputs_grid: c.inputs_grid,
        automaton: {
            // The embedded automaton is the automaton file's document (the schema embeds
            // that one), its spec named.
            let mut a = automaton_doc(&c.automaton);
            a.spec = Some(c.spec.clone());
            a.formula = prov.map(|p| p.formula.clone());
            a.formula_written = prov.and_then(|p| p.written.clone());
            a
        },
        entries,
        cells: Some(cells),
        fingerprint: prov.map(|p| FingerprintDoc {
            system: fingerprint_of(&model),
            spec: spec_fingerprint(&p.formula, c.semantics),
            settings: fingerprint_of(&p.settings),
        }),
        settings: prov.map(|p| p.settings.clone()),
        model: Some(model),
    }
}

/// The controller as a JSON value.
pub fn controller_value(
    c: &Controller,
    sys: &System,
    abs: &Abstraction,
    prov: Option<&Provenance>,
) -> Value {
    to_value(&controller_doc(c, sys, abs, prov))
}

/// `<system>.<spec>.controller.json`, laid out one entry per line, with a trailing newline.
pub fn controller_json(
    c: &Controller,
    sys: &System,
    abs: &Abstraction,
    prov: Option<&Provenance>,
) -> String {
    super::layout::to_string(&controller_value(c, sys, abs, prov))
}

/// Quotes a string for DOT (line breaks as `\n`).
fn quote(s: &str) -> String {
    let escaped = s
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n");
    format!("\"{escaped}\"")
}

/// `<system>.<spec>.controller.dot`: one node per winning product state `(state, q)`, named
/// `"STATE q"` by the state's stable name (label: the name, DFA state, rank, number of input
/// polytopes), one edge per allowed successor; sorted by name.
pub fn controller_dot(c: &Controller, abs: &Abstraction) -> String {
    let node = |s: usize, q: usize| quote(&format!("{} q{q}", abs.state_name(s)));
    let entries = entries_by_name(c, abs);
    let mut s = String::new();
    let _ = writeln!(s, "digraph {} {{", quote(&c.spec));
    let _ = writeln!(s, "  rankdir=LR;");
    let _ = writeln!(s, "  node [shape=box, fontname=\"monospace\"];");
    for e in &entries {
        let style = if e.rank == 0 { ", peripheries=2" } else { "" };
        let label = format!(
            "{}\nq {}  rank {}\n{} input set(s)",
            abs.state_name(e.state),
            e.q,
            e.rank,
            e.inputs.len()
        );
        let _ = writeln!(
            s,
            "  {} [label={}{style}];",
            node(e.state, e.q),
            quote(&label)
        );
    }
    for e in &entries {
        let mut succ: Vec<(&str, usize, usize)> = e
            .successors
            .iter()
            .map(|&(t, q)| (abs.state_name(t), q, t))
            .collect();
        succ.sort();
        for (_, q, t) in succ {
            let _ = writeln!(s, "  {} -> {};", node(e.state, e.q), node(t, q));
        }
    }
    s.push_str("}\n");
    s
}
