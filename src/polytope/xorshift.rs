//! Uniform numbers from a seed (xorshift64): the same sequence on every machine and thread
//! count. The sampled coverage draws its points with it, and the geometry's tests their
//! random sets.

/// The next number in [0, 1) of the sequence whose state is `state`.
pub(crate) fn next_unit(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Uniform numbers in [0, 1) from `seed`.
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || next_unit(&mut state)
}
