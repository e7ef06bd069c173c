//! Syntax errors: what pest reports, translated into user words (which tokens were expected,
//! where), plus the guards that run before pest (bracket depth, unterminated comments) so that
//! no input can overflow the stack.

use super::Rule;
use crate::diagnostics::Span;
use miette::Diagnostic;
use std::collections::BTreeSet;

/// Brackets `( [ {` may nest at most this deep (deeper input is rejected before parsing, so
/// that the recursive-descent parser cannot overflow the stack).
pub const MAX_BRACKET_DEPTH: usize = 48;

/// A syntax error.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum SyntaxError {
    /// A token that the grammar does not allow here.
    #[error("unexpected {found}")]
    #[diagnostic(code(pwac::syntax::unexpected_token))]
    UnexpectedToken {
        /// The token found, in words.
        found: String,
        /// What was expected, in words.
        #[label("expected {expected}")]
        span: Span,
        /// What was expected, in words.
        expected: String,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },
    /// The file ends in the middle of something.
    #[error("unexpected end of file")]
    #[diagnostic(code(pwac::syntax::unexpected_eof))]
    UnexpectedEof {
        /// Where the file ends.
        #[label("expected {expected}")]
        span: Span,
        /// What was expected, in words.
        expected: String,
        /// How to fix it.
        #[help]
        help: Option<String>,
    },
    /// A character that is not part of the language.
    #[error("invalid character `{ch}`")]
    #[diagnostic(code(pwac::syntax::invalid_character))]
    InvalidCharacter {
        /// The character.
        ch: String,
        /// Where it is.
        #[label("not allowed here")]
        span: Span,
        /// What to write instead ([`char_hint`]).
        #[help]
        help: String,
    },
    /// A `/*` without `*/`.
    #[error("unterminated block comment")]
    #[diagnostic(
        code(pwac::syntax::unterminated_comment),
        help("close the comment with `*/`")
    )]
    UnterminatedComment {
        /// The `/*`.
        #[label("this comment is never closed")]
        span: Span,
    },
    /// A closing bracket without its opening one, or of the wrong kind.
    #[error("mismatched `{found}`")]
    #[diagnostic(code(pwac::syntax::unbalanced_bracket))]
    UnbalancedBracket {
        /// The bracket found.
        found: char,
        /// Where it is.
        #[label("{note}")]
        span: Span,
        /// What is wrong.
        note: String,
        /// How to fix it.
        #[help]
        help: String,
    },
    /// Brackets nested too deeply.
    #[error("brackets nested more than {max} deep")]
    #[diagnostic(
        code(pwac::syntax::too_deep),
        help("simplify the expression; name parts of it with `const`")
    )]
    TooDeep {
        /// The bracket that goes too deep.
        #[label("too deep")]
        span: Span,
        /// The limit.
        max: usize,
    },
    /// An LTL formula nested too deeply.
    #[error("formula nested more than {max} deep")]
    #[diagnostic(
        code(pwac::syntax::formula_too_deep),
        help("split the formula into named patterns, or use bounded operators such as `F[0:3]`")
    )]
    FormulaTooDeep {
        /// Where the limit was hit.
        #[label("too deep")]
        span: Span,
        /// The limit.
        max: usize,
    },
    /// The parser ran out of its resource budget.
    #[error("input too complex to parse")]
    #[diagnostic(
        code(pwac::syntax::too_complex),
        help("split the file into smaller items")
    )]
    TooComplex {
        /// Where the parser gave up.
        #[label("here")]
        span: Span,
    },
}

