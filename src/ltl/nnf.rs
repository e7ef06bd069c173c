//! Negation normal form, the syntactic co-safety check, and the simplifications applied before
//! the automata are built.
//!
//! Negations are pushed to the propositions with the dualities of LTL on infinite words
//! (`!X a = X !a`, `!F a = G !a`, `!(a U b) = !a R !b`, `!(a W b) = !a M !b`, …); `->` and
//! `<->` are expanded. A formula is syntactically co-safe iff its NNF uses only literals,
//! `& | X F U M`, `true` and `false`. Constants are folded while the NNF is built, so that
//! `G true` or `p W true` are accepted; every remaining `G`, `R` or `W` is reported at the span
//! of the operator the user wrote (which, under a negation, is the dual: the `F` of `!F p`).
//!
//! [`simplify`] then rewrites the NNF with equivalences of LTL on infinite words that make the
//! informative-prefix automaton smaller (`F F a = F a`, `F (a U b) = F b`, `a | a = a`, …).
//! The DFA of good prefixes depends only on the language, so it is unaffected; the NFA is the
//! informative-prefix automaton of the simplified formula.

use super::error::LtlError;
use crate::diagnostics::Span;
use crate::formula::{BinOp, Ltl, LtlKind, UnOp};

/// An operator that makes the formula not co-safe.
#[derive(Debug, Clone)]
struct Offender {
    what: String,
    help: String,
    span: Span,
}

/// The negation normal form of `f`, or the co-safety diagnostic (every offending operator,
/// the first as the main report and the rest as related ones).
#[allow(
    clippy::expect_used,
    reason = "reached only when an offender was recorded"
)]
pub fn to_nnf(f: &Ltl) -> Result<Ltl, LtlError> {
    let mut offs = Vec::new();
    let out = go(f, None, &mut offs);
    // Constant folding may have discarded an offender (`G p | true`): report only the
    // operators that survive in the NNF.
    let mut left = Vec::new();
    surviving(&out, &mut left);
    offs.retain(|o| left.contains(&o.span));
    if offs.is_empty() {
        return Ok(out);
    }
    offs.sort_by_key(|o| (o.span.start, o.span.end));
    offs.dedup_by_key(|o| o.span);
    let mut errs = offs.into_iter().map(|o| LtlError::NotCoSafe {
        what: o.what,
        span: o.span.into(),
        help: o.help,
        others: Vec::new(),
    });
    let mut first = errs.next().expect("at least one offender was recorded");
    if let LtlError::NotCoSafe { others, .. } = &mut first {
        *others = errs.collect();
    }
    Err(first)
}

/// The negation normal form of any formula, `G`, `R` and `W` kept: what the classes beyond
/// co-safe ([`super::fragment`]) are read from.
pub fn to_nnf_any(f: &Ltl) -> Ltl {
    go(f, None, &mut Vec::new())
}

/// The operator spans of the `G`, `R` and `W` nodes of an NNF.
fn surviving(f: &Ltl, out: &mut Vec<Span>) {
    match &f.kind {
        LtlKind::Unary(op, a) => {
            if *op == UnOp::Globally {
                out.push(f.op_span);
            }
            surviving(a, out);
        }
        LtlKind::Binary(op, a, b) => {
            if matches!(op, BinOp::Release | BinOp::WeakUntil) {
                out.push(f.op_span);
            }
            surviving(a, out);
            surviving(b, out);
        }
        _ => {}
    }
}

/// Why a subformula is under a negation (for the help text); `None` when it is not.
type Neg = Option<&'static str>;

fn node(kind: LtlKind, like: &Ltl) -> Ltl {
    Ltl {
        kind,
        span: like.span,
        op_span: like.op_span,
    }
}

fn un(op: UnOp, a: Ltl, like: &Ltl) -> Ltl {
    node(LtlKind::Unary(op, Box::new(a)), like)
}

fn bin(op: BinOp, a: Ltl, b: Ltl, like: &Ltl) -> Ltl {
    node(LtlKind::Binary(op, Box::new(a), Box::new(b)), like)
}

fn is_true(f: &Ltl) -> bool {
    matches!(f.kind, LtlKind::True)
}

fn is_false(f: &Ltl) -> bool {
    matches!(f.kind, LtlKind::False)
}

const HELP_FOREVER: &str = "a co-safe formula must be decided by a finite prefix; in negation \
normal form it may use only literals, `&`, `|`, `X`, `F`, `U`, `M`, `true` and `false`";

fn offend(offs: &mut Vec<Offender>, like: &Ltl, what: String, hint: &str) {
    offs.push(Offender {
        what,
        help: format!("{HELP_FOREVER}; {hint}"),
        span: like.op_span,
    });
}

