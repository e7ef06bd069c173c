//! Is a controller's abstraction file of this model? The abstraction JSON embeds the lowered
//! system it was built for (`system`, docs/formats.md); [`changes`] compares it with the
//! model's, written by the same emitter, and says what differs: which mode (and which of its
//! `A`, `B`, `E`, `f`, domain), which region, or which set (X, U, W) or variable list.

use crate::emit::abstraction::system_json;
use crate::model::System;
use serde_json::Value;

/// The differences between the system of an abstraction file (`file`, its `system` object)
/// and `sys`, one phrase each; empty when they agree.
pub fn changes(sys: &System, file: &Value) -> Vec<String> {
    let now = system_json(sys);
    let mut out = Vec::new();
    for (key, what) in [
        ("name", "the system's name"),
        ("state_variables", "the state variables"),
        ("input_variables", "the input variables"),
        ("disturbance_variables", "the disturbance variables"),
        ("X", "the state set X"),
        ("U", "the input set U"),
        ("W", "the disturbance set W"),
    ] {
        if now.get(key) != file.get(key) {
            out.push(format!("{what} changed"));
        }
    }
    named(
        &now,
        file,
        "modes",
        "mode",
        &["A", "B", "E", "f", "domain"],
        &mut out,
    );
    named(&now, file, "regions", "region", &["pieces"], &mut out);
    out
}

/// The differences of the named items of list `list` (modes, regions): added, removed, and
/// for each kept one the fields `fields` that changed.
fn named(
    now: &Value,
    file: &Value,
    list: &str,
    what: &str,
    fields: &[&str],
    out: &mut Vec<String>,
) {
    let items = |v: &Value| -> Vec<(String, Value)> {
        v.get(list)
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .map(|m| {
                let name = m.get("name").and_then(Value::as_str).unwrap_or("?");
                (name.to_string(), m.clone())
            })
            .collect()
    };
    let (a, b) = (items(now), items(file));
    for (name, m) in &a {
        match b.iter().find(|(n, _)| n == name) {
            None => out.push(format!("{what} `{name}` is new")),
            Some((_, old)) => {
                let changed: Vec<&str> = fields
                    .iter()
                    .copied()
                    .filter(|f| m.get(*f) != old.get(*f))
                    .collect();
                if !changed.is_empty() {
                    out.push(format!("{what} `{name}`: {} changed", changed.join(", ")));
                }
            }
        }
    }
    for (name, _) in &b {
        if !a.iter().any(|(n, _)| n == name) {
            out.push(format!("{what} `{name}` was removed"));
        }
    }
}
