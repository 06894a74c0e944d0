//! The 6×6 kernels of the fast path, written once over [`Lanes`]: `L = f64` for one posture
//! ([`crate::synthesis::Synthesizer::synthesize`], compiled for AVX2 by `on_widest_target` where the CPU has it, same
//! bits), four-lane packs for the batch. With [`screw_core::lanes::F64x4`]
//! every lane performs exactly the scalar operations (bit-for-bit the same results); with
//! [`screw_core::lanes::F64x4Fma`] the multiply-adds are fused (one rounding instead of two).
//!
//! Control flow that depends on values (the LU pivot) is a mask and a `select`, so that a pack of postures
//! follows one instruction stream; for `f64` the selects are plain branches.

use screw_core::lanes::Lanes;

/// A 6×6 matrix as its rows (`m[r][c]`), one matrix per lane. Constant bounds: the compiler unrolls the loops.
pub(super) type Rows<L> = [[L; 6]; 6];

/// Every lane `true`.
#[inline(always)]
pub(super) fn all_true<L: Lanes>() -> L::Mask {
    L::splat(0.0).eq_lanes(L::splat(0.0))
}

/// The transpose (rows of `m` become columns).
#[inline(always)]
pub(super) fn transpose<L: Lanes>(m: &Rows<L>) -> Rows<L> {
    // Loops, not `array::from_fn`: that one is not always inlined, and out-of-line code misses the target
    // features of the lane dispatch.
    let mut t = *m;
    for (r, row) in t.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = m[c][r];
        }
    }
    t
}

/// `t = mᵀ` in place of a pack's reused matrix: every entry written, no temporary (for a pack, moving a
/// 1,152-byte temporary is a `memcpy` call).
#[inline(always)]
pub(super) fn transpose_into<L: Lanes>(m: &Rows<L>, t: &mut Rows<L>) {
    for (r, row) in t.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = m[c][r];
        }
    }
}

/// The inverse of a 6×6 matrix by LU with partial pivoting (`P A = L U`), then `A⁻¹` from `L U X = P` by
/// forward and back substitution on all six right-hand sides at once. The same algorithm as nalgebra's
/// `lu().try_inverse()` (and LAPACK `getrf` + solve): the pivot of column `k` is the first row of largest
/// `|a_rk|`, per lane. The mask is false in the lanes where a pivot is zero or not finite (their `X` is
/// meaningless, never used).
// Index loops over rows and columns say what the elimination does; iterator chains would hide it.
#[inline(always)]
pub(super) fn inv6<L: Lanes>(a: &Rows<L>) -> (Rows<L>, L::Mask) {
    let mut x = [[L::splat(0.0); 6]; 6];
    let ok = inv6_into(a, &mut x);
    (x, ok)
}

/// [`inv6`] into the caller's matrix `x` (a pack's, reused: no temporary to move), every entry written;
/// returns the mask.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn inv6_into<L: Lanes>(a: &Rows<L>, x: &mut Rows<L>) -> L::Mask {
    let mut m = *a;
    let mut perm = [L::splat(0.0); 6];
    for (i, p) in perm.iter_mut().enumerate() {
        *p = L::splat(i as f64);
    }
    let mut rdiag = [L::splat(0.0); 6];
    let mut ok = all_true::<L>();
    // One elimination step per column, each with its column index a constant: every loop of the step then
    // has constant bounds and unrolls (as one loop over `k` the triangular loops stayed loops: 11 % of the
    // single call's instructions were loop counters and compares, callgrind).
    lu_step::<L, 0>(&mut m, &mut perm, &mut rdiag, &mut ok);
    lu_step::<L, 1>(&mut m, &mut perm, &mut rdiag, &mut ok);
    lu_step::<L, 2>(&mut m, &mut perm, &mut rdiag, &mut ok);
    lu_step::<L, 3>(&mut m, &mut perm, &mut rdiag, &mut ok);
    lu_step::<L, 4>(&mut m, &mut perm, &mut rdiag, &mut ok);
    lu_step::<L, 5>(&mut m, &mut perm, &mut rdiag, &mut ok);
    // X = U⁻¹ L⁻¹ P: start from the rows of P (row i of P A is row perm[i] of A, so (P)_{i, perm[i]} = 1).
    for (row, p) in x.iter_mut().zip(perm.iter()) {
        for (c, xc) in row.iter_mut().enumerate() {
            *xc = L::select(p.eq_lanes(L::splat(c as f64)), L::splat(1.0), L::splat(0.0));
        }
    }
    forward_row::<L, 1>(&m, x);
    forward_row::<L, 2>(&m, x);
    forward_row::<L, 3>(&m, x);
    forward_row::<L, 4>(&m, x);
    forward_row::<L, 5>(&m, x);
    backward_row::<L, 5>(&m, &rdiag, x);
    backward_row::<L, 4>(&m, &rdiag, x);
    backward_row::<L, 3>(&m, &rdiag, x);
    backward_row::<L, 2>(&m, &rdiag, x);
    backward_row::<L, 1>(&m, &rdiag, x);
    backward_row::<L, 0>(&m, &rdiag, x);
    ok
}

