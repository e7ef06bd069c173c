//! The automata constructions over symbolic letters: every state's transitions are one
//! decision diagram ([`super::dd`]) from letters to successors, so the work is proportional
//! to the number of distinct successors and the size of their guards, not to the `2^n`
//! letters.
//!
//! - NFA of informative prefixes: the progression of each formula is computed once, as a
//!   diagram whose terminals are obligation DNFs (`Lit` tests one variable, `X a` is the
//!   constant `[[a]]`, `&`/`|` combine DNFs pointwise); a state's step is the conjunction of
//!   its obligations' progressions. Region automata: the trie's edges as diagrams.
//! - Subset construction: the union of the members' diagrams, terminals being sets of NFA
//!   states (absorbed into one accepting state when they contain an accepting one).
//! - Good-prefix closure: a state whose every successor is accepting becomes accepting.
//! - Minimisation: Moore's refinement, where a state's signature is its class and its diagram
//!   with every target replaced by the target's class (one node id, by canonicity).
//!
//! States are numbered as the explicit constructions number them (breadth first, successors
//! in increasing order of the first letter that reaches them, then in set order), and the
//! guards are the same irredundant covers, so both give byte-identical automata.

use super::automaton::{Automaton, Edge, Kind, State};
use super::dd::{guard_of_cubes, op, Cube, Dd, IntMap, Node, Short, FALSE};
use super::error::LtlError;
use super::nfa::{Arena, Dnf, Fid, Node as F};
use super::runs::Trie;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::rc::Rc;

/// The size limits of one translation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    /// States of any automaton, intermediate ones included.
    pub states: usize,
    /// Edges of an output automaton.
    pub transitions: usize,
    /// Decision-diagram nodes.
    pub nodes: usize,
}

/// The memoised operation results are a cache: past this many entries they are dropped (at a
/// state boundary), which bounds their memory without changing any result.
const MEMO_LIMIT: usize = 1 << 21;

pub(crate) fn too_large(what: &str, limit: usize) -> LtlError {
    LtlError::AutomatonTooLarge {
        what: what.to_string(),
        limit,
    }
}

/// Interned sorted sets of state ids; id 0 is the empty set. Each set is stored once,
/// shared by the list and the table.
pub(crate) struct Sets {
    list: Vec<Rc<Vec<u32>>>,
    ids: HashMap<Rc<Vec<u32>>, u32>,
}

impl Sets {
    pub(crate) fn new() -> Sets {
        let mut s = Sets {
            list: Vec::new(),
            ids: HashMap::new(),
        };
        s.intern(Vec::new());
        s
    }

    fn intern(&mut self, v: Vec<u32>) -> u32 {
        if let Some(&id) = self.ids.get(&v) {
            return id;
        }
        let id = self.list.len() as u32;
        let v = Rc::new(v);
        self.list.push(Rc::clone(&v));
        self.ids.insert(v, id);
        id
    }

    fn get(&self, id: u32) -> &[u32] {
        &self.list[id as usize]
    }

    fn union(&mut self, a: u32, b: u32) -> u32 {
        let (x, y) = (self.get(a), self.get(b));
        let mut out = Vec::with_capacity(x.len() + y.len());
        let (mut i, mut j) = (0, 0);
        while i < x.len() || j < y.len() {
            if j == y.len() || (i < x.len() && x[i] < y[j]) {
                out.push(x[i]);
                i += 1;
            } else if i == x.len() || y[j] < x[i] {
                out.push(y[j]);
                j += 1;
            } else {
                out.push(x[i]);
                i += 1;
                j += 1;
            }
        }
        self.intern(out)
    }
}

/// The empty set of [`Sets`].
const EMPTY: u32 = 0;

