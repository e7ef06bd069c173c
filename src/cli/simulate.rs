//! `pwac simulate FILE --from x1,x2,… [--steps N] [--spec NAME] [--order M]`: builds the
//! abstraction and the controller of one spec (as `compile` would, without writing files) and
//! runs the closed loop from `x(0)`: at every step the winning cell of least rank containing
//! `x`, the Chebyshev centre of its first allowed input polytope, one step of the dynamics.
//! Prints each step (x, mode, cell, q, rank, u) and whether the spec was met.
//!
//! Exit codes: 0 when the run did what the controller promises (`game`: the DFA accepted;
//! `paper`: every step landed in `Post_q` until K_M was empty or the steps ran out), 1 when
//! `x(0)` is outside X or in no winning cell, or the run failed, 2 for usage errors.

use super::compile::{semantics_of, synthesize_spec};
use super::{EXIT_INPUT, EXIT_OK, EXIT_USAGE};
use crate::abstraction::{self, BuildOptions, OrderTarget, DEFAULT_ORDER};
use crate::diagnostics::render_plain;
use crate::model::{Semantics, System};
use crate::synthesis::closed_loop::{centre, in_x, locate, mode_name, step, POINT_TOL};

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{:.4}", x + 0.0)).collect();
    format!("({})", parts.join(", "))
}

