//! The settings blocks, `abstraction for S { … }` and `controller for S { … }`: each setting's
//! value checked against its form (whole numbers in a range, positive numbers, the split
//! policy, the semantics, the input grid), duplicates and unknown settings reported, and the
//! result stored in the system as [`AbstractionSettings`] and [`ControllerSettings`].
//!
//! A block for a system that failed analysis is still checked, so that its errors are not
//! hidden behind the system's. Each key's range and form are its entry of [`crate::settings`],
//! which its flag shares. The flags override these settings; that precedence is
//! `pipeline`'s, not decided here.

use super::eval::{Ctx, NameRef, Val};
use super::{did_you_mean, Analyzer, HSystem, SemaError};
use crate::diagnostics::Span;
use crate::model::MAX_GRID_CLASSES;
use crate::model::{
    AbstractionSettings, ControllerSettings, RefineOperator, Semantics, UnknownSemantics,
};
use crate::polytope::{Norm, SplitPolicy};
use crate::settings;
use crate::syntax::ast::{self, Item, SettingArg};
use std::collections::BTreeMap;

impl Analyzer {
    /// Checks the `abstraction for S { … }` and `controller for S { … }` blocks and stores
    /// their settings in their systems (at most one block of each kind per system).
    pub(super) fn settings_blocks(&mut self, file: &ast::File, systems: &mut [HSystem]) {
        let mut abs_seen: BTreeMap<String, Span> = BTreeMap::new();
        let mut ctl_seen: BTreeMap<String, Span> = BTreeMap::new();
        for item in &file.items {
            let (d, is_abs) = match item {
                Item::Abstraction(d) => (d, true),
                Item::Controller(d) => (d, false),
                _ => continue,
            };
            let Some(idx) = self.find_system(&d.system, systems) else {
                // Still check the settings themselves.
                if is_abs {
                    self.abstraction(d);
                } else {
                    self.controller(d, None);
                }
                continue;
            };
            let seen = if is_abs { &mut abs_seen } else { &mut ctl_seen };
            if let Some(first) = seen.get(&d.system.name) {
                self.errors.push(SemaError::DuplicateBlock {
                    kw: if is_abs { "abstraction" } else { "controller" },
                    system: d.system.name.clone(),
                    span: d.kw_span,
                    first: *first,
                });
                continue;
            }
            seen.insert(d.system.name.clone(), d.kw_span);
            if is_abs {
                let s = self.abstraction(d);
                if let Some(i) = idx {
                    systems[i].abstraction = s;
                }
            } else {
                let s = self.controller(d, idx.map(|i| systems[i].input_vars.len()));
                if let Some(i) = idx {
                    systems[i].controller = s;
                }
            }
        }
    }

    fn setting_number(&mut self, arg: &SettingArg) -> Option<f64> {
        match arg {
            SettingArg::Num(v, sp) => {
                if v.is_finite() {
                    Some(*v)
                } else {
                    self.errors.push(SemaError::NonFinite {
                        what: "the literal",
                        span: *sp,
                    });
                    None
                }
            }
            SettingArg::Expr(e) => {
                let names = self.global_vals.clone();
                let mut ctx = Ctx::constant(&names, "a setting", &mut self.errors);
                ctx.number(e)
            }
            SettingArg::Word(id) => {
                if let Some(NameRef::Const(Val::Num(v))) = self.global_vals.get(&id.name) {
                    return Some(*v);
                }
                None
            }
            SettingArg::Call(..) => None,
        }
    }

    fn bad(&mut self, s: &ast::Setting, span: Span, note: &str, help: &str) {
        self.errors.push(SemaError::BadSetting {
            name: s.name.name.clone(),
            span,
            note: note.to_string(),
            help: help.to_string(),
        });
    }

