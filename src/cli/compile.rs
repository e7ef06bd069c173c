//! `pwac compile FILE`: the front end, then per system the abstraction A_M (written as
//! `<system>.abstraction.{json,dot}`), then the automata and controllers of its specs.
//!
//! Each stage is a function of its own, so that later stages slot in after the abstraction
//! (see the marked place in [`run`]). The settings (order, bounds, semantics, input classes)
//! are resolved by [`crate::pipeline`] from the flags and the file, and each spec is
//! synthesised there; the files of each `--emit` format come from [`crate::emit::files`].
//! This module prints the summary and writes the files.
//!
//! Everything that needs no geometry is checked before anything is built: the flags' ranges
//! (by the argument parser), `--emit none` alone, the input grid's class count, `--semantics
//! paper` on an LTL spec, and that `--out-dir` can be created. Progress goes to stderr: a bar
//! on a terminal, plain lines otherwise (CI logs); each order's row of the summary table is
//! printed on stdout as soon as the order is built.

use super::error::RunError;
use super::outputs::Sink;
use super::progress::{build_abstraction, Progress};
use super::summary::{print_controllers, print_head, print_remainder, Timings};
use super::{
    CompileArgs, EmitFormat, EXIT_INPUT, EXIT_OK, EXIT_UNREALIZABLE, EXIT_USAGE, MAX_GRID_CLASSES,
};
use crate::abstraction::{Abstraction, BuildOptions};
use crate::diagnostics::render_plain;
use crate::emit::abstraction::AbstractionEmitOptions;
use crate::emit::controller::{spec_formula, written_formula, Provenance};
use crate::emit::files::{Contents, Format, Subject};
use crate::model::{Program, Semantics, Spec, System};
use crate::pipeline::{self, grid_class_count, ClassCache, SolveError};
use crate::resources::human_bytes;
use crate::synthesis::{Controller, SynthesisError};
use std::path::{Path, PathBuf};

/// Runs `pwac compile`; returns the exit code. A run that fails leaves no directory it made.
pub fn run(args: &CompileArgs) -> i32 {
    let start = std::time::Instant::now();
    if !args.check {
        super::outputs::on_interrupt();
    }
    // The directories `--out-dir` would create, deepest first.
    let made: Vec<PathBuf> = args
        .out_dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect();
    let code = compile(args, start, &made);
    if code != EXIT_OK && code != EXIT_UNREALIZABLE {
        // `remove_dir` removes empty directories only: files written stay.
        for d in &made {
            if std::fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
    code
}

/// The run of [`run`], started at `start`; `made` are the directories it may create.
fn compile(args: &CompileArgs, start: std::time::Instant, made: &[PathBuf]) -> i32 {
    if let Some(code) = check_usage(args).or_else(|| super::check_outputs::usage(args)) {
        return code;
    }
    let name = args.file.display().to_string();
    let (program, source) = match load(args) {
        Ok(p) => p,
        Err(code) => return code,
    };
    if let Some(n) = &args.spec {
        if !program.specs.iter().any(|s| s.name == *n) {
            let known: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
            RunError::UnknownSpec {
                name: n.clone(),
                file: name.clone(),
                known: if known.is_empty() {
                    "(none)".to_string()
                } else {
                    known.join(", ")
                },
            }
            .report();
            return EXIT_INPUT;
        }
    }
    if let Some(code) = validate(args, &program, &name, &source) {
        return code;
    }
    if let Some(t) = budget(args) {
        super::outputs::on_deadline(start, t, made.to_vec());
    }
    let pool = match args.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(p) => Some(p),
            Err(e) => {
                RunError::Threads {
                    threads: n,
                    reason: e.to_string(),
                }
                .report();
                return EXIT_INPUT;
            }
        },
        None => None,
    };
    let mut code = EXIT_OK;
    let sink = Sink::new(args.check);
    let mut written = Written::default();
    let mut unrealizable = Vec::new();
    for sys in &program.systems {
        let specs: Vec<&Spec> = program
            .specs
            .iter()
            .filter(|s| s.system == sys.name)
            .filter(|s| args.spec.as_ref().is_none_or(|n| *n == s.name))
            .collect();
        // `--spec X` builds only the system of X.
        if args.spec.is_some() && specs.is_empty() {
            continue;
        }
        super::refine::warn_unread_flags(&args.build, sys, true);
        let ctx = Context {
            args,
            pool: pool.as_ref(),
            sink: &sink,
            name: &name,
            source: &source,
        };
        match compile_system(&ctx, sys, &specs, &mut written) {
            Some(reports) => unrealizable.extend(
                reports
                    .iter()
                    .filter(|r| !r.controller.realizable)
                    .map(|r| r.controller.spec.clone()),
            ),
            None => code = EXIT_INPUT,
        }
    }
    written.warn(args);
    // `--check` first: stale outputs are reported (and exit 1) before an unrealizable spec.
    if args.check && code == EXIT_OK {
        code = super::check_outputs::run(args, &program, sink.into_files());
    }
    if code == EXIT_OK && args.require_realizable && !unrealizable.is_empty() {
        let e = SynthesisError::Unrealizable {
            count: unrealizable.len(),
            specs: unrealizable.join(", "),
        };
        eprint!("{}", render_plain(&e, "", ""));
        return EXIT_UNREALIZABLE;
    }
    code
}

