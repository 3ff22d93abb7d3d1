//! Inputs shared by the benches: seeded random walks (frames × channels), built outside the timed closures.

use ndarray::Array2;

/// A deterministic random walk per channel (an LCG, so the benches need no RNG dependency).
pub fn walk(n: usize, ch: usize, seed: u64) -> Array2<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut x = Array2::zeros((n, ch));
    for c in 0..ch {
        let mut v = 0.0;
        for i in 0..n {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            v += (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            x[[i, c]] = v;
        }
    }
    x
}
