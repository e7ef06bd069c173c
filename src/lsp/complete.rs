//! Completion and the outline (document symbols).
//!
//! Completion reads where the cursor is from the words before it (skipping comments, counting
//! braces), because the text being typed rarely parses: after `spec s for S =` it offers the
//! regions of `S`, the patterns (the file's and the standard library's, with signatures) and
//! the LTL operators; inside `system S { … }` the names of `S` and the file's constants and
//! the system's keywords; at the top level the item keywords. The names come from the AST of
//! the current text when it parses, else from the same text with the item under the cursor
//! blanked out, else from the last version that parsed.

use super::index::{Index, Sym};
use crate::syntax::ast::{self, Item, SysItem};
use lsp_types::{CompletionItem, CompletionItemKind, DocumentSymbol, SymbolKind};

/// Item keywords of the top level (the ones the parser resumes at).
pub use crate::syntax::error::TOP_KEYWORDS;
/// Keywords inside a system.
pub const SYSTEM_KEYWORDS: [&str; 9] = [
    "state",
    "input",
    "disturbance",
    "const",
    "region",
    "mode",
    "on",
    "in",
    "where",
];
/// LTL operators and constants.
pub const LTL_KEYWORDS: [&str; 10] = ["X", "F", "G", "U", "R", "W", "M", "true", "false", "runs"];

/// Where the cursor is, as far as completion cares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Context {
    /// Between items.
    Top,
    /// After `use`.
    Use,
    /// In the body of a spec of this system.
    Spec(String),
    /// In a pattern's body (its parameters are in scope).
    Pattern(Vec<String>),
    /// Inside `system NAME { … }`.
    System(String),
    /// Inside `abstraction for S { … }` or `controller for S { … }`.
    Settings(String),
}

/// The words (identifiers and the punctuation `{ } ; =`) of `text`, comments skipped, each
/// with its byte offset.
fn words(text: &str) -> Vec<(usize, &str)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if text[i..].starts_with("//") {
            i = text[i..].find('\n').map_or(b.len(), |j| i + j);
        } else if text[i..].starts_with("/*") {
            i = text[i + 2..].find("*/").map_or(b.len(), |j| i + 2 + j + 2);
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((start, &text[start..i]));
        } else {
            if matches!(c, b'{' | b'}' | b';' | b'=' | b'(' | b')') {
                out.push((i, &text[i..i + 1]));
            }
            i += 1;
        }
    }
    out
}

/// The context of a cursor after `before` (the text up to it), and the byte offset where
/// the item the cursor is in starts.
pub fn context(before: &str) -> (Context, Option<usize>) {
    let ws = words(before);
    let mut depth = 0usize;
    // The last item keyword at depth 0, and its index.
    let mut item: Option<usize> = None;
    for (k, (_, w)) in ws.iter().enumerate() {
        match *w {
            "{" => depth += 1,
            "}" => depth = depth.saturating_sub(1),
            ";" if depth == 0 => item = None,
            _ if depth == 0 && TOP_KEYWORDS.contains(w) => item = Some(k),
            _ => {}
        }
    }
    let Some(k) = item else {
        return (Context::Top, None);
    };
    let start = Some(ws[k].0);
    let rest: Vec<&str> = ws[k + 1..].iter().map(|(_, w)| *w).collect();
    let ctx = match (ws[k].1, rest.as_slice()) {
        ("use", _) => Context::Use,
        ("spec", [_, "for", sys, "=", ..]) => Context::Spec(sys.to_string()),
        ("pattern", [_, "(", ps @ ..]) if ps.contains(&"=") => Context::Pattern(
            ps.iter()
                .take_while(|w| **w != ")")
                .map(|w| w.to_string())
                .collect(),
        ),
        ("system", [sys, "{", ..]) if depth > 0 => Context::System(sys.to_string()),
        ("abstraction" | "controller", ["for", sys, "{", ..]) if depth > 0 => {
            Context::Settings(sys.to_string())
        }
        _ => Context::Top,
    };
    (ctx, start)
}

/// The text with the item that starts at `start` (up to the next item keyword at the top
/// level, or the end) replaced by spaces, so that the rest parses while it is being typed.
pub fn blank_item(text: &str, start: usize) -> String {
    let ws = words(&text[start..]);
    let mut depth = 0usize;
    let mut end = text.len();
    for (k, (at, w)) in ws.iter().enumerate() {
        match *w {
            "{" => depth += 1,
            "}" => depth = depth.saturating_sub(1),
            _ if k > 0 && depth == 0 && TOP_KEYWORDS.contains(w) => {
                end = start + at;
                break;
            }
            _ => {}
        }
    }
    let mut out = text[..start].to_string();
    out.extend(
        text[start..end]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' }),
    );
    out.push_str(&text[end..]);
    out
}

