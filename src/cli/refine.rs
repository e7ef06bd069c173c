//! `pwac compile --refine` (or `refine;` in the file's `abstraction` block): the settings of
//! spec-guided refinement resolved from the flags and the file, the tasks built from the
//! specs (both [`crate::pipeline`]'s), and the rounds printed as they finish. The work is
//! [`crate::refine`]'s.

use super::CompileArgs;
use crate::model::{RefineOperator, Spec, System};
use crate::pipeline::{self, SolveError};
use crate::refine::{self, RefineError, RefineOptions, Refined};

/// Runs the rounds, printing the head and each round's row on stdout.
pub fn run(
    args: &CompileArgs,
    sys: &System,
    plan: &crate::abstraction::BuildOptions<'_>,
    specs: &[&Spec],
) -> Result<Refined, RefineStageError> {
    let overrides = args.overrides();
    let tasks = pipeline::refine_tasks(&overrides, sys, specs).map_err(RefineStageError::Stage)?;
    let opts = pipeline::refine_options(&overrides, sys, plan);
    let names: Vec<&str> = tasks.iter().map(|t| t.spec.name.as_str()).collect();
    println!(
        "system `{}`: spec-guided refinement ({}) for {}, target {} % of X, at most {} states and {} s",
        sys.name,
        match opts.operator {
            RefineOperator::Split => "split",
            RefineOperator::BisimSplit => "bisim",
        },
        if names.is_empty() {
            "no spec".to_string()
        } else {
            names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        },
        opts.target_coverage * 100.0,
        opts.state_budget,
        opts.max_seconds
    );
    println!(
        "{:>5}  {:>8}  {:>11}  {:>9}  {:>9}  {:>8}  {:>6}  {:>9}  coverage",
        "round", "states", "transitions", "Gran", "min diam", "refined", "inputs", "seconds"
    );
    let row = |r: &crate::abstraction::RoundStats| {
        let cov: Vec<String> = r
            .coverage
            .iter()
            .map(|(n, c)| format!("{n} {:.2} %", c * 100.0))
            .collect();
        println!(
            "{:>5}  {:>8}  {:>11}  {:>9.4}  {:>9.4}  {:>8}  {:>6}  {:>9.4}  {}",
            r.round,
            r.states,
            r.transitions,
            r.max_diameter,
            r.min_diameter,
            r.refined,
            r.refined_inputs,
            r.seconds,
            cov.join(", ")
        );
        if r.joined > 0 {
            println!(
                "       joined pieces back into the cells they were cut from: {} fewer cells",
                r.joined
            );
        }
    };
    let opts = RefineOptions {
        round_done: Some(&row),
        // Under the watchdog of `--max-seconds`, the rounds leave a share of the budget to
        // the final solve and the files.
        max_seconds: if args.build.max_seconds.is_some() {
            opts.max_seconds * (1.0 - FINISH_RESERVE)
        } else {
            opts.max_seconds
        },
        ..opts
    };
    let out = refine::refine(sys, &tasks, &opts).map_err(RefineStageError::Refine)?;
    println!("refinement stopped: {}", out.stop.text());
    Ok(out)
}

/// The share of `--max-seconds` the refinement rounds leave to what follows them (the final
/// solve of each spec and the files), so that a run ends before the watchdog
/// ([`super::outputs::on_deadline`]) stops it.
pub const FINISH_RESERVE: f64 = 0.1;

/// A failure of the refinement stage.
#[derive(Debug)]
pub enum RefineStageError {
    /// Building the tasks failed.
    Stage(SolveError),
    /// The rounds failed.
    Refine(RefineError),
}

/// Warns, on stderr, about the flags that only refinement reads when `sys` is not refined
/// (no `--refine`, no `refine;` in its `abstraction` block): they would be ignored silently.
/// `--max-seconds` is one of them unless `bounds_every_run` (`compile`, whose watchdog holds
/// every run to it).
pub fn warn_unread_flags(build: &super::BuildArgs, sys: &System, bounds_every_run: bool) {
    if pipeline::refine_wanted(&build.overrides(), sys) {
        return;
    }
    let given: Vec<&str> = [
        (build.target_coverage.is_some(), "`--target-coverage`"),
        (
            build.max_seconds.is_some() && !bounds_every_run,
            "`--max-seconds`",
        ),
        (build.refine_max_states.is_some(), "`--refine-max-states`"),
        (build.refine_with.is_some(), "`--refine-with`"),
        (build.no_refine_inputs, "`--no-refine-inputs`"),
    ]
    .into_iter()
    .filter_map(|(on, flag)| on.then_some(flag))
    .collect();
    if given.is_empty() {
        return;
    }
    eprintln!(
        "warning: {} {} read only by spec-guided refinement, and system `{}` is built uniformly: \
         {} ignored; add `--refine` to refine",
        given.join(", "),
        if given.len() == 1 { "is" } else { "are" },
        sys.name,
        if given.len() == 1 {
            "it is"
        } else {
            "they are"
        },
    );
}
