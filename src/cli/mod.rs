//! The command line (README.md, "A tour of the language"): `check`, `compile`, `diff`,
//! `ltl`, `simulate`. Each subcommand
//! lives in its own module and returns the process exit code: 0 success, 1 a diagnosed error
//! in the input, 2 a usage error.

mod check;
mod check_outputs;
mod compile;
mod diff;
mod ltl;
mod outputs;
mod simulate;

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: a diagnosed error in the input.
pub const EXIT_INPUT: i32 = 1;
/// Exit code: a usage error.
pub const EXIT_USAGE: i32 = 2;

/// pwac — compile PWA systems and scLTL specs to symbolic models and controllers.
#[derive(Debug, Parser)]
#[command(name = "pwac", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse and check a `.pwa` file; print diagnostics only.
    Check(CheckArgs),
    /// Build the abstraction, the automata and the controllers, and write them out.
    Compile(CompileArgs),
    /// Show what changed between two outputs (files of one format, or output directories).
    Diff(DiffArgs),
    /// Translate one LTL formula to an automaton.
    Ltl(LtlArgs),
    /// Run the closed loop from a state.
    Simulate(SimulateArgs),
}

/// `pwac check FILE`
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The `.pwa` file.
    pub file: PathBuf,
}

/// `pwac compile FILE …`
#[derive(Debug, clap::Args)]
pub struct CompileArgs {
    /// The `.pwa` file.
    pub file: PathBuf,
    /// Build A_M of this order (overrides the file's `order`).
    #[arg(long, conflicts_with = "precision")]
    pub order: Option<usize>,
    /// Build the smallest order M with Gran(A_M) <= EPS.
    #[arg(long, value_name = "EPS")]
    pub precision: Option<f64>,
    /// Only this spec (default: every spec of the system).
    #[arg(long)]
    pub spec: Option<String>,
    /// Controller semantics (default: game for LTL specs, paper for region automata).
    #[arg(long, value_enum)]
    pub semantics: Option<SemanticsArg>,
    /// Input classes: the cells of a K-per-axis grid of U.
    #[arg(long, value_name = "K")]
    pub inputs_grid: Option<usize>,
    /// Formats to write, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "json,dot,svg")]
    pub emit: Vec<EmitFormat>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out_dir: PathBuf,
    /// Worker threads (default: all cores). Output is identical for every value.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Stop with an error instead of building more states than this.
    #[arg(long, value_name = "N")]
    pub max_states: Option<usize>,
    /// Stop with an error instead of building more transitions than this in one order.
    #[arg(long, value_name = "N")]
    pub max_transitions: Option<usize>,
    /// Record the measured seconds per order in the JSON (which then differs between runs).
    #[arg(long)]
    pub timings: bool,
    /// Build everything in memory and compare it with the files in the output directory,
    /// writing nothing: exit 0 if they are identical, 1 with the differences if not.
    #[arg(long)]
    pub check: bool,
}

/// `pwac diff OLD NEW`
#[derive(Debug, clap::Args)]
pub struct DiffArgs {
    /// The old file or output directory.
    pub old: PathBuf,
    /// The new file or output directory.
    pub new: PathBuf,
    /// How to print the differences.
    #[arg(long, value_enum, default_value = "text")]
    pub format: DiffFormat,
}

/// Renderings of `pwac diff`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DiffFormat {
    /// Plain text.
    Text,
    /// Markdown, to paste into a pull-request comment.
    Markdown,
    /// JSON, every list in full.
    Json,
}

/// Controller semantics on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SemanticsArg {
    /// The paper's K_M.
    Paper,
    /// The product game with the minimal DFA.
    Game,
}

/// Output formats of `compile`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EmitFormat {
    /// JSON (docs/formats.md).
    Json,
    /// Graphviz DOT.
    Dot,
    /// SVG picture (2-D systems).
    Svg,
}

/// `pwac ltl FORMULA …`
#[derive(Debug, clap::Args)]
pub struct LtlArgs {
    /// The formula (Spot syntax).
    pub formula: String,
    /// Which automaton.
    #[arg(long, value_enum, default_value = "dfa")]
    pub automaton: AutomatonArg,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    pub emit: LtlEmit,
}

/// Automaton kinds on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AutomatonArg {
    /// Informative prefixes.
    Nfa,
    /// Good prefixes, minimal.
    Dfa,
}

/// Output formats of `ltl`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LtlEmit {
    /// JSON.
    Json,
    /// Graphviz DOT.
    Dot,
    /// HOA v1.
    Hoa,
}

/// `pwac simulate FILE --from …`
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The `.pwa` file.
    pub file: PathBuf,
    /// The initial state, comma separated.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    pub from: Vec<f64>,
    /// Steps at most.
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// The spec to follow (default: the first of the system).
    #[arg(long)]
    pub spec: Option<String>,
    /// Build A_M of this order (overrides the file's `order`).
    #[arg(long)]
    pub order: Option<usize>,
}

/// Parses the process arguments and runs; returns the exit code.
pub fn main() -> i32 {
    match Cli::try_parse() {
        Ok(cli) => run(cli),
        Err(e) => {
            let code = if e.use_stderr() { EXIT_USAGE } else { EXIT_OK };
            let _ = e.print();
            code
        }
    }
}

/// Runs a parsed command line; returns the exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Check(a) => check::run(&a),
        Command::Compile(a) => compile::run(&a),
        Command::Diff(a) => diff::run(&a),
        Command::Ltl(a) => ltl::run(&a),
        Command::Simulate(a) => simulate::run(&a),
    }
}
