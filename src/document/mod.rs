//! The typed JSON documents `pwac compile` writes (docs/formats.md): one serde struct per
//! record of `pwac-controller`, `pwac-automaton` and the lowered system that the abstraction and
//! the controller embed. The writers (`emit`) fill them, the readers (`simulate`'s replay,
//! `pwac export c`) parse them, and `tests/outputs.rs` holds them against `schemas/`: every
//! field of a struct is a property of its schema object and the other way round.
//!
//! This module is plain data: it knows no polytope and no model, so that any layer may read a
//! file. Floats are [`Num`]: rounded to [`FLOAT_DECIMALS`] places when written, so the bytes of
//! a file do not depend on the last bits of a solver.

pub mod abstraction;
pub mod automaton;
pub mod changes;
pub mod controller;
pub mod system;

pub use abstraction::ChoiceDoc;
pub use abstraction::{
    AbstractionDoc, AbstractionFingerprintDoc, OrderRowDoc, RoundRowDoc, StateDoc, TransitionDoc,
};
pub use automaton::{AutomatonDoc, AutomatonEdgeDoc, AutomatonStateDoc};
pub use controller::{
    BuildDoc, CellDoc, ControllerDoc, EntryDoc, FingerprintDoc, RefineDoc, SettingsDoc, SplitDoc,
    StateRef, SEMANTICS_GAME, SEMANTICS_PAPER,
};
pub use system::{ContinuousDoc, DiscreteInputDoc, ModeDoc, RegionDoc, SampleDoc, SystemDoc};

use serde::{Deserialize, Serialize, Serializer};

/// Decimal places kept for every float written to JSON, so that the output is byte-stable
/// across platforms, thread counts and last-bit differences of the LP solver.
pub const FLOAT_DECIMALS: i32 = 9;

/// A float of a document. Written rounded to [`FLOAT_DECIMALS`] places, `-0` as `0`, and an
/// integral value without a fraction (`3`, not `3.0`); read as any JSON number.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(transparent)]
pub struct Num(pub f64);

impl Num {
    /// The value as written: rounded to [`FLOAT_DECIMALS`] places, `-0` as `0`.
    pub fn rounded(self) -> f64 {
        let scale = 10f64.powi(FLOAT_DECIMALS);
        let r = (self.0 * scale).round() / scale;
        if r == 0.0 {
            0.0
        } else {
            r
        }
    }
}

/// Integral floats below this magnitude are written as JSON integers (beyond, `i64` and the
/// float's precision part ways).
const INTEGRAL_BOUND: f64 = 1e15;

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let r = self.rounded();
        if r.fract() == 0.0 && r.abs() < INTEGRAL_BOUND {
            s.serialize_i64(r as i64)
        } else {
            s.serialize_f64(r)
        }
    }
}

/// Floats of a document.
pub fn nums(xs: impl IntoIterator<Item = f64>) -> Vec<Num> {
    xs.into_iter().map(Num).collect()
}

/// A matrix as its rows.
pub type MatrixDoc = Vec<Vec<Num>>;

/// A polytope `{x : A x <= b}`: one row of `A` per inequality.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolytopeDoc {
    /// The rows' normals.
    #[serde(rename = "A")]
    pub a: MatrixDoc,
    /// The right-hand sides.
    pub b: Vec<Num>,
}

impl PolytopeDoc {
    /// The rows as plain floats (`A`, `b`).
    pub fn rows(&self) -> (Vec<Vec<f64>>, Vec<f64>) {
        (
            self.a
                .iter()
                .map(|r| r.iter().map(|x| x.0).collect())
                .collect(),
            self.b.iter().map(|x| x.0).collect(),
        )
    }
}

/// A set of inputs computed by pwac (an exit, a transition's input set, a controller's allowed
/// inputs): a box as one interval `[lo, hi]` per input (`{"box": [[lo, hi], …]}`), which is
/// every such set of a one-input system, or any other polytope as its rows (`{"A", "b"}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InputSetDoc {
    /// `lo_i <= u_i <= hi_i` for every input `i`.
    Box(BoxDoc),
    /// `{u : A u <= b}`.
    Rows(PolytopeDoc),
}

/// A box: one interval `[lo, hi]` per coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDoc {
    /// The intervals, one per coordinate.
    #[serde(rename = "box")]
    pub intervals: Vec<[Num; 2]>,
}

impl InputSetDoc {
    /// The set's rows (`A`, `b`). A box gives, per coordinate in order, `u_i <= hi` then
    /// `-u_i <= -lo`.
    pub fn rows(&self) -> (Vec<Vec<f64>>, Vec<f64>) {
        match self {
            Self::Rows(p) => p.rows(),
            Self::Box(bx) => {
                let n = bx.intervals.len();
                let mut a = Vec::with_capacity(2 * n);
                let mut b = Vec::with_capacity(2 * n);
                for (i, [lo, hi]) in bx.intervals.iter().enumerate() {
                    let mut up = vec![0.0; n];
                    up[i] = 1.0;
                    let mut down = vec![0.0; n];
                    down[i] = -1.0;
                    a.push(up);
                    b.push(hi.0);
                    a.push(down);
                    b.push(-lo.0);
                }
                (a, b)
            }
        }
    }
}

/// FNV-1a, 64 bits: fixed by its definition (unlike `std::hash`, which may change between
/// Rust releases), so names and fingerprints are the same with every toolchain.
pub fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    for byte in bytes {
        h ^= u64::from(byte);
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// The fingerprint of a document part: [`fnv1a`] of its compact JSON (keys sorted, floats
/// rounded as written), as 16 hex digits. Two parts that would be written alike have the
/// same fingerprint.
pub fn fingerprint_of<T: Serialize>(part: &T) -> String {
    // A Value sorts its keys (serde_json without `preserve_order`): the text is canonical.
    let text = serde_json::to_value(part)
        .map(|v| v.to_string())
        .unwrap_or_default();
    format!("{:016x}", fnv1a(text.bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published FNV-1a test vectors: a change of the hash would rename every cell of
    /// every committed output (`abstraction::names`) and change every fingerprint.
    #[test]
    fn the_hash_is_fnv1a() {
        assert_eq!(fnv1a(*b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(*b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(*b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn numbers_are_written_rounded_and_integral_without_fraction() {
        let text = |x: f64| serde_json::to_string(&Num(x)).unwrap_or_default();
        assert_eq!(text(3.0), "3");
        assert_eq!(text(-0.0), "0");
        assert_eq!(text(-1e-12), "0");
        assert_eq!(text(0.1234567894), "0.123456789");
        assert_eq!(text(2.5), "2.5");
        assert_eq!(text(1e16), "1e+16");
    }

    #[test]
    fn a_fingerprint_ignores_key_order_and_last_bits() {
        let a = serde_json::json!({"x": Num(0.1 + 0.2), "y": 1});
        let b = serde_json::json!({"y": 1, "x": Num(0.3)});
        assert_eq!(fingerprint_of(&a), fingerprint_of(&b));
        assert_ne!(
            fingerprint_of(&a),
            fingerprint_of(&serde_json::json!({"x": 0.4, "y": 1}))
        );
    }
}
