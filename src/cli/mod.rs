//! The command line (README.md, "A tour of the language"): `check`, `compile`, `diff`,
//! `export`, `ltl`, `simulate`, `lsp` (the language server of [`crate::lsp`]). Each subcommand
//! lives in its own module and returns the process exit code: 0 success, 1 a diagnosed error
//! in the input (or a resource bound reached), 2 a usage error, 3 an unrealizable spec under
//! `compile --require-realizable`.

mod check;
mod check_outputs;
mod compile;
mod diff;
pub mod error;
mod export;
mod ltl;
mod outputs;
mod progress;
mod refine;
#[cfg(test)]
mod settings_tests;
pub mod simulate;
mod size;
mod summary;

use crate::settings;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: a diagnosed error in the input.
pub const EXIT_INPUT: i32 = 1;
/// Exit code: a usage error.
pub const EXIT_USAGE: i32 = 2;
/// Exit code of `compile --require-realizable` when a spec is unrealizable.
pub const EXIT_UNREALIZABLE: i32 = 3;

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
    // A negative number is a value (`--order -1` is then out of range), not a flag.
    #[command(allow_negative_numbers = true)]
    Compile(CompileArgs),
    /// Show what changed between two outputs (files of one format, or output directories).
    Diff(DiffArgs),
    /// Turn a controller file into code that runs outside pwac (docs/export.md).
    Export(ExportArgs),
    /// Translate one LTL formula to an automaton.
    Ltl(LtlArgs),
    /// Run the closed loop from a state.
    Simulate(SimulateArgs),
    /// Serve the Language Server Protocol on stdin/stdout, for editors (docs/editor.md).
    Lsp,
}

/// `pwac check FILE`
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The `.pwa` file.
    pub file: PathBuf,
}

/// The most worker threads accepted by `--threads`: more threads than cores only add
/// overhead, and each costs a stack.
pub const MAX_THREADS: usize = 256;
/// The most input classes a grid may have in all (`K^m` for m inputs): each class gets its
/// successor set computed exactly in every cell.
pub const MAX_GRID_CLASSES: usize = crate::refine::MAX_GRID_CLASSES;
/// The most steps of `pwac simulate`.
pub const MAX_STEPS: usize = 1_000_000;

/// The flag of a whole-number setting, in the range its key accepts too.
fn whole(s: &settings::Whole) -> clap::builder::RangedU64ValueParser<usize> {
    ranged(s.min, s.max)
}

/// A whole-number flag in `lo..=hi`; clap names the range when a value is outside it.
fn ranged(lo: usize, hi: usize) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(lo as u64..=hi as u64)
}

fn parse_memory(s: &str) -> Result<usize, String> {
    let v = crate::resources::parse_size(s)?;
    if v < crate::resources::MIN_MAX_MEMORY {
        return Err(format!(
            "at least {}M is needed",
            crate::resources::MIN_MAX_MEMORY >> 20
        ));
    }
    Ok(v)
}

/// The flags that decide what is built and solved, declared once for `compile` and `simulate`
/// (`#[command(flatten)]`): the order or precision, or refinement with its budgets; the
/// bounds; the semantics and the input classes. Each flag's name, range and help are its
/// entry of [`crate::settings`], which the file's key shares. [`BuildArgs::overrides`] hands
/// them to `pipeline`, which resolves them over the file's settings for both commands alike.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct BuildArgs {
    /// [`settings::ORDER`].
    #[arg(long, conflicts_with = "precision", help = settings::ORDER.meta.doc,
          value_parser = whole(&settings::ORDER))]
    pub order: Option<usize>,
    /// [`settings::PRECISION`] (checked by `compile` and `simulate`: `pwac::cli::precision`).
    #[arg(long, value_name = "EPS", help = settings::PRECISION.meta.doc)]
    pub precision: Option<f64>,
    /// [`settings::REFINE`].
    #[arg(long, conflicts_with_all = ["order", "precision"], help = settings::REFINE.meta.doc)]
    pub refine: bool,
    /// [`settings::TARGET_COVERAGE`], in percent.
    #[arg(long, value_name = "P", value_parser = percent, help = settings::TARGET_COVERAGE.meta.doc)]
    pub target_coverage: Option<f64>,
    /// [`settings::MAX_SECONDS`].
    #[arg(long, value_name = "T", value_parser = seconds, help = settings::MAX_SECONDS.meta.doc)]
    pub max_seconds: Option<f64>,
    /// [`settings::REFINE_WITH`].
    #[arg(long, value_enum, value_name = "OP", help = settings::REFINE_WITH.meta.doc)]
    pub refine_with: Option<RefineWith>,
    /// [`settings::NO_REFINE_INPUTS`].
    #[arg(long, help = settings::NO_REFINE_INPUTS.meta.doc)]
    pub no_refine_inputs: bool,
    /// [`settings::SEMANTICS`].
    #[arg(long, value_enum, help = settings::SEMANTICS.meta.doc)]
    pub semantics: Option<SemanticsArg>,
    /// [`settings::INPUTS_GRID`].
    #[arg(long, value_name = "K", help = settings::INPUTS_GRID.meta.doc,
          value_parser = whole(&settings::INPUTS_GRID))]
    pub inputs_grid: Option<usize>,
    /// [`settings::MAX_STATES`].
    #[arg(long, value_name = "N", help = settings::MAX_STATES.meta.doc,
          value_parser = whole(&settings::MAX_STATES))]
    pub max_states: Option<usize>,
    /// [`settings::REFINE_MAX_STATES`].
    #[arg(long, value_name = "N", help = settings::REFINE_MAX_STATES.meta.doc,
          value_parser = whole(&settings::REFINE_MAX_STATES))]
    pub refine_max_states: Option<usize>,
    /// [`settings::MAX_TRANSITIONS`].
    #[arg(long, value_name = "N", help = settings::MAX_TRANSITIONS.meta.doc,
          value_parser = whole(&settings::MAX_TRANSITIONS))]
    pub max_transitions: Option<usize>,
    /// [`settings::MAX_MEMORY`], in bytes.
    #[arg(long, value_name = "SIZE", value_parser = parse_memory, help = settings::MAX_MEMORY.meta.doc)]
    pub max_memory: Option<usize>,
}

