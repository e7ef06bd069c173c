//! Writers of the output formats (docs/formats.md): JSON, DOT and SVG. Everything here is
//! deterministic: same input and options, byte-identical output. The JSON files of
//! `pwac compile` are laid out one record per line by [`layout`].

pub mod abstraction;
pub mod files;
pub mod layout;

use crate::polytope::Polytope;
use serde_json::Value;

pub use crate::document::FLOAT_DECIMALS;
use crate::document::{BoxDoc, InputSetDoc, Num, PolytopeDoc};

/// A float rounded to [`FLOAT_DECIMALS`] places (and `-0` written as `0`), as a JSON number
/// (the writing rule of [`Num`]).
pub fn num(x: f64) -> Value {
    serde_json::to_value(Num(x)).unwrap_or(Value::Null)
}

/// A polytope as its document `{A, b}`.
pub fn polytope_doc(p: &Polytope) -> PolytopeDoc {
    PolytopeDoc {
        a: (0..p.n_rows())
            .map(|i| (0..p.dim()).map(|j| Num(p.a()[(i, j)])).collect())
            .collect(),
        b: p.b().iter().map(|v| Num(*v)).collect(),
    }
}

/// A set of inputs as its document: the box form when every row bounds one coordinate and
/// every coordinate is bounded above and below (always so with one input), else its rows.
pub fn input_set_doc(p: &Polytope) -> InputSetDoc {
    match p.axis_box() {
        Some((lo, hi)) => InputSetDoc::Box(BoxDoc {
            intervals: lo
                .into_iter()
                .zip(hi)
                .map(|(l, h)| [Num(l), Num(h)])
                .collect(),
        }),
        None => InputSetDoc::Rows(polytope_doc(p)),
    }
}

/// `{ "A": [[..]..], "b": [..] }` for a polytope.
pub fn polytope_json(p: &Polytope) -> Value {
    to_value(&polytope_doc(p))
}

/// A document as a JSON value (documents are plain data: serialising cannot fail, and a
/// failure would show as `null` in the file rather than as a panic).
pub fn to_value<T: serde::Serialize>(doc: &T) -> Value {
    serde_json::to_value(doc).unwrap_or(Value::Null)
}

/// A matrix as its rows.
pub fn matrix_doc(m: &nalgebra::DMatrix<f64>) -> crate::document::MatrixDoc {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| Num(m[(i, j)])).collect())
        .collect()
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
pub mod svg_axes;
pub mod svg_forever;
pub mod svg_legend;