/// The seconds the whole run may take: `--max-seconds` when given (the file's `max_seconds`
/// bounds only its refinement rounds). [`super::outputs::on_deadline`] holds the run to it.
fn budget(args: &CompileArgs) -> Option<f64> {
    args.overrides().max_seconds
}

/// What the stages of every system share.
struct Context<'a> {
    args: &'a CompileArgs,
    /// The worker pool of `--threads` (the global one otherwise).
    pool: Option<&'a rayon::ThreadPool>,
    sink: &'a Sink,
    /// The file's name and text, for the diagnostics.
    name: &'a str,
    source: &'a str,
}

impl Context<'_> {
    /// Runs `f` in the worker pool of `--threads`, if any.
    fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

/// Stages 2-6 for one system: the abstraction (or the refined cover with its controllers),
/// its files, then the specs' automata, controllers and files, and the summary lines. `None`
/// when a diagnostic was printed.
fn compile_system(
    ctx: &Context,
    sys: &System,
    specs: &[&Spec],
    written: &mut Written,
) -> Option<Vec<SpecReport>> {
    let (args, name, source) = (ctx.args, ctx.name, ctx.source);
    let plan = pipeline::plan(&args.overrides(), sys);
    // Spec-guided refinement builds the cover and the controllers together.
    let mut timings = Timings::default();
    let built = if pipeline::refine_wanted(&args.overrides(), sys) {
        match ctx.install(|| super::refine::run(args, sys, &plan, specs)) {
            Ok(r) => {
                timings.add_refinement(&r.phases);
                Ok((r.abstraction, Some(r.controllers)))
            }
            Err(super::refine::RefineStageError::Refine(e)) => Err(render_plain(&e, name, source)),
            Err(super::refine::RefineStageError::Stage(e)) => Err(e.render(name, source)),
        }
    } else {
        print_head(sys, &plan);
        let start = std::time::Instant::now();
        let built = ctx.install(|| build_abstraction(sys, &plan));
        timings.abstraction += start.elapsed().as_secs_f64();
        built
            .map(|a| (a, None))
            .map_err(|e| render_plain(&e, name, source))
    };
    let (abs, controllers) = match built {
        Ok(a) => a,
        Err(text) => {
            eprint!("{text}");
            return None;
        }
    };
    print_remainder(&abs);
    let written_before = written.seconds;
    let fitted = super::size::fit(args, sys, &abs);
    let args = fitted.as_ref().unwrap_or(args);
    if let Err(e) = write_abstraction(args, sys, &plan, &abs, ctx.sink, written) {
        match e {
            StageError::Io(reason) => RunError::Write { reason }.report(),
            e => eprint!("{}", e.render(name, source)),
        }
        return None;
    }
    // Stages 4-6: automata, controllers, pictures (see `synthesis_stage`).
    let pre = controllers.as_deref();
    let done = ctx.install(|| {
        synthesis_stage(
            args, sys, &plan, &abs, specs, pre, ctx.sink, written, source,
        )
    });
    match done {
        Ok(reports) => {
            print_controllers(sys, &abs, &reports);
            if args.timings {
                timings.add_synthesis(&reports);
                timings.writing = written.seconds - written_before;
                println!("{}", timings.line(&sys.name));
            }
            Some(reports)
        }
        Err(e) => {
            eprint!("{}", e.render(name, source));
            None
        }
    }
}

