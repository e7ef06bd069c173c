//! Evaluation of arithmetic: constants (numbers and matrices) and affine forms
//! `Cx x + Cu u + Cw w + c` with one row per component. Everything the language computes is one of
//! these; a product of two non-constant forms is the non-affine error.

use super::error::SemaError;
use crate::diagnostics::Span;
use crate::syntax::ast::{Atom, AtomKind, Expr, Factor, MulOp, Term};
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

mod atoms;

/// An affine form with `rows` components: `cx x + cu u + cw w + c`.
#[derive(Debug, Clone, PartialEq)]
pub struct Aff {
    /// Coefficients of the state, `rows × n`.
    pub cx: DMatrix<f64>,
    /// Coefficients of the input, `rows × m`.
    pub cu: DMatrix<f64>,
    /// Coefficients of the disturbance, `rows × q`.
    pub cw: DMatrix<f64>,
    /// The constant part.
    pub c: DVector<f64>,
}

impl Aff {
    fn rows(&self) -> usize {
        self.c.len()
    }
    /// The coefficients of the variables of `space`.
    fn coeffs(&self, space: Space) -> &DMatrix<f64> {
        match space {
            Space::State => &self.cx,
            Space::Input => &self.cu,
            Space::Disturbance => &self.cw,
        }
    }
    fn coeffs_mut(&mut self, space: Space) -> &mut DMatrix<f64> {
        match space {
            Space::State => &mut self.cx,
            Space::Input => &mut self.cu,
            Space::Disturbance => &mut self.cw,
        }
    }
    fn constant(c: DVector<f64>, n: usize, m: usize, q: usize) -> Aff {
        Aff {
            cx: DMatrix::zeros(c.len(), n),
            cu: DMatrix::zeros(c.len(), m),
            cw: DMatrix::zeros(c.len(), q),
            c,
        }
    }
    fn scale(mut self, k: f64) -> Aff {
        self.cx *= k;
        self.cu *= k;
        self.cw *= k;
        self.c *= k;
        self
    }
    fn is_constant(&self) -> bool {
        self.cx
            .iter()
            .chain(self.cu.iter())
            .chain(self.cw.iter())
            .all(|v| *v == 0.0)
    }
    fn finite(&self) -> bool {
        self.cx
            .iter()
            .chain(self.cu.iter())
            .chain(self.cw.iter())
            .chain(self.c.iter())
            .all(|v| v.is_finite())
    }
}

/// A value: a number, a constant matrix, or an affine form.
#[derive(Debug, Clone, PartialEq)]
pub enum Val {
    /// A scalar.
    Num(f64),
    /// A constant matrix (never 1×1: those are numbers).
    Mat(DMatrix<f64>),
    /// An affine form.
    Aff(Aff),
}

impl Val {
    /// The shape in words, for diagnostics.
    pub fn describe(&self) -> String {
        match self {
            Val::Num(_) => "a number".into(),
            Val::Mat(m) if m.ncols() == 1 => format!("a {}-vector", m.nrows()),
            Val::Mat(m) => format!("a {}×{} matrix", m.nrows(), m.ncols()),
            Val::Aff(a) if a.rows() == 1 => "an affine expression".into(),
            Val::Aff(a) => format!("an affine {}-vector", a.rows()),
        }
    }
    fn mat(m: DMatrix<f64>) -> Val {
        if m.nrows() == 1 && m.ncols() == 1 {
            Val::Num(m[(0, 0)])
        } else {
            Val::Mat(m)
        }
    }
    fn finite(&self) -> bool {
        match self {
            Val::Num(v) => v.is_finite(),
            Val::Mat(m) => m.iter().all(|v| v.is_finite()),
            Val::Aff(a) => a.finite(),
        }
    }
}

/// What a name stands for in an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum NameRef {
    /// A constant with its value.
    Const(Val),
    /// State variable `i`.
    State(usize),
    /// Input variable `i`.
    Input(usize),
    /// Disturbance variable `i`.
    Disturbance(usize),
    /// Something that is not a value (region, mode, system, …).
    Other(&'static str),
    /// A constant whose value could not be computed: that error is reported, and its uses
    /// report nothing more (a false "unknown name" would follow otherwise).
    Failed,
}

