//! One `system { … }` block: its variables (state, input, disturbance), their sets X, U and
//! W as rows, its local constants, and the walk over its items in the order written.
//!
//! Variables are declared first, since they are visible in the whole system; every other
//! name is visible only after its declaration. A box `x in [lo, hi]` yields the rows
//! `x <= hi`, `-x <= -lo` (as `Polytope::from_box`), variable by variable, followed by the
//! `where` rows. Constraint sets become rows in `sets.rs`, modes become matrices in
//! `dynamics.rs`. The kinds of the system's names are kept (even for a system with errors) so
//! that its specs are checked against them (`spec.rs`).

use super::eval::Val;
use super::eval::{Ctx, NameRef, Space};
use super::{Analyzer, Global, HRegion, HSample, HSwitch, HSystem, Row, SemaError, Vars};
use crate::diagnostics::Span;
use crate::model::{AbstractionSettings, ControllerSettings};
use crate::polytope::HalfSpace;
use crate::syntax::ast::{self, SysItem};
use std::collections::BTreeMap;

/// The variable declarations of one system: the first of each kind, and the variables in
/// the order declared.
struct VarDecls<'a> {
    state: Option<&'a ast::VarsDecl>,
    input: Option<&'a ast::VarsDecl>,
    dist: Option<&'a ast::VarsDecl>,
    state_vars: Vec<String>,
    input_vars: Vec<String>,
    dist_vars: Vec<String>,
}

impl Analyzer {
    /// Checks one system; `None` when it has errors (they are pushed onto `self.errors`).
    pub(super) fn system(&mut self, s: &ast::SystemDecl) -> Option<HSystem> {
        let errors_before = self.errors.len();
        let mut names: BTreeMap<String, NameRef> = self.global_vals.clone();
        let mut decls: BTreeMap<String, Span> = BTreeMap::new();
        for (k, (kind, sp)) in &self.globals {
            if *kind == Global::Const {
                decls.insert(k.clone(), *sp);
            }
        }
        // Variables are visible in the whole system.
        let VarDecls {
            state: state_decl,
            input: input_decl,
            dist: dist_decl,
            state_vars,
            input_vars,
            dist_vars,
        } = self.declare_vars(s, &mut names, &mut decls);
        let mut x_rows = Vec::new();
        let mut u_rows = Vec::new();
        let mut w_rows = Vec::new();
        let vars = Vars {
            state: &state_vars,
            input: &input_vars,
            dist: &dist_vars,
        };
        let mut regions: Vec<HRegion> = Vec::new();
        let mut modes = Vec::new();
        let mut switch: Option<(HSwitch, Span)> = None;
        let mut sample: Option<(HSample, Span)> = None;
        for item in &s.items {
            match item {
                SysItem::Switch(d) => self.switch_decl(s, d, &mut switch, &mut names, &mut decls),
                SysItem::Sample(c) => self.sample_decl(s, c, &mut sample, &mut names, &mut decls),
                SysItem::Const(c) => {
                    let v = self.eval_const(&c.value, &names);
                    if self.declare_local(&c.name, &mut decls) {
                        let r = v.map_or(NameRef::Failed, NameRef::Const);
                        names.insert(c.name.name.clone(), r);
                    }
                }
                SysItem::State(d) | SysItem::Input(d) | SysItem::Disturbance(d) => {
                    let (space, same) = match item {
                        SysItem::State(_) => (Space::State, state_decl),
                        SysItem::Input(_) => (Space::Input, input_decl),
                        _ => (Space::Disturbance, dist_decl),
                    };
                    if same.map(|x| x.kw_span) != Some(d.kw_span) {
                        continue; // a duplicate declaration, already reported
                    }
                    let rows = self.var_rows(d, space, &names, vars);
                    match space {
                        Space::State => x_rows = rows,
                        Space::Input => u_rows = rows,
                        Space::Disturbance => w_rows = rows,
                    }
                }
                SysItem::Region(r) => {
                    let pieces = self.set_pieces(&r.set, &names, &regions, vars, "a region");
                    if self.declare_local(&r.name, &mut decls) {
                        names.insert(r.name.name.clone(), NameRef::Other("region"));
                        regions.push(HRegion {
                            name: r.name.name.clone(),
                            span: r.name.span,
                            pieces,
                        });
                    }
                }
                SysItem::Mode(m) => {
                    let sw = switch.as_ref().map(|(h, _)| h);
                    let h = self.mode(m, &names, &regions, vars, sw);
                    if self.declare_local(&m.name, &mut decls) {
                        names.insert(m.name.name.clone(), NameRef::Other("mode"));
                        if let Some(h) = h {
                            modes.push(h);
                        }
                    }
                }
            }
        }
        // A `sample` with a bad value is reported as such, not as missing.
        if !s.items.iter().any(|it| matches!(it, SysItem::Sample(_))) {
            self.needs_sample(s);
        }
        let kinds = names.iter().map(|(k, v)| (k.clone(), v.kind())).collect();
        self.sys_names.insert(s.name.name.clone(), kinds);
        if self.errors.len() > errors_before {
            return None;
        }
        Some(HSystem {
            name: s.name.name.clone(),
            span: s.name.span,
            state_vars,
            input_vars,
            x_rows,
            x_span: state_decl.map(|d| d.span).unwrap_or(s.name.span),
            u_rows,
            u_span: input_decl.map(|d| d.span).unwrap_or(s.name.span),
            dist_vars,
            w_rows,
            w_span: dist_decl.map(|d| d.span).unwrap_or(s.name.span),
            regions,
            modes,
            switch: switch.map(|(h, _)| h),
            sample: sample.map(|(h, _)| h),
            abstraction: AbstractionSettings::default(),
            controller: ControllerSettings::default(),
        })
    }

