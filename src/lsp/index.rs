//! The names of one parsed file: every place a system, region, mode, variable, constant,
//! spec, pattern, pattern parameter or standard-library module is declared or used, with what
//! it resolves to. Go to definition, find references and hovers read it.
//!
//! It walks the AST the front end built ([`crate::syntax::parse_file`]), with sema's scoping
//! rules: a system's names (its variables, constants, regions and modes) over the file's
//! global constants; in a spec, the regions of its system, and in a pattern's body its
//! parameters; a pattern call names a pattern of the file, else one of the standard library
//! modules the file `use`s. It ignores declaration order (sema reports a use before the
//! declaration; the editor still shows what the name means).

use crate::diagnostics::Span;
use crate::syntax::ast::{self, Item, LtlArg, LtlExpr, LtlExprKind, SetExpr, SysItem};
use std::collections::{BTreeMap, BTreeSet};

/// What a name means.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sym {
    /// A system.
    System(String),
    /// A region of a system (system, region).
    Region(String, String),
    /// A mode of a system.
    Mode(String, String),
    /// A state, input or disturbance variable of a system.
    Var(String, String),
    /// A constant: of a system (`Some`) or of the file (`None`).
    Const(Option<String>, String),
    /// A spec.
    Spec(String),
    /// A pattern declared in the file.
    Pattern(String),
    /// A pattern of a standard-library module (module, pattern).
    StdPattern(String, String),
    /// A parameter of a pattern of the file (pattern, parameter).
    Param(String, String),
    /// A standard-library module (`use std::reach;`).
    Module(String),
}

/// One declaration or use of a name.
#[derive(Debug, Clone, PartialEq)]
pub struct Occurrence {
    /// Where the name is written.
    pub span: Span,
    /// What it means.
    pub sym: Sym,
    /// True at its declaration.
    pub is_def: bool,
}

/// The occurrences of a file, by position.
#[derive(Debug, Clone, Default)]
pub struct Index {
    /// Every occurrence, sorted by start.
    pub occurrences: Vec<Occurrence>,
    /// The standard-library modules the file brings into scope.
    pub modules: BTreeSet<String>,
}

/// The names of one system.
#[derive(Default)]
struct Scope {
    regions: BTreeSet<String>,
    modes: BTreeSet<String>,
    vars: BTreeSet<String>,
    consts: BTreeSet<String>,
}

impl Index {
    /// The index of a parsed file (`src` is its text, for the spans of LTL propositions).
    pub fn new(file: &ast::File, src: &str) -> Index {
        let mut b = Builder {
            src,
            out: Vec::new(),
            globals: BTreeSet::new(),
            patterns: BTreeSet::new(),
            modules: BTreeSet::new(),
            scopes: BTreeMap::new(),
        };
        b.declare(file);
        b.walk(file);
        let mut occurrences = b.out;
        occurrences.sort_by_key(|o| (o.span.start, o.span.end));
        Index {
            occurrences,
            modules: b.modules,
        }
    }

    /// The occurrence under byte `offset` (one that ends at it counts, so that a cursor just
    /// after a name finds it).
    pub fn at(&self, offset: usize) -> Option<&Occurrence> {
        self.occurrences
            .iter()
            .find(|o| o.span.start <= offset && offset < o.span.end)
            .or_else(|| self.occurrences.iter().find(|o| o.span.end == offset))
    }

    /// The declaration of `sym` in this file.
    pub fn definition(&self, sym: &Sym) -> Option<&Occurrence> {
        self.occurrences.iter().find(|o| o.is_def && &o.sym == sym)
    }

    /// Every occurrence of `sym`, in order.
    pub fn references<'a>(&'a self, sym: &'a Sym) -> impl Iterator<Item = &'a Occurrence> + 'a {
        self.occurrences.iter().filter(move |o| &o.sym == sym)
    }
}

/// The standard-library module that defines pattern `name`, among `modules`.
pub fn std_module_of(name: &str, modules: &BTreeSet<String>) -> Option<String> {
    modules
        .iter()
        .find(|m| crate::sema::stdlib::patterns(m).is_some_and(|p| p.contains_key(name)))
        .cloned()
}

struct Builder<'a> {
    src: &'a str,
    out: Vec<Occurrence>,
    globals: BTreeSet<String>,
    patterns: BTreeSet<String>,
    modules: BTreeSet<String>,
    scopes: BTreeMap<String, Scope>,
}

