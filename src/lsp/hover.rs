//! Hovers, in Markdown: what the front end computed for the name under the cursor.
//!
//! - a region: its rows `a·x <= b` after constant evaluation (sema's HIR), whether it is
//!   bounded, and its volume as a share of X (exact, [`crate::polytope::union_volume`], in
//!   up to [`MAX_VOLUME_DIM`] dimensions);
//! - a mode: its domain's rows and its matrices `A`, `B`, `f` (and `E` with a disturbance);
//! - a spec: its class (syntactically co-safe or not, [`crate::ltl::check_formula`]), the
//!   number of states of its minimal DFA ([`crate::synthesis::spec_dfa`]), and the formula
//!   after the patterns and bounded operators are expanded;
//! - a system, variable, constant, pattern or module: its declaration as written.
//!
//! Hovers that need the HIR say so when sema rejected the text.

use super::analysis::Analysis;
use super::index::Sym;
use super::nav;
use crate::polytope::{HalfSpace, Polytope, PolytopeError};
use crate::sema::{HMode, HRegion, HSystem, Row};
use nalgebra::DMatrix;

/// The largest dimension whose volume shares a hover computes (the exact volume of a union
/// grows quickly with the dimension, and a hover must stay fast).
pub const MAX_VOLUME_DIM: usize = 3;

/// The Markdown of a hover on `sym`.
pub fn hover(a: &Analysis, sym: &Sym) -> Option<String> {
    let hir = a.stages.hir.as_ref();
    let sys = |name: &str| hir.and_then(|h| h.systems.iter().find(|s| s.name == name));
    let no_hir = "*(the file has errors that stop name resolution: fix them for details)*";
    let text = match sym {
        Sym::Region(s, r) => match sys(s) {
            Some(hs) => region(hs, hs.regions.iter().find(|x| &x.name == r)?),
            None => format!("region `{r}` of `{s}`\n\n{no_hir}"),
        },
        Sym::Mode(s, m) => match sys(s) {
            Some(hs) => mode(hs, hs.modes.iter().find(|x| &x.name == m)?),
            None => format!("mode `{m}` of `{s}`\n\n{no_hir}"),
        },
        Sym::Spec(name) => match hir.and_then(|h| h.specs.iter().find(|x| &x.name == name)) {
            Some(spec) => spec_hover(spec, sys(&spec.system)),
            None => format!("spec `{name}`\n\n{no_hir}"),
        },
        Sym::StdPattern(m, p) => {
            let (_, span, src) = nav::std_pattern(m, p)?;
            format!(
                "pattern of `std::{m}`\n```pwa\n{}\n```\n{}",
                decl_text(src, span.start),
                doc_comment(src, span.start)
            )
        }
        Sym::Module(m) => {
            let pats = crate::sema::stdlib::patterns(m)?;
            let list: Vec<String> = pats
                .iter()
                .map(|(n, d)| format!("- `{n}({})`", d.params.join(", ")))
                .collect();
            format!("module `std::{m}`\n\n{}", list.join("\n"))
        }
        _ => {
            let def = a.index.as_ref()?.definition(sym)?;
            let what = match sym {
                Sym::System(_) => "system",
                Sym::Var(..) => "variable",
                Sym::Const(..) => "constant",
                Sym::Pattern(_) => "pattern",
                Sym::Param(..) => "pattern parameter",
                _ => "name",
            };
            format!(
                "{what}\n```pwa\n{}\n```",
                decl_text(a.src(), def.span.start)
            )
        }
    };
    Some(text)
}

/// The declaration around byte `at`: from the start of its line to the first `;` or `{` at
/// or after `at`, at most a few lines.
fn decl_text(src: &str, at: usize) -> String {
    let start = src[..at].rfind('\n').map_or(0, |i| i + 1);
    let rest = &src[at..];
    let end = rest
        .find([';', '{'])
        .map_or(rest.len(), |i| i + 1)
        .min(rest.find("\n\n").unwrap_or(rest.len()));
    src[start..at + end].trim().to_string()
}

