//! Unit tests of the semantic diff: abstractions by name, version 1 files, controllers,
//! sets of files.

use super::*;
use serde_json::json;

fn poly(b: f64) -> Value {
    json!({"A": [[1], [-1]], "b": [b, 0]})
}

fn state(name: &str, mode: &str, b: f64) -> Value {
    json!({"name": name, "mode": mode, "labels": ["R"], "A": [[1], [-1]], "b": [b, 0],
           "vertices": [[0], [b]], "volume": b, "exits": []})
}

fn abstraction_doc(states: Vec<Value>, transitions: Vec<Value>, n_states: u64) -> Value {
    json!({"format": "pwac-abstraction", "version": 2, "system": {"name": "s"},
           "split": {"policy": "bisect"}, "order": 1,
           "orders": [{"order": 0, "states": 1}, {"order": 1, "states": n_states}],
           "states": states, "transitions": transitions})
}

fn bytes(v: &Value) -> Vec<u8> {
    crate::emit::layout::to_string(v).into_bytes()
}

#[test]
fn abstraction_changes_by_name() {
    let old = abstraction_doc(
        vec![state("m{R}/a", "m", 1.0), state("m{R}/b", "m", 2.0)],
        vec![
            json!({"from": "m{R}/a", "to": "m{R}/b", "inputs": poly(1.0)}),
            json!({"from": "m{R}/b", "to": "m{R}/b", "inputs": poly(1.0)}),
        ],
        2,
    );
    let new = abstraction_doc(
        vec![state("m{R}/b", "m", 2.5), state("m{R}/c", "m", 3.0)],
        vec![
            json!({"from": "m{R}/b", "to": "m{R}/b", "inputs": poly(0.5)}),
            json!({"from": "m{R}/c", "to": "m{R}/b", "inputs": poly(1.0)}),
        ],
        3,
    );
    let f = diff_bytes("a.json", &bytes(&old), "b.json", &bytes(&new)).expect("diff");
    assert_eq!(f.status, Status::Changed);
    let Detail::Abstraction(d) = f.detail else {
        panic!("not an abstraction diff: {:?}", f.detail)
    };
    let g = &d.groups["m{R}"];
    assert_eq!(g.added, vec!["m{R}/c"]);
    assert_eq!(g.removed, vec!["m{R}/a"]);
    assert_eq!(g.changed, vec!["m{R}/b"]);
    assert_eq!(
        d.transitions_added,
        vec![("m{R}/c".into(), "m{R}/b".into())]
    );
    assert_eq!(
        d.transitions_removed,
        vec![("m{R}/a".into(), "m{R}/b".into())]
    );
    assert_eq!(
        d.transitions_relabelled,
        vec![("m{R}/b".into(), "m{R}/b".into())]
    );
    assert_eq!(d.rows.len(), 1);
    assert_eq!(d.rows[0].index, 1);
    assert!(d.head.is_empty(), "{:?}", d.head);
}

#[test]
fn version_1_numbers_serve_as_names() {
    let mut old = abstraction_doc(
        vec![],
        vec![json!({"from": 0, "to": 0, "inputs": poly(1.0)})],
        1,
    );
    old["states"] = json!([{"id": 0, "mode": "m", "labels": []}]);
    let new = old.clone();
    let f = diff_bytes(
        "a.json",
        &bytes(&old),
        "b.json",
        &crate::emit::to_string(&new).into_bytes(),
    )
    .expect("diff");
    // Different bytes (layouts), same content: changed file, no semantic change.
    assert_eq!(f.status, Status::Changed);
    let Detail::Abstraction(d) = f.detail else {
        panic!("not an abstraction diff")
    };
    assert!(d.groups.is_empty() && d.transitions_added.is_empty() && d.rows.is_empty());
}

#[test]
fn controller_coverage_and_winning_cells() {
    let ctl = |cov: f64, entries: Vec<Value>| {
        json!({"format": "pwac-controller", "version": 2, "coverage": cov, "realizable": true,
               "automaton": {"states": [], "transitions": []}, "entries": entries})
    };
    let e = |s: &str, q: u64, rank: u64| json!({"state": s, "q": q, "rank": rank});
    let old = ctl(0.25, vec![e("a", 0, 1), e("b", 0, 1)]);
    let new = ctl(0.5, vec![e("b", 0, 2), e("c", 1, 1)]);
    let f = diff_bytes("a.json", &bytes(&old), "b.json", &bytes(&new)).expect("diff");
    let Detail::Controller(d) = f.detail else {
        panic!("not a controller diff")
    };
    assert_eq!(d.coverage_percent, (Some(25.0), Some(50.0)));
    assert_eq!(d.winning_added, vec!["c"]);
    assert_eq!(d.winning_removed, vec!["a"]);
    assert_eq!(d.entries_changed, vec![("b".to_string(), 0)]);
    assert!(d.automaton.is_none());
}

#[test]
fn sets_report_added_removed_and_mismatches() {
    let a: BTreeMap<String, Vec<u8>> = [
        ("x.dot".into(), b"a\nb\n".to_vec()),
        ("y.dot".into(), b"y".to_vec()),
    ]
    .into();
    let b: BTreeMap<String, Vec<u8>> = [
        ("x.dot".into(), b"a\nc\nc\n".to_vec()),
        ("z.dot".into(), b"z".to_vec()),
    ]
    .into();
    let r = diff_sets(&a, &b).expect("diff");
    let st: Vec<(&str, Status)> = r
        .files
        .iter()
        .map(|f| (f.file.as_str(), f.status))
        .collect();
    assert_eq!(
        st,
        vec![
            ("x.dot", Status::Changed),
            ("y.dot", Status::Removed),
            ("z.dot", Status::Added)
        ]
    );
    assert_eq!(
        r.files[0].detail,
        Detail::Text(TextDiff {
            lines_added: 2,
            lines_removed: 1
        })
    );
    assert!(!r.is_equal());
    let aut = json!({"format": "pwac-automaton"});
    let ctl = json!({"format": "pwac-controller"});
    let e = diff_bytes("a.json", &bytes(&aut), "b.json", &bytes(&ctl));
    assert!(matches!(e, Err(DiffError::Mismatch { .. })));
    let e = diff_bytes("a.json", b"{", "b.json", b"{}");
    assert!(matches!(e, Err(DiffError::Json { .. })));
    let broken = json!({"format": "pwac-controller", "entries": [{"q": 0}]});
    let e = diff_bytes("a.json", &bytes(&broken), "b.json", &bytes(&ctl));
    assert!(matches!(e, Err(DiffError::Shape { .. })));
}
