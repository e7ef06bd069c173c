//! The NFA of informative prefixes of a co-safe NNF formula.
//!
//! Finite-word semantics with strong next, for `0 <= i <= |w|`: `true` holds everywhere,
//! `false` nowhere; `p` / `!p` need `i < |w|` and the letter `w_i`; `X a` needs `i+1 < |w|`
//! and `a` at `i+1`; `a U b` needs some `k` with `i <= k < |w|`, `b` at `k` and `a` on
//! `[i, k)`; `F b = true U b`; `a M b = b U (a & b)`. A word is informative iff it satisfies
//! the formula at 0. The construction is the progression of the formula over one letter:
//! `prog(a U b, l) = prog(b, l) | (prog(a, l) & Next(a U b))`, and so on, a positive boolean
//! combination of `Next(ψ)` obligations. A state is a set of obligations that must all hold
//! from the current position on; reading a letter picks one clause of the DNF of the
//! progressions. The state without obligations is the only accepting one (it loops on every
//! letter: informative prefixes are closed under extension). Because the simplified NNF has
//! no `true` under an operator, a non-empty set of obligations never holds at `i = |w|`, so
//! acceptance "after the word" is exactly "no obligations left".

use super::formula::BinOp;
use super::formula::{Ltl, LtlKind, UnOp};
use std::collections::HashMap;

/// Index of a hash-consed formula in an [`Arena`].
pub(crate) type Fid = u32;

/// A hash-consed NNF node; `And`/`Or` are flattened, sorted and without duplicates.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum Node {
    True,
    False,
    Lit(usize, bool),
    And(Vec<Fid>),
    Or(Vec<Fid>),
    Next(Fid),
    Finally(Fid),
    Until(Fid, Fid),
    StrongRelease(Fid, Fid),
}

/// A DNF over obligations: a list of clauses, each a sorted set of formulas that must hold at
/// the next position; `[[]]` is true, `[]` false. Kept as an antichain (no clause contains
/// another, which would only add a smaller language).
pub(crate) type Dnf = Vec<Vec<Fid>>;

/// The formulas of one translation.
#[derive(Debug, Default)]
pub(crate) struct Arena {
    nodes: Vec<Node>,
    /// Per node, the variables its progression reads (those not under an `X`): the
    /// progression over letter `l` equals that over `l & mask`.
    masks: Vec<u64>,
    index: HashMap<Node, Fid>,
    prog_memo: HashMap<(Fid, u64), Dnf>,
}

impl Arena {
    fn intern(&mut self, n: Node) -> Fid {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = self.nodes.len() as Fid;
        let m = |f: &Fid| self.masks[*f as usize];
        let mask = match &n {
            Node::True | Node::False | Node::Next(_) => 0,
            Node::Lit(p, _) => 1u64 << p,
            Node::And(xs) | Node::Or(xs) => xs.iter().map(m).fold(0, |a, b| a | b),
            Node::Finally(a) => m(a),
            Node::Until(a, b) | Node::StrongRelease(a, b) => m(a) | m(b),
        };
        self.masks.push(mask);
        self.nodes.push(n.clone());
        self.index.insert(n, id);
        id
    }

