//! Guards as small DNFs: a set of letters over `k` propositions minimised with
//! Quine–McCluskey (all prime implicants by merging cubes), then a cover of the letters by
//! essential primes, greedily completed and made irredundant. Exact prime generation is cheap
//! for the at most [`super::MAX_PROPOSITIONS`] propositions the explicit constructions allow;
//! the cover is small but not always minimum. Output order is fixed, so guards are
//! deterministic.

use super::automaton::{Guard, Literal};
use std::collections::BTreeSet;

/// A cube: the letters that agree with `value` on the bits of `care`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Cube {
    care: u32,
    value: u32,
}

impl Cube {
    fn covers(self, m: u32) -> bool {
        m & self.care == self.value
    }
    fn literals(self) -> u32 {
        self.care.count_ones()
    }
}

/// The DNF of the letters `m` (each `< 2^k`) with `member[m]` true, over variables `0..k`,
/// with variable `i` printed as proposition `props[i]`.
pub fn minimise(member: &[bool], k: usize, props: &[usize]) -> Guard {
    let full: u32 = if k == 0 { 0 } else { (1u32 << k) - 1 };
    let minterms: Vec<u32> = (0..member.len() as u32)
        .filter(|&m| member[m as usize])
        .collect();
    if minterms.is_empty() {
        return Guard(Vec::new());
    }
    if minterms.len() == member.len() {
        return Guard(vec![Vec::new()]);
    }
    let primes = prime_implicants(&minterms, full);
    let cover = cover(&minterms, &primes);
    let mut conjs: Vec<Vec<Literal>> = cover
        .into_iter()
        .map(|c| {
            (0..k)
                .filter(|&i| c.care >> i & 1 == 1)
                .map(|i| Literal {
                    prop: props[i],
                    positive: c.value >> i & 1 == 1,
                })
                .collect::<Vec<_>>()
        })
        .collect();
    for c in &mut conjs {
        c.sort();
    }
    conjs.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    Guard(conjs)
}

fn prime_implicants(minterms: &[u32], full: u32) -> Vec<Cube> {
    let mut level: BTreeSet<Cube> = minterms
        .iter()
        .map(|&m| Cube {
            care: full,
            value: m,
        })
        .collect();
    let mut primes = Vec::new();
    while !level.is_empty() {
        let mut next = BTreeSet::new();
        let mut used = BTreeSet::new();
        for &c in &level {
            let mut bits = c.care & !c.value;
            while bits != 0 {
                let b = bits & bits.wrapping_neg();
                bits &= bits - 1;
                let partner = Cube {
                    care: c.care,
                    value: c.value | b,
                };
                if level.contains(&partner) {
                    used.insert(c);
                    used.insert(partner);
                    next.insert(Cube {
                        care: c.care & !b,
                        value: c.value,
                    });
                }
            }
        }
        primes.extend(level.iter().copied().filter(|c| !used.contains(c)));
        level = next;
    }
    primes.sort_by_key(|c| (c.literals(), *c));
    primes
}

fn cover(minterms: &[u32], primes: &[Cube]) -> Vec<Cube> {
    let mut chosen: Vec<usize> = Vec::new();
    let mut covered = vec![false; minterms.len()];
    // Essential primes: the only prime covering some minterm.
    for &m in minterms {
        let mut it = primes.iter().enumerate().filter(|(_, c)| c.covers(m));
        if let (Some((i, _)), None) = (it.next(), it.next()) {
            if !chosen.contains(&i) {
                chosen.push(i);
            }
        }
    }
    let mark = |covered: &mut Vec<bool>, c: Cube| {
        for (j, &m) in minterms.iter().enumerate() {
            if c.covers(m) {
                covered[j] = true;
            }
        }
    };
    for &i in &chosen {
        mark(&mut covered, primes[i]);
    }
    // Greedy completion: most uncovered minterms, then fewer literals (primes are sorted).
    while covered.iter().any(|c| !c) {
        let gain = |c: Cube| {
            minterms
                .iter()
                .zip(&covered)
                .filter(|(&m, &cv)| !cv && c.covers(m))
                .count()
        };
        let best = (0..primes.len())
            .filter(|i| !chosen.contains(i))
            .max_by(|&a, &b| gain(primes[a]).cmp(&gain(primes[b])).then(b.cmp(&a)))
            .expect("the primes cover every minterm");
        chosen.push(best);
        mark(&mut covered, primes[best]);
    }
    // Irredundant: drop a chosen prime whose minterms the others cover, latest first.
    let mut i = chosen.len();
    while i > 0 {
        i -= 1;
        let c = primes[chosen[i]];
        let others: Vec<Cube> = chosen
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &p)| primes[p])
            .collect();
        if minterms
            .iter()
            .filter(|&&m| c.covers(m))
            .all(|&m| others.iter().any(|o| o.covers(m)))
        {
            chosen.remove(i);
        }
    }
    chosen.into_iter().map(|i| primes[i]).collect()
}
