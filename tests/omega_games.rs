//! The games of the specs beyond co-safe (docs/semantics.md, "Specs that hold forever")
//! against brute force: on random small abstractions (cells with random labels, random input
//! classes and successor sets, from a seeded generator), the cells from which the library's
//! safety, Büchi and co-Büchi games win equal those of fixed points computed here directly on
//! the cells, with the memory each spec needs written by hand (no automaton of the library).
//! Then the closed loop of the two example models: many long runs, every safety violation and
//! every visit of the recurrent part counted on the concrete states.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use pwac::ltl::fragment::fragment;
use pwac::ltl::omega::{omega_dfa, Acceptance};
use pwac::synthesis::omega_game::{allowed, solve_ranks, Arena};
use std::collections::BTreeSet;

/// xorshift64, seeded: the same abstractions on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

/// The propositions of the random abstractions.
const PROPS: [&str; 3] = ["a", "b", "c"];

/// A random abstraction: per cell its labels (indices into [`PROPS`]) and its classes
/// (successor lists; an empty list is a class that leaves X).
struct Random {
    labels: Vec<Vec<usize>>,
    classes: Vec<Vec<Vec<usize>>>,
}

fn random(rng: &mut Rng) -> Random {
    let n = 2 + rng.below(9);
    let labels = (0..n)
        .map(|_| (0..PROPS.len()).filter(|_| rng.chance(45)).collect())
        .collect();
    let classes = (0..n)
        .map(|_| {
            (0..1 + rng.below(4))
                .map(|_| {
                    if rng.chance(10) {
                        return Vec::new();
                    }
                    let mut s: BTreeSet<usize> = (0..n).filter(|_| rng.chance(15)).collect();
                    s.insert(rng.below(n));
                    s.into_iter().collect()
                })
                .collect()
        })
        .collect();
    Random { labels, classes }
}

impl Random {
    fn n(&self) -> usize {
        self.labels.len()
    }
    fn has(&self, s: usize, p: &str) -> bool {
        let i = PROPS.iter().position(|q| *q == p).unwrap();
        self.labels[s].contains(&i)
    }
}

/// A brute-force game on explicit states `0..m`: per state its classes as lists of successor
/// states (an empty list is never usable).
struct Explicit {
    moves: Vec<Vec<Vec<usize>>>,
}

impl Explicit {
    fn cpre(&self, y: &BTreeSet<usize>) -> BTreeSet<usize> {
        (0..self.moves.len())
            .filter(|&x| {
                self.moves[x]
                    .iter()
                    .any(|c| !c.is_empty() && c.iter().all(|t| y.contains(t)))
            })
            .collect()
    }

    /// `νZ. ∩_i μY. ok ∩ ((F_i ∩ CPre(Z)) ∪ CPre(Y))`: generalised Büchi inside `ok` (no
    /// `F_i`: the one set `ok`, which is safety).
    fn gen_buchi(&self, ok: &BTreeSet<usize>, fs: &[BTreeSet<usize>]) -> BTreeSet<usize> {
        let all = [ok.clone()];
        let fs = if fs.is_empty() { &all[..] } else { fs };
        let mut z = ok.clone();
        loop {
            let cz = self.cpre(&z);
            let mut next = ok.clone();
            for f in fs {
                let target: BTreeSet<usize> = f.intersection(&cz).copied().collect();
                let mut y = BTreeSet::new();
                loop {
                    let cy = self.cpre(&y);
                    let ny: BTreeSet<usize> = ok
                        .iter()
                        .copied()
                        .filter(|x| target.contains(x) || cy.contains(x))
                        .collect();
                    if ny == y {
                        break;
                    }
                    y = ny;
                }
                next = next.intersection(&y).copied().collect();
            }
            if next == z {
                return z;
            }
            z = next;
        }
    }

    /// `μY. νZ. ok ∩ (CPre(Y) ∪ (C ∩ CPre(Z)))`: co-Büchi inside `ok`.
    fn co_buchi(&self, ok: &BTreeSet<usize>, c: &BTreeSet<usize>) -> BTreeSet<usize> {
        let mut y = BTreeSet::new();
        loop {
            let cy = self.cpre(&y);
            let mut z = ok.clone();
            loop {
                let cz = self.cpre(&z);
                let nz: BTreeSet<usize> = ok
                    .iter()
                    .copied()
                    .filter(|x| cy.contains(x) || (c.contains(x) && cz.contains(x)))
                    .collect();
                if nz == z {
                    break;
                }
                z = nz;
            }
            if z == y {
                return y;
            }
            y = z;
        }
    }
}

