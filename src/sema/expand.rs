//! The expander: instantiates patterns and the bounded operators `X[n]`, `F[n:m]`, `G[n:m]`
//! of a parsed [`LtlExpr`] into the core [`Ltl`], checking names, arities, recursion and
//! size. It runs on the specs of a file ([`super::analyze`]) and on standalone formulas
//! ([`super::parse_ltl`]).

use crate::diagnostics::{suggest, Span};
use crate::formula::{BinOp, Ltl, LtlKind, UnOp};
use crate::syntax::ast::{Bound, Ident, LtlArg, LtlExpr, LtlExprKind};
use miette::Diagnostic;
use std::collections::BTreeMap;

/// Deepest expanded formula accepted (after patterns and bounded operators).
pub const MAX_EXPANDED_DEPTH: usize = 400;
/// Largest expanded formula accepted, in nodes.
pub const MAX_EXPANDED_NODES: usize = 20_000;
/// Largest bound of `X[n]`, `F[n:m]`, `G[n:m]`.
pub const MAX_LTL_BOUND: u64 = 100;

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

    /// Expands one formula node under the bindings `env`; `site` is the span of the pattern
    /// call being expanded, which every node inside it reports.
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
            LtlExprKind::Prop(name) => self.prop(name, env, span, op_span),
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
                self.call(name, args, env, site, site.unwrap_or(e.span))
            }
        }
    }

    /// A name: a bound formula or number of the pattern being expanded, a pattern called
    /// without arguments, or a proposition.
    fn prop(
        &mut self,
        name: &str,
        env: &BTreeMap<String, Binding>,
        span: Span,
        op_span: Span,
    ) -> Option<Built> {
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
                    name: name.to_string(),
                    span: op_span,
                });
                return None;
            }
            None => {}
        }
        if let Some(p) = self.patterns.get(name) {
            self.issues.push(LtlIssue::PatternWithoutArgs {
                name: name.to_string(),
                span: op_span,
                help: format!("call it: `{}({})`", name, p.params.join(", ")),
            });
            return None;
        }
        self.mk(LtlKind::Prop(name.to_string()), span, op_span, 1, 1)
    }

    /// A pattern call: its arguments bound to its parameters, its body expanded with them
    /// (`call_span` is what every node of the body reports).
    fn call(
        &mut self,
        name: &Ident,
        args: &[LtlArg],
        env: &BTreeMap<String, Binding>,
        site: Option<Span>,
        call_span: Span,
    ) -> Option<Built> {
        let Some(p) = self.patterns.get(&name.name) else {
            let cands: Vec<&str> = self.patterns.keys().map(|s| s.as_str()).collect();
            let help = match suggest(&name.name, &cands) {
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

/// A problem of a standalone formula: its syntax, or its expansion.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum FormulaError {
    /// The formula does not parse.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Syntax(#[from] crate::syntax::SyntaxError),
    /// The formula parses but does not expand (a bound too large, a reversed range, …).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Ltl(#[from] LtlIssue),
}

/// Parses and expands one standalone LTL formula (Spot's syntax, see
/// [`crate::syntax::parse_ltl_expr`]; no patterns are in scope) into the core [`Ltl`]. Every
/// node carries its byte `span` and `op_span`.
pub fn parse_ltl(src: &str) -> Result<Ltl, Vec<FormulaError>> {
    let expr = crate::syntax::parse_ltl_expr(src).map_err(|errs| {
        errs.into_iter()
            .map(FormulaError::Syntax)
            .collect::<Vec<_>>()
    })?;
    let none = BTreeMap::new();
    let mut ex = Expander::new(&none);
    match ex.expand(&expr) {
        Some(f) if ex.issues.is_empty() => Ok(f),
        _ => Err(ex.issues.into_iter().map(FormulaError::Ltl).collect()),
    }
}
