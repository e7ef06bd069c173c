//! Warnings: things that are valid `.pwa` but most likely not what was meant. They never stop
//! a build; `check`, `compile` and `simulate` print them to stderr after the front end
//! succeeded.
//!
//! Two warnings so far:
//! * a comparison chain whose outer terms mention state variables: `{ x1 >= 3 x2 >= 0 }` is
//!   read as the chain `x1 >= 3·x2 >= 0` (juxtaposition multiplies), and is almost always a
//!   missing comma. The normal chain `lo <= e <= hi` has constant ends;
//! * a disturbance variable that no mode's dynamics mention (neither by name nor through the
//!   vector `w`): it changes nothing, so a forgotten `E w` term is the likely cause.

use crate::diagnostics::Span;
use crate::syntax::ast::{self, AtomKind, Expr, Item, SetAtom, SysItem};

/// A warning of the front end.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum Lint {
    /// A chain with variables in its outer terms.
    #[error("this comparison chain has state variables in its outer terms: is a comma missing?")]
    #[diagnostic(
        code(pwac::sema::suspicious_chain),
        severity(Warning),
        help(
            "a chain `a <= e <= b` means `a <= e` and `e <= b`, and `3 x2` is `3 * x2`, so \
             `x1 >= 3 x2 >= 0` is one chain; write `x1 >= 3, x2 >= 0` for two constraints, or put \
             constants at the ends (`lo <= e <= hi`) to silence this"
        )
    )]
    SuspiciousChain {
        /// The chain.
        #[label("read as one chain")]
        span: Span,
    },
    /// A disturbance variable that no dynamics mention.
    #[error("disturbance `{name}` is declared but no mode's dynamics use it")]
    #[diagnostic(
        code(pwac::sema::unused_disturbance),
        severity(Warning),
        help(
            "add its term to the dynamics (`x1' = … + 0.1 {name};` or `x' = A x + B u + E w + f;`), \
             or remove it; a disturbance that enters no mode is ignored"
        )
    )]
    UnusedDisturbance {
        /// The variable.
        name: String,
        /// Its declaration.
        #[label("never used")]
        span: Span,
    },
}

/// The warnings of a parsed file.
pub fn lint(file: &ast::File) -> Vec<Lint> {
    let mut out = Vec::new();
    for item in &file.items {
        let Item::System(sys) = item else { continue };
        let mut states: Vec<&str> = vec!["x"];
        for it in &sys.items {
            if let SysItem::State(v) = it {
                states.extend(v.vars.iter().map(|d| d.name.name.as_str()));
            }
        }
        let mut sets: Vec<&ast::ConstraintSet> = Vec::new();
        for it in &sys.items {
            match it {
                SysItem::Region(r) => push_sets(&r.set, &mut sets),
                SysItem::Mode(m) => {
                    if let Some(d) = &m.domain {
                        push_sets(d, &mut sets)
                    }
                }
                SysItem::State(v) | SysItem::Input(v) | SysItem::Disturbance(v) => {
                    sets.extend(v.where_clause.as_ref())
                }
                SysItem::Const(_) | SysItem::Switch(_) | SysItem::Sample(_) => {}
            }
        }
        for set in sets {
            for c in &set.constraints {
                let Some((_, _, last)) = c.rest.last() else {
                    continue;
                };
                if c.rest.len() >= 2 && (mentions(&c.first, &states) || mentions(last, &states)) {
                    out.push(Lint::SuspiciousChain { span: c.span });
                }
            }
        }
        unused_disturbances(sys, &mut out);
    }
    out
}

/// The disturbance variables of a system that no dynamics mention (with `w` unused too).
fn unused_disturbances(sys: &ast::SystemDecl, out: &mut Vec<Lint>) {
    let dyns: Vec<&Expr> = sys
        .items
        .iter()
        .filter_map(|it| match it {
            SysItem::Mode(m) => Some(m.stmts.iter().map(|st| &st.value)),
            _ => None,
        })
        .flatten()
        .collect();
    if dyns.iter().any(|e| mentions(e, &["w"])) {
        return;
    }
    for it in &sys.items {
        let SysItem::Disturbance(d) = it else {
            continue;
        };
        for v in &d.vars {
            let name = v.name.name.as_str();
            if !dyns.iter().any(|e| mentions(e, &[name])) {
                out.push(Lint::UnusedDisturbance {
                    name: name.to_string(),
                    span: v.name.span,
                });
            }
        }
    }
}

fn push_sets<'a>(e: &'a ast::SetExpr, sets: &mut Vec<&'a ast::ConstraintSet>) {
    for a in &e.atoms {
        if let SetAtom::Constraints(c) = a {
            sets.push(c);
        }
    }
}

/// Does the expression mention one of `names`?
fn mentions(e: &Expr, names: &[&str]) -> bool {
    e.terms.iter().any(|(_, t)| {
        t.factors.iter().any(|(_, f)| {
            std::iter::once(&f.base)
                .chain(f.exps.iter().map(|(_, a)| a))
                .any(|a| atom_mentions(a, names))
        })
    })
}

fn atom_mentions(a: &ast::Atom, names: &[&str]) -> bool {
    match &a.kind {
        AtomKind::Num(_) => false,
        AtomKind::Name(n) => names.contains(&n.as_str()),
        AtomKind::Call(f, args) => {
            names.contains(&f.name.as_str()) || args.iter().any(|e| mentions(e, names))
        }
        AtomKind::Matrix(rows) => rows.iter().flatten().any(|e| mentions(e, names)),
        AtomKind::Paren(e) => mentions(e, names),
    }
}

/// The warnings of a source text, rendered as plain text (empty when it does not parse: the
/// errors are reported elsewhere).
pub fn render_warnings(name: &str, src: &str) -> String {
    let Ok(file) = crate::syntax::parse_file(src) else {
        return String::new();
    };
    lint(&file)
        .iter()
        .map(|w| crate::diagnostics::render_plain(w, name, src))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(src: &str) -> usize {
        lint(&crate::syntax::parse_file(src).expect("parses")).len()
    }

    #[test]
    fn a_chain_with_variables_at_its_ends_is_warned_about() {
        let head = "system s { state x1 in [0, 5], x2 in [0, 5]; input u in [0, 1];";
        let tail = " mode m on { x1 <= 5 } { x1' = x1; x2' = x2; } }";
        assert_eq!(
            codes(&format!("{head} region r = {{ x1 >= 3 x2 >= 0 }};{tail}")),
            1
        );
        assert_eq!(
            codes(&format!("{head} region r = {{ 0 <= x1 <= 3 x2 }};{tail}")),
            1
        );
        // The normal chain, and two constraints, are not.
        assert_eq!(
            codes(&format!("{head} region r = {{ 0 <= x1 + x2 <= 3 }};{tail}")),
            0
        );
        assert_eq!(
            codes(&format!("{head} region r = {{ x1 >= 3, x2 >= 0 }};{tail}")),
            0
        );
        assert_eq!(
            codes(&format!("{head} region r = {{ x1 >= 3 x2 }};{tail}")),
            0
        );
    }
}
