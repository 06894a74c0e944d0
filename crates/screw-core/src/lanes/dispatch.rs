//! Run-time dispatch to the widest lanes and target features this CPU executes well (`pulp`'s detection).

use super::F64x4;
#[cfg(target_arch = "x86_64")]
use super::F64x4Fma;
use super::Lanes;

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
