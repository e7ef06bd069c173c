//! Guards as small DNFs: the set of letters over `k` propositions (a truth table) turned into
//! an irredundant sum of prime cubes by the Minato–Morreale recursion (ISOP): split on the
//! highest variable the function depends on, cover the minterms that need `!x` and those that
//! need `x`, then cover what is left by cubes without `x`. Truth tables are bit vectors over
//! all `2^k` letters (at most [`super::MAX_PROPOSITIONS`] variables), so every step is a few
//! word operations. The result is small though not always minimum, and deterministic.

use super::automaton::{Guard, Literal};

/// A truth table over all `2^k` letters, bit `l` of the vector for letter `l`.
pub(crate) type Table = Vec<u64>;

/// The literal tables for `k` variables, shared by all guards of an automaton.
pub(crate) struct Ctx {
    k: usize,
    words: usize,
    ones: Table,
    /// `var[x]`: the table of the literal `x`.
    var: Vec<Table>,
}

/// A cube as (care mask, value) over the variables.
type Cube = (u32, u32);

impl Ctx {
    /// The context for `k` variables.
    pub(crate) fn new(k: usize) -> Ctx {
        let bits = 1usize << k;
        let words = bits.div_ceil(64);
        let mut ones = vec![u64::MAX; words];
        if bits < 64 {
            ones[0] = (1u64 << bits) - 1;
        }
        let var = (0..k)
            .map(|x| {
                let mut t = vec![0u64; words];
                for l in 0..bits {
                    if l >> x & 1 == 1 {
                        t[l / 64] |= 1 << (l % 64);
                    }
                }
                t
            })
            .collect();
        Ctx {
            k,
            words,
            ones,
            var,
        }
    }

    /// The cofactors `f|x=0` and `f|x=1`, as tables that do not depend on `x`.
    fn cofactors(&self, f: &Table, x: usize) -> (Table, Table) {
        let (mut f0, mut f1) = (vec![0u64; self.words], vec![0u64; self.words]);
        if x < 6 {
            let sh = 1u32 << x;
            // The literal's pattern repeats in every word.
            let m1 = self.var[x][0];
            for i in 0..self.words {
                let lo = f[i] & !m1;
                let hi = f[i] & m1;
                f0[i] = (lo | lo << sh) & self.ones[i];
                f1[i] = (hi | hi >> sh) & self.ones[i];
            }
        } else {
            let s = 1usize << (x - 6);
            for i in 0..self.words {
                if i & s == 0 {
                    f0[i] = f[i];
                    f0[i + s] = f[i];
                    f1[i] = f[i + s];
                    f1[i + s] = f[i + s];
                }
            }
        }
        (f0, f1)
    }

    /// Irredundant cover of some function between `lo` and `hi` (`lo ⊆ hi`), using variables
    /// below `top`; returns the cubes and the function they cover.
    fn isop(&self, lo: &Table, hi: &Table, top: usize) -> (Vec<Cube>, Table) {
        if lo.iter().all(|&w| w == 0) {
            return (Vec::new(), vec![0; self.words]);
        }
        if hi == &self.ones {
            return (vec![(0, 0)], self.ones.clone());
        }
        let mut x = top;
        let (l0, l1, h0, h1) = loop {
            // `lo` is not empty and `hi` is not full, so they depend on some variable.
            x -= 1;
            let (l0, l1) = self.cofactors(lo, x);
            let (h0, h1) = self.cofactors(hi, x);
            if l0 != l1 || h0 != h1 {
                break (l0, l1, h0, h1);
            }
        };
        let and_not =
            |a: &Table, b: &Table| -> Table { a.iter().zip(b).map(|(p, q)| p & !q).collect() };
        let (c0, r0) = self.isop(&and_not(&l0, &h1), &h0, x);
        let (c1, r1) = self.isop(&and_not(&l1, &h0), &h1, x);
        let rest: Table = and_not(&l0, &r0)
            .iter()
            .zip(and_not(&l1, &r1))
            .map(|(a, b)| a | b)
            .collect();
        let both: Table = h0.iter().zip(&h1).map(|(a, b)| a & b).collect();
        let (cs, rs) = self.isop(&rest, &both, x);
        let bit = 1u32 << x;
        let mut cubes: Vec<Cube> = c0.into_iter().map(|(c, v)| (c | bit, v)).collect();
        cubes.extend(c1.into_iter().map(|(c, v)| (c | bit, v | bit)));
        cubes.extend(cs);
        let xv = &self.var[x];
        let covered = (0..self.words)
            .map(|i| (r0[i] & !xv[i]) | (r1[i] & xv[i]) | rs[i])
            .collect();
        (cubes, covered)
    }

    /// An empty table.
    pub(crate) fn empty(&self) -> Table {
        vec![0; self.words]
    }
}

/// Sets letter `l` in table `t`.
pub(crate) fn set(t: &mut Table, l: usize) {
    t[l / 64] |= 1 << (l % 64);
}

/// The DNF of the letters `l` (each `< 2^k`) with `member[l]` true, over variables `0..k`,
/// with variable `i` printed as proposition `props[i]`.
#[cfg(test)]
fn minimise(member: &[bool], k: usize, props: &[usize]) -> Guard {
    let ctx = Ctx::new(k);
    let mut f = ctx.empty();
    for (l, _) in member.iter().enumerate().filter(|(_, &m)| m) {
        set(&mut f, l);
    }
    minimise_table(&ctx, &f, props)
}

/// The DNF of the letters of table `f`, variable `i` printed as proposition `props[i]`.
pub(crate) fn minimise_table(ctx: &Ctx, f: &Table, props: &[usize]) -> Guard {
    let k = ctx.k;
    let (cubes, _) = ctx.isop(f, f, k);
    let mut conjs: Vec<Vec<Literal>> = cubes
        .into_iter()
        .map(|(care, value)| {
            let mut c: Vec<Literal> = (0..k)
                .filter(|&i| care >> i & 1 == 1)
                .map(|i| Literal {
                    prop: props[i],
                    positive: value >> i & 1 == 1,
                })
                .collect();
            c.sort();
            c
        })
        .collect();
    conjs.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    Guard(conjs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every function of up to 3 variables, and random ones of 7 and 9: the DNF holds on
    /// exactly the member letters, and no cube can be dropped.
    #[test]
    fn isop_covers_exactly_and_irredundantly() {
        let mut cases: Vec<(usize, Vec<bool>)> = Vec::new();
        for k in 0..=3usize {
            let n = 1usize << k;
            for f in 0..(1u32 << n) {
                cases.push((k, (0..n).map(|l| f >> l & 1 == 1).collect()));
            }
        }
        let mut seed = 0x1234_5678_9abc_def0u64;
        for k in [7usize, 9] {
            for _ in 0..20 {
                let member = (0..1usize << k)
                    .map(|_| {
                        seed ^= seed << 13;
                        seed ^= seed >> 7;
                        seed ^= seed << 17;
                        seed.is_multiple_of(3)
                    })
                    .collect();
                cases.push((k, member));
            }
        }
        for (k, member) in cases {
            let props: Vec<usize> = (0..k).collect();
            let g = minimise(&member, k, &props);
            for (l, &m) in member.iter().enumerate() {
                assert_eq!(g.holds(l as u64), m, "k={k} letter {l}: {g:?}");
            }
            for i in 0..g.0.len() {
                let mut h = g.clone();
                h.0.remove(i);
                assert!(
                    (0..member.len()).any(|l| h.holds(l as u64) != member[l]),
                    "cube {i} of {g:?} is redundant"
                );
            }
        }
    }
}
