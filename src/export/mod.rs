//! `pwac export`: a controller file (`pwac-controller`, read only through
//! [`crate::document::ControllerDoc`]) turned into code that runs outside pwac
//! (docs/export.md). The file is self-contained — its cells' inequalities, its entries with
//! the input each applies, its DFA — so the export needs neither the model nor the
//! abstraction.
//!
//! [`tables`] flattens the document into the tables every target reads and checks that they
//! fit together; [`c`] writes them as C99 (no heap, `<math.h>` only) with an init and a step
//! that locate a state exactly as `pwac simulate` does.

pub mod c;
mod c_main;
pub mod tables;

pub use tables::{Semantics, Tables, LOCATE_TOL};

/// A controller that cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum ExportError {
    /// The controller file cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(
        code(pwac::export::read),
        help(
            "pass a controller file written by `pwac compile` (`<system>.<spec>.controller.json`)"
        )
    )]
    Read {
        /// The file.
        path: String,
        /// The system's error.
        reason: String,
    },
    /// The file is not a controller document.
    #[error("`{path}` is not a controller file of `pwac compile`: {reason}")]
    #[diagnostic(
        code(pwac::export::not_a_controller),
        help("pass a `<system>.<spec>.controller.json` written by `pwac compile`")
    )]
    NotAController {
        /// The file.
        path: String,
        /// What did not parse.
        reason: String,
    },
    /// The file predates self-contained controllers: it lacks a part the export reads.
    #[error("the controller of `{spec}` holds no `{part}`: it was written before controllers were self-contained")]
    #[diagnostic(
        code(pwac::export::not_self_contained),
        help("rewrite it with this version of `pwac compile`, then export again")
    )]
    NotSelfContained {
        /// The spec.
        spec: String,
        /// The missing field (`cells`, `model`).
        part: String,
    },
    /// The document's parts do not fit together (dimensions, names, semantics).
    #[error("the controller of `{spec}` is inconsistent: {reason}")]
    #[diagnostic(
        code(pwac::export::malformed),
        help("the file was changed by hand or is damaged; rewrite it with `pwac compile`")
    )]
    Malformed {
        /// The spec.
        spec: String,
        /// What does not fit.
        reason: String,
    },
    /// The controller's game is not to reach: its rank 0 is no goal, and the C step knows
    /// only reaching.
    #[error("the controller of `{spec}` is of a `{acceptance}` game; `pwac export c` writes controllers of co-safe specs only")]
    #[diagnostic(
        code(pwac::export::unsupported_acceptance),
        help("replay it with `pwac simulate --controller`; the C step's GOAL status would be wrong for a spec that holds forever")
    )]
    UnsupportedAcceptance {
        /// The spec.
        spec: String,
        /// Its acceptance (`safety`, `buchi`, `co-buchi`).
        acceptance: String,
    },
    /// The controller chooses a discrete input, which the C tables have no column for.
    #[error("the controller of `{spec}` chooses the discrete input `{input}`; `pwac export c` writes controllers of continuous inputs only")]
    #[diagnostic(
        code(pwac::export::unsupported_switch),
        help("replay it with `pwac simulate --controller`; its entries name the value to apply (`choice`)")
    )]
    UnsupportedSwitch {
        /// The spec.
        spec: String,
        /// The discrete input.
        input: String,
    },
    /// An entry that still has steps to go applies no input.
    #[error("the entry of `{state}` at q = {q} (rank {rank}) applies no input")]
    #[diagnostic(
        code(pwac::export::no_input),
        help("every entry of rank > 0 carries its input `u`; rewrite the controller with this version of `pwac compile`")
    )]
    NoInput {
        /// The entry's cell.
        state: String,
        /// Its automaton state.
        q: usize,
        /// Its rank.
        rank: usize,
    },
}