/// The rule of [`op::SET_UNION`].
fn set_union(dd: &mut Dd, sets: &mut Sets, a: Node, b: Node) -> Node {
    dd.apply(op::SET_UNION, a, b, &mut |a, va, b, vb| match (va, vb) {
        (Some(EMPTY), _) => Some(Short::Node(b)),
        (_, Some(EMPTY)) => Some(Short::Node(a)),
        _ if a == b => Some(Short::Node(a)),
        (Some(x), Some(y)) => Some(Short::Value(sets.union(x, y))),
        _ => None,
    })
}

/// An NFA over symbolic letters: per state, a diagram from letters to the set (a [`Sets`]
/// id) of its successors.
pub(crate) struct SymNfa {
    pub delta: Vec<Node>,
    pub accepting: Vec<bool>,
    pub initial: usize,
}

/// A complete DFA over symbolic letters: per state, a diagram from letters to the successor.
pub(crate) struct SymDfa {
    pub delta: Vec<Node>,
    pub accepting: Vec<bool>,
    pub initial: usize,
}

/// Interned obligation DNFs (the terminals of the progressions), each stored once.
struct Dnfs {
    list: Vec<Rc<Dnf>>,
    ids: HashMap<Rc<Dnf>, u32>,
}

impl Dnfs {
    fn intern(&mut self, d: Dnf) -> u32 {
        if let Some(&id) = self.ids.get(&d) {
            return id;
        }
        let id = self.list.len() as u32;
        let d = Rc::new(d);
        self.list.push(Rc::clone(&d));
        self.ids.insert(d, id);
        id
    }
}

/// The DNF `false` (`[]`) and `true` (`[[]]`) in [`Dnfs`].
const DNF_FALSE: u32 = 0;
const DNF_TRUE: u32 = 1;

/// The progressions of the formulas of an arena, as diagrams with DNF terminals.
struct Prog<'a> {
    arena: &'a Arena,
    dd: &'a mut Dd,
    dnfs: Dnfs,
    memo: Vec<Option<Node>>,
}

impl Prog<'_> {
    fn leaf(&mut self, d: Dnf) -> Node {
        let id = self.dnfs.intern(d);
        self.dd.terminal(id)
    }

    /// `a & b` (`and`) or `a | b` pointwise, with the explicit construction's DNF operations.
    fn combine(&mut self, and: bool, a: Node, b: Node) -> Node {
        let dnfs = &mut self.dnfs;
        let arena = self.arena;
        let (code, absorbing, unit) = if and {
            (op::DNF_AND, DNF_FALSE, DNF_TRUE)
        } else {
            (op::DNF_OR, DNF_TRUE, DNF_FALSE)
        };
        self.dd
            .apply(code, a, b, &mut |a, va, b, vb| match (va, vb) {
                (Some(x), _) if x == absorbing => Some(Short::Node(a)),
                (_, Some(y)) if y == absorbing => Some(Short::Node(b)),
                (Some(x), _) if x == unit => Some(Short::Node(b)),
                (_, Some(y)) if y == unit => Some(Short::Node(a)),
                (Some(x), Some(y)) => {
                    let (p, q) = (&dnfs.list[x as usize], &dnfs.list[y as usize]);
                    let d = if and {
                        arena.dnf_and(p, q)
                    } else {
                        arena.dnf_or(p, q)
                    };
                    Some(Short::Value(dnfs.intern(d)))
                }
                _ => None,
            })
    }

    /// The progression of `f`: on letter `l`, the DNF of the obligations for the next
    /// position (as `Arena::step` computes it for one letter).
    fn prog(&mut self, f: Fid) -> Node {
        if let Some(n) = self.memo[f as usize] {
            return n;
        }
        let next = |f: Fid| vec![vec![f]];
        let n = match self.arena.node(f).clone() {
            F::True => self.dd.terminal(DNF_TRUE),
            F::False => self.dd.terminal(DNF_FALSE),
            F::Lit(p, pos) => {
                let (t, e) = (self.dd.terminal(DNF_TRUE), self.dd.terminal(DNF_FALSE));
                if pos {
                    self.dd.mk(p as u32, e, t)
                } else {
                    self.dd.mk(p as u32, t, e)
                }
            }
            F::And(xs) => {
                let mut acc = self.dd.terminal(DNF_TRUE);
                for x in xs {
                    let d = self.prog(x);
                    acc = self.combine(true, acc, d);
                }
                acc
            }
            F::Or(xs) => {
                let mut acc = self.dd.terminal(DNF_FALSE);
                for x in xs {
                    let d = self.prog(x);
                    acc = self.combine(false, acc, d);
                }
                acc
            }
            F::Next(a) => self.leaf(next(a)),
            F::Finally(a) => {
                let d = self.prog(a);
                let x = self.leaf(next(f));
                self.combine(false, d, x)
            }
            F::Until(a, b) => {
                let (da, db) = (self.prog(a), self.prog(b));
                let x = self.leaf(next(f));
                let ax = self.combine(true, da, x);
                self.combine(false, db, ax)
            }
            F::StrongRelease(a, b) => {
                let (da, db) = (self.prog(a), self.prog(b));
                let x = self.leaf(next(f));
                let ax = self.combine(false, da, x);
                self.combine(true, db, ax)
            }
        };
        self.memo[f as usize] = Some(n);
        n
    }
}

