//! Decomposition of motion matrices: PCA of postures and Gaussian-RBF least-squares models of trajectories.
//!
//! This crate owns the linear algebra of Etemad & Arya (2013): principal components of postures (paper
//! §5.2, METHOD §4) and the modelling of style features SF = stylistic − neutral by sums of M Gaussian
//! radial basis functions per DOF (paper §4, eq. 3-4, Fig. 3, Table 2; METHOD §3). It knows nothing about
//! skeletons, files or warping: it takes plain matrices whose **rows are frames (samples) and columns are
//! channels (features, DOFs)**, as ndarray views, and returns owned arrays.
//!
//! - [`Pca`] (from [`PcaParams`]): mean posture, orthonormal components sorted by variance, with
//!   deterministic signs, explained variance and its ratio over *all* components (so "how many PCs for
//!   95 %" is [`Pca::components_for`]), transform and inverse transform.
//! - [`RbfModel`] (from [`RbfModelParams`]): nested greedy selection of centres and widths, least-squares
//!   amplitudes, RMSE/DOF for every M up to the maximum (never rising with M), evaluation at any time,
//!   re-synthesis onto a neutral sequence. See the [`rbf`] module for the choices made.
//! - [`style_features`], [`rmse_table`] and [`rmse_table_of_features`]: the paper's RMSE/DOF-against-M
//!   table per style.
//!
//! Linear algebra is pure Rust ([faer](https://docs.rs/faer), run sequentially so results are the same
//! bits on any machine load) over zero-copy views of the ndarray inputs; least squares and PCA factorise
//! the data (Householder QR, SVD), never the normal equations or the covariance matrix. The `lapack`
//! feature adds `Backend::Lapack` (ndarray-linalg over the system OpenBLAS) for comparison.
//!
//! Bad data and bad parameters are errors ([`DecompError`]), never panics: library code denies clippy's
//! `unwrap_used`, `expect_used`, `panic`, `unreachable` and `indexing_slicing` (tests may use them). The two
//! dense kernels, the factorisations (`linalg`) and the greedy selection (`rbf::select`), allow indexing: their
//! indices are bounded by shapes taken at entry, and iterators there would obscure the algebra.
//!
//! ```
//! use motionstyle_decomp::{Pca, RbfModel, style_features};
//! use ndarray::Array2;
//!
//! // 40 frames × 3 channels: two independent oscillations and a mix of them
//! let walk = Array2::from_shape_fn((40, 3), |(t, c)| {
//!     let phase = t as f64 / 40.0 * std::f64::consts::TAU;
//!     [phase.sin(), (2.0 * phase).cos(), phase.sin() + 0.5 * (2.0 * phase).cos()][c]
//! });
//! let pca = Pca::params(2).fit(walk.view())?;
//! assert_eq!(pca.components_for(0.999)?, 2); // rank 2: two components carry all the variance
//! let back = pca.inverse_transform(pca.transform(walk.view())?.view())?;
//! assert!((&back - &walk).iter().all(|e| e.abs() < 1e-12));
//!
//! // a style feature with one bump, modelled with up to 4 Gaussians per DOF
//! let neutral = walk.clone();
//! let styled = &walk + &Array2::from_shape_fn((40, 3), |(t, _)| (-((t as f64 - 20.0) / 4.0).powi(2)).exp());
//! let sf = style_features(styled.view(), neutral.view())?;
//! let model = RbfModel::params(4).fit(sf.view())?;
//! let rmse = model.rmse_per_dof(); // M = 1..=4
//! assert!(rmse.windows(2).all(|w| w[1] <= w[0]));
//! let resynthesised = model.resynthesise(neutral.view())?;
//! assert_eq!(resynthesised.dim(), styled.dim());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::indexing_slicing
    )
)]
#![doc(test(attr(deny(warnings))))]

/// The checked form of a parameter type, as every learner of the workspace has one: `$params::check(self)`
/// validates once and returns `$valid`, whose `fit` trains without checking the parameters again (on any
/// number of data sets). It reads as the parameters it wraps (`Deref`).
macro_rules! checked_params {
    ($(#[$doc:meta])* $valid:ident($params:ty)) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $valid(pub(crate) $params);

        impl std::ops::Deref for $valid {
            type Target = $params;

            fn deref(&self) -> &$params {
                &self.0
            }
        }
    };
}

mod error;
mod linalg;
mod pca;
pub mod rbf;
mod sf;
mod view;

pub use error::{DecompError, Result};
pub use linalg::Backend;
pub use pca::{Pca, PcaParams, ValidPcaParams};
pub use rbf::{MAX_RBF, RbfModel, RbfModelParams, RbfTerm, Sharing, ValidRbfModelParams};
pub use sf::{RmseTable, SfPair, rmse_table, rmse_table_of_features, style_features};
