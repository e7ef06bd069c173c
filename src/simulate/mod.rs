//! The closed loop on a concrete state (`pwac simulate`): from `x(0)`, at every step the
//! winning cell of least rank containing `x`, the Chebyshev centre of its entry's first
//! allowed input polytope, one step of the model's dynamics. The result is a [`Trace`]: the
//! steps (x, mode, cell, q, rank, u, w) and how the run ended, which the caller prints.
//!
//! The controller is a [`Replay`]: the JSON `compile` writes, read back against the model
//! (a controller built in memory goes through the same JSON). [`open_loop`] runs the
//! dynamics alone with u at the centre of U.
//!
//! A run does what the controller promises when it ends in [`End::succeeded`]: `game`, the
//! DFA accepted; `paper`, every step landed in `Post_q` until K_M was empty or the steps ran
//! out; open loop, the run stayed in X. A disturbed model draws `w` at every step from the
//! [`DisturbanceSampler`] of the options and adds `E w`.

mod cell_index;
pub mod monitor;
mod replay;
pub mod stale;

pub use monitor::{Monitor, Visits, Watch};
pub use replay::{FromControllerError, Replay, ReplayCell, ReplayEntry, REPLAY_TOL};

use crate::model::{Semantics, Spec, SpecBody, System};
use crate::polytope::Polytope;
use crate::synthesis::closed_loop::{in_x, DisturbanceSampler, POINT_TOL};
use nalgebra::DVector;

/// A point as the traces and diagnostics print it: `(x1, x2)` with 4 decimals (`-0` as `0`).
pub fn fmt_point(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{:.4}", x + 0.0)).collect();
    format!("({})", parts.join(", "))
}

/// A failure of a run: the start, or a step the controller promised and the model broke.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
pub enum SimError {
    /// x(0) lies outside X.
    #[error("x(0) = {x} is outside the working region X of `{system}`")]
    #[diagnostic(
        code(pwac::simulate::outside_x),
        help("start inside the `state` box and constraints of the system")
    )]
    OutsideX {
        /// The point.
        x: String,
        /// The system.
        system: String,
    },
    /// U has no interior point, so the open loop has no input to apply.
    #[error("U of `{system}` has no interior point")]
    #[diagnostic(
        code(pwac::simulate::no_input),
        help("give the inputs a full-dimensional set `U`")
    )]
    NoInput {
        /// The system.
        system: String,
    },
    /// A state of the open loop lies in no mode's domain.
    #[error("x({t}) = {x} is in no mode's domain")]
    #[diagnostic(
        code(pwac::simulate::no_mode),
        help("the modes' domains must cover X; the run stops where they do not")
    )]
    NoMode {
        /// The step.
        t: usize,
        /// The state.
        x: String,
    },
    /// x(0) lies in no winning cell.
    #[error("x(0) = {x} is in no winning cell of `{spec}` ({cells})")]
    #[diagnostic(
        code(pwac::simulate::losing_start),
        help(
            "start in a winning cell (the controller's SVG shows them), raise `--order`, refine \
             the inputs, or run the dynamics alone with `--open-loop`"
        )
    )]
    LosingStart {
        /// The point.
        x: String,
        /// The spec.
        spec: String,
        /// Where it lies instead: the controller's cells that contain it, which lose from
        /// it, or none of them.
        cells: String,
    },
    /// The controller's entry of a cell offers no input with an interior point.
    #[error("the entry of cell {cell} has no usable input")]
    #[diagnostic(
        code(pwac::simulate::no_usable_input),
        help("a controller entry must list full-dimensional input sets; rewrite it with `pwac compile`")
    )]
    NoUsableInput {
        /// The cell.
        cell: usize,
    },
    /// The controlled run left X.
    #[error("x({t}) = {x} left X")]
    #[diagnostic(
        code(pwac::simulate::left_x),
        help("the controller promised to stay in X: the controller and the model do not match")
    )]
    LeftX {
        /// The step.
        t: usize,
        /// The state.
        x: String,
    },
    /// The controlled run left the regions K_M promised.
    #[error("x({t}) = {x} is not in Post_q of cell {cell}")]
    #[diagnostic(
        code(pwac::simulate::not_in_post),
        help("K_M promised a successor in Post_q: the controller and the model do not match")
    )]
    NotInPost {
        /// The step.
        t: usize,
        /// The state.
        x: String,
        /// The cell it left.
        cell: usize,
    },
    /// The game controller led to a state that is not winning.
    #[error("x({t}) = {x} is in no winning cell (a bug: the controller promised one)")]
    #[diagnostic(
        code(pwac::simulate::no_winning_cell),
        help("the game controller keeps its states winning; please report this with the file")
    )]
    NoWinningCell {
        /// The step.
        t: usize,
        /// The state.
        x: String,
    },
}

