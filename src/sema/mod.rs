//! Semantic analysis: name resolution and every check that needs no LP.
//!
//! [`analyze`] walks the AST once per system: it declares names (one namespace per system,
//! on top of the file's global constants, patterns, systems and specs), evaluates constant
//! arithmetic, turns constraints into rows `a·x <= b` in the order written, builds the
//! matrices of the dynamics, expands the LTL patterns of the specs and checks that their
//! propositions are regions. It collects every error it finds before returning.
//!
//! This file is the entry: the HIR it returns ([`Hir`] and its parts), the global names
//! (constants, patterns, systems, specs) and the order of the walk ([`analyze`]). One
//! `Analyzer` carries the errors and the names through the walk; its methods live in the
//! room of what they check:
//!
//! | file | checks |
//! |---|---|
//! | `stdlib.rs` | `use std::…` (and the embedded standard library) |
//! | `system.rs` | a `system { … }` block: variables, X, U, W, the order of its items |
//! | `sets.rs` | constraint sets and region names as rows and pieces |
//! | `dynamics.rs` | a mode's domain and its matrices `A`, `B`, `f`, `E` |
//! | `settings.rs` | the `abstraction` and `controller` blocks |
//! | `spec.rs` | the specs and their propositions |
//! | `eval.rs` | constant arithmetic and affine forms (used by all of the above) |
//! | `expand.rs` | LTL patterns and bounded operators |
//! | `lint.rs` | the warnings |
//!
//! Decisions recorded here (docs/language.md repeats them for users):
//! * a chained comparison `e0 op1 e1 op2 e2` yields one row per comparison, left to right
//!   (`-3 <= x1 <= -1` gives `-x1 <= 3`, then `x1 <= -1`);
//! * a box `x in [lo, hi]` yields the rows `x <= hi`, `-x <= -lo` (as `Polytope::from_box`),
//!   variable by variable, followed by the `where` rows;
//! * a mode's domain must be convex (a single piece); a union is rejected, not split;
//! * names must be declared before they are used, except state and input variables, which
//!   are visible in the whole system.

mod dynamics;
mod elements;
pub mod error;
pub mod eval;
pub mod expand;
pub mod lint;
mod sets;
mod settings;
mod spec;
pub mod stdlib;
mod system;

pub use error::SemaError;
pub use expand::{parse_ltl, FormulaError};

use crate::diagnostics::{suggest, Span};
use crate::model::{AbstractionSettings, ControllerSettings, SpecBody};
use crate::polytope::HalfSpace;
use crate::syntax::ast::{self, Ident, Item};
use eval::{Ctx, NameRef, Val};
use expand::PatternDef;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

/// "did you mean `…`?" when a candidate is close to `name`, else `fallback`.
fn did_you_mean(name: &str, cands: &[&str], fallback: &str) -> String {
    match suggest(name, cands) {
        Some(s) => format!("did you mean `{s}`?"),
        None => fallback.to_string(),
    }
}

/// Names that LTL reserves as operators.
const RESERVED: [&str; 9] = ["X", "F", "G", "U", "R", "W", "M", "true", "false"];

/// One row `a · v <= b` as written, with the span of the comparison it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The half-space (over the state, or over the input for U).
    pub half: HalfSpace,
    /// The comparison it came from.
    pub span: Span,
}

/// A convex piece: rows in the order written.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Its rows.
    pub rows: Vec<Row>,
    /// Where it was written (the `{ … }`, or the name that brought it in).
    pub span: Span,
}

/// A checked region.
#[derive(Debug, Clone, PartialEq)]
pub struct HRegion {
    /// Its name.
    pub name: String,
    /// The name's span.
    pub span: Span,
    /// Its convex pieces.
    pub pieces: Vec<Piece>,
}

/// A checked mode.
#[derive(Debug, Clone, PartialEq)]
pub struct HMode {
    /// Its name.
    pub name: String,
    /// The name's span.
    pub span: Span,
    /// Its domain (not yet intersected with X).
    pub domain: Piece,
    /// `A`, `n × n`.
    pub a: DMatrix<f64>,
    /// `B`, `n × m`.
    pub b: DMatrix<f64>,
    /// `f`, `n`.
    pub f: DVector<f64>,
    /// `E`, `n × q` (zero without a disturbance term).
    pub e: DMatrix<f64>,
    /// The value (index into the system's discrete input) the mode is chosen by (`when`).
    pub when: Option<usize>,
    /// `dx/dt = …`: `A`, `B`, `f`, `E` are of the derivative (sampled when lowered).
    pub continuous: bool,
}