impl SyntaxError {
    /// The same error with every span moved `by` bytes to the right.
    pub fn shifted(mut self, by: usize) -> SyntaxError {
        let mv = |s: &mut Span| {
            s.start += by;
            s.end += by;
        };
        match &mut self {
            SyntaxError::UnexpectedToken { span, .. }
            | SyntaxError::UnexpectedEof { span, .. }
            | SyntaxError::InvalidCharacter { span, .. }
            | SyntaxError::UnterminatedComment { span }
            | SyntaxError::UnbalancedBracket { span, .. }
            | SyntaxError::TooDeep { span, .. }
            | SyntaxError::FormulaTooDeep { span, .. }
            | SyntaxError::TooComplex { span } => mv(span),
        }
        self
    }
}

/// The keywords that start a top-level item.
pub const TOP_KEYWORDS: [&str; 7] = [
    "system",
    "spec",
    "const",
    "pattern",
    "use",
    "abstraction",
    "controller",
];

/// Byte offsets where top-level items start: a top-level keyword at the start of a line,
/// outside brackets and comments. Used to resume parsing after a syntax error.
pub fn item_starts(src: &str) -> Vec<usize> {
    const TOP: [&str; 7] = TOP_KEYWORDS;
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut depth: usize = 0;
    let mut line_start = true;
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            match src[i + 2..].find("*/") {
                Some(k) => {
                    i += 2 + k + 2;
                    continue;
                }
                None => break,
            }
        }
        match c {
            b'\n' => line_start = true,
            b' ' | b'\t' | b'\r' => {}
            _ => {
                if line_start && depth == 0 && c.is_ascii_alphabetic() {
                    let rest = &src[i..];
                    let word_len = rest
                        .find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_'))
                        .unwrap_or(rest.len());
                    if TOP.contains(&&rest[..word_len]) {
                        out.push(i);
                    }
                }
                match c {
                    b'(' | b'[' | b'{' => depth += 1,
                    b')' | b']' | b'}' => depth = depth.saturating_sub(1),
                    _ => {}
                }
                line_start = false;
            }
        }
        i += 1;
    }
    out
}

/// Byte offsets of the lines that start, at column 0, with a top-level keyword (outside
/// block comments): where items most likely start when the brackets cannot be trusted.
pub fn item_starts_at_column0(src: &str) -> Vec<usize> {
    const TOP: [&str; 7] = TOP_KEYWORDS;
    let mut out = Vec::new();
    let mut in_comment = false;
    let mut offset = 0;
    for line in src.split_inclusive('\n') {
        let starts_item = !in_comment
            && TOP.iter().any(|k| {
                line.strip_prefix(k).is_some_and(|r| {
                    !r.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_')
                })
            });
        if starts_item {
            out.push(offset);
        }
        // Track `/* … */` across lines (a `//` comment cannot hide the markers from this
        // rough scan, which only has to find candidates).
        let mut rest = line;
        loop {
            let marker = if in_comment { "*/" } else { "/*" };
            match rest.find(marker) {
                Some(k) => {
                    in_comment = !in_comment;
                    rest = &rest[k + 2..];
                }
                None => break,
            }
        }
        offset += line.len();
    }
    out
}