/// How a run is made.
#[derive(Debug, Clone, Default)]
pub struct SimOptions {
    /// Steps at most.
    pub steps: usize,
    /// The draws of `w` for a disturbed model (`None`: no disturbance, no `w` column).
    pub disturbance: Option<DisturbanceSampler>,
}

/// Where the controller stood at a step: its cell, DFA state and the entry's rank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct At {
    /// The cell (its position in the abstraction).
    pub cell: usize,
    /// The automaton state.
    pub q: usize,
    /// The entry's rank.
    pub rank: usize,
}

/// One step of a trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The time.
    pub t: usize,
    /// The state x(t).
    pub x: Vec<f64>,
    /// The mode applied at `x(t)` (`None` where the controller stopped: no cell holds it).
    pub mode: Option<usize>,
    /// The controller's cell and entry (`None` for the open loop and where it stopped).
    pub at: Option<At>,
    /// The input applied (`None` at the last step).
    pub u: Option<Vec<f64>>,
    /// The disturbance drawn (`None` at the last step and for undisturbed models).
    pub w: Option<Vec<f64>>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// `game`: the DFA accepts at `x(t)` (its entry has rank 0).
    Accepted {
        /// The step.
        t: usize,
    },
    /// `game`: the steps ran out before acceptance.
    NotAccepted {
        /// The rank left at the last step.
        rank: usize,
    },
    /// A spec beyond co-safe: every step kept the run in the game's winning region until the
    /// steps ran out (what the spec asks of the run is in the trace's [`Watch`]).
    Ran {
        /// The steps.
        steps: usize,
    },
    /// `paper`: every step landed in `Post_q` and the steps ran out.
    InPost,
    /// `paper`: every step landed in `Post_q`, and K_M is empty at `x(t)`, so the one-step
    /// controller stops.
    Stopped {
        /// The step where K_M is empty.
        t: usize,
    },
    /// Open loop: every step stayed in X.
    StayedInX,
    /// Open loop: `x(t)` left X.
    LeftX {
        /// The step.
        t: usize,
        /// The state outside X.
        x: Vec<f64>,
    },
    /// The run broke a promise of the controller, or met a state it cannot go on from.
    Failed(SimError),
}

impl End {
    /// Did the run do what the controller promises (or, open loop, stay in X)?
    pub fn succeeded(&self) -> bool {
        matches!(
            self,
            End::Accepted { .. }
                | End::Ran { .. }
                | End::InPost
                | End::Stopped { .. }
                | End::StayedInX
        )
    }
}

/// A run: its steps and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The steps, from `t = 0`.
    pub steps: Vec<Step>,
    /// How the run ended.
    pub end: End,
    /// Open loop: the input applied at every step (the centre of U; empty without inputs).
    pub input: Option<Vec<f64>>,
    /// A spec beyond co-safe: what the run did of its safety, co-safe, recurrent and
    /// persistence parts, read on the concrete states ([`monitor`]).
    pub watch: Option<Watch>,
}

impl Trace {
    /// The states visited, in order (for the picture).
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.steps.iter().map(|s| s.x.clone()).collect()
    }
}

/// Checks that `x(0)` lies in X.
pub fn check_start(sys: &System, x0: &[f64]) -> Result<(), SimError> {
    if in_x(sys, x0) {
        Ok(())
    } else {
        Err(SimError::OutsideX {
            x: fmt_point(x0),
            system: sys.name.clone(),
        })
    }
}

