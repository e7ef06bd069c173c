//! `pwac simulate FILE --from 'x1, x2'`: runs the closed loop from `x(0)` and prints each
//! step (x, mode, cell, q, rank, u) and whether the spec was met. The run is
//! [`crate::simulate`]'s; this module parses the flags, finds the controller and prints the
//! trace.
//!
//! Where the controller comes from: with `--controller FILE` it is the one `compile` wrote,
//! replayed from its JSON and the abstraction's JSON (`--abstraction FILE`, by default the
//! `<system>.abstraction.json` beside it); nothing is rebuilt. Without it, the abstraction and
//! the controller of one spec are built as `compile` would (`--order`/`--precision`, the
//! file's `abstraction` block with its bounds, `--inputs-grid`, `--semantics`; the file's
//! `refine;` or `--refine` refines one cover for all the system's specs, as `compile` does),
//! and replayed through the same JSON ([`Replay::from_controller`]). `--from auto` starts at
//! the centre of a winning initial cell of greatest rank. `--open-loop` (and files without
//! specs) runs the dynamics alone with u at the centre of U, and says so.
//!
//! A disturbed model draws `w` at every step (`--disturbance random|vertices|zero`, default
//! uniform in W; `--seed N`) and adds `E w`; the trace prints `w` beside `u`.
//!
//! Exit codes: 0 when the run did what the controller promises (`game`: the DFA accepted;
//! `paper`: every step landed in `Post_q` until K_M was empty or the steps ran out), or an
//! open-loop run stayed in X; 1 when `x(0)` is outside X or in no winning cell, or the run
//! failed; 2 for usage errors.

use super::error::{RunError, SimulateError};
use super::{SimFormat, EXIT_INPUT, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::render_plain;
use crate::document::abstraction::ABSTRACTION_FORMAT;
use crate::document::controller::CONTROLLER_FORMAT;
use crate::document::{AbstractionDoc, ControllerDoc};
use crate::model::{Program, Semantics, Spec, SpecBody, System};
use crate::pipeline::{self, Overrides};
use crate::simulate::{
    self, fmt_point, End, FromControllerError, Replay, SimError, SimOptions, Step, Trace,
};
use crate::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Parses `--from`: numbers separated by commas and/or spaces (`-2.5,0.5`, `'3.5, 0.5'`).
pub fn parse_point(s: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .collect();
    if parts.is_empty() {
        return Err("`--from` needs the coordinates of x(0), such as `--from '3.5, 0.5'`".into());
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!(
                "`{p}` in `--from` is not a number (write `--from '3.5, 0.5'`)"
            )),
        })
        .collect()
}

/// Prints the rows of a trace, as a table or as CSV.
struct Printer {
    format: SimFormat,
    vars: Vec<String>,
    inputs: Vec<String>,
    /// Disturbance variables (empty when the model is not disturbed: no `w` column).
    dist: Vec<String>,
}

impl Printer {
    fn head(&self) {
        match self.format {
            SimFormat::Table if !self.dist.is_empty() => println!(
                "{:>4}  {:<28}  {:<8}  {:>6}  {:>4}  {:>4}  {:<24}  w",
                "t", "x", "mode", "cell", "q", "rank", "u"
            ),
            SimFormat::Table => println!(
                "{:>4}  {:<28}  {:<8}  {:>6}  {:>4}  {:>4}  u",
                "t", "x", "mode", "cell", "q", "rank"
            ),
            SimFormat::Csv => {
                let mut cols = vec!["t".to_string()];
                cols.extend(self.vars.iter().cloned());
                cols.extend(["mode", "cell", "q", "rank"].map(String::from));
                cols.extend(self.inputs.iter().cloned());
                cols.extend(self.dist.iter().cloned());
                println!("{}", cols.join(","));
            }
        }
    }

