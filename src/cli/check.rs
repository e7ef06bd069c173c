//! `pwac check FILE`: run the front end, print the diagnostics to stderr, and exit 0 (no
//! error) or 1 (diagnosed errors, or an unreadable file).

use super::{EXIT_INPUT, EXIT_OK};

/// Runs `pwac check`; returns the exit code.
pub fn run(args: &super::CheckArgs) -> i32 {
    match crate::lower::compile_file(&args.file) {
        Ok((_, source)) => {
            let name = args.file.display().to_string();
            eprint!("{}", crate::sema::lint::render_warnings(&name, &source));
            EXIT_OK
        }
        Err(e) => {
            eprint!("{}", e.render(&args.file.display().to_string()));
            let n = e.diagnostics.len();
            eprintln!(
                "error: `{}` has {n} error{}",
                args.file.display(),
                if n == 1 { "" } else { "s" }
            );
            EXIT_INPUT
        }
    }
}
