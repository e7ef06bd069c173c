//! `pwac compile`.

use super::EXIT_INPUT;

/// Runs `pwac compile`; returns the exit code.
pub fn run(_args: &super::CompileArgs) -> i32 {
    eprintln!("error: `pwac compile` is not implemented yet");
    EXIT_INPUT
}
