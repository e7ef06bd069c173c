//! A mode: its domain (one convex piece, checked in `sets.rs`) and its affine dynamics
//! `x' = A x + B u + f (+ E w)`, written either as one vector equation `x' = …` or as one
//! equation per state variable, never both.
//!
//! A mode's domain must be convex: a union is rejected, not split. Every state variable needs
//! exactly one equation; inputs and disturbances are never primed.

use super::eval::{Ctx, NameRef, Val};
use super::{did_you_mean, Analyzer, HMode, HRegion, HSwitch, Piece, SemaError, Vars};
use crate::diagnostics::Span;
use crate::syntax::ast;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

/// `(A rows, B rows, f, E rows)` of one right-hand side.
type RhsForm = (DMatrix<f64>, DMatrix<f64>, DVector<f64>, DMatrix<f64>);

/// A mode's dynamics as its statements gave them.
struct Dynamics {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    e: DMatrix<f64>,
    f: DVector<f64>,
    /// Where each state variable's statement is, if it has one.
    defined: Vec<Option<Span>>,
    /// Where the vector statement `x' = …` is, if there is one.
    vector_form: Option<Span>,
    /// Some statement is of one variable.
    per_var: bool,
}

impl Analyzer {
    /// Checks one mode; `None` when it has errors.
    pub(super) fn mode(
        &mut self,
        m: &ast::ModeDecl,
        names: &BTreeMap<String, NameRef>,
        regions: &[HRegion],
        all: Vars,
        switch: Option<&HSwitch>,
    ) -> Option<HMode> {
        let state = all.state;
        let before = self.errors.len();
        let pieces = match &m.domain {
            Some(d) => self.set_pieces(d, names, regions, all, "a mode domain"),
            // No `on`: the mode applies on all of X (no rows of its own).
            None => vec![Piece {
                rows: Vec::new(),
                span: m.name.span,
            }],
        };
        if let (true, Some(d)) = (pieces.len() > 1, &m.domain) {
            self.errors.push(SemaError::ModeDomainUnion {
                mode: m.name.name.clone(),
                pieces: pieces.len(),
                span: d.span,
            });
        }
        let when = m.when.as_ref().and_then(|w| self.when(w, switch));
        self.time_form(m);
        let Dynamics {
            a,
            b,
            e,
            f,
            defined,
            vector_form,
            per_var,
        } = self.dynamics(m, names, all);
        if let (Some(sp), true) = (vector_form, per_var) {
            self.errors.push(SemaError::MixedDynamics {
                mode: m.name.name.clone(),
                span: sp,
            });
        }
        if vector_form.is_none() {
            self.missing_dynamics(m, state, &defined, per_var);
        }
        if self.errors.len() > before {
            return None;
        }
        Some(HMode {
            name: m.name.name.clone(),
            span: m.name.span,
            domain: pieces.into_iter().next().unwrap_or(Piece {
                rows: Vec::new(),
                span: m.name.span,
            }),
            a,
            b,
            f,
            e,
            when,
            continuous: m.stmts.first().is_some_and(|st| st.derivative),
        })
    }

