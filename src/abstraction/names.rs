//! Stable state names (docs/formats.md, "State names"): every cell of X_M is named after
//! where it comes from, so that a cell keeps its name when unrelated cells appear or vanish,
//! and a reviewer reading a diff of the emitted files sees which cells changed.
//!
//! - A cell of X_0 is `MODE{R1,R2,…}` — its mode and the regions that contain it, in
//!   declaration order — with `#k` appended when the same mode and valuation hold several
//!   cells (k = 1, 2, … in the canonical geometric order *of that group only*).
//! - A cell of X_{M+1} is a piece of `Split(Y_j ∩ Pre_i(Y_k))`, a subset of its parent `Y_j`:
//!   it is named `PARENT/ssss`, where `ssss` ([`SEGMENT_LEN`] base-32 characters) is a hash
//!   of the piece's own quantized geometry (the key that already de-duplicates cells). The
//!   segment depends on nothing but the piece itself, so siblings, cousins and unrelated
//!   cells can come and go without renaming it; a name has one segment per order, so its
//!   length does not grow with the number of cells.
//! - A cell that arises from several parents (X_M is a set) takes the smallest of its
//!   candidate names; two different pieces whose names coincide (a hash collision between
//!   siblings, about once in 10⁵ sibling pairs) get `'1`, `'2`, … in the order of their keys,
//!   which involves only the colliding pieces.
//! - The remainder state, when there is one, is [`REMAINDER_NAME`]: braces never occur in an
//!   identifier, so no cell is called that.

use std::collections::BTreeMap;

/// The name of the remainder state `X \ ∪X_M` (no geometry).
pub const REMAINDER_NAME: &str = "remainder";

/// Characters per path segment: 25 bits of hash, so that siblings collide rarely (the
/// suffix of [`make_unique`] keeps names unique when they do) while a name at order 4 stays
/// about 30 characters long.
pub const SEGMENT_LEN: usize = 5;

/// Crockford's base-32 alphabet in lower case (no `i`, `l`, `o`, `u`: nothing to misread).
const ALPHABET: &[u8; 32] = b"0123456789abcdefghjkmnpqrstvwxyz";

/// The name of an X_0 cell without its piece index: `MODE{R1,R2}`.
pub fn initial_name(mode: &str, regions: &[&str]) -> String {
    format!("{mode}{{{}}}", regions.join(","))
}

use crate::document::fnv1a;

/// The path segment of a piece: [`fnv1a`] of its key (little-endian bytes), folded to
/// `5 * SEGMENT_LEN` bits, in base 32.
pub fn segment(key: &[i64]) -> String {
    let h = fnv1a(key.iter().flat_map(|v| v.to_le_bytes()));
    // Fold the high bits in: FNV's low bits mix less well.
    let bits = 5 * SEGMENT_LEN as u32;
    let mut x = h ^ (h >> bits) ^ (h >> (2 * bits));
    let mut out = vec![0u8; SEGMENT_LEN];
    for slot in out.iter_mut().rev() {
        *slot = ALPHABET[(x & 31) as usize];
        x >>= 5;
    }
    String::from_utf8(out).unwrap_or_default()
}

/// The name of a piece of a Bisim set of `parent`.
pub fn child_name(parent: &str, key: &[i64]) -> String {
    format!("{parent}/{}", segment(key))
}

/// Makes the names unique: every group of cells that share a name (with different keys) gets
/// `'1`, `'2`, … in the order of the keys; single names are left alone. `cells` holds
/// `(name, key)` pairs; returns the final names in the same order.
pub fn make_unique(cells: &[(String, &[i64])]) -> Vec<String> {
    let mut groups: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, (name, _)) in cells.iter().enumerate() {
        groups.entry(name.as_str()).or_default().push(i);
    }
    let mut out: Vec<String> = cells.iter().map(|(n, _)| n.clone()).collect();
    for (name, mut idx) in groups {
        if idx.len() < 2 {
            continue;
        }
        idx.sort_by(|&a, &b| cells[a].1.cmp(cells[b].1));
        for (k, i) in idx.into_iter().enumerate() {
            out[i] = format!("{name}'{}", k + 1);
        }
    }
    out
}

/// Names the cells of X_0: `(mode name, region names)` per cell, with cells already in the
/// canonical geometric order; the cells of a group that shares mode and valuation are
/// numbered `#1`, `#2`, … in that order.
pub fn initial_names(cells: &[(String, Vec<String>)]) -> Vec<String> {
    let base: Vec<String> = cells
        .iter()
        .map(|(m, rs)| {
            let rs: Vec<&str> = rs.iter().map(String::as_str).collect();
            initial_name(m, &rs)
        })
        .collect();
    let mut count: BTreeMap<&str, usize> = BTreeMap::new();
    for b in &base {
        *count.entry(b.as_str()).or_default() += 1;
    }
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    base.iter()
        .map(|b| {
            if count[b.as_str()] == 1 {
                b.clone()
            } else {
                let k = seen.entry(b.as_str()).or_default();
                *k += 1;
                format!("{b}#{k}")
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_have_fixed_length_and_alphabet() {
        for key in [vec![], vec![0], vec![1, -2, 3], vec![i64::MAX, i64::MIN]] {
            let s = segment(&key);
            assert_eq!(s.len(), SEGMENT_LEN);
            assert!(s.bytes().all(|c| ALPHABET.contains(&c)), "{s}");
        }
    }

    #[test]
    fn segments_depend_on_the_key_only() {
        assert_eq!(segment(&[4, 5, 6]), segment(&[4, 5, 6]));
        assert_ne!(segment(&[4, 5, 6]), segment(&[4, 5, 7]));
        assert_ne!(segment(&[4, 5, 6]), segment(&[6, 5, 4]));
    }

    #[test]
    fn collisions_get_suffixes_in_key_order() {
        let (k1, k2, k3) = (vec![2i64], vec![1i64], vec![3i64]);
        let cells = vec![
            ("a/x".to_string(), k1.as_slice()),
            ("a/x".to_string(), k2.as_slice()),
            ("a/y".to_string(), k3.as_slice()),
        ];
        assert_eq!(make_unique(&cells), vec!["a/x'2", "a/x'1", "a/y"]);
    }

    #[test]
    fn initial_names_number_only_shared_valuations() {
        let cells = vec![
            ("m1".to_string(), vec!["X1".to_string()]),
            ("m4".to_string(), vec![]),
            ("m4".to_string(), vec!["X4".to_string(), "G".to_string()]),
            ("m4".to_string(), vec![]),
        ];
        assert_eq!(
            initial_names(&cells),
            vec!["m1{X1}", "m4{}#1", "m4{X4,G}", "m4{}#2"]
        );
    }
}
