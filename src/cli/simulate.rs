//! `pwac simulate`.

use super::EXIT_INPUT;

/// Runs `pwac simulate`; returns the exit code.
pub fn run(_args: &super::SimulateArgs) -> i32 {
    eprintln!("error: `pwac simulate` is not implemented yet");
    EXIT_INPUT
}