/// `pwac compile FILE …`
#[derive(Debug, Clone, clap::Args)]
pub struct CompileArgs {
    /// The `.pwa` file.
    pub file: PathBuf,
    /// Only this spec (default: every spec of the system).
    #[arg(long)]
    pub spec: Option<String>,
    /// What is built: the abstraction or refinement with its budgets, the semantics and the
    /// input classes (shared with `simulate`).
    #[command(flatten)]
    pub build: BuildArgs,
    /// Formats to write, comma separated; `none` writes nothing (the summary only). Default
    /// `json,dot,svg`, or JSON only when the abstraction's DOT would pass `--warn-size`.
    #[arg(long, value_delimiter = ',')]
    pub emit: Vec<EmitFormat>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out_dir: PathBuf,
    /// Worker threads (default: all cores; at most 256). Output is identical for every value.
    #[arg(long, value_parser = ranged(1, MAX_THREADS))]
    pub threads: Option<usize>,
    /// Warn when the files written pass this many megabytes (default 100).
    #[arg(long, value_name = "MB", default_value_t = 100)]
    pub warn_size: u64,
    /// Exit 3 when a spec is unrealizable (no initial cell wins), for CI.
    #[arg(long)]
    pub require_realizable: bool,
    /// Record the measured seconds per order in the JSON (which then differs between runs),
    /// and print each system's seconds per phase: abstraction, classes, game, writing.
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
    /// Also draw each changed controller's winning area gained and lost over its old and new
    /// covers into this SVG file (1-D and 2-D systems).
    #[arg(long, value_name = "OUT.svg")]
    pub svg: Option<PathBuf>,
}

/// `pwac export TARGET …`
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The language to export to.
    #[command(subcommand)]
    pub target: ExportTarget,
}

/// The targets of `pwac export`.
#[derive(Debug, Subcommand)]
pub enum ExportTarget {
    /// C99 with no heap and no dependency beyond `<math.h>`: `<system>_<spec>.h` and `.c`.
    C(ExportCArgs),
}

/// `pwac export c CONTROLLER.json …`
#[derive(Debug, clap::Args)]
pub struct ExportCArgs {
    /// The controller file written by `pwac compile` (`<system>.<spec>.controller.json`).
    pub controller: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out_dir: PathBuf,
    /// Also write `<system>_<spec>_main.c`: a program that reads one state per line on stdin
    /// and prints the status and the input per line.
    #[arg(long)]
    pub main: bool,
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

/// The refinement operators on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RefineWith {
    /// Cut the cell in two at the midpoint of its longest side (the cover stays a partition).
    Split,
    /// The paper's Split(Bisim) on the cell: its pre-set pieces towards every successor, split.
    Bisim,
}

/// A percentage in `(0, 100]`.
fn percent(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim_end_matches('%')
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v > 0.0 && v <= settings::TARGET_COVERAGE.max {
        Ok(v)
    } else {
        Err(format!("{v} is not a percentage in (0, 100]"))
    }
}

/// A positive number of seconds, at most a day.
fn seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v > 0.0 && v <= settings::MAX_SECONDS.max {
        Ok(v)
    } else {
        Err(format!("{v} is not a number of seconds in (0, 86400]"))
    }
}

/// Controller semantics on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SemanticsArg {
    /// The paper's K_M.
    Paper,
    /// The product game with the minimal DFA.
    Game,
}

impl SemanticsArg {
    /// The library's semantics.
    pub fn semantics(self) -> crate::model::Semantics {
        match self {
            SemanticsArg::Paper => crate::model::Semantics::Paper,
            SemanticsArg::Game => crate::model::Semantics::Game,
        }
    }
}

