//! The diagnostics of a run's own failures: flags that do not fit the file and output files
//! that cannot be written or are stale. The phases of the library have their own enums
//! (`SemaError`, `AbstractionError`, `SynthesisError`, …; `--require-realizable`'s
//! `pwac::synthesis::unrealizable` is synthesis'); these are the ones only a command meets.

use crate::diagnostics::render_plain;

/// A failure (or, for the warnings, a notice) of a `pwac` command.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum RunError {
    /// `--spec NAME` names no spec of the file.
    #[error("no spec named `{name}` in `{file}`")]
    #[diagnostic(code(pwac::cli::unknown_spec), help("the specs are: {known}"))]
    UnknownSpec {
        /// The name asked for.
        name: String,
        /// The file.
        file: String,
        /// The specs of the file, comma-separated (`(none)` when there are none).
        known: String,
    },
    /// The worker pool of `--threads` cannot be started.
    #[error("cannot start {threads} worker threads: {reason}")]
    #[diagnostic(code(pwac::cli::threads), help("ask for fewer with `--threads`"))]
    Threads {
        /// The number asked for.
        threads: usize,
        /// The system's error.
        reason: String,
    },
    /// `--precision` is not a positive number.
    #[error("`--precision` must be a positive number, got `{value}`")]
    #[diagnostic(
        code(pwac::cli::precision),
        help("pass a positive finite number, such as `--precision 0.05`")
    )]
    Precision {
        /// The value given.
        value: f64,
    },
    /// `--check` with `--timings`, which could never pass.
    #[error("`--check` cannot be combined with `--timings`")]
    #[diagnostic(
        code(pwac::cli::check_timings),
        help("measured seconds differ between runs; check the outputs without them")
    )]
    CheckWithTimings,
    /// An output file or directory cannot be written.
    #[error("{reason}")]
    #[diagnostic(
        code(pwac::io::write),
        help("pass a writable directory with `--out-dir`, or `--emit none` to write nothing")
    )]
    Write {
        /// What could not be written, and the system's error.
        reason: String,
    },
    /// The run outlasted `--max-seconds` (and its grace) and was stopped by the watchdog.
    #[error(
        "the run was stopped after {elapsed:.2} s: it passed its budget of `--max-seconds {seconds}`; \
         every file already written is complete ({discarded} unfinished file(s) discarded)"
    )]
    #[diagnostic(
        code(pwac::cli::out_of_time),
        help("raise `--max-seconds`, or ask for less: a lower `--order`, `--max-states` or a coarser `--inputs-grid`")
    )]
    OutOfTime {
        /// The budget, in seconds.
        seconds: f64,
        /// The seconds since the run started.
        elapsed: f64,
        /// The temporary files of the writes under way, removed.
        discarded: usize,
    },
    /// `compile --check` found outputs that differ from a fresh build.
    #[error(
        "the outputs in `{dir}` are stale ({changed} changed, {missing} missing, {stale} stale){why}"
    )]
    #[diagnostic(
        code(pwac::io::stale_outputs),
        help("run `pwac compile {file}` without `--check` to rewrite them{delete}")
    )]
    StaleOutputs {
        /// The output directory.
        dir: String,
        /// Files whose contents changed.
        changed: usize,
        /// Files a fresh build writes that are missing.
        missing: usize,
        /// Files a fresh build no longer writes.
        stale: usize,
        /// The source file.
        file: String,
        /// `, and delete …` when there are stale files, else empty.
        delete: String,
        /// `: since they were written, …` with what changed in the model, spec formulas and
        /// settings (from the files' embedded model), else empty.
        why: String,
    },
    /// The files written passed `--warn-size`.
    #[error("wrote {size} in {files} file(s), more than {limit} MB (largest: {largest})")]
    #[diagnostic(
        code(pwac::io::large_output),
        severity(Warning),
        help(
            "a lower `--order` or `--emit json` / `--emit none` writes less; `--warn-size MB` \
             moves this threshold"
        )
    )]
    LargeOutput {
        /// The total size, human-readable.
        size: String,
        /// The number of files.
        files: usize,
        /// `--warn-size`, in MB.
        limit: u64,
        /// The largest files with their sizes.
        largest: String,
    },
}