/// Does `x` lie in one of the regions named `post`?
fn in_named(sys: &System, post: &[usize], x: &[f64]) -> bool {
    post.iter().any(|&r| {
        sys.regions[r]
            .pieces
            .iter()
            .any(|p| p.contains_point(x, POINT_TOL))
    })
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
    let spec = match &args.spec {
        Some(n) => program.specs.iter().find(|s| s.name == *n),
        None => program.specs.first(),
    };
    let Some(spec) = spec else {
        match &args.spec {
            Some(n) => eprintln!("error: no spec named `{n}` in `{name}`"),
            None => eprintln!("error: `{name}` has no spec to simulate"),
        }
        return EXIT_INPUT;
    };
    let Some(sys) = program.systems.iter().find(|s| s.name == spec.system) else {
        eprintln!(
            "error: the spec `{}` names no system of `{name}`",
            spec.name
        );
        return EXIT_INPUT;
    };
    let n = sys.state_vars.len();
    if args.from.len() != n {
        eprintln!(
            "error: `--from` has {} coordinate(s), `{}` has {n} state variable(s) ({})",
            args.from.len(),
            sys.name,
            sys.state_vars.join(", ")
        );
        return EXIT_USAGE;
    }
    let x0 = args.from.clone();
    if !in_x(sys, &x0) {
        eprintln!(
            "error: x(0) = {} is outside the working region X of `{}`",
            fmt_vec(&x0),
            sys.name
        );
        return EXIT_INPUT;
    }
    let target = match (args.order, sys.abstraction.order, sys.abstraction.precision) {
        (Some(m), _, _) => OrderTarget::Order(m),
        (None, Some(m), _) => OrderTarget::Order(m),
        (None, None, Some(e)) => OrderTarget::Precision(e),
        (None, None, None) => OrderTarget::Order(DEFAULT_ORDER),
    };
    let opts = BuildOptions {
        target,
        split: sys.abstraction.split,
        ..BuildOptions::order(0)
    };
    let abs = match abstraction::build(sys, &opts) {
        Ok(a) => a,
        Err(e) => {
            eprint!("{}", render_plain(&e, &name, &source));
            return EXIT_INPUT;
        }
    };
    let semantics = semantics_of(None, sys, spec);
    let grid = match semantics {
        Semantics::Game => sys.controller.inputs_grid,
        Semantics::Paper => None,
    };
    let c = match synthesize_spec(sys, &abs, spec, semantics, grid) {
        Ok((c, _)) => c,
        Err(e) => {
            eprint!("{}", e.render(&name, &source));
            return EXIT_INPUT;
        }
    };
    let sem = match semantics {
        Semantics::Paper => "paper",
        Semantics::Game => "game",
    };
    println!(
        "simulate `{}` ({sem}, order {}, coverage {:.2} %) from x(0) = {}",
        spec.name,
        abs.order,
        c.coverage * 100.0,
        fmt_vec(&x0)
    );
    let Some(mut at) = locate(sys, &abs, &c, &x0, None) else {
        let cells = crate::synthesis::closed_loop::cells_containing(&abs, &x0);
        let list: Vec<String> = cells.iter().map(|c| c.to_string()).collect();
        eprintln!(
            "error: x(0) = {} is in no winning cell of `{}` (it lies in cell(s) {}, which lose)\n  help: start in a winning cell (see the controller's SVG), raise `--order`, or refine the inputs",
            fmt_vec(&x0),
            spec.name,
            list.join(", ")
        );
        return EXIT_INPUT;
    };
    // Post_q regions of a cell, for `paper`: straight from the runs' consecutive regions.
    let q_aut = match (&spec.body, semantics) {
        (crate::model::SpecBody::Runs(runs), Semantics::Paper) => {
            crate::synthesis::paper::RegionAutomaton::from_runs(sys, runs, &spec.name).ok()
        }
        _ => None,
    };
    println!(
        "{:>4}  {:<28}  {:<8}  {:>6}  {:>4}  {:>4}  u",
        "t", "x", "mode", "cell", "q", "rank"
    );
    let mut x = x0;
    for t in 0..=args.steps {
        let e = at.entry;
        let mode = mode_name(sys, &abs, at.cell);
        if semantics == Semantics::Game && e.rank == 0 {
            println!(
                "{t:>4}  {:<28}  {mode:<8}  {:>6}  {:>4}  {:>4}  -",
                fmt_vec(&x),
                at.cell,
                e.q,
                e.rank
            );
            println!("spec `{}` met at step {t}: the DFA accepts", spec.name);
            return EXIT_OK;
        }
        if t == args.steps {
            println!(
                "{t:>4}  {:<28}  {mode:<8}  {:>6}  {:>4}  {:>4}  -",
                fmt_vec(&x),
                at.cell,
                e.q,
                e.rank
            );
            break;
        }
        let u = match e.inputs.first().map(centre) {
            Some(Ok(Some(u))) => u,
            _ => {
                eprintln!("error: the entry of cell {} has no usable input", at.cell);
                return EXIT_INPUT;
            }
        };
        println!(
            "{t:>4}  {:<28}  {mode:<8}  {:>6}  {:>4}  {:>4}  {}",
            fmt_vec(&x),
            at.cell,
            e.q,
            e.rank,
            fmt_vec(&u)
        );
        let next = step(sys, &abs, at.cell, &x, &u);
        if !in_x(sys, &next) {
            eprintln!("error: x({}) = {} left X", t + 1, fmt_vec(&next));
            return EXIT_INPUT;
        }
        if let Some(q) = &q_aut {
            let post = q.post_regions(&abs.cells[at.cell].labels);
            if !in_named(sys, &post, &next) {
                eprintln!(
                    "error: x({}) = {} is not in Post_q of cell {}",
                    t + 1,
                    fmt_vec(&next),
                    at.cell
                );
                return EXIT_INPUT;
            }
        }
        let prev_q = Some(e.q);
        x = next;
        match locate(sys, &abs, &c, &x, prev_q) {
            Some(a) => at = a,
            None => match semantics {
                Semantics::Paper => {
                    println!("{:>4}  {:<28}  K_M = ∅ here", t + 1, fmt_vec(&x));
                    println!(
                            "spec `{}`: {} step(s), each into Post_q; K_M is empty at x({}), so the one-step controller stops",
                            spec.name,
                            t + 1,
                            t + 1
                        );
                    return EXIT_OK;
                }
                Semantics::Game => {
                    eprintln!(
                            "error: x({}) = {} is in no winning cell (a bug: the controller promised one)",
                            t + 1,
                            fmt_vec(&x)
                        );
                    return EXIT_INPUT;
                }
            },
        }
    }
    match semantics {
        Semantics::Paper => {
            println!(
                "spec `{}`: {} step(s), each into Post_q (K_M looks one step ahead)",
                spec.name, args.steps
            );
            EXIT_OK
        }
        Semantics::Game => {
            println!(
                "spec `{}` not met within {} step(s) (rank {} left); raise `--steps`",
                spec.name, args.steps, at.entry.rank
            );
            EXIT_INPUT
        }
    }
}
