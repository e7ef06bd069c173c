//! `pwac lsp`: a Language Server Protocol server over stdio (docs/editor.md), on
//! `lsp-server` and `lsp-types`.
//!
//! It keeps the open documents, and for each the [`analysis::Analysis`] of its current text
//! (the front end and the spec checks of `pwac check`, so the same diagnostics) and of the
//! last text that parsed (for completion while a line is half-typed). Changes are debounced:
//! a document is analysed [`DEBOUNCE`] after its last change, or at once when a request needs
//! it, and its diagnostics are published then.
//!
//! Rooms: positions (`text.rs`), the analysis and its diagnostics (`analysis.rs`), the names
//! of a file (`index.rs`), definitions and references (`nav.rs`), hovers (`hover.rs`),
//! completion and the outline (`complete.rs`).

pub mod analysis;
pub mod complete;
pub mod hover;
pub mod index;
pub mod nav;
pub mod text;

use analysis::Analysis;
use lsp_server::{Connection, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{self as note, Notification as _};
use lsp_types::request::{self as req, Request as _};
use lsp_types::{
    CompletionOptions, HoverContents, HoverProviderCapability, MarkupContent, MarkupKind, OneOf,
    ServerCapabilities, TextDocumentSyncCapability, TextDocumentSyncKind, Url,
};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How long after the last change a document is analysed: typing faster than this analyses
/// once, at the end.
pub const DEBOUNCE: Duration = Duration::from_millis(15);

/// An error of the connection (the client went away, or sent what is not JSON-RPC).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error("the language client's connection failed: {0}")]
#[diagnostic(code(pwac::lsp::connection))]
pub struct LspError(String);

fn err(e: impl std::fmt::Display) -> LspError {
    LspError(e.to_string())
}

/// Why a message got no ordinary answer.
enum Answer {
    /// The connection failed: the server stops.
    Failed(LspError),
    /// The message was not understood: an error response, and the server goes on.
    Refused(lsp_server::ErrorCode, String),
}

impl Answer {
    fn failed(e: serde_json::Error) -> Answer {
        Answer::Failed(err(e))
    }
}

/// The parameters of a message.
fn params<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<T, Answer> {
    serde_json::from_value(v)
        .map_err(|e| Answer::Refused(lsp_server::ErrorCode::InvalidParams, e.to_string()))
}

/// One open document.
struct Doc {
    version: i32,
    text: String,
    /// The analysis of `text`, when it is up to date.
    current: Option<Analysis>,
    /// The names of the last text that parsed.
    parsed: Option<index::Index>,
    /// When to analyse, after a change.
    due: Option<Instant>,
}

/// The server's state.
struct Server {
    conn: Connection,
    docs: BTreeMap<Url, Doc>,
}

/// The capabilities the server announces.
pub fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![":".into(), "(".into()]),
            ..CompletionOptions::default()
        }),
        ..ServerCapabilities::default()
    }
}

/// Runs the server on stdin and stdout until the client asks it to exit.
pub fn run() -> Result<(), LspError> {
    let (conn, io) = Connection::stdio();
    let caps = serde_json::to_value(capabilities()).map_err(err)?;
    conn.initialize(caps).map_err(err)?;
    let mut server = Server {
        conn,
        docs: BTreeMap::new(),
    };
    server.main_loop()?;
    drop(server);
    io.join().map_err(err)
}

impl Server {
    fn main_loop(&mut self) -> Result<(), LspError> {
        loop {
            let due = self.docs.values().filter_map(|d| d.due).min();
            let msg = match due {
                None => match self.conn.receiver.recv() {
                    Ok(m) => Some(m),
                    Err(_) => return Ok(()),
                },
                Some(t) => {
                    let wait = t.saturating_duration_since(Instant::now());
                    match self.conn.receiver.recv_timeout(wait) {
                        Ok(m) => Some(m),
                        Err(crossbeam_timeout) if crossbeam_timeout.is_timeout() => None,
                        Err(_) => return Ok(()),
                    }
                }
            };
            match msg {
                None => self.analyse_due()?,
                Some(Message::Request(r)) => {
                    if self.conn.handle_shutdown(&r).map_err(err)? {
                        return Ok(());
                    }
                    self.request(r)?;
                }
                Some(Message::Notification(n)) => {
                    if n.method == note::Exit::METHOD {
                        return Ok(());
                    }
                    self.notification(n)?;
                }
                Some(Message::Response(_)) => {}
            }
        }
    }

