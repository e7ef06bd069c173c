//! `pwac diff OLD NEW`: the semantic differences between two outputs ([`crate::diff`]).
//! Exit 0 when they are equal, 1 when they differ, 2 on an error.

use super::{DiffArgs, DiffFormat, EXIT_OK, EXIT_USAGE};
use crate::diagnostics::render_plain;
use crate::diff::{self, render};

/// Exit code of `pwac diff` when the outputs differ.
pub const EXIT_DIFFERENT: i32 = 1;

/// Prints a report in the chosen format (JSON written straight to stdout: it lists
/// everything, and a large abstraction's report would double the memory as one string).
pub fn print(report: &diff::Report, format: DiffFormat) {
    let out = match format {
        DiffFormat::Text => render::text(report),
        DiffFormat::Markdown => render::markdown(report),
        DiffFormat::Json => {
            let mut w = std::io::BufWriter::new(std::io::stdout().lock());
            if render::write_json(report, &mut w).is_err() {
                print!("{}", render::json(report));
            }
            return;
        }
    };
    print!("{out}");
}

/// Runs `pwac diff`; returns the exit code.
pub fn run(args: &DiffArgs) -> i32 {
    match diff::diff_paths(&args.old, &args.new) {
        Ok(report) => {
            print(&report, args.format);
            if let Some(out) = &args.svg {
                if let Err(code) = draw(args, &report, out) {
                    return code;
                }
            }
            if report.is_equal() {
                EXIT_OK
            } else {
                EXIT_DIFFERENT
            }
        }
        Err(e) => {
            eprint!("{}", render_plain(&e, &args.old.display().to_string(), ""));
            EXIT_USAGE
        }
    }
}

/// `--svg OUT.svg`: the picture of the report's controllers, written atomically; the exit
/// code of a failure (the diagnostic printed).
fn draw(args: &DiffArgs, report: &diff::Report, out: &std::path::Path) -> Result<(), i32> {
    let path = args.old.display().to_string();
    let svg = diff::picture::diff_svg(&args.old, &args.new, report).map_err(|e| {
        eprint!("{}", render_plain(&e, &path, ""));
        EXIT_USAGE
    })?;
    super::outputs::write_atomic(out, svg.as_bytes()).map_err(|reason| {
        let e = super::error::RunError::Write {
            reason: format!("cannot write `{}`: {reason}", out.display()),
        };
        eprint!("{}", render_plain(&e, &path, ""));
        EXIT_USAGE
    })
}
