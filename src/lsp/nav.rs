//! Go to definition and find references.
//!
//! Names resolve within one file (a `.pwa` file imports nothing but the standard library).
//! The standard library is embedded in the binary; so that every editor can open it, a
//! definition in it points to a copy written once per version to
//! `$TMPDIR/pwac-<version>-stdlib/std/<module>.pwa` (a `file:` URI, which every client can
//! show; a virtual URI scheme would need code in each client). The copy is rewritten when
//! its content differs, and it is only read: editing it changes nothing.

use super::analysis::Analysis;
use super::index::{Index, Sym};
use crate::diagnostics::Span;
use lsp_types::{Location, Url};
use std::path::PathBuf;

/// The directory of the standard library's copies.
pub fn std_dir() -> PathBuf {
    std::env::temp_dir()
        .join(format!("pwac-{}-stdlib", env!("CARGO_PKG_VERSION")))
        .join("std")
}

/// The source of module `m` and the URI of its copy (written if needed; `None` when it
/// cannot be written).
pub fn std_file(m: &str) -> Option<(Url, &'static str)> {
    let (_, src) = crate::sema::stdlib::MODULES.iter().find(|x| x.0 == m)?;
    let path = std_dir().join(format!("{m}.pwa"));
    if std::fs::read_to_string(&path).ok().as_deref() != Some(*src) {
        std::fs::create_dir_all(std_dir()).ok()?;
        // Write to a temporary name first, so that a reader never sees half a file.
        let tmp = path.with_extension(format!("pwa.{}", std::process::id()));
        std::fs::write(&tmp, src).ok()?;
        std::fs::rename(&tmp, &path).ok()?;
    }
    Some((Url::from_file_path(&path).ok()?, src))
}

/// The name span of pattern `p` of module `m`, with the module's URI and source.
pub fn std_pattern(m: &str, p: &str) -> Option<(Url, Span, &'static str)> {
    let (_, src) = crate::sema::stdlib::MODULES.iter().find(|x| x.0 == m)?;
    let file = crate::syntax::parse_file(src).ok()?;
    let span = file.items.iter().find_map(|it| match it {
        crate::syntax::ast::Item::Pattern(d) if d.name.name == p => Some(d.name.span),
        _ => None,
    })?;
    let (url, _) = std_file(m)?;
    Some((url, span, src))
}

/// The location of a span of a standard-library source.
fn std_location(url: Url, src: &str, span: Span) -> Location {
    let lines = super::text::LineIndex::new(src);
    Location::new(url, lines.range(src, span))
}

/// The symbol under a position.
pub fn symbol_at(a: &Analysis, pos: lsp_types::Position) -> Option<(&Index, Sym, Span)> {
    let index = a.index.as_ref()?;
    let occ = index.at(a.offset(pos))?;
    Some((index, occ.sym.clone(), occ.span))
}

/// Where the symbol under `pos` is declared.
pub fn definition(a: &Analysis, uri: &Url, pos: lsp_types::Position) -> Option<Location> {
    let (index, sym, _) = symbol_at(a, pos)?;
    match &sym {
        Sym::StdPattern(m, p) => {
            let (url, span, src) = std_pattern(m, p)?;
            Some(std_location(url, src, span))
        }
        Sym::Module(m) => {
            let (url, _) = std_file(m)?;
            Some(Location::new(url, lsp_types::Range::default()))
        }
        _ => {
            let def = index.definition(&sym)?;
            Some(Location::new(uri.clone(), a.range(def.span)))
        }
    }
}

/// Every use of the symbol under `pos` in the document (and its declaration when `decl`).
pub fn references(a: &Analysis, uri: &Url, pos: lsp_types::Position, decl: bool) -> Vec<Location> {
    let Some((index, sym, _)) = symbol_at(a, pos) else {
        return Vec::new();
    };
    let mut out: Vec<Location> = Vec::new();
    if decl {
        if let Sym::StdPattern(m, p) = &sym {
            if let Some((url, span, src)) = std_pattern(m, p) {
                out.push(std_location(url, src, span));
            }
        }
    }
    out.extend(
        index
            .references(&sym)
            .filter(|o| decl || !o.is_def)
            .map(|o| Location::new(uri.clone(), a.range(o.span))),
    );
    out
}
