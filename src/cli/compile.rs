//! `pwac compile FILE`: the front end, then per system the abstraction A_M (written as
//! `<system>.abstraction.{json,dot}`), then the automata and controllers of its specs.
//!
//! Each stage is a function of its own, so that later stages slot in after the abstraction
//! (see the marked place in [`run`]). Order precedence: `--order` / `--precision` on the
//! command line, then the file's `abstraction` block, then
//! [`DEFAULT_ORDER`](crate::abstraction::DEFAULT_ORDER). The state bound: `--max-states`,
//! then the file's `max_states`, then [`DEFAULT_MAX_STATES`]; the transition bound likewise
//! (`--max-transitions`, `max_transitions`, [`DEFAULT_MAX_TRANSITIONS`]).

use super::outputs::Sink;
use super::{CompileArgs, EmitFormat, SemanticsArg, EXIT_INPUT, EXIT_OK, EXIT_USAGE};
use crate::abstraction::{
    self, Abstraction, BuildOptions, OrderTarget, DEFAULT_MAX_STATES, DEFAULT_MAX_TRANSITIONS,
    DEFAULT_ORDER,
};
use crate::diagnostics::render_plain;
use crate::emit::abstraction::{abstraction_dot, write_abstraction_json, AbstractionEmitOptions};
use crate::model::{Program, Semantics, Spec, SpecBody, System};
use crate::polytope::SplitPolicy;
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
            eprintln!(
                "error: no spec named `{n}` in `{name}`\n  help: the specs are: {}",
                if known.is_empty() {
                    "(none)".to_string()
                } else {
                    known.join(", ")
                }
            );
            return EXIT_INPUT;
        }
    }
    let pool = match args.threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("error: cannot start {n} worker threads: {e}");
                return EXIT_INPUT;
            }
        },
        None => None,
    };
    let mut code = EXIT_OK;
    let sink = Sink::new(args.check);
    for sys in &program.systems {
        let plan = plan(args, sys);
        let built = match &pool {
            Some(p) => p.install(|| build_abstraction(sys, &plan)),
            None => build_abstraction(sys, &plan),
        };
        let abs = match built {
            Ok(a) => a,
            Err(e) => {
                eprint!("{}", render_plain(&e, &name, &source));
                code = EXIT_INPUT;
                continue;
            }
        };
        if let Err(msg) = write_abstraction(args, sys, &plan, &abs, &sink) {
            print_summary(sys, &plan, &abs, &[]);
            eprintln!("error: {msg}");
            code = EXIT_INPUT;
            continue;
        }
        // Stages 4-6: automata, controllers, pictures (see `synthesis_stage`).
        let specs: Vec<&Spec> = program
            .specs
            .iter()
            .filter(|s| s.system == sys.name)
            .filter(|s| args.spec.as_ref().is_none_or(|n| *n == s.name))
            .collect();
        let done = match &pool {
            Some(p) => p.install(|| synthesis_stage(args, sys, &abs, &specs, &sink)),
            None => synthesis_stage(args, sys, &abs, &specs, &sink),
        };
        let reports = match done {
            Ok(r) => r,
            Err(e) => {
                print_summary(sys, &plan, &abs, &[]);
                eprint!("{}", e.render(&name, &source));
                code = EXIT_INPUT;
                continue;
            }
        };
        print_summary(sys, &plan, &abs, &reports);
        print_controllers(sys, &abs, &reports);
    }
    if args.check && code == EXIT_OK {
        return super::check_outputs::run(args, &program, sink.into_files());
    }
    code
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
}

