//! The diagnostics of the `ltl` phase: formulas that are not syntactically co-safe, and
//! formulas or region automata the explicit-letter constructions cannot handle.

use miette::{Diagnostic, SourceSpan};

/// Why a formula or a region automaton could not be translated to automata.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, Diagnostic)]
pub enum LtlError {
    /// The negation normal form uses `G`, `R` or `W`.
    #[error("formula is not syntactically co-safe: {what}")]
    #[diagnostic(code(pwac::ltl::not_cosafe), help("{help}"))]
    NotCoSafe {
        /// The operator, e.g. "`G`" or "`U` under a negation (it becomes `R`)".
        what: String,
        /// The operator's span.
        #[label("not co-safe")]
        span: SourceSpan,
        /// How to fix it.
        help: String,
        /// Further offending operators of the same formula, left to right.
        #[related]
        others: Vec<LtlError>,
    },
    /// More distinct propositions than letters can be enumerated for.
    #[error("formula uses {count} propositions, more than the {max} supported")]
    #[diagnostic(
        code(pwac::ltl::too_many_propositions),
        help("automata are built over explicit letters (2^n of them); split the specification or merge regions into fewer propositions")
    )]
    TooManyPropositions {
        /// Distinct propositions used.
        count: usize,
        /// [`crate::ltl::MAX_PROPOSITIONS`].
        max: usize,
    },
    /// A proposition sits beyond the bits of a [`crate::ltl::Letter`].
    #[error("proposition `{name}` is number {index} of the proposition list, beyond the 64 a letter holds")]
    #[diagnostic(
        code(pwac::ltl::proposition_out_of_range),
        help("letters are 64-bit masks; declare the regions a spec uses among the first 64")
    )]
    PropositionOutOfRange {
        /// The name.
        name: String,
        /// Its index in the proposition list.
        index: usize,
    },
    /// A proposition of the formula is not in the proposition list it is translated over.
    #[error("proposition `{name}` is not one of the given propositions")]
    #[diagnostic(
        code(pwac::ltl::unknown_proposition),
        help("the propositions of a spec are the regions of its system; declare `{name}` as a region or fix the name")
    )]
    UnknownProposition {
        /// The name.
        name: String,
        /// Where it was used (empty for region automata).
        #[label("not a proposition")]
        span: SourceSpan,
    },
}