/// Runs the controller `r` of `spec` from `x0`. The errors are those of the start (outside
/// X, in no winning cell); a run that starts ends in its trace's [`End`]. A spec beyond
/// co-safe runs all the steps, its [`Watch`] in the trace.
pub fn closed_loop(
    sys: &System,
    spec: &Spec,
    r: &Replay,
    x0: &[f64],
    opts: &SimOptions,
) -> Result<Trace, SimError> {
    let frag = match &spec.body {
        SpecBody::Ltl(f) => crate::ltl::fragment::fragment(f).ok().flatten(),
        SpecBody::Runs(_) => None,
    };
    let props = crate::synthesis::spec_propositions(sys, &spec.body);
    let mut monitor = frag.as_ref().and_then(|f| Monitor::new(f, &props));
    let mut trace = drive(sys, spec, r, x0, opts, frag.is_some(), &mut monitor)?;
    if frag.is_some() {
        trace.watch = monitor.map(Monitor::finish);
    }
    Ok(trace)
}

/// [`closed_loop`]; a spec beyond co-safe runs `forever` (all the steps), `monitor` reading
/// every state, where a co-safe one stops when the DFA accepts.
fn drive(
    sys: &System,
    spec: &Spec,
    r: &Replay,
    x0: &[f64],
    opts: &SimOptions,
    forever: bool,
    monitor: &mut Option<Monitor>,
) -> Result<Trace, SimError> {
    check_start(sys, x0)?;
    let Some(mut at) = r.locate(x0, None) else {
        return Err(losing_start(r, x0));
    };
    // Post_q regions of a cell, for `paper`: straight from the runs' consecutive regions.
    let q_aut = match (&spec.body, r.semantics) {
        (SpecBody::Runs(runs), Semantics::Paper) => {
            crate::synthesis::paper::RegionAutomaton::from_runs(sys, runs, &spec.name).ok()
        }
        _ => None,
    };
    let mut sampler = opts.disturbance.clone();
    let mut steps = Vec::new();
    let done = |steps: Vec<Step>, end: End| {
        Ok(Trace {
            steps,
            end,
            input: None,
            watch: None,
        })
    };
    let mut x = x0.to_vec();
    for t in 0..=opts.steps {
        let (cell, q, e) = at;
        // The mode of the entry's value of the discrete input, or the cell's one mode.
        let applied = e.mode.unwrap_or(r.cells[cell].mode);
        let mode = Some(applied);
        let here = Some(At {
            cell,
            q,
            rank: e.rank,
        });
        let last = |x: &[f64]| Step {
            t,
            x: x.to_vec(),
            mode,
            at: here,
            u: None,
            w: None,
        };
        if let Some(m) = monitor.as_mut() {
            m.read(sys, &x);
        }
        if r.semantics == Semantics::Game && e.rank == 0 && !forever {
            steps.push(last(&x));
            return done(steps, End::Accepted { t });
        }
        if t == opts.steps {
            steps.push(last(&x));
            break;
        }
        let Some(u) = e.u.clone().or_else(|| e.inputs.first().and_then(centre)) else {
            return done(steps, End::Failed(SimError::NoUsableInput { cell }));
        };
        let w = sampler.as_mut().map(|s| s.draw()).unwrap_or_default();
        steps.push(Step {
            u: Some(u.clone()),
            w: (!w.is_empty()).then(|| w.clone()),
            ..last(&x)
        });
        let next = step(sys, applied, &x, &u, &w);
        if !in_x(sys, &next) {
            let e = SimError::LeftX {
                t: t + 1,
                x: fmt_point(&next),
            };
            return done(steps, End::Failed(e));
        }
        if let Some(qa) = &q_aut {
            if !in_post(sys, qa, &r.cells[cell].labels, &next) {
                let e = SimError::NotInPost {
                    t: t + 1,
                    x: fmt_point(&next),
                    cell,
                };
                return done(steps, End::Failed(e));
            }
        }
        x = next;
        match r.locate(&x, Some(q)) {
            Some(a) => at = a,
            None => match r.semantics {
                Semantics::Paper => {
                    steps.push(Step {
                        t: t + 1,
                        x,
                        mode: None,
                        at: None,
                        u: None,
                        w: None,
                    });
                    return done(steps, End::Stopped { t: t + 1 });
                }
                Semantics::Game => {
                    let e = SimError::NoWinningCell {
                        t: t + 1,
                        x: fmt_point(&x),
                    };
                    return done(steps, End::Failed(e));
                }
            },
        }
    }
    let end = match r.semantics {
        Semantics::Paper => End::InPost,
        Semantics::Game if forever => End::Ran { steps: opts.steps },
        Semantics::Game => End::NotAccepted { rank: at.2.rank },
    };
    done(steps, end)
}

