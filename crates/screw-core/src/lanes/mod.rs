//! SIMD lanes across postures: one arithmetic type for scalar and packed evaluation of the same kernel.
//!
//! A kernel written once over `L: Lanes` runs on
//! * [`f64`] (one lane): scalar code, e.g. the single-posture kernels of `isocomp::fast`;
//! * [`F64x4`] (four lanes, `a · b + c`): packs of four postures on any CPU (two SSE2 registers on baseline
//!   x86-64, one AVX register where the compiler may use it);
//! * [`F64x4Fma`] (four lanes, fused `a · b + c`): the same pack with one rounding per multiply-add, for code
//!   compiled with the `fma` target feature, which [`with_widest_lanes`] arranges at run time (AVX2 + FMA
//!   detected once; no `unsafe` here, the dispatch is `pulp`'s).
//!
//! [`on_widest_target`] compiles code whose arithmetic must not change (single-posture FK and synthesis, which
//! are bit-identical to the portable packs) for AVX2 all the same: only the instructions change.
//!
//! ```text
//! lane i of (a ⊙ b) = (lane i of a) ⊙ (lane i of b)        for ⊙ ∈ {+, −, ×, ÷}
//! select(m, a, b)   = a where m, b elsewhere                comparisons give masks, never branches
//! ```
//!
//! Control flow that depends on a value (pivot choice, range checks) becomes a mask and a `select`, so the
//! four postures of a pack follow one instruction stream.
//!
//! ```
//! use screw_core::lanes::{F64x4, Lanes};
//! let a = F64x4::from_fn(|i| i as f64);
//! let b = F64x4::splat(2.0);
//! let m = a.gt(F64x4::splat(1.5));
//! let c = F64x4::select(m, a * b, a);
//! assert_eq!(c.to_array(), [0.0, 1.0, 4.0, 6.0]);
//! ```

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A pack of [`Lanes::N`] `f64` values with lane-wise arithmetic, comparisons into [`Lanes::Mask`] and
/// `select`. Implemented by [`f64`] (`N = 1`), [`F64x4`] and [`F64x4Fma`] (`N = 4`).
///
/// ```
/// use screw_core::lanes::Lanes;
/// fn norm2<L: Lanes>(v: [L; 3]) -> L {
///     v[0].mul_add(v[0], v[1].mul_add(v[1], v[2] * v[2]))
/// }
/// assert_eq!(norm2([3.0f64, 4.0, 12.0]), 169.0);
/// ```
pub trait Lanes:
    Copy
    + Send
    + Sync
    + core::fmt::Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// The number of lanes.
    const N: usize;
    /// A lane-wise boolean (all bits set or clear per lane for the packed types).
    type Mask: Copy + core::fmt::Debug;

    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i % N`.
    fn lane(self, i: usize) -> f64;
    /// `self · b + c`: one rounding for [`F64x4Fma`], two otherwise.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `|x|` per lane.
    fn abs(self) -> Self;
    /// `√x` per lane (correctly rounded, as `f64::sqrt`).
    fn sqrt(self) -> Self;
    /// The nearest integer per lane, ties to even, for `|x| < 2⁵¹` (`(x + 1.5·2⁵²) − 1.5·2⁵²`).
    fn round_small(self) -> Self;
    /// `self > o` per lane (false where either is NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self <= o` per lane (false where either is NaN).
    fn le(self, o: Self) -> Self::Mask;
    /// `self == o` per lane.
    fn eq_lanes(self, o: Self) -> Self::Mask;
    /// `a` where `m`, `b` elsewhere.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Lane-wise `m ∧ o`.
    fn and(m: Self::Mask, o: Self::Mask) -> Self::Mask;
    /// Lane-wise `m ∨ o`.
    fn or(m: Self::Mask, o: Self::Mask) -> Self::Mask;
    /// Whether every lane of `m` is set.
    fn all(m: Self::Mask) -> bool;
    /// Whether any lane of `m` is set.
    fn any(m: Self::Mask) -> bool;
    /// Lane `i` of `m`.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;

    /// The lanes as an array of `N` values, written into `out[..N]`.
    #[inline(always)]
    fn write_to(self, out: &mut [f64]) {
        for (i, o) in out.iter_mut().take(Self::N).enumerate() {
            *o = self.lane(i);
        }
    }

    /// `(sin x, cos x)` per lane; see [`sin_cos`].
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

impl Lanes for f64 {
    const N: usize = 1;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // Not `f64::mul_add`: without the `fma` target feature that is a libm call, ten times slower.
        self * b + c
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn round_small(self) -> Self {
        (self + ROUND_MAGIC) - ROUND_MAGIC
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn eq_lanes(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(m: bool, o: bool) -> bool {
        m & o
    }
    #[inline(always)]
    fn or(m: bool, o: bool) -> bool {
        m | o
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn mask_lane(m: bool, _i: usize) -> bool {
        m
    }
}

/// `1.5 · 2⁵²`: adding and subtracting it rounds any `|x| < 2⁵¹` to an integer (round to nearest, ties to even).
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

mod dispatch;
mod trig;
mod x4;

pub use dispatch::{on_widest_target, with_widest_lanes, LaneKernel, TargetKernel};
pub use trig::{sin_cos, SIN_COS_REDUCTION_LIMIT};
pub use x4::{F64x4, F64x4Fma, M64x4};

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between `a` and the reference `b` (relative to `max(|b|, 2⁻¹⁰²²)`).
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON)
    }

