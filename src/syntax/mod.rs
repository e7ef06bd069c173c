//! The `.pwa` surface syntax: the pest grammar (`grammar/pwa.pest`) and the spanned AST.
//!
//! [`parse_file`] turns a source text into an [`ast::File`]; [`parse_ltl`] parses one
//! standalone LTL formula (Spot's syntax) into the core [`Ltl`]. Before pest runs, a prescan
//! rejects unterminated comments, unbalanced brackets and nesting deeper than
//! [`error::MAX_BRACKET_DEPTH`], so that no input can exhaust the stack. Pest stops at the
//! first syntax error, so this phase reports at most one error per file.

pub mod ast;
mod build;
pub mod error;
pub mod ltl;

pub use error::SyntaxError;

use crate::ltl::formula::Ltl;
use pest::Parser;
use std::collections::BTreeMap;

/// The pest parser generated from `grammar/pwa.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "../grammar/pwa.pest"]
pub struct PwaParser;

fn run_pest(rule: Rule, src: &str) -> Result<pest::iterators::Pairs<'_, Rule>, Vec<SyntaxError>> {
    let pre = error::prescan(src);
    if !pre.is_empty() {
        return Err(pre);
    }
    PwaParser::parse(rule, src).map_err(|e| vec![error::from_pest(&e, src)])
}

/// Parses a whole `.pwa` source.
pub fn parse_file(src: &str) -> Result<ast::File, Vec<SyntaxError>> {
    let mut pairs = run_pest(Rule::file, src)?;
    let Some(file) = pairs.next() else {
        return Ok(ast::File::default());
    };
    build::build_file(file).map_err(|e| vec![e])
}

/// Parses one standalone LTL formula (atoms are identifiers; Spot's operators
/// `! & | -> <-> X F G U R W M`, `true`, `false`, parentheses, the alternatives `~ && || []
/// <> /\ \/`, and the bounded sugar `X[n]`, `F[n:m]`, `G[n:m]` with literal bounds).
/// Every node carries its byte `span` and `op_span`.
pub fn parse_ltl(src: &str) -> Result<Ltl, Vec<SyntaxError>> {
    let mut pairs = run_pest(Rule::ltl_only, src)?;
    let Some(top) = pairs.next() else {
        return Err(vec![SyntaxError::UnexpectedEof {
            span: crate::diagnostics::Span::new(0, 0),
            expected: "a formula".into(),
            help: None,
        }]);
    };
    let Some(ltl) = top.into_inner().find(|p| p.as_rule() == Rule::ltl) else {
        return Err(vec![SyntaxError::UnexpectedEof {
            span: crate::diagnostics::Span::new(0, 0),
            expected: "a formula".into(),
            help: None,
        }]);
    };
    let (expr, _) = ltl::build_ltl(ltl).map_err(|e| vec![e])?;
    let none = BTreeMap::new();
    let mut ex = ltl::Expander::new(&none);
    match ex.expand(&expr) {
        Some(f) if ex.issues.is_empty() => Ok(f),
        _ => Err(ex.issues.into_iter().map(SyntaxError::Ltl).collect()),
    }
}