impl NameRef {
    /// What the name is, in words, for diagnostics ("constant", "state variable", "region", …).
    pub fn kind(&self) -> &'static str {
        match self {
            NameRef::Const(_) => "constant",
            NameRef::State(_) => "state variable",
            NameRef::Input(_) => "input",
            NameRef::Disturbance(_) => "disturbance",
            NameRef::Other(k) => k,
            NameRef::Failed => "constant",
        }
    }
}

/// The space a constraint is written over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Space {
    /// The state (X, regions, domains).
    State,
    /// The input (U).
    Input,
    /// The disturbance (W).
    Disturbance,
}

/// Where an expression is evaluated, and what it may mention.
pub struct Ctx<'a> {
    /// Names in scope.
    pub names: &'a BTreeMap<String, NameRef>,
    /// State variable names (for `x` and for messages).
    pub state: &'a [String],
    /// Input variable names.
    pub input: &'a [String],
    /// Disturbance variable names.
    pub dist: &'a [String],
    /// May mention state variables.
    pub allow_state: bool,
    /// May mention input variables.
    pub allow_input: bool,
    /// May mention disturbance variables.
    pub allow_dist: bool,
    /// May use the vectors `x`, `u` and `w`.
    pub allow_vectors: bool,
    /// What is being evaluated, in words ("a bound", "a region", …).
    pub what: &'static str,
    /// Errors found.
    pub errors: &'a mut Vec<SemaError>,
}

/// Built-in functions: name, arity, signature.
pub(super) const FUNCTIONS: [(&str, usize, &str); 7] = [
    ("sqrt", 1, "x"),
    ("abs", 1, "x"),
    ("sin", 1, "x"),
    ("cos", 1, "x"),
    ("exp", 1, "x"),
    ("min", 2, "a, b"),
    ("max", 2, "a, b"),
];

impl<'a> Ctx<'a> {
    /// A context for a constant: names only, no variable and no vector may appear.
    pub fn constant(
        names: &'a BTreeMap<String, NameRef>,
        what: &'static str,
        errors: &'a mut Vec<SemaError>,
    ) -> Ctx<'a> {
        Ctx {
            names,
            state: &[],
            input: &[],
            dist: &[],
            allow_state: false,
            allow_input: false,
            allow_dist: false,
            allow_vectors: false,
            what,
            errors,
        }
    }
}

