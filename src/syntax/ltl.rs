//! LTL in the front end: the Pratt builder that turns pest's flat `unit (op unit)*` sequence
//! into a tree with Spot's precedences, and the expander that instantiates patterns and the
//! bounded operators `X[n]`, `F[n:m]`, `G[n:m]` into the core [`Ltl`].
//!
//! Spot's precedences (parsetl.yy), loosest first: `->` and `<->` (one level,
//! right-associative), `|` (left), `&` (left), `U R W M` (right), then the prefix operators
//! `! X F G`, which bind tightest. The builder uses an explicit operator stack, so long chains
//! never recurse; the depth of the resulting tree is checked against [`MAX_LTL_DEPTH`].

use super::ast::{Bound, Ident, LtlArg, LtlExpr, LtlExprKind};
use super::error::SyntaxError;
use super::Rule;
use crate::diagnostics::Span;
use crate::ltl::formula::{BinOp, Ltl, LtlKind, UnOp};
use miette::Diagnostic;
use pest::iterators::Pair;
use std::collections::BTreeMap;

/// Deepest LTL syntax tree accepted (later phases recurse on formulas).
pub const MAX_LTL_DEPTH: usize = 200;
/// Deepest expanded formula accepted (after patterns and bounded operators).
pub const MAX_EXPANDED_DEPTH: usize = 400;
/// Largest expanded formula accepted, in nodes.
pub const MAX_EXPANDED_NODES: usize = 20_000;
/// Largest bound of `X[n]`, `F[n:m]`, `G[n:m]`.
pub const MAX_LTL_BOUND: u64 = 100;

fn span_of(p: &Pair<'_, Rule>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

/// Precedence (higher binds tighter) and right-associativity of a binary operator.
fn prec(op: BinOp) -> (u8, bool) {
    match op {
        BinOp::Implies | BinOp::Equiv => (1, true),
        BinOp::Or => (2, false),
        BinOp::And => (3, false),
        BinOp::Until | BinOp::Release | BinOp::WeakUntil | BinOp::StrongRelease => (4, true),
    }
}

fn binop_of(p: &Pair<'_, Rule>) -> BinOp {
    let inner = p.clone().into_inner().next().map(|q| q.as_rule());
    match inner {
        Some(Rule::op_equiv) => BinOp::Equiv,
        Some(Rule::op_implies) => BinOp::Implies,
        Some(Rule::op_and) => BinOp::And,
        Some(Rule::op_or) => BinOp::Or,
        Some(Rule::op_until) => BinOp::Until,
        Some(Rule::op_release) => BinOp::Release,
        Some(Rule::op_weak_until) => BinOp::WeakUntil,
        _ => BinOp::StrongRelease,
    }
}

fn too_deep(span: Span) -> SyntaxError {
    SyntaxError::FormulaTooDeep {
        span,
        max: MAX_LTL_DEPTH,
    }
}

fn binary(
    op: BinOp,
    op_span: Span,
    l: (LtlExpr, usize),
    r: (LtlExpr, usize),
) -> Result<(LtlExpr, usize), SyntaxError> {
    let depth = 1 + l.1.max(r.1);
    if depth > MAX_LTL_DEPTH {
        return Err(too_deep(op_span));
    }
    let span = l.0.span.join(r.0.span);
    Ok((
        LtlExpr {
            kind: LtlExprKind::Binary(op, Box::new(l.0), Box::new(r.0)),
            span,
            op_span,
        },
        depth,
    ))
}

/// Builds an `ltl` pair into a tree; returns it with its depth.
pub fn build_ltl(pair: Pair<'_, Rule>) -> Result<(LtlExpr, usize), SyntaxError> {
    let mut operands: Vec<(LtlExpr, usize)> = Vec::new();
    let mut ops: Vec<(BinOp, Span)> = Vec::new();
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::ltl_unit => operands.push(build_unit(p)?),
            Rule::ltl_binop => {
                let op = binop_of(&p);
                let (pr, right) = prec(op);
                while let Some(&(top, top_span)) = ops.last() {
                    let (tp, _) = prec(top);
                    if tp > pr || (tp == pr && !right) {
                        ops.pop();
                        reduce(&mut operands, top, top_span)?;
                    } else {
                        break;
                    }
                }
                ops.push((op, span_of(&p)));
            }
            _ => {}
        }
    }
    while let Some((op, sp)) = ops.pop() {
        reduce(&mut operands, op, sp)?;
    }
    operands.pop().ok_or_else(|| too_deep(Span::default()))
}

