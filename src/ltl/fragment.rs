//! The spec classes beyond co-safe (docs/semantics.md, "Specs that hold forever").
//!
//! A formula that is not syntactically co-safe is read, in negation normal form
//! ([`super::nnf::to_nnf_any`]), as a conjunction of:
//! - **co-safe** conjuncts (literals, `& | X F U M`): met in finite time;
//! - **safety** conjuncts (literals, `& | X G R W`): violated, if ever, by a finite bad prefix,
//!   which the good-prefix DFA of their negation (a co-safe formula) recognises;
//! - **recurrence** conjuncts `G F p`, p propositional (a Boolean combination of regions);
//! - at most one **persistence** conjunct `F G p` or `p U G q`, p and q propositional (several
//!   `F G` conjuncts merge into one: `F G a & F G b = F G (a & b)`).
//!
//! Recurrence and persistence together would need a Rabin or Streett game, which pwac does
//! not solve. A formula outside the fragment is rejected with the class it is in, read
//! syntactically in the temporal hierarchy of Manna and Pnueli ([`Class`]): guarantee
//! (= co-safe), safety, obligation (Boolean combinations of the two), recurrence (`G`, `R`,
//! `W` over guarantee), persistence (`F`, `U`, `M` over safety) and reactivity (the rest).

use super::automaton::Letter;
use super::error::LtlError;
use super::nnf;
use crate::formula::{BinOp, Ltl, LtlKind, UnOp};

/// A class of the temporal hierarchy, read syntactically off the negation normal form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Co-safe: decided by a finite good prefix (`F`, `U`, `M`, `X` over literals).
    Guarantee,
    /// Decided by a finite bad prefix (`G`, `R`, `W`, `X` over literals).
    Safety,
    /// A Boolean combination of guarantee and safety formulas (e.g. `F a | G b`).
    Obligation,
    /// `G`, `R`, `W` over guarantee formulas (e.g. `G F a`, `G (a -> F b)`).
    Recurrence,
    /// `F`, `U`, `M` over safety formulas (e.g. `F G a`).
    Persistence,
    /// Everything else (e.g. `G F a | F G b`).
    Reactivity,
}

impl Class {
    /// The class's name, as the diagnostics print it.
    pub fn name(self) -> &'static str {
        match self {
            Class::Guarantee => "guarantee (co-safe)",
            Class::Safety => "safety",
            Class::Obligation => "obligation",
            Class::Recurrence => "recurrence",
            Class::Persistence => "persistence",
            Class::Reactivity => "reactivity",
        }
    }
}

/// The persistence conjunct `before U G after` (`F G after` when `before` is `None`).
#[derive(Debug, Clone, PartialEq)]
pub struct Persistence {
    /// What holds until the suffix starts (`None`: anything, `F G after`).
    pub before: Option<Ltl>,
    /// What holds forever from some step on.
    pub after: Ltl,
}

/// A formula beyond co-safe, split into the parts its game reads (see the module comment).
#[derive(Debug, Clone, PartialEq)]
pub struct Fragment {
    /// The conjunction of the co-safe conjuncts.
    pub cosafe: Option<Ltl>,
    /// The conjunction of the safety conjuncts (in negation normal form).
    pub safety: Option<Ltl>,
    /// The `p` of every `G F p`, in the order written.
    pub recurrent: Vec<Ltl>,
    /// The persistence conjunct.
    pub persistence: Option<Persistence>,
}

/// Membership of a subformula in the four syntactic classes (the other two follow).
#[derive(Debug, Clone, Copy)]
struct Member {
    /// Σ1, guarantee.
    s1: bool,
    /// Π1, safety.
    p1: bool,
    /// Σ2, persistence.
    s2: bool,
    /// Π2, recurrence.
    p2: bool,
}

fn member(f: &Ltl) -> Member {
    let all = Member {
        s1: true,
        p1: true,
        s2: true,
        p2: true,
    };
    match &f.kind {
        LtlKind::True | LtlKind::False | LtlKind::Prop(_) => all,
        LtlKind::Unary(UnOp::Not, _) => all,
        LtlKind::Unary(UnOp::Next, a) => member(a),
        LtlKind::Unary(UnOp::Finally, a) => eventually(member(a)),
        LtlKind::Unary(UnOp::Globally, a) => always(member(a)),
        LtlKind::Binary(op, a, b) => {
            let (x, y) = (member(a), member(b));
            let both = Member {
                s1: x.s1 && y.s1,
                p1: x.p1 && y.p1,
                s2: x.s2 && y.s2,
                p2: x.p2 && y.p2,
            };
            match op {
                BinOp::Until | BinOp::StrongRelease => eventually(both),
                BinOp::Release | BinOp::WeakUntil => always(both),
                // `->` and `<->` do not survive the negation normal form.
                _ => both,
            }
        }
    }
}

