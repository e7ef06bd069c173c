//! The semantic difference of two abstractions: the model edit, the head, the rows of the
//! orders (or rounds) table, the states by name grouped by mode and valuation — a state only
//! in OLD and one only in NEW with the same mode, labels and polytope (its vertices) are one
//! state renamed, not a change — and the transitions by their ends.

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
    crate::abstraction::names::initial_name(mode, &labels)
}

/// What changed in an abstraction.
pub fn abstraction(
    old_path: &str,
    a: &Value,
    new_path: &str,
    b: &Value,
) -> Result<AbstractionDiff, DiffError> {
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
    // States by name.
    fn states<'a>(doc: &Doc<'a>) -> Result<BTreeMap<String, &'a Value>, DiffError> {
        let mut m = BTreeMap::new();
        for s in doc.array("states")? {
            let name = s
                .get("name")
                .or_else(|| s.get("id"))
                .and_then(state_ref)
                .ok_or_else(|| doc.shape("a state has neither `name` nor `id`".into()))?;
            m.insert(name, s);
        }
        Ok(m)
    }
    let (sa, sb) = (states(&da)?, states(&db)?);
    d.counts.old_states = sa.len();
    d.counts.new_states = sb.len();
    let names: BTreeSet<&String> = sa.keys().chain(sb.keys()).collect();
    // States only on one side, by geometry: a pair with one key is one state renamed.
    let mut gone: BTreeMap<Vec<i64>, Vec<&String>> = BTreeMap::new();
    for n in names.iter().filter(|n| !sb.contains_key(**n)) {
        gone.entry(geometry_key(sa[*n])).or_default().push(n);
    }
    let mut renamed_from: BTreeSet<&String> = BTreeSet::new();
    for n in names {
        match (sa.get(n), sb.get(n)) {
            (Some(x), Some(y)) => {
                if x != y {
                    let g = d.groups.entry(group_of(y)).or_default();
                    if geometry_key(x) == geometry_key(y) {
                        g.exits_changed.push(n.clone());
                    } else {
                        g.changed.push(n.clone());
                    }
                }
            }
            (None, Some(y)) => {
                let twin = gone.get_mut(&geometry_key(y)).and_then(Vec::pop);
                let g = d.groups.entry(group_of(y)).or_default();
                match twin {
                    Some(o) => {
                        renamed_from.insert(o);
                        g.renamed.push((o.clone(), n.clone()));
                    }
                    None => g.added.push(n.clone()),
                }
            }
            (Some(_), None) => {}
            (None, None) => {}
        }
    }
    for (n, x) in &sa {
        if !sb.contains_key(n) && !renamed_from.contains(n) {
            d.groups
                .entry(group_of(x))
                .or_default()
                .removed
                .push(n.clone());
        }
    }
    // Transitions by their ends.
    type Ends = (String, String);
    fn transitions<'a>(doc: &Doc<'a>) -> Result<BTreeMap<Ends, &'a Value>, DiffError> {
        let mut m = BTreeMap::new();
        for t in doc.array("transitions")? {
            let end = |k: &str| {
                t.get(k)
                    .and_then(state_ref)
                    .ok_or_else(|| doc.shape(format!("a transition has no `{k}`")))
            };
            m.insert(
                (end("from")?, end("to")?),
                t.get("inputs").unwrap_or(&Value::Null),
            );
        }
        Ok(m)
    }
    let (ta, tb) = (transitions(&da)?, transitions(&db)?);
    d.counts.old_transitions = ta.len();
    d.counts.new_transitions = tb.len();
    let ends: BTreeSet<&Ends> = ta.keys().chain(tb.keys()).collect();
    for e in ends {
        match (ta.get(e), tb.get(e)) {
            (Some(x), Some(y)) if x != y => d.transitions_relabelled.push(e.clone()),
            (None, Some(_)) => d.transitions_added.push(e.clone()),
            (Some(_), None) => d.transitions_removed.push(e.clone()),
            _ => {}
        }
    }
    Ok(d)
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