/// A discrete input chosen by the controller (`input s in { on, off };`).
#[derive(Debug, Clone, PartialEq)]
pub struct HSwitch {
    /// Its name.
    pub name: String,
    /// Its values, in the order written.
    pub values: Vec<String>,
}

/// The sampling period of the continuous-time modes (`sample tau = 0.5;`).
#[derive(Debug, Clone, PartialEq)]
pub struct HSample {
    /// Its name (also a constant of the system).
    pub name: String,
    /// The period, positive and finite.
    pub tau: f64,
}

/// A checked system (the HIR): everything numeric, nothing geometric checked yet.
#[derive(Debug, Clone, PartialEq)]
pub struct HSystem {
    /// Its name.
    pub name: String,
    /// The name's span.
    pub span: Span,
    /// State variables.
    pub state_vars: Vec<String>,
    /// Input variables.
    pub input_vars: Vec<String>,
    /// Rows of X.
    pub x_rows: Vec<Row>,
    /// The `state` declaration.
    pub x_span: Span,
    /// Rows of U (over the inputs).
    pub u_rows: Vec<Row>,
    /// The `input` declaration (the system's name if there is none).
    pub u_span: Span,
    /// Disturbance variables (empty without a `disturbance` declaration).
    pub dist_vars: Vec<String>,
    /// Rows of W (over the disturbance).
    pub w_rows: Vec<Row>,
    /// The `disturbance` declaration (the system's name if there is none).
    pub w_span: Span,
    /// Regions in order.
    pub regions: Vec<HRegion>,
    /// Modes in order.
    pub modes: Vec<HMode>,
    /// The discrete input, if declared.
    pub switch: Option<HSwitch>,
    /// The sampling period, if declared.
    pub sample: Option<HSample>,
    /// Abstraction settings.
    pub abstraction: AbstractionSettings,
    /// Controller settings.
    pub controller: ControllerSettings,
}

/// A checked spec.
#[derive(Debug, Clone)]
pub struct HSpec {
    /// Its name.
    pub name: String,
    /// Its system.
    pub system: String,
    /// Its body (patterns expanded).
    pub body: SpecBody,
    /// The declaration.
    pub span: Span,
}

/// The output of semantic analysis.
#[derive(Debug, Clone)]
pub struct Hir {
    /// Systems in order.
    pub systems: Vec<HSystem>,
    /// Specs in order.
    pub specs: Vec<HSpec>,
}

/// The variables of one system, by kind.
#[derive(Clone, Copy)]
struct Vars<'a> {
    state: &'a [String],
    input: &'a [String],
    dist: &'a [String],
}

/// Kinds of global names.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Global {
    Const,
    Pattern,
    System,
    Spec,
}

impl Global {
    fn word(self) -> &'static str {
        match self {
            Global::Const => "constant",
            Global::Pattern => "pattern",
            Global::System => "system",
            Global::Spec => "spec",
        }
    }
}

/// The state of one analysis: the errors found so far and the names in scope.
struct Analyzer {
    errors: Vec<SemaError>,
    globals: BTreeMap<String, (Global, Span)>,
    global_vals: BTreeMap<String, NameRef>,
    patterns: BTreeMap<String, PatternDef>,
    /// Per system (even one with errors), the kind of each of its names, so that specs are
    /// checked against it.
    sys_names: BTreeMap<String, BTreeMap<String, &'static str>>,
}

/// Runs semantic analysis on a parsed file.
pub fn analyze(file: &ast::File) -> Result<Hir, Vec<SemaError>> {
    let mut a = Analyzer {
        errors: Vec::new(),
        globals: BTreeMap::new(),
        global_vals: BTreeMap::new(),
        patterns: BTreeMap::new(),
        sys_names: BTreeMap::new(),
    };
    if file.items.is_empty() {
        // Nothing to check or build: say so rather than succeed silently.
        a.errors.push(SemaError::EmptyFile {
            span: Span::new(0, 0),
        });
    }
    let hir = a.run(file);
    if a.errors.is_empty() {
        Ok(hir)
    } else {
        Err(a.errors)
    }
}