/// Step `K` of [`inv6_into`]'s elimination: the pivot of column `K` (first row of largest `|a_rK|`, per lane),
/// the row swap, and the elimination below it.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn lu_step<L: Lanes, const K: usize>(
    m: &mut Rows<L>,
    perm: &mut [L; 6],
    rdiag: &mut [L; 6],
    ok: &mut L::Mask,
) {
    let mut p = L::splat(K as f64);
    let mut best = m[K][K].abs();
    for r in K + 1..6 {
        let v = m[r][K].abs();
        let larger = v.gt(best);
        best = L::select(larger, v, best);
        p = L::select(larger, L::splat(r as f64), p);
    }
    // `best > 0` is false for NaN too; an infinite pivot would turn the inverse into NaN.
    *ok = L::and(
        *ok,
        L::and(best.gt(L::splat(0.0)), best.le(L::splat(f64::MAX))),
    );
    for r in K + 1..6 {
        let pick = p.eq_lanes(L::splat(r as f64));
        // Rows no lane picks (most of them: pivots repeat across nearby postures) skip the blends.
        if !L::any(pick) {
            continue;
        }
        for c in 0..6 {
            let (a, b) = (m[K][c], m[r][c]);
            m[K][c] = L::select(pick, b, a);
            m[r][c] = L::select(pick, a, b);
        }
        let (pk, pr) = (perm[K], perm[r]);
        perm[K] = L::select(pick, pr, pk);
        perm[r] = L::select(pick, pk, pr);
    }
    let inv_pivot = L::splat(1.0) / m[K][K];
    rdiag[K] = inv_pivot;
    let pivot_row = m[K];
    for r in K + 1..6 {
        let l = m[r][K] * inv_pivot;
        m[r][K] = l;
        for c in K + 1..6 {
            m[r][c] = (-l).mul_add(pivot_row[c], m[r][c]);
        }
    }
}

/// Row `I` of the forward substitution `L Y = P` (unit lower `L` below the diagonal of `m`), in place in `x`.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn forward_row<L: Lanes, const I: usize>(m: &Rows<L>, x: &mut Rows<L>) {
    for k in 0..I {
        let l = -m[I][k];
        let xk = x[k];
        for c in 0..6 {
            x[I][c] = l.mul_add(xk[c], x[I][c]);
        }
    }
}

/// Row `I` of the back substitution `U X = Y` (upper `U` on and above the diagonal of `m`, `rdiag` the inverse
/// pivots), in place in `x`; rows below `I` are already final.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn backward_row<L: Lanes, const I: usize>(m: &Rows<L>, rdiag: &[L; 6], x: &mut Rows<L>) {
    for k in I + 1..6 {
        let u = -m[I][k];
        let xk = x[k];
        for c in 0..6 {
            x[I][c] = u.mul_add(xk[c], x[I][c]);
        }
    }
    for c in 0..6 {
        x[I][c] *= rdiag[I];
    }
}

/// [`sum_outer_into`] for one posture, by value: the first term is added to an explicit zero (the same bits as accumulating
/// from the zero matrix), so the result is not zero-filled first. Measured (callgrind, single synthesis):
/// 5,000 -> 4,740 instructions. The packs keep [`sum_outer_into`]: this source there costs 300 instructions per
/// posture more (the pack kernel's register allocation is that sensitive).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn sum_outer_one(v: &Rows<f64>, s: &[f64; 6]) -> Rows<f64> {
    let mut out = *v;
    for (i, (vi, &si)) in v.iter().zip(s.iter()).enumerate() {
        let y = vi.map(|x| x * si);
        for a in 0..6 {
            for b in a..6 {
                // Unfused, as `Lanes::mul_add` for `f64`: the bits of the portable packs.
                let acc = if i == 0 { 0.0 } else { out[a][b] };
                out[a][b] = y[a] * y[b] + acc;
            }
        }
    }
    mirror_upper(&mut out);
    out
}