    /// One row; `None` fields print as `-` (table) or empty (CSV).
    fn row(&self, sys: &System, s: &Step) {
        let (t, x) = (s.t, &s.x);
        let mode = s.mode.map_or("-", |m| sys.modes[m].name.as_str());
        let at = s.at.map(|a| (a.cell, a.q, a.rank));
        let (u, w) = (s.u.as_deref(), s.w.as_deref());
        let opt = |v: Option<usize>, dash: &str| v.map_or(dash.to_string(), |v| v.to_string());
        match self.format {
            SimFormat::Table if !self.dist.is_empty() => println!(
                "{t:>4}  {:<28}  {mode:<8}  {:>6}  {:>4}  {:>4}  {:<24}  {}",
                fmt_point(x),
                opt(at.map(|a| a.0), "-"),
                opt(at.map(|a| a.1), "-"),
                opt(at.map(|a| a.2), "-"),
                u.map_or("-".to_string(), fmt_point),
                w.map_or("-".to_string(), fmt_point)
            ),
            SimFormat::Table => println!(
                "{t:>4}  {:<28}  {mode:<8}  {:>6}  {:>4}  {:>4}  {}",
                fmt_point(x),
                opt(at.map(|a| a.0), "-"),
                opt(at.map(|a| a.1), "-"),
                opt(at.map(|a| a.2), "-"),
                u.map_or("-".to_string(), fmt_point)
            ),
            SimFormat::Csv => {
                let mut cols = vec![t.to_string()];
                cols.extend(x.iter().map(|v| format!("{}", v + 0.0)));
                cols.push(mode.to_string());
                cols.push(opt(at.map(|a| a.0), ""));
                cols.push(opt(at.map(|a| a.1), ""));
                cols.push(opt(at.map(|a| a.2), ""));
                match u {
                    Some(u) => cols.extend(u.iter().map(|v| format!("{}", v + 0.0))),
                    None => cols.extend(self.inputs.iter().map(|_| String::new())),
                }
                match w {
                    Some(w) => cols.extend(w.iter().map(|v| format!("{}", v + 0.0))),
                    None => cols.extend(self.dist.iter().map(|_| String::new())),
                }
                println!("{}", cols.join(","));
            }
        }
    }

    /// A line of commentary: as is in the table, as a `#` comment in CSV.
    fn say(&self, msg: &str) {
        match self.format {
            SimFormat::Table => println!("{msg}"),
            SimFormat::Csv => println!("# {msg}"),
        }
    }

    /// The head, the rows and the last line of a run; returns the exit code.
    fn trace(&self, sys: &System, spec: &str, steps: usize, trace: &Trace) -> i32 {
        self.head();
        for s in &trace.steps {
            self.row(sys, s);
        }
        match &trace.end {
            End::Accepted { t } => self.say(&format!("spec `{spec}` met at step {t}: the DFA accepts")),
            End::NotAccepted { rank } => self.say(&format!(
                "spec `{spec}` not met within {steps} step(s) (rank {rank} left); raise `--steps`"
            )),
            End::Ran { steps } => self.say(&format!(
                "spec `{spec}`: {steps} step(s), each in the game's winning region"
            )),
            End::InPost => self.say(&format!(
                "spec `{spec}`: {steps} step(s), each into Post_q (K_M looks one step ahead)"
            )),
            End::Stopped { t } => self.say(&format!(
                "spec `{spec}`: {t} step(s), each into Post_q; K_M is empty at x({t}), so the one-step controller stops"
            )),
            End::StayedInX => self.say(&format!("open loop: {steps} step(s) inside X")),
            End::LeftX { t, x } => self.say(&format!("x({t}) = {} left X", fmt_point(x))),
            End::Failed(e) => report(e),
        }
        let mut violated = false;
        if let Some(w) = &trace.watch {
            for line in crate::simulate::monitor::summary(w) {
                self.say(&line);
            }
            violated = w.violation.is_some();
        }
        if trace.end.succeeded() && !violated {
            EXIT_OK
        } else {
            EXIT_INPUT
        }
    }
}

/// Prints a run's diagnostic to stderr (it points into no source).
fn report(e: &SimError) {
    eprint!("{}", render_plain(e, "", ""));
}

