//! The semantic difference of two abstractions: the model edit, the head, the rows of the
//! orders (or rounds) table, the states by name grouped by mode and valuation — a state only
//! in OLD and one only in NEW with the same mode, labels and polytope (its vertices) are one
//! state renamed, not a change — and the transitions by their ends.

use super::stream::{summarise_file, summarise_slice, Names, StateSum, Summary};
use super::{head_changes, provenance, state_ref, AbstractionDiff, DiffError, Doc, RowDelta};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// The group of a state record: `MODE{R1,…}`, or `remainder`.
fn group_of(s: &Value) -> String {
    let Some(mode) = s.get("mode").and_then(Value::as_str) else {
        return crate::abstraction::REMAINDER_NAME.to_string();
    };
    let labels: Vec<&str> = s
        .get("labels")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    crate::abstraction::names::group_name(mode, &labels)
}

/// What changed in an abstraction.
pub fn abstraction(
    old_path: &str,
    a: &[u8],
    new_path: &str,
    b: &[u8],
) -> Result<AbstractionDiff, DiffError> {
    let mut names = Names::default();
    let sa = summarise_slice(old_path, a, &mut names, state_key)?;
    let sb = summarise_slice(new_path, b, &mut names, state_key)?;
    compare(old_path, &sa, new_path, &sb, &names)
}

/// Two abstraction files compared as streams (their paths), never held whole.
pub fn abstraction_files(old_path: &str, new_path: &str) -> Result<AbstractionDiff, DiffError> {
    let mut names = Names::default();
    let sa = summarise_file(old_path, &mut names, state_key)?;
    let sb = summarise_file(new_path, &mut names, state_key)?;
    compare(old_path, &sa, new_path, &sb, &names)
}

