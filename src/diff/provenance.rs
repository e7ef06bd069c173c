//! The model edit, the first thing a review reads: what changed in what a file was built
//! from. The embedded system ([`system_changes`]: the matrix entry, the region bound, a
//! rename), the spec (its name, and its formula as written: the smallest call or bracket
//! around the tokens that changed, `within_avoid(target, wall, 6) → within_avoid(target, wall,
//! 4)`), and each leaf of the settings; a file whose model and spec are unchanged but whose
//! settings differ says so first.

use crate::document::changes::system_changes;
use crate::document::SystemDoc;
use serde_json::Value;
use std::collections::BTreeSet;

/// The line that opens the model edit of a file built from the same model and spec with other
/// settings.
pub const SETTINGS_ONLY: &str = "same model and spec; only the settings differ";

/// What changed in what a file was built from, one phrase each: the system embedded under
/// `system_key`, the spec (name and formula), and each leaf of `settings`
/// (`settings build.order: 3 → 4`). A side that lacks a part (a file written before it was
/// recorded) says nothing of it.
pub fn provenance(a: &Value, b: &Value, system_key: &str) -> Vec<String> {
    let mut model = Vec::new();
    let sys = |v: &Value| {
        v.get(system_key)
            .and_then(|s| serde_json::from_value::<SystemDoc>(s.clone()).ok())
    };
    match (sys(a), sys(b)) {
        (Some(sa), Some(sb)) => model.extend(system_changes(&sa, &sb)),
        _ if a.get(system_key) != b.get(system_key) => {
            model.push(format!("`{system_key}` changed"));
        }
        _ => {}
    }
    model.extend(spec_changes(a, b));
    let mut settings = Vec::new();
    if let (Some(sa), Some(sb)) = (a.get("settings"), b.get("settings")) {
        leaf_changes(sa, sb, "settings ", &mut settings);
    }
    let mut out = Vec::new();
    if model.is_empty() && !settings.is_empty() {
        out.push(SETTINGS_ONLY.to_string());
    }
    out.extend(model);
    out.extend(settings);
    out
}

/// The spec's rename and its formula's change: as written when both sides store it (the
/// excerpt that changed), else the normalised formulas whole.
fn spec_changes(a: &Value, b: &Value) -> Vec<String> {
    let text = |v: &Value, k: &str| v.get(k).and_then(Value::as_str).map(str::to_string);
    let mut out = Vec::new();
    let (na, nb) = (text(a, "spec"), text(b, "spec"));
    if let (Some(x), Some(y)) = (&na, &nb) {
        if x != y {
            out.push(format!("spec `{x}` renamed `{y}`"));
        }
    }
    let name = nb.or(na).unwrap_or_else(|| "?".into());
    let (fa, fb) = (text(a, "formula"), text(b, "formula"));
    let (wa, wb) = (text(a, "formula_written"), text(b, "formula_written"));
    match (wa, wb) {
        (Some(x), Some(y)) if x != y => {
            let (ex, ey) = excerpt(&x, &y);
            out.push(format!("spec `{name}`: {ex} → {ey}"));
            if let (Some(p), Some(q)) = (&fa, &fb) {
                if p == q {
                    out.push(format!("spec `{name}`: the same formula once expanded"));
                }
            }
        }
        _ => {
            if let (Some(p), Some(q)) = (&fa, &fb) {
                if p != q {
                    out.push(format!("spec `{name}`: `{p}` → `{q}`"));
                }
            }
        }
    }
    out
}

/// A token of a formula as written: a word (`within_avoid`, `12`, `0.5`) or one other
/// character; its byte range.
fn tokens(s: &str) -> Vec<(usize, usize)> {
    let word = |c: char| c.is_alphanumeric() || c == '_' || c == '.';
    let mut out = Vec::new();
    let mut it = s.char_indices().peekable();
    while let Some((i, c)) = it.next() {
        if c.is_whitespace() {
            continue;
        }
        let mut end = i + c.len_utf8();
        if word(c) {
            while let Some(&(j, d)) = it.peek() {
                if !word(d) {
                    break;
                }
                end = j + d.len_utf8();
                it.next();
            }
        }
        out.push((i, end));
    }
    out
}