/// `F a` (and `U`, `M`): guarantee over guarantee, persistence over persistence, recurrence
/// only when it is a guarantee.
fn eventually(a: Member) -> Member {
    Member {
        s1: a.s1,
        p1: false,
        s2: a.s2,
        p2: a.s1,
    }
}

/// `G a` (and `R`, `W`): the dual of [`eventually`].
fn always(a: Member) -> Member {
    Member {
        s1: false,
        p1: a.p1,
        s2: a.p1,
        p2: a.p2,
    }
}

/// The class of a formula in negation normal form.
pub fn class_of_nnf(f: &Ltl) -> Class {
    let m = member(f);
    match (m.s1, m.p1, m.s2, m.p2) {
        (true, _, _, _) => Class::Guarantee,
        (_, true, _, _) => Class::Safety,
        (_, _, true, true) => Class::Obligation,
        (_, _, false, true) => Class::Recurrence,
        (_, _, true, false) => Class::Persistence,
        (_, _, false, false) => Class::Reactivity,
    }
}

/// The class of any formula (of its negation normal form).
pub fn class_of(f: &Ltl) -> Class {
    class_of_nnf(&nnf::to_nnf_any(f))
}

/// Is `f` (in negation normal form) a Boolean combination of propositions?
pub fn is_propositional(f: &Ltl) -> bool {
    match &f.kind {
        LtlKind::True | LtlKind::False | LtlKind::Prop(_) => true,
        LtlKind::Unary(UnOp::Not, a) => is_propositional(a),
        LtlKind::Binary(BinOp::And | BinOp::Or | BinOp::Implies | BinOp::Equiv, a, b) => {
            is_propositional(a) && is_propositional(b)
        }
        _ => false,
    }
}

/// Does the propositional formula `f` hold on `letter` (bit `i` is `props[i]`)? A proposition
/// outside `props` reads false.
pub fn holds(f: &Ltl, letter: Letter, props: &[String]) -> bool {
    match &f.kind {
        LtlKind::True => true,
        LtlKind::False => false,
        LtlKind::Prop(p) => props
            .iter()
            .position(|q| q == p)
            .is_some_and(|i| i < 64 && letter >> i & 1 == 1),
        LtlKind::Unary(UnOp::Not, a) => !holds(a, letter, props),
        LtlKind::Binary(BinOp::And, a, b) => holds(a, letter, props) && holds(b, letter, props),
        LtlKind::Binary(BinOp::Or, a, b) => holds(a, letter, props) || holds(b, letter, props),
        LtlKind::Binary(BinOp::Implies, a, b) => {
            !holds(a, letter, props) || holds(b, letter, props)
        }
        LtlKind::Binary(BinOp::Equiv, a, b) => holds(a, letter, props) == holds(b, letter, props),
        // Not propositional: `fragment` admits none here.
        _ => false,
    }
}

/// The top-level conjuncts of a formula.
fn conjuncts<'a>(f: &'a Ltl, out: &mut Vec<&'a Ltl>) {
    match &f.kind {
        LtlKind::Binary(BinOp::And, a, b) => {
            conjuncts(a, out);
            conjuncts(b, out);
        }
        _ => out.push(f),
    }
}

fn and_of(parts: Vec<Ltl>) -> Option<Ltl> {
    parts.into_iter().reduce(|a, b| Ltl {
        span: a.span,
        op_span: a.op_span,
        kind: LtlKind::Binary(BinOp::And, Box::new(a), Box::new(b)),
    })
}

const HELP_FRAGMENT: &str = "pwac synthesises a conjunction of co-safe parts (`F goal`, \
`a U b`), safety parts (`G φ`, φ over literals, `& | X G R W`), recurrence `G F p` and \
persistence `F G p` or `p U G q`, p and q Boolean combinations of regions, recurrence and \
persistence not both";