/// The `//` comment lines right above the line of byte `at`.
fn doc_comment(src: &str, at: usize) -> String {
    let start = src[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut lines: Vec<&str> = src[..start]
        .lines()
        .rev()
        .take_while(|l| l.trim_start().starts_with("//"))
        .map(|l| l.trim_start().trim_start_matches('/').trim())
        .collect();
    lines.reverse();
    lines.join(" ")
}

fn num(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

/// `0.5 x1 - x2 <= 3`
fn row_text(row: &Row, vars: &[String]) -> String {
    let mut lhs = String::new();
    for (c, v) in row.half.a.iter().zip(vars) {
        if *c == 0.0 {
            continue;
        }
        let mag = if c.abs() == 1.0 {
            v.clone()
        } else {
            format!("{} {v}", num(c.abs()))
        };
        match (lhs.is_empty(), *c < 0.0) {
            (true, false) => lhs.push_str(&mag),
            (true, true) => lhs.push_str(&format!("-{mag}")),
            (false, false) => lhs.push_str(&format!(" + {mag}")),
            (false, true) => lhs.push_str(&format!(" - {mag}")),
        }
    }
    if lhs.is_empty() {
        lhs.push('0');
    }
    format!("{lhs} <= {}", num(row.half.b))
}

fn polytope(dim: usize, rows: &[Row]) -> Result<Polytope, PolytopeError> {
    let r: Vec<HalfSpace> = rows.iter().map(|r| r.half.clone()).collect();
    Polytope::from_rows(dim, &r)
}

fn region(sys: &HSystem, r: &HRegion) -> String {
    let n = sys.state_vars.len();
    let mut out = format!("region `{}` of `{}`\n```\n", r.name, sys.name);
    for (i, p) in r.pieces.iter().enumerate() {
        if r.pieces.len() > 1 {
            out.push_str(&format!("piece {}:\n", i + 1));
        }
        for row in &p.rows {
            out.push_str(&format!("  {}\n", row_text(row, &sys.state_vars)));
        }
    }
    out.push_str("```\n");
    let pieces: Result<Vec<Polytope>, PolytopeError> =
        r.pieces.iter().map(|p| polytope(n, &p.rows)).collect();
    let Ok(pieces) = pieces else {
        return out;
    };
    let bounded = pieces
        .iter()
        .all(|p| !matches!(p.bounding_box(), Err(PolytopeError::Unbounded)));
    out.push_str(if bounded {
        "bounded"
    } else {
        "unbounded (only its part in X counts)"
    });
    out.push_str(&format!("; {}\n", share(sys, &pieces)));
    out
}

/// The region's volume in X as a share of X's, or why it is not given.
fn share(sys: &HSystem, pieces: &[Polytope]) -> String {
    let n = sys.state_vars.len();
    if n > MAX_VOLUME_DIM {
        return format!("volume share of X not computed in {n} dimensions");
    }
    let go = || -> Result<f64, PolytopeError> {
        let x = polytope(n, &sys.x_rows)?;
        let inside: Vec<Polytope> = pieces
            .iter()
            .map(|p| p.intersect(&x))
            .collect::<Result<_, _>>()?;
        let vx = x.volume()?;
        Ok(crate::polytope::union_volume(&inside)? / vx)
    };
    match go() {
        Ok(s) if s.is_finite() => format!("{:.4}% of the volume of X", 100.0 * s),
        Ok(_) => "volume share of X undefined".to_string(),
        Err(e) => format!("volume share of X not computed: {e}"),
    }
}

fn matrix(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| num(m[(i, j)]))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    format!("[{}]", rows.join("; "))
}

fn mode(sys: &HSystem, m: &HMode) -> String {
    let mut out = format!("mode `{}` of `{}`\n```\ndomain:\n", m.name, sys.name);
    for row in &m.domain.rows {
        out.push_str(&format!("  {}\n", row_text(row, &sys.state_vars)));
    }
    out.push_str(&format!("A = {}\n", matrix(&m.a)));
    if m.b.ncols() > 0 {
        out.push_str(&format!("B = {}\n", matrix(&m.b)));
    }
    let f = DMatrix::from_column_slice(m.f.len(), 1, m.f.as_slice());
    out.push_str(&format!("f = {}\n", matrix(&f)));
    if m.e.ncols() > 0 {
        out.push_str(&format!("E = {}\n", matrix(&m.e)));
    }
    out.push_str("```\nx+ = A x");
    if m.b.ncols() > 0 {
        out.push_str(" + B u");
    }
    if m.e.ncols() > 0 {
        out.push_str(" + E w");
    }
    out.push_str(" + f\n");
    out
}

fn spec_hover(spec: &crate::sema::HSpec, sys: Option<&HSystem>) -> String {
    use crate::model::SpecBody;
    let mut out = format!("spec `{}` for `{}`\n\n", spec.name, spec.system);
    let props: Vec<String> = sys
        .map(|s| s.regions.iter().map(|r| r.name.clone()).collect())
        .unwrap_or_default();
    match &spec.body {
        SpecBody::Ltl(f) => match crate::ltl::check_formula(f, &props) {
            Ok(()) => out.push_str("class: syntactically co-safe (scLTL)\n\n"),
            Err(e) => out.push_str(&format!("class: not accepted: {e}\n\n")),
        },
        SpecBody::Runs(runs) => out.push_str(&format!(
            "class: region automaton, {} run{}\n\n",
            runs.len(),
            if runs.len() == 1 { "" } else { "s" }
        )),
    }
    match crate::synthesis::spec_dfa(&spec.body, &props) {
        Ok(dfa) => out.push_str(&format!(
            "minimal DFA: {} states, {} edges\n\n",
            dfa.states.len(),
            dfa.transitions.len()
        )),
        Err(e) => out.push_str(&format!("no DFA: {e}\n\n")),
    }
    match &spec.body {
        SpecBody::Ltl(f) => out.push_str(&format!("expanded:\n```\n{f}\n```\n")),
        SpecBody::Runs(runs) => {
            out.push_str("runs:\n```\n");
            for r in runs {
                out.push_str(&format!("{}\n", r.join(" -> ")));
            }
            out.push_str("```\n");
        }
    }
    out
}