/// `out = Σ_i (s_i v_i)(s_i v_i)ᵀ` for the six vectors `v_i` (so `Vᵀ diag(s²) V` with `v_i` the rows of `V`):
/// each term is formed from the scaled vector, so the sum is exactly symmetric and needs no symmetrisation.
/// Written into the caller's matrix (a pack's, reused): a temporary returned by value would be moved by a
/// `memcpy` call for each pack.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn sum_outer_into<L: Lanes>(v: &Rows<L>, s: &[f64; 6], out: &mut Rows<L>) {
    *out = [[L::splat(0.0); 6]; 6];
    for (vi, &si) in v.iter().zip(s.iter()) {
        let y = vi.map(|x| x * L::splat(si));
        for a in 0..6 {
            for b in a..6 {
                out[a][b] = y[a].mul_add(y[b], out[a][b]);
            }
        }
    }
    mirror_upper(out);
}

/// `m ← m − diag(d)`.
#[inline(always)]
pub(super) fn subtract_diagonal<L: Lanes>(m: &mut Rows<L>, d: &[f64; 6]) {
    for (i, &di) in d.iter().enumerate() {
        m[i][i] -= L::splat(di);
    }
}

/// `Jᵀ M J` for a symmetric `M` (rows of `J` and `M`): `T = M J`, then the upper triangle of `Jᵀ T`, mirrored,
/// so the result is exactly symmetric.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn jt_m_j<L: Lanes>(j: &Rows<L>, m: &Rows<L>) -> Rows<L> {
    let mut t = [[L::splat(0.0); 6]; 6];
    for r in 0..6 {
        for k in 0..6 {
            let mrk = m[r][k];
            for c in 0..6 {
                t[r][c] = mrk.mul_add(j[k][c], t[r][c]);
            }
        }
    }
    let mut out = [[L::splat(0.0); 6]; 6];
    for r in 0..6 {
        for a in 0..6 {
            let jra = j[r][a];
            for b in a..6 {
                out[a][b] = jra.mul_add(t[r][b], out[a][b]);
            }
        }
    }
    mirror_upper(&mut out);
    out
}

/// Copy the upper triangle onto the lower one.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn mirror_upper<L: Lanes>(m: &mut Rows<L>) {
    for a in 1..6 {
        for b in 0..a {
            m[a][b] = m[b][a];
        }
    }
}

/// `‖M‖_F²` (six column accumulators, then their sum).
#[inline(always)]
pub(super) fn frobenius2<L: Lanes>(m: &Rows<L>) -> L {
    let mut acc = [L::splat(0.0); 6];
    for row in m {
        for (a, &x) in acc.iter_mut().zip(row.iter()) {
            *a = x.mul_add(x, *a);
        }
    }
    acc.iter().fold(L::splat(0.0), |s, &a| s + a)
}

/// Whether every entry of the matrices is finite, per lane: `x · 0` is `0` for every finite `x` and NaN
/// otherwise, so six column accumulators of `x · 0` (independent, vectorisable adds; no branch per entry, no
/// overflow) are all zero exactly when every entry is finite.
#[inline(always)]
pub(super) fn all_finite<L: Lanes>(ms: &[&Rows<L>]) -> L::Mask {
    let mut acc = [L::splat(0.0); 6];
    for m in ms {
        for row in m.iter() {
            for (a, &x) in acc.iter_mut().zip(row.iter()) {
                *a += x * L::splat(0.0);
            }
        }
    }
    acc.iter()
        .fold(L::splat(0.0), |s, &a| s + a)
        .eq_lanes(L::splat(0.0))
}

/// `m` with `d` subtracted from the diagonal.
#[inline(always)]
pub(super) fn minus_diagonal<L: Lanes>(mut m: Rows<L>, d: &[f64; 6]) -> Rows<L> {
    subtract_diagonal(&mut m, d);
    m
}

/// `diag(d) − m`.
#[inline(always)]
pub(super) fn diagonal_minus<L: Lanes>(d: &[f64; 6], m: &Rows<L>) -> Rows<L> {
    let mut out = *m;
    diagonal_minus_into(d, m, &mut out);
    out
}