fn unsupported(class: Class, at: &Ltl, what: &str, hint: &str) -> LtlError {
    LtlError::UnsupportedClass {
        class: class.name().to_string(),
        what: what.to_string(),
        span: at.op_span.into(),
        help: format!("{HELP_FRAGMENT}; {hint}"),
    }
}

/// Why a conjunct of class `class` is outside the fragment.
fn hint(class: Class) -> &'static str {
    match class {
        Class::Obligation => {
            "this conjunct is a disjunction of safety and co-safe parts; pwac solves \
             conjunctions only: state the parts as separate conjuncts, or as one co-safe part"
        }
        Class::Recurrence => {
            "this conjunct asks for something again and again that is not a region; write it \
             as `G F p` with p a Boolean combination of regions (`G F a & G F b` for a patrol)"
        }
        Class::Persistence => {
            "write it as `F G p` or `p U G q` with p and q Boolean combinations of regions"
        }
        _ => "it mixes recurrence (`G F`) and persistence (`F G`) under one operator",
    }
}

/// The parts of a formula beyond co-safe, `None` when it is syntactically co-safe (it then
/// keeps the good-prefix DFA of [`super::formula_dfa`]); an error names the class of a formula
/// outside the fragment.
pub fn fragment(f: &Ltl) -> Result<Option<Fragment>, LtlError> {
    if nnf::to_nnf(f).is_ok() {
        return Ok(None);
    }
    let g = nnf::to_nnf_any(f);
    let mut parts = Vec::new();
    conjuncts(&g, &mut parts);
    let (mut cosafe, mut safety, mut recurrent) = (Vec::new(), Vec::new(), Vec::new());
    let (mut forever, mut until): (Vec<Ltl>, Option<(&Ltl, Persistence)>) = (Vec::new(), None);
    for c in parts {
        let class = class_of_nnf(c);
        match (&c.kind, class) {
            (_, Class::Guarantee) => cosafe.push(c.clone()),
            (_, Class::Safety) => safety.push(c.clone()),
            (LtlKind::Unary(UnOp::Globally, a), _) => match &a.kind {
                LtlKind::Unary(UnOp::Finally, p) if is_propositional(p) => {
                    recurrent.push((**p).clone())
                }
                _ => {
                    return Err(unsupported(
                        class,
                        c,
                        "`G` over more than `F p`",
                        hint(class),
                    ))
                }
            },
            (LtlKind::Unary(UnOp::Finally, a), _) => match &a.kind {
                LtlKind::Unary(UnOp::Globally, p) if is_propositional(p) => {
                    forever.push((**p).clone())
                }
                _ => {
                    return Err(unsupported(
                        class,
                        c,
                        "`F` over more than `G p`",
                        hint(class),
                    ))
                }
            },
            (LtlKind::Binary(BinOp::Until, p, b), _) => match &b.kind {
                LtlKind::Unary(UnOp::Globally, q)
                    if is_propositional(p) && is_propositional(q) && until.is_none() =>
                {
                    let pers = Persistence {
                        before: Some((**p).clone()),
                        after: (**q).clone(),
                    };
                    until = Some((c, pers));
                }
                _ => {
                    return Err(unsupported(
                        class,
                        c,
                        "`U` other than one `p U G q`",
                        "write at most one `p U G q`, with p and q Boolean combinations of \
                         regions",
                    ))
                }
            },
            _ => return Err(unsupported(class, c, "this conjunct", hint(class))),
        }
    }
    let persistence = match (until, and_of(forever)) {
        (Some((c, _)), Some(_)) => {
            return Err(unsupported(
                Class::Persistence,
                c,
                "`p U G q` beside `F G r`",
                "pwac solves one persistence conjunct: write `p U G (q & r)` if that is what \
                 you mean, or drop one of them",
            ))
        }
        (Some((_, p)), None) => Some(p),
        (None, Some(after)) => Some(Persistence {
            before: None,
            after,
        }),
        (None, None) => None,
    };
    if !recurrent.is_empty() && persistence.is_some() {
        return Err(unsupported(
            Class::Reactivity,
            &g,
            "`G F` beside `F G`",
            "recurrence and persistence together need a Rabin or Streett game, which pwac does \
             not solve; split them into two specs",
        ));
    }
    Ok(Some(Fragment {
        cosafe: and_of(cosafe),
        safety: and_of(safety),
        recurrent,
        persistence,
    }))
}
