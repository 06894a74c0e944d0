//! `sin` and `cos` per lane: Cody–Waite reduction and the fdlibm kernels.

use super::Lanes;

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