/// Runs `pwac simulate`; returns the exit code.
pub fn run(args: &super::SimulateArgs) -> i32 {
    let name = args.file.display().to_string();
    let (program, source) = match crate::lower::compile_file(&args.file) {
        Ok(p) => p,
        Err(e) => {
            eprint!("{}", e.render(&name));
            return EXIT_INPUT;
        }
    };
    eprint!("{}", crate::sema::lint::render_warnings(&name, &source));
    let auto = args.from.trim() == "auto";
    let x0 = match parse_point(&args.from) {
        _ if auto => Vec::new(),
        Ok(x) => x,
        Err(reason) => {
            SimulateError::BadPoint { reason }.report();
            return EXIT_USAGE;
        }
    };
    let spec = match pick_spec(args, &program, &name) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let sys = match spec {
        Some(s) => program.systems.iter().find(|x| x.name == s.system),
        None => program.systems.first(),
    };
    let Some(sys) = sys else {
        SimulateError::NoSystem { file: name }.report();
        return EXIT_INPUT;
    };
    let open = args.open_loop || spec.is_none();
    if auto && open {
        SimulateError::BadPoint {
            reason: "`--from auto` picks a winning start of a controller; an open-loop run needs the coordinates".into(),
        }
        .report();
        return EXIT_USAGE;
    }
    if !auto {
        if let Err(code) = check_point(sys, &x0) {
            return code;
        }
    }
    let opts = match options(args, sys) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let printer = Printer {
        format: args.format,
        vars: sys.state_vars.clone(),
        inputs: sys.input_vars.clone(),
        dist: sys
            .disturbance
            .as_ref()
            .map(|d| d.vars.clone())
            .unwrap_or_default(),
    };
    let replay = match spec {
        Some(spec) if !open => match replay_for(args, &program, sys, spec, &name, &source) {
            Ok(r) => Some((spec, r)),
            Err(code) => return code,
        },
        _ => None,
    };
    let x0 = match (&replay, auto) {
        (Some((_, r)), true) => match auto_start(r) {
            Some(x) => x,
            None => {
                eprintln!("error: `--from auto`: no initial cell of `{}` wins", r.spec);
                return EXIT_INPUT;
            }
        },
        _ => x0,
    };
    let (trace, code) = match &replay {
        Some((spec, r)) => closed(&printer, args, sys, spec, r, &x0, &opts),
        None => {
            if spec.is_none() && !args.open_loop {
                printer.say(&format!(
                    "`{name}` has no spec: running `{}` open loop",
                    sys.name
                ));
            }
            open_loop(&printer, args, sys, &x0, &opts)
        }
    };
    if let (Some(path), false) = (&args.svg, code == EXIT_OK) {
        // A picture of a failed run would pass for a good one.
        eprintln!(
            "note: no picture written to `{}`: the run did not succeed",
            path.display()
        );
    } else if let Some(path) = &args.svg {
        let points = trace.map(|t| t.points()).unwrap_or_default();
        if let Err(reason) = draw(sys, replay.as_ref().map(|r| &r.1), &points, path) {
            RunError::Write { reason }.report();
            return EXIT_INPUT;
        }
    }
    code
}

/// `--from auto`: the Chebyshev centre of a winning initial cell of greatest rank (the
/// longest run the controller promises; the first such cell by id).
fn auto_start(r: &Replay) -> Option<Vec<f64>> {
    let ranks = r.initial_ranks();
    let best = ranks.iter().flatten().max()?;
    let cell = ranks.iter().position(|k| k.as_ref() == Some(best))?;
    let ball = r.cells[cell].poly.chebyshev().ok().flatten()?;
    Some(ball.center.iter().copied().collect())
}

