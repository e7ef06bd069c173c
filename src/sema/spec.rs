//! The specs, `spec NAME for SYSTEM = …;`: an LTL formula with its patterns expanded
//! (`expand.rs`), or a region automaton `runs { … }`, and every proposition checked to be a
//! region of the spec's system.
//!
//! The checks that need the automaton (co-safety) are not here: they belong to `ltl`, which
//! sema may not import; `synthesis::validate` runs them for `pwac check` and `pwac compile`.

use super::expand::Expander;
use super::{did_you_mean, Analyzer, HSpec, HSystem, SemaError};
use crate::diagnostics::Span;
use crate::formula::{Ltl, LtlKind};
use crate::model::SpecBody;
use crate::syntax::ast;

impl Analyzer {
    /// Checks one spec against its system; `None` when it has errors.
    pub(super) fn spec(&mut self, s: &ast::SpecDecl, systems: &[HSystem]) -> Option<HSpec> {
        let idx = self.find_system(&s.system, systems)?;
        let sys = self
            .sys_names
            .contains_key(&s.system.name)
            .then_some(s.system.name.as_str());
        let before = self.errors.len();
        let body = match &s.body {
            ast::SpecBodyAst::Ltl(e) => {
                let mut ex = Expander::new(&self.patterns);
                let f = ex.expand(e);
                let issues = std::mem::take(&mut ex.issues);
                self.errors.extend(issues.into_iter().map(SemaError::Ltl));
                let f = f?;
                if let Some(sys) = sys {
                    let mut props = Vec::new();
                    collect_props(&f, &mut props);
                    for (name, span) in props {
                        self.check_prop(&name, span, sys);
                    }
                }
                SpecBody::Ltl(f)
            }
            ast::SpecBodyAst::Runs(runs, span) => {
                if runs.is_empty() {
                    self.errors.push(SemaError::EmptyRuns {
                        name: s.name.name.clone(),
                        span: *span,
                    });
                }
                if let Some(sys) = sys {
                    for id in runs.iter().flatten() {
                        self.check_prop(&id.name, id.span, sys);
                    }
                }
                SpecBody::Runs(
                    runs.iter()
                        .map(|r| r.iter().map(|i| i.name.clone()).collect())
                        .collect(),
                )
            }
        };
        if self.errors.len() > before || idx.is_none() {
            return None;
        }
        Some(HSpec {
            name: s.name.name.clone(),
            system: s.system.name.clone(),
            body,
            span: s.span,
        })
    }

    fn check_prop(&mut self, name: &str, span: Span, system: &str) {
        let Some(names) = self.sys_names.get(system) else {
            return;
        };
        let kind = names.get(name).copied();
        if kind == Some("region") {
            return;
        }
        let kind = kind.or_else(|| self.globals.get(name).map(|(k, _)| k.word()));
        match kind {
            Some(kind) => self.errors.push(SemaError::NotARegion {
                name: name.to_string(),
                kind,
                system: system.to_string(),
                span,
            }),
            None => {
                let cands: Vec<&str> = names
                    .iter()
                    .filter(|(_, k)| **k == "region")
                    .map(|(n, _)| n.as_str())
                    .collect();
                let list = cands
                    .iter()
                    .map(|c| format!("`{c}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let help = did_you_mean(
                    name,
                    &cands,
                    &if cands.is_empty() {
                        format!("system `{system}` declares no regions")
                    } else {
                        format!("the regions of `{system}` are {list}")
                    },
                );
                self.errors.push(SemaError::UnknownName {
                    what: "region",
                    name: name.to_string(),
                    span,
                    help,
                });
            }
        }
    }
}

fn collect_props(f: &Ltl, out: &mut Vec<(String, Span)>) {
    match &f.kind {
        LtlKind::Prop(p) => out.push((p.clone(), f.span)),
        LtlKind::Unary(_, a) => collect_props(a, out),
        LtlKind::Binary(_, a, b) => {
            collect_props(a, out);
            collect_props(b, out);
        }
        _ => {}
    }
}
