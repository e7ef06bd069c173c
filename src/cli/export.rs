//! `pwac export c CONTROLLER.json --out-dir D [--main]`: a controller file written by
//! `compile` as C99 ([`crate::export::c`], docs/export.md). The files are written atomically
//! (`outputs`), so an interrupted or failed export leaves each file the old one or the new one.
//!
//! Exit codes: 0 written, 1 the controller cannot be read or exported, or a file cannot be
//! written.

use super::error::RunError;
use super::outputs;
use super::{ExportArgs, ExportCArgs, ExportTarget, EXIT_INPUT, EXIT_OK};
use crate::diagnostics::render_plain;
use crate::document::ControllerDoc;
use crate::export::{c, ExportError};

/// Runs `pwac export`; returns the exit code.
pub fn run(args: &ExportArgs) -> i32 {
    match &args.target {
        ExportTarget::C(a) => run_c(a),
    }
}

fn report(e: &ExportError) {
    eprint!("{}", render_plain(e, "", ""));
}

/// The controller document at `path`.
fn read(path: &std::path::Path) -> Result<ControllerDoc, ExportError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ExportError::Read {
        path: p.clone(),
        reason: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| ExportError::NotAController {
        path: p,
        reason: e.to_string(),
    })
}

fn run_c(args: &ExportCArgs) -> i32 {
    let exported =
        read(&args.controller).and_then(|doc| c::export(&doc, c::Options { main: args.main }));
    let ex = match exported {
        Ok(ex) => ex,
        Err(e) => {
            report(&e);
            return EXIT_INPUT;
        }
    };
    outputs::on_interrupt();
    let dir = &args.out_dir;
    if let Err(e) = std::fs::create_dir_all(dir) {
        RunError::Write {
            reason: format!("cannot create `{}`: {e}", dir.display()),
        }
        .report();
        return EXIT_INPUT;
    }
    for f in &ex.files {
        let path = dir.join(&f.name);
        if let Err(e) = outputs::write_atomic(&path, f.text.as_bytes()) {
            RunError::Write {
                reason: format!("cannot write `{}`: {e}", path.display()),
            }
            .report();
            return EXIT_INPUT;
        }
        println!("wrote {}", path.display());
    }
    let cells = ex.tables.cells.len();
    println!(
        "`{}` of `{}`: {} semantics, {cells} cells, {} entries, {} inequalities; tables {} bytes ({} per cell, with an 8-byte unsigned long)",
        ex.tables.spec,
        ex.tables.system,
        ex.tables.semantics.name(),
        ex.tables.entries.len(),
        ex.tables.n_rows(),
        ex.table_bytes,
        ex.table_bytes.checked_div(cells).unwrap_or(0),
    );
    EXIT_OK
}
