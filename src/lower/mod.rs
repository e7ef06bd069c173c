//! Lowering of the checked program ([`crate::sema::Hir`]) to the core [`crate::model`], with
//! the geometric checks, and the front end's entry points: [`compile_str`] and
//! [`compile_file`] run parse → sema → lower, each phase collecting all its errors before
//! the pipeline stops; [`render_diagnostics`] renders them as plain text.
//!
//! Each mode's domain is its region's rows as written followed by X's rows (`Mode::domain`);
//! a region keeps its pieces and rows as written (they may be unbounded).

pub mod dump;
mod geometry;
pub mod sample;

use crate::diagnostics::{render_plain, Span};
use crate::model::{Continuous, Disturbance, Mode, Program, Region, Sample, Spec, Switch, System};
use crate::polytope::{AffineMap, HalfSpace, Polytope};
use crate::sema::{HSystem, Hir, Row};
use miette::Diagnostic;
use nalgebra::DMatrix;
use std::path::Path;

pub use dump::dump;

/// A list of diagnostics of any phase.
pub type Diagnostics = Vec<Box<dyn Diagnostic + Send + Sync>>;

/// Errors of lowering (`pwac::lower::…`), mostly geometric.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Diagnostic)]
pub enum LowerError {
    /// The file cannot be read.
    #[error("cannot read `{path}`: {reason}")]
    #[diagnostic(
        code(pwac::lower::unreadable_file),
        help("check the path and its permissions")
    )]
    Unreadable {
        /// The path.
        path: String,
        /// The OS error.
        reason: String,
    },
    /// A file that is not UTF-8 text.
    #[error("`{path}` is not UTF-8 text: byte {byte} on line {line} (`{context}`)")]
    #[diagnostic(
        code(pwac::lower::not_utf8),
        help(
            "`.pwa` files are UTF-8; save it as UTF-8 (most editors: \"save with encoding\"), or \
             convert it with `iconv -f latin1 -t utf-8`; non-ASCII text is allowed in comments only"
        )
    )]
    NotUtf8 {
        /// The path.
        path: String,
        /// The line of the first invalid byte (1-based).
        line: usize,
        /// That byte, as `0xE9`.
        byte: String,
        /// The line, with the invalid bytes replaced.
        context: String,
    },
    /// A system without modes.
    #[error("system `{name}` has no modes")]
    #[diagnostic(
        code(pwac::lower::no_modes),
        help("add `mode NAME on REGION {{ x1' = …; }}` covering the state set")
    )]
    NoModes {
        /// The system.
        name: String,
        /// Its name.
        #[label("no `mode`")]
        span: Span,
    },
    /// X has no interior.
    #[error("the state set X is empty or flat")]
    #[diagnostic(
        code(pwac::lower::empty_state_space),
        help("the bounds and `where` constraints of the state contradict each other, or leave no volume")
    )]
    EmptyStateSpace {
        /// The `state` declaration.
        #[label("no volume")]
        span: Span,
    },
    /// X is unbounded.
    #[error("the state set X is unbounded")]
    #[diagnostic(
        code(pwac::lower::unbounded_state_space),
        help("bound every state variable: `x1 in [lo, hi]`, or add `where` constraints that close the set")
    )]
    UnboundedStateSpace {
        /// The `state` declaration.
        #[label("unbounded")]
        span: Span,
    },
    /// X's axes differ in range by more than the tolerances can serve
    /// (`polytope::MAX_AXIS_RATIO`).
    #[error("the ranges of the state variables differ by too many orders of magnitude")]
    #[diagnostic(code(pwac::lower::axis_ranges))]
    AxisRanges {
        /// The `state` declaration.
        #[label("{wide} reaches {big:e}, {narrow} is only {width:e} wide")]
        span: Span,
        /// The variable with the largest coordinate.
        wide: String,
        /// Its largest absolute coordinate.
        big: f64,
        /// The variable with the narrowest range.
        narrow: String,
        /// Its width.
        width: f64,
        /// What to do.
        #[help]
        help: String,
    },
    /// U is empty.
    #[error("the input set U is empty")]
    #[diagnostic(
        code(pwac::lower::empty_input_set),
        help("the bounds and `where` constraints of the inputs contradict each other")
    )]
    EmptyInputSet {
        /// The `input` declaration.
        #[label("no admissible input")]
        span: Span,
    },
    /// U is unbounded.
    #[error("the input set U is unbounded")]
    #[diagnostic(
        code(pwac::lower::unbounded_input_set),
        help("bound every input: `u1 in [lo, hi]`, or add `where` constraints that close the set")
    )]
    UnboundedInputSet {
        /// The `input` declaration.
        #[label("unbounded")]
        span: Span,
    },
    /// W is unbounded.
    #[error("the disturbance set W is unbounded")]
    #[diagnostic(
        code(pwac::lower::unbounded_disturbance_set),
        help(
            "bound every disturbance variable: `w1 in [lo, hi]`, or add `where` constraints that \
             close the set; a controller cannot hold against an unbounded disturbance"
        )
    )]
    UnboundedDisturbanceSet {
        /// The `disturbance` declaration.
        #[label("unbounded")]
        span: Span,
    },
    /// W is empty or has no volume.
    #[error("the disturbance set W is empty or has no volume")]
    #[diagnostic(
        code(pwac::lower::flat_disturbance_set),
        help(
            "W must be full-dimensional in its own coordinates: check the bounds and `where` \
             constraints; a disturbance variable that is fixed is not a disturbance (write its \
             value into `f`), and one that is always zero can be removed"
        )
    )]
    FlatDisturbanceSet {
        /// The `disturbance` declaration.
        #[label("no volume")]
        span: Span,
    },
    /// A region (piece) without volume.
    #[error("region `{name}` is empty")]
    #[diagnostic(
        code(pwac::lower::empty_region),
        help(
            "its constraints contradict each other or leave no volume; check the signs and bounds, \
             and the commas: `{{ x1 >= 3 x2 >= 0 }}` is the one chain `x1 >= 3 x2 >= 0`, not two \
             constraints"
        )
    )]
    EmptyRegion {
        /// The region.
        name: String,
        /// The piece.
        #[label("no volume")]
        span: Span,
    },
    /// A region (piece) that does not meet X in volume.
    #[error("region `{name}` lies outside the state set X")]
    #[diagnostic(
        code(pwac::lower::region_outside),
        help("regions are intersected with X, and this one meets X in no volume; check its bounds against the `state` declaration")
    )]
    RegionOutside {
        /// The region.
        name: String,
        /// The piece.
        #[label("outside X")]
        span: Span,
        /// The `state` declaration.
        #[label("X")]
        x_span: Span,
    },
    /// A mode whose domain meets X in no volume.
    #[error("the domain of mode `{name}` meets X in no volume")]
    #[diagnostic(
        code(pwac::lower::empty_mode_domain),
        help("a mode must apply somewhere in X: fix its domain or remove the mode")
    )]
    EmptyModeDomain {
        /// The mode.
        name: String,
        /// Its domain.
        #[label("empty within X")]
        span: Span,
    },
    /// Two mode domains overlapping in volume.
    #[error("the domains of modes `{first}` and `{second}` overlap")]
    #[diagnostic(code(pwac::lower::mode_overlap))]
    ModeOverlap {
        /// The earlier mode.
        first: String,
        /// The later mode.
        second: String,
        /// The later mode's domain.
        #[label("`{second}`")]
        span: Span,
        /// The earlier mode's domain.
        #[label("`{first}`")]
        other: Span,
        /// Where.
        #[help]
        help: String,
    },
    /// Part of X where no mode applies.
    #[error("part of the state set X is covered by no mode")]
    #[diagnostic(code(pwac::lower::uncovered))]
    Uncovered {
        /// The `state` declaration.
        #[label("X")]
        span: Span,
        /// Where.
        #[help]
        help: String,
    },
    /// A polytope operation failed.
    #[error("geometry failed: {reason}")]
    #[diagnostic(
        code(pwac::lower::geometry),
        help("this is a numerical problem; rescale the model if it persists")
    )]
    Geometry {
        /// The engine's message.
        reason: String,
        /// What was being checked.
        #[label("while checking this")]
        span: Span,
    },
}