/// The error of a start the controller does not win from, naming the cells it lies in.
fn losing_start(r: &Replay, x0: &[f64]) -> SimError {
    let list: Vec<String> = r
        .cells
        .iter()
        .filter(|c| c.poly.contains_point(x0, REPLAY_TOL))
        .map(|c| format!("`{}`", c.name))
        .collect();
    SimError::LosingStart {
        x: fmt_point(x0),
        spec: r.spec.clone(),
        cells: if list.is_empty() {
            "it lies in none of the cells the controller acts on".to_string()
        } else {
            format!("it lies in cell(s) {}, which lose from it", list.join(", "))
        },
    }
}

/// For `paper`: `next` lies in the Post_q regions of a cell with these region labels.
fn in_post(
    sys: &System,
    qa: &crate::synthesis::paper::RegionAutomaton,
    labels: &[String],
    next: &[f64],
) -> bool {
    let labels: Vec<usize> = labels
        .iter()
        .filter_map(|l| sys.regions.iter().position(|g| g.name == *l))
        .collect();
    in_named(sys, &qa.post_regions(&labels), next)
}

/// Runs the dynamics alone from `x0`, u at the centre of U (no controller, no guarantee).
pub fn open_loop(sys: &System, x0: &[f64], opts: &SimOptions) -> Result<Trace, SimError> {
    check_start(sys, x0)?;
    let u = if sys.input_vars.is_empty() {
        Vec::new()
    } else {
        centre(&sys.u).ok_or_else(|| SimError::NoInput {
            system: sys.name.clone(),
        })?
    };
    let mut sampler = opts.disturbance.clone();
    let mut steps = Vec::new();
    let n = opts.steps;
    let done = |steps: Vec<Step>, end: End, u: &[f64]| {
        Ok(Trace {
            steps,
            end,
            input: Some(u.to_vec()),
            watch: None,
        })
    };
    let mut x = x0.to_vec();
    for t in 0..=n {
        let Some(mode) = mode_at(sys, &x) else {
            let e = SimError::NoMode {
                t,
                x: fmt_point(&x),
            };
            return done(steps, End::Failed(e), &u);
        };
        let w = if t < n {
            sampler.as_mut().map(|s| s.draw()).unwrap_or_default()
        } else {
            Vec::new()
        };
        steps.push(Step {
            t,
            x: x.clone(),
            mode: Some(mode),
            at: None,
            u: (t < n).then(|| u.clone()),
            w: (t < n && !w.is_empty()).then(|| w.clone()),
        });
        if t == n {
            break;
        }
        let next = step(sys, mode, &x, &u, &w);
        if !in_x(sys, &next) {
            return done(steps, End::LeftX { t: t + 1, x: next }, &u);
        }
        x = next;
    }
    done(steps, End::StayedInX, &u)
}

/// One step of mode `mode`: `A x + B u + E w + f` (`w` empty: no disturbance).
fn step(sys: &System, mode: usize, x: &[f64], u: &[f64], w: &[f64]) -> Vec<f64> {
    let map = &sys.modes[mode].map;
    let mut next = &map.a * DVector::from_column_slice(x) + &map.f;
    if map.b.ncols() > 0 && u.len() == map.b.ncols() {
        next += &map.b * DVector::from_column_slice(u);
    }
    if let Some(e) = sys.e(mode) {
        if w.len() == e.ncols() {
            next += e * DVector::from_column_slice(w);
        }
    }
    next.iter().copied().collect()
}

/// The mode whose domain contains `x` (the first, for points on a shared face).
fn mode_at(sys: &System, x: &[f64]) -> Option<usize> {
    sys.modes
        .iter()
        .position(|m| m.domain.contains_point(x, POINT_TOL))
}

/// The Chebyshev centre of a polytope (the empty vector for systems without inputs).
fn centre(p: &Polytope) -> Option<Vec<f64>> {
    crate::synthesis::closed_loop::centre(p).ok().flatten()
}

/// Does `x` lie in one of the regions `post` (indices into the system's regions)?
fn in_named(sys: &System, post: &[usize], x: &[f64]) -> bool {
    post.iter().any(|&r| {
        sys.regions[r]
            .pieces
            .iter()
            .any(|p| p.contains_point(x, POINT_TOL))
    })
}
