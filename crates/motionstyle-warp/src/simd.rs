//! Runtime choice of the widest vector unit for the hot loops, on stable Rust.
//!
//! Each hot routine is written once as plain, auto-vectorisable code (`#[inline(always)]`) and compiled twice: for
//! the baseline target and, on x86-64, with AVX2 + FMA enabled, picked at run time. The generic code contains no
//! `mul_add`, so both copies round identically: results do not depend on the CPU.

/// True when the CPU has AVX2 and FMA.
#[inline]
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `multiversion!(fn name(args) -> ret = generic_body_fn;)` defines `name`, which runs `generic_body_fn` compiled
/// for AVX2 + FMA when the CPU has them and for the baseline otherwise.
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? = $body:path;) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn wide($($arg: $ty),*) $(-> $ret)? {
                    $body($($arg),*)
                }
                if $crate::simd::has_avx2() {
                    // SAFETY: `wide` only needs AVX2 and FMA, which the CPU has (checked just above).
                    return unsafe { wide($($arg),*) };
                }
            }
            $body($($arg),*)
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