/// The parts of two formulas that differ, each widened to the smallest call or bracket that
/// holds the change (`F[0:12] warm` → `F[0:12]`; `within(warm, 12)` whole), or to one token
/// of context; the whole formulas when the change spans them.
pub fn excerpt(old: &str, new: &str) -> (String, String) {
    let (ta, tb) = (tokens(old), tokens(new));
    let tok = |s: &str, t: (usize, usize)| s[t.0..t.1].to_string();
    let p = ta
        .iter()
        .zip(&tb)
        .take_while(|(x, y)| tok(old, **x) == tok(new, **y))
        .count();
    let max_s = ta.len().min(tb.len()) - p;
    let s = ta
        .iter()
        .rev()
        .zip(tb.iter().rev())
        .take(max_s)
        .take_while(|(x, y)| tok(old, **x) == tok(new, **y))
        .count();
    // The innermost bracket open before the change (in the common prefix, so both sides
    // share it), with the word before it when it is a call.
    let mut depth = 0usize;
    let mut open = None;
    for k in (0..p).rev() {
        match tok(old, ta[k]).as_str() {
            ")" | "]" => depth += 1,
            "(" | "[" if depth == 0 => {
                open = Some(k);
                break;
            }
            "(" | "[" => depth -= 1,
            _ => {}
        }
    }
    let side = |text: &str, t: &[(usize, usize)], e: usize| -> String {
        if t.is_empty() {
            return String::new();
        }
        let (from, to) = match open {
            Some(k) => {
                let call = k > 0 && is_word(text, t[k - 1]);
                let from = if call { k - 1 } else { k };
                (from, closing(text, t, k).unwrap_or(t.len() - 1))
            }
            // One token before the change through its last changed token.
            None => (p.saturating_sub(1), e.saturating_sub(1)),
        };
        let to = to.min(t.len() - 1).max(from);
        text[t[from].0..t[to].1].to_string()
    };
    (side(old, &ta, ta.len() - s), side(new, &tb, tb.len() - s))
}

/// The token starts a name (a call's or a proposition's), not a number or a sign.
fn is_word(s: &str, t: (usize, usize)) -> bool {
    s[t.0..t.1]
        .chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// The token that closes the bracket opened at token `k`.
fn closing(s: &str, t: &[(usize, usize)], k: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (j, &tk) in t.iter().enumerate().skip(k) {
        match &s[tk.0..tk.1] {
            "(" | "[" => depth += 1,
            ")" | "]" => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return Some(j);
                }
            }
            _ => {}
        }
    }
    None
}

/// Each leaf of two JSON trees that differs, as `PATH: OLD → NEW`.
fn leaf_changes(a: &Value, b: &Value, path: &str, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(ma), Value::Object(mb)) => {
            let keys: BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
            for k in keys {
                let sep = if path.ends_with(' ') { "" } else { "." };
                let (x, y) = (
                    ma.get(k).unwrap_or(&Value::Null),
                    mb.get(k).unwrap_or(&Value::Null),
                );
                leaf_changes(x, y, &format!("{path}{sep}{k}"), out);
            }
        }
        _ if a != b => out.push(format!("{}: {a} → {b}", path.trim_end())),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_excerpt_is_the_call_that_changed() {
        let e = |a: &str, b: &str| excerpt(a, b);
        assert_eq!(
            e(
                "within_avoid(target, wall, 6)",
                "within_avoid(target, wall, 4)"
            ),
            (
                "within_avoid(target, wall, 6)".into(),
                "within_avoid(target, wall, 4)".into()
            )
        );
        assert_eq!(
            e("G safe & F[0:12] warm", "G safe & F[0:6] warm"),
            ("F[0:12]".into(), "F[0:6]".into())
        );
        assert_eq!(e("a U b", "a U c"), ("U b".into(), "U c".into()));
        assert_eq!(e("F b", "F b & G c"), ("b".into(), "b & G c".into()));
    }

    #[test]
    fn settings_alone_say_so_and_a_renamed_spec_is_a_rename() {
        let a = json!({"spec": "warm", "formula": "F p", "formula_written": "F p",
                       "settings": {"build": {"order": 3}}});
        let mut b = a.clone();
        b["settings"]["build"]["order"] = json!(4);
        assert_eq!(
            provenance(&a, &b, "model"),
            vec![SETTINGS_ONLY, "settings build.order: 3 → 4"]
        );
        let mut c = a.clone();
        c["spec"] = json!("cosy");
        assert_eq!(
            provenance(&a, &c, "model"),
            vec!["spec `warm` renamed `cosy`"]
        );
    }
}
