//! `pwac check`.

use super::EXIT_INPUT;

/// Runs `pwac check`; returns the exit code.
pub fn run(_args: &super::CheckArgs) -> i32 {
    eprintln!("error: `pwac check` is not implemented yet");
    EXIT_INPUT
}
