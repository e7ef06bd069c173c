//! The spanned abstract syntax tree of a `.pwa` file, as written (no names resolved, no
//! constants evaluated). Arithmetic is kept flat (sums of products of powers) so that long
//! operator chains never make deep trees; only brackets nest, and their depth is bounded by
//! the parser.

use crate::diagnostics::Span;
use crate::formula::{BinOp, UnOp};

/// A name with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The text.
    pub name: String,
    /// Where it was written.
    pub span: Span,
}

/// A whole file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// Top-level items in order.
    pub items: Vec<Item>,
}

/// A top-level item.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `use std::reach;`
    Use(UseDecl),
    /// `const k = 2;`
    Const(ConstDecl),
    /// `pattern reach(goal) = F goal;`
    Pattern(PatternDecl),
    /// `system S { … }`
    System(SystemDecl),
    /// `spec s for S = …;`
    Spec(SpecDecl),
    /// `abstraction for S { … }`
    Abstraction(SettingsDecl),
    /// `controller for S { … }`
    Controller(SettingsDecl),
}

/// `use a::b::c;`
#[derive(Debug, Clone, PartialEq)]
pub struct UseDecl {
    /// The path segments.
    pub path: Vec<Ident>,
    /// The whole declaration.
    pub span: Span,
}

/// `const NAME = EXPR;`
#[derive(Debug, Clone, PartialEq)]
pub struct ConstDecl {
    /// The constant's name.
    pub name: Ident,
    /// Its value.
    pub value: Expr,
    /// The whole declaration.
    pub span: Span,
}

/// `pattern NAME(p, q) = LTL;`
#[derive(Debug, Clone, PartialEq)]
pub struct PatternDecl {
    /// The pattern's name.
    pub name: Ident,
    /// Its parameters.
    pub params: Vec<Ident>,
    /// Its body.
    pub body: LtlExpr,
    /// The whole declaration.
    pub span: Span,
}

/// `system NAME { … }`
#[derive(Debug, Clone, PartialEq)]
pub struct SystemDecl {
    /// The system's name.
    pub name: Ident,
    /// Its items in order.
    pub items: Vec<SysItem>,
    /// The whole declaration.
    pub span: Span,
}

/// An item inside a system.
#[derive(Debug, Clone, PartialEq)]
pub enum SysItem {
    /// `state x1 in [a, b], … where { … };`
    State(VarsDecl),
    /// `input u1 in [a, b], … where { … };`
    Input(VarsDecl),
    /// `disturbance w1 in [a, b], … where { … };`
    Disturbance(VarsDecl),
    /// A constant local to the system.
    Const(ConstDecl),
    /// `region NAME = …;`
    Region(RegionDecl),
    /// `mode NAME on … { … }`
    Mode(ModeDecl),
    /// `input s in { on, off };`: a discrete input the controller chooses at every step.
    Switch(SwitchDecl),
    /// `sample tau = 0.5;`: the sampling period of the continuous-time modes.
    Sample(ConstDecl),
}

/// `input NAME in { v1, v2, … };`
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchDecl {
    /// The discrete input's name.
    pub name: Ident,
    /// Its values, in the order written.
    pub values: Vec<Ident>,
    /// The whole declaration.
    pub span: Span,
}

/// `when NAME == VALUE`: the value of the discrete input under which a mode applies.
#[derive(Debug, Clone, PartialEq)]
pub struct When {
    /// The discrete input.
    pub input: Ident,
    /// Its value.
    pub value: Ident,
    /// The whole guard.
    pub span: Span,
}

/// A `state`, `input` or `disturbance` declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct VarsDecl {
    /// The `state`/`input`/`disturbance` keyword.
    pub kw_span: Span,
    /// The variables in order.
    pub vars: Vec<VarDecl>,
    /// Extra constraints (`where { … }`).
    pub where_clause: Option<ConstraintSet>,
    /// The whole declaration.
    pub span: Span,
}

