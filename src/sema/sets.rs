//! Constraint sets and set expressions as rows `a·v <= b`: the `{ … }` of regions, mode
//! domains and `where` clauses, and the names of regions used as sets.
//!
//! A chained comparison `e0 op1 e1 op2 e2` yields one row per comparison, left to right
//! (`-3 <= x1 <= -1` gives `-x1 <= 3`, then `x1 <= -1`). Strict inequalities, equalities,
//! chains that change direction, constant constraints and non-finite coefficients are
//! rejected here, each with its own diagnostic.

use super::eval::{Ctx, NameRef, Space};
use super::{did_you_mean, Analyzer, HRegion, Piece, Row, SemaError, Vars};
use crate::diagnostics::Span;
use crate::polytope::HalfSpace;
use crate::syntax::ast::{self, Cmp, SetAtom};
use std::collections::BTreeMap;

impl Analyzer {
    /// The rows of a constraint set over the variables of `over`, one per comparison.
    pub(super) fn constraint_rows(
        &mut self,
        set: &ast::ConstraintSet,
        names: &BTreeMap<String, NameRef>,
        all: Vars,
        over: Space,
        what: &'static str,
    ) -> Vec<Row> {
        let over_input = over == Space::Input;
        let mut rows = Vec::new();
        for c in &set.constraints {
            let mut ctx = Ctx {
                names,
                state: all.state,
                input: all.input,
                dist: all.dist,
                allow_state: over == Space::State,
                allow_input: over_input,
                allow_dist: over == Space::Disturbance,
                allow_vectors: false,
                what,
                errors: &mut self.errors,
            };
            let mut forms = vec![(ctx.scalar_form(&c.first, over), c.first.span)];
            for (_, _, e) in &c.rest {
                forms.push((ctx.scalar_form(e, over), e.span));
            }
            // Operators: strictness, equality, direction.
            let mut dir: Option<(bool, Span)> = None;
            for (op, sp, _) in &c.rest {
                match op {
                    Cmp::Lt => self.errors.push(SemaError::StrictInequality {
                        op: "<",
                        fix: "<=",
                        span: *sp,
                    }),
                    Cmp::Gt => self.errors.push(SemaError::StrictInequality {
                        op: ">",
                        fix: ">=",
                        span: *sp,
                    }),
                    Cmp::Eq => self
                        .errors
                        .push(SemaError::EqualityConstraint { span: *sp }),
                    _ => {}
                }
                let le = matches!(op, Cmp::Le | Cmp::Lt);
                if matches!(op, Cmp::Eq) {
                    continue;
                }
                match dir {
                    None => dir = Some((le, *sp)),
                    Some((d, first)) if d != le => {
                        self.errors.push(SemaError::MixedChain {
                            span: first,
                            other: *sp,
                        });
                        dir = Some((le, *sp));
                    }
                    _ => {}
                }
            }
            for (k, (op, _, _)) in c.rest.iter().enumerate() {
                let ((Some(l), ls), (Some(r), rs)) = (&forms[k], &forms[k + 1]) else {
                    continue;
                };
                let le = matches!(op, Cmp::Le | Cmp::Lt | Cmp::Eq);
                let (coeffs, rhs): (Vec<f64>, f64) = if le {
                    (
                        l.0.iter().zip(&r.0).map(|(a, b)| a - b).collect(),
                        r.1 - l.1,
                    )
                } else {
                    (
                        r.0.iter().zip(&l.0).map(|(a, b)| a - b).collect(),
                        l.1 - r.1,
                    )
                };
                let span = ls.join(*rs);
                if coeffs.iter().all(|v| *v == 0.0) {
                    let holds = rhs >= 0.0;
                    self.errors.push(SemaError::ConstantConstraint {
                        span,
                        note: if holds {
                            "always true".into()
                        } else {
                            "never true".into()
                        },
                        help: format!(
                            "a constraint must mention {}; remove it{}",
                            match over {
                                Space::State => "a state variable",
                                Space::Input => "an input variable",
                                Space::Disturbance => "a disturbance variable",
                            },
                            if holds {
                                ""
                            } else {
                                " (it makes the set empty)"
                            }
                        ),
                    });
                    continue;
                }
                if !rhs.is_finite() || coeffs.iter().any(|v| !v.is_finite()) {
                    self.errors.push(SemaError::NonFinite {
                        what: "a coefficient",
                        span,
                    });
                    continue;
                }
                rows.push(Row {
                    half: HalfSpace::new(coeffs, rhs),
                    span,
                });
            }
        }
        rows
    }

    /// The convex pieces of a set expression: its `{ … }` sets and the pieces of the regions
    /// it names (each piece spanned by the name that brought it in).
    pub(super) fn set_pieces(
        &mut self,
        set: &ast::SetExpr,
        names: &BTreeMap<String, NameRef>,
        regions: &[HRegion],
        all: Vars,
        what: &'static str,
    ) -> Vec<Piece> {
        let mut pieces = Vec::new();
        for atom in &set.atoms {
            match atom {
                SetAtom::Constraints(cs) => {
                    let rows = self.constraint_rows(cs, names, all, Space::State, what);
                    pieces.push(Piece {
                        rows,
                        span: cs.span,
                    });
                }
                SetAtom::Name(id) => {
                    if let Some(r) = regions.iter().find(|r| r.name == id.name) {
                        for p in &r.pieces {
                            pieces.push(Piece {
                                rows: p.rows.clone(),
                                span: id.span,
                            });
                        }
                        continue;
                    }
                    match names.get(&id.name) {
                        Some(n) => {
                            self.errors.push(SemaError::ExpectedRegion {
                                name: id.name.clone(),
                                kind: n.kind(),
                                span: id.span,
                            });
                        }
                        None => {
                            let cands: Vec<&str> =
                                regions.iter().map(|r| r.name.as_str()).collect();
                            self.errors.push(SemaError::UnknownName {
                                what: "region",
                                name: id.name.clone(),
                                span: id.span,
                                help: did_you_mean(
                                    &id.name,
                                    &cands,
                                    "declare it with `region NAME = { … };` before this use",
                                ),
                            });
                        }
                    }
                }
            }
        }
        pieces
    }
}