/// Checks bracket nesting and block comments before pest runs. Brackets are only counted
/// outside comments.
pub fn prescan(src: &str) -> Vec<SyntaxError> {
    let bytes = src.as_bytes();
    let mut stack: Vec<(u8, usize)> = Vec::new();
    let mut errors = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            match src[i + 2..].find("*/") {
                Some(k) => {
                    i = i + 2 + k + 2;
                    continue;
                }
                None => {
                    errors.push(SyntaxError::UnterminatedComment {
                        span: Span::new(i, i + 2),
                    });
                    return errors;
                }
            }
        }
        match c {
            b'(' | b'[' | b'{' => {
                stack.push((c, i));
                if stack.len() > MAX_BRACKET_DEPTH {
                    errors.push(SyntaxError::TooDeep {
                        span: Span::new(i, i + 1),
                        max: MAX_BRACKET_DEPTH,
                    });
                    return errors;
                }
            }
            b')' | b']' | b'}' => {
                let want = match c {
                    b')' => b'(',
                    b']' => b'[',
                    _ => b'{',
                };
                match stack.pop() {
                    Some((open, _)) if open == want => {}
                    Some((open, at)) => {
                        errors.push(SyntaxError::UnbalancedBracket {
                            found: c as char,
                            span: Span::new(i, i + 1),
                            note: format!(
                                "`{}` opened at {} is closed by `{}`",
                                open as char,
                                line_col(src, at),
                                c as char
                            ),
                            help: if c == b'}' && open != b'{' && !ends_item(&src[..i]) {
                                // `x' = 0.5 (x + u }`: the `;` is missing too.
                                format!(
                                    "close it with `{}` and end the equation with `;` before `}}`",
                                    closer(open)
                                )
                            } else {
                                format!("close it with `{}`", closer(open))
                            },
                        });
                        return errors;
                    }
                    None => {
                        errors.push(SyntaxError::UnbalancedBracket {
                            found: c as char,
                            span: Span::new(i, i + 1),
                            note: "nothing to close".to_string(),
                            help: format!("remove this `{}`", c as char),
                        });
                        return errors;
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    errors
}

/// Does `before` end with `;` (or an opening `{`), comments and white space aside?
fn ends_item(before: &str) -> bool {
    let code: Vec<&str> = before
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect();
    let last = code.join("\n");
    matches!(last.trim_end().chars().last(), Some(';') | Some('{') | None)
}

/// `line L, column C` (1-based) of a byte offset.
fn line_col(src: &str, at: usize) -> String {
    let before = &src[..at.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    format!("line {line}, column {col}")
}

fn closer(open: u8) -> char {
    match open {
        b'(' => ')',
        b'[' => ']',
        _ => '}',
    }
}

/// The token at byte `pos`, in words, and its span.
fn token_at(src: &str, pos: usize) -> (String, Span) {
    let rest = &src[pos..];
    let Some(c) = rest.chars().next() else {
        return ("end of file".into(), Span::new(pos, pos));
    };
    let len = if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
        rest.find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_' || ch == '.'))
            .unwrap_or(rest.len())
    } else {
        const OPS: [&str; 12] = [
            "<->", "->", "<=", ">=", "==", "&&", "||", "::", "<>", "[]", "/\\", "\\/",
        ];
        OPS.iter()
            .find(|op| rest.starts_with(**op))
            .map(|op| op.len())
            .unwrap_or(c.len_utf8())
    };
    let text = &rest[..len];
    (format!("`{text}`"), Span::new(pos, pos + len))
}

/// The user words for a grammar rule, and a rank (lower comes first in the list).
fn rule_words(rule: Rule) -> Option<(u8, &'static str)> {
    use Rule::*;
    Some(match rule {
        semi => (0, "`;`"),
        comma => (0, "`,`"),
        lbrace => (0, "`{`"),
        rbrace => (0, "`}`"),
        lbracket => (0, "`[`"),
        rbracket => (0, "`]`"),
        lparen => (0, "`(`"),
        rparen => (0, "`)`"),
        eq => (0, "`=`"),
        prime => (0, "`'`"),
        arrow => (0, "`->`"),
        colon => (0, "`:`"),
        pathsep => (0, "`::`"),
        set_union => (0, "`|`"),
        kw_system => (1, "`system`"),
        kw_state => (1, "`state`"),
        kw_input => (1, "`input`"),
        kw_disturbance => (1, "`disturbance`"),
        kw_in => (1, "`in`"),
        kw_where => (1, "`where`"),
        kw_const => (1, "`const`"),
        kw_region => (1, "`region`"),
        kw_mode => (1, "`mode`"),
        kw_on => (1, "`on`"),
        kw_spec => (1, "`spec`"),
        kw_for => (1, "`for`"),
        kw_runs => (1, "`runs`"),
        kw_pattern => (1, "`pattern`"),
        kw_use => (1, "`use`"),
        kw_abstraction => (1, "`abstraction`"),
        kw_controller => (1, "`controller`"),
        kw_sample => (1, "`sample`"),
        kw_when => (1, "`when`"),
        eqeq => (0, "`==`"),
        deriv => (3, "an equation such as `dx1/dt = -x1`"),
        mode_when => (4, "`when`"),
        ident | ltl_name | ltl_prop => (2, "a name"),
        number | setting_num | ltl_number => (2, "a number"),
        ltl_bound => (2, "a number"),
        expr | term | factor | power | atom | paren | call | matrix | neg | melem | mrow => {
            (3, "an expression")
        }
        add_op | mul_op | pow_op => (4, "an arithmetic operator"),
        cmp => (4, "a comparison (`<=`, `>=`)"),
        constraint => (3, "a constraint such as `x1 <= 2`"),
        constraint_set | set_expr | set_atom => (3, "a region (a name or `{ … }`)"),
        interval => (3, "an interval `[lo, hi]`"),
        var_decl => (2, "a variable name"),
        where_clause => (4, "`where`"),
        dyn_stmt => (3, "an equation such as `x1' = 0.5 x1`"),
        state_decl | input_decl | switch_decl | sample_decl | disturbance_decl | region_decl
        | mode_decl => (3, "a system item"),
        ltl | ltl_unit | ltl_primary | ltl_paren | ltl_true | ltl_false | ltl_call | ltl_arg => {
            (3, "a formula")
        }
        ltl_prefix | op_not | op_next | op_fin | op_glob | op_next_n | op_fin_range
        | op_glob_range => (3, "a formula"),
        ltl_binop | op_equiv | op_implies | op_and | op_or | op_until | op_release
        | op_weak_until | op_strong_release => (4, "an LTL operator (`&`, `|`, `U`, …)"),
        spec_body | runs => (3, "a formula or `runs { … }`"),
        run => (2, "a region name"),
        setting => (3, "a setting such as `order 4;`"),
        setting_arg | setting_call | kv => (3, "a value"),
        use_decl | const_decl | pattern_decl | system | spec_decl | abstraction_decl
        | controller_decl => (3, "a declaration"),
        path => (2, "a path such as `std::reach`"),
        EOI => (5, "end of file"),
        _ => return None,
    })
}

/// Translates a pest error into a diagnostic in user words.
pub fn from_pest(err: &pest::error::Error<Rule>, src: &str) -> SyntaxError {
    let pos = match err.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    }
    .min(src.len());
    let positives = match &err.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => positives.clone(),
        pest::error::ErrorVariant::CustomError { .. } => {
            return SyntaxError::TooComplex {
                span: Span::new(pos, pos),
            };
        }
    };
    let mut words: BTreeSet<(u8, &'static str)> =
        positives.iter().filter_map(|r| rule_words(*r)).collect();
    // Collapse long lists of keywords into the kind of item they start.
    let top_kws = ["`system`", "`spec`", "`const`", "`pattern`", "`use`"];
    if top_kws.iter().all(|k| words.iter().any(|(_, w)| w == k)) {
        words.retain(|(r, _)| *r != 1 && *r != 3);
        words.insert((1, "a declaration (`system`, `spec`, `pattern`, `const`, `use`, `abstraction`, `controller`)"));
    }
    let sys_kws = ["`state`", "`input`", "`region`", "`mode`"];
    if sys_kws.iter().all(|k| words.iter().any(|(_, w)| w == k)) {
        words.retain(|(r, _)| *r != 1 && *r != 3);
        words.insert((
            1,
            "a system item (`state`, `input`, `const`, `region`, `mode`)",
        ));
    }
    if words.iter().any(|(_, w)| *w == "an expression") {
        words.retain(|(_, w)| *w != "a number" && *w != "a name");
    }
    let mut list: Vec<&str> = words.iter().map(|(_, w)| *w).collect();
    // After a name, `(` is always possible (a call) and never what the user missed.
    if list.len() > 1 {
        list.retain(|w| *w != "`(`");
    }
    // `F[`, `G[`, `X[` are sugar; a formula is what is missing.
    if list.contains(&"a formula") {
        list.retain(|w| *w != "`[`");
    }
    let expected = match list.len() {
        0 => "something else".to_string(),
        1 => list[0].to_string(),
        n => format!("{} or {}", list[..n - 1].join(", "), list[n - 1]),
    };
    let (found, span) = token_at(src, pos);
    let expects_semi = list.contains(&"`;`");
    // A missing `;` is best reported right after the previous token.
    let prev_end = src[..pos].trim_end().len();
    let newline_between = src[prev_end..pos].contains('\n');
    if span.is_empty() {
        let help = Some(if expects_semi {
            "add the missing `;`".to_string()
        } else {
            match brackets(src, pos).open.last() {
                Some(&(open, at)) => format!(
                    "the text ends inside the `{}` opened at {}: close it with `{}`",
                    open as char,
                    line_col(src, at),
                    closer(open)
                ),
                None => "the text ends too early: finish the last item".to_string(),
            }
        });
        return SyntaxError::UnexpectedEof {
            span: Span::new(prev_end, prev_end),
            expected,
            help,
        };
    }
    if let Some(c) = src[pos..].chars().next() {
        if !(c.is_ascii_graphic() || c.is_ascii_whitespace()) || "@#$%?`\"".contains(c) {
            return SyntaxError::InvalidCharacter {
                ch: c.to_string(),
                span: Span::new(pos, pos + c.len_utf8()),
                help: char_hint(c),
            };
        }
    }
    if expects_semi && newline_between && prev_end > 0 {
        return SyntaxError::UnexpectedToken {
            found,
            span: Span::new(prev_end, prev_end),
            expected,
            help: Some("add `;` at the end of this line".to_string()),
        };
    }
    let top_level = [
        "`spec`",
        "`system`",
        "`const`",
        "`pattern`",
        "`use`",
        "`abstraction`",
        "`controller`",
    ];
    let help = match brackets(src, pos).suspect {
        Some(at) if list.contains(&"`}`") && top_level.contains(&found.as_str()) => Some(format!(
            "the `{{` opened at {} looks unclosed: the `}}` that closes it now is indented as an \
             outer block's; add its own `}}`",
            line_col(src, at)
        )),
        _ => hint_for(&found, &list),
    };
    SyntaxError::UnexpectedToken {
        found,
        span,
        expected,
        help,
    }
}

/// Every keyword of the language, for "did you mean".
const KEYWORDS: [&str; 17] = [
    "system",
    "state",
    "input",
    "disturbance",
    "in",
    "where",
    "const",
    "region",
    "mode",
    "on",
    "spec",
    "for",
    "runs",
    "pattern",
    "use",
    "abstraction",
    "controller",
];

/// Targeted advice for common slips.
/// The help for a character outside the language: the ASCII operator it looks like (text
/// pasted from papers and word processors), or how to remove an invisible one.
pub fn char_hint(c: char) -> String {
    let ascii = match c {
        '\u{2212}' | '\u{2013}' | '\u{2014}' | '\u{2010}' | '\u{2011}' => Some("-"),
        '\u{00D7}' | '\u{22C5}' | '\u{00B7}' | '\u{2217}' => Some("*"),
        '\u{2264}' | '\u{2A7D}' => Some("<="),
        '\u{2265}' | '\u{2A7E}' => Some(">="),
        '\u{2019}' | '\u{2032}' => Some("'"),
        '\u{00F7}' | '\u{2215}' => Some("/"),
        '\u{2227}' => Some("&"),
        '\u{2228}' => Some("|"),
        '\u{00AC}' => Some("!"),
        _ => None,
    };
    if let Some(a) = ascii {
        return format!(
            "`{c}` (U+{:04X}) looks like `{a}`: use ASCII `{a}`",
            c as u32
        );
    }
    if c.is_whitespace() || matches!(c, '\u{200B}'..='\u{200D}' | '\u{2060}' | '\u{FEFF}') {
        return format!(
            "an invisible character (U+{:04X}) is here: delete it and retype the space",
            c as u32
        );
    }
    "remove it; names are ASCII letters, digits and `_`, and operators are listed in docs/language.md"
        .into()
}

/// The brackets of `src[..upto]`, comments aside: the ones still open (innermost last), and
/// the last `{` whose `}` sits on a later line indented less than the line of the `{` (the
/// `}` was meant for an outer block, so that `{` is the one left unclosed).
struct Brackets {
    open: Vec<(u8, usize)>,
    suspect: Option<usize>,
}

fn brackets(src: &str, upto: usize) -> Brackets {
    let bytes = &src.as_bytes()[..upto.min(src.len())];
    let indent = |at: usize| {
        let start = src[..at].rfind('\n').map_or(0, |i| i + 1);
        src[start..].len() - src[start..].trim_start_matches([' ', '\t']).len()
    };
    let column = |at: usize| at - src[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut out = Brackets {
        open: Vec::new(),
        suspect: None,
    };
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i = src[i + 2..]
                    .find("*/")
                    .map_or(bytes.len(), |k| i + 2 + k + 1);
            }
            c @ (b'(' | b'[' | b'{') => out.open.push((c, i)),
            b')' | b']' | b'}' => {
                if let Some((open, at)) = out.open.pop() {
                    let later_line = src[at..i].contains('\n');
                    if open == b'{' && later_line && column(i) < indent(at) {
                        out.suspect = Some(at);
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

fn hint_for(found: &str, expected: &[&str]) -> Option<String> {
    let word = found.trim_matches('`');
    // Nothing expected in words: the start of a file, where every declaration may come.
    let wants_keyword = expected.is_empty()
        || expected.iter().any(|e| {
            e.starts_with("a declaration")
                || e.starts_with("a system item")
                || (e.starts_with('`')
                    && e.len() > 3
                    && e[1..].chars().all(|c| c.is_ascii_lowercase() || c == '`'))
        });
    if wants_keyword && word.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        if let Some(k) = crate::diagnostics::suggest(word, &KEYWORDS) {
            return Some(format!("did you mean `{k}`?"));
        }
    }
    Some(match found {
        "`<`" | "`>`" => "sets are closed: use `<=` or `>=`".into(),
        "`*`" if expected.contains(&"an expression") => "an operand is missing before `*`".into(),
        "`'`" if expected.contains(&"`;`") => {
            "a new equation starts here: end the previous one with `;`".into()
        }
        "`'`" => "write dynamics as `x1' = …;` inside a `mode`".into(),
        "`(`" if expected == ["`[`"] => "intervals are written `[lo, hi]` (sets are closed)".into(),
        "`}`" if expected.contains(&"`;`") => "add the missing `;` before `}`".into(),
        "`;`" | "`)`" | "`}`" if expected.contains(&"a formula") => {
            format!("{found} comes where a formula is missing: an operator needs its operands (`F goal`, `a U b`)")
        }
        "`{`" if expected.contains(&"a formula") => {
            "specs name regions: declare `region hot = { … };` in the system and write `F hot`"
                .into()
        }
        "`!`" | "`~`"
            if expected
                .iter()
                .any(|e| e.contains("constraint set") || e.contains("region")) =>
        {
            "regions have no complement: write the complement as a union of constraint sets \
             (`{ x1 <= 1 } | { x1 >= 2 }`), or negate in the spec (`!obs U goal`)"
                .into()
        }
        "`&`" if expected.contains(&"`|`") => {
            "a region is a union `A | B`; to intersect, list all constraints in one `{ … }`".into()
        }
        _ => "docs/language.md lists the forms the language accepts".into(),
    })
}