/// The files written so far, for the size warning.
#[derive(Debug, Default)]
struct Written {
    bytes: u64,
    files: Vec<(PathBuf, u64)>,
    /// Wall-clock seconds spent writing them (`--timings`).
    seconds: f64,
}

impl Written {
    fn add(&mut self, path: &Path) {
        if let Ok(m) = std::fs::metadata(path) {
            self.bytes += m.len();
            self.files.push((path.to_path_buf(), m.len()));
        }
    }

    /// Warns on stderr when the files passed `--warn-size` MB, naming the largest.
    fn warn(&self, args: &CompileArgs) {
        let limit = args.warn_size.saturating_mul(1_000_000);
        if self.bytes <= limit {
            return;
        }
        let mut big = self.files.clone();
        big.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let list: Vec<String> = big
            .iter()
            .take(3)
            .map(|(p, n)| format!("`{}` {}", p.display(), human_bytes(*n as usize)))
            .collect();
        RunError::LargeOutput {
            size: human_bytes(self.bytes as usize),
            files: self.files.len(),
            limit: args.warn_size,
            largest: list.join(", "),
        }
        .report();
    }
}

/// A usage error found before building, as a coded diagnostic.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum UsageError {
    /// `--emit none` beside another format.
    #[error("`--emit none` cannot be combined with other formats")]
    #[diagnostic(
        code(pwac::cli::emit_none),
        help("write `--emit none` alone for the summary only, or list the formats to write")
    )]
    EmitNone,
    /// The input grid has too many classes.
    #[error("an input grid of {k} per axis over {m} input(s) of `{system}` has {classes} classes, more than {max}")]
    #[diagnostic(
        code(pwac::cli::grid_too_fine),
        help("use at most `--inputs-grid {best}` (each class gets its successors computed exactly in every cell)")
    )]
    GridTooFine {
        /// The system.
        system: String,
        /// K.
        k: usize,
        /// The number of inputs.
        m: usize,
        /// `K^m` (saturated).
        classes: String,
        /// [`MAX_GRID_CLASSES`].
        max: usize,
        /// The largest K within the bound.
        best: usize,
    },
    /// The output directory cannot be created.
    #[error("cannot create the output directory `{dir}`: {reason}")]
    #[diagnostic(
        code(pwac::cli::out_dir),
        help("pass a writable directory with `--out-dir`, or `--emit none` to write nothing")
    )]
    OutDir {
        /// The directory.
        dir: String,
        /// The system's error.
        reason: String,
    },
}

/// Checks everything that needs no geometry, before anything is built; prints the
/// diagnostics and returns the exit code when something is wrong.
fn validate(args: &CompileArgs, program: &Program, name: &str, source: &str) -> Option<i32> {
    let mut errors: Vec<(String, i32)> = Vec::new();
    let fail = |errors: &mut Vec<(String, i32)>, text: String, c: i32| {
        if !errors.iter().any(|(t, _)| *t == text) {
            errors.push((text, c));
        }
    };
    let only = args.spec.as_deref();
    for (text, c) in super::check::spec_errors(program, only, args.build.semantics, name, source) {
        fail(&mut errors, text, c);
    }
    for sys in &program.systems {
        let specs: Vec<&Spec> = program
            .specs
            .iter()
            .filter(|s| s.system == sys.name)
            .filter(|s| args.spec.as_ref().is_none_or(|n| *n == s.name))
            .collect();
        let m = sys.input_vars.len();
        for spec in &specs {
            let choice = pipeline::choose(&args.overrides(), sys, spec);
            if let (Semantics::Game, Some(k)) = (choice.semantics, choice.grid) {
                let classes = grid_class_count(k, m);
                if classes > MAX_GRID_CLASSES {
                    let best = (1..=k)
                        .rev()
                        .find(|&b| grid_class_count(b, m) <= MAX_GRID_CLASSES)
                        .unwrap_or(1);
                    let e = UsageError::GridTooFine {
                        system: sys.name.clone(),
                        k,
                        m,
                        classes: if classes == usize::MAX {
                            "too many".into()
                        } else {
                            classes.to_string()
                        },
                        max: MAX_GRID_CLASSES,
                        best,
                    };
                    fail(&mut errors, render_plain(&e, name, source), EXIT_USAGE);
                }
            }
        }
    }
    if !args.emit.contains(&EmitFormat::None) && !args.check {
        // Created now, so that an impossible directory is reported before minutes of work
        // (`--check` writes nothing, not even the directory).
        if let Err(reason) = writable_dir(&args.out_dir) {
            let e = UsageError::OutDir {
                dir: args.out_dir.display().to_string(),
                reason,
            };
            fail(&mut errors, render_plain(&e, name, source), EXIT_USAGE);
        }
    }
    if errors.is_empty() {
        return None;
    }
    for (e, _) in &errors {
        eprint!("{e}");
    }
    errors.iter().map(|(_, c)| *c).max()
}

