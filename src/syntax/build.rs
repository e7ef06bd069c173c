//! From pest's pairs to the [`ast`](super::ast). The grammar guarantees the shape of every
//! pair, so the builder only reads; the one thing it can reject is an LTL formula nested too
//! deeply (see [`super::ltl`]).

use super::ast::*;
use super::error::SyntaxError;
use super::ltl::build_ltl;
use super::Rule;
use crate::diagnostics::Span;
use pest::iterators::Pair;

fn sp(p: &Pair<'_, Rule>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn ident(p: &Pair<'_, Rule>) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: sp(p),
    }
}

/// Children of a pair, without punctuation and keyword tokens.
fn kids<'i>(p: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
    p.into_inner().filter(|q| {
        !matches!(
            q.as_rule(),
            Rule::semi
                | Rule::comma
                | Rule::lbrace
                | Rule::rbrace
                | Rule::lbracket
                | Rule::rbracket
                | Rule::lparen
                | Rule::rparen
                | Rule::eq
                | Rule::prime
                | Rule::arrow
                | Rule::colon
                | Rule::pathsep
                | Rule::set_union
                | Rule::EOI
        ) && !format!("{:?}", q.as_rule()).starts_with("kw_")
    })
}

/// Builds the whole file.
pub fn build_file(file: Pair<'_, Rule>) -> Result<File, SyntaxError> {
    let mut items = Vec::new();
    for p in kids(file) {
        let span = sp(&p);
        let item = match p.as_rule() {
            Rule::use_decl => {
                let path = kids(p)
                    .next()
                    .map(|q| kids(q).map(|i| ident(&i)).collect())
                    .unwrap_or_default();
                Item::Use(UseDecl { path, span })
            }
            Rule::const_decl => Item::Const(build_const(p)),
            Rule::pattern_decl => {
                let mut it = kids(p);
                let name = it.next().map(|q| ident(&q));
                let mut params = Vec::new();
                let mut body = None;
                for q in it {
                    match q.as_rule() {
                        Rule::ident => params.push(ident(&q)),
                        Rule::ltl => body = Some(build_ltl(q)?.0),
                        _ => {}
                    }
                }
                match (name, body) {
                    (Some(name), Some(body)) => Item::Pattern(PatternDecl {
                        name,
                        params,
                        body,
                        span,
                    }),
                    _ => continue,
                }
            }
            Rule::system => Item::System(build_system(p)),
            Rule::spec_decl => {
                let mut it = kids(p);
                let (Some(name), Some(system), Some(body)) = (it.next(), it.next(), it.next())
                else {
                    continue;
                };
                let body = build_spec_body(body)?;
                Item::Spec(SpecDecl {
                    name: ident(&name),
                    system: ident(&system),
                    body,
                    span,
                })
            }
            Rule::abstraction_decl | Rule::controller_decl => {
                let is_abs = p.as_rule() == Rule::abstraction_decl;
                let kw_span = p
                    .clone()
                    .into_inner()
                    .next()
                    .map(|q| sp(&q))
                    .unwrap_or(span);
                let mut it = kids(p);
                let Some(system) = it.next() else { continue };
                let settings = it.map(build_setting).collect();
                let d = SettingsDecl {
                    system: ident(&system),
                    settings,
                    kw_span,
                    span,
                };
                if is_abs {
                    Item::Abstraction(d)
                } else {
                    Item::Controller(d)
                }
            }
            _ => continue,
        };
        items.push(item);
    }
    Ok(File { items })
}

fn build_const(p: Pair<'_, Rule>) -> ConstDecl {
    let span = sp(&p);
    let mut it = kids(p);
    let name = it.next().map(|q| ident(&q)).unwrap_or(Ident {
        name: String::new(),
        span,
    });
    let value = it
        .next()
        .map(build_expr)
        .unwrap_or_else(|| empty_expr(span));
    ConstDecl { name, value, span }
}

fn empty_expr(span: Span) -> Expr {
    Expr {
        terms: Vec::new(),
        span,
    }
}