    #[test]
    fn sin_cos_matches_std_on_a_dense_grid_and_at_the_quadrant_edges() {
        let mut worst = (0.0f64, 0.0f64);
        let mut check = |x: f64| {
            for (s, c) in [sin_cos(x), {
                let (s, c) = sin_cos(F64x4::splat(x));
                (s.lane(2), c.lane(2))
            }] {
                let (rs, rc) = x.sin_cos();
                // Near a zero of sin or cos the relative error is meaningless: compare absolutely there.
                let es = if rs.abs() < 1e-3 {
                    (s - rs).abs() / f64::EPSILON
                } else {
                    ulps(s, rs)
                };
                let ec = if rc.abs() < 1e-3 {
                    (c - rc).abs() / f64::EPSILON
                } else {
                    ulps(c, rc)
                };
                worst = (worst.0.max(es), worst.1.max(ec));
            }
        };
        for i in -200_000..=200_000 {
            check(i as f64 * 1e-4);
        }
        for k in -64..=64 {
            let edge = k as f64 * core::f64::consts::FRAC_PI_4;
            for d in [-1e-12, -1e-15, 0.0, 1e-15, 1e-12] {
                check(edge + d);
            }
        }
        for x in [1e3, -7.5e4, 8.2e5, 823_549.0] {
            check(x);
        }
        assert!(worst.0 <= 2.0 && worst.1 <= 2.0, "worst ulps {worst:?}");
    }

    #[test]
    fn sin_cos_outside_the_reduction_range_and_non_finite_follow_std() {
        let (s, c) = sin_cos(F64x4([1e6, 1e300, f64::INFINITY, f64::NAN]));
        assert_eq!(s.lane(0), 1e6f64.sin());
        assert_eq!(c.lane(1), 1e300f64.cos());
        assert!(s.lane(2).is_nan() && c.lane(3).is_nan());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn a_lane_out_of_range_does_not_change_its_neighbours() {
        let x = [0.7, 1e7, -2.0, f64::NAN];
        let (s, c) = sin_cos(F64x4(x));
        for (i, &xi) in x.iter().enumerate() {
            let (s1, c1) = sin_cos(xi);
            assert_eq!(s.lane(i).to_bits(), s1.to_bits(), "lane {i}");
            assert_eq!(c.lane(i).to_bits(), c1.to_bits(), "lane {i}");
        }
        assert_eq!(s.lane(1), 1e7f64.sin());
    }

    #[test]
    fn sin_cos_of_zero_and_tiny_arguments_is_exact() {
        assert_eq!(sin_cos(0.0f64), (0.0, 1.0));
        assert_eq!(sin_cos(-1e-300f64), (-1e-300, 1.0));
        assert_eq!(sin_cos(1e-9f64), 1e-9f64.sin_cos());
    }

    #[test]
    fn fused_and_unfused_lanes_agree_to_rounding_and_scalar_matches_lane_zero() {
        let x = [0.3, -1.7, 2.9, 11.0];
        let (s4, c4) = sin_cos(F64x4(x));
        let (sf, cf) = sin_cos(F64x4Fma(x));
        for (i, &xi) in x.iter().enumerate() {
            let (s1, c1) = sin_cos(xi);
            assert_eq!(
                (s4.lane(i), c4.lane(i)),
                (s1, c1),
                "F64x4 is the scalar code per lane"
            );
            assert!(ulps(sf.lane(i), s1) <= 2.0 && ulps(cf.lane(i), c1) <= 2.0);
        }
    }

    #[test]
    fn select_masks_and_rounding() {
        let a = F64x4([1.0, -2.0, f64::NAN, 4.0]);
        let m = a.gt(F64x4::splat(0.0));
        assert_eq!(m, M64x4([u64::MAX, 0, 0, u64::MAX]));
        assert!(F64x4::any(m) && !F64x4::any(M64x4([0; 4])));
        assert!(!F64x4::all(m) && F64x4::all(F64x4::or(m, M64x4([0, u64::MAX, u64::MAX, 0]))));
        assert_eq!(F64x4::and(m, M64x4([0; 4])), M64x4([0; 4]));
        let r = F64x4([2.5, 3.5, -2.5, 1e15 + 0.4]).round_small();
        assert_eq!(r.to_array(), [2.0, 4.0, -2.0, 1e15]);
        assert_eq!(
            F64x4([-1.0, 4.0, 9.0, 0.0]).abs().sqrt().to_array(),
            [1.0, 2.0, 3.0, 0.0]
        );
        let mut out = [0.0; 4];
        F64x4([1.0, 2.0, 3.0, 4.0]).write_to(&mut out);
        assert_eq!(out, [1.0, 2.0, 3.0, 4.0]);
    }
}
