//! Test-only: a validator for the subset of JSON Schema (draft 2020-12) that `schemas/*.json`
//! use. The `jsonschema` crate's default features pull in a TLS stack with a C build
//! (aws-lc-rs), and even without them it is some thirty crates to build for what fits in a
//! page; this validator knows exactly the keywords below and **rejects any other keyword**,
//! so that a schema cannot use a keyword that would be silently ignored.
//!
//! Keywords: `$schema`, `$id`, `title`, `description` (annotations), `$defs`, `$ref` (local
//! `#/$defs/NAME` only), `type` (one name), `const`, `enum`, `anyOf`, `properties`,
//! `required`, `additionalProperties` (`false` only), `items`, `prefixItems`, `minItems`,
//! `maxItems`, `minimum`, `maximum`, `minLength`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]
#![allow(dead_code)]

use serde_json::Value;

const KNOWN: &[&str] = &[
    "$schema",
    "$id",
    "title",
    "description",
    "$defs",
    "$ref",
    "type",
    "const",
    "enum",
    "anyOf",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "prefixItems",
    "minItems",
    "maxItems",
    "minimum",
    "maximum",
    "minLength",
];

/// Validates `instance` against `root`; returns the violations (empty when valid), each as
/// `PATH: what`.
pub fn validate(root: &Value, instance: &Value) -> Vec<String> {
    let mut errors = Vec::new();
    check(root, root, instance, "$", &mut errors);
    errors
}

fn type_ok(t: &str, v: &Value) -> Option<bool> {
    Some(match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        "integer" => v.is_i64() || v.is_u64() || v.as_f64().is_some_and(|f| f.fract() == 0.0),
        _ => return None,
    })
}

fn check(root: &Value, schema: &Value, v: &Value, path: &str, errors: &mut Vec<String>) {
    let Some(s) = schema.as_object() else {
        errors.push(format!("{path}: the schema is not an object"));
        return;
    };
    for k in s.keys() {
        if !KNOWN.contains(&k.as_str()) {
            errors.push(format!("{path}: unsupported schema keyword `{k}`"));
        }
    }
    if let Some(r) = s.get("$ref") {
        let target = r
            .as_str()
            .and_then(|r| r.strip_prefix("#/$defs/"))
            .and_then(|name| root.get("$defs").and_then(|d| d.get(name)));
        match target {
            Some(t) => check(root, t, v, path, errors),
            None => errors.push(format!("{path}: unresolvable $ref {r}")),
        }
    }
    if let Some(t) = s.get("type") {
        match t.as_str().and_then(|t| type_ok(t, v).map(|ok| (t, ok))) {
            Some((_, true)) => {}
            Some((t, false)) => {
                errors.push(format!("{path}: expected {t}, found {v}"));
                return;
            }
            None => errors.push(format!("{path}: unsupported type {t}")),
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            errors.push(format!("{path}: expected {c}, found {v}"));
        }
    }
    if let Some(Value::Array(options)) = s.get("enum") {
        if !options.contains(v) {
            errors.push(format!("{path}: {v} is not one of {options:?}"));
        }
    }
    if let Some(Value::Array(alts)) = s.get("anyOf") {
        let ok = alts.iter().any(|a| {
            let mut e = Vec::new();
            check(root, a, v, path, &mut e);
            e.is_empty()
        });
        if !ok {
            errors.push(format!("{path}: {v} matches no alternative of anyOf"));
        }
    }
    if let Some(o) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(req)) = s.get("required") {
            for r in req.iter().filter_map(Value::as_str) {
                if !o.contains_key(r) {
                    errors.push(format!("{path}: missing required field `{r}`"));
                }
            }
        }
        for (k, x) in o {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => check(root, ps, x, &format!("{path}.{k}"), errors),
                None => {
                    if s.get("additionalProperties") == Some(&Value::Bool(false)) {
                        errors.push(format!("{path}: unexpected field `{k}`"));
                    }
                }
            }
        }
    }
    if let Some(a) = v.as_array() {
        let prefix = s.get("prefixItems").and_then(Value::as_array);
        let n_prefix = prefix.map_or(0, Vec::len);
        if let Some(p) = prefix {
            for (i, (ps, x)) in p.iter().zip(a).enumerate() {
                check(root, ps, x, &format!("{path}[{i}]"), errors);
            }
        }
        if let Some(items) = s.get("items") {
            for (i, x) in a.iter().enumerate().skip(n_prefix) {
                check(root, items, x, &format!("{path}[{i}]"), errors);
            }
        }
        if let Some(n) = s.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < n {
                errors.push(format!("{path}: {} items, fewer than {n}", a.len()));
            }
        }
        if let Some(n) = s.get("maxItems").and_then(Value::as_u64) {
            if (a.len() as u64) > n {
                errors.push(format!("{path}: {} items, more than {n}", a.len()));
            }
        }
    }
    if let Some(x) = v.as_f64() {
        if let Some(m) = s.get("minimum").and_then(Value::as_f64) {
            if x < m {
                errors.push(format!("{path}: {x} < minimum {m}"));
            }
        }
        if let Some(m) = s.get("maximum").and_then(Value::as_f64) {
            if x > m {
                errors.push(format!("{path}: {x} > maximum {m}"));
            }
        }
    }
    if let (Some(x), Some(m)) = (v.as_str(), s.get("minLength").and_then(Value::as_u64)) {
        if (x.chars().count() as u64) < m {
            errors.push(format!("{path}: string shorter than {m}"));
        }
    }
}

