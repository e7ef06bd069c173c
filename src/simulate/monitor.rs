//! The watch on a run of a spec beyond co-safe (docs/semantics.md, "Specs that hold
//! forever"): independent of the controller, it reads the regions at every *concrete* state
//! of the run and reports what the spec asks of it within the steps simulated: the first step
//! that breaks the safety part (its bad-prefix DFA, the good-prefix DFA of its negation, run
//! on the concrete letters), the step the co-safe part is met, every visit of each recurrent
//! proposition with the longest gap between visits, and the step from which the persistence
//! part held to the end.
//!
//! A region holds at `x` when `x` lies inside it by more than [`MONITOR_TOL`]: a point on a
//! region's face reads as outside (the cover is proposition-preserving up to faces).

use crate::ltl::fragment::{holds, Fragment};
use crate::ltl::{Automaton, Letter, Ltl, LtlKind, UnOp};
use crate::model::System;

/// How far inside a region a point must lie to read it (in the region's row scale).
pub const MONITOR_TOL: f64 = 1e-9;

/// The visits of one recurrent proposition.
#[derive(Debug, Clone, PartialEq)]
pub struct Visits {
    /// The proposition as written.
    pub what: String,
    /// Steps at which it held.
    pub count: usize,
    /// The longest run of steps without it: from `t = 0` to the first visit, between two
    /// visits, and from the last visit to the end.
    pub longest_gap: usize,
}

/// What the watch saw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Watch {
    /// The spec has a safety part.
    pub has_safety: bool,
    /// The first step whose prefix is a bad prefix of the safety part.
    pub violation: Option<usize>,
    /// The spec has a co-safe part.
    pub has_cosafe: bool,
    /// The step at which the co-safe part was met (its DFA accepts).
    pub met: Option<usize>,
    /// Per recurrent proposition, its visits.
    pub visits: Vec<Visits>,
    /// The spec has a persistence part.
    pub has_persistence: bool,
    /// The persistence part held from this step to the end (`None`: it failed at the last
    /// step, or, for `p U G q`, `p` broke before `q` held for good).
    pub settled: Option<usize>,
}

/// The watch of one run, fed one concrete state at a time.
#[derive(Debug, Clone)]
pub struct Monitor {
    props: Vec<String>,
    bad: Option<(Automaton, usize)>,
    cosafe: Option<(Automaton, usize)>,
    recurrent: Vec<Ltl>,
    last_visit: Vec<Option<usize>>,
    persistence: Option<crate::ltl::fragment::Persistence>,
    /// `p` held at every step so far (for `p U G q`).
    before_so_far: bool,
    /// The step from which `q` held (and, for `p U G q`, `p` held before), if it still holds.
    since: Option<usize>,
    t: usize,
    watch: Watch,
}

fn not(f: &Ltl) -> Ltl {
    Ltl {
        span: f.span,
        op_span: f.op_span,
        kind: LtlKind::Unary(UnOp::Not, Box::new(f.clone())),
    }
}

impl Monitor {
    /// The watch of a spec's parts over the proposition list `props` (`None` when a part's
    /// DFA cannot be built: the same construction compiled the spec, so it never fails).
    pub fn new(frag: &Fragment, props: &[String]) -> Option<Monitor> {
        let dfa = |f: &Ltl| crate::ltl::formula_dfa(f, props).ok().map(|d| (d, 0));
        let bad = match &frag.safety {
            Some(s) => Some(dfa(&not(s))?),
            None => None,
        };
        let cosafe = match &frag.cosafe {
            Some(c) => Some(dfa(c)?),
            None => None,
        };
        Some(Monitor {
            props: props.to_vec(),
            bad,
            cosafe,
            recurrent: frag.recurrent.clone(),
            last_visit: vec![None; frag.recurrent.len()],
            persistence: frag.persistence.clone(),
            before_so_far: true,
            since: None,
            t: 0,
            watch: Watch {
                visits: frag
                    .recurrent
                    .iter()
                    .map(|p| Visits {
                        what: p.to_string(),
                        count: 0,
                        longest_gap: 0,
                    })
                    .collect(),
                has_safety: frag.safety.is_some(),
                has_cosafe: frag.cosafe.is_some(),
                has_persistence: frag.persistence.is_some(),
                ..Watch::default()
            },
        })
    }