fn reduce(operands: &mut Vec<(LtlExpr, usize)>, op: BinOp, sp: Span) -> Result<(), SyntaxError> {
    // The grammar alternates units and operators, so two operands are always there.
    let r = operands
        .pop()
        .expect("grammar: operator has a right operand");
    let l = operands
        .pop()
        .expect("grammar: operator has a left operand");
    operands.push(binary(op, sp, l, r)?);
    Ok(())
}

fn parse_bound(p: Pair<'_, Rule>) -> Bound {
    let sp = span_of(&p);
    let inner = p.into_inner().next();
    match inner {
        Some(q) if q.as_rule() == Rule::ident => Bound::Name(Ident {
            name: q.as_str().to_string(),
            span: sp,
        }),
        Some(q) => Bound::Num(q.as_str().parse::<u64>().ok(), sp),
        None => Bound::Num(None, sp),
    }
}

fn build_unit(pair: Pair<'_, Rule>) -> Result<(LtlExpr, usize), SyntaxError> {
    let mut prefixes = Vec::new();
    let mut primary = None;
    for p in pair.into_inner() {
        match p.as_rule() {
            Rule::ltl_prefix => prefixes.push(p),
            Rule::ltl_primary => primary = Some(build_primary(p)?),
            _ => {}
        }
    }
    let (mut e, mut depth) = primary.ok_or_else(|| too_deep(Span::default()))?;
    for p in prefixes.into_iter().rev() {
        let op_span = span_of(&p);
        let Some(q) = p.into_inner().next() else {
            continue;
        };
        let sub = Box::new(e);
        let kind = match q.as_rule() {
            Rule::op_not => LtlExprKind::Unary(UnOp::Not, sub),
            Rule::op_next => LtlExprKind::Unary(UnOp::Next, sub),
            Rule::op_fin => LtlExprKind::Unary(UnOp::Finally, sub),
            Rule::op_glob => LtlExprKind::Unary(UnOp::Globally, sub),
            r => {
                let bounds: Vec<Bound> = q
                    .into_inner()
                    .filter(|x| x.as_rule() == Rule::ltl_bound)
                    .map(parse_bound)
                    .collect();
                let mut it = bounds.into_iter();
                let b0 = it.next().unwrap_or(Bound::Num(None, op_span));
                match r {
                    Rule::op_next_n => LtlExprKind::NextN(b0, sub),
                    Rule::op_fin_range => LtlExprKind::FinRange(
                        b0,
                        it.next().unwrap_or(Bound::Num(None, op_span)),
                        sub,
                    ),
                    _ => LtlExprKind::GlobRange(
                        b0,
                        it.next().unwrap_or(Bound::Num(None, op_span)),
                        sub,
                    ),
                }
            }
        };
        depth += 1;
        if depth > MAX_LTL_DEPTH {
            return Err(too_deep(op_span));
        }
        let span = op_span.join(sub_span(&kind));
        e = LtlExpr {
            kind,
            span,
            op_span,
        };
    }
    Ok((e, depth))
}

fn sub_span(k: &LtlExprKind) -> Span {
    match k {
        LtlExprKind::Unary(_, s)
        | LtlExprKind::NextN(_, s)
        | LtlExprKind::FinRange(_, _, s)
        | LtlExprKind::GlobRange(_, _, s) => s.span,
        _ => Span::default(),
    }
}

