//! Guards of the synthesis beyond a diagonal `k_p` at the tip (Verotti et al. 2016 §9–10): a coupled (full, SPD)
//! passive stiffness and a tool point away from the tip, for every kind and both arrangements, on 6R and 7R arms.
//!
//! * The compliance realised from joint space, computed here from `J`, `k_p` and the synthesised joint control
//!   (not read from the result), equals the target.
//! * The 6-joint engine and the general n-joint route agree on `K_c`, `k_c` and `C_c` for a full `k_p` and for
//!   the screw kinds.
//! * Moving the base frame leaves the joint-space `k_c` unchanged and moves `K_c` by congruence.
//! * `K_c` and `k_c` are symmetric for the local and screw-B kinds (their targets are symmetric).
//! * In the serial arrangement with six joints the joint control compliance is the inverse of `k_c`.

mod common;

use common::{config, general, GUARD_CASES};
use isocomp::mapping::JointStiffness;
use isocomp::synthesis::{
    synthesize, Arrangement, IsotropyKind, Synthesis, SynthesisParams, Target,
};
use isocomp::IsotropyError;
use nalgebra::{DMatrix, Isometry3, Matrix6, Point3, Vector3};
use proptest::prelude::*;
use screw_core::strategies::{
    chain_and_posture_away_from_singularity, pose, unit_vector3, vector3,
};
use screw_core::{Joint, SerialChain, Wrench};

/// A full SPD joint stiffness `diag(d) + 100 B Bᵀ` (`d_i ∈ [200, 2000]`, `B_ij ∈ [-1, 1]`): off-diagonal
/// coupling up to about a third of the diagonal.
fn full_kp(n: usize) -> impl Strategy<Value = DMatrix<f64>> {
    (
        prop::collection::vec(200.0..2000.0f64, n),
        prop::collection::vec(-1.0..1.0f64, n * n),
    )
        .prop_map(move |(d, b)| {
            let b = DMatrix::from_row_slice(n, n, &b);
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(d)) + &b * b.transpose() * 100.0
        })
}

/// Task screw data: unit force direction, pitch λ (|λ| ∈ [0.01, 0.5] m), axis offset and twist-axis offset
/// (made perpendicular to the force where the kind needs it).
#[derive(Debug, Clone, Copy)]
struct Task {
    u: Vector3<f64>,
    lambda: f64,
    p: Vector3<f64>,
    r: Vector3<f64>,
}

fn task() -> impl Strategy<Value = Task> {
    (
        unit_vector3(),
        prop_oneof![0.01..0.5f64, -0.5..-0.01f64],
        vector3(0.3),
        vector3(0.3),
    )
        .prop_map(|(u, lambda, p, r)| {
            let perp = |v: Vector3<f64>| v - u * u.dot(&v);
            Task {
                u,
                lambda,
                p: perp(p),
                r: perp(r),
            }
        })
}

/// The target of `kind` at the tool point `point` (base coordinates), tool point `tool` in tip coordinates; the
/// task wrench has pitch λ along `u` and its axis through `point + p` (through `point` for screw-B), referred
/// to `point`.
fn target(kind: IsotropyKind, t: &Task, point: Point3<f64>, tool: Point3<f64>) -> Target {
    let (cd, cr) = (2e-3, 1.7e-3);
    let axis = if kind == IsotropyKind::ScrewB {
        Vector3::zeros()
    } else {
        t.p
    };
    let w = Wrench::new(t.u, t.u * t.lambda + axis.cross(&t.u), point);
    match kind {
        IsotropyKind::Local => Target::local(cd, cr),
        IsotropyKind::Screw => Target::screw(cd, cr, w, t.r),
        IsotropyKind::ScrewA => Target::screw_a(cd, cr, w),
        IsotropyKind::ScrewB => Target::screw_b(cd, cr, w),
    }
    .with_tool_point(tool)
}

fn kinds_and_arrangements() -> impl Strategy<Value = (IsotropyKind, Arrangement)> {
    (
        prop::sample::select(IsotropyKind::ALL.to_vec()),
        prop::sample::select(vec![Arrangement::Parallel, Arrangement::Serial]),
    )
}

/// A tool point away from the tip: 5 to 30 cm in a random direction (tip coordinates).
fn tool_point() -> impl Strategy<Value = Point3<f64>> {
    (unit_vector3(), 0.05..0.3f64).prop_map(|(u, r)| Point3::from(u * r))
}

