//! `pwac compile FILE`: the front end, then per system the abstraction A_M (written as
//! `<system>.abstraction.{json,dot}`), then the automata and controllers of its specs.
//!
//! Each stage is a function of its own, so that later stages slot in after the abstraction
//! (see the marked place in [`run`]). Order precedence: `--order` / `--precision` on the
//! command line, then the file's `abstraction` block, then
//! [`DEFAULT_ORDER`](crate::abstraction::DEFAULT_ORDER). The state bound: `--max-states`,
//! then the file's `max_states`, then [`DEFAULT_MAX_STATES`].

use super::{CompileArgs, EmitFormat, EXIT_INPUT, EXIT_OK, EXIT_USAGE};
use crate::abstraction::{
    self, Abstraction, BuildOptions, OrderTarget, DEFAULT_MAX_STATES, DEFAULT_ORDER,
};
use crate::diagnostics::render_plain;
use crate::emit::abstraction::{abstraction_dot, abstraction_json, AbstractionEmitOptions};
use crate::model::{Program, System};
use crate::polytope::SplitPolicy;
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
}

/// Resolves the order, precision and state bound of a system from the flags and the file.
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
    }
}

/// Runs `pwac compile`; returns the exit code.
pub fn run(args: &CompileArgs) -> i32 {
    if let Some(code) = check_usage(args) {
        return code;
    }
    let name = args.file.display().to_string();
    let (program, source) = match load(args) {
        Ok(p) => p,
        Err(code) => return code,
    };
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
        print_summary(sys, &plan, &abs);
        if let Err(msg) = write_abstraction(args, sys, &plan, &abs) {
            eprintln!("error: {msg}");
            code = EXIT_INPUT;
            continue;
        }
        // ---- Later stages (automata, controllers, SVG) go here: they read `program.specs`
        // ---- for this system and `abs`, and write their own files into `args.out_dir`.
    }
    code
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

/// The summary table (like the paper's Table) on stdout.
fn print_summary(sys: &System, plan: &AbstractionPlan, abs: &Abstraction) {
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
    println!(
        "{:>5}  {:>8}  {:>11}  {:>9}  {:>12}  {:>9}  {:>8}",
        "order", "states", "transitions", "Gran", "Gran(euclid)", "seconds", "LPs"
    );
    for o in &abs.orders {
        println!(
            "{:>5}  {:>8}  {:>11}  {:>9.4}  {:>12.4}  {:>9.4}  {:>8}",
            o.order, o.states, o.transitions, o.granularity, o.granularity_euclid, o.seconds, o.lps
        );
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
) -> Result<(), String> {
    let wants = |f: EmitFormat| args.emit.contains(&f);
    if !wants(EmitFormat::Json) && !wants(EmitFormat::Dot) {
        return Ok(());
    }
    std::fs::create_dir_all(&args.out_dir)
        .map_err(|e| format!("cannot create `{}`: {e}", args.out_dir.display()))?;
    let write = |path: PathBuf, text: String| {
        std::fs::write(&path, text).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
    };
    if wants(EmitFormat::Json) {
        let opts = AbstractionEmitOptions {
            timings: args.timings,
        };
        let v = abstraction_json(sys, &plan.split, abs, opts)
            .map_err(|e| format!("cannot write the abstraction of `{}`: {e}", sys.name))?;
        write(
            out_path(&args.out_dir, &sys.name, "abstraction.json"),
            crate::emit::to_string(&v),
        )?;
    }
    if wants(EmitFormat::Dot) {
        write(
            out_path(&args.out_dir, &sys.name, "abstraction.dot"),
            abstraction_dot(sys, abs),
        )?;
    }
    Ok(())
}