fn build_primary(pair: Pair<'_, Rule>) -> Result<(LtlExpr, usize), SyntaxError> {
    let sp = span_of(&pair);
    let Some(p) = pair.into_inner().next() else {
        return Err(too_deep(sp));
    };
    let atom = |kind| {
        Ok((
            LtlExpr {
                kind,
                span: sp,
                op_span: sp,
            },
            1,
        ))
    };
    match p.as_rule() {
        Rule::ltl_paren => {
            let inner = p.into_inner().find(|q| q.as_rule() == Rule::ltl);
            // The parenthesised formula's span includes its parentheses.
            match inner {
                Some(q) => build_ltl(q).map(|(mut e, d)| {
                    e.span = sp;
                    (e, d)
                }),
                None => Err(too_deep(sp)),
            }
        }
        Rule::ltl_true => atom(LtlExprKind::True),
        Rule::ltl_false => atom(LtlExprKind::False),
        Rule::ltl_prop => atom(LtlExprKind::Prop(p.as_str().to_string())),
        _ => {
            // ltl_call
            let mut name = None;
            let mut args = Vec::new();
            let mut depth = 1;
            for q in p.into_inner() {
                match q.as_rule() {
                    Rule::ltl_name => {
                        name = Some(Ident {
                            name: q.as_str().to_string(),
                            span: span_of(&q),
                        })
                    }
                    Rule::ltl_arg => {
                        let asp = span_of(&q);
                        let Some(a) = q.into_inner().next() else {
                            continue;
                        };
                        if a.as_rule() == Rule::ltl_number {
                            args.push(LtlArg::Num(a.as_str().parse::<u64>().ok(), asp));
                        } else {
                            let (e, d) = build_ltl(a)?;
                            depth = depth.max(d + 1);
                            args.push(LtlArg::Formula(e));
                        }
                    }
                    _ => {}
                }
            }
            if depth > MAX_LTL_DEPTH {
                return Err(too_deep(sp));
            }
            let name = name.unwrap_or(Ident {
                name: String::new(),
                span: sp,
            });
            let op_span = name.span;
            Ok((
                LtlExpr {
                    kind: LtlExprKind::Call(name, args),
                    span: sp,
                    op_span,
                },
                depth,
            ))
        }
    }
}

// ------------------------------------------------------------------------------------------
// Expansion
// ------------------------------------------------------------------------------------------