    /// Analyses the documents whose debounce has passed.
    fn analyse_due(&mut self) -> Result<(), LspError> {
        let now = Instant::now();
        let due: Vec<Url> = self
            .docs
            .iter()
            .filter(|(_, d)| d.due.is_some_and(|t| t <= now))
            .map(|(u, _)| u.clone())
            .collect();
        for uri in due {
            self.analyse(&uri)?;
        }
        Ok(())
    }

    /// Brings the analysis of `uri` up to date, publishing its diagnostics if it changed.
    fn analyse(&mut self, uri: &Url) -> Result<(), LspError> {
        let Some(doc) = self.docs.get_mut(uri) else {
            return Ok(());
        };
        doc.due = None;
        if doc.current.is_some() {
            return Ok(());
        }
        let a = Analysis::new(uri, doc.text.clone());
        let params = lsp_types::PublishDiagnosticsParams::new(
            uri.clone(),
            a.diagnostics.clone(),
            Some(doc.version),
        );
        if a.index.is_some() {
            doc.parsed.clone_from(&a.index);
        }
        doc.current = Some(a);
        let n = Notification::new(note::PublishDiagnostics::METHOD.to_string(), params);
        self.conn.sender.send(n.into()).map_err(err)
    }

    fn notification(&mut self, n: Notification) -> Result<(), LspError> {
        match self.notified(n) {
            Ok(()) | Err(Answer::Refused(..)) => Ok(()),
            Err(Answer::Failed(e)) => Err(e),
        }
    }

    /// Handles a notification; one with malformed parameters is ignored (a notification has
    /// no answer to carry an error).
    fn notified(&mut self, n: Notification) -> Result<(), Answer> {
        match n.method.as_str() {
            note::DidOpenTextDocument::METHOD => {
                let p: lsp_types::DidOpenTextDocumentParams = params(n.params)?;
                let doc = Doc {
                    version: p.text_document.version,
                    text: p.text_document.text,
                    current: None,
                    parsed: None,
                    due: None,
                };
                let uri = p.text_document.uri;
                self.docs.insert(uri.clone(), doc);
                // A file just opened is shown at once.
                self.analyse(&uri).map_err(Answer::Failed)?;
            }
            note::DidChangeTextDocument::METHOD => {
                let p: lsp_types::DidChangeTextDocumentParams = params(n.params)?;
                if let Some(doc) = self.docs.get_mut(&p.text_document.uri) {
                    // Full sync: the last change holds the whole text.
                    if let Some(c) = p.content_changes.into_iter().last() {
                        doc.text = c.text;
                    }
                    doc.version = p.text_document.version;
                    doc.current = None;
                    doc.due = Some(Instant::now() + DEBOUNCE);
                }
            }
            note::DidCloseTextDocument::METHOD => {
                let p: lsp_types::DidCloseTextDocumentParams = params(n.params)?;
                self.docs.remove(&p.text_document.uri);
                let clear =
                    lsp_types::PublishDiagnosticsParams::new(p.text_document.uri, Vec::new(), None);
                let n = Notification::new(note::PublishDiagnostics::METHOD.to_string(), clear);
                self.conn
                    .sender
                    .send(n.into())
                    .map_err(|e| Answer::Failed(err(e)))?;
            }
            _ => {}
        }
        Ok(())
    }

    /// The up-to-date analysis of `uri`.
    fn doc(&mut self, uri: &Url) -> Result<Option<&Doc>, LspError> {
        self.analyse(uri)?;
        Ok(self.docs.get(uri))
    }

    fn request(&mut self, r: Request) -> Result<(), LspError> {
        let id = r.id.clone();
        match self.answer(r) {
            Ok(result) => self.respond(id, result),
            Err(Answer::Failed(e)) => Err(e),
            Err(Answer::Refused(code, message)) => {
                let resp = Response::new_err(id, code as i32, message);
                self.conn.sender.send(resp.into()).map_err(err)
            }
        }
    }

