//! `pwac compile FILE`: the front end, then per system the abstraction A_M (written as
//! `<system>.abstraction.{json,dot}`), then the automata and controllers of its specs.
//!
//! Each stage is a function of its own, so that later stages slot in after the abstraction
//! (see the marked place in [`run`]). Order precedence: `--order` / `--precision` on the
//! command line, then the file's `abstraction` block, then
//! [`DEFAULT_ORDER`](crate::abstraction::DEFAULT_ORDER). The state bound: `--max-states`,
//! then the file's `max_states`, then [`DEFAULT_MAX_STATES`]; the transition bound likewise
//! (`--max-transitions`, `max_transitions`, [`DEFAULT_MAX_TRANSITIONS`]); the memory budget
//! is `--max-memory`, then [`default_max_memory`].
//!
//! Everything that needs no geometry is checked before anything is built: the flags' ranges
//! (by the argument parser), `--emit none` alone, the input grid's class count, `--semantics
//! paper` on an LTL spec, and that `--out-dir` can be created. Progress goes to stderr: a bar
//! on a terminal, plain lines otherwise (CI logs); each order's row of the summary table is
//! printed on stdout as soon as the order is built.

use super::error::RunError;
use super::outputs::Sink;
use super::{
    CompileArgs, EmitFormat, SemanticsArg, EXIT_INPUT, EXIT_OK, EXIT_UNREALIZABLE, EXIT_USAGE,
    MAX_GRID_CLASSES,
};
use crate::abstraction::{
    self, Abstraction, BuildOptions, OrderStats, OrderTarget, DEFAULT_MAX_STATES,
    DEFAULT_MAX_TRANSITIONS, DEFAULT_ORDER,
};
use crate::diagnostics::render_plain;
use crate::emit::abstraction::{abstraction_dot, write_abstraction_json, AbstractionEmitOptions};
use crate::model::{Program, Semantics, Spec, SpecBody, System};
use crate::polytope::SplitPolicy;
use crate::resources::{
    default_max_memory, human_bytes, BYTES_PER_CLASS_ENTRY, BYTES_PER_PRODUCT_STATE,
};
use crate::synthesis::{
    self, classes::ClassChoice, Controller, InputClass, Overlap, SynthesisError,
};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The resolved abstraction settings of one system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbstractionPlan {
    /// Which order to build.
    pub target: OrderTarget,
    /// The split policy.
    pub split: SplitPolicy,
    /// The state bound.
    pub max_states: usize,
    /// The transition bound (per order).
    pub max_transitions: usize,
    /// The memory budget in bytes.
    pub max_memory: usize,
}

/// Resolves the order, precision and state and transition bounds of a system from the flags and the file.
pub fn plan(args: &CompileArgs, sys: &System) -> AbstractionPlan {
    let file = &sys.abstraction;
    let target = match (args.order, args.precision, file.order, file.precision) {
        (Some(m), _, _, _) => OrderTarget::Order(m),
        (None, Some(e), _, _) => OrderTarget::Precision(e),
        (None, None, Some(m), _) => OrderTarget::Order(m),
        (None, None, None, Some(e)) => OrderTarget::Precision(e),
        (None, None, None, None) => OrderTarget::Order(DEFAULT_ORDER),
    };
    AbstractionPlan {
        target,
        split: file.split,
        max_states: args
            .max_states
            .or(file.max_states)
            .unwrap_or(DEFAULT_MAX_STATES),
        max_transitions: args
            .max_transitions
            .or(file.max_transitions)
            .unwrap_or(DEFAULT_MAX_TRANSITIONS),
        max_memory: args.max_memory.unwrap_or_else(default_max_memory),
    }
}

