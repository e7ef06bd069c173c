//! Progress on stderr while `pwac compile` works: a bar or a spinner on a terminal, plain
//! `progress:` lines otherwise (CI logs).

use super::summary::order_row;
use crate::abstraction::{self, Abstraction, BuildOptions, OrderStats};
use crate::model::System;
use std::io::IsTerminal;

/// Progress of the synthesis and writing stage on stderr: a spinner on a terminal, plain
/// lines otherwise.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    pub fn new() -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::new_spinner();
            pb.enable_steady_tick(std::time::Duration::from_millis(200));
            pb
        });
        Progress { bar }
    }

    pub fn line(&self, msg: &str) {
        match &self.bar {
            Some(pb) => pb.set_message(msg.to_string()),
            None => eprintln!("progress: {msg}"),
        }
    }

    pub fn finish(&self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

/// Stage 2: the abstraction, with progress on stderr (a bar on a terminal, a plain line per
/// order and every few seconds otherwise) and each order's row on stdout as it is done.
pub fn build_abstraction(
    sys: &System,
    plan: &BuildOptions<'_>,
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
    let opts = abstraction::BuildOptions {
        progress: Some(&progress),
        order_done: Some(&row),
        ..*plan
    };
    let out = abstraction::build(sys, &opts);
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    out
}

/// How often plain progress lines are printed while an order is built.
const PLAIN_EVERY: std::time::Duration = std::time::Duration::from_secs(5);