/// Every property of every object schema in `root`, as `POINTER/properties/NAME` (pointers
/// into the schema: `#`, `#/$defs/system`, `#/properties/entries/items`, …).
pub fn all_properties(root: &Value) -> std::collections::BTreeSet<String> {
    let mut out = std::collections::BTreeSet::new();
    props_of(root, "#", &mut out);
    if let Some(defs) = root.get("$defs").and_then(Value::as_object) {
        for (name, d) in defs {
            props_of(d, &format!("#/$defs/{name}"), &mut out);
        }
    }
    out
}

fn props_of(s: &Value, ptr: &str, out: &mut std::collections::BTreeSet<String>) {
    if let Some(p) = s.get("properties").and_then(Value::as_object) {
        for (k, sub) in p {
            let at = format!("{ptr}/properties/{k}");
            out.insert(at.clone());
            props_of(sub, &at, out);
        }
    }
    if let Some(i) = s.get("items") {
        props_of(i, &format!("{ptr}/items"), out);
    }
    for key in ["prefixItems", "anyOf"] {
        if let Some(Value::Array(xs)) = s.get(key) {
            for (i, x) in xs.iter().enumerate() {
                props_of(x, &format!("{ptr}/{key}/{i}"), out);
            }
        }
    }
}

/// Records in `seen` the properties of `root` (named as by [`all_properties`]) that `v` has,
/// following `$ref`, items and the alternatives `v` matches.
pub fn seen_properties(root: &Value, v: &Value, seen: &mut std::collections::BTreeSet<String>) {
    walk(root, root, "#", v, seen);
}

fn walk(
    root: &Value,
    s: &Value,
    ptr: &str,
    v: &Value,
    seen: &mut std::collections::BTreeSet<String>,
) {
    if let Some(name) = s
        .get("$ref")
        .and_then(Value::as_str)
        .and_then(|r| r.strip_prefix("#/$defs/"))
    {
        if let Some(d) = root.get("$defs").and_then(|d| d.get(name)) {
            walk(root, d, &format!("#/$defs/{name}"), v, seen);
        }
    }
    if let Some(Value::Array(alts)) = s.get("anyOf") {
        for (i, a) in alts.iter().enumerate() {
            let mut e = Vec::new();
            check(root, a, v, "$", &mut e);
            if e.is_empty() {
                walk(root, a, &format!("{ptr}/anyOf/{i}"), v, seen);
            }
        }
    }
    if let (Some(o), Some(p)) = (
        v.as_object(),
        s.get("properties").and_then(Value::as_object),
    ) {
        for (k, x) in o {
            if let Some(sub) = p.get(k) {
                let at = format!("{ptr}/properties/{k}");
                seen.insert(at.clone());
                walk(root, sub, &at, x, seen);
            }
        }
    }
    if let Some(a) = v.as_array() {
        let prefix = s.get("prefixItems").and_then(Value::as_array);
        for (i, x) in a.iter().enumerate() {
            match prefix.and_then(|p| p.get(i)) {
                Some(ps) => walk(root, ps, &format!("{ptr}/prefixItems/{i}"), x, seen),
                None => {
                    if let Some(items) = s.get("items") {
                        walk(root, items, &format!("{ptr}/items"), x, seen);
                    }
                }
            }
        }
    }
}