impl Analyzer {
    fn reserved(&mut self, id: &Ident) -> bool {
        if RESERVED.contains(&id.name.as_str()) {
            self.errors.push(SemaError::ReservedName {
                name: id.name.clone(),
                span: id.span,
            });
            true
        } else {
            false
        }
    }

    fn declare_global(&mut self, id: &Ident, kind: Global) -> bool {
        if self.reserved(id) {
            return false;
        }
        if let Some((_, first)) = self.globals.get(&id.name) {
            self.errors.push(SemaError::Duplicate {
                name: id.name.clone(),
                span: id.span,
                first: *first,
            });
            return false;
        }
        self.globals.insert(id.name.clone(), (kind, id.span));
        true
    }

    fn run(&mut self, file: &ast::File) -> Hir {
        // Uses first, so that imported patterns are visible everywhere.
        for item in &file.items {
            if let Item::Use(u) = item {
                self.use_decl(u);
            }
        }
        for item in &file.items {
            match item {
                Item::Pattern(p) if self.declare_global(&p.name, Global::Pattern) => {
                    let mut seen: BTreeMap<&str, Span> = BTreeMap::new();
                    for q in &p.params {
                        if let Some(first) = seen.get(q.name.as_str()) {
                            self.errors.push(SemaError::Duplicate {
                                name: q.name.clone(),
                                span: q.span,
                                first: *first,
                            });
                        }
                        seen.insert(&q.name, q.span);
                    }
                    self.patterns.insert(
                        p.name.name.clone(),
                        PatternDef {
                            params: p.params.iter().map(|i| i.name.clone()).collect(),
                            body: p.body.clone(),
                        },
                    );
                }
                Item::System(s) => {
                    self.declare_global(&s.name, Global::System);
                }
                Item::Spec(s) => {
                    self.declare_global(&s.name, Global::Spec);
                }
                _ => {}
            }
        }
        // Constants in order (a constant sees the ones before it).
        for item in &file.items {
            if let Item::Const(c) = item {
                let v = self.eval_const(&c.value, &self.global_vals.clone());
                if self.declare_global(&c.name, Global::Const) {
                    let r = v.map_or(NameRef::Failed, NameRef::Const);
                    self.global_vals.insert(c.name.name.clone(), r);
                }
            }
        }
        let mut systems = Vec::new();
        for item in &file.items {
            if let Item::System(s) = item {
                if let Some(h) = self.system(s) {
                    systems.push(h);
                }
            }
        }
        self.settings_blocks(file, &mut systems);
        // Specs.
        let mut specs = Vec::new();
        for item in &file.items {
            if let Item::Spec(s) = item {
                if let Some(h) = self.spec(s, &systems) {
                    specs.push(h);
                }
            }
        }
        Hir { systems, specs }
    }

    /// `Some(Some(i))`: system `i`; `Some(None)`: a system that failed analysis; `None`:
    /// not a system (reported).
    fn find_system(&mut self, id: &Ident, systems: &[HSystem]) -> Option<Option<usize>> {
        match self.globals.get(&id.name) {
            Some((Global::System, _)) => Some(systems.iter().position(|s| s.name == id.name)),
            other => {
                let cands: Vec<&str> = self
                    .globals
                    .iter()
                    .filter(|(_, (k, _))| *k == Global::System)
                    .map(|(n, _)| n.as_str())
                    .collect();
                let help = match other {
                    Some((k, _)) => format!("`{}` is a {}; name a system", id.name, k.word()),
                    None => did_you_mean(&id.name, &cands, "declare it with `system NAME { … }`"),
                };
                self.errors.push(SemaError::UnknownSystem {
                    name: id.name.clone(),
                    span: id.span,
                    help,
                });
                None
            }
        }
    }

    fn eval_const(&mut self, e: &ast::Expr, names: &BTreeMap<String, NameRef>) -> Option<Val> {
        let mut ctx = Ctx::constant(names, "a constant", &mut self.errors);
        ctx.eval(e)
    }

    fn declare_local(&mut self, id: &Ident, decls: &mut BTreeMap<String, Span>) -> bool {
        if self.reserved(id) {
            return false;
        }
        if let Some(first) = decls.get(&id.name) {
            self.errors.push(SemaError::Duplicate {
                name: id.name.clone(),
                span: id.span,
                first: *first,
            });
            return false;
        }
        decls.insert(id.name.clone(), id.span);
        true
    }
}