/// A problem found while expanding patterns and bounded operators.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum LtlIssue {
    /// A call of a pattern that is not in scope.
    #[error("unknown pattern `{name}`")]
    #[diagnostic(code(pwac::sema::unknown_pattern))]
    UnknownPattern {
        /// The name.
        name: String,
        /// The call.
        #[label("not a pattern in scope")]
        span: Span,
        /// Advice.
        #[help]
        help: String,
    },
    /// A pattern called with the wrong number of arguments.
    #[error("pattern `{name}` takes {expected} argument(s), {found} given")]
    #[diagnostic(code(pwac::sema::pattern_arity))]
    Arity {
        /// The pattern.
        name: String,
        /// Its parameter count.
        expected: usize,
        /// The argument count.
        found: usize,
        /// The call.
        #[label("called here")]
        span: Span,
        /// Its signature.
        #[help]
        help: String,
    },
    /// A pattern that instantiates itself.
    #[error("pattern `{name}` is recursive")]
    #[diagnostic(
        code(pwac::sema::recursive_pattern),
        help("patterns are macros and cannot call themselves, directly or through others")
    )]
    Recursive {
        /// The pattern.
        name: String,
        /// The call that closes the cycle.
        #[label("instantiates `{name}` again")]
        span: Span,
    },
    /// A pattern's name used as a proposition.
    #[error("pattern `{name}` used without arguments")]
    #[diagnostic(code(pwac::sema::pattern_without_args))]
    PatternWithoutArgs {
        /// The pattern.
        name: String,
        /// The use.
        #[label("a pattern, not a region")]
        span: Span,
        /// Its signature.
        #[help]
        help: String,
    },
    /// A bound that is not a number.
    #[error("the bound `{name}` is not a number")]
    #[diagnostic(
        code(pwac::sema::bound_not_number),
        help("write a literal such as `X[2]`, or pass a number to the pattern parameter")
    )]
    BoundNotNumber {
        /// The bound as written.
        name: String,
        /// The bound.
        #[label("expected a whole number")]
        span: Span,
    },
    /// A number argument where a formula is needed.
    #[error("the parameter `{name}` is a number, not a formula")]
    #[diagnostic(
        code(pwac::sema::number_as_formula),
        help("pass a formula (a region name, or `true`) for this parameter")
    )]
    NumberAsFormula {
        /// The parameter.
        name: String,
        /// Where it is used.
        #[label("used as a formula")]
        span: Span,
    },
    /// A bound above [`MAX_LTL_BOUND`].
    #[error("bound too large (at most {max})")]
    #[diagnostic(
        code(pwac::sema::bound_too_large),
        help("bounded operators unroll into nested `X`; use `F` for unbounded eventualities")
    )]
    BoundTooLarge {
        /// The bound.
        #[label("this bound")]
        span: Span,
        /// The limit.
        max: u64,
    },
    /// `F[n:m]` with `n > m`.
    #[error("reversed range `[{lo}:{hi}]`")]
    #[diagnostic(
        code(pwac::sema::reversed_range),
        help("write the smaller bound first: `[{hi}:{lo}]`")
    )]
    ReversedRange {
        /// The lower bound as written.
        lo: u64,
        /// The upper bound as written.
        hi: u64,
        /// The operator.
        #[label("empty range")]
        span: Span,
    },
    /// The expansion is too big.
    #[error("formula too large after expanding patterns and bounded operators")]
    #[diagnostic(
        code(pwac::sema::formula_too_large),
        help("at most {max_nodes} nodes and depth {max_depth}; use smaller bounds or fewer nested patterns")
    )]
    TooLarge {
        /// Where the limit was hit.
        #[label("expands too far")]
        span: Span,
        /// Node limit.
        max_nodes: usize,
        /// Depth limit.
        max_depth: usize,
    },
}

/// A pattern definition in scope.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternDef {
    /// Its parameters.
    pub params: Vec<String>,
    /// Its body.
    pub body: LtlExpr,
}

/// What a pattern parameter is bound to.
#[derive(Debug, Clone)]
enum Binding {
    Formula(Ltl),
    Number(u64),
}

/// Expands patterns and bounded operators.
pub struct Expander<'a> {
    patterns: &'a BTreeMap<String, PatternDef>,
    nodes: usize,
    stack: Vec<String>,
    /// Problems found, in order.
    pub issues: Vec<LtlIssue>,
}

/// A built formula with its depth and node count.
type Built = (Ltl, usize, usize);

impl<'a> Expander<'a> {
    /// An expander with these patterns in scope.
    pub fn new(patterns: &'a BTreeMap<String, PatternDef>) -> Self {
        Expander {
            patterns,
            nodes: 0,
            stack: Vec::new(),
            issues: Vec::new(),
        }
    }

    /// Expands a formula written in the user's file; `None` if an issue was recorded.
    pub fn expand(&mut self, e: &LtlExpr) -> Option<Ltl> {
        self.nodes = 0;
        let env = BTreeMap::new();
        self.go(e, &env, None).map(|b| b.0)
    }

    fn mk(
        &mut self,
        kind: LtlKind,
        span: Span,
        op_span: Span,
        depth: usize,
        size: usize,
    ) -> Option<Built> {
        if depth > MAX_EXPANDED_DEPTH
            || size > MAX_EXPANDED_NODES
            || self.nodes > MAX_EXPANDED_NODES * 4
        {
            self.issues.push(LtlIssue::TooLarge {
                span: op_span,
                max_nodes: MAX_EXPANDED_NODES,
                max_depth: MAX_EXPANDED_DEPTH,
            });
            return None;
        }
        self.nodes += 1;
        Some((
            Ltl {
                kind,
                span,
                op_span,
            },
            depth,
            size,
        ))
    }