    /// The result of a request.
    fn answer(&mut self, r: Request) -> Result<serde_json::Value, Answer> {
        let result = match r.method.as_str() {
            req::HoverRequest::METHOD => {
                let p: lsp_types::HoverParams = params(r.params)?;
                let tp = p.text_document_position_params;
                self.hover(&tp.text_document.uri, tp.position)
                    .map_err(Answer::Failed)?
            }
            req::GotoDefinition::METHOD => {
                let p: lsp_types::GotoDefinitionParams = params(r.params)?;
                let tp = p.text_document_position_params;
                let uri = tp.text_document.uri;
                let loc = self
                    .doc(&uri)
                    .map_err(Answer::Failed)?
                    .and_then(|d| d.current.as_ref())
                    .and_then(|a| nav::definition(a, &uri, tp.position));
                serde_json::to_value(loc.map(lsp_types::GotoDefinitionResponse::Scalar))
                    .map_err(Answer::failed)?
            }
            req::References::METHOD => {
                let p: lsp_types::ReferenceParams = params(r.params)?;
                let tp = p.text_document_position;
                let uri = tp.text_document.uri;
                let decl = p.context.include_declaration;
                let locs = self
                    .doc(&uri)
                    .map_err(Answer::Failed)?
                    .and_then(|d| d.current.as_ref())
                    .map(|a| nav::references(a, &uri, tp.position, decl));
                serde_json::to_value(locs).map_err(Answer::failed)?
            }
            req::DocumentSymbolRequest::METHOD => {
                let p: lsp_types::DocumentSymbolParams = params(r.params)?;
                let syms = self
                    .doc(&p.text_document.uri)
                    .map_err(Answer::Failed)?
                    .and_then(|d| {
                        let a = d.current.as_ref()?;
                        let ast = a.stages.ast.as_ref()?;
                        Some(complete::outline(ast, &|s| a.range(s)))
                    });
                serde_json::to_value(syms.map(lsp_types::DocumentSymbolResponse::Nested))
                    .map_err(Answer::failed)?
            }
            req::Completion::METHOD => {
                let p: lsp_types::CompletionParams = params(r.params)?;
                let tp = p.text_document_position;
                let items = self
                    .completion(&tp.text_document.uri, tp.position)
                    .map_err(Answer::Failed)?;
                serde_json::to_value(items.map(lsp_types::CompletionResponse::Array))
                    .map_err(Answer::failed)?
            }
            _ => {
                return Err(Answer::Refused(
                    lsp_server::ErrorCode::MethodNotFound,
                    format!("pwac lsp does not handle `{}`", r.method),
                ))
            }
        };
        Ok(result)
    }

    fn respond(&self, id: RequestId, result: serde_json::Value) -> Result<(), LspError> {
        let resp = Response {
            id,
            result: Some(result),
            error: None,
        };
        self.conn.sender.send(resp.into()).map_err(err)
    }

    fn hover(
        &mut self,
        uri: &Url,
        pos: lsp_types::Position,
    ) -> Result<serde_json::Value, LspError> {
        let h = self
            .doc(uri)?
            .and_then(|d| d.current.as_ref())
            .and_then(|a| {
                let (_, sym, span) = nav::symbol_at(a, pos)?;
                let text = hover::hover(a, &sym)?;
                Some(lsp_types::Hover {
                    contents: HoverContents::Markup(MarkupContent {
                        kind: MarkupKind::Markdown,
                        value: text,
                    }),
                    range: Some(a.range(span)),
                })
            });
        serde_json::to_value(h).map_err(err)
    }

    fn completion(
        &mut self,
        uri: &Url,
        pos: lsp_types::Position,
    ) -> Result<Option<Vec<lsp_types::CompletionItem>>, LspError> {
        let Some(doc) = self.doc(uri)? else {
            return Ok(None);
        };
        let Some(a) = doc.current.as_ref() else {
            return Ok(None);
        };
        let at = a.offset(pos);
        let (ctx, start) = complete::context(&a.src()[..at]);
        let items = if a.index.is_some() {
            complete::completions(&ctx, a.index.as_ref())
        } else {
            let blanked = start.map(|s| complete::blank_item(a.src(), s));
            let fresh = blanked.and_then(|t| {
                crate::syntax::parse_file(&t)
                    .ok()
                    .map(|f| index::Index::new(&f, &t))
            });
            let ix = fresh.as_ref().or(doc.parsed.as_ref());
            complete::completions(&ctx, ix)
        };
        Ok(Some(items))
    }
}