/// Creates `dir` and checks that a file can be made in it (a read-only directory exists but
/// takes no file), with a probe file removed at once.
fn writable_dir(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let probe = dir.join(format!(".pwac-probe-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(|e| format!("cannot write in it: {e}"))?;
    std::fs::remove_file(&probe).map_err(|e| e.to_string())
}

/// What the synthesis stage reports about one spec.
#[derive(Debug, Clone)]
pub struct SpecReport {
    /// The controller.
    pub controller: Controller,
    /// The input classes, as printed (`label components` or `grid K`).
    pub classes: String,
    /// Wall-clock seconds of the synthesis (automaton excluded).
    pub seconds: f64,
    /// Of those, the seconds spent computing input classes.
    pub class_seconds: f64,
}

/// A failure of the synthesis stage, rendered against the source when it has a span.
#[derive(Debug)]
pub enum StageError {
    /// The automaton or the controller of a spec.
    Solve(SolveError),
    /// An output file could not be written.
    Io(String),
}

impl StageError {
    /// The error as text, against the source when it has a span.
    pub fn render(&self, name: &str, source: &str) -> String {
        match self {
            StageError::Solve(e) => e.render(name, source),
            StageError::Io(m) => render_plain(&RunError::Write { reason: m.clone() }, name, source),
        }
    }
}

/// Stages 4-6 for one system: per spec its DFA (`<system>.<spec>.automaton.{json,dot}`),
/// its controller (`<system>.<spec>.controller.{json,dot}`) and, for 2-D systems, its
/// picture (`<system>.<spec>.svg`, one per controller).
#[allow(clippy::too_many_arguments)]
fn synthesis_stage(
    args: &CompileArgs,
    sys: &System,
    plan: &BuildOptions<'_>,
    abs: &Abstraction,
    specs: &[&Spec],
    solved: Option<&[Controller]>,
    sink: &Sink,
    written: &mut Written,
    source: &str,
) -> Result<Vec<SpecReport>, StageError> {
    let progress = Progress::new();
    if !specs.is_empty() && !args.emit.contains(&EmitFormat::None) {
        sink.create_dir(&args.out_dir).map_err(StageError::Io)?;
    }
    let overrides = args.overrides();
    let mut reports = Vec::new();
    let mut cache = ClassCache::new();
    let mut svg_noted = false;
    for (i, spec) in specs.iter().enumerate() {
        // A controller of the refinement rounds was solved on this very cover.
        let pre = solved.and_then(|cs| cs.get(i));
        let mut choice = pipeline::choose(&overrides, sys, spec);
        // Refinement may have chosen the classes (its default grid): report those.
        if let Some(c) = pre {
            if choice.semantics == Semantics::Game {
                choice.grid = c.inputs_grid;
            }
        }
        if choice.grid_ignored {
            let e = SynthesisError::GridIgnored {
                spec: spec.name.clone(),
            };
            eprint!("{}", render_plain(&e, "", ""));
        }
        pipeline::check_grid_memory(sys, abs, &choice, plan.max_memory)
            .map_err(StageError::Solve)?;
        progress.line(&format!(
            "synthesising `{}` ({}) on {} cells",
            spec.name,
            match (choice.semantics, choice.grid) {
                (Semantics::Paper, _) => Semantics::Paper.to_string(),
                (Semantics::Game, Some(k)) => format!("{}, grid {k}", Semantics::Game),
                (Semantics::Game, None) => format!("{}, label components", Semantics::Game),
            },
            abs.cells.len()
        ));
        let start = std::time::Instant::now();
        let classes_before = cache.seconds();
        let (c, dfa) =
            pipeline::solve_spec(sys, abs, spec, &choice, pre, &mut cache, plan.max_memory)
                .map_err(StageError::Solve)?;
        let seconds = start.elapsed().as_secs_f64();
        let class_seconds = cache.seconds() - classes_before;
        let provenance = Provenance {
            formula: spec_formula(&spec.body),
            written: written_formula(source, spec.span),
            settings: pipeline::settings_doc(&overrides, sys, spec),
        };
        let subject = Subject::Spec {
            sys,
            abs,
            spec: &spec.name,
            dfa: &dfa,
            controller: &c,
            provenance: Some(&provenance),
        };
        put_files(args, &subject, sink, written, &progress, &mut svg_noted)?;
        reports.push(SpecReport {
            classes: match (choice.semantics, choice.grid) {
                (Semantics::Game, Some(k)) => format!("grid {k}"),
                _ => "label components".into(),
            },
            controller: c,
            seconds,
            class_seconds,
        });
    }
    progress.finish();
    Ok(reports)
}

/// Writes the files of every `--emit` format for `subject`, in the order of [`Format::ALL`]
/// (creating the output directory before the first). A format that has no file for it says
/// why once per system (`noted`).
fn put_files(
    args: &CompileArgs,
    subject: &Subject,
    sink: &Sink,
    written: &mut Written,
    progress: &Progress,
    noted: &mut bool,
) -> Result<(), StageError> {
    let mut dir_made = false;
    for format in Format::ALL {
        if !args.formats().iter().any(|f| f.format() == Some(format)) {
            continue;
        }
        // The writing's seconds (`--timings`) include rendering the text.
        let start = std::time::Instant::now();
        let files = crate::emit::files::files(format, subject)
            .map_err(|e| StageError::Solve(SolveError::Synthesis(SynthesisError::from(e))))?;
        for file in files {
            let path = args.out_dir.join(&file.name);
            if let Contents::Skipped(note) = &file.contents {
                if !*noted {
                    *noted = true;
                    eprintln!("note: {note}");
                }
                continue;
            }
            if !dir_made {
                sink.create_dir(&args.out_dir).map_err(StageError::Io)?;
                dir_made = true;
            }
            if !args.check {
                progress.line(&format!("writing `{}`", path.display()));
            }
            match file.contents {
                Contents::Text(text) => sink.put(path.clone(), text),
                Contents::Stream(write) => sink.put_with(path.clone(), write),
                Contents::Skipped(_) => Ok(()),
            }
            .map_err(StageError::Io)?;
            if !args.check {
                written.add(&path);
            }
        }
        written.seconds += start.elapsed().as_secs_f64();
    }
    Ok(())
}

/// Usage errors the argument parser cannot express (ranges are the parser's).
fn check_usage(args: &CompileArgs) -> Option<i32> {
    if let Some(e) = args.build.precision {
        if !(e > 0.0 && e.is_finite()) {
            RunError::Precision { value: e }.report();
            return Some(EXIT_USAGE);
        }
    }
    if args.emit.contains(&EmitFormat::None) && args.emit.len() > 1 {
        eprint!("{}", render_plain(&UsageError::EmitNone, "", ""));
        return Some(EXIT_USAGE);
    }
    None
}

/// Stage 1: the front end. Diagnostics go to stderr.
fn load(args: &CompileArgs) -> Result<(Program, String), i32> {
    match crate::lower::compile_file(&args.file) {
        Ok(p) => {
            let name = args.file.display().to_string();
            eprint!("{}", crate::sema::lint::render_warnings(&name, &p.1));
            Ok(p)
        }
        Err(e) => {
            eprint!("{}", e.render(&args.file.display().to_string()));
            let n = e.diagnostics.len();
            eprintln!(
                "error: `{}` has {n} error{}",
                args.file.display(),
                if n == 1 { "" } else { "s" }
            );
            Err(EXIT_INPUT)
        }
    }
}

/// Stage 3: `<system>.abstraction.json` and `.dot`, as asked by `--emit`.
fn write_abstraction(
    args: &CompileArgs,
    sys: &System,
    plan: &BuildOptions<'_>,
    abs: &Abstraction,
    sink: &Sink,
    written: &mut Written,
) -> Result<(), StageError> {
    let build = pipeline::build_doc(&args.overrides(), sys);
    let subject = Subject::Abstraction {
        sys,
        split: &plan.split,
        abs,
        opts: AbstractionEmitOptions {
            timings: args.timings,
            build: Some(&build),
        },
    };
    let progress = Progress::new();
    put_files(args, &subject, sink, written, &progress, &mut false)?;
    progress.finish();
    Ok(())
}
