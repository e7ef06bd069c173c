//! The elements of a matrix row as the language reads them (docs/language.md): inside
//! brackets a parenthesis after a constant starts a new element, as after a number.

use super::eval::FUNCTIONS;
use crate::diagnostics::Span;
use crate::syntax::ast::{Atom, AtomKind, Expr, Factor, MulOp, Term};

/// A row of a matrix with every element `name (…)` of a name that is not a built-in function
/// read as two elements, `name` and `(…)`, as `2 (…)` is: inside brackets names and numbers
/// behave alike (docs/language.md). Outside brackets the same text is a product.
pub(super) fn split_juxtaposed(row: &[Expr]) -> Vec<Expr> {
    let one = |kind: AtomKind, span: Span| Expr {
        terms: vec![(
            false,
            Term {
                factors: vec![(
                    MulOp::Mul,
                    Factor {
                        negs: 0,
                        base: Atom { kind, span },
                        exps: Vec::new(),
                        span,
                    },
                )],
                span,
            },
        )],
        span,
    };
    let mut out = Vec::with_capacity(row.len());
    for e in row {
        let call = match e.terms.as_slice() {
            [(false, t)] => match t.factors.as_slice() {
                [(_, f)] if f.exps.is_empty() => match &f.base.kind {
                    AtomKind::Call(name, args)
                        if args.len() == 1 && !FUNCTIONS.iter().any(|g| g.0 == name.name) =>
                    {
                        Some((f.negs, name, &args[0]))
                    }
                    _ => None,
                },
                _ => None,
            },
            _ => None,
        };
        let Some((negs, name, arg)) = call else {
            out.push(e.clone());
            continue;
        };
        let mut first = one(AtomKind::Name(name.name.clone()), name.span);
        if let Some((_, t)) = first.terms.first_mut() {
            if let Some((_, f)) = t.factors.first_mut() {
                f.negs = negs;
            }
        }
        let paren_span = Span::new(name.span.end, e.span.end);
        out.push(first);
        out.push(one(AtomKind::Paren(Box::new(arg.clone())), paren_span));
    }
    out
}