fn item(label: &str, kind: CompletionItemKind, detail: String) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail),
        ..CompletionItem::default()
    }
}

/// The completions at a cursor in `ctx`, with the names of `index`.
pub fn completions(ctx: &Context, index: Option<&Index>) -> Vec<CompletionItem> {
    let defs: Vec<&Sym> = index
        .map(|ix| {
            ix.occurrences
                .iter()
                .filter(|o| o.is_def)
                .map(|o| &o.sym)
                .collect()
        })
        .unwrap_or_default();
    let mut out = Vec::new();
    let kw = |out: &mut Vec<CompletionItem>, list: &[&str]| {
        for k in list {
            out.push(item(k, CompletionItemKind::KEYWORD, "keyword".to_string()));
        }
    };
    match ctx {
        Context::Top => kw(&mut out, &TOP_KEYWORDS),
        Context::Use => {
            out.push(item(
                "std",
                CompletionItemKind::MODULE,
                "the standard library".into(),
            ));
            for (m, _) in crate::sema::stdlib::MODULES {
                out.push(item(
                    &format!("std::{m}"),
                    CompletionItemKind::MODULE,
                    "module".into(),
                ));
            }
        }
        Context::Spec(_) | Context::Pattern(_) => {
            let sys = match ctx {
                Context::Spec(s) => s.as_str(),
                _ => "",
            };
            if let Context::Pattern(ps) = ctx {
                for p in ps {
                    out.push(item(p, CompletionItemKind::VARIABLE, "parameter".into()));
                }
            }
            for s in &defs {
                match s {
                    Sym::Region(s2, r) if s2 == sys => out.push(item(
                        r,
                        CompletionItemKind::VARIABLE,
                        format!("region of `{sys}`"),
                    )),
                    Sym::Pattern(p) => {
                        out.push(item(p, CompletionItemKind::FUNCTION, "pattern".into()))
                    }
                    _ => {}
                }
            }
            std_patterns(index, &mut out);
            kw(&mut out, &LTL_KEYWORDS);
        }
        Context::System(sys) | Context::Settings(sys) => {
            for s in &defs {
                let (name, kind, what) = match s {
                    Sym::Region(s2, r) if s2 == sys => (r, CompletionItemKind::VARIABLE, "region"),
                    Sym::Mode(s2, m) if s2 == sys => (m, CompletionItemKind::ENUM_MEMBER, "mode"),
                    Sym::Var(s2, v) if s2 == sys => (v, CompletionItemKind::VARIABLE, "variable"),
                    Sym::Const(Some(s2), c) if s2 == sys => {
                        (c, CompletionItemKind::CONSTANT, "constant")
                    }
                    Sym::Const(None, c) => {
                        (c, CompletionItemKind::CONSTANT, "constant of the file")
                    }
                    _ => continue,
                };
                out.push(item(name, kind, what.to_string()));
            }
            if matches!(ctx, Context::System(_)) {
                kw(&mut out, &SYSTEM_KEYWORDS);
            }
        }
    }
    out
}

/// Every pattern of the standard library, with its signature and whether it needs a `use`.
fn std_patterns(index: Option<&Index>, out: &mut Vec<CompletionItem>) {
    for (m, _) in crate::sema::stdlib::MODULES {
        let Some(pats) = crate::sema::stdlib::patterns(m) else {
            continue;
        };
        let used = index.is_some_and(|ix| ix.modules.contains(m));
        for (name, def) in pats {
            let sig = format!("{name}({})", def.params.join(", "));
            let detail = if used {
                format!("{sig} — std::{m}")
            } else {
                format!("{sig} — needs `use std::{m};`")
            };
            out.push(item(name, CompletionItemKind::FUNCTION, detail));
        }
    }
}

#[allow(
    deprecated,
    reason = "`DocumentSymbol::deprecated` must be written, as `None`"
)]
fn symbol(
    name: &str,
    detail: &str,
    kind: SymbolKind,
    range: lsp_types::Range,
    sel: lsp_types::Range,
    children: Vec<DocumentSymbol>,
) -> DocumentSymbol {
    DocumentSymbol {
        name: name.to_string(),
        detail: Some(detail.to_string()),
        kind,
        tags: None,
        deprecated: None,
        range,
        selection_range: sel,
        children: (!children.is_empty()).then_some(children),
    }
}