/// The explicit game on `(cell, memory)` pairs, `m` memory values, the memory after entering
/// cell `k` from memory `v` being `mem(k, v)`; state `s * m + v`.
fn with_memory(r: &Random, m: usize, mem: impl Fn(usize, usize) -> usize) -> Explicit {
    let moves = (0..r.n() * m)
        .map(|x| {
            let (s, v) = (x / m, x % m);
            r.classes[s]
                .iter()
                .map(|c| c.iter().map(|&k| k * m + mem(k, v)).collect())
                .collect()
        })
        .collect();
    Explicit { moves }
}

/// The brute-force winning cells of each spec (the memory each needs, written here).
fn brute(spec: &str, r: &Random) -> BTreeSet<usize> {
    let n = r.n();
    let cells =
        |f: &dyn Fn(usize) -> bool| -> BTreeSet<usize> { (0..n).filter(|&s| f(s)).collect() };
    match spec {
        // Safety on the cells.
        "G !c" => {
            let g = with_memory(r, 1, |_, _| 0);
            g.gen_buchi(&cells(&|s| !r.has(s, "c")), &[])
        }
        // Generalised Büchi on the cells, no counter.
        "G F a & G F b & G !c" => {
            let g = with_memory(r, 1, |_, _| 0);
            let ok = cells(&|s| !r.has(s, "c"));
            g.gen_buchi(&ok, &[cells(&|s| r.has(s, "a")), cells(&|s| r.has(s, "b"))])
        }
        "G F a" => {
            let g = with_memory(r, 1, |_, _| 0);
            g.gen_buchi(&cells(&|_| true), &[cells(&|s| r.has(s, "a"))])
        }
        // Co-Büchi on the cells.
        "F G a" => {
            let g = with_memory(r, 1, |_, _| 0);
            g.co_buchi(&cells(&|_| true), &cells(&|s| r.has(s, "a")))
        }
        // Memory: 0 = every cell so far had b; 1 = the first cell without b had a, and a
        // must hold from then on; 2 = dead (excluded by `ok`).
        "b U G a" => {
            let enter = |k: usize, v: usize| -> usize {
                let (a, b) = (r.has(k, "a"), r.has(k, "b"));
                match v {
                    0 if b => 0,
                    0 | 1 if a => 1,
                    _ => 2,
                }
            };
            let g = with_memory(r, 3, enter);
            let ok: BTreeSet<usize> = (0..n * 3).filter(|x| x % 3 != 2).collect();
            // Good: an a-phase state, or a b-phase state whose cell has a.
            let good: BTreeSet<usize> = ok
                .iter()
                .copied()
                .filter(|x| x % 3 == 1 || r.has(x / 3, "a"))
                .collect();
            let w = g.co_buchi(&ok, &good);
            (0..n)
                .filter(|&s| w.contains(&(s * 3 + enter(s, 0))))
                .collect()
        }
        // Memory: whether `a` was seen; Büchi on "seen", inside the cells without c.
        "F a & G !c" => {
            let g = with_memory(r, 2, |k, v| usize::from(v == 1 || r.has(k, "a")));
            let ok: BTreeSet<usize> = (0..n * 2).filter(|x| !r.has(x / 2, "c")).collect();
            let seen: BTreeSet<usize> = ok.iter().copied().filter(|x| x % 2 == 1).collect();
            let w = g.gen_buchi(&ok, &[seen]);
            (0..n)
                .filter(|&s| w.contains(&(s * 2 + usize::from(r.has(s, "a")))))
                .collect()
        }
        _ => panic!("no brute force for {spec}"),
    }
}