impl RunError {
    /// Prints the diagnostic to stderr (it points into no source).
    pub fn report(&self) {
        eprint!("{}", render_plain(self, "", ""));
    }
}

/// A failure of `pwac simulate` before the run: its flags and the files it replays (the
/// run's own are [`crate::simulate::SimError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum SimulateError {
    /// `--from` does not parse.
    #[error("{reason}")]
    #[diagnostic(
        code(pwac::cli::bad_point),
        help("write the coordinates separated by commas or spaces, such as `--from '3.5, 0.5'`")
    )]
    BadPoint {
        /// What is wrong.
        reason: String,
    },
    /// The file has no system.
    #[error("`{file}` has no system to simulate")]
    #[diagnostic(code(pwac::cli::no_system), help("declare a `system` in the file"))]
    NoSystem {
        /// The file.
        file: String,
    },
    /// `--from` has the wrong number of coordinates.
    #[error("`--from` has {given} coordinate(s), `{system}` has {n} state variable(s) ({vars})")]
    #[diagnostic(
        code(pwac::cli::point_dimension),
        help("give one coordinate per state variable, in the order they are declared")
    )]
    PointDimension {
        /// Coordinates given.
        given: usize,
        /// The system.
        system: String,
        /// Its state dimension.
        n: usize,
        /// Its state variables, comma-separated.
        vars: String,
    },
    /// A file to replay cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(
        code(pwac::io::read),
        help("pass the files `pwac compile` wrote (`--controller FILE`, `--abstraction FILE`)")
    )]
    Read {
        /// The file.
        path: String,
        /// The system's error.
        reason: String,
    },
    /// A file to replay is not JSON.
    #[error("`{path}` is not JSON: {reason}")]
    #[diagnostic(
        code(pwac::io::not_json),
        help("pass the JSON files `pwac compile` wrote (`--emit json`)")
    )]
    NotJson {
        /// The file.
        path: String,
        /// The parser's error.
        reason: String,
    },
    /// No abstraction next to the controller.
    #[error("no abstraction `{path}` beside the controller")]
    #[diagnostic(
        code(pwac::io::no_abstraction),
        help("pass the abstraction `compile` wrote with `--abstraction FILE`")
    )]
    NoAbstraction {
        /// Where it was looked for.
        path: String,
    },
    /// `--controller` is the controller of another spec than `--spec`.
    #[error("`{path}` is the controller of `{found}`, not of `{spec}`")]
    #[diagnostic(
        code(pwac::cli::wrong_controller),
        help(
            "pass the controller of `{spec}` (`<system>.{spec}.controller.json`), or drop `--spec`"
        )
    )]
    WrongController {
        /// The controller file.
        path: String,
        /// Its spec.
        found: String,
        /// The spec asked for.
        spec: String,
    },
    /// The controller and abstraction files do not fit the model.
    #[error("cannot replay `{path}`: {reason}")]
    #[diagnostic(
        code(pwac::io::replay),
        help("the files must be those `pwac compile` wrote for this file; rewrite them with `pwac compile`")
    )]
    Replay {
        /// The controller file (or `the built controller`).
        path: String,
        /// What does not fit.
        reason: String,
    },
    /// The controller's files were written for another version of the model.
    #[error("`{path}` was built for another version of `{system}`: {changes}")]
    #[diagnostic(
        code(pwac::io::stale_controller),
        help("rewrite the files with `pwac compile`, or pass `--allow-stale` to replay the old controller on the new dynamics anyway (no guarantee)")
    )]
    Stale {
        /// The abstraction file.
        path: String,
        /// The system.
        system: String,
        /// What changed, `; `-separated.
        changes: String,
    },
}

impl SimulateError {
    /// Prints the diagnostic to stderr (it points into no source).
    pub fn report(&self) {
        eprint!("{}", render_plain(self, "", ""));
    }
}