/// `out = diag(d) − m`, every entry written: in place in a pack's reused matrix, no temporary to move.
#[inline(always)]
pub(super) fn diagonal_minus_into<L: Lanes>(d: &[f64; 6], m: &Rows<L>, out: &mut Rows<L>) {
    for (r, row) in out.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            // `0 − x`, not `−x`: the same bits as subtracting from the dense diagonal matrix (`0 − 0 = +0`).
            *x = L::splat(if r == c { d[r] } else { 0.0 }) - m[r][c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use screw_core::lanes::{F64x4, F64x4Fma};

    fn sample(seed: f64) -> Rows<f64> {
        core::array::from_fn(|r| {
            core::array::from_fn(|c| {
                ((r * 7 + c * 3) as f64 * 0.37 + seed).sin() + if r == c { 0.5 } else { 0.0 }
            })
        })
    }

    fn pack<L: Lanes>(ms: &[Rows<f64>]) -> Rows<L> {
        core::array::from_fn(|r| core::array::from_fn(|c| L::from_fn(|l| ms[l % ms.len()][r][c])))
    }

    #[test]
    fn inverse_times_matrix_is_identity_and_lanes_equal_scalar() {
        let ms: Vec<Rows<f64>> = (0..4).map(|i| sample(i as f64 * 1.3)).collect();
        let (x4, ok4) = inv6::<F64x4>(&pack(&ms));
        let (xf, okf) = inv6::<F64x4Fma>(&pack(&ms));
        assert!(F64x4::all(ok4) && F64x4Fma::all(okf));
        for (l, m) in ms.iter().enumerate() {
            let (x, ok) = inv6::<f64>(m);
            assert!(ok);
            for r in 0..6 {
                for c in 0..6 {
                    let id: f64 = (0..6).map(|k| x[r][k] * m[k][c]).sum();
                    assert!((id - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12);
                    assert_eq!(x4[r][c].lane(l), x[r][c], "F64x4 lanes are the scalar code");
                    assert!((xf[r][c].lane(l) - x[r][c]).abs() < 1e-12 * (1.0 + x[r][c].abs()));
                }
            }
        }
    }

    #[test]
    fn singular_lanes_are_masked_and_the_others_kept() {
        let mut singular = sample(0.2);
        singular[3] = singular[1];
        let mut nan = sample(0.4);
        nan[2][5] = f64::NAN;
        let ms = [sample(0.1), singular, sample(0.3), nan];
        let (_, ok) = inv6::<F64x4>(&pack(&ms));
        assert_eq!(
            (0..4).map(|l| F64x4::mask_lane(ok, l)).collect::<Vec<_>>(),
            [true, false, true, false]
        );
        assert!(!inv6::<f64>(&[[0.0; 6]; 6]).1);
    }

    #[test]
    fn symmetric_products_and_finiteness() {
        let j = sample(0.7);
        let (v, sc) = (sample(1.1), [1.0, 2.0, 0.5, 3.0, 1.5, 0.25]);
        // Into a NaN-filled matrix: every entry is written, and the pack form is the one-posture form.
        let mut m = [[f64::NAN; 6]; 6];
        sum_outer_into::<f64>(&v, &sc, &mut m);
        assert_eq!(m, sum_outer_one(&v, &sc));
        for a in 0..6 {
            for b in 0..6 {
                let r: f64 = (0..6).map(|i| v[i][a] * sc[i] * sc[i] * v[i][b]).sum();
                assert!((m[a][b] - r).abs() < 1e-12 * (1.0 + r.abs()));
            }
        }
        let p = jt_m_j::<f64>(&j, &m);
        for a in 0..6 {
            for b in 0..6 {
                assert_eq!(p[a][b], p[b][a]);
                let r: f64 = (0..6)
                    .map(|r| (0..6).map(|k| j[r][a] * m[r][k] * j[k][b]).sum::<f64>())
                    .sum();
                assert!((p[a][b] - r).abs() < 1e-12 * (1.0 + r.abs()));
            }
        }
        let fro: f64 = j.iter().flatten().map(|x| x * x).sum();
        assert!((frobenius2::<f64>(&j) - fro).abs() < 1e-13 * fro);
        let mut bad = j;
        bad[4][4] = f64::INFINITY;
        assert!(all_finite::<f64>(&[&j, &m]) && !all_finite::<f64>(&[&j, &bad]));
        let d = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(
            diagonal_minus::<f64>(&d, &minus_diagonal::<f64>(m, &d))[2][2],
            2.0 * d[2] - m[2][2]
        );
        assert_eq!(transpose::<f64>(&j)[1][4], j[4][1]);
        let mut t = [[f64::NAN; 6]; 6];
        transpose_into::<f64>(&j, &mut t);
        assert_eq!(t, transpose::<f64>(&j));
        let mut dm = [[f64::NAN; 6]; 6];
        diagonal_minus_into::<f64>(&d, &m, &mut dm);
        assert_eq!(dm, diagonal_minus::<f64>(&d, &m));
        let mut sd = m;
        subtract_diagonal::<f64>(&mut sd, &d);
        assert_eq!(sd, minus_diagonal::<f64>(m, &d));
    }
}
