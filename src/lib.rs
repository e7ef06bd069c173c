//! pwac — a compiler from discrete-time piecewise-affine (PWA) systems and syntactically
//! co-safe LTL specifications to the symbolic models A_M of Pola & Di Benedetto, automata and
//! controllers.
//!
//! The pipeline (docs/semantics.md, "Pipeline") is phase-typed: `syntax` (pest grammar → spanned AST), `sema`
//! (names and checks that need no LP), `lower` (the core [`model`] on nalgebra, with the
//! geometric checks), [`abstraction`] (X_0, Bisim, Split, A_M on the [`polytope`] engine),
//! [`ltl`] (NNF, co-safety, NFA, minimal DFA), [`synthesis`] (the paper's K_M and the game
//! controller) and [`emit`] (JSON, DOT, SVG); [`pipeline`] decides the settings and the
//! synthesis of each spec from the flags and the file, [`simulate`] runs the closed loop,
//! [`export`] turns a controller file into C and [`diff`] compares outputs. The `pwac` binary is a thin [`cli`] over it.
#![forbid(unsafe_code)]

pub mod abstraction;
pub mod cli;
pub mod diagnostics;
pub mod diff;
pub mod document;
pub mod emit;
pub mod export;
pub mod formula;
pub mod lower;
pub mod lsp;
pub mod ltl;
pub mod model;
pub mod pipeline;
pub mod polytope;
pub mod refine;
pub mod resources;
pub mod sema;
pub mod settings;
pub mod simulate;
pub mod syntax;
pub mod synthesis;
