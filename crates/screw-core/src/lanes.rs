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
    /// `fma` target feature (a libm call per lane otherwise): use it through [`with_widest_lanes`].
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

/// A computation generic over the lane type, run by [`with_widest_lanes`] on the widest one this CPU executes
/// well.
///
/// ```
/// use screw_core::lanes::{with_widest_lanes, LaneKernel, Lanes};
/// struct Lanes_;
/// impl LaneKernel for Lanes_ {
///     type Output = usize;
///     fn run<L: Lanes>(self) -> usize { L::N }
/// }
/// assert_eq!(with_widest_lanes(Lanes_), 4);
/// ```
pub trait LaneKernel {
    /// What the kernel returns.
    type Output;
    /// The kernel on lanes `L`. Mark it and every function it calls `#[inline(always)]`: only inlined code is
    /// compiled with the target features of the dispatch.
    fn run<L: Lanes>(self) -> Self::Output;
}

/// Run `kernel` on [`F64x4Fma`] compiled for AVX2 + FMA when the CPU has them (detected once, cached), and
/// on [`F64x4`] otherwise. The two give the same results up to the rounding of fused multiply-adds.
///
/// ```
/// use screw_core::lanes::{with_widest_lanes, LaneKernel, Lanes};
/// struct Dot<'a>(&'a [f64], &'a [f64]);
/// impl LaneKernel for Dot<'_> {
///     type Output = f64;
///     fn run<L: Lanes>(self) -> f64 {
///         let mut acc = L::splat(0.0);
///         for (a, b) in self.0.chunks_exact(L::N).zip(self.1.chunks_exact(L::N)) {
///             acc = L::from_fn(|i| a[i]).mul_add(L::from_fn(|i| b[i]), acc);
///         }
///         (0..L::N).map(|i| acc.lane(i)).sum()
///     }
/// }
/// assert_eq!(with_widest_lanes(Dot(&[1.0; 8], &[2.0; 8])), 16.0);
/// ```
#[inline]
pub fn with_widest_lanes<K: LaneKernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(Plain(Fused(kernel)));
    }
    kernel.run::<F64x4>()
}

/// `kernel.run::<F64x4Fma>()` as a [`TargetKernel`], for [`Plain`].
#[cfg(target_arch = "x86_64")]
struct Fused<K>(K);

#[cfg(target_arch = "x86_64")]
impl<K: LaneKernel> TargetKernel for Fused<K> {
    type Output = K::Output;

    #[inline(always)]
    fn run(self) -> K::Output {
        self.0.run::<F64x4Fma>()
    }
}

/// A computation whose arithmetic does not depend on the target: run by [`on_widest_target`].
///
/// ```
/// use screw_core::lanes::{on_widest_target, F64x4, Lanes, TargetKernel};
/// struct Sum(F64x4, F64x4);
/// impl TargetKernel for Sum {
///     type Output = [f64; 4];
///     fn run(self) -> [f64; 4] { (self.0 + self.1).to_array() }
/// }
/// assert_eq!(on_widest_target(Sum(F64x4::splat(1.0), F64x4([0.0, 1.0, 2.0, 3.0]))), [1.0, 2.0, 3.0, 4.0]);
/// ```
pub trait TargetKernel {
    /// What the kernel returns.
    type Output;
    /// The kernel. Mark it and every function it calls `#[inline(always)]`: only inlined code is compiled
    /// with the target features of the dispatch.
    fn run(self) -> Self::Output;
}

