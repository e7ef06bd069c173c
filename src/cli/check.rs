//! `pwac check FILE`: run the front end and every check of the specs that needs no
//! abstraction ([`crate::synthesis::validate`]: co-safety, propositions, `paper` semantics on
//! a formula), print the diagnostics to stderr, and exit 0 (no error) or 1 (diagnosed errors,
//! or an unreadable file).
//!
//! `pwac compile` runs the same spec checks through [`spec_errors`] before it builds or
//! writes anything, so that a file `check` accepts is not rejected by `compile` for a reason
//! `check` could have seen.

use super::{SemanticsArg, EXIT_INPUT, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::render_plain;
use crate::model::Semantics;
use crate::synthesis::{SpecError, SynthesisError};

/// Runs `pwac check`; returns the exit code.
pub fn run(args: &super::CheckArgs) -> i32 {
    match crate::lower::compile_file(&args.file) {
        Ok((program, source)) => {
            let name = args.file.display().to_string();
            eprint!("{}", crate::sema::lint::render_warnings(&name, &source));
            let errors = spec_errors(&program, None, None, &name, &source);
            if errors.is_empty() {
                return EXIT_OK;
            }
            for (e, _) in &errors {
                eprint!("{e}");
            }
            summary(args, errors.len());
            EXIT_INPUT
        }
        Err(e) => {
            eprint!("{}", e.render(&args.file.display().to_string()));
            summary(args, e.diagnostics.len());
            EXIT_INPUT
        }
    }
}

/// The spec checks of [`crate::synthesis::validate`] on the specs named `only` (all when
/// `None`) under `--semantics` `forced`, rendered against the source, each with its exit code:
/// a `paper` forced on the command line onto a formula is a usage error (2), everything else
/// is an error of the input (1).
pub fn spec_errors(
    program: &crate::model::Program,
    only: Option<&str>,
    forced: Option<SemanticsArg>,
    name: &str,
    source: &str,
) -> Vec<(String, i32)> {
    let forced_semantics = forced.map(|s| match s {
        SemanticsArg::Paper => Semantics::Paper,
        SemanticsArg::Game => Semantics::Game,
    });
    crate::synthesis::validate(program, only, forced_semantics)
        .iter()
        .map(|e| {
            let code = match e {
                SpecError::Synthesis(SynthesisError::PaperNeedsRuns { .. }) if forced.is_some() => {
                    EXIT_USAGE
                }
                _ => EXIT_INPUT,
            };
            (render_plain(e, name, source), code)
        })
        .collect()
}

/// The last line: how many errors the file has.
fn summary(args: &super::CheckArgs, n: usize) {
    eprintln!(
        "error: `{}` has {n} error{}",
        args.file.display(),
        if n == 1 { "" } else { "s" }
    );
}
