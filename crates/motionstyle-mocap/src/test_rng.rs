//! A 64-bit linear congruential generator (Knuth's MMIX constants): the unit tests' reproducible inputs.

/// The generator's successive states from `seed` (the first call gives the state after one step).
pub(crate) fn lcg(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        state
    }
}