/// Runs `pwac compile`; returns the exit code.
pub fn run(args: &CompileArgs) -> i32 {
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
        let plan = plan(args, sys);
        let specs: Vec<&Spec> = program
            .specs
            .iter()
            .filter(|s| s.system == sys.name)
            .filter(|s| args.spec.as_ref().is_none_or(|n| *n == s.name))
            .collect();
        // Spec-guided refinement builds the cover and the controllers together.
        let refined = super::refine::wanted(args, sys);
        let built = if refined {
            let r = match &pool {
                Some(p) => p.install(|| super::refine::run(args, sys, &plan, &specs)),
                None => super::refine::run(args, sys, &plan, &specs),
            };
            match r {
                Ok(r) => Ok((r.abstraction, Some(r.controllers))),
                Err(super::refine::RefineStageError::Refine(e)) => {
                    Err(render_plain(&e, &name, &source))
                }
                Err(super::refine::RefineStageError::Stage(e)) => Err(e.render(&name, &source)),
            }
        } else {
            print_head(sys, &plan);
            match &pool {
                Some(p) => p.install(|| build_abstraction(sys, &plan)),
                None => build_abstraction(sys, &plan),
            }
            .map(|a| (a, None))
            .map_err(|e| render_plain(&e, &name, &source))
        };
        let (abs, controllers) = match built {
            Ok(a) => a,
            Err(text) => {
                eprint!("{text}");
                code = EXIT_INPUT;
                continue;
            }
        };
        print_remainder(&abs);
        if let Err(reason) = write_abstraction(args, sys, &plan, &abs, &sink, &mut written) {
            RunError::Write { reason }.report();
            code = EXIT_INPUT;
            continue;
        }
        // Stages 4-6: automata, controllers, pictures (see `synthesis_stage`).
        let pre = controllers.as_deref();
        let done = match &pool {
            Some(p) => p.install(|| {
                synthesis_stage(args, sys, &plan, &abs, &specs, pre, &sink, &mut written)
            }),
            None => synthesis_stage(args, sys, &plan, &abs, &specs, pre, &sink, &mut written),
        };
        let reports = match done {
            Ok(r) => r,
            Err(e) => {
                eprint!("{}", e.render(&name, &source));
                code = EXIT_INPUT;
                continue;
            }
        };
        print_controllers(sys, &abs, &reports);
        unrealizable.extend(
            reports
                .iter()
                .filter(|r| !r.controller.realizable)
                .map(|r| r.controller.spec.clone()),
        );
    }
    written.warn(args);
    if code == EXIT_OK && args.require_realizable && !unrealizable.is_empty() {
        RunError::Unrealizable {
            count: unrealizable.len(),
            specs: unrealizable.join(", "),
        }
        .report();
        return EXIT_UNREALIZABLE;
    }
    if args.check && code == EXIT_OK {
        return super::check_outputs::run(args, &program, sink.into_files());
    }
    code
}

/// The files written so far, for the size warning.
#[derive(Debug, Default)]
struct Written {
    bytes: u64,
    files: Vec<(PathBuf, u64)>,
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
    /// The synthesis would pass the memory budget.
    #[error("the input classes of `{system}` would need about {need} of memory, more than the budget of {budget}")]
    #[diagnostic(
        code(pwac::synthesis::too_much_memory),
        help("use a coarser `--inputs-grid`, a lower `--order`, or raise `--max-memory`")
    )]
    TooMuchMemory {
        /// The system.
        system: String,
        /// The estimate.
        need: String,
        /// The budget.
        budget: String,
    },
    /// The game's product (cells × automaton states) would pass the memory budget.
    #[error("the game of `{spec}` on `{system}` has {product} product states ({cells} cells, {automaton} automaton states) and would need about {need} of memory, more than the budget of {budget}")]
    #[diagnostic(
        code(pwac::synthesis::too_much_memory),
        help("split the spec into smaller ones, use a lower `--order`, or raise `--max-memory`")
    )]
    ProductTooLarge {
        /// The system.
        system: String,
        /// The spec.
        spec: String,
        /// Cells × automaton states.
        product: usize,
        /// Cells of A_M.
        cells: usize,
        /// States of the spec's automaton over the cells' letters.
        automaton: usize,
        /// The estimate.
        need: String,
        /// The budget.
        budget: String,
    },
}

