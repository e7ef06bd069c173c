//! The standard library: spec patterns written in `.pwa` (`stdlib/*.pwa`), embedded in the
//! binary. `use std::reach;` brings a module's patterns into scope (`Analyzer::use_decl`).

use super::expand::PatternDef;
use super::{did_you_mean, Analyzer, Global, SemaError};
use crate::diagnostics::suggest;
use crate::syntax::ast::{self, Item};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The modules: name and source.
pub const MODULES: [(&str, &str); 3] = [
    ("reach", include_str!("../../stdlib/reach.pwa")),
    ("sequence", include_str!("../../stdlib/sequence.pwa")),
    ("bounded", include_str!("../../stdlib/bounded.pwa")),
];

type Table = BTreeMap<&'static str, BTreeMap<String, PatternDef>>;

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = BTreeMap::new();
        for (name, src) in MODULES {
            let mut defs = BTreeMap::new();
            // The stdlib is tested to parse (tests/front_ok.rs); a module that failed would
            // simply export nothing.
            if let Ok(file) = crate::syntax::parse_file(src) {
                for item in file.items {
                    if let Item::Pattern(p) = item {
                        defs.insert(
                            p.name.name.clone(),
                            PatternDef {
                                params: p.params.iter().map(|i| i.name.clone()).collect(),
                                body: p.body,
                            },
                        );
                    }
                }
            }
            t.insert(name, defs);
        }
        t
    })
}

/// The patterns of module `name`, if it exists.
pub fn patterns(name: &str) -> Option<&'static BTreeMap<String, PatternDef>> {
    table().get(name)
}

impl Analyzer {
    /// Brings the patterns named by `use std::…;` into scope.
    pub(super) fn use_decl(&mut self, u: &ast::UseDecl) {
        let path: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
        let span = u
            .path
            .first()
            .map(|f| f.span.join(u.path[u.path.len() - 1].span))
            .unwrap_or(u.span);
        let modules: Vec<&str> = MODULES.iter().map(|m| m.0).collect();
        let list = || {
            format!(
                "the standard library has {}",
                modules
                    .iter()
                    .map(|m| format!("`std::{m}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let wanted: Vec<(&str, Option<&str>)> = match path.as_slice() {
            ["std"] => modules.iter().map(|m| (*m, None)).collect(),
            ["std", m] => vec![(m, None)],
            ["std", m, p] => vec![(m, Some(*p))],
            _ => {
                self.errors.push(SemaError::UnknownModule {
                    path: path.join("::"),
                    span,
                    help: list(),
                });
                return;
            }
        };
        for (m, only) in wanted {
            let Some(defs) = patterns(m) else {
                let help = match suggest(m, &modules) {
                    Some(s) => format!("did you mean `std::{s}`?"),
                    None => list(),
                };
                self.errors.push(SemaError::UnknownModule {
                    path: path.join("::"),
                    span,
                    help,
                });
                continue;
            };
            if let Some(p) = only {
                if !defs.contains_key(p) {
                    let names: Vec<&str> = defs.keys().map(|s| s.as_str()).collect();
                    self.errors.push(SemaError::UnknownModule {
                        path: path.join("::"),
                        span,
                        help: did_you_mean(
                            p,
                            &names,
                            &format!("`std::{m}` has {}", names.join(", ")),
                        ),
                    });
                    continue;
                }
            }
            for (name, def) in defs {
                if only.is_some_and(|p| p != name) {
                    continue;
                }
                // A module pattern may use its siblings, so they come along (shadowed names
                // are the user's choice: the later `use` wins).
                self.patterns.insert(name.clone(), def.clone());
                self.globals.insert(name.clone(), (Global::Pattern, span));
            }
            if only.is_some() {
                for (name, def) in defs {
                    self.patterns
                        .entry(name.clone())
                        .or_insert_with(|| def.clone());
                }
            }
        }
    }
}
