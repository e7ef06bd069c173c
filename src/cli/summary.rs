//! The summary of `pwac compile` on stdout: the head of the table of orders (like the paper's
//! Table) and its rows as the orders are built, the remainder line, and one line per
//! controller with, for unrealizable specs, what to try; the seconds per phase of `--timings`.

use super::compile::SpecReport;
use crate::abstraction::{Abstraction, BuildOptions, OrderStats, OrderTarget};
use crate::model::{Semantics, System};

/// One line per controller, and for unrealizable specs what to try.
pub fn print_controllers(sys: &System, abs: &Abstraction, reports: &[SpecReport]) {
    for r in reports {
        let c = &r.controller;
        let sem = c.semantics.name();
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
            if abs.cells.is_empty() {
                // X_M has no cell: under every mode, almost every state leaves X whatever the
                // input (`Pre(X) ∩ X` has no volume). A finer cover or input grid only cuts
                // what is already gone, so the usual hints would send the user in circles.
                println!(
                    "  hint: no cell of X is left: under every mode and every input, almost every \
                     state of `{}` leaves X in one step; no order, refinement or input grid can \
                     change that. Check the dynamics' coefficients and their units",
                    sys.name
                );
                continue;
            }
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

/// The head of the summary table (like the paper's Table) on stdout; the rows follow as the
/// orders are built ([`order_row`]).
pub fn print_head(sys: &System, plan: &BuildOptions<'_>) {
    println!(
        "system `{}`: {} with split {}",
        sys.name,
        match plan.target {
            OrderTarget::Precision(e) => format!("the first A_M with Gran <= {e}"),
            OrderTarget::Order(m) => format!("A_{m}"),
        },
        plan.split,
    );
    println!(
        "{:>5}  {:>8}  {:>11}  {:>9}  {:>12}  {:>9}  {:>8}",
        "order", "states", "transitions", "Gran", "Gran(euclid)", "seconds", "LPs"
    );
}

/// One row of the summary table.
pub fn order_row(o: &OrderStats) -> String {
    format!(
        "{:>5}  {:>8}  {:>11}  {:>9.4}  {:>12.4}  {:>9.4}  {:>8}",
        o.order, o.states, o.transitions, o.granularity, o.granularity_euclid, o.seconds, o.lps
    )
}

/// The remainder line under the table.
pub fn print_remainder(abs: &Abstraction) {
    if let Some(r) = abs.remainder {
        println!(
            "state {r} is the remainder X \\ ∪X_{}: no mode's dynamics are known to keep it \
             inside X, so no controller starts there (no geometry)",
            abs.order
        );
    }
}

/// `compile --timings`: one system's wall-clock seconds per phase. The abstraction is the
/// uniform build, or the cover of the refinement rounds; the classes and the game are the
/// rounds' and the final synthesis'; the writing renders and writes every file.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the cover and its transitions.
    pub abstraction: f64,
    /// Computing input classes.
    pub classes: f64,
    /// The games, their automata, and what else refinement does between its cuts.
    pub game: f64,
    /// Rendering and writing the files.
    pub writing: f64,
}

impl Timings {
    /// Adds the phases of a refinement.
    pub fn add_refinement(&mut self, p: &crate::refine::PhaseSeconds) {
        self.abstraction += p.abstraction;
        self.classes += p.classes;
        self.game += p.game;
    }

    /// Adds the final synthesis of each spec.
    pub fn add_synthesis(&mut self, reports: &[SpecReport]) {
        for r in reports {
            self.classes += r.class_seconds;
            self.game += (r.seconds - r.class_seconds).max(0.0);
        }
    }

    /// The printed line.
    pub fn line(&self, system: &str) -> String {
        format!(
            "timings of `{system}`: abstraction {:.2} s, classes {:.2} s, game {:.2} s, writing {:.2} s",
            self.abstraction, self.classes, self.game, self.writing
        )
    }
}