fn go(f: &Ltl, neg: Neg, offs: &mut Vec<Offender>) -> Ltl {
    let n = neg.is_some();
    match &f.kind {
        LtlKind::True => node(if n { LtlKind::False } else { LtlKind::True }, f),
        LtlKind::False => node(if n { LtlKind::True } else { LtlKind::False }, f),
        LtlKind::Prop(_) => {
            if n {
                un(UnOp::Not, f.clone(), f)
            } else {
                f.clone()
            }
        }
        LtlKind::Unary(UnOp::Not, a) => go(a, if n { None } else { Some("`!`") }, offs),
        LtlKind::Unary(UnOp::Next, a) => {
            let a = go(a, neg, offs);
            if is_true(&a) || is_false(&a) {
                a
            } else {
                un(UnOp::Next, a, f)
            }
        }
        LtlKind::Unary(UnOp::Finally, a) if !n => finally(go(a, None, offs), f),
        LtlKind::Unary(UnOp::Globally, a) if n => finally(go(a, neg, offs), f),
        LtlKind::Unary(UnOp::Finally, a) | LtlKind::Unary(UnOp::Globally, a) => {
            let a = go(a, neg, offs);
            if is_true(&a) || is_false(&a) {
                return a;
            }
            if let Some(why) = neg {
                offend(
                    offs,
                    f,
                    format!("`F` under {why} (it becomes `G`)"),
                    "`!F p` means `G !p`, \"never p\", which no finite prefix can show; \
                     bound it instead, e.g. `!p & X !p`, or make it the left side of an until: \
                     `!p U q`",
                );
            } else {
                offend(
                    offs,
                    f,
                    "`G`".to_string(),
                    "`G p` asks for p forever; bound it instead (`p & X p & X X p`), make it \
                     the left side of an until (`p U q`), or, if you meant \"eventually\", write \
                     `F p` (which is also `!G !p`)",
                );
            }
            un(UnOp::Globally, a, f)
        }
        LtlKind::Binary(op, a, b) => binary(*op, a, b, f, neg, offs),
    }
}

fn finally(a: Ltl, like: &Ltl) -> Ltl {
    if is_true(&a) || is_false(&a) {
        a
    } else {
        un(UnOp::Finally, a, like)
    }
}

fn and(a: Ltl, b: Ltl, like: &Ltl) -> Ltl {
    if is_false(&a) || is_true(&b) {
        a
    } else if is_false(&b) || is_true(&a) {
        b
    } else {
        bin(BinOp::And, a, b, like)
    }
}

fn or(a: Ltl, b: Ltl, like: &Ltl) -> Ltl {
    if is_true(&a) || is_false(&b) {
        a
    } else if is_true(&b) || is_false(&a) {
        b
    } else {
        bin(BinOp::Or, a, b, like)
    }
}

/// `a U b` with constants folded.
fn until(a: Ltl, b: Ltl, like: &Ltl) -> Ltl {
    if is_true(&b) || is_false(&b) || is_false(&a) {
        b
    } else if is_true(&a) {
        finally(b, like)
    } else {
        bin(BinOp::Until, a, b, like)
    }
}

/// `a M b` (= `b U (a & b)`) with constants folded.
fn strong_release(a: Ltl, b: Ltl, like: &Ltl) -> Ltl {
    if is_false(&a) || is_false(&b) {
        node(LtlKind::False, like)
    } else if is_true(&a) {
        b
    } else if is_true(&b) {
        finally(a, like)
    } else {
        bin(BinOp::StrongRelease, a, b, like)
    }
}

