//! Runtime choice of the widest vector unit for the hot loops, on stable Rust.
//!
//! Each hot routine is written once as plain, auto-vectorisable code (`#[inline(always)]`) and compiled twice: for
//! the baseline target and, on x86-64, with AVX2 + FMA enabled, picked at run time. The generic code contains no
//! `mul_add` except in the matrix products, where the AVX2 copy fuses them: DTW distances and COW correlations may
//! differ in their last bits between CPUs with and without FMA (never boundaries or paths beyond such near-ties).

#[cfg(test)]
thread_local! {
    /// Unit tests set this to run the baseline copies on a CPU that has AVX2.
    static FORCE_BASELINE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// True when the CPU has AVX2 and FMA.
#[inline]
pub(crate) fn has_avx2() -> bool {
    #[cfg(test)]
    if FORCE_BASELINE.with(|f| f.get()) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `multiversion!(fn name(args) -> ret = body;)` defines `name`, which runs `body::<true>` compiled for AVX2 + FMA
/// when the CPU has them and `body::<false>` for the baseline otherwise (the const parameter says whether the
/// body may fuse multiply-adds).
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? = $body:ident;) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn wide($($arg: $ty),*) $(-> $ret)? {
                    $body::<true>($($arg),*)
                }
                if $crate::simd::has_avx2() {
                    // SAFETY: `wide` only needs AVX2 and FMA, which the CPU has (checked just above).
                    return unsafe { wide($($arg),*) };
                }
            }
            $body::<false>($($arg),*)
        }
    };
}
pub(crate) use multiversion;

/// `if a < b { a } else { b }`: one `minpd` per lane, unlike `f64::min`, whose NaN rules cost extra instructions.
/// The inputs here are never NaN.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `a·b + c`, fused when `FMA` (only in code compiled with the FMA feature: `mul_add` is a slow library call
/// otherwise).
#[inline(always)]
pub(crate) fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// A sum in 16 independent partial sums, so that it vectorises and does not wait on one add chain.
#[inline(always)]
pub(crate) fn sum(u: &[f64]) -> f64 {
    const LANES: usize = 16;
    let mut acc = [0.0; LANES];
    let (chunks, tail) = u.as_chunks::<LANES>();
    for c in chunks {
        for (s, &v) in acc.iter_mut().zip(c) {
            *s += v;
        }
    }
    acc.iter().sum::<f64>() + tail.iter().sum::<f64>()
}

/// A dot product in 16 independent partial sums, so that it vectorises and does not wait on one add chain.
#[inline(always)]
pub(crate) fn dot(u: &[f64], v: &[f64]) -> f64 {
    const LANES: usize = 16;
    let mut acc = [0.0; LANES];
    let (uc, vc) = (u.as_chunks::<LANES>(), v.as_chunks::<LANES>());
    let tail: f64 = uc.1.iter().zip(vc.1).map(|(p, q)| p * q).sum();
    for (a, b) in uc.0.iter().zip(vc.0) {
        for ((s, &p), &q) in acc.iter_mut().zip(a).zip(b) {
            *s += p * q;
        }
    }
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench_inputs::walk;
    use crate::{Centering, Cow, Dtw};

    /// Runs `f` on the baseline copies of the hot loops, then on the dispatched ones (AVX2 + FMA where the CPU
    /// has them).
    fn both<T>(mut f: impl FnMut() -> T) -> (T, T) {
        FORCE_BASELINE.with(|b| b.set(true));
        let base = f();
        FORCE_BASELINE.with(|b| b.set(false));
        (base, f())
    }

    /// The baseline and AVX2 + FMA copies agree: DTW 1-D to the bit (no fused operations there), multichannel DTW
    /// and COW to the last digits FMA changes, with the same paths and boundaries.
    #[test]
    fn baseline_and_wide_copies_agree() {
        let (a, b) = (walk(1100, 1, 1), walk(1200, 1, 2));
        let (x, y) = (a.column(0).to_vec(), b.column(0).to_vec());
        let (base, wide) = both(|| Dtw::params().check().unwrap().distance_1d(&x, &y).unwrap());
        assert_eq!(base, wide);
        let (a, b) = (walk(90, 1, 3), walk(80, 1, 4));
        let (base, wide) = both(|| {
            Dtw::params()
                .band(Some(15))
                .check()
                .unwrap()
                .align(a.view(), b.view())
                .unwrap()
        });
        assert_eq!(base, wide);
        for band in [None, Some(12)] {
            let (a, b) = (walk(70, 24, 5), walk(75, 24, 6));
            let (base, wide) = both(|| {
                Dtw::params()
                    .band(band)
                    .check()
                    .unwrap()
                    .align(a.view(), b.view())
                    .unwrap()
            });
            assert!((base.distance - wide.distance).abs() <= 1e-12 * base.distance);
            assert_eq!(base.path, wide.path);
        }
        for centering in [Centering::Global, Centering::PerChannel] {
            let (t, x) = (walk(200, 30, 7), walk(200, 30, 8));
            let (base, wide) = both(|| {
                Cow::params(20, 3)
                    .centering(centering)
                    .check()
                    .unwrap()
                    .align(t.view(), x.view())
                    .unwrap()
            });
            assert_eq!(
                base.sample_boundaries, wide.sample_boundaries,
                "{centering:?}"
            );
            assert!(
                (base.benefit - wide.benefit).abs() <= 1e-12,
                "{centering:?}"
            );
        }
    }
}