    fn integer(&mut self, s: &ast::Setting, min: u64, max: u64, form: &str) -> Option<usize> {
        let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
        if s.args.len() != 1 {
            self.bad(
                s,
                if s.args.is_empty() {
                    s.name.span
                } else {
                    s.span
                },
                "expected one whole number",
                form,
            );
            return None;
        }
        let v = self.setting_number(&s.args[0]);
        match v {
            Some(v) if v.fract() == 0.0 && v >= min as f64 && v <= max as f64 => Some(v as usize),
            Some(_) => {
                self.bad(
                    s,
                    span,
                    &format!("expected a whole number from {min} to {max}"),
                    form,
                );
                None
            }
            None => {
                self.bad(s, span, "expected a whole number", form);
                None
            }
        }
    }

    fn check_dups(&mut self, d: &ast::SettingsDecl) {
        let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
        for s in &d.settings {
            if let Some(first) = seen.get(s.name.name.as_str()) {
                self.errors.push(SemaError::DuplicateSetting {
                    name: s.name.name.clone(),
                    span: s.name.span,
                    first: *first,
                });
            } else {
                seen.insert(&s.name.name, s.name.span);
            }
        }
    }

    fn unknown_setting(&mut self, s: &ast::Setting, block: &'static str, known: &[&str]) {
        let list = known
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ");
        self.errors.push(SemaError::UnknownSetting {
            name: s.name.name.clone(),
            block,
            span: s.name.span,
            help: did_you_mean(&s.name.name, known, &format!("the settings are {list}")),
        });
    }

    fn abstraction(&mut self, d: &ast::SettingsDecl) -> AbstractionSettings {
        self.check_dups(d);
        let mut out = AbstractionSettings::default();
        let mut order_span = None;
        let mut precision_span = None;
        let mut refine_span = None;
        let known = settings::keys(settings::Block::Abstraction);
        for s in &d.settings {
            match s.name.name.as_str() {
                "order" => {
                    out.order = self.whole(s, &settings::ORDER);
                    order_span = Some(s.name.span);
                }
                "max_states" => out.max_states = self.whole(s, &settings::MAX_STATES),
                "refine_max_states" => {
                    out.refine_max_states = self.whole(s, &settings::REFINE_MAX_STATES)
                }
                "max_transitions" => {
                    out.max_transitions = self.whole(s, &settings::MAX_TRANSITIONS)
                }
                "precision" => {
                    precision_span = Some(s.name.span);
                    let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
                    let v = if s.args.len() == 1 {
                        self.setting_number(&s.args[0])
                    } else {
                        None
                    };
                    match v {
                        Some(v) if v > 0.0 && v <= settings::PRECISION.max => {
                            out.precision = Some(v)
                        }
                        _ => self.bad(
                            s,
                            span,
                            "expected a positive number",
                            settings::PRECISION.form,
                        ),
                    }
                }
                "split" => {
                    if let Some(p) = self.split(s) {
                        out.split = p;
                    }
                }
                "refine" => {
                    if let Some(a) = s.args.first() {
                        self.bad(s, a.span(), "`refine` takes no value", "`refine;`");
                    }
                    out.refine = true;
                    refine_span = Some(s.name.span);
                }
                "target_coverage" => {
                    out.target_coverage = self.bounded_number(s, &settings::TARGET_COVERAGE)
                }
                "max_seconds" => out.max_seconds = self.bounded_number(s, &settings::MAX_SECONDS),
                "refine_with" => {
                    const FORM: &str = "`refine_with split;` or `refine_with bisim;`";
                    let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
                    match s.args.as_slice() {
                        [SettingArg::Word(w)] if w.name == "split" => {
                            out.refine_with = Some(RefineOperator::Split)
                        }
                        [SettingArg::Word(w)] if w.name == "bisim" => {
                            out.refine_with = Some(RefineOperator::BisimSplit)
                        }
                        _ => self.bad(s, span, "expected `split` or `bisim`", FORM),
                    }
                }
                _ => self.unknown_setting(s, "abstraction", &known),
            }
        }
        if let (Some(o), Some(p)) = (order_span, precision_span) {
            self.errors
                .push(SemaError::ConflictingSettings { span: o, other: p });
        }
        if let Some(r) = refine_span {
            for (name, sp) in [("order", order_span), ("precision", precision_span)] {
                if let Some(sp) = sp {
                    self.errors.push(SemaError::RefineWithOrder {
                        span: r,
                        other_name: name.into(),
                        other: sp,
                    });
                }
            }
        }
        out
    }