    /// The statements of a mode's dynamics, per variable (`x1' = …`) or as one vector
    /// (`x' = …`), with the errors of each pushed.
    fn dynamics(
        &mut self,
        m: &ast::ModeDecl,
        names: &BTreeMap<String, NameRef>,
        all: Vars,
    ) -> Dynamics {
        let (state, input) = (all.state, all.input);
        let n = state.len();
        let k = input.len();
        let mut a = DMatrix::zeros(n, n);
        let q = all.dist.len();
        let mut b = DMatrix::zeros(n, k);
        let mut e = DMatrix::zeros(n, q);
        let mut f = DVector::zeros(n);
        let mut defined: Vec<Option<Span>> = vec![None; n];
        let mut vector_form: Option<Span> = None;
        let mut per_var = false;
        for st in &m.stmts {
            let t = &st.target.name;
            let before = self.errors.len();
            let mut ctx = Ctx {
                names,
                state,
                input,
                dist: all.dist,
                allow_state: true,
                allow_input: true,
                allow_dist: true,
                allow_vectors: true,
                what: "dynamics",
                errors: &mut self.errors,
            };
            match names.get(t) {
                Some(NameRef::State(i)) => {
                    per_var = true;
                    if let Some(first) = defined[*i] {
                        self.errors.push(SemaError::PrimedTwice {
                            name: t.clone(),
                            mode: m.name.name.clone(),
                            span: st.target.span,
                            first,
                        });
                        continue;
                    }
                    defined[*i] = Some(st.target.span);
                    let Some(v) = ctx.eval(&st.value) else {
                        if t == "x" && n > 1 {
                            shadowed_vector(&mut self.errors[before..], state);
                        }
                        continue;
                    };
                    let Some(form) = self.rhs_form(v, (n, k, q), st, 1) else {
                        continue;
                    };
                    a.set_row(*i, &form.0.row(0));
                    b.set_row(*i, &form.1.row(0));
                    e.set_row(*i, &form.3.row(0));
                    f[*i] = form.2[0];
                }
                Some(NameRef::Input(_)) | Some(NameRef::Disturbance(_)) => {
                    self.errors.push(SemaError::PrimedInput {
                        name: t.clone(),
                        span: st.target.span,
                    })
                }
                None if t == "w" && q > 0 => self.errors.push(SemaError::PrimedInput {
                    name: t.clone(),
                    span: st.target.span,
                }),
                None if t == "x" => {
                    if let Some(first) = vector_form {
                        self.errors.push(SemaError::PrimedTwice {
                            name: t.clone(),
                            mode: m.name.name.clone(),
                            span: st.target.span,
                            first,
                        });
                        continue;
                    }
                    vector_form = Some(st.target.span);
                    let Some(v) = ctx.eval(&st.value) else {
                        continue;
                    };
                    let Some(form) = self.rhs_form(v, (n, k, q), st, n) else {
                        continue;
                    };
                    a = form.0;
                    b = form.1;
                    f = form.2;
                    e = form.3;
                }
                None if t == "u" => self.errors.push(SemaError::PrimedInput {
                    name: t.clone(),
                    span: st.target.span,
                }),
                Some(NameRef::Const(_) | NameRef::Failed | NameRef::Other(_)) | None => {
                    self.not_a_state_variable(t, names, state, st.target.span)
                }
            }
        }
        Dynamics {
            a,
            b,
            e,
            f,
            defined,
            vector_form,
            per_var,
        }
    }

    /// The value index of `when s == v`, reporting a name that is not the discrete input or
    /// a value it does not have.
    fn when(&mut self, w: &ast::When, switch: Option<&HSwitch>) -> Option<usize> {
        let Some(sw) = switch.filter(|sw| sw.name == w.input.name) else {
            let help = match switch {
                Some(sw) => format!("the discrete input of this system is `{}`", sw.name),
                None => "declare a discrete input first: `input s in { on, off };`".to_string(),
            };
            self.errors.push(SemaError::UnknownName {
                what: "discrete input",
                name: w.input.name.clone(),
                span: w.input.span,
                help,
            });
            return None;
        };
        let found = sw.values.iter().position(|v| *v == w.value.name);
        if found.is_none() {
            let cands: Vec<&str> = sw.values.iter().map(|v| v.as_str()).collect();
            let help = did_you_mean(
                &w.value.name,
                &cands,
                &format!("`{}` takes the values {}", sw.name, sw.values.join(", ")),
            );
            self.errors.push(SemaError::UnknownName {
                what: "value",
                name: w.value.name.clone(),
                span: w.value.span,
                help,
            });
        }
        found
    }

    /// Reports a mode whose equations mix `x' = …` and `dx/dt = …`.
    fn time_form(&mut self, m: &ast::ModeDecl) {
        let Some(first) = m.stmts.first() else { return };
        if let Some(other) = m.stmts.iter().find(|st| st.derivative != first.derivative) {
            self.errors.push(SemaError::MixedTime {
                mode: m.name.name.clone(),
                span: other.target.span,
                first: first.target.span,
            });
        }
    }

