//! Stable state names (docs/formats.md, "State names"): every cell of X_M is named after
//! itself — its mode, its labels and its polytope — and after nothing else, so that a cell
//! whose polytope, mode and labels an edit leaves alone keeps its name, whatever the edit did
//! to the other cells, to the build order or to the cell's ancestors, and a cell of A_3 that
//! is still a cell of A_4 has the same name in both.
//!
//! - A cell is `GROUP/ssssssssss`: `GROUP` is `MODE{R1,R2,…}` ([`group_name`]: its mode and
//!   the regions that contain it, in declaration order), and `ssssssssss` ([`SEGMENT_LEN`]
//!   base-32 characters) a hash of its vertices snapped to a grid per axis ([`Namer`]: a
//!   decade of X's width on that axis times `10^-NAME_DIGITS`), sorted. The snapping makes the
//!   name blind to the rounding noise of the clips that produced the vertices (they differ in
//!   the last bits when the cell was cut along another path), and the sort to the order of
//!   the vertices.
//! - Two different cells of one group whose names coincide (a hash collision, or vertices
//!   that agree on the grid but not on the construction's finer key) get `'1`, `'2`, … in the
//!   order of their keys ([`make_unique`]), which involves only the colliding cells. With 50
//!   bits of hash that is about once in 200 000 files of 10⁵ cells of one group.
//! - The remainder state, when there is one, is [`REMAINDER_NAME`]: braces never occur in an
//!   identifier, so no cell is called that.

use crate::document::fnv1a;
use std::collections::BTreeMap;

/// The name of the remainder state `X \ ∪X_M` (no geometry).
pub const REMAINDER_NAME: &str = "remainder";

/// Characters of the hash segment: 50 bits, so that the cells of one group collide rarely
/// even by the hundred thousand (the suffix of [`make_unique`] keeps names unique when they
/// do).
pub const SEGMENT_LEN: usize = 10;

/// Digits of the name grid below the decade of X's width on each axis: vertices that agree
/// to about `10^-NAME_DIGITS` of X's width are one for the name. Coarse enough that the
/// clipping noise (about 1e-15 relative) almost never crosses a grid line, fine enough that
/// the cells of any order the construction reaches stay apart.
pub const NAME_DIGITS: i32 = 6;

/// Crockford's base-32 alphabet in lower case (no `i`, `l`, `o`, `u`: nothing to misread).
const ALPHABET: &[u8; 32] = b"0123456789abcdefghjkmnpqrstvwxyz";

/// The group of a cell: `MODE{R1,R2}`, its mode and the regions that contain it.
pub fn group_name(mode: &str, regions: &[&str]) -> String {
    format!("{mode}{{{}}}", regions.join(","))
}

/// The group part of a cell's name (everything before the hash segment).
pub fn group_of(name: &str) -> &str {
    name.split('/').next().unwrap_or(name)
}

/// Names cells from their vertices, on a grid fixed by X's bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct Namer {
    /// The grid step per axis.
    step: Vec<f64>,
}

impl Namer {
    /// The namer of a system whose X has the bounding box `lo..hi`: per axis, the step is
    /// `10^(⌊log10 width⌋ - NAME_DIGITS)` — a power of ten, so that it does not move when an
    /// edit changes X's width by less than a decade, and so that decimal coordinates such as
    /// `0.25` fall on grid points, not between them.
    pub fn new(lo: &[f64], hi: &[f64]) -> Namer {
        let step = lo
            .iter()
            .zip(hi)
            .map(|(l, h)| {
                let w = (h - l).abs();
                let decade = if w.is_finite() && w > 0.0 {
                    w.log10().floor()
                } else {
                    0.0
                };
                10f64.powf(decade - f64::from(NAME_DIGITS))
            })
            .collect();
        Namer { step }
    }

    /// The vertices on the grid, sorted and without duplicates, flattened.
    pub fn snapped(&self, vertices: &[Vec<f64>]) -> Vec<i64> {
        let mut pts: Vec<Vec<i64>> = vertices
            .iter()
            .map(|v| {
                v.iter()
                    .zip(&self.step)
                    .map(|(x, s)| {
                        let q = (x / s).round();
                        // -0 and 0 are one point.
                        if q == 0.0 {
                            0
                        } else {
                            q as i64
                        }
                    })
                    .collect()
            })
            .collect();
        pts.sort();
        pts.dedup();
        pts.concat()
    }

    /// The hash segment of a polytope given by its vertices.
    pub fn segment(&self, vertices: &[Vec<f64>]) -> String {
        let h = fnv1a(self.snapped(vertices).iter().flat_map(|v| v.to_le_bytes()));
        encode(mix(h))
    }

    /// The name of a cell: `GROUP/segment`.
    pub fn name(&self, group: &str, vertices: &[Vec<f64>]) -> String {
        format!("{group}/{}", self.segment(vertices))
    }
}

/// The finaliser of SplitMix64: FNV's high bits mix poorly, and the segment keeps the low 50.
/// (Also the output function of the unit tests' SplitMix64 streams.)
pub(crate) fn mix(mut x: u64) -> u64 {
    x ^= x >> 30;
    x = x.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 27;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The low `5 * SEGMENT_LEN` bits of `x` in base 32, most significant first.
fn encode(mut x: u64) -> String {
    let mut out = vec![0u8; SEGMENT_LEN];
    for slot in out.iter_mut().rev() {
        *slot = ALPHABET[(x & 31) as usize];
        x >>= 5;
    }
    String::from_utf8(out).unwrap_or_default()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Namer {
        Namer::new(&[-2.0, 0.0], &[2.0, 30.0])
    }

    #[test]
    fn segments_have_fixed_length_and_alphabet() {
        for v in [
            vec![],
            vec![vec![0.0, 0.0]],
            vec![vec![1.0, -2.0], vec![3.0, 4.0]],
        ] {
            let s = unit().segment(&v);
            assert_eq!(s.len(), SEGMENT_LEN);
            assert!(s.bytes().all(|c| ALPHABET.contains(&c)), "{s}");
        }
    }

    #[test]
    fn the_grid_is_a_decade_of_each_axis() {
        // Widths 4 and 30: steps 1e-6 and 1e-5.
        let n = unit();
        assert_eq!(n.snapped(&[vec![0.25, 0.25]]), vec![250_000, 25_000]);
        assert_eq!(n.snapped(&[vec![-0.0, 1e-7]]), vec![0, 0]);
    }

    #[test]
    fn names_ignore_vertex_order_duplicates_and_noise() {
        let n = unit();
        let a = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.3, 2.0]];
        let b = vec![
            vec![0.3 + 1e-13, 2.0 - 1e-13],
            vec![1.0, 0.0],
            vec![0.0, 0.0],
            vec![1.0 - 1e-14, 0.0],
        ];
        assert_eq!(n.name("m{R}", &a), n.name("m{R}", &b));
        let c = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.3, 2.1]];
        assert_ne!(n.name("m{R}", &a), n.name("m{R}", &c));
        assert_ne!(n.name("m{R}", &a), n.name("m{}", &a));
        assert_eq!(group_of(&n.name("m{R,S}", &a)), "m{R,S}");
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
}