    /// A whole-number setting, in the range its flag accepts too.
    fn whole(&mut self, s: &ast::Setting, w: &settings::Whole) -> Option<usize> {
        self.integer(s, w.min as u64, w.max as u64, w.form)
    }

    /// One number in `(0, max]`, the range of its flag too.
    fn bounded_number(&mut self, s: &ast::Setting, n: &settings::Number) -> Option<f64> {
        let (max, form) = (n.max, n.form);
        let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
        let v = if s.args.len() == 1 {
            self.setting_number(&s.args[0])
        } else {
            None
        };
        match v {
            Some(v) if v > 0.0 && v <= max => Some(v),
            _ => {
                self.bad(s, span, &format!("expected a number in (0, {max}]"), form);
                None
            }
        }
    }

    fn split(&mut self, s: &ast::Setting) -> Option<SplitPolicy> {
        const FORM: &str = "`split bisect;` or `split contract(lambda = 0.8, norm = euclid);` (norm: `euclid` or `inf`)";
        let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
        if s.args.len() != 1 {
            self.bad(s, span, "expected one policy", FORM);
            return None;
        }
        match &s.args[0] {
            SettingArg::Word(w) if w.name == "bisect" => Some(SplitPolicy::Bisect),
            SettingArg::Word(w) if w.name == "contract" => Some(SplitPolicy::default()),
            SettingArg::Call(name, kvs, sp) if name.name == "contract" => {
                let (mut lambda, mut norm) = (0.8, Norm::Euclid);
                let mut ok = true;
                for (k, v) in kvs {
                    match k.name.as_str() {
                        "lambda" => {
                            let names = self.global_vals.clone();
                            let mut ctx = Ctx::constant(&names, "`lambda`", &mut self.errors);
                            match ctx.number(v) {
                                Some(l) if l > 0.0 && l < 1.0 => lambda = l,
                                Some(_) => {
                                    self.bad(
                                        s,
                                        v.span,
                                        "`lambda` must lie strictly between 0 and 1",
                                        FORM,
                                    );
                                    ok = false;
                                }
                                None => ok = false,
                            }
                        }
                        "norm" => {
                            let word = match v.terms.as_slice() {
                                [(false, t)]
                                    if t.factors.len() == 1
                                        && t.factors[0].1.negs == 0
                                        && t.factors[0].1.exps.is_empty() =>
                                {
                                    match &t.factors[0].1.base.kind {
                                        ast::AtomKind::Name(n) => Some(n.as_str()),
                                        _ => None,
                                    }
                                }
                                _ => None,
                            };
                            match word.map(str::parse::<Norm>) {
                                Some(Ok(n)) => norm = n,
                                _ => {
                                    self.bad(s, v.span, "unknown norm", FORM);
                                    ok = false;
                                }
                            }
                        }
                        _ => {
                            self.bad(
                                s,
                                k.span,
                                &format!("`contract` has no parameter `{}`", k.name),
                                FORM,
                            );
                            ok = false;
                        }
                    }
                }
                let _ = sp;
                ok.then_some(SplitPolicy::Contract { lambda, norm })
            }
            other => {
                self.bad(s, other.span(), "unknown split policy", FORM);
                None
            }
        }
    }