/// One variable, with optional bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    /// Its name.
    pub name: Ident,
    /// `in [lo, hi]`.
    pub bounds: Option<Interval>,
}

/// `[lo, hi]`
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: Expr,
    /// Upper bound.
    pub hi: Expr,
    /// From `[` to `]`.
    pub span: Span,
}

/// `region NAME = SET;`
#[derive(Debug, Clone, PartialEq)]
pub struct RegionDecl {
    /// Its name.
    pub name: Ident,
    /// Its set.
    pub set: SetExpr,
    /// The whole declaration.
    pub span: Span,
}

/// A finite union `A | { … } | …`.
#[derive(Debug, Clone, PartialEq)]
pub struct SetExpr {
    /// The united parts, in order.
    pub atoms: Vec<SetAtom>,
    /// The whole set expression.
    pub span: Span,
}

/// One part of a union.
#[derive(Debug, Clone, PartialEq)]
pub enum SetAtom {
    /// An inline conjunction of constraints.
    Constraints(ConstraintSet),
    /// A region declared by name.
    Name(Ident),
}

/// `{ c1, c2, … }`: a conjunction.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintSet {
    /// The constraints in order.
    pub constraints: Vec<Constraint>,
    /// From `{` to `}`.
    pub span: Span,
}

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    /// `<=`
    Le,
    /// `>=`
    Ge,
    /// `<`
    Lt,
    /// `>`
    Gt,
    /// `==` or `=`
    Eq,
}

/// A (possibly chained) comparison `e0 op1 e1 op2 e2 …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// The first operand.
    pub first: Expr,
    /// The operators (with spans) and the following operands.
    pub rest: Vec<(Cmp, Span, Expr)>,
    /// The whole constraint.
    pub span: Span,
}

/// `mode NAME on SET when s == v { x1' = …; … }` (`on` or `when` may be left out, not both)
#[derive(Debug, Clone, PartialEq)]
pub struct ModeDecl {
    /// Its name.
    pub name: Ident,
    /// Its domain (`None`: no `on`, the mode applies on all of X).
    pub domain: Option<SetExpr>,
    /// The value of the discrete input it is chosen by, if any.
    pub when: Option<When>,
    /// The dynamics equations.
    pub stmts: Vec<DynStmt>,
    /// The `{ … }` body.
    pub body_span: Span,
    /// The whole declaration.
    pub span: Span,
}

/// `NAME' = EXPR;` or `dNAME/dt = EXPR;`
#[derive(Debug, Clone, PartialEq)]
pub struct DynStmt {
    /// The primed (or differentiated) name.
    pub target: Ident,
    /// `dNAME/dt`: the equation gives the derivative, not the next state.
    pub derivative: bool,
    /// The right-hand side.
    pub value: Expr,
    /// The whole statement.
    pub span: Span,
}

/// A sum `±t1 ± t2 …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// The terms with their signs (`true` = minus); the first term's sign is always `false`.
    pub terms: Vec<(bool, Term)>,
    /// The whole expression.
    pub span: Span,
}

/// How two factors of a term are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MulOp {
    /// `*` or juxtaposition.
    Mul,
    /// `/`
    Div,
}

/// A product `f1 * f2 / f3 …` (or juxtaposition).
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The factors; the first one's operator is `Mul`.
    pub factors: Vec<(MulOp, Factor)>,
    /// The whole term.
    pub span: Span,
}

/// A signed power `--a ^ b ^ c` (right-associative).
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// Number of leading minus signs.
    pub negs: usize,
    /// The base.
    pub base: Atom,
    /// The exponents, each with its own leading minus count.
    pub exps: Vec<(usize, Atom)>,
    /// The whole factor.
    pub span: Span,
}

/// An atom of arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// What it is.
    pub kind: AtomKind,
    /// Where it was written.
    pub span: Span,
}

