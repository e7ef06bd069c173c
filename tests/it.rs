//! The integration tests, as one test binary: each `tests/*.rs` file is a module of it, and
//! the `*_support` directories are modules they share. One binary links the crate once
//! instead of once per file (CI time; ARCHITECTURE.md, "Tests"). Run one file's tests with
//! `cargo test --release --test it FILE::`.
#![forbid(unsafe_code)]
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

mod closed_loop_support;
mod corpus_support;
mod day_support;
mod fixture_support;
mod ltl_support;
mod paper_support;
mod sampling_support;
mod schema_support;

mod abstraction_backends;
mod abstraction_bruteforce;
mod abstraction_cli;
mod abstraction_planar;
mod abstraction_snapshots;
mod abstraction_soundness;
mod abstraction_threads;
mod back_err;
mod cli_guards;
mod closed_loop;
mod controller_files;
mod dcdc;
mod diff_edits;
mod disturbance_corpus;
mod export_c;
mod first_day;
mod front_cli;
mod front_err;
mod front_ltl;
mod front_ok;
mod geometry_corpus_2d;
mod geometry_corpus_nd;
mod grid_classes_nd;
mod house;
mod layers;
mod lsp;
mod ltl_automata;
mod ltl_json_stream;
mod ltl_snapshots;
mod ltl_symbolic;
mod mutation;
mod omega_games;
mod omega_refine;
mod outputs;
mod paper_figure1;
mod polytope_basic;
mod polytope_props;
mod refine;
mod refine_incremental;
mod scale_agreement;
mod second_day;
mod simulate_cli;
mod simulate_lib;
mod spec_checks_cli;
mod svg_layout;
mod synthesis_letters;
mod synthesis_pola;
mod synthesis_unit;
