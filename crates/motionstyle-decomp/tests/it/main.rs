//! Integration tests of motionstyle-decomp: PCA, RBF trajectory models, style features, backends, real data.

mod hostile;
mod pca;
mod rbf;
mod real_data;
mod sf;

#[cfg(feature = "lapack")]
mod backends;

use ndarray::Array2;

/// A small deterministic generator (splitmix64) so test data are the same bits on every run.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// rows × cols with independent columns of decreasing scale (so the spectrum is well separated),
    /// mixed by a fixed rotation-like matrix and offset by a large mean.
    pub fn correlated(&mut self, rows: usize, cols: usize) -> Array2<f64> {
        let latent = Array2::from_shape_fn((rows, cols), |(_, j)| {
            self.uniform() * 10.0 / (1.0 + j as f64).powf(1.5)
        });
        let mix = Array2::from_shape_fn((cols, cols), |(i, j)| {
            if i == j { 1.0 } else { 0.3 * self.uniform() }
        });
        let mut x = latent.dot(&mix);
        for (j, mut c) in x.columns_mut().into_iter().enumerate() {
            c += 40.0 * j as f64 - 90.0;
        }
        x
    }
}