fn build_system(p: Pair<'_, Rule>) -> SystemDecl {
    let span = sp(&p);
    let mut it = kids(p);
    let name = it.next().map(|q| ident(&q)).unwrap_or(Ident {
        name: String::new(),
        span,
    });
    let mut items = Vec::new();
    for q in it {
        let qspan = sp(&q);
        match q.as_rule() {
            Rule::state_decl | Rule::input_decl | Rule::disturbance_decl => {
                let rule = q.as_rule();
                let kw_span = q
                    .clone()
                    .into_inner()
                    .next()
                    .map(|k| sp(&k))
                    .unwrap_or(qspan);
                let mut vars = Vec::new();
                let mut where_clause = None;
                for r in kids(q) {
                    match r.as_rule() {
                        Rule::var_decl => {
                            let mut vi = kids(r);
                            let Some(n) = vi.next() else { continue };
                            let bounds = vi.next().map(|iv| {
                                let ivspan = sp(&iv);
                                let mut ei = kids(iv);
                                let lo = ei
                                    .next()
                                    .map(build_expr)
                                    .unwrap_or_else(|| empty_expr(ivspan));
                                let hi = ei
                                    .next()
                                    .map(build_expr)
                                    .unwrap_or_else(|| empty_expr(ivspan));
                                Interval {
                                    lo,
                                    hi,
                                    span: ivspan,
                                }
                            });
                            vars.push(VarDecl {
                                name: ident(&n),
                                bounds,
                            });
                        }
                        Rule::where_clause => {
                            where_clause = kids(r).next().map(build_constraint_set);
                        }
                        _ => {}
                    }
                }
                let d = VarsDecl {
                    kw_span,
                    vars,
                    where_clause,
                    span: qspan,
                };
                items.push(match rule {
                    Rule::state_decl => SysItem::State(d),
                    Rule::input_decl => SysItem::Input(d),
                    _ => SysItem::Disturbance(d),
                });
            }
            Rule::const_decl => items.push(SysItem::Const(build_const(q))),
            Rule::region_decl => {
                let mut ri = kids(q);
                let (Some(n), Some(s)) = (ri.next(), ri.next()) else {
                    continue;
                };
                items.push(SysItem::Region(RegionDecl {
                    name: ident(&n),
                    set: build_set(s),
                    span: qspan,
                }));
            }
            Rule::mode_decl => items.push(SysItem::Mode(build_mode(q))),
            Rule::switch_decl => {
                let mut si = kids(q).filter(|r| r.as_rule() == Rule::ident);
                let Some(n) = si.next() else { continue };
                items.push(SysItem::Switch(SwitchDecl {
                    name: ident(&n),
                    values: si.map(|v| ident(&v)).collect(),
                    span: qspan,
                }));
            }
            Rule::sample_decl => items.push(SysItem::Sample(build_const(q))),
            _ => {}
        }
    }
    SystemDecl { name, items, span }
}

fn build_mode(q: Pair<'_, Rule>) -> ModeDecl {
    let qspan = sp(&q);
    let mut name = Ident {
        name: String::new(),
        span: qspan,
    };
    let (mut domain, mut when, mut stmts) = (None, None, Vec::new());
    for r in kids(q.clone()) {
        match r.as_rule() {
            Rule::ident => name = ident(&r),
            Rule::set_expr => domain = Some(build_set(r)),
            Rule::mode_when => {
                let wspan = sp(&r);
                let mut wi = kids(r).filter(|k| k.as_rule() == Rule::ident);
                if let (Some(i), Some(v)) = (wi.next(), wi.next()) {
                    when = Some(When {
                        input: ident(&i),
                        value: ident(&v),
                        span: wspan,
                    });
                }
            }
            Rule::dyn_stmt => stmts.push(build_dyn_stmt(r)),
            _ => {}
        }
    }
    // The body runs from the `{` after the domain to the end.
    let lb = q
        .clone()
        .into_inner()
        .find(|r| r.as_rule() == Rule::lbrace)
        .map(|r| r.as_span().start())
        .unwrap_or(qspan.start);
    ModeDecl {
        name,
        domain,
        when,
        stmts,
        body_span: Span::new(lb, qspan.end),
        span: qspan,
    }
}

fn build_dyn_stmt(r: Pair<'_, Rule>) -> DynStmt {
    let rspan = sp(&r);
    let mut di = kids(r);
    let (target, derivative) = match di.next() {
        Some(t) if t.as_rule() == Rule::deriv => {
            let inner = kids(t.clone()).next().map_or(
                Ident {
                    name: String::new(),
                    span: sp(&t),
                },
                |i| ident(&i),
            );
            (inner, true)
        }
        Some(t) => (ident(&t), false),
        None => (
            Ident {
                name: String::new(),
                span: rspan,
            },
            false,
        ),
    };
    let value = di
        .next()
        .map(build_expr)
        .unwrap_or_else(|| empty_expr(rspan));
    DynStmt {
        target,
        derivative,
        value,
        span: rspan,
    }
}