fn binary(op: BinOp, a: &Ltl, b: &Ltl, f: &Ltl, neg: Neg, offs: &mut Vec<Offender>) -> Ltl {
    let n = neg.is_some();
    match (op, n) {
        (BinOp::And, false) | (BinOp::Or, true) => and(go(a, neg, offs), go(b, neg, offs), f),
        (BinOp::Or, false) | (BinOp::And, true) => or(go(a, neg, offs), go(b, neg, offs), f),
        (BinOp::Implies, false) => or(
            go(a, Some("the left side of `->`"), offs),
            go(b, None, offs),
            f,
        ),
        (BinOp::Implies, true) => and(go(a, None, offs), go(b, neg, offs), f),
        (BinOp::Equiv, _) => {
            let why = Some("one side of `<->`");
            let (a_pos, a_neg) = (go(a, None, offs), go(a, why, offs));
            let (b_pos, b_neg) = if n {
                (go(b, why, offs), go(b, None, offs))
            } else {
                (go(b, None, offs), go(b, why, offs))
            };
            or(and(a_pos, b_pos, f), and(a_neg, b_neg, f), f)
        }
        (BinOp::Until, false) | (BinOp::Release, true) => {
            until(go(a, neg, offs), go(b, neg, offs), f)
        }
        (BinOp::StrongRelease, false) | (BinOp::WeakUntil, true) => {
            strong_release(go(a, neg, offs), go(b, neg, offs), f)
        }
        (BinOp::Release, false) | (BinOp::Until, true) => {
            // a R b = b & (a | X (a R b)).
            let (x, y) = (go(a, neg, offs), go(b, neg, offs));
            if is_true(&y) || is_false(&y) || is_true(&x) {
                return y;
            }
            match neg {
                Some(why) => offend(
                    offs,
                    f,
                    format!("`U` under {why} (it becomes `R`)"),
                    "`!(a U b)` means `!a R !b`, which may hold forever; state what must \
                     happen instead, e.g. `!b U (a & !b)`",
                ),
                None => offend(
                    offs,
                    f,
                    "`R`".to_string(),
                    "`a R b` allows b to hold forever; the strong release `a M b` requires a \
                     to happen",
                ),
            }
            bin(BinOp::Release, x, y, f)
        }
        (BinOp::WeakUntil, false) | (BinOp::StrongRelease, true) => {
            // a W b = (a U b) | G a.
            let (x, y) = (go(a, neg, offs), go(b, neg, offs));
            if is_true(&y) || is_true(&x) {
                return node(LtlKind::True, f);
            }
            if is_false(&x) {
                return y;
            }
            match neg {
                Some(why) => offend(
                    offs,
                    f,
                    format!("`M` under {why} (it becomes `W`)"),
                    "`!(a M b)` means `!a W !b`, which may hold forever; state what must \
                     happen instead",
                ),
                None => offend(
                    offs,
                    f,
                    "`W`".to_string(),
                    "`a W b` allows a to hold forever; the strong until `a U b` requires b to \
                     happen",
                ),
            }
            bin(BinOp::WeakUntil, x, y, f)
        }
    }
}

/// Structural equality that ignores spans.
pub fn same(a: &Ltl, b: &Ltl) -> bool {
    match (&a.kind, &b.kind) {
        (LtlKind::True, LtlKind::True) | (LtlKind::False, LtlKind::False) => true,
        (LtlKind::Prop(p), LtlKind::Prop(q)) => p == q,
        (LtlKind::Unary(o, x), LtlKind::Unary(p, y)) => o == p && same(x, y),
        (LtlKind::Binary(o, x1, x2), LtlKind::Binary(p, y1, y2)) => {
            o == p && same(x1, y1) && same(x2, y2)
        }
        _ => false,
    }
}

/// Are `a` and `b` complementary literals (`p` and `!p`)?
fn complementary(a: &Ltl, b: &Ltl) -> bool {
    match (&a.kind, &b.kind) {
        (LtlKind::Prop(p), LtlKind::Unary(UnOp::Not, x))
        | (LtlKind::Unary(UnOp::Not, x), LtlKind::Prop(p)) => {
            matches!(&x.kind, LtlKind::Prop(q) if q == p)
        }
        _ => false,
    }
}

/// Simplifies a co-safe NNF with LTL equivalences (bottom-up, one pass).
pub fn simplify(f: &Ltl) -> Ltl {
    match &f.kind {
        LtlKind::True | LtlKind::False | LtlKind::Prop(_) => f.clone(),
        LtlKind::Unary(UnOp::Not, _) => f.clone(),
        LtlKind::Unary(UnOp::Next, a) => {
            let a = simplify(a);
            if is_true(&a) || is_false(&a) {
                a
            } else {
                un(UnOp::Next, a, f)
            }
        }
        LtlKind::Unary(UnOp::Finally, a) => {
            let a = simplify(a);
            match &a.kind {
                // F F a = F a; F (a U b) = F b; F (a M b) = F (a & b).
                LtlKind::Unary(UnOp::Finally, _) => a,
                LtlKind::Binary(BinOp::Until, _, b) => finally((**b).clone(), f),
                LtlKind::Binary(BinOp::StrongRelease, x, y) => {
                    let c = simplify(&and((**x).clone(), (**y).clone(), &a));
                    finally(c, f)
                }
                _ => finally(a, f),
            }
        }
        LtlKind::Unary(UnOp::Globally, a) => un(UnOp::Globally, simplify(a), f),
        LtlKind::Binary(op, a, b) => {
            let (a, b) = (simplify(a), simplify(b));
            match op {
                BinOp::And | BinOp::Or if same(&a, &b) => a,
                BinOp::And if complementary(&a, &b) => node(LtlKind::False, f),
                BinOp::Or if complementary(&a, &b) => node(LtlKind::True, f),
                BinOp::And => and(a, b, f),
                BinOp::Or => or(a, b, f),
                // a U a = a; a U F b = F b.
                BinOp::Until if same(&a, &b) => a,
                BinOp::Until if matches!(b.kind, LtlKind::Unary(UnOp::Finally, _)) => b,
                BinOp::Until => until(a, b, f),
                BinOp::StrongRelease if same(&a, &b) => a,
                BinOp::StrongRelease => strong_release(a, b, f),
                _ => bin(*op, a, b, f),
            }
        }
    }
}