/// Run `kernel` compiled for AVX2 when the CPU has it (detected once, cached), for baseline x86-64 otherwise.
/// The results are the same bits either way: Rust never fuses a multiply and an add on its own, and every
/// other operation of [`F64x4`] and `f64` is correctly rounded, so only the instructions change (one 256-bit
/// register per [`F64x4`] instead of two 128-bit ones). For single-posture code that must stay bit-identical
/// to the portable packs.
///
/// ```
/// use screw_core::lanes::{on_widest_target, TargetKernel};
/// struct Third(f64);
/// impl TargetKernel for Third {
///     type Output = f64;
///     fn run(self) -> f64 { self.0 / 3.0 * 3.0 - 1.0 }
/// }
/// assert_eq!(on_widest_target(Third(1.0)), 1.0f64 / 3.0 * 3.0 - 1.0);
/// ```
#[inline]
pub fn on_widest_target<K: TargetKernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(Plain(kernel));
    }
    kernel.run()
}

/// `kernel.run()` as a `pulp` job. A struct with an `#[inline(always)]` `call`, not a closure: a closure body
/// is a function of its own that LLVM may keep out of line, compiled without the dispatch's target features
/// (every fused multiply-add of [`F64x4Fma`] then becomes a libm call).
#[cfg(target_arch = "x86_64")]
struct Plain<K>(K);

#[cfg(target_arch = "x86_64")]
impl<K: TargetKernel> pulp::NullaryFnOnce for Plain<K> {
    type Output = K::Output;

    #[inline(always)]
    fn call(self) -> K::Output {
        self.0.run()
    }
}

/// Largest `|x|` [`sin_cos`] reduces with its three-part `π/2`: `2¹⁹ · π/2`, where `k · (π/2)₁` (33 bits of
/// `π/2` times a 20-bit `k`) is still exact.
pub const SIN_COS_REDUCTION_LIMIT: f64 = 823_549.6;

/// `(sin x, cos x)` per lane, accurate to about one ulp (checked against `f64::sin_cos` in the tests):
///
/// ```text
/// k = round(x · 2/π),   r = x − k (π/2)₁ − k (π/2)₂ − k (π/2)₃     (Cody–Waite, |r| ≤ π/4)
/// sin r, cos r by the fdlibm kernels (degree-13 odd / degree-14 even minimax polynomials)
/// k mod 4 = 0: ( sin r,  cos r)   1: ( cos r, −sin r)   2: (−sin r, −cos r)   3: (−cos r,  sin r)
/// ```
///
/// Every lane follows the same instructions (quadrant by `select`). A lane beyond [`SIN_COS_REDUCTION_LIMIT`]
/// or not finite gets `f64::sin_cos` (NaN in, NaN out); the other lanes of its pack are unaffected.
///
/// ```
/// use screw_core::lanes::{sin_cos, F64x4, Lanes};
/// let (s, c) = sin_cos(F64x4([0.0, 1.0, -2.5, 100.0]));
/// for (i, x) in [0.0f64, 1.0, -2.5, 100.0].into_iter().enumerate() {
///     assert!((s.lane(i) - x.sin()).abs() <= 2.0 * f64::EPSILON);
///     assert!((c.lane(i) - x.cos()).abs() <= 2.0 * f64::EPSILON);
/// }
/// ```
#[inline(always)]
pub fn sin_cos<L: Lanes>(x: L) -> (L, L) {
    let in_range = x.abs().le(L::splat(SIN_COS_REDUCTION_LIMIT));
    if L::all(in_range) {
        sin_cos_reduced(x)
    } else if L::N == 1 {
        // One lane: nothing to mix (and an inline call keeps the hot path's registers, measured).
        (
            L::from_fn(|i| x.lane(i).sin()),
            L::from_fn(|i| x.lane(i).cos()),
        )
    } else {
        sin_cos_mixed(x, in_range)
    }
}

/// [`sin_cos`] of a pack with lanes out of range: only those take `f64::sin_cos`, every other lane keeps the
/// polynomial's bits, so a lane's result never depends on its neighbours (a pack equals the scalar calls, lane
/// by lane). Rare, so out of line and away from the hot code.
#[cold]
#[inline(never)]
fn sin_cos_mixed<L: Lanes>(x: L, in_range: L::Mask) -> (L, L) {
    let (sin, cos) = sin_cos_reduced(x);
    let pick = |i: usize, poly: L, exact: fn(f64) -> f64| {
        if L::mask_lane(in_range, i) {
            poly.lane(i)
        } else {
            exact(x.lane(i))
        }
    };
    (
        L::from_fn(|i| pick(i, sin, f64::sin)),
        L::from_fn(|i| pick(i, cos, f64::cos)),
    )
}

