//! The JSON layout of every emitted document (docs/formats.md, "Layout"): one record per
//! line, so that a file diff counts changed records, not changed numbers.
//!
//! - An object that is not inside a record is written one field per line (the head of a
//!   document, `system`, `split`, the controller's `automaton`).
//! - A non-empty array of objects is written one element per line, each element compact (a
//!   record: a state, a transition, a controller entry, an order of the table, a mode).
//! - Everything else — numbers, strings, arrays of numbers or of arrays — is compact.
//!
//! Object keys come in a fixed order: [`LEADING_KEYS`] first (so that a record starts with
//! what identifies it), then the others sorted. Numbers are written by `serde_json`, exactly
//! as its own printers write them; the output is valid JSON that every parser reads the same
//! way as the pretty-printed form.

use serde_json::{Map, Value};
use std::io::{self, Write};

/// Keys written before all others, in this order; the remaining keys follow sorted.
pub const LEADING_KEYS: &[&str] = &[
    "format", "version", "name", "system", "spec", "id", "from", "to", "state", "q",
];

/// The keys of an object in layout order.
pub fn ordered_keys(m: &Map<String, Value>) -> Vec<&String> {
    let mut keys: Vec<&String> = m.keys().collect();
    let rank = |k: &str| {
        LEADING_KEYS
            .iter()
            .position(|l| *l == k)
            .unwrap_or(LEADING_KEYS.len())
    };
    keys.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    keys
}

/// A value on one line, keys in layout order.
pub fn compact(v: &Value) -> String {
    let mut s = String::new();
    compact_into(&mut s, v);
    s
}

fn compact_into(s: &mut String, v: &Value) {
    match v {
        Value::Object(m) => {
            s.push('{');
            for (i, k) in ordered_keys(m).into_iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                s.push_str(&scalar(&Value::String(k.clone())));
                s.push(':');
                compact_into(s, &m[k]);
            }
            s.push('}');
        }
        Value::Array(a) => {
            s.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                compact_into(s, x);
            }
            s.push(']');
        }
        other => s.push_str(&scalar(other)),
    }
}

/// A scalar as `serde_json` writes it (strings escaped, numbers in its shortest form).
fn scalar(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

/// `true` for a non-empty list of objects: a list of records.
fn is_records(a: &[Value]) -> bool {
    !a.is_empty() && a.iter().all(Value::is_object)
}

/// Writes `v` laid out, starting at the current position of a line indented by `indent`
/// spaces (no trailing newline).
pub fn write_value<W: Write>(w: &mut W, v: &Value, indent: usize) -> io::Result<()> {
    match v {
        Value::Object(m) if !m.is_empty() => {
            let entries: Vec<(&str, &Value)> = ordered_keys(m)
                .into_iter()
                .map(|k| (k.as_str(), &m[k]))
                .collect();
            write_object(w, &entries, indent, None)
        }
        Value::Array(a) if is_records(a) => write_records(w, a.iter().map(compact), indent),
        _ => w.write_all(compact(v).as_bytes()),
    }
}

/// Writes records (already compact) one per line, as an array.
pub fn write_records<W: Write, I: Iterator<Item = String>>(
    w: &mut W,
    records: I,
    indent: usize,
) -> io::Result<()> {
    let pad = " ".repeat(indent + 2);
    let mut first = true;
    for r in records {
        w.write_all(if first { b"[\n" } else { b",\n" })?;
        first = false;
        w.write_all(pad.as_bytes())?;
        w.write_all(r.as_bytes())?;
    }
    if first {
        w.write_all(b"[]")
    } else {
        write!(w, "\n{}]", " ".repeat(indent))
    }
}

/// A streamed array of records for [`write_object`]'s last entry.
pub type Tail<'a> = (&'a str, &'a mut dyn Iterator<Item = String>);

/// Writes an object one entry per line; `tail`, if given, is a last entry whose records are
/// produced as they are written (the transitions of a large abstraction).
pub fn write_object<W: Write>(
    w: &mut W,
    entries: &[(&str, &Value)],
    indent: usize,
    tail: Option<Tail<'_>>,
) -> io::Result<()> {
    let pad = " ".repeat(indent + 2);
    w.write_all(b"{")?;
    let mut first = true;
    for (k, v) in entries {
        w.write_all(if first { b"\n" } else { b",\n" })?;
        first = false;
        write!(w, "{pad}{}: ", scalar(&Value::String(k.to_string())))?;
        write_value(w, v, indent + 2)?;
    }
    if let Some((k, records)) = tail {
        w.write_all(if first { b"\n" } else { b",\n" })?;
        write!(w, "{pad}{}: ", scalar(&Value::String(k.to_string())))?;
        write_records(w, records, indent + 2)?;
    }
    write!(w, "\n{}}}", " ".repeat(indent))
}

/// A whole document laid out, with a trailing newline.
pub fn to_string(v: &Value) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_value(&mut out, v, 0);
    out.push(b'\n');
    String::from_utf8(out).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn records_one_per_line_head_one_field_per_line() {
        let v = json!({
            "version": 1,
            "format": "f",
            "states": [{"volume": 1.5, "name": "a", "A": [[1, 0], [0, 1]]}, {"name": "b"}],
            "system": {"X": {"A": [[1]], "b": [2]}, "modes": [{"name": "m", "f": [0]}]},
            "empty": [],
        });
        let s = to_string(&v);
        let want = r#"{
  "format": "f",
  "version": 1,
  "system": {
    "X": {
      "A": [[1]],
      "b": [2]
    },
    "modes": [
      {"name":"m","f":[0]}
    ]
  },
  "empty": [],
  "states": [
    {"name":"a","A":[[1,0],[0,1]],"volume":1.5},
    {"name":"b"}
  ]
}
"#;
        assert_eq!(s, want);
        // The same document for a parser.
        let back: Value = serde_json::from_str(&s).expect("valid JSON");
        assert_eq!(back, v);
    }

    #[test]
    fn strings_are_escaped() {
        let v = json!({"name": "a\"b\\c\n"});
        let back: Value = serde_json::from_str(&to_string(&v)).expect("valid JSON");
        assert_eq!(back, v);
    }

    #[test]
    fn streamed_tail_comes_last() {
        let head = json!(1);
        let mut recs = vec!["{\"from\":\"a\"}".to_string()].into_iter();
        let mut out = Vec::new();
        write_object(
            &mut out,
            &[("order", &head)],
            0,
            Some(("transitions", &mut recs)),
        )
        .expect("write");
        assert_eq!(
            String::from_utf8(out).expect("utf8"),
            "{\n  \"order\": 1,\n  \"transitions\": [\n    {\"from\":\"a\"}\n  ]\n}"
        );
    }
}
