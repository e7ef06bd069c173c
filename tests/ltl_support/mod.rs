//! Test-only helpers for the `ltl` tests: a tiny s-expression reader for formulas (so that the
//! tests do not depend on the front end's parser), and independent evaluators of the
//! finite-word informative semantics and of LTL on lasso words.

#![allow(dead_code)]

use pwac::ltl::{BinOp, Letter, Ltl, LtlKind, UnOp};

/// Reads `(U p (& q (X r)))`-style prefix formulas; atoms `true`, `false` or a proposition.
pub fn sx(src: &str) -> Ltl {
    let toks: Vec<String> = src
        .replace('(', " ( ")
        .replace(')', " ) ")
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let mut pos = 0;
    let f = read(&toks, &mut pos);
    assert_eq!(pos, toks.len(), "trailing tokens in {src}");
    f
}

fn read(t: &[String], pos: &mut usize) -> Ltl {
    let tok = t[*pos].clone();
    *pos += 1;
    if tok != "(" {
        return Ltl::new(match tok.as_str() {
            "true" => LtlKind::True,
            "false" => LtlKind::False,
            p => LtlKind::Prop(p.to_string()),
        });
    }
    let op = t[*pos].clone();
    *pos += 1;
    let mut args = Vec::new();
    while t[*pos] != ")" {
        args.push(read(t, pos));
    }
    *pos += 1;
    let un = |o: UnOp, mut a: Vec<Ltl>| {
        assert_eq!(a.len(), 1, "{op} takes one argument");
        Ltl::new(LtlKind::Unary(o, Box::new(a.remove(0))))
    };
    let bin = |o: BinOp, a: Vec<Ltl>| {
        assert!(a.len() >= 2, "{op} takes two arguments");
        // n-ary & and | associate to the right.
        let mut it = a.into_iter().rev();
        let mut acc = it.next().expect("non-empty");
        for x in it {
            acc = Ltl::new(LtlKind::Binary(o, Box::new(x), Box::new(acc)));
        }
        acc
    };
    match op.as_str() {
        "!" => un(UnOp::Not, args),
        "X" => un(UnOp::Next, args),
        "F" => un(UnOp::Finally, args),
        "G" => un(UnOp::Globally, args),
        "&" => bin(BinOp::And, args),
        "|" => bin(BinOp::Or, args),
        "->" => bin(BinOp::Implies, args),
        "<->" => bin(BinOp::Equiv, args),
        "U" => bin(BinOp::Until, args),
        "R" => bin(BinOp::Release, args),
        "W" => bin(BinOp::WeakUntil, args),
        "M" => bin(BinOp::StrongRelease, args),
        o => panic!("unknown operator {o}"),
    }
}

/// The bit of proposition `p` in `props`.
fn bit(props: &[String], p: &str) -> u32 {
    props
        .iter()
        .position(|q| q == p)
        .unwrap_or_else(|| panic!("proposition {p} not in {props:?}")) as u32
}

/// The informative (finite-word, strong next) semantics of an NNF formula at position `i`,
/// `0 <= i <= |w|`, written directly from its definition.
pub fn informative(f: &Ltl, props: &[String], w: &[Letter], i: usize) -> bool {
    let n = w.len();
    let at = |f: &Ltl, j: usize| informative(f, props, w, j);
    match &f.kind {
        LtlKind::True => true,
        LtlKind::False => false,
        LtlKind::Prop(p) => i < n && (w[i] >> bit(props, p)) & 1 == 1,
        LtlKind::Unary(UnOp::Not, a) => match &a.kind {
            LtlKind::Prop(p) => i < n && (w[i] >> bit(props, p)) & 1 == 0,
            _ => panic!("not an NNF: {f}"),
        },
        LtlKind::Unary(UnOp::Next, a) => i + 1 < n && at(a, i + 1),
        LtlKind::Unary(UnOp::Finally, a) => (i..n).any(|k| at(a, k)),
        LtlKind::Binary(BinOp::And, a, b) => at(a, i) && at(b, i),
        LtlKind::Binary(BinOp::Or, a, b) => at(a, i) || at(b, i),
        LtlKind::Binary(BinOp::Until, a, b) => (i..n).any(|k| at(b, k) && (i..k).all(|j| at(a, j))),
        LtlKind::Binary(BinOp::StrongRelease, a, b) => {
            (i..n).any(|k| at(a, k) && at(b, k) && (i..k).all(|j| at(b, j)))
        }
        _ => panic!("not a co-safe NNF: {f}"),
    }
}

/// Full LTL on the lasso word `u v^ω` (v non-empty), at every position of `u v`: least fixed
/// points for `F U M`, greatest for `G R W`.
pub fn lasso(f: &Ltl, props: &[String], u: &[Letter], v: &[Letter]) -> Vec<bool> {
    let w: Vec<Letter> = u.iter().chain(v).copied().collect();
    let n = w.len();
    let succ = |i: usize| if i + 1 < n { i + 1 } else { u.len() };
    let fix = |init: bool, step: &dyn Fn(usize, &[bool]) -> bool| {
        let mut x = vec![init; n];
        for _ in 0..=n {
            x = (0..n).map(|i| step(i, &x)).collect();
        }
        x
    };
    match &f.kind {
        LtlKind::True => vec![true; n],
        LtlKind::False => vec![false; n],
        LtlKind::Prop(p) => w.iter().map(|l| (l >> bit(props, p)) & 1 == 1).collect(),
        LtlKind::Unary(op, a) => {
            let a = lasso(a, props, u, v);
            match op {
                UnOp::Not => a.iter().map(|x| !x).collect(),
                UnOp::Next => (0..n).map(|i| a[succ(i)]).collect(),
                UnOp::Finally => fix(false, &|i, x| a[i] || x[succ(i)]),
                UnOp::Globally => fix(true, &|i, x| a[i] && x[succ(i)]),
            }
        }
        LtlKind::Binary(op, a, b) => {
            let (a, b) = (lasso(a, props, u, v), lasso(b, props, u, v));
            match op {
                BinOp::And => (0..n).map(|i| a[i] && b[i]).collect(),
                BinOp::Or => (0..n).map(|i| a[i] || b[i]).collect(),
                BinOp::Implies => (0..n).map(|i| !a[i] || b[i]).collect(),
                BinOp::Equiv => (0..n).map(|i| a[i] == b[i]).collect(),
                BinOp::Until => fix(false, &|i, x| b[i] || (a[i] && x[succ(i)])),
                BinOp::WeakUntil => fix(true, &|i, x| b[i] || (a[i] && x[succ(i)])),
                BinOp::Release => fix(true, &|i, x| b[i] && (a[i] || x[succ(i)])),
                BinOp::StrongRelease => fix(false, &|i, x| b[i] && (a[i] || x[succ(i)])),
            }
        }
    }
}

/// All words of length exactly `len` over `letters` letters.
pub fn words(letters: u64, len: usize) -> Vec<Vec<Letter>> {
    let mut out = vec![Vec::new()];
    for _ in 0..len {
        out = out
            .into_iter()
            .flat_map(|w| {
                (0..letters).map(move |l| {
                    let mut w2 = w.clone();
                    w2.push(l);
                    w2
                })
            })
            .collect();
    }
    out
}
