//! Several frames at once: the retargeter's frame loop runs on blocks of [`LANES`] frames, each value a
//! [`Lanes`] of one number per frame, so that the compiler packs each operation over the frames (the frames of a
//! take are independent until the Euler branch choice, which follows the previous frame: a block whose frames all
//! keep their principal triples is settled at once, any other frame by frame). The operations are lane by
//! lane the scalar ones in the same order, so every lane holds the scalar result to the bit; [`Real`] lets one
//! copy of the matrix and trigonometric code serve both.

use std::ops::{Add, BitAnd, BitXor, Div, Mul, Neg, Sub};

/// Frames per block: four, one AVX2 register or two SSE2 pairs, which keeps a block's matrices in registers
/// (eight measured no faster with AVX2).
pub(crate) const LANES: usize = 4;

/// `[e(0), e(1), e(2), e(3)]` for the lane index `l` in `e`: one expression per lane, written out, so that the
/// compiler sees the lanes side by side and packs them.
macro_rules! each {
    ($l:ident => $e:expr) => {{
        const _: () = assert!(LANES == 4);
        [
            {
                let $l = 0;
                $e
            },
            {
                let $l = 1;
                $e
            },
            {
                let $l = 2;
                $e
            },
            {
                let $l = 3;
                $e
            },
        ]
    }};
}

/// One value per frame of a block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lanes(pub(crate) [f64; LANES]);

/// A condition per lane: all ones where it holds, zero where not (as the packed comparisons give it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bits([u64; LANES]);

/// The arithmetic of the frame loop, on one frame (`f64`, its conditions `bool`) or a block of them
/// ([`Lanes`], [`Bits`]).
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A condition of each lane.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitXor<Output = Self::Mask>;
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// The magnitude.
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// Radians to degrees, as [`f64::to_degrees`].
    fn to_degrees(self) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn equals(self, other: Self) -> Self::Mask;
    /// Whether the sign bit is set.
    fn is_sign_negative(self) -> Self::Mask;
    /// Whether `bit` is set in the bits of the number.
    fn bit(self, bit: u64) -> Self::Mask;
    /// `yes` where `mask` holds, `no` elsewhere.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// The value itself below 2⁴⁰ in magnitude, else its remainder by 360 (exact, the same angle in degrees):
    /// what [`super::trig::sin_cos_deg`] reduces exactly.
    fn fewer_turns(self) -> Self;
}

/// Angles from here on (in magnitude) are reduced by whole turns first.
const MANY_TURNS: f64 = 1_099_511_627_776.0;

#[inline(always)]
fn fewer_turns(v: f64) -> f64 {
    if v.abs() < MANY_TURNS { v } else { v % 360.0 }
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn to_degrees(self) -> Self {
        f64::to_degrees(self)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn equals(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn is_sign_negative(self) -> bool {
        f64::is_sign_negative(self)
    }
    #[inline(always)]
    fn bit(self, bit: u64) -> bool {
        self.to_bits() & bit != 0
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask { yes } else { no }
    }
    #[inline(always)]
    fn fewer_turns(self) -> Self {
        fewer_turns(self)
    }
}

/// All ones where `c` holds.
#[inline(always)]
fn ones(c: bool) -> u64 {
    0u64.wrapping_sub(c as u64)
}

impl Real for Lanes {
    type Mask = Bits;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(each!(l => self.0[l].sqrt()))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Self(each!(l => self.0[l].abs()))
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        Self(each!(l => self.0[l].copysign(sign.0[l])))
    }
    #[inline(always)]
    fn to_degrees(self) -> Self {
        Self(each!(l => self.0[l].to_degrees()))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Bits {
        Bits(each!(l => ones(self.0[l] < other.0[l])))
    }
    #[inline(always)]
    fn equals(self, other: Self) -> Bits {
        Bits(each!(l => ones(self.0[l] == other.0[l])))
    }
    #[inline(always)]
    fn is_sign_negative(self) -> Bits {
        Bits(each!(l => ones(self.0[l].is_sign_negative())))
    }
    #[inline(always)]
    fn bit(self, bit: u64) -> Bits {
        Bits(each!(l => ones(self.0[l].to_bits() & bit != 0)))
    }
    #[inline(always)]
    fn select(mask: Bits, yes: Self, no: Self) -> Self {
        // A choice per lane rather than the masks' bit operations: with AVX2, one blend instruction instead of three.
        let m = mask.0;
        Self(each!(l => if m[l] != 0 { yes.0[l] } else { no.0[l] }))
    }
    #[inline(always)]
    fn fewer_turns(self) -> Self {
        // One test for the block, so that the remainder stays off the common path: lane by lane, the compiler
        // computed it for every lane (a call to `fmod` each) and selected it away, 12 % of a retarget.
        if self
            .0
            .iter()
            .fold(false, |big, v| big | (v.abs() >= MANY_TURNS))
        {
            Self(each!(l => fewer_turns(self.0[l])))
        } else {
            self
        }
    }
}

macro_rules! lane_op {
    ($t:ident, $trait:ident, $method:ident, $op:tt) => {
        impl $trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $method(self, other: $t) -> $t {
                $t(each!(l => self.0[l] $op other.0[l]))
            }
        }
    };
}

lane_op!(Lanes, Add, add, +);
lane_op!(Lanes, Sub, sub, -);
lane_op!(Lanes, Mul, mul, *);
lane_op!(Lanes, Div, div, /);
lane_op!(Bits, BitAnd, bitand, &);
lane_op!(Bits, BitXor, bitxor, ^);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Self(each!(l => -self.0[l]))
    }
}