/// What changed from one reduced abstraction to another.
fn compare(
    old_path: &str,
    sa: &Summary,
    new_path: &str,
    sb: &Summary,
    names: &Names,
) -> Result<AbstractionDiff, DiffError> {
    let (a, b) = (&sa.head, &sb.head);
    let da = Doc {
        path: old_path,
        format: "pwac-abstraction",
        v: a,
    };
    let db = Doc {
        path: new_path,
        format: "pwac-abstraction",
        v: b,
    };
    let mut d = AbstractionDiff {
        model: provenance(a, b, "system"),
        ..AbstractionDiff::default()
    };
    head_changes(
        a,
        b,
        &[
            "system",
            "states",
            "transitions",
            "orders",
            "rounds",
            "settings",
            "fingerprint",
        ],
        "",
        &mut d.head,
    );
    // The table: `orders` (uniform A_M) or `rounds` (refinement).
    let table = if b.get("rounds").is_some() || a.get("rounds").is_some() {
        "rounds"
    } else {
        "orders"
    };
    d.table = table.to_string();
    let key = if table == "rounds" { "round" } else { "order" };
    let rows = |doc: &Doc| -> Result<BTreeMap<u64, BTreeMap<String, Value>>, DiffError> {
        let mut m = BTreeMap::new();
        let list = match doc.v.get(table) {
            Some(Value::Array(l)) => l.as_slice(),
            None => &[],
            Some(_) => return Err(doc.shape(format!("`{table}` is not an array"))),
        };
        for r in list {
            let Some(i) = r.get(key).and_then(Value::as_u64) else {
                return Err(doc.shape(format!("a row of `{table}` has no `{key}`")));
            };
            let mut row: BTreeMap<String, Value> = r
                .as_object()
                .map(|o| o.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                .unwrap_or_default();
            row.remove(key);
            m.insert(i, row);
        }
        Ok(m)
    };
    let (ra, rb) = (rows(&da)?, rows(&db)?);
    let idx: BTreeSet<&u64> = ra.keys().chain(rb.keys()).collect();
    for i in idx {
        let (x, y) = (ra.get(i), rb.get(i));
        if x != y {
            d.rows.push(RowDelta {
                index: *i,
                old: x.cloned(),
                new: y.cloned(),
            });
        }
    }
    states(sa, sb, names, &mut d);
    // Transitions by their ends.
    d.counts.old_transitions = sa.transitions.len();
    d.counts.new_transitions = sb.transitions.len();
    let name = |e: &(u32, u32)| (names.shared(e.0), names.shared(e.1));
    for (e, x) in &sb.transitions {
        match sa.transitions.get(e) {
            Some(y) if x != y => d.transitions_relabelled.push(name(e)),
            None => d.transitions_added.push(name(e)),
            _ => {}
        }
    }
    for e in sa.transitions.keys() {
        if !sb.transitions.contains_key(e) {
            d.transitions_removed.push(name(e));
        }
    }
    for list in [
        &mut d.transitions_added,
        &mut d.transitions_removed,
        &mut d.transitions_relabelled,
    ] {
        list.sort();
    }
    Ok(d)
}

/// The states by name, grouped: a state only in OLD and one only in NEW with the same
/// geometry are one renamed; a state on both sides is reshaped (another polytope) or has
/// other exits (the same polytope, another record).
fn states(sa: &Summary, sb: &Summary, names: &Names, d: &mut AbstractionDiff) {
    d.counts.old_states = sa.states.len();
    d.counts.new_states = sb.states.len();
    let name = |i: &u32| names.name(*i).to_string();
    let by_name = |m: &BTreeMap<u32, StateSum>| -> BTreeMap<String, StateSum> {
        m.iter().map(|(k, v)| (name(k), *v)).collect()
    };
    let (ma, mb) = (by_name(&sa.states), by_name(&sb.states));
    let mut gone: BTreeMap<u64, Vec<&String>> = BTreeMap::new();
    for (n, x) in &ma {
        if !mb.contains_key(n) {
            gone.entry(x.geometry).or_default().push(n);
        }
    }
    let mut renamed_from: BTreeSet<&String> = BTreeSet::new();
    for (n, y) in &mb {
        let g = d.groups.entry(names.name(y.group).to_string()).or_default();
        match ma.get(n) {
            Some(x) if x.record == y.record => {}
            Some(x) if x.geometry == y.geometry => g.exits_changed.push(n.clone()),
            Some(_) => g.changed.push(n.clone()),
            None => match gone.get_mut(&y.geometry).and_then(Vec::pop) {
                Some(o) => {
                    renamed_from.insert(o);
                    g.renamed.push((o.clone(), n.clone()));
                }
                None => g.added.push(n.clone()),
            },
        }
    }
    for (n, x) in &ma {
        if !mb.contains_key(n) && !renamed_from.contains(n) {
            let g = names.name(x.group).to_string();
            d.groups.entry(g).or_default().removed.push(n.clone());
        }
    }
    d.groups.retain(|_, g| {
        !(g.added.is_empty()
            && g.removed.is_empty()
            && g.changed.is_empty()
            && g.exits_changed.is_empty()
            && g.renamed.is_empty())
    });
}

/// A state record reduced for the stream: its name (or version 1 number), its group and its
/// geometry key.
fn state_key(s: &Value) -> Option<(String, String, Vec<i64>)> {
    let name = s.get("name").or_else(|| s.get("id")).and_then(state_ref)?;
    Some((name, group_of(s), geometry_key(s)))
}

/// Decimals to which two states' vertices must agree to be one polytope.
const KEY_DECIMALS: i32 = 7;

/// A state's geometry: its group (mode and labels), then its vertices quantised and sorted
/// (independent of the order and redundancy of its rows), or its rows where it lists no
/// vertices.
fn geometry_key(s: &Value) -> Vec<i64> {
    let q = 10f64.powi(KEY_DECIMALS);
    let num = |v: &Value| (v.as_f64().unwrap_or(f64::NAN) * q).round() as i64;
    let points = |k: &str| -> Vec<Vec<i64>> {
        s.get(k)
            .and_then(Value::as_array)
            .map(|rows| {
                rows.iter()
                    .map(|r| {
                        r.as_array()
                            .map(|r| r.iter().map(num).collect())
                            .unwrap_or_default()
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut pts = points("vertices");
    if pts.is_empty() {
        pts = points("A");
        let b: Vec<i64> = s
            .get("b")
            .and_then(Value::as_array)
            .map(|b| b.iter().map(num).collect())
            .unwrap_or_default();
        pts.push(b);
    }
    pts.sort();
    let group = crate::document::fnv1a(group_of(s).bytes());
    let mut key = vec![group as i64];
    key.extend(pts.concat());
    key
}
