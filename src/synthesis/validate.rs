//! The checks of a program's specs that need no abstraction: the ones that would otherwise
//! fail only after an abstraction has been built (and written).
//!
//! They live here, not in the front end, because they need both the model and `ltl`, and the
//! layers forbid `sema` and `lower` to import `ltl` (ARCHITECTURE.md); `synthesis` is the
//! lowest module above both. `pwac check` and `pwac compile` call [`validate`] before anything
//! is built or written, so that both commands reject the same files with the same codes.
//!
//! Checked, per spec, in the program's order:
//! - an LTL spec is syntactically co-safe, or in one of the classes beyond that the games
//!   solve (safety, recurrence, persistence and their conjunctions, [`crate::ltl::fragment`]),
//!   and its propositions fit the automaton ([`crate::ltl::check_spec`]);
//! - the semantics the spec will be synthesised under can read it: `paper` needs a region
//!   automaton (`runs { … }`), whether `paper` comes from the command line or from the file's
//!   `controller for S { semantics paper; }` block.

use super::SynthesisError;
use crate::ltl::LtlError;
use crate::model::{Program, Semantics, Spec, SpecBody, System};

/// A problem of a spec found before any abstraction is built.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum SpecError {
    /// The formula cannot be translated (not co-safe, too many propositions, …).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Ltl(#[from] LtlError),
    /// The spec's semantics cannot read it (`pwac::synthesis::paper_needs_runs`).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Synthesis(#[from] SynthesisError),
}

/// The semantics a spec is synthesised under: `forced` (the command line's `--semantics`),
/// then the file's `controller` block, then `paper` for region automata and `game` for
/// formulas.
pub fn semantics_of(forced: Option<Semantics>, sys: &System, spec: &Spec) -> Semantics {
    match (forced, sys.controller.semantics) {
        (Some(s), _) | (None, Some(s)) => s,
        (None, None) => match spec.body {
            SpecBody::Runs(_) => Semantics::Paper,
            SpecBody::Ltl(_) => Semantics::Game,
        },
    }
}

/// Runs every check of the specs that needs no abstraction, on the specs named `only` (every
/// spec when `None`), under the semantics `forced` on the command line (if any). Returns the
/// problems in the order of the specs; empty when there is none.
pub fn validate(
    program: &Program,
    only: Option<&str>,
    forced: Option<Semantics>,
) -> Vec<SpecError> {
    let mut errors = Vec::new();
    for spec in &program.specs {
        if only.is_some_and(|n| n != spec.name) {
            continue;
        }
        let Some(sys) = program.systems.iter().find(|s| s.name == spec.system) else {
            // sema resolves every spec's system; a program built by hand may not.
            continue;
        };
        if let SpecBody::Ltl(f) = &spec.body {
            // The proposition list of the spec's DFA.
            let props = super::spec_propositions(sys, &spec.body);
            if let Err(e) = crate::ltl::check_spec(f, &props) {
                errors.push(e.into());
            }
            if semantics_of(forced, sys, spec) == Semantics::Paper {
                errors.push(
                    SynthesisError::PaperNeedsRuns {
                        spec: spec.name.clone(),
                    }
                    .into(),
                );
            }
        }
    }
    errors
}