/// The spec of `--spec`, else that of `--controller`'s file, else the file's first (`None`
/// when the file has none).
fn pick_spec<'a>(
    args: &super::SimulateArgs,
    program: &'a Program,
    name: &str,
) -> Result<Option<&'a Spec>, i32> {
    let of_controller = || -> Option<String> {
        let text = std::fs::read_to_string(args.controller.as_ref()?).ok()?;
        let v: Value = serde_json::from_str(&text).ok()?;
        Some(v.get("spec")?.as_str()?.to_string())
    };
    // An unreadable controller file is reported when it is read for the replay.
    let Some(n) = args.spec.clone().or_else(of_controller) else {
        return Ok(program.specs.first());
    };
    match program.specs.iter().find(|s| s.name == n) {
        Some(s) => Ok(Some(s)),
        None => {
            let known: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
            RunError::UnknownSpec {
                name: n,
                file: name.to_string(),
                known: if known.is_empty() {
                    "(none)".to_string()
                } else {
                    known.join(", ")
                },
            }
            .report();
            Err(EXIT_INPUT)
        }
    }
}

/// `x(0)` has one coordinate per state variable and lies in X.
fn check_point(sys: &System, x0: &[f64]) -> Result<(), i32> {
    let n = sys.state_vars.len();
    if x0.len() != n {
        SimulateError::PointDimension {
            given: x0.len(),
            system: sys.name.clone(),
            n,
            vars: sys.state_vars.join(", "),
        }
        .report();
        return Err(EXIT_USAGE);
    }
    simulate::check_start(sys, x0).map_err(|e| {
        report(&e);
        EXIT_INPUT
    })
}

/// `--steps` and, for a disturbed model, the draws of `--disturbance` from `--seed`.
fn options(args: &super::SimulateArgs, sys: &System) -> Result<SimOptions, i32> {
    let disturbance = match &sys.disturbance {
        None => None,
        Some(d) => {
            let kind = match args.disturbance {
                super::DisturbanceArg::Random => DisturbanceKind::Random,
                super::DisturbanceArg::Vertices => DisturbanceKind::Vertices,
                super::DisturbanceArg::Zero => DisturbanceKind::Zero,
            };
            match DisturbanceSampler::new(&d.w, kind, args.seed) {
                Ok(s) => Some(s),
                Err(e) => {
                    eprintln!("error: cannot draw from W of `{}`: {e}", sys.name);
                    return Err(EXIT_INPUT);
                }
            }
        }
    };
    Ok(SimOptions {
        steps: args.steps,
        disturbance,
    })
}

/// The controlled run, printed: its head line, then the trace (or the start's diagnostic).
fn closed(
    printer: &Printer,
    args: &super::SimulateArgs,
    sys: &System,
    spec: &Spec,
    r: &Replay,
    x0: &[f64],
    opts: &SimOptions,
) -> (Option<Trace>, i32) {
    let sem = r.semantics.name();
    printer.say(&format!(
        "simulate `{}` ({sem}, {}, coverage {:.2} %{}) from x(0) = {}",
        r.spec,
        r.order
            .map_or_else(|| "refined".to_string(), |m| format!("order {m}")),
        r.coverage * 100.0,
        match &args.controller {
            Some(p) => format!(", replaying `{}`", p.display()),
            None => String::new(),
        },
        fmt_point(x0)
    ));
    match simulate::closed_loop(sys, spec, r, x0, opts) {
        Ok(t) => {
            let code = printer.trace(sys, &r.spec, args.steps, &t);
            (Some(t), code)
        }
        Err(e) => {
            report(&e);
            (None, EXIT_INPUT)
        }
    }
}

/// The dynamics alone, printed: its head line, then the trace.
fn open_loop(
    printer: &Printer,
    args: &super::SimulateArgs,
    sys: &System,
    x0: &[f64],
    opts: &SimOptions,
) -> (Option<Trace>, i32) {
    match simulate::open_loop(sys, x0, opts) {
        Ok(t) => {
            let u = t.input.clone().unwrap_or_default();
            printer.say(&format!(
                "open loop: `{}` from x(0) = {}{}; no controller, no guarantee",
                sys.name,
                fmt_point(x0),
                if u.is_empty() {
                    String::new()
                } else {
                    format!(
                        " with u = {} (the centre of U) at every step",
                        fmt_point(&u)
                    )
                }
            ));
            let code = printer.trace(sys, "", args.steps, &t);
            (Some(t), code)
        }
        Err(e) => {
            report(&e);
            (None, EXIT_INPUT)
        }
    }
}