/// The kinds of atoms.
#[derive(Debug, Clone, PartialEq)]
pub enum AtomKind {
    /// A literal (may be infinite when it overflows; sema reports it).
    Num(f64),
    /// A name (constant, variable, `x`/`u` vectors).
    Name(String),
    /// `f(a, b)`
    Call(Ident, Vec<Expr>),
    /// `[a b; c d]`: rows of elements.
    Matrix(Vec<Vec<Expr>>),
    /// `( e )`
    Paren(Box<Expr>),
}

/// `spec NAME for SYSTEM = BODY`
#[derive(Debug, Clone, PartialEq)]
pub struct SpecDecl {
    /// The spec's name.
    pub name: Ident,
    /// The system it is for.
    pub system: Ident,
    /// Its body.
    pub body: SpecBodyAst,
    /// The whole declaration.
    pub span: Span,
}

/// A spec body.
#[derive(Debug, Clone, PartialEq)]
pub enum SpecBodyAst {
    /// An LTL formula.
    Ltl(LtlExpr),
    /// `runs { A -> B; … }`
    Runs(Vec<Vec<Ident>>, Span),
}

/// An LTL formula as written, before patterns and bounded operators are expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct LtlExpr {
    /// What it is.
    pub kind: LtlExprKind,
    /// The whole formula.
    pub span: Span,
    /// The operator token (equals `span` for atoms).
    pub op_span: Span,
}

/// A bound of `X[n]`, `F[n:m]`, `G[n:m]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    /// A literal (`None` when it does not fit in a `u64`).
    Num(Option<u64>, Span),
    /// A pattern parameter.
    Name(Ident),
}

/// An argument of a pattern call.
#[derive(Debug, Clone, PartialEq)]
pub enum LtlArg {
    /// A number (for bound parameters).
    Num(Option<u64>, Span),
    /// A formula.
    Formula(LtlExpr),
}

/// The shapes of written LTL.
#[derive(Debug, Clone, PartialEq)]
pub enum LtlExprKind {
    /// `true` / `1`
    True,
    /// `false` / `0`
    False,
    /// A proposition or a pattern parameter.
    Prop(String),
    /// `! X F G`
    Unary(UnOp, Box<LtlExpr>),
    /// `& | -> <-> U R W M`
    Binary(BinOp, Box<LtlExpr>, Box<LtlExpr>),
    /// `X[n] f`
    NextN(Bound, Box<LtlExpr>),
    /// `F[n:m] f`
    FinRange(Bound, Bound, Box<LtlExpr>),
    /// `G[n:m] f`
    GlobRange(Bound, Bound, Box<LtlExpr>),
    /// `name(args)`: a pattern instance.
    Call(Ident, Vec<LtlArg>),
}

/// `abstraction for S { … }` or `controller for S { … }`.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsDecl {
    /// The system it is for.
    pub system: Ident,
    /// The settings in order.
    pub settings: Vec<Setting>,
    /// The keyword (`abstraction` / `controller`).
    pub kw_span: Span,
    /// The whole block.
    pub span: Span,
}

/// `name arg arg …;`
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The setting's name.
    pub name: Ident,
    /// Its arguments.
    pub args: Vec<SettingArg>,
    /// The whole setting.
    pub span: Span,
}

/// An argument of a setting.
#[derive(Debug, Clone, PartialEq)]
pub enum SettingArg {
    /// A (signed) literal.
    Num(f64, Span),
    /// A bare word.
    Word(Ident),
    /// `( expr )`
    Expr(Expr),
    /// `name(k = v, …)`
    Call(Ident, Vec<(Ident, Expr)>, Span),
}

impl SettingArg {
    /// Where it was written.
    pub fn span(&self) -> Span {
        match self {
            SettingArg::Num(_, s) => *s,
            SettingArg::Word(i) => i.span,
            SettingArg::Expr(e) => e.span,
            SettingArg::Call(_, _, s) => *s,
        }
    }
}
