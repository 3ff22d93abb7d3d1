//! Sine, cosine and arc tangent in degrees for the retargeter's inner loop, without the general library
//! functions' call overhead and special cases (infinities, NaN, huge arguments), which the retargeter's finite
//! angles never need. The polynomials are fdlibm's (`k_sin.c`, `k_cos.c`, `s_atan.c`, as in musl), accurate to
//! about one unit in the last place on their reduced ranges; the tests below measure the worst error against the
//! standard library.

#![allow(
    clippy::excessive_precision,
    reason = "the coefficients as fdlibm publishes them, each rounding to the double it documents"
)]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::lanes::Real;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// Rounds to the nearest integer (ties to even) for |x| < 2⁵¹, branch-free.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// `(sin, cos)` of `deg` degrees, for any finite `deg`: of one angle or, lane by lane, of a block's.
///
/// The argument is reduced in degrees, exactly (`deg − 90k` for the nearest integer `k`: both terms are exact and
/// within a factor two of each other, or `k` is 0), and only the remainder (at most 45°) is converted to radians,
/// so large angles lose nothing to the conversion.
#[inline(always)]
pub(crate) fn sin_cos_deg<T: Real>(deg: T) -> (T, T) {
    let c = T::splat;
    // From 2⁴⁰ on, whole turns off first (exactly), so that the reduction below stays exact.
    let deg = deg.fewer_turns();
    let shifted = deg * c(1.0 / 90.0) + c(ROUND);
    let k = shifted - c(ROUND);
    let r = (deg - c(90.0) * k) * c(PI / 180.0);
    let z = r * r;
    let s = {
        let v = z * r;
        let p = c(S2) + z * (c(S3) + z * (c(S4) + z * (c(S5) + z * c(S6))));
        r + v * (c(S1) + z * p)
    };
    let co = {
        let p = z * (c(C1) + z * (c(C2) + z * (c(C3) + z * (c(C4) + z * (c(C5) + z * c(C6))))));
        let hz = c(0.5) * z;
        let w = c(1.0) - hz;
        w + (((c(1.0) - w) - hz) + z * p)
    };
    // The quadrant, branch-free (it changes from joint to joint, which a branch would mispredict): odd
    // quadrants swap sine and cosine, quadrants 2 and 3 negate the sine, 1 and 2 the cosine. The shifted
    // quotient's units are whole, so its low bits are `k`'s, two's complement (as `k as i64` would give them,
    // without a conversion the packed instructions lack).
    let (odd, high) = (shifted.bit(1), shifted.bit(2));
    let sin = T::select(odd, co, s);
    let cos = T::select(odd, s, co);
    (T::select(high, -sin, sin), T::select(high ^ odd, -cos, cos))
}

const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-1,
    -1.999_999_999_987_648_324_76e-1,
    1.428_571_427_250_346_637_11e-1,
    -1.111_111_040_546_235_578_80e-1,
    9.090_887_133_436_506_561_96e-2,
    -7.691_876_205_044_829_994_95e-2,
    6.661_073_137_387_531_206_69e-2,
    -5.833_570_133_790_573_486_45e-2,
    4.976_877_994_615_932_360_17e-2,
    -3.653_157_274_421_691_552_70e-2,
    1.628_582_011_536_578_236_23e-2,
];
/// atan(1/2) and atan(1) (π/4) to double precision, and what they lack (`ATAN_LO`).
const ATAN_HI: [f64; 2] = [4.636_476_090_008_060_935_15e-1, FRAC_PI_4];
const ATAN_LO: [f64; 2] = [
    2.269_877_745_296_168_709_24e-17,
    3.061_616_997_868_383_017_93e-17,
];
const PI_LO: f64 = 1.224_646_799_147_353_207_2e-16;
const PI_2_LO: f64 = 6.123_233_995_736_766_035_87e-17;

