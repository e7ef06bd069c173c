//! The atoms of arithmetic for [`super::Ctx`]: literals, parentheses, the built-in
//! functions and matrix literals.

use super::*;

impl Ctx<'_> {
    pub(super) fn atom(&mut self, a: &Atom) -> Option<Val> {
        match &a.kind {
            AtomKind::Num(v) => self.check(Val::Num(*v), "the literal", a.span),
            AtomKind::Paren(e) => self.eval(e),
            AtomKind::Name(n) => self.name(n, a.span),
            AtomKind::Call(name, args) => {
                // Only the built-in functions are calls: any other known name followed by
                // `(…)` is a product by juxtaposition (`dt (1 + r)`, `A (x - xr)`), as the
                // language reference says.
                let builtin = FUNCTIONS.iter().any(|f| f.0 == name.name);
                if !builtin && self.names.contains_key(&name.name) && args.len() == 1 {
                    let lhs = self.name(&name.name, name.span)?;
                    let rhs = self.eval(&args[0])?;
                    return self.mul(lhs, name.span, rhs, args[0].span);
                }
                let vals: Vec<Option<Val>> = args.iter().map(|e| self.eval(e)).collect();
                let Some(&(_, arity, sig)) = FUNCTIONS.iter().find(|f| f.0 == name.name) else {
                    let cands: Vec<&str> = FUNCTIONS.iter().map(|f| f.0).collect();
                    let help = match crate::sema::suggest(&name.name, &cands) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => format!(
                            "the functions are {}",
                            cands
                                .iter()
                                .map(|c| format!("`{c}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    };
                    let help = if self.names.contains_key(&name.name) {
                        format!(
                            "`{}` is not a function, and `{} (a, b)` is not one factor: multiply \
                             by one parenthesised expression, `{} (a + b)`, or write `{} * a`",
                            name.name, name.name, name.name, name.name
                        )
                    } else {
                        help
                    };
                    self.errors.push(SemaError::UnknownFunction {
                        name: name.name.clone(),
                        span: name.span,
                        help,
                    });
                    return None;
                };
                if vals.len() != arity {
                    self.errors.push(SemaError::FunctionArity {
                        name: name.name.clone(),
                        expected: arity,
                        found: vals.len(),
                        sig,
                        span: a.span,
                    });
                    return None;
                }
                let mut xs = Vec::new();
                for (v, e) in vals.into_iter().zip(args) {
                    match v? {
                        Val::Num(x) => xs.push(x),
                        Val::Aff(_) => {
                            self.errors.push(SemaError::NonAffine {
                                span: e.span,
                                note: format!("`{}` of a variable", name.name),
                                help: format!(
                                    "`{}` is not affine, and the dynamics must be: approximate it \
                                     with modes (split the variable's range into regions, each \
                                     with an affine law such as a tangent or a chord)",
                                    name.name
                                ),
                            });
                            return None;
                        }
                        other => {
                            self.errors.push(SemaError::NotScalar {
                                found: other.describe(),
                                span: e.span,
                                help: format!("`{}` takes numbers", name.name),
                            });
                            return None;
                        }
                    }
                }
                let r = match name.name.as_str() {
                    "sqrt" => xs[0].sqrt(),
                    "abs" => xs[0].abs(),
                    "sin" => xs[0].sin(),
                    "cos" => xs[0].cos(),
                    "exp" => xs[0].exp(),
                    "min" => xs[0].min(xs[1]),
                    _ => xs[0].max(xs[1]),
                };
                self.check(Val::Num(r), "the result", a.span)
            }
            AtomKind::Matrix(rows) => self.matrix(rows, a.span),
        }
    }

    fn matrix(&mut self, rows: &[Vec<Expr>], span: Span) -> Option<Val> {
        if rows.is_empty() || rows.iter().any(|r| r.is_empty()) {
            self.errors.push(SemaError::EmptyMatrix { span });
            return None;
        }
        let rows: Vec<Vec<Expr>> = rows
            .iter()
            .map(|r| crate::sema::elements::split_juxtaposed(r))
            .collect();
        let rows = rows.as_slice();
        let width = rows[0].len();
        for (k, r) in rows.iter().enumerate() {
            if r.len() != width {
                // Both rows' elements as read: a surprise (`[1-k k; 0 1]` reads `1`, `-k`, `k`)
                // may sit in either.
                let label = |row: usize| {
                    move |(i, e): (usize, &Expr)| {
                        miette::LabeledSpan::new_with_span(
                            Some(format!("row {} element {}", row + 1, i + 1)),
                            e.span,
                        )
                    }
                };
                let elements = rows[0]
                    .iter()
                    .enumerate()
                    .map(label(0))
                    .chain(r.iter().enumerate().map(label(k)))
                    .collect();
                self.errors.push(SemaError::RaggedMatrix {
                    first: width,
                    found: r.len(),
                    span: r[0].span.join(r[r.len() - 1].span),
                    elements,
                });
                return None;
            }
        }
        let mut vals = Vec::new();
        for r in rows {
            for e in r {
                vals.push((self.eval(e)?, e.span));
            }
        }
        if vals.iter().all(|(v, _)| matches!(v, Val::Num(_))) {
            let data: Vec<f64> = vals
                .iter()
                .map(|(v, _)| if let Val::Num(x) = v { *x } else { 0.0 })
                .collect();
            return Some(Val::mat(DMatrix::from_row_slice(rows.len(), width, &data)));
        }
        // A column of scalar affine forms stacks into a vector form.
        if width == 1 {
            let mut out = Aff::constant(DVector::zeros(rows.len()), self.n(), self.m(), self.q());
            for (i, (v, s)) in vals.iter().enumerate() {
                let Some(f) = self.to_aff(v).filter(|f| f.rows() == 1) else {
                    self.errors.push(SemaError::NotScalar {
                        found: v.describe(),
                        span: *s,
                        help: "matrix elements are numbers (or, in a column, scalar affine expressions)".into(),
                    });
                    return None;
                };
                out.cx.set_row(i, &f.cx.row(0));
                out.cu.set_row(i, &f.cu.row(0));
                out.cw.set_row(i, &f.cw.row(0));
                out.c[i] = f.c[0];
            }
            return Some(Val::Aff(out));
        }
        let (v, s) = vals
            .iter()
            .find(|(v, _)| !matches!(v, Val::Num(_)))
            .cloned()
            .unwrap_or((Val::Num(0.0), span));
        self.errors.push(SemaError::NotScalar {
            found: v.describe(),
            span: s,
            help: "matrix elements are numbers (or, in a column, scalar affine expressions)".into(),
        });
        None
    }
}