/// The library's winning cells: `(s, δ(q0, L(s)))` winning; and checks that the controller's
/// allowed classes at every winning state lead to winning states only.
fn library(spec: &str, r: &Random) -> (BTreeSet<usize>, Acceptance) {
    let f = pwac::sema::parse_ltl(spec).expect("parses");
    let frag = fragment(&f)
        .expect("in the fragment")
        .expect("beyond co-safe");
    let props: Vec<String> = PROPS.iter().map(|p| p.to_string()).collect();
    let o = omega_dfa(&f, &frag, &props, &r.labels).expect("automaton");
    let t = &o.table;
    let nq = t.len();
    let step = |k: usize, q: usize| t.step(q, k);
    let bad: Vec<bool> = t.automaton.states.iter().map(|s| s.sink).collect();
    let good: Vec<bool> = t.automaton.states.iter().map(|s| s.accepting).collect();
    let arena = Arena {
        classes: &r.classes,
        nq,
        step: &step,
        bad: &bad,
        good: &good,
    };
    let rank = solve_ranks(&arena, o.acceptance);
    for s in 0..r.n() {
        for q in 0..nq {
            if rank[s * nq + q].is_none() {
                continue;
            }
            let cs = allowed(&arena, o.acceptance, &rank, s, q);
            assert!(!cs.is_empty(), "{spec}: a winning state allows no class");
            for c in cs {
                for &k in &r.classes[s][c] {
                    assert!(rank[k * nq + step(k, q)].is_some(), "{spec}: leaves W");
                }
            }
        }
    }
    let q0 = t.automaton.initial[0];
    let won = (0..r.n())
        .filter(|&s| rank[s * nq + step(s, q0)].is_some())
        .collect();
    (won, o.acceptance)
}

#[test]
fn random_games_match_brute_force() {
    let specs = [
        ("G !c", Acceptance::Safety),
        ("G F a", Acceptance::Buchi),
        ("G F a & G F b & G !c", Acceptance::Buchi),
        ("F G a", Acceptance::CoBuchi),
        ("b U G a", Acceptance::CoBuchi),
        ("F a & G !c", Acceptance::Buchi),
    ];
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let (mut compared, mut nontrivial) = (0, [0usize; 6]);
    for _ in 0..400 {
        let r = random(&mut rng);
        for (i, (spec, acceptance)) in specs.into_iter().enumerate() {
            let (won, acc) = library(spec, &r);
            assert_eq!(acc, acceptance, "{spec}");
            let expected = brute(spec, &r);
            assert_eq!(
                won, expected,
                "{spec} on labels {:?} classes {:?}",
                r.labels, r.classes
            );
            compared += 1;
            nontrivial[i] += usize::from(!expected.is_empty() && expected.len() < r.n());
        }
    }
    // The generator must produce games that are neither all won nor all lost, or the
    // comparison says little.
    assert_eq!(compared, 2400);
    println!("games with a partial winning set, per spec: {nontrivial:?} of 400");
    for (i, k) in nontrivial.iter().enumerate() {
        assert!(
            *k >= 40,
            "{}: only {k} games with a partial winning set",
            specs[i].0
        );
    }
}

/// The formula of `s`.
fn ltl(s: &str) -> pwac::ltl::Ltl {
    pwac::sema::parse_ltl(s).expect("parses")
}

fn rejected(s: &str) -> Option<String> {
    match fragment(&ltl(s)) {
        Err(pwac::ltl::LtlError::UnsupportedClass { class, .. }) => Some(class),
        _ => None,
    }
}

#[test]
fn classes_of_the_hierarchy() {
    use pwac::ltl::fragment::{class_of, Class};
    let class = |s: &str| class_of(&ltl(s));
    assert_eq!(class("F a & (b U c)"), Class::Guarantee);
    assert_eq!(class("G !a & (b W c)"), Class::Safety);
    assert_eq!(class("F a | G b"), Class::Obligation);
    assert_eq!(class("G (a -> F b)"), Class::Recurrence);
    assert_eq!(class("G F a"), Class::Recurrence);
    assert_eq!(class("F G a"), Class::Persistence);
    assert_eq!(class("!(G F a)"), Class::Persistence);
    assert_eq!(class("G F a | F G b"), Class::Reactivity);
}

#[test]
fn the_fragment_and_what_it_rejects() {
    assert_eq!(fragment(&ltl("F a")), Ok(None));
    let f = fragment(&ltl("G F a & G F b & G !c & F d"))
        .unwrap()
        .unwrap();
    assert_eq!(f.recurrent.len(), 2);
    assert!(f.safety.is_some() && f.cosafe.is_some() && f.persistence.is_none());
    let p = fragment(&ltl("F G a & F G b")).unwrap().unwrap();
    assert!(p.persistence.is_some_and(|x| x.before.is_none()));
    assert_eq!(rejected("F a | G b").as_deref(), Some("obligation"));
    assert_eq!(rejected("G (a -> F b)").as_deref(), Some("recurrence"));
    assert_eq!(rejected("F G (a & X b)").as_deref(), Some("persistence"));
    assert_eq!(rejected("G F a & F G b").as_deref(), Some("reactivity"));
    assert_eq!(rejected("G F a | F G b").as_deref(), Some("reactivity"));
    assert_eq!(
        rejected("a U G b & c U G d").as_deref(),
        Some("persistence")
    );
}