/// Everything that went wrong, with the source the spans point into.
#[derive(Debug)]
pub struct CompileError {
    /// The source text (empty when the file could not be read).
    pub source: String,
    /// The diagnostics, in phase order.
    pub diagnostics: Diagnostics,
}

impl CompileError {
    /// Renders every diagnostic against the source (plain text, fixed width).
    pub fn render(&self, name: &str) -> String {
        render_diagnostics(&self.diagnostics, name, &self.source)
    }
}

/// Renders diagnostics as plain text (no colour, width [`crate::diagnostics::REPORT_WIDTH`]),
/// one after the other.
pub fn render_diagnostics(diags: &Diagnostics, name: &str, source: &str) -> String {
    let mut out = String::new();
    for d in diags {
        out.push_str(&render_plain(d.as_ref(), name, source));
    }
    out
}

fn boxed<E: Diagnostic + Send + Sync + 'static>(errs: Vec<E>) -> Diagnostics {
    errs.into_iter()
        .map(|e| Box::new(e) as Box<dyn Diagnostic + Send + Sync>)
        .collect()
}

/// The whole front end on a source text: parse, analyse, lower. The diagnostics carry byte
/// spans into `src` only; `name` (the file name) is accepted so that callers pass it along to
/// [`render_diagnostics`], and is not otherwise used.
pub fn compile_str(name: &str, src: &str) -> Result<Program, Diagnostics> {
    let _ = name;
    let stages = stages(src);
    match stages.program {
        Some(p) => Ok(p),
        None => Err(stages.diagnostics),
    }
}