/// The number of classes of a K-per-axis grid over `m` inputs, saturated.
fn grid_classes(k: usize, m: usize) -> usize {
    (0..m).fold(1usize, |n, _| n.saturating_mul(k))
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
    for (text, c) in super::check::spec_errors(program, only, args.semantics, name, source) {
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
            let semantics = semantics_of(args.semantics, sys, spec);
            let grid = args.inputs_grid.or(sys.controller.inputs_grid);
            if let (Semantics::Game, Some(k)) = (semantics, grid) {
                let classes = grid_classes(k, m);
                if classes > MAX_GRID_CLASSES {
                    let best = (1..=k)
                        .rev()
                        .find(|&b| grid_classes(b, m) <= MAX_GRID_CLASSES)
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
        if let Err(e) = std::fs::create_dir_all(&args.out_dir) {
            let e = UsageError::OutDir {
                dir: args.out_dir.display().to_string(),
                reason: e.to_string(),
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

/// What the synthesis stage reports about one spec.
#[derive(Debug, Clone)]
pub struct SpecReport {
    /// The controller.
    pub controller: Controller,
    /// The input classes, as printed (`label components` or `grid K`).
    pub classes: String,
    /// Wall-clock seconds of the synthesis (automaton excluded).
    pub seconds: f64,
}

/// A failure of the synthesis stage, rendered against the source when it has a span.
#[derive(Debug)]
pub enum StageError {
    /// The spec could not be translated.
    Ltl(crate::ltl::LtlError),
    /// Synthesis failed.
    Synthesis(SynthesisError),
    /// An output file could not be written.
    Io(String),
    /// A bound checked before the work would be passed.
    Usage(UsageError),
}

impl StageError {
    /// The error as text, against the source when it has a span.
    pub fn render(&self, name: &str, source: &str) -> String {
        match self {
            StageError::Ltl(e) => render_plain(e, name, source),
            StageError::Synthesis(e) => render_plain(e, name, source),
            StageError::Io(m) => render_plain(&RunError::Write { reason: m.clone() }, name, source),
            StageError::Usage(e) => render_plain(e, name, source),
        }
    }
}

/// The semantics of a spec: `--semantics`, then the file's `controller` block, then `paper`
/// for region automata and `game` for formulas.
pub fn semantics_of(args_sem: Option<SemanticsArg>, sys: &System, spec: &Spec) -> Semantics {
    match (args_sem, sys.controller.semantics) {
        (Some(SemanticsArg::Paper), _) => Semantics::Paper,
        (Some(SemanticsArg::Game), _) => Semantics::Game,
        (None, Some(s)) => s,
        (None, None) => match spec.body {
            SpecBody::Runs(_) => Semantics::Paper,
            SpecBody::Ltl(_) => Semantics::Game,
        },
    }
}

/// Synthesises one spec on `abs` (for `game`, the DFA over the letters of its cells), under
/// the default memory budget.
pub fn synthesize_spec(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
) -> Result<(Controller, crate::ltl::Automaton), StageError> {
    synthesize_spec_cached(
        sys,
        abs,
        spec,
        semantics,
        grid,
        &mut ClassCache::new(),
        default_max_memory(),
    )
}

/// Input classes per grid choice (`None`: label components), shared by the specs of a system.
pub type ClassCache = std::collections::BTreeMap<Option<usize>, Vec<Vec<InputClass>>>;

/// [`synthesize_spec`] with a cache of input classes and a memory budget for the game's
/// product (checked before it is allocated).
pub fn synthesize_spec_cached(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
    cache: &mut ClassCache,
    max_memory: usize,
) -> Result<(Controller, crate::ltl::Automaton), StageError> {
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    match (semantics, &spec.body) {
        (Semantics::Paper, SpecBody::Runs(runs)) => {
            let dfa = crate::synthesis::spec_dfa(&spec.body, &props).map_err(StageError::Ltl)?;
            let c = synthesis::paper::synthesize(sys, abs, runs, &spec.name, Overlap::FullDim)
                .map_err(StageError::Synthesis)?;
            Ok((c, dfa))
        }
        (Semantics::Paper, SpecBody::Ltl(_)) => {
            Err(StageError::Synthesis(SynthesisError::PaperNeedsRuns {
                spec: spec.name.clone(),
            }))
        }
        (Semantics::Game, _) => {
            // The automaton over the letters that occur: the cells' labels, and the
            // remainder's empty one.
            let mut labels: Vec<Vec<usize>> = abs.cells.iter().map(|c| c.labels.clone()).collect();
            if abs.remainder.is_some() {
                labels.push(Vec::new());
            }
            let table =
                crate::ltl::spec_dfa_over(&spec.body, &props, &labels).map_err(StageError::Ltl)?;
            let states = synthesis::game::product_states(abs, &table);
            let need = states.saturating_mul(BYTES_PER_PRODUCT_STATE);
            if need > max_memory {
                return Err(StageError::Usage(UsageError::ProductTooLarge {
                    system: sys.name.clone(),
                    spec: spec.name.clone(),
                    product: states,
                    cells: abs.cells.len(),
                    automaton: table.len(),
                    need: human_bytes(need),
                    budget: human_bytes(max_memory),
                }));
            }
            let choice = match grid {
                Some(k) => ClassChoice::Grid(k),
                None => ClassChoice::Components(Overlap::FullDim),
            };
            let classes = match cache.entry(grid) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(e) => e.insert(
                    synthesis::classes::classes(sys, abs, choice).map_err(StageError::Synthesis)?,
                ),
            };
            let c = synthesis::game::solve(sys, abs, &table, &spec.name, choice, classes)
                .map_err(StageError::Synthesis)?;
            Ok((c, table.automaton))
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
    plan: &AbstractionPlan,
    abs: &Abstraction,
    specs: &[&Spec],
    solved: Option<&[Controller]>,
    sink: &Sink,
    written: &mut Written,
) -> Result<Vec<SpecReport>, StageError> {
    let wants = |f: EmitFormat| args.emit.contains(&f);
    let progress = Progress::new();
    if !specs.is_empty() && !args.emit.is_empty() && !args.emit.contains(&EmitFormat::None) {
        sink.create_dir(&args.out_dir).map_err(StageError::Io)?;
    }
    let mut write = |path: PathBuf, text: String| {
        progress.line(&format!("writing `{}`", path.display()));
        sink.put(path.clone(), text).map_err(StageError::Io)?;
        if !args.check {
            written.add(&path);
        }
        Ok::<(), StageError>(())
    };
    let mut reports = Vec::new();
    let mut cache = ClassCache::new();
    let mut svg_skipped = false;
    for (i, spec) in specs.iter().enumerate() {
        let semantics = semantics_of(args.semantics, sys, spec);
        let mut grid = args.inputs_grid.or(sys.controller.inputs_grid);
        if semantics == Semantics::Paper && grid.is_some() {
            RunError::GridIgnored {
                spec: spec.name.clone(),
            }
            .report();
            grid = None;
        }
        if let (Semantics::Game, Some(k)) = (semantics, grid) {
            // Each (cell, class) pair holds a successor set and its class polytope.
            let need = abs
                .cells
                .len()
                .saturating_mul(grid_classes(k, sys.input_vars.len()))
                .saturating_mul(BYTES_PER_CLASS_ENTRY);
            if need > plan.max_memory {
                return Err(StageError::Usage(UsageError::TooMuchMemory {
                    system: sys.name.clone(),
                    need: human_bytes(need),
                    budget: human_bytes(plan.max_memory),
                }));
            }
        }
        progress.line(&format!(
            "synthesising `{}` ({}) on {} cells",
            spec.name,
            match (semantics, grid) {
                (Semantics::Paper, _) => "paper".to_string(),
                (Semantics::Game, Some(k)) => format!("game, grid {k}"),
                (Semantics::Game, None) => "game, label components".to_string(),
            },
            abs.cells.len()
        ));
        let start = std::time::Instant::now();
        let (c, dfa) = match solved.and_then(|cs| cs.get(i)) {
            // Solved by the refinement rounds on this very cover (over the full DFA).
            Some(c) => {
                let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
                let dfa =
                    crate::synthesis::spec_dfa(&spec.body, &props).map_err(StageError::Ltl)?;
                (c.clone(), dfa)
            }
            None => synthesize_spec_cached(
                sys,
                abs,
                spec,
                semantics,
                grid,
                &mut cache,
                plan.max_memory,
            )?,
        };
        let seconds = start.elapsed().as_secs_f64();
        // `<system>.<spec>`: two systems with a spec of the same name do not collide.
        let stem = format!("{}.{}", sys.name, spec.name);
        if wants(EmitFormat::Json) {
            write(
                out_path(&args.out_dir, &stem, "automaton.json"),
                crate::emit::layout::to_string(&crate::emit::automaton::automaton_json(&dfa)),
            )?;
            write(
                out_path(&args.out_dir, &stem, "controller.json"),
                crate::emit::controller::controller_json(&c, &sys.name, abs),
            )?;
        }
        if wants(EmitFormat::Dot) {
            write(
                out_path(&args.out_dir, &stem, "automaton.dot"),
                crate::emit::automaton::automaton_dot(&dfa),
            )?;
            write(
                out_path(&args.out_dir, &stem, "controller.dot"),
                crate::emit::controller::controller_dot(&c, abs),
            )?;
        }
        if wants(EmitFormat::Svg) {
            let svg = crate::emit::svg::controller_svg(sys, abs, &c)
                .map_err(|e| StageError::Synthesis(e.into()))?;
            match svg {
                Some(svg) => write(
                    out_path(&args.out_dir, &format!("{}.{}", sys.name, spec.name), "svg"),
                    svg,
                )?,
                None if !svg_skipped => {
                    svg_skipped = true;
                    eprintln!(
                        "note: no SVG for `{}`: pictures are drawn for 1-D and 2-D systems only, it has {} state variables",
                        sys.name,
                        sys.state_vars.len()
                    );
                }
                None => {}
            }
        }
        reports.push(SpecReport {
            classes: match (semantics, grid) {
                (Semantics::Game, Some(k)) => format!("grid {k}"),
                _ => "label components".into(),
            },
            controller: c,
            seconds,
        });
    }
    progress.finish();
    Ok(reports)
}

/// Progress of the synthesis and writing stage on stderr: a spinner on a terminal, plain
/// lines otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn new() -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new_spinner();
            pb.enable_steady_tick(std::time::Duration::from_millis(200));
            pb
        });
        Progress { bar }
    }

    fn line(&self, msg: &str) {
        match &self.bar {
            Some(pb) => pb.set_message(msg.to_string()),
            None => eprintln!("progress: {msg}"),
        }
    }

    fn finish(&self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

/// One line per controller, and for unrealizable specs what to try.
fn print_controllers(sys: &System, abs: &Abstraction, reports: &[SpecReport]) {
    for r in reports {
        let c = &r.controller;
        let sem = match c.semantics {
            Semantics::Paper => "paper",
            Semantics::Game => "game",
        };
        println!(
            "spec `{}` ({sem}, {}): coverage {:.2} %, {} winning initial cell(s), {} product entries, max rank {}, {:.4} s",
            c.spec,
            r.classes,
            c.coverage * 100.0,
            c.initial_rank.iter().flatten().count(),
            c.entries.len(),
            c.max_rank(),
            r.seconds
        );
        if !c.realizable {
            let shown: Vec<String> = c
                .losing_initial
                .iter()
                .take(12)
                .map(|s| s.to_string())
                .collect();
            let more = c.losing_initial.len().saturating_sub(12);
            let at = if abs.rounds.is_empty() {
                format!("at order {}", abs.order)
            } else {
                format!("after {} refinement round(s)", abs.rounds.len() - 1)
            };
            println!(
                "  unrealizable {at}: no initial cell of `{}` wins ({} losing initial cell(s): {}{}); best coverage reached {:.2} %",
                sys.name,
                c.losing_initial.len(),
                if shown.is_empty() { "none".to_string() } else { shown.join(", ") },
                if more > 0 { format!(", … {more} more") } else { String::new() },
                c.coverage * 100.0
            );
            let first = if !abs.rounds.is_empty() {
                "raise the refinement budget (`--max-states`, `--max-seconds`)".to_string()
            } else if c.inputs_grid.is_none() {
                // With label components a finer cover can merge input classes, so a higher
                // order is no sure gain (docs/controllers.md): refinement only keeps gains.
                format!(
                    "refine where the spec needs it (`--refine`), raise the order (`--order {}`)",
                    abs.order + 1
                )
            } else {
                format!(
                    "raise the order (`--order {}`) or refine (`--refine`)",
                    abs.order + 1
                )
            };
            println!(
                "  hint: {first}{}",
                match c.semantics {
                    Semantics::Game => format!(
                        " or refine the inputs (`--inputs-grid {}`)",
                        c.inputs_grid.map_or(2, |k| 2 * k)
                    ),
                    Semantics::Paper =>
                        " or try `--semantics game` with `--inputs-grid 2`".to_string(),
                }
            );
        }
    }
}

/// Usage errors the argument parser cannot express (ranges are the parser's).
fn check_usage(args: &CompileArgs) -> Option<i32> {
    if let Some(e) = args.precision {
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

/// Stage 2: the abstraction, with progress on stderr (a bar on a terminal, a plain line per
/// order and every few seconds otherwise) and each order's row on stdout as it is done.
pub fn build_abstraction(
    sys: &System,
    plan: &AbstractionPlan,
) -> Result<Abstraction, abstraction::AbstractionError> {
    let tty = std::io::stderr().is_terminal();
    let bar = if tty {
        let pb = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} cells ({elapsed})",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        Some(pb)
    } else {
        None
    };
    let name = sys.name.clone();
    // Plain progress: a line every PLAIN_EVERY while an order is being built (orders that
    // take less show only their row).
    let last_line = std::sync::Mutex::new((usize::MAX, std::time::Instant::now()));
    let progress = |order: usize, done: usize, total: usize| {
        if let Some(pb) = &bar {
            if pb.length() != Some(total as u64) || done == 1 {
                pb.set_length(total as u64);
                pb.set_message(format!("{name}: order {order}"));
            }
            pb.set_position(done as u64);
        } else if let Ok(mut last) = last_line.lock() {
            if last.0 != order {
                *last = (order, std::time::Instant::now());
            } else if last.1.elapsed() >= PLAIN_EVERY {
                eprintln!("progress: `{name}` order {order}: {done}/{total} source cells done");
                last.1 = std::time::Instant::now();
            }
        }
    };
    let row = |o: &OrderStats| match &bar {
        Some(pb) => pb.suspend(|| println!("{}", order_row(o))),
        None => println!("{}", order_row(o)),
    };
    let opts = BuildOptions {
        target: plan.target,
        split: plan.split,
        max_states: plan.max_states,
        max_transitions: plan.max_transitions,
        max_memory: plan.max_memory,
        progress: Some(&progress),
        order_done: Some(&row),
    };
    let out = abstraction::build(sys, &opts);
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    out
}

/// How often plain progress lines are printed while an order is built.
const PLAIN_EVERY: std::time::Duration = std::time::Duration::from_secs(5);

/// The split policy as written in the language.
fn split_text(p: &SplitPolicy) -> String {
    match p {
        SplitPolicy::Contract { lambda, norm } => format!(
            "contract(lambda = {lambda}, norm = {})",
            match norm {
                crate::polytope::Norm::Euclid => "euclid",
                crate::polytope::Norm::Inf => "inf",
            }
        ),
        SplitPolicy::Bisect => "bisect".into(),
    }
}

/// The head of the summary table (like the paper's Table) on stdout; the rows follow as the
/// orders are built ([`order_row`]).
fn print_head(sys: &System, plan: &AbstractionPlan) {
    println!(
        "system `{}`: {} with split {}",
        sys.name,
        match plan.target {
            OrderTarget::Precision(e) => format!("the first A_M with Gran <= {e}"),
            OrderTarget::Order(m) => format!("A_{m}"),
        },
        split_text(&plan.split),
    );
    println!(
        "{:>5}  {:>8}  {:>11}  {:>9}  {:>12}  {:>9}  {:>8}",
        "order", "states", "transitions", "Gran", "Gran(euclid)", "seconds", "LPs"
    );
}

/// One row of the summary table.
fn order_row(o: &OrderStats) -> String {
    format!(
        "{:>5}  {:>8}  {:>11}  {:>9.4}  {:>12.4}  {:>9.4}  {:>8}",
        o.order, o.states, o.transitions, o.granularity, o.granularity_euclid, o.seconds, o.lps
    )
}

/// The remainder line under the table.
fn print_remainder(abs: &Abstraction) {
    if let Some(r) = abs.remainder {
        println!(
            "state {r} is the remainder X \\ ∪X_{}: no mode's dynamics are known to keep it \
             inside X, so no controller starts there (no geometry)",
            abs.order
        );
    }
}

fn out_path(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    dir.join(format!("{stem}.{ext}"))
}

/// Stage 3: `<system>.abstraction.json` and `.dot`, as asked by `--emit`.
fn write_abstraction(
    args: &CompileArgs,
    sys: &System,
    plan: &AbstractionPlan,
    abs: &Abstraction,
    sink: &Sink,
    written: &mut Written,
) -> Result<(), String> {
    let wants = |f: EmitFormat| args.emit.contains(&f);
    if !wants(EmitFormat::Json) && !wants(EmitFormat::Dot) {
        return Ok(());
    }
    sink.create_dir(&args.out_dir)?;
    let progress = Progress::new();
    if wants(EmitFormat::Json) {
        let opts = AbstractionEmitOptions {
            timings: args.timings,
        };
        // Streamed: the in-memory JSON of a large order costs GBs.
        let path = out_path(&args.out_dir, &sys.name, "abstraction.json");
        progress.line(&format!("writing `{}`", path.display()));
        sink.put_with(path.clone(), |w| {
            write_abstraction_json(w, sys, &plan.split, abs, opts)
        })?;
        if !args.check {
            written.add(&path);
        }
    }
    if wants(EmitFormat::Dot) {
        let path = out_path(&args.out_dir, &sys.name, "abstraction.dot");
        progress.line(&format!("writing `{}`", path.display()));
        sink.put(path.clone(), abstraction_dot(sys, abs))?;
        if !args.check {
            written.add(&path);
        }
    }
    progress.finish();
    Ok(())
}