impl Builder<'_> {
    fn push(&mut self, span: Span, sym: Sym, is_def: bool) {
        self.out.push(Occurrence { span, sym, is_def });
    }

    /// The names every item can see, whatever the order.
    fn declare(&mut self, file: &ast::File) {
        for item in &file.items {
            match item {
                Item::Const(c) => {
                    self.globals.insert(c.name.name.clone());
                }
                Item::Pattern(p) => {
                    self.patterns.insert(p.name.name.clone());
                }
                Item::Use(u) => {
                    let path: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
                    match path.as_slice() {
                        ["std"] => self
                            .modules
                            .extend(crate::sema::stdlib::MODULES.iter().map(|m| m.0.to_string())),
                        ["std", m, ..] => {
                            self.modules.insert(m.to_string());
                        }
                        _ => {}
                    }
                }
                Item::System(s) => {
                    let mut sc = Scope::default();
                    for it in &s.items {
                        match it {
                            SysItem::State(v) | SysItem::Input(v) | SysItem::Disturbance(v) => {
                                sc.vars.extend(v.vars.iter().map(|d| d.name.name.clone()))
                            }
                            SysItem::Switch(w) => {
                                sc.vars.insert(w.name.name.clone());
                            }
                            SysItem::Const(c) | SysItem::Sample(c) => {
                                sc.consts.insert(c.name.name.clone());
                            }
                            SysItem::Region(r) => {
                                sc.regions.insert(r.name.name.clone());
                            }
                            SysItem::Mode(m) => {
                                sc.modes.insert(m.name.name.clone());
                            }
                        }
                    }
                    self.scopes.insert(s.name.name.clone(), sc);
                }
                Item::Spec(_) | Item::Abstraction(_) | Item::Controller(_) => {}
            }
        }
    }

    fn walk(&mut self, file: &ast::File) {
        for item in &file.items {
            match item {
                Item::Use(u) => {
                    if let [std, m, rest @ ..] = u.path.as_slice() {
                        let _ = std;
                        self.push(m.span, Sym::Module(m.name.clone()), false);
                        if let Some(p) = rest.first() {
                            self.push(
                                p.span,
                                Sym::StdPattern(m.name.clone(), p.name.clone()),
                                false,
                            );
                        }
                    }
                }
                Item::Const(c) => {
                    self.push(c.name.span, Sym::Const(None, c.name.name.clone()), true);
                    self.expr(None, &c.value);
                }
                Item::Pattern(p) => {
                    self.push(p.name.span, Sym::Pattern(p.name.name.clone()), true);
                    for q in &p.params {
                        let sym = Sym::Param(p.name.name.clone(), q.name.clone());
                        self.push(q.span, sym, true);
                    }
                    let params: Vec<&str> = p.params.iter().map(|q| q.name.as_str()).collect();
                    self.ltl(None, Some((&p.name.name, &params)), &p.body);
                }
                Item::System(s) => self.system(s),
                Item::Spec(s) => {
                    self.push(s.name.span, Sym::Spec(s.name.name.clone()), true);
                    self.system_ref(&s.system);
                    let sys = Some(s.system.name.as_str());
                    match &s.body {
                        ast::SpecBodyAst::Ltl(f) => self.ltl(sys, None, f),
                        ast::SpecBodyAst::Runs(runs, _) => {
                            for r in runs.iter().flatten() {
                                self.region_ref(sys, r);
                            }
                        }
                    }
                }
                Item::Abstraction(b) | Item::Controller(b) => {
                    self.system_ref(&b.system);
                    let sys = Some(b.system.name.as_str());
                    for st in &b.settings {
                        for arg in &st.args {
                            match arg {
                                ast::SettingArg::Expr(e) => self.expr(sys, e),
                                ast::SettingArg::Call(_, kv, _) => {
                                    for (_, e) in kv {
                                        self.expr(sys, e);
                                    }
                                }
                                ast::SettingArg::Num(..) | ast::SettingArg::Word(_) => {}
                            }
                        }
                    }
                }
            }
        }
    }

    fn system_ref(&mut self, name: &ast::Ident) {
        if self.scopes.contains_key(&name.name) {
            self.push(name.span, Sym::System(name.name.clone()), false);
        }
    }

    fn region_ref(&mut self, sys: Option<&str>, name: &ast::Ident) {
        let Some(sys) = sys else { return };
        if self
            .scopes
            .get(sys)
            .is_some_and(|s| s.regions.contains(&name.name))
        {
            self.push(
                name.span,
                Sym::Region(sys.to_string(), name.name.clone()),
                false,
            );
        }
    }

    fn system(&mut self, s: &ast::SystemDecl) {
        let name = s.name.name.clone();
        self.push(s.name.span, Sym::System(name.clone()), true);
        let sys = Some(name.as_str());
        for it in &s.items {
            match it {
                SysItem::State(v) | SysItem::Input(v) | SysItem::Disturbance(v) => {
                    for d in &v.vars {
                        self.push(
                            d.name.span,
                            Sym::Var(name.clone(), d.name.name.clone()),
                            true,
                        );
                        if let Some(b) = &d.bounds {
                            self.expr(sys, &b.lo);
                            self.expr(sys, &b.hi);
                        }
                    }
                    if let Some(w) = &v.where_clause {
                        self.constraints(sys, w);
                    }
                }
                SysItem::Switch(w) => {
                    let sym = Sym::Var(name.clone(), w.name.name.clone());
                    self.push(w.name.span, sym, true);
                }
                SysItem::Const(c) | SysItem::Sample(c) => {
                    let sym = Sym::Const(Some(name.clone()), c.name.name.clone());
                    self.push(c.name.span, sym, true);
                    self.expr(sys, &c.value);
                }
                SysItem::Region(r) => {
                    let sym = Sym::Region(name.clone(), r.name.name.clone());
                    self.push(r.name.span, sym, true);
                    self.set(sys, &r.set);
                }
                SysItem::Mode(m) => {
                    self.push(
                        m.name.span,
                        Sym::Mode(name.clone(), m.name.name.clone()),
                        true,
                    );
                    if let Some(d) = &m.domain {
                        self.set(sys, d);
                    }
                    if let Some(w) = &m.when {
                        self.name_ref(sys, &w.input.name, w.input.span);
                    }
                    for st in &m.stmts {
                        self.name_ref(sys, &st.target.name, st.target.span);
                        self.expr(sys, &st.value);
                    }
                }
            }
        }
    }

    fn set(&mut self, sys: Option<&str>, set: &SetExpr) {
        for atom in &set.atoms {
            match atom {
                ast::SetAtom::Name(n) => self.region_ref(sys, n),
                ast::SetAtom::Constraints(c) => self.constraints(sys, c),
            }
        }
    }

    fn constraints(&mut self, sys: Option<&str>, c: &ast::ConstraintSet) {
        for k in &c.constraints {
            self.expr(sys, &k.first);
            for (_, _, e) in &k.rest {
                self.expr(sys, e);
            }
        }
    }

    /// A name in arithmetic: a variable or constant of the system, else a global constant.
    fn name_ref(&mut self, sys: Option<&str>, name: &str, span: Span) {
        let scope = sys.and_then(|s| self.scopes.get(s).map(|sc| (s, sc)));
        let sym = match scope {
            Some((s, sc)) if sc.vars.contains(name) => Sym::Var(s.to_string(), name.to_string()),
            Some((s, sc)) if sc.consts.contains(name) => {
                Sym::Const(Some(s.to_string()), name.to_string())
            }
            _ if self.globals.contains(name) => Sym::Const(None, name.to_string()),
            _ => return,
        };
        self.push(span, sym, false);
    }

    fn expr(&mut self, sys: Option<&str>, e: &ast::Expr) {
        for (_, t) in &e.terms {
            for (_, f) in &t.factors {
                self.atom(sys, &f.base);
                for (_, a) in &f.exps {
                    self.atom(sys, a);
                }
            }
        }
    }

    fn atom(&mut self, sys: Option<&str>, a: &ast::Atom) {
        match &a.kind {
            ast::AtomKind::Num(_) => {}
            ast::AtomKind::Name(n) => self.name_ref(sys, n, a.span),
            ast::AtomKind::Call(_, args) => {
                for e in args {
                    self.expr(sys, e);
                }
            }
            ast::AtomKind::Matrix(rows) => {
                for e in rows.iter().flatten() {
                    self.expr(sys, e);
                }
            }
            ast::AtomKind::Paren(e) => self.expr(sys, e),
        }
    }

    fn bound(&mut self, pat: Option<(&str, &[&str])>, b: &ast::Bound) {
        if let (ast::Bound::Name(n), Some((p, params))) = (b, pat) {
            if params.contains(&n.name.as_str()) {
                self.push(n.span, Sym::Param(p.to_string(), n.name.clone()), false);
            }
        }
    }

    /// A formula of a spec of `sys`, or of the body of pattern `pat` (name, parameters).
    fn ltl(&mut self, sys: Option<&str>, pat: Option<(&str, &[&str])>, f: &LtlExpr) {
        match &f.kind {
            LtlExprKind::True | LtlExprKind::False => {}
            LtlExprKind::Prop(name) => {
                // The span of a proposition is the name (trimmed, in case the parser keeps
                // surrounding space).
                let text = self.src.get(f.span.start..f.span.end).unwrap_or("");
                let lead = text.len() - text.trim_start().len();
                let span = Span::new(f.span.start + lead, f.span.start + lead + name.len());
                match pat {
                    Some((p, params)) if params.contains(&name.as_str()) => {
                        self.push(span, Sym::Param(p.to_string(), name.clone()), false)
                    }
                    _ => {
                        let id = ast::Ident {
                            name: name.clone(),
                            span,
                        };
                        self.region_ref(sys, &id);
                    }
                }
            }
            LtlExprKind::Unary(_, a) => self.ltl(sys, pat, a),
            LtlExprKind::Binary(_, a, b) => {
                self.ltl(sys, pat, a);
                self.ltl(sys, pat, b);
            }
            LtlExprKind::NextN(n, a) => {
                self.bound(pat, n);
                self.ltl(sys, pat, a);
            }
            LtlExprKind::FinRange(lo, hi, a) | LtlExprKind::GlobRange(lo, hi, a) => {
                self.bound(pat, lo);
                self.bound(pat, hi);
                self.ltl(sys, pat, a);
            }
            LtlExprKind::Call(name, args) => {
                if self.patterns.contains(&name.name) {
                    self.push(name.span, Sym::Pattern(name.name.clone()), false);
                } else if let Some(m) = std_module_of(&name.name, &self.modules) {
                    self.push(name.span, Sym::StdPattern(m, name.name.clone()), false);
                }
                for a in args {
                    if let LtlArg::Formula(g) = a {
                        self.ltl(sys, pat, g);
                    }
                }
            }
        }
    }
}