/// The controller to replay: read from `--controller`, or built as `compile` would.
fn replay_for(
    args: &super::SimulateArgs,
    program: &Program,
    sys: &System,
    spec: &Spec,
    name: &str,
    source: &str,
) -> Result<Replay, i32> {
    if let Some(cpath) = &args.controller {
        return read_replay(args, sys, spec, cpath);
    }
    // The file's settings (order, split, bounds) as `compile` resolves them.
    super::refine::warn_unread_flags(&args.build, sys, false);
    let overrides = args.build.overrides();
    let plan = pipeline::plan(&overrides, sys);
    let (abs, solved) = if pipeline::refine_wanted(&overrides, sys) {
        refined(program, sys, spec, &overrides, &plan, name, source)?
    } else {
        let abs = crate::abstraction::build(sys, &plan).map_err(|e| {
            eprint!("{}", render_plain(&e, name, source));
            EXIT_INPUT
        })?;
        (abs, None)
    };
    let choice = pipeline::choose(&overrides, sys, spec);
    if let (Semantics::Paper, SpecBody::Ltl(_)) = (choice.semantics, &spec.body) {
        let e = crate::synthesis::SynthesisError::PaperNeedsRuns {
            spec: spec.name.clone(),
        };
        eprint!("{}", render_plain(&e, name, source));
        return Err(EXIT_USAGE);
    }
    let mut cache = pipeline::ClassCache::new();
    let (c, _) = pipeline::solve_spec(
        sys,
        &abs,
        spec,
        &choice,
        solved.as_ref(),
        &mut cache,
        plan.max_memory,
    )
    .map_err(|e| {
        eprint!("{}", e.render(name, source));
        EXIT_INPUT
    })?;
    Replay::from_controller(sys, &abs, &c).map_err(|e| {
        match e {
            FromControllerError::Emit(e) => eprint!("{}", render_plain(&e, name, source)),
            FromControllerError::Replay(reason) => SimulateError::Replay {
                path: "the built controller".into(),
                reason,
            }
            .report(),
        }
        EXIT_INPUT
    })
}

/// The refined cover `compile` builds for the system (one cover for all its specs, as
/// `compile` refines it) and the controller of `spec` on it.
fn refined(
    program: &Program,
    sys: &System,
    spec: &Spec,
    overrides: &Overrides,
    plan: &crate::abstraction::BuildOptions<'_>,
    name: &str,
    source: &str,
) -> Result<
    (
        crate::abstraction::Abstraction,
        Option<crate::synthesis::Controller>,
    ),
    i32,
> {
    let specs: Vec<&Spec> = program
        .specs
        .iter()
        .filter(|s| s.system == sys.name)
        .collect();
    let tasks = pipeline::refine_tasks(overrides, sys, &specs).map_err(|e| {
        eprint!("{}", e.render(name, source));
        EXIT_INPUT
    })?;
    let opts = pipeline::refine_options(overrides, sys, plan);
    eprintln!(
        "progress: refining the cover of `{}` as `compile` does (target {} % of X, at most {} states and {} s)",
        sys.name,
        opts.target_coverage * 100.0,
        opts.state_budget,
        opts.max_seconds
    );
    let out = crate::refine::refine(sys, &tasks, &opts).map_err(|e| {
        eprint!("{}", render_plain(&e, name, source));
        EXIT_INPUT
    })?;
    let i = specs.iter().position(|s| s.name == spec.name);
    let c = i.and_then(|i| out.controllers.get(i).cloned());
    Ok((out.abstraction, c))
}