/// `atan(t)` for `0 ≤ t ≤ 1`.
#[inline(always)]
fn atan_unit<T: Real>(t: T) -> T {
    // fdlibm's reduction: below 7/16 directly, else about atan(1/2) or atan(1); as selects rather than branches
    // (the interval changes from joint to joint). With `hi = lo = 0` the last line is fdlibm's `x − x·(s1 + s2)`
    // to the bit, rounding being symmetric.
    let c = T::splat;
    let low = t.lt(c(0.4375));
    let mid = t.lt(c(0.6875));
    let num = T::select(low, t, T::select(mid, c(2.0) * t - c(1.0), t - c(1.0)));
    let den = T::select(low, c(1.0), T::select(mid, c(2.0) + t, t + c(1.0)));
    let hi = T::select(low, c(0.0), T::select(mid, c(ATAN_HI[0]), c(ATAN_HI[1])));
    let lo = T::select(low, c(0.0), T::select(mid, c(ATAN_LO[0]), c(ATAN_LO[1])));
    let x = num / den;
    let z = x * x;
    let w = z * z;
    let a = |i: usize| c(AT[i]);
    let s1 = z * (a(0) + w * (a(2) + w * (a(4) + w * (a(6) + w * (a(8) + w * a(10))))));
    let s2 = w * (a(1) + w * (a(3) + w * (a(5) + w * (a(7) + w * a(9)))));
    hi - ((x * (s1 + s2) - lo) - x)
}

