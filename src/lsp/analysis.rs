//! One version of a document, analysed: the front end's [`crate::lower::stages`] (the
//! function `pwac check` runs through `compile_str`), then, as `pwac check` does once the
//! front end succeeds, the warnings ([`crate::sema::lint`]) and the spec checks that need no
//! abstraction ([`crate::synthesis::validate()`]: co-safety, propositions, `paper` semantics).
//! The diagnostics are converted to LSP's with the same codes, severities, spans and help.

use super::index::Index;
use super::text::LineIndex;
use crate::diagnostics::Span;
use crate::lower::Stages;
use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Url,
};

/// A document's text and everything the server knows about it.
#[derive(Debug)]
pub struct Analysis {
    /// The text as the client sent it.
    pub text: String,
    /// The byte length of a leading byte-order mark, which the front end does not see (as
    /// `pwac check`, which strips it): spans of the front end are shifted by it.
    pub base: usize,
    /// Line starts of `text`.
    pub lines: LineIndex,
    /// What the front end produced.
    pub stages: Stages,
    /// The names of the AST (`None` when the text does not parse).
    pub index: Option<Index>,
    /// The diagnostics, converted.
    pub diagnostics: Vec<Diagnostic>,
}

impl Analysis {
    /// Analyses `text`, the content of `uri`.
    pub fn new(uri: &Url, text: String) -> Analysis {
        let base = if text.starts_with('\u{FEFF}') { 3 } else { 0 };
        let lines = LineIndex::new(&text);
        let src = &text[base..];
        let stages = crate::lower::stages(src);
        let index = stages.ast.as_ref().map(|a| Index::new(a, src));
        let mut a = Analysis {
            base,
            lines,
            stages,
            index,
            diagnostics: Vec::new(),
            text,
        };
        a.diagnostics = a.convert_all(uri);
        a
    }

    /// The source the front end saw (without the byte-order mark).
    pub fn src(&self) -> &str {
        &self.text[self.base..]
    }

    /// The LSP range of a front-end span.
    pub fn range(&self, span: Span) -> lsp_types::Range {
        let s = Span::new(span.start + self.base, span.end + self.base);
        self.lines.range(&self.text, s)
    }

    /// The front-end offset (BOM excluded) of an LSP position.
    pub fn offset(&self, pos: lsp_types::Position) -> usize {
        self.lines.offset(&self.text, pos).saturating_sub(self.base)
    }

    fn convert_all(&self, uri: &Url) -> Vec<Diagnostic> {
        let mut out: Vec<Diagnostic> = Vec::new();
        for d in &self.stages.diagnostics {
            self.convert(uri, d.as_ref(), &mut out);
        }
        if let (Some(program), Some(ast)) = (&self.stages.program, &self.stages.ast) {
            for w in crate::sema::lint::lint(ast) {
                self.convert(uri, &w, &mut out);
            }
            for e in crate::synthesis::validate(program, None, None) {
                self.convert(uri, &e, &mut out);
            }
        }
        out
    }

    /// One diagnostic (and the ones it relates, each its own) in LSP's terms: the range of
    /// its primary label (the first when none is marked; the file's start when it has none),
    /// the message with the label and the help on their own lines, the other labels as
    /// related information.
    fn convert(&self, uri: &Url, d: &dyn miette::Diagnostic, out: &mut Vec<Diagnostic>) {
        let labels: Vec<miette::LabeledSpan> = d.labels().map(|l| l.collect()).unwrap_or_default();
        let primary = labels
            .iter()
            .position(|l| l.primary())
            .or(if labels.is_empty() { None } else { Some(0) });
        let span_of = |l: &miette::LabeledSpan| Span::new(l.offset(), l.offset() + l.len());
        let range = primary.map_or_else(lsp_types::Range::default, |i| {
            self.range(span_of(&labels[i]))
        });
        let mut message = d.to_string();
        if let Some(text) = primary.and_then(|i| labels[i].label()) {
            message.push_str(&format!("\n{text}"));
        }
        if let Some(help) = d.help() {
            message.push_str(&format!("\nhelp: {help}"));
        }
        let related: Vec<DiagnosticRelatedInformation> = labels
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != primary)
            .map(|(_, l)| DiagnosticRelatedInformation {
                location: Location::new(uri.clone(), self.range(span_of(l))),
                message: l.label().unwrap_or("here").to_string(),
            })
            .collect();
        let severity = match d.severity() {
            Some(miette::Severity::Warning) => DiagnosticSeverity::WARNING,
            Some(miette::Severity::Advice) => DiagnosticSeverity::HINT,
            Some(miette::Severity::Error) | None => DiagnosticSeverity::ERROR,
        };
        out.push(Diagnostic {
            range,
            severity: Some(severity),
            code: d.code().map(|c| NumberOrString::String(c.to_string())),
            source: Some("pwac".to_string()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..Diagnostic::default()
        });
        if let Some(rel) = d.related() {
            for r in rel {
                self.convert(uri, r, out);
            }
        }
    }
}
