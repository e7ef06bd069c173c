//! The program of `pwac export c --main` (docs/export.md): one state per line on stdin, one
//! line per state on stdout — `input u1 … um`, `goal` or `outside`, then `| cell C q Q rank
//! R` where a cell was located. A blank line (or `reset`) starts a new run; `--time` replays
//! the states read in a loop and prints the step's time per call; `--info` prints the tables'
//! size. It uses the standard library (stdio, stdlib, string, time), which the controller
//! does not.
//!
//! The C is kept as C in `main.c.in`; its `@NAME@` placeholders are filled here.

use super::tables::Tables;

/// The program's text, with its placeholders.
const TEMPLATE: &str = include_str!("main.c.in");

/// The most states `--time` keeps (a static buffer: the program allocates nothing either).
const TIME_MAX_STATES: usize = 100_000;

/// The text of `<id>_main.c`.
pub(super) fn program(t: &Tables, id: &str, up: &str) -> String {
    [
        ("@ID@", id.to_string()),
        ("@UP@", up.to_string()),
        ("@NX@", t.state_variables.len().to_string()),
        ("@CELLS@", t.cells.len().to_string()),
        ("@MAX@", TIME_MAX_STATES.to_string()),
    ]
    .iter()
    .fold(TEMPLATE.to_string(), |text, (key, value)| {
        text.replace(key, value)
    })
}