    /// A `discrete input` declaration (the first; later ones are reported).
    fn switch_decl(
        &mut self,
        s: &ast::SystemDecl,
        d: &ast::SwitchDecl,
        switch: &mut Option<(HSwitch, Span)>,
        names: &mut BTreeMap<String, NameRef>,
        decls: &mut BTreeMap<String, Span>,
    ) {
        if let Some((_, first)) = &switch {
            self.errors.push(SemaError::DuplicateDeclaration {
                kw: "discrete input",
                system: s.name.name.clone(),
                span: d.span,
                first: *first,
            });
            return;
        }
        if self.declare_local(&d.name, decls) {
            names.insert(d.name.name.clone(), NameRef::Other("discrete input"));
        }
        let mut seen: BTreeMap<String, Span> = BTreeMap::new();
        for v in &d.values {
            self.declare_local(v, &mut seen);
        }
        let values = d.values.iter().map(|v| v.name.clone()).collect();
        let h = HSwitch {
            name: d.name.name.clone(),
            values,
        };
        *switch = Some((h, d.span));
    }

    /// A `sample` declaration (the first; later ones are reported) and its period.
    fn sample_decl(
        &mut self,
        s: &ast::SystemDecl,
        c: &ast::ConstDecl,
        sample: &mut Option<(HSample, Span)>,
        names: &mut BTreeMap<String, NameRef>,
        decls: &mut BTreeMap<String, Span>,
    ) {
        if let Some((_, first)) = &sample {
            self.errors.push(SemaError::DuplicateDeclaration {
                kw: "sample",
                system: s.name.name.clone(),
                span: c.span,
                first: *first,
            });
            return;
        }
        let v = self.eval_const(&c.value, names);
        if self.declare_local(&c.name, decls) {
            let r = v.clone().map_or(NameRef::Failed, NameRef::Const);
            names.insert(c.name.name.clone(), r);
        }
        if let Some(tau) = v.and_then(|v| self.sample_period(&c.name.name, v, c)) {
            let h = HSample {
                name: c.name.name.clone(),
                tau,
            };
            *sample = Some((h, c.span));
        }
    }