fn build_set(p: Pair<'_, Rule>) -> SetExpr {
    let span = sp(&p);
    let atoms = kids(p)
        .filter_map(|a| {
            let inner = kids(a).next()?;
            Some(match inner.as_rule() {
                Rule::constraint_set => SetAtom::Constraints(build_constraint_set(inner)),
                _ => SetAtom::Name(ident(&inner)),
            })
        })
        .collect();
    SetExpr { atoms, span }
}

fn build_constraint_set(p: Pair<'_, Rule>) -> ConstraintSet {
    let span = sp(&p);
    let constraints = kids(p)
        .filter(|c| c.as_rule() == Rule::constraint)
        .map(|c| {
            let cspan = sp(&c);
            let mut it = kids(c);
            let first = it
                .next()
                .map(build_expr)
                .unwrap_or_else(|| empty_expr(cspan));
            let mut rest = Vec::new();
            while let (Some(op), Some(e)) = (it.next(), it.next()) {
                let cmp = match op.as_str() {
                    "<=" => Cmp::Le,
                    ">=" => Cmp::Ge,
                    "<" => Cmp::Lt,
                    ">" => Cmp::Gt,
                    _ => Cmp::Eq,
                };
                rest.push((cmp, sp(&op), build_expr(e)));
            }
            Constraint {
                first,
                rest,
                span: cspan,
            }
        })
        .collect();
    ConstraintSet { constraints, span }
}

/// Builds an `expr` pair.
pub fn build_expr(p: Pair<'_, Rule>) -> Expr {
    let span = sp(&p);
    let mut terms = Vec::new();
    let mut minus = false;
    for q in kids(p) {
        match q.as_rule() {
            Rule::add_op => minus = q.as_str() == "-",
            Rule::term => {
                terms.push((minus, build_term(q)));
                minus = false;
            }
            _ => {}
        }
    }
    Expr { terms, span }
}

fn build_term(p: Pair<'_, Rule>) -> Term {
    let span = sp(&p);
    let mut factors = Vec::new();
    let mut op = MulOp::Mul;
    for q in kids(p) {
        match q.as_rule() {
            Rule::mul_op => {
                op = if q.as_str() == "/" {
                    MulOp::Div
                } else {
                    MulOp::Mul
                }
            }
            Rule::factor => {
                factors.push((op, build_factor(q)));
                op = MulOp::Mul;
            }
            Rule::power => {
                // A juxtaposed factor: no sign.
                factors.push((op, build_power(q, 0, None)));
                op = MulOp::Mul;
            }
            _ => {}
        }
    }
    Term { factors, span }
}

fn build_factor(p: Pair<'_, Rule>) -> Factor {
    let span = sp(&p);
    let mut negs = 0;
    let mut out = None;
    for q in kids(p) {
        match q.as_rule() {
            Rule::neg => negs += 1,
            Rule::power => out = Some(build_power(q, negs, Some(span))),
            _ => {}
        }
    }
    out.unwrap_or(Factor {
        negs,
        base: Atom {
            kind: AtomKind::Num(0.0),
            span,
        },
        exps: Vec::new(),
        span,
    })
}

fn build_power(p: Pair<'_, Rule>, negs: usize, outer: Option<Span>) -> Factor {
    let span = outer.unwrap_or_else(|| sp(&p));
    let mut base = None;
    let mut exps = Vec::new();
    let mut pending_negs = 0;
    for q in kids(p) {
        match q.as_rule() {
            Rule::neg => pending_negs += 1,
            Rule::atom => {
                let a = build_atom(q);
                if base.is_none() {
                    base = Some(a);
                } else {
                    exps.push((pending_negs, a));
                }
                pending_negs = 0;
            }
            _ => {}
        }
    }
    Factor {
        negs,
        base: base.unwrap_or(Atom {
            kind: AtomKind::Num(0.0),
            span,
        }),
        exps,
        span,
    }
}