/// The informative-prefix NFA of `root`: states are obligation sets numbered breadth first,
/// then trimmed (as `nfa::build`).
pub(crate) fn ltl_nfa(
    arena: &Arena,
    root: Fid,
    dd: &mut Dd,
    sets: &mut Sets,
    lim: &Limits,
) -> Result<SymNfa, LtlError> {
    let mut dnfs = Dnfs {
        list: Vec::new(),
        ids: HashMap::new(),
    };
    dnfs.intern(Vec::new());
    dnfs.intern(vec![Vec::new()]);
    let mut p = Prog {
        arena,
        dd,
        dnfs,
        memo: vec![None; arena.len()],
    };
    let init = arena.initial(root);
    let mut ids: HashMap<Vec<Fid>, u32> = HashMap::new();
    let mut states: Vec<Vec<Fid>> = vec![init.clone()];
    ids.insert(init, 0);
    // DNF id → set id of its clauses' states, fixed once the clauses have ids.
    let mut set_of_dnf: Vec<Option<u32>> = Vec::new();
    let mut relabel_memo: IntMap<Node, Node> = IntMap::default();
    let mut delta = Vec::new();
    let mut q = 0;
    while q < states.len() {
        let mut acc = p.dd.terminal(DNF_TRUE);
        for &x in &states[q].clone() {
            let d = p.prog(x);
            acc = p.combine(true, acc, d);
        }
        for d in p.dd.values_by_first_letter(acc) {
            for c in p.dnfs.list[d as usize].iter() {
                if !ids.contains_key(c) {
                    ids.insert(c.clone(), states.len() as u32);
                    states.push(c.clone());
                }
            }
        }
        if states.len() > lim.states {
            return Err(too_large("NFA states", lim.states));
        }
        let (dnfs, dd) = (&p.dnfs, &mut *p.dd);
        let node = dd.map_values(
            acc,
            &mut |d| {
                let d = d as usize;
                if set_of_dnf.len() <= d {
                    set_of_dnf.resize(d + 1, None);
                }
                *set_of_dnf[d].get_or_insert_with(|| {
                    let mut s: Vec<u32> = dnfs.list[d].iter().map(|c| ids[c]).collect();
                    s.sort_unstable();
                    sets.intern(s)
                })
            },
            &mut relabel_memo,
        );
        delta.push(node);
        if p.dd.exhausted() {
            return Err(too_large("decision-diagram nodes", lim.nodes));
        }
        if p.dd.memo_len() > MEMO_LIMIT {
            p.dd.clear_memo();
        }
        q += 1;
    }
    let nfa = SymNfa {
        delta,
        accepting: states.iter().map(|s| s.is_empty()).collect(),
        initial: 0,
    };
    Ok(trim(&nfa, dd, sets))
}