/// The outline of a parsed file: its items, and a system's declarations under it.
pub fn outline(
    file: &ast::File,
    range: &dyn Fn(crate::diagnostics::Span) -> lsp_types::Range,
) -> Vec<DocumentSymbol> {
    let mut out = Vec::new();
    for it in &file.items {
        let (name, detail, kind, span, sel, children) = match it {
            Item::Use(u) => {
                let p: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
                (
                    p.join("::"),
                    "use",
                    SymbolKind::MODULE,
                    u.span,
                    u.span,
                    Vec::new(),
                )
            }
            Item::Const(c) => (
                c.name.name.clone(),
                "const",
                SymbolKind::CONSTANT,
                c.span,
                c.name.span,
                Vec::new(),
            ),
            Item::Pattern(p) => (
                p.name.name.clone(),
                "pattern",
                SymbolKind::FUNCTION,
                p.span,
                p.name.span,
                Vec::new(),
            ),
            Item::Spec(s) => (
                s.name.name.clone(),
                "spec",
                SymbolKind::EVENT,
                s.span,
                s.name.span,
                Vec::new(),
            ),
            Item::Abstraction(b) => (
                format!("abstraction for {}", b.system.name),
                "settings",
                SymbolKind::NAMESPACE,
                b.span,
                b.kw_span,
                Vec::new(),
            ),
            Item::Controller(b) => (
                format!("controller for {}", b.system.name),
                "settings",
                SymbolKind::NAMESPACE,
                b.span,
                b.kw_span,
                Vec::new(),
            ),
            Item::System(s) => {
                let ch = system_children(s, range);
                (
                    s.name.name.clone(),
                    "system",
                    SymbolKind::CLASS,
                    s.span,
                    s.name.span,
                    ch,
                )
            }
        };
        out.push(symbol(
            &name,
            detail,
            kind,
            range(span),
            range(sel),
            children,
        ));
    }
    out
}

/// The declarations of a system, for the outline.
fn system_children(
    s: &ast::SystemDecl,
    range: &dyn Fn(crate::diagnostics::Span) -> lsp_types::Range,
) -> Vec<DocumentSymbol> {
    let mut ch = Vec::new();
    for si in &s.items {
        match si {
            SysItem::State(v) | SysItem::Input(v) | SysItem::Disturbance(v) => {
                for d in &v.vars {
                    ch.push(symbol(
                        &d.name.name,
                        "variable",
                        SymbolKind::VARIABLE,
                        range(v.span),
                        range(d.name.span),
                        Vec::new(),
                    ));
                }
            }
            SysItem::Switch(w) => ch.push(symbol(
                &w.name.name,
                "discrete input",
                SymbolKind::ENUM,
                range(w.span),
                range(w.name.span),
                Vec::new(),
            )),
            SysItem::Const(c) | SysItem::Sample(c) => ch.push(symbol(
                &c.name.name,
                "const",
                SymbolKind::CONSTANT,
                range(c.span),
                range(c.name.span),
                Vec::new(),
            )),
            SysItem::Region(r) => ch.push(symbol(
                &r.name.name,
                "region",
                SymbolKind::OBJECT,
                range(r.span),
                range(r.name.span),
                Vec::new(),
            )),
            SysItem::Mode(m) => ch.push(symbol(
                &m.name.name,
                "mode",
                SymbolKind::METHOD,
                range(m.span),
                range(m.name.span),
                Vec::new(),
            )),
        }
    }
    ch
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_context_is_read_from_the_words_before_the_cursor() {
        assert_eq!(
            context("spec s for sys = F ").0,
            Context::Spec("sys".into())
        );
        assert_eq!(
            context("system a { region r = { x <= 1 }; ").0,
            Context::System("a".into())
        );
        assert_eq!(context("system a { } // spec x for y =\n").0, Context::Top);
        assert_eq!(context("use std::").0, Context::Use);
        assert_eq!(
            context("pattern p(a, b) = F ").0,
            Context::Pattern(vec!["a".into(), "b".into()])
        );
        let text = "system a { }\nspec s for a = F \nspec t for a = F b;\n";
        let (_, start) = context(&text[..30]);
        let blank = blank_item(text, start.unwrap_or(0));
        assert_eq!(blank.len(), text.len());
        assert!(blank.contains("spec t") && !blank.contains("spec s"));
    }
}
