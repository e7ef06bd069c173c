//! The spanned LTL syntax tree that the front end builds (Spot's operators) and that the
//! automata construction consumes.

use crate::diagnostics::Span;

/// A spanned LTL formula.
#[derive(Debug, Clone, PartialEq)]
pub struct Ltl {
    /// What it is.
    pub kind: LtlKind,
    /// Where it was written (the operator's own span is `op_span`).
    pub span: Span,
    /// The span of the operator token itself (for `a U b`, the `U`); equals `span` for atoms.
    pub op_span: Span,
}

/// The shape of a formula.
#[derive(Debug, Clone, PartialEq)]
pub enum LtlKind {
    /// `true`
    True,
    /// `false`
    False,
    /// A proposition (a region name).
    Prop(String),
    /// A unary operator.
    Unary(UnOp, Box<Ltl>),
    /// A binary operator.
    Binary(BinOp, Box<Ltl>, Box<Ltl>),
}

/// Unary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnOp {
    /// `!`
    Not,
    /// `X` (strong next)
    Next,
    /// `F`
    Finally,
    /// `G`
    Globally,
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `&`
    And,
    /// `|`
    Or,
    /// `->`
    Implies,
    /// `<->`
    Equiv,
    /// `U` (strong until)
    Until,
    /// `R` (weak release)
    Release,
    /// `W` (weak until)
    WeakUntil,
    /// `M` (strong release)
    StrongRelease,
}

impl Ltl {
    /// An unspanned formula (for formulas built by code rather than parsed).
    pub fn new(kind: LtlKind) -> Ltl {
        Ltl {
            kind,
            span: Span::default(),
            op_span: Span::default(),
        }
    }
}