/// [`sin_cos`] for lanes within [`SIN_COS_REDUCTION_LIMIT`] (others: meaningless values, never NaN-trapping).
// fdlibm's coefficients as published (17+ digits), so that they can be checked against the source.
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn sin_cos_reduced<L: Lanes>(x: L) -> (L, L) {
    // fdlibm __rem_pio2 medium case: π/2 in three 33-bit pieces (each product with |k| < 2²⁰ is exact).
    const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
    const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
    let k = (x * L::splat(core::f64::consts::FRAC_2_PI)).round_small();
    let r = (-k).mul_add(L::splat(PIO2_1), x);
    let r = (-k).mul_add(L::splat(PIO2_2), r);
    let r = (-k).mul_add(L::splat(PIO2_3), r);
    let z = r * r;
    // fdlibm __kernel_sin (no tail): r + r³ (S1 + z (S2 + … + z S6)).
    // Estrin's scheme (pairs, then z²): a shorter dependency chain than Horner's, which a single posture's
    // FK waits on.
    let z2 = z * z;
    let s23 = z.mul_add(
        L::splat(-1.984_126_982_985_794_931_34e-4),
        L::splat(8.333_333_333_322_489_461_24e-3),
    );
    let s45 = z.mul_add(
        L::splat(-2.505_076_025_340_686_341_95e-8),
        L::splat(2.755_731_370_707_006_767_89e-6),
    );
    let s6 = L::splat(1.589_690_995_211_550_102_21e-10);
    let sp = z2.mul_add(z2.mul_add(s6, s45), s23);
    let s = (z * r).mul_add(z.mul_add(sp, L::splat(-1.666_666_666_666_663_243_48e-1)), r);
    // fdlibm __kernel_cos (no tail): w + ((1 − w) − z/2 + z · r_c), w = 1 − z/2.
    let c12 = z.mul_add(
        L::splat(-1.388_888_888_887_410_957_49e-3),
        L::splat(4.166_666_666_666_660_190_37e-2),
    );
    let c34 = z.mul_add(
        L::splat(-2.755_731_435_139_066_330_35e-7),
        L::splat(2.480_158_728_947_672_941_78e-5),
    );
    let c56 = z.mul_add(
        L::splat(-1.135_964_755_778_819_482_65e-11),
        L::splat(2.087_572_321_298_174_827_90e-9),
    );
    let cp = z2.mul_add(z2.mul_add(c56, c34), c12);
    let hz = L::splat(0.5) * z;
    let w = L::splat(1.0) - hz;
    let c = w + (((L::splat(1.0) - w) - hz) + z2 * cp);
    // k mod 4 = k − 4 floor(k / 4), in floating point (exact for these integers).
    let quarter = k * L::splat(0.25);
    let mut fl = quarter.round_small();
    fl = L::select(fl.gt(quarter), fl - L::splat(1.0), fl);
    let quadrant = k - L::splat(4.0) * fl;
    let q1 = quadrant.eq_lanes(L::splat(1.0));
    let q2 = quadrant.eq_lanes(L::splat(2.0));
    let q3 = quadrant.eq_lanes(L::splat(3.0));
    let swap = L::or(q1, q3);
    let (sin_r, cos_r) = (L::select(swap, c, s), L::select(swap, s, c));
    let sin = L::select(L::or(q2, q3), -sin_r, sin_r);
    let cos = L::select(L::or(q1, q2), -cos_r, cos_r);
    (sin, cos)
}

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
