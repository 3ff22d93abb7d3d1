//! Time warping on matrices: correlation optimised warping (COW/CoTW), dynamic time warping (DTW), reference
//! selection and the alignment of whole data sets (paper §5.1; METHOD §2).
//!
//! This crate owns the temporal alignment step of the method and nothing else: it takes plain matrices — rows
//! are frames, columns are channels — and knows nothing of skeletons or files.
//!
//! - [`Cow`] — correlation optimised warping after `cow.m` (Tomasi, van den Berg & Andersson 2004): one warp
//!   shared by all channels, correlation power 1-4, split-remainder mode (with the true remainder), optional
//!   band, [`Centering::Global`] or [`Centering::PerChannel`] (the default for motion).
//! - [`Dtw`] — DTW, full or in a Sakoe-Chiba band, squared-Euclidean local cost, distance = √(accumulated cost)
//!   as dtaidistance reports it, optimal path on request.
//! - [`Warp`] — a warp as a value: a monotone map from output (reference) time to input time that applies to any
//!   channel of the sequence and inverts, for stitching.
//! - [`select_reference`] (Skov et al. 2006) and [`align()`]: one reference by global similarity, every sequence
//!   warped onto it; sequences COW cannot take are linearly resampled and listed.
//! - [`Warper`] — the one trait COW, DTW, [`Linear`] resampling and a user's own algorithm implement.
//! - [`assignment`] — which warped sequence goes with which (minimum-cost and balanced assignments), for
//!   pairing sequences by their [`similarity`].
//!
//! Plans are made once and run many times: [`Cow`] and [`Dtw`] keep their buffers, and the `_into` methods
//! reuse the result's, so a loop over a data set allocates nothing once the largest pair has been seen.
//!
//! ## Cost
//! - COW with `N` segments of `L` frames, slack `t`, `c` channels and `n` frames: `≈ n·L·c` multiply-adds in
//!   matrix products (target points × sample frames, and the sample's Gram band with `PerChannel` centring), then
//!   `O(L)` per admissible arc (`O(L²)` with `PerChannel`), for the `≈ N²·t·(2t + 1)/2` arcs: interpolation
//!   weights depend only on the slack, so the arcs of one segment and slack are sliding dot products.
//! - DTW: `O(cells)` along anti-diagonals (`n·m` full, ≈ `(2b + 1)·n` banded; long 1-D grids in strips that stay
//!   in cache), plus `cells · c` multiply-adds for the local costs with `c ≥ 8` channels (one register-tiled
//!   matrix product); `O(n)` memory for a 1-D distance.
//! - Reference selection: `k²/2` dot products of length `frames × channels` for `k` sequences.
//!
//! Hot loops are compiled for AVX2 + FMA as well as the baseline and chosen at run time (stable Rust, no
//! nightly); results do not depend on that choice, except the last bits of the matrix products (multichannel DTW
//! costs, COW correlations), which FMA rounds once instead of twice.
//!
//! ## Example
//! ```
//! use motionstyle_warp::{Centering, Cow, Dtw, Warper};
//! use ndarray::Array2;
//!
//! // Two 3-channel sequences (rows = frames): the sample runs 20 % slower at first.
//! let target = Array2::from_shape_fn((60, 3), |(i, c)| (i as f64 * 0.2 + c as f64).sin());
//! let sample = Array2::from_shape_fn((60, 3), |(i, c)| {
//!     let t = if i < 30 { i as f64 * 0.8 } else { 24.0 + (i as f64 - 30.0) * 1.2 };
//!     (t * 0.2 + c as f64).sin()
//! });
//! let mut cow = Cow::params(10, 2).centering(Centering::PerChannel).check()?;
//! let fit = cow.align(target.view(), sample.view())?;
//! assert_eq!(fit.sample_boundaries.first(), Some(&0));
//! assert_eq!(fit.sample_boundaries.last(), Some(&59));
//! let warped = fit.warp()?.apply(sample.view())?; // 60 frames, on the target's time base
//! assert_eq!(warped.dim(), (60, 3));
//!
//! let mut dtw = Dtw::params().band(Some(10)).check()?;
//! let d = dtw.align(target.view(), sample.view())?;
//! // The unwarped, frame-by-frame match is one admissible path: DTW can only do better.
//! let euclidean = (&target - &sample).mapv(|v| v * v).sum().sqrt();
//! assert!(d.distance <= euclidean);
//!
//! // Any warper serves: the same call for COW and DTW.
//! fn onto<W: Warper>(w: &mut W, t: &Array2<f64>, s: &Array2<f64>) -> motionstyle_warp::Result<Array2<f64>> {
//!     w.warp(t.view(), s.view())?.apply(s.view())
//! }
//! assert_eq!(onto(&mut cow, &target, &sample)?.nrows(), 60);
//! assert_eq!(onto(&mut dtw, &target, &sample)?.nrows(), 60);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![doc(test(attr(deny(warnings))))]

mod align;
pub mod assignment;
/// The benches' seeded inputs, shared with the unit tests that compare the benchmarked kernels' paths.
#[cfg(test)]
#[path = "../benches/common/mod.rs"]
mod bench_inputs;
mod cow;
mod dtw;
mod error;
mod map;
mod product;
mod reference;
mod simd;
pub mod similarity;

pub use align::{AlignedSet, Linear, Warper, align, align_to};
pub use cow::{Centering, Cow, CowAlignment, CowParams};
pub use dtw::{Dtw, DtwAlignment, DtwParams};
pub use error::{Result, WarpError};
pub use map::Warp;
pub use reference::{ReferenceSelection, select_reference};
