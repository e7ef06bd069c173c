//! One entry per output format: the files a format writes for a system's abstraction
//! (`<system>.abstraction.<ext>`) and for each spec's automaton and controller
//! (`<system>.<spec>.<kind>.<ext>`, `<system>.<spec>.svg`), with their contents.
//!
//! The command line asks [`files`] for each format of `--emit`, in the order of
//! [`Format::ALL`], and writes what it gets; it knows nothing of a format but its flag. A new
//! format is a variant of [`Format`], its suffixes and its function here.

use super::abstraction::{abstraction_dot, write_abstraction_json, AbstractionEmitOptions};
use super::controller::Provenance;
use crate::abstraction::Abstraction;
use crate::ltl::Automaton;
use crate::model::System;
use crate::polytope::{PolytopeError, SplitPolicy};
use crate::synthesis::Controller;

/// The output formats of `pwac compile`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// JSON (docs/formats.md).
    Json,
    /// Graphviz DOT.
    Dot,
    /// SVG pictures of the controllers (1-D and 2-D systems).
    Svg,
}

impl Format {
    /// Every format, in the order their files are written.
    pub const ALL: [Format; 3] = [Format::Json, Format::Dot, Format::Svg];

    /// The suffixes of the files the format writes per spec (after `<system>.<spec>.`).
    pub fn spec_suffixes(self) -> &'static [&'static str] {
        match self {
            Format::Json => &["automaton.json", "controller.json"],
            Format::Dot => &["automaton.dot", "controller.dot"],
            Format::Svg => &["svg"],
        }
    }
}

/// What the files are about.
#[derive(Debug, Clone, Copy)]
pub enum Subject<'a> {
    /// A system's abstraction.
    Abstraction {
        /// The system.
        sys: &'a System,
        /// The split policy it was built with.
        split: &'a SplitPolicy,
        /// The abstraction.
        abs: &'a Abstraction,
        /// Options of the abstraction's JSON.
        opts: AbstractionEmitOptions<'a>,
    },
    /// One spec's automaton and controller on the abstraction.
    Spec {
        /// The system.
        sys: &'a System,
        /// The abstraction the controller reads.
        abs: &'a Abstraction,
        /// The spec's name.
        spec: &'a str,
        /// Its automaton.
        dfa: &'a Automaton,
        /// Its controller.
        controller: &'a Controller,
        /// Its formula and settings, for the controller file's fingerprints.
        provenance: Option<&'a Provenance>,
    },
}

/// Writes a file's bytes to a sink; the error is the reason, without the path.
pub type Writer<'a> = Box<dyn FnOnce(&mut dyn std::io::Write) -> Result<(), String> + 'a>;

/// The contents of one output file.
pub enum Contents<'a> {
    /// The whole text.
    Text(String),
    /// Written piece by piece when the sink asks (the abstraction's JSON of a large order
    /// would cost GBs in memory).
    Stream(Writer<'a>),
    /// The format has no file for this subject; the note says why (to be said once).
    Skipped(String),
}

impl std::fmt::Debug for Contents<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Contents::Text(t) => write!(f, "Text({} bytes)", t.len()),
            Contents::Stream(_) => write!(f, "Stream"),
            Contents::Skipped(n) => write!(f, "Skipped({n:?})"),
        }
    }
}

/// One output file: its name in the output directory and its contents.
#[derive(Debug)]
pub struct File<'a> {
    /// The file name (`<system>.abstraction.json`, …).
    pub name: String,
    /// The contents.
    pub contents: Contents<'a>,
}

/// The files of `format` for `subject`, in the order they are written.
pub fn files<'a>(format: Format, subject: &Subject<'a>) -> Result<Vec<File<'a>>, PolytopeError> {
    match format {
        Format::Json => Ok(json(subject)),
        Format::Dot => Ok(dot(subject)),
        Format::Svg => svg(subject),
    }
}

fn file<'a>(name: String, contents: Contents<'a>) -> File<'a> {
    File { name, contents }
}

/// `<system>.abstraction.json` (streamed), or `<system>.<spec>.automaton.json` and
/// `<system>.<spec>.controller.json`.
fn json<'a>(subject: &Subject<'a>) -> Vec<File<'a>> {
    match *subject {
        Subject::Abstraction {
            sys,
            split,
            abs,
            opts,
        } => vec![file(
            format!("{}.abstraction.json", sys.name),
            Contents::Stream(Box::new(move |w: &mut dyn std::io::Write| {
                write_abstraction_json(w, sys, split, abs, opts)
            })),
        )],
        Subject::Spec {
            sys,
            abs,
            spec,
            dfa,
            controller,
            provenance,
        } => vec![
            file(
                format!("{}.{spec}.automaton.json", sys.name),
                Contents::Text(super::layout::to_string(&super::to_value(&spec_automaton(
                    dfa, spec, provenance,
                )))),
            ),
            file(
                format!("{}.{spec}.controller.json", sys.name),
                Contents::Text(super::controller::controller_json(
                    controller, sys, abs, provenance,
                )),
            ),
        ],
    }
}

/// The automaton file of a spec: the automaton, named by its spec, with the spec's formula
/// (normalised and as written) when known, so that a review of the file alone reads the edit.
fn spec_automaton(
    dfa: &Automaton,
    spec: &str,
    provenance: Option<&Provenance>,
) -> crate::document::AutomatonDoc {
    let mut doc = super::automaton::automaton_doc(dfa);
    doc.spec = Some(spec.to_string());
    doc.formula = provenance.map(|p| p.formula.clone());
    doc.formula_written = provenance.and_then(|p| p.written.clone());
    doc
}

/// `<system>.abstraction.dot`, or `<system>.<spec>.automaton.dot` and
/// `<system>.<spec>.controller.dot`.
fn dot<'a>(subject: &Subject<'a>) -> Vec<File<'a>> {
    match *subject {
        Subject::Abstraction { sys, abs, .. } => vec![file(
            format!("{}.abstraction.dot", sys.name),
            Contents::Text(abstraction_dot(sys, abs)),
        )],
        Subject::Spec {
            sys,
            abs,
            spec,
            dfa,
            controller,
            ..
        } => vec![
            file(
                format!("{}.{spec}.automaton.dot", sys.name),
                Contents::Text(super::automaton::automaton_dot(dfa)),
            ),
            file(
                format!("{}.{spec}.controller.dot", sys.name),
                Contents::Text(super::controller::controller_dot(controller, abs)),
            ),
        ],
    }
}

/// `<system>.<spec>.svg`, the controller's picture (none for the abstraction, and none for
/// systems of more than two state variables).
fn svg<'a>(subject: &Subject<'a>) -> Result<Vec<File<'a>>, PolytopeError> {
    let Subject::Spec {
        sys,
        abs,
        spec,
        controller,
        ..
    } = *subject
    else {
        return Ok(Vec::new());
    };
    let name = format!("{}.{spec}.svg", sys.name);
    Ok(vec![match super::svg::controller_svg(sys, abs, controller)? {
        Some(svg) => file(name, Contents::Text(svg)),
        None => file(
            name,
            Contents::Skipped(format!(
                "no SVG for `{}`: pictures are drawn for 1-D and 2-D systems only, it has {} state variables",
                sys.name,
                sys.state_vars.len()
            )),
        ),
    }])
}