/// `‖a − b‖_F / ‖b‖_F`.
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn dm(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |r, c| m[(r, c)])
}

/// The relative skew `‖M − Mᵀ‖_F / ‖M‖_F`.
fn skew(m: &DMatrix<f64>) -> f64 {
    (m - m.transpose()).norm() / m.norm()
}

/// The 2-norm condition number of a square matrix (its singular values).
fn cond(m: &DMatrix<f64>) -> f64 {
    let s = m.clone().singular_values();
    s.max() / s.min()
}

/// The compliance the arm shows at `P` when its joints carry `k_p` and the synthesised control, computed from joint
/// space here: parallel `J (k_p + k_c)⁻¹ Jᵀ`; serial `J (k_p⁻¹ + c_c,joint) Jᵀ` (`c_c,joint = k_c⁻¹` for six
/// joints, the weighted pull-back of `C_c` otherwise).
fn realised(s: &Synthesis, kp: &DMatrix<f64>, arrangement: Arrangement) -> DMatrix<f64> {
    let j = DMatrix::from_fn(6, s.j.ncols(), |r, c| s.j[(r, c)]);
    let joint_compliance = match arrangement {
        Arrangement::Parallel => (kp + &s.kc_joint).try_inverse().unwrap(),
        Arrangement::Serial => {
            // Six joints: k_c⁻¹, independent of the library's realisation; more: its weighted pull-back of C_c.
            let cc = if s.j.ncols() == 6 {
                s.kc_joint.clone().try_inverse().unwrap()
            } else {
                s.realise()
                    .unwrap()
                    .cc_joint
                    .expect("serial synthesis has a joint control compliance")
            };
            kp.clone().try_inverse().unwrap() + cc
        }
    };
    &j * joint_compliance * j.transpose()
}

/// Synthesise; `None` for the serial arrangement's legitimate refusal of a (near) singular `C_c`.
fn run(
    arm: &SerialChain,
    q: &[f64],
    kp: &JointStiffness,
    t: &Target,
    arrangement: Arrangement,
) -> Result<Option<Synthesis>, TestCaseError> {
    match synthesize(arm, q, kp, t, arrangement, &SynthesisParams::default()) {
        Ok(s) => Ok(Some(s)),
        Err(IsotropyError::Singular { .. }) if arrangement == Arrangement::Serial => Ok(None),
        Err(e) => Err(TestCaseError::fail(format!("{e}"))),
    }
}

/// The arm with its base frame moved: `new_base_from_old` is prepended to the first joint's origin.
fn moved_base(arm: &SerialChain, new_base_from_old: &Isometry3<f64>) -> SerialChain {
    let mut joints: Vec<Joint> = arm.joints().to_vec();
    joints[0].origin = new_base_from_old * joints[0].origin;
    SerialChain::new(joints, *arm.tip()).unwrap()
}