fn build_atom(p: Pair<'_, Rule>) -> Atom {
    let span = sp(&p);
    let Some(q) = kids(p).next() else {
        return Atom {
            kind: AtomKind::Num(0.0),
            span,
        };
    };
    let kind = match q.as_rule() {
        // The grammar only admits valid literals; overflow gives infinity, reported by sema.
        Rule::number => AtomKind::Num(q.as_str().parse::<f64>().unwrap_or(f64::INFINITY)),
        Rule::ident => AtomKind::Name(q.as_str().to_string()),
        Rule::paren => match kids(q).next() {
            Some(e) => AtomKind::Paren(Box::new(build_expr(e))),
            None => AtomKind::Num(0.0),
        },
        Rule::call => {
            let mut it = kids(q);
            let name = it.next().map(|n| ident(&n)).unwrap_or(Ident {
                name: String::new(),
                span,
            });
            AtomKind::Call(name, it.map(build_expr).collect())
        }
        Rule::matrix => {
            let rows = kids(q)
                .filter(|r| r.as_rule() == Rule::mrow)
                .map(|r| {
                    kids(r)
                        .filter(|e| e.as_rule() == Rule::melem)
                        .map(build_melem)
                        .collect()
                })
                .collect();
            AtomKind::Matrix(rows)
        }
        _ => AtomKind::Num(0.0),
    };
    Atom { kind, span }
}

/// A matrix element is a signed product; it becomes a one-term expression.
fn build_melem(p: Pair<'_, Rule>) -> Expr {
    let span = sp(&p);
    let mut factors = Vec::new();
    let mut negs = 0;
    let mut op = MulOp::Mul;
    for q in kids(p) {
        match q.as_rule() {
            Rule::neg => negs += 1,
            Rule::mul_op => {
                op = if q.as_str() == "/" {
                    MulOp::Div
                } else {
                    MulOp::Mul
                }
            }
            Rule::power => {
                let s = sp(&q);
                let mut f = build_power(q, negs, None);
                f.span = s;
                factors.push((op, f));
                negs = 0;
                op = MulOp::Mul;
            }
            _ => {}
        }
    }
    Expr {
        terms: vec![(false, Term { factors, span })],
        span,
    }
}

fn build_spec_body(p: Pair<'_, Rule>) -> Result<SpecBodyAst, SyntaxError> {
    let span = sp(&p);
    let Some(q) = kids(p).next() else {
        return Ok(SpecBodyAst::Runs(Vec::new(), span));
    };
    if q.as_rule() == Rule::ltl {
        return Ok(SpecBodyAst::Ltl(build_ltl(q)?.0));
    }
    let rspan = sp(&q);
    let runs = kids(q)
        .filter(|r| r.as_rule() == Rule::run)
        .map(|r| kids(r).map(|i| ident(&i)).collect())
        .collect();
    Ok(SpecBodyAst::Runs(runs, rspan))
}

fn build_setting(p: Pair<'_, Rule>) -> Setting {
    let span = sp(&p);
    let mut it = kids(p);
    let name = it.next().map(|n| ident(&n)).unwrap_or(Ident {
        name: String::new(),
        span,
    });
    let args = it
        .filter_map(|a| {
            let aspan = sp(&a);
            let inner = kids(a).next()?;
            Some(match inner.as_rule() {
                Rule::setting_num => {
                    let negs = kids(inner.clone())
                        .filter(|x| x.as_rule() == Rule::neg)
                        .count();
                    let v = kids(inner)
                        .find(|x| x.as_rule() == Rule::number)
                        .and_then(|n| n.as_str().parse::<f64>().ok())
                        .unwrap_or(f64::INFINITY);
                    SettingArg::Num(if negs % 2 == 1 { -v } else { v }, aspan)
                }
                Rule::ident => SettingArg::Word(ident(&inner)),
                Rule::paren => match kids(inner).next() {
                    Some(e) => SettingArg::Expr(build_expr(e)),
                    None => SettingArg::Num(0.0, aspan),
                },
                _ => {
                    let mut ci = kids(inner);
                    let cname = ci.next().map(|n| ident(&n)).unwrap_or(Ident {
                        name: String::new(),
                        span: aspan,
                    });
                    let kvs = ci
                        .filter_map(|kv| {
                            let mut ki = kids(kv);
                            let k = ki.next()?;
                            let v = ki.next()?;
                            Some((ident(&k), build_expr(v)))
                        })
                        .collect();
                    SettingArg::Call(cname, kvs, aspan)
                }
            })
        })
        .collect();
    Setting { name, args, span }
}
