//! scLTL to automata (DESIGN.md §3 "Automata"): negation normal form, the syntactic
//! co-safety check, the NFA of informative prefixes and the minimal DFA of good prefixes, and
//! the lowering of region automata (`runs { … }`).

pub mod automaton;
pub mod formula;

pub use automaton::{Automaton, Edge, Guard, Kind, Letter, Literal, State};
pub use formula::{BinOp, Ltl, LtlKind, UnOp};