fn realised_equals_target(
    (arm, q): (SerialChain, Vec<f64>),
    kp: DMatrix<f64>,
    tool: Point3<f64>,
    t: Task,
    (kind, arrangement): (IsotropyKind, Arrangement),
) -> Result<(), TestCaseError> {
    let point = arm.base_from_tip(&q).unwrap() * tool;
    let target = target(kind, &t, point, tool);
    let jkp = JointStiffness::full(kp.clone()).unwrap();
    let Some(s) = run(&arm, &q, &jkp, &target, arrangement)? else {
        return Ok(());
    };
    prop_assert!((s.point - point).norm() <= 1e-14 * (1.0 + point.coords.norm()));
    let c = realised(&s, &kp, arrangement);
    let wanted = dm(&s.target.compliance.matrix);
    // The joint control cancels the passive stiffness: the rounding is ε·cond(J)² (C_p) times the conditioning
    // of k_p and the factor ≤ 10 between the passive and the target stiffness; 64 for the matrix constants.
    let j = DMatrix::from_fn(6, s.j.ncols(), |r, c| s.j[(r, c)]);
    let sj = j.singular_values();
    let cond_j = sj.max() / sj.min();
    let tol = 640.0 * f64::EPSILON * cond_j * cond_j * cond(&kp);
    let residual = rel(&c, &wanted);
    prop_assert!(
        residual <= tol,
        "{kind:?} {arrangement:?} n = {}: residual {residual:e} > {tol:e}",
        q.len()
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(GUARD_CASES))]

    /// Full SPD k_p, tool point off the tip, every kind and arrangement, 6R: the joint-space realisation is the
    /// target.
    #[test]
    fn realised_compliance_is_the_target_full_kp_6r(
        arm_q in chain_and_posture_away_from_singularity(6, 100.0),
        kp in full_kp(6),
        tool in tool_point(),
        t in task(),
        ka in kinds_and_arrangements(),
    ) {
        realised_equals_target(arm_q, kp, tool, t, ka)?;
    }

    /// The same for 7R (redundant) arms.
    #[test]
    fn realised_compliance_is_the_target_full_kp_7r(
        arm_q in chain_and_posture_away_from_singularity(7, 100.0),
        kp in full_kp(7),
        tool in tool_point(),
        t in task(),
        ka in kinds_and_arrangements(),
    ) {
        realised_equals_target(arm_q, kp, tool, t, ka)?;
    }

    /// The 6-joint engine against the general n-joint route: K_c, k_c and C_c for a full k_p and every kind
    /// (the screw kinds included), within the rounding of the general route (ε·cond(C_p) of K_p, amplified by
    /// ‖J‖² in k_c; see `fast_agreement.rs` for the diagonal bounds).
    #[test]
    fn six_joint_engine_agrees_with_the_general_route_full_kp(
        (arm, q) in chain_and_posture_away_from_singularity(6, 100.0),
        kp in full_kp(6),
        tool in tool_point(),
        t in task(),
        (kind, arrangement) in kinds_and_arrangements(),
    ) {
        let point = arm.base_from_tip(&q).unwrap() * tool;
        let target = target(kind, &t, point, tool);
        let jkp = JointStiffness::full(kp.clone()).unwrap();
        let params = SynthesisParams::default();
        let a = general::six(&arm, &q, &jkp, &target, arrangement, &params);
        let b = general::n_joint(&arm, &q, &jkp, &target, arrangement, &params);
        let (a, b) = match (a, b) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(a), Err(b)) => {
                prop_assert_eq!(std::mem::discriminant(&a), std::mem::discriminant(&b));
                return Ok(());
            }
            (a, b) => return Err(TestCaseError::fail(format!("six {:?} vs general {:?}", a.err(), b.err()))),
        };
        let eps = f64::EPSILON;
        let cond_cp = cond(&dm(&b.c_p.matrix));
        let j2 = b.j.norm_squared();
        // K_p: ε·cond(C_p); K_c adds the target's rounding (and, serial, cond(C_c)).
        let cond_c = b.c_c.map_or(1.0, |c| cond(&dm(&c.matrix)));
        let tol_kc = 64.0 * eps * (cond_cp * b.k_p.matrix.norm() + cond_c * b.k_c.matrix.norm());
        let d_kc = (a.k_c.matrix - b.k_c.matrix).norm();
        prop_assert!(d_kc <= tol_kc, "{kind:?} {arrangement:?}: K_c differs by {d_kc:e} > {tol_kc:e}");
        let tol_joint = j2 * tol_kc + 64.0 * eps * b.kc_joint.norm();
        let d_joint = (&a.kc_joint - &b.kc_joint).norm();
        prop_assert!(d_joint <= tol_joint, "{kind:?} {arrangement:?}: k_c differs by {d_joint:e} > {tol_joint:e}");
        if arrangement == Arrangement::Serial {
            let (ca, cb) = (a.c_c.unwrap().matrix, b.c_c.unwrap().matrix);
            let tol = 64.0 * eps * (b.c_p.matrix.norm() + cb.norm());
            prop_assert!((ca - cb).norm() <= tol, "C_c differs by {:e} > {tol:e}", (ca - cb).norm());
        }
    }

    /// Moving the base frame (a rigid change of base coordinates, the task data moved with it): k_c is a
    /// joint-space quantity and does not change; K_c at the moved tool point is `Ad K_c Adᵀ`, `Ad =
    /// blockdiag(R, R)` (the point moves with the frame, so no shift term).
    #[test]
    fn moving_the_base_leaves_kc_and_moves_cartesian_kc_by_congruence(
        arm_q in chain_and_posture_away_from_singularity(6, 100.0),
        n7 in any::<bool>(),
        arm_q7 in chain_and_posture_away_from_singularity(7, 100.0),
        kp6 in full_kp(6),
        kp7 in full_kp(7),
        tool in tool_point(),
        t in task(),
        (kind, arrangement) in kinds_and_arrangements(),
        new_from_old in pose(),
    ) {
        let ((arm, q), kp) = if n7 { (arm_q7, kp7) } else { (arm_q, kp6) };
        let jkp = JointStiffness::full(kp).unwrap();
        let point = arm.base_from_tip(&q).unwrap() * tool;
        let before = target(kind, &t, point, tool);
        let moved = moved_base(&arm, &new_from_old);
        let rot = new_from_old.rotation;
        let moved_task = Task { u: rot * t.u, p: rot * t.p, r: rot * t.r, ..t };
        let after = target(kind, &moved_task, new_from_old * point, tool);
        let (Some(a), Some(b)) = (run(&arm, &q, &jkp, &before, arrangement)?,
                                  run(&moved, &q, &jkp, &after, arrangement)?) else {
            return Ok(());
        };
        prop_assert!((b.point - new_from_old * a.point).norm() <= 1e-12);
        let tol = 1e-9;
        prop_assert!(rel(&b.kc_joint, &a.kc_joint) < tol, "k_c moved by {:e}", rel(&b.kc_joint, &a.kc_joint));
        let r = rot.to_rotation_matrix().into_inner();
        let mut ad = Matrix6::zeros();
        ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        let congruent = ad * a.k_c.matrix * ad.transpose();
        prop_assert!(rel(&dm(&b.k_c.matrix), &dm(&congruent)) < tol,
            "K_c not congruent: {:e}", rel(&dm(&b.k_c.matrix), &dm(&congruent)));
    }

    /// Local and screw-B targets are symmetric (diag(I/c_d, I/c_r); eq. 48–49), so are K_c and k_c, in both
    /// arrangements, for 6R and 7R arms and a full k_p.
    #[test]
    fn control_is_symmetric_for_local_and_screw_b(
        arm_q in chain_and_posture_away_from_singularity(6, 100.0),
        n7 in any::<bool>(),
        arm_q7 in chain_and_posture_away_from_singularity(7, 100.0),
        kp6 in full_kp(6),
        kp7 in full_kp(7),
        tool in tool_point(),
        t in task(),
        screw_b in any::<bool>(),
        serial in any::<bool>(),
    ) {
        let ((arm, q), kp) = if n7 { (arm_q7, kp7) } else { (arm_q, kp6) };
        let kind = if screw_b { IsotropyKind::ScrewB } else { IsotropyKind::Local };
        let arrangement = if serial { Arrangement::Serial } else { Arrangement::Parallel };
        let point = arm.base_from_tip(&q).unwrap() * tool;
        let Some(s) = run(&arm, &q, &JointStiffness::full(kp).unwrap(), &target(kind, &t, point, tool), arrangement)? else {
            return Ok(());
        };
        let tol = 1e-10;
        prop_assert!(skew(&dm(&s.target.stiffness.matrix)) < 1e-14);
        prop_assert!(skew(&dm(&s.k_c.matrix)) < tol, "{kind:?} {arrangement:?}: K_c skew {:e}", skew(&dm(&s.k_c.matrix)));
        prop_assert!(skew(&s.kc_joint) < tol, "{kind:?} {arrangement:?}: k_c skew {:e}", skew(&s.kc_joint));
    }

    /// Serial arrangement, six joints: the joint control compliance is the inverse of the joint control
    /// stiffness, `k_c c_c = I` (`J_w⁺ = J⁻¹` for a square J).
    #[test]
    fn serial_six_joint_control_compliance_inverts_kc(
        arm_q in chain_and_posture_away_from_singularity(6, 100.0),
        kp in full_kp(6),
        tool in tool_point(),
        t in task(),
        kind in prop::sample::select(IsotropyKind::ALL.to_vec()),
    ) {
        let (arm, q) = arm_q;
        let point = arm.base_from_tip(&q).unwrap() * tool;
        let target = target(kind, &t, point, tool);
        let Some(s) = run(&arm, &q, &JointStiffness::full(kp).unwrap(), &target, Arrangement::Serial)? else {
            return Ok(());
        };
        let cc = s.realise().unwrap().cc_joint.unwrap();
        let id = DMatrix::<f64>::identity(6, 6);
        let err = (&s.kc_joint * &cc - &id).norm();
        // Rounding of an inverse: ε·cond(k_c), with the 6×6 constants.
        let tol = 256.0 * f64::EPSILON * cond(&s.kc_joint);
        prop_assert!(err <= tol, "{kind:?}: |k_c c_c - I| = {err:e} > {tol:e}");
    }
}