/// What each phase of the front end produced on one source text: the output of every phase
/// that succeeded, and the diagnostics of the first that failed. An editor (`pwac lsp`) keeps
/// the AST and the HIR for navigation and hovers even when a later phase fails.
#[derive(Debug, Default)]
pub struct Stages {
    /// The AST, when the text parses.
    pub ast: Option<crate::syntax::ast::File>,
    /// The HIR, when sema accepts the AST.
    pub hir: Option<Hir>,
    /// The program, when lowering succeeds too.
    pub program: Option<Program>,
    /// The diagnostics of the phase that failed (empty when `program` is `Some`).
    pub diagnostics: Diagnostics,
}

/// The front end of [`compile_str`], phase by phase (the one implementation both use).
pub fn stages(src: &str) -> Stages {
    let mut out = Stages::default();
    let ast = match crate::syntax::parse_file(src) {
        Ok(a) => out.ast.insert(a),
        Err(e) => {
            out.diagnostics = boxed(e);
            return out;
        }
    };
    let hir = match crate::sema::analyze(ast) {
        Ok(h) => out.hir.insert(h),
        Err(e) => {
            out.diagnostics = boxed(e);
            return out;
        }
    };
    match lower(hir) {
        Ok(p) => out.program = Some(p),
        Err(e) => out.diagnostics = boxed(e),
    }
    out
}

/// [`compile_str`] on a file; returns the program and the source text.
pub fn compile_file(path: &Path) -> Result<(Program, String), CompileError> {
    let bytes = match std::fs::read(path) {
        Ok(s) => s,
        Err(e) => {
            return Err(CompileError {
                source: String::new(),
                diagnostics: boxed(vec![LowerError::Unreadable {
                    path: path.display().to_string(),
                    reason: e.to_string(),
                }]),
            })
        }
    };
    let source = match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => {
            // Show the valid text before the first bad byte so that the error points at it.
            let at = e.utf8_error().valid_up_to();
            let bytes = e.into_bytes();
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let line = bytes[..at].iter().filter(|b| **b == b'\n').count() + 1;
            return Err(CompileError {
                source: String::new(),
                diagnostics: boxed(vec![LowerError::NotUtf8 {
                    path: path.display().to_string(),
                    line,
                    byte: format!("0x{:02X}", bytes[at]),
                    context: text
                        .lines()
                        .nth(line - 1)
                        .unwrap_or("")
                        .chars()
                        .take(60)
                        .collect(),
                }]),
            });
        }
    };
    // A UTF-8 byte-order mark (written by some Windows editors) is not part of the text.
    let source = match source.strip_prefix('\u{FEFF}') {
        Some(rest) => rest.to_string(),
        None => source,
    };
    let name = path.display().to_string();
    match compile_str(&name, &source) {
        Ok(p) => Ok((p, source)),
        Err(diagnostics) => Err(CompileError {
            source,
            diagnostics,
        }),
    }
}

fn rows_polytope(dim: usize, rows: &[&Row], span: Span) -> Result<Polytope, LowerError> {
    let r: Vec<HalfSpace> = rows.iter().map(|r| r.half.clone()).collect();
    Polytope::from_rows(dim, &r).map_err(|e| LowerError::Geometry {
        reason: e.to_string(),
        span,
    })
}

