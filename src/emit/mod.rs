//! Writers of the output formats (docs/formats.md): JSON, DOT and SVG. Everything here is
//! deterministic: same input and options, byte-identical output. The JSON files of
//! `pwac compile` are laid out one record per line by [`layout`].

pub mod abstraction;
pub mod files;
pub mod layout;

use crate::polytope::Polytope;
use serde_json::{json, Value};

/// Decimal places kept for every float written to JSON, so that the output is byte-stable
/// across platforms, thread counts and last-bit differences of the LP solver.
pub const FLOAT_DECIMALS: i32 = 9;

/// A float rounded to [`FLOAT_DECIMALS`] places (and `-0` written as `0`), as a JSON number.
pub fn num(x: f64) -> Value {
    let scale = 10f64.powi(FLOAT_DECIMALS);
    let mut r = (x * scale).round() / scale;
    if r == 0.0 {
        r = 0.0;
    }
    if r.fract() == 0.0 && r.abs() < 1e15 {
        json!(r as i64)
    } else {
        json!(r)
    }
}

/// `{ "A": [[..]..], "b": [..] }` for a polytope.
pub fn polytope_json(p: &Polytope) -> Value {
    let a: Vec<Value> = (0..p.n_rows())
        .map(|i| Value::Array((0..p.dim()).map(|j| num(p.a()[(i, j)])).collect()))
        .collect();
    let b: Vec<Value> = p.b().iter().map(|v| num(*v)).collect();
    json!({ "A": a, "b": b })
}

/// Pretty JSON with a trailing newline (`pwac ltl`'s output on stdout; the files of
/// `pwac compile` use [`layout::to_string`]).
pub fn to_string(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

pub mod automaton;
pub mod controller;
pub mod svg;
