//! The diagnostics of the `ltl` phase: formulas that are not syntactically co-safe, and
//! formulas or region automata whose automata the constructions cannot hold.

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
    /// The formula is outside every class pwac synthesises (`crate::ltl::fragment`).
    #[error("formula is a {class} formula outside the classes pwac synthesises: {what}")]
    #[diagnostic(code(pwac::ltl::unsupported_class), help("{help}"))]
    UnsupportedClass {
        /// Its class in the temporal hierarchy, e.g. "recurrence".
        class: String,
        /// What is outside, e.g. "`G` over more than `F p`".
        what: String,
        /// The offending conjunct's operator.
        #[label("{class}")]
        span: SourceSpan,
        /// How to fix it.
        help: String,
    },
    /// More distinct propositions than a letter holds.
    #[error("formula uses {count} propositions, more than the {max} supported")]
    #[diagnostic(
        code(pwac::ltl::too_many_propositions),
        help("a letter is the set of propositions that hold, stored in {max} bits; split the specification or merge regions into fewer propositions")
    )]
    TooManyPropositions {
        /// Distinct propositions used.
        count: usize,
        /// [`crate::ltl::MAX_PROPOSITIONS`].
        max: usize,
        /// The first use of the first proposition past the limit (empty for region automata).
        #[label("proposition number {max}")]
        span: SourceSpan,
    },
    /// An automaton outgrew a size limit of the construction.
    #[error("the automaton of this specification needs more than {limit} {what}")]
    #[diagnostic(
        code(pwac::ltl::automaton_too_large),
        help("some formulas have automata exponential in their size (`F a1 & … & F an` needs 2^n states and 3^n transitions); split the specification into smaller ones, or use fewer propositions")
    )]
    AutomatonTooLarge {
        /// What outgrew its limit, e.g. "DFA states".
        what: String,
        /// The limit ([`crate::ltl::MAX_AUTOMATON_STATES`], [`crate::ltl::MAX_AUTOMATON_EDGES`] or
        /// [`crate::ltl::MAX_DIAGRAM_NODES`]).
        limit: usize,
    },
    /// A proposition sits beyond the bits of a [`crate::ltl::Letter`].
    #[error("proposition `{name}` is number {index} of the proposition list, beyond the 64 a letter holds")]
    #[diagnostic(
        code(pwac::ltl::proposition_out_of_range),
        help("letters are 64-bit masks; a spec is translated over the regions it uses, so this list was given by a caller of the library: pass at most 64 propositions")
    )]
    PropositionOutOfRange {
        /// The name.
        name: String,
        /// Its index in the proposition list.
        index: usize,
        /// Where it was used (empty for region automata).
        #[label("number {index}")]
        span: SourceSpan,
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
