//! The four-lane types: [`F64x4`] (unfused `a · b + c`), [`F64x4Fma`] (fused) and their mask [`M64x4`].

use super::{Lanes, ROUND_MAGIC};
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A four-lane mask: each lane all bits set (true) or clear (false), the form `cmppd` produces.
///
/// ```
/// use screw_core::lanes::{F64x4, Lanes};
/// let m = F64x4::from_fn(|i| i as f64).le(F64x4::splat(1.0));
/// assert!(F64x4::mask_lane(m, 1) && !F64x4::mask_lane(m, 2) && !F64x4::all(m));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct M64x4(pub [u64; 4]);

/// `[a(f(0)), a(f(1)), a(f(2)), a(f(3))]` spelled out: constant-index lane loops the compiler turns into
/// packed instructions.
macro_rules! lanes4 {
    (|$i:ident| $e:expr) => {{
        let f = |$i: usize| $e;
        [f(0), f(1), f(2), f(3)]
    }};
}

/// One four-lane type: `$name`, with `$mul_add` the lane-wise `a · b + c`.
macro_rules! f64x4_type {
    ($(#[$doc:meta])* $name:ident, |$a:ident, $b:ident, $c:ident| $mul_add:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[repr(C, align(32))]
        pub struct $name(pub [f64; 4]);

        impl $name {
            /// The four lanes.
            #[inline(always)]
            pub fn to_array(self) -> [f64; 4] {
                self.0
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                Self(lanes4!(|i| self.0[i] + o.0[i]))
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                Self(lanes4!(|i| self.0[i] - o.0[i]))
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                Self(lanes4!(|i| self.0[i] * o.0[i]))
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                Self(lanes4!(|i| self.0[i] / o.0[i]))
            }
        }
        impl Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                Self(lanes4!(|i| -self.0[i]))
            }
        }
        impl AddAssign for $name {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl SubAssign for $name {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl MulAssign for $name {
            #[inline(always)]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }

        impl Lanes for $name {
            const N: usize = 4;
            type Mask = M64x4;

            #[inline(always)]
            fn splat(x: f64) -> Self {
                Self([x; 4])
            }
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
                Self([f(0), f(1), f(2), f(3)])
            }
            #[inline(always)]
            fn lane(self, i: usize) -> f64 {
                self.0[i % 4]
            }
            #[inline(always)]
            fn mul_add(self, b: Self, c: Self) -> Self {
                let f = |$a: f64, $b: f64, $c: f64| $mul_add;
                Self(lanes4!(|i| f(self.0[i], b.0[i], c.0[i])))
            }
            #[inline(always)]
            fn abs(self) -> Self {
                Self(lanes4!(|i| self.0[i].abs()))
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                Self(lanes4!(|i| self.0[i].sqrt()))
            }
            #[inline(always)]
            fn round_small(self) -> Self {
                Self(lanes4!(|i| (self.0[i] + ROUND_MAGIC) - ROUND_MAGIC))
            }
            #[inline(always)]
            fn gt(self, o: Self) -> M64x4 {
                M64x4(lanes4!(|i| if self.0[i] > o.0[i] { u64::MAX } else { 0 }))
            }
            #[inline(always)]
            fn le(self, o: Self) -> M64x4 {
                M64x4(lanes4!(|i| if self.0[i] <= o.0[i] { u64::MAX } else { 0 }))
            }
            #[inline(always)]
            fn eq_lanes(self, o: Self) -> M64x4 {
                M64x4(lanes4!(|i| if self.0[i] == o.0[i] { u64::MAX } else { 0 }))
            }
            #[inline(always)]
            fn select(m: M64x4, a: Self, b: Self) -> Self {
                // On the mask's sign bit: one `blendvpd` per four lanes, no branch, exact for every value.
                Self(lanes4!(|i| if (m.0[i] as i64) < 0 { a.0[i] } else { b.0[i] }))
            }
            #[inline(always)]
            fn and(m: M64x4, o: M64x4) -> M64x4 {
                M64x4(lanes4!(|i| m.0[i] & o.0[i]))
            }
            #[inline(always)]
            fn or(m: M64x4, o: M64x4) -> M64x4 {
                M64x4(lanes4!(|i| m.0[i] | o.0[i]))
            }
            #[inline(always)]
            fn all(m: M64x4) -> bool {
                (m.0[0] & m.0[1] & m.0[2] & m.0[3]) == u64::MAX
            }
            #[inline(always)]
            fn any(m: M64x4) -> bool {
                (m.0[0] | m.0[1] | m.0[2] | m.0[3]) != 0
            }
            #[inline(always)]
            fn mask_lane(m: M64x4, i: usize) -> bool {
                m.0[i % 4] != 0
            }
        }
    };
}

f64x4_type!(
    /// Four `f64` lanes, `mul_add` as `a · b + c` (two roundings): portable and fast on every x86-64.
    ///
    /// ```
    /// use screw_core::lanes::{F64x4, Lanes};
    /// let x = F64x4([1.0, 2.0, 3.0, 4.0]);
    /// assert_eq!(x.mul_add(x, F64x4::splat(1.0)).to_array(), [2.0, 5.0, 10.0, 17.0]);
    /// ```
    F64x4,
    |a, b, c| a * b + c
);

f64x4_type!(
    /// Four `f64` lanes, `mul_add` fused (`f64::mul_add`, one rounding). Fast only in code compiled with the
    /// `fma` target feature (a libm call per lane otherwise): use it through [`with_widest_lanes`](super::with_widest_lanes).
    ///
    /// ```
    /// use screw_core::lanes::{F64x4Fma, Lanes};
    /// let third = F64x4Fma::splat(1.0 / 3.0);
    /// // The fused form keeps the rounding error of 3 · (1/3) − 1 that the unfused one rounds away.
    /// let r = third.mul_add(F64x4Fma::splat(3.0), F64x4Fma::splat(-1.0));
    /// assert_eq!(r.lane(0), 3.0f64.mul_add(1.0 / 3.0, -1.0));
    /// assert!(r.lane(0) != 0.0);
    /// ```
    F64x4Fma,
    |a, b, c| a.mul_add(b, c)
);