impl Ctx<'_> {
    fn n(&self) -> usize {
        self.state.len()
    }
    fn m(&self) -> usize {
        self.input.len()
    }
    fn q(&self) -> usize {
        self.dist.len()
    }

    fn check(&mut self, v: Val, what: &'static str, span: Span) -> Option<Val> {
        if v.finite() {
            Some(v)
        } else {
            self.errors.push(SemaError::NonFinite { what, span });
            None
        }
    }

    /// Evaluates an expression; `None` after recording an error.
    pub fn eval(&mut self, e: &Expr) -> Option<Val> {
        let mut acc: Option<(Val, Span)> = None;
        let mut failed = false;
        for (minus, t) in &e.terms {
            let Some(mut v) = self.term(t) else {
                failed = true;
                continue;
            };
            if *minus {
                v = self.neg(v);
            }
            acc = match acc {
                None => Some((v, t.span)),
                Some((a, sa)) => match self.add(a, sa, v, t.span) {
                    Some(r) => Some((r, sa.join(t.span))),
                    None => {
                        failed = true;
                        None
                    }
                },
            };
            if failed {
                return None;
            }
        }
        if failed {
            return None;
        }
        let (v, _) = acc?;
        self.check(v, "the result", e.span)
    }

    fn neg(&mut self, v: Val) -> Val {
        match v {
            Val::Num(x) => Val::Num(-x),
            Val::Mat(m) => Val::Mat(-m),
            Val::Aff(a) => Val::Aff(a.scale(-1.0)),
        }
    }

    fn to_aff(&self, v: &Val) -> Option<Aff> {
        match v {
            Val::Num(x) => Some(Aff::constant(
                DVector::from_element(1, *x),
                self.n(),
                self.m(),
                self.q(),
            )),
            Val::Mat(m) if m.ncols() == 1 => Some(Aff::constant(
                m.column(0).into_owned(),
                self.n(),
                self.m(),
                self.q(),
            )),
            Val::Mat(_) => None,
            Val::Aff(a) => Some(a.clone()),
        }
    }

    fn add(&mut self, a: Val, sa: Span, b: Val, sb: Span) -> Option<Val> {
        let mismatch = |me: &mut Self, a: &Val, b: &Val, help: String| {
            me.errors.push(SemaError::ShapeMismatch {
                left: a.describe(),
                right: b.describe(),
                span: sa,
                other: sb,
                help,
            });
            None
        };
        match (&a, &b) {
            (Val::Num(x), Val::Num(y)) => Some(Val::Num(x + y)),
            (Val::Mat(x), Val::Mat(y)) if x.shape() == y.shape() => Some(Val::Mat(x + y)),
            (Val::Aff(_), _) | (_, Val::Aff(_)) => {
                let (x, y) = (self.to_aff(&a), self.to_aff(&b));
                match (x, y) {
                    (Some(x), Some(y)) if x.rows() == y.rows() => Some(Val::Aff(Aff {
                        cx: x.cx + y.cx,
                        cu: x.cu + y.cu,
                        cw: x.cw + y.cw,
                        c: x.c + y.c,
                    })),
                    _ => mismatch(
                        self,
                        &a,
                        &b,
                        "both sides of `+`/`-` need the same number of rows; an offset of an n-vector is written `[f1; f2; …]`".into(),
                    ),
                }
            }
            _ => mismatch(
                self,
                &a,
                &b,
                "both sides of `+`/`-` need the same shape".into(),
            ),
        }
    }

    fn term(&mut self, t: &Term) -> Option<Val> {
        let mut acc: Option<(Val, Span)> = None;
        for (op, f) in &t.factors {
            let v = self.factor(f)?;
            acc = Some(match acc {
                None => (v, f.span),
                Some((a, sa)) => {
                    let r = match op {
                        MulOp::Mul => self.mul(a, sa, v, f.span)?,
                        MulOp::Div => self.div(a, sa, v, f.span)?,
                    };
                    let r = self.check(r, "the result", sa.join(f.span))?;
                    (r, sa.join(f.span))
                }
            });
        }
        acc.map(|(v, _)| v)
    }

    fn mul(&mut self, a: Val, sa: Span, b: Val, sb: Span) -> Option<Val> {
        let shape_err = |me: &mut Self, a: &Val, b: &Val, help: String| {
            me.errors.push(SemaError::MatrixShape {
                left: a.describe(),
                right: b.describe(),
                span: sa,
                other: sb,
                help,
            });
            None
        };
        Some(match (a, b) {
            (Val::Num(x), Val::Num(y)) => Val::Num(x * y),
            (Val::Num(x), Val::Mat(m)) | (Val::Mat(m), Val::Num(x)) => Val::Mat(m * x),
            (Val::Num(x), Val::Aff(f)) | (Val::Aff(f), Val::Num(x)) => Val::Aff(f.scale(x)),
            (Val::Mat(p), Val::Mat(q)) => {
                if p.ncols() != q.nrows() {
                    return shape_err(
                        self,
                        &Val::Mat(p.clone()),
                        &Val::Mat(q.clone()),
                        format!(
                            "the left matrix has {} columns, so the right one needs {} rows",
                            p.ncols(),
                            p.ncols()
                        ),
                    );
                }
                Val::mat(p * q)
            }
            (Val::Mat(p), Val::Aff(f)) => {
                if p.ncols() != f.rows() {
                    let only_x = f.cu.iter().chain(f.cw.iter()).all(|v| *v == 0.0);
                    let only_w = f.cx.iter().chain(f.cu.iter()).all(|v| *v == 0.0);
                    let what = if f.rows() == self.n() && only_x {
                        "`x`"
                    } else if f.rows() == self.q() && only_w && self.q() > 0 {
                        "`w`"
                    } else if f.rows() == self.m() {
                        "`u`"
                    } else {
                        "the vector"
                    };
                    return shape_err(
                        self,
                        &Val::Mat(p.clone()),
                        &Val::Aff(f.clone()),
                        format!(
                            "{what} has {} component(s), so the matrix needs {} column(s) (it has {})",
                            f.rows(),
                            f.rows(),
                            p.ncols()
                        ),
                    );
                }
                Val::Aff(Aff {
                    cx: &p * f.cx,
                    cu: &p * f.cu,
                    cw: &p * f.cw,
                    c: &p * f.c,
                })
            }
            (Val::Aff(f), Val::Mat(p)) => {
                return shape_err(
                    self,
                    &Val::Aff(f),
                    &Val::Mat(p),
                    "write the constant matrix first: `A x`".into(),
                )
            }
            (Val::Aff(_), Val::Aff(_)) => {
                self.errors.push(SemaError::NonAffine {
                    span: sa.join(sb),
                    note: "product of two variables".into(),
                    help: "dynamics, regions and sets must be affine: at most one factor of a product may mention a variable".into(),
                });
                return None;
            }
        })
    }

    fn div(&mut self, a: Val, sa: Span, b: Val, sb: Span) -> Option<Val> {
        let d = match b {
            Val::Num(d) => d,
            Val::Aff(_) => {
                self.errors.push(SemaError::NonAffine {
                    span: sb,
                    note: "division by a variable".into(),
                    help: "only constants may divide: `x1 / 2` is affine, `2 / x1` is not".into(),
                });
                return None;
            }
            Val::Mat(_) => {
                self.errors.push(SemaError::NotScalar {
                    found: b.describe(),
                    span: sb,
                    help: "a divisor must be a number".into(),
                });
                return None;
            }
        };
        if d == 0.0 {
            self.errors.push(SemaError::DivisionByZero { span: sb });
            return None;
        }
        let _ = sa;
        Some(match a {
            Val::Num(x) => Val::Num(x / d),
            Val::Mat(m) => Val::Mat(m / d),
            Val::Aff(f) => Val::Aff(f.scale(1.0 / d)),
        })
    }

    fn factor(&mut self, f: &Factor) -> Option<Val> {
        // Right-associative: a ^ b ^ c = a ^ (b ^ c); signs of exponents apply to them.
        let mut exps: Vec<(Val, Span)> = Vec::new();
        for (negs, a) in &f.exps {
            let mut v = self.atom(a)?;
            if negs % 2 == 1 {
                v = self.neg(v);
            }
            exps.push((v, a.span));
        }
        let base = self.atom(&f.base)?;
        let mut vals = vec![(base, f.base.span)];
        vals.extend(exps);
        let (mut acc, mut sacc) = vals.pop()?;
        while let Some((v, sv)) = vals.pop() {
            let (Val::Num(b), Val::Num(e)) = (&v, &acc) else {
                let bad = if matches!(v, Val::Num(_)) { sacc } else { sv };
                let badv = if matches!(v, Val::Num(_)) { &acc } else { &v };
                if matches!(badv, Val::Aff(_)) {
                    self.errors.push(SemaError::NonAffine {
                        span: bad,
                        note: "variable in a power".into(),
                        help: "powers are for constants only; the dynamics must be affine".into(),
                    });
                } else {
                    self.errors.push(SemaError::NotScalar {
                        found: badv.describe(),
                        span: bad,
                        help: "`^` takes numbers".into(),
                    });
                }
                return None;
            };
            acc = self.check(Val::Num(b.powf(*e)), "the power", sv.join(sacc))?;
            sacc = sv.join(sacc);
        }
        if f.negs % 2 == 1 {
            acc = self.neg(acc);
        }
        Some(acc)
    }

    fn name(&mut self, n: &str, span: Span) -> Option<Val> {
        match self.names.get(n) {
            Some(NameRef::Const(v)) => Some(v.clone()),
            Some(NameRef::State(i)) => self.variable(n, span, Space::State, *i),
            Some(NameRef::Input(i)) => self.variable(n, span, Space::Input, *i),
            Some(NameRef::Disturbance(i)) => self.variable(n, span, Space::Disturbance, *i),
            Some(NameRef::Failed) => None,
            Some(NameRef::Other(kind)) => {
                self.errors.push(SemaError::NotAValue {
                    name: n.to_string(),
                    kind,
                    span,
                    help: format!(
                        "a {kind} has no numeric value; use a constant or a variable here"
                    ),
                });
                None
            }
            None if n == "pi" => Some(Val::Num(std::f64::consts::PI)),
            None if n == "x" && self.allow_vectors => Some(Val::Aff(Aff {
                cx: DMatrix::identity(self.n(), self.n()),
                cu: DMatrix::zeros(self.n(), self.m()),
                cw: DMatrix::zeros(self.n(), self.q()),
                c: DVector::zeros(self.n()),
            })),
            None if n == "u" && self.allow_vectors && self.m() > 0 => Some(Val::Aff(Aff {
                cx: DMatrix::zeros(self.m(), self.n()),
                cu: DMatrix::identity(self.m(), self.m()),
                cw: DMatrix::zeros(self.m(), self.q()),
                c: DVector::zeros(self.m()),
            })),
            None if n == "w" && self.allow_vectors && self.allow_dist && self.q() > 0 => {
                Some(Val::Aff(Aff {
                    cx: DMatrix::zeros(self.q(), self.n()),
                    cu: DMatrix::zeros(self.q(), self.m()),
                    cw: DMatrix::identity(self.q(), self.q()),
                    c: DVector::zeros(self.q()),
                }))
            }
            None => {
                let cands: Vec<&str> = self
                    .names
                    .iter()
                    .filter(|(_, r)| !matches!(r, NameRef::Other(_)))
                    .map(|(k, _)| k.as_str())
                    .collect();
                let help = if n == "u" && self.allow_vectors {
                    "this system declares no `input`, so there is no `u`".to_string()
                } else if n == "w" && self.allow_vectors {
                    "this system declares no `disturbance`, so there is no `w`".to_string()
                } else if (n == "x" || n == "u") && !self.allow_vectors {
                    format!(
                        "the vectors `x` and `u` exist only in dynamics; write components here: {}",
                        self.state.join(", ")
                    )
                } else {
                    match super::suggest(n, &cands) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "declare it as a `const` or a variable first".to_string(),
                    }
                };
                self.errors.push(SemaError::UnknownName {
                    what: "name",
                    name: n.to_string(),
                    span,
                    help,
                });
                None
            }
        }
    }

    /// Variable `i` of `space` as the affine form `1 · v_i`, if this context may mention it.
    fn variable(&mut self, n: &str, span: Span, space: Space, i: usize) -> Option<Val> {
        let allowed = match space {
            Space::State => self.allow_state,
            Space::Input => self.allow_input,
            Space::Disturbance => self.allow_dist,
        };
        if !allowed {
            self.not_allowed(n, span, space);
            return None;
        }
        let mut f = Aff::constant(DVector::zeros(1), self.n(), self.m(), self.q());
        f.coeffs_mut(space)[(0, i)] = 1.0;
        Some(Val::Aff(f))
    }

    /// Reports variable `n` of `space` where this context may not mention it, with the most
    /// specific diagnostic: the set it was written in tells the user what went wrong.
    fn not_allowed(&mut self, n: &str, span: Span, space: Space) {
        let name = n.to_string();
        let what = self.what;
        let only_dist = self.allow_dist && !self.allow_state && !self.allow_input;
        let e = match space {
            Space::Disturbance if self.allow_state => {
                SemaError::DisturbanceInRegion { name, what, span }
            }
            Space::State | Space::Input if only_dist => {
                SemaError::VariableInDisturbanceSet { name, span }
            }
            Space::State if self.allow_input => SemaError::StateInInputSet { name, span },
            Space::Input if self.allow_state => SemaError::InputInRegion { name, what, span },
            _ => SemaError::NotConstant { what, name, span },
        };
        self.errors.push(e);
    }

    /// Evaluates to a number.
    pub fn number(&mut self, e: &Expr) -> Option<f64> {
        match self.eval(e)? {
            Val::Num(x) => Some(x),
            other => {
                self.errors.push(SemaError::NotScalar {
                    found: other.describe(),
                    span: e.span,
                    help: format!("{} is a single number", self.what),
                });
                None
            }
        }
    }

    /// Evaluates to a scalar affine form (for constraints): `(coefficients, constant)` over
    /// the state, the input or the disturbance.
    pub fn scalar_form(&mut self, e: &Expr, over: Space) -> Option<(Vec<f64>, f64)> {
        let v = self.eval(e)?;
        let Some(f) = self.to_aff(&v).filter(|f| f.rows() == 1) else {
            self.errors.push(SemaError::NotScalar {
                found: v.describe(),
                span: e.span,
                help: "compare scalars: one constraint per component, e.g. `x1 <= 1, x2 <= 1`"
                    .into(),
            });
            return None;
        };
        let row = f.coeffs(over).row(0);
        Some((row.iter().copied().collect(), f.c[0]))
    }

    /// True when the form has no variable part.
    pub fn is_constant(f: &Aff) -> bool {
        f.is_constant()
    }
}