    /// Declares the system's variables (the first `state`, `input` and `disturbance`
    /// declaration each; later ones are reported), in the order written.
    fn declare_vars<'a>(
        &mut self,
        s: &'a ast::SystemDecl,
        names: &mut BTreeMap<String, NameRef>,
        decls: &mut BTreeMap<String, Span>,
    ) -> VarDecls<'a> {
        let mut state_decl: Option<&ast::VarsDecl> = None;
        let mut input_decl: Option<&ast::VarsDecl> = None;
        let mut dist_decl: Option<&ast::VarsDecl> = None;
        for item in &s.items {
            let (slot, kw, d) = match item {
                SysItem::State(d) => (&mut state_decl, "state", d),
                SysItem::Input(d) => (&mut input_decl, "input", d),
                SysItem::Disturbance(d) => (&mut dist_decl, "disturbance", d),
                _ => continue,
            };
            if let Some(first) = slot {
                self.errors.push(SemaError::DuplicateDeclaration {
                    kw,
                    system: s.name.name.clone(),
                    span: d.kw_span,
                    first: first.kw_span,
                });
            } else {
                *slot = Some(d);
            }
        }
        let mut state_vars = Vec::new();
        let mut input_vars = Vec::new();
        let mut dist_vars = Vec::new();
        for (d, space) in [
            (state_decl, Space::State),
            (input_decl, Space::Input),
            (dist_decl, Space::Disturbance),
        ] {
            let Some(d) = d else { continue };
            for v in &d.vars {
                if !self.declare_local(&v.name, decls) {
                    continue;
                }
                let name = v.name.name.clone();
                match space {
                    Space::State => {
                        names.insert(name.clone(), NameRef::State(state_vars.len()));
                        state_vars.push(name);
                    }
                    Space::Input => {
                        names.insert(name.clone(), NameRef::Input(input_vars.len()));
                        input_vars.push(name);
                    }
                    Space::Disturbance => {
                        names.insert(name.clone(), NameRef::Disturbance(dist_vars.len()));
                        dist_vars.push(name);
                    }
                }
            }
        }
        if state_decl.is_none() {
            self.errors.push(SemaError::MissingState {
                name: s.name.name.clone(),
                span: s.name.span,
            });
        }
        VarDecls {
            state: state_decl,
            input: input_decl,
            dist: dist_decl,
            state_vars,
            input_vars,
            dist_vars,
        }
    }

    /// The sampling period of `sample NAME = value;`, when it is a positive finite number.
    fn sample_period(&mut self, name: &str, v: Val, c: &ast::ConstDecl) -> Option<f64> {
        let Val::Num(tau) = v else {
            self.errors.push(SemaError::NotScalar {
                found: v.describe(),
                span: c.value.span,
                help: "the sampling period is one number: `sample tau = 0.5;`".into(),
            });
            return None;
        };
        if tau.is_finite() && tau > 0.0 {
            return Some(tau);
        }
        self.errors.push(SemaError::BadSample {
            name: name.to_string(),
            value: tau,
            span: c.value.span,
        });
        None
    }

    /// Reports the continuous-time modes of a system without `sample` (a mode whose
    /// equations are all of the derivative).
    fn needs_sample(&mut self, s: &ast::SystemDecl) {
        for item in &s.items {
            let SysItem::Mode(m) = item else { continue };
            let Some(st) = m.stmts.iter().find(|st| st.derivative) else {
                continue;
            };
            if m.stmts.iter().all(|st| st.derivative) {
                self.errors.push(SemaError::MissingSample {
                    mode: m.name.name.clone(),
                    system: s.name.name.clone(),
                    span: st.target.span,
                });
            }
        }
    }

    fn var_rows(
        &mut self,
        d: &ast::VarsDecl,
        space: Space,
        names: &BTreeMap<String, NameRef>,
        all: Vars,
    ) -> Vec<Row> {
        let (state, input, dist) = (all.state, all.input, all.dist);
        let is_state = space == Space::State;
        let vars = match space {
            Space::State => state,
            Space::Input => input,
            Space::Disturbance => dist,
        };
        let dim = vars.len();
        let mut rows = Vec::new();
        let what = match space {
            Space::State => "state variable",
            Space::Input => "input",
            Space::Disturbance => "disturbance",
        };
        // X and W must have volume: a zero-width interval is rejected for both.
        let needs_volume = space != Space::Input;
        for v in &d.vars {
            let Some(i) = vars.iter().position(|n| *n == v.name.name) else {
                continue;
            };
            let Some(iv) = &v.bounds else {
                if d.where_clause.is_none() {
                    self.errors.push(SemaError::UnboundedVariable {
                        what,
                        name: v.name.name.clone(),
                        span: v.name.span,
                        help: format!(
                            "give it bounds: `{} in [lo, hi]`, or constrain it in a `where {{ … }}` clause",
                            v.name.name
                        ),
                    });
                }
                continue;
            };
            let mut ctx = Ctx {
                names,
                state,
                input,
                dist,
                allow_state: false,
                allow_input: false,
                allow_dist: false,
                allow_vectors: false,
                what: "a bound",
                errors: &mut self.errors,
            };
            let lo = ctx.number(&iv.lo);
            let hi = ctx.number(&iv.hi);
            let (Some(lo), Some(hi)) = (lo, hi) else {
                continue;
            };
            if lo > hi || (needs_volume && lo == hi) {
                let (note, help) = if lo > hi {
                    (
                        "the lower bound exceeds the upper bound".to_string(),
                        format!("write the smaller bound first: `[{hi}, {lo}]`"),
                    )
                } else if is_state {
                    (
                        "this interval has no interior".to_string(),
                        "the state set X must have volume: give each state variable `lo < hi`"
                            .to_string(),
                    )
                } else {
                    (
                        "this interval has no interior".to_string(),
                        "the disturbance set W must have volume: give each disturbance variable \
                         `lo < hi`, or remove a disturbance that does not vary"
                            .to_string(),
                    )
                };
                self.errors.push(SemaError::EmptyBounds {
                    name: v.name.name.clone(),
                    lo,
                    hi,
                    span: iv.span,
                    note,
                    help,
                });
                continue;
            }
            let mut up = vec![0.0; dim];
            up[i] = 1.0;
            rows.push(Row {
                half: HalfSpace::new(up, hi),
                span: iv.span,
            });
            let mut down = vec![0.0; dim];
            down[i] = -1.0;
            rows.push(Row {
                half: HalfSpace::new(down, -lo),
                span: iv.span,
            });
        }
        if let Some(w) = &d.where_clause {
            let what = match space {
                Space::State => "the state set",
                Space::Input => "the input set",
                Space::Disturbance => "the disturbance set",
            };
            rows.extend(self.constraint_rows(w, names, all, space, what));
        }
        rows
    }
}
