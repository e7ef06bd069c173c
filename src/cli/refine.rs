//! `pwac compile --refine` (or `refine;` in the file's `abstraction` block): the settings of
//! spec-guided refinement resolved from the flags and the file, the tasks built from the
//! specs, and the rounds printed as they finish. The work is [`crate::refine`]'s.

use super::compile::{semantics_of, AbstractionPlan, StageError};
use super::{CompileArgs, RefineWith};
use crate::model::{RefineOperator, Semantics, Spec, System};
use crate::refine::{
    self, RefineError, RefineOptions, Refined, Task, DEFAULT_MAX_SECONDS,
    DEFAULT_REFINE_MAX_STATES, DEFAULT_TARGET_COVERAGE,
};

/// Is refinement asked for this system (flag or file)?
pub fn wanted(args: &CompileArgs, sys: &System) -> bool {
    // `--order`/`--precision` on the command line override the file's `refine;`.
    args.refine || (sys.abstraction.refine && args.order.is_none() && args.precision.is_none())
}

/// The resolved settings: flags, then the file, then the defaults.
pub fn options<'a>(args: &CompileArgs, sys: &System, plan: &AbstractionPlan) -> RefineOptions<'a> {
    let file = &sys.abstraction;
    RefineOptions {
        operator: match args.refine_with {
            Some(RefineWith::Split) => RefineOperator::Split,
            Some(RefineWith::Bisim) => RefineOperator::BisimSplit,
            None => file.refine_with.unwrap_or(RefineOperator::Split),
        },
        split: plan.split,
        target_coverage: args
            .target_coverage
            .or(file.target_coverage)
            .unwrap_or(DEFAULT_TARGET_COVERAGE)
            / 100.0,
        max_states: args
            .max_states
            .or(file.max_states)
            .unwrap_or(DEFAULT_REFINE_MAX_STATES),
        max_transitions: args
            .max_transitions
            .or(file.max_transitions)
            .unwrap_or(crate::abstraction::DEFAULT_MAX_TRANSITIONS),
        max_seconds: args
            .max_seconds
            .or(file.max_seconds)
            .unwrap_or(DEFAULT_MAX_SECONDS),
        refine_inputs: !args.no_refine_inputs,
        ..RefineOptions::default()
    }
}

/// The tasks of the specs: semantics, input classes and automaton per spec.
pub fn tasks<'a>(
    args: &CompileArgs,
    sys: &System,
    specs: &[&'a Spec],
) -> Result<Vec<Task<'a>>, StageError> {
    let props: Vec<String> = sys.regions.iter().map(|r| r.name.clone()).collect();
    specs
        .iter()
        .map(|spec| {
            let semantics = semantics_of(args.semantics, sys, spec);
            let grid = match semantics {
                Semantics::Game => args.inputs_grid.or(sys.controller.inputs_grid),
                Semantics::Paper => None,
            };
            let dfa = crate::synthesis::spec_dfa(&spec.body, &props).map_err(StageError::Ltl)?;
            Ok(Task {
                spec,
                semantics,
                grid,
                dfa,
            })
        })
        .collect()
}

/// Runs the rounds, printing the head and each round's row on stdout.
pub fn run(
    args: &CompileArgs,
    sys: &System,
    plan: &AbstractionPlan,
    specs: &[&Spec],
) -> Result<Refined, RefineStageError> {
    let tasks = tasks(args, sys, specs).map_err(RefineStageError::Stage)?;
    let opts = options(args, sys, plan);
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
        opts.max_states,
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
    };
    let opts = RefineOptions {
        round_done: Some(&row),
        ..opts
    };
    let out = refine::refine(sys, &tasks, &opts).map_err(RefineStageError::Refine)?;
    println!("refinement stopped: {}", out.stop.text());
    Ok(out)
}

/// A failure of the refinement stage.
#[derive(Debug)]
pub enum RefineStageError {
    /// Building the tasks failed.
    Stage(StageError),
    /// The rounds failed.
    Refine(RefineError),
}