impl CompileArgs {
    /// The formats to write: `--emit`, or `json,dot,svg` when it is not given.
    pub fn formats(&self) -> Vec<EmitFormat> {
        if self.emit.is_empty() {
            vec![EmitFormat::Json, EmitFormat::Dot, EmitFormat::Svg]
        } else {
            self.emit.clone()
        }
    }

    /// The flags that override the file's settings.
    pub fn overrides(&self) -> crate::pipeline::Overrides {
        self.build.overrides()
    }
}

impl BuildArgs {
    /// The flags that override the file's settings.
    pub fn overrides(&self) -> crate::pipeline::Overrides {
        crate::pipeline::Overrides {
            order: self.order,
            precision: self.precision,
            max_states: self.max_states,
            refine_max_states: self.refine_max_states,
            max_transitions: self.max_transitions,
            max_memory: self.max_memory,
            semantics: self.semantics.map(SemanticsArg::semantics),
            inputs_grid: self.inputs_grid,
            refine: self.refine,
            refine_with: self.refine_with.map(|r| match r {
                RefineWith::Split => crate::model::RefineOperator::Split,
                RefineWith::Bisim => crate::model::RefineOperator::BisimSplit,
            }),
            target_coverage: self.target_coverage,
            max_seconds: self.max_seconds,
            no_refine_inputs: self.no_refine_inputs,
        }
    }
}

/// Output formats of `compile`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EmitFormat {
    /// Nothing: the summary only (alone, or it is an error).
    None,
    /// JSON (docs/formats.md).
    Json,
    /// Graphviz DOT.
    Dot,
    /// SVG picture (2-D systems).
    Svg,
}

impl EmitFormat {
    /// The writer of the format (`None` writes nothing): one line per format.
    pub fn format(self) -> Option<crate::emit::files::Format> {
        use crate::emit::files::Format;
        match self {
            EmitFormat::None => None,
            EmitFormat::Json => Some(Format::Json),
            EmitFormat::Dot => Some(Format::Dot),
            EmitFormat::Svg => Some(Format::Svg),
        }
    }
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
    /// The initial state: numbers separated by commas or spaces (`-2.5,0.5`, `'3.5, 0.5'`),
    /// or `auto`: the Chebyshev centre of a winning initial cell of greatest rank.
    #[arg(long, allow_hyphen_values = true, required = true, value_name = "X")]
    pub from: String,
    /// Steps at most (up to 1,000,000).
    #[arg(long, default_value_t = 20, value_parser = ranged(0, MAX_STEPS))]
    pub steps: usize,
    /// The spec to follow (default: the first of the file).
    #[arg(long)]
    pub spec: Option<String>,
    /// Replay this controller JSON written by `compile` instead of building one.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "order", "precision", "inputs_grid", "semantics", "refine", "target_coverage",
        "max_seconds", "refine_with", "no_refine_inputs", "max_states", "refine_max_states",
        "max_transitions",
    ])]
    pub controller: Option<PathBuf>,
    /// Replay a `--controller` whose files were built for another version of the model (a
    /// warning instead of `pwac::io::stale_controller`).
    #[arg(long, requires = "controller")]
    pub allow_stale: bool,
    /// The abstraction JSON of `--controller` (default: `<system>.abstraction.json` beside it).
    #[arg(long, value_name = "FILE", requires = "controller")]
    pub abstraction: Option<PathBuf>,
    /// What is built when no `--controller` is given, as `compile` builds it (the same flags,
    /// resolved by the same rules over the file's settings).
    #[command(flatten)]
    pub build: BuildArgs,
    /// Run the dynamics alone, u at the centre of U (no controller, no guarantee).
    #[arg(long, conflicts_with = "controller")]
    pub open_loop: bool,
    /// How to print the steps.
    #[arg(long, value_enum, default_value = "table")]
    pub format: SimFormat,
    /// Also draw the trajectory on the controller's picture, into this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// How the disturbance of a disturbed model is drawn at each step.
    #[arg(long, value_enum, default_value = "random")]
    pub disturbance: DisturbanceArg,
    /// The seed of the disturbance draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `simulate --disturbance`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DisturbanceArg {
    /// Uniform in W.
    Random,
    /// A random vertex of W at each step (the extreme disturbances).
    Vertices,
    /// No disturbance (`w = 0`).
    Zero,
}

/// Output formats of `simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SimFormat {
    /// An aligned table.
    Table,
    /// CSV: `t, <state variables>, mode, cell, q, rank, <input variables>`.
    Csv,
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
        Command::Export(a) => export::run(&a),
        Command::Ltl(a) => ltl::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Lsp => match crate::lsp::run() {
            Ok(()) => EXIT_OK,
            Err(e) => {
                eprint!("{}", crate::diagnostics::render_plain(&e, "pwac lsp", ""));
                EXIT_INPUT
            }
        },
    }
}
