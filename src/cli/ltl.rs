//! `pwac ltl`.

use super::EXIT_INPUT;

/// Runs `pwac ltl`; returns the exit code.
pub fn run(_args: &super::LtlArgs) -> i32 {
    eprintln!("error: `pwac ltl` is not implemented yet");
    EXIT_INPUT
}