impl StageError {
    /// The error as text, against the source when it has a span.
    pub fn render(&self, name: &str, source: &str) -> String {
        match self {
            StageError::Ltl(e) => render_plain(e, name, source),
            StageError::Synthesis(e) => render_plain(e, name, source),
            StageError::Io(m) => format!("error: {m}\n"),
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

/// Synthesises one spec on `abs` (the DFA over the system's regions for `game`).
pub fn synthesize_spec(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
) -> Result<(Controller, crate::ltl::Automaton), StageError> {
    synthesize_spec_cached(sys, abs, spec, semantics, grid, &mut ClassCache::new())
}

/// Input classes per grid choice (`None`: label components), shared by the specs of a system.
pub type ClassCache = std::collections::BTreeMap<Option<usize>, Vec<Vec<InputClass>>>;

/// [`synthesize_spec`] with a cache of input classes.
pub fn synthesize_spec_cached(
    sys: &System,
    abs: &Abstraction,
    spec: &Spec,
    semantics: Semantics,
    grid: Option<usize>,
    cache: &mut ClassCache,
) -> Result<(Controller, crate::ltl::Automaton), StageError> {
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    let dfa = crate::ltl::spec_dfa(&spec.body, &props).map_err(StageError::Ltl)?;
    let c = match (semantics, &spec.body) {
        (Semantics::Paper, SpecBody::Runs(runs)) => {
            synthesis::paper::synthesize(sys, abs, runs, &spec.name, Overlap::FullDim)
        }
        (Semantics::Paper, SpecBody::Ltl(_)) => Err(SynthesisError::PaperNeedsRuns {
            spec: spec.name.clone(),
        }),
        (Semantics::Game, _) => {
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
            synthesis::game::synthesize_with(sys, abs, &dfa, &spec.name, choice, classes)
        }
    }
    .map_err(StageError::Synthesis)?;
    Ok((c, dfa))
}

/// Stages 4-6 for one system: per spec its DFA (`<system>.<spec>.automaton.{json,dot}`),
/// its controller (`<system>.<spec>.controller.{json,dot}`) and, for 2-D systems, the
/// picture of the first spec's controller (`<system>.svg`).
fn synthesis_stage(
    args: &CompileArgs,
    sys: &System,
    abs: &Abstraction,
    specs: &[&Spec],
    sink: &Sink,
) -> Result<Vec<SpecReport>, StageError> {
    let wants = |f: EmitFormat| args.emit.contains(&f);
    let write = |path: PathBuf, text: String| sink.put(path, text).map_err(StageError::Io);
    if !specs.is_empty() && !args.emit.is_empty() {
        sink.create_dir(&args.out_dir).map_err(StageError::Io)?;
    }
    let mut reports = Vec::new();
    let mut cache = ClassCache::new();
    for spec in specs {
        let semantics = semantics_of(args.semantics, sys, spec);
        let mut grid = args.inputs_grid.or(sys.controller.inputs_grid);
        if semantics == Semantics::Paper && grid.is_some() {
            eprintln!(
                "warning: input grids apply to `game` semantics only; `{}` uses K_M's label components",
                spec.name
            );
            grid = None;
        }
        let start = std::time::Instant::now();
        let (c, dfa) = synthesize_spec_cached(sys, abs, spec, semantics, grid, &mut cache)?;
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
        if wants(EmitFormat::Svg) && reports.is_empty() {
            let svg = crate::emit::svg::controller_svg(sys, abs, &c)
                .map_err(|e| StageError::Synthesis(e.into()))?;
            if let Some(svg) = svg {
                write(out_path(&args.out_dir, &sys.name, "svg"), svg)?;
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
    Ok(reports)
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
            "spec `{}` ({sem}, {}): coverage {:.2} %, {} winning initial cell(s), {} controller entries, max rank {}, {:.4} s",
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
            println!(
                "  unrealizable at order {}: no initial cell of `{}` wins ({} losing initial cell(s): {}{}); best coverage reached {:.2} %",
                abs.order,
                sys.name,
                c.losing_initial.len(),
                if shown.is_empty() { "none".to_string() } else { shown.join(", ") },
                if more > 0 { format!(", … {more} more") } else { String::new() },
                c.coverage * 100.0
            );
            println!(
                "  hint: raise the order (`--order {}`){}",
                abs.order + 1,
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

/// Usage errors the argument parser cannot express.
fn check_usage(args: &CompileArgs) -> Option<i32> {
    if args.threads == Some(0) {
        eprintln!("error: `--threads` must be at least 1");
        return Some(EXIT_USAGE);
    }
    if let Some(e) = args.precision {
        if !(e > 0.0 && e.is_finite()) {
            eprintln!("error: `--precision` must be a positive number, got `{e}`");
            return Some(EXIT_USAGE);
        }
    }
    if args.max_states == Some(0) {
        eprintln!("error: `--max-states` must be at least 1");
        return Some(EXIT_USAGE);
    }
    if args.max_transitions == Some(0) {
        eprintln!("error: `--max-transitions` must be at least 1");
        return Some(EXIT_USAGE);
    }
    None
}

/// Stage 1: the front end. Diagnostics go to stderr.
fn load(args: &CompileArgs) -> Result<(Program, String), i32> {
    match crate::lower::compile_file(&args.file) {
        Ok(p) => Ok(p),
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

/// Stage 2: the abstraction, with a progress bar on stderr when it is a terminal.
pub fn build_abstraction(
    sys: &System,
    plan: &AbstractionPlan,
) -> Result<Abstraction, abstraction::AbstractionError> {
    let bar = if std::io::stderr().is_terminal() {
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
    let progress = |order: usize, done: usize, total: usize| {
        if let Some(pb) = &bar {
            if pb.length() != Some(total as u64) || done == 1 {
                pb.set_length(total as u64);
                pb.set_message(format!("{name}: order {order}"));
            }
            pb.set_position(done as u64);
        }
    };
    let opts = BuildOptions {
        target: plan.target,
        split: plan.split,
        max_states: plan.max_states,
        max_transitions: plan.max_transitions,
        progress: if bar.is_some() { Some(&progress) } else { None },
    };
    let out = abstraction::build(sys, &opts);
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    out
}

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

/// The summary table (like the paper's Table) on stdout, with one coverage column per spec
/// (filled at the order whose controller was built).
fn print_summary(sys: &System, plan: &AbstractionPlan, abs: &Abstraction, reports: &[SpecReport]) {
    println!(
        "system `{}`: A_{} with split {}{}",
        sys.name,
        abs.order,
        split_text(&plan.split),
        match plan.target {
            OrderTarget::Precision(e) => format!(", precision {e}"),
            OrderTarget::Order(_) => String::new(),
        }
    );
    let mut head = format!(
        "{:>5}  {:>8}  {:>11}  {:>9}  {:>12}  {:>9}  {:>8}",
        "order", "states", "transitions", "Gran", "Gran(euclid)", "seconds", "LPs"
    );
    for r in reports {
        head.push_str(&format!("  {:>10}", format!("% {}", r.controller.spec)));
    }
    println!("{head}");
    for o in &abs.orders {
        let mut line = format!(
            "{:>5}  {:>8}  {:>11}  {:>9.4}  {:>12.4}  {:>9.4}  {:>8}",
            o.order, o.states, o.transitions, o.granularity, o.granularity_euclid, o.seconds, o.lps
        );
        for r in reports {
            if o.order == abs.order {
                line.push_str(&format!("  {:>10.2}", r.controller.coverage * 100.0));
            } else {
                line.push_str(&format!("  {:>10}", "-"));
            }
        }
        println!("{line}");
    }
    if let Some(r) = abs.remainder {
        println!(
            "state {r} is the remainder X \\ ∪X_{} (no geometry)",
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
) -> Result<(), String> {
    let wants = |f: EmitFormat| args.emit.contains(&f);
    if !wants(EmitFormat::Json) && !wants(EmitFormat::Dot) {
        return Ok(());
    }
    sink.create_dir(&args.out_dir)?;
    let write = |path: PathBuf, text: String| sink.put(path, text);
    if wants(EmitFormat::Json) {
        let opts = AbstractionEmitOptions {
            timings: args.timings,
        };
        // Streamed: the in-memory JSON of a large order costs GBs.
        let path = out_path(&args.out_dir, &sys.name, "abstraction.json");
        sink.put_with(path, |w| {
            write_abstraction_json(w, sys, &plan.split, abs, opts)
        })?;
    }
    if wants(EmitFormat::Dot) {
        write(
            out_path(&args.out_dir, &sys.name, "abstraction.dot"),
            abstraction_dot(sys, abs),
        )?;
    }
    Ok(())
}
