//! Polytopes stored once: a pool that hands out one shared copy of each distinct polytope,
//! distinct by its exact bits (shape, every entry of `A` and `b`).
//!
//! The transitions of an abstraction carry input sets, and most of them repeat: with
//! translation-invariant dynamics the input set of `X^j → X^k` depends only on the offset of
//! the two cells, and every transition that any input takes has U itself. Keeping one copy per
//! distinct set makes a stored transition an index and a pointer instead of two heap-allocated
//! matrices (issue 21's compact transitions; the abstraction's memory estimate counts it so).
//! Equal bits give the same polytope, so sharing changes no answer, whichever thread asks
//! first.

use super::Polytope;
use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

/// A pool of shared polytopes, safe to use from several threads.
#[derive(Debug, Default)]
pub struct SharedPolytopes {
    inner: Mutex<Pool>,
}

/// The pool's two maps. A large build shares hundreds of thousands of distinct input sets,
/// so an entry of the first map is a hash and a pointer (16 bytes), not a bucket `Vec` (32
/// bytes and an allocation of its own): peak heap of pola2013 at order 6, 98 MB in the pool
/// with buckets.
#[derive(Debug, Default)]
struct Pool {
    /// The first polytope shared of each hash.
    first: HashMap<u64, Arc<Polytope>>,
    /// The (rare) further distinct polytopes of a hash already in `first`.
    more: HashMap<u64, Vec<Arc<Polytope>>>,
}

impl SharedPolytopes {
    /// An empty pool.
    pub fn new() -> SharedPolytopes {
        SharedPolytopes::default()
    }

    /// The pool's copy of `p`: the one already stored if a polytope with the same bits was
    /// shared before, else `p` itself, now stored.
    pub fn share(&self, p: Polytope) -> Arc<Polytope> {
        let h = bits_hash(&p);
        self.share_as(p, h)
    }

    /// [`SharedPolytopes::share`] with the hash given (the tests force collisions with it).
    fn share_as(&self, p: Polytope, h: u64) -> Arc<Polytope> {
        // A panic elsewhere cannot leave a bucket half-written (pushes are whole), so a
        // poisoned lock still guards a valid map.
        let mut pool = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        let Pool { first, more } = &mut *pool;
        let q = match first.entry(h) {
            Entry::Vacant(slot) => return Arc::clone(slot.insert(Arc::new(p))),
            Entry::Occupied(slot) => slot.into_mut(),
        };
        if same_bits(q, &p) {
            return Arc::clone(q);
        }
        let bucket = more.entry(h).or_default();
        if let Some(q) = bucket.iter().find(|q| same_bits(q, &p)) {
            return Arc::clone(q);
        }
        let q = Arc::new(p);
        bucket.push(Arc::clone(&q));
        q
    }

    /// Lets go of the polytopes that only the pool still holds (no one it handed them to
    /// keeps a copy), so a pool that lives through many changes holds what is in use.
    pub fn prune(&self) {
        let mut pool = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        let Pool { first, more } = &mut *pool;
        more.retain(|_, bucket| {
            bucket.retain(|q| Arc::strong_count(q) > 1);
            !bucket.is_empty()
        });
        first.retain(|h, q| {
            if Arc::strong_count(q) > 1 {
                return true;
            }
            // A hash whose first copy goes keeps its further ones: one moves up.
            match more.get_mut(h) {
                Some(bucket) => {
                    *q = bucket.swap_remove(0);
                    if bucket.is_empty() {
                        more.remove(h);
                    }
                    true
                }
                None => false,
            }
        });
    }

    /// How many distinct polytopes the pool holds.
    pub fn len(&self) -> usize {
        let pool = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        pool.first.len() + pool.more.values().map(Vec::len).sum::<usize>()
    }

    /// Whether the pool holds none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// FNV-1a over the shape and the bits of every entry.
pub(crate) fn bits_hash(p: &Polytope) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    let mut eat = |w: u64| {
        for byte in w.to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(PRIME);
        }
    };
    eat(p.a().nrows() as u64);
    eat(p.a().ncols() as u64);
    for v in p.a().iter().chain(p.b().iter()) {
        eat(v.to_bits());
    }
    h
}

/// Equal shape and equal bits in every entry (so `-0.0` and `0.0` differ, and a NaN equals
/// itself: the test is of representation, not of value).
pub(crate) fn same_bits(p: &Polytope, q: &Polytope) -> bool {
    p.a().shape() == q.a().shape()
        && p.b().len() == q.b().len()
        && p.a()
            .iter()
            .zip(q.a().iter())
            .chain(p.b().iter().zip(q.b().iter()))
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(lo: f64, hi: f64) -> Polytope {
        Polytope::from_box(&[lo], &[hi]).expect("a box")
    }

    #[test]
    fn equal_bits_share_one_copy_and_different_ones_do_not() {
        let pool = SharedPolytopes::new();
        let a = pool.share(interval(-1.0, 1.0));
        let b = pool.share(interval(-1.0, 1.0));
        let c = pool.share(interval(-1.0, 0.5));
        assert!(Arc::ptr_eq(&a, &b));
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(*c, interval(-1.0, 0.5));
        assert_eq!(pool.len(), 2);
        // A value that differs in the last bit is another polytope.
        let d = pool.share(interval(-1.0, f64::from_bits(1.0f64.to_bits() - 1)));
        assert!(!Arc::ptr_eq(&a, &d));
        assert_eq!(pool.len(), 3);
        // Only the copies no one else holds are let go.
        drop((b, d));
        pool.prune();
        assert_eq!(pool.len(), 2);
        drop(a);
        pool.prune();
        assert_eq!(pool.len(), 1);
        assert!(Arc::ptr_eq(&c, &pool.share(interval(-1.0, 0.5))));
    }

    #[test]
    fn distinct_polytopes_of_one_hash_are_kept_apart_and_pruned_one_by_one() {
        let pool = SharedPolytopes::new();
        let a = pool.share_as(interval(0.0, 1.0), 7);
        let b = pool.share_as(interval(0.0, 2.0), 7);
        let c = pool.share_as(interval(0.0, 3.0), 7);
        assert_eq!(pool.len(), 3);
        assert!(Arc::ptr_eq(&b, &pool.share_as(interval(0.0, 2.0), 7)));
        assert!(!Arc::ptr_eq(&a, &b) && !Arc::ptr_eq(&b, &c));
        // The first copy of the hash goes; the others stay and are still found.
        drop(a);
        pool.prune();
        assert_eq!(pool.len(), 2);
        assert!(Arc::ptr_eq(&b, &pool.share_as(interval(0.0, 2.0), 7)));
        assert!(Arc::ptr_eq(&c, &pool.share_as(interval(0.0, 3.0), 7)));
        let a = pool.share_as(interval(0.0, 1.0), 7);
        assert_eq!(pool.len(), 3);
        drop((a, c));
        pool.prune();
        assert_eq!(pool.len(), 1);
        assert!(Arc::ptr_eq(&b, &pool.share_as(interval(0.0, 2.0), 7)));
    }
}