/// The NFA of a region automaton's trie: per node the union of its children's edges (`v` →
/// `{c}`), an end of a run looping on every letter.
pub(crate) fn trie_nfa(trie: &Trie, dd: &mut Dd, sets: &mut Sets) -> SymNfa {
    let empty = dd.terminal(EMPTY);
    let delta = (0..trie.accepting.len())
        .map(|q| {
            if trie.accepting[q] {
                let s = sets.intern(vec![q as u32]);
                return dd.terminal(s);
            }
            let mut acc = empty;
            for (&v, &c) in &trie.children[q] {
                let s = sets.intern(vec![c as u32]);
                let t = dd.terminal(s);
                let edge = dd.mk(v as u32, empty, t);
                acc = set_union(dd, sets, acc, edge);
            }
            acc
        })
        .collect();
    let nfa = SymNfa {
        delta,
        accepting: trie.accepting.clone(),
        initial: 0,
    };
    trim(&nfa, dd, sets)
}

/// The distinct successor states of every state.
fn nfa_targets(nfa: &SymNfa, dd: &mut Dd, sets: &Sets) -> Vec<Vec<usize>> {
    nfa.delta
        .iter()
        .map(|&n| {
            let mut t: Vec<usize> = dd
                .values_by_first_letter(n)
                .into_iter()
                .flat_map(|s| sets.get(s).iter().map(|&r| r as usize))
                .collect();
            t.sort_unstable();
            t.dedup();
            t
        })
        .collect()
}

/// Keeps the initial state and the states that are reachable from it and can reach an
/// accepting state, in their order (as `ExplicitNfa::trim`).
fn trim(nfa: &SymNfa, dd: &mut Dd, sets: &mut Sets) -> SymNfa {
    let n = nfa.accepting.len();
    let succ = nfa_targets(nfa, dd, sets);
    let mut reach = vec![false; n];
    reach[nfa.initial] = true;
    let mut stack = vec![nfa.initial];
    while let Some(q) = stack.pop() {
        for &r in &succ[q] {
            if !reach[r] {
                reach[r] = true;
                stack.push(r);
            }
        }
    }
    let live = live(n, &nfa.accepting, &succ);
    let mut new_id = vec![u32::MAX; n];
    let mut count = 0;
    for q in 0..n {
        if (live[q] && reach[q]) || q == nfa.initial {
            new_id[q] = count;
            count += 1;
        }
    }
    let mut set_map: IntMap<u32, u32> = IntMap::default();
    let mut memo: IntMap<Node, Node> = IntMap::default();
    let mut delta = Vec::with_capacity(count as usize);
    let mut accepting = Vec::with_capacity(count as usize);
    for q in 0..n {
        if new_id[q] == u32::MAX {
            continue;
        }
        accepting.push(nfa.accepting[q]);
        let node = dd.map_values(
            nfa.delta[q],
            &mut |s| {
                *set_map.entry(s).or_insert_with(|| {
                    let kept: Vec<u32> = sets
                        .get(s)
                        .iter()
                        .filter(|&&r| new_id[r as usize] != u32::MAX)
                        .map(|&r| new_id[r as usize])
                        .collect();
                    sets.intern(kept)
                })
            },
            &mut memo,
        );
        delta.push(node);
    }
    SymNfa {
        delta,
        accepting,
        initial: new_id[nfa.initial] as usize,
    }
}

/// States from which an accepting state is reachable (backward search).
fn live(n: usize, accepting: &[bool], succ: &[Vec<usize>]) -> Vec<bool> {
    let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (q, ts) in succ.iter().enumerate() {
        for &t in ts {
            pred[t].push(q);
        }
    }
    let mut live = accepting.to_vec();
    let mut stack: Vec<usize> = (0..n).filter(|&q| accepting[q]).collect();
    while let Some(q) = stack.pop() {
        for &p in &pred[q] {
            if !live[p] {
                live[p] = true;
                stack.push(p);
            }
        }
    }
    live
}