    /// The `controller` block of a system with `inputs` input variables (`None`: unknown).
    fn controller(&mut self, d: &ast::SettingsDecl, inputs: Option<usize>) -> ControllerSettings {
        self.check_dups(d);
        let mut out = ControllerSettings::default();
        let known = settings::keys(settings::Block::Controller);
        for s in &d.settings {
            match s.name.name.as_str() {
                "semantics" => {
                    let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
                    let parsed = match s.args.as_slice() {
                        [SettingArg::Word(w)] => w.name.parse::<Semantics>(),
                        _ => Err(UnknownSemantics),
                    };
                    match parsed {
                        Ok(m) => out.semantics = Some(m),
                        Err(e) => self.bad(
                            s,
                            span,
                            &e.to_string(),
                            &format!(
                                "`semantics {};` or `semantics {};`",
                                Semantics::Game,
                                Semantics::Paper
                            ),
                        ),
                    }
                }
                "inputs" => {
                    let grid = settings::INPUTS_GRID;
                    let form = grid.form;
                    match s.args.as_slice() {
                        [SettingArg::Word(w), n] if w.name == "grid" => {
                            let v = self.setting_number(n);
                            match v {
                                Some(v)
                                    if v.fract() == 0.0
                                        && (grid.min as f64..=grid.max as f64).contains(&v) =>
                                {
                                    let k = v as usize;
                                    match inputs.map(|m| grid_fits(k, m)) {
                                        Some(Err(best)) => self.bad(
                                            s,
                                            n.span(),
                                            &format!(
                                                "{k} per axis over {} inputs is more than {MAX_GRID_CLASSES} classes",
                                                inputs.unwrap_or(0)
                                            ),
                                            &format!(
                                                "use at most `inputs grid {best};` (each class gets its successors computed exactly in every cell)"
                                            ),
                                        ),
                                        _ => out.inputs_grid = Some(k),
                                    }
                                }
                                _ => self.bad(
                                    s,
                                    n.span(),
                                    &format!(
                                        "expected a whole number from {} to {}",
                                        grid.min, grid.max
                                    ),
                                    form,
                                ),
                            }
                        }
                        _ => {
                            let span = s.args.first().map(|a| a.span()).unwrap_or(s.name.span);
                            self.bad(s, span, "expected `grid K`", form)
                        }
                    }
                }
                _ => self.unknown_setting(s, "controller", &known),
            }
        }
        out
    }
}

/// Does a grid of `k` per axis over `m` inputs stay within [`MAX_GRID_CLASSES`] classes? If
/// not, the finest grid that does.
fn grid_fits(k: usize, m: usize) -> Result<(), usize> {
    let classes = |b: usize| b.checked_pow(m as u32).unwrap_or(usize::MAX);
    if classes(k) <= MAX_GRID_CLASSES {
        return Ok(());
    }
    Err((1..k)
        .rev()
        .find(|&b| classes(b) <= MAX_GRID_CLASSES)
        .unwrap_or(1))
}

#[cfg(test)]
mod tests {
    use crate::model::Semantics;
    use crate::polytope::{Norm, SplitPolicy};

    /// `Display` and `FromStr` are inverses, and the language's words parse.
    #[test]
    fn names_round_trip() {
        for m in [Semantics::Paper, Semantics::Game] {
            assert_eq!(m.to_string().parse::<Semantics>(), Ok(m));
        }
        assert!("games".parse::<Semantics>().is_err());
        for p in [
            SplitPolicy::Bisect,
            SplitPolicy::default(),
            SplitPolicy::Contract {
                lambda: 0.5,
                norm: Norm::Inf,
            },
        ] {
            assert_eq!(p.to_string().parse::<SplitPolicy>(), Ok(p), "{p}");
        }
        assert_eq!(
            SplitPolicy::default().to_string(),
            "contract(lambda = 0.8, norm = euclid)"
        );
        assert_eq!(
            "contract".parse::<SplitPolicy>(),
            Ok(SplitPolicy::default())
        );
        assert_eq!(
            "contract(norm = max)".parse::<SplitPolicy>(),
            Ok(SplitPolicy::Contract {
                lambda: 0.8,
                norm: Norm::Inf
            })
        );
        for bad in [
            "contract(lambda = 1)",
            "contract(mu = 2)",
            "halve",
            "contract(",
        ] {
            assert!(bad.parse::<SplitPolicy>().is_err(), "{bad}");
        }
        assert_eq!("l2".parse::<Norm>(), Ok(Norm::Euclid));
    }
}