/// `atan2(y, x)` in degrees, in (−180°, 180°], for finite `y` and `x` (0 when both are zero): of one pair or,
/// lane by lane, of a block's.
///
/// Branch-free (the origin's angle is selected, not branched to), so that a block computes it packed.
#[inline(always)]
pub(crate) fn atan2_deg<T: Real>(y: T, x: T) -> T {
    let c = T::splat;
    let (ay, ax) = (y.abs(), x.abs());
    let origin = ay.equals(c(0.0)) & ax.equals(c(0.0));
    // The angle in [0, π/2] of (|x|, |y|), then in its quadrant (NaN at the origin, not selected).
    let steep = ax.lt(ay);
    let (n, d) = (T::select(steep, ax, ay), T::select(steep, ay, ax));
    let t = atan_unit(n / d);
    let a = T::select(steep, (c(FRAC_PI_2) - t) + c(PI_2_LO), t);
    let a = T::select(x.lt(c(0.0)), (c(PI) - a) + c(PI_LO), a);
    let at_origin = T::select(x.is_sign_negative(), c(180.0), c(0.0));
    T::select(origin, at_origin.copysign(y), a.copysign(y).to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget::lanes::{LANES, Lanes};

    #[test]
    fn a_block_of_angles_gives_each_angle_s_own_result_to_the_bit() {
        let v = angles();
        let bits = |l: Lanes| l.0.map(f64::to_bits);
        for (k, a) in v.chunks_exact(LANES).enumerate() {
            let x = Lanes(std::array::from_fn(|l| a[l]));
            let (s, c) = sin_cos_deg(x);
            let one: [(f64, f64); LANES] = std::array::from_fn(|l| sin_cos_deg(a[l]));
            assert_eq!(bits(s), one.map(|p| p.0.to_bits()));
            assert_eq!(bits(c), one.map(|p| p.1.to_bits()));
            // Every quadrant and the origin, either sign of zero.
            let y = Lanes(std::array::from_fn(|l| match (k + l) % 5 {
                0 => 0.0,
                1 => -0.0,
                _ => a[l] * 0.01,
            }));
            let x = Lanes(std::array::from_fn(|l| match (k + 2 * l) % 7 {
                0 => 0.0,
                1 => -0.0,
                _ => a[(l + 1) % LANES] * 0.02,
            }));
            let t = atan2_deg(y, x);
            let one: [f64; LANES] = std::array::from_fn(|l| atan2_deg(y.0[l], x.0[l]));
            assert_eq!(bits(t), one.map(f64::to_bits));
        }
    }

    /// Angles of many turns (a spinning joint's unwrapped channel can grow without bound) give the sine and
    /// cosine of the same angle less its whole turns.
    #[test]
    fn angles_of_many_turns_are_reduced_by_whole_turns() {
        for d in [1.1e12, -3.7e15, 9.0e15, 1.0e20, -2.5e300, f64::MAX] {
            let (s, c) = sin_cos_deg(d);
            let (es, ec) = (d % 360.0).to_radians().sin_cos();
            assert!(
                (s - es).abs() < 1e-15 && (c - ec).abs() < 1e-15,
                "{d}: {s} {c} / {es} {ec}"
            );
            let (ls, lc) = sin_cos_deg(Lanes([d, 30.0, -d, 1e-3]));
            assert_eq!(ls.0[0].to_bits(), s.to_bits());
            assert_eq!(lc.0[0].to_bits(), c.to_bits());
            assert_eq!(ls.0[1].to_bits(), sin_cos_deg(30.0).0.to_bits());
        }
    }

    /// Distance in units of the last place of `exact` (its spacing at that magnitude, at least the smallest normal).
    fn ulps(got: f64, exact: f64) -> f64 {
        let spacing = f64::EPSILON * exact.abs().max(1e-300);
        (got - exact).abs() / spacing
    }

    /// Deterministic arguments over the ranges the retargeter sees, with the special points.
    fn angles() -> Vec<f64> {
        let mut v: Vec<f64> = (0..200_000)
            .map(|k| {
                let u = (k as f64 * 0.618_033_988_749_894_9).fract();
                (u - 0.5) * 1440.0
            })
            .collect();
        for k in -16..=16 {
            let base = 45.0 * k as f64;
            v.extend([base, base + 1e-9, base - 1e-9, base + 1e-3]);
        }
        v
    }

    #[test]
    fn sine_and_cosine_in_degrees_match_the_library() {
        let (mut kernel, mut direct): (f64, f64) = (0.0, 0.0);
        for d in angles() {
            let (s, c) = sin_cos_deg(d);
            // The library on the same exactly reduced argument: the polynomials and the quadrants.
            let k = (d / 90.0).round_ties_even();
            let (rs, rc) = ((d - 90.0 * k) * (PI / 180.0)).sin_cos();
            let (es, ec) = match (k as i64).rem_euclid(4) {
                0 => (rs, rc),
                1 => (rc, -rs),
                2 => (-rs, -rc),
                _ => (-rc, rs),
            };
            kernel = kernel.max(ulps(s, es).max(ulps(c, ec)));
            // The library on the whole angle, converted to radians first: that conversion of up to 720° errs by up
            // to 4 units of 2⁻⁵² itself.
            let (ds, dc) = d.to_radians().sin_cos();
            direct = direct.max((s - ds).abs().max((c - dc).abs()) / f64::EPSILON);
        }
        // Measured: within one unit in the last place of the library on the reduced argument (0.9997 of the
        // value's 2⁻⁵² spacing), and 5 units of 2⁻⁵² from it on the whole angle.
        assert!(kernel <= 1.0, "{kernel}");
        assert!(direct <= 5.0, "{direct}");
        // Exact at the multiples of 90°.
        assert_eq!(sin_cos_deg(90.0), (1.0, 0.0));
        assert_eq!(sin_cos_deg(-180.0), (-0.0, -1.0));
        assert_eq!(sin_cos_deg(0.0), (0.0, 1.0));
    }

    #[test]
    fn the_arc_tangent_in_degrees_matches_the_library() {
        let mut worst: f64 = 0.0;
        let v = angles();
        for (k, &a) in v.iter().enumerate() {
            let (s, c) = a.to_radians().sin_cos();
            let r = 1.0 + (k % 7) as f64;
            for (y, x) in [(s * r, c * r), (s, 3.0 * c), (1e-8 * s, c)] {
                let exact = y.atan2(x).to_degrees();
                worst = worst.max(ulps(atan2_deg(y, x), exact));
            }
        }
        // Measured: 1.12 ulps at the worst.
        assert!(worst < 1.2, "{worst}");
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, 1.0),
            (0.0, 0.0),
        ] {
            assert_eq!(atan2_deg(y, x), y.atan2(x).to_degrees(), "{y} {x}");
        }
    }
}