/// The terminal of the merged accepting subset (no [`Sets`] id is this large).
const ACCEPT: u32 = u32::MAX;

/// The subset construction; subsets containing an accepting state are merged into one
/// absorbing accepting state (as `dfa::determinise`).
pub(crate) fn determinise(
    nfa: &SymNfa,
    dd: &mut Dd,
    sets: &mut Sets,
    lim: &Limits,
) -> Result<SymDfa, LtlError> {
    let accepting = &nfa.accepting;
    let canon = |sets: &mut Sets, s: u32| -> u32 {
        if sets.get(s).iter().any(|&r| accepting[r as usize]) {
            ACCEPT
        } else {
            s
        }
    };
    let init = {
        let s = sets.intern(vec![nfa.initial as u32]);
        canon(sets, s)
    };
    let mut ids: IntMap<u32, u32> = IntMap::default();
    let mut subsets: Vec<u32> = vec![init];
    ids.insert(init, 0);
    let mut relabel_memo: IntMap<Node, Node> = IntMap::default();
    let mut delta = Vec::new();
    let mut q = 0;
    while q < subsets.len() {
        let key = subsets[q];
        if key == ACCEPT {
            delta.push(dd.terminal(q as u32));
            q += 1;
            continue;
        }
        let mut acc = dd.terminal(EMPTY);
        let members: Vec<u32> = sets.get(key).to_vec();
        for r in members {
            let d = nfa.delta[r as usize];
            acc = dd.apply(
                op::SUBSET_UNION,
                acc,
                d,
                &mut |a, va, b, vb| match (va, vb) {
                    (Some(ACCEPT), _) => Some(Short::Node(a)),
                    (_, Some(ACCEPT)) => Some(Short::Node(b)),
                    (Some(x), Some(y)) => {
                        let u = sets.union(x, y);
                        Some(Short::Value(canon(sets, u)))
                    }
                    _ => None,
                },
            );
        }
        for s in dd.values_by_first_letter(acc) {
            if let std::collections::hash_map::Entry::Vacant(e) = ids.entry(s) {
                e.insert(subsets.len() as u32);
                subsets.push(s);
            }
        }
        if subsets.len() > lim.states {
            return Err(too_large("DFA states", lim.states));
        }
        let node = dd.map_values(acc, &mut |s| ids[&s], &mut relabel_memo);
        delta.push(node);
        if dd.exhausted() {
            return Err(too_large("decision-diagram nodes", lim.nodes));
        }
        if dd.memo_len() > MEMO_LIMIT {
            dd.clear_memo();
        }
        q += 1;
    }
    Ok(SymDfa {
        delta,
        accepting: subsets.iter().map(|&s| s == ACCEPT).collect(),
        initial: 0,
    })
}

/// The distinct successors of every DFA state.
fn dfa_targets(d: &SymDfa, dd: &mut Dd) -> Vec<Vec<usize>> {
    d.delta
        .iter()
        .map(|&n| {
            let mut t: Vec<usize> = dd
                .values_by_first_letter(n)
                .into_iter()
                .map(|v| v as usize)
                .collect();
            t.sort_unstable();
            t
        })
        .collect()
}