/// Lowers a checked program to the core model, running the geometric checks.
pub fn lower(hir: &Hir) -> Result<Program, Vec<LowerError>> {
    let mut errors = Vec::new();
    let mut systems = Vec::new();
    for s in &hir.systems {
        match lower_system(s) {
            Ok(sys) => systems.push(sys),
            Err(mut e) => errors.append(&mut e),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let specs = hir
        .specs
        .iter()
        .map(|s| Spec {
            name: s.name.clone(),
            system: s.system.clone(),
            body: s.body.clone(),
            span: s.span,
        })
        .collect();
    Ok(Program { systems, specs })
}

fn lower_system(s: &HSystem) -> Result<System, Vec<LowerError>> {
    let n = s.state_vars.len();
    let m = s.input_vars.len();
    let mut errors = Vec::new();
    let x_rows: Vec<&Row> = s.x_rows.iter().collect();
    let x = rows_polytope(n, &x_rows, s.x_span);
    let u = if m == 0 {
        Ok(Polytope::universe(0))
    } else {
        let u_rows: Vec<&Row> = s.u_rows.iter().collect();
        rows_polytope(m, &u_rows, s.u_span)
    };
    let mut regions = Vec::new();
    for r in &s.regions {
        let mut pieces = Vec::new();
        for p in &r.pieces {
            let rows: Vec<&Row> = p.rows.iter().collect();
            match rows_polytope(n, &rows, p.span) {
                Ok(poly) => pieces.push(poly),
                Err(e) => errors.push(e),
            }
        }
        regions.push(Region {
            name: r.name.clone(),
            pieces,
        });
    }
    if s.modes.is_empty() {
        errors.push(LowerError::NoModes {
            name: s.name.clone(),
            span: s.span,
        });
    }
    let mut modes = Vec::new();
    let mut e_of = Vec::new();
    for md in &s.modes {
        let rows: Vec<&Row> = md.domain.rows.iter().chain(s.x_rows.iter()).collect();
        let (map, e, continuous) = mode_map(md, s.sample.as_ref());
        match rows_polytope(n, &rows, md.domain.span) {
            Ok(domain) => modes.push(Mode {
                name: md.name.clone(),
                domain,
                map,
                when: md.when,
                continuous,
            }),
            Err(e) => errors.push(e),
        }
        e_of.push(e);
    }
    let (x, u) = match (x, u) {
        (Ok(x), Ok(u)) => (x, u),
        (x, u) => {
            errors.extend(x.err());
            errors.extend(u.err());
            return Err(errors);
        }
    };
    if !errors.is_empty() {
        return Err(errors);
    }
    let scale = geometry::check(s, &x, &u, &regions, &modes, &mut errors);
    let disturbance = disturbance(s, e_of, scale, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(System {
        name: s.name.clone(),
        state_vars: s.state_vars.clone(),
        input_vars: s.input_vars.clone(),
        x,
        u,
        regions,
        modes,
        abstraction: s.abstraction.clone(),
        controller: s.controller.clone(),
        disturbance,
        switch: s.switch.as_ref().map(|sw| Switch {
            name: sw.name.clone(),
            values: sw.values.clone(),
        }),
        sample: s.sample.as_ref().map(|h| Sample {
            name: h.name.clone(),
            tau: h.tau,
        }),
    })
}

/// A mode's discrete-time map and `E`: as written for `x' = …`, by zero-order hold over the
/// sampling period for `dx/dt = …` (with the continuous form kept for the outputs).
fn mode_map(
    md: &crate::sema::HMode,
    sample: Option<&crate::sema::HSample>,
) -> (AffineMap, DMatrix<f64>, Option<Continuous>) {
    let written = AffineMap {
        a: md.a.clone(),
        b: md.b.clone(),
        f: md.f.clone(),
    };
    // Sema reports a continuous mode without a period, so `sample` is there when needed.
    let (true, Some(h)) = (md.continuous, sample) else {
        return (written, md.e.clone(), None);
    };
    let c = Continuous {
        a: md.a.clone(),
        b: md.b.clone(),
        f: md.f.clone(),
        e: md.e.clone(),
    };
    let (a, b, f, e) = sample::zero_order_hold(&c, h.tau);
    (AffineMap { a, b, f }, e, Some(c))
}

/// The disturbance of a system: W checked bounded and full-dimensional; `None` without a
/// declaration, or when `E` is zero in every mode (the disturbance changes nothing, and the
/// model stays exactly the undisturbed one; the front end warns about it). W's volume is
/// judged at the system's `scale`, as the abstraction judges it (at its own box's when X
/// itself failed its checks and the system has no scale).
fn disturbance(
    s: &HSystem,
    e: Vec<DMatrix<f64>>,
    scale: Option<f64>,
    errors: &mut Vec<LowerError>,
) -> Option<Disturbance> {
    let q = s.dist_vars.len();
    if q == 0 {
        return None;
    }
    let rows: Vec<&Row> = s.w_rows.iter().collect();
    let w = match rows_polytope(q, &rows, s.w_span) {
        Ok(w) => w,
        Err(e) => {
            errors.push(e);
            return None;
        }
    };
    let (unbounded, flat) = (
        LowerError::UnboundedDisturbanceSet { span: s.w_span },
        LowerError::FlatDisturbanceSet { span: s.w_span },
    );
    if let Err(e) = geometry::solid(&w, s.w_span, scale, unbounded, flat) {
        errors.push(e);
        return None;
    }
    if e.iter().all(|e| e.iter().all(|v| *v == 0.0)) {
        return None;
    }
    Some(Disturbance {
        vars: s.dist_vars.clone(),
        w,
        e,
    })
}