/// The controller of `--controller`, read from its file (and, for a file written before
/// controllers held their cells, its abstraction's).
fn read_replay(
    args: &super::SimulateArgs,
    sys: &System,
    spec: &Spec,
    cpath: &Path,
) -> Result<Replay, i32> {
    let c: ControllerDoc = read_doc(cpath, CONTROLLER_FORMAT)?;
    if c.spec != spec.name && args.spec.is_some() {
        SimulateError::WrongController {
            path: cpath.display().to_string(),
            found: c.spec.clone(),
            spec: spec.name.clone(),
        }
        .report();
        return Err(EXIT_USAGE);
    }
    // A self-contained controller is replayed alone, unless `--abstraction` asks otherwise.
    let abs: Option<AbstractionDoc> = match (&c.cells, &args.abstraction) {
        (Some(_), None) => None,
        (_, given) => {
            let apath = given
                .clone()
                .unwrap_or_else(|| default_abstraction_path(cpath, &c.system));
            if !apath.exists() {
                SimulateError::NoAbstraction {
                    path: apath.display().to_string(),
                }
                .report();
                return Err(EXIT_INPUT);
            }
            Some(read_doc(&apath, ABSTRACTION_FORMAT)?)
        }
    };
    let (stale_path, changes) = match (&c.model, &abs) {
        (Some(model), _) => (
            cpath.to_path_buf(),
            simulate::stale::changes_of(sys, model, c.formula.as_deref(), spec),
        ),
        (None, Some(a)) => (
            args.abstraction
                .clone()
                .unwrap_or_else(|| default_abstraction_path(cpath, &c.system)),
            simulate::stale::changes_of(sys, &a.system, None, spec),
        ),
        (None, None) => (cpath.to_path_buf(), Vec::new()),
    };
    if !changes.is_empty() {
        let e = SimulateError::Stale {
            path: stale_path.display().to_string(),
            system: sys.name.clone(),
            changes: changes.join("; "),
        };
        if !args.allow_stale {
            e.report();
            return Err(EXIT_INPUT);
        }
        eprintln!("warning (--allow-stale): {e}; replaying it anyway, with no guarantee");
    }
    Replay::from_doc(sys, &c, abs.as_ref()).map_err(|reason| {
        SimulateError::Replay {
            path: cpath.display().to_string(),
            reason,
        }
        .report();
        EXIT_INPUT
    })
}

/// A pwac document of format `format` read from `path`: unreadable, not JSON, another
/// format, or not of the document's shape are each their own diagnostic.
fn read_doc<T: serde::de::DeserializeOwned>(path: &Path, format: &str) -> Result<T, i32> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        SimulateError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
        .report();
        EXIT_INPUT
    })?;
    let value: Value = serde_json::from_str(&text).map_err(|e| {
        SimulateError::NotJson {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
        .report();
        EXIT_INPUT
    })?;
    let found = value.get("format").and_then(Value::as_str);
    if found != Some(format) {
        SimulateError::Replay {
            path: path.display().to_string(),
            reason: match found {
                Some(other) => format!("it is a `{other}` document, not a `{format}` one"),
                None => format!("it is no `{format}` document (it has no `format` field)"),
            },
        }
        .report();
        return Err(EXIT_INPUT);
    }
    serde_json::from_value(value).map_err(|e| {
        SimulateError::Replay {
            path: path.display().to_string(),
            reason: format!("it is not of the shape `pwac compile` writes: {e}"),
        }
        .report();
        EXIT_INPUT
    })
}

/// `<system>.abstraction.json` in the controller's directory.
fn default_abstraction_path(cpath: &Path, system: &str) -> PathBuf {
    cpath
        .parent()
        .unwrap_or(Path::new("."))
        .join(format!("{system}.abstraction.json"))
}

/// `--svg FILE`: the controller's picture (or the regions alone, open loop) with the
/// trajectory drawn on it.
fn draw(
    sys: &System,
    replay: Option<&Replay>,
    points: &[Vec<f64>],
    path: &Path,
) -> Result<(), String> {
    let pic = match replay {
        Some(r) => r.picture(),
        None => crate::emit::svg::Picture::regions_only(sys),
    };
    let svg = crate::emit::svg::picture_svg(sys, &pic, points)
        .map_err(|e| format!("cannot draw `{}`: {e}", path.display()))?;
    match svg {
        Some(svg) => super::outputs::write_atomic(path, svg.as_bytes())
            .map_err(|e| format!("cannot write `{}`: {e}", path.display())),
        None => Err(format!(
            "no picture for `{}`: it has {} state variables, pictures are drawn for 1-D and 2-D systems",
            sys.name,
            sys.state_vars.len()
        )),
    }
}