/// What many closed-loop runs of one spec did.
#[derive(Debug, Default)]
struct Runs {
    runs: usize,
    failed: usize,
    violations: usize,
    /// The fewest visits of a recurrent proposition in a run.
    fewest_visits: usize,
    /// The longest gap between visits of a recurrent proposition, over all runs.
    longest_gap: usize,
    /// Runs whose persistence part did not hold at the end.
    unsettled: usize,
    /// The latest step from which the persistence part held.
    latest_settle: usize,
}

/// `runs` closed-loop runs of `steps` steps of `spec` of `tests/omega/patrol.pwa`, from
/// uniform random winning starts, half with uniform disturbances and half with W's vertices.
fn run_many(spec: &str, runs: usize, steps: usize) -> Runs {
    use pwac::model::Semantics;
    use pwac::pipeline::{self, Overrides};
    use pwac::simulate::{closed_loop, Replay, SimOptions};
    use pwac::synthesis::closed_loop::{DisturbanceKind, DisturbanceSampler};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/omega/patrol.pwa");
    let (prog, _) = pwac::lower::compile_file(&path).expect("compiles");
    let sys = &prog.systems[0];
    let spec = prog
        .specs
        .iter()
        .find(|s| s.name == spec)
        .expect("the spec");
    let plan = pipeline::plan(&Overrides::default(), sys);
    let abs = pwac::abstraction::build(sys, &plan).expect("A_0");
    let grid = pipeline::choose(&Overrides::default(), sys, spec).grid;
    let (c, _) = pipeline::synthesize_spec(sys, &abs, spec, Semantics::Game, grid).expect("game");
    assert!(c.realizable, "{}", spec.name);
    let replay = Replay::from_controller(sys, &abs, &c).expect("replays");
    let w = &sys.disturbance.as_ref().expect("disturbed").w;
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut out = Runs {
        fewest_visits: usize::MAX,
        ..Runs::default()
    };
    while out.runs < runs {
        let x0 = vec![
            4.0 * (rng.next() >> 11) as f64 / (1u64 << 53) as f64,
            4.0 * (rng.next() >> 11) as f64 / (1u64 << 53) as f64,
        ];
        if replay.locate(&x0, None).is_none() {
            continue;
        }
        let kind = if out.runs.is_multiple_of(2) {
            DisturbanceKind::Random
        } else {
            DisturbanceKind::Vertices
        };
        let opts = SimOptions {
            steps,
            disturbance: Some(DisturbanceSampler::new(w, kind, rng.next()).expect("W")),
        };
        let t = closed_loop(sys, spec, &replay, &x0, &opts).expect("starts");
        out.runs += 1;
        out.failed += usize::from(!t.end.succeeded() || t.steps.len() != steps + 1);
        let watch = t.watch.expect("a spec beyond co-safe is watched");
        out.violations += usize::from(watch.violation.is_some());
        for v in &watch.visits {
            out.fewest_visits = out.fewest_visits.min(v.count);
            out.longest_gap = out.longest_gap.max(v.longest_gap);
        }
        match watch.settled {
            Some(s) => out.latest_settle = out.latest_settle.max(s),
            None if watch.has_persistence => out.unsettled += 1,
            None => {}
        }
    }
    out
}

#[test]
fn patrol_runs_visit_both_targets_and_never_hit_an_obstacle() {
    let r = run_many("patrol", 1000, 500);
    println!("patrol: {r:?}");
    assert_eq!((r.failed, r.violations), (0, 0), "{r:?}");
    // Again and again: every run visits a and b at least 10 times in 500 steps, and never
    // goes long without.
    assert!(r.fewest_visits >= 10, "{r:?}");
    assert!(r.longest_gap <= 60, "{r:?}");
}

#[test]
fn reach_and_stay_runs_settle_in_b_despite_the_disturbance() {
    for spec in ["stay", "stay_clear"] {
        let r = run_many(spec, 1000, 500);
        println!("{spec}: {r:?}");
        assert_eq!(
            (r.failed, r.violations, r.unsettled),
            (0, 0, 0),
            "{spec}: {r:?}"
        );
        assert!(r.latest_settle < 100, "{spec}: {r:?}");
    }
}
