//! Renamed specs: a spec's files are named `<system>.<spec>.…`, so a spec renamed without
//! other change leaves its old files only in OLD and its new ones only in NEW. A removed and
//! an added controller (or automaton) of one system whose spec is the same — equal spec
//! fingerprints (formula and semantics), or equal formulas where a file has none — are one
//! spec renamed: each pair of its files is compared as one renamed file.

use super::{diff_bytes, DiffError, FileDiff, Status};
use serde_json::Value;
use std::collections::BTreeMap;

/// The file kinds of a spec, the one that identifies it first.
const SPEC_FILES: &[&str] = &["controller.json", "automaton.json"];

/// The spec's identity in one of its JSON files: system, then its fingerprint (or formula).
fn identity(bytes: &[u8]) -> Option<(String, String)> {
    let v: Value = serde_json::from_slice(bytes).ok()?;
    let system = v
        .get("system")
        .and_then(Value::as_str)
        .unwrap_or_default()
        .to_string();
    let id = v
        .pointer("/fingerprint/spec")
        .or_else(|| v.get("formula"))
        .and_then(Value::as_str)?;
    Some((system, id.to_string()))
}

/// `<system>.<spec>.` and the rest, for a file of a spec of kind `kind`.
fn spec_prefix<'a>(name: &'a str, kind: &str) -> Option<&'a str> {
    name.strip_suffix(kind)
}

/// Replaces the removed and added files of each renamed spec by renamed files, compared with
/// each other (`files` stays sorted by the NEW name).
pub fn pair(
    files: &mut Vec<FileDiff>,
    old: &BTreeMap<String, Vec<u8>>,
    new: &BTreeMap<String, Vec<u8>>,
) -> Result<(), DiffError> {
    let of = |status: Status| -> Vec<String> {
        files
            .iter()
            .filter(|f| f.status == status)
            .map(|f| f.file.clone())
            .collect()
    };
    let (removed, added) = (of(Status::Removed), of(Status::Added));
    // Prefix pairs (`s.warm.` → `s.cosy.`), found on the files that identify a spec.
    let mut prefixes: Vec<(String, String)> = Vec::new();
    for kind in SPEC_FILES {
        for r in &removed {
            let Some(pr) = spec_prefix(r, kind) else {
                continue;
            };
            if prefixes.iter().any(|(o, _)| o == pr) {
                continue;
            }
            let Some(id) = old.get(r).and_then(|b| identity(b)) else {
                continue;
            };
            let twin = added.iter().find(|a| {
                spec_prefix(a, kind).is_some_and(|pa| {
                    !prefixes.iter().any(|(_, n)| n == pa)
                        && new.get(*a).and_then(|b| identity(b)).as_ref() == Some(&id)
                })
            });
            if let Some(pa) = twin.and_then(|a| spec_prefix(a, kind)) {
                prefixes.push((pr.to_string(), pa.to_string()));
            }
        }
    }
    if prefixes.is_empty() {
        return Ok(());
    }
    let mut renamed = Vec::new();
    for (po, pn) in &prefixes {
        for r in removed.iter().filter(|r| r.starts_with(po.as_str())) {
            let twin = format!("{pn}{}", &r[po.len()..]);
            let (Some(a), Some(b)) = (old.get(r), new.get(&twin)) else {
                continue;
            };
            let mut f = diff_bytes(r, a, &twin, b)?;
            f.file = twin.clone();
            f.status = Status::Renamed;
            f.renamed_from = Some(r.clone());
            renamed.push(f);
        }
    }
    files.retain(|f| {
        !renamed.iter().any(|r| {
            (f.status == Status::Added && f.file == r.file)
                || (f.status == Status::Removed && Some(&f.file) == r.renamed_from.as_ref())
        })
    });
    files.extend(renamed);
    files.sort_by(|a, b| a.file.cmp(&b.file));
    Ok(())
}