    /// The letter of `x` over the proposition list (regions by name).
    fn letter(&self, sys: &System, x: &[f64]) -> Letter {
        let mut l: Letter = 0;
        for (i, p) in self.props.iter().enumerate().take(64) {
            if let Some(r) = sys.regions.iter().find(|r| &r.name == p) {
                if r.pieces.iter().any(|q| q.contains_point(x, -MONITOR_TOL)) {
                    l |= 1 << i;
                }
            }
        }
        l
    }

    /// Reads the state `x(t)` (`t` counts the calls from 0).
    pub fn read(&mut self, sys: &System, x: &[f64]) {
        let t = self.t;
        self.t += 1;
        let l = self.letter(sys, x);
        if let Some((d, q)) = &mut self.bad {
            *q = d.try_step(*q, l).unwrap_or(*q);
            if d.states[*q].accepting && self.watch.violation.is_none() {
                self.watch.violation = Some(t);
            }
        }
        if let Some((d, q)) = &mut self.cosafe {
            *q = d.try_step(*q, l).unwrap_or(*q);
            if d.states[*q].accepting && self.watch.met.is_none() {
                self.watch.met = Some(t);
            }
        }
        for (i, p) in self.recurrent.iter().enumerate() {
            if holds(p, l, &self.props) {
                let v = &mut self.watch.visits[i];
                let gap = self.last_visit[i].map_or(t, |s| t - s - 1);
                v.longest_gap = v.longest_gap.max(gap);
                v.count += 1;
                self.last_visit[i] = Some(t);
            }
        }
        if let Some(pers) = &self.persistence {
            let after = holds(&pers.after, l, &self.props);
            let before = pers
                .before
                .as_ref()
                .is_none_or(|b| holds(b, l, &self.props));
            self.since = match (self.since, after) {
                (_, false) => None,
                (Some(s), true) => Some(s),
                // `q` may start its suffix here only while `p` held at every step before.
                (None, true) if self.before_so_far => Some(t),
                (None, true) => None,
            };
            self.before_so_far &= before;
        }
    }

    /// What the watch saw, the gaps closed at the end of the run.
    pub fn finish(mut self) -> Watch {
        let end = self.t;
        for (i, v) in self.watch.visits.iter_mut().enumerate() {
            let gap = self.last_visit[i].map_or(end, |s| end - s - 1);
            v.longest_gap = v.longest_gap.max(gap);
        }
        self.watch.settled = self.since;
        self.watch
    }
}

/// The lines `pwac simulate` prints for a watch: the safety part, the co-safe part, each
/// recurrent proposition's visits and the persistence part (each only when the spec has it).
pub fn summary(w: &Watch) -> Vec<String> {
    let mut out = Vec::new();
    match (w.has_safety, w.violation) {
        (true, None) => out.push("safety part: no violation".to_string()),
        (_, Some(t)) => out.push(format!("safety part: violated at step {t}")),
        _ => {}
    }
    match (w.has_cosafe, w.met) {
        (true, Some(t)) => out.push(format!("co-safe part: met at step {t}")),
        (true, None) => out.push("co-safe part: not met (raise `--steps`)".to_string()),
        _ => {}
    }
    for v in &w.visits {
        out.push(format!(
            "recurrent `{}`: {} visit(s), longest gap {} step(s)",
            v.what, v.count, v.longest_gap
        ));
    }
    match (w.has_persistence, w.settled) {
        (true, Some(t)) => out.push(format!("persistence part: held from step {t} to the end")),
        (true, None) => out.push("persistence part: not holding at the last step".to_string()),
        _ => {}
    }
    out
}