    /// Reads a bound; inside a pattern body (`site` given) spans are the call site's.
    fn bound(
        &mut self,
        b: &Bound,
        env: &BTreeMap<String, Binding>,
        site: Option<Span>,
    ) -> Option<u64> {
        let (v, span) = match b {
            Bound::Num(v, sp) => (*v, site.unwrap_or(*sp)),
            Bound::Name(id) => match env.get(&id.name) {
                Some(Binding::Number(n)) => (Some(*n), site.unwrap_or(id.span)),
                _ => {
                    self.issues.push(LtlIssue::BoundNotNumber {
                        name: id.name.clone(),
                        span: site.unwrap_or(id.span),
                    });
                    return None;
                }
            },
        };
        match v {
            Some(n) if n <= MAX_LTL_BOUND => Some(n),
            _ => {
                self.issues.push(LtlIssue::BoundTooLarge {
                    span,
                    max: MAX_LTL_BOUND,
                });
                None
            }
        }
    }

    fn go(
        &mut self,
        e: &LtlExpr,
        env: &BTreeMap<String, Binding>,
        site: Option<Span>,
    ) -> Option<Built> {
        let span = site.unwrap_or(e.span);
        let op_span = site.unwrap_or(e.op_span);
        match &e.kind {
            LtlExprKind::True => self.mk(LtlKind::True, span, op_span, 1, 1),
            LtlExprKind::False => self.mk(LtlKind::False, span, op_span, 1, 1),
            LtlExprKind::Prop(name) => {
                match env.get(name) {
                    Some(Binding::Formula(f)) => {
                        let size = count(f);
                        let depth = depth_of(f);
                        self.nodes += size;
                        if size > MAX_EXPANDED_NODES || self.nodes > MAX_EXPANDED_NODES * 4 {
                            self.issues.push(LtlIssue::TooLarge {
                                span: op_span,
                                max_nodes: MAX_EXPANDED_NODES,
                                max_depth: MAX_EXPANDED_DEPTH,
                            });
                            return None;
                        }
                        return Some((f.clone(), depth, size));
                    }
                    Some(Binding::Number(_)) => {
                        self.issues.push(LtlIssue::NumberAsFormula {
                            name: name.clone(),
                            span: op_span,
                        });
                        return None;
                    }
                    None => {}
                }
                if let Some(p) = self.patterns.get(name) {
                    self.issues.push(LtlIssue::PatternWithoutArgs {
                        name: name.clone(),
                        span: op_span,
                        help: format!("call it: `{}({})`", name, p.params.join(", ")),
                    });
                    return None;
                }
                self.mk(LtlKind::Prop(name.clone()), span, op_span, 1, 1)
            }
            LtlExprKind::Unary(op, a) => {
                let a = self.go(a, env, site)?;
                self.mk(
                    LtlKind::Unary(*op, Box::new(a.0)),
                    span,
                    op_span,
                    a.1 + 1,
                    a.2 + 1,
                )
            }
            LtlExprKind::Binary(op, a, b) => {
                let a = self.go(a, env, site);
                let b = self.go(b, env, site);
                let (a, b) = (a?, b?);
                self.mk(
                    LtlKind::Binary(*op, Box::new(a.0), Box::new(b.0)),
                    span,
                    op_span,
                    a.1.max(b.1) + 1,
                    a.2 + b.2 + 1,
                )
            }
            LtlExprKind::NextN(n, a) => {
                let n = self.bound(n, env, site);
                let a = self.go(a, env, site)?;
                let n = n?;
                self.nexts(n, a, span, op_span)
            }
            LtlExprKind::FinRange(lo, hi, a) | LtlExprKind::GlobRange(lo, hi, a) => {
                let is_f = matches!(e.kind, LtlExprKind::FinRange(..));
                let lo = self.bound(lo, env, site);
                let hi = self.bound(hi, env, site);
                let a = self.go(a, env, site)?;
                let (lo, hi) = (lo?, hi?);
                if lo > hi {
                    self.issues.push(LtlIssue::ReversedRange {
                        lo,
                        hi,
                        span: op_span,
                    });
                    return None;
                }
                let op = if is_f { BinOp::Or } else { BinOp::And };
                let mut g = a.clone();
                for _ in lo..hi {
                    let x = self.nexts(1, g, span, op_span)?;
                    g = self.mk(
                        LtlKind::Binary(op, Box::new(a.0.clone()), Box::new(x.0)),
                        span,
                        op_span,
                        a.1.max(x.1) + 1,
                        a.2 + x.2 + 1,
                    )?;
                }
                self.nexts(lo, g, span, op_span)
            }
            LtlExprKind::Call(name, args) => {
                let call_span = site.unwrap_or(e.span);
                let Some(p) = self.patterns.get(&name.name) else {
                    let cands: Vec<&str> = self.patterns.keys().map(|s| s.as_str()).collect();
                    let help = match crate::sema::suggest(&name.name, &cands) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "declare it with `pattern NAME(params) = …;` or bring it into scope with `use std::…;`".to_string(),
                    };
                    self.issues.push(LtlIssue::UnknownPattern {
                        name: name.name.clone(),
                        span: site.unwrap_or(name.span),
                        help,
                    });
                    return None;
                };
                if p.params.len() != args.len() {
                    self.issues.push(LtlIssue::Arity {
                        name: name.name.clone(),
                        expected: p.params.len(),
                        found: args.len(),
                        span: call_span,
                        help: format!("`{}({})`", name.name, p.params.join(", ")),
                    });
                    return None;
                }
                if self.stack.contains(&name.name) {
                    self.issues.push(LtlIssue::Recursive {
                        name: name.name.clone(),
                        span: call_span,
                    });
                    return None;
                }
                let mut inner = BTreeMap::new();
                let mut ok = true;
                for (param, arg) in p.params.iter().zip(args) {
                    match arg {
                        LtlArg::Num(Some(n), _) => {
                            inner.insert(param.clone(), Binding::Number(*n));
                        }
                        LtlArg::Num(None, sp) => {
                            self.issues.push(LtlIssue::BoundTooLarge {
                                span: site.unwrap_or(*sp),
                                max: MAX_LTL_BOUND,
                            });
                            ok = false;
                        }
                        LtlArg::Formula(f) => {
                            // A bare parameter name passes the caller's binding through.
                            if let LtlExprKind::Prop(n) = &f.kind {
                                if let Some(Binding::Number(v)) = env.get(n) {
                                    inner.insert(param.clone(), Binding::Number(*v));
                                    continue;
                                }
                            }
                            match self.go(f, env, site) {
                                Some(b) => {
                                    inner.insert(param.clone(), Binding::Formula(b.0));
                                }
                                None => ok = false,
                            }
                        }
                    }
                }
                if !ok {
                    return None;
                }
                self.stack.push(name.name.clone());
                let body = p.body.clone();
                let r = self.go(&body, &inner, Some(call_span));
                self.stack.pop();
                r
            }
        }
    }

    fn nexts(&mut self, n: u64, mut a: Built, span: Span, op_span: Span) -> Option<Built> {
        for _ in 0..n {
            a = self.mk(
                LtlKind::Unary(UnOp::Next, Box::new(a.0)),
                span,
                op_span,
                a.1 + 1,
                a.2 + 1,
            )?;
        }
        Some(a)
    }
}

fn count(f: &Ltl) -> usize {
    match &f.kind {
        LtlKind::Unary(_, a) => 1 + count(a),
        LtlKind::Binary(_, a, b) => 1 + count(a) + count(b),
        _ => 1,
    }
}

fn depth_of(f: &Ltl) -> usize {
    match &f.kind {
        LtlKind::Unary(_, a) => 1 + depth_of(a),
        LtlKind::Binary(_, a, b) => 1 + depth_of(a).max(depth_of(b)),
        _ => 1,
    }
}