/// Makes accepting every state from which acceptance cannot be avoided (the least fixed
/// point, by counting each state's successors not yet in it), and every accepting state
/// absorbing (as `dfa::close_good`).
pub(crate) fn close_good(d: &mut SymDfa, dd: &mut Dd) {
    let n = d.accepting.len();
    let succ = dfa_targets(d, dd);
    let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (q, ts) in succ.iter().enumerate() {
        for &t in ts {
            pred[t].push(q);
        }
    }
    let mut missing: Vec<usize> = succ
        .iter()
        .map(|ts| ts.iter().filter(|&&t| !d.accepting[t]).count())
        .collect();
    // The stack holds the states that joined the fixed point after the start, each once;
    // `missing[p]` counts the successors of `p` that are not (yet) in it.
    let mut stack: Vec<usize> = (0..n)
        .filter(|&q| !d.accepting[q] && missing[q] == 0)
        .collect();
    for &q in &stack {
        d.accepting[q] = true;
    }
    while let Some(t) = stack.pop() {
        for &p in &pred[t] {
            if !d.accepting[p] {
                missing[p] -= 1;
                if missing[p] == 0 {
                    d.accepting[p] = true;
                    stack.push(p);
                }
            }
        }
    }
    for q in 0..n {
        if d.accepting[q] {
            d.delta[q] = dd.terminal(q as u32);
        }
    }
}

/// Moore's partition refinement, restricted to the reachable states and renumbered breadth
/// first from the initial state (successors by their first letter), as `dfa::minimise`.
///
/// Each round splits every class by the states' diagrams with targets replaced by their
/// classes; it stops when a round splits nothing, at the coarsest congruence that separates
/// accepting from rejecting states.
pub(crate) fn minimise(d: &SymDfa, dd: &mut Dd) -> SymDfa {
    let n = d.accepting.len();
    let mut class: Vec<u32> = d.accepting.iter().map(|&a| a as u32).collect();
    let mut count = {
        let mut seen: IntMap<u32, u32> = IntMap::default();
        for c in class.iter_mut() {
            let next = seen.len() as u32;
            *c = *seen.entry(*c).or_insert(next);
        }
        seen.len()
    };
    let signature = |dd: &mut Dd, class: &[u32]| -> Vec<Node> {
        let mut memo: IntMap<Node, Node> = IntMap::default();
        d.delta
            .iter()
            .map(|&m| dd.map_values(m, &mut |t| class[t as usize], &mut memo))
            .collect()
    };
    loop {
        let sig = signature(dd, &class);
        let mut ids: IntMap<(u32, Node), u32> = IntMap::default();
        let next: Vec<u32> = (0..n)
            .map(|q| {
                let fresh = ids.len() as u32;
                *ids.entry((class[q], sig[q])).or_insert(fresh)
            })
            .collect();
        let before = count;
        count = ids.len();
        class = next;
        if count == before {
            break;
        }
    }
    let sig = signature(dd, &class);
    let mut rep = vec![usize::MAX; count];
    for q in (0..n).rev() {
        rep[class[q] as usize] = q;
    }
    let mut order: Vec<u32> = vec![u32::MAX; count];
    let mut classes: Vec<usize> = Vec::new();
    let c0 = class[d.initial] as usize;
    order[c0] = 0;
    classes.push(c0);
    let mut queue = VecDeque::from([c0]);
    while let Some(c) = queue.pop_front() {
        for t in dd.values_by_first_letter(sig[rep[c]]) {
            let t = t as usize;
            if order[t] == u32::MAX {
                order[t] = classes.len() as u32;
                classes.push(t);
                queue.push_back(t);
            }
        }
    }
    let mut memo: IntMap<Node, Node> = IntMap::default();
    let delta = classes
        .iter()
        .map(|&c| dd.map_values(sig[rep[c]], &mut |t| order[t as usize], &mut memo))
        .collect();
    SymDfa {
        delta,
        accepting: classes.iter().map(|&c| d.accepting[rep[c]]).collect(),
        initial: 0,
    }
}

/// The good-prefix DFA of an NFA: subset construction, closure, minimisation.
pub(crate) fn good_prefix_dfa(
    nfa: &SymNfa,
    dd: &mut Dd,
    sets: &mut Sets,
    lim: &Limits,
) -> Result<SymDfa, LtlError> {
    let mut d = determinise(nfa, dd, sets, lim)?;
    close_good(&mut d, dd);
    Ok(minimise(&d, dd))
}

mod edges;
pub(crate) use edges::{dfa_automaton, nfa_automaton};