    fn junction(&mut self, and: bool, parts: Vec<Fid>) -> Fid {
        let (unit, zero) = if and {
            (Node::True, Node::False)
        } else {
            (Node::False, Node::True)
        };
        let mut flat = Vec::new();
        for p in parts {
            match &self.nodes[p as usize] {
                n if *n == zero => return self.intern(zero),
                n if *n == unit => {}
                Node::And(xs) if and => flat.extend(xs.iter().copied()),
                Node::Or(xs) if !and => flat.extend(xs.iter().copied()),
                _ => flat.push(p),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        match flat.len() {
            0 => self.intern(unit),
            1 => flat[0],
            _ => self.intern(if and { Node::And(flat) } else { Node::Or(flat) }),
        }
    }

    /// Interns an NNF formula; `props` maps proposition names to variable indices.
    pub(crate) fn intern_ltl(&mut self, f: &Ltl, props: &HashMap<&str, usize>) -> Fid {
        match &f.kind {
            LtlKind::True => self.intern(Node::True),
            LtlKind::False => self.intern(Node::False),
            LtlKind::Prop(p) => self.intern(Node::Lit(props[p.as_str()], true)),
            LtlKind::Unary(UnOp::Not, a) => match &a.kind {
                LtlKind::Prop(p) => self.intern(Node::Lit(props[p.as_str()], false)),
                _ => unreachable!("negation in an NNF applies to propositions only"),
            },
            LtlKind::Unary(UnOp::Next, a) => {
                let a = self.intern_ltl(a, props);
                self.intern(Node::Next(a))
            }
            LtlKind::Unary(UnOp::Finally, a) => {
                let a = self.intern_ltl(a, props);
                self.intern(Node::Finally(a))
            }
            LtlKind::Binary(op @ (BinOp::And | BinOp::Or), a, b) => {
                let (a, b) = (self.intern_ltl(a, props), self.intern_ltl(b, props));
                self.junction(*op == BinOp::And, vec![a, b])
            }
            LtlKind::Binary(BinOp::Until, a, b) => {
                let (a, b) = (self.intern_ltl(a, props), self.intern_ltl(b, props));
                self.intern(Node::Until(a, b))
            }
            LtlKind::Binary(BinOp::StrongRelease, a, b) => {
                let (a, b) = (self.intern_ltl(a, props), self.intern_ltl(b, props));
                self.intern(Node::StrongRelease(a, b))
            }
            _ => unreachable!("a co-safe NNF has no G, R, W, -> or <->"),
        }
    }

    /// The node of formula `f`.
    pub(crate) fn node(&self, f: Fid) -> &Node {
        &self.nodes[f as usize]
    }

    /// The number of formulas.
    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The obligations of the initial state for formula `root`.
    pub(crate) fn initial(&self, root: Fid) -> Vec<Fid> {
        match &self.nodes[root as usize] {
            Node::True => Vec::new(),
            Node::And(xs) => xs.clone(),
            _ => vec![root],
        }
    }

    /// The progression of formula `f` over letter `l`.
    fn prog(&mut self, f: Fid, l: u64) -> Dnf {
        let l = l & self.masks[f as usize];
        if let Some(d) = self.prog_memo.get(&(f, l)) {
            return d.clone();
        }
        let d = match self.nodes[f as usize].clone() {
            Node::True => vec![Vec::new()],
            Node::False => Vec::new(),
            Node::Lit(p, pos) => {
                if (l >> p & 1 == 1) == pos {
                    vec![Vec::new()]
                } else {
                    Vec::new()
                }
            }
            Node::And(xs) => {
                let mut acc = vec![Vec::new()];
                for x in xs {
                    let d = self.prog(x, l);
                    acc = dnf_and(&acc, &d);
                    if acc.is_empty() {
                        break;
                    }
                }
                acc
            }
            Node::Or(xs) => {
                let mut acc = Vec::new();
                for x in xs {
                    let d = self.prog(x, l);
                    acc = dnf_or(&acc, &d);
                }
                acc
            }
            Node::Next(a) => next(a),
            Node::Finally(a) => {
                let d = self.prog(a, l);
                dnf_or(&d, &next(f))
            }
            Node::Until(a, b) => {
                let (da, db) = (self.prog(a, l), self.prog(b, l));
                dnf_or(&db, &dnf_and(&da, &next(f)))
            }
            Node::StrongRelease(a, b) => {
                let (da, db) = (self.prog(a, l), self.prog(b, l));
                dnf_and(&db, &dnf_or(&da, &next(f)))
            }
        };
        self.prog_memo.insert((f, l), d.clone());
        d
    }

    /// The variables the step from obligation set `s` reads.
    pub(crate) fn mask(&self, s: &[Fid]) -> u64 {
        s.iter().fold(0, |a, &f| a | self.masks[f as usize])
    }

    /// The successor obligation sets of obligation set `s` on letter `l`.
    pub(crate) fn step(&mut self, s: &[Fid], l: u64) -> Dnf {
        let mut acc = vec![Vec::new()];
        for &x in s {
            let d = self.prog(x, l);
            acc = dnf_and(&acc, &d);
            if acc.is_empty() {
                break;
            }
        }
        acc
    }
}

fn next(f: Fid) -> Dnf {
    vec![vec![f]]
}

fn union(a: &[Fid], b: &[Fid]) -> Vec<Fid> {
    let mut out: Vec<Fid> = a.iter().chain(b).copied().collect();
    out.sort_unstable();
    out.dedup();
    out
}

fn subset(a: &[Fid], b: &[Fid]) -> bool {
    a.iter().all(|x| b.binary_search(x).is_ok())
}

/// Keeps the minimal clauses only, sorted.
fn antichain(mut d: Dnf) -> Dnf {
    d.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    d.dedup();
    let mut out: Dnf = Vec::new();
    for c in d {
        if !out.iter().any(|o| subset(o, &c)) {
            out.push(c);
        }
    }
    out.sort();
    out
}

pub(crate) fn dnf_or(a: &Dnf, b: &Dnf) -> Dnf {
    antichain(a.iter().chain(b).cloned().collect())
}

pub(crate) fn dnf_and(a: &Dnf, b: &Dnf) -> Dnf {
    let mut out = Vec::with_capacity(a.len() * b.len());
    for x in a {
        for y in b {
            out.push(union(x, y));
        }
    }
    antichain(out)
}

/// An NFA with an explicit transition table over all `2^k` letters.
#[derive(Debug, Clone)]
pub(crate) struct ExplicitNfa {
    /// `2^k`.
    pub letters: usize,
    /// `delta[q * letters + l]`: the sorted successors.
    pub delta: Vec<Vec<usize>>,
    /// Accepting states.
    pub accepting: Vec<bool>,
    /// The initial state.
    pub initial: usize,
    /// Per state, the variables its transitions read (`succ(q, l) = succ(q, l & mask[q])`).
    pub mask: Vec<u64>,
}

/// The sub-masks of `mask` (including 0 and `mask`), increasing.
pub(crate) fn submasks(mask: u64) -> impl Iterator<Item = u64> {
    let mut next = Some(0u64);
    std::iter::from_fn(move || {
        let cur = next?;
        next = if cur == mask {
            None
        } else {
            Some((cur.wrapping_sub(mask)) & mask)
        };
        Some(cur)
    })
}

impl ExplicitNfa {
    /// Number of states.
    pub fn len(&self) -> usize {
        self.accepting.len()
    }

    /// Successors of `q` on `l`.
    pub fn succ(&self, q: usize, l: usize) -> &[usize] {
        &self.delta[q * self.letters + l]
    }

    /// Keeps the initial state and the states that are reachable from it and can reach an
    /// accepting state, in their order.
    pub fn trim(&self) -> ExplicitNfa {
        let n = self.len();
        let mut reach = vec![false; n];
        reach[self.initial] = true;
        let mut stack = vec![self.initial];
        while let Some(q) = stack.pop() {
            for l in 0..self.letters {
                for &r in self.succ(q, l) {
                    if !reach[r] {
                        reach[r] = true;
                        stack.push(r);
                    }
                }
            }
        }
        let mut live = self.accepting.clone();
        let mut changed = true;
        while changed {
            changed = false;
            for q in 0..n {
                if !live[q] && (0..self.letters).any(|l| self.succ(q, l).iter().any(|&r| live[r])) {
                    live[q] = true;
                    changed = true;
                }
            }
        }
        let mut new_id = vec![usize::MAX; n];
        let mut count = 0;
        for q in 0..n {
            if (live[q] && reach[q]) || q == self.initial {
                new_id[q] = count;
                count += 1;
            }
        }
        let mut delta = Vec::with_capacity(count * self.letters);
        let mut accepting = Vec::with_capacity(count);
        let mut mask = Vec::with_capacity(count);
        for q in 0..n {
            if new_id[q] == usize::MAX {
                continue;
            }
            accepting.push(self.accepting[q]);
            mask.push(self.mask[q]);
            for l in 0..self.letters {
                delta.push(
                    self.succ(q, l)
                        .iter()
                        .filter(|&&r| new_id[r] != usize::MAX)
                        .map(|&r| new_id[r])
                        .collect(),
                );
            }
        }
        ExplicitNfa {
            letters: self.letters,
            delta,
            accepting,
            initial: new_id[self.initial],
            mask,
        }
    }
}

/// The informative-prefix NFA of `root` over `k` variables, states numbered breadth first
/// (letters in increasing order), then trimmed.
pub(crate) fn build(arena: &mut Arena, root: Fid, k: usize) -> ExplicitNfa {
    let letters = 1usize << k;
    let init = arena.initial(root);
    let mut ids: HashMap<Vec<Fid>, usize> = HashMap::new();
    let mut states: Vec<Vec<Fid>> = vec![init.clone()];
    ids.insert(init, 0);
    let mut delta = Vec::new();
    let mut masks = Vec::new();
    let mut by_key: Vec<Vec<usize>> = vec![Vec::new(); letters];
    let mut q = 0;
    while q < states.len() {
        let s = states[q].clone();
        let mask = arena.mask(&s);
        masks.push(mask);
        for key in submasks(mask) {
            let mut succ: Vec<usize> = arena
                .step(&s, key)
                .into_iter()
                .map(|c| {
                    *ids.entry(c.clone()).or_insert_with(|| {
                        states.push(c);
                        states.len() - 1
                    })
                })
                .collect();
            succ.sort_unstable();
            by_key[key as usize] = succ;
        }
        delta.extend((0..letters).map(|l| by_key[l & mask as usize].clone()));
        q += 1;
    }
    let accepting = states.iter().map(|s| s.is_empty()).collect();
    ExplicitNfa {
        letters,
        delta,
        accepting,
        initial: 0,
        mask: masks,
    }
    .trim()
}