    /// Reports a primed target `t` that is not a state variable (a constant, a region, a
    /// mode, or no name at all).
    fn not_a_state_variable(
        &mut self,
        t: &str,
        names: &BTreeMap<String, NameRef>,
        state: &[String],
        span: Span,
    ) {
        let kind = match names.get(t) {
            Some(NameRef::Const(_) | NameRef::Failed) => Some("constant"),
            Some(NameRef::Other(k)) => Some(*k),
            _ => None,
        };
        let cands: Vec<&str> = state.iter().map(|s| s.as_str()).collect();
        let help = match kind {
            Some(kind) => format!(
                "`{t}` is a {kind}; only state variables ({}) or the vector `x` can be primed",
                state.join(", ")
            ),
            None => did_you_mean(
                t,
                &cands,
                &format!("the state variables are {}", state.join(", ")),
            ),
        };
        self.errors.push(SemaError::UnknownName {
            what: "state variable",
            name: t.to_string(),
            span,
            help,
        });
    }

    /// Reports the state variables without an equation, in a mode with no vector equation
    /// `x' = …`.
    fn missing_dynamics(
        &mut self,
        m: &ast::ModeDecl,
        state: &[String],
        defined: &[Option<Span>],
        per_var: bool,
    ) {
        let missing: Vec<String> = state
            .iter()
            .zip(defined)
            .filter(|(_, d)| d.is_none())
            .map(|(s, _)| format!("`{s}'`"))
            .collect();
        if !missing.is_empty() {
            let help = if per_var {
                let eqs: Vec<String> = state
                    .iter()
                    .zip(defined)
                    .filter(|(_, d)| d.is_none())
                    .map(|(s, _)| format!("`{s}' = …;`"))
                    .collect();
                format!("add {}", eqs.join(" and "))
            } else {
                "write `x' = A x + B u + f;` or one equation per state variable".to_string()
            };
            self.errors.push(SemaError::MissingDynamics {
                mode: m.name.name.clone(),
                names: missing.join(", "),
                span: m.name.span,
                help,
            });
        }
    }

    /// Converts a right-hand side to `(A rows, B rows, f, E rows)` with `rows` rows.
    fn rhs_form(
        &mut self,
        v: Val,
        (n, k, q): (usize, usize, usize),
        st: &ast::DynStmt,
        rows: usize,
    ) -> Option<RhsForm> {
        let (cx, cu, c, cw) = match v {
            Val::Num(x) => (
                DMatrix::zeros(1, n),
                DMatrix::zeros(1, k),
                DVector::from_element(1, x),
                DMatrix::zeros(1, q),
            ),
            Val::Mat(m) if m.ncols() == 1 => {
                let r = m.nrows();
                (
                    DMatrix::zeros(r, n),
                    DMatrix::zeros(r, k),
                    m.column(0).into_owned(),
                    DMatrix::zeros(r, q),
                )
            }
            Val::Mat(m) => {
                self.errors.push(SemaError::NotScalar {
                    found: format!("a {}×{} matrix", m.nrows(), m.ncols()),
                    span: st.value.span,
                    help: "a matrix must multiply `x` or `u`: `[a b; c d] x`".into(),
                });
                return None;
            }
            Val::Aff(f) => (f.cx, f.cu, f.c, f.cw),
        };
        if c.len() != rows {
            let help = if rows == 1 {
                format!(
                    "`{}'` is one component: its right-hand side must be a scalar",
                    st.target.name
                )
            } else {
                format!("the system has {rows} state variables: `x' = A x + B u + f` needs A {rows}×{rows}, B {rows}×{k} and f with {rows} rows")
            };
            self.errors.push(SemaError::DynamicsShape {
                target: st.target.name.clone(),
                found: c.len(),
                expected: rows,
                span: st.value.span,
                help,
            });
            return None;
        }
        Some((cx, cu, c, cw))
    }
}

/// The shape errors of an equation `x' = …` of a system with a state variable named `x` (and
/// more than one): there `x` is that variable, not the state vector, which is what a matrix
/// times `x` meant. Their help says so.
fn shadowed_vector(errors: &mut [SemaError], state: &[String]) {
    for e in errors {
        if let SemaError::MatrixShape { help, .. } | SemaError::ShapeMismatch { help, .. } = e {
            *help = format!(
                "the state variable `x` hides the state vector here: `x` is one of {}; rename it \
                 (`x1`) to write `x' = A x + B u`, or write one equation per variable",
                state.join(", ")
            );
        }
    }
}
