//! Is a controller of this model? A controller file embeds the lowered system it was built
//! for (`model`) and its spec's formula (`formula`); an older one only has its abstraction's
//! `system` (docs/formats.md). [`changes_of`] compares them with the model's, written by the
//! same emitter, and says what differs: which mode (and which of its `A`, `B`, `E`, `f`,
//! domain), which region, which set (X, U, W) or variable list, or the spec's formula.

use crate::document::SystemDoc;
use crate::emit::abstraction::system_doc;
use crate::emit::controller::spec_formula;
use crate::model::{Spec, System};

/// The differences between the system (and formula, when the file has one) a controller was
/// built for and the model's `sys` and `spec`, one phrase each; empty when they agree.
pub fn changes_of(
    sys: &System,
    file: &SystemDoc,
    formula: Option<&str>,
    spec: &Spec,
) -> Vec<String> {
    let mut out = changes(sys, file);
    if let Some(old) = formula {
        let now = spec_formula(&spec.body);
        if now != old {
            out.push(format!(
                "the spec `{}` changed: `{old}` → `{now}`",
                spec.name
            ));
        }
    }
    out
}

/// The differences between the system of a file and `sys`, one phrase each; empty when they
/// agree.
pub fn changes(sys: &System, file: &SystemDoc) -> Vec<String> {
    let now = system_doc(sys);
    let mut out = Vec::new();
    let heads = [
        (now.name == file.name, "the system's name"),
        (
            now.state_variables == file.state_variables,
            "the state variables",
        ),
        (
            now.input_variables == file.input_variables,
            "the input variables",
        ),
        (
            now.disturbance_variables == file.disturbance_variables,
            "the disturbance variables",
        ),
        (now.x == file.x, "the state set X"),
        (now.u == file.u, "the input set U"),
        (now.w == file.w, "the disturbance set W"),
    ];
    out.extend(
        heads
            .iter()
            .filter(|(same, _)| !same)
            .map(|(_, what)| format!("{what} changed")),
    );
    named(
        &now.modes,
        &file.modes,
        "mode",
        |m| &m.name,
        |a, b| {
            [
                ("A", a.a == b.a),
                ("B", a.b == b.b),
                ("E", a.e == b.e),
                ("f", a.f == b.f),
                ("domain", a.domain == b.domain),
            ]
            .into_iter()
            .filter(|(_, same)| !same)
            .map(|(f, _)| f)
            .collect()
        },
        &mut out,
    );
    named(
        &now.regions,
        &file.regions,
        "region",
        |r| &r.name,
        |a, b| {
            if a.pieces == b.pieces {
                vec![]
            } else {
                vec!["pieces"]
            }
        },
        &mut out,
    );
    out
}

/// The differences of named items (modes, regions): added, removed, and for each kept one
/// the fields that changed (`fields`).
fn named<T>(
    now: &[T],
    file: &[T],
    what: &str,
    name: impl Fn(&T) -> &String,
    fields: impl Fn(&T, &T) -> Vec<&'static str>,
    out: &mut Vec<String>,
) {
    for m in now {
        match file.iter().find(|o| name(o) == name(m)) {
            None => out.push(format!("{what} `{}` is new", name(m))),
            Some(old) => {
                let changed = fields(m, old);
                if !changed.is_empty() {
                    out.push(format!(
                        "{what} `{}`: {} changed",
                        name(m),
                        changed.join(", ")
                    ));
                }
            }
        }
    }
    for o in file {
        if !now.iter().any(|m| name(m) == name(o)) {
            out.push(format!("{what} `{}` was removed", name(o)));
        }
    }
}
